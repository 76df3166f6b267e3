//! Anti-roll bars: a torsional stiffness between a body's roll and a beam axle's roll.
//!
//! A U-shaped bar is held in bearings on the body; its arms, of length `L`, reach the axle
//! through drop links `s` apart laterally. When the axle rolls by `φ_a` relative to the body's
//! `φ_b`, the link ends move by `± (s/2)(φ_a − φ_b)`, so each arm turns by `(s/2)(φ_a − φ_b)/L`
//! in opposite senses and the bar twists by `(s/L)(φ_a − φ_b)`: a bar of torsional stiffness
//! `k_θ` stores `½ k_θ (s/L)² (φ_b − φ_a)²` — a roll stiffness `k_φ = k_θ (s/L)²` (Gillespie,
//! *Fundamentals of Vehicle Dynamics*, SAE 1992, ch. 8; Milliken & Milliken, *Race Car Vehicle
//! Dynamics*, SAE 1995, ch. 17). A bar is given by that roll stiffness directly
//! (`roll_stiffness`), or by `torsional_stiffness`, `arm` and `link_spacing`.

use crate::derive::EnergyTerms;
use crate::reader::join;
use crate::spec::load::{Cx, Params, Refs, field, resolve_body};
use crate::spec::{Axle, Body, CoordinateId, Field, Motion};
use crate::suggest::did_you_mean;
use crate::units::Dimension;
use crate::yaml::{Node, Pos};

use super::DeriveCx;

/// An anti-roll bar between a body and a beam axle.
#[derive(Debug, Clone, PartialEq)]
pub struct AntiRollBar {
    /// Name.
    pub name: String,
    /// The body (index) that holds the bar's bearings.
    pub body: usize,
    /// The beam axle (index) its links reach.
    pub axle: usize,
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
                "roll_stiffness",
                "torsional_stiffness",
                "arm",
                "link_spacing",
                "description",
            ],
            &["body", "axle"],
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
        let axle = f.get("axle").and_then(|n| {
            let apath = join(&path, "axle");
            let name = cx.string(n, &apath)?;
            match refs.axles.iter().position(|a| *a == name) {
                Some(i) if axles[i].rolls() => Some(i),
                Some(_) => {
                    cx.error(
                        n.pos,
                        &apath,
                        format!("axle '{name}' is not a beam axle, so it has no roll for a bar to resist"),
                        Some("give the axle `track` and `roll_inertia`".into()),
                    );
                    None
                }
                None if cx.poisoned.contains(&name) => None,
                None => {
                    let hint = did_you_mean(&name, refs.axles.iter().map(String::as_str))
                        .map(|s| format!("did you mean '{s}'?"));
                    cx.error(n.pos, &apath, format!("unknown axle '{name}'"), hint);
                    None
                }
            }
        });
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
        if let (Some(body), Some(axle), Some(stiffness)) = (body, axle, stiffness) {
            out.push(AntiRollBar {
                name: key.name.clone(),
                body,
                axle,
                stiffness,
                pos: key.pos,
            });
        }
    }
    out
}

/// `½ k_φ (φ_body − φ_axle)²` in V for every bar.
pub(crate) fn add_energies(cx: &DeriveCx, e: &mut EnergyTerms) {
    for bar in &cx.model.anti_roll_bars {
        let twist = cx
            .kin
            .coordinate(CoordinateId::Body(bar.body, Motion::Roll))
            .sub(&cx.kin.coordinate(CoordinateId::AxleRoll(bar.axle)));
        e.potential.add(&bar.stiffness.expr, cx.direction(&twist));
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
