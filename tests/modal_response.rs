//! The pole–residue frequency response against the direct solve (nalgebra's LU) for every
//! bundled model across 0.1–100 Hz, with the 9-DOF model's six delayed contacts.

use nalgebra::Complex;
use ridegen::runtime::float::max_nan;
use ridegen::runtime::frequency::response_lu;
use ridegen::runtime::modal_response::PoleResidue;
use ridegen::runtime::{Matrices, Model, OutputMaps};

ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");
ridegen::model!(TractorSuspendedCab, "models/tractor_suspended_cab.yaml");
ridegen::model!(QuarterCar, "models/quarter_car.yaml");

fn check<const N: usize, const N2: usize, const R: usize, const O: usize>(
    m: &Matrices<N, R>,
    maps: &OutputMaps<N, R, O>,
    modal: &PoleResidue<N, N2, R, O>,
) where
    nalgebra::Const<N>: nalgebra::DimMin<nalgebra::Const<N>, Output = nalgebra::Const<N>>,
{
    let mut worst: f64 = 0.0;
    for i in 0..200 {
        let f = 0.1 * 1000f64.powf(i as f64 / 199.0);
        let w = 2.0 * std::f64::consts::PI * f;
        let u: [Complex<f64>; R] = core::array::from_fn(|j| Complex::from_polar(1.0, -w * 0.37 * j as f64));
        let direct = response_lu(m, maps, w, &u).expect("regular");
        let y = modal.response(w, &u);
        let scale = direct.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for (a, b) in y.iter().zip(&direct) {
            worst = max_nan(worst, (a - b).norm() / scale);
        }
    }
    assert!(
        worst < 1e-9,
        "modal vs direct: worst relative difference {worst:e}"
    );
}

#[test]
fn pole_residue_matches_the_direct_solve() {
    let p = TractorSemitrailerParams::default();
    let (m, maps) = (
        TractorSemitrailer::matrices(&p),
        TractorSemitrailer::output_maps(&p),
    );
    let all: [usize; 16] = core::array::from_fn(|o| o);
    let modal = PoleResidue::<9, 18, 6, 16>::new(&m, &maps, all).expect("distinct poles");
    check(&m, &maps, &modal);

    let p = TractorSuspendedCabParams::default();
    let (m, maps) = (
        TractorSuspendedCab::matrices(&p),
        TractorSuspendedCab::output_maps(&p),
    );
    const N: usize = TractorSuspendedCab::DOF;
    const O: usize = TractorSuspendedCab::OUTPUTS;
    let all: [usize; O] = core::array::from_fn(|o| o);
    let modal = PoleResidue::<N, { 2 * N }, 6, O>::new(&m, &maps, all).expect("distinct poles");
    check(&m, &maps, &modal);

    let p = QuarterCarParams::default();
    let (m, maps) = (QuarterCar::matrices(&p), QuarterCar::output_maps(&p));
    let modal = PoleResidue::<2, 4, 1, 3>::new(&m, &maps, [0, 1, 2]).expect("distinct poles");
    check(&m, &maps, &modal);
    // The poles are the damped modes: for the quarter car, conjugate pairs in the left half-plane.
    assert!(modal.poles().iter().all(|l| l.re < 0.0));
}

#[test]
fn rejects_wrong_sizes() {
    let p = QuarterCarParams::default();
    let (m, maps) = (QuarterCar::matrices(&p), QuarterCar::output_maps(&p));
    assert!(PoleResidue::<2, 6, 1, 1>::new(&m, &maps, [0]).is_none());
    assert!(PoleResidue::<2, 4, 1, 1>::new(&m, &maps, [7]).is_none());
}
