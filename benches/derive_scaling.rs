//! How the exact derivation grows with the vehicle (issue "Fast at every size"), on two
//! generated families of `ridegen_model_spec::bench_models`:
//!
//! - `road_train_yaml(t)` (the default, the family the issue timed): a tractor pulling `t`
//!   trailers, three axles per unit, N = 4t + 5 coordinates (t = 12: 53 DOF, 24: 101, 48: 197);
//! - `chain_yaml(k)` (`--family chain`): `k` pinned bodies on two axles each, N = 3k + 1;
//!
//! each loaded and derived under `fore_aft: momentum` (the default), `locked` and `free` (the
//! lead body's fore-aft coordinate kept: one more coordinate), reporting per size the wall
//! time and the peak heap (a counting global allocator: the most bytes live at once during the
//! load and derivation), and per formulation the growth exponents fitted by least squares to
//! `log t` and `log peak` against `log N` over the sizes that took 10 ms or more.
//!
//! ```sh
//! cargo bench --bench derive_scaling                   # t = 0, 1, 2, 3, 6, 9, 12, 16, 24, 32, 48
//! cargo bench --bench derive_scaling -- --family chain # k = 1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64
//! cargo bench --bench derive_scaling -- --budget 20    # stop a formulation after a size over 20 s
//! ```
//!
//! Not a criterion bench: one derivation of a large chain takes seconds to minutes and its
//! peak memory is the figure; each size is derived once, smallest first, and a formulation
//! stops after the first size over the budget (default 10 s), so the table ends where the
//! growth makes the next size impractical.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use ridegen_model_spec::bench_models::{chain_yaml, road_train_yaml};

struct Peak;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Peak {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded to the system allocator with the caller's layout.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static GLOBAL: Peak = Peak;

/// Least-squares slope of `log y` on `log x`; `None` for fewer than two points.
fn exponent(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    Some(sxy / sxx)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    // `cargo bench` passes `--bench`; the budget is ours.
    let budget = args
        .iter()
        .position(|a| a == "--budget")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse::<f64>().ok())
        .unwrap_or(10.0);
    let chain = args
        .iter()
        .position(|a| a == "--family")
        .and_then(|i| args.get(i + 1))
        .is_some_and(|f| f == "chain");
    let (family, sizes): (&str, &[usize]) = if chain {
        ("chain_yaml(k", &[1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64])
    } else {
        ("road_train_yaml(t", &[0, 1, 2, 3, 6, 9, 12, 16, 24, 32, 48])
    };
    println!("derive_scaling: load + derive of {family}, fore_aft), budget {budget} s per size");
    println!(
        "{:>10} {:>4} {:>5} {:>12} {:>12}",
        "fore_aft",
        if chain { "k" } else { "t" },
        "N",
        "time [s]",
        "peak [MB]"
    );
    for fore_aft in ["momentum", "locked", "free"] {
        let (mut times, mut peaks) = (Vec::new(), Vec::new());
        for &k in sizes {
            let text = if chain {
                chain_yaml(k, fore_aft)
            } else {
                road_train_yaml(k, fore_aft)
            };
            PEAK.store(LIVE.load(Ordering::Relaxed), Ordering::Relaxed);
            let base = LIVE.load(Ordering::Relaxed);
            let start = Instant::now();
            let model = ridegen_model_spec::spec::load(&text, "chain.yaml").expect("the chain loads");
            let d = ridegen_model_spec::derive::derive(&model).expect("the chain derives");
            let t = start.elapsed().as_secs_f64();
            let peak = (PEAK.load(Ordering::Relaxed) - base) as f64 / 1e6;
            let n = d.coordinates.len();
            let free = usize::from(fore_aft == "free");
            let expected = if chain { 3 * k + 1 } else { 4 * k + 5 };
            assert_eq!(n, expected + free, "the family's coordinates");
            drop(d);
            println!("{fore_aft:>10} {k:>4} {n:>5} {t:>12.4} {peak:>12.1}");
            if t >= 0.01 {
                times.push((n as f64, t));
                peaks.push((n as f64, peak));
            }
            if t > budget {
                break;
            }
        }
        let show = |e: Option<f64>| e.map_or("—".to_string(), |e| format!("{e:.2}"));
        println!(
            "{fore_aft:>10}: time grows as N^{}, peak memory as N^{} (fitted over sizes of 10 ms or more)",
            show(exponent(&times)),
            show(exponent(&peaks))
        );
    }
}
