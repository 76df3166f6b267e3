//! The generated, structure-specialised solver against nalgebra's generic fixed-size LU and
//! the interpreted dynamic-size path, side by side on the 9-DOF tractor semi-trailer:
//! matrix build from parameters; one frequency point with 6 delayed inputs and 3 outputs;
//! a 2000-point sweep; 60 s of time stepping at 1 kHz.
//!
//! `cargo bench --bench solvers`

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Complex, DMatrix, DVector, SVector};
use ridegen::runtime::frequency::{
    OutputSelection, input_vector, output_row, response_factored, response_selected, solve_dynamic_lu,
};
use ridegen::runtime::model::DynamicFactor;
use ridegen::runtime::road::UniformPhasors;
use ridegen::runtime::time::Newmark;
use ridegen::runtime::{Matrices, Model, OutputMaps};
use ridegen_analysis::interpreted::InterpretedModel;
use ridegen_analysis::simulate::{DenseStepper, GeneratedStepper, Stepper};
use ridegen_model_spec::derive::derive;
use ridegen_model_spec::spec::load_file;
use std::hint::black_box;

ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");
ridegen::model!(
    TractorSemitrailerNonlinear,
    "models/tractor_semitrailer_nonlinear.yaml"
);

const SPEED: f64 = 60.0 / 3.6;

/// The same model with the runtime's dense default operators (the baseline for stepping).
struct Dense;
impl Model<9, 6, 16> for Dense {
    type Params = TractorSemitrailerParams;
    const NAME: &'static str = "dense";
    const COORDINATES: [&'static str; 9] = <TractorSemitrailer as Model<9, 6, 16>>::COORDINATES;
    const INPUTS: [&'static str; 6] = <TractorSemitrailer as Model<9, 6, 16>>::INPUTS;
    const OUTPUTS: [&'static str; 16] = <TractorSemitrailer as Model<9, 6, 16>>::OUTPUTS;
    fn matrices(p: &Self::Params) -> Matrices<9, 6> {
        TractorSemitrailer::matrices(p)
    }
    fn output_maps(p: &Self::Params) -> OutputMaps<9, 6, 16> {
        TractorSemitrailer::output_maps(p)
    }
    fn gravity_force(p: &Self::Params) -> SVector<f64, 9> {
        TractorSemitrailer::gravity_force(p)
    }
}
/// Contact positions behind the front axle (m), from the model's default geometry.
const BEHIND: [f64; 6] = [0.0, 3.153, 4.553, 9.512, 10.912, 12.312];

fn delayed_inputs(omega: f64) -> [Complex<f64>; 6] {
    core::array::from_fn(|j| Complex::from_polar(1.0, -omega * BEHIND[j] / SPEED))
}

/// The three outputs evaluated: seat vertical, seat fore-aft, tractor CG vertical.
const SELECTED: [usize; 3] = [0, 1, 2];

/// The baseline: nalgebra's generic LU on the dense dynamic stiffness, the dense right-hand
/// side, and the three selected output rows (the same work as the generated path, generically).
fn lu_selected(
    mats: &Matrices<9, 6>,
    maps: &OutputMaps<9, 6, 16>,
    omega: f64,
    u: &[Complex<f64>; 6],
) -> Option<[Complex<f64>; 3]> {
    let mut x = input_vector(mats, omega, u);
    if !solve_dynamic_lu(mats, omega, &mut x) {
        return None;
    }
    Some(core::array::from_fn(|k| {
        output_row(maps, SELECTED[k], omega, &x, u)
    }))
}

fn interpreted_point(m: &InterpretedModel, omega: f64, u: &[Complex<f64>; 6]) -> [Complex<f64>; 3] {
    let n = m.mass.nrows();
    let a = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(
            m.stiffness[(i, j)] - omega * omega * m.mass[(i, j)],
            omega * m.damping[(i, j)],
        )
    });
    let u = DVector::from_column_slice(u);
    let b = m.input_stiffness.map(|x| Complex::new(x, 0.0)) * &u
        + m.input_damping.map(|x| Complex::new(0.0, omega * x)) * &u;
    let x = a.lu().solve(&b).unwrap_or_else(|| DVector::zeros(n));
    core::array::from_fn(|o| {
        let row = &m.numeric.outputs[o];
        (0..n)
            .map(|i| {
                Complex::new(
                    row.displacement[i] - omega * omega * row.acceleration[i],
                    omega * row.velocity[i],
                ) * x[i]
            })
            .sum()
    })
}

fn benches(c: &mut Criterion) {
    let params = TractorSemitrailerParams::default();
    let mats: Matrices<9, 6> = TractorSemitrailer::matrices(&params);
    let maps: OutputMaps<9, 6, 16> = TractorSemitrailer::output_maps(&params);
    let model = load_file(std::path::Path::new("models/tractor_semitrailer.yaml")).expect("model");
    let d = derive(&model).expect("derives");
    let defaults = model.default_parameters();
    let interp = InterpretedModel::new(&d, &defaults).expect("evaluates");
    let omega = 2.0 * std::f64::consts::PI * 2.3;
    let u = delayed_inputs(omega);

    let mut g = c.benchmark_group("matrix_build");
    g.bench_function("generated", |b| {
        b.iter(|| TractorSemitrailer::matrices(black_box(&params)))
    });
    g.bench_function("interpreted", |b| {
        b.iter(|| InterpretedModel::new(&d, black_box(&defaults)).map(|m| m.mass[(0, 0)]))
    });
    g.finish();

    // The coordinates the selected outputs read (the back-substitution skips the others).
    let selection = OutputSelection::new(&maps, SELECTED);
    let mut g = c.benchmark_group("frequency_point");
    g.bench_function("generated_ldlt", |b| {
        b.iter(|| {
            response_selected::<TractorSemitrailer, 9, 6, 16, 3>(
                &mats,
                &maps,
                black_box(omega),
                &u,
                &selection,
            )
        })
    });
    g.bench_function("generated_factored", |b| {
        let mut factor = DynamicFactor::new();
        b.iter(|| {
            let w = black_box(omega);
            TractorSemitrailer::factor_dynamic(&mats, w, &mut factor).then(|| {
                response_factored::<TractorSemitrailer, 9, 6, 16, 3>(&mats, &maps, &factor, w, &u, &selection)
            })
        })
    });
    g.bench_function("nalgebra_lu", |b| {
        b.iter(|| lu_selected(&mats, &maps, black_box(omega), &u))
    });
    g.bench_function("interpreted", |b| {
        b.iter(|| interpreted_point(&interp, black_box(omega), &u))
    });
    g.finish();

    // A uniform grid, so the contact phasors come from a recurrence (`UniformPhasors`: one
    // complex product per contact and point, exact re-seeding every 64 points) rather than six
    // sine/cosine pairs per point; every variant gets its inputs the same way.
    let (w0, dw) = (
        2.0 * std::f64::consts::PI * 0.5,
        2.0 * std::f64::consts::PI * 79.5 / 1999.0,
    );
    let freqs: Vec<f64> = (0..2000).map(|i| w0 + i as f64 * dw).collect();
    let delays: [f64; 6] = core::array::from_fn(|j| BEHIND[j] / SPEED);
    let mut g = c.benchmark_group("sweep_2000");
    g.bench_function("generated_ldlt", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            let mut phasors = UniformPhasors::new(w0, dw, &delays);
            for &w in &freqs {
                let u = phasors.next_phasors();
                if let Some(y) =
                    response_selected::<TractorSemitrailer, 9, 6, 16, 3>(&mats, &maps, w, &u, &selection)
                {
                    acc += y[0].norm_sqr() + y[1].norm_sqr() + y[2].norm_sqr();
                }
            }
            acc
        })
    });
    g.bench_function("nalgebra_lu", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            let mut phasors = UniformPhasors::new(w0, dw, &delays);
            for &w in &freqs {
                if let Some(y) = lu_selected(&mats, &maps, w, &phasors.next_phasors()) {
                    acc += y[0].norm_sqr() + y[1].norm_sqr() + y[2].norm_sqr();
                }
            }
            acc
        })
    });
    g.bench_function("generated_ldlt_from_polar", |b| {
        // The same sweep with one `from_polar` per contact and point (the cost the recurrence
        // removes), for comparison.
        b.iter(|| {
            let mut acc = 0.0;
            for &w in &freqs {
                let u = delayed_inputs(w);
                if let Some(y) =
                    response_selected::<TractorSemitrailer, 9, 6, 16, 3>(&mats, &maps, w, &u, &selection)
                {
                    acc += y[0].norm_sqr() + y[1].norm_sqr() + y[2].norm_sqr();
                }
            }
            acc
        })
    });
    g.bench_function("interpreted", |b| {
        b.iter(|| {
            let mut phasors = UniformPhasors::new(w0, dw, &delays);
            freqs
                .iter()
                .map(|&w| interpreted_point(&interp, w, &phasors.next_phasors())[0].norm_sqr())
                .sum::<f64>()
        })
    });
    g.finish();

    // The road is sampled before timing (a realisation is computed once and reused); the
    // bench measures the stepping and the output evaluation.
    let road: Vec<[f64; 6]> = (0..60_000)
        .map(|n| {
            let t = n as f64 * 1e-3;
            core::array::from_fn(|j| 0.01 * (7.0 * (t - BEHIND[j] / SPEED)).sin())
        })
        .collect();
    let mut g = c.benchmark_group("time_60s_1khz");
    g.sample_size(20);
    g.bench_function("generated_newmark", |b| {
        b.iter(|| {
            let mut sim = Newmark::<TractorSemitrailer, 9, 6, 16>::new(&mats, 1e-3).expect("integrator");
            let mut acc = 0.0;
            for r in &road {
                sim.advance(r, &[0.0; 6]);
                acc += sim.output(&maps, 0, r, &[0.0; 6]);
            }
            acc
        })
    });
    g.bench_function("dense_newmark", |b| {
        b.iter(|| {
            let mut sim = Newmark::<Dense, 9, 6, 16>::new(&mats, 1e-3).expect("integrator");
            let mut acc = 0.0;
            for r in &road {
                sim.advance(r, &[0.0; 6]);
                acc += sim.output(&maps, 0, r, &[0.0; 6]);
            }
            acc
        })
    });
    // The model file's stepper (what `simulate` runs), linear and with every tire allowed to
    // lift: on this road no wheel lifts (the cost of watching the contacts), and on a road 8×
    // as rough at a higher frequency they do (the cost of the active-set solves).
    let text = std::fs::read_to_string("models/tractor_semitrailer.yaml").expect("model");
    let lifting_text: String = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("tire: {") {
                format!("{}, lift_off: true}}\n", &l[..l.len() - 1])
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let lifting_model = ridegen_model_spec::spec::load(&lifting_text, "lifting.yaml").expect("model");
    let lifting_d = derive(&lifting_model).expect("derives");
    let lifting = InterpretedModel::new(&lifting_d, &lifting_model.default_parameters()).expect("evaluates");
    let rough: Vec<[f64; 6]> = (0..60_000)
        .map(|n| {
            let t = n as f64 * 1e-3;
            core::array::from_fn(|j| 0.08 * (60.0 * (t - BEHIND[j] / SPEED)).sin())
        })
        .collect();
    // One 60 s run of any stepper through its `Stepper` interface (what `simulate` drives).
    let run = |s: &mut dyn Stepper, road: &[[f64; 6]]| {
        let (mut u, mut y, mut acc) = ([0.0; 12], [0.0; 1], 0.0);
        for (i, r) in road.iter().enumerate() {
            u[..6].copy_from_slice(r);
            if i == 0 {
                s.start(&u);
            } else {
                s.advance(&u);
            }
            s.output(&u, &mut y);
            acc += y[0];
        }
        acc
    };
    let step = |m: &InterpretedModel, road: &[[f64; 6]]| {
        let mut s = DenseStepper::new(m, &[0], 1e-3).expect("stepper");
        run(&mut s, road)
    };
    g.bench_function("dense_stepper_linear", |b| b.iter(|| step(&interp, &road)));
    // The bundled nonlinear variant (18 elements: six lift-off tires, six bound/rebound
    // dampers, six bump stops), generated and from its file, against the generated linear
    // stepping through the same `Stepper` interface.
    g.bench_function("generated_stepper_linear", |b| {
        b.iter(|| {
            let mut s =
                GeneratedStepper::<TractorSemitrailer, 9, 6, 16>::new(&params, &[0], 1e-3).expect("stepper");
            run(&mut s, &road)
        })
    });
    let np = TractorSemitrailerNonlinearParams::default();
    let nonlinear_text = std::fs::read_to_string("models/tractor_semitrailer_nonlinear.yaml").expect("model");
    let nonlinear_model = ridegen_model_spec::spec::load(&nonlinear_text, "nonlinear.yaml").expect("model");
    let nonlinear_d = derive(&nonlinear_model).expect("derives");
    let nonlinear =
        InterpretedModel::new(&nonlinear_d, &nonlinear_model.default_parameters()).expect("evaluates");
    for (name, r) in [("road", &road), ("rough", &rough)] {
        g.bench_function(format!("generated_stepper_nonlinear_{name}"), |b| {
            b.iter(|| {
                let mut s =
                    GeneratedStepper::<TractorSemitrailerNonlinear, 9, 6, 16, 18>::new(&np, &[0], 1e-3)
                        .expect("stepper");
                run(&mut s, r)
            })
        });
        g.bench_function(format!("dense_stepper_nonlinear_{name}"), |b| {
            b.iter(|| step(&nonlinear, r))
        });
    }
    g.bench_function("dense_stepper_lift_off_in_contact", |b| {
        b.iter(|| step(&lifting, &road))
    });
    g.bench_function("dense_stepper_lift_off_lifting", |b| {
        b.iter(|| step(&lifting, &rough))
    });
    g.finish();
}

criterion_group!(solver_benches, benches);
criterion_main!(solver_benches);
