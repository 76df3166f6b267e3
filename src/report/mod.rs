//! Reports for people and scripts: a study's report, CSV and plots ([`study`]), the
//! summaries of sweeps, optimisations and sensitivities ([`variation`]), and the
//! ISO 2631:1978 boundaries the study report draws ([`boundary`]).

pub mod boundary;
pub mod study;
pub mod variation;
