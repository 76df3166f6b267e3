//! `ridegen-fuzz`: runs the `ridegen` binary on mutated bundled models and studies and
//! classifies every outcome (see the library documentation and README "Fuzzing").
//!
//! ```text
//! ridegen-fuzz [--seed N] [--cases N] [--from N] [--seconds S] [--bin PATH] [--root DIR] [--out DIR]
//!              [--timeout S] [--memory-mb MB] [--fail-on CLASS,...]
//! ```
//!
//! Exit status: 0 when no case ended in a class of `--fail-on` (default: every failure class),
//! 1 otherwise, 2 for a usage error.

use ridegen_fuzz::{Mutation, Outcome, Rng, Run, apply, classify, draw};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

struct Options {
    seed: u64,
    cases: usize,
    from: usize,
    seconds: Option<f64>,
    bin: PathBuf,
    root: PathBuf,
    out: PathBuf,
    timeout: f64,
    memory_mb: u64,
    fail_on: Vec<Outcome>,
}

fn usage(message: &str) -> ! {
    eprintln!("ridegen-fuzz: {message}");
    eprintln!(
        "usage: ridegen-fuzz [--seed N] [--cases N] [--from N] [--seconds S] [--bin PATH] [--root DIR] \
         [--out DIR] [--timeout S] [--memory-mb MB] [--fail-on CLASS,...]"
    );
    std::process::exit(2)
}

fn options() -> Options {
    let exe = std::env::current_exe().unwrap_or_default();
    let mut o = Options {
        seed: 1,
        cases: 200,
        from: 0,
        seconds: None,
        bin: exe.with_file_name("ridegen"),
        root: Path::new(env!("CARGO_MANIFEST_DIR")).join(".."),
        out: PathBuf::from("fuzz-failures"),
        timeout: 20.0,
        memory_mb: 3000,
        fail_on: Outcome::ALL.into_iter().filter(|o| o.is_failure()).collect(),
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--help" || a == "-h" {
            usage("fuzzes the ridegen binary");
        }
        let mut value = || {
            args.next()
                .unwrap_or_else(|| usage(&format!("{a} needs a value")))
        };
        let num = |v: String, what: &str| -> f64 {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x >= 0.0)
                .unwrap_or_else(|| usage(&format!("{what}: '{v}' is not a non-negative number")))
        };
        match a.as_str() {
            "--seed" => o.seed = num(value(), "--seed") as u64,
            "--cases" => o.cases = num(value(), "--cases") as usize,
            "--from" => o.from = num(value(), "--from") as usize,
            "--seconds" => o.seconds = Some(num(value(), "--seconds")),
            "--bin" => o.bin = value().into(),
            "--root" => o.root = value().into(),
            "--out" => o.out = value().into(),
            "--timeout" => o.timeout = num(value(), "--timeout"),
            "--memory-mb" => o.memory_mb = num(value(), "--memory-mb") as u64,
            "--fail-on" => {
                o.fail_on = value()
                    .split(',')
                    .filter(|s| !s.is_empty())
                    .map(|s| {
                        Outcome::parse(s).unwrap_or_else(|| usage(&format!("--fail-on: no class '{s}'")))
                    })
                    .collect();
            }
            other => usage(&format!("unknown argument '{other}'")),
        }
    }
    if o.seconds.is_some() && !args_had_cases() {
        o.cases = usize::MAX;
    }
    o
}

fn args_had_cases() -> bool {
    std::env::args().any(|a| a == "--cases")
}

/// A seed file: its name, its text, and whether it is a study.
struct Seed {
    name: String,
    text: Vec<u8>,
    study: bool,
}

/// The bundled models and studies, made cheap to run: a study's model path made absolute and
/// its grid, samples, speeds and time-domain records reduced.
fn seeds(root: &Path) -> Vec<Seed> {
    let mut out = Vec::new();
    for (folder, study) in [("models", false), ("studies", true)] {
        let dir = root.join(folder);
        let mut files: Vec<PathBuf> = fs::read_dir(&dir)
            .unwrap_or_else(|e| usage(&format!("cannot read {}: {e}", dir.display())))
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
            .collect();
        files.sort();
        for p in files {
            let mut text = fs::read_to_string(&p).unwrap_or_default();
            if study {
                let models = fs::canonicalize(root.join("models")).unwrap_or_else(|_| root.join("models"));
                text = text.replace("../models", &models.display().to_string());
                text = text
                    .replace("points: 2000", "points: 40")
                    .replace("points: 500", "points: 40");
                text = text.replace("samples: 4096", "samples: 3");
                text = text.replace("speeds_kmh: [40, 50, 60]", "speeds_kmh: [60]");
                text = text
                    .replace("time_domain: {duration_s: 60,", "time_domain: {duration_s: 5,")
                    .replace(
                        "time_domain: {lift_off: all}",
                        "time_domain: {duration_s: 5, lift_off: all}",
                    );
            }
            out.push(Seed {
                name: p.file_stem().unwrap_or_default().to_string_lossy().into_owned(),
                text: text.into_bytes(),
                study,
            });
        }
    }
    out
}

/// A flag value at the limits, for the flag mutations (`None`: the value is kept).
const FLAG_VALUES: &[&str] = &[
    "1e308",
    "-1e308",
    "4e-324",
    "2.2e-308",
    "0",
    "-0",
    "nan",
    "inf",
    "-inf",
    "1e999",
    "",
    "x",
    "1e-300",
    "18446744073709551616",
];

/// One command line for a mutant at `file` (in `work`); the flag mutated, if any.
fn command_for(rng: &mut Rng, seed: &Seed, file: &Path, work: &Path) -> (Vec<String>, Option<String>, bool) {
    let f = file.display().to_string();
    let json = rng.chance(0.4);
    let out_dir = work.join("out").display().to_string();
    let mut args: Vec<String> = if seed.study {
        match rng.below(3) {
            0 | 1 => vec!["study".into(), f, "--out".into(), out_dir],
            _ => vec![
                "sweep".into(),
                f,
                "--out".into(),
                out_dir,
                "--threads".into(),
                "1".into(),
            ],
        }
    } else {
        let road = ["--road", "iso8608:C", "--speed", "60"];
        match rng.below(8) {
            0 | 1 => vec!["check".into(), f],
            2 => vec!["modes".into(), f],
            3 => vec!["static".into(), f],
            6 => vec!["card".into(), f],
            7 => {
                // The mutant against the model it was made from, as a reviewer would run it.
                let original = work.join("original.yaml");
                if fs::write(&original, &seed.text).is_err() {
                    usage(&format!("cannot write {}", original.display()));
                }
                vec!["diff".into(), original.display().to_string(), f]
            }
            4 => {
                let mut a = vec!["response".into(), f];
                a.extend(road.iter().map(|s| s.to_string()));
                a.extend(["--band".into(), "1-20".into(), "--points".into(), "30".into()]);
                if rng.chance(0.3) {
                    a.extend(["--plot".into(), work.join("p.svg").display().to_string()]);
                }
                a
            }
            _ => {
                let mut a = vec!["simulate".into(), f];
                a.extend(road.iter().map(|s| s.to_string()));
                a.extend(
                    ["--duration", "0.5", "--rate", "500", "--lead-in", "0.5", "--out"]
                        .iter()
                        .map(|s| s.to_string()),
                );
                a.push(work.join("s.csv").display().to_string());
                a
            }
        }
    };
    // Sometimes a flag value at the limits instead of (or besides) the file mutation.
    let mut flag = None;
    let flags: Vec<usize> = (0..args.len())
        .filter(|&i| {
            args[i].starts_with("--") && args[i] != "--out" && args[i] != "--plot" && i + 1 < args.len()
        })
        .collect();
    if !flags.is_empty() && rng.chance(0.15) {
        let i = *rng.pick(&flags);
        args[i + 1] = (*rng.pick(FLAG_VALUES)).to_string();
        flag = Some(args[i].clone());
    }
    // `card` is a text report (it refuses `--format json` before it reads the file).
    let json = json && args[0] != "card";
    if json {
        args.extend(["--format".into(), "json".into()]);
    }
    (args, flag, json)
}

/// Runs the binary under a timeout and an address-space cap (so a runaway allocation ends as
/// an abort, not a machine out of memory).
fn run(o: &Options, args: &[String], work: &Path) -> (Option<i32>, Option<i32>, bool, String, String) {
    let stdout_path = work.join("stdout");
    let stderr_path = work.join("stderr");
    let (Ok(so), Ok(se)) = (fs::File::create(&stdout_path), fs::File::create(&stderr_path)) else {
        usage(&format!("cannot write in {}", work.display()));
    };
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(format!(
            "ulimit -v {} 2>/dev/null; exec \"$0\" \"$@\"",
            o.memory_mb * 1024
        ))
        .arg(&o.bin)
        .args(args)
        .current_dir(work)
        .env("RAYON_NUM_THREADS", "1")
        .stdin(Stdio::null())
        .stdout(so)
        .stderr(se);
    let mut child = cmd
        .spawn()
        .unwrap_or_else(|e| usage(&format!("cannot run {}: {e}", o.bin.display())));
    let start = Instant::now();
    let mut timed_out = false;
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Some(s),
            Ok(None) if start.elapsed().as_secs_f64() > o.timeout => {
                let _ = child.kill();
                timed_out = true;
                break child.wait().ok();
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(_) => break None,
        }
    };
    use std::os::unix::process::ExitStatusExt;
    let code = status.and_then(|s| s.code());
    let signal = status.and_then(|s| s.signal());
    let read = |p: &Path| String::from_utf8_lossy(&fs::read(p).unwrap_or_default()).into_owned();
    (code, signal, timed_out, read(&stdout_path), read(&stderr_path))
}

/// Text of the result files a command wrote (CSV and JSON under `work`), for the non-finite
/// check; plots are left out (they are drawings).
fn outputs(work: &Path) -> String {
    let mut text = String::new();
    let mut stack = vec![work.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p
                .extension()
                .is_some_and(|x| x == "csv" || x == "json" || x == "md")
                && let Ok(t) = fs::read(&p)
            {
                // A study's CSV prints an infeasible or unavailable value as empty; NaN or inf
                // in a result file is still a number that is not one.
                text.push_str(&String::from_utf8_lossy(&t[..t.len().min(4 << 20)]));
            }
        }
    }
    text
}

fn main() {
    let mut o = options();
    let seeds = seeds(&o.root);
    if seeds.is_empty() {
        usage(&format!("no models or studies under {}", o.root.display()));
    }
    if !o.bin.is_file() {
        usage(&format!(
            "no ridegen binary at {} (build it, or pass --bin)",
            o.bin.display()
        ));
    }
    // Cases run in their own folder: a relative --bin must not change meaning there.
    if let Ok(absolute) = fs::canonicalize(&o.bin) {
        o.bin = absolute;
    }
    let _ = fs::create_dir_all(&o.out);
    let work = std::env::temp_dir().join(format!("ridegen-fuzz-{}", std::process::id()));
    let start = Instant::now();
    let mut counts: BTreeMap<Outcome, usize> = BTreeMap::new();
    let mut first_messages: BTreeMap<(Outcome, String), (usize, String)> = BTreeMap::new();
    let mut case = o.from;
    while case - o.from < o.cases && o.seconds.is_none_or(|s| start.elapsed().as_secs_f64() < s) {
        // Each case has its own generator, so `--seed S` case N is reproducible alone.
        let mut rng = Rng::new(o.seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ case as u64);
        let seed = rng.pick(&seeds);
        let mut text = seed.text.clone();
        let mut applied: Vec<Mutation> = Vec::new();
        for _ in 0..1 + rng.below(3) {
            let m = draw(&mut rng, &text);
            text = apply(&m, &text);
            applied.push(m);
        }
        let _ = fs::remove_dir_all(&work);
        fs::create_dir_all(work.join("out")).unwrap_or_else(|e| usage(&format!("{}: {e}", work.display())));
        let file = work.join("case.yaml");
        fs::write(&file, &text).unwrap_or_else(|e| usage(&format!("{}: {e}", file.display())));
        let (args, flag, json) = command_for(&mut rng, seed, &file, &work);
        let (code, signal, timed_out, stdout, stderr) = run(&o, &args, &work);
        let r = Run {
            code,
            signal,
            timed_out,
            stdout,
            stderr,
            json,
            file: "case.yaml".into(),
            flag,
            outputs: if code == Some(0) {
                outputs(&work)
            } else {
                String::new()
            },
            input: String::from_utf8_lossy(&text).into_owned(),
        };
        let outcome = classify(&r);
        *counts.entry(outcome).or_default() += 1;
        if outcome.is_failure() {
            let dir = o.out.join(outcome.name());
            let _ = fs::create_dir_all(&dir);
            let id = format!("seed{}-case{case}-{}", o.seed, seed.name);
            let _ = fs::write(dir.join(format!("{id}.yaml")), &text);
            let first = r
                .stderr
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("")
                .to_string();
            let report = format!(
                "seed file: {}\nmutations: {}\ncommand: ridegen {}\nexit: {:?} signal: {:?} timed out: {}\n\
                 --- stderr\n{}\n--- stdout (first 2000 bytes)\n{}\n",
                seed.name,
                applied
                    .iter()
                    .map(|m| m.to_string())
                    .collect::<Vec<_>>()
                    .join("; "),
                args.join(" ").replace(&work.display().to_string(), "."),
                r.code,
                r.signal,
                r.timed_out,
                r.stderr.chars().take(4000).collect::<String>(),
                r.stdout.chars().take(2000).collect::<String>(),
            );
            let _ = fs::write(dir.join(format!("{id}.txt")), report);
            // Group by the message with numbers and paths blanked.
            let key: String = first
                .replace(&work.display().to_string(), ".")
                .chars()
                .map(|c| if c.is_ascii_digit() { '#' } else { c })
                .take(110)
                .collect();
            first_messages
                .entry((outcome, key))
                .and_modify(|e| e.0 += 1)
                .or_insert((1, format!("{}/{id}", outcome.name())));
        }
        case += 1;
    }
    let _ = fs::remove_dir_all(&work);
    let mut summary = format!(
        "ridegen-fuzz: seed {}, {} cases (from {}) in {:.0} s, binary {}\n",
        o.seed,
        case - o.from,
        o.from,
        start.elapsed().as_secs_f64(),
        o.bin.display()
    );
    for outcome in Outcome::ALL {
        summary += &format!(
            "  {:<12} {:>6}{}\n",
            outcome.name(),
            counts.get(&outcome).copied().unwrap_or(0),
            if outcome.is_failure() { "  (failure)" } else { "" }
        );
    }
    if !first_messages.is_empty() {
        summary += "failures by message (count, first case, message):\n";
        for ((outcome, message), (n, example)) in &first_messages {
            summary += &format!("  [{}] {n:>4}  {example}  {message}\n", outcome.name());
        }
    }
    print!("{summary}");
    let _ = fs::write(o.out.join("summary.txt"), &summary);
    let failed = o.fail_on.iter().any(|c| counts.get(c).copied().unwrap_or(0) > 0);
    std::process::exit(i32::from(failed));
}
