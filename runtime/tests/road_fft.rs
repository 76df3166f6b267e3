//! Road realisations on an FFT grid: the inverse-FFT synthesis against the harmonic sum, exact
//! delays, the variance and band powers against the closed-form integrals of the ISO 8608
//! spectrum, the statistics of an ensemble, determinism and the refusals.
//!
//! Every comparison is written `!(error <= bound)` or through [`close`], so a NaN fails.

use ridegen_runtime::road::{FftGrid, GridRealisation, Realisation, RoadClass, RoadError, RoadProfile};
use std::f64::consts::PI;

/// The largest |a_i − b_i| over both series, relative to the r.m.s. of `b`.
fn worst_relative(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let rms = (b.iter().map(|v| v * v).sum::<f64>() / b.len() as f64).sqrt();
    assert!(rms > 0.0 && rms.is_finite(), "r.m.s. {rms}");
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let e = (x - y).abs() / rms;
            if e.is_nan() { f64::INFINITY } else { e }
        })
        .fold(0.0, f64::max)
}

fn close(what: &str, got: f64, want: f64, rel: f64) {
    assert!(
        (got - want).abs() <= rel * want.abs(),
        "{what}: {got} vs {want} (relative {:e}, allowed {rel:e})",
        (got - want).abs() / want.abs()
    );
}

/// 50 km/h at 1000 Hz, as `ridegen simulate` samples it.
const DX: f64 = 50.0 / 3.6 / 1000.0;

fn grid_realisation(class: RoadClass, len: usize, seed: u64) -> GridRealisation {
    let grid = FftGrid::new(DX, len).unwrap();
    Realisation::on_grid(&RoadProfile::iso8608(class), grid, seed).unwrap()
}

/// The FFT synthesis equals the harmonic sum of the same realisation at every sample, elevation
/// and slope, for contacts at non-integer-sample delays (and one ahead of the front contact),
/// to 1e-12 (elevation) and 5e-12 (slope) of the r.m.s.; measured: 1e-13 and 9e-13, mostly the
/// harmonic sum's own rounding of its phases `2πnx` (up to ~1000 rad) and recurrence.
#[test]
fn fft_synthesis_equals_the_harmonic_sum_at_every_sample() {
    let road = grid_realisation(RoadClass::B, 12_000, 1);
    let r = road.realisation();
    let count = 10_000;
    let mut synth = road.synthesiser();
    // The band's last bin is 472 of 6000: the series is synthesised in 12 phases of M = 1000
    // (the shortest even divisor of 12 000 above 2 · 472), not in one transform of 12 000.
    assert_eq!(road.first_bin() + r.harmonics().len() - 1, 472);
    assert_eq!(synth.phase_len(), 1_000);
    for d in [0.0, 3.153, 4.5531, 9.512_345, 12.312, -0.777, 250.1] {
        let (z, s) = synth.sample(-d, count);
        let (z_ref, s_ref) = r.sample_with_slope(-d, DX, count);
        let (ez, es) = (worst_relative(&z, &z_ref), worst_relative(&s, &s_ref));
        assert!(ez < 1e-12, "elevation at d = {d}: {ez:e}");
        assert!(es < 5e-12, "slope at d = {d}: {es:e}");
    }
    // The elevation-only harmonic sum shares the loop.
    assert_eq!(
        r.sample(-3.153, DX, count),
        r.sample_with_slope(-3.153, DX, count).0
    );
}

/// A grid whose length puts a harmonic on the Nyquist bin (n_max above the last full bin): the
/// bin is real in the transform and still matches the harmonic sum.
#[test]
fn the_nyquist_bin_matches_the_harmonic_sum() {
    let dx = 0.125; // Nyquist 4 cycle/m
    let p = RoadProfile::iso8608(RoadClass::C).with_band(0.05, 4.0).unwrap();
    let road = Realisation::on_grid(&p, FftGrid::new(dx, 1000).unwrap(), 5).unwrap();
    let last = road.realisation().harmonics().last().copied().unwrap();
    assert_eq!(road.first_bin() + road.realisation().harmonics().len() - 1, 500);
    assert!((last.n - 4.0).abs() < 1e-12, "last harmonic at {}", last.n);
    let mut synth = road.synthesiser();
    // The band reaches the Nyquist bin: one transform of the whole length.
    assert_eq!(synth.phase_len(), 1000);
    for d in [0.0, 0.3, 7.77] {
        let (z, s) = synth.sample(-d, 1000);
        let (z_ref, s_ref) = road.realisation().sample_with_slope(-d, dx, 1000);
        assert!(worst_relative(&z, &z_ref) < 1e-12, "elevation at {d}");
        assert!(worst_relative(&s, &s_ref) < 1e-11, "slope at {d}");
    }
}

/// A delay by a whole number of samples is exactly a shift of the front contact's samples
/// (to rounding), and past one period the samples repeat.
#[test]
fn whole_sample_delays_are_shifts_and_the_period_repeats() {
    let road = grid_realisation(RoadClass::C, 9_000, 3);
    let mut synth = road.synthesiser();
    let (z0, s0) = synth.sample(0.0, 9_000);
    for shift in [1usize, 227, 4_000] {
        let (z, s) = synth.sample(-(shift as f64) * DX, 9_000 - shift);
        // Contact i samples at (i − shift) dx: the front contact's sample i − shift, which for
        // i < shift is the previous period's, N − shift + i.
        let shifted = |v: &[f64]| -> Vec<f64> {
            (0..9_000 - shift)
                .map(|i| v[(i + 9_000 - shift) % 9_000])
                .collect()
        };
        assert!(
            worst_relative(&z, &shifted(&z0)) < 1e-12,
            "elevation, shift {shift}"
        );
        assert!(worst_relative(&s, &shifted(&s0)) < 1e-12, "slope, shift {shift}");
    }
    let (z2, _) = synth.sample(0.0, 20_000);
    assert_eq!(&z2[..9_000], &z0[..]);
    assert_eq!(&z2[9_000..18_000], &z0[..]);
    assert_eq!(&z2[18_000..], &z0[..2_000]);
    // Into the caller's buffers: the same samples; buffers of different lengths are NaN.
    let (mut z3, mut s3) = (vec![0.0; 20_000], vec![0.0; 20_000]);
    synth.sample_into(0.0, &mut z3, &mut s3);
    assert_eq!(z3, z2);
    let (mut z4, mut s4) = (vec![0.0; 5], vec![0.0; 4]);
    synth.sample_into(0.0, &mut z4, &mut s4);
    assert!(z4.iter().chain(&s4).all(|v| v.is_nan()));
}

/// The variance Σ A_m²/2 equals ∫Gd dn over the band (independent closed form for w = 2) to
/// 1e-12, for a band whose edges fall inside bins; and the mean square of one period of
/// samples equals it too (the harmonics are orthogonal over a period, Parseval).
#[test]
fn variance_equals_the_band_integral() {
    for (class, len) in [(RoadClass::A, 75_000), (RoadClass::D, 12_345 * 2)] {
        let road = grid_realisation(class, len, 9);
        let p = RoadProfile::iso8608(class);
        let exact = p.gd_n0 * 0.01 * (1.0 / p.n_min - 1.0 / p.n_max);
        close("Σ A²/2", road.realisation().variance(), exact, 1e-12);
        let (z, _) = road.synthesiser().sample(0.0, len);
        let mean_square = z.iter().map(|v| v * v).sum::<f64>() / len as f64;
        close("mean square over a period", mean_square, exact, 1e-12);
    }
}

/// The power in octave bands (centres 1/32 … 2 cycle/m), from the bin amplitudes, against the
/// closed-form integral `Gd(n0) n0² (1/lo − 1/hi)` of the ISO 8608 law (w = 2): over the bins
/// whose centres lie in the octave it equals the integral between their outer edges to 1e-12,
/// and it differs from the octave's own integral by at most the two edge bins' halves,
/// `Δn (Gd(lo) + Gd(hi))/2`.
#[test]
fn octave_band_power_follows_the_iso_8608_spectrum() {
    let road = grid_realisation(RoadClass::B, 75_000, 2);
    let p = RoadProfile::iso8608(RoadClass::B);
    let dn = road.grid().spacing();
    let h = road.realisation().harmonics();
    assert!(h.len() > 2900, "{} bins", h.len());
    let integral = |lo: f64, hi: f64| p.gd_n0 * 0.01 * (1.0 / lo - 1.0 / hi);
    let gd = |n: f64| p.gd_n0 * (0.1 / n).powi(2);
    for k in -5..=1 {
        let centre = 2f64.powi(k);
        let (lo, hi) = (centre / 2f64.sqrt(), centre * 2f64.sqrt());
        let bins: Vec<_> = h.iter().filter(|x| x.n >= lo && x.n < hi).collect();
        assert!(bins.len() >= 20, "octave {centre}: {} bins", bins.len());
        let got: f64 = bins.iter().map(|x| 0.5 * x.amplitude * x.amplitude).sum();
        let (first, last) = (bins[0].n, bins[bins.len() - 1].n);
        close(
            &format!("octave {centre}, bin edges"),
            got,
            integral(first - dn / 2.0, last + dn / 2.0),
            1e-12,
        );
        let want = integral(lo, hi);
        let edge = dn * (gd(lo) + gd(hi)) / 2.0;
        assert!((got - want).abs() <= edge, "octave {centre}: {got} vs {want}");
    }
}

/// Over independent seeds the elevation at one point has mean 0 and mean square σ²: for a sum
/// of random-phase harmonics E[z⁴] ≤ 3σ⁴, so over S seeds the mean square scatters by at most
/// σ² √(2/S) (1 s.d.) and the mean by σ/√S. S = 3200: 2.5 % and 1.8 %; allowed 4 s.d.
#[test]
fn ensemble_statistics_at_a_point() {
    let seeds = 3200u64;
    let p = RoadProfile::iso8608(RoadClass::C);
    let grid = FftGrid::new(0.1, 2_000).unwrap(); // Δn = 0.005, Nyquist 5 cycle/m
    let exact = p.variance();
    let (mut sum, mut sum_sq) = (0.0, 0.0);
    for seed in 0..seeds {
        let road = Realisation::on_grid(&p, grid, seed).unwrap();
        let (z, _) = road.synthesiser().sample(-12.34, 1);
        sum += z[0];
        sum_sq += z[0] * z[0];
    }
    let s = seeds as f64;
    let (mean, mean_square) = (sum / s, sum_sq / s);
    let sigma = exact.sqrt();
    assert!(mean.abs() <= 4.0 * sigma / s.sqrt(), "mean {mean} (σ {sigma})");
    assert!(
        (mean_square / exact - 1.0).abs() <= 4.0 * (2.0 / s).sqrt(),
        "mean square {mean_square} vs {exact}"
    );
}

/// The same seed gives the same realisation and samples; another seed other phases; the phases
/// are SplitMix64's in bin order (its published first output for seed 0 is 0xE220A8397B1DCDAF).
#[test]
fn grid_realisations_are_deterministic() {
    let a = grid_realisation(RoadClass::B, 20_000, 7);
    let b = grid_realisation(RoadClass::B, 20_000, 7);
    let c = grid_realisation(RoadClass::B, 20_000, 8);
    assert_eq!(a, b);
    assert_ne!(
        a.realisation().harmonics()[0].phase,
        c.realisation().harmonics()[0].phase
    );
    assert_eq!(
        a.synthesiser().sample(-4.2, 500),
        b.synthesiser().sample(-4.2, 500)
    );
    let z = grid_realisation(RoadClass::B, 20_000, 0);
    let u = (0xE220_A839_7B1D_CDAFu64 >> 11) as f64 / (1u64 << 53) as f64;
    assert_eq!(z.realisation().harmonics()[0].phase, 2.0 * PI * u);
    // Bins on the grid: n = m Δn from the first bin on, Δn the realisation's spacing.
    let dn = z.grid().spacing();
    assert_eq!(z.realisation().spacing(), dn);
    for (k, h) in z.realisation().harmonics().iter().enumerate() {
        assert_eq!(h.n, (z.first_bin() + k) as f64 * dn);
    }
    assert!((z.realisation().repeat_length_m() - 20_000.0 * DX).abs() < 1e-9);
}

#[test]
fn unsuitable_grids_are_refused() {
    let p = RoadProfile::iso8608(RoadClass::B);
    // Δn = 1/(1000 · 0.0139) = 0.072 > n_min = 0.011.
    let coarse = Realisation::on_grid(&p, FftGrid::new(DX, 1000).unwrap(), 1).unwrap_err();
    assert!(matches!(coarse, RoadError::CoarseGrid { .. }), "{coarse:?}");
    assert!(coarse.to_string().contains("too coarse"));
    for len in [0, 1, 2] {
        assert!(Realisation::on_grid(&p, FftGrid::new(DX, len).unwrap(), 1).is_err());
    }
    // Nyquist 2 cycle/m < n_max = 2.83.
    let above = Realisation::on_grid(&p, FftGrid::new(0.25, 10_000).unwrap(), 1).unwrap_err();
    assert!(matches!(above, RoadError::AboveNyquist { .. }), "{above:?}");
    for dx in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(FftGrid::new(dx, 100).is_err());
    }
    let mut bad = p;
    bad.n_min = f64::NAN;
    assert!(Realisation::on_grid(&bad, FftGrid::new(DX, 75_000).unwrap(), 1).is_err());
    // A non-finite start gives NaN, not a panic.
    let road = grid_realisation(RoadClass::B, 75_000, 1);
    assert!(
        road.synthesiser()
            .sample(f64::NAN, 3)
            .0
            .iter()
            .all(|v| v.is_nan())
    );
}

#[test]
fn fast_lengths_are_even_and_5_smooth() {
    let smooth = |mut n: usize| {
        for p in [2, 3, 5] {
            while n.is_multiple_of(p) {
                n /= p;
            }
        }
        n == 1
    };
    for min in [0, 1, 2, 3, 7, 63_001, 74_567, 1_000_003] {
        let n = FftGrid::fast_len(min).unwrap();
        assert!(n >= min && n.is_multiple_of(2) && smooth(n), "{min} → {n}");
        assert!(
            (min.max(2)..n).all(|m| m % 2 == 1 || !smooth(m)),
            "{min} → {n} not the least"
        );
        let at_most = FftGrid::fast_len_at_most(min.max(2)).unwrap();
        assert!(at_most <= min.max(2) && at_most.is_multiple_of(2) && smooth(at_most));
        assert!((at_most + 1..=min.max(2)).all(|m| m % 2 == 1 || !smooth(m)));
    }
    assert_eq!(FftGrid::fast_len(74_567), Some(75_000));
    assert_eq!(FftGrid::fast_len_at_most(1), None);
    assert_eq!(FftGrid::fast_len(usize::MAX), None);
    let p = RoadProfile::iso8608(RoadClass::B);
    let g = FftGrid::at_least(&p, DX, 10).unwrap();
    assert!(g.spacing() <= p.n_min && g.len().is_multiple_of(2));
    assert!(FftGrid::at_least(&p, 0.0, 10).is_none());
}
