//! Overall vibration total values (ISO 2631-1:1997, 6.5 and 8.2): `vibration_totals:` groups
//! the weighted accelerations of one measuring point's axes and combines them as
//! `a_v = √(Σ k_i² a_wi²)` with the standard's multiplying factors `k_i`.
//!
//! Factors for a seated person, seat surface (ISO 2631-1:1997):
//!
//! | set | x | y | z | rx (roll) | ry (pitch) | rz (yaw) |
//! |---|---|---|---|---|---|---|
//! | `comfort` (8.2.2, 8.2.3) | 1 | 1 | 1 | 0.63 m/rad | 0.4 m/rad | 0.2 m/rad |
//! | `health` (7.2.3) | 1.4 | 1.4 | 1 | — | — | — |
//!
//! The health guidance uses translational axes only, so a health total with a rotational axis
//! is refused. Rotational factors carry m/rad, so a rotational `a_w` in rad/s² adds m/s².

use super::{Model, OutputQuantity};
use crate::reader::Reader;
use crate::reader::join;
use crate::suggest::did_you_mean;
use crate::yaml::{Node, Pos};

/// A measuring axis of ISO 2631-1 (basicentric, seated: x back-to-chest, y right-to-left, z
/// buttocks-to-head; r* rotations about them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Axis {
    /// Fore-aft.
    X,
    /// Lateral.
    Y,
    /// Vertical.
    Z,
    /// Roll.
    Rx,
    /// Pitch.
    Ry,
    /// Yaw.
    Rz,
}

impl Axis {
    /// Every axis, in the standard's order.
    pub const ALL: [Axis; 6] = [Axis::X, Axis::Y, Axis::Z, Axis::Rx, Axis::Ry, Axis::Rz];

    /// The YAML name.
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
            Axis::Rx => "rx",
            Axis::Ry => "ry",
            Axis::Rz => "rz",
        }
    }

    /// The output kind that measures this axis (`None`: none yet — the models have no lateral
    /// or yaw motion).
    pub fn quantity(self) -> Option<OutputQuantity> {
        match self {
            Axis::X => Some(OutputQuantity::ForeAftAcceleration),
            Axis::Z => Some(OutputQuantity::VerticalAcceleration),
            Axis::Rx => Some(OutputQuantity::RollAcceleration),
            Axis::Ry => Some(OutputQuantity::PitchAcceleration),
            Axis::Y | Axis::Rz => None,
        }
    }

    /// Whether it is a rotation.
    pub fn rotational(self) -> bool {
        matches!(self, Axis::Rx | Axis::Ry | Axis::Rz)
    }
}

/// Which of the standard's multiplying factors a total uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FactorSet {
    /// Comfort, seat surface (8.2.2, 8.2.3).
    Comfort,
    /// Health, seat surface (7.2.3): translational axes only.
    Health,
}

impl FactorSet {
    /// The YAML name.
    pub fn name(self) -> &'static str {
        match self {
            FactorSet::Comfort => "comfort",
            FactorSet::Health => "health",
        }
    }

    /// The multiplying factor `k` of an axis (m/rad for a rotation); `None` where the set has
    /// none.
    pub fn factor(self, axis: Axis) -> Option<f64> {
        match (self, axis) {
            (FactorSet::Comfort, Axis::X | Axis::Y | Axis::Z) => Some(1.0),
            (FactorSet::Comfort, Axis::Rx) => Some(0.63),
            (FactorSet::Comfort, Axis::Ry) => Some(0.4),
            (FactorSet::Comfort, Axis::Rz) => Some(0.2),
            (FactorSet::Health, Axis::X | Axis::Y) => Some(1.4),
            (FactorSet::Health, Axis::Z) => Some(1.0),
            (FactorSet::Health, _) => None,
        }
    }
}

/// One measuring point's vibration total value: its axes' outputs and the factor set.
#[derive(Debug, Clone, PartialEq)]
pub struct VibrationTotal {
    /// Name (key).
    pub name: String,
    /// The factor set.
    pub factors: FactorSet,
    /// Per axis, in the standard's order: the output (index into [`Model::outputs`]).
    pub axes: Vec<(Axis, usize)>,
    /// Where declared.
    pub pos: Pos,
}

impl VibrationTotal {
    /// `a_v = √(Σ (k a_w)²)` from each axis's weighted r.m.s. (`a_w(output index)`; `None` if
    /// an axis's output was not evaluated).
    pub fn combine(&self, a_w: impl Fn(usize) -> Option<f64>) -> Option<f64> {
        let mut sum = 0.0;
        for &(axis, o) in &self.axes {
            let k = self.factors.factor(axis)?;
            let a = a_w(o)?;
            sum += (k * a) * (k * a);
        }
        Some(sum.sqrt())
    }
}

/// The `vibration_totals:` section:
///
/// ```yaml
/// vibration_totals:
///   driver_seat:
///     factors: comfort            # comfort (default) | health
///     axes: {x: driver_seat_fore_aft, z: driver_seat_vertical, ry: tractor_pitch}
/// ```
///
/// The same section in a study file (`ridegen_analysis::study`) is read by this function
/// against the study's model.
///
/// `declared` are the output names the file declares: one of them missing from the model was
/// rejected where it is declared, so a reference to it is not an error again.
pub fn read_section(cx: &mut Reader, node: &Node, model: &Model, declared: &[String]) -> Vec<VibrationTotal> {
    let mut out = Vec::new();
    let names: Vec<&str> = model.outputs.iter().map(|o| o.name.as_str()).collect();
    for (key, value) in cx.named(node, "vibration_totals", "vibration total") {
        let path = join("vibration_totals", &key.name);
        let Some(f) = cx.mapping(value, &path, &["factors", "axes", "description"], &["axes"]) else {
            continue;
        };
        let factors = match f.get("factors") {
            None => Some(FactorSet::Comfort),
            Some(n) => cx.choose(
                n,
                &join(&path, "factors"),
                "factor set",
                &[("comfort", FactorSet::Comfort), ("health", FactorSet::Health)],
            ),
        };
        let Some(axes_node) = f.get("axes") else { continue };
        let apath = join(&path, "axes");
        let axis_names = Axis::ALL.map(Axis::name);
        let errors_before = cx.error_count();
        let Some(am) = cx.mapping(axes_node, &apath, &axis_names, &[]) else {
            continue;
        };
        let mut axes = Vec::new();
        let mut ok = true;
        for axis in Axis::ALL {
            let Some(n) = am.get(axis.name()) else { continue };
            let p = join(&apath, axis.name());
            let Some(output) = cx.string(n, &p) else {
                ok = false;
                continue;
            };
            let Some(i) = names.iter().position(|x| *x == output) else {
                ok = false;
                if declared.contains(&output) {
                    continue;
                }
                let hint = did_you_mean(&output, names.iter().copied())
                    .map(|s| format!("did you mean '{s}'?"))
                    .or(Some("name one of the model's outputs".into()));
                cx.error(n.pos, &p, format!("unknown output '{output}'"), hint);
                continue;
            };
            let Some(want) = axis.quantity() else {
                cx.error(
                    n.pos,
                    &p,
                    format!(
                        "no output kind measures the {} axis of a pitch-plane model",
                        axis.name()
                    ),
                    Some(
                        "use x (fore_aft_acceleration), z (vertical_acceleration) or ry (pitch_acceleration)"
                            .into(),
                    ),
                );
                ok = false;
                continue;
            };
            let got = model.outputs[i].kind.quantity();
            if got != want {
                cx.error(
                    n.pos,
                    &p,
                    format!(
                        "the {} axis takes a {want} output; '{output}' is a {got}",
                        axis.name()
                    ),
                    None,
                );
                ok = false;
                continue;
            }
            if let Some(set) = factors
                && set.factor(axis).is_none()
            {
                cx.error(
                    n.pos,
                    &p,
                    format!(
                        "the {} factors have no {} axis (ISO 2631-1 7.2.3: translational axes only)",
                        set.name(),
                        axis.name()
                    ),
                    Some("use `factors: comfort`, or leave the rotational axis out".into()),
                );
                ok = false;
                continue;
            }
            axes.push((axis, i));
        }
        if axes.is_empty() && ok && cx.error_count() == errors_before {
            cx.error(
                am.pos,
                &apath,
                "a vibration total needs at least one axis",
                Some("e.g. axes: {z: driver_seat_vertical}".into()),
            );
            continue;
        }
        if let (true, Some(factors)) = (ok, factors) {
            out.push(VibrationTotal {
                name: key.name.clone(),
                factors,
                axes,
                pos: key.pos,
            });
        }
    }
    out
}
