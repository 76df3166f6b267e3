//! An axle's tire: a vertical spring (and damper) between the axle and its road contact, the
//! only place the road enters the model.
//!
//! Deflection `z_a − r` (compression negative): `V ∋ ½ k_t (z_a − r)²`, `D ∋ ½ c_t (ż_a − ṙ)²`.
//! The dynamic tire force is the load change `k_t (r − z_a) + c_t (ṙ − ż_a)`, positive when
//! the tire is pressed harder onto the road.

use super::{DeriveCx, OutputKind, OutputQuantity};
use crate::derive::{EnergyTerms, OutputMap};
use crate::reader::join;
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

/// Every tire's terms over `(q, r)` and `(q̇, ṙ)`: contact `j` (each axle's wheels in order,
/// [`crate::spec::Model::wheels`]) is variable `n + j`; a wheel's upper end moves with its
/// axle's bounce and, on a beam axle, roll (`z_a + (y_w − y_a) φ_a`).
pub(crate) fn add_energies(cx: &DeriveCx, e: &mut EnergyTerms) {
    for (j, (a, w)) in cx.model.wheels().into_iter().enumerate() {
        let tire = &cx.model.axles[a].tire;
        let zw = (cx.reduce)(&cx.kin.wheel_vertical(a, w));
        let deflection = || {
            zw.clone()
                .into_iter()
                .enumerate()
                .chain(std::iter::once((cx.n + j, Expr::int(-1))))
        };
        e.potential.add(&tire.stiffness.expr, deflection());
        if let Some(ct) = &tire.damping {
            e.dissipation.add(&ct.expr, deflection());
        }
    }
}

/// `dynamic_tire_force`: `axle: NAME` (a single-wheel axle) or `contact: NAME` (any wheel, a
/// beam axle's in particular).
pub(crate) fn read_output(_q: OutputQuantity, fx: &mut OutputFields) -> Option<OutputKind> {
    match (fx.has("axle"), fx.has("contact")) {
        (true, true) => {
            fx.error(
                "contact",
                "give `axle` or `contact`, not both",
                "keep the one you mean",
            );
            None
        }
        (false, true) => fx.contact("contact").map(OutputKind::DynamicTireForce),
        _ => {
            let a = fx.axle("axle")?;
            fx.single_contact(a).map(OutputKind::DynamicTireForce)
        }
    }
}

/// `k_t (r − z_w) + c_t (ṙ − ż_w)` at contact `j`.
pub(crate) fn output_map(cx: &DeriveCx, kind: &OutputKind, map: &mut OutputMap) {
    let OutputKind::DynamicTireForce(j) = kind else {
        return;
    };
    let Some(&(a, w)) = cx.model.wheels().get(*j) else {
        return;
    };
    let tire = &cx.model.axles[a].tire;
    let zw = (cx.reduce)(&cx.kin.wheel_vertical(a, w));
    map.displacement = zw.iter().map(|c| (&tire.stiffness.expr * c).neg()).collect();
    map.road[*j] = tire.stiffness.expr.clone();
    if let Some(ct) = &tire.damping {
        map.velocity = zw.iter().map(|c| (&ct.expr * c).neg()).collect();
        map.road_rate[*j] = ct.expr.clone();
    }
}

/// A tire with `lift_off`: it reads its total force `y = P + k_t (r − J q) + c_t (ṙ − J q̇)`
/// and, airborne (`y < 0`), adds `λ = −y` along `J` (its wheel's vertical displacement row), so
/// that its force is `max(y, 0)`. One element per wheel (contact), named after the axle, or
/// after the contact on an axle with several wheels.
pub(crate) fn nonlinear_elements(cx: &DeriveCx, out: &mut Vec<crate::derive::NonlinearElement>) {
    for (j, (a, w)) in cx.model.wheels().into_iter().enumerate() {
        let axle = &cx.model.axles[a];
        if !axle.tire.lift_off {
            continue;
        }
        let tire = &axle.tire;
        let row = (cx.reduce)(&cx.kin.wheel_vertical(a, w));
        let c = tire.damping.as_ref().map_or(Expr::zero(), |d| d.expr.clone());
        let name = if axle.wheels.len() > 1 {
            axle.wheels[w].contact.clone()
        } else {
            axle.name.clone()
        };
        out.push(crate::derive::NonlinearElement {
            name,
            kind: crate::derive::NonlinearKind::LiftOff(j),
            reading: row.clone(),
            force: row,
            gain_x: tire.stiffness.expr.neg(),
            gain_v: c.neg(),
            input: Some((j, tire.stiffness.expr.clone(), c)),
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
