//! Physical dimensions and unit conversion.
//!
//! Every model field knows its dimension (a spring stiffness is a force per length, M·T⁻²); every
//! parameter states its unit. Values are converted to SI once, at load time, and all further
//! computation is in SI: kg, m, s, N, rad. A field whose expression has the wrong dimension is a
//! located error, not a silent mistake.
//!
//! Unit syntax: products of units separated by `*`, `·` or a space, an optional exponent (`^2`,
//! `²`, `³`, `^-1`), and at most one `/`: everything after it is in the denominator
//! (`N*s/m`, `kg*m^2`, `kN/mm`, `m/s^2`). The paper's spellings `Ns/m`, `N.s/m` and `kgm^2` are
//! accepted as written. `1` or `-` is dimensionless.

use std::fmt;

/// A dimension as integer exponents of mass, length and time (angles are dimensionless).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Dimension {
    /// Exponent of mass.
    pub mass: i8,
    /// Exponent of length.
    pub length: i8,
    /// Exponent of time.
    pub time: i8,
}

impl Dimension {
    /// Dimensionless (also angles).
    pub const NONE: Dimension = Dimension::new(0, 0, 0);
    /// kg.
    pub const MASS: Dimension = Dimension::new(1, 0, 0);
    /// m.
    pub const LENGTH: Dimension = Dimension::new(0, 1, 0);
    /// s.
    pub const TIME: Dimension = Dimension::new(0, 0, 1);
    /// kg·m² (pitch inertia).
    pub const INERTIA: Dimension = Dimension::new(1, 2, 0);
    /// N/m = kg·s⁻² (spring stiffness).
    pub const STIFFNESS: Dimension = Dimension::new(1, 0, -2);
    /// N·s/m = kg·s⁻¹ (viscous damping).
    pub const DAMPING: Dimension = Dimension::new(1, 0, -1);
    /// m/s² (acceleration, gravity).
    pub const ACCELERATION: Dimension = Dimension::new(0, 1, -2);
    /// N.
    pub const FORCE: Dimension = Dimension::new(1, 1, -2);
    /// m/s (a damper table's velocities).
    pub const VELOCITY: Dimension = Dimension::new(0, 1, -1);

    /// A dimension from its exponents.
    pub const fn new(mass: i8, length: i8, time: i8) -> Dimension {
        Dimension { mass, length, time }
    }

    /// Product of two dimensions.
    pub fn times(self, o: Dimension) -> Dimension {
        Dimension::new(
            self.mass.saturating_add(o.mass),
            self.length.saturating_add(o.length),
            self.time.saturating_add(o.time),
        )
    }

    /// Quotient of two dimensions.
    pub fn per(self, o: Dimension) -> Dimension {
        Dimension::new(
            self.mass.saturating_sub(o.mass),
            self.length.saturating_sub(o.length),
            self.time.saturating_sub(o.time),
        )
    }

    /// Integer power.
    pub fn pow(self, n: i32) -> Dimension {
        let p = |e: i8| (i32::from(e) * n).clamp(i32::from(i8::MIN), i32::from(i8::MAX)) as i8;
        Dimension::new(p(self.mass), p(self.length), p(self.time))
    }

    /// A name engineers recognise, for error messages ("a stiffness (kg·s⁻²)").
    pub fn describe(self) -> String {
        let named = match self {
            Dimension::NONE => Some("dimensionless"),
            Dimension::MASS => Some("a mass"),
            Dimension::LENGTH => Some("a length"),
            Dimension::TIME => Some("a time"),
            Dimension::INERTIA => Some("an inertia"),
            Dimension::STIFFNESS => Some("a stiffness"),
            Dimension::DAMPING => Some("a damping coefficient"),
            Dimension::ACCELERATION => Some("an acceleration"),
            Dimension::FORCE => Some("a force"),
            Dimension::VELOCITY => Some("a velocity"),
            _ => None,
        };
        match named {
            Some("dimensionless") => "dimensionless".to_string(),
            Some(n) => format!("{n} ({self})"),
            None => format!("{self}"),
        }
    }

    /// A typical SI unit for this dimension, for hints.
    pub fn si_unit(self) -> String {
        match self {
            Dimension::STIFFNESS => "N/m".into(),
            Dimension::DAMPING => "N*s/m".into(),
            Dimension::INERTIA => "kg*m^2".into(),
            Dimension::FORCE => "N".into(),
            Dimension::ACCELERATION => "m/s^2".into(),
            Dimension::VELOCITY => "m/s".into(),
            Dimension::NONE => "1".into(),
            _ => self.to_string(),
        }
    }
}

impl fmt::Display for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if *self == Dimension::NONE {
            return f.write_str("1");
        }
        let mut parts = Vec::new();
        for (sym, e) in [("kg", self.mass), ("m", self.length), ("s", self.time)] {
            match e {
                0 => {}
                1 => parts.push(sym.to_string()),
                _ => parts.push(format!("{sym}^{e}")),
            }
        }
        f.write_str(&parts.join("*"))
    }
}

/// A parsed unit: its dimension and the factor that converts a value in this unit to SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// Dimension of the unit.
    pub dimension: Dimension,
    /// Multiply a value in this unit by `to_si` to get SI.
    pub to_si: f64,
}

/// Why a unit string was not understood.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnitError {
    /// What went wrong, for people.
    pub message: String,
    /// A suggestion, when there is one.
    pub hint: Option<String>,
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Base units and the SI factor of each (prefixes are spelled out: the list is short and an
/// explicit table avoids surprises such as `mm` parsed as milli-metre vs `ms`).
const BASE_UNITS: &[(&str, Dimension, f64)] = &[
    ("kg", Dimension::MASS, 1.0),
    ("g", Dimension::MASS, 1e-3),
    ("t", Dimension::MASS, 1e3),
    ("m", Dimension::LENGTH, 1.0),
    ("mm", Dimension::LENGTH, 1e-3),
    ("cm", Dimension::LENGTH, 1e-2),
    ("km", Dimension::LENGTH, 1e3),
    ("s", Dimension::TIME, 1.0),
    ("ms", Dimension::TIME, 1e-3),
    ("min", Dimension::TIME, 60.0),
    ("h", Dimension::TIME, 3600.0),
    ("N", Dimension::FORCE, 1.0),
    ("kN", Dimension::FORCE, 1e3),
    ("Hz", Dimension::new(0, 0, -1), 1.0),
    ("rad", Dimension::NONE, 1.0),
    ("deg", Dimension::NONE, std::f64::consts::PI / 180.0),
];

/// Whole spellings accepted as written (the paper's and common shorthand).
const ALIASES: &[(&str, &str)] = &[
    ("Ns/m", "N*s/m"),
    ("N.s/m", "N*s/m"),
    ("kNs/m", "kN*s/m"),
    ("kgm^2", "kg*m^2"),
    ("kgm2", "kg*m^2"),
    ("kgm²", "kg*m^2"),
    ("tm^2", "t*m^2"),
    ("km/h", "km/h"),
];

/// Why a number cannot be computed with, if it cannot: `value · to_si` (the SI value) must be
/// finite, and neither underflow to 0 nor fall among the subnormal numbers (magnitude below
/// `f64::MIN_POSITIVE` ≈ 2.2e-308), where ratios and logarithms of it overflow. Every number
/// read from a model or study file, or given with `--set`, passes this rule.
pub fn unusable_number(value: f64, to_si: f64) -> Option<String> {
    let si = value * to_si;
    if !value.is_finite() {
        Some("is not a finite number".into())
    } else if !si.is_finite() {
        Some(format!(
            "overflows to {si} in SI units, beyond the largest finite number (1.8e308)"
        ))
    } else if value != 0.0 && si == 0.0 {
        Some("underflows to 0 in SI units".into())
    } else if si != 0.0 && si.abs() < f64::MIN_POSITIVE {
        Some(format!(
            "is {si:e} in SI units, below the smallest normal number (2.2e-308): ratios and logarithms of it overflow"
        ))
    } else {
        None
    }
}

impl Unit {
    /// Parses a unit string such as `N/mm`, `kN*s/m`, `kg*m^2` or `t`.
    pub fn parse(text: &str) -> Result<Unit, UnitError> {
        let trimmed = text.trim();
        let spelled = ALIASES
            .iter()
            .find(|(alias, _)| *alias == trimmed)
            .map_or(trimmed, |(_, canonical)| canonical);
        if spelled.is_empty() || spelled == "1" || spelled == "-" {
            return Ok(Unit {
                dimension: Dimension::NONE,
                to_si: 1.0,
            });
        }
        let (num, den) = match spelled.split_once('/') {
            Some((n, d)) => (n, Some(d)),
            None => (spelled, None),
        };
        let strip = |s: &str| s.trim().trim_start_matches('(').trim_end_matches(')').to_string();
        let mut unit = Unit {
            dimension: Dimension::NONE,
            to_si: 1.0,
        };
        let num = strip(num);
        if num != "1" {
            unit = unit.times(parse_product(&num, text)?);
        }
        if let Some(den) = den {
            if den.contains('/') {
                return Err(UnitError {
                    message: format!("unit '{text}' has more than one '/'"),
                    hint: Some("write the denominator as a product, e.g. kg/(m*s)".into()),
                });
            }
            let d = parse_product(&strip(den), text)?;
            unit = unit.times(d.powi(-1));
        }
        Ok(unit)
    }

    fn times(self, o: Unit) -> Unit {
        Unit {
            dimension: self.dimension.times(o.dimension),
            to_si: self.to_si * o.to_si,
        }
    }

    fn powi(self, n: i32) -> Unit {
        Unit {
            dimension: self.dimension.pow(n),
            to_si: self.to_si.powi(n),
        }
    }
}

fn parse_product(s: &str, whole: &str) -> Result<Unit, UnitError> {
    let mut unit = Unit {
        dimension: Dimension::NONE,
        to_si: 1.0,
    };
    let normalised = s.replace(['·', ' '], "*");
    for factor in normalised.split('*').filter(|f| !f.is_empty()) {
        unit = unit.times(parse_factor(factor, whole)?);
    }
    Ok(unit)
}

fn parse_factor(factor: &str, whole: &str) -> Result<Unit, UnitError> {
    let (base, exp) = if let Some((b, e)) = factor.split_once('^') {
        let e = e.trim_start_matches('(').trim_end_matches(')');
        let n: i32 = e.parse().map_err(|_| UnitError {
            message: format!("bad exponent '{e}' in unit '{whole}'"),
            hint: Some("exponents are integers, e.g. m^2 or s^-1".into()),
        })?;
        (b, n)
    } else if let Some(b) = factor.strip_suffix('²') {
        (b, 2)
    } else if let Some(b) = factor.strip_suffix('³') {
        (b, 3)
    } else {
        (factor, 1)
    };
    match BASE_UNITS.iter().find(|(name, _, _)| *name == base) {
        Some((_, dim, f)) => Ok(Unit {
            dimension: dim.pow(exp),
            to_si: f.powi(exp),
        }),
        None => {
            let names: Vec<&str> = BASE_UNITS.iter().map(|(n, _, _)| *n).collect();
            // A known unit followed by digits (`mm2`, `s2`) is a power written without `^`.
            let digits = base.trim_end_matches(|c: char| c.is_ascii_digit());
            let power = (digits.len() < base.len() && names.contains(&digits))
                .then(|| format!("did you mean '{digits}^{}'?", &base[digits.len()..]));
            let hint = power
                .or_else(|| {
                    crate::suggest::did_you_mean(base, names.iter().copied())
                        .map(|s| format!("did you mean '{s}'?"))
                })
                .or_else(|| Some(format!("known units: {}", names.join(", "))));
            let message = if base == whole.trim() {
                format!("unknown unit '{base}'")
            } else {
                format!("unknown unit '{base}' in '{whole}'")
            };
            Err(UnitError { message, hint })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn si(text: &str) -> (Dimension, f64) {
        let u = Unit::parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        (u.dimension, u.to_si)
    }

    #[test]
    fn engineering_units_convert_to_si() {
        assert_eq!(si("N/mm"), (Dimension::STIFFNESS, 1e3));
        assert_eq!(si("kN/m"), (Dimension::STIFFNESS, 1e3));
        assert_eq!(si("N/m"), (Dimension::STIFFNESS, 1.0));
        assert_eq!(si("t"), (Dimension::MASS, 1e3));
        assert_eq!(si("mm"), (Dimension::LENGTH, 1e-3));
        assert_eq!(si("Ns/m"), (Dimension::DAMPING, 1.0));
        assert_eq!(si("N*s/m"), (Dimension::DAMPING, 1.0));
        assert_eq!(si("kN·s/m"), (Dimension::DAMPING, 1e3));
        assert_eq!(si("kgm^2"), (Dimension::INERTIA, 1.0));
        assert_eq!(si("kg*m²"), (Dimension::INERTIA, 1.0));
        assert_eq!(si("t*m^2"), (Dimension::INERTIA, 1e3));
        assert_eq!(si("m/s^2"), (Dimension::ACCELERATION, 1.0));
        assert_eq!(si("1"), (Dimension::NONE, 1.0));
        let (d, f) = si("km/h");
        assert_eq!(d, Dimension::new(0, 1, -1));
        assert!((f - 1.0 / 3.6).abs() < 1e-15);
    }

    #[test]
    fn unknown_units_suggest() {
        let e = Unit::parse("N/mn").unwrap_err();
        assert_eq!(e.message, "unknown unit 'mn' in 'N/mn'");
        assert!(e.hint.unwrap().contains("'m"));
        assert!(Unit::parse("m^x").is_err());
        // The whole unit is not repeated; a power without `^` is suggested as one.
        let e = Unit::parse("kgs").unwrap_err();
        assert_eq!(e.message, "unknown unit 'kgs'");
        assert_eq!(e.hint.as_deref(), Some("did you mean 'kg'?"));
        let e = Unit::parse("N/mm2").unwrap_err();
        assert_eq!(e.message, "unknown unit 'mm2' in 'N/mm2'");
        assert_eq!(e.hint.as_deref(), Some("did you mean 'mm^2'?"));
        assert!(Unit::parse("N/m/s").is_err());
    }
}
