//! The generated solvers never touch the heap after set-up: a counting global allocator
//! observes a frequency sweep, a modal solve and 10 000 time steps on the 9-DOF model, and
//! 10 000 nonlinear steps (lift-off, asymmetric dampers, stops) of a generated model.

use nalgebra::{Complex, SVector};
use ridegen::runtime::frequency::response;
use ridegen::runtime::nonlinear::Fixed;
use ridegen::runtime::time::Newmark;
use ridegen::runtime::{Model, Nonlinear};
use std::sync::atomic::Ordering;

ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");
ridegen::model!(NonlinearTruck, "tests/models/nonlinear_truck.yaml");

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

    // The nonlinear stepping an embedder runs: the generated elements and the runtime's
    // fixed-size active set, on a road that makes the wheels lift and the stops engage.
    let np = NonlinearTruckParams::default();
    let elements = <NonlinearTruck as Nonlinear<4, 2, 6, 7>>::nonlinear_elements(&np).expect("elements");
    let nmaps = NonlinearTruck::output_maps(&np);
    let mut nm =
        Newmark::<NonlinearTruck, 4, 2, 6>::new(&NonlinearTruck::matrices(&np), 1e-3).expect("integrator");
    let mut fixed = Fixed::new(elements, nm.scheme(), |f| nm.effective_solve(f));
    nm.set_state(SVector::zeros(), SVector::zeros(), &[0.0; 2], &[0.0; 2]);
    fixed.start(&[0.0; 2], &[0.0; 2]);
    let mut airborne = 0;
    for n in 0..10_000 {
        let t = n as f64 * 1e-3;
        let w = 2.0 * std::f64::consts::PI * 9.0;
        let r = [0.04 * (w * t).sin(), 0.04 * (w * t - 1.0).sin()];
        let rd = [0.04 * w * (w * t).cos(), 0.04 * w * (w * t - 1.0).cos()];
        nm.advance_with(&r, &rd, |q, v, a, next| fixed.adjust((q, v, a), &r, &rd, next));
        checksum += nm.outputs(&nmaps, &r, &rd)[0];
        airborne += usize::from(fixed.elements()[0].in_state(fixed.y[0]));
    }
    assert!(airborne > 0, "the front wheel never lifted");

    let after = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTING.with(|c| c.set(false));
    assert!(checksum.is_finite());
    assert_eq!(
        after - before,
        0,
        "heap allocations during sweep, modes and time stepping"
    );
}
