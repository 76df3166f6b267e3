//! YAML → [`Model`]: schema checks, name resolution, units and dimensions.
//!
//! Every check runs even after a failure, so one run reports every problem. Nothing here
//! panics on any input: the YAML tree is walked defensively and every lookup is checked.

use super::*;
use crate::diagnostics::Diagnostics;
use crate::reader::{Map, Reader, is_identifier, join};
use crate::suggest::did_you_mean;
use crate::symbolic::{Ast, AstKind, Expr, Symbol, parse_expr};
use crate::units::Unit;
use crate::yaml::{Key, Node, Pos, Value};
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// Why a model could not be loaded.
#[derive(Debug, Clone)]
pub enum LoadError {
    /// The file could not be read.
    Io {
        /// File as given.
        file: String,
        /// OS message.
        message: String,
    },
    /// The model has errors (all of them are listed).
    Invalid(Diagnostics),
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadError::Io { file, message } => write!(f, "error: cannot read '{file}': {message}"),
            LoadError::Invalid(d) => write!(f, "{d}"),
        }
    }
}

impl std::error::Error for LoadError {}

/// Reads and validates a model file.
pub fn load_file(path: &Path) -> Result<Model, LoadError> {
    let file = path.display().to_string();
    let source = crate::source::read_source(path).map_err(|e| LoadError::Io {
        file: file.clone(),
        message: e.to_string(),
    })?;
    load(&source, &file)
}

/// Validates a model given as YAML text; `file` names it in diagnostics.
pub fn load(source: &str, file: &str) -> Result<Model, LoadError> {
    let mut cx = Cx {
        r: Reader::new(file, source),
        poisoned: HashSet::new(),
        poisoned_springs: HashSet::new(),
    };
    let Some(root) = cx.parse() else {
        return Err(LoadError::Invalid(cx.r.finish()));
    };
    let model = read_model(&mut cx, &root);
    let diags = cx.r.finish();
    match model {
        Some(mut m) if !diags.has_errors() => {
            m.warnings = diags.items;
            Ok(m)
        }
        _ => Err(LoadError::Invalid(diags)),
    }
}

/// The model's reading context: the shared [`Reader`] plus what only models track.
struct Cx<'a> {
    r: Reader<'a>,
    /// Bodies, axles and points that were declared but rejected: references to them are not
    /// reported again (one mistake, one error).
    poisoned: HashSet<String>,
    /// Springs likewise (axle suspensions are named after their axle).
    poisoned_springs: HashSet<String>,
}

impl<'a> std::ops::Deref for Cx<'a> {
    type Target = Reader<'a>;
    fn deref(&self) -> &Reader<'a> {
        &self.r
    }
}

impl<'a> std::ops::DerefMut for Cx<'a> {
    fn deref_mut(&mut self) -> &mut Reader<'a> {
        &mut self.r
    }
}

/// Standard gravity (CGPM 1901), used when the model does not declare `g`.
const STANDARD_GRAVITY: f64 = 9.80665;

const TOP_KEYS: &[&str] = &[
    "model",
    "description",
    "fore_aft",
    "parameters",
    "bodies",
    "axles",
    "springs",
    "dampers",
    "joints",
    "points",
    "outputs",
    "coordinates",
];

/// Parameter table while loading: base parameters are symbols; derived ones (`expr:`) are
/// substituted by their definitions.
struct Params {
    list: Vec<Parameter>,
    dims: HashMap<String, Dimension>,
    /// Names in declaration order, for deterministic suggestions.
    order: Vec<String>,
    /// Declared but rejected (bad unit or value, cycle): uses are not reported again.
    poisoned: HashSet<String>,
    derived: HashMap<String, Expr>,
}

fn read_model(cx: &mut Cx, root: &Node) -> Option<Model> {
    let top = cx.mapping(root, "", TOP_KEYS, &["model", "parameters"])?;
    let name = top.get("model").and_then(|n| cx.string(n, "model"));
    if let (Some(n), Some(node)) = (&name, top.get("model"))
        && let Some(problem) = super::names::model_name_problem(n)
    {
        cx.error(node.pos, "model", problem.message, Some(problem.hint));
    }
    let description = top.get("description").and_then(|n| cx.string(n, "description"));
    let params = read_parameters(cx, top.get("parameters"));

    let mut names = NameTable::new(cx, &top);
    let bodies = top
        .get("bodies")
        .map(|n| read_bodies(cx, n, &params, &mut names))
        .unwrap_or_default();
    let body_names: Vec<String> = bodies.iter().map(|b| b.name.clone()).collect();
    let points = top
        .get("points")
        .map(|n| read_points(cx, n, &params, &body_names, &mut names))
        .unwrap_or_default();
    let mut springs = Vec::new();
    let mut dampers = Vec::new();
    let axles = top
        .get("axles")
        .map(|n| {
            read_axles(
                cx,
                n,
                &params,
                &body_names,
                &mut names,
                &mut springs,
                &mut dampers,
            )
        })
        .unwrap_or_default();
    let declared =
        |section: &str| matches!(top.get(section), Some(Node { value: Value::Map(m), .. }) if !m.is_empty());
    if !declared("bodies") && !declared("axles") {
        cx.error(
            top.pos,
            "",
            "the model has no bodies and no axles",
            Some("declare at least one entry under `bodies:`".into()),
        );
    }
    let refs = Refs {
        bodies: &body_names,
        axles: axles.iter().map(|a| a.name.clone()).collect(),
        points: &points,
    };
    if let Some(n) = top.get("springs") {
        read_elements(
            cx,
            n,
            "springs",
            "stiffness",
            Dimension::STIFFNESS,
            &params,
            &refs,
            &mut springs,
        );
    }
    if let Some(n) = top.get("dampers") {
        read_elements(
            cx,
            n,
            "dampers",
            "damping",
            Dimension::DAMPING,
            &params,
            &refs,
            &mut dampers,
        );
    }
    let joints = top
        .get("joints")
        .map(|n| read_joints(cx, n, &params, &body_names, &bodies))
        .unwrap_or_default();

    let any_fore_aft = bodies.iter().any(|b| b.has(Motion::ForeAft));
    let fore_aft = match top.get("fore_aft") {
        None => ForeAft::Momentum,
        Some(node) => {
            let value = cx.choose(
                node,
                "fore_aft",
                "fore-aft treatment",
                &[
                    ("momentum", ForeAft::Momentum),
                    ("locked", ForeAft::Locked),
                    ("free", ForeAft::Free),
                ],
            );
            if value.is_some() && !any_fore_aft {
                cx.warn(
                    node.pos,
                    "fore_aft",
                    "no body has the fore_aft motion, so this setting has no effect",
                    Some("add fore_aft to a body's motions, or remove this line".into()),
                );
            }
            value.unwrap_or(ForeAft::Momentum)
        }
    };

    let spring_names: Vec<String> = springs.iter().map(|s| s.name.clone()).collect();
    let outputs = top
        .get("outputs")
        .map(|n| read_outputs(cx, n, &refs, &spring_names))
        .unwrap_or_default();

    let mut model = Model {
        name: name.unwrap_or_default(),
        description,
        file: cx.file().clone(),
        fore_aft,
        parameters: params.list,
        bodies,
        axles,
        springs,
        dampers,
        joints,
        points,
        outputs,
        coordinates: None,
        fore_aft_pos: top.get("fore_aft").map_or(root.pos, |n| n.pos),
        derived_parameters: {
            let mut d: Vec<(String, Expr)> = params.derived.into_iter().collect();
            d.sort_by(|a, b| a.0.cmp(&b.0));
            d
        },
        warnings: Vec::new(),
    };
    if let Some(node) = top.get("coordinates") {
        model.coordinates = read_coordinates(cx, node, &model);
    }
    check_positive(cx, &model);
    Some(model)
}

/// Bodies, axles and points share one namespace (a string anchor or an output target can
/// name any of them). Clashes are found in file order before the sections are read, so the
/// later declaration is the one reported, whichever section it is in.
#[derive(Default)]
struct NameTable {
    /// Declarations (name, position) that clash with an earlier one.
    clashes: HashSet<(String, u64, u64)>,
}

impl NameTable {
    fn new(cx: &mut Cx, top: &Map) -> NameTable {
        let mut decls: Vec<(&Key, &'static str, &'static str)> = Vec::new();
        for (section, what) in [("bodies", "body"), ("axles", "axle"), ("points", "point")] {
            if let Some(Node {
                value: Value::Map(entries),
                ..
            }) = top.get(section)
            {
                decls.extend(entries.iter().map(|(k, _)| (k, section, what)));
            }
        }
        decls.sort_by_key(|(k, _, _)| (k.pos.line, k.pos.column));
        let mut seen: HashMap<&str, (&'static str, u64)> = HashMap::new();
        let mut table = NameTable::default();
        for (key, section, what) in decls {
            if let Some((other, line)) = seen.get(key.name.as_str()) {
                // A duplicate within one section is reported by `named`; across sections here.
                if *other != what {
                    let article = if other.starts_with(['a', 'e', 'i', 'o', 'u']) {
                        "an"
                    } else {
                        "a"
                    };
                    cx.error(
                        key.pos,
                        &join(section, &key.name),
                        format!(
                            "the name '{}' is already used by {article} {other} (line {line})",
                            key.name
                        ),
                        Some("bodies, axles and points share one namespace; rename one".into()),
                    );
                    table
                        .clashes
                        .insert((key.name.clone(), key.pos.line, key.pos.column));
                }
            } else {
                seen.insert(&key.name, (what, key.pos.line));
            }
        }
        table
    }

    /// Whether this declaration may use its name (false: a clash, already reported).
    fn claim(&mut self, _cx: &mut Cx, key: &Key, _path: &str, _what: &'static str) -> bool {
        !self
            .clashes
            .contains(&(key.name.clone(), key.pos.line, key.pos.column))
    }
}

struct Refs<'a> {
    bodies: &'a [String],
    axles: Vec<String>,
    points: &'a [Point],
}

fn read_parameters(cx: &mut Cx, node: Option<&Node>) -> Params {
    let mut params = Params {
        list: Vec::new(),
        dims: HashMap::new(),
        order: Vec::new(),
        poisoned: HashSet::new(),
        derived: HashMap::new(),
    };
    let Some(node) = node else { return params };
    let entries = cx.named(node, "parameters", "parameter");
    // Derived parameters (`expr:`) are resolved after all base parameters are known.
    let mut pending: Vec<(String, String, Pos, String, Dimension)> = Vec::new();
    for (key, value) in entries {
        let path = join("parameters", &key.name);
        if let Some(problem) = super::names::parameter_name_problem(&key.name) {
            // Every parameter becomes a field of the generated parameter struct.
            cx.error(key.pos, &path, problem.message, Some(problem.hint));
            params.order.push(key.name.clone());
            params.poisoned.insert(key.name.clone());
            continue;
        }
        // Poisoned until it is accepted, so that a rejected declaration is reported once and
        // its uses are not reported as unknown.
        params.order.push(key.name.clone());
        params.poisoned.insert(key.name.clone());
        let Some(fields) = cx.mapping(
            value,
            &path,
            &[
                "value",
                "expr",
                "unit",
                "source",
                "assumed",
                "note",
                "description",
            ],
            &["unit"],
        ) else {
            continue;
        };
        let unit_text = fields
            .get("unit")
            .and_then(|n| cx.string(n, &join(&path, "unit")));
        let unit = unit_text.as_deref().and_then(|t| match Unit::parse(t) {
            Ok(u) => Some(u),
            Err(e) => {
                let pos = fields.get("unit").map_or(value.pos, |n| n.pos);
                cx.error(pos, &join(&path, "unit"), e.message, e.hint);
                None
            }
        });
        let source = fields
            .get("source")
            .and_then(|n| cx.string(n, &join(&path, "source")));
        let note = fields
            .get("note")
            .and_then(|n| cx.string(n, &join(&path, "note")));
        let description = fields
            .get("description")
            .and_then(|n| cx.string(n, &join(&path, "description")));
        let assumed = match fields.get("assumed") {
            None => false,
            Some(n) => cx.boolean(n, &join(&path, "assumed")).unwrap_or(false),
        };
        let is_derived = fields.get("expr").is_some();
        if source.is_none() && !assumed && !is_derived {
            cx.error(
                key.pos,
                &path,
                format!("parameter '{}' has neither a source nor `assumed: true`", key.name),
                Some("say where the value comes from (`source: \"Table 3\"`) or mark it `assumed: true` with a `note` saying why".into()),
            );
        }
        if assumed && note.is_none() {
            cx.error(
                key.pos,
                &path,
                format!(
                    "assumed parameter '{}' needs a `note` saying why the value was chosen",
                    key.name
                ),
                None,
            );
        }
        let Some(unit) = unit else { continue };
        match (fields.get("value"), fields.get("expr")) {
            (Some(_), Some(e)) => {
                cx.error(
                    e.pos,
                    &join(&path, "expr"),
                    "give either `value` or `expr`, not both",
                    None,
                );
            }
            (None, None) => cx.error(
                value.pos,
                &path,
                format!("parameter '{}' has no `value`", key.name),
                Some("e.g. `value: 3259` with `unit: kg`".into()),
            ),
            (Some(v), None) => {
                let number = match &v.value {
                    Value::Number(f, _) => Some(*f),
                    Value::Str(s) => s.trim().parse::<f64>().ok(),
                    _ => None,
                };
                let problem = number.and_then(|f| crate::units::unusable_number(f, unit.to_si));
                match number {
                    Some(f) if f.is_finite() && problem.is_some() => cx.error(
                        v.pos,
                        &join(&path, "value"),
                        format!(
                            "{} {} {} ({})",
                            short_number(f),
                            unit_text.as_deref().unwrap_or(""),
                            problem.unwrap_or_default(),
                            unit.dimension.si_unit()
                        ),
                        Some("check the value and its unit; no analysis can use it".into()),
                    ),
                    Some(f) if f.is_finite() => {
                        params.poisoned.remove(&key.name);
                        params.dims.insert(key.name.clone(), unit.dimension);
                        params.list.push(Parameter {
                            name: key.name.clone(),
                            value: f * unit.to_si,
                            unit: unit_text.clone().unwrap_or_default(),
                            dimension: unit.dimension,
                            source,
                            assumed,
                            note,
                            description,
                            pos: Some(key.pos),
                        });
                    }
                    _ => cx.error(
                        v.pos,
                        &join(&path, "value"),
                        format!("expected a finite number, found {}", v.value.kind_name()),
                        Some("write the number alone and the unit under `unit:`".into()),
                    ),
                }
            }
            (None, Some(e)) => {
                if let Some(text) = cx.string(e, &join(&path, "expr")) {
                    pending.push((key.name.clone(), text, e.pos, join(&path, "expr"), unit.dimension));
                }
            }
        }
    }
    if !params.order.iter().any(|n| n == "g") {
        params.order.push("g".into());
        params.dims.insert("g".into(), Dimension::ACCELERATION);
        params.list.push(Parameter {
            name: "g".into(),
            value: STANDARD_GRAVITY,
            unit: "m/s^2".into(),
            dimension: Dimension::ACCELERATION,
            source: Some("standard gravity (CGPM 1901); implicit".into()),
            assumed: false,
            note: None,
            description: Some("Gravitational acceleration".into()),
            pos: None,
        });
    } else if let Some(d) = params.dims.get("g")
        && *d != Dimension::ACCELERATION
    {
        let pos = params
            .list
            .iter()
            .find(|p| p.name == "g")
            .and_then(|p| p.pos)
            .unwrap_or_default();
        cx.error(
            pos,
            "parameters.g",
            format!(
                "'g' is gravity and must be an acceleration, but it is {}",
                d.describe()
            ),
            Some("use unit m/s^2".into()),
        );
    }
    resolve_derived(cx, &mut params, pending);
    params
}

/// A number as a person writes it: `1e306`, not 307 digits.
fn short_number(f: f64) -> String {
    if f != 0.0 && !(1e-4..1e6).contains(&f.abs()) {
        format!("{f:e}")
    } else {
        format!("{f}")
    }
}

/// Derived parameters: parse, check dimensions, order them topologically and report cycles.
fn resolve_derived(cx: &mut Cx, params: &mut Params, pending: Vec<(String, String, Pos, String, Dimension)>) {
    let names: Vec<String> = pending.iter().map(|p| p.0.clone()).collect();
    let mut asts: HashMap<String, (Ast, Pos, String, Dimension, String)> = HashMap::new();
    for (name, text, pos, path, dim) in pending {
        match parse_expr(&text) {
            Ok(ast) => {
                asts.insert(name, (ast, pos, path, dim, text));
            }
            Err(e) => cx.error_within(
                pos,
                e.offset,
                &path,
                format!("cannot parse expression: {}", e.message),
                None,
            ),
        }
    }
    // Depth-first topological resolution; a symbol on the current stack is a cycle.
    fn visit(
        cx: &mut Cx,
        name: &str,
        asts: &HashMap<String, (Ast, Pos, String, Dimension, String)>,
        params: &mut Params,
        stack: &mut Vec<String>,
        failed: &mut Vec<String>,
    ) {
        if params.derived.contains_key(name) || failed.iter().any(|f| f == name) {
            return;
        }
        let Some((ast, pos, path, dim, _)) = asts.get(name) else {
            return;
        };
        if let Some(i) = stack.iter().position(|s| s == name) {
            let mut cycle = stack[i..].to_vec();
            cycle.push(name.to_string());
            cx.error(
                *pos,
                path,
                format!("derived parameters form a cycle: {}", cycle.join(" → ")),
                Some("one of them must be given a `value`".into()),
            );
            failed.extend(stack[i..].iter().cloned());
            return;
        }
        stack.push(name.to_string());
        for (sym, _) in ast.symbols() {
            if asts.contains_key(&sym) {
                visit(cx, &sym, asts, params, stack, failed);
            }
        }
        stack.pop();
        if failed.iter().any(|f| f == name) {
            return;
        }
        if let Some(expr) = typed_expr(cx, ast, *pos, path, *dim, params) {
            params.poisoned.remove(name);
            params.dims.insert(name.to_string(), *dim);
            params.derived.insert(name.to_string(), expr);
        } else {
            failed.push(name.to_string());
        }
    }
    let mut failed = Vec::new();
    for name in &names {
        visit(cx, name, &asts, params, &mut Vec::new(), &mut failed);
    }
}

/// Dimension of an expression, where a literal 0 fits any dimension.
#[derive(Clone, Copy, PartialEq)]
enum Dim {
    Zero,
    Of(Dimension),
}

/// A dimension problem at a byte span of the expression: (span, message, hint).
type DimError = ((usize, usize), String, Option<String>);

fn infer(ast: &Ast, params: &Params) -> Result<Dim, DimError> {
    let dims = &params.dims;
    use num_traits::Zero;
    Ok(match &ast.kind {
        AstKind::Number(r) => {
            if r.is_zero() {
                Dim::Zero
            } else {
                Dim::Of(Dimension::NONE)
            }
        }
        AstKind::Symbol(name) => match dims.get(name) {
            Some(d) => Dim::Of(*d),
            // Declared but rejected: its own error is already reported.
            None if params.poisoned.contains(name) => return Err((ast.span, String::new(), None)),
            None => {
                let hint = did_you_mean(name, params.order.iter().map(String::as_str))
                    .map(|s| format!("did you mean '{s}'?"));
                return Err((
                    ast.span,
                    format!("unknown parameter '{name}'"),
                    hint.or(Some("declare it under `parameters:`".into())),
                ));
            }
        },
        AstKind::Neg(a) => infer(a, params)?,
        AstKind::Add(a, b) | AstKind::Sub(a, b) => {
            let (da, db) = (infer(a, params)?, infer(b, params)?);
            match (da, db) {
                (Dim::Zero, d) | (d, Dim::Zero) => d,
                (Dim::Of(x), Dim::Of(y)) if x == y => Dim::Of(x),
                (Dim::Of(x), Dim::Of(y)) => {
                    return Err((
                        ast.span,
                        format!("cannot add {} and {}", x.describe(), y.describe()),
                        None,
                    ));
                }
            }
        }
        AstKind::Mul(a, b) => match (infer(a, params)?, infer(b, params)?) {
            (Dim::Zero, _) | (_, Dim::Zero) => Dim::Zero,
            (Dim::Of(x), Dim::Of(y)) => Dim::Of(x.times(y)),
        },
        AstKind::Div(a, b) => match (infer(a, params)?, infer(b, params)?) {
            (_, Dim::Zero) => return Err((b.span, "division by zero".into(), None)),
            (Dim::Zero, _) => Dim::Zero,
            (Dim::Of(x), Dim::Of(y)) => Dim::Of(x.per(y)),
        },
        AstKind::Pow(a, n) => match infer(a, params)? {
            Dim::Zero if *n <= 0 => return Err((ast.span, "zero to a non-positive power".into(), None)),
            Dim::Zero => Dim::Zero,
            Dim::Of(x) => Dim::Of(x.pow(*n)),
        },
    })
}

/// Dimension-checks an expression and builds it, substituting derived parameters.
fn typed_expr(
    cx: &mut Cx,
    ast: &Ast,
    pos: Pos,
    path: &str,
    expected: Dimension,
    params: &Params,
) -> Option<Expr> {
    match infer(ast, params) {
        Err((_, message, _)) if message.is_empty() => return None,
        Err((span, message, hint)) => {
            cx.error_within(pos, span.0, path, message, hint);
            return None;
        }
        Ok(Dim::Of(d)) if d != expected => {
            cx.error(
                pos,
                path,
                format!(
                    "expected {}, but this expression is {}",
                    expected.describe(),
                    d.describe()
                ),
                Some(format!(
                    "check the parameters' units (this field is in {})",
                    expected.si_unit()
                )),
            );
            return None;
        }
        Ok(_) => {}
    }
    let mut resolve = |name: &str| {
        params
            .derived
            .get(name)
            .cloned()
            .unwrap_or_else(|| Expr::symbol(&Symbol::new(name)))
    };
    match ast.to_expr(&mut resolve) {
        Ok(e) => Some(e),
        Err(e) => {
            cx.error(pos, path, format!("cannot evaluate expression: {e}"), None);
            None
        }
    }
}

/// A field given as an expression (string) or a number. A non-zero bare number in a
/// dimensioned field is refused: numbers that enter the equations must be named parameters.
fn field(cx: &mut Cx, node: &Node, path: &str, expected: Dimension, params: &Params) -> Option<Field> {
    let text = match &node.value {
        Value::Str(s) => s.clone(),
        Value::Number(f, t) => {
            if *f != 0.0 && expected != Dimension::NONE {
                cx.error(
                    node.pos,
                    path,
                    format!(
                        "a bare number ({t}) has no unit; this field needs {}",
                        expected.describe()
                    ),
                    Some(
                        "declare a parameter with `value`, `unit` and `source`, and use its name here".into(),
                    ),
                );
                return None;
            }
            t.clone()
        }
        other => {
            cx.error(
                node.pos,
                path,
                format!("expected an expression, found {}", other.kind_name()),
                None,
            );
            return None;
        }
    };
    let ast = match parse_expr(&text) {
        Ok(a) => a,
        Err(e) => {
            cx.error_within(
                node.pos,
                e.offset,
                path,
                format!("cannot parse expression: {}", e.message),
                None,
            );
            return None;
        }
    };
    let expr = typed_expr(cx, &ast, node.pos, path, expected, params)?;
    Some(Field {
        expr,
        text,
        pos: node.pos,
        path: path.to_string(),
    })
}

fn required_field(
    cx: &mut Cx,
    fields: &Map,
    key: &str,
    path: &str,
    expected: Dimension,
    params: &Params,
) -> Option<Field> {
    fields
        .get(key)
        .and_then(|n| field(cx, n, &join(path, key), expected, params))
}

fn resolve_body(cx: &mut Cx, node: &Node, path: &str, bodies: &[String]) -> Option<usize> {
    let name = cx.string(node, path)?;
    match bodies.iter().position(|b| *b == name) {
        Some(i) => Some(i),
        None if cx.poisoned.contains(&name) => None,
        None => {
            let hint = did_you_mean(&name, bodies.iter().map(String::as_str))
                .map(|s| format!("did you mean '{s}'?"));
            cx.error(
                node.pos,
                path,
                format!("unknown body '{name}'"),
                hint.or_else(|| Some(format!("bodies: {}", bodies.join(", ")))),
            );
            None
        }
    }
}

fn read_bodies(cx: &mut Cx, node: &Node, params: &Params, names: &mut NameTable) -> Vec<Body> {
    let mut out = Vec::new();
    for (key, value) in cx.named(node, "bodies", "body") {
        let path = join("bodies", &key.name);
        if !names.claim(cx, key, &path, "body") {
            continue;
        }
        // Poisoned until accepted: references to a rejected declaration are not errors again.
        cx.poisoned.insert(key.name.clone());
        let Some(f) = cx.mapping(
            value,
            &path,
            &["mass", "pitch_inertia", "cg", "motions", "description"],
            &["mass"],
        ) else {
            continue;
        };
        let mut motions = Vec::new();
        match f.get("motions") {
            None => motions = vec![Motion::Bounce, Motion::Pitch],
            Some(Node {
                value: Value::Seq(items),
                ..
            }) => {
                for (i, item) in items.iter().enumerate() {
                    let ipath = format!("{path}.motions[{i}]");
                    let Some((t, m)) = cx.choose(item, &ipath, "motion", &MOTIONS.map(|m| (m.0, m))) else {
                        continue;
                    };
                    if motions.contains(&m) {
                        cx.error(item.pos, &ipath, format!("motion '{t}' listed twice"), None);
                    } else {
                        motions.push(m);
                    }
                }
                if items.is_empty() {
                    cx.error(
                        f.get("motions").map_or(value.pos, |n| n.pos),
                        &join(&path, "motions"),
                        "a body needs at least one motion",
                        Some("e.g. [bounce, pitch]".into()),
                    );
                }
            }
            Some(n) => cx.error(
                n.pos,
                &join(&path, "motions"),
                format!("expected a list of motions, found {}", n.value.kind_name()),
                Some("e.g. motions: [bounce, pitch]".into()),
            ),
        }
        let mass = required_field(cx, &f, "mass", &path, Dimension::MASS, params);
        let pitch_inertia = required_field(cx, &f, "pitch_inertia", &path, Dimension::INERTIA, params);
        if motions.contains(&Motion::Pitch) && f.get("pitch_inertia").is_none() {
            cx.error(
                f.pos,
                &path,
                format!("body '{}' pitches but has no `pitch_inertia`", key.name),
                None,
            );
        }
        let (cg_x, cg_z) = match f.get("cg") {
            None => (
                Some(Field::implicit(Expr::zero())),
                Some(Field::implicit(Expr::zero())),
            ),
            Some(n) => read_xz(cx, n, &join(&path, "cg"), params),
        };
        if let (Some(mass), Some(cg_x), Some(cg_z)) = (mass, cg_x, cg_z) {
            cx.poisoned.remove(&key.name);
            out.push(Body {
                name: key.name.clone(),
                mass,
                pitch_inertia,
                cg_x,
                cg_z,
                motions,
                pos: key.pos,
            });
        }
    }
    out
}

fn read_xz(cx: &mut Cx, node: &Node, path: &str, params: &Params) -> (Option<Field>, Option<Field>) {
    let Some(f) = cx.mapping(node, path, &["x", "z"], &["x"]) else {
        return (None, None);
    };
    let x = required_field(cx, &f, "x", path, Dimension::LENGTH, params);
    let z = match f.get("z") {
        None => Some(Field::implicit(Expr::zero())),
        Some(n) => field(cx, n, &join(path, "z"), Dimension::LENGTH, params),
    };
    (x, z)
}

fn read_points(
    cx: &mut Cx,
    node: &Node,
    params: &Params,
    bodies: &[String],
    names: &mut NameTable,
) -> Vec<Point> {
    let mut out = Vec::new();
    for (key, value) in cx.named(node, "points", "point") {
        let path = join("points", &key.name);
        if !names.claim(cx, key, &path, "point") {
            continue;
        }
        // Poisoned until accepted: references to a rejected declaration are not errors again.
        cx.poisoned.insert(key.name.clone());
        let Some(f) = cx.mapping(value, &path, &["body", "x", "z", "description"], &["body", "x"]) else {
            continue;
        };
        let body = f
            .get("body")
            .and_then(|n| resolve_body(cx, n, &join(&path, "body"), bodies));
        let x = required_field(cx, &f, "x", &path, Dimension::LENGTH, params);
        let z = match f.get("z") {
            None => Some(Field::implicit(Expr::zero())),
            Some(n) => field(cx, n, &join(&path, "z"), Dimension::LENGTH, params),
        };
        if let (Some(body), Some(x), Some(z)) = (body, x, z) {
            cx.poisoned.remove(&key.name);
            out.push(Point {
                name: key.name.clone(),
                body,
                x,
                z,
            });
        }
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn read_axles(
    cx: &mut Cx,
    node: &Node,
    params: &Params,
    bodies: &[String],
    names: &mut NameTable,
    springs: &mut Vec<Element>,
    dampers: &mut Vec<Element>,
) -> Vec<Axle> {
    let mut out = Vec::new();
    let mut contacts: HashMap<String, u64> = HashMap::new();
    for (key, value) in cx.named(node, "axles", "axle") {
        let path = join("axles", &key.name);
        if !names.claim(cx, key, &path, "axle") {
            continue;
        }
        // Poisoned until accepted: references to a rejected declaration are not errors again.
        cx.poisoned.insert(key.name.clone());
        let Some(f) = cx.mapping(
            value,
            &path,
            &[
                "body",
                "x",
                "mass",
                "suspension",
                "tire",
                "contact",
                "description",
            ],
            &["body", "x", "mass", "tire"],
        ) else {
            continue;
        };
        let body = f
            .get("body")
            .and_then(|n| resolve_body(cx, n, &join(&path, "body"), bodies));
        let x = required_field(cx, &f, "x", &path, Dimension::LENGTH, params);
        let mass = required_field(cx, &f, "mass", &path, Dimension::MASS, params);
        let mut tire = (None, None);
        if let Some(t) = f.get("tire") {
            let tpath = join(&path, "tire");
            if let Some(tf) = cx.mapping(t, &tpath, &["stiffness", "damping"], &["stiffness"]) {
                tire.0 = required_field(cx, &tf, "stiffness", &tpath, Dimension::STIFFNESS, params);
                tire.1 = tf
                    .get("damping")
                    .and_then(|n| field(cx, n, &join(&tpath, "damping"), Dimension::DAMPING, params));
            }
        }
        let contact = match f.get("contact") {
            None => Some(key.name.clone()),
            Some(n) => {
                let c = cx.string(n, &join(&path, "contact"));
                if let Some(c) = &c {
                    if !is_identifier(c) {
                        cx.error(
                            n.pos,
                            &join(&path, "contact"),
                            format!("contact name '{c}' is not an identifier"),
                            None,
                        );
                    }
                    if let Some(line) = contacts.get(c) {
                        cx.error(
                            n.pos,
                            &join(&path, "contact"),
                            format!("contact '{c}' is already used (line {line})"),
                            Some("every tire has its own road contact".into()),
                        );
                    }
                    contacts.insert(c.clone(), n.pos.line);
                }
                c
            }
        };
        let index = out.len();
        if f.get("suspension").is_some() {
            cx.poisoned_springs.insert(key.name.clone());
        }
        if let Some(s) = f.get("suspension") {
            let spath = join(&path, "suspension");
            if let (Some(sf), Some(body), Some(x)) = (
                cx.mapping(s, &spath, &["stiffness", "damping"], &[]),
                body,
                x.clone(),
            ) {
                if let Some(k) = sf
                    .get("stiffness")
                    .and_then(|n| field(cx, n, &join(&spath, "stiffness"), Dimension::STIFFNESS, params))
                {
                    cx.poisoned_springs.remove(&key.name);
                    springs.push(Element {
                        name: key.name.clone(),
                        from: Anchor::Body { body, x: x.clone() },
                        to: Anchor::Axle(index),
                        coefficient: k,
                        pos: key.pos,
                    });
                }
                if let Some(c) = sf
                    .get("damping")
                    .and_then(|n| field(cx, n, &join(&spath, "damping"), Dimension::DAMPING, params))
                {
                    dampers.push(Element {
                        name: key.name.clone(),
                        from: Anchor::Body { body, x },
                        to: Anchor::Axle(index),
                        coefficient: c,
                        pos: key.pos,
                    });
                }
            }
        }
        if let (Some(body), Some(x), Some(mass), Some(tire_stiffness), Some(contact)) =
            (body, x, mass, tire.0, contact)
        {
            cx.poisoned.remove(&key.name);
            out.push(Axle {
                name: key.name.clone(),
                body,
                x,
                mass,
                tire_stiffness,
                tire_damping: tire.1,
                contact,
                pos: key.pos,
            });
        }
    }
    out
}

fn read_anchor(cx: &mut Cx, node: &Node, path: &str, params: &Params, refs: &Refs) -> Option<Anchor> {
    match &node.value {
        Value::Str(name) => {
            if name == "ground" {
                return Some(Anchor::Ground);
            }
            if let Some(a) = refs.axles.iter().position(|a| a == name) {
                return Some(Anchor::Axle(a));
            }
            if let Some(p) = refs.points.iter().find(|p| p.name == *name) {
                return Some(Anchor::Body {
                    body: p.body,
                    x: p.x.clone(),
                });
            }
            if cx.poisoned.contains(name) {
                return None;
            }
            if refs.bodies.contains(name) {
                cx.error(
                    node.pos,
                    path,
                    format!("'{name}' is a body: say where on it"),
                    Some(format!("write {{body: {name}, x: ...}} or name a point")),
                );
                return None;
            }
            let candidates: Vec<&str> = std::iter::once("ground")
                .chain(refs.axles.iter().map(String::as_str))
                .chain(refs.points.iter().map(|p| p.name.as_str()))
                .collect();
            let hint = did_you_mean(name, candidates.iter().copied()).map(|s| format!("did you mean '{s}'?"));
            cx.error(
                node.pos,
                path,
                format!("unknown anchor '{name}'"),
                hint.or(Some(
                    "an end is `ground`, an axle, a point, or {body: NAME, x: ...}".into(),
                )),
            );
            None
        }
        Value::Map(_) => {
            let f = cx.mapping(node, path, &["body", "x"], &["body", "x"])?;
            let body = f
                .get("body")
                .and_then(|n| resolve_body(cx, n, &join(path, "body"), refs.bodies));
            let x = required_field(cx, &f, "x", path, Dimension::LENGTH, params);
            Some(Anchor::Body { body: body?, x: x? })
        }
        other => {
            cx.error(
                node.pos,
                path,
                format!("expected an anchor, found {}", other.kind_name()),
                Some("`ground`, an axle name, a point name, or {body: NAME, x: ...}".into()),
            );
            None
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn read_elements(
    cx: &mut Cx,
    node: &Node,
    section: &str,
    coefficient_key: &str,
    dim: Dimension,
    params: &Params,
    refs: &Refs,
    out: &mut Vec<Element>,
) {
    for (key, value) in cx.named(
        node,
        section,
        if section == "springs" { "spring" } else { "damper" },
    ) {
        let path = join(section, &key.name);
        if section == "springs" {
            cx.poisoned_springs.insert(key.name.clone());
        }
        if let Some(existing) = out.iter().find(|e| e.name == key.name) {
            let line = existing.pos.line;
            cx.error(
                key.pos,
                &path,
                format!(
                    "'{}' is already defined (line {line}; axle suspensions are named after their axle)",
                    key.name
                ),
                None,
            );
            continue;
        }
        let Some(f) = cx.mapping(
            value,
            &path,
            &["from", "to", coefficient_key, "description"],
            &["from", "to", coefficient_key],
        ) else {
            continue;
        };
        let from = f
            .get("from")
            .and_then(|n| read_anchor(cx, n, &join(&path, "from"), params, refs));
        let to = f
            .get("to")
            .and_then(|n| read_anchor(cx, n, &join(&path, "to"), params, refs));
        let coefficient = required_field(cx, &f, coefficient_key, &path, dim, params);
        if let (Some(from), Some(to)) = (&from, &to)
            && (from == to || matches!((from, to), (Anchor::Ground, Anchor::Ground)))
        {
            cx.error(
                key.pos,
                &path,
                format!("'{}' connects a point to itself", key.name),
                None,
            );
            continue;
        }
        if let (Some(from), Some(to), Some(coefficient)) = (from, to, coefficient) {
            if section == "springs" {
                cx.poisoned_springs.remove(&key.name);
            }
            out.push(Element {
                name: key.name.clone(),
                from,
                to,
                coefficient,
                pos: key.pos,
            });
        }
    }
}

fn read_joints(
    cx: &mut Cx,
    node: &Node,
    params: &Params,
    body_names: &[String],
    bodies: &[Body],
) -> Vec<Joint> {
    let mut out = Vec::new();
    for (key, value) in cx.named(node, "joints", "joint") {
        let path = join("joints", &key.name);
        let Some(f) = cx.mapping(
            value,
            &path,
            &["type", "bodies", "at", "description"],
            &["type", "bodies", "at"],
        ) else {
            continue;
        };
        let kind = f.get("type").and_then(|n| {
            cx.choose(
                n,
                &join(&path, "type"),
                "joint type",
                &[("pin", JointKind::Pin), ("guide", JointKind::Guide)],
            )
        });
        let pair = f.get("bodies").and_then(|n| {
            let bpath = join(&path, "bodies");
            let Value::Seq(items) = &n.value else {
                cx.error(
                    n.pos,
                    &bpath,
                    format!("expected a list of two bodies, found {}", n.value.kind_name()),
                    Some("e.g. bodies: [tractor, trailer]".into()),
                );
                return None;
            };
            if items.len() != 2 {
                cx.error(
                    n.pos,
                    &bpath,
                    format!("a joint connects exactly two bodies, found {}", items.len()),
                    None,
                );
                return None;
            }
            let a = resolve_body(cx, &items[0], &format!("{bpath}[0]"), body_names);
            let b = resolve_body(cx, &items[1], &format!("{bpath}[1]"), body_names);
            let (a, b) = (a?, b?);
            if a == b {
                cx.error(
                    n.pos,
                    &bpath,
                    format!("joint '{}' references body '{}' twice", key.name, body_names[a]),
                    Some("a joint connects two different bodies".into()),
                );
                return None;
            }
            Some([a, b])
        });
        let (x, z) = match f.get("at") {
            Some(n) => read_xz(cx, n, &join(&path, "at"), params),
            None => (None, None),
        };
        if let (Some(kind), Some([a, b])) = (kind, pair) {
            let need_fore_aft = |body: &Body| !body.has(Motion::ForeAft);
            if kind == JointKind::Guide && (need_fore_aft(&bodies[a]) || need_fore_aft(&bodies[b])) {
                cx.error(
                    key.pos,
                    &path,
                    format!(
                        "guide joint '{}' couples fore-aft motion, but a body lacks the fore_aft motion",
                        key.name
                    ),
                    Some("add fore_aft to both bodies' motions".into()),
                );
            }
            if kind == JointKind::Pin && need_fore_aft(&bodies[a]) != need_fore_aft(&bodies[b]) {
                cx.error(
                    key.pos,
                    &path,
                    format!(
                        "pin joint '{}' connects a body with fore_aft motion to one without",
                        key.name
                    ),
                    Some("give both bodies fore_aft, or neither".into()),
                );
            }
            if let (Some(x), Some(z)) = (x, z) {
                out.push(Joint {
                    name: key.name.clone(),
                    kind,
                    bodies: [a, b],
                    x,
                    z,
                    pos: key.pos,
                });
            }
        }
    }
    out
}

/// A body's motions as written.
const MOTIONS: [(&str, Motion); 3] = [
    ("bounce", Motion::Bounce),
    ("pitch", Motion::Pitch),
    ("fore_aft", Motion::ForeAft),
];

fn read_outputs(cx: &mut Cx, node: &Node, refs: &Refs, springs: &[String]) -> Vec<Output> {
    let mut out = Vec::new();
    for (key, value) in cx.named(node, "outputs", "output") {
        let path = join("outputs", &key.name);
        let Some(f) = cx.mapping(
            value,
            &path,
            &["kind", "point", "spring", "axle", "description"],
            &["kind"],
        ) else {
            continue;
        };
        let Some(kind_node) = f.get("kind") else { continue };
        let Some(kind_text) = cx.string(kind_node, &join(&path, "kind")) else {
            continue;
        };
        let target = |cx: &mut Cx, want: &str| -> Option<(String, Pos)> {
            let others: Vec<&str> = ["point", "spring", "axle"]
                .into_iter()
                .filter(|k| *k != want)
                .collect();
            for o in others {
                if let Some(n) = f.get(o) {
                    cx.error(
                        n.pos,
                        &join(&path, o),
                        format!("a {kind_text} output takes `{want}`, not `{o}`"),
                        None,
                    );
                }
            }
            match f.get(want) {
                Some(n) => cx.string(n, &join(&path, want)).map(|s| (s, n.pos)),
                None => {
                    cx.error(f.pos, &path, format!("a {kind_text} output needs `{want}`"), None);
                    None
                }
            }
        };
        let point_ref = |cx: &mut Cx, (name, pos): (String, Pos)| -> Option<PointRef> {
            if let Some(i) = refs.points.iter().position(|p| p.name == name) {
                return Some(PointRef::Named(i));
            }
            if let Some(i) = refs.bodies.iter().position(|b| *b == name) {
                return Some(PointRef::BodyCg(i));
            }
            if cx.poisoned.contains(&name) {
                return None;
            }
            let candidates: Vec<&str> = refs
                .points
                .iter()
                .map(|p| p.name.as_str())
                .chain(refs.bodies.iter().map(String::as_str))
                .collect();
            let hint =
                did_you_mean(&name, candidates.iter().copied()).map(|s| format!("did you mean '{s}'?"));
            cx.error(
                pos,
                &join(&path, "point"),
                format!("unknown point '{name}'"),
                hint.or(Some("name a point under `points:` or a body (its CG)".into())),
            );
            None
        };
        let quantity = OutputQuantity::ALL.into_iter().find(|q| q.name() == kind_text);
        let kind = match quantity {
            Some(OutputQuantity::VerticalAcceleration) => target(cx, "point")
                .and_then(|t| point_ref(cx, t))
                .map(OutputKind::VerticalAcceleration),
            Some(OutputQuantity::ForeAftAcceleration) => target(cx, "point")
                .and_then(|t| point_ref(cx, t))
                .map(OutputKind::ForeAftAcceleration),
            Some(OutputQuantity::VerticalDisplacement) => target(cx, "point")
                .and_then(|t| point_ref(cx, t))
                .map(OutputKind::VerticalDisplacement),
            Some(OutputQuantity::SuspensionDeflection) => {
                target(cx, "spring").and_then(|(name, pos)| match springs.iter().position(|s| *s == name) {
                    Some(i) => Some(OutputKind::SuspensionDeflection(i)),
                    None if cx.poisoned_springs.contains(&name) => None,
                    None => {
                        let hint = did_you_mean(&name, springs.iter().map(String::as_str))
                            .map(|s| format!("did you mean '{s}'?"));
                        cx.error(
                            pos,
                            &join(&path, "spring"),
                            format!("unknown spring '{name}'"),
                            hint.or(Some("axle suspension springs are named after their axle".into())),
                        );
                        None
                    }
                })
            }
            Some(OutputQuantity::DynamicTireForce) => {
                target(cx, "axle").and_then(|(name, pos)| match refs.axles.iter().position(|a| *a == name) {
                    Some(i) => Some(OutputKind::DynamicTireForce(i)),
                    None if cx.poisoned.contains(&name) => None,
                    None => {
                        let hint = did_you_mean(&name, refs.axles.iter().map(String::as_str))
                            .map(|s| format!("did you mean '{s}'?"));
                        cx.error(pos, &join(&path, "axle"), format!("unknown axle '{name}'"), hint);
                        None
                    }
                })
            }
            None => {
                cx.unknown(
                    kind_node.pos,
                    &join(&path, "kind"),
                    "output kind",
                    &kind_text,
                    &OutputQuantity::ALL.map(OutputQuantity::name),
                );
                None
            }
        };
        if let Some(kind) = kind {
            out.push(Output {
                name: key.name.clone(),
                kind,
            });
        }
    }
    out
}

fn read_coordinates(cx: &mut Cx, node: &Node, model: &Model) -> Option<Vec<Located<CoordinateId>>> {
    let Value::Seq(items) = &node.value else {
        cx.error(
            node.pos,
            "coordinates",
            format!("expected a list of coordinates, found {}", node.value.kind_name()),
            Some("e.g. [tractor.bounce, tractor.pitch]".into()),
        );
        return None;
    };
    let all: Vec<(String, CoordinateId)> = model
        .all_coordinates()
        .into_iter()
        .map(|c| (model.coordinate_name(c), c))
        .collect();
    let mut out: Vec<Located<CoordinateId>> = Vec::new();
    let mut ok = true;
    for (i, item) in items.iter().enumerate() {
        let path = format!("coordinates[{i}]");
        let Some(name) = cx.string(item, &path) else {
            ok = false;
            continue;
        };
        match all.iter().find(|(n, _)| *n == name) {
            Some((_, id)) => {
                if out.iter().any(|c| c.value == *id) {
                    cx.error(item.pos, &path, format!("coordinate '{name}' listed twice"), None);
                    ok = false;
                } else {
                    out.push(Located {
                        value: *id,
                        pos: item.pos,
                        path,
                    });
                }
            }
            None if name
                .split_once('.')
                .is_some_and(|(owner, _)| cx.poisoned.contains(owner)) =>
            {
                ok = false;
            }
            None => {
                let hint = did_you_mean(&name, all.iter().map(|(n, _)| n.as_str()))
                    .map(|s| format!("did you mean '{s}'?"))
                    .or_else(|| {
                        Some(format!(
                            "coordinates are `<body>.<motion>` or `<axle>.bounce`; this model has: {}",
                            all.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(", ")
                        ))
                    });
                cx.error(item.pos, &path, format!("unknown coordinate '{name}'"), hint);
                ok = false;
            }
        }
    }
    ok.then_some(out)
}

/// Masses, inertias, stiffnesses and damping must be positive at the default values.
fn check_positive(cx: &mut Cx, model: &Model) {
    for (f, what, v) in model.non_positive_fields(&model.default_parameters()) {
        cx.error(
            f.pos,
            &f.path,
            format!("{what} must be positive, but '{}' is {v}", f.text),
            None,
        );
    }
}
