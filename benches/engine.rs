//! The three variation backends side by side — generated (`ridegen::model!`, compiled in),
//! planned (`ridegen_analysis::planned`: the same plan built at load time) and interpreted (dense
//! matrices, nalgebra LU) — on every bundled model and a generated 31-DOF chain
//! (`bench_models::chain_yaml(10, "momentum")` with three outputs, `benches/chain_31dof.yaml`):
//!
//! - `point/<model>`: one frequency point — factor `K − ω²M + iωC`, solve for one set of
//!   delayed contact phasors, three outputs (the backends' `factor` + `respond`);
//! - `variant/<model>`: one variant of a one-case study (one road, one load, one speed, 500
//!   grid points, Wk-weighted r.m.s.), through `variation::engine::evaluate`; `planned` runs
//!   four frequencies per step (AVX2 where the CPU has it), `planned_scalar` one;
//! - `sweep512/tractor_semitrailer`: the generated backend over 512 frequencies (one set of
//!   six delayed contact phasors, three outputs), one point at a time (`scalar`: `factor` +
//!   `respond`) against four at a time (`x4`: `factor_lanes` + `respond_lanes`, AVX2 where the
//!   CPU has it; `x4_baseline`: the same kernels' plain build). Throughput is in points, so
//!   criterion's time per element is the amortised time per frequency point.
//!
//! - `derive/<model>`: load and derive the pitch-plane tractor semi-trailer (9 DOF, 6 contacts)
//!   and its three-dimensional form `models/tractor_semitrailer_3d.yaml` (16 DOF, 12 contacts:
//!   roll and beam axles), whose `point/` and `variant/` rows are there too.
//!
//! `cargo bench --bench engine -- --warm-up-time 1 --measurement-time 2`

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Complex;
use ridegen::runtime::Model;
use ridegen::runtime::lanes::Isa;
use ridegen_analysis::engine::{MAX_LANES, PhasorTable};
use ridegen_analysis::planned::Planned;
use ridegen_analysis::variation::engine::{Backend, CasePlan, Generated, Interpreted, Workspace, evaluate};
use ridegen_analysis::variation::spec::{VariationStudy, load_variation_str};
use ridegen_analysis::variation::sweep::{Variants, assignments};
use ridegen_model_spec::bench_models::chain_yaml;
use ridegen_model_spec::spec::ParameterSet;
use std::hint::black_box;
use std::path::Path;

ridegen::model!(QuarterCar, "models/quarter_car.yaml");
ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");
ridegen::model!(TractorSuspendedCab, "models/tractor_suspended_cab.yaml");
ridegen::model!(TractorSemitrailer3d, "models/tractor_semitrailer_3d.yaml");

ridegen::model!(Chain, "benches/chain_31dof.yaml");

const TRACKED: [usize; 3] = [0, 1, 2];

fn study(model: &str, output: &str, param: &str, range: &str) -> VariationStudy {
    let text = format!(
        r#"
study: engine_bench
model: {model}
outputs:
  {output}: {{weighting: Wk}}
grid: {{points: 500}}
speeds_kmh: [60]
roads:
  paved: {{road: "gd0=1.61e-4,w=2"}}
loads:
  nominal: {{set: {{}}}}
variables:
  k: {{set: [{param}], range: {range}, scale: log}}
sampling: {{method: halton, samples: 64, seed: 1}}
objective: {{output: {output}, quantity: weighted_rms}}
"#
    );
    load_variation_str(&text, Path::new("studies/engine_bench.yaml")).expect("the bench study loads")
}

fn bench_point<B: Backend>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    mut b: B,
    at: &ParameterSet,
    contacts: usize,
) {
    b.prepare(at, &TRACKED).expect("prepares");
    let omega = 2.0 * std::f64::consts::PI * 2.3;
    let u: Vec<Complex<f64>> = (0..contacts)
        .map(|j| Complex::from_polar(1.0, -omega * 1.9 * j as f64 / 16.7))
        .collect();
    let mut out = [Complex::new(0.0, 0.0); 3];
    g.bench_function(name, |bench| {
        bench.iter(|| {
            let w = black_box(omega);
            assert!(b.factor(w));
            b.respond(w, &u, &mut out);
            out[0]
        })
    });
}

fn bench_variant<B: Backend>(g: &mut BenchmarkGroup<'_, WallTime>, name: &str, v: &VariationStudy, mut b: B) {
    let plan = CasePlan::new(v).expect("plan");
    let design = Variants::new(v).expect("design");
    let variants: Vec<Vec<(&str, f64)>> = (0..64)
        .map(|i| {
            let mut values = Vec::new();
            design.values(v, i, &mut values);
            assignments(v, &values)
        })
        .collect();
    let mut work = Workspace::default();
    let mut i = 0;
    g.bench_function(name, |bench| {
        bench.iter(|| {
            i = (i + 1) % variants.len();
            evaluate(&plan, &v.study, &mut b, black_box(&variants[i]), &mut work)
                .expect("evaluates")
                .objective
        })
    });
}

/// The `sweep512` group (see the crate docs).
fn bench_sweep(c: &mut Criterion) {
    const POINTS: usize = 512;
    let frequencies: Vec<f64> = (0..POINTS).map(|i| 0.5 * 1.01_f64.powi(i as i32)).collect();
    let omegas: Vec<f64> = frequencies
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    let offsets = [0.0, 3.153, 4.553, 9.512, 10.912, 12.312];
    let phasors = PhasorTable::delayed(&frequencies, &[60.0 / 3.6], &offsets);
    let generated = || {
        let mut b =
            Generated::<TractorSemitrailer, 9, 6, 16>::new(|p: &mut TractorSemitrailerParams, n, x| {
                p.set(n, x).is_ok()
            });
        let at = ridegen_model_spec::spec::load_file(Path::new("models/tractor_semitrailer.yaml"))
            .expect("loads")
            .default_parameters();
        b.prepare(&at, &TRACKED).expect("prepares");
        b
    };
    let mut g = c.benchmark_group("sweep512/tractor_semitrailer");
    g.throughput(Throughput::Elements(POINTS as u64));
    let mut scalar = generated();
    let mut out = [Complex::new(0.0, 0.0); 3];
    // The scalar solver's inputs one frequency after the other, gathered before timing.
    let r = offsets.len();
    let inputs: Vec<Complex<f64>> = (0..POINTS).flat_map(|i| phasors.at(0, i)).collect();
    g.bench_function("scalar", |bench| {
        bench.iter(|| {
            let mut acc = 0.0;
            for (i, &w) in omegas.iter().enumerate() {
                assert!(scalar.factor(black_box(w)));
                scalar.respond(w, &inputs[i * r..(i + 1) * r], &mut out);
                acc += out[0].norm_sqr() + out[1].norm_sqr() + out[2].norm_sqr();
            }
            acc
        })
    });
    for (name, isa) in [("x4", Isa::detect()), ("x4_baseline", Isa::Baseline)] {
        let mut laned = generated().with_isa(isa);
        g.bench_function(name, |bench| {
            bench.iter(|| {
                let mut acc = 0.0;
                for start in (0..POINTS).step_by(MAX_LANES) {
                    let block = &omegas[start..(start + MAX_LANES).min(POINTS)];
                    assert!(laned.factor_lanes(black_box(block)));
                    let h = laned.respond_lanes(block, phasors.lanes_block(0, start));
                    acc += h.iter().map(|y| y.norm_sqr()).sum::<f64>();
                }
                acc
            })
        });
    }
    g.finish();
}

macro_rules! model_benches {
    ($c:expr, $label:expr, $ty:ident, $params:ident, $study:expr) => {{
        let v: VariationStudy = $study;
        let generated = || {
            Generated::<$ty, { $ty::DOF }, { $ty::INPUTS }, { $ty::OUTPUTS }>::new(|p: &mut $params, n, x| {
                p.set(n, x).is_ok()
            })
        };
        let planned = Planned::from_derivation(&v.study.derivation).expect("plans");
        let contacts = <$ty as Model<{ $ty::DOF }, { $ty::INPUTS }, { $ty::OUTPUTS }>>::INPUTS.len();
        let at = v.study.model.default_parameters();
        let mut g = $c.benchmark_group(format!("point/{}", $label));
        bench_point(&mut g, "generated", generated(), &at, contacts);
        bench_point(&mut g, "planned", planned.clone(), &at, contacts);
        bench_point(
            &mut g,
            "interpreted",
            Interpreted::new(&v.study.derivation),
            &at,
            contacts,
        );
        g.finish();
        let mut g = $c.benchmark_group(format!("variant/{}", $label));
        g.sample_size(10);
        bench_variant(&mut g, "generated_scalar", &v, generated().scalar());
        bench_variant(&mut g, "generated", &v, generated());
        bench_variant(&mut g, "planned_scalar", &v, planned.clone().scalar());
        bench_variant(&mut g, "planned", &v, planned);
        bench_variant(&mut g, "interpreted", &v, Interpreted::new(&v.study.derivation));
        g.finish();
    }};
}

/// Loading and deriving a model file (the exact Lagrangian path), pitch plane against 3-D.
fn bench_derive(c: &mut Criterion) {
    let mut g = c.benchmark_group("derive");
    g.sample_size(10);
    for file in ["tractor_semitrailer", "tractor_semitrailer_3d"] {
        let path = format!("models/{file}.yaml");
        let text = std::fs::read_to_string(&path).expect("model");
        g.bench_function(file, |b| {
            b.iter(|| {
                let m = ridegen_model_spec::spec::load(black_box(&text), &path).expect("loads");
                ridegen_model_spec::derive::derive(&m).expect("derives")
            })
        });
    }
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_derive(c);
    bench_sweep(c);
    // The fixture is the generator's chain with three outputs appended; keep them in step.
    let fixture = std::fs::read_to_string("benches/chain_31dof.yaml").expect("fixture");
    assert!(
        fixture.starts_with(&chain_yaml(10, "momentum")),
        "benches/chain_31dof.yaml is not chain_yaml(10, \"momentum\") plus outputs"
    );
    model_benches!(
        c,
        "quarter_car",
        QuarterCar,
        QuarterCarParams,
        study(
            "../models/quarter_car.yaml",
            "body_vertical",
            "k_s",
            "[10 N/mm, 30 N/mm]"
        )
    );
    model_benches!(
        c,
        "tractor_semitrailer",
        TractorSemitrailer,
        TractorSemitrailerParams,
        study(
            "../models/tractor_semitrailer.yaml",
            "driver_seat_vertical",
            "k_1",
            "[150 kN/m, 700 kN/m]"
        )
    );
    model_benches!(
        c,
        "tractor_suspended_cab",
        TractorSuspendedCab,
        TractorSuspendedCabParams,
        study(
            "../models/tractor_suspended_cab.yaml",
            "driver_seat_vertical",
            "k_1",
            "[150 kN/m, 700 kN/m]"
        )
    );
    model_benches!(
        c,
        "tractor_semitrailer_3d",
        TractorSemitrailer3d,
        TractorSemitrailer3dParams,
        study(
            "../models/tractor_semitrailer_3d.yaml",
            "driver_seat_vertical",
            "k_1",
            "[150 kN/m, 700 kN/m]"
        )
    );
    model_benches!(
        c,
        "chain_31dof",
        Chain,
        ChainParams,
        study(
            "../benches/chain_31dof.yaml",
            "body_1_vertical",
            "k_1f",
            "[300 kN/m, 800 kN/m]"
        )
    );
}

criterion_group!(engine, benches);
criterion_main!(engine);
