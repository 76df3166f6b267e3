//! Three-dimensional models (issue 13): roll, both wheel tracks, beam axles, anti-roll bars.
//!
//! Each test checks the derivation against something it does not share code with:
//! - the laterally symmetric `models/tractor_semitrailer_3d.yaml` against the pitch-plane
//!   `models/tractor_semitrailer.yaml` — the same exact M, C, K on the pitch-plane coordinates,
//!   roll decoupled, the two tracks' input columns summing to the pitch-plane one, the same
//!   modes and the same weighted seat acceleration on a road whose two tracks are identical;
//! - closed forms: the roll frequency of one body on two springs, a beam axle's roll hop
//!   frequency, an anti-roll bar's roll stiffness `k_θ (s/L)²`, the product of inertia;
//! - static equilibrium: per wheel, left = right for the symmetric vehicle, and force and both
//!   moments balanced with an off-centre load.

use nalgebra::DMatrix;
use ridegen::runtime::metrics::Band;
use ridegen::runtime::modes::undamped;
use ridegen::runtime::road::{RoadClass, RoadProfile};
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::response::{LogGrid, default_requests};
use ridegen_model_spec::derive::{Derivation, derive};
use ridegen_model_spec::spec::{Model, load, load_file};
use ridegen_model_spec::symbolic::Expr;
use std::f64::consts::PI;
use std::path::Path;

fn bundled(file: &str) -> (Model, Derivation) {
    let m = load_file(&Path::new("models").join(file)).expect("loads");
    let d = derive(&m).expect("derives");
    (m, d)
}

fn inline(text: &str) -> (Model, Derivation) {
    let m = load(text, "inline.yaml").unwrap_or_else(|e| panic!("{e}"));
    let d = derive(&m).unwrap_or_else(|e| panic!("{e}"));
    (m, d)
}

fn coordinate(d: &Derivation, name: &str) -> usize {
    d.coordinates
        .iter()
        .position(|c| c.name == name)
        .unwrap_or_else(|| panic!("no coordinate {name}"))
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    // Fails on NaN: the comparison is false.
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

/// Undamped natural frequencies, Hz, ascending.
fn frequencies_hz(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Vec<f64> {
    let (w2, _) = undamped(m, k).expect("modes");
    w2.iter().map(|w| w.sqrt() / (2.0 * PI)).collect()
}

// ---------------------------------------------------------------------------------------------
// The symmetric 3-D tractor semi-trailer against the paper's pitch-plane model
// ---------------------------------------------------------------------------------------------

#[test]
fn symmetric_3d_tractor_has_the_pitch_plane_matrices_exactly_and_roll_decouples() {
    let (_, d2) = bundled("tractor_semitrailer.yaml");
    let (_, d3) = bundled("tractor_semitrailer_3d.yaml");
    let n2 = d2.coordinates.len();
    assert_eq!(n2, 9);
    assert_eq!(d3.coordinates.len(), 16, "9 + tractor roll + 6 axle rolls");
    // The pitch-plane coordinates come first, in the 9-DOF model's order.
    for (i, c) in d2.coordinates.iter().enumerate() {
        assert_eq!(d3.coordinates[i].name, c.name);
    }
    for (what, a, b) in [
        ("M", &d3.mass, &d2.mass),
        ("C", &d3.damping, &d2.damping),
        ("K", &d3.stiffness, &d2.stiffness),
    ] {
        for i in 0..n2 {
            for j in 0..n2 {
                // Exact: each wheel's k/2 twice is k, symbol for symbol.
                assert_eq!(a.get(i, j), b.get(i, j), "{what}[{i},{j}]");
            }
            for j in n2..d3.coordinates.len() {
                assert!(
                    a.get(i, j).is_zero(),
                    "{what}[{i},{j}] couples bounce/pitch to roll"
                );
            }
        }
    }
    // Each pitch-plane contact q_i is the 3-D model's q_il and q_ir: their input columns sum
    // to the pitch-plane column on the pitch-plane rows, and cancel on every roll row's
    // symmetric part (left and right act with opposite lever arms).
    for (what, a, b) in [
        ("Kq", &d3.input_stiffness, &d2.input_stiffness),
        ("Cq", &d3.input_damping, &d2.input_damping),
    ] {
        for (j, input) in d2.inputs.iter().enumerate() {
            let l = d3
                .inputs
                .iter()
                .position(|r| r.name == format!("{}l", input.name))
                .unwrap();
            let r = d3
                .inputs
                .iter()
                .position(|r| r.name == format!("{}r", input.name))
                .unwrap();
            for i in 0..n2 {
                assert_eq!(
                    &(a.get(i, l) + a.get(i, r)),
                    b.get(i, j),
                    "{what}[{i}, {}]",
                    input.name
                );
            }
            for i in n2..d3.coordinates.len() {
                assert!((a.get(i, l) + a.get(i, r)).is_zero(), "{what} roll row {i}");
            }
        }
    }
    assert!(d3.mass.is_symmetric() && d3.damping.is_symmetric() && d3.stiffness.is_symmetric());
}

#[test]
fn symmetric_3d_tractor_modes_contain_the_pitch_plane_modes() {
    let (m2, d2) = bundled("tractor_semitrailer.yaml");
    let (m3, d3) = bundled("tractor_semitrailer_3d.yaml");
    let i2 = InterpretedModel::new(&d2, &m2.default_parameters()).unwrap();
    let i3 = InterpretedModel::new(&d3, &m3.default_parameters()).unwrap();
    let f2 = frequencies_hz(&i2.mass, &i2.stiffness);
    let f3 = frequencies_hz(&i3.mass, &i3.stiffness);
    // The 3-D model's bounce/pitch block alone has the pitch-plane frequencies...
    let n = 9;
    let block = |m: &DMatrix<f64>, lo: usize, len: usize| m.view((lo, lo), (len, len)).into_owned();
    let fb = frequencies_hz(&block(&i3.mass, 0, n), &block(&i3.stiffness, 0, n));
    for (a, b) in fb.iter().zip(&f2) {
        assert!(rel_close(*a, *b, 1e-12), "bounce/pitch {a} vs {b} Hz");
    }
    // ...and every one of them is a mode of the whole 3-D model.
    for f in &f2 {
        assert!(
            f3.iter().any(|g| rel_close(*f, *g, 1e-9)),
            "pitch-plane mode {f} Hz missing from {f3:?}"
        );
    }
}

/// On a road whose two tracks are identical (coherence 1: every contact sees the one profile,
/// delayed by its distance behind the front axle), the 3-D model's seat — 0.55 m left of the
/// centre line — has the pitch-plane seat's weighted r.m.s. acceleration, and the tractor does
/// not roll.
#[test]
fn symmetric_3d_tractor_on_identical_tracks_gives_the_pitch_plane_a_w() {
    let (m2, d2) = bundled("tractor_semitrailer.yaml");
    let (m3, d3) = bundled("tractor_semitrailer_3d.yaml");
    let road = RoadProfile::iso8608(RoadClass::C);
    let grid = LogGrid::new(Band::new(0.5, 80.0).unwrap(), 400).unwrap();
    let v = 80.0 / 3.6;
    let run = |m: &Model, d: &Derivation| {
        let p = m.default_parameters();
        let im = InterpretedModel::new(d, &p).unwrap();
        // Identical tracks (the default of a two-track model is an isotropic surface).
        let identical = ridegen_analysis::cases::Tracks {
            coherence: ridegen_analysis::cases::Coherence::Identical,
            width: ridegen_analysis::cases::TrackWidth::PerAxle,
        };
        let tracks = ridegen_analysis::cases::has_two_tracks(m).then_some(identical);
        ridegen_analysis::response::ride_response_with(
            &mut ridegen_analysis::engine::Interpreted::new(d),
            d,
            &p,
            &default_requests(&im),
            &road,
            v,
            &grid,
            tracks.as_ref(),
        )
        .unwrap()
    };
    let (r2, r3) = (run(&m2, &d2), run(&m3, &d3));
    let out = |r: &ridegen_analysis::response::RideResponse, name: &str| {
        r.outputs.iter().find(|o| o.name == name).unwrap().clone()
    };
    for name in [
        "driver_seat_vertical",
        "driver_seat_fore_aft",
        "tractor_cg_vertical",
        "trailer_cg_vertical",
    ] {
        let (a, b) = (out(&r2, name), out(&r3, name));
        assert!(
            rel_close(a.weighted_rms, b.weighted_rms, 1e-9),
            "{name}: a_w {} vs {}",
            a.weighted_rms,
            b.weighted_rms
        );
    }
    // The pitch-plane tire force is the sum of the two wheels'; by symmetry each carries half.
    let (t2, t3) = (out(&r2, "tire_force_1"), out(&r3, "tire_force_1l"));
    assert!(
        rel_close(t2.rms, 2.0 * t3.rms, 1e-9),
        "tire force {} vs 2 × {}",
        t2.rms,
        t3.rms
    );
    // Roll is not excited: its a_w is rounding noise against the seat's (m/s² vs rad/s² — the
    // ISO comfort factor 0.63 m/rad makes them comparable).
    let roll = out(&r3, "tractor_roll").weighted_rms;
    let seat = out(&r3, "driver_seat_vertical").weighted_rms;
    assert!(
        roll * 0.63 <= 1e-12 * seat,
        "roll a_w {roll} rad/s² on a symmetric road"
    );
}

#[test]
fn symmetric_3d_tractor_static_loads_are_left_right_equal_and_halve_the_pitch_plane_loads() {
    let (m2, d2) = bundled("tractor_semitrailer.yaml");
    let (m3, d3) = bundled("tractor_semitrailer_3d.yaml");
    let s2 = InterpretedModel::new(&d2, &m2.default_parameters())
        .unwrap()
        .static_equilibrium()
        .unwrap();
    let s3 = InterpretedModel::new(&d3, &m3.default_parameters())
        .unwrap()
        .static_equilibrium()
        .unwrap();
    assert_eq!(s3.contact_loads.len(), 2 * s2.contact_loads.len());
    for (i, (name, load)) in s2.contact_loads.iter().enumerate() {
        let (ln, l) = &s3.contact_loads[2 * i];
        let (rn, r) = &s3.contact_loads[2 * i + 1];
        assert_eq!(
            (ln.as_str(), rn.as_str()),
            (&*format!("{name}l"), &*format!("{name}r"))
        );
        assert!(rel_close(*l, *r, 1e-12), "{name}: left {l} N, right {r} N");
        assert!(rel_close(l + r, *load, 1e-9), "{name}: {l} + {r} vs {load} N");
    }
    // No static roll.
    for (c, q) in &s3.deflections {
        if c.ends_with(".roll") {
            assert!(q.abs() <= 1e-12, "{c} = {q} rad");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Closed forms
// ---------------------------------------------------------------------------------------------

/// One body (bounce and roll) on a spring at each side, `s` apart, to the ground.
const BODY_ON_TWO_SPRINGS: &str = r#"
model: roll_closed_form
parameters:
  m: {value: 1500, unit: kg, assumed: true, note: test}
  I_x: {value: 600, unit: kg*m^2, assumed: true, note: test}
  k: {value: 40000, unit: N/m, assumed: true, note: test}
  s: {value: 1.3, unit: m, assumed: true, note: test}
  h: {value: 0.65, unit: m, assumed: true, note: "s/2"}
bodies:
  body: {mass: m, roll_inertia: I_x, motions: [bounce, roll]}
springs:
  left: {from: {body: body, x: 0, y: h}, to: ground, stiffness: k}
  right: {from: {body: body, x: 0, y: -h}, to: ground, stiffness: k}
points:
  left_edge: {body: body, x: 0, y: h}
outputs:
  roll: {kind: roll_acceleration, body: body}
  left_edge: {kind: vertical_displacement, point: left_edge}
"#;

#[test]
fn roll_frequency_of_a_body_on_two_springs() {
    let (m, d) = inline(BODY_ON_TWO_SPRINGS);
    let im = InterpretedModel::new(&d, &m.default_parameters()).unwrap();
    let (mass, ix, k, s): (f64, f64, f64, f64) = (1500.0, 600.0, 40000.0, 1.3);
    // Roll: K_φ = 2 k (s/2)² = k s²/2; bounce: 2k.
    let roll_hz = (k * s * s / 2.0 / ix).sqrt() / (2.0 * PI);
    let bounce_hz = (2.0 * k / mass).sqrt() / (2.0 * PI);
    let mut expected = [roll_hz, bounce_hz];
    expected.sort_by(f64::total_cmp);
    let f = frequencies_hz(&im.mass, &im.stiffness);
    for (a, b) in f.iter().zip(&expected) {
        assert!(rel_close(*a, *b, 1e-12), "{a} vs {b} Hz");
    }
    // Positive roll raises the left side: the left edge's displacement reads +s/2 per radian.
    let roll = coordinate(&d, "body.roll");
    let row = &im.numeric.outputs[1].displacement;
    assert!(
        rel_close(row[roll], s / 2.0, 1e-15),
        "left edge per unit roll: {}",
        row[roll]
    );
}

/// A beam axle under a body that only bounces: the axle's roll is held by its tires (at ±B/2)
/// and springs (at ±S/2) alone, decoupled from every bounce by symmetry.
const BEAM_AXLE: &str = r#"
model: roll_hop
parameters:
  m_b: {value: 4000, unit: kg, assumed: true, note: test}
  m_a: {value: 700, unit: kg, assumed: true, note: test}
  J_a: {value: 450, unit: kg*m^2, assumed: true, note: test}
  B: {value: 1.9, unit: m, assumed: true, note: test}
  S: {value: 0.9, unit: m, assumed: true, note: test}
  k: {value: 300000, unit: N/m, assumed: true, note: test}
  k_t: {value: 1000000, unit: N/m, assumed: true, note: test}
bodies:
  body: {mass: m_b, motions: [bounce]}
axles:
  axle:
    body: body
    x: 0
    mass: m_a
    track: B
    roll_inertia: J_a
    suspension: {stiffness: k, track: S}
    tire: {stiffness: k_t}
"#;

#[test]
fn roll_hop_frequency_of_a_beam_axle() {
    let (m, d) = inline(BEAM_AXLE);
    let im = InterpretedModel::new(&d, &m.default_parameters()).unwrap();
    let (ja, b, s, k, kt): (f64, f64, f64, f64, f64) = (450.0, 1.9, 0.9, 300000.0, 1000000.0);
    // K_φ = 2 k_t (B/2)² + 2 k (S/2)²; roll hop ω² = K_φ / J.
    let hop_hz = ((kt * b * b / 2.0 + k * s * s / 2.0) / ja).sqrt() / (2.0 * PI);
    let f = frequencies_hz(&im.mass, &im.stiffness);
    assert_eq!(f.len(), 3, "body bounce, axle bounce, axle roll");
    assert!(
        f.iter().any(|g| rel_close(*g, hop_hz, 1e-12)),
        "roll hop {hop_hz} Hz not among {f:?}"
    );
    let roll = coordinate(&d, "axle.roll");
    for i in 0..3 {
        if i != roll {
            assert_eq!(im.stiffness[(i, roll)], 0.0, "roll couples to {i}");
        }
    }
    // The contacts are the two wheels, left first.
    let names: Vec<&str> = d.inputs.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["axle_left", "axle_right"]);
}

/// A body (roll) on a beam axle (roll), with an anti-roll bar given by its geometry.
fn bar_model(bar: &str) -> String {
    format!(
        r#"
model: bar
parameters:
  m_b: {{value: 4000, unit: kg, assumed: true, note: test}}
  I_b: {{value: 2500, unit: kg*m^2, assumed: true, note: test}}
  m_a: {{value: 700, unit: kg, assumed: true, note: test}}
  J_a: {{value: 450, unit: kg*m^2, assumed: true, note: test}}
  B: {{value: 1.9, unit: m, assumed: true, note: test}}
  S: {{value: 0.9, unit: m, assumed: true, note: test}}
  k: {{value: 300000, unit: N/m, assumed: true, note: test}}
  k_t: {{value: 1000000, unit: N/m, assumed: true, note: test}}
  k_theta: {{value: 30000, unit: N*m/rad, assumed: true, note: test}}
  L: {{value: 0.35, unit: m, assumed: true, note: test}}
  l_s: {{value: 1.05, unit: m, assumed: true, note: test}}
bodies:
  body: {{mass: m_b, roll_inertia: I_b, motions: [bounce, roll]}}
axles:
  axle:
    body: body
    x: 0
    mass: m_a
    track: B
    roll_inertia: J_a
    suspension: {{stiffness: k, track: S}}
    tire: {{stiffness: k_t}}
{bar}
"#
    )
}

#[test]
fn anti_roll_bar_adds_its_geometric_roll_stiffness() {
    let (m0, d0) = inline(&bar_model(""));
    let (m1, d1) = inline(&bar_model(
        "anti_roll_bars:\n  bar: {body: body, axle: axle, torsional_stiffness: k_theta, arm: L, link_spacing: l_s}",
    ));
    let k0 = InterpretedModel::new(&d0, &m0.default_parameters())
        .unwrap()
        .stiffness;
    let k1 = InterpretedModel::new(&d1, &m1.default_parameters())
        .unwrap()
        .stiffness;
    // The bar twists by (s/L)(φ_a − φ_b): k_φ = k_θ (s/L)² between the two rolls.
    let k_phi = 30000.0 * (1.05f64 / 0.35).powi(2);
    let (b, a) = (coordinate(&d1, "body.roll"), coordinate(&d1, "axle.roll"));
    let dk = &k1 - &k0;
    for i in 0..dk.nrows() {
        for j in 0..dk.ncols() {
            let expected = match (i == b || i == a, j == b || j == a) {
                (true, true) if i == j => k_phi,
                (true, true) => -k_phi,
                _ => 0.0,
            };
            assert!(
                (dk[(i, j)] - expected).abs() <= 1e-9 * k_phi,
                "ΔK[{i},{j}] = {} vs {expected}",
                dk[(i, j)]
            );
        }
    }
    // With the axle held (a rigid axle: roll stiffness of springs and bar in parallel), the
    // body's roll frequency is √((k S²/2 + k_φ) / I_b).
    let keep = [coordinate(&d1, "body.bounce"), b];
    let sub = |m: &DMatrix<f64>| DMatrix::from_fn(2, 2, |i, j| m[(keep[i], keep[j])]);
    let im = InterpretedModel::new(&d1, &m1.default_parameters()).unwrap();
    let f = frequencies_hz(&sub(&im.mass), &sub(&k1));
    let roll_hz = ((300000.0 * 0.81 / 2.0 + k_phi) / 2500.0).sqrt() / (2.0 * PI);
    assert!(
        f.iter().any(|g| rel_close(*g, roll_hz, 1e-12)),
        "{roll_hz} Hz not in {f:?}"
    );
    // The same bar given by its roll stiffness directly derives the same K.
    let (m2, d2) = inline(&bar_model(
        "anti_roll_bars:\n  bar: {body: body, axle: axle, roll_stiffness: k_theta*(l_s/L)^2}",
    ));
    assert_eq!(d1.stiffness, d2.stiffness);
    let _ = m2;
}

/// The product of inertia `I_xy = ∫ (x − x_g)(y − y_g) dm` enters T as `I_xy φ̇ θ̇`: a body of
/// four 1000 kg points at (±1.5, ±0.4) and (±0.6, ∓0.9) (CG at the origin) has
/// `I_y = Σ m x² = 5220`, `I_x = Σ m y² = 1940` and `I_xy = Σ m x y = 120` kg·m², and the model
/// with those has the mass matrix of the four points.
#[test]
fn product_of_inertia_is_the_point_masses_cross_term() {
    let text = r#"
model: product
parameters:
  m: {value: 4000, unit: kg, assumed: true, note: "four 1000 kg points"}
  I_y: {value: 5220, unit: kg*m^2, assumed: true, note: "sum m x^2"}
  I_x: {value: 1940, unit: kg*m^2, assumed: true, note: "sum m y^2"}
  I_xy: {value: 120, unit: kg*m^2, assumed: true, note: "sum m x y"}
  k: {value: 100000, unit: N/m, assumed: true, note: test}
  a: {value: 1.5, unit: m, assumed: true, note: test}
  b: {value: 0.4, unit: m, assumed: true, note: test}
bodies:
  body: {mass: m, pitch_inertia: I_y, roll_inertia: I_x, inertia_xy: I_xy, motions: [bounce, pitch, roll]}
springs:
  fl: {from: {body: body, x: a, y: b}, to: ground, stiffness: k}
  fr: {from: {body: body, x: a, y: -b}, to: ground, stiffness: k}
  rl: {from: {body: body, x: -a, y: b}, to: ground, stiffness: k}
  rr: {from: {body: body, x: -a, y: -b}, to: ground, stiffness: k}
"#;
    let (m, d) = inline(text);
    let im = InterpretedModel::new(&d, &m.default_parameters()).unwrap();
    // Four points of 1000 kg whose vertical velocities are ż + x θ̇ + y φ̇.
    let mut expected = DMatrix::zeros(3, 3);
    for (x, y) in [(1.5, 0.4), (-1.5, -0.4), (0.6, -0.9), (-0.6, 0.9)] {
        let row = nalgebra::DVector::from_vec(vec![1.0, x, y]);
        expected += (&row * row.transpose()) * 1000.0;
    }
    let order = [
        coordinate(&d, "body.bounce"),
        coordinate(&d, "body.pitch"),
        coordinate(&d, "body.roll"),
    ];
    for i in 0..3 {
        for j in 0..3 {
            let got = im.mass[(order[i], order[j])];
            assert!(
                (got - expected[(i, j)]).abs() <= 1e-9,
                "M[{i},{j}] {got} vs {}",
                expected[(i, j)]
            );
        }
    }
    // Exactly I_xy off the diagonal.
    assert_eq!(
        d.mass.get(order[1], order[2]),
        &Expr::symbol(&ridegen_model_spec::symbolic::Symbol::new("I_xy"))
    );
}

// ---------------------------------------------------------------------------------------------
// Static loads with an off-centre load
// ---------------------------------------------------------------------------------------------

/// A body on two beam axles with its CG `e` left of the centre line and `c` ahead of the
/// middle: the wheel loads carry the weight and both its moments.
const OFF_CENTRE: &str = r#"
model: off_centre
parameters:
  m: {value: 9000, unit: kg, assumed: true, note: test}
  I_y: {value: 30000, unit: kg*m^2, assumed: true, note: test}
  I_x: {value: 5000, unit: kg*m^2, assumed: true, note: test}
  e: {value: 0.3, unit: m, assumed: true, note: "CG left of the centre line"}
  c: {value: 0.4, unit: m, assumed: true, note: "CG ahead of the wheelbase's middle"}
  l: {value: 2.0, unit: m, assumed: true, note: "half wheelbase"}
  m_a: {value: 600, unit: kg, assumed: true, note: test}
  J_a: {value: 400, unit: kg*m^2, assumed: true, note: test}
  B: {value: 2.0, unit: m, assumed: true, note: test}
  S: {value: 1.0, unit: m, assumed: true, note: test}
  k: {value: 250000, unit: N/m, assumed: true, note: test}
  k_t: {value: 900000, unit: N/m, assumed: true, note: test}
  k_bar: {value: 80000, unit: N*m/rad, assumed: true, note: test}
bodies:
  body: {mass: m, pitch_inertia: I_y, roll_inertia: I_x, cg: {x: c, y: e, z: 0}, motions: [bounce, pitch, roll]}
axles:
  front: {body: body, x: l, mass: m_a, track: B, roll_inertia: J_a, suspension: {stiffness: k, track: S}, tire: {stiffness: k_t}}
  rear: {body: body, x: -l, mass: m_a, track: B, roll_inertia: J_a, suspension: {stiffness: k, track: S}, tire: {stiffness: k_t}}
anti_roll_bars:
  front_bar: {body: body, axle: front, roll_stiffness: k_bar}
"#;

#[test]
fn static_wheel_loads_balance_an_off_centre_load() {
    let (m, d) = inline(OFF_CENTRE);
    let s = InterpretedModel::new(&d, &m.default_parameters())
        .unwrap()
        .static_equilibrium()
        .unwrap();
    let g = 9.80665;
    let (mb, ma, e, c, l, half) = (9000.0, 600.0, 0.3, 0.4, 2.0, 1.0);
    let at = |name: &str| -> (f64, f64, f64) {
        let load = s.contact_loads.iter().find(|(n, _)| n == name).unwrap().1;
        let x = if name.starts_with("front") { l } else { -l };
        let y = if name.ends_with("left") { half } else { -half };
        (x, y, load)
    };
    let wheels: Vec<(f64, f64, f64)> = ["front_left", "front_right", "rear_left", "rear_right"]
        .into_iter()
        .map(at)
        .collect();
    let w = g * (mb + 2.0 * ma);
    let sum: f64 = wheels.iter().map(|w| w.2).sum();
    let mx: f64 = wheels.iter().map(|w| w.2 * w.0).sum();
    let my: f64 = wheels.iter().map(|w| w.2 * w.1).sum();
    assert!(rel_close(sum, w, 1e-12), "Σ F {sum} vs {w}");
    // The axles are on the centre line, at ±l.
    assert!(rel_close(mx, g * mb * c, 1e-9), "Σ F x {mx} vs {}", g * mb * c);
    assert!(rel_close(my, g * mb * e, 1e-9), "Σ F y {my} vs {}", g * mb * e);
    // The left wheels carry more; the front more than the rear (CG ahead).
    assert!(wheels[0].2 > wheels[1].2 && wheels[2].2 > wheels[3].2);
    assert!(wheels[0].2 + wheels[1].2 > wheels[2].2 + wheels[3].2);
    // The heavier left side sinks: roll (positive left side up) is negative.
    let roll = s.deflections.iter().find(|(n, _)| n == "body.roll").unwrap().1;
    assert!(roll < 0.0, "body.roll {roll} rad: the loaded left side goes down");
}

// ---------------------------------------------------------------------------------------------
// Two-track roads
// ---------------------------------------------------------------------------------------------

mod two_tracks {
    use super::*;
    use nalgebra::Complex;
    use ridegen::runtime::road::{RoadProfile, contact_phasor, isotropic_coherence};
    use ridegen_analysis::cases::{Coherence, TrackWidth, Tracks, contact_lateral};
    use ridegen_analysis::engine::Interpreted;
    use ridegen_analysis::response::{
        ContactTransfers, OutputRequest, RideResponse, contact_offsets, ride_response_with,
    };
    use ridegen_analysis::simulate::{SimulationSettings, road_input, simulate_on};
    use ridegen_analysis::two_track;

    fn response(
        m: &Model,
        d: &Derivation,
        road: &RoadProfile,
        v: f64,
        grid: &LogGrid,
        tracks: Option<&Tracks>,
    ) -> RideResponse {
        let p = m.default_parameters();
        let im = InterpretedModel::new(d, &p).unwrap();
        let reqs = default_requests(&im);
        ride_response_with(&mut Interpreted::new(d), d, &p, &reqs, road, v, grid, tracks).unwrap()
    }

    /// The output PSD from the per-contact transfer functions, summed over every contact pair
    /// in the test: `Σ_jk Re(H_j e_j conj(H_k e_k)) G C_jk` with the pair's coherence `C_jk`.
    fn cross_spectral_sum(
        transfers: &ContactTransfers,
        o: usize,
        k: usize,
        offsets: &[f64],
        v: f64,
        g: f64,
        coherence: impl Fn(usize, usize) -> f64,
    ) -> f64 {
        let r = offsets.len();
        let w = 2.0 * PI * transfers.frequencies[k];
        let hu: Vec<Complex<f64>> = (0..r)
            .map(|j| transfers.h[o][k * r + j] * contact_phasor(w, offsets[j], v))
            .collect();
        let mut sum = 0.0;
        for j in 0..r {
            for l in 0..r {
                sum += (hu[j] * hu[l].conj()).re * g * coherence(j, l);
            }
        }
        sum
    }

    /// Identical tracks are the single-track road; on two tracks the response equals the full
    /// cross-spectral sum over every contact pair, computed here from the per-contact transfer
    /// functions: with each axle's own track width (the default) the coherence of two contacts
    /// is the isotropic surface's at their own lateral distance `|y_j − y_k|`; with one width
    /// `B` it is 1 on a side and `γ(B)` across; uncorrelated tracks 1 on a side and 0 across.
    #[test]
    fn two_track_psd_is_the_cross_spectral_sum_and_identical_tracks_are_one_track() {
        let (m, d) = bundled("rigid_truck_cab_3d.yaml");
        let p = m.default_parameters();
        let road = RoadProfile::iso8608(RoadClass::C);
        let grid = LogGrid::new(Band::new(0.5, 80.0).unwrap(), 200).unwrap();
        let v = 72.0 / 3.6;
        let lateral: Vec<f64> = contact_lateral(&m, &p).unwrap().iter().map(|c| c.1).collect();
        assert_eq!(lateral, [1.02, -1.02, 0.91, -0.91], "the model's wheels");
        let track = (2.04 + 1.82) / 2.0;
        let with = |coherence, width| Tracks { coherence, width };
        let identical = with(Coherence::Identical, TrackWidth::PerAxle);
        let per_axle = with(Coherence::Isotropic, TrackWidth::PerAxle);
        let uniform = with(Coherence::Isotropic, TrackWidth::Uniform(track));
        let uncorrelated = with(Coherence::Uncorrelated, TrackWidth::PerAxle);
        assert_eq!(Tracks::default_for(&m), Some(per_axle), "the default");
        let one = response(&m, &d, &road, v, &grid, None);
        let same = response(&m, &d, &road, v, &grid, Some(&identical));
        let partial = response(&m, &d, &road, v, &grid, Some(&per_axle));
        for (a, b) in one.outputs.iter().zip(&same.outputs) {
            assert!(rel_close(a.weighted_rms, b.weighted_rms, 1e-12), "{}", a.name);
        }
        // The cross-spectral sums.
        let im = InterpretedModel::new(&d, &p).unwrap();
        let outputs: Vec<usize> = (0..d.outputs.len()).collect();
        let transfers = ContactTransfers::compute(&im, &outputs, grid.frequencies()).unwrap();
        let offsets: Vec<f64> = contact_offsets(&m, &p).unwrap().iter().map(|c| c.1).collect();
        let sides = two_track::contact_sides(&m, &p).unwrap();
        assert_eq!(sides, [1.0, -1.0, 1.0, -1.0]);
        // A pair's coherence at spatial frequency n.
        type PairCoherence<'a> = &'a dyn Fn(f64, usize, usize) -> f64;
        let cases: [(&Tracks, PairCoherence); 3] = [
            (&per_axle, &|n, j, l| {
                isotropic_coherence(n, (lateral[j] - lateral[l]).abs(), road.waviness)
            }),
            (&uniform, &|n, j, l| {
                if sides[j] == sides[l] {
                    1.0
                } else {
                    isotropic_coherence(n, track, road.waviness)
                }
            }),
            (&uncorrelated, &|_, j, l| {
                if sides[j] == sides[l] { 1.0 } else { 0.0 }
            }),
        ];
        for (tracks, coherence) in cases {
            let r = response(&m, &d, &road, v, &grid, Some(tracks));
            for (o, out) in r.outputs.iter().enumerate() {
                for (k, &f) in grid.frequencies().iter().enumerate() {
                    let sum = cross_spectral_sum(&transfers, o, k, &offsets, v, r.road_psd[k], |j, l| {
                        coherence(f / v, j, l)
                    });
                    assert!(
                        (out.psd[k] - sum).abs() <= 1e-9 * sum.abs().max(1e-300) + 1e-300,
                        "{tracks:?}: {} at {f} Hz: {} vs {sum}",
                        out.name,
                        out.psd[k]
                    );
                }
            }
        }
        // Partial coherence excites roll, identical tracks do not.
        let roll = |r: &RideResponse| {
            r.outputs
                .iter()
                .find(|o| o.name == "chassis_roll")
                .unwrap()
                .weighted_rms
        };
        assert!(roll(&same) < 1e-12 * roll(&partial), "roll on identical tracks");
        assert!(roll(&partial) > 0.0);
    }

    /// The frequency-domain a_w on a partially coherent two-track road (each axle on its own
    /// track width) against the time domain's, averaged over independent realisations
    /// (correlated lines: a factor of their coherence matrix, harmonic by harmonic). The
    /// statistical error is estimated from the realisations themselves: the mean of `K`
    /// per-realisation mean squares must be within 3 standard errors `s/√K` (plus 2 % for the
    /// time stepping, the digital weighting filters and the finite record) of the frequency
    /// domain's mean square. The same bound must reject the frequency domain of uncorrelated
    /// tracks (γ = 0) for the roll outputs, so it discriminates.
    #[test]
    fn partial_coherence_frequency_domain_matches_time_domain_realisations() {
        let (m, d) = bundled("rigid_truck_cab_3d.yaml");
        let p = m.default_parameters();
        let im = InterpretedModel::new(&d, &p).unwrap();
        let road = RoadProfile::iso8608(RoadClass::C);
        let v = 72.0 / 3.6;
        let tracks = Tracks::default_for(&m).unwrap();
        // The whole band the road puts in at this speed (n_min V to n_max V).
        let grid = LogGrid::new(Band::new(0.1, 100.0).unwrap(), 3000).unwrap();
        let freq = response(&m, &d, &road, v, &grid, Some(&tracks));
        let uncorrelated = Tracks {
            coherence: Coherence::Uncorrelated,
            ..tracks
        };
        let freq0 = response(&m, &d, &road, v, &grid, Some(&uncorrelated));
        let names = ["driver_seat_vertical", "cab_roll", "chassis_roll"];
        let reqs: Vec<OutputRequest> = default_requests(&im)
            .into_iter()
            .filter(|r| names.contains(&d.outputs[r.index].name.as_str()))
            .collect();
        let (rate, seconds, skip_s, k) = (512.0, 60.0, 10.0, 16);
        let record = (seconds * rate) as usize;
        let skip = (skip_s * rate) as usize;
        let mut ms = vec![Vec::new(); names.len()];
        for seed in 0..k {
            let settings = SimulationSettings {
                road,
                speed_mps: v,
                duration_s: record as f64 / rate,
                rate_hz: rate,
                seed: 1000 + seed,
                lead_in_s: 0.0,
                tracks: Some(tracks),
            };
            let input = road_input(&im, &p, &settings).unwrap();
            let sim = simulate_on(&im, &reqs, &input).unwrap();
            for (i, name) in names.iter().enumerate() {
                let o = sim.outputs.iter().find(|o| o.name == *name).unwrap();
                let w = &o.weighted[skip..];
                ms[i].push(w.iter().map(|x| x * x).sum::<f64>() / w.len() as f64);
            }
        }
        for (i, name) in names.iter().enumerate() {
            let expected = freq
                .outputs
                .iter()
                .find(|o| o.name == *name)
                .unwrap()
                .weighted_rms
                .powi(2);
            let mean = ms[i].iter().sum::<f64>() / k as f64;
            let var = ms[i].iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1) as f64;
            let se = (var / k as f64).sqrt();
            eprintln!(
                "{name}: frequency domain a_w {:.5}, time domain {:.5} (mean of {k}; standard error of a_w² {:.2} %)",
                expected.sqrt(),
                mean.sqrt(),
                100.0 * se / mean
            );
            let bound = |expected: f64| 3.0 * se + 0.02 * expected;
            assert!(
                (mean - expected).abs() <= bound(expected),
                "{name}: a_w² time {mean} vs frequency {expected} (standard error {se})"
            );
            if name.ends_with("roll") {
                let other = freq0
                    .outputs
                    .iter()
                    .find(|o| o.name == *name)
                    .unwrap()
                    .weighted_rms
                    .powi(2);
                assert!(
                    (mean - other).abs() > bound(other),
                    "{name}: the bound does not tell γ = 0 ({other}) from the time domain ({mean})"
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The command line on two tracks
// ---------------------------------------------------------------------------------------------

mod cli {
    use std::process::Command;

    fn ridegen(args: &[&str]) -> (bool, String, String) {
        let out = Command::new(env!("CARGO_BIN_EXE_ridegen"))
            .args(args)
            .output()
            .expect("runs");
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    }

    fn json_a_w(stdout: &str, output: &str) -> f64 {
        let v: serde_json::Value = serde_json::from_str(stdout).expect("JSON");
        v["outputs"][output]["weighted_rms"].as_f64().expect("a number")
    }

    #[test]
    fn response_runs_a_3d_model_on_two_tracks_and_says_so() {
        let base = [
            "response",
            "models/rigid_truck_cab_3d.yaml",
            "--road",
            "iso8608:C",
            "--speed",
            "72",
        ];
        let (ok, text, _) = ridegen(&base);
        assert!(ok);
        assert!(
            text.starts_with(
                "two wheel tracks at each axle's own track width, coherence of an isotropic surface (Dodds and Robson 1973)\n"
            ),
            "{text}"
        );
        let json = |extra: &[&str]| {
            let mut a = base.to_vec();
            a.extend_from_slice(&["--format", "json"]);
            a.extend_from_slice(extra);
            let (ok, out, err) = ridegen(&a);
            assert!(ok, "{err}");
            out
        };
        let isotropic = json(&[]);
        let v: serde_json::Value = serde_json::from_str(&isotropic).unwrap();
        assert_eq!(v["tracks"]["coherence"], "isotropic");
        assert_eq!(v["tracks"]["track_width"], "axles");
        assert_eq!(
            v["tracks"]["track_width_m"].as_f64(),
            Some(1.93),
            "the mean of 2.04 and 1.82 m"
        );
        let uniform = json(&["--track-width", "1.93"]);
        let u: serde_json::Value = serde_json::from_str(&uniform).unwrap();
        assert_eq!(u["tracks"]["track_width"], "uniform");
        // Each axle on its own track width is another input than one mean width.
        assert!(json_a_w(&isotropic, "chassis_roll") != json_a_w(&uniform, "chassis_roll"));
        // Identical tracks do not roll the chassis; wider tracks decorrelate more and roll it
        // harder.
        let identical = json(&["--coherence", "identical"]);
        assert!(json_a_w(&identical, "chassis_roll") < 1e-9 * json_a_w(&isotropic, "chassis_roll"));
        let wide = json(&["--track-width", "3"]);
        assert!(json_a_w(&wide, "chassis_roll") > json_a_w(&isotropic, "chassis_roll"));
        // A pitch-plane model's JSON has no `tracks`.
        let (_, plane, _) = ridegen(&[
            "response",
            "models/tractor_semitrailer.yaml",
            "--road",
            "iso8608:C",
            "--speed",
            "72",
            "--format",
            "json",
        ]);
        assert!(!plane.contains("\"tracks\""));
    }

    #[test]
    fn two_track_flags_are_refused_where_they_do_not_apply() {
        for (model, flag, value, expected) in [
            (
                "models/tractor_semitrailer.yaml",
                "--coherence",
                "isotropic",
                "error: --coherence: every contact of this model is on the centre line, so it runs on one track (a pitch-plane model)\n",
            ),
            (
                "models/rigid_truck_cab_3d.yaml",
                "--coherence",
                "isotropc",
                "error: --coherence: 'isotropc': expected isotropic, identical or uncorrelated\n",
            ),
            (
                "models/rigid_truck_cab_3d.yaml",
                "--track-width",
                "-1",
                "error: --track-width: the track width must be a positive finite number of metres, got -1\n",
            ),
        ] {
            let (ok, _, err) = ridegen(&[
                "response",
                model,
                "--road",
                "iso8608:C",
                "--speed",
                "72",
                flag,
                value,
            ]);
            assert!(!ok, "{model} {flag} {value}");
            assert_eq!(err, expected);
        }
    }
}

/// A measured two-track profile (CSV) with the tracks in anti-phase, `z_l = −z_r =
/// A sin(2π x/λ)`: the symmetric truck neither bounces nor pitches, and its steady roll
/// acceleration has the amplitude `A |Σ_j s_j H_j e^{−iωd_j/V}|` of the frequency response at
/// `f = V/λ` (each contact's transfer function from the frequency domain).
#[test]
fn measured_two_track_profile_in_anti_phase_rolls_at_the_frequency_response_amplitude() {
    use ridegen::runtime::road::contact_phasor;
    use ridegen_analysis::response::{ContactTransfers, contact_offsets};
    use ridegen_analysis::simulate::simulate_on;
    use ridegen_analysis::two_track::{self, MeasuredTracks};
    let (m, d) = bundled("rigid_truck_cab_3d.yaml");
    let p = m.default_parameters();
    let im = InterpretedModel::new(&d, &p).unwrap();
    let (a, lambda, v, rate) = (0.005, 10.0, 10.0, 512.0);
    let mut csv = String::from("distance_m,left_m,right_m\n");
    for i in 0..=6000 {
        let x = i as f64 * 0.05;
        let z = a * (2.0 * PI * x / lambda).sin();
        csv.push_str(&format!("{x},{z},{}\n", -z));
    }
    let tracks = MeasuredTracks::parse_csv(&csv).unwrap();
    let input = two_track::measured_road_input(&im, &p, &tracks, v, rate).unwrap();
    let reqs: Vec<_> = default_requests(&im);
    let sim = simulate_on(&im, &reqs, &input).unwrap();
    let raw = |name: &str| &sim.outputs.iter().find(|o| o.name == name).unwrap().raw;
    // The last 5 s: steady state (the roll modes decay in about 2 s).
    let tail = |name: &str| {
        let r = raw(name);
        r[r.len() - (5.0 * rate) as usize..]
            .iter()
            .fold(0.0, |m: f64, x| ridegen_runtime::float::max_nan(m, x.abs()))
    };
    assert_eq!(tail("cab_pitch"), 0.0, "anti-phase tracks pitch the cab");
    let o = d.outputs.iter().position(|o| o.name == "chassis_roll").unwrap();
    let f = v / lambda;
    let h = ContactTransfers::compute(&im, &[o], &[f]).unwrap();
    let offsets = contact_offsets(&m, &p).unwrap();
    let sides = two_track::contact_sides(&m, &p).unwrap();
    let expected = a
        * (0..offsets.len())
            .map(|j| h.h[0][j] * sides[j] * contact_phasor(2.0 * PI * f, offsets[j].1, v))
            .sum::<nalgebra::Complex<f64>>()
            .norm();
    let got = tail("chassis_roll");
    assert!(
        expected > 0.1,
        "near the roll resonance the response is large: {expected}"
    );
    assert!(
        rel_close(got, expected, 2e-3),
        "roll acceleration amplitude {got} vs {expected} rad/s²"
    );
    // A malformed row is named by its line.
    assert_eq!(
        MeasuredTracks::parse_csv("distance_m,left_m,right_m\n0,0,0\n1,0.1\n").unwrap_err(),
        "line 3: expected 3 fields 'distance_m,left_m,right_m', found 2"
    );
    assert_eq!(
        MeasuredTracks::parse_csv("0,0,0\n1,x,0\n").unwrap_err(),
        "line 2: left_m 'x' is not a finite number (metres)"
    );
    // A segment steeper than any road (its rate V dz/dx could overflow) is refused at its row
    // and column; a steep but finite one and a header in another order are read.
    let steep =
        MeasuredTracks::parse_csv_located("distance_m,right_m,left_m\n0,0,0\n0.1,-1e308,0\n").unwrap_err();
    assert_eq!((steep.line, steep.column), (3, 2), "{}", steep.message);
    assert!(
        steep.message.starts_with("right_m rises -1e308 m"),
        "{}",
        steep.message
    );
    assert!(MeasuredTracks::parse_csv("0,0,0\n0.1,0,100\n").is_ok());
    assert!(MeasuredTracks::parse_csv("0,0,0\n0.1,0,100.1\n").is_err());
}

/// A full car on four independent wheels with an anti-roll bar across each axle line (the
/// front one by its roll stiffness, the rear one by its torsional stiffness, arm and link
/// spacing), the body's CG `e` to the left of the centre line. `BAR_FRONT` / `BAR_REAR` are
/// replaced by the bars' lines.
const INDEPENDENT_CAR: &str = "model: independent_car
parameters:
  m: {value: 1400, unit: kg, source: test}
  I_y: {value: 2200, unit: kg*m^2, source: test}
  I_x: {value: 500, unit: kg*m^2, source: test}
  m_w: {value: 40, unit: kg, source: test}
  k_f: {value: 30, unit: kN/m, source: test}
  k_r: {value: 26, unit: kN/m, source: test}
  c: {value: 2, unit: kN*s/m, source: test}
  k_t: {value: 220, unit: kN/m, source: test}
  a: {value: 1.2, unit: m, source: test}
  b: {value: 1.5, unit: m, source: test}
  t_f: {value: 1.55, unit: m, source: test}
  t_r: {value: 1.5, unit: m, source: test}
  e: {value: 0.08, unit: m, source: test}
  k_bar: {value: 25, unit: kN*m/rad, source: test}
  k_theta: {value: 3, unit: kN*m/rad, source: test}
  L: {value: 0.25, unit: m, source: test}
  s: {value: 1.1, unit: m, source: test}
bodies:
  body: {mass: m, pitch_inertia: I_y, roll_inertia: I_x, cg: {x: 0, y: e}, motions: [bounce, pitch, roll]}
axles:
  fl: {body: body, x: a, y: t_f/2, mass: m_w, suspension: {stiffness: k_f, damping: c}, tire: {stiffness: k_t}}
  fr: {body: body, x: a, y: -t_f/2, mass: m_w, suspension: {stiffness: k_f, damping: c}, tire: {stiffness: k_t}}
  rl: {body: body, x: -b, y: t_r/2, mass: m_w, suspension: {stiffness: k_r, damping: c}, tire: {stiffness: k_t}}
  rr: {body: body, x: -b, y: -t_r/2, mass: m_w, suspension: {stiffness: k_r, damping: c}, tire: {stiffness: k_t}}
anti_roll_bars:
BAR_FRONT
BAR_REAR
outputs:
  roll: {kind: roll_acceleration, body: body}
";

/// Anti-roll bars between independent wheels against the closed-form roll stiffness. The
/// springs, the bar and the tires are left–right symmetric, so the body's off-centre weight
/// `m g` at `y = e` is a symmetric load on the centre line plus the roll moment `−m g e`, and
/// roll decouples: the static roll angle is `φ = −m g e / (K_f + K_r)`, each axle line's roll
/// stiffness its springs' `k t²/2` plus its bar's `k_φ` (in parallel: both act on the wheels'
/// roll relative to the body) in series with its tires' `k_t t²/2`. The rear bar's
/// `k_φ = k_θ (s/L)²`. Without bars, the springs alone.
#[test]
fn anti_roll_bars_between_independent_wheels_add_their_roll_stiffness() {
    let front = "  front: {body: body, wheels: [fl, fr], roll_stiffness: k_bar}";
    let rear =
        "  rear: {body: body, wheels: [rr, rl], torsional_stiffness: k_theta, arm: L, link_spacing: s}";
    let with_bars = INDEPENDENT_CAR
        .replace("BAR_FRONT", front)
        .replace("BAR_REAR", rear);
    let without = INDEPENDENT_CAR.replace("anti_roll_bars:\nBAR_FRONT\nBAR_REAR\n", "");
    for (text, bars) in [(&with_bars, true), (&without, false)] {
        let (m, d) = inline(text);
        let p = m.default_parameters();
        let v = |n: &str| p.get(n).expect(n);
        let series = |a: f64, b: f64| 1.0 / (1.0 / a + 1.0 / b);
        let (bar_f, bar_r) = match bars {
            true => (v("k_bar"), v("k_theta") * (v("s") / v("L")).powi(2)),
            false => (0.0, 0.0),
        };
        let axle = |k: f64, t: f64, bar: f64| series(k * t * t / 2.0 + bar, v("k_t") * t * t / 2.0);
        let roll_stiffness = axle(v("k_f"), v("t_f"), bar_f) + axle(v("k_r"), v("t_r"), bar_r);
        let expected = -v("m") * v("g") * v("e") / roll_stiffness;
        let eq = InterpretedModel::new(&d, &p)
            .expect("evaluates")
            .static_equilibrium()
            .expect("static");
        let phi = eq
            .deflections
            .iter()
            .find(|(n, _)| n == "body.roll")
            .expect("the body rolls")
            .1;
        assert!(
            rel_close(phi, expected, 1e-9),
            "bars {bars}: static roll {phi} rad vs closed form {expected} rad"
        );
        if bars {
            // The bars stiffen the roll by more than a third: the comparison sees them.
            let springs_only = axle(v("k_f"), v("t_f"), 0.0) + axle(v("k_r"), v("t_r"), 0.0);
            assert!(
                roll_stiffness > 1.3 * springs_only,
                "{roll_stiffness} vs {springs_only}"
            );
        }
    }
}

/// A waviness outside the range where the isotropic coherence is evaluated is refused at once
/// (it used to hang: the quadrature's work grew as 1/w, `w=1e-300` never finished), by
/// `response` and `simulate` naming the road, and by a study at the road's key; identical
/// tracks still take it.
#[test]
fn an_isotropic_road_of_extreme_waviness_is_refused_at_once() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let run = |args: &[&str]| {
        let mut child = Command::new(env!("CARGO_BIN_EXE_ridegen"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("runs");
        let start = Instant::now();
        while child.try_wait().expect("waits").is_none() {
            if start.elapsed() > Duration::from_secs(60) {
                let _ = child.kill();
                panic!("ridegen {args:?} did not finish in 60 s");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let out = child.wait_with_output().expect("output");
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let m = "models/rigid_truck_cab_3d.yaml";
    for w in ["1e-300", "1e-3", "20"] {
        // nmin = n0 keeps the r.m.s. elevation of w = 20 a road's (`MAX_RMS_ELEVATION`).
        let road = format!("gd0=1e-4,w={w},nmin=0.1");
        for cmd in [
            vec!["response", m, "--road", &road, "--speed", "60"],
            vec![
                "simulate",
                m,
                "--road",
                &road,
                "--speed",
                "60",
                "--duration",
                "1",
                "--rate",
                "500",
            ],
        ] {
            let (code, err) = run(&cmd);
            assert_eq!(code, Some(1), "{cmd:?}: {err}");
            assert!(
                err.contains("waviness") && err.contains("isotropic") && !err.contains("panicked"),
                "{cmd:?}: {err}"
            );
        }
        let (code, err) = run(&[
            "response",
            m,
            "--road",
            &road,
            "--speed",
            "60",
            "--coherence",
            "identical",
        ]);
        assert_eq!(code, Some(0), "identical tracks take w = {w}: {err}");
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let study = dir.path().join("s.yaml");
    std::fs::write(
        &study,
        format!(
            "study: w\nmodel: {}\noutputs:\n  chassis_roll: {{weighting: We}}\nspeeds_kmh: [60]\nroads:\n  flat: {{road: \"gd0=1e-4,w=1e-3\"}}\nloads:\n  base: {{label: base}}\n",
            Path::new(env!("CARGO_MANIFEST_DIR")).join(m).display()
        ),
    )
    .unwrap();
    let (code, err) = run(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        dir.path().join("out").to_str().unwrap(),
    ]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("s.yaml:7:3") && err.contains("roads.flat") && err.contains("waviness"),
        "{err}"
    );
}

/// Tracks too far apart for `n B` to be a double are uncorrelated, the limit of the isotropic
/// coherence (issue 24 item 9: `--track-width 1e308` gave a NaN coherence above 0.16 cycle/m,
/// those harmonics were dropped and a_w fell by 3 % with exit 0, and `response` refused it
/// blaming the road or the parameters): every output's a_w at 1e308 m equals
/// `--coherence uncorrelated`'s, as at 1e300 m.
#[test]
fn tracks_beyond_the_doubles_range_apart_are_uncorrelated() {
    use std::process::Command;
    let a_w = |extra: &[&str]| -> Vec<f64> {
        let mut args = vec![
            "response",
            "models/rigid_truck_cab_3d.yaml",
            "--road",
            "iso8608:C",
            "--speed",
            "60",
            "--points",
            "300",
            "--format",
            "json",
        ];
        args.extend_from_slice(extra);
        let out = Command::new(env!("CARGO_BIN_EXE_ridegen"))
            .args(&args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("runs");
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        v["outputs"]
            .as_object()
            .expect("outputs")
            .values()
            .filter_map(|o| o["a_w"].as_f64().or(o["rms"].as_f64()))
            .collect()
    };
    let uncorrelated = a_w(&["--coherence", "uncorrelated"]);
    assert!(!uncorrelated.is_empty());
    for width in ["1e300", "1e308"] {
        let got = a_w(&["--track-width", width]);
        assert_eq!(got.len(), uncorrelated.len());
        for (g, u) in got.iter().zip(&uncorrelated) {
            assert!(
                (g - u).abs() <= 1e-12 * u.abs(),
                "--track-width {width}: {g} against uncorrelated {u}"
            );
        }
    }
}

/// A measured profile too long for memory is refused before anything is allocated (issue 24
/// item 2: a two-row profile 1e9 m long aborted with "memory allocation of 399999998208 bytes
/// failed", and one spanning ±1e308 said "no samples").
#[test]
fn a_profile_too_long_for_memory_is_refused_before_allocation() {
    use std::process::Command;
    let dir = std::env::temp_dir().join(format!("ridegen-long-profile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, rows) in [("long", "0,0,0\n1e9,0,0\n"), ("huge", "-1e308,0,0\n1e308,0,0\n")] {
        let p = dir.join(format!("{name}.csv"));
        std::fs::write(&p, format!("distance_m,left_m,right_m\n{rows}")).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_ridegen"))
            .args(["simulate", "models/rigid_truck_cab_3d.yaml", "--road-profile"])
            .arg(&p)
            .args(["--speed", "36", "--rate", "500"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {err}");
        assert!(
            err.contains("memory cap") && !err.contains("panicked"),
            "{name}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
