//! Road synthesis for a time-domain simulation: the inverse-FFT synthesis of a grid
//! realisation against the harmonic sum of the same realisation, elevation and slope at 6
//! delayed contacts × 60 000 samples (60 s at 1000 Hz and 50 km/h, ISO 8608 class B, the
//! tractor semi-trailer's contact stations). `fft` includes planning the transform and making
//! its buffers, `fft_planned` does not; both allocate the 12 output series (5.8 MB of fresh
//! memory each time: on a virtual machine whose page faults are slow that is most of their
//! time). `fft_into` synthesises into 12 series allocated once, outside the timing: the
//! synthesis alone.
//!
//! `cargo bench --bench road`

use criterion::{Criterion, criterion_group, criterion_main};
use ridegen::runtime::road::{FftGrid, Realisation, RoadClass, RoadProfile};
use std::hint::black_box;
use std::time::Duration;

const SPEED: f64 = 50.0 / 3.6;
const RATE: f64 = 1000.0;
const SAMPLES: usize = 60_000;
/// Contact positions behind the front axle (m), from the tractor semi-trailer's geometry.
const BEHIND: [f64; 6] = [0.0, 3.153, 4.553, 9.512, 10.912, 12.312];

fn bench(c: &mut Criterion) {
    let profile = RoadProfile::iso8608(RoadClass::B);
    let dx = SPEED / RATE;
    let distance = SAMPLES as f64 * dx + BEHIND[5];
    let grid = FftGrid::at_least(&profile, dx, (1.05 * distance / dx).ceil() as usize).expect("grid");
    let road = Realisation::on_grid(&profile, grid, 1).expect("realisation");
    eprintln!(
        "grid: N = {}, Δn = {:.3e} cycle/m, {} harmonics, phases of M = {}",
        grid.len(),
        grid.spacing(),
        road.realisation().harmonics().len(),
        road.synthesiser().phase_len()
    );
    let mut g = c.benchmark_group("road_6x60000");
    g.bench_function("fft", |b| {
        b.iter(|| {
            let mut synth = road.synthesiser();
            BEHIND.map(|d| synth.sample(black_box(-d), SAMPLES))
        })
    });
    // The same with the plan and buffers made once, outside the timing.
    let mut synth = road.synthesiser();
    g.bench_function("fft_planned", |b| {
        b.iter(|| BEHIND.map(|d| synth.sample(black_box(-d), SAMPLES)))
    });
    let mut out: Vec<(Vec<f64>, Vec<f64>)> = BEHIND
        .iter()
        .map(|_| (vec![0.0; SAMPLES], vec![0.0; SAMPLES]))
        .collect();
    g.bench_function("fft_into", |b| {
        b.iter(|| {
            for (d, (z, s)) in BEHIND.iter().zip(out.iter_mut()) {
                synth.sample_into(black_box(-d), z, s);
            }
        })
    });
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("harmonic_sum", |b| {
        b.iter(|| BEHIND.map(|d| road.realisation().sample_with_slope(black_box(-d), dx, SAMPLES)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
