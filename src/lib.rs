//! # ridegen-cli
//!
//! The top of ridegen's pipeline: plots and the `ridegen` command line over
//! `ridegen-analysis`, printing the documents `ridegen-report` builds.
//!
//! | stage | crate |
//! |---|---|
//! | spec → derive (YAML, units, exact Lagrangian derivation) | `ridegen-model-spec` |
//! | codegen (a derivation → specialised Rust) | `ridegen-codegen`, `ridegen-macros` (`model!`) |
//! | runtime (fixed-size solvers, ISO weightings and roads) | `ridegen-runtime` |
//! | embedding facade (`model!` + runtime) | `ridegen` |
//! | analysis (response, studies, sweeps, optimisation, sensitivities) | `ridegen-analysis` |
//! | report (every JSON document as a type, its builder and its text and Markdown) | `ridegen-report` |
//! | plots, CLI | `ridegen-cli` (this crate; the binary is `ridegen`) |

pub mod plot;
pub mod progress;
pub mod report;
