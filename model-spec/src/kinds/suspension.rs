//! Springs and dampers: two-terminal elements with a vertical line of action between two
//! anchors (a body point at any `(x, y)`, an axle or a point on a beam axle, the ground),
//! declared under `springs:` and `dampers:` or as an axle's `suspension:` (then named after
//! the axle, from the parent body at the axle's station to the axle; a beam axle's are a pair,
//! `<axle>_left` and `<axle>_right`, at ± half the spring track).
//!
//! Deflection `Δ = z_from − z_to` (extension positive): a spring adds `½ k Δ²` to V, a damper
//! `½ c Δ̇²` to D.

use super::{DeriveCx, OutputKind, OutputQuantity};
use crate::derive::kinematics::Lin;
use crate::derive::{EnergyTerms, OutputMap};
use crate::reader::join;
use crate::spec::Field;
use crate::spec::load::{Cx, OutputFields, Params, Refs, field, required_field, resolve_body};
use crate::suggest::did_you_mean;
use crate::symbolic::Expr;
use crate::units::Dimension;
use crate::yaml::{Key, Node, Value};

/// One end of a spring or damper.
#[derive(Debug, Clone, PartialEq)]
pub enum Anchor {
    /// A point on a body at station `x`, lateral position `y` (vehicle frame).
    Body {
        /// Body index.
        body: usize,
        /// Station.
        x: Field,
        /// Lateral position (left positive).
        y: Field,
    },
    /// An axle's mass centre.
    Axle(usize),
    /// A point of a beam axle at lateral position `y` (vehicle frame).
    AxlePoint {
        /// Axle index.
        axle: usize,
        /// Lateral position (left positive).
        y: Field,
    },
    /// The ground (fixed).
    Ground,
}

/// A spring or damper with a vertical line of action.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Name.
    pub name: String,
    /// Upper end (deflection is `z_from − z_to`).
    pub from: Anchor,
    /// Lower end.
    pub to: Anchor,
    /// Stiffness (N/m) for springs, damping (N·s/m) for dampers: the linear model's (for a
    /// nonlinear damper, its [`DamperLaw`]'s linear equivalent).
    pub coefficient: Field,
    /// A damper's force law (always [`DamperLaw::Linear`] for a spring).
    pub law: DamperLaw,
    /// A spring's bump stop (in compression).
    pub bump_stop: Option<Stop>,
    /// A spring's rebound stop (in extension).
    pub rebound_stop: Option<Stop>,
    /// Where declared.
    pub pos: crate::yaml::Pos,
}

/// A damper's force `f(Δ̇)` (tension positive, `Δ̇` the extension rate, so rebound is
/// `Δ̇ > 0` and bound `Δ̇ < 0`).
#[derive(Debug, Clone, PartialEq)]
pub enum DamperLaw {
    /// `f = c Δ̇`.
    Linear,
    /// `damping: {bound: c_b, rebound: c_r}`: `f = c_b Δ̇` in bound, `c_r Δ̇` in rebound. The
    /// linear model's coefficient is their mean, the first-harmonic describing function of the
    /// law (exact at every amplitude of a sinusoidal stroke).
    BoundRebound {
        /// Bound (compression) coefficient.
        bound: Box<Field>,
        /// Rebound (extension) coefficient.
        rebound: Box<Field>,
    },
    /// `damping: {table: [[Δ̇, f], ...]}`: through the rows, one of them `[0, 0]`, with at
    /// least one row on each side; continued beyond the ends along the end segments. The
    /// linear model's coefficient is the mean of the two slopes at the origin (the
    /// small-stroke describing function).
    Table {
        /// The rows `(Δ̇, f)`.
        rows: Vec<[Field; 2]>,
        /// The index of the `[0, 0]` row.
        origin: usize,
    },
}

/// A travel stop: `stiffness` once the deflection from the static position passes `gap`.
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    /// Travel from the static position to contact, m (positive).
    pub gap: Field,
    /// Stiffness in contact, N/m.
    pub stiffness: Field,
}

/// A spring or a damper, by index into [`crate::spec::Model::springs`] or
/// [`crate::spec::Model::dampers`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Link {
    /// A spring.
    Spring(usize),
    /// A damper.
    Damper(usize),
}

/// Which section an element list is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Section {
    Springs,
    Dampers,
}

impl Section {
    fn key(self) -> &'static str {
        match self {
            Section::Springs => "springs",
            Section::Dampers => "dampers",
        }
    }
    fn what(self) -> &'static str {
        match self {
            Section::Springs => "spring",
            Section::Dampers => "damper",
        }
    }
    fn coefficient(self) -> (&'static str, Dimension) {
        match self {
            Section::Springs => ("stiffness", Dimension::STIFFNESS),
            Section::Dampers => ("damping", Dimension::DAMPING),
        }
    }
}

/// An axle's `suspension: {stiffness?, damping?, track?}`: a spring and a damper named after
/// the axle, from the parent body at the axle's station (and lateral position) to the axle
/// (`index`); for a beam axle (`beam`: its wheel track) a pair at ± half the spring `track`
/// (default the wheel track), `<axle>_left` and `<axle>_right`, each with the given
/// coefficients.
#[allow(clippy::too_many_arguments)]
pub(crate) fn read_axle_suspension(
    cx: &mut Cx,
    node: &Node,
    key: &Key,
    path: &str,
    params: &Params,
    body: Option<usize>,
    x: Option<&Field>,
    y: Option<&Field>,
    beam: Option<Option<&Field>>,
    index: usize,
    springs: &mut Vec<Element>,
    dampers: &mut Vec<Element>,
) {
    let names: Vec<String> = match beam {
        Some(_) => vec![format!("{}_left", key.name), format!("{}_right", key.name)],
        None => vec![key.name.clone()],
    };
    for n in &names {
        cx.poisoned_springs.insert(n.clone());
    }
    let spath = join(path, "suspension");
    let Some(sf) = cx.mapping(
        node,
        &spath,
        &["stiffness", "damping", "track", "bump_stop", "rebound_stop"],
        &[],
    ) else {
        return;
    };
    let stops = read_stops(cx, &sf, &spath, params);
    if stops.iter().any(Option::is_some) && !sf.has("stiffness") {
        cx.error(
            key.pos,
            &spath,
            "a travel stop needs the suspension's spring",
            Some("give `stiffness`".into()),
        );
    }
    let spring_track = match (sf.get("track"), beam) {
        (Some(n), Some(_)) => field(cx, n, &join(&spath, "track"), Dimension::LENGTH, params).map(Some),
        (Some(n), None) => {
            cx.error(
                n.pos,
                &join(&spath, "track"),
                "a single-wheel axle has one spring: `track` is for a beam axle's pair",
                Some(
                    "make the axle a beam axle (`track` and `roll_inertia` on the axle), or remove this"
                        .into(),
                ),
            );
            None
        }
        (None, Some(t)) => Some(t.cloned()),
        (None, None) => Some(None),
    };
    let (Some(body), Some(x), Some(y), Some(spring_track)) = (body, x, y, spring_track) else {
        return;
    };
    // The lateral positions of the pair (or of the one element).
    let sides: Vec<Expr> = match (beam, &spring_track) {
        (Some(_), Some(t)) => {
            let half = &t.expr * &half();
            vec![&y.expr + &half, &y.expr - &half]
        }
        _ => vec![y.expr.clone()],
    };
    for (section, out) in [
        (Section::Springs, &mut *springs),
        (Section::Dampers, &mut *dampers),
    ] {
        let (k, dim) = section.coefficient();
        let read = match section {
            Section::Springs => sf
                .get(k)
                .and_then(|n| field(cx, n, &join(&spath, k), dim, params))
                .map(|c| (c, DamperLaw::Linear)),
            Section::Dampers => sf
                .get(k)
                .and_then(|n| read_damping(cx, n, &join(&spath, k), params)),
        };
        if let Some((c, law)) = read {
            for (name, side) in names.iter().zip(&sides) {
                let [bump_stop, rebound_stop] = match section {
                    Section::Springs => {
                        cx.poisoned_springs.remove(name);
                        stops.clone()
                    }
                    Section::Dampers => [None, None],
                };
                let at = Field {
                    expr: side.clone(),
                    text: side.to_text(),
                    pos: y.pos,
                    path: y.path.clone(),
                };
                let to = if beam.is_some() {
                    Anchor::AxlePoint {
                        axle: index,
                        y: at.clone(),
                    }
                } else {
                    Anchor::Axle(index)
                };
                out.push(Element {
                    name: name.clone(),
                    from: Anchor::Body {
                        body,
                        x: x.clone(),
                        y: at,
                    },
                    to,
                    coefficient: c.clone(),
                    law: law.clone(),
                    bump_stop,
                    rebound_stop,
                    pos: key.pos,
                });
            }
        }
    }
}

/// A spring's `bump_stop:` and `rebound_stop:`, each `{gap, stiffness}`.
fn read_stops(cx: &mut Cx, f: &crate::reader::Map, path: &str, params: &Params) -> [Option<Stop>; 2] {
    ["bump_stop", "rebound_stop"].map(|key| {
        let node = f.get(key)?;
        let spath = join(path, key);
        let sf = cx.mapping(node, &spath, &["gap", "stiffness"], &["gap", "stiffness"])?;
        let gap = required_field(cx, &sf, "gap", &spath, Dimension::LENGTH, params);
        let stiffness = required_field(cx, &sf, "stiffness", &spath, Dimension::STIFFNESS, params);
        Some(Stop {
            gap: gap?,
            stiffness: stiffness?,
        })
    })
}

/// A damper's `damping:`: an expression (linear), `{bound, rebound}`, or `{table}`; with the
/// linear model's coefficient.
fn read_damping(cx: &mut Cx, node: &Node, path: &str, params: &Params) -> Option<(Field, DamperLaw)> {
    if !matches!(node.value, Value::Map(_)) {
        return field(cx, node, path, Dimension::DAMPING, params).map(|c| (c, DamperLaw::Linear));
    }
    let f = cx.mapping(node, path, &["bound", "rebound", "table"], &[])?;
    let derived = |expr: Expr, text: &str| Field {
        expr,
        text: text.to_string(),
        pos: node.pos,
        path: path.to_string(),
    };
    match (f.get("table"), f.has("bound") || f.has("rebound")) {
        (Some(_), true) => {
            cx.error(
                node.pos,
                path,
                "give `bound` and `rebound`, or a `table`, not both",
                Some("keep the one you mean".into()),
            );
            None
        }
        (None, false) => {
            cx.error(
                node.pos,
                path,
                "an asymmetric damper needs `bound` and `rebound`, or a `table`",
                Some("or write the linear coefficient as an expression: `damping: c_s`".into()),
            );
            None
        }
        (None, true) => {
            let bound = required_field(cx, &f, "bound", path, Dimension::DAMPING, params);
            let rebound = required_field(cx, &f, "rebound", path, Dimension::DAMPING, params);
            for key in ["bound", "rebound"] {
                if !f.has(key) {
                    cx.error(
                        node.pos,
                        path,
                        format!("missing `{key}`"),
                        Some("an asymmetric damper gives both `bound` and `rebound`".into()),
                    );
                }
            }
            let (bound, rebound) = (bound?, rebound?);
            let mean = &(&bound.expr + &rebound.expr) * &half();
            Some((
                derived(mean, "(bound + rebound)/2"),
                DamperLaw::BoundRebound {
                    bound: Box::new(bound),
                    rebound: Box::new(rebound),
                },
            ))
        }
        (Some(table), false) => {
            let tpath = join(path, "table");
            let items = cx.list(table, &tpath, "[velocity, force] rows")?;
            let max = ridegen_law_points();
            if items.len() > max {
                cx.error(
                    table.pos,
                    &tpath,
                    format!("a damper table has at most {max} rows, found {}", items.len()),
                    None,
                );
                return None;
            }
            let mut rows = Vec::new();
            let mut ok = true;
            for (i, item) in items.iter().enumerate() {
                let rpath = format!("{tpath}[{i}]");
                let Some(pair) = cx.seq(item, &rpath, "[velocity, force]") else {
                    ok = false;
                    continue;
                };
                if pair.len() != 2 {
                    cx.error(
                        item.pos,
                        &rpath,
                        format!(
                            "a table row is [velocity, force], found {} value{}",
                            pair.len(),
                            if pair.len() == 1 { "" } else { "s" }
                        ),
                        None,
                    );
                    ok = false;
                    continue;
                }
                let v = field(cx, &pair[0], &format!("{rpath}[0]"), Dimension::VELOCITY, params);
                let force = field(cx, &pair[1], &format!("{rpath}[1]"), Dimension::FORCE, params);
                match (v, force) {
                    (Some(v), Some(force)) => rows.push([v, force]),
                    _ => ok = false,
                }
            }
            if !ok {
                return None;
            }
            let origin = rows
                .iter()
                .position(|[v, f]| v.expr.is_zero() && f.expr.is_zero());
            let Some(origin) = origin.filter(|&o| o > 0 && o + 1 < rows.len()) else {
                cx.error(
                    table.pos,
                    &tpath,
                    "a damper table passes through [0, 0] with rows in bound (below) and rebound (above) it",
                    Some("write the row [0, 0] between the negative and the positive velocities".into()),
                );
                return None;
            };
            let slope = |i: usize| rows[i][1].expr.div(&rows[i][0].expr).ok();
            let (Some(lo), Some(hi)) = (slope(origin - 1), slope(origin + 1)) else {
                cx.error(table.pos, &tpath, "a table velocity beside [0, 0] is zero", None);
                return None;
            };
            let mean = &(&lo + &hi) * &half();
            Some((
                derived(mean, "the table's mean slope at the origin"),
                DamperLaw::Table { rows, origin },
            ))
        }
    }
}

fn half() -> Expr {
    Expr::ratio(1, 2).expect("1/2 is a ratio")
}

/// `ridegen_runtime::nonlinear::MAX_LAW_POINTS` (model-spec does not depend on the runtime).
const fn ridegen_law_points() -> usize {
    16
}

/// The `springs:` or `dampers:` section, appended to `out` (which holds the axles' suspension
/// elements of the same section already).
pub(crate) fn read_section(
    cx: &mut Cx,
    node: &Node,
    section: Section,
    params: &Params,
    refs: &Refs,
    out: &mut Vec<Element>,
) {
    let (coefficient_key, dim) = section.coefficient();
    for (key, value) in cx.named(node, section.key(), section.what()) {
        let path = join(section.key(), &key.name);
        if section == Section::Springs {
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
        let keys: &[&str] = match section {
            Section::Springs => &[
                "from",
                "to",
                coefficient_key,
                "description",
                "bump_stop",
                "rebound_stop",
            ],
            Section::Dampers => &["from", "to", coefficient_key, "description"],
        };
        let Some(f) = cx.mapping(value, &path, keys, &["from", "to", coefficient_key]) else {
            continue;
        };
        let from = f
            .get("from")
            .and_then(|n| read_anchor(cx, n, &join(&path, "from"), params, refs));
        let to = f
            .get("to")
            .and_then(|n| read_anchor(cx, n, &join(&path, "to"), params, refs));
        let coefficient = match section {
            Section::Springs => {
                required_field(cx, &f, coefficient_key, &path, dim, params).map(|c| (c, DamperLaw::Linear))
            }
            Section::Dampers => f
                .get(coefficient_key)
                .and_then(|n| read_damping(cx, n, &join(&path, coefficient_key), params)),
        };
        let [bump_stop, rebound_stop] = match section {
            Section::Springs => read_stops(cx, &f, &path, params),
            Section::Dampers => [None, None],
        };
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
        if let (Some(from), Some(to), Some((coefficient, law))) = (from, to, coefficient) {
            if section == Section::Springs {
                cx.poisoned_springs.remove(&key.name);
            }
            out.push(Element {
                name: key.name.clone(),
                from,
                to,
                coefficient,
                law,
                bump_stop,
                rebound_stop,
                pos: key.pos,
            });
        }
    }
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
                    y: p.y.clone(),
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
        Value::Map(entries) => {
            // A body end needs `body` and `x` (as before); an axle end needs only `axle`.
            let on_axle = entries.iter().any(|(k, _)| k.name == "axle");
            let required: &[&str] = if on_axle { &[] } else { &["body", "x"] };
            let f = cx.mapping(node, path, &["body", "axle", "x", "y"], required)?;
            let y = match f.get("y") {
                None => Some(Field::implicit(Expr::zero())),
                Some(n) => field(cx, n, &join(path, "y"), Dimension::LENGTH, params),
            };
            match (f.get("body"), f.get("axle")) {
                (Some(b), None) => {
                    let body = resolve_body(cx, b, &join(path, "body"), refs.bodies);
                    let x = required_field(cx, &f, "x", path, Dimension::LENGTH, params);
                    Some(Anchor::Body {
                        body: body?,
                        x: x?,
                        y: y?,
                    })
                }
                (None, Some(a)) => {
                    let apath = join(path, "axle");
                    if let Some(n) = f.get("x") {
                        cx.error(
                            n.pos,
                            &join(path, "x"),
                            "an axle end is at the axle's station: it takes `y`, not `x`",
                            Some("remove `x`".into()),
                        );
                    }
                    let name = cx.string(a, &apath)?;
                    let Some(i) = refs.axles.iter().position(|n| *n == name) else {
                        if !cx.poisoned.contains(&name) {
                            let hint = did_you_mean(&name, refs.axles.iter().map(String::as_str))
                                .map(|s| format!("did you mean '{s}'?"));
                            cx.error(a.pos, &apath, format!("unknown axle '{name}'"), hint);
                        }
                        return None;
                    };
                    let y = y?;
                    match (refs.beams.get(i).copied().unwrap_or(false), f.get("y")) {
                        (true, Some(_)) => Some(Anchor::AxlePoint { axle: i, y }),
                        (false, Some(n)) => {
                            cx.error(
                                n.pos,
                                &join(path, "y"),
                                format!(
                                    "axle '{name}' does not roll, so a point on it moves with its centre"
                                ),
                                Some(format!("name the axle alone (`{name}`), or make it a beam axle")),
                            );
                            None
                        }
                        (_, None) => Some(Anchor::Axle(i)),
                    }
                }
                (Some(_), Some(n)) => {
                    cx.error(
                        n.pos,
                        &join(path, "axle"),
                        "an end is on a body or on an axle, not both",
                        Some("keep `body` (with `x`, `y`) or `axle` (with `y`)".into()),
                    );
                    None
                }
                // `body` is missing: reported as a required key.
                (None, None) => None,
            }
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

/// The deflection `z_from − z_to` in the full coordinates.
pub(crate) fn deflection(cx: &DeriveCx, e: &Element) -> Lin {
    cx.kin.anchor(&e.from).sub(&cx.kin.anchor(&e.to))
}

/// `½ k Δ²` in V for every spring, `½ c Δ̇²` in D for every damper.
pub(crate) fn add_energies(cx: &DeriveCx, e: &mut EnergyTerms) {
    for s in &cx.model.springs {
        e.potential
            .add(&s.coefficient.expr, cx.direction(&deflection(cx, s)));
    }
    for d in &cx.model.dampers {
        e.dissipation
            .add(&d.coefficient.expr, cx.direction(&deflection(cx, d)));
    }
}

/// `suspension_deflection`: `spring: NAME`; `suspension_velocity`: `spring: NAME` or
/// `damper: NAME`.
pub(crate) fn read_output(q: OutputQuantity, fx: &mut OutputFields) -> Option<OutputKind> {
    match q {
        OutputQuantity::SuspensionDeflection => fx.spring("spring").map(OutputKind::SuspensionDeflection),
        OutputQuantity::SuspensionVelocity => match (fx.has("spring"), fx.has("damper")) {
            (true, true) => {
                fx.error(
                    "damper",
                    "give `spring` or `damper`, not both",
                    "keep the one you mean",
                );
                None
            }
            (false, true) => fx
                .damper("damper")
                .map(|d| OutputKind::SuspensionVelocity(Link::Damper(d))),
            _ => fx
                .spring("spring")
                .map(|s| OutputKind::SuspensionVelocity(Link::Spring(s))),
        },
        _ => None,
    }
}

/// The deflection (q) or deflection-rate (q̇) row.
pub(crate) fn output_map(cx: &DeriveCx, kind: &OutputKind, map: &mut OutputMap) {
    let m = cx.model;
    match kind {
        OutputKind::SuspensionDeflection(s) => {
            map.displacement = (cx.reduce)(&deflection(cx, &m.springs[*s]))
        }
        OutputKind::SuspensionVelocity(link) => {
            let e = match link {
                Link::Spring(s) => &m.springs[*s],
                Link::Damper(d) => &m.dampers[*d],
            };
            map.velocity = (cx.reduce)(&deflection(cx, e));
        }
        _ => {}
    }
}

/// Asymmetric and tabulated dampers, and springs' travel stops, as corrections of the linear
/// model (the table of `ridegen_runtime::nonlinear`): a damper reads its deflection rate `Δ̇`
/// and adds `λ = f(Δ̇) − c_lin Δ̇` as a tension; a stop reads the deflection `Δ` and adds its
/// contact force beyond the gap. Both act along `−Δ` (a tension pulls the ends together).
pub(crate) fn nonlinear_elements(cx: &DeriveCx, out: &mut Vec<crate::derive::NonlinearElement>) {
    use crate::derive::{NonlinearElement, NonlinearKind};
    let m = cx.model;
    let element = |e: &Element, kind: NonlinearKind, path: String, gains: (Expr, Expr)| {
        let reading = (cx.reduce)(&deflection(cx, e));
        NonlinearElement {
            name: e.name.clone(),
            kind,
            force: reading.iter().map(Expr::neg).collect(),
            reading,
            gain_x: gains.0,
            gain_v: gains.1,
            input: None,
            points: Vec::new(),
            below: Expr::zero(),
            above: Expr::zero(),
            state_above: true,
            threshold: Expr::zero(),
            pos: e.pos,
            path,
        }
    };
    for (i, d) in m.dampers.iter().enumerate() {
        let c = &d.coefficient.expr;
        let rate = (Expr::zero(), Expr::one());
        let mut el = element(d, NonlinearKind::Damper(i), d.coefficient.path.clone(), rate);
        match &d.law {
            DamperLaw::Linear => continue,
            DamperLaw::BoundRebound { bound, rebound } => {
                el.points = vec![[Expr::zero(), Expr::zero()]];
                el.below = &bound.expr - c;
                el.above = &rebound.expr - c;
            }
            DamperLaw::Table { rows, .. } => {
                el.points = rows
                    .iter()
                    .map(|[v, f]| [v.expr.clone(), &f.expr - &(c * &v.expr)])
                    .collect();
                let slope = |a: &[Field; 2], b: &[Field; 2]| {
                    (&b[1].expr - &a[1].expr)
                        .div(&(&b[0].expr - &a[0].expr))
                        .unwrap_or_else(|_| Expr::zero())
                };
                let n = rows.len();
                el.below = &slope(&rows[0], &rows[1]) - c;
                el.above = &slope(&rows[n - 2], &rows[n - 1]) - c;
            }
        }
        out.push(el);
    }
    for (i, s) in m.springs.iter().enumerate() {
        let travel = (Expr::one(), Expr::zero());
        if let Some(stop) = &s.bump_stop {
            let mut el = element(
                s,
                NonlinearKind::BumpStop(i),
                stop.gap.path.clone(),
                travel.clone(),
            );
            let at = stop.gap.expr.neg();
            el.points = vec![[at.clone(), Expr::zero()]];
            el.below = stop.stiffness.expr.clone();
            el.state_above = false;
            el.threshold = at;
            out.push(el);
        }
        if let Some(stop) = &s.rebound_stop {
            let mut el = element(s, NonlinearKind::ReboundStop(i), stop.gap.path.clone(), travel);
            el.points = vec![[stop.gap.expr.clone(), Expr::zero()]];
            el.above = stop.stiffness.expr.clone();
            el.threshold = stop.gap.expr.clone();
            out.push(el);
        }
    }
}
