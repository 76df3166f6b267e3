//! The FMU's variables: one list, computed from the derivation, that both the
//! modelDescription.xml writer and the shared library use, so their value references cannot
//! disagree.
//!
//! Value references, in this order:
//!
//! | value reference | variable | causality, variability |
//! |---|---|---|
//! | 0 | `time` | independent, continuous |
//! | 1 … P | the model's parameters, declared order | parameter, tunable |
//! | P+1 … P+R | `r_<contact>`, road elevation at each contact, m | input, continuous |
//! | P+R+1 … P+2R | `rd_<contact>`, its rate dr/dt, m/s | input, continuous |
//! | P+2R+1 … P+2R+O | the model's outputs, declared order | output, continuous |

use ridegen_model_spec::derive::Derivation;
use ridegen_model_spec::spec::Model;
use ridegen_model_spec::units::{Dimension, Unit};

/// What a value reference stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The independent variable.
    Time,
    /// Parameter `i` of the model (declared order).
    Parameter(usize),
    /// Elevation `r` of contact `j`.
    Elevation(usize),
    /// Elevation rate `ṙ` of contact `j`.
    ElevationRate(usize),
    /// Output `k` of the derivation.
    Output(usize),
}

/// An SI unit as FMI describes it: a name and the exponents of the base units.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FmiUnit {
    /// The unit's name (`N/m`, `m/s^2`, `rad`).
    pub name: String,
    /// Exponent of kg.
    pub kg: i8,
    /// Exponent of m.
    pub m: i8,
    /// Exponent of s.
    pub s: i8,
    /// Exponent of rad.
    pub rad: i8,
}

impl FmiUnit {
    fn of(dimension: Dimension, name: String) -> FmiUnit {
        FmiUnit {
            name,
            kg: dimension.mass,
            m: dimension.length,
            s: dimension.time,
            rad: 0,
        }
    }

    fn radian() -> FmiUnit {
        FmiUnit {
            name: "rad".into(),
            kg: 0,
            m: 0,
            s: 0,
            rad: 1,
        }
    }
}

/// One variable of the FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// The value reference.
    pub value_reference: u32,
    /// The name (unique).
    pub name: String,
    /// What it is.
    pub role: Role,
    /// Its SI unit; `None` when dimensionless.
    pub unit: Option<FmiUnit>,
    /// Description for people.
    pub description: String,
}

/// Every variable, in value-reference order (the value reference is the index).
#[derive(Debug, Clone, PartialEq)]
pub struct Variables {
    /// The variables.
    pub list: Vec<Variable>,
    /// Parameters P.
    pub parameters: usize,
    /// Contacts R.
    pub contacts: usize,
    /// Outputs O.
    pub outputs: usize,
}

/// The SI unit of an SI unit string as the derivation writes it (`m`, `m/s^2`, `N`, `rad`).
fn unit_of(text: &str, dimension: Dimension) -> Option<FmiUnit> {
    let angle = matches!(text.trim(), "rad" | "deg" | "°" | "degree" | "degrees");
    if angle {
        Some(FmiUnit::radian())
    } else if dimension == Dimension::NONE {
        None
    } else {
        Some(FmiUnit::of(dimension, dimension.si_unit()))
    }
}

/// The unit of an output, whose unit text the derivation writes in SI (`m/s^2`, `N`, `rad`,
/// `rad/s`, `rad/s^2`): an angular one keeps its radians (FMI's `rad` exponent; without it a
/// roll acceleration would be declared `s^-2`).
fn output_unit(text: &str, dimension: Dimension) -> Option<FmiUnit> {
    let t = text.trim();
    let (numerator, denominator) = t.split_once('/').unwrap_or((t, ""));
    let radians = |part: &str| part.split('*').filter(|f| f.trim() == "rad").count() as i8;
    let rad = radians(numerator) - radians(denominator);
    if rad == 0 {
        return unit_of(t, dimension);
    }
    let mut unit = FmiUnit::of(dimension, t.to_string());
    unit.rad = rad;
    Some(unit)
}

/// A parameter's description: what it is, where its value comes from, whether it is assumed.
fn parameter_description(p: &ridegen_model_spec::spec::Parameter) -> String {
    let mut parts = Vec::new();
    if let Some(d) = &p.description {
        parts.push(d.clone());
    }
    if let Some(s) = &p.source {
        parts.push(format!("source: {s}"));
    }
    if p.assumed {
        parts.push("assumed".into());
    }
    if let Some(n) = &p.note {
        parts.push(format!("note: {n}"));
    }
    if p.pos.is_none() && parts.is_empty() {
        parts.push("gravitational acceleration (statics only; no effect on the dynamics)".into());
    }
    if parts.is_empty() {
        format!("parameter {} (unit in the model file: {})", p.name, p.unit)
    } else {
        parts.join("; ")
    }
}

impl Variables {
    /// The variables of `derivation` (of `model`). Errors: two variables with the same name
    /// (a parameter named like an input `r_<contact>` or an output), which FMI forbids.
    pub fn of(model: &Model, derivation: &Derivation) -> Result<Variables, String> {
        let mut list = Vec::new();
        let mut push = |name: String, role: Role, unit: Option<FmiUnit>, description: String| {
            let value_reference = list.len() as u32;
            list.push(Variable {
                value_reference,
                name,
                role,
                unit,
                description,
            });
        };
        push(
            "time".into(),
            Role::Time,
            Some(FmiUnit::of(Dimension::TIME, "s".into())),
            "simulation time".into(),
        );
        for (i, p) in model.parameters.iter().enumerate() {
            push(
                p.name.clone(),
                Role::Parameter(i),
                unit_of(&p.unit, p.dimension),
                parameter_description(p),
            );
        }
        let length = || Some(FmiUnit::of(Dimension::LENGTH, "m".into()));
        let rate = || Some(FmiUnit::of(Dimension::new(0, 1, -1), "m/s".into()));
        for (j, c) in derivation.inputs.iter().enumerate() {
            push(
                format!("r_{}", c.name),
                Role::Elevation(j),
                length(),
                format!("road elevation under contact {} (up positive)", c.name),
            );
        }
        for (j, c) in derivation.inputs.iter().enumerate() {
            push(
                format!("rd_{}", c.name),
                Role::ElevationRate(j),
                rate(),
                format!("rate dr/dt of the road elevation under contact {}", c.name),
            );
        }
        for (k, o) in derivation.outputs.iter().enumerate() {
            let dimension = Unit::parse(o.unit).map_or(Dimension::NONE, |u| u.dimension);
            push(
                o.name.clone(),
                Role::Output(k),
                output_unit(o.unit, dimension),
                format!("{} ({})", o.kind.name().replace('_', " "), o.unit),
            );
        }
        let mut seen = std::collections::HashMap::new();
        for v in &list {
            if let Some(first) = seen.insert(v.name.as_str(), v.role) {
                return Err(format!(
                    "two FMU variables would be named '{}' ({first:?} and {:?}); FMI needs unique \
                     names — rename the parameter or output in the model",
                    v.name, v.role
                ));
            }
        }
        Ok(Variables {
            list,
            parameters: model.parameters.len(),
            contacts: derivation.inputs.len(),
            outputs: derivation.outputs.len(),
        })
    }

    /// The variable of a value reference.
    pub fn get(&self, value_reference: u32) -> Option<&Variable> {
        self.list.get(value_reference as usize)
    }
}
