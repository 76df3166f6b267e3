//! Reports for people and scripts: a model's review card ([`card`]), the comparison of two
//! versions of a model ([`diff`]), a study's report, CSV and plots ([`study`]), the
//! summaries of sweeps, optimisations and sensitivities ([`variation`]), the
//! ISO 2631:1978 boundaries the study report draws ([`boundary`]), and every JSON document
//! ridegen prints or writes, as a type ([`json`]).

pub mod boundary;
pub mod card;
pub mod diff;
pub mod json;
pub mod study;
pub mod variation;
