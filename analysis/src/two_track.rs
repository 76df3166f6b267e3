//! Two-track roads: one profile per wheel track, for models whose contacts are off the centre
//! line (beam axles, independent wheels).
//!
//! A contact with `y > 0` runs on the left track, `y < 0` on the right. Each track has the
//! road's ISO 8608 PSD `G(n)`; the two are partially coherent, with the real normalised
//! cross-spectrum `γ(n) = G_lr/G` of an isotropic surface at the tracks' distance `B`
//! ([`ridegen_runtime::road::isotropic_coherence`], Dodds and Robson 1973), or identical
//! (`γ = 1`, the pitch-plane assumption).
//!
//! # The 2 × 2 input as two uncorrelated phasor sets
//!
//! Write the tracks as `l = u + v`, `r = u − v` with the in-phase part `u = (l + r)/2` and the
//! anti-phase part `v = (l − r)/2`. Their PSDs are `G_u = (G + G_lr)/2 = G (1 + γ)/2` and
//! `G_v = G (1 − γ)/2`, and their cross-spectrum `(G_ll − G_rr + G_rl − G_lr)/4` vanishes (equal
//! track PSDs, real `G_lr`): `u` and `v` are uncorrelated. Contact `j` at `d_j` behind the
//! front one on side `s_j = ±1` sees `u + s_j v` delayed by `d_j/V`, so an output's PSD is
//!
//! `G_y = |Σ_j H_j e^{−iωd_j/V}|² G_u + |Σ_j s_j H_j e^{−iωd_j/V}|² G_v`
//!
//! — the full 2 × 2 cross-spectral input per axle pair with its wheelbase delays, as two
//! phasor sets of the one frequency loop (the delayed set and the delayed set signed by side).
//! With `γ = 1` the second term vanishes and the response is the single-track one.
//!
//! In the time domain the same decomposition gives correlated realisations: `u` and `v` are
//! independent realisations (two seeds) of the road scaled by `√((1 ± γ)/2)` per harmonic, and
//! the left and right tracks are `u ± v`.

use crate::interpreted::InterpretedModel;
use crate::response::contact_offsets;
use crate::simulate::RoadInput;
use ridegen_model_spec::spec::{Model, ParameterSet};
use ridegen_runtime::road::{FftGrid, Realisation, RoadProfile, SampledProfile, isotropic_coherence};

/// How the two tracks are related.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coherence {
    /// An isotropic surface (Dodds and Robson 1973): `γ(n)` from the tracks' distance.
    Isotropic,
    /// Both tracks carry the same profile (`γ = 1`).
    Identical,
}

impl Coherence {
    /// The name on the command line (`--coherence`).
    pub fn name(self) -> &'static str {
        match self {
            Coherence::Isotropic => "isotropic",
            Coherence::Identical => "identical",
        }
    }

    /// From its name.
    pub fn parse(text: &str) -> Option<Coherence> {
        match text {
            "isotropic" => Some(Coherence::Isotropic),
            "identical" => Some(Coherence::Identical),
            _ => None,
        }
    }
}

/// A two-track road's geometry and coherence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoTrack {
    /// Distance between the two tracks, m.
    pub track_m: f64,
    /// How they are related.
    pub coherence: Coherence,
}

impl TwoTrack {
    /// `γ(n)` at spatial frequency `n` (cycle/m) on a road of waviness `w`.
    pub fn gamma(&self, n: f64, waviness: f64) -> f64 {
        match self.coherence {
            Coherence::Identical => 1.0,
            Coherence::Isotropic => isotropic_coherence(n, self.track_m, waviness),
        }
    }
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

/// Whether the model's contacts are off the centre line (it runs on two tracks).
pub fn has_two_tracks(model: &Model) -> bool {
    model
        .axles
        .iter()
        .any(|a| a.wheels.iter().any(|w| !w.y.is_zero()))
}

/// Each contact's side, `+1` left or `−1` right; an error naming a contact on the centre line
/// (it would be on neither track).
pub fn contact_sides(model: &Model, params: &ParameterSet) -> Result<Vec<f64>, String> {
    contact_lateral(model, params)?
        .into_iter()
        .map(|(name, y)| {
            if y > 0.0 {
                Ok(1.0)
            } else if y < 0.0 {
                Ok(-1.0)
            } else {
                Err(format!(
                    "contact '{name}' is on the centre line (y = {y} m), so it is on neither track of a two-track road; place every wheel at its side (a beam axle, or `y` on the axle)"
                ))
            }
        })
        .collect()
}

/// The tracks' default distance: the mean lateral position of the left contacts minus that of
/// the right ones, m (`None` unless there are both).
pub fn default_track_m(model: &Model, params: &ParameterSet) -> Option<f64> {
    let lateral = contact_lateral(model, params).ok()?;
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

/// The road input of a two-track road in the time domain: the in-phase and anti-phase parts as
/// two independent realisations on one FFT grid (seeds `seed` and a second stream from it),
/// scaled by `√((1 ± γ)/2)`, and each contact's history `u ± v` delayed by its distance
/// behind the front contact; `record` samples at `rate_hz` (Hz) at `speed_mps` (the whole
/// record reported: see [`RoadInput::with_lead_in`]).
#[allow(clippy::too_many_arguments)]
pub fn road_input(
    model: &InterpretedModel,
    params: &ParameterSet,
    road: &RoadProfile,
    tracks: &TwoTrack,
    speed_mps: f64,
    rate_hz: f64,
    record: usize,
    seed: u64,
) -> Result<RoadInput, String> {
    if !(speed_mps > 0.0 && speed_mps.is_finite() && rate_hz > 0.0 && rate_hz.is_finite()) {
        return Err("the speed and the sampling rate must be positive".into());
    }
    if road.n_max * speed_mps > rate_hz / 2.0 {
        return Err(format!(
            "the road's band reaches {} Hz at this speed, above half the sampling rate {rate_hz} Hz",
            road.n_max * speed_mps
        ));
    }
    let m = &model.derivation.model;
    let sides = contact_sides(m, params)?;
    let contacts = contact_offsets(m, params).map_err(|e| e.to_string())?;
    // Memory, before any work: two realisations' grids and every contact's two histories.
    let held = record as f64 * (2 * contacts.len() + 4) as f64;
    if held > crate::simulate::MAX_VALUES {
        return Err(format!(
            "{record} samples of {} contacts would hold {held:e} values, more than the {:e} a run may",
            contacts.len(),
            crate::simulate::MAX_VALUES
        ));
    }
    let behind = contacts
        .iter()
        .map(|c| c.1)
        .fold(0.0, ridegen_runtime::float::max_nan);
    let dx = speed_mps / rate_hz;
    let distance = dx * record as f64 + behind;
    let grid = FftGrid::at_least(road, dx, (distance / dx).ceil() as usize + 1)
        .ok_or_else(|| "no FFT grid fits the record".to_string())?;
    let realise = |seed: u64, sign: f64| {
        Realisation::on_grid(road, grid, seed).map(|r| {
            r.scaled(|n| {
                let g = tracks.gamma(n, road.waviness);
                (0.5 * (1.0 + sign * g)).max(0.0).sqrt()
            })
        })
    };
    let in_phase = realise(seed, 1.0).map_err(|e| e.to_string())?;
    // A second, independent stream of phases (SplitMix64 seeds far apart).
    let anti_phase = realise(seed ^ 0xa076_1d64_78bd_642f, -1.0).map_err(|e| e.to_string())?;
    let harmonics = in_phase.realisation().harmonics().len() + anti_phase.realisation().harmonics().len();
    let repeats = grid.period_m() < distance;
    let (mut su, mut sv) = (in_phase.synthesiser(), anti_phase.synthesiser());
    let mut elevation = Vec::with_capacity(contacts.len());
    let mut velocity = Vec::with_capacity(contacts.len());
    for ((_, d), side) in contacts.iter().zip(&sides) {
        let (zu, gu) = su.sample(-d, record);
        let (zv, gv) = sv.sample(-d, record);
        elevation.push(zu.iter().zip(&zv).map(|(u, v)| u + side * v).collect());
        velocity.push(
            gu.iter()
                .zip(&gv)
                .map(|(u, v)| speed_mps * (u + side * v))
                .collect(),
        );
    }
    let mut input =
        RoadInput::from_histories(contacts, elevation, velocity, rate_hz).map_err(|e| e.to_string())?;
    input.harmonics = harmonics;
    input.repeats = repeats;
    Ok(input)
}

/// A measured two-track profile: the elevation of the left and the right wheel track at the
/// same distances (a CSV `distance_m,left_m,right_m`, distances strictly increasing).
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredTracks {
    /// The left track.
    pub left: SampledProfile,
    /// The right track.
    pub right: SampledProfile,
}

impl MeasuredTracks {
    /// Reads `distance_m,left_m,right_m` rows (m; a first line that is not numbers is a header;
    /// `#` starts a comment). Errors name the line and the column.
    pub fn parse_csv(text: &str) -> Result<MeasuredTracks, String> {
        let mut columns: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        let mut first = true;
        for (i, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or_default().trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if std::mem::replace(&mut first, false) && fields[0].parse::<f64>().is_err() {
                continue;
            }
            if fields.len() != 3 {
                return Err(format!(
                    "line {}: expected 3 fields 'distance_m,left_m,right_m', found {}",
                    i + 1,
                    fields.len()
                ));
            }
            for (k, name) in ["distance_m", "left_m", "right_m"].into_iter().enumerate() {
                let v = fields[k]
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        format!(
                            "line {}: {name} '{}' is not a finite number (metres)",
                            i + 1,
                            fields[k]
                        )
                    })?;
                columns[k].push(v);
            }
            let d = &columns[0];
            if d.len() > 1 && d[d.len() - 1] <= d[d.len() - 2] {
                return Err(format!(
                    "line {}: distance {} m does not increase on the previous {} m",
                    i + 1,
                    d[d.len() - 1],
                    d[d.len() - 2]
                ));
            }
        }
        let [distance, left, right] = columns;
        let left = SampledProfile::from_points(distance.clone(), left).map_err(|e| e.to_string())?;
        let right = SampledProfile::from_points(distance, right).map_err(|e| e.to_string())?;
        Ok(MeasuredTracks { left, right })
    }
}

/// The road input of a measured two-track profile driven at `speed_mps`, sampled at
/// `rate_hz`: the record runs from the rear-most contact's arrival at the profile's start to
/// the front contact's arrival at its end; each contact reads its side's track (linear
/// interpolation; the rate `ṙ = V dz/dx` of the segment).
pub fn measured_road_input(
    model: &InterpretedModel,
    params: &ParameterSet,
    tracks: &MeasuredTracks,
    speed_mps: f64,
    rate_hz: f64,
) -> Result<RoadInput, String> {
    if !(speed_mps > 0.0 && speed_mps.is_finite() && rate_hz > 0.0 && rate_hz.is_finite()) {
        return Err("the speed and the sampling rate must be positive".into());
    }
    let m = &model.derivation.model;
    let sides = contact_sides(m, params)?;
    let contacts = contact_offsets(m, params).map_err(|e| e.to_string())?;
    let behind = contacts
        .iter()
        .map(|c| c.1)
        .fold(0.0, ridegen_runtime::float::max_nan);
    let (start, end) = tracks.left.range();
    let dx = speed_mps / rate_hz;
    let span = end - start - behind;
    if span.is_nan() || span <= dx {
        return Err(format!(
            "the profile ({} m) is not longer than the vehicle's contacts span ({behind} m) plus one sample",
            end - start
        ));
    }
    let samples = (span / dx).floor() as usize + 1;
    let (mut elevation, mut velocity) = (Vec::new(), Vec::new());
    for ((_, d), side) in contacts.iter().zip(&sides) {
        let track = if *side > 0.0 { &tracks.left } else { &tracks.right };
        let (mut z, mut v) = (Vec::with_capacity(samples), Vec::with_capacity(samples));
        for i in 0..samples {
            // The front contact at start + behind + i dx (clamped at the end against rounding).
            let x = (start + behind + i as f64 * dx - d).min(end);
            z.push(track.elevation(x).unwrap_or(f64::NAN));
            v.push(speed_mps * track.slope(x).unwrap_or(f64::NAN));
        }
        elevation.push(z);
        velocity.push(v);
    }
    RoadInput::from_histories(contacts, elevation, velocity, rate_hz).map_err(|e| e.to_string())
}
