//! The one validation of a model at a parameter set.
//!
//! Every interface that evaluates a model at values other than the file's — the command line's
//! `--set`, a study's loads, Python's `load(set=)`, an FMU's tunable parameters, the sides of a
//! `diff` — and `check` at the file's values run the same checks through
//! [`Derivation::validate`]:
//!
//! 1. masses, inertias, stiffnesses and damping coefficients are positive, and every body's
//!    pitch–roll inertia tensor is positive definite (`I_xy² < I_x I_y`) — [`fields`], which
//!    the loader also runs at the file's values so that these problems come with the file's
//!    other problems in one run;
//! 2. every quantity an analysis evaluates (M, C, K, Kq, Cq, the output maps, gravity, the
//!    contacts and their stations, the time-domain laws) is a finite number, matrix entries
//!    and output coefficients within the solvers' range;
//! 3. the time-domain laws are physical (a damper dissipates, a stop's gap is positive);
//! 4. K has no mechanism, and K and the dynamic stiffness at the band's ends
//!    ([`CONDITIONING_HZ`](crate::derive::CONDITIONING_HZ)) are not ill-conditioned.
//!
//! A diagnostic is located in the model file (at the parameter's declaration, or at the key
//! whose value is wrong) and names the parameters involved with their values and lines. Its
//! message is a *body* that depends only on the values, prefixed with where the overridden
//! values came from: `origin(name)` says it for a parameter whose value is not the file's
//! (`"--set k_1=1e200"`, `"load 'low' (studies/x.yaml:12:5)"`, `"set={'k_1': 1e200}"`,
//! `"fmi3SetFloat64 k_1"`), and the message is `with <origins>: <body>`. At the file's values
//! (`origin` always `None`) the message is the body alone, so the same value gives the same
//! body from every interface.

use crate::derive::{Derivation, short};
use crate::diagnostics::{Diagnostic, Note, Severity};
use crate::spec::{Field, Model, Parameter, ParameterSet};

/// Where a parameter's value came from when it is not the file's; `None`: the file's value.
pub type Origin<'a> = &'a dyn Fn(&str) -> Option<String>;

/// The origin of every value at the file's parameter values: none.
pub fn file_values(_: &str) -> Option<String> {
    None
}

impl Derivation {
    /// Every check `check` makes, at `params`: see the [module](crate::validate) documentation.
    /// Empty when the model is usable at these values; otherwise the errors, each located in
    /// the model file, naming the parameters, and prefixed with their `origin`.
    pub fn validate(&self, params: &ParameterSet, origin: Origin) -> Vec<Diagnostic> {
        let mut diags = fields(&self.model, params, origin);
        if diags.iter().any(|d| d.severity == Severity::Error) {
            // A negative mass or stiffness makes every later check's words wrong.
            return diags;
        }
        crate::derive::numeric_checks(self, params, origin, &mut diags);
        diags
    }
}

/// Step 1 of the validation, which needs no derivation: every mass, inertia, stiffness and
/// damping coefficient is positive at `params`, and every body's pitch–roll inertia tensor is
/// positive definite. Located at the key whose value is wrong.
pub fn fields(model: &Model, params: &ParameterSet, origin: Origin) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (f, what, v) in model.non_positive_fields(params) {
        // `-0` is zero to a reader.
        let v = if v == 0.0 { 0.0 } else { v };
        let names = symbols(f);
        let involved = if names.len() == 1 && names[0] == f.text.trim() {
            // `mass: m_w`: the message names it already.
            String::new()
        } else {
            involved(model, params, &names)
        };
        out.push(Diagnostic {
            severity: Severity::Error,
            file: model.file.clone(),
            pos: f.pos,
            path: f.path.clone(),
            message: format!(
                "{}{what} must be positive, but '{}' is {v}{involved}",
                prefix(model, &names, origin),
                f.text
            ),
            hint: Some(format!(
                "no sign convention of the format (docs/model-format.md) makes a {what} negative or zero; \
                 check the value{} where it is declared",
                if names.len() == 1 {
                    format!(" of '{}'", names[0])
                } else {
                    "s".to_string()
                }
            )),
            notes: declared(model, &names)
                .into_iter()
                .filter_map(|p| {
                    Some(Note {
                        pos: p.pos?,
                        message: format!("'{}' is declared here", p.name),
                    })
                })
                .collect(),
        });
    }
    for b in &model.bodies {
        let (Some(iy), Some(ix), Some(field)) = (&b.pitch_inertia, &b.roll_inertia, &b.inertia_xy) else {
            continue;
        };
        let eval = |f: &Field| f.expr.eval(&|s| params.lookup(s)).ok();
        if let (Some(iy_v), Some(ix_v), Some(ixy)) = (eval(iy), eval(ix), eval(field))
            && iy_v > 0.0
            && ix_v > 0.0
            && ixy * ixy >= ix_v * iy_v
        {
            let mut names = symbols(field);
            for f in [iy, ix] {
                for s in symbols(f) {
                    if !names.contains(&s) {
                        names.push(s);
                    }
                }
            }
            out.push(Diagnostic {
                severity: Severity::Error,
                file: model.file.clone(),
                pos: field.pos,
                path: field.path.clone(),
                message: format!(
                    "{}the product of inertia {} kg*m^2 of body '{}' is at least √(I_x I_y) = {} kg*m^2 in magnitude, so the inertia tensor is not positive definite{}",
                    prefix(model, &names, origin),
                    short(ixy),
                    b.name,
                    short((ix_v * iy_v).sqrt()),
                    involved(model, params, &names)
                ),
                hint: Some("check the value and its sign convention: I_xy = ∫ (x − x_g)(y − y_g) dm".into()),
                notes: Vec::new(),
            });
        }
    }
    out
}

/// The parameter names in a field's expression.
fn symbols(f: &Field) -> Vec<String> {
    f.expr.symbols().iter().map(|s| s.name().to_string()).collect()
}

/// `with <origins>: ` for the parameters `names` whose values are not the file's; if none of
/// them is overridden but others are, every override's origin (the problem may be the
/// overrides' doing, through a term that names no overridden parameter); empty at the file's
/// values.
pub(crate) fn prefix(model: &Model, names: &[String], origin: Origin) -> String {
    fn add(origins: &mut Vec<String>, o: String) {
        if !origins.contains(&o) {
            origins.push(o);
        }
    }
    let mut origins: Vec<String> = Vec::new();
    for n in names {
        if let Some(o) = origin(n) {
            add(&mut origins, o);
        }
    }
    if origins.is_empty() {
        for p in &model.parameters {
            if let Some(o) = origin(&p.name) {
                add(&mut origins, o);
            }
        }
    }
    if origins.is_empty() {
        String::new()
    } else {
        format!("with {}: ", origins.join(", "))
    }
}

/// `; parameters involved: k_1 = 1e200 N/m (line 12), …` (empty if `names` has no parameter).
pub(crate) fn involved(model: &Model, params: &ParameterSet, names: &[String]) -> String {
    let listed: Vec<String> = declared(model, names)
        .iter()
        .map(|p| {
            let v = params.get(&p.name).unwrap_or(p.value);
            match p.pos {
                Some(pos) => format!(
                    "{} = {} {} (line {})",
                    p.name,
                    short(v),
                    p.dimension.si_unit(),
                    pos.line
                ),
                None => format!("{} = {} {}", p.name, short(v), p.dimension.si_unit()),
            }
        })
        .collect();
    if listed.is_empty() {
        String::new()
    } else {
        format!("; parameters involved: {}", listed.join(", "))
    }
}

fn declared<'m>(model: &'m Model, names: &[String]) -> Vec<&'m Parameter> {
    names
        .iter()
        .filter_map(|n| model.parameters.iter().find(|p| &p.name == n))
        .collect()
}

/// A diagnostic about the values of `names`: `body` with the origin prefix and the parameters
/// involved, located at the declaration of the most extreme of them (the one farthest from 1
/// in orders of magnitude).
pub(crate) fn parameter_diagnostic(
    model: &Model,
    params: &ParameterSet,
    origin: Origin,
    names: &[String],
    body: String,
    hint: &str,
) -> Diagnostic {
    let found = declared(model, names);
    let extreme = found.iter().filter(|p| p.pos.is_some()).max_by(|a, b| {
        let mag = |p: &Parameter| params.get(&p.name).map_or(0.0, |v| v.abs().log10().abs());
        mag(a).total_cmp(&mag(b))
    });
    Diagnostic {
        severity: Severity::Error,
        file: model.file.clone(),
        pos: extreme.and_then(|p| p.pos).unwrap_or_default(),
        path: extreme.map_or_else(String::new, |p| format!("parameters.{}", p.name)),
        message: format!(
            "{}{body}{}",
            prefix(model, names, origin),
            involved(model, params, names)
        ),
        hint: Some(hint.into()),
        notes: Vec::new(),
    }
}
