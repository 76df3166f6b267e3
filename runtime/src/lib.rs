#![cfg_attr(not(feature = "std"), no_std)]
//! # ridegen-runtime
//!
//! Numerics on derived ride models: modal analysis and static equilibrium today; fixed-size
//! generated solvers, frequency response, time stepping and ride-comfort evaluation build on
//! it. The runtime knows nothing of YAML or of the symbolic engine: it takes matrices.
//!
//! Conventions: SI units throughout; M, C, K symmetric N×N with M positive definite; the
//! equations are `M q̈ + C q̇ + K q = Kq r + Cq ṙ`.

pub mod balance;
pub mod fixed_modes;
pub mod float;
pub mod frequency;
pub mod lanes;
pub mod linalg;
pub mod metrics;
pub mod modal_response;
pub mod model;
#[cfg(feature = "std")]
pub mod modes;
pub mod nonlinear;
pub mod road;
#[cfg(feature = "std")]
pub mod sparse;
#[cfg(feature = "std")]
pub mod statics;
#[cfg(feature = "std")]
pub mod tape;
pub mod time;
pub mod weighting;

pub use model::{Matrices, Model, Nonlinear, OutputMaps};
/// Re-exported so generated code names one nalgebra version.
pub use nalgebra;
