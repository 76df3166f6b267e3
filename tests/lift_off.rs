//! Tires that leave the road (`lift_off: true`) in the time domain, against references the
//! stepping does not use: the linear run (where no wheel lifts), the closed-form lift-off
//! time of a two-mass quarter car on a road that falls away, and the sign of the tire force.

use nalgebra::{DMatrix, DVector};
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::response::default_requests;
use ridegen_analysis::simulate::{RoadInput, SimulationSettings, road_input, simulate_on};
use ridegen_model_spec::derive::derive;
use ridegen_model_spec::spec::load;
use ridegen_runtime::road::RoadProfile;
use std::path::Path;

fn bundled(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("models").join(name))
        .expect("bundled model")
}

#[path = "common/lifting.rs"]
mod lifting;

/// The tractor semi-trailer with every tire allowed to lift.
fn lifting_tractor() -> String {
    let (out, n) = lifting::every_tire_lifts(&bundled("tractor_semitrailer.yaml"));
    assert_eq!(n, 6, "six tires");
    out
}

fn run(yaml: &str, road: &str, speed_mps: f64) -> ridegen_analysis::simulate::Simulation {
    let m = load(yaml, "model.yaml").expect("loads");
    let d = derive(&m).expect("derives");
    let p = m.default_parameters();
    let im = InterpretedModel::new(&d, &p).expect("evaluates");
    let settings = SimulationSettings {
        road: RoadProfile::parse(road).expect("road"),
        speed_mps,
        duration_s: 8.0,
        rate_hz: 1000.0,
        seed: 4,
        lead_in_s: 1.0,
        tracks: None,
    };
    let input = road_input(&im, &p, &settings).expect("road");
    simulate_on(&im, &default_requests(&im), &input).expect("simulates")
}

/// On a smooth road no wheel lifts, and the nonlinear stepping is the linear one to 1e-9 of
/// each output's r.m.s. at every sample.
#[test]
fn at_small_amplitude_the_nonlinear_run_is_the_linear_one() {
    let linear = run(&bundled("tractor_semitrailer.yaml"), "iso8608:A", 10.0);
    let lifting = run(&lifting_tractor(), "iso8608:A", 10.0);
    assert!(linear.nonlinear.is_empty());
    assert_eq!(lifting.nonlinear.len(), 6);
    assert!(
        lifting
            .nonlinear
            .iter()
            .all(|n| n.fraction == 0.0 && n.state == "airborne")
    );
    for (a, b) in linear.outputs.iter().zip(&lifting.outputs) {
        let tol = 1e-9 * a.metrics.rms;
        for (i, (x, y)) in a.raw.iter().zip(&b.raw).enumerate() {
            assert!((x - y).abs() <= tol, "{} sample {i}: {x} vs {y}", a.name);
        }
    }
}

/// On a very rough road wheels lift: the tire force never pulls (the dynamic force never goes
/// below minus the static load, and equals it exactly while airborne), and the run departs
/// from the linear one, whose tire forces do pull.
#[test]
fn on_a_rough_road_tires_never_pull() {
    let yaml = lifting_tractor();
    let m = load(&yaml, "model.yaml").expect("loads");
    let d = derive(&m).expect("derives");
    let im = InterpretedModel::new(&d, &m.default_parameters()).expect("evaluates");
    let loads = im.static_equilibrium().expect("static").contact_loads;
    let lifting = run(&yaml, "gd0=4e-3", 16.7);
    let linear = run(&bundled("tractor_semitrailer.yaml"), "gd0=4e-3", 16.7);
    assert!(
        lifting.nonlinear.iter().all(|n| n.fraction > 0.01),
        "{:?}",
        lifting.nonlinear
    );
    for (a, (_, p)) in loads.iter().enumerate() {
        let name = format!("tire_force_{}", a + 1);
        let force = |s: &ridegen_analysis::simulate::Simulation| {
            s.outputs
                .iter()
                .find(|o| o.name == name)
                .expect("tire force")
                .raw
                .clone()
        };
        let p = *p;
        let (nl, lin) = (force(&lifting), force(&linear));
        let min = nl.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(min >= -p * (1.0 + 1e-12), "{name}: {min} N below −P = {} N", -p);
        // Airborne, no force at all: the dynamic force is −P (to rounding of the correction).
        let at_minus_p = nl.iter().filter(|&&f| (f + p).abs() <= 1e-9 * p).count() as f64 / nl.len() as f64;
        let fraction = lifting.nonlinear[a].fraction;
        assert!(
            (at_minus_p - fraction).abs() < 1e-12,
            "{name}: {at_minus_p} vs {fraction}"
        );
        assert!(lin.iter().any(|&f| f < -p), "the linear {name} pulls");
    }
}

/// A two-mass quarter car (no dampers) on a road that falls away with constant acceleration
/// `α > g`, `r = −α t²/2`: in contact the response is `z = r 1 + c − Σ φ_i (φ_iᵀ M c) cos ω_i t`
/// with `K c = α M 1` (the rigid translation follows the road), so the tire force
/// `P + k_t (r − z_w)` is a sum of cosines that first reaches zero at the lift-off time. The
/// simulation's first airborne sample is within a step of it.
#[test]
fn a_quarter_car_leaves_a_falling_road_at_the_closed_form_time() {
    let (mb, mw, ks, kt, g): (f64, f64, f64, f64, f64) = (300.0, 40.0, 20_000.0, 200_000.0, 9.80665);
    let yaml = "model: drop
parameters:
  m_b: {value: 300, unit: kg, source: test}
  m_w: {value: 40, unit: kg, source: test}
  k_s: {value: 20, unit: kN/m, source: test}
  k_t: {value: 200, unit: kN/m, source: test}
bodies:
  body: {mass: m_b, motions: [bounce]}
axles:
  wheel: {body: body, x: 0, mass: m_w, suspension: {stiffness: k_s}, tire: {stiffness: k_t, lift_off: true}}
outputs:
  tire: {kind: dynamic_tire_force, axle: wheel}
  body_z: {kind: vertical_displacement, point: body}
  deflection: {kind: suspension_deflection, spring: wheel}
";
    let alpha = 1.3 * g;
    // The closed form.
    let mass = DMatrix::from_diagonal(&DVector::from_vec(vec![mb, mw]));
    let k = DMatrix::from_row_slice(2, 2, &[ks, -ks, -ks, ks + kt]);
    let c = k
        .clone()
        .lu()
        .solve(&(&mass * DVector::from_vec(vec![alpha, alpha])))
        .expect("regular");
    let m_half = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0 / mb.sqrt(), 1.0 / mw.sqrt()]));
    let eig = (&m_half * &k * &m_half).symmetric_eigen();
    let phis: Vec<(f64, DVector<f64>)> = (0..2)
        .map(|i| (eig.eigenvalues[i].sqrt(), &m_half * eig.eigenvectors.column(i)))
        .collect();
    let p = (mb + mw) * g;
    let force = |t: f64| {
        let zh_w: f64 = phis
            .iter()
            .map(|(w, phi)| -phi[1] * (phi.transpose() * &mass * &c)[0] * (w * t).cos())
            .sum();
        p - kt * (c[1] + zh_w)
    };
    let (mut lo, mut hi) = (0.0, 0.0);
    let dt = 1e-5;
    while force(hi) > 0.0 {
        lo = hi;
        hi += dt;
        assert!(hi < 2.0, "the closed form never lifts");
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if force(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    let t_lift = 0.5 * (lo + hi);
    // The simulation on the same road.
    let m = load(yaml, "drop.yaml").expect("loads");
    let d = derive(&m).expect("derives");
    let im = InterpretedModel::new(&d, &m.default_parameters()).expect("evaluates");
    let rate = 10_000.0;
    let h = 1.0 / rate;
    let samples = (2.0 * t_lift * rate) as usize;
    let t: Vec<f64> = (0..samples).map(|i| i as f64 * h).collect();
    let road = RoadInput::from_histories(
        vec![("wheel".into(), 0.0)],
        vec![t.iter().map(|t| -0.5 * alpha * t * t).collect()],
        vec![t.iter().map(|t| -alpha * t).collect()],
        rate,
    )
    .expect("road");
    let sim = simulate_on(&im, &default_requests(&im), &road).expect("simulates");
    let tire = &sim.outputs[0].raw;
    let first = tire
        .iter()
        .position(|&f| (f + p).abs() <= 1e-9 * p)
        .expect("the wheel lifts");
    let t_sim = first as f64 * h;
    assert!(
        t_sim >= t_lift - h && t_sim <= t_lift + 2.0 * h,
        "lift-off at {t_sim} s (sample {first}) vs closed form {t_lift} s"
    );
    // After it the pair is in free flight (the road falls away faster than g): its centre of
    // mass accelerates at −g, so with the scheme's trapezoidal rule its second differences are
    // exactly −g h² (the wheel's position is the body's minus the suspension's extension).
    let (zb, defl) = (&sim.outputs[1].raw, &sim.outputs[2].raw);
    let cg: Vec<f64> = (0..samples)
        .map(|i| (mb * zb[i] + mw * (zb[i] - defl[i])) / (mb + mw))
        .collect();
    assert!(
        tire[first..].iter().all(|&f| (f + p).abs() <= 1e-9 * p),
        "the wheel stays airborne"
    );
    for i in first + 2..samples - 1 {
        let second = cg[i + 1] - 2.0 * cg[i] + cg[i - 1];
        assert!(
            (second + g * h * h).abs() <= 1e-6 * g * h * h,
            "sample {i}: {second} vs {}",
            -g * h * h
        );
    }
    // Before it, the simulated tire force follows the closed form (the scheme's period error
    // at 10 kHz is far below this tolerance).
    for i in (0..first).step_by(50) {
        let exact = force(t[i]) - p;
        assert!(
            (tire[i] - exact).abs() <= 2e-3 * p,
            "t = {}: {} vs {exact}",
            t[i],
            tire[i]
        );
    }
}
