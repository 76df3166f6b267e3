//! The model format: a validated vehicle model, as read from YAML.
//!
//! [`load`](crate::spec::load()) turns a YAML document into a [`Model`], checking names, units,
//! dimensions and references and collecting every problem with its location. A `Model` is
//! valid by construction: every reference resolves, every expression's symbols are declared
//! parameters and every field has the right dimension. It still holds exact symbolic
//! expressions only; numbers enter at evaluation time through a [`ParameterSet`].
//!
//! # Conventions (stated once; docs/model-format.md repeats them for users)
//! - Vehicle frame: `x` forward, `z` up, in metres, origin chosen by the model (usually the
//!   front unit's CG) in the static position. Pitch `θ` positive nose-up (right-hand rotation
//!   about the lateral axis pointing to the driver's left is nose-down, so this is
//!   rotation about the axis pointing to the driver's *right*).
//! - `y` lateral, positive to the driver's **left** (so `x, y, z` is right-handed). Roll `φ`
//!   is the right-hand rotation about the forward axis `x`: **positive roll raises the left
//!   side** and lowers the right.
//! - Small motions: a point at `(x, y, z)` on a body with CG `(x_g, y_g, z_g)` moves vertically
//!   by `z_b + (x - x_g) θ + (y - y_g) φ` and fore-aft by `x_b - (z - z_g) θ`. A beam axle's
//!   point at lateral `y` moves by `z_a + (y - y_a) φ_a`.
//! - Springs, dampers and tires act along the vertical. Their static preload balances gravity;
//!   coordinates are measured from the static equilibrium for the dynamics, and from the
//!   unloaded geometry for [`static equilibrium`](crate::derive::Derivation::gravity_force).
//! - Road inputs `r` are vertical displacements of the tire contact points, positive up.

pub(crate) mod load;
pub mod names;
mod params;
mod totals;

pub use crate::kinds::{
    Anchor, AntiRollBar, BarLinks, Element, Joint, JointComponent, JointKind, JointRoll, Link, OutputKind,
    OutputQuantity, PointRef, Tire,
};
pub use load::{LoadError, load, load_file};
pub use params::{ParameterSet, SetError};
pub use totals::{Axis, FactorSet, VibrationTotal, read_section as read_vibration_totals};

use crate::symbolic::Expr;
use crate::units::Dimension;
use crate::yaml::Pos;
use std::sync::Arc;

/// A validated model.
#[derive(Debug, Clone)]
pub struct Model {
    /// Model name (`model:`).
    pub name: String,
    /// Free text (`description:`).
    pub description: Option<String>,
    /// File name used in diagnostics.
    pub file: Arc<str>,
    /// How fore-aft motion is treated.
    pub fore_aft: ForeAft,
    /// Parameters in declared order; the implicit gravity parameter `g` is appended when the
    /// model does not declare it.
    pub parameters: Vec<Parameter>,
    /// Rigid bodies in declared order.
    pub bodies: Vec<Body>,
    /// Unsprung masses in declared order.
    pub axles: Vec<Axle>,
    /// Springs (including axle suspension springs, named after their axle).
    pub springs: Vec<Element>,
    /// Dampers (including axle suspension dampers, named after their axle).
    pub dampers: Vec<Element>,
    /// Joints between bodies.
    pub joints: Vec<Joint>,
    /// Anti-roll bars between a body's roll and a beam axle's roll.
    pub anti_roll_bars: Vec<AntiRollBar>,
    /// Named points on bodies.
    pub points: Vec<Point>,
    /// Outputs in declared order.
    pub outputs: Vec<Output>,
    /// Overall vibration total values over outputs (`vibration_totals:`).
    pub vibration_totals: Vec<VibrationTotal>,
    /// Declared generalised coordinates, in the declared order, if given.
    pub coordinates: Option<Vec<Located<CoordinateId>>>,
    /// Where `fore_aft:` was given (or the file start).
    pub fore_aft_pos: Pos,
    /// Derived parameters (`expr:`), substituted into every field that uses them.
    pub derived_parameters: Vec<(String, Expr)>,
    /// Warnings found while loading (the model is usable).
    pub warnings: Vec<crate::diagnostics::Diagnostic>,
}

/// A value with the place it was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Located<T> {
    /// The value.
    pub value: T,
    /// Where it starts in the file.
    pub pos: Pos,
    /// Its key path.
    pub path: String,
}

/// How the vehicle's fore-aft motion is treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForeAft {
    /// No external fore-aft force: total fore-aft momentum is zero, so `Σ mᵢ xᵢ = 0` eliminates
    /// one fore-aft coordinate (the paper's Eq. 6).
    Momentum,
    /// The lead body's fore-aft displacement is held at zero.
    Locked,
    /// Kept as a coordinate; its 0 Hz rigid-body mode is reported as such.
    Free,
}

/// A named parameter: every number that enters the equations is one.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Identifier used in expressions.
    pub name: String,
    /// Value converted to SI.
    pub value: f64,
    /// The unit as written in the file.
    pub unit: String,
    /// Its dimension.
    pub dimension: Dimension,
    /// Where the value comes from (e.g. "Table 3").
    pub source: Option<String>,
    /// Whether the value is an assumption of the model's author.
    pub assumed: bool,
    /// Why the assumption was made, or any other remark.
    pub note: Option<String>,
    /// What the parameter is.
    pub description: Option<String>,
    /// Where it was declared (None for the implicit `g`).
    pub pos: Option<Pos>,
}

/// A motion a body may have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Motion {
    /// Vertical translation of the CG, `z`, m, up positive.
    Bounce,
    /// Rotation about the lateral axis, `θ`, rad, nose-up positive.
    Pitch,
    /// Longitudinal translation of the CG, `x`, m, forward positive.
    ForeAft,
    /// Rotation about the longitudinal axis, `φ`, rad, left side up positive (right-hand about
    /// `x`).
    Roll,
}

impl Motion {
    /// The name used in YAML and in coordinate names.
    pub fn name(self) -> &'static str {
        match self {
            Motion::Bounce => "bounce",
            Motion::Pitch => "pitch",
            Motion::ForeAft => "fore_aft",
            Motion::Roll => "roll",
        }
    }

    /// SI unit of the coordinate.
    pub fn unit(self) -> &'static str {
        match self {
            Motion::Pitch | Motion::Roll => "rad",
            Motion::Bounce | Motion::ForeAft => "m",
        }
    }
}

/// A symbolic field: the exact expression, its source text and location.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The expression in parameters.
    pub expr: Expr,
    /// As written.
    pub text: String,
    /// Where.
    pub pos: Pos,
    /// Key path, e.g. `axles.axle_1.suspension.stiffness`.
    pub path: String,
}

impl Field {
    /// A field that is not written in the file (a default such as `z: 0`).
    pub fn implicit(expr: Expr) -> Field {
        Field {
            text: expr.to_text(),
            expr,
            pos: Pos::default(),
            path: String::new(),
        }
    }
}

/// A rigid body: bounce, pitch, fore-aft and roll as declared.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name.
    pub name: String,
    /// Mass, kg.
    pub mass: Field,
    /// Pitch moment of inertia about the CG, kg·m² (zero if the body does not pitch).
    pub pitch_inertia: Option<Field>,
    /// CG position in the vehicle frame, m.
    pub cg_x: Field,
    /// CG height in the vehicle frame, m.
    pub cg_z: Field,
    /// CG lateral position in the vehicle frame, m, left positive (0 unless given).
    pub cg_y: Field,
    /// Roll moment of inertia about the CG's longitudinal axis, kg·m² (if the body rolls).
    pub roll_inertia: Option<Field>,
    /// Product of inertia `I_xy = ∫ (x − x_g)(y − y_g) dm`, kg·m², where the body's axes are
    /// not principal (none: zero). It couples pitch and roll: `T ∋ I_xy φ̇ θ̇`.
    pub inertia_xy: Option<Field>,
    /// Motions the body has.
    pub motions: Vec<Motion>,
    /// Where declared.
    pub pos: Pos,
}

impl Body {
    /// Whether the body has the motion.
    pub fn has(&self, m: Motion) -> bool {
        self.motions.contains(&m)
    }
}

/// An unsprung mass: vertical motion (and roll, for a beam axle), moves fore-aft with its
/// parent body's CG.
#[derive(Debug, Clone, PartialEq)]
pub struct Axle {
    /// Name.
    pub name: String,
    /// Index of the parent body in [`Model::bodies`].
    pub body: usize,
    /// Station in the vehicle frame, m.
    pub x: Field,
    /// Lateral position of the mass centre, m, left positive (0 unless given; an independent
    /// wheel sits at its side's half track).
    pub y: Field,
    /// Mass, kg.
    pub mass: Field,
    /// A solid beam axle's roll: its inertia and track (none: a single wheel, bounce only).
    pub beam: Option<Beam>,
    /// The tire between each wheel and its road contact (one per wheel, the same law).
    pub tire: Tire,
    /// The wheels: one for a single-wheel axle, left then right for a beam axle.
    pub wheels: Vec<Wheel>,
    /// Where declared.
    pub pos: Pos,
}

impl Axle {
    /// Whether the axle rolls (a beam axle).
    pub fn rolls(&self) -> bool {
        self.beam.is_some()
    }
}

/// A solid beam axle's roll properties.
#[derive(Debug, Clone, PartialEq)]
pub struct Beam {
    /// Roll moment of inertia about the axle's longitudinal axis, kg·m².
    pub roll_inertia: Field,
    /// Track: lateral distance between the two wheels' contacts, m.
    pub track: Field,
}

/// One wheel of an axle: its tire's road contact.
#[derive(Debug, Clone, PartialEq)]
pub struct Wheel {
    /// The contact's name (the road input).
    pub contact: String,
    /// The contact's lateral position in the vehicle frame, m, left positive (exact).
    pub y: Expr,
}

/// A named point on a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Name.
    pub name: String,
    /// Body index.
    pub body: usize,
    /// Station, vehicle frame.
    pub x: Field,
    /// Height, vehicle frame.
    pub z: Field,
    /// Lateral position, vehicle frame, left positive (0 unless given).
    pub y: Field,
}

/// A named output.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// Name.
    pub name: String,
    /// What it measures.
    pub kind: OutputKind,
    /// Where it is declared (its key under `outputs:`).
    pub pos: Pos,
}

/// A physical displacement that may become a generalised coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CoordinateId {
    /// A body motion.
    Body(usize, Motion),
    /// An axle's bounce.
    Axle(usize),
    /// A beam axle's roll (left side up positive).
    AxleRoll(usize),
}

impl Model {
    /// The coordinate's name: `<body>.<motion>`, `<axle>.bounce` or `<axle>.roll`.
    pub fn coordinate_name(&self, id: CoordinateId) -> String {
        match id {
            CoordinateId::Body(b, m) => format!("{}.{}", self.bodies[b].name, m.name()),
            CoordinateId::Axle(a) => format!("{}.bounce", self.axles[a].name),
            CoordinateId::AxleRoll(a) => format!("{}.roll", self.axles[a].name),
        }
    }

    /// Every tire contact (road input) in order: each axle's wheels, axle by axle, as
    /// `(axle, wheel)` indices. A pitch-plane model has one per axle, in axle order.
    pub fn wheels(&self) -> Vec<(usize, usize)> {
        self.axles
            .iter()
            .enumerate()
            .flat_map(|(a, axle)| (0..axle.wheels.len()).map(move |w| (a, w)))
            .collect()
    }

    /// Whether any body or axle rolls or any element sits off the centre line: a
    /// three-dimensional model.
    pub fn rolls(&self) -> bool {
        self.bodies.iter().any(|b| b.has(Motion::Roll)) || self.axles.iter().any(Axle::rolls)
    }

    /// Index of a parameter by name.
    pub fn parameter_index(&self, name: &str) -> Option<usize> {
        self.parameters.iter().position(|p| p.name == name)
    }

    /// The default parameter values.
    pub fn default_parameters(&self) -> ParameterSet {
        ParameterSet::from_model(self)
    }

    /// Masses, inertias, stiffnesses and damping coefficients that are not positive at the given
    /// values: `(field, what it is, value)`. Loading checks the defaults; callers that override
    /// parameters check their values with this.
    pub fn non_positive_fields(&self, values: &ParameterSet) -> Vec<(&Field, &'static str, f64)> {
        self.positive_fields()
            .into_iter()
            .filter_map(|(f, what)| match f.expr.eval(&|s| values.lookup(s)) {
                Ok(v) if v <= 0.0 => Some((f, what, v)),
                _ => None,
            })
            .collect()
    }

    /// Every field that must be positive — masses, inertias, tracks, stiffnesses and damping
    /// coefficients — with what it is.
    pub fn positive_fields(&self) -> Vec<(&Field, &'static str)> {
        let mut fields: Vec<(&Field, &'static str)> = Vec::new();
        for b in &self.bodies {
            fields.push((&b.mass, "mass"));
            if let Some(i) = &b.pitch_inertia {
                fields.push((i, "pitch inertia"));
            }
            if let Some(i) = &b.roll_inertia {
                fields.push((i, "roll inertia"));
            }
        }
        for a in &self.axles {
            fields.push((&a.mass, "mass"));
            if let Some(beam) = &a.beam {
                fields.push((&beam.roll_inertia, "roll inertia"));
                fields.push((&beam.track, "track"));
            }
            fields.push((&a.tire.stiffness, "tire stiffness"));
            if let Some(c) = &a.tire.damping {
                fields.push((c, "tire damping"));
            }
        }
        fields.extend(self.springs.iter().map(|s| (&s.coefficient, "stiffness")));
        fields.extend(self.dampers.iter().map(|d| (&d.coefficient, "damping")));
        fields.extend(self.anti_roll_bars.iter().map(|b| (&b.stiffness, "stiffness")));
        fields
    }

    /// Every physical displacement in the default order: for each body its bounce, pitch, roll
    /// and fore-aft motions (as declared), then every axle's bounce (and a beam axle's roll).
    pub fn all_coordinates(&self) -> Vec<CoordinateId> {
        let mut out = Vec::new();
        for (i, b) in self.bodies.iter().enumerate() {
            for m in [Motion::Bounce, Motion::Pitch, Motion::Roll, Motion::ForeAft] {
                if b.has(m) {
                    out.push(CoordinateId::Body(i, m));
                }
            }
        }
        for (a, axle) in self.axles.iter().enumerate() {
            out.push(CoordinateId::Axle(a));
            if axle.rolls() {
                out.push(CoordinateId::AxleRoll(a));
            }
        }
        out
    }
}
