//! The whole Table 5 study (27 cases: 3 roads × 3 loads × 3 speeds, 2000 frequency points,
//! 3 outputs, both the stated-class and the calibrated mode, the modes of each load and every
//! case's PSD) on one thread, through the one engine, on each backend: the generated model
//! (`model!`, four frequencies per call: `generated`), the same with one lane (`Generated::scalar`:
//! `generated_scalar`, the kernel before SIMD across
//! frequencies), the run-time plan `ridegen study` runs for any model file (`planned`, four
//! frequencies per step, and `planned_scalar`), and the interpreted reference. The study file
//! is read before timing.
//!
//! `table5_kernel` is its frequency-domain part alone ([`analyse_loads`]: per load the modes,
//! one factorisation per frequency and one solve per speed and for the front contact, the
//! phasor table included), on the same backends: what the solver's lanes speed up, without the
//! roads × loads × speeds cases.
//!
//! `cargo bench --bench study`

use criterion::{Criterion, criterion_group, criterion_main};
use ridegen_analysis::engine::{Generated, Interpreted};
use ridegen_analysis::planned::Planned;
use ridegen_analysis::study::{analyse_loads, load_study, run_with};
use std::hint::black_box;

ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");

fn bench(c: &mut Criterion) {
    let study = load_study(std::path::Path::new("studies/table5.yaml")).expect("the Table 5 study loads");
    assert_eq!(
        study.points * study.loads.len() * study.speeds_kmh.len() * study.roads.len(),
        27 * 2000
    );
    let mut g = c.benchmark_group("table5_study");
    let mut generated =
        Generated::<TractorSemitrailer, 9, 6, 16>::new(|p: &mut TractorSemitrailerParams, n, v| {
            p.set(n, v).is_ok()
        });
    g.bench_function("generated", |b| {
        b.iter(|| run_with(black_box(&study), &mut generated).expect("runs"))
    });
    let mut scalar = generated.clone().scalar();
    g.bench_function("generated_scalar", |b| {
        b.iter(|| run_with(black_box(&study), &mut scalar).expect("runs"))
    });
    // What `ridegen study` runs for any model file: the run-time plan, four frequencies per
    // step, and the same plan one frequency at a time.
    let planned = Planned::from_derivation(&study.derivation).expect("plans");
    let mut four = planned.clone();
    g.bench_function("planned", |b| {
        b.iter(|| run_with(black_box(&study), &mut four).expect("runs"))
    });
    let mut scalar = planned.clone().scalar();
    g.bench_function("planned_scalar", |b| {
        b.iter(|| run_with(black_box(&study), &mut scalar).expect("runs"))
    });
    let mut interpreted = Interpreted::new(&study.derivation);
    g.bench_function("interpreted", |b| {
        b.iter(|| run_with(black_box(&study), &mut interpreted).expect("runs"))
    });
    g.finish();
    let mut g = c.benchmark_group("table5_kernel");
    g.bench_function("generated", |b| {
        b.iter(|| analyse_loads(black_box(&study), &mut generated).expect("runs"))
    });
    let mut scalar = generated.clone().scalar();
    g.bench_function("generated_scalar", |b| {
        b.iter(|| analyse_loads(black_box(&study), &mut scalar).expect("runs"))
    });
    g.bench_function("planned", |b| {
        b.iter(|| analyse_loads(black_box(&study), &mut four).expect("runs"))
    });
    let mut scalar = planned.scalar();
    g.bench_function("planned_scalar", |b| {
        b.iter(|| analyse_loads(black_box(&study), &mut scalar).expect("runs"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
