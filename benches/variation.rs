//! Parameter-variation throughput on the generated 9-DOF tractor semi-trailer.
//!
//! One variant = the matrices from parameters (six design variables setting eleven suspension
//! parameters) + the driver-seat Wk-weighted r.m.s. for one case (paved road, 49 t, 60 km/h)
//! at 500 frequency points; the grid, |W|², phasors and road PSD are precomputed per study
//! ([`CasePlan`]). `sweep_2000` evaluates 2000 Halton variants through the sweep's parallel
//! path on a 1-thread and a 2-thread pool: their ratio is the 2-core speed-up.
//!
//! `cargo bench --bench variation`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ridegen_analysis::variation::engine::{CasePlan, Generated, Workspace, evaluate};
use ridegen_analysis::variation::spec::load_variation_str;
use ridegen_analysis::variation::sweep::{Variants, assignments, evaluate_rows};
use std::hint::black_box;
use std::path::Path;

ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");

const STUDY: &str = r#"
study: variant_bench
model: ../models/tractor_semitrailer.yaml
outputs:
  driver_seat_vertical: {weighting: Wk}
grid: {points: 500}
speeds_kmh: [60]
roads:
  paved: {road: "gd0=1.61e-4,w=2"}
loads:
  high: {set: {m_s: 41790 kg, I_s: 543021 kg*m^2}}
variables:
  k_steer: {set: [k_1], range: [150 kN/m, 700 kN/m], scale: log}
  c_steer: {set: [c_1], range: [2 kN*s/m, 40 kN*s/m], scale: log}
  k_drive: {set: [k_2, k_3], range: [500 kN/m, 2500 kN/m], scale: log}
  c_drive: {set: [c_2, c_3], range: [5 kN*s/m, 80 kN*s/m], scale: log}
  k_trailer: {set: [k_4, k_5, k_6], range: [500 kN/m, 2500 kN/m], scale: log}
  c_trailer: {set: [c_4, c_5, c_6], range: [5 kN*s/m, 80 kN*s/m], scale: log}
sampling: {method: halton, samples: 2000, seed: 1}
"#;

fn bench(c: &mut Criterion) {
    let v =
        load_variation_str(STUDY, Path::new("studies/variant_bench.yaml")).expect("the bench study loads");
    let plan = CasePlan::new(&v).expect("plan");
    assert_eq!((plan.points(), plan.cases.len()), (500, 1));
    let backend = Generated::<TractorSemitrailer, 9, 6, 16>::new(|p: &mut TractorSemitrailerParams, n, x| {
        p.set(n, x).is_ok()
    });
    let design = Variants::new(&v).expect("design");
    let variants: Vec<Vec<(&str, f64)>> = (0..64)
        .map(|i| {
            let mut values = Vec::new();
            design.values(&v, i, &mut values);
            assignments(&v, &values).into_iter().collect()
        })
        .collect();
    let mut g = c.benchmark_group("variant");
    g.throughput(Throughput::Elements(1));
    let mut b = backend.clone();
    let mut work = Workspace::default();
    let mut i = 0;
    g.bench_function("generated_one_case_500_points", |bench| {
        bench.iter(|| {
            i = (i + 1) % variants.len();
            evaluate(&plan, &v.study, &mut b, black_box(&variants[i]), &mut work).expect("evaluates")
        })
    });
    // The same, one frequency at a time (the generated solver before SIMD across frequencies).
    let mut b = backend.clone().scalar();
    g.bench_function("generated_scalar_one_case_500_points", |bench| {
        bench.iter(|| {
            i = (i + 1) % variants.len();
            evaluate(&plan, &v.study, &mut b, black_box(&variants[i]), &mut work).expect("evaluates")
        })
    });
    g.finish();
    let mut g = c.benchmark_group("sweep_2000");
    g.throughput(Throughput::Elements(2000));
    g.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        g.bench_function(format!("threads_{threads}"), |bench| {
            bench.iter(|| pool.install(|| evaluate_rows(&v, &plan, &backend, &design, 0..2000)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
