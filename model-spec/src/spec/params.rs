//! Parameter values: the numbers that go into the exact equations at evaluation time.

use super::Model;
use crate::suggest::did_you_mean;
use crate::symbolic::Symbol;
use crate::units::{Dimension, Unit};
use rustc_hash::FxHashMap as HashMap;
use std::fmt;

/// SI values for every parameter of a model, defaults from the YAML, overridable by name.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSet {
    names: Vec<String>,
    values: Vec<f64>,
    dimensions: Vec<Dimension>,
    index: HashMap<String, usize>,
    /// Derived parameters (`expr:`) and their definitions: not settable.
    derived: Vec<(String, String)>,
}

/// Why an override was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum SetError {
    /// No parameter has this name.
    Unknown {
        /// The name given.
        name: String,
        /// The closest parameter name, if any is close.
        suggestion: Option<String>,
    },
    /// The text is not `NAME=VALUE [UNIT]`.
    Malformed(String),
    /// The value is not a finite number.
    BadValue {
        /// Parameter.
        name: String,
        /// The text given.
        text: String,
    },
    /// The unit's dimension does not match the parameter's.
    WrongDimension {
        /// Parameter.
        name: String,
        /// The unit given.
        unit: String,
        /// What the parameter needs.
        expected: Dimension,
        /// What the unit is.
        found: Dimension,
    },
    /// The parameter is derived from others (`expr:`).
    Derived {
        /// Parameter.
        name: String,
        /// Its definition.
        definition: String,
    },
    /// The value cannot be computed with (its SI value overflows, underflows or is subnormal).
    Unusable {
        /// Parameter.
        name: String,
        /// The text given.
        text: String,
        /// Why.
        problem: String,
    },
    /// The unit is not understood.
    BadUnit {
        /// Parameter.
        name: String,
        /// Parser message.
        message: String,
    },
}

impl fmt::Display for SetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetError::Unknown { name, suggestion } => {
                write!(f, "unknown parameter '{name}'")?;
                if let Some(s) = suggestion {
                    write!(f, " — did you mean '{s}'?")?;
                }
                Ok(())
            }
            SetError::Malformed(t) => write!(f, "expected NAME=VALUE [UNIT], got '{t}'"),
            SetError::BadValue { name, text } => {
                write!(f, "value '{text}' for parameter '{name}' is not a finite number")
            }
            SetError::WrongDimension {
                name,
                unit,
                expected,
                found,
            } => write!(
                f,
                "unit '{unit}' is {} but parameter '{name}' is {} (e.g. {})",
                found.describe(),
                expected.describe(),
                expected.si_unit()
            ),
            SetError::Unusable { name, text, problem } => {
                write!(f, "value '{text}' for parameter '{name}' {problem}")
            }
            SetError::BadUnit { name, message } => write!(f, "parameter '{name}': {message}"),
            SetError::Derived { name, definition } => write!(
                f,
                "parameter '{name}' is derived ({name} = {definition}); set the parameters it is computed from"
            ),
        }
    }
}

impl std::error::Error for SetError {}

impl ParameterSet {
    /// The model's default values.
    pub fn from_model(model: &Model) -> ParameterSet {
        let names: Vec<String> = model.parameters.iter().map(|p| p.name.clone()).collect();
        let index = names.iter().enumerate().map(|(i, n)| (n.clone(), i)).collect();
        ParameterSet {
            values: model.parameters.iter().map(|p| p.value).collect(),
            dimensions: model.parameters.iter().map(|p| p.dimension).collect(),
            names,
            index,
            derived: model
                .derived_parameters
                .iter()
                .map(|(n, e)| (n.clone(), e.to_text()))
                .collect(),
        }
    }

    /// Parameter names in declared order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Values (SI) in declared order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The value of a parameter.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.index.get(name).map(|&i| self.values[i])
    }

    /// Value lookup by symbol, for [`Expr::eval`](crate::symbolic::Expr::eval).
    pub fn lookup(&self, s: &Symbol) -> Option<f64> {
        self.get(s.name())
    }

    /// Makes this set equal to `other` (the same model's), reusing its storage: the values are
    /// copied; a set of another model is replaced whole.
    pub fn reset_to(&mut self, other: &ParameterSet) {
        if self.names == other.names {
            self.values.copy_from_slice(&other.values);
        } else {
            self.clone_from(other);
        }
    }

    /// Sets a parameter to an SI value.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), SetError> {
        let Some(&i) = self.index.get(name) else {
            return Err(self.unknown(name));
        };
        if !value.is_finite() {
            return Err(SetError::BadValue {
                name: name.into(),
                text: value.to_string(),
            });
        }
        self.values[i] = value;
        Ok(())
    }

    /// Applies `NAME=VALUE [UNIT]` (e.g. `m_s=17790`, `k_1=400 N/mm`); without a unit the value
    /// is SI.
    pub fn apply(&mut self, assignment: &str) -> Result<(), SetError> {
        let (name, rhs) = assignment
            .split_once('=')
            .ok_or_else(|| SetError::Malformed(assignment.into()))?;
        let name = name.trim();
        let Some(&i) = self.index.get(name) else {
            return Err(self.unknown(name));
        };
        let rhs = rhs.trim();
        let split = rhs
            .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
            .unwrap_or(rhs.len());
        let (number, unit) = rhs.split_at(split);
        let value: f64 = number.trim().parse().map_err(|_| SetError::BadValue {
            name: name.into(),
            text: rhs.into(),
        })?;
        let unit = unit.trim();
        let factor = if unit.is_empty() {
            1.0
        } else {
            let u = Unit::parse(unit).map_err(|e| SetError::BadUnit {
                name: name.into(),
                message: e.message,
            })?;
            if u.dimension != self.dimensions[i] {
                return Err(SetError::WrongDimension {
                    name: name.into(),
                    unit: unit.into(),
                    expected: self.dimensions[i],
                    found: u.dimension,
                });
            }
            u.to_si
        };
        let si = value * factor;
        if value.is_finite()
            && let Some(problem) = crate::units::unusable_number(value, factor)
        {
            return Err(SetError::Unusable {
                name: name.into(),
                text: rhs.into(),
                problem,
            });
        }
        if !(value.is_finite() && si.is_finite()) {
            // Name what was typed, not the overflowed SI value.
            return Err(SetError::BadValue {
                name: name.into(),
                text: rhs.into(),
            });
        }
        self.set(name, si)
    }

    fn unknown(&self, name: &str) -> SetError {
        if let Some((n, definition)) = self.derived.iter().find(|(n, _)| n == name) {
            return SetError::Derived {
                name: n.clone(),
                definition: definition.clone(),
            };
        }
        SetError::Unknown {
            name: name.into(),
            suggestion: did_you_mean(name, self.names.iter().map(String::as_str)).map(str::to_string),
        }
    }
}
