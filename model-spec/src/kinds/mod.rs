//! Element and output kinds, one module each.
//!
//! A kind is everything ridegen knows about one sort of thing in a model file: its schema and
//! validation (read from the located YAML tree with the loader's context), its contribution to
//! the derivation (an energy term, a constraint) and the outputs it can be measured by. Each
//! lives in one module:
//!
//! | module | kinds | YAML | derivation | outputs |
//! |---|---|---|---|---|
//! | [`suspension`] | springs and dampers (two-terminal, vertical line of action); bound/rebound and tabulated dampers, bump and rebound stops | `springs:`, `dampers:`, an axle's `suspension:` | `½ k Δ²` in V, `½ c Δ̇²` in D (a nonlinear damper's linear equivalent); the time domain's corrections | `suspension_deflection`, `suspension_velocity` |
//! | [`tire`] | an axle's tire: the road contact; `lift_off` | an axle's `tire:`, `contact:` | `½ k_t (z_a − r)²` in V, `½ c_t (ż_a − ṙ)²` in D; lift-off's correction | `dynamic_tire_force` |
//! | [`joint`] | pins and vertical guides between bodies, with their roll coupling | `joints:` | rows of `A q_full = 0` | `articulation_angle`, `joint_force` |
//! | [`anti_roll_bar`] | torsional stiffness between a body's roll and a beam axle's, or two independent wheels' relative roll | `anti_roll_bars:` | `½ k_φ (φ_b − φ_a)²` in V (wheels: `½ k_φ ((u_a − u_b)/(y_a − y_b))²`) | — |
//! | [`point`] | points on bodies (named points and CGs) | `points:` | — | `vertical_acceleration`, `fore_aft_acceleration`, `vertical_displacement`, `relative_displacement`, `pitch_acceleration`, `roll_acceleration` |
//!
//! A kind whose force is not linear contributes, besides its linear energy, a
//! [`crate::derive::NonlinearElement`]: the exact piecewise-linear correction the time domain
//! adds (`nonlinear_elements` below).
//!
//! This module is the registry: the output enums ([`OutputQuantity`] — what an output
//! measures, carried by the derivation to the analyses, where the default weighting is an
//! exhaustive match on it — and [`OutputKind`], what it refers to) and the two dispatches
//! (reading an output's targets, deriving its linear map). A new kind is a new module, its
//! variants here, and its documentation in `docs/model-format.md`.

pub mod anti_roll_bar;
pub mod joint;
pub mod point;
pub mod suspension;
pub mod tire;

use crate::derive::EnergyTerms;
use crate::derive::OutputMap;
use crate::derive::kinematics::{Kinematics, Lin};
use crate::spec::Model;
use crate::spec::load::OutputFields;
use crate::symbolic::Expr;

pub use anti_roll_bar::{AntiRollBar, BarLinks};
pub use joint::{Joint, JointComponent, JointKind, JointRoll};
pub use point::PointRef;
pub use suspension::{Anchor, DamperLaw, Element, Link, Stop};
pub use tire::Tire;

/// What an output measures, without what it refers to: an [`OutputKind`]'s type, which the
/// derivation's outputs carry on to the analyses (the default ISO 2631-1 weighting of each is
/// an exhaustive match on it, so a new kind cannot go without one).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OutputQuantity {
    /// Vertical acceleration of a point, m/s².
    VerticalAcceleration,
    /// Fore-aft acceleration of a point, m/s².
    ForeAftAcceleration,
    /// Vertical displacement of a point, m.
    VerticalDisplacement,
    /// Deflection of a spring, m.
    SuspensionDeflection,
    /// Dynamic tire force of an axle, N.
    DynamicTireForce,
    /// Pitch acceleration of a body, rad/s².
    PitchAcceleration,
    /// Vertical displacement of one point relative to another, m.
    RelativeDisplacement,
    /// Deflection rate of a spring or damper, m/s.
    SuspensionVelocity,
    /// Pitch of a joint's second body relative to its first, rad.
    ArticulationAngle,
    /// Dynamic force a joint exerts on its second body, one component, N.
    JointForce,
    /// Roll acceleration of a body, rad/s².
    RollAcceleration,
}

impl OutputQuantity {
    /// Every quantity, in the order of the format documentation.
    pub const ALL: [OutputQuantity; 11] = [
        OutputQuantity::VerticalAcceleration,
        OutputQuantity::ForeAftAcceleration,
        OutputQuantity::VerticalDisplacement,
        OutputQuantity::SuspensionDeflection,
        OutputQuantity::DynamicTireForce,
        OutputQuantity::PitchAcceleration,
        OutputQuantity::RelativeDisplacement,
        OutputQuantity::SuspensionVelocity,
        OutputQuantity::ArticulationAngle,
        OutputQuantity::JointForce,
        OutputQuantity::RollAcceleration,
    ];

    /// The YAML name (`kind:` in a model file).
    pub fn name(self) -> &'static str {
        match self {
            OutputQuantity::VerticalAcceleration => "vertical_acceleration",
            OutputQuantity::ForeAftAcceleration => "fore_aft_acceleration",
            OutputQuantity::VerticalDisplacement => "vertical_displacement",
            OutputQuantity::SuspensionDeflection => "suspension_deflection",
            OutputQuantity::DynamicTireForce => "dynamic_tire_force",
            OutputQuantity::PitchAcceleration => "pitch_acceleration",
            OutputQuantity::RelativeDisplacement => "relative_displacement",
            OutputQuantity::SuspensionVelocity => "suspension_velocity",
            OutputQuantity::ArticulationAngle => "articulation_angle",
            OutputQuantity::JointForce => "joint_force",
            OutputQuantity::RollAcceleration => "roll_acceleration",
        }
    }

    /// SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            OutputQuantity::VerticalAcceleration | OutputQuantity::ForeAftAcceleration => "m/s^2",
            OutputQuantity::VerticalDisplacement
            | OutputQuantity::SuspensionDeflection
            | OutputQuantity::RelativeDisplacement => "m",
            OutputQuantity::DynamicTireForce | OutputQuantity::JointForce => "N",
            OutputQuantity::PitchAcceleration | OutputQuantity::RollAcceleration => "rad/s^2",
            OutputQuantity::SuspensionVelocity => "m/s",
            OutputQuantity::ArticulationAngle => "rad",
        }
    }

    /// Whether it is an acceleration (translational or rotational): what ISO 2631-1 weights.
    pub fn is_acceleration(self) -> bool {
        matches!(
            self,
            OutputQuantity::VerticalAcceleration
                | OutputQuantity::ForeAftAcceleration
                | OutputQuantity::PitchAcceleration
                | OutputQuantity::RollAcceleration
        )
    }

    /// The target keys an output of this quantity may take (its module says which it needs).
    pub(crate) fn keys(self) -> &'static [&'static str] {
        match self {
            OutputQuantity::VerticalAcceleration
            | OutputQuantity::ForeAftAcceleration
            | OutputQuantity::VerticalDisplacement => &["point"],
            OutputQuantity::SuspensionDeflection => &["spring"],
            OutputQuantity::DynamicTireForce => &["axle", "contact"],
            OutputQuantity::PitchAcceleration | OutputQuantity::RollAcceleration => &["body"],
            OutputQuantity::RelativeDisplacement => &["from", "to"],
            OutputQuantity::SuspensionVelocity => &["spring", "damper"],
            OutputQuantity::ArticulationAngle => &["joint"],
            OutputQuantity::JointForce => &["joint", "component"],
        }
    }
}

/// Every target key of any output kind (an output may carry only its own).
pub(crate) const TARGET_KEYS: &[&str] = &[
    "point",
    "spring",
    "damper",
    "axle",
    "contact",
    "body",
    "joint",
    "component",
    "from",
    "to",
];

impl std::fmt::Display for OutputQuantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What an output measures.
#[derive(Debug, Clone, PartialEq)]
pub enum OutputKind {
    /// Vertical acceleration of a point (m/s²).
    VerticalAcceleration(PointRef),
    /// Fore-aft acceleration of a point (m/s²).
    ForeAftAcceleration(PointRef),
    /// Vertical displacement of a point (m).
    VerticalDisplacement(PointRef),
    /// Deflection `z_from − z_to` of a spring (m, extension positive).
    SuspensionDeflection(usize),
    /// Dynamic tire force at a contact (index into [`crate::spec::Model::wheels`]; a
    /// pitch-plane model's contact `j` is axle `j`'s) (N, positive = load increase):
    /// `k_t (r − z) + c_t (ṙ − ż)`.
    DynamicTireForce(usize),
    /// Pitch acceleration `θ̈` of a body (rad/s², nose-up positive).
    PitchAcceleration(usize),
    /// Vertical displacement of the first point minus the second's (m).
    RelativeDisplacement(PointRef, PointRef),
    /// Deflection rate `ż_from − ż_to` of a spring or damper (m/s, extension positive).
    SuspensionVelocity(Link),
    /// Pitch of a joint's second body minus its first's, `θ_second − θ_first` (rad).
    ArticulationAngle(usize),
    /// The dynamic force a joint exerts on its second body, in one component (N; up or
    /// forward positive), about the static load.
    JointForce(usize, JointComponent),
    /// Roll acceleration `φ̈` of a body (rad/s², left side up positive).
    RollAcceleration(usize),
}

impl OutputKind {
    /// Why an output of this kind can be zero by structure, for the error that says so.
    pub fn zero_reason(&self) -> &'static str {
        match self {
            OutputKind::ForeAftAcceleration(_) => {
                "nothing moves the point fore and aft: its body neither pitches nor moves fore and aft"
            }
            OutputKind::RelativeDisplacement(..) => "the two points always move together vertically",
            _ => "it reads no coordinate and no road input",
        }
    }

    /// What it measures.
    pub fn quantity(&self) -> OutputQuantity {
        match self {
            OutputKind::VerticalAcceleration(_) => OutputQuantity::VerticalAcceleration,
            OutputKind::ForeAftAcceleration(_) => OutputQuantity::ForeAftAcceleration,
            OutputKind::VerticalDisplacement(_) => OutputQuantity::VerticalDisplacement,
            OutputKind::SuspensionDeflection(_) => OutputQuantity::SuspensionDeflection,
            OutputKind::DynamicTireForce(_) => OutputQuantity::DynamicTireForce,
            OutputKind::PitchAcceleration(_) => OutputQuantity::PitchAcceleration,
            OutputKind::RelativeDisplacement(..) => OutputQuantity::RelativeDisplacement,
            OutputKind::SuspensionVelocity(_) => OutputQuantity::SuspensionVelocity,
            OutputKind::ArticulationAngle(_) => OutputQuantity::ArticulationAngle,
            OutputKind::JointForce(..) => OutputQuantity::JointForce,
            OutputKind::RollAcceleration(_) => OutputQuantity::RollAcceleration,
        }
    }

    /// The YAML name of the kind.
    pub fn name(&self) -> &'static str {
        self.quantity().name()
    }

    /// SI unit.
    pub fn unit(&self) -> &'static str {
        self.quantity().unit()
    }
}

/// Reads an output of a known quantity: resolves its targets (each kind's module knows which).
pub(crate) fn read_output(q: OutputQuantity, fx: &mut OutputFields) -> Option<OutputKind> {
    match q {
        OutputQuantity::VerticalAcceleration
        | OutputQuantity::ForeAftAcceleration
        | OutputQuantity::VerticalDisplacement
        | OutputQuantity::PitchAcceleration
        | OutputQuantity::RollAcceleration
        | OutputQuantity::RelativeDisplacement => point::read_output(q, fx),
        OutputQuantity::SuspensionDeflection | OutputQuantity::SuspensionVelocity => {
            suspension::read_output(q, fx)
        }
        OutputQuantity::DynamicTireForce => tire::read_output(q, fx),
        OutputQuantity::ArticulationAngle | OutputQuantity::JointForce => joint::read_output(q, fx),
    }
}

/// What the derivation hands a kind: the model, its kinematics, and the reduction of a
/// full-coordinate linear form to the columns being derived (the independent coordinates, or
/// the full ones themselves for the constraint forces).
#[derive(Clone, Copy)]
pub(crate) struct DeriveCx<'a> {
    /// The model.
    pub model: &'a Model,
    /// Displacements of points in the full coordinates.
    pub kin: &'a Kinematics<'a>,
    /// Full-coordinate form → coefficients of the columns.
    pub reduce: &'a dyn Fn(&Lin) -> Vec<Expr>,
    /// Number of columns (coordinates).
    pub n: usize,
    /// The joints' reactions over these columns (empty while they are being derived).
    pub joint_forces: &'a [crate::derive::JointForce],
}

impl DeriveCx<'_> {
    /// The reduced form, as `(index, coefficient)` pairs of an energy direction.
    pub fn direction(&self, l: &Lin) -> impl Iterator<Item = (usize, Expr)> {
        (self.reduce)(l).into_iter().enumerate()
    }
}

/// Adds every element's potential and dissipation terms (over `(q, r)` and `(q̇, ṙ)`).
pub(crate) fn add_energies(cx: &DeriveCx, energies: &mut EnergyTerms) {
    suspension::add_energies(cx, energies);
    tire::add_energies(cx, energies);
    anti_roll_bar::add_energies(cx, energies);
}

/// Every element's piecewise-linear correction of the time domain (tires, then dampers, then
/// springs' stops).
pub(crate) fn nonlinear_elements(cx: &DeriveCx) -> Vec<crate::derive::NonlinearElement> {
    let mut out = Vec::new();
    tire::nonlinear_elements(cx, &mut out);
    suspension::nonlinear_elements(cx, &mut out);
    out
}

/// The output's linear map over q, q̇, q̈, r, ṙ.
pub(crate) fn output_map(cx: &DeriveCx, name: &str, kind: &OutputKind) -> OutputMap {
    let contacts = cx.model.axles.iter().map(|a| a.wheels.len()).sum();
    let mut map = OutputMap::zero(name, kind.quantity(), cx.n, contacts);
    match kind {
        OutputKind::VerticalAcceleration(_)
        | OutputKind::ForeAftAcceleration(_)
        | OutputKind::VerticalDisplacement(_)
        | OutputKind::PitchAcceleration(_)
        | OutputKind::RollAcceleration(_)
        | OutputKind::RelativeDisplacement(..) => point::output_map(cx, kind, &mut map),
        OutputKind::SuspensionDeflection(_) | OutputKind::SuspensionVelocity(_) => {
            suspension::output_map(cx, kind, &mut map)
        }
        OutputKind::DynamicTireForce(_) => tire::output_map(cx, kind, &mut map),
        OutputKind::ArticulationAngle(_) | OutputKind::JointForce(..) => {
            joint::output_map(cx, kind, &mut map)
        }
    }
    map
}
