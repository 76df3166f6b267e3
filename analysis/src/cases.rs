//! Ride cases: the one assembly of a road input below every frequency-domain analysis.
//!
//! A *ride case* is a model at a parameter set, a road spectrum, a speed and — for a model with
//! contacts at both sides of the centre line — the two wheel tracks' relation ([`Tracks`]).
//! `response`, `study`, the variation commands (`sweep`, `optimize`, `sensitivity`), `card`,
//! `diff` and Python build their cases here, so a 3-D model is excited the same way (in roll
//! too) in every one of them.
//!
//! # Lines and their coherence
//!
//! Every contact runs on a *line*, a longitudinal track at lateral position `y_p` (left
//! positive). A pitch-plane model has one line. A model on two tracks has, with
//! [`TrackWidth::PerAxle`] (the default), one line per distinct contact position — each axle's
//! wheels on their own track width — and with [`TrackWidth::Uniform`] two lines at `±B/2`,
//! each contact on its side's. The road's elevation on every line has the ISO 8608 PSD `G(n)`;
//! two lines are related by the real coherence `Γ_pq(n)` ([`Coherence`]):
//!
//! - `isotropic`: an isotropic surface, `Γ_pq = ρ(n, |y_p − y_q|)` (Dodds and Robson 1973,
//!   [`ridegen_runtime::road::isotropic_coherence`]);
//! - `identical`: the same profile on every line, `Γ = 1` (the pitch-plane assumption; kept
//!   as the two sides' lines, so that an output whose sides cancel is seen to be zero by
//!   structure, [`Combiner::zero_by_structure`]);
//! - `uncorrelated`: the left and the right track are independent, `Γ_pq = 1` on the same side
//!   and 0 across (two lines).
//!
//! # The output spectrum
//!
//! With `T_p(f) = Σ_{j on p} H_j(f) e^{−iω d_j/V}` the transfer of a unit input on line `p`
//! (contact `j` at `d_j` behind the front one), an output's PSD is the quadratic form
//!
//! `G_y(f) = G(f) Σ_pq Γ_pq(n) Re(T_p T_q*)`,  `n = f/V`,
//!
//! the full cross-spectral input with its wheelbase delays, exact for any number of lines
//! (`Γ` is real and symmetric). One phasor set per line and speed goes through the one
//! frequency loop ([`crate::engine::frequency_blocks`]); [`Combiner`] forms the quadratic form
//! per output. On one line the form is `|T|²`, the single-track response, bit for bit.
//!
//! Two lines at `±B/2` give `|T_l|² + |T_r|² + 2γ Re(T_l T_r*)`, which is the in-phase and
//! anti-phase decomposition `|T_l + T_r|² (1 + γ)/2 + |T_l − T_r|² (1 − γ)/2` of
//! [`crate::two_track`] written out.

use nalgebra::Complex;
use ridegen_model_spec::spec::{Model, ParameterSet};
use ridegen_runtime::road::isotropic_coherence;

use crate::engine::{Backend, PhasorTable, Singular, frequency_blocks};

/// How the tracks of a two-track road are related.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coherence {
    /// An isotropic surface (Dodds and Robson 1973): the coherence of two lines from their
    /// lateral distance.
    Isotropic,
    /// Every line carries the same profile (`Γ = 1`).
    Identical,
    /// The left and the right track are independent (`Γ = 0` across).
    Uncorrelated,
}

impl Coherence {
    /// Every coherence with its name.
    pub const ALL: [Coherence; 3] = [
        Coherence::Isotropic,
        Coherence::Identical,
        Coherence::Uncorrelated,
    ];

    /// The name on the command line (`--coherence`) and in study files (`coherence:`).
    pub fn name(self) -> &'static str {
        match self {
            Coherence::Isotropic => "isotropic",
            Coherence::Identical => "identical",
            Coherence::Uncorrelated => "uncorrelated",
        }
    }

    /// From its name.
    pub fn parse(text: &str) -> Option<Coherence> {
        Coherence::ALL.into_iter().find(|c| c.name() == text)
    }

    /// The names, for messages: "isotropic, identical or uncorrelated".
    pub fn choices() -> &'static str {
        "isotropic, identical or uncorrelated"
    }
}

/// Where the wheels run laterally.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrackWidth {
    /// Every contact at its own lateral position: each axle on its own track width.
    PerAxle,
    /// Two tracks this far apart (m), every contact on its side's.
    Uniform(f64),
}

/// The two-track input of a model with contacts at both sides.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracks {
    /// How the tracks are related.
    pub coherence: Coherence,
    /// Where they are.
    pub width: TrackWidth,
}

impl Tracks {
    /// The default of every command and study: an isotropic surface under each axle's own
    /// track width — for a model with contacts off the centre line; `None` (one track) for a
    /// pitch-plane model.
    pub fn default_for(model: &Model) -> Option<Tracks> {
        has_two_tracks(model).then_some(Tracks {
            coherence: Coherence::Isotropic,
            width: TrackWidth::PerAxle,
        })
    }

    /// A reader's one line: "two wheel tracks at each axle's width, coherence of an isotropic
    /// surface (Dodds and Robson 1973)".
    pub fn describe(&self) -> String {
        let width = match self.width {
            TrackWidth::PerAxle => "at each axle's own track width".to_string(),
            TrackWidth::Uniform(b) => format!("{} m apart", ridegen_model_spec::derive::short(b)),
        };
        let coherence = match self.coherence {
            Coherence::Isotropic => "coherence of an isotropic surface (Dodds and Robson 1973)",
            Coherence::Identical => "identical profiles (coherence 1: a symmetric vehicle does not roll)",
            Coherence::Uncorrelated => "independent left and right tracks (coherence 0)",
        };
        format!("two wheel tracks {width}, {coherence}")
    }

    /// The tracks a user chose for `model`: the default ([`Tracks::default_for`]) with a
    /// coherence and a uniform track width, if given, by name (`--coherence`/`coherence:`,
    /// `--track-width`). An error names the option ([`TrackOption`]): a bad value, or either
    /// option on a pitch-plane model (it runs on one track).
    pub fn choose(
        model: &Model,
        coherence: Option<&str>,
        track_width_m: Option<f64>,
    ) -> Result<Option<Tracks>, (TrackOption, String)> {
        let Some(mut tracks) = Tracks::default_for(model) else {
            let which = match (coherence, track_width_m) {
                (Some(_), _) => TrackOption::Coherence,
                (None, Some(_)) => TrackOption::TrackWidth,
                (None, None) => return Ok(None),
            };
            return Err((
                which,
                "every contact of this model is on the centre line, so it runs on one track (a pitch-plane model)".into(),
            ));
        };
        if let Some(c) = coherence {
            tracks.coherence = Coherence::parse(c).ok_or_else(|| {
                (
                    TrackOption::Coherence,
                    format!("'{c}': expected {}", Coherence::choices()),
                )
            })?;
        }
        if let Some(b) = track_width_m {
            Tracks::check_width(b).map_err(|e| (TrackOption::TrackWidth, e))?;
            tracks.width = TrackWidth::Uniform(b);
        }
        Ok(Some(tracks))
    }

    /// Checks that a road of waviness `w` can run on these tracks: the isotropic surface's
    /// coherence is evaluated for [`ridegen_runtime::road::COHERENCE_WAVINESS`] (bounded work;
    /// ISO 8608's `w` is 2).
    pub fn check_road(&self, waviness: f64) -> Result<(), String> {
        let range = ridegen_runtime::road::COHERENCE_WAVINESS;
        if self.coherence != Coherence::Isotropic || range.contains(&waviness) {
            return Ok(());
        }
        Err(format!(
            "the road's waviness w = {waviness} is outside {} to {}, where the coherence of an isotropic surface's two tracks is evaluated (ISO 8608: w = 2); give a waviness in that range, or identical or uncorrelated tracks",
            range.start(),
            range.end()
        ))
    }

    /// Checks a track width: positive and finite.
    pub fn check_width(width_m: f64) -> Result<(), String> {
        if width_m > 0.0 && width_m.is_finite() {
            Ok(())
        } else {
            Err(format!(
                "the track width must be a positive finite number of metres, got {}",
                crate::number::echo(width_m)
            ))
        }
    }
}

/// The track width's name in reports: `axles` (each axle's own) or `uniform`.
pub fn track_width_name(width: TrackWidth) -> &'static str {
    match width {
        TrackWidth::PerAxle => "axles",
        TrackWidth::Uniform(_) => "uniform",
    }
}

/// The track width a report states: the uniform one, or with each axle's own the mean distance
/// of the left and right contacts (m; NaN if they cannot be placed).
pub fn stated_track_m(model: &Model, params: &ParameterSet, width: TrackWidth) -> f64 {
    match width {
        TrackWidth::Uniform(b) => b,
        TrackWidth::PerAxle => contact_lateral(model, params)
            .ok()
            .and_then(|l| default_track_m(&l))
            .unwrap_or(f64::NAN),
    }
}

/// The option a [`Tracks::choose`] error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackOption {
    /// The coherence.
    Coherence,
    /// The track width.
    TrackWidth,
}

/// Whether the model's contacts are off the centre line (it runs on two tracks).
pub fn has_two_tracks(model: &Model) -> bool {
    model
        .axles
        .iter()
        .any(|a| a.wheels.iter().any(|w| !w.y.is_zero()))
}

/// The contacts' lateral positions at `params`, m (left positive), in input order.
pub fn contact_lateral(model: &Model, params: &ParameterSet) -> Result<Vec<(String, f64)>, String> {
    let mut out = Vec::new();
    for axle in &model.axles {
        for w in &axle.wheels {
            let y =
                w.y.eval(&|s| params.lookup(s))
                    .map_err(|e| format!("cannot place contact '{}' laterally: {e}", w.contact))?;
            out.push((w.contact.clone(), y));
        }
    }
    Ok(out)
}

/// The lines of a road input at a parameter set.
#[derive(Debug, Clone, PartialEq)]
pub struct Lines {
    /// Each line's lateral position, m (one line at 0 on one track).
    pub lateral_m: Vec<f64>,
    /// Each contact's line, in input order.
    pub contact_line: Vec<usize>,
    /// The relation of the lines (one line: `Identical`).
    pub coherence: Coherence,
}

impl Lines {
    /// One line carrying every contact (a pitch-plane model).
    pub fn single(contacts: usize) -> Lines {
        Lines {
            lateral_m: vec![0.0],
            contact_line: vec![0; contacts],
            coherence: Coherence::Identical,
        }
    }

    /// The lines of `model` at `params` for `tracks` (`None`: one track). A contact on the
    /// centre line of a two-track model is an error naming it (it is on neither track).
    pub fn new(model: &Model, params: &ParameterSet, tracks: Option<&Tracks>) -> Result<Lines, String> {
        let lateral = contact_lateral(model, params)?;
        let Some(t) = tracks else {
            return Ok(Lines::single(lateral.len()));
        };
        if let Some((name, y)) = lateral.iter().find(|(_, y)| !(*y != 0.0 && y.is_finite())) {
            return Err(format!(
                "contact '{name}' is at y = {y} m, on the centre line or not placed, so it is on neither track of a two-track road; place every wheel at its side (a beam axle, or `y` on the axle)"
            ));
        }
        if !lateral.iter().any(|c| c.1 > 0.0) || !lateral.iter().any(|c| c.1 < 0.0) {
            return Err("the model's contacts are not on both sides of the centre line, so it does not run on two tracks".into());
        }
        if let TrackWidth::Uniform(b) = t.width {
            Tracks::check_width(b)?;
        }
        let side = |y: f64| if y > 0.0 { 0 } else { 1 };
        // Identical tracks keep two lines (of coherence 1): the response is the single track's,
        // and the two lines' magnitudes tell an output that cancels by structure (a roll
        // output of a symmetric vehicle) from one that is small ([`Combiner::zero_by_structure`]).
        match (t.coherence, t.width) {
            (Coherence::Isotropic, TrackWidth::PerAxle) => {
                let mut lines: Vec<f64> = Vec::new();
                let contact_line = lateral
                    .iter()
                    .map(|&(_, y)| match lines.iter().position(|&l| l == y) {
                        Some(p) => p,
                        None => {
                            lines.push(y);
                            lines.len() - 1
                        }
                    })
                    .collect();
                Ok(Lines {
                    lateral_m: lines,
                    contact_line,
                    coherence: Coherence::Isotropic,
                })
            }
            (c, width) => {
                let half = match width {
                    TrackWidth::Uniform(b) => 0.5 * b,
                    TrackWidth::PerAxle => 0.5 * default_track_m(&lateral).unwrap_or(f64::NAN),
                };
                Ok(Lines {
                    lateral_m: vec![half, -half],
                    contact_line: lateral.iter().map(|&(_, y)| side(y)).collect(),
                    coherence: c,
                })
            }
        }
    }

    /// Number of lines.
    pub fn count(&self) -> usize {
        self.lateral_m.len()
    }

    /// `Γ(n)` of a road of waviness `w` at spatial frequency `n` (cycle/m), row-major into
    /// `out` (`count()²` values); `separations` memoises the coherence by distance within one
    /// call site (pass an empty vector, cleared per `n`).
    pub fn coherence_into(&self, n: f64, waviness: f64, separations: &mut Vec<(f64, f64)>, out: &mut [f64]) {
        let p = self.count();
        separations.clear();
        for a in 0..p {
            out[a * p + a] = 1.0;
            for b in a + 1..p {
                let g = match self.coherence {
                    Coherence::Identical => 1.0,
                    Coherence::Uncorrelated => {
                        if (self.lateral_m[a] > 0.0) == (self.lateral_m[b] > 0.0) {
                            1.0
                        } else {
                            0.0
                        }
                    }
                    Coherence::Isotropic => {
                        let d = (self.lateral_m[a] - self.lateral_m[b]).abs();
                        match separations.iter().find(|s| s.0 == d) {
                            Some(s) => s.1,
                            None => {
                                let g = isotropic_coherence(n, d, waviness);
                                separations.push((d, g));
                                g
                            }
                        }
                    }
                };
                out[a * p + b] = g;
                out[b * p + a] = g;
            }
        }
    }
}

/// The tracks' mean distance: the mean lateral position of the left contacts minus that of
/// the right ones, m (`None` unless there are both).
pub fn default_track_m(lateral: &[(String, f64)]) -> Option<f64> {
    let mean = |left: bool| {
        let ys: Vec<f64> = lateral
            .iter()
            .map(|c| c.1)
            .filter(|&y| if left { y > 0.0 } else { y < 0.0 })
            .collect();
        (!ys.is_empty()).then(|| ys.iter().sum::<f64>() / ys.len() as f64)
    };
    Some(mean(true)? - mean(false)?)
}

/// The phasor sets of the cases of one geometry: per speed one set per line (set
/// `speed · lines + line`: contact `j`'s phasor `e^{−iω d_j/V}` if it is on the line, else 0),
/// and any further sets a caller pushes ([`CaseInputs::push_single`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseInputs {
    /// The lines.
    pub lines: Lines,
    /// Contacts' distances behind the front one, m.
    pub offsets: Vec<f64>,
    /// Speeds, m/s.
    pub speeds_mps: Vec<f64>,
    /// The phasor table.
    pub phasors: PhasorTable,
}

impl CaseInputs {
    /// The sets of `speeds_mps` on `frequencies` for contacts at `offsets` on `lines`.
    pub fn new(frequencies: &[f64], speeds_mps: &[f64], offsets: Vec<f64>, lines: Lines) -> CaseInputs {
        let p = lines.count();
        let mut phasors = PhasorTable::empty(frequencies.len(), offsets.len());
        phasors.reserve_sets(speeds_mps.len() * p + 1);
        for &v in speeds_mps {
            if p == 1 {
                phasors.push_delayed(frequencies, v, &offsets);
            } else {
                for line in 0..p {
                    let mask: Vec<f64> = lines
                        .contact_line
                        .iter()
                        .map(|&l| if l == line { 1.0 } else { 0.0 })
                        .collect();
                    phasors.push_delayed_signed(frequencies, v, &offsets, &mask);
                }
            }
        }
        CaseInputs {
            lines,
            offsets,
            speeds_mps: speeds_mps.to_vec(),
            phasors,
        }
    }

    /// The sets of `model` at `params` (contacts placed there) for `tracks`.
    pub fn at(
        model: &Model,
        params: &ParameterSet,
        frequencies: &[f64],
        speeds_mps: &[f64],
        tracks: Option<&Tracks>,
    ) -> Result<CaseInputs, String> {
        let offsets = crate::response::contact_offsets(model, params)
            .map_err(|e| e.to_string())?
            .into_iter()
            .map(|c| c.1)
            .collect();
        let lines = Lines::new(model, params, tracks)?;
        Ok(CaseInputs::new(frequencies, speeds_mps, offsets, lines))
    }

    /// The line sets of speed `s`.
    pub fn line_sets(&self, s: usize) -> std::ops::Range<usize> {
        let p = self.lines.count();
        s * p..(s + 1) * p
    }

    /// Appends a set in which only `contact` moves (unit amplitude, no delay).
    pub fn push_single(&mut self, contact: usize) -> usize {
        self.phasors.push_single(contact)
    }

    /// The coherence matrices of the speeds on `frequencies` for roads of each of `wavinesses`
    /// (nothing to hold on one line).
    pub fn coherences(&self, frequencies: &[f64], wavinesses: &[f64]) -> Coherences {
        let p = self.lines.count();
        let nf = frequencies.len();
        let mut values = Vec::new();
        if p > 1 {
            values.reserve(self.speeds_mps.len() * wavinesses.len() * nf * p * p);
            let mut memo = Vec::new();
            let mut g = vec![0.0; p * p];
            for &v in &self.speeds_mps {
                for &w in wavinesses {
                    for &f in frequencies {
                        self.lines.coherence_into(f / v, w, &mut memo, &mut g);
                        values.extend_from_slice(&g);
                    }
                }
            }
        }
        Coherences {
            lines: p,
            points: nf,
            wavinesses: wavinesses.len(),
            values,
        }
    }
}

/// `Γ(f/V)` per speed, road waviness and frequency ([`CaseInputs::coherences`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Coherences {
    lines: usize,
    points: usize,
    wavinesses: usize,
    values: Vec<f64>,
}

impl Coherences {
    /// Number of wavinesses.
    pub fn wavinesses(&self) -> usize {
        self.wavinesses
    }

    /// `Γ` (row-major) of speed `s`, waviness `w`, frequency `i`; empty on one line.
    pub fn at(&self, s: usize, w: usize, i: usize) -> &[f64] {
        if self.lines < 2 {
            return &[];
        }
        let pp = self.lines * self.lines;
        let at = ((s * self.wavinesses + w) * self.points + i) * pp;
        &self.values[at..at + pp]
    }
}

/// The buffers of the quadratic form over one block of frequencies (reused across calls, so a
/// variant's evaluation allocates nothing once it has run), and what the last [`case_loop`]
/// found of each output's cancellation.
#[derive(Debug, Clone, Default)]
pub struct Combiner {
    /// `[line][l · t + o]`: the tracked outputs' line transfers of the current block.
    block: Vec<Vec<Complex<f64>>>,
    /// The effective `|H|²` of each tracked output at one frequency and waviness.
    values: Vec<f64>,
    /// Per tracked output: whether some frequency's `|H|²` exceeded round-off of its lines'
    /// magnitudes.
    excited: Vec<bool>,
    /// The phasor sets solved (the speeds' line sets, then the extra ones).
    sets: Vec<usize>,
}

/// Below this fraction of `(Σ_pq |Γ_pq| |T_p| |T_q|)` an output's `|H|²` is round-off.
const ROUND_OFF: f64 = 1e-20;

impl Combiner {
    /// Per tracked output of the last [`case_loop`]: whether it is zero by structure under the
    /// road input — at every frequency its `|H|²` is below `1e-20` of the square of its lines'
    /// magnitudes (the lines' contributions cancel exactly, as a roll output of a laterally
    /// symmetric vehicle on identical tracks does). On one line nothing cancels: never.
    pub fn zero_by_structure(&self) -> Vec<bool> {
        self.excited.iter().map(|e| !e).collect()
    }
}

/// The frequency loop of ride cases: for each speed in `speeds` (indices into the inputs'
/// speeds) one solve per line and frequency, and `visit(k, w, i, h2)` with the effective
/// `|H_y(f_i)|²` — `Σ_pq Γ_pq Re(T_p T_q*)`, the output PSD over `G` — of every tracked output
/// (`responses.len()` of them), for `speeds[k]` and waviness `w` of `coherences`. The
/// `extra` sets (e.g. [`CaseInputs::push_single`]) are solved too and visited raw:
/// `visit_extra(e, i, h)`. The backend must be prepared.
#[allow(clippy::too_many_arguments)]
pub fn case_loop<B: Backend>(
    backend: &mut B,
    frequencies: &[f64],
    inputs: &CaseInputs,
    coherences: &Coherences,
    speeds: &[usize],
    extra: &[usize],
    responses: &mut [Complex<f64>],
    combiner: &mut Combiner,
    mut visit: impl FnMut(usize, usize, usize, &[f64]),
    mut visit_extra: impl FnMut(usize, usize, &[Complex<f64>]),
) -> Result<(), Singular> {
    let p = inputs.lines.count();
    let t = responses.len();
    // The set list is the combiner's buffer, reused (a variant's evaluation allocates nothing).
    let mut sets = std::mem::take(&mut combiner.sets);
    sets.clear();
    for &s in speeds {
        sets.extend(inputs.line_sets(s));
    }
    let line_sets = sets.len();
    sets.extend_from_slice(extra);
    combiner.block.resize_with(p, Vec::new);
    combiner.values.clear();
    combiner.values.resize(t, 0.0);
    combiner.excited.clear();
    combiner.excited.resize(t, p == 1);
    let Combiner {
        block,
        values,
        excited,
        sets: kept,
    } = combiner;
    let waves = coherences.wavinesses().max(1);
    let result = frequency_blocks(
        backend,
        frequencies,
        &inputs.phasors,
        &sets,
        responses,
        |k, start, h| {
            if k >= line_sets {
                for (l, h) in h.chunks_exact(t.max(1)).enumerate() {
                    visit_extra(k - line_sets, start + l, h);
                }
                return;
            }
            let (ks, line) = (k / p, k % p);
            if p == 1 {
                for (l, h) in h.chunks_exact(t.max(1)).enumerate() {
                    for (v, y) in values.iter_mut().zip(h) {
                        *v = y.norm_sqr();
                    }
                    for w in 0..waves {
                        visit(ks, w, start + l, values);
                    }
                }
                return;
            }
            block[line].clear();
            block[line].extend_from_slice(h);
            if line + 1 < p {
                return;
            }
            let s = speeds[ks];
            for l in 0..h.len() / t.max(1) {
                let i = start + l;
                for w in 0..waves {
                    let g = coherences.at(s, w, i);
                    for (o, (v, excited)) in values.iter_mut().zip(excited.iter_mut()).enumerate() {
                        let (mut sum, mut gross) = (0.0, 0.0);
                        for a in 0..p {
                            let ya = block[a][l * t + o];
                            sum += g[a * p + a] * ya.norm_sqr();
                            gross += g[a * p + a].abs() * ya.norm_sqr();
                            for b in a + 1..p {
                                let yb = block[b][l * t + o];
                                sum += 2.0 * g[a * p + b] * (ya.re * yb.re + ya.im * yb.im);
                                gross += 2.0 * g[a * p + b].abs() * ya.norm() * yb.norm();
                            }
                        }
                        *excited |= sum > ROUND_OFF * gross;
                        *v = sum;
                    }
                    visit(ks, w, i, values);
                }
            }
        },
    );
    *kept = sets;
    result
}
