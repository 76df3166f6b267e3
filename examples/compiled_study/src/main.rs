//! A user's own compiled model running ridegen's analyses from Rust.
//!
//! `model!` generates `Tractor` (fixed-size, allocation-free solvers) from the bundled model
//! file at compile time; [`Generated`] plugs it into the one evaluation engine of
//! `ridegen-analysis`, so the Table 5 study and a sweep of the `best_comfort` study run on the
//! generated solver, not on an interpreted model.
//!
//! `cargo run --release -p compiled-study [-- VARIANTS]`

use ridegen_analysis::engine::Generated;
use ridegen_analysis::study::{load_study, run_with};
use ridegen_analysis::variation::engine::{CasePlan, Workspace, evaluate};
use ridegen_analysis::variation::spec::load_variation;
use ridegen_analysis::variation::sweep::{Variants, assignments};
use std::error::Error;
use std::path::PathBuf;
use std::time::Instant;

ridegen::model!(Tractor, "../../models/tractor_semitrailer.yaml");

/// The engine's backend for `Tractor`: its parameters are set by name.
type Backend = Generated<Tractor, { Tractor::DOF }, { Tractor::INPUTS }, { Tractor::OUTPUTS }>;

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
    let mut b = backend();
    let mut work = Workspace::default();
    let mut values = Vec::new();
    let mut best: Option<(usize, f64)> = None;
    let t = Instant::now();
    for i in 0..n {
        design.values(&v, i, &mut values);
        let e = evaluate(&plan, &v.study, &mut b, &assignments(&v, &values), &mut work)?;
        if e.feasible() && best.is_none_or(|(_, o)| e.objective < o) {
            best = Some((i, e.objective));
        }
    }
    println!(
        "best_comfort: {n} variants on the compiled model in {:.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
    match best {
        Some((i, o)) => println!("  best feasible variant {i}: mean seat a_w {o:.4} m/s²"),
        None => println!("  no feasible variant among the first {n}"),
    }
    Ok(())
}
