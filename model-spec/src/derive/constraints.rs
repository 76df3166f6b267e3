//! Constraint elimination: joints and the fore-aft treatment as `A q_full = 0`, solved exactly
//! for the dependent coordinates.

use super::kinematics::{Kinematics, Lin};
use crate::diagnostics::{Diagnostic, Severity};
use crate::kinds::JointComponent;
use crate::spec::{CoordinateId, ForeAft, Model, Motion};
use crate::symbolic::Expr;
use crate::yaml::Pos;

/// Where a constraint comes from, for diagnostics.
struct Origin {
    what: String,
    pos: Pos,
    path: String,
}

struct Row {
    lin: Lin,
    origin: Origin,
    /// The joint component the row constrains (None: the fore-aft treatment).
    joint: Option<(usize, JointComponent)>,
}

/// A constraint row as solved: the row of `A` over the full coordinates, what it constrains,
/// and the full coordinate it was solved for (its pivot).
pub(crate) struct SolvedRow {
    pub lin: Lin,
    pub joint: Option<(usize, JointComponent)>,
    pub pivot: usize,
}

/// The solved constraints: `q_dep = Σ coefficient · q_indep`.
pub(crate) struct Solution {
    pub independent: Vec<CoordinateId>,
    pub dependent: Vec<CoordinateId>,
    /// For every full coordinate, its expression in the independent ones.
    map: Vec<Vec<Expr>>,
    /// The rows of `A q_full = 0`, in order, with their pivots.
    pub rows: Vec<SolvedRow>,
}

impl Solution {
    /// Coefficients of the independent coordinates of a full-coordinate linear form.
    pub fn reduce(&self, l: &Lin) -> Vec<Expr> {
        let mut out = vec![Expr::zero(); self.independent.len()];
        for (c, row) in l.0.iter().zip(&self.map) {
            if c.is_zero() {
                continue;
            }
            for (o, r) in out.iter_mut().zip(row) {
                if !r.is_zero() {
                    *o = &*o + &(c * r);
                }
            }
        }
        out
    }
}

fn constraint_rows(model: &Model, kin: &Kinematics) -> Vec<Row> {
    let mut rows = Vec::new();
    for row in crate::kinds::joint::constraint_rows(model, kin) {
        let joint = &model.joints[row.joint];
        rows.push(Row {
            lin: row.lin,
            origin: Origin {
                what: format!(
                    "the {} component of joint '{}'",
                    row.component.name().replace('_', "-"),
                    joint.name
                ),
                pos: joint.pos,
                path: format!("joints.{}", joint.name),
            },
            joint: Some((row.joint, row.component)),
        });
    }
    // A roll-coupled joint: the two bodies' roll angles are equal; the row's multiplier is the
    // roll moment.
    for row in crate::kinds::joint::roll_rows(model, kin) {
        let joint = &model.joints[row.joint];
        rows.push(Row {
            lin: row.lin,
            origin: Origin {
                what: format!("the roll coupling of joint '{}'", joint.name),
                pos: joint.pos,
                path: format!("joints.{}.roll", joint.name),
            },
            joint: Some((row.joint, row.component)),
        });
    }
    let fore_aft_bodies: Vec<usize> = (0..model.bodies.len())
        .filter(|&i| model.bodies[i].has(Motion::ForeAft))
        .collect();
    if let Some(&lead) = fore_aft_bodies.first() {
        match model.fore_aft {
            ForeAft::Momentum => {
                // Σ m x = 0: bodies and the axles they carry (axles move fore-aft with the parent CG).
                let mut lin = Lin(vec![Expr::zero(); kin.full().len()]);
                for &b in &fore_aft_bodies {
                    let mut m = model.bodies[b].mass.expr.clone();
                    for axle in model.axles.iter().filter(|a| a.body == b) {
                        m = &m + &axle.mass.expr;
                    }
                    let x = kin.coordinate(CoordinateId::Body(b, Motion::ForeAft));
                    for (l, c) in lin.0.iter_mut().zip(&x.0) {
                        if !c.is_zero() {
                            *l = &*l + &(&m * c);
                        }
                    }
                }
                rows.push(Row {
                    lin,
                    origin: Origin {
                        what: "conservation of fore-aft momentum".into(),
                        pos: model.fore_aft_pos,
                        path: "fore_aft".into(),
                    },
                    joint: None,
                });
            }
            ForeAft::Locked => rows.push(Row {
                lin: kin.coordinate(CoordinateId::Body(lead, Motion::ForeAft)),
                origin: Origin {
                    what: format!("the locked fore-aft motion of '{}'", model.bodies[lead].name),
                    pos: model.fore_aft_pos,
                    path: "fore_aft".into(),
                },
                joint: None,
            }),
            ForeAft::Free => {}
        }
    }
    rows
}

/// Preference for which coordinate a constraint eliminates when the model does not declare
/// its coordinates: fore-aft first, then bounce, then pitch, later bodies first (so a trailer's
/// bounce, not the tractor's, follows from the fifth wheel).
fn preference(model: &Model) -> Vec<CoordinateId> {
    let mut p = Vec::new();
    for m in [Motion::ForeAft, Motion::Bounce, Motion::Pitch, Motion::Roll] {
        for b in (0..model.bodies.len()).rev() {
            if model.bodies[b].has(m) {
                p.push(CoordinateId::Body(b, m));
            }
        }
    }
    p
}

fn error(
    diags: &mut Vec<Diagnostic>,
    model: &Model,
    pos: Pos,
    path: &str,
    message: String,
    hint: Option<String>,
) {
    diags.push(Diagnostic {
        severity: Severity::Error,
        file: model.file.clone(),
        pos,
        path: path.to_string(),
        message,
        hint,
        notes: Vec::new(),
    });
}

/// Solves the constraints. Returns `None` (with diagnostics) when they are redundant, do not
/// fit the declared coordinates, or leave a declared-dependent coordinate undetermined.
pub(crate) fn solve(model: &Model, kin: &Kinematics, diags: &mut Vec<Diagnostic>) -> Option<Solution> {
    let full = kin.full().to_vec();
    let rows = constraint_rows(model, kin);
    let declared: Option<Vec<CoordinateId>> = model
        .coordinates
        .as_ref()
        .map(|c| c.iter().map(|l| l.value).collect());
    // Candidate pivots in order of preference.
    let candidates: Vec<CoordinateId> = match &declared {
        // Not declared: the documented preference first (so the coordinate reported as
        // undetermined is the one the user left out), then any other in model order.
        Some(d) => {
            let mut c: Vec<CoordinateId> = preference(model).into_iter().filter(|c| !d.contains(c)).collect();
            let rest: Vec<CoordinateId> = full
                .iter()
                .copied()
                .filter(|x| !d.contains(x) && !c.contains(x))
                .collect();
            c.extend(rest);
            c
        }
        None => preference(model),
    };
    let col = |id: CoordinateId| full.iter().position(|f| *f == id);

    // Gauss–Jordan: each accepted row is normalised so its pivot entry is 1 and the pivot is
    // eliminated from every other accepted row.
    let mut reduced: Vec<(usize, Vec<Expr>)> = Vec::new(); // (pivot column, row)
    let mut solved_rows: Vec<SolvedRow> = Vec::new();
    let mut ok = true;
    for row in rows {
        let mut r = row.lin.0.clone();
        for (p, prow) in &reduced {
            let f = r[*p].clone();
            if !f.is_zero() {
                for (x, y) in r.iter_mut().zip(prow) {
                    if !y.is_zero() {
                        *x = &*x - &(&f * y);
                    }
                }
            }
        }
        if r.iter().all(Expr::is_zero) {
            error(
                diags,
                model,
                row.origin.pos,
                &row.origin.path,
                format!(
                    "{} removes nothing: it follows from the other constraints or involves no motion",
                    row.origin.what
                ),
                Some("remove the joint, or give the bodies the motions it constrains".into()),
            );
            ok = false;
            continue;
        }
        let pivot = candidates
            .iter()
            .filter_map(|&c| col(c))
            .find(|&c| !r[c].is_zero());
        let Some(p) = pivot else {
            let involved: Vec<String> = full
                .iter()
                .zip(&r)
                .filter(|(_, e)| !e.is_zero())
                .map(|(id, _)| model.coordinate_name(*id))
                .collect();
            error(
                diags,
                model,
                row.origin.pos,
                &row.origin.path,
                format!(
                    "{} ties declared coordinates together ({}), so they are not independent",
                    row.origin.what,
                    involved.join(", ")
                ),
                Some(format!(
                    "remove one of {} from `coordinates`",
                    involved.join(", ")
                )),
            );
            ok = false;
            continue;
        };
        let pivot_value = r[p].clone();
        let r: Vec<Expr> = match r
            .iter()
            .map(|e| e.div(&pivot_value))
            .collect::<Result<Vec<_>, _>>()
        {
            Ok(r) => r,
            Err(_) => {
                ok = false;
                continue;
            }
        };
        for (_, prow) in reduced.iter_mut() {
            let f = prow[p].clone();
            if !f.is_zero() {
                for (x, y) in prow.iter_mut().zip(&r) {
                    if !y.is_zero() {
                        *x = &*x - &(&f * y);
                    }
                }
            }
        }
        reduced.push((p, r));
        solved_rows.push(SolvedRow {
            lin: row.lin,
            joint: row.joint,
            pivot: p,
        });
    }
    if !ok {
        return None;
    }
    let dependent_cols: Vec<usize> = reduced.iter().map(|(p, _)| *p).collect();
    let independent: Vec<CoordinateId> = match &declared {
        Some(d) => {
            let undetermined: Vec<CoordinateId> = candidates
                .iter()
                .copied()
                .filter(|c| col(*c).is_some_and(|i| !dependent_cols.contains(&i)))
                .collect();
            if !undetermined.is_empty() {
                let names: Vec<String> = undetermined.iter().map(|c| model.coordinate_name(*c)).collect();
                let (pos, path) = model
                    .coordinates
                    .as_ref()
                    .and_then(|c| c.first())
                    .map_or((Pos::default(), "coordinates".to_string()), |l| {
                        (l.pos, "coordinates".to_string())
                    });
                error(
                    diags,
                    model,
                    pos,
                    &path,
                    format!(
                        "{} {} neither a declared coordinate nor fixed by a constraint",
                        names.join(", "),
                        if names.len() == 1 { "is" } else { "are" }
                    ),
                    Some(format!("add {} to `coordinates`", names.join(", "))),
                );
                return None;
            }
            d.clone()
        }
        None => full
            .iter()
            .enumerate()
            .filter(|(i, _)| !dependent_cols.contains(i))
            .map(|(_, c)| *c)
            .collect(),
    };
    // Listed in model order (bodies, then motions), whatever the pivot order was.
    let mut sorted_cols = dependent_cols.clone();
    sorted_cols.sort_unstable();
    let dependent: Vec<CoordinateId> = sorted_cols.iter().map(|&i| full[i]).collect();
    // Expression of every full coordinate in the independent ones.
    let map = full
        .iter()
        .enumerate()
        .map(|(i, id)| {
            if let Some((_, r)) = reduced.iter().find(|(p, _)| *p == i) {
                // q_p + Σ_j r_j q_j = 0 over the independent j.
                independent
                    .iter()
                    .map(|ind| col(*ind).map_or(Expr::zero(), |j| r[j].neg()))
                    .collect()
            } else {
                independent
                    .iter()
                    .map(|ind| if ind == id { Expr::one() } else { Expr::zero() })
                    .collect()
            }
        })
        .collect();
    Some(Solution {
        independent,
        dependent,
        map,
        rows: solved_rows,
    })
}
