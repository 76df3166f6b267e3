//! Reports for people and scripts. The typed documents, their builders and their text and
//! Markdown renderings are the `ridegen-report` crate, re-exported here; this module adds what
//! draws: a study's plots and writer ([`study`]) and the `diff` PSD plot ([`diff`]).

pub use ridegen_report::{boundary, card, json, model, ride, variation};

pub mod diff;
pub mod study;
