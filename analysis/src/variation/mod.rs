//! Parameter variation: sweeps, optimisation and sensitivities over a study's cases.
//!
//! The pipeline: [`spec`] reads the study file's variation sections (design variables,
//! sampling, objective, constraints, optimiser); [`engine`] evaluates one variant — the
//! objective's cases and the constraints at one parameter set — on a compiled model
//! ([`engine::Generated`], for the models bundled with ridegen) or on any model file
//! ([`engine::Interpreted`]); [`sweep`] runs a sampling design in parallel, streaming,
//! resumable and shardable; [`optimize`] runs multi-start bounded Nelder–Mead
//! ([`nelder_mead`]); [`sensitivity`] computes `∂ln J/∂ln p` exactly through the symbolic
//! matrices and checks it by finite differences; the command line (`ridegen-cli`) writes the summaries and plots.
//! [`sample`] holds the designs (grid, Latin hypercube, scrambled Halton, random).
//!
//! Which backend: a study whose model file is byte-for-byte one of the bundled models
//! (`models/*.yaml` as compiled into ridegen) runs on that model's generated, fixed-size
//! solvers; any other model file runs interpreted (the same equations, dense solves: slower,
//! same results to round-off, which `tests/variation.rs` checks).

pub mod engine;
pub mod nelder_mead;
pub mod optimize;
mod progress;
pub mod sample;
pub mod sensitivity;
pub mod spec;
pub mod sweep;

pub use progress::{NoProgress, Progress};

use engine::{Backend, Generated, Interpreted};

use crate::study::Study;

ridegen_macros::model!(
    TractorSemitrailer,
    "../models/tractor_semitrailer.yaml",
    runtime = ridegen_runtime
);
ridegen_macros::model!(
    TractorSuspendedCab,
    "../models/tractor_suspended_cab.yaml",
    runtime = ridegen_runtime
);
ridegen_macros::model!(
    QuarterCar,
    "../models/quarter_car.yaml",
    runtime = ridegen_runtime
);

/// The bundled models' files as compiled in.
const BUNDLED: [(&str, &str); 3] = [
    (
        "tractor_semitrailer",
        include_str!("../../../models/tractor_semitrailer.yaml"),
    ),
    (
        "tractor_suspended_cab",
        include_str!("../../../models/tractor_suspended_cab.yaml"),
    ),
    ("quarter_car", include_str!("../../../models/quarter_car.yaml")),
];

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
    /// A bundled model's generated solvers (its name).
    Generated(&'static str),
    /// The interpreted model.
    Interpreted,
}

impl std::fmt::Display for BackendKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BackendKind::Generated(n) => write!(f, "generated ({n}, compiled into ridegen)"),
            BackendKind::Interpreted => f.write_str("interpreted (dense solves)"),
        }
    }
}

/// The backend a study's model gets.
pub fn backend_kind(study: &Study) -> BackendKind {
    let text = std::fs::read_to_string(&study.model_path).unwrap_or_default();
    BUNDLED
        .iter()
        .find(|(_, t)| *t == text)
        .map_or(BackendKind::Interpreted, |(n, _)| BackendKind::Generated(n))
}

/// Runs `w` on the generated model if the study's model is a bundled one (and `interpreted` is
/// false), else on the interpreted model.
pub fn dispatch<W: WithBackend>(study: &Study, interpreted: bool, w: W) -> (W::Output, BackendKind) {
    let kind = if interpreted {
        BackendKind::Interpreted
    } else {
        backend_kind(study)
    };
    let out = match kind {
        BackendKind::Generated("tractor_semitrailer") => w.run(Generated::<
            TractorSemitrailer,
            { TractorSemitrailer::DOF },
            { TractorSemitrailer::INPUTS },
            { TractorSemitrailer::OUTPUTS },
        >::new(
            |p: &mut TractorSemitrailerParams, n, v| p.set(n, v).is_ok(),
        )),
        BackendKind::Generated("tractor_suspended_cab") => w.run(Generated::<
            TractorSuspendedCab,
            { TractorSuspendedCab::DOF },
            { TractorSuspendedCab::INPUTS },
            { TractorSuspendedCab::OUTPUTS },
        >::new(
            |p: &mut TractorSuspendedCabParams, n, v| p.set(n, v).is_ok(),
        )),
        BackendKind::Generated(_) => w.run(Generated::<
            QuarterCar,
            { QuarterCar::DOF },
            { QuarterCar::INPUTS },
            { QuarterCar::OUTPUTS },
        >::new(|p: &mut QuarterCarParams, n, v| {
            p.set(n, v).is_ok()
        })),
        BackendKind::Interpreted => w.run(Interpreted::new(&study.derivation)),
    };
    (out, kind)
}
