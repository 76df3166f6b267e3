//! Pole–residue (modal superposition) frequency response against the generated direct solve
//! on the 9-DOF tractor semi-trailer: set-up (poles, eigenvectors, projections), one frequency
//! point and a 2000-point sweep, 6 delayed contacts and 3 outputs.
//!
//! `cargo bench --bench modal`

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Complex;
use ridegen::runtime::Model;
use ridegen::runtime::frequency::{OutputSelection, response_selected};
use ridegen::runtime::modal_response::PoleResidue;
use std::hint::black_box;

ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");

const SPEED: f64 = 60.0 / 3.6;
/// Contact positions behind the front axle (m), from the model's default geometry.
const BEHIND: [f64; 6] = [0.0, 3.153, 4.553, 9.512, 10.912, 12.312];

fn delayed_inputs(omega: f64) -> [Complex<f64>; 6] {
    core::array::from_fn(|j| Complex::from_polar(1.0, -omega * BEHIND[j] / SPEED))
}

fn bench(c: &mut Criterion) {
    let p = TractorSemitrailerParams::default();
    let m = TractorSemitrailer::matrices(&p);
    let maps = TractorSemitrailer::output_maps(&p);
    let outputs = [0, 1, 2];
    let modal = PoleResidue::<9, 18, 6, 3>::new(&m, &maps, outputs).expect("distinct poles");
    let selection = OutputSelection::new(&maps, outputs);
    let grid: Vec<(f64, [Complex<f64>; 6])> = (0..2000)
        .map(|i| {
            let w = 2.0 * std::f64::consts::PI * 0.5 * 160f64.powf(i as f64 / 1999.0);
            (w, delayed_inputs(w))
        })
        .collect();
    let mut g = c.benchmark_group("modal_vs_direct");
    g.bench_function("modal_setup", |b| {
        b.iter(|| PoleResidue::<9, 18, 6, 3>::new(black_box(&m), &maps, outputs))
    });
    let (w, u) = grid[1000];
    g.bench_function("point/modal", |b| {
        b.iter(|| modal.response(black_box(w), black_box(&u)))
    });
    g.bench_function("point/generated_direct", |b| {
        b.iter(|| {
            response_selected::<TractorSemitrailer, 9, 6, 16, 3>(
                &m,
                &maps,
                black_box(w),
                black_box(&u),
                &selection,
            )
        })
    });
    g.bench_function("sweep_2000/modal", |b| {
        b.iter(|| {
            grid.iter()
                .map(|(w, u)| modal.response(*w, u)[0].norm_sqr())
                .sum::<f64>()
        })
    });
    g.bench_function("sweep_2000/generated_direct", |b| {
        b.iter(|| {
            grid.iter()
                .map(|(w, u)| {
                    response_selected::<TractorSemitrailer, 9, 6, 16, 3>(&m, &maps, *w, u, &selection)
                        .map_or(0.0, |y| y[0].norm_sqr())
                })
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
