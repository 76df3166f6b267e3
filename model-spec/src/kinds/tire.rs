//! An axle's tire: a vertical spring (and damper) between the axle and its road contact, the
//! only place the road enters the model.
//!
//! Deflection `z_a − r` (compression negative): `V ∋ ½ k_t (z_a − r)²`, `D ∋ ½ c_t (ż_a − ṙ)²`.
//! The dynamic tire force is the load change `k_t (r − z_a) + c_t (ṙ − ż_a)`, positive when
//! the tire is pressed harder onto the road.

use super::{DeriveCx, OutputKind, OutputQuantity};
use crate::derive::{EnergyTerms, OutputMap};
use crate::reader::join;
use crate::spec::CoordinateId;
use crate::spec::Field;
use crate::spec::load::{Cx, OutputFields, Params, field, required_field};
use crate::symbolic::Expr;
use crate::units::Dimension;
use crate::yaml::Node;

/// A tire's vertical properties.
#[derive(Debug, Clone, PartialEq)]
pub struct Tire {
    /// Vertical stiffness, N/m.
    pub stiffness: Field,
    /// Vertical damping, N·s/m.
    pub damping: Option<Field>,
    /// `lift_off: true`: the tire's total force (static load plus dynamic force) never pulls;
    /// the wheel leaves the road instead (the time domain's nonlinear stepping; the frequency
    /// domain stays linear).
    pub lift_off: bool,
}

/// `tire: {stiffness, damping?}` of the axle at `path`.
pub(crate) fn read(cx: &mut Cx, node: &Node, path: &str, params: &Params) -> Option<Tire> {
    let tpath = join(path, "tire");
    let tf = cx.mapping(
        node,
        &tpath,
        &["stiffness", "damping", "lift_off"],
        &["stiffness"],
    )?;
    let lift_off = tf
        .get("lift_off")
        .and_then(|n| cx.boolean(n, &join(&tpath, "lift_off")))
        .unwrap_or(false);
    let stiffness = required_field(cx, &tf, "stiffness", &tpath, Dimension::STIFFNESS, params);
    let damping = tf
        .get("damping")
        .and_then(|n| field(cx, n, &join(&tpath, "damping"), Dimension::DAMPING, params));
    Some(Tire {
        stiffness: stiffness?,
        damping,
        lift_off,
    })
}

/// Every tire's terms over `(q, r)` and `(q̇, ṙ)`: input `a` is variable `n + a`.
pub(crate) fn add_energies(cx: &DeriveCx, e: &mut EnergyTerms) {
    for (a, axle) in cx.model.axles.iter().enumerate() {
        let za = (cx.reduce)(&cx.kin.coordinate(CoordinateId::Axle(a)));
        let deflection = || {
            za.clone()
                .into_iter()
                .enumerate()
                .chain(std::iter::once((cx.n + a, Expr::int(-1))))
        };
        e.potential.add(&axle.tire.stiffness.expr, deflection());
        if let Some(ct) = &axle.tire.damping {
            e.dissipation.add(&ct.expr, deflection());
        }
    }
}

/// `dynamic_tire_force`: `axle: NAME`.
pub(crate) fn read_output(_q: OutputQuantity, fx: &mut OutputFields) -> Option<OutputKind> {
    fx.axle("axle").map(OutputKind::DynamicTireForce)
}

/// `k_t (r − z_a) + c_t (ṙ − ż_a)`.
pub(crate) fn output_map(cx: &DeriveCx, kind: &OutputKind, map: &mut OutputMap) {
    let OutputKind::DynamicTireForce(a) = kind else {
        return;
    };
    let tire = &cx.model.axles[*a].tire;
    let za = (cx.reduce)(&cx.kin.coordinate(CoordinateId::Axle(*a)));
    map.displacement = za.iter().map(|c| (&tire.stiffness.expr * c).neg()).collect();
    map.road[*a] = tire.stiffness.expr.clone();
    if let Some(ct) = &tire.damping {
        map.velocity = za.iter().map(|c| (&ct.expr * c).neg()).collect();
        map.road_rate[*a] = ct.expr.clone();
    }
}

/// A tire with `lift_off`: it reads its total force `y = P + k_t (r − J q) + c_t (ṙ − J q̇)`
/// and, airborne (`y < 0`), adds `λ = −y` along `J` (its axle's displacement row), so that
/// its force is `max(y, 0)`.
pub(crate) fn nonlinear_elements(cx: &DeriveCx, out: &mut Vec<crate::derive::NonlinearElement>) {
    for (a, axle) in cx.model.axles.iter().enumerate() {
        if !axle.tire.lift_off {
            continue;
        }
        let tire = &axle.tire;
        let j = (cx.reduce)(&cx.kin.coordinate(CoordinateId::Axle(a)));
        let c = tire.damping.as_ref().map_or(Expr::zero(), |d| d.expr.clone());
        out.push(crate::derive::NonlinearElement {
            name: axle.name.clone(),
            kind: crate::derive::NonlinearKind::LiftOff(a),
            reading: j.clone(),
            force: j,
            gain_x: tire.stiffness.expr.neg(),
            gain_v: c.neg(),
            input: Some((a, tire.stiffness.expr.clone(), c)),
            points: vec![[Expr::zero(), Expr::zero()]],
            below: Expr::int(-1),
            above: Expr::zero(),
            state_above: false,
            threshold: Expr::zero(),
            pos: tire.stiffness.pos,
            path: join(&join(&join("axles", &axle.name), "tire"), "lift_off"),
        });
    }
}
