//! Parameter variation: sweeps, optimisation and sensitivities over a study's cases.
//!
//! The pipeline: [`spec`] reads the study file's variation sections (design variables,
//! sampling, objective, constraints, optimiser); [`engine`] evaluates one variant — the
//! objective's cases and the constraints at one parameter set — on any [`Backend`];
//! [`sweep`] runs a sampling design in parallel, streaming, resumable and shardable;
//! [`optimize`] runs multi-start bounded Nelder–Mead ([`nelder_mead`]); [`sensitivity`]
//! computes `∂ln J/∂ln p` exactly through the symbolic matrices and checks it by finite
//! differences; the command line (`ridegen-cli`) writes the summaries and plots. [`sample`]
//! holds the designs (grid, Latin hypercube, scrambled Halton, random).
//!
//! Which backend: every model file runs on its run-time plan ([`crate::planned`]: the solver
//! the code generator would emit for it, built when the study is loaded), whether it is a
//! bundled model or a file ridegen has never seen; `--interpreted` runs the dense reference.
//! From Rust, any `model!` type runs the same code through [`engine::Generated`].

pub mod engine;
pub mod nelder_mead;
pub mod optimize;
pub mod sample;
pub mod sensitivity;
pub mod spec;
pub mod sweep;

pub use crate::progress::{NoProgress, Progress};

use crate::engine::{Backend, Interpreted};
use crate::planned::Planned;
use crate::study::Study;

/// Something to run with whichever backend suits the study's model.
pub trait WithBackend {
    /// The result.
    type Output;
    /// Runs with `backend`.
    fn run<B: Backend + Sync>(self, backend: B) -> Self::Output;
}

/// Which backend [`dispatch`] chose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackendKind {
    /// The run-time plan of the model file: the generated code's elimination order, fill and
    /// arithmetic, executed from schedules ([`crate::planned`]).
    Planned,
    /// The interpreted model (dense LU), on request.
    Interpreted,
}

impl std::fmt::Display for BackendKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BackendKind::Planned => {
                f.write_str("planned (the model's specialised solver, built at load time)")
            }
            BackendKind::Interpreted => f.write_str("interpreted (dense solves)"),
        }
    }
}

/// Runs `w` on the study's model: its run-time plan, or the interpreted reference when
/// `interpreted` (or if the plan cannot be built, which the error says).
pub fn dispatch<W: WithBackend>(
    study: &Study,
    interpreted: bool,
    w: W,
) -> Result<(W::Output, BackendKind), String> {
    if interpreted {
        return Ok((
            w.run(Interpreted::new(&study.derivation)),
            BackendKind::Interpreted,
        ));
    }
    let planned = Planned::from_derivation(&study.derivation).map_err(|e| e.to_string())?;
    Ok((w.run(planned), BackendKind::Planned))
}
