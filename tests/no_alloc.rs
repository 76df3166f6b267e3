//! The generated solvers never touch the heap after set-up: a counting global allocator
//! observes a frequency sweep, a modal solve and 10 000 time steps on the 9-DOF model.

use nalgebra::{Complex, SVector};
use ridegen::runtime::Model;
use ridegen::runtime::frequency::response;
use ridegen::runtime::time::Newmark;
use std::sync::atomic::Ordering;

ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::{ALLOCATIONS, COUNTING};

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

#[test]
fn sweeps_modes_and_time_steps_do_not_allocate() {
    // Set-up (may allocate, e.g. the test harness): parameters and matrices.
    let params = TractorSemitrailerParams::default();
    COUNTING.with(|c| c.set(true));
    let before = ALLOCATIONS.load(Ordering::SeqCst);

    let mats = TractorSemitrailer::matrices(&params);
    let maps = TractorSemitrailer::output_maps(&params);
    let mut checksum = 0.0;
    for i in 0..2000 {
        let f = 0.5 + i as f64 * (80.0 - 0.5) / 1999.0;
        let w = 2.0 * std::f64::consts::PI * f;
        let u: [Complex<f64>; 6] = core::array::from_fn(|j| Complex::from_polar(1.0, -w * 0.2 * j as f64));
        let y = response::<TractorSemitrailer, 9, 6, 16>(&mats, &maps, w, &u).expect("non-singular");
        checksum += y[0].norm();
    }
    let (omega, _) = TractorSemitrailer::undamped_modes(&mats).expect("modes");
    let poles = TractorSemitrailer::poles(&mats).expect("poles");
    checksum += omega[0] + poles[0].re;
    let mut sim = Newmark::<TractorSemitrailer, 9, 6, 16>::new(&mats, 1e-3).expect("integrator");
    sim.set_state(SVector::zeros(), SVector::zeros(), &[0.0; 6], &[0.0; 6]);
    for n in 0..10_000 {
        let r = [0.01 * (n as f64 * 1e-2).sin(); 6];
        sim.advance(&r, &[0.0; 6]);
        checksum += sim.outputs(&maps, &r, &[0.0; 6])[0];
    }

    let after = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(false));
    assert!(checksum.is_finite());
    assert_eq!(
        after - before,
        0,
        "heap allocations during sweep, modes and time stepping"
    );
}
