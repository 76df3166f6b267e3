//! Anti-roll bars: a torsional stiffness between a body's roll and a beam axle's roll, or the
//! relative roll of two independent wheels.
//!
//! A U-shaped bar is held in bearings on the body; its arms, of length `L`, reach the axle
//! through drop links `s` apart laterally. When the axle rolls by `φ_a` relative to the body's
//! `φ_b`, the link ends move by `± (s/2)(φ_a − φ_b)`, so each arm turns by `(s/2)(φ_a − φ_b)/L`
//! in opposite senses and the bar twists by `(s/L)(φ_a − φ_b)`: a bar of torsional stiffness
//! `k_θ` stores `½ k_θ (s/L)² (φ_b − φ_a)²` — a roll stiffness `k_φ = k_θ (s/L)²` (Gillespie,
//! *Fundamentals of Vehicle Dynamics*, SAE 1992, ch. 8; Milliken & Milliken, *Race Car Vehicle
//! Dynamics*, SAE 1995, ch. 17). A bar is given by that roll stiffness directly
//! (`roll_stiffness`), or by `torsional_stiffness`, `arm` and `link_spacing`.
//!
//! **Between independent wheels** (`wheels: [a, b]`, two single-wheel axles of the body) the
//! bar resists the wheels' relative roll: with each wheel's travel relative to the body above
//! it, `u_w = z_w − z_body(x_w, y_w)`, the pair's roll relative to the body is
//! `ψ = (u_a − u_b)/(y_a − y_b)` — for a beam axle exactly `φ_a − φ_b` — and the bar stores
//! `½ k_φ ψ²`. Its torque `k_φ ψ` acts on the wheels as the force pair `∓ k_φ ψ/(y_a − y_b)`
//! (and the opposite on the body). The links are taken to move with the wheels' relative roll,
//! `± (s/2) ψ`, so the geometry gives the same `k_φ = k_θ (s/L)²`.

use crate::derive::EnergyTerms;
use crate::reader::join;
use crate::spec::load::{Cx, Params, Refs, field, resolve_body};
use crate::spec::{Axle, Body, CoordinateId, Field, Motion};
use crate::suggest::did_you_mean;
use crate::symbolic::Expr;
use crate::units::Dimension;
use crate::yaml::{Node, Pos, Value};

use super::DeriveCx;

/// What an anti-roll bar's links reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BarLinks {
    /// A beam axle (index): the bar resists its roll relative to the body's.
    Axle(usize),
    /// Two independent (single-wheel) axles (indices, as written): the bar resists their
    /// relative roll `(u_a − u_b)/(y_a − y_b)` (each wheel's travel relative to the body).
    Wheels([usize; 2]),
}

/// An anti-roll bar between a body and a beam axle, or two independent wheels.
#[derive(Debug, Clone, PartialEq)]
pub struct AntiRollBar {
    /// Name.
    pub name: String,
    /// The body (index) that holds the bar's bearings.
    pub body: usize,
    /// The beam axle or the two wheels its links reach.
    pub links: BarLinks,
    /// Its roll stiffness `k_φ`, N·m/rad: as given, or `k_θ (s/L)²`.
    pub stiffness: Field,
    /// Where declared.
    pub pos: Pos,
}

/// N·m/rad = kg·m²·s⁻².
const ROLL_STIFFNESS: Dimension = Dimension::new(1, 2, -2);

/// The `anti_roll_bars:` section.
pub(crate) fn read_section(
    cx: &mut Cx,
    node: &Node,
    params: &Params,
    refs: &Refs,
    bodies: &[Body],
    axles: &[Axle],
) -> Vec<AntiRollBar> {
    let mut out = Vec::new();
    for (key, value) in cx.named(node, "anti_roll_bars", "anti-roll bar") {
        let path = join("anti_roll_bars", &key.name);
        let Some(f) = cx.mapping(
            value,
            &path,
            &[
                "body",
                "axle",
                "wheels",
                "roll_stiffness",
                "torsional_stiffness",
                "arm",
                "link_spacing",
                "description",
            ],
            &["body"],
        ) else {
            continue;
        };
        let body = f
            .get("body")
            .and_then(|n| resolve_body(cx, n, &join(&path, "body"), refs.bodies));
        if let Some(b) = body
            && !bodies[b].has(Motion::Roll)
        {
            let pos = f.get("body").map_or(f.pos, |n| n.pos);
            cx.error(
                pos,
                &join(&path, "body"),
                format!(
                    "body '{}' does not roll, so an anti-roll bar on it only adds roll stiffness to the axle",
                    bodies[b].name
                ),
                Some("add roll to the body's motions (with `roll_inertia`)".into()),
            );
        }
        let axle_name = |cx: &mut Cx, n: &Node, apath: &str| -> Option<usize> {
            let name = cx.string(n, apath)?;
            match refs.axles.iter().position(|a| *a == name) {
                Some(i) => Some(i),
                None if cx.poisoned.contains(&name) => None,
                None => {
                    let hint = did_you_mean(&name, refs.axles.iter().map(String::as_str))
                        .map(|s| format!("did you mean '{s}'?"));
                    cx.error(n.pos, apath, format!("unknown axle '{name}'"), hint);
                    None
                }
            }
        };
        let links = match (f.get("axle"), f.get("wheels")) {
            (Some(_), Some(w)) => {
                cx.error(
                    w.pos,
                    &join(&path, "wheels"),
                    "give `axle` (a beam axle) or `wheels` (two independent wheels), not both",
                    Some("keep the one the bar's links reach".into()),
                );
                None
            }
            (None, None) => {
                cx.error(
                    f.pos,
                    &path,
                    format!("anti-roll bar '{}' reaches no axle", key.name),
                    Some(
                        "give `axle: NAME` (a beam axle) or `wheels: [LEFT, RIGHT]` (two independent wheels)"
                            .into(),
                    ),
                );
                None
            }
            (Some(n), None) => {
                let apath = join(&path, "axle");
                axle_name(cx, n, &apath).and_then(|i| {
                    if axles[i].rolls() {
                        Some(BarLinks::Axle(i))
                    } else {
                        cx.error(
                            n.pos,
                            &apath,
                            format!(
                                "axle '{}' is not a beam axle, so it has no roll for a bar to resist",
                                axles[i].name
                            ),
                            Some(
                                "give the axle `track` and `roll_inertia`, or join two independent wheels with `wheels: [LEFT, RIGHT]`"
                                    .into(),
                            ),
                        );
                        None
                    }
                })
            }
            (None, Some(n)) => read_wheels(cx, n, &join(&path, "wheels"), &axle_name, body, bodies, axles),
        };
        let geometry = ["torsional_stiffness", "arm", "link_spacing"];
        let given: Vec<&str> = geometry.iter().copied().filter(|k| f.get(k).is_some()).collect();
        let stiffness = match (f.get("roll_stiffness"), given.is_empty()) {
            (Some(n), true) => field(cx, n, &join(&path, "roll_stiffness"), ROLL_STIFFNESS, params),
            (Some(_), false) => {
                let n = f.get(given[0]).map_or(f.pos, |n| n.pos);
                cx.error(
                    n,
                    &join(&path, given[0]),
                    "give `roll_stiffness`, or the bar's `torsional_stiffness`, `arm` and `link_spacing`, not both",
                    Some("keep one description of the bar".into()),
                );
                None
            }
            (None, true) => {
                cx.error(
                    f.pos,
                    &path,
                    format!("anti-roll bar '{}' has no stiffness", key.name),
                    Some(
                        "give `roll_stiffness` (N*m/rad), or `torsional_stiffness` (N*m/rad), `arm` and `link_spacing` (m)"
                            .into(),
                    ),
                );
                None
            }
            (None, false) => {
                for k in geometry.iter().filter(|k| f.get(k).is_none()) {
                    cx.error(
                        f.pos,
                        &path,
                        format!(
                            "anti-roll bar '{}' needs `{k}` with {}",
                            key.name,
                            given.join(", ")
                        ),
                        Some(
                            "the bar's roll stiffness is torsional_stiffness · (link_spacing / arm)²".into(),
                        ),
                    );
                }
                let kt = f
                    .get("torsional_stiffness")
                    .and_then(|n| field(cx, n, &join(&path, "torsional_stiffness"), ROLL_STIFFNESS, params));
                let arm = f
                    .get("arm")
                    .and_then(|n| field(cx, n, &join(&path, "arm"), Dimension::LENGTH, params));
                let links = f
                    .get("link_spacing")
                    .and_then(|n| field(cx, n, &join(&path, "link_spacing"), Dimension::LENGTH, params));
                match (kt, arm, links) {
                    (Some(kt), Some(arm), Some(links)) => {
                        let ratio = links.expr.div(&arm.expr).ok();
                        match ratio {
                            Some(r) => {
                                let expr = &kt.expr * &(&r * &r);
                                Some(Field {
                                    text: format!("({}) * (({}) / ({}))^2", kt.text, links.text, arm.text),
                                    expr,
                                    pos: kt.pos,
                                    path: kt.path,
                                })
                            }
                            None => {
                                cx.error(arm.pos, &arm.path, "the arm length is zero", None);
                                None
                            }
                        }
                    }
                    _ => None,
                }
            }
        };
        if let (Some(body), Some(links), Some(stiffness)) = (body, links, stiffness) {
            out.push(AntiRollBar {
                name: key.name.clone(),
                body,
                links,
                stiffness,
                pos: key.pos,
            });
        }
    }
    out
}

/// `wheels: [A, B]`: two different single-wheel axles of the bar's body, at different lateral
/// positions (at the file's values; checked again with the matrices at any other).
fn read_wheels(
    cx: &mut Cx,
    n: &Node,
    wpath: &str,
    axle_name: &dyn Fn(&mut Cx, &Node, &str) -> Option<usize>,
    body: Option<usize>,
    bodies: &[Body],
    axles: &[Axle],
) -> Option<BarLinks> {
    let Value::Seq(items) = &n.value else {
        cx.error(
            n.pos,
            wpath,
            format!("expected a list of two wheels, found {}", n.value.kind_name()),
            Some("e.g. wheels: [front_left, front_right]".into()),
        );
        return None;
    };
    if items.len() != 2 {
        cx.error(
            n.pos,
            wpath,
            format!("an anti-roll bar joins exactly two wheels, found {}", items.len()),
            Some("e.g. wheels: [front_left, front_right]".into()),
        );
        return None;
    }
    let mut pair = [0; 2];
    let mut ok = true;
    for (k, item) in items.iter().enumerate() {
        let ipath = format!("{wpath}[{k}]");
        let Some(i) = axle_name(cx, item, &ipath) else {
            ok = false;
            continue;
        };
        let axle = &axles[i];
        if axle.rolls() {
            cx.error(
                item.pos,
                &ipath,
                format!("axle '{}' is a beam axle, not an independent wheel", axle.name),
                Some(format!("a bar on a beam axle is written `axle: {}`", axle.name)),
            );
            ok = false;
        } else if let Some(b) = body
            && axle.body != b
        {
            cx.error(
                item.pos,
                &ipath,
                format!(
                    "wheel '{}' hangs from body '{}', not from the bar's body '{}'",
                    axle.name, bodies[axle.body].name, bodies[b].name
                ),
                Some("a bar joins two wheels of the body that holds its bearings".into()),
            );
            ok = false;
        }
        pair[k] = i;
    }
    if !ok {
        return None;
    }
    if pair[0] == pair[1] {
        cx.error(
            n.pos,
            wpath,
            format!("the bar names wheel '{}' twice", axles[pair[0]].name),
            Some("name the left and the right wheel of one axle line".into()),
        );
        return None;
    }
    if axles[pair[0]].y.expr == axles[pair[1]].y.expr {
        cx.error(
            n.pos,
            wpath,
            format!(
                "wheels '{}' and '{}' are at the same lateral position, so they have no relative roll",
                axles[pair[0]].name, axles[pair[1]].name
            ),
            Some("a bar joins a left and a right wheel (`y:` of opposite sides)".into()),
        );
        return None;
    }
    Some(BarLinks::Wheels(pair))
}

/// The pair's relative roll `ψ = (u_a − u_b)/(y_a − y_b)` over the full coordinates, each
/// wheel's travel `u_w = z_w − z_body(x_w, y_w)` relative to the body (see the module docs);
/// `None` if the lateral distance is identically zero (refused when loading).
fn wheel_pair_roll(cx: &DeriveCx, body: usize, [a, b]: [usize; 2]) -> Option<crate::derive::kinematics::Lin> {
    let model = cx.model;
    let travel = |w: usize| {
        let axle = &model.axles[w];
        cx.kin
            .coordinate(CoordinateId::Axle(w))
            .sub(&cx.kin.body_vertical(body, &axle.x.expr, &axle.y.expr))
    };
    let spacing = &model.axles[a].y.expr - &model.axles[b].y.expr;
    let inverse = Expr::one().div(&spacing).ok()?;
    let relative = travel(a).sub(&travel(b));
    Some(crate::derive::kinematics::Lin(
        relative.0.iter().map(|c| c * &inverse).collect(),
    ))
}

/// `½ k_φ (φ_body − φ_axle)²` in V for every bar on a beam axle, `½ k_φ ψ²` for every bar
/// between two wheels (`ψ` their roll relative to the body, [`wheel_pair_roll`]).
pub(crate) fn add_energies(cx: &DeriveCx, e: &mut EnergyTerms) {
    for bar in &cx.model.anti_roll_bars {
        let twist = match bar.links {
            BarLinks::Axle(axle) => Some(
                cx.kin
                    .coordinate(CoordinateId::Body(bar.body, Motion::Roll))
                    .sub(&cx.kin.coordinate(CoordinateId::AxleRoll(axle))),
            ),
            BarLinks::Wheels(pair) => wheel_pair_roll(cx, bar.body, pair),
        };
        if let Some(twist) = twist {
            e.potential.add(&bar.stiffness.expr, cx.direction(&twist));
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn roll_stiffness_dimension_is_torque_per_radian() {
        // N·m: kg·m²·s⁻²; the radian is dimensionless.
        use crate::units::{Dimension, Unit};
        assert_eq!(super::ROLL_STIFFNESS, Dimension::FORCE.times(Dimension::LENGTH));
        assert_eq!(
            Unit::parse("N*m/rad").map(|u| u.dimension),
            Ok(super::ROLL_STIFFNESS)
        );
    }
}
