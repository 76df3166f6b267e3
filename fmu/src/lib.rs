//! ridegen as an FMI 3.0 co-simulation FMU.
//!
//! One shared library serves every model: `ridegen fmu MODEL --out FILE.fmu` ships the model
//! file and its parameters' start values in the FMU's `resources/`, and this library, as
//! `binaries/x86_64-linux/<modelIdentifier>.so`, reads and derives them at instantiation
//! ([`instance::Instance`]) and steps them with the recurrence `ridegen simulate` uses
//! ([`ridegen_analysis::simulate::DenseStepper`]), one Newmark step per `fmi3DoStep`.
//!
//! - [`variables`]: the FMU's variables and value references (shared by the writer and the
//!   library);
//! - [`description`]: `modelDescription.xml`, the model identifier, the instantiation token;
//! - [`instance`]: one instance in safe Rust (state machine, lazy implicit step, tunable
//!   parameters);
//! - [`abi`]: the C entry points.
//!
//! `docs/fmi.md` is the user's guide.

pub mod abi;
pub mod description;
pub mod instance;
pub mod variables;
