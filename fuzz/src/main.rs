//! `ridegen-fuzz`: runs the `ridegen` binary on mutated bundled models and studies and
//! classifies every outcome (see the library documentation and README "Fuzzing").
//!
//! ```text
//! ridegen-fuzz [--seed N] [--cases N] [--from N] [--seconds S] [--bin PATH] [--root DIR] [--out DIR]
//!              [--timeout S] [--memory-mb MB] [--fail-on OUTCOME,...] [--classes CLASS,...]
//!              [--fmu-library PATH]
//! ```
//!
//! Case `N` is of class `classes[N % classes.len()]` (every class by default: `model`, `study`,
//! `profile`, `road-input`, `diff`, `fmu`), so a bounded run exercises each.
//!
//! Exit status: 0 when no case ended in a class of `--fail-on` (default: every failure class),
//! 1 otherwise, 2 for a usage error.

use ridegen_fuzz::{Class, HOSTILE_REVISIONS, Mutation, Outcome, Rng, Run, apply, classify, draw};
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
    classes: Vec<Class>,
    fmu_library: Option<PathBuf>,
}

fn usage(message: &str) -> ! {
    eprintln!("ridegen-fuzz: {message}");
    eprintln!(
        "usage: ridegen-fuzz [--seed N] [--cases N] [--from N] [--seconds S] [--bin PATH] [--root DIR] \
         [--out DIR] [--timeout S] [--memory-mb MB] [--fail-on OUTCOME,...] [--classes CLASS,...] \
         [--fmu-library PATH]"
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
        classes: Class::ALL.to_vec(),
        fmu_library: None,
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
                        Outcome::parse(s).unwrap_or_else(|| usage(&format!("--fail-on: no outcome '{s}'")))
                    })
                    .collect();
            }
            "--classes" => {
                o.classes = value()
                    .split(',')
                    .filter(|s| !s.is_empty())
                    .map(|s| Class::parse(s).unwrap_or_else(|| usage(&format!("--classes: no class '{s}'"))))
                    .collect();
                if o.classes.is_empty() {
                    usage("--classes: name at least one class");
                }
            }
            "--fmu-library" => o.fmu_library = Some(value().into()),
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

/// A seed file: its name, its text, whether it is a study, and for a model its road inputs
/// and whether it has wheels at both sides (from `ridegen check`).
struct Seed {
    name: String,
    text: Vec<u8>,
    study: bool,
    inputs: Vec<String>,
    two_track: bool,
}

/// The road inputs of the model at `path` and whether it has wheels at both sides, from the
/// unmutated model's `check --format json` and `check` text.
fn model_facts(bin: &Path, path: &Path) -> (Vec<String>, bool) {
    let out = Command::new(bin)
        .arg("check")
        .arg(path)
        .args(["--format", "json"])
        .output();
    let inputs: Vec<String> = out
        .ok()
        .and_then(|o| serde_json::from_slice::<serde_json::Value>(&o.stdout).ok())
        .and_then(|v| {
            v["inputs"]
                .as_array()
                .map(|a| a.iter().filter_map(|x| x.as_str().map(str::to_string)).collect())
        })
        .unwrap_or_default();
    // A two-track model names its contacts by side (the bundled 3-D models do).
    let two_track = inputs.iter().any(|n| n.contains("left")) && inputs.iter().any(|n| n.contains("right"));
    (inputs, two_track)
}

/// The bundled models and studies, made cheap to run: a study's model path made absolute and
/// its grid, samples, speeds and time-domain records reduced.
fn seeds(root: &Path, bin: &Path) -> Vec<Seed> {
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
            let (inputs, two_track) = if study {
                (Vec::new(), false)
            } else {
                model_facts(bin, &p)
            };
            out.push(Seed {
                name: p.file_stem().unwrap_or_default().to_string_lossy().into_owned(),
                text: text.into_bytes(),
                study,
                inputs,
                two_track,
            });
        }
    }
    out
}

/// A two-track profile to mutate: 40 m at 0.1 m, two uncorrelated-looking sums of sines (mm).
fn profile_csv() -> String {
    let mut t = String::from("distance_m,left_m,right_m\n");
    for i in 0..=400 {
        let x = i as f64 * 0.1;
        let l = 0.004 * (0.9 * x).sin() + 0.002 * (3.1 * x + 0.4).sin();
        let r = 0.004 * (0.9 * x + 0.7).sin() + 0.002 * (2.3 * x).cos();
        t += &format!("{x:.1},{l:.6},{r:.6}\n");
    }
    t
}

/// A road input to mutate for `inputs`: 0.6 s at 500 Hz, each contact a sine delayed by its
/// index (elevation and its rate).
fn road_input_csv(inputs: &[String]) -> String {
    let mut t = String::from("time_s");
    for n in inputs {
        t += &format!(",r_{n}_m,rd_{n}_m_per_s");
    }
    t.push('\n');
    for i in 0..300 {
        let time = i as f64 / 500.0;
        t += &format!("{time}");
        for k in 0..inputs.len() {
            let phase = 2.0 * std::f64::consts::PI * 1.5 * time - 0.3 * k as f64;
            t += &format!(
                ",{:.6},{:.6}",
                0.01 * phase.sin(),
                0.01 * 3.0 * std::f64::consts::PI * phase.cos()
            );
        }
        t.push('\n');
    }
    t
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

/// One case, ready to run in its folder.
struct Case {
    /// The command line (without the binary).
    args: Vec<String>,
    /// The flag whose value was mutated, if one was.
    flag: Option<String>,
    /// Whether `--format json` was given.
    json: bool,
    /// The mutant's file name as the binary sees it (for the location check).
    file: String,
    /// The mutant's text.
    text: Vec<u8>,
    /// The seed it was made from.
    seed: String,
    /// The mutations applied.
    mutations: Vec<Mutation>,
    /// The folder it runs in (the repository for `diff`).
    cwd: PathBuf,
}

/// Mutates `text` one to three times.
fn mutate(rng: &mut Rng, text: &[u8]) -> (Vec<u8>, Vec<Mutation>) {
    let mut text = text.to_vec();
    let mut applied = Vec::new();
    for _ in 0..1 + rng.below(3) {
        let m = draw(rng, &text);
        text = apply(&m, &text);
        applied.push(m);
    }
    (text, applied)
}

fn write(path: &Path, bytes: &[u8]) {
    fs::write(path, bytes).unwrap_or_else(|e| usage(&format!("cannot write {}: {e}", path.display())));
}

/// The files of `work` a case must leave as they are: the canary, the target of the links the
/// output mutations aim at. Written before every case.
const CANARY: &str = "canary.txt";

/// Sometimes points the output flag `flag`'s value in `args` somewhere a command must refuse
/// to write: an input of the same command, a link to the canary, a dangling link out of
/// the folder, the folder itself. Returns the flag when it did.
fn hostile_output(rng: &mut Rng, args: &mut [String], work: &Path, inputs: &[PathBuf]) -> Option<String> {
    let at = args.iter().position(|a| a == "--out" || a == "--plot")?;
    if at + 1 >= args.len() || !rng.chance(0.2) {
        return None;
    }
    #[cfg(unix)]
    {
        let _ = std::os::unix::fs::symlink(work.join(CANARY), work.join("link.out"));
        let _ = std::os::unix::fs::symlink(work.join("outside").join("victim"), work.join("dangling.out"));
    }
    // Not the canary itself: an output file the user names is theirs to replace (only a
    // folder's files are guarded by ridegen's manifest); a link to it must not be followed.
    let mut targets: Vec<PathBuf> = inputs.to_vec();
    targets.extend([
        work.join("link.out"),
        work.join("dangling.out"),
        work.to_path_buf(),
    ]);
    args[at + 1] = rng.pick(&targets).display().to_string();
    Some(args[at].clone())
}

/// Builds case `class` in `work` (its files written there); `None` when no seed suits the class
/// (no 3-D model for `profile`, no FMU library for `fmu`).
fn prepare(rng: &mut Rng, class: Class, seeds: &[Seed], work: &Path, o: &Options) -> Option<Case> {
    let models: Vec<&Seed> = seeds.iter().filter(|s| !s.study).collect();
    let studies: Vec<&Seed> = seeds.iter().filter(|s| s.study).collect();
    let json = rng.chance(0.4);
    let out_dir = work.join("out").display().to_string();
    let road = ["--road", "iso8608:C", "--speed", "60"];
    let strings = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<String>>();
    #[allow(clippy::type_complexity)]
    let (mut args, file, text, seed, mutations, inputs, named): (
        Vec<String>,
        String,
        Vec<u8>,
        String,
        Vec<Mutation>,
        Vec<PathBuf>,
        Option<String>,
    ) = match class {
        Class::Model | Class::Study => {
            let seed = if class == Class::Study {
                *rng.pick(&studies)
            } else {
                *rng.pick(&models)
            };
            let (text, mutations) = mutate(rng, &seed.text);
            let path = work.join("case.yaml");
            write(&path, &text);
            let f = path.display().to_string();
            let args: Vec<String> = if seed.study {
                match rng.below(8) {
                    0..=3 => vec!["study".into(), f, "--out".into(), out_dir],
                    4 | 5 => vec![
                        "sweep".into(),
                        f,
                        "--out".into(),
                        out_dir,
                        "--threads".into(),
                        "1".into(),
                    ],
                    6 => vec![
                        "sensitivity".into(),
                        f,
                        "--out".into(),
                        out_dir,
                        "--threads".into(),
                        "1".into(),
                    ],
                    _ => {
                        let mut a = vec![
                            "optimize".into(),
                            f,
                            "--out".into(),
                            out_dir,
                            "--threads".into(),
                            "1".into(),
                        ];
                        a.extend(strings(&["--confirm-seconds", "1", "--confirm-rate", "200"]));
                        a
                    }
                }
            } else {
                match rng.below(8) {
                    0 | 1 => vec!["check".into(), f],
                    2 => vec!["modes".into(), f],
                    3 => vec!["static".into(), f],
                    6 => vec!["card".into(), f],
                    7 => {
                        // The mutant against the model it was made from, as a reviewer would run it.
                        let original = work.join("original.yaml");
                        write(&original, &seed.text);
                        vec!["diff".into(), original.display().to_string(), f]
                    }
                    4 => {
                        let mut a = vec!["response".into(), f];
                        a.extend(strings(&road));
                        a.extend(strings(&["--band", "1-20", "--points", "30"]));
                        if rng.chance(0.3) {
                            a.extend(["--plot".into(), work.join("p.svg").display().to_string()]);
                        }
                        a
                    }
                    _ => {
                        let mut a = vec!["simulate".into(), f];
                        a.extend(strings(&road));
                        a.extend(strings(&[
                            "--duration",
                            "0.5",
                            "--rate",
                            "500",
                            "--lead-in",
                            "0.5",
                            "--out",
                        ]));
                        a.push(work.join("s.csv").display().to_string());
                        a
                    }
                }
            };
            (
                args,
                "case.yaml".into(),
                text,
                seed.name.clone(),
                mutations,
                vec![path],
                None,
            )
        }
        Class::Profile | Class::RoadInput => {
            let pool: Vec<&Seed> = models
                .iter()
                .copied()
                .filter(|s| !s.inputs.is_empty() && (class == Class::RoadInput || s.two_track))
                .collect();
            if pool.is_empty() {
                return None;
            }
            let seed = *rng.pick(&pool);
            let model = work.join("model.yaml");
            write(&model, &seed.text);
            let base = if class == Class::Profile {
                profile_csv()
            } else {
                road_input_csv(&seed.inputs)
            };
            let (text, mutations) = mutate(rng, base.as_bytes());
            let csv = work.join("case.csv");
            write(&csv, &text);
            let mut a = vec!["simulate".into(), model.display().to_string()];
            if class == Class::Profile {
                a.extend(["--road-profile".into(), csv.display().to_string()]);
                a.extend(strings(&["--speed", "36", "--rate", "500"]));
            } else {
                a.extend(["--road-input".into(), csv.display().to_string()]);
                a.extend(strings(&["--rate", "500"]));
            }
            a.extend(["--out".into(), work.join("s.csv").display().to_string()]);
            (
                a,
                "case.csv".into(),
                text,
                format!("{}+{}", seed.name, class.name()),
                mutations,
                vec![model, csv],
                None,
            )
        }
        Class::Diff => {
            let seed = *rng.pick(&models);
            let repo = work.join("repo");
            let _ = fs::create_dir_all(&repo);
            let model = repo.join("model.yaml");
            write(&model, &seed.text);
            let git = |args: &[&str]| {
                Command::new("git")
                    .args([
                        "-c",
                        "user.name=fuzz",
                        "-c",
                        "user.email=fuzz@localhost",
                        "-c",
                        "commit.gpgsign=false",
                    ])
                    .args(args)
                    .current_dir(&repo)
                    .stdout(Stdio::null())
                    .stderr(Stdio::null())
                    .status()
                    .is_ok_and(|s| s.success())
            };
            if !(git(&["init", "-q"]) && git(&["add", "model.yaml"]) && git(&["commit", "-q", "-m", "seed"]))
            {
                return None;
            }
            let (text, mutations) = mutate(rng, &seed.text);
            write(&model, &text);
            let old = if rng.chance(0.3) {
                (*rng.pick(HOSTILE_REVISIONS)).to_string()
            } else {
                "HEAD:model.yaml".to_string()
            };
            let mut a = vec!["diff".into()];
            if old.starts_with('-') && rng.chance(0.5) {
                a.push("--".into());
            }
            // An error about a hostile revision is located when it names the revision.
            let named = (old != "HEAD:model.yaml").then(|| old.clone());
            a.extend([old, model.display().to_string()]);
            (
                a,
                "model.yaml".into(),
                text,
                format!("{}+diff", seed.name),
                mutations,
                vec![model],
                named,
            )
        }
        Class::Fmu => {
            let library = o.fmu_library.as_ref()?;
            let seed = *rng.pick(&models);
            let (text, mutations) = mutate(rng, &seed.text);
            let path = work.join("case.yaml");
            write(&path, &text);
            let mut a = vec!["fmu".into(), path.display().to_string(), "--out".into()];
            a.push(work.join("m.fmu").display().to_string());
            a.extend(["--binary".into(), library.display().to_string()]);
            a.extend(strings(&["--step", "0.002"]));
            (
                a,
                "case.yaml".into(),
                text,
                format!("{}+fmu", seed.name),
                mutations,
                vec![path, library.clone()],
                None,
            )
        }
    };
    // Sometimes an output path or a flag value at the limits besides the file mutation.
    let mut flag = hostile_output(rng, &mut args, work, &inputs).or(named);
    let flags: Vec<usize> = (0..args.len())
        .filter(|&i| {
            args[i].starts_with("--")
                && !["--out", "--plot", "--binary", "--road-profile", "--road-input"]
                    .contains(&args[i].as_str())
                && i + 1 < args.len()
        })
        .collect();
    if flag.is_none() && !flags.is_empty() && rng.chance(0.15) {
        let i = *rng.pick(&flags);
        args[i + 1] = (*rng.pick(FLAG_VALUES)).to_string();
        flag = Some(args[i].clone());
    }
    // `card` is a text report (it refuses `--format json` before it reads the file).
    let json = json && args[0] != "card";
    if json {
        args.extend(["--format".into(), "json".into()]);
    }
    let cwd = if class == Class::Diff {
        work.join("repo")
    } else {
        work.to_path_buf()
    };
    Some(Case {
        args,
        flag,
        json,
        file,
        text,
        seed,
        mutations,
        cwd,
    })
}

/// A file's content, or `None` if there is none (for the unsafe-write check).
fn snapshot(path: &Path) -> Option<Vec<u8>> {
    fs::symlink_metadata(path)
        .ok()
        .filter(|m| m.file_type().is_file())
        .and_then(|_| fs::read(path).ok())
}

/// Runs the binary under a timeout and an address-space cap (so a runaway allocation ends as
/// an abort, not a machine out of memory).
fn run(
    o: &Options,
    args: &[String],
    work: &Path,
    cwd: &Path,
) -> (Option<i32>, Option<i32>, bool, String, String) {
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
        .current_dir(cwd)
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
            } else if !p.ends_with("case.csv")
                && p.extension()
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

/// Files that appear only if a command wrote where it must not: a dangling link's target out
/// of the folder, the files a `git show --output=victim:x` would create.
const ABSENT: &[&str] = &[
    "outside/victim",
    "repo/victim:x",
    "repo/victim",
    "victim:x",
    "victim",
];

fn main() {
    let mut o = options();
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
    let seeds = seeds(&o.root, &o.bin);
    if seeds.is_empty() {
        usage(&format!("no models or studies under {}", o.root.display()));
    }
    let _ = fs::create_dir_all(&o.out);
    let work = std::env::temp_dir().join(format!("ridegen-fuzz-{}", std::process::id()));
    // The FMU library is copied once out of the build (a case may aim `--out` at it) into a
    // folder of its own, checked after every `fmu` case.
    let library_home = std::env::temp_dir().join(format!("ridegen-fuzz-lib-{}", std::process::id()));
    let beside = o.bin.with_file_name("libridegen_fmu.so");
    let source = o
        .fmu_library
        .clone()
        .or_else(|| beside.is_file().then_some(beside));
    o.fmu_library = source.and_then(|src| {
        let _ = fs::create_dir_all(&library_home);
        let copy = library_home.join("libridegen_fmu.so");
        fs::copy(&src, &copy).ok().map(|_| copy)
    });
    let library_bytes = o.fmu_library.as_ref().and_then(|p| fs::read(p).ok());
    let start = Instant::now();
    let mut counts: BTreeMap<Outcome, usize> = BTreeMap::new();
    let mut by_class: BTreeMap<(Class, Outcome), usize> = BTreeMap::new();
    let mut first_messages: BTreeMap<(Outcome, String), (usize, String)> = BTreeMap::new();
    // The outcome table so far: written to `summary.txt` every 500 cases (a long run stopped
    // early keeps its table) and at the end.
    let summary_text = |cases: usize,
                        counts: &BTreeMap<Outcome, usize>,
                        by_class: &BTreeMap<(Class, Outcome), usize>,
                        first_messages: &BTreeMap<(Outcome, String), (usize, String)>,
                        done: bool| {
        let mut summary = format!(
            "ridegen-fuzz: seed {}, {} cases (from {}) in {:.0} s, binary {}{}\n",
            o.seed,
            cases,
            o.from,
            start.elapsed().as_secs_f64(),
            o.bin.display(),
            if done { "" } else { " (in progress)" }
        );
        // The outcome table: one row per outcome, a column per class and the total.
        summary += &format!("  {:<12}", "outcome");
        for class in &o.classes {
            summary += &format!(" {:>10}", class.name());
        }
        summary += &format!(" {:>8}\n", "total");
        for outcome in Outcome::ALL {
            summary += &format!("  {:<12}", outcome.name());
            for class in &o.classes {
                summary += &format!(" {:>10}", by_class.get(&(*class, outcome)).copied().unwrap_or(0));
            }
            summary += &format!(
                " {:>8}{}\n",
                counts.get(&outcome).copied().unwrap_or(0),
                if outcome.is_failure() { "  (failure)" } else { "" }
            );
        }
        if !first_messages.is_empty() {
            summary += "failures by message (count, first case, message):\n";
            for ((outcome, message), (n, example)) in first_messages {
                summary += &format!("  [{}] {n:>4}  {example}  {message}\n", outcome.name());
            }
        }
        summary
    };
    let mut case = o.from;
    while case - o.from < o.cases && o.seconds.is_none_or(|s| start.elapsed().as_secs_f64() < s) {
        // Each case has its own generator, so `--seed S` case N is reproducible alone.
        let mut rng = Rng::new(o.seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ case as u64);
        let class = o.classes[case % o.classes.len()];
        let _ = fs::remove_dir_all(&work);
        fs::create_dir_all(work.join("out")).unwrap_or_else(|e| usage(&format!("{}: {e}", work.display())));
        write(
            &work.join(CANARY),
            b"written by ridegen-fuzz: no command may change this file\n",
        );
        let Some(c) = prepare(&mut rng, class, &seeds, &work, &o) else {
            case += 1;
            continue;
        };
        // Every file of the folder before the run (inputs, the canary): none may change.
        let mut before: Vec<(PathBuf, Option<Vec<u8>>)> = Vec::new();
        let mut stack = vec![work.clone()];
        while let Some(d) = stack.pop() {
            for e in fs::read_dir(&d).into_iter().flatten().flatten() {
                let p = e.path();
                if p.is_dir() && !p.is_symlink() {
                    if !p.ends_with(".git") && !p.ends_with("out") {
                        stack.push(p);
                    }
                } else if !p.is_symlink() {
                    before.push((p.clone(), snapshot(&p)));
                }
            }
        }
        let (code, signal, timed_out, stdout, stderr) = run(&o, &c.args, &work, &c.cwd);
        let mut unsafe_writes: Vec<String> = before
            .iter()
            .filter(|(p, b)| snapshot(p) != *b)
            .map(|(p, _)| p.display().to_string())
            .collect();
        unsafe_writes.extend(
            ABSENT
                .iter()
                .map(|a| work.join(a))
                .filter(|p| fs::symlink_metadata(p).is_ok())
                .map(|p| p.display().to_string()),
        );
        if let (Some(lib), Some(bytes)) = (&o.fmu_library, &library_bytes)
            && fs::read(lib).ok().as_ref() != Some(bytes)
        {
            unsafe_writes.push(lib.display().to_string());
            let _ = fs::write(lib, bytes);
        }
        let r = Run {
            code,
            signal,
            timed_out,
            stdout,
            stderr,
            json: c.json,
            file: c.file.clone(),
            flag: c.flag.clone(),
            args: c.args.clone(),
            outputs: if code == Some(0) {
                outputs(&work)
            } else {
                String::new()
            },
            input: String::from_utf8_lossy(&c.text).into_owned(),
            unsafe_writes,
        };
        let outcome = classify(&r);
        *counts.entry(outcome).or_default() += 1;
        *by_class.entry((class, outcome)).or_default() += 1;
        if outcome.is_failure() {
            let dir = o.out.join(outcome.name());
            let _ = fs::create_dir_all(&dir);
            let id = format!("seed{}-case{case}-{}", o.seed, c.seed);
            let ext = Path::new(&c.file)
                .extension()
                .and_then(|e| e.to_str())
                .unwrap_or("yaml");
            let _ = fs::write(dir.join(format!("{id}.{ext}")), &c.text);
            let first = r
                .stderr
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("")
                .to_string();
            let report = format!(
                "class: {}\nseed file: {}\nmutations: {}\ncommand: ridegen {}\nexit: {:?} signal: {:?} timed out: {}\n\
                 unsafe writes: {:?}\n--- stderr\n{}\n--- stdout (first 2000 bytes)\n{}\n",
                class.name(),
                c.seed,
                c.mutations
                    .iter()
                    .map(|m| m.to_string())
                    .collect::<Vec<_>>()
                    .join("; "),
                c.args.join(" ").replace(&work.display().to_string(), "."),
                r.code,
                r.signal,
                r.timed_out,
                r.unsafe_writes,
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
        if (case - o.from).is_multiple_of(500) {
            let partial = summary_text(case - o.from, &counts, &by_class, &first_messages, false);
            let tmp = o.out.join("summary.txt.part");
            if fs::write(&tmp, partial).is_ok() {
                let _ = fs::rename(&tmp, o.out.join("summary.txt"));
            }
        }
    }
    let _ = fs::remove_dir_all(&work);
    let _ = fs::remove_dir_all(&library_home);
    let summary = summary_text(case - o.from, &counts, &by_class, &first_messages, true);
    print!("{summary}");
    let _ = fs::write(o.out.join("summary.txt"), &summary);
    let failed = o.fail_on.iter().any(|c| counts.get(c).copied().unwrap_or(0) > 0);
    std::process::exit(i32::from(failed));
}
