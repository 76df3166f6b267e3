//! # ridegen
//!
//! Vehicle ride models from YAML: exact Lagrangian derivation of the equations of motion,
//! fast solvers and ride-comfort analysis.
//!
//! The pipeline, one crate per stage:
//!
//! | stage | crate | re-exported as |
//! |---|---|---|
//! | spec → derive | `ridegen-model-spec` | [`spec`] (and [`model_spec`]) |
//! | solve, evaluate | `ridegen-runtime` | [`runtime`] |
//! | codegen (compile time) | `ridegen-macros` | (macros, see the codegen issue) |
//!
//! [`interpreted`] joins the first two: a derived model evaluated at a parameter set as
//! nalgebra matrices, with modes and static equilibrium. [`analysis`] computes the
//! frequency-domain ride response (road PSD, wheelbase filtering, ISO 2631-1 weighted r.m.s.),
//! [`simulate`] the time-domain one, and [`study`] runs study files (roads × loads × speeds)
//! into reports. The `ridegen` binary is a thin CLI over them.

// `ridegen::model!` expands to `::ridegen::…` paths; this lets the crate use it on its own
// bundled models (the variation backends).
extern crate self as ridegen;

pub use ridegen_macros::model;
pub use ridegen_model_spec as model_spec;
pub use ridegen_runtime as runtime;

/// The model format and derivation (re-export of `ridegen-model-spec`).
pub mod spec {
    pub use ridegen_model_spec::derive::{Derivation, derive};
    pub use ridegen_model_spec::spec::*;
}

pub mod analysis;
pub mod interpreted;
pub mod output;
pub mod plot;
pub mod simulate;
pub mod study;
pub mod variation;
