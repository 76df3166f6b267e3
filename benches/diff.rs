//! `ridegen diff` of the two bundled 9-DOF variants — the paper's tractor semi-trailer and its
//! best-comfort set — on the Table 5 study's 27 cases (both models read and derived, modes
//! matched by MAC, statics, every output on every case through the run-time plan), and on the
//! standard cases. What the command does after parsing its arguments; the files are read in
//! the timing too.
//!
//! `cargo bench --bench diff`

use criterion::{Criterion, criterion_group, criterion_main};
use ridegen_analysis::diff::{CaseSet, Side, compare, read_version};
use ridegen_analysis::study::load_study;
use std::hint::black_box;

const OLD: &str = "models/tractor_semitrailer.yaml";
const NEW: &str = "models/tractor_semitrailer_best_comfort.yaml";

fn bench(c: &mut Criterion) {
    let study = load_study(std::path::Path::new("studies/table5.yaml")).expect("the Table 5 study loads");
    let table5 = CaseSet::Study(Box::new(study));
    let standard = CaseSet::standard();
    let mut g = c.benchmark_group("diff_9dof_variants");
    for (name, cases) in [("table5", &table5), ("standard", &standard)] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let old = read_version(black_box(OLD), Side::Old).expect("old model");
                let new = read_version(black_box(NEW), Side::New).expect("new model");
                compare(&old, &new, cases).expect("compares")
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
