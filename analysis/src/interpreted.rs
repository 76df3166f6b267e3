//! The interpreted numeric path: a [`Derivation`] evaluated at a [`ParameterSet`] as
//! dynamic-size nalgebra matrices, and the analyses on them.
//!
//! Use it for anything whose structure is known only at run time (the CLI, a model file
//! chosen by a user). The compile-time generated models give fixed-size, allocation-free
//! versions of the same computations.

use nalgebra::{DMatrix, DVector};
use ridegen_model_spec::derive::{Derivation, EvalError, NumericModel};
use ridegen_model_spec::spec::{JointComponent, ParameterSet};
use ridegen_runtime::modes::{self, Mode, ModesError};
use ridegen_runtime::statics::{self, StaticsError};
use std::fmt;

/// A derived model at one parameter set.
#[derive(Debug, Clone)]
pub struct InterpretedModel<'d> {
    /// The derivation.
    pub derivation: &'d Derivation,
    /// The numbers.
    pub numeric: NumericModel,
    /// M.
    pub mass: DMatrix<f64>,
    /// C.
    pub damping: DMatrix<f64>,
    /// K.
    pub stiffness: DMatrix<f64>,
    /// Kq (N×R).
    pub input_stiffness: DMatrix<f64>,
    /// Cq (N×R).
    pub input_damping: DMatrix<f64>,
}

/// Failure of an interpreted analysis.
#[derive(Debug)]
pub enum AnalysisError {
    /// The parameter set makes an expression undefined.
    Eval(EvalError),
    /// Eigen-analysis failed.
    Modes(ModesError),
    /// Static equilibrium failed.
    Statics(StaticsError),
    /// At this parameter set the named coordinate has no stiffness to ground.
    Mechanism(String),
}

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AnalysisError::Eval(e) => write!(f, "{e}"),
            AnalysisError::Modes(e) => write!(f, "modal analysis failed: {e}"),
            AnalysisError::Statics(e) => write!(f, "static equilibrium failed: {e}"),
            AnalysisError::Mechanism(c) => write!(
                f,
                "no static equilibrium: coordinate '{c}' has no stiffness to ground at this parameter set \
                 (the stiffness matrix is singular there)"
            ),
        }
    }
}

impl std::error::Error for AnalysisError {}

/// Static equilibrium under gravity.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticEquilibrium {
    /// `g Σ m`, N.
    pub total_weight: f64,
    /// Static load of each tire contact (compression positive), N, in axle order.
    pub contact_loads: Vec<(String, f64)>,
    /// Static displacement of each coordinate from the unloaded geometry (m or rad).
    pub deflections: Vec<(String, f64)>,
    /// Every joint's static force on its second body, in joint order.
    pub joints: Vec<JointLoad>,
}

/// A joint's static force on its second body (docs/model-format.md, "Joint forces"): vertical
/// up and fore-aft forward positive, the roll moment positive raising its left side; `None`
/// for a component the joint does not constrain in the model (the roll moment of a joint that
/// does not couple roll).
#[derive(Debug, Clone, PartialEq)]
pub struct JointLoad {
    /// The joint's name.
    pub name: String,
    /// Vertical force, N.
    pub vertical_n: Option<f64>,
    /// Fore-aft force, N.
    pub fore_aft_n: Option<f64>,
    /// Roll moment, N·m (a `roll: coupled` joint's).
    pub roll_moment_nm: Option<f64>,
}

/// Undamped and damped modes of `derivation` at `params`, sorted by undamped frequency: the
/// same as [`InterpretedModel::modes`], evaluating only M, C and K.
pub fn modes_at(derivation: &Derivation, params: &ParameterSet) -> Result<Vec<Mode>, AnalysisError> {
    let n = derivation.coordinates.len();
    let dense = |m: &ridegen_model_spec::derive::SymMatrix| {
        m.eval(params)
            .map(|v| DMatrix::from_row_slice(n, n, &v))
            .map_err(AnalysisError::Eval)
    };
    let (mass, damping, stiffness) = (
        dense(&derivation.mass)?,
        dense(&derivation.damping)?,
        dense(&derivation.stiffness)?,
    );
    modes::modes(&mass, &damping, &stiffness).map_err(AnalysisError::Modes)
}

impl<'d> InterpretedModel<'d> {
    /// Evaluates a derivation at a parameter set.
    pub fn new(derivation: &'d Derivation, params: &ParameterSet) -> Result<Self, AnalysisError> {
        let numeric = derivation.evaluate(params).map_err(AnalysisError::Eval)?;
        let (n, r) = (numeric.n, numeric.r);
        Ok(InterpretedModel {
            mass: DMatrix::from_row_slice(n, n, &numeric.mass),
            damping: DMatrix::from_row_slice(n, n, &numeric.damping),
            stiffness: DMatrix::from_row_slice(n, n, &numeric.stiffness),
            input_stiffness: DMatrix::from_row_slice(n, r, &numeric.input_stiffness),
            input_damping: DMatrix::from_row_slice(n, r, &numeric.input_damping),
            numeric,
            derivation,
        })
    }

    /// Undamped and damped modes, sorted by undamped frequency.
    pub fn modes(&self) -> Result<Vec<Mode>, AnalysisError> {
        modes::modes(&self.mass, &self.damping, &self.stiffness).map_err(AnalysisError::Modes)
    }

    /// Static equilibrium under gravity: `K q_s = f_g`; each tire's load is `−k_t z_axle`.
    pub fn static_equilibrium(&self) -> Result<StaticEquilibrium, AnalysisError> {
        let f = DVector::from_column_slice(&self.numeric.gravity_force);
        let q = statics::static_deflection(&self.stiffness, &f).map_err(|e| match e {
            StaticsError::Singular { coordinate_index } => AnalysisError::Mechanism(
                self.derivation
                    .coordinates
                    .get(coordinate_index)
                    .map_or_else(|| coordinate_index.to_string(), |c| c.name.clone()),
            ),
            other => AnalysisError::Statics(other),
        })?;
        let contact_loads = self
            .derivation
            .contacts
            .iter()
            .zip(&self.numeric.contacts)
            .map(|(c, (kt, row))| {
                let z: f64 = row.iter().zip(q.iter()).map(|(a, b)| a * b).sum();
                (c.name.clone(), -kt * z)
            })
            .collect();
        let mut joints: Vec<JointLoad> = self
            .derivation
            .model
            .joints
            .iter()
            .map(|j| JointLoad {
                name: j.name.clone(),
                vertical_n: None,
                fore_aft_n: None,
                roll_moment_nm: None,
            })
            .collect();
        for (f, (gravity, row)) in self
            .derivation
            .joint_forces
            .iter()
            .zip(&self.numeric.joint_forces)
        {
            let value = gravity + row.iter().zip(q.iter()).map(|(a, b)| a * b).sum::<f64>();
            let load = &mut joints[f.joint];
            match f.component {
                JointComponent::Vertical => load.vertical_n = Some(value),
                JointComponent::ForeAft => load.fore_aft_n = Some(value),
                JointComponent::RollMoment => load.roll_moment_nm = Some(value),
            }
        }
        Ok(StaticEquilibrium {
            total_weight: self.numeric.total_weight,
            joints,
            contact_loads,
            deflections: self
                .derivation
                .coordinates
                .iter()
                .zip(q.iter())
                .map(|(c, v)| (c.name.clone(), *v))
                .collect(),
        })
    }
}
