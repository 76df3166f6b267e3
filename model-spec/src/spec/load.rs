//! YAML → [`Model`]: schema checks, name resolution, units and dimensions.
//!
//! Every check runs even after a failure, so one run reports every problem. Nothing here
//! panics on any input: the YAML tree is walked defensively and every lookup is checked.

use super::*;
use crate::diagnostics::{Diagnostics, Note};
use crate::kinds::suspension::{self, Section};
use crate::kinds::{anti_roll_bar, joint, tire};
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
    let source = crate::source::read_source(path).map_err(|e| match e.diagnostics(&file) {
        Some(d) => LoadError::Invalid(d),
        None => LoadError::Io {
            file: file.clone(),
            message: e.to_string(),
        },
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
pub(crate) struct Cx<'a> {
    r: Reader<'a>,
    /// Bodies, axles and points that were declared but rejected: references to them are not
    /// reported again (one mistake, one error).
    pub(crate) poisoned: HashSet<String>,
    /// Springs likewise (axle suspensions are named after their axle).
    pub(crate) poisoned_springs: HashSet<String>,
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
    "anti_roll_bars",
    "points",
    "outputs",
    "vibration_totals",
    "coordinates",
];

/// Parameter table while loading: base parameters are symbols; derived ones (`expr:`) are
/// substituted by their definitions.
pub(crate) struct Params {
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
        beams: axles.iter().map(Axle::rolls).collect(),
        contacts: axles
            .iter()
            .enumerate()
            .flat_map(|(a, axle)| axle.wheels.iter().map(move |w| (a, w.contact.clone())))
            .collect(),
        points: &points,
    };
    if let Some(n) = top.get("springs") {
        suspension::read_section(cx, n, Section::Springs, &params, &refs, &mut springs);
    }
    if let Some(n) = top.get("dampers") {
        suspension::read_section(cx, n, Section::Dampers, &params, &refs, &mut dampers);
    }
    let joints = top
        .get("joints")
        .map(|n| joint::read_section(cx, n, &params, &body_names, &bodies))
        .unwrap_or_default();
    let anti_roll_bars = top
        .get("anti_roll_bars")
        .map(|n| anti_roll_bar::read_section(cx, n, &params, &refs, &bodies, &axles))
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

    let elements = Elements {
        springs: springs.iter().map(|s| s.name.clone()).collect(),
        dampers: dampers.iter().map(|s| s.name.clone()).collect(),
        bodies: &bodies,
        joints: &joints,
    };
    let outputs = top
        .get("outputs")
        .map(|n| read_outputs(cx, n, &refs, &elements))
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
        anti_roll_bars,
        points,
        outputs,
        vibration_totals: Vec::new(),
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
    if let Some(node) = top.get("vibration_totals") {
        // Outputs declared but rejected (their own errors are reported) are not unknown.
        let declared: Vec<String> = match top.get("outputs").map(|n| &n.value) {
            Some(Value::Map(entries)) => entries.iter().map(|(k, _)| k.name.clone()).collect(),
            _ => Vec::new(),
        };
        model.vibration_totals = super::totals::read_section(cx, node, &model, &declared);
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

pub(crate) struct Refs<'a> {
    pub(crate) bodies: &'a [String],
    pub(crate) axles: Vec<String>,
    /// Whether each axle (by index) is a beam axle.
    pub(crate) beams: Vec<bool>,
    /// Every contact in order, with its axle.
    pub(crate) contacts: Vec<(usize, String)>,
    pub(crate) points: &'a [Point],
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

/// The parameter names an expression uses, each once, in order of appearance.
fn symbols<'a>(ast: &'a Ast, out: &mut Vec<&'a str>) {
    match &ast.kind {
        AstKind::Number(_) => {}
        AstKind::Symbol(name) => {
            if !out.contains(&name.as_str()) {
                out.push(name);
            }
        }
        AstKind::Neg(a) | AstKind::Pow(a, _) => symbols(a, out),
        AstKind::Add(a, b) | AstKind::Sub(a, b) | AstKind::Mul(a, b) | AstKind::Div(a, b) => {
            symbols(a, out);
            symbols(b, out);
        }
    }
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
            // Name the parameters and point at their declarations, where a unit is fixed.
            let mut names = Vec::new();
            symbols(ast, &mut names);
            let declared: Vec<&Parameter> = names
                .iter()
                .filter_map(|n| params.list.iter().find(|p| p.name == *n))
                .collect();
            let notes = declared
                .iter()
                .filter_map(|p| {
                    let at = p.pos?;
                    let unit = if p.unit.is_empty() {
                        "without a unit".to_string()
                    } else {
                        format!("in {}", p.unit)
                    };
                    Some(Note {
                        pos: at,
                        message: format!("'{}' is declared here {unit}: {}", p.name, p.dimension.describe()),
                    })
                })
                .collect();
            let what = match (&ast.kind, declared.as_slice()) {
                (AstKind::Symbol(name), _) => format!("parameter '{name}' is"),
                _ => "this expression is".to_string(),
            };
            let hint = match (&ast.kind, declared.as_slice()) {
                (AstKind::Symbol(_), [p]) if p.pos.is_some() => format!(
                    "check the unit of '{}' where it is declared (this field is in {})",
                    p.name,
                    expected.si_unit()
                ),
                _ => format!(
                    "check the parameters' units (this field is in {})",
                    expected.si_unit()
                ),
            };
            cx.error_with_notes(
                pos,
                path,
                format!("expected {}, but {what} {}", expected.describe(), d.describe()),
                Some(hint),
                notes,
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
pub(crate) fn field(
    cx: &mut Cx,
    node: &Node,
    path: &str,
    expected: Dimension,
    params: &Params,
) -> Option<Field> {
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

pub(crate) fn required_field(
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

pub(crate) fn resolve_body(cx: &mut Cx, node: &Node, path: &str, bodies: &[String]) -> Option<usize> {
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

/// The keys of a body declaration.
const BODY_KEYS: &[&str] = &[
    "mass",
    "pitch_inertia",
    "roll_inertia",
    "inertia_xy",
    "cg",
    "motions",
    "description",
];

/// The keys of an axle declaration.
const AXLE_KEYS: &[&str] = &[
    "body",
    "x",
    "y",
    "mass",
    "track",
    "roll_inertia",
    "suspension",
    "tire",
    "contact",
    "description",
];

fn read_bodies(cx: &mut Cx, node: &Node, params: &Params, names: &mut NameTable) -> Vec<Body> {
    let mut out = Vec::new();
    for (key, value) in cx.named_of(node, "bodies", "body", BODY_KEYS) {
        let path = join("bodies", &key.name);
        if !names.claim(cx, key, &path, "body") {
            continue;
        }
        // Poisoned until accepted: references to a rejected declaration are not errors again.
        cx.poisoned.insert(key.name.clone());
        let Some(f) = cx.mapping(value, &path, BODY_KEYS, &["mass"]) else {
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
        // Without `motions` (the default, bounce and pitch) because it was under-indented: the
        // error about it says so; a pitch inertia the body may not need is not asked for too.
        if motions.contains(&Motion::Pitch)
            && f.get("pitch_inertia").is_none()
            && !cx.is_misplaced(&path, "motions")
        {
            cx.error(
                f.pos,
                &path,
                format!("body '{}' pitches but has no `pitch_inertia`", key.name),
                None,
            );
        }
        let roll_inertia = required_field(cx, &f, "roll_inertia", &path, Dimension::INERTIA, params);
        if motions.contains(&Motion::Roll) && f.get("roll_inertia").is_none() {
            cx.error(
                f.pos,
                &path,
                format!("body '{}' rolls but has no `roll_inertia`", key.name),
                Some("give its roll moment of inertia about the CG, e.g. `roll_inertia: I_x`".into()),
            );
        }
        let inertia_xy = required_field(cx, &f, "inertia_xy", &path, Dimension::INERTIA, params);
        if let Some(n) = f.get("inertia_xy")
            && !(motions.contains(&Motion::Roll) && motions.contains(&Motion::Pitch))
        {
            cx.error(
                n.pos,
                &join(&path, "inertia_xy"),
                format!(
                    "the product of inertia couples pitch and roll, but body '{}' does not both pitch and roll",
                    key.name
                ),
                Some("add pitch and roll to the body's motions, or remove `inertia_xy`".into()),
            );
        }
        let [cg_x, cg_y, cg_z] = match f.get("cg") {
            None => [0, 1, 2].map(|_| Some(Field::implicit(Expr::zero()))),
            Some(n) => read_xyz(cx, n, &join(&path, "cg"), params),
        };
        if let (Some(mass), Some(cg_x), Some(cg_y), Some(cg_z)) = (mass, cg_x, cg_y, cg_z) {
            cx.poisoned.remove(&key.name);
            out.push(Body {
                name: key.name.clone(),
                mass,
                pitch_inertia,
                cg_x,
                cg_z,
                cg_y,
                roll_inertia,
                inertia_xy,
                motions,
                pos: key.pos,
            });
        }
    }
    out
}

/// A position `{x, y?, z?}` (`y` and `z` default to 0): `[x, y, z]`.
pub(crate) fn read_xyz(cx: &mut Cx, node: &Node, path: &str, params: &Params) -> [Option<Field>; 3] {
    let Some(f) = cx.mapping(node, path, &["x", "y", "z"], &["x"]) else {
        return [None, None, None];
    };
    let x = required_field(cx, &f, "x", path, Dimension::LENGTH, params);
    let optional = |cx: &mut Cx, k: &str| match f.get(k) {
        None => Some(Field::implicit(Expr::zero())),
        Some(n) => field(cx, n, &join(path, k), Dimension::LENGTH, params),
    };
    let y = optional(cx, "y");
    let z = optional(cx, "z");
    [x, y, z]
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
        let Some(f) = cx.mapping(
            value,
            &path,
            &["body", "x", "y", "z", "description"],
            &["body", "x"],
        ) else {
            continue;
        };
        let body = f
            .get("body")
            .and_then(|n| resolve_body(cx, n, &join(&path, "body"), bodies));
        let x = required_field(cx, &f, "x", &path, Dimension::LENGTH, params);
        let mut optional = |k: &str| match f.get(k) {
            None => Some(Field::implicit(Expr::zero())),
            Some(n) => field(cx, n, &join(&path, k), Dimension::LENGTH, params),
        };
        let y = optional("y");
        let z = optional("z");
        if let (Some(body), Some(x), Some(y), Some(z)) = (body, x, y, z) {
            cx.poisoned.remove(&key.name);
            out.push(Point {
                name: key.name.clone(),
                body,
                x,
                z,
                y,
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
    for (key, value) in cx.named_of(node, "axles", "axle", AXLE_KEYS) {
        let path = join("axles", &key.name);
        if !names.claim(cx, key, &path, "axle") {
            continue;
        }
        // Poisoned until accepted: references to a rejected declaration are not errors again.
        cx.poisoned.insert(key.name.clone());
        let Some(f) = cx.mapping(value, &path, AXLE_KEYS, &["body", "x", "mass", "tire"]) else {
            continue;
        };
        let body = f
            .get("body")
            .and_then(|n| resolve_body(cx, n, &join(&path, "body"), bodies));
        let x = required_field(cx, &f, "x", &path, Dimension::LENGTH, params);
        let y = match f.get("y") {
            None => Some(Field::implicit(Expr::zero())),
            Some(n) => field(cx, n, &join(&path, "y"), Dimension::LENGTH, params),
        };
        let mass = required_field(cx, &f, "mass", &path, Dimension::MASS, params);
        // A beam axle: `track` and `roll_inertia` together.
        let is_beam = f.get("track").is_some() || f.get("roll_inertia").is_some();
        let track = required_field(cx, &f, "track", &path, Dimension::LENGTH, params);
        let roll_inertia = required_field(cx, &f, "roll_inertia", &path, Dimension::INERTIA, params);
        for (have, missing) in [("track", "roll_inertia"), ("roll_inertia", "track")] {
            if f.get(have).is_some() && f.get(missing).is_none() {
                cx.error(
                    f.pos,
                    &path,
                    format!("a beam axle needs `{missing}` as well as `{have}`"),
                    Some(
                        "a solid beam axle has a track (its wheels at ± half of it) and a roll inertia; \
                         an independent wheel has neither (place it with `y`)"
                            .into(),
                    ),
                );
            }
        }
        let beam_ok = match (&track, &roll_inertia) {
            (Some(t), Some(i)) => Some(Beam {
                roll_inertia: i.clone(),
                track: t.clone(),
            }),
            _ => None,
        };
        let tire = f.get("tire").and_then(|t| tire::read(cx, t, &path, params));
        let cpath = join(&path, "contact");
        let mut claim = |cx: &mut Cx, c: &str, n: &Node, cpath: &str| {
            if !is_identifier(c) {
                cx.error(
                    n.pos,
                    cpath,
                    format!("contact name '{c}' is not an identifier"),
                    None,
                );
            }
            if let Some(line) = contacts.get(c) {
                cx.error(
                    n.pos,
                    cpath,
                    format!("contact '{c}' is already used (line {line})"),
                    Some("every tire has its own road contact".into()),
                );
            }
            contacts.insert(c.to_string(), n.pos.line);
        };
        let contact_names: Option<Vec<String>> = match (f.get("contact"), is_beam) {
            (None, false) => Some(vec![key.name.clone()]),
            (None, true) => Some(vec![format!("{}_left", key.name), format!("{}_right", key.name)]),
            (Some(n), false) => {
                let c = cx.string(n, &cpath);
                if let Some(c) = &c {
                    claim(cx, c, n, &cpath);
                }
                c.map(|c| vec![c])
            }
            (
                Some(
                    n @ Node {
                        value: Value::Str(_), ..
                    },
                ),
                true,
            ) => {
                cx.error(
                    n.pos,
                    &cpath,
                    "a beam axle has a contact at each wheel",
                    Some("write `contact: {left: NAME, right: NAME}`, or leave it out for `<axle>_left`, `<axle>_right`".into()),
                );
                None
            }
            (Some(n), true) => match cx.mapping(n, &cpath, &["left", "right"], &["left", "right"]) {
                Some(m) => {
                    let mut names = Vec::new();
                    for side in ["left", "right"] {
                        let spath = join(&cpath, side);
                        if let Some(sn) = m.get(side)
                            && let Some(c) = cx.string(sn, &spath)
                        {
                            claim(cx, &c, sn, &spath);
                            names.push(c);
                        }
                    }
                    (names.len() == 2).then_some(names)
                }
                None => None,
            },
        };
        let index = out.len();
        if f.misspelled("suspension") {
            // `suspenson:` was reported; its springs are not reported again where they are used.
            for side in ["", "_left", "_right"] {
                cx.poisoned_springs.insert(format!("{}{side}", key.name));
            }
        }
        if let Some(s) = f.get("suspension") {
            let beam_track = if is_beam { Some(track.as_ref()) } else { None };
            suspension::read_axle_suspension(
                cx,
                s,
                key,
                &path,
                params,
                body,
                x.as_ref(),
                y.as_ref(),
                beam_track,
                index,
                springs,
                dampers,
            );
        }
        if let (Some(body), Some(x), Some(y), Some(mass), Some(tire), Some(names)) =
            (body, x, y, mass, tire, contact_names)
            && (!is_beam || beam_ok.is_some())
        {
            let wheels = match &beam_ok {
                None => vec![Wheel {
                    contact: names[0].clone(),
                    y: y.expr.clone(),
                }],
                Some(b) => {
                    let half = &b.track.expr * &Expr::ratio(1, 2).unwrap_or_else(|_| Expr::zero());
                    vec![
                        Wheel {
                            contact: names[0].clone(),
                            y: &y.expr + &half,
                        },
                        Wheel {
                            contact: names[1].clone(),
                            y: &y.expr - &half,
                        },
                    ]
                }
            };
            cx.poisoned.remove(&key.name);
            out.push(Axle {
                name: key.name.clone(),
                body,
                x,
                y,
                mass,
                beam: beam_ok,
                tire,
                wheels,
                pos: key.pos,
            });
        }
    }
    // The time domain's lift-off steps tires by axle; with a beam axle's two wheels that
    // indexing does not hold yet.
    if out.iter().any(Axle::rolls) {
        for axle in out.iter().filter(|a| a.tire.lift_off && !a.rolls()) {
            cx.error(
                axle.pos,
                &join(&join(&join("axles", &axle.name), "tire"), "lift_off"),
                "lift-off is not supported yet in a model with beam axles",
                Some("remove `lift_off` (the time domain then runs the linear tire)".into()),
            );
        }
    }
    out
}

/// A body's motions as written.
const MOTIONS: [(&str, Motion); 4] = [
    ("bounce", Motion::Bounce),
    ("pitch", Motion::Pitch),
    ("fore_aft", Motion::ForeAft),
    ("roll", Motion::Roll),
];

/// What outputs may refer to besides the points, bodies and axles of [`Refs`].
struct Elements<'a> {
    springs: Vec<String>,
    dampers: Vec<String>,
    bodies: &'a [Body],
    joints: &'a [Joint],
}

fn read_outputs(cx: &mut Cx, node: &Node, refs: &Refs, elements: &Elements) -> Vec<Output> {
    let mut out = Vec::new();
    let allowed: Vec<&str> = ["kind", "description"]
        .into_iter()
        .chain(crate::kinds::TARGET_KEYS.iter().copied())
        .collect();
    for (key, value) in cx.named(node, "outputs", "output") {
        let path = join("outputs", &key.name);
        let Some(f) = cx.mapping(value, &path, &allowed, &["kind"]) else {
            continue;
        };
        let Some(kind_node) = f.get("kind") else { continue };
        let Some(kind_text) = cx.string(kind_node, &join(&path, "kind")) else {
            continue;
        };
        let Some(quantity) = OutputQuantity::ALL.into_iter().find(|q| q.name() == kind_text) else {
            cx.unknown(
                kind_node.pos,
                &join(&path, "kind"),
                "output kind",
                &kind_text,
                &OutputQuantity::ALL.map(OutputQuantity::name),
            );
            continue;
        };
        let takes = quantity.keys();
        for o in crate::kinds::TARGET_KEYS.iter().filter(|k| !takes.contains(k)) {
            if let Some(n) = f.get(o) {
                let list: Vec<String> = takes.iter().map(|k| format!("`{k}`")).collect();
                cx.error(
                    n.pos,
                    &join(&path, o),
                    format!(
                        "{} {kind_text} output takes {}, not `{o}`",
                        article(&kind_text),
                        list.join(" or ")
                    ),
                    None,
                );
            }
        }
        let mut fx = OutputFields {
            cx,
            fields: &f,
            path,
            kind_text,
            refs,
            elements,
        };
        if let Some(kind) = crate::kinds::read_output(quantity, &mut fx) {
            out.push(Output {
                name: key.name.clone(),
                kind,
                pos: key.pos,
            });
        }
    }
    out
}

/// Which of the model's name lists an output target is looked up in.
enum Names<'n> {
    Joints(&'n [String]),
    Dampers,
    Springs,
    Axles,
}

/// "a" or "an" before a word (by its first letter).
fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// An output's fields while its kind's module resolves its targets: name lookups with the
/// loader's wording (unknown names with a did-you-mean hint; a rejected declaration not
/// reported again).
pub(crate) struct OutputFields<'c, 'a, 'm> {
    cx: &'c mut Cx<'a>,
    fields: &'c Map<'m>,
    path: String,
    kind_text: String,
    refs: &'c Refs<'c>,
    elements: &'c Elements<'c>,
}

impl OutputFields<'_, '_, '_> {
    /// The string value of a required target key, with its position.
    fn target(&mut self, key: &str) -> Option<(String, Pos)> {
        match self.fields.get(key) {
            Some(n) => self.cx.string(n, &join(&self.path, key)).map(|s| (s, n.pos)),
            None => {
                let msg = format!(
                    "{} {} output needs `{key}`",
                    article(&self.kind_text),
                    self.kind_text
                );
                self.cx.error(self.fields.pos, &self.path, msg, None);
                None
            }
        }
    }

    /// Whether the output gives `key`.
    pub(crate) fn has(&self, key: &str) -> bool {
        self.fields.get(key).is_some()
    }

    /// A point or a body (its CG).
    pub(crate) fn point(&mut self, key: &str) -> Option<PointRef> {
        let (name, pos) = self.target(key)?;
        let refs = self.refs;
        if let Some(i) = refs.points.iter().position(|p| p.name == name) {
            return Some(PointRef::Named(i));
        }
        if let Some(i) = refs.bodies.iter().position(|b| *b == name) {
            return Some(PointRef::BodyCg(i));
        }
        if self.cx.poisoned.contains(&name) {
            return None;
        }
        let candidates: Vec<&str> = refs
            .points
            .iter()
            .map(|p| p.name.as_str())
            .chain(refs.bodies.iter().map(String::as_str))
            .collect();
        let hint = did_you_mean(&name, candidates.iter().copied()).map(|s| format!("did you mean '{s}'?"));
        self.cx.error(
            pos,
            &join(&self.path, key),
            format!("unknown point '{name}'"),
            hint.or(Some("name a point under `points:` or a body (its CG)".into())),
        );
        None
    }

    /// An error at the output's `key` (or at the output when it lacks the key).
    pub(crate) fn error(&mut self, key: &str, message: &str, hint: &str) {
        let (pos, path) = match self.fields.get(key) {
            Some(n) => (n.pos, join(&self.path, key)),
            None => (self.fields.pos, self.path.clone()),
        };
        self.cx.error(pos, &path, message, Some(hint.to_string()));
    }

    /// One of a fixed set of words at a required key.
    pub(crate) fn choose<T: Copy>(&mut self, key: &str, what: &str, choices: &[(&str, T)]) -> Option<T> {
        match self.fields.get(key) {
            Some(n) => self.cx.choose(n, &join(&self.path, key), what, choices),
            None => {
                let msg = format!(
                    "{} {} output needs `{key}`",
                    article(&self.kind_text),
                    self.kind_text
                );
                let hint = choices.iter().map(|c| c.0).collect::<Vec<_>>().join(" or ");
                self.cx
                    .error(self.fields.pos, &self.path, msg, Some(format!("`{key}`: {hint}")));
                None
            }
        }
    }

    /// A body.
    pub(crate) fn body(&mut self, key: &str) -> Option<usize> {
        let node = match self.fields.get(key) {
            Some(n) => n,
            None => {
                self.target(key)?;
                return None;
            }
        };
        resolve_body(self.cx, node, &join(&self.path, key), self.refs.bodies)
    }

    /// Whether body `b` has the motion.
    pub(crate) fn body_has(&self, b: usize, m: Motion) -> bool {
        self.elements.bodies.get(b).is_some_and(|b| b.has(m))
    }

    /// A joint.
    pub(crate) fn joint(&mut self, key: &str) -> Option<usize> {
        let names: Vec<String> = self.elements.joints.iter().map(|j| j.name.clone()).collect();
        self.named(key, Names::Joints(&names))
    }

    /// The joint at index `j` (from [`OutputFields::joint`]).
    pub(crate) fn joint_data(&self, j: usize) -> &Joint {
        &self.elements.joints[j]
    }

    /// A damper (axle suspension dampers are named after their axle).
    pub(crate) fn damper(&mut self, key: &str) -> Option<usize> {
        self.named(key, Names::Dampers)
    }

    /// A spring (axle suspension springs are named after their axle).
    pub(crate) fn spring(&mut self, key: &str) -> Option<usize> {
        self.named(key, Names::Springs)
    }

    /// An axle.
    pub(crate) fn axle(&mut self, key: &str) -> Option<usize> {
        self.named(key, Names::Axles)
    }

    /// A tire contact by name: its index among every contact.
    pub(crate) fn contact(&mut self, key: &str) -> Option<usize> {
        let (name, pos) = self.target(key)?;
        if let Some(j) = self.refs.contacts.iter().position(|(_, c)| *c == name) {
            return Some(j);
        }
        let names = self.refs.contacts.iter().map(|(_, c)| c.as_str());
        let hint = did_you_mean(&name, names)
            .map(|s| format!("did you mean '{s}'?"))
            .or(Some(
                "a beam axle's contacts are `<axle>_left` and `<axle>_right` unless named".into(),
            ));
        self.cx.error(
            pos,
            &join(&self.path, key),
            format!("unknown contact '{name}'"),
            hint,
        );
        None
    }

    /// The one contact of single-wheel axle `a`; a beam axle has two, so the output must name one.
    pub(crate) fn single_contact(&mut self, a: usize) -> Option<usize> {
        let wheels: Vec<(usize, &String)> = (self.refs.contacts.iter().enumerate())
            .filter(|(_, (axle, _))| *axle == a)
            .map(|(j, (_, c))| (j, c))
            .collect();
        match wheels.as_slice() {
            [(j, _)] => Some(*j),
            _ => {
                let names: Vec<String> = wheels.iter().map(|(_, c)| format!("`contact: {c}`")).collect();
                self.error(
                    "axle",
                    "this is a beam axle with a tire at each wheel: name the wheel",
                    &format!("write {} instead of `axle`", names.join(" or ")),
                );
                None
            }
        }
    }

    /// A name from one of the model's lists at a required key: its index, or an error with a
    /// did-you-mean hint (none for a declaration that was itself rejected).
    fn named(&mut self, key: &str, list: Names) -> Option<usize> {
        let (name, pos) = self.target(key)?;
        let (what, names, poisoned, fallback): (&str, &[String], Option<&HashSet<String>>, Option<&str>) =
            match list {
                Names::Joints(names) => ("joint", names, None, None),
                Names::Dampers => (
                    "damper",
                    &self.elements.dampers,
                    None,
                    Some("axle suspension dampers are named after their axle"),
                ),
                Names::Springs => (
                    "spring",
                    &self.elements.springs,
                    Some(&self.cx.poisoned_springs),
                    Some("axle suspension springs are named after their axle"),
                ),
                Names::Axles => ("axle", &self.refs.axles, Some(&self.cx.poisoned), None),
            };
        if let Some(i) = names.iter().position(|s| *s == name) {
            return Some(i);
        }
        if poisoned.is_some_and(|p| p.contains(&name)) {
            return None;
        }
        let hint = did_you_mean(&name, names.iter().map(String::as_str))
            .map(|s| format!("did you mean '{s}'?"))
            .or(fallback.map(str::to_string));
        self.cx.error(
            pos,
            &join(&self.path, key),
            format!("unknown {what} '{name}'"),
            hint,
        );
        None
    }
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

/// Masses, inertias, stiffnesses and damping must be positive at the default values, and a
/// body's pitch–roll inertia tensor positive definite: the first step of the one validation
/// ([`crate::validate::fields`]), run here so that these problems come with the file's others.
fn check_positive(cx: &mut Cx, model: &Model) {
    cx.extend(crate::validate::fields(
        model,
        &model.default_parameters(),
        &crate::validate::file_values,
    ));
    let values = model.default_parameters();
    // A bar between two wheels divides by their lateral distance (identical expressions are
    // refused where the bar is read).
    for bar in &model.anti_roll_bars {
        let crate::kinds::BarLinks::Wheels([a, b]) = bar.links else {
            continue;
        };
        let y = |i: usize| model.axles[i].y.expr.eval(&|s| values.lookup(s)).ok();
        if let (Some(ya), Some(yb)) = (y(a), y(b))
            && ya == yb
        {
            cx.error(
                bar.pos,
                &format!("anti_roll_bars.{}", bar.name),
                format!(
                    "wheels '{}' and '{}' are both at y = {ya} m at the file's values, so they have no relative roll",
                    model.axles[a].name, model.axles[b].name
                ),
                Some("a bar joins a left and a right wheel (`y:` of opposite sides)".into()),
            );
        }
    }
}
