//! Prints a generated road train (`bench_models::road_train_yaml`) as YAML, to time the
//! commands on it the way a user would:
//!
//! ```sh
//! cargo run -p ridegen-model-spec --example road_train -- 12 momentum > train.yaml
//! /usr/bin/time -v target/release/ridegen check train.yaml
//! ```
//!
//! Arguments: the number of trailers (default 12) and `fore_aft` (`momentum`, the default,
//! `locked` or `free`); `--chain` prints `chain_yaml` (two axles per body, the argument the
//! number of bodies) instead.

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let chain = args.iter().any(|a| a == "--chain");
    let mut rest = args.iter().filter(|a| *a != "--chain");
    let n: usize = match rest.next().map(|a| a.parse()) {
        None => 12,
        Some(Ok(n)) => n,
        Some(Err(_)) => {
            eprintln!("usage: road_train [TRAILERS] [momentum|locked|free] [--chain]");
            std::process::exit(2);
        }
    };
    let fore_aft = rest.next().map_or("momentum", |s| s.as_str());
    let yaml = if chain {
        ridegen_model_spec::bench_models::chain_yaml(n, fore_aft)
    } else {
        ridegen_model_spec::bench_models::road_train_yaml(n, fore_aft)
    };
    print!("{yaml}");
}
