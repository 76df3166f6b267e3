//! A user's own compiled model running ridegen's analyses from Rust.
//!
//! `model!` generates `Tractor` (fixed-size, allocation-free solvers) from the bundled model
//! file at compile time; [`Generated`] plugs it into the one evaluation engine of
//! `ridegen-analysis`, so the Table 5 study and a sweep of the `best_comfort` study run on the
//! generated solver, not on an interpreted model. The sweep is timed against the same sweep on
//! the model file's run-time plan (what `ridegen sweep` runs for any file), in one run.
//!
//! `cargo run --release -p compiled-study [-- VARIANTS]`

use ridegen_analysis::engine::{EvalError, Generated};
use ridegen_analysis::planned::Planned;
use ridegen_analysis::study::{load_study, run_with};
use ridegen_analysis::variation::engine::{CasePlan, Evaluation, Workspace, evaluate};
use ridegen_analysis::variation::spec::load_variation;
use ridegen_analysis::variation::sweep::{Variants, assignments};
use std::error::Error;
use std::path::PathBuf;
use std::time::Instant;

ridegen::model!(Tractor, "../../models/tractor_semitrailer.yaml");

/// The engine's backend for `Tractor`: its parameters are set by name.
type Backend = Generated<Tractor, { Tractor::DOF }, { Tractor::INPUTS }, { Tractor::OUTPUTS }>;

/// One variant's evaluation on some backend.
type EvaluateVariant<'a> = dyn FnMut(&[(&str, f64)]) -> Result<Evaluation, EvalError> + 'a;

fn backend() -> Backend {
    Generated::new(|p: &mut TractorParams, name, value| p.set(name, value).is_ok())
}

fn main() -> Result<(), Box<dyn Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let variants: usize = std::env::args().nth(1).map_or(Ok(64), |a| a.parse())?;

    // The paper's Table 5 study on the compiled model.
    let study = load_study(&root.join("studies/table5.yaml")).map_err(|e| e.to_string())?;
    let t = Instant::now();
    let results = run_with(&study, &mut backend())?;
    println!(
        "Table 5 on the compiled model: {:.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
    let seat = 0;
    for (ri, road) in study.roads.iter().enumerate() {
        for (li, load) in study.loads.iter().enumerate() {
            let a_w: Vec<String> = (0..study.speeds_kmh.len())
                .map(|si| format!("{:.3}", results.iso.values[ri][li][si][seat].weighted_rms))
                .collect();
            println!(
                "  {:>12} {:>8}: seat a_w {} m/s²",
                road.name,
                load.name,
                a_w.join(" ")
            );
        }
    }

    // A sweep of the best_comfort study's design on the compiled model.
    let v = load_variation(&root.join("studies/best_comfort.yaml")).map_err(|e| e.to_string())?;
    let plan = CasePlan::new(&v)?;
    let design = Variants::new(&v)?;
    let n = variants.min(design.total());
    let mut values = Vec::new();
    let mut sweep = |b: &mut EvaluateVariant| {
        let mut best: Option<(usize, f64)> = None;
        let t = Instant::now();
        for i in 0..n {
            design.values(&v, i, &mut values);
            let e = b(&assignments(&v, &values))?;
            if e.feasible() && best.is_none_or(|(_, o)| e.objective < o) {
                best = Some((i, e.objective));
            }
        }
        Ok::<_, EvalError>((best, t.elapsed().as_secs_f64() / n.max(1) as f64))
    };
    let (mut compiled, mut work) = (backend(), Workspace::default());
    let (best, per_compiled) = sweep(&mut |a| evaluate(&plan, &v.study, &mut compiled, a, &mut work))?;
    // The same sweep on the run-time plan of the model file (what `ridegen sweep` runs).
    let (mut planned, mut work) = (
        Planned::from_derivation(&v.study.derivation)?,
        Workspace::default(),
    );
    let (best_planned, per_planned) = sweep(&mut |a| evaluate(&plan, &v.study, &mut planned, a, &mut work))?;
    println!(
        "best_comfort, {n} variants, one thread: compiled {:.1} µs/variant, run-time plan {:.1} µs/variant ({:.2}×)",
        per_compiled * 1e6,
        per_planned * 1e6,
        per_planned / per_compiled
    );
    match best {
        Some((i, o)) => println!("  best feasible variant {i}: mean seat a_w {o:.4} m/s²"),
        None => println!("  no feasible variant among the first {n}"),
    }
    if best.map(|b| b.0) != best_planned.map(|b| b.0) {
        return Err("the compiled and the planned sweeps chose different variants".into());
    }
    Ok(())
}
