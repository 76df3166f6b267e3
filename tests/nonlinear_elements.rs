//! Asymmetric and tabulated dampers, travel stops and lift-off in the time domain, against
//! references the stepping does not use: closed forms of piecewise-linear single-DOF motion,
//! and the energy balance of a whole run with every law written out again here.

use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::simulate::{DenseStepper, Stepper};
use ridegen_model_spec::derive::derive;
use ridegen_model_spec::spec::load;
use std::f64::consts::PI;

#[path = "common/lifting.rs"]
mod lifting;

fn model(
    yaml: &str,
) -> (
    ridegen_model_spec::derive::Derivation,
    ridegen_model_spec::spec::ParameterSet,
) {
    let m = load(yaml, "model.yaml").unwrap_or_else(|e| panic!("loads: {e}"));
    let d = derive(&m).unwrap_or_else(|e| panic!("derives: {e}"));
    let p = m.default_parameters();
    (d, p)
}

/// The dense stepper of a one-coordinate model without road inputs at step `h`, released from
/// the state `[x, ẋ, ẍ]`.
fn released(yaml: &str, h: f64, state: [f64; 3]) -> DenseStepper {
    let (d, p) = model(yaml);
    let im = InterpretedModel::new(&d, &p).expect("evaluates");
    let mut st = DenseStepper::new(&im, &[0], h).expect("stepper");
    st.start(&[]);
    st.set_state(&state);
    st
}

/// A body on a spring and a bound/rebound damper to the ground (no road), released at rest
/// from `x0`: between two extremes the velocity keeps its sign, so each half cycle is a linear
/// damped oscillator from rest, `x(t) = A e^{−ζωt}(cos ω_d t + ζω/ω_d sin ω_d t)`, and the next
/// extreme is `−A e^{−πζ/√(1−ζ²)}` at `t = π/ω_d`, with the half cycle's own ζ (rebound when
/// the body rises, `Δ̇ > 0`).
#[test]
fn a_bound_rebound_damper_decays_by_the_closed_form_of_each_half_cycle() {
    let (m, k, cb, cr): (f64, f64, f64, f64) = (100.0, 10_000.0, 100.0, 300.0);
    let yaml = "model: sdof
parameters:
  m: {value: 100, unit: kg, source: test}
  k: {value: 10, unit: kN/m, source: test}
  c_b: {value: 100, unit: N*s/m, source: test}
  c_r: {value: 300, unit: N*s/m, source: test}
bodies:
  body: {mass: m, motions: [bounce]}
points:
  p: {body: body, x: 0}
springs:
  s: {from: p, to: ground, stiffness: k}
dampers:
  d: {from: p, to: ground, damping: {bound: c_b, rebound: c_r}}
outputs:
  z: {kind: vertical_displacement, point: body}
";
    let h = 1e-5;
    let x0 = -0.05;
    let mut st = released(yaml, h, [x0, 0.0, -k * x0 / m]);
    let w = (k / m).sqrt();
    let (mut t, mut prev_v, mut peaks) = (0.0, 0.0, vec![(0.0, x0)]);
    while peaks.len() < 6 {
        st.advance(&[]);
        t += h;
        let s = st.state();
        let v = s[1];
        if v * prev_v < 0.0 {
            // The sample after the extreme: off it by under ½ ω² A h², far below the tolerance.
            peaks.push((t, s[0]));
        }
        prev_v = v;
        assert!(t < 5.0, "no extremes");
    }
    let (mut amplitude, mut time) = (x0, 0.0);
    for pair in peaks.windows(2) {
        // Rising from a trough is rebound (extension of body-to-ground); falling is bound.
        let c = if amplitude < 0.0 { cr } else { cb };
        let zeta = c / (2.0 * (k * m).sqrt());
        let wd = w * (1.0 - zeta * zeta).sqrt();
        amplitude *= -(-PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        time += PI / wd;
        let (ts, xs) = pair[1];
        assert!(
            (xs - amplitude).abs() <= 1e-4 * x0.abs(),
            "extreme at {ts} s: {xs} m vs closed form {amplitude} m"
        );
        assert!(
            (ts - time).abs() <= 2.0 * h,
            "extreme at {ts} s vs closed form {time} s"
        );
    }
    // A symmetric damper with the mean coefficient would not alternate: the two half-cycle
    // ratios differ, so the test sees the asymmetry.
    let r1 = peaks[2].1 / peaks[1].1;
    let r2 = peaks[3].1 / peaks[2].1;
    assert!((r1 - r2).abs() > 0.05, "ratios {r1} and {r2}");
}

/// A body on a spring with a bump stop, undamped, released at rest pressed `A` into compression
/// (beyond the gap `g`): in contact it oscillates about `x_e = −k_b g/(k + k_b)` at
/// `ω₂ = √((k + k_b)/m)` and leaves the stop at `x = −g` after
/// `t₁ = acos((−g − x_e)/(−A − x_e))/ω₂`; then, free, it rises to the peak energy allows,
/// `√(2E/k)` with `E = ½ k A² + ½ k_b (A − g)²`.
#[test]
fn a_bump_stop_releases_at_the_closed_form_time_and_returns_its_energy() {
    let (m, k, kb, g, a) = (100.0_f64, 10_000.0_f64, 40_000.0_f64, 0.01_f64, 0.03_f64);
    let yaml = "model: stop
parameters:
  m: {value: 100, unit: kg, source: test}
  k: {value: 10, unit: kN/m, source: test}
  k_b: {value: 40, unit: kN/m, source: test}
  gap: {value: 10, unit: mm, source: test}
bodies:
  body: {mass: m, motions: [bounce]}
points:
  p: {body: body, x: 0}
springs:
  s: {from: p, to: ground, stiffness: k, bump_stop: {gap: gap, stiffness: k_b}}
outputs:
  z: {kind: vertical_displacement, point: body}
";
    let h = 1e-5;
    let x0 = -a;
    let mut st = released(yaml, h, [x0, 0.0, -(k * x0 + kb * (x0 + g)) / m]);
    let xe = -kb * g / (k + kb);
    let t1 = ((-g - xe) / (x0 - xe)).acos() / ((k + kb) / m).sqrt();
    let peak = ((k * a * a + kb * (a - g) * (a - g)) / k).sqrt();
    let (mut t, mut left, mut top) = (0.0, None, f64::NEG_INFINITY);
    while t < 0.5 {
        st.advance(&[]);
        t += h;
        let x = st.state()[0];
        if left.is_none() && x > -g {
            left = Some(t);
        }
        top = ridegen_runtime::float::max_nan(top, x);
    }
    let left = left.expect("leaves the stop");
    assert!((left - t1).abs() <= 2.0 * h, "leaves at {left} s vs {t1} s");
    assert!((top - peak).abs() <= 1e-5 * peak, "peak {top} m vs {peak} m");
    assert_eq!(st.nonlinear_name(0), ("s", "on the bump stop"));
}

/// A quarter car on a road rough enough that the wheel lifts, the bump and rebound stops
/// engage and both dampers work in bound and rebound: the discrete energy balance of the
/// average-acceleration step, `Δ(T + V) = Σ (q⁺ − q)·(f⁺ + f)/2`, must hold with every force
/// evaluated here from the laws as written in the model (not the stepper's corrections): input
/// work of the tire = stored (kinetic, spring, stops) + dissipated (dampers), to 1e-6 of the
/// input work.
#[test]
fn energy_balances_over_a_run_with_every_kind_of_element() {
    let yaml = "model: quarter
parameters:
  m_b: {value: 300, unit: kg, source: test}
  m_w: {value: 40, unit: kg, source: test}
  k_s: {value: 20, unit: kN/m, source: test}
  c_b: {value: 600, unit: N*s/m, source: test}
  c_r: {value: 1800, unit: N*s/m, source: test}
  v_1: {value: 0.1, unit: m/s, source: test}
  f_b1: {value: -80, unit: N, source: test}
  f_b2: {value: -200, unit: N, source: test}
  f_r1: {value: 150, unit: N, source: test}
  f_r2: {value: 300, unit: N, source: test}
  v_2: {value: 1, unit: m/s, source: test}
  gap_b: {value: 25, unit: mm, source: test}
  k_bump: {value: 200, unit: kN/m, source: test}
  gap_r: {value: 30, unit: mm, source: test}
  k_reb: {value: 100, unit: kN/m, source: test}
  k_t: {value: 200, unit: kN/m, source: test}
  c_t: {value: 100, unit: N*s/m, source: test}
bodies:
  body: {mass: m_b, motions: [bounce]}
axles:
  wheel:
    body: body
    x: 0
    mass: m_w
    suspension:
      stiffness: k_s
      damping: {bound: c_b, rebound: c_r}
      bump_stop: {gap: gap_b, stiffness: k_bump}
      rebound_stop: {gap: gap_r, stiffness: k_reb}
    tire: {stiffness: k_t, damping: c_t, lift_off: true}
    contact: road
points:
  top: {body: body, x: 0}
dampers:
  digressive:
    from: top
    to: wheel
    damping: {table: [[-v_2, f_b2], [-v_1, f_b1], [0, 0], [v_1, f_r1], [v_2, f_r2]]}
outputs:
  z: {kind: vertical_displacement, point: body}
";
    let (mb, mw, ks, cb, cr, kt, ct) = (300.0, 40.0, 20_000.0, 600.0, 1800.0, 200_000.0, 100.0);
    let (gb, kbump, gr, kreb) = (0.025, 200_000.0, 0.030, 100_000.0);
    let table = [
        (-1.0, -200.0),
        (-0.1, -80.0),
        (0.0, 0.0),
        (0.1, 150.0),
        (1.0, 300.0),
    ];
    let g = 9.80665;
    let p_load = (mb + mw) * g;
    let (d, p) = model(yaml);
    assert_eq!(d.nonlinear.len(), 5, "tire, two dampers, two stops");
    let im = InterpretedModel::new(&d, &p).expect("evaluates");
    // The laws, written out again: tensions of the dampers and stops, the tire's total force.
    let damper = |rate: f64| if rate < 0.0 { cb * rate } else { cr * rate };
    let tabulated = |rate: f64| {
        let seg = |(v0, f0): (f64, f64), (v1, f1): (f64, f64)| f0 + (f1 - f0) / (v1 - v0) * (rate - v0);
        let k = table
            .windows(2)
            .position(|w| rate < w[1].0)
            .unwrap_or(table.len() - 2);
        seg(table[k], table[k + 1])
    };
    let stops = |defl: f64| {
        if defl < -gb {
            kbump * (defl + gb)
        } else if defl > gr {
            kreb * (defl - gr)
        } else {
            0.0
        }
    };
    let tire = |r: f64, rd: f64, zw: f64, vw: f64| (p_load + kt * (r - zw) + ct * (rd - vw)).max(0.0);

    let rate = 5_000.0;
    let h = 1.0 / rate;
    let road = |t: f64| {
        let parts = [(0.06, 1.1), (0.03, 4.0), (0.012, 11.0)];
        let r: f64 = parts.iter().map(|(a, f)| a * (2.0 * PI * f * t).sin()).sum();
        let rd: f64 = parts
            .iter()
            .map(|(a, f)| a * 2.0 * PI * f * (2.0 * PI * f * t).cos())
            .sum();
        (r, rd)
    };
    let mut st = DenseStepper::new(&im, &[0], h).expect("stepper");
    let (r0, rd0) = road(0.0);
    st.start(&[r0, rd0]);
    // Coordinates: body.bounce, wheel.
    let forces = |s: &[f64], r: f64, rd: f64| {
        let (zb, zw, vb, vw) = (s[0], s[1], s[2], s[3]);
        let (defl, rate) = (zb - zw, vb - vw);
        let dampers = damper(rate) + tabulated(rate);
        let stop = stops(defl);
        let tire = tire(r, rd, zw, vw) - p_load;
        (dampers, stop, tire, defl)
    };
    let energy =
        |s: &[f64]| 0.5 * mb * s[2] * s[2] + 0.5 * mw * s[3] * s[3] + 0.5 * ks * (s[0] - s[1]).powi(2);
    let (mut input, mut dissipated, mut stop_work, mut scale) = (0.0, 0.0, 0.0, 0.0);
    let mut prev = st.state().to_vec();
    let mut prev_f = forces(&prev, r0, rd0);
    let e0 = energy(&prev);
    let mut counts = [0usize; 5];
    let steps = (8.0 * rate) as usize;
    for i in 1..=steps {
        let (r, rd) = road(i as f64 * h);
        st.advance(&[r, rd]);
        let s = st.state().to_vec();
        let f = forces(&s, r, rd);
        let (dzw, ddefl) = (s[1] - prev[1], f.3 - prev_f.3);
        let w_in = dzw * 0.5 * (f.2 + prev_f.2);
        input += w_in;
        scale += w_in.abs();
        dissipated += ddefl * 0.5 * (f.0 + prev_f.0);
        stop_work += ddefl * 0.5 * (f.1 + prev_f.1);
        for (k, c) in counts.iter_mut().enumerate() {
            *c += usize::from(st.nonlinear_state(k));
        }
        prev = s;
        prev_f = f;
    }
    let stored = energy(&prev) - e0 + stop_work;
    let residual = input - stored - dissipated;
    assert!(
        residual.abs() <= 1e-6 * scale,
        "input {input} J ≠ stored {stored} J + dissipated {dissipated} J (residual {residual} J, scale {scale} J)"
    );
    assert!(dissipated > 0.0, "the dampers dissipate: {dissipated} J");
    // The run exercised every element's nonlinear state.
    for (k, c) in counts.iter().enumerate() {
        let (name, state) = st.nonlinear_name(k);
        assert!(*c > 0 && *c < steps, "{name} {state}: {c} of {steps} steps");
    }
}

/// The bundled nonlinear variant of the paper's vehicle has exactly the paper model's linear
/// model: its dampers' bound and rebound coefficients average to the paper's c_i (exactly, in
/// the exact algebra) and its stops are open at rest, so M, C, K, Kq, Cq, the output maps and
/// the gravity force are equal entry for entry at the file's values; only the elements differ.
#[test]
fn the_nonlinear_tractor_is_the_paper_model_in_the_frequency_domain() {
    let read = |name: &str| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("models")
            .join(name);
        let m = ridegen_model_spec::spec::load_file(&path).expect("loads");
        let d = derive(&m).expect("derives");
        let n = d.evaluate(&m.default_parameters()).expect("evaluates");
        (d, n)
    };
    let (d0, n0) = read("tractor_semitrailer.yaml");
    let (d1, n1) = read("tractor_semitrailer_nonlinear.yaml");
    assert!(d0.nonlinear.is_empty());
    assert_eq!(d1.nonlinear.len(), 18, "six tires, six dampers, six bump stops");
    assert_eq!(
        (&n0.mass, &n0.damping, &n0.stiffness),
        (&n1.mass, &n1.damping, &n1.stiffness)
    );
    assert_eq!(
        (&n0.input_stiffness, &n0.input_damping),
        (&n1.input_stiffness, &n1.input_damping)
    );
    assert_eq!((&n0.outputs, &n0.gravity_force), (&n1.outputs, &n1.gravity_force));
    // The damping entries are the same expressions, not only the same numbers.
    assert_eq!(d0.damping.entries, d1.damping.entries);
}

/// Lift-off in three dimensions: the laterally symmetric 3-D tractor semi-trailer
/// (`models/tractor_semitrailer_3d.yaml`, each axle's tire split between its two wheels) with
/// every wheel allowed to lift, on two identical tracks, is the pitch-plane model with every
/// tire allowed to lift: each wheel carries half its axle's load and half its dynamic force,
/// so it lifts exactly when the axle's tire does, and the seat's history is the same.
#[test]
fn symmetric_lift_off_on_identical_tracks_is_the_pitch_plane_model() {
    use ridegen_analysis::simulate::{RoadInput, simulate_on};
    let lifting = |name: &str| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("models")
            .join(name);
        let text = std::fs::read_to_string(&path).expect("bundled");
        let (out, n) = lifting::every_tire_lifts(&text);
        assert_eq!(n, 6, "{name}: six axles' tires");
        let m = load(&out, name).unwrap_or_else(|e| panic!("{e}"));
        let d = derive(&m).unwrap_or_else(|e| panic!("{e}"));
        (m, d)
    };
    let (m2, d2) = lifting("tractor_semitrailer.yaml");
    let (m3, d3) = lifting("tractor_semitrailer_3d.yaml");
    let (p2, p3) = (m2.default_parameters(), m3.default_parameters());
    let (im2, im3) = (
        InterpretedModel::new(&d2, &p2).expect("evaluates"),
        InterpretedModel::new(&d3, &p3).expect("evaluates"),
    );
    // A road of three harmonics seen at 60 km/h by each contact at its delay (both wheels of
    // an axle at the same station see the same elevation).
    let (rate, speed, samples) = (1000.0, 60.0 / 3.6, 8000);
    let input = |m: &ridegen_model_spec::spec::Model, p| {
        let contacts = ridegen_analysis::response::contact_offsets(m, p).expect("contacts");
        let (mut z, mut zd) = (Vec::new(), Vec::new());
        for (_, behind) in &contacts {
            let (mut e, mut v) = (Vec::new(), Vec::new());
            for i in 0..samples {
                let t = i as f64 / rate - behind / speed;
                let (mut a, mut b) = (0.0, 0.0);
                for (amp, f) in [(0.05, 1.3), (0.02, 3.1), (0.012, 10.5)] {
                    let w = 2.0 * PI * f;
                    a += amp * (w * t).sin();
                    b += amp * w * (w * t).cos();
                }
                e.push(a);
                v.push(b);
            }
            z.push(e);
            zd.push(v);
        }
        RoadInput::from_histories(contacts, z, zd, rate).expect("road")
    };
    let seat = |im: &InterpretedModel| {
        let index = im
            .derivation
            .outputs
            .iter()
            .position(|o| o.name == "driver_seat_vertical")
            .expect("seat");
        vec![ridegen_analysis::response::OutputRequest {
            index,
            weighting: None,
        }]
    };
    let s2 = simulate_on(&im2, &seat(&im2), &input(&m2, &p2)).expect("simulates");
    let s3 = simulate_on(&im3, &seat(&im3), &input(&m3, &p3)).expect("simulates");
    let (a, b) = (&s2.outputs[0], &s3.outputs[0]);
    for (i, (x, y)) in a.raw.iter().zip(&b.raw).enumerate() {
        assert!((x - y).abs() <= 1e-9 * a.metrics.rms, "sample {i}: {x} vs {y}");
    }
    assert_eq!(s3.nonlinear.len(), 12);
    let mut lifted = false;
    for (k, axle) in s2.nonlinear.iter().enumerate() {
        lifted |= axle.fraction > 0.0;
        for wheel in &s3.nonlinear[2 * k..2 * k + 2] {
            assert_eq!(
                wheel.fraction, axle.fraction,
                "{} vs {}",
                wheel.element, axle.element
            );
        }
    }
    assert!(lifted, "no wheel lifted: the test would not see lift-off");
}
