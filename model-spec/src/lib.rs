//! # ridegen-model-spec
//!
//! The model half of ridegen, in pipeline order:
//!
//! - [`yaml`]: serde-saphyr reads the YAML into a located tree;
//! - [`reader`]: the located-tree reader every format uses (typed getters, one wording,
//!   every problem accumulated as a located diagnostic);
//! - [`spec`]: the model format — schema, names, units and dimensions, every problem a located
//!   [`Diagnostic`](diagnostics::Diagnostic);
//! - [`symbolic`]: a small exact engine (rational coefficients, parameter symbols);
//! - [`derive`](mod@derive): kinematics, constraint elimination and Lagrange's equations → exact M, C, K,
//!   road-input and output matrices, plus their evaluation at a parameter set.
//!
//! This crate knows nothing of syn, quote or proc_macro (codegen lives elsewhere) and nothing
//! of nalgebra (numerics live in `ridegen-runtime`). Loading never panics.
//!
//! ```
//! let model = ridegen_model_spec::spec::load(
//!     "model: quarter\nparameters:\n  m: {value: 300, unit: kg, source: test}\n  k: {value: 20, unit: kN/m, source: test}\n  kt: {value: 200, unit: kN/m, source: test}\n  mu: {value: 40, unit: kg, source: test}\nbodies:\n  body: {mass: m, motions: [bounce]}\naxles:\n  wheel: {body: body, x: 0, mass: mu, suspension: {stiffness: k}, tire: {stiffness: kt}}\n",
//!     "quarter.yaml",
//! ).unwrap();
//! let d = ridegen_model_spec::derive::derive(&model).unwrap();
//! assert_eq!(d.stiffness.get(0, 0).to_text(), "k");
//! ```

pub mod bench_models;
pub mod derive;
pub mod diagnostics;
pub mod kinds;
pub mod reader;
pub mod source;
pub mod spec;
pub mod suggest;
pub mod symbolic;
pub mod units;
pub mod validate;
pub mod yaml;
