//! The ride documents — `response`, `simulate` (on a synthesised realisation or a given road
//! input) and `weighting` — built as their [`json`] types from the analysis results, and their
//! text renderings.

use crate::json::{self, named};
use ridegen_analysis::cases::{self, Tracks};
use ridegen_analysis::number::Eng;
use ridegen_analysis::response::{self, RideResponse};
use ridegen_analysis::simulate::{HistoryFormat, Simulation};
use ridegen_model_spec::derive::Derivation;
use ridegen_model_spec::spec::ParameterSet;
use ridegen_runtime::road::{RoadClass, RoadProfile};
use ridegen_runtime::weighting::Weighting;
use std::fmt::Write;
use std::path::Path;

/// `ridegen response --format json`: `speed_kmh` and `road` as given, `profile` the road
/// they name, `totals` the vibration totals of `resp` ([`response_totals`]), `tracks` the
/// two-track road ([`tracks_json`]).
pub fn response<'a>(
    speed_kmh: f64,
    road: &'a str,
    profile: &RoadProfile,
    resp: &'a RideResponse,
    totals: &'a [response::TotalValue],
    tracks: Option<json::Tracks>,
) -> json::Response<'a> {
    json::Response {
        speed_kmh,
        road: road_json(road, profile),
        outputs: named(resp.outputs.iter().map(|o| {
            let rms = json::OutputRms {
                rms: o.rms,
                weighted_rms: o.weighted_rms,
                weighting: weighting_name(o.weighting),
                zero_by_structure: o.zero_by_structure,
            };
            (o.name.as_str(), rms)
        })),
        vibration_totals: totals_json(totals),
        tracks,
    }
}

/// The model's vibration totals (ISO 2631-1 a_v) over a ride response's weighted r.m.s.
pub fn response_totals(d: &Derivation, resp: &RideResponse) -> Vec<response::TotalValue> {
    response::vibration_totals(d, &|name| {
        resp.outputs
            .iter()
            .find(|o| o.name == name)
            .map(|o| o.weighted_rms)
    })
}

/// The model's vibration totals (ISO 2631-1 a_v) over a simulation's a_w.
pub fn simulation_totals(d: &Derivation, sim: &Simulation) -> Vec<response::TotalValue> {
    response::vibration_totals(d, &|name| {
        sim.outputs.iter().find(|o| o.name == name).map(|o| o.metrics.a_w)
    })
}

/// The histories file `out` if it is written in `format`.
fn histories(out: Option<&Path>, format: HistoryFormat) -> Option<String> {
    out.filter(|o| HistoryFormat::of(o) == format)
        .map(|o| o.display().to_string())
}

/// `ridegen simulate --format json`.
#[allow(clippy::too_many_arguments)]
pub fn simulation<'a>(
    speed_kmh: f64,
    road: &'a str,
    profile: &RoadProfile,
    duration_s: f64,
    rate_hz: f64,
    seed: u64,
    lead_in_s: f64,
    csv: Option<&Path>,
    sim: &'a Simulation,
    totals: &'a [response::TotalValue],
) -> json::Simulation<'a> {
    json::Simulation {
        speed_kmh,
        road: road_json(road, profile),
        duration_s,
        rate_hz,
        seed,
        lead_in_s,
        harmonics: sim.harmonics,
        repeats: sim.repeats,
        csv: histories(csv, HistoryFormat::Csv),
        npy: histories(csv, HistoryFormat::Npy),
        outputs: simulated_json(sim),
        vibration_totals: totals_json(totals),
        nonlinear: nonlinear_json(sim),
    }
}

/// `ridegen simulate --road-input FILE --format json`: `road_input` the input as given,
/// `samples` its record length.
pub fn simulation_on_input<'a>(
    road_input: &'a str,
    samples: usize,
    rate_hz: f64,
    csv: Option<&Path>,
    sim: &'a Simulation,
    totals: &'a [response::TotalValue],
) -> json::SimulationOnInput<'a> {
    json::SimulationOnInput {
        road_input,
        samples,
        duration_s: samples as f64 / rate_hz,
        rate_hz,
        csv: histories(csv, HistoryFormat::Csv),
        npy: histories(csv, HistoryFormat::Npy),
        outputs: simulated_json(sim),
        vibration_totals: totals_json(totals),
        nonlinear: nonlinear_json(sim),
    }
}

/// `ridegen weighting NAME --format json`.
pub fn weighting(w: Weighting) -> json::Weighting<'static> {
    json::Weighting {
        weighting: w.name(),
        points: weighting_points(w)
            .iter()
            .map(|&(f_hz, magnitude)| json::WeightingPoint { f_hz, magnitude })
            .collect(),
    }
}

/// `ridegen weighting NAME` as text.
pub fn weighting_text(w: Weighting) -> String {
    let points = weighting_points(w);
    let mut s = format!(
        "ISO 2631-1 weighting {} at the nominal one-third-octave band frequencies (analog definition, band limiting included)\n\n{:>8}  {:>10}  {:>8}\n",
        w.name(),
        "f [Hz]",
        "|W|",
        "dB"
    );
    for (f, m) in &points {
        let _ = writeln!(s, "{f:>8}  {m:>10.5}  {:>8.2}", 20.0 * m.log10());
    }
    s
}

/// The road's JSON contract.
pub fn road_json<'a>(spec: &'a str, road: &RoadProfile) -> json::Road<'a> {
    json::Road {
        spec,
        class: RoadClass::classify(road.gd_n0).map(|c| c.letter().to_string()),
        gd_n0_m3: road.gd_n0,
        n0_cycle_per_m: road.n0,
        waviness: road.waviness,
        n_min_cycle_per_m: road.n_min,
        n_max_cycle_per_m: road.n_max,
    }
}

/// A weighting's name, `none` for none.
pub fn weighting_name(w: Option<Weighting>) -> &'static str {
    w.map_or("none", Weighting::name)
}

/// One line saying which two-track road ran (empty for one track).
pub fn tracks_text(t: Option<&Tracks>) -> String {
    t.map_or_else(String::new, |t| format!("{}\n", t.describe()))
}

/// The two-track road's JSON contract.
pub fn tracks_json(
    derivation: &Derivation,
    params: &ParameterSet,
    t: Option<&Tracks>,
) -> Option<json::Tracks> {
    t.map(|t| json::Tracks {
        track_width_m: cases::stated_track_m(&derivation.model, params, t.width),
        coherence: t.coherence.name(),
        track_width: cases::track_width_name(t.width),
    })
}

/// The vibration totals as JSON.
pub fn totals_json(totals: &[response::TotalValue]) -> json::Named<&str, json::VibrationTotal<'_>> {
    named(totals.iter().map(|t| {
        let axes = named(t.axes.iter().map(|a| {
            (
                a.axis,
                json::TotalAxis {
                    output: &a.output,
                    k: a.k,
                    a_w: a.a_w,
                },
            )
        }));
        (
            t.name.as_str(),
            json::VibrationTotal {
                a_v: t.a_v,
                factors: t.factors,
                axes,
            },
        )
    }))
}

/// The vibration totals as text: a line each, with its axes' terms.
pub fn totals_text(totals: &[response::TotalValue]) -> String {
    let mut s = String::new();
    if !totals.is_empty() {
        s.push_str("\nvibration total values (ISO 2631-1 6.5: a_v = √Σ (k a_w)²)\n");
    }
    for t in totals {
        let terms: Vec<String> = t
            .axes
            .iter()
            .map(|a| {
                format!(
                    "{} {} = {} × {}",
                    a.axis,
                    a.output,
                    Eng::new(a.k),
                    Eng::new(a.a_w).digits(4).unit("m/s²")
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "{}: a_v = {} ({}; {})",
            t.name,
            Eng::new(t.a_v).digits(4).unit("m/s²"),
            t.factors,
            terms.join(", ")
        );
    }
    s
}

/// `ridegen response` as text (before the vibration totals' [`totals_text`]): `speed_kmh` and
/// `road` as given.
pub fn response_text(d: &Derivation, r: &RideResponse, speed_kmh: f64, road: &str) -> String {
    let mut s = format!(
        "model: {} — ride response at {} km/h on {} (Gd(n0) = {}, w = {}, n = {}–{} cycle/m)\n",
        d.model.name,
        speed_kmh,
        road,
        Eng::new(r.road.gd_n0).unit("m³"),
        r.road.waviness,
        Eng::new(r.road.n_min),
        Eng::new(r.road.n_max)
    );
    let _ = writeln!(
        s,
        "band {}–{} Hz, {} log-spaced points; contacts behind the front one: {}\n",
        r.grid.band().lo_hz(),
        r.grid.band().hi_hz(),
        r.grid.frequencies().len(),
        r.contacts
            .iter()
            .map(|(n, x)| format!("{n} {x:.3} m"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let w = r.outputs.iter().map(|o| o.name.len()).max().unwrap_or(6).max(6);
    let _ = writeln!(
        s,
        "{:w$}  {:>14}  {:>14}  {:>9}",
        "output", "rms", "weighted", "weighting"
    );
    for o in &r.outputs {
        let _ = writeln!(
            s,
            "{:w$}  {:>14}  {:>14}  {:>9}",
            o.name,
            Eng::new(o.rms).digits(4).unit(o.unit),
            Eng::new(o.weighted_rms).digits(4).unit(o.unit),
            weighting_name(o.weighting),
        );
    }
    if let Some(seat) = r
        .outputs
        .iter()
        .find(|o| o.unit == "m/s^2" && o.weighting == Some(Weighting::Wk))
    {
        let labels = ridegen_runtime::metrics::comfort_reactions(seat.weighted_rms);
        let _ = writeln!(
            s,
            "\n{}: a_w = {} — ISO 2631-1 Annex C: {labels}",
            seat.name,
            Eng::new(seat.weighted_rms).unit("m/s²")
        );
    }
    s
}

/// A simulation's output metrics as JSON.
pub fn simulated_json(sim: &Simulation) -> json::Named<&str, json::SimulatedOutput> {
    named(sim.outputs.iter().map(|o| {
        let m = &o.metrics;
        let metrics = json::SimulatedOutput {
            weighting: weighting_name(o.weighting),
            rms: m.rms,
            a_w: m.a_w,
            vdv: m.vdv,
            mtvv: m.mtvv,
            crest_factor: m.crest_factor,
        };
        (o.name.as_str(), metrics)
    }))
}

/// A simulation's nonlinear elements as JSON.
pub fn nonlinear_json(sim: &Simulation) -> Vec<json::NonlinearElement<'_>> {
    sim.nonlinear
        .iter()
        .map(|n| json::NonlinearElement {
            element: &n.element,
            state: n.state,
            fraction: n.fraction,
        })
        .collect()
}

/// `ridegen simulate` as text (before the vibration totals' [`totals_text`]): `road` the speed
/// (km/h) and the road as given, `None` on a given road input.
pub fn simulate_text(
    d: &Derivation,
    sim: &Simulation,
    road: Option<(f64, &str)>,
    duration: f64,
    rate: f64,
    seed: u64,
    out: Option<&Path>,
) -> String {
    let (speed, road) = road.unwrap_or((0.0, ""));
    let echo = ridegen_analysis::number::echo;
    let mut s = format!(
        "model: {} — {} s at {} Hz, {} km/h on {road}, seed {seed} ({} harmonics{})\n",
        d.model.name,
        echo(duration),
        echo(rate),
        echo(speed),
        sim.harmonics,
        if sim.repeats {
            "; the realisation repeats within the record"
        } else {
            ""
        }
    );
    match out {
        Some(out) => {
            let _ = writeln!(s, "time histories: {}\n", out.display());
        }
        None => s.push_str("time histories: not written (no --out)\n\n"),
    }
    let w = sim.outputs.iter().map(|o| o.name.len()).max().unwrap_or(6).max(6);
    let _ = writeln!(
        s,
        "{:w$}  {:>9}  {:>11}  {:>11}  {:>11}  {:>11}  {:>6}  unit",
        "output", "weighting", "rms", "a_w", "VDV", "MTVV", "crest"
    );
    for o in &sim.outputs {
        let m = &o.metrics;
        let _ = writeln!(
            s,
            "{:w$}  {:>9}  {:>11}  {:>11}  {:>11}  {:>11}  {:>6}  {}",
            o.name,
            weighting_name(o.weighting),
            Eng::new(m.rms).digits(4),
            Eng::new(m.a_w).digits(4),
            Eng::new(m.vdv).digits(4),
            m.mtvv
                .map_or_else(|| "-".to_string(), |v| Eng::new(v).digits(4).to_string()),
            Eng::new(m.crest_factor),
            o.unit
        );
    }
    s.push_str("(a_w, VDV, MTVV and crest factor of the weighted history; VDV in unit·s^0.25)\n");
    s.push_str(&basic_method_notes(sim, duration));
    if !sim.nonlinear.is_empty() {
        s.push_str("\nnonlinear elements (time domain only; the frequency domain is linear):\n");
        for n in &sim.nonlinear {
            let _ = writeln!(
                s,
                "  {} {} {:.1} % of the time",
                n.element,
                n.state,
                100.0 * n.fraction
            );
        }
    }
    s
}

/// ISO 2631-1:1997's limits of its basic evaluation method (the weighted r.m.s. a_w), clause
/// 6.3.1: a crest factor above 9, or a running r.m.s. or fourth-power dose that the r.m.s.
/// understates — MTVV/a_w > 1.5 (its Eq. 9) or VDV/(a_w T^¼) > 1.75 (its Eq. 10) —, when the
/// standard asks for MTVV or VDV to be reported and judged as well. One note per weighted
/// output that exceeds any of them; empty otherwise.
fn basic_method_notes(sim: &Simulation, duration: f64) -> String {
    let mut s = String::new();
    for o in sim.outputs.iter().filter(|o| o.weighting.is_some()) {
        let m = &o.metrics;
        let mut why = Vec::new();
        if m.crest_factor > 9.0 {
            why.push(format!("crest factor {} > 9", Eng::new(m.crest_factor)));
        }
        if m.a_w > 0.0 {
            if let Some(mtvv) = m.mtvv.filter(|&v| v / m.a_w > 1.5) {
                why.push(format!("MTVV/a_w = {} > 1.5", Eng::new(mtvv / m.a_w)));
            }
            let r = m.vdv / (m.a_w * duration.powf(0.25));
            if r > 1.75 {
                why.push(format!("VDV/(a_w·T^¼) = {} > 1.75", Eng::new(r)));
            }
        }
        if !why.is_empty() {
            let _ = writeln!(
                s,
                "note: {}: {} — ISO 2631-1 (6.3.1): the r.m.s. method may underestimate this \
                 vibration; judge it by MTVV and VDV as well",
                o.name,
                why.join(", ")
            );
        }
    }
    s
}

/// `|W(f)|` at the nominal third-octave band frequencies the standard tabulates the weighting
/// over (computed at the nominal frequencies, as ISO 2631-1's tables are).
pub fn weighting_points(w: Weighting) -> Vec<(f64, f64)> {
    w.tabulated_bands()
        .map(|n| {
            let f = response::nominal_band_hz(n);
            (f, w.magnitude(f))
        })
        .collect()
}
