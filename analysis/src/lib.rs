//! # ridegen-analysis
//!
//! Ride-comfort analysis of any ridegen model: the stage between the solvers
//! (`ridegen-runtime`) and the reports and command line (`ridegen-cli`).
//!
//! - [`interpreted`]: a derived model evaluated at a parameter set as nalgebra matrices, with
//!   modes and static equilibrium (the reference path every faster one is tested against).
//! - [`response`]: frequency-domain ride response — road PSD, wheelbase filtering, ISO 2631-1
//!   weighted r.m.s.
//! - [`simulate`]: the time-domain response on a seeded road realisation.
//! - [`two_track`]: roads with a profile per wheel track (partially coherent), for models with
//!   contacts off the centre line.
//! - [`study`]: study files (roads × loads × speeds, reference values) and their runner.
//! - [`variation`]: sweeps, optimisation and sensitivities over a study's cases.
//! - [`output`]: atomic file writes.
//!
//! The crate has no command-line, plotting or terminal dependency; progress is reported
//! through [`progress::Progress`], which the command line implements with a progress bar.

pub mod cases;
pub mod diff;
pub mod engine;
pub mod front;
pub mod interpreted;
pub mod number;
pub mod output;
pub mod planned;
pub mod progress;
pub mod response;
pub mod simulate;
pub mod study;
pub mod two_track;
pub mod variation;
