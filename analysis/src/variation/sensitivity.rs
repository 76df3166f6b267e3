//! Normalised local sensitivities `S_p = ∂ln J / ∂ln p` of the objective `J` to every model
//! parameter, at the baseline (the model's values, with each load's overrides).
//!
//! # Exact derivatives through the symbolic matrices
//!
//! The derivation holds `M, C, K, Kq, Cq` and the output rows as exact expressions, so their
//! partial derivatives `∂M/∂p, …` are exact expressions too ([`differentiate`]). At each
//! frequency, with `A = K − ω²M + iωC`, `b = (Kq + iωCq) u`, `A X = b` and the output
//! `y = c X + d u`:
//!
//! `∂X = A⁻¹ (∂b − ∂A X)`, `∂y = ∂c X + c ∂X + ∂d u + (c A⁻¹ (Kq + iωCq) + d) ∂u`,
//!
//! where `∂u_j = −iω (∂d_j/∂p) / V · u_j` when `p` moves contact `j` (an axle station; the
//! derivation holds the stations as exact expressions, so `∂d_j/∂p` is exact too). Then `∂σ²/∂p = Σ_i w_i |W|² g_V 2 Re(ȳ ∂y)` and, per case,
//! `∂a/∂p = Gd ∂σ²/∂p / (2a)`. For the mean objective `J = Σ w_c a_c / Σ w_c`, scaling `p` by
//! the same factor in every case gives `S_p = Σ w_c p_c ∂a_c/∂p / Σ w_c a_c` (`p_c` the value
//! in use at case `c`'s load); for the worst case, the baseline's worst case's `S_p`.
//!
//! # Check
//!
//! [`finite_difference`] computes the same quantity by central differences in `ln p` on the
//! evaluation a sweep uses (step `h`: `(ln J(p e^h) − ln J(p e^{−h})) / 2h`); `ridegen
//! sensitivity` reports both and their largest difference, and a test holds them together.

use nalgebra::{Complex, DMatrix, DVector};
use ridegen_model_spec::derive::{Derivation, NumericModel, SymMatrix};
use ridegen_model_spec::spec::ParameterSet;
use ridegen_model_spec::symbolic::{Expr, Symbol};
use std::f64::consts::PI;

use super::engine::{Backend, CasePlan, EvalError, Workspace, evaluate, evaluate_scaled};
use super::spec::{Aggregate, VariationStudy};
use crate::engine::{Interpreted, Singular, frequency_loop_with};

/// The derivation with every matrix entry, output coefficient and gravity term replaced by its
/// partial derivative with respect to `s`.
pub fn differentiate(d: &Derivation, s: &Symbol) -> Derivation {
    let m = |x: &SymMatrix| SymMatrix {
        rows: x.rows,
        cols: x.cols,
        entries: x.entries.iter().map(|e| e.diff(s)).collect(),
    };
    let v = |x: &[Expr]| -> Vec<Expr> { x.iter().map(|e| e.diff(s)).collect() };
    let mut out = d.clone();
    for input in &mut out.inputs {
        input.station = input.station.diff(s);
    }
    out.mass = m(&d.mass);
    out.damping = m(&d.damping);
    out.stiffness = m(&d.stiffness);
    out.input_stiffness = m(&d.input_stiffness);
    out.input_damping = m(&d.input_damping);
    out.gravity_force = v(&d.gravity_force);
    for (o, src) in out.outputs.iter_mut().zip(&d.outputs) {
        o.displacement = v(&src.displacement);
        o.velocity = v(&src.velocity);
        o.acceleration = v(&src.acceleration);
        o.road = v(&src.road);
        o.road_rate = v(&src.road_rate);
    }
    for (c, src) in out.contacts.iter_mut().zip(&d.contacts) {
        c.tire_stiffness = src.tire_stiffness.diff(s);
        c.axle_displacement = v(&src.axle_displacement);
    }
    out.total_weight = d.total_weight.diff(s);
    out
}

/// One parameter's sensitivity.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSensitivity {
    /// Parameter.
    pub parameter: String,
    /// Its model value (SI).
    pub value: f64,
    /// Exact `∂ln J/∂ln p` (`None`: not derived, see [`exact`]).
    pub exact: Option<f64>,
    /// By central differences.
    pub finite_difference: f64,
}

fn dense(n: usize, m: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(n, m, v)
}

/// Parameters sensible to differentiate: every base parameter with a non-zero value.
pub fn parameters(v: &VariationStudy) -> Vec<(String, f64)> {
    let p = v.study.model.default_parameters();
    p.names()
        .iter()
        .zip(p.values())
        .filter(|(_, x)| **x != 0.0)
        .map(|(n, x)| (n.clone(), *x))
        .collect()
}

/// Per parameter, its derivative model's terms at one frequency: `∂A`, `∂(Kq + iωCq)` and the
/// objective row's `∂c`, `∂d`.
struct DerivativeAt {
    da: DMatrix<Complex<f64>>,
    dg: DMatrix<Complex<f64>>,
    dc: DVector<Complex<f64>>,
    dd: DVector<Complex<f64>>,
}

/// What the derivative solves at one frequency share across its speeds.
struct AtFrequency {
    /// The frequency's index in the grid.
    index: usize,
    /// The objective row on X: `Oq − ω²Oa + iωOv`.
    c: DVector<Complex<f64>>,
    /// The objective row on u: `Or + iωOrv`.
    dcoef: DVector<Complex<f64>>,
    /// `Kq + iωCq`.
    g_in: DMatrix<Complex<f64>>,
    /// Per parameter.
    terms: Vec<DerivativeAt>,
}

/// Exact sensitivities of the objective to each of `names`, at the baseline: the engine's loop
/// ([`frequency_loop_with`]) on the interpreted model, whose factor at each frequency also
/// solves every parameter's `∂X`, one solve per line of the road's tracks
/// ([`crate::cases`]: `σ² = Σ g Σ_ab Γ_ab Re(y_a ȳ_b)`, `∂σ² = Σ g Σ_ab Γ_ab 2 Re(ȳ_b ∂y_a)`).
///
/// `None` for a parameter that moves wheels across the road on an isotropic surface of
/// several lines: the coherence `Γ` depends on it, and its derivative is not derived (the
/// finite difference covers it). An objective at round-off level — the mean square of `y` below
/// `1e-20` of that of the sum of its terms' magnitudes, an output zero by structure in these
/// cases (a roll output on identical tracks) — is an error: its sensitivities would be noise.
pub fn exact(v: &VariationStudy, plan: &CasePlan, names: &[String]) -> Result<Vec<Option<f64>>, EvalError> {
    let study = &v.study;
    let d = &study.derivation;
    let nf = plan.points();
    let ns = plan.speeds_mps.len();
    let nl = plan.loads.len();
    let np = names.len();
    let r = plan.contacts;
    let objective = plan.tracked[0];
    let derivatives: Vec<Derivation> = names.iter().map(|n| differentiate(d, &Symbol::new(n))).collect();
    // σ² per unit Gd and its derivatives: [(load · ns + speed)], [(load · ns + speed) · np + k].
    let mut sigma2 = vec![0.0; nl * ns];
    let mut dsigma2 = vec![0.0; nl * ns * np];
    let mut in_use = vec![0.0; nl * np];
    let mut backend = Interpreted::new(d);
    let mut responses = [Complex::new(0.0, 0.0)];
    let lines = plan.inputs.lines.count();
    // The parameters the lines' positions depend on (the coherence's, when it has any).
    let lateral: Vec<bool> = names
        .iter()
        .map(|n| {
            lines > 1
                && plan.inputs.lines.coherence == crate::cases::Coherence::Isotropic
                && study.model.axles.iter().any(|a| {
                    a.wheels
                        .iter()
                        .any(|w| w.y.symbols().iter().any(|s| s.name() == n.as_str()))
                })
        })
        .collect();
    // The mean square of the sum of the terms' magnitudes, per (load · ns + speed).
    let mut gross2 = vec![0.0; nl * ns];
    // Per line of the current speed and frequency: y and every parameter's ∂y.
    let mut line_y = vec![Complex::new(0.0, 0.0); lines];
    let mut line_gross = vec![0.0; lines];
    let mut line_dy = vec![Complex::new(0.0, 0.0); lines * np];
    let mut sets: Vec<usize> = Vec::new();
    for (load, speeds) in &plan.load_speeds {
        let mut p: ParameterSet = study.model.default_parameters();
        for (n, x) in &plan.loads[*load] {
            p.set(n, *x).map_err(|e| EvalError(e.to_string()))?;
        }
        for (k, n) in names.iter().enumerate() {
            in_use[load * np + k] = p.get(n).unwrap_or(f64::NAN);
        }
        backend.prepare(&p, &[objective])?;
        let dn: Vec<NumericModel> = derivatives
            .iter()
            .map(|dd| dd.evaluate(&p).map_err(|e| EvalError(e.to_string())))
            .collect::<Result<_, _>>()?;
        // ∂d_j/∂p exactly: d_j = x_front − x_j, with the front contact the one ahead at `p`.
        let stations: Vec<f64> = d
            .inputs
            .iter()
            .map(|i| i.station.eval(&|s| p.lookup(s)))
            .collect::<Result<_, _>>()
            .map_err(|e| EvalError(format!("a contact station: {e}")))?;
        let front = (0..r).fold(0, |f, j| if stations[j] > stations[f] { j } else { f });
        let mut doffsets = vec![vec![0.0; r]; np];
        for (k, dd) in derivatives.iter().enumerate() {
            let dx: Vec<f64> = dd
                .inputs
                .iter()
                .map(|i| i.station.eval(&|s| p.lookup(s)))
                .collect::<Result<_, _>>()
                .map_err(|e| EvalError(format!("a contact station's derivative: {e}")))?;
            for j in 0..r {
                doffsets[k][j] = dx[front] - dx[j];
            }
        }
        let nm = &backend
            .model()
            .ok_or_else(|| EvalError("not prepared".into()))?
            .numeric;
        let (n, ri) = (nm.n, nm.r);
        let row = nm.outputs[objective].clone();
        let (kq, cq) = (dense(n, ri, &nm.input_stiffness), dense(n, ri, &nm.input_damping));
        // The frequency-only terms (the objective row `c`, `d`, the input matrix and every
        // parameter's derivatives), built once per frequency for all its speeds.
        let mut at_frequency: Option<AtFrequency> = None;
        let mut failed = None;
        sets.clear();
        for &s in speeds {
            sets.extend(plan.inputs.line_sets(s));
        }
        frequency_loop_with(
            &mut backend,
            &plan.frequencies,
            &plan.inputs.phasors,
            &sets,
            &mut responses,
            |b, k, i, h| {
                let (s, line, set) = (speeds[k / lines], k % lines, sets[k]);
                let w = 2.0 * PI * plan.frequencies[i];
                if at_frequency.as_ref().is_none_or(|a| a.index != i) {
                    let terms = dn
                        .iter()
                        .map(|dm| {
                            let drow = &dm.outputs[objective];
                            DerivativeAt {
                                da: DMatrix::from_fn(n, n, |p_, q| {
                                    Complex::new(
                                        dm.stiffness[p_ * n + q] - w * w * dm.mass[p_ * n + q],
                                        w * dm.damping[p_ * n + q],
                                    )
                                }),
                                dg: DMatrix::from_fn(n, ri, |p_, j| {
                                    Complex::new(
                                        dm.input_stiffness[p_ * ri + j],
                                        w * dm.input_damping[p_ * ri + j],
                                    )
                                }),
                                dc: DVector::from_fn(n, |p_, _| {
                                    Complex::new(
                                        drow.displacement[p_] - w * w * drow.acceleration[p_],
                                        w * drow.velocity[p_],
                                    )
                                }),
                                dd: DVector::from_fn(ri, |j, _| {
                                    Complex::new(drow.road[j], w * drow.road_rate[j])
                                }),
                            }
                        })
                        .collect();
                    at_frequency = Some(AtFrequency {
                        index: i,
                        c: DVector::from_fn(n, |p_, _| {
                            Complex::new(
                                row.displacement[p_] - w * w * row.acceleration[p_],
                                w * row.velocity[p_],
                            )
                        }),
                        dcoef: DVector::from_fn(ri, |j, _| Complex::new(row.road[j], w * row.road_rate[j])),
                        g_in: DMatrix::from_fn(n, ri, |p_, j| Complex::new(kq[(p_, j)], w * cq[(p_, j)])),
                        terms,
                    });
                }
                let Some(AtFrequency {
                    c,
                    dcoef,
                    g_in,
                    terms,
                    ..
                }) = &at_frequency
                else {
                    return;
                };
                let y = h[0];
                let g = plan.weights[i] * plan.shape[s * nf + i] * plan.objective_weighting[i];
                let u = DVector::from_iterator(ri, plan.inputs.phasors.at(set, i));
                let x = b.solution();
                line_y[line] = y;
                line_gross[line] = c
                    .iter()
                    .zip(x.iter())
                    .map(|(c, x)| c.norm() * x.norm())
                    .sum::<f64>()
                    + dcoef
                        .iter()
                        .zip(u.iter())
                        .map(|(d, u)| d.norm() * u.norm())
                        .sum::<f64>();
                let v_ = plan.speeds_mps[s];
                for (k, t) in terms.iter().enumerate() {
                    if lateral[k] {
                        continue;
                    }
                    let du = DVector::from_fn(ri, |j, _| Complex::new(0.0, -w * doffsets[k][j] / v_) * u[j]);
                    let db = &t.dg * &u + g_in * &du;
                    let Some(dx) = b.solve_factored(&(db - &t.da * x)) else {
                        failed.get_or_insert(plan.frequencies[i]);
                        return;
                    };
                    line_dy[line * np + k] = t.dc.dot(x) + c.dot(&dx) + t.dd.dot(&u) + dcoef.dot(&du);
                }
                if line + 1 < lines {
                    return;
                }
                // The quadratic form over the lines (`|y|²` and `2 Re(ȳ ∂y)` on one line).
                let gamma = plan.coherences.at(s, 0, i);
                let at = |a: usize, b_: usize| if lines == 1 { 1.0 } else { gamma[a * lines + b_] };
                let (mut sum, mut gross) = (0.0, 0.0);
                for (a, (ya, ga)) in line_y.iter().zip(&line_gross).enumerate() {
                    for (b_, (yb, gb)) in line_y.iter().zip(&line_gross).enumerate() {
                        let gab = at(a, b_);
                        sum += gab * (ya * yb.conj()).re;
                        gross += gab.abs() * ga * gb;
                    }
                }
                sigma2[load * ns + s] += sum * g;
                gross2[load * ns + s] += gross * g;
                for k in (0..np).filter(|&k| !lateral[k]) {
                    let mut dsum = 0.0;
                    for a in 0..lines {
                        for (b_, yb) in line_y.iter().enumerate() {
                            dsum += at(a, b_) * 2.0 * (yb.conj() * line_dy[a * np + k]).re;
                        }
                    }
                    dsigma2[(load * ns + s) * np + k] += dsum * g;
                }
            },
        )?;
        if let Some(f) = failed {
            return Err(Singular { frequency_hz: f }.into());
        }
    }
    // An objective at round-off level: every case's mean square a cancellation of its terms.
    let excited = |l: usize, sp: usize| sigma2[l * ns + sp] > 1e-20 * gross2[l * ns + sp];
    if let Some(&(r, l, sp, _)) = plan.cases.first()
        && plan.cases.iter().all(|&(_, l, sp, _)| !excited(l, sp))
    {
        let at = l * ns + sp;
        return Err(EvalError(format!(
            "the objective is at round-off level: in case (road '{}', load '{}', {} km/h) its mean square {:.3e} is {:.1e} of that of its terms' magnitudes ({:.3e}), and likewise in every case — the output is zero by structure under this road input (e.g. a roll output on identical tracks, or a fore-aft output nothing excites), so its sensitivities would be noise; choose another objective or road input (`tracks:`)",
            study.roads[r].name,
            study.loads[l].name,
            study.speeds_kmh[sp],
            sigma2[at],
            sigma2[at] / gross2[at],
            gross2[at],
        )));
    }
    // Cases.
    let mut out = vec![0.0; np];
    let (mut num, mut den) = (vec![0.0; np], 0.0);
    let mut worst: Option<(f64, Vec<f64>)> = None;
    for &(road, load, speed, wc) in &plan.cases {
        let gd = plan.roads_gd[road];
        let at = load * ns + speed;
        let a = (gd * sigma2[at]).sqrt();
        let elasticity: Vec<f64> = (0..np)
            .map(|k| in_use[load * np + k] * gd * dsigma2[at * np + k] / (2.0 * a))
            .collect();
        den += wc * a;
        for k in 0..np {
            num[k] += wc * elasticity[k];
        }
        if worst.as_ref().is_none_or(|(w, _)| a > *w) {
            worst = Some((a, elasticity.iter().map(|e| e / a).collect()));
        }
    }
    match plan.aggregate {
        Aggregate::Mean => {
            for k in 0..np {
                out[k] = num[k] / den;
            }
        }
        Aggregate::Worst => {
            if let Some((_, e)) = worst {
                out = e;
            }
        }
    }
    Ok(out
        .into_iter()
        .zip(&lateral)
        .map(|(x, &lat)| (!lat).then_some(x))
        .collect())
}

/// Central-difference sensitivities `(ln J(p e^h) − ln J(p e^{−h})) / 2h` on `backend`.
pub fn finite_difference<B: Backend>(
    v: &VariationStudy,
    plan: &CasePlan,
    backend: &mut B,
    names: &[String],
    h: f64,
) -> Result<Vec<f64>, EvalError> {
    let mut work = Workspace::default();
    // At the model's values: no design variable applied.
    let assigned: Vec<(&str, f64)> = Vec::new();
    evaluate(plan, &v.study, backend, &assigned, &mut work)?;
    names
        .iter()
        .map(|n| {
            let up = evaluate_scaled(plan, &v.study, backend, &assigned, Some((n, h.exp())), &mut work)?;
            let down = evaluate_scaled(
                plan,
                &v.study,
                backend,
                &assigned,
                Some((n, (-h).exp())),
                &mut work,
            )?;
            Ok((up.objective.ln() - down.objective.ln()) / (2.0 * h))
        })
        .collect()
}
