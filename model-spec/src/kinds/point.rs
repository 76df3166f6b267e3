//! Points on bodies — named points (`points:`) and bodies' CGs — and the outputs that measure
//! their motion.
//!
//! A point at `(x_p, y_p, z_p)` on a body with CG `(x_g, y_g, z_g)` moves vertically by
//! `z + (x_p − x_g) θ + (y_p − y_g) φ` and fore-aft by `x − (z_p − z_g) θ` (small motions; the
//! conventions of [`crate::spec`]).

use super::{DeriveCx, OutputKind, OutputQuantity};
use crate::derive::OutputMap;
use crate::spec::load::OutputFields;
use crate::spec::{CoordinateId, Motion};

/// A point an output refers to: a named point or a body's CG.
#[derive(Debug, Clone, PartialEq)]
pub enum PointRef {
    /// Index into [`crate::spec::Model::points`].
    Named(usize),
    /// A body's CG.
    BodyCg(usize),
}

/// `vertical_acceleration`, `fore_aft_acceleration`, `vertical_displacement`: `point: NAME` (a
/// point or a body, meaning its CG); `relative_displacement`: `from: POINT, to: POINT`;
/// `pitch_acceleration`: `body: NAME` (a body that pitches).
pub(crate) fn read_output(q: OutputQuantity, fx: &mut OutputFields) -> Option<OutputKind> {
    match q {
        OutputQuantity::VerticalAcceleration => fx.point("point").map(OutputKind::VerticalAcceleration),
        OutputQuantity::ForeAftAcceleration => fx.point("point").map(OutputKind::ForeAftAcceleration),
        OutputQuantity::VerticalDisplacement => fx.point("point").map(OutputKind::VerticalDisplacement),
        OutputQuantity::RelativeDisplacement => {
            let (from, to) = (fx.point("from"), fx.point("to"));
            let (from, to) = (from?, to?);
            if from == to {
                fx.error(
                    "to",
                    "a relative displacement of a point to itself is zero",
                    "name two different points",
                );
                return None;
            }
            Some(OutputKind::RelativeDisplacement(from, to))
        }
        OutputQuantity::PitchAcceleration => {
            let b = fx.body("body")?;
            if !fx.body_has(b, Motion::Pitch) {
                fx.error(
                    "body",
                    "this body does not pitch, so its pitch acceleration is zero",
                    "add pitch to the body's motions, or name a body that pitches",
                );
                return None;
            }
            Some(OutputKind::PitchAcceleration(b))
        }
        OutputQuantity::RollAcceleration => {
            let b = fx.body("body")?;
            if !fx.body_has(b, Motion::Roll) {
                fx.error(
                    "body",
                    "this body does not roll, so its roll acceleration is zero",
                    "add roll to the body's motions (with `roll_inertia`), or name a body that rolls",
                );
                return None;
            }
            Some(OutputKind::RollAcceleration(b))
        }
        _ => None,
    }
}

/// A point's displacement (q) or acceleration (q̈) row.
pub(crate) fn output_map(cx: &DeriveCx, kind: &OutputKind, map: &mut OutputMap) {
    let reduce = cx.reduce;
    match kind {
        OutputKind::VerticalAcceleration(p) => map.acceleration = reduce(&cx.kin.point_vertical(p)),
        OutputKind::ForeAftAcceleration(p) => map.acceleration = reduce(&cx.kin.point_fore_aft(p)),
        OutputKind::VerticalDisplacement(p) => map.displacement = reduce(&cx.kin.point_vertical(p)),
        OutputKind::RelativeDisplacement(a, b) => {
            map.displacement = reduce(&cx.kin.point_vertical(a).sub(&cx.kin.point_vertical(b)));
        }
        OutputKind::PitchAcceleration(b) => {
            map.acceleration = reduce(&cx.kin.coordinate(CoordinateId::Body(*b, Motion::Pitch)));
        }
        OutputKind::RollAcceleration(b) => {
            map.acceleration = reduce(&cx.kin.coordinate(CoordinateId::Body(*b, Motion::Roll)));
        }
        _ => {}
    }
}
