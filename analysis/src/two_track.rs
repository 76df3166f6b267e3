//! Two-track roads in the time domain: correlated realisations of a road's lines, and
//! measured two-track profiles, for models whose contacts are off the centre line (beam axles,
//! independent wheels).
//!
//! The lines — one per distinct lateral contact position, or two at `±B/2` — and their
//! coherence matrix `Γ(n)` are [`crate::cases`]'s, which also forms the frequency-domain
//! response. In the time domain each line's profile is a combination of independent
//! realisations on one FFT grid, harmonic by harmonic: with `F(n) F(n)ᵀ = Γ(n)`, line `p` is
//! `Σ_m F_pm(n) z_m(n)`, so that every line has the road's PSD and two lines the
//! cross-spectrum `G Γ_pq` — the same input the frequency domain integrates. Contact `j` reads
//! its line delayed by its distance behind the front contact.
//!
//! Two lines at `±B/2` are the in-phase and anti-phase decomposition `l = u + v`, `r = u − v`
//! (PSDs `G (1 ± γ)/2`) in another basis.

use crate::cases::{Lines, contact_lateral};
use crate::interpreted::InterpretedModel;
use crate::response::contact_offsets;
use crate::simulate::{self, RoadInput};
use ridegen_model_spec::spec::{Model, ParameterSet};
use ridegen_runtime::road::{FftGrid, GridRealisation, Realisation, RoadError, RoadProfile, SampledProfile};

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

/// The realisations of a road's lines on one FFT grid ([`line_realisations`]).
#[derive(Debug, Clone)]
pub struct LineRealisations {
    /// One realisation per line, in the lines' order.
    pub lines: Vec<GridRealisation>,
    /// Harmonics synthesised in all (per independent component).
    pub harmonics: usize,
}

/// The seed of the `m`-th independent component of a road's lines: `seed` itself for the
/// first, then streams far apart (SplitMix64's increment).
fn component_seed(seed: u64, m: usize) -> u64 {
    match m {
        0 => seed,
        _ => seed ^ 0xa076_1d64_78bd_642f_u64.wrapping_mul(m as u64),
    }
}

/// Correlated realisations of `road` on `lines` (module documentation): one independent
/// realisation per line (component seeds from `seed`), and line `p`'s harmonic at `n` the sum
/// `Σ_m F_pm(n) z_m` with `F Fᵀ = Γ(n)` (a Cholesky factor of the lines' coherence matrix,
/// semidefinite: a pivot below 1e-12 — perfectly coherent lines — contributes nothing). On one
/// line it is the realisation of `seed`, unchanged.
pub fn line_realisations(
    road: &RoadProfile,
    grid: FftGrid,
    lines: &Lines,
    seed: u64,
) -> Result<LineRealisations, RoadError> {
    let p = lines.count();
    let parts: Vec<GridRealisation> = (0..p)
        .map(|m| Realisation::on_grid(road, grid, component_seed(seed, m)))
        .collect::<Result<_, _>>()?;
    let count = parts[0].realisation().harmonics().len();
    if p == 1 {
        return Ok(LineRealisations {
            lines: parts,
            harmonics: count,
        });
    }
    let pp = p * p;
    let mut factors = vec![0.0; count * pp];
    let (mut memo, mut g) = (Vec::new(), vec![0.0; pp]);
    for (k, h) in parts[0].realisation().harmonics().iter().enumerate() {
        lines.coherence_into(h.n, road.waviness, &mut memo, &mut g);
        semidefinite_cholesky(&g, p, &mut factors[k * pp..(k + 1) * pp]);
    }
    let refs: Vec<&GridRealisation> = parts.iter().collect();
    let lines = (0..p)
        .map(|line| {
            GridRealisation::combined(&refs, |k, m| factors[k * pp + line * p + m])
                .expect("the components share one grid")
        })
        .collect();
    Ok(LineRealisations {
        lines,
        harmonics: count * p,
    })
}

/// `L` (row-major, lower) with `L Lᵀ = g` for a symmetric positive semidefinite `g` of size
/// `p`; a pivot below `1e-12` (a direction without variance) gives a zero column.
fn semidefinite_cholesky(g: &[f64], p: usize, l: &mut [f64]) {
    l.iter_mut().for_each(|x| *x = 0.0);
    for j in 0..p {
        let d = g[j * p + j] - (0..j).map(|k| l[j * p + k] * l[j * p + k]).sum::<f64>();
        // NaN too: no direction with variance.
        if d.is_nan() || d <= 1e-12 {
            continue;
        }
        let root = d.sqrt();
        l[j * p + j] = root;
        for i in j + 1..p {
            let s = g[i * p + j] - (0..j).map(|k| l[i * p + k] * l[j * p + k]).sum::<f64>();
            l[i * p + j] = s / root;
        }
    }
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
    /// `#` starts a comment). Errors name the line and the column ([`parse_csv_located`]
    /// with its place in the message).
    ///
    /// [`parse_csv_located`]: MeasuredTracks::parse_csv_located
    pub fn parse_csv(text: &str) -> Result<MeasuredTracks, String> {
        Self::parse_csv_located(text).map_err(|p| format!("line {}: {}", p.line, p.message))
    }

    /// [`parse_csv`](MeasuredTracks::parse_csv) with the problem's place apart. A header
    /// maps the columns by name (in any order: `distance_m,right_m,left_m` is read as named);
    /// a header with other names is refused, naming the expected ones. Without a header the
    /// columns are `distance_m,left_m,right_m` in that order. A UTF-8 byte-order mark is
    /// skipped.
    pub fn parse_csv_located(text: &str) -> Result<MeasuredTracks, CsvProblem> {
        // The steepest segment a profile may have (rise over run): far beyond any road, low
        // enough that the rate `V dz/dx` stays finite at any speed a simulation accepts.
        const MAX_SLOPE: f64 = 1e3;
        const NAMES: [&str; 3] = ["distance_m", "left_m", "right_m"];
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut columns: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        // Field index of distance, left, right.
        let mut order = [0usize, 1, 2];
        let mut first = true;
        for (i, raw) in text.lines().enumerate() {
            let line_no = i as u64 + 1;
            let line = raw.split('#').next().unwrap_or_default().trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if std::mem::replace(&mut first, false) && fields[0].parse::<f64>().is_err() {
                order = header_order(&fields, line_no, &NAMES)?;
                continue;
            }
            if fields.len() != 3 {
                return Err(CsvProblem {
                    line: line_no,
                    column: fields.len().min(3) as u64 + 1,
                    message: format!(
                        "expected 3 fields 'distance_m,left_m,right_m', found {}",
                        fields.len()
                    ),
                    hint: Some("every row is distance_m, left_m, right_m in metres".into()),
                });
            }
            for (k, name) in NAMES.into_iter().enumerate() {
                let field = order[k];
                let v = fields[field]
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| CsvProblem {
                        line: line_no,
                        column: field as u64 + 1,
                        message: format!(
                            "{name} '{}' is not a finite number (metres)",
                            crate::output::escape_control(fields[field])
                        ),
                        hint: None,
                    })?;
                columns[k].push(v);
            }
            let d = &columns[0];
            if d.len() > 1 && d[d.len() - 1] <= d[d.len() - 2] {
                return Err(CsvProblem {
                    line: line_no,
                    column: order[0] as u64 + 1,
                    message: format!(
                        "distance {} m does not increase on the previous {} m",
                        d[d.len() - 1],
                        d[d.len() - 2]
                    ),
                    hint: Some("rows are in increasing distance".into()),
                });
            }
            // The rate a contact sees is `V dz/dx` of the segment ending here: a slope that
            // is not a road's (or not finite) is refused at its row, not met as an infinite
            // rate deep in the simulation.
            if d.len() > 1 {
                let run = d[d.len() - 1] - d[d.len() - 2];
                for (k, z) in columns.iter().enumerate().skip(1) {
                    let slope = (z[z.len() - 1] - z[z.len() - 2]) / run;
                    if slope.is_nan() || slope.abs() > MAX_SLOPE {
                        return Err(CsvProblem {
                            line: line_no,
                            column: order[k] as u64 + 1,
                            message: format!(
                                "{} rises {:e} m over the {:e} m from the previous row, a slope of {slope:e}: more than {MAX_SLOPE:e} is not a road profile",
                                NAMES[k],
                                z[z.len() - 1] - z[z.len() - 2],
                                run
                            ),
                            hint: Some("elevations and distances are both in metres".into()),
                        });
                    }
                }
            }
        }
        let [distance, left, right] = columns;
        let whole = |message: String| CsvProblem {
            line: 1,
            column: 1,
            message,
            hint: None,
        };
        let left = SampledProfile::from_points(distance.clone(), left).map_err(|e| whole(e.to_string()))?;
        let right = SampledProfile::from_points(distance, right).map_err(|e| whole(e.to_string()))?;
        Ok(MeasuredTracks { left, right })
    }
}

/// A problem at a place in a CSV file: line, column (the field's 1-based number), what is
/// wrong and what to do.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CsvProblem {
    /// 1-based line.
    pub line: u64,
    /// 1-based field number.
    pub column: u64,
    /// What is wrong (control characters escaped).
    pub message: String,
    /// What to do, when known.
    pub hint: Option<String>,
}

/// The field index of each of `names` in a header row, every name exactly once and no other.
fn header_order(fields: &[&str], line: u64, names: &[&str; 3]) -> Result<[usize; 3], CsvProblem> {
    let expected = names.join(",");
    let mut order = [usize::MAX; 3];
    for (k, f) in fields.iter().enumerate() {
        let column = k as u64 + 1;
        let Some(j) = names.iter().position(|n| n == f) else {
            return Err(CsvProblem {
                line,
                column,
                message: format!(
                    "unknown column '{}' in the header",
                    crate::output::escape_control(f)
                ),
                hint: Some(format!(
                    "the header names the columns {expected} (any order), or leave the header out"
                )),
            });
        };
        if order[j] != usize::MAX {
            return Err(CsvProblem {
                line,
                column,
                message: format!("column '{f}' appears twice in the header"),
                hint: Some(format!("the columns are {expected}")),
            });
        }
        order[j] = k;
    }
    if let Some(j) = order.iter().position(|&k| k == usize::MAX) {
        return Err(CsvProblem {
            line,
            column: fields.len() as u64 + 1,
            message: format!("the header has no column '{}'", names[j]),
            hint: Some(format!("the columns are {expected}")),
        });
    }
    Ok(order)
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
    // Counted in floating point and checked against the memory cap before anything is
    // allocated: a profile spanning 1e9 m at 500 Hz is 5e11 samples (an allocation abort), and
    // one spanning ±1e308 overflows the span itself (infinite, not "no samples").
    let count = (span / dx).floor() + 1.0;
    let held = simulate::held_values(contacts.len(), 0, 0.0, count);
    if !count.is_finite() || held > simulate::MAX_VALUES {
        return Err(format!(
            "the profile ({} m) driven at {speed_mps} m/s and sampled at {rate_hz} Hz gives \
             {count:.3e} samples, more than a simulation's memory cap of {:.0e} values holds; \
             simulate a shorter stretch of the profile or use a lower --rate",
            end - start,
            simulate::MAX_VALUES
        ));
    }
    let samples = count as usize;
    let (mut elevation, mut velocity) = (Vec::new(), Vec::new());
    for ((_, d), side) in contacts.iter().zip(&sides) {
        let track = if *side > 0.0 { &tracks.left } else { &tracks.right };
        let (mut z, mut v) = (Vec::with_capacity(samples), Vec::with_capacity(samples));
        for i in 0..samples {
            // The front contact at start + behind + i dx, so contact `d` behind it at
            // start + (behind - d) + i dx: the rear-most one at the start exactly (formed as
            // start + behind - d, rounding could put it just before the start); clamped to the
            // profile against rounding.
            let x = (start + ((behind - d) + i as f64 * dx)).clamp(start, end);
            z.push(track.elevation(x).unwrap_or(f64::NAN));
            v.push(speed_mps * track.slope(x).unwrap_or(f64::NAN));
        }
        elevation.push(z);
        velocity.push(v);
    }
    RoadInput::from_histories(contacts, elevation, velocity, rate_hz).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_byte_order_mark_without_a_header_keeps_the_first_row() {
        let t = MeasuredTracks::parse_csv("\u{feff}0,1,2\n1,3,4\n").unwrap();
        assert_eq!(t.left.range(), (0.0, 1.0));
        assert_eq!(t.left.elevation(0.0), Some(1.0));
        assert_eq!(t.right.elevation(0.0), Some(2.0));
        let t = MeasuredTracks::parse_csv("\u{feff}distance_m,left_m,right_m\n0,1,2\n1,3,4\n").unwrap();
        assert_eq!(t.left.elevation(0.0), Some(1.0));
    }

    #[test]
    fn a_header_maps_the_columns_by_name() {
        let t = MeasuredTracks::parse_csv("right_m,distance_m,left_m\n2,0,1\n4,1,3\n").unwrap();
        assert_eq!(t.left.elevation(1.0), Some(3.0));
        assert_eq!(t.right.elevation(1.0), Some(4.0));
        let e = MeasuredTracks::parse_csv_located("time_s,foo,bar\n0,0,0\n1,0,0\n").unwrap_err();
        assert_eq!((e.line, e.column), (1, 1));
        assert!(e.message.contains("'time_s'"), "{e:?}");
        assert!(e.hint.unwrap().contains("distance_m,left_m,right_m"));
        let e = MeasuredTracks::parse_csv_located("distance_m,left_m\n0,0\n").unwrap_err();
        assert!(e.message.contains("no column 'right_m'"), "{e:?}");
        let e = MeasuredTracks::parse_csv_located("distance_m,left_m,left_m\n").unwrap_err();
        assert_eq!((e.line, e.column), (1, 3));
        let e = MeasuredTracks::parse_csv_located("0,0,0\n1,\u{1b}[2J,0\n").unwrap_err();
        assert_eq!((e.line, e.column), (2, 2));
        assert!(!e.message.contains('\u{1b}'), "{e:?}");
    }
}
