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
//! - Small motions: a point at `(x, z)` on a body with CG `(x_g, z_g)` moves vertically by
//!   `z_b + (x - x_g) θ` and fore-aft by `x_b - (z - z_g) θ`.
//! - Springs, dampers and tires act along the vertical. Their static preload balances gravity;
//!   coordinates are measured from the static equilibrium for the dynamics, and from the
//!   unloaded geometry for [`static equilibrium`](crate::derive::Derivation::gravity_force).
//! - Road inputs `r` are vertical displacements of the tire contact points, positive up.

pub(crate) mod load;
pub mod names;
mod params;
mod totals;

pub use crate::kinds::{
    Anchor, Element, Joint, JointComponent, JointKind, Link, OutputKind, OutputQuantity, PointRef, Tire,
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
}

impl Motion {
    /// The name used in YAML and in coordinate names.
    pub fn name(self) -> &'static str {
        match self {
            Motion::Bounce => "bounce",
            Motion::Pitch => "pitch",
            Motion::ForeAft => "fore_aft",
        }
    }

    /// SI unit of the coordinate.
    pub fn unit(self) -> &'static str {
        match self {
            Motion::Pitch => "rad",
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

/// A rigid body in the pitch plane.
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

/// An unsprung mass: vertical motion, moves fore-aft with its parent body's CG.
#[derive(Debug, Clone, PartialEq)]
pub struct Axle {
    /// Name.
    pub name: String,
    /// Index of the parent body in [`Model::bodies`].
    pub body: usize,
    /// Station in the vehicle frame, m.
    pub x: Field,
    /// Mass, kg.
    pub mass: Field,
    /// The tire between the axle and its road contact.
    pub tire: Tire,
    /// Name of the road input (the tire's contact point).
    pub contact: String,
    /// Where declared.
    pub pos: Pos,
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
}

/// A named output.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// Name.
    pub name: String,
    /// What it measures.
    pub kind: OutputKind,
}

/// A physical displacement that may become a generalised coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CoordinateId {
    /// A body motion.
    Body(usize, Motion),
    /// An axle's bounce.
    Axle(usize),
}

impl Model {
    /// The coordinate's name: `<body>.<motion>` or `<axle>.bounce`.
    pub fn coordinate_name(&self, id: CoordinateId) -> String {
        match id {
            CoordinateId::Body(b, m) => format!("{}.{}", self.bodies[b].name, m.name()),
            CoordinateId::Axle(a) => format!("{}.bounce", self.axles[a].name),
        }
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
        let mut fields: Vec<(&Field, &'static str)> = Vec::new();
        for b in &self.bodies {
            fields.push((&b.mass, "mass"));
            if let Some(i) = &b.pitch_inertia {
                fields.push((i, "pitch inertia"));
            }
        }
        for a in &self.axles {
            fields.push((&a.mass, "mass"));
            fields.push((&a.tire.stiffness, "tire stiffness"));
            if let Some(c) = &a.tire.damping {
                fields.push((c, "tire damping"));
            }
        }
        fields.extend(self.springs.iter().map(|s| (&s.coefficient, "stiffness")));
        fields.extend(self.dampers.iter().map(|d| (&d.coefficient, "damping")));
        fields
            .into_iter()
            .filter_map(|(f, what)| match f.expr.eval(&|s| values.lookup(s)) {
                Ok(v) if v <= 0.0 => Some((f, what, v)),
                _ => None,
            })
            .collect()
    }

    /// Every physical displacement in the default order: for each body its bounce, pitch and
    /// fore-aft motions (as declared), then every axle's bounce.
    pub fn all_coordinates(&self) -> Vec<CoordinateId> {
        let mut out = Vec::new();
        for (i, b) in self.bodies.iter().enumerate() {
            for m in [Motion::Bounce, Motion::Pitch, Motion::ForeAft] {
                if b.has(m) {
                    out.push(CoordinateId::Body(i, m));
                }
            }
        }
        out.extend((0..self.axles.len()).map(CoordinateId::Axle));
        out
    }
}
