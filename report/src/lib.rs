//! # ridegen-report
//!
//! Compute a report once, render it many times: every JSON document ridegen prints or writes,
//! as a type ([`json`], the contract), the functions that build each from the analysis
//! results, and the text and Markdown renderings of them. The command line prints these
//! documents and Python serialises the same ones, so both interfaces give the same numbers
//! under the same keys.
//!
//! A model's review card ([`card`]), the comparison of two versions of a model ([`diff`]), a
//! study's report, table and CSV ([`study`]), the summaries of sweeps, optimisations and
//! sensitivities ([`variation`]), the ISO 2631:1978 boundaries the study report draws
//! ([`boundary`]).
//!
//! This crate depends on no CLI, plotting or terminal crate (`cargo tree -p ridegen-report -e
//! normal`): the plots and the progress bar are the CLI's.

pub mod boundary;
pub mod card;
pub mod diff;
pub mod json;
pub mod model;
pub mod ride;
pub mod study;
pub mod variation;
