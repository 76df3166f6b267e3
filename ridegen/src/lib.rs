//! # ridegen
//!
//! Vehicle ride models from YAML, compiled into your crate: `model!` reads a model file at
//! compile time, derives its equations of motion exactly and generates a parameter struct and
//! fixed-size, allocation-free solvers for it; [`runtime`] holds the generic solvers they
//! plug into (frequency response, modes, statics, Newmark time stepping, ISO 2631-1
//! weightings, ISO 8608 roads).
//!
//! This crate is what an embedder depends on, and all it carries: the proc macro and the
//! runtime. The analyses (studies, sweeps, optimisation, sensitivities) are in
//! `ridegen-analysis`, which runs any model — a `model!` type or a model file read at run
//! time — through one evaluation engine; the command line is `ridegen-cli`.
//!
//! ```ignore
//! ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml"); // path from CARGO_MANIFEST_DIR
//! use ridegen::runtime::Model;
//! let m = TractorSemitrailer::matrices(&TractorSemitrailerParams::default());
//! ```
#![cfg_attr(not(feature = "std"), no_std)]

pub use ridegen_macros::model;
pub use ridegen_runtime as runtime;
