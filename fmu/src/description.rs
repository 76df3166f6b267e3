//! `modelDescription.xml` (FMI 3.0, co-simulation) of a model, and the FMU's other metadata:
//! the model identifier and the instantiation token.
//!
//! The XML is written by hand: the document is small and flat (a header, unit definitions,
//! one element per variable, the model structure), every attribute value goes through
//! [`escape`], and the tests parse the result back. An XML crate would add a dependency for
//! what `escape` does.

use crate::variables::{FmiUnit, Role, Variables};
use ridegen_model_spec::spec::ParameterSet;
use std::fmt::Write;

/// What the description says besides the model itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The FMU's `modelIdentifier` (the shared library's file name without `.so`).
    pub model_identifier: String,
    /// The instantiation token ([`instantiation_token`]).
    pub token: String,
    /// The default experiment's communication step, s.
    pub step_size: f64,
    /// The default experiment's stop time, s.
    pub stop_time: f64,
}

/// The model identifier of a model name: a C identifier (letters, digits, `_`; not starting
/// with a digit), as FMI requires of the shared library's name.
pub fn model_identifier(name: &str) -> String {
    let mut id: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if id.is_empty() || id.starts_with(|c: char| c.is_ascii_digit()) {
        id.insert_str(0, "ridegen_");
    }
    id
}

/// The instantiation token of an FMU whose resources hold `model` (the YAML) and `starts` (the
/// start values file): a 64-bit FNV-1a hash of both, so the library refuses resources that
/// are not the ones the description was written for.
pub fn instantiation_token(model: &[u8], starts: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in model.iter().chain(&[0xff]).chain(starts) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{{ridegen-{h:016x}}}")
}

/// The start values file of `resources/` ([`crate::instance::STARTS_FILE`]): one
/// `NAME=VALUE` line per parameter, SI, in Rust's shortest round-trip digits, so the library
/// starts from exactly the values the description states.
pub fn start_values(params: &ParameterSet) -> String {
    params
        .names()
        .iter()
        .zip(params.values())
        .map(|(n, v)| format!("{n}={}\n", double(*v)))
        .collect()
}

/// Escapes text for an XML attribute value in double quotes. Characters XML 1.0 does not
/// allow (controls other than tab, newline, return) become `?`.
pub fn escape(text: &str) -> String {
    let mut s = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&apos;"),
            '\t' => s.push_str("&#9;"),
            '\n' => s.push_str("&#10;"),
            '\r' => s.push_str("&#13;"),
            c if (c as u32) < 0x20 || c == '\u{fffe}' || c == '\u{ffff}' => s.push('?'),
            c => s.push(c),
        }
    }
    s
}

/// An f64 as `xs:double`: Rust's shortest round-trip digits (`17790.0`, `1e-5`).
fn double(v: f64) -> String {
    format!("{v:?}")
}

/// The document. `params` are the start values of the parameters (the model's defaults with
/// any `--set` applied), in the model's declared order.
pub fn model_description(
    model_name: &str,
    description: Option<&str>,
    variables: &Variables,
    params: &ParameterSet,
    options: &Options,
) -> String {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = write!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{}""#,
        escape(model_name),
        escape(&options.token)
    );
    if let Some(d) = description {
        let _ = write!(x, r#" description="{}""#, escape(d.trim()));
    }
    let _ = writeln!(
        x,
        r#" generationTool="ridegen {}" variableNamingConvention="flat">"#,
        env!("CARGO_PKG_VERSION")
    );
    // One doStep is one Newmark step of the communication step size; a changed size rebuilds
    // the recurrence, so any positive size is accepted.
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="false" canSerializeFMUState="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" hasEventMode="false" canReturnEarlyAfterIntermediateUpdate="false" providesIntermediateUpdate="false"/>"#,
        escape(&options.model_identifier)
    );
    let mut units: Vec<&FmiUnit> = Vec::new();
    for u in variables.list.iter().filter_map(|v| v.unit.as_ref()) {
        if !units.iter().any(|k| k.name == u.name) {
            units.push(u);
        }
    }
    x.push_str("  <UnitDefinitions>\n");
    for u in &units {
        let mut base = String::new();
        for (sym, e) in [("kg", u.kg), ("m", u.m), ("s", u.s), ("rad", u.rad)] {
            if e != 0 {
                let _ = write!(base, r#" {sym}="{e}""#);
            }
        }
        let _ = writeln!(
            x,
            r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#,
            escape(&u.name)
        );
    }
    x.push_str("  </UnitDefinitions>\n");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0.0" stopTime="{}" stepSize="{}"/>"#,
        double(options.stop_time),
        double(options.step_size)
    );
    x.push_str("  <ModelVariables>\n");
    for v in &variables.list {
        let (causality, variability, start) = match v.role {
            Role::Time => ("independent", "continuous", None),
            Role::Parameter(i) => ("parameter", "tunable", Some(params.values()[i])),
            Role::Elevation(_) | Role::ElevationRate(_) => ("input", "continuous", Some(0.0)),
            Role::Output(_) => ("output", "continuous", None),
        };
        let _ = write!(
            x,
            r#"    <Float64 name="{}" valueReference="{}" description="{}" causality="{causality}" variability="{variability}""#,
            escape(&v.name),
            v.value_reference,
            escape(&v.description)
        );
        if let Some(s) = start {
            let _ = write!(x, r#" start="{}""#, double(s));
        }
        if let Some(u) = &v.unit {
            let _ = write!(x, r#" unit="{}""#, escape(&u.name));
        }
        x.push_str("/>\n");
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let outputs: Vec<u32> = variables
        .list
        .iter()
        .filter(|v| matches!(v.role, Role::Output(_)))
        .map(|v| v.value_reference)
        .collect();
    // No `dependencies` attribute: every output depends on every input (through the implicit
    // step, also the displacement outputs) and parameter.
    for vr in &outputs {
        let _ = writeln!(x, r#"    <Output valueReference="{vr}"/>"#);
    }
    for vr in &outputs {
        let _ = writeln!(x, r#"    <InitialUnknown valueReference="{vr}"/>"#);
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers_are_c_identifiers() {
        assert_eq!(model_identifier("tractor_semitrailer"), "tractor_semitrailer");
        assert_eq!(model_identifier("quarter car-2"), "quarter_car_2");
        assert_eq!(model_identifier("9dof"), "ridegen_9dof");
        assert_eq!(model_identifier(""), "ridegen_");
    }

    #[test]
    fn escaping_covers_the_markup_characters() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>\n\u{1}"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;&#10;?"
        );
    }

    #[test]
    fn the_token_depends_on_both_resources() {
        let t = instantiation_token(b"model: a", b"m=1");
        assert_ne!(t, instantiation_token(b"model: b", b"m=1"));
        assert_ne!(t, instantiation_token(b"model: a", b"m=2"));
        assert_ne!(t, instantiation_token(b"model: am=1", b""));
        assert_eq!(t, instantiation_token(b"model: a", b"m=1"));
    }
}
