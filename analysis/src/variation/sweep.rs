//! Sweeps: every variant of a sampling design evaluated in parallel, streamed to CSV as it is
//! computed, resumable, and shardable across machines.
//!
//! # Determinism
//!
//! Variant `i`'s unit point depends only on the design, the seed and `i`
//! ([`super::sample::Sampler::point`]); its evaluation is sequential code on its own buffers.
//! Workers evaluate a batch of consecutive indices in parallel and the batch is written in
//! index order, so the file is byte-identical whatever the thread count, and a shard's rows
//! are exactly the single run's rows of its index range.
//!
//! # The file
//!
//! `sweep.csv` (a shard writes `sweep.shard-K-of-N.csv`) starts with one comment line that
//! identifies the run — the study, a fingerprint of the study and model files, the design, the
//! shard — then the column header, then one row per variant in index order:
//! `index, <variables…>, objective, feasible, violation, <constraint>_max [<constraint>_min]…,
//! <road>/<load>/<speed>… (the objective's quantity per case), error`. Floats are written in
//! Rust's shortest round-trip form, so a resumed or merged file is byte-identical to an
//! uninterrupted one. Rows are appended a batch at a time and flushed; after a kill, the
//! last line may be partial: `--resume` checks the identification line, drops a partial last
//! row and continues with the next index. The summary (`sweep.json`) is written atomically
//! at the end, from the rows in the file.

use rayon::prelude::*;
use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::engine::{Backend, CasePlan, EvalError, Evaluation, Workspace, evaluate};
use super::sample::{Design, Sampler};
use super::spec::{Domain, Method, VariationStudy};

/// Why a sweep (or a merge) failed.
#[derive(Debug)]
pub enum SweepError {
    /// File system.
    Io(PathBuf, std::io::Error),
    /// The study is not suitable (e.g. no sampling section).
    Study(String),
    /// The existing output does not belong to this run.
    Mismatch(String),
}

impl std::fmt::Display for SweepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SweepError::Io(p, e) => write!(f, "{}: {e}", p.display()),
            SweepError::Study(m) | SweepError::Mismatch(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for SweepError {}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |e| SweepError::Io(path.to_path_buf(), e)
}

/// A shard: `index` of `count`, 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based.
    pub index: usize,
    /// Shards in all.
    pub count: usize,
}

impl Shard {
    /// The whole run.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N` with `1 ≤ K ≤ N`.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let err = || format!("--shard takes K/N with 1 ≤ K ≤ N (e.g. 3/8), got '{text}'");
        let (k, n) = text.split_once('/').ok_or_else(err)?;
        let (index, count): (usize, usize) = (
            k.trim().parse().map_err(|_| err())?,
            n.trim().parse().map_err(|_| err())?,
        );
        if index == 0 || count == 0 || index > count {
            return Err(err());
        }
        Ok(Shard { index, count })
    }

    /// This shard's contiguous index range of `total` variants.
    pub fn range(self, total: usize) -> std::ops::Range<usize> {
        let at = |k: usize| ((total as u128 * k as u128) / self.count as u128) as usize;
        at(self.index - 1)..at(self.index)
    }

    /// The CSV file name.
    pub fn file_name(self) -> String {
        if self == Shard::WHOLE {
            "sweep.csv".into()
        } else {
            format!("sweep.shard-{}-of-{}.csv", self.index, self.count)
        }
    }
}

/// A sweep's variants: index → variable values, through a [`Sampler`] of the study's design
/// (grids: every level combination, the first variable varying slowest).
pub struct Variants {
    sampler: Sampler,
    /// Per variable: grid levels (grids only; empty otherwise).
    levels: Vec<usize>,
}

impl Variants {
    /// The design of a study's `sampling` section.
    pub fn new(v: &VariationStudy) -> Result<Variants, SweepError> {
        let s = v.sampling.ok_or_else(|| {
            SweepError::Study("the study has no `sampling` section; `sweep` needs one".into())
        })?;
        if v.variables.is_empty() {
            return Err(SweepError::Study(
                "the study has no `variables`; `sweep` needs at least one".into(),
            ));
        }
        let study = |e: super::sample::SampleError| SweepError::Study(e.to_string());
        if s.method == Method::Grid {
            let levels: Vec<usize> = v
                .variables
                .iter()
                .map(|x| x.natural_levels().unwrap_or(s.levels))
                .collect();
            let sampler = Sampler::grid(levels.clone()).map_err(study)?;
            return Ok(Variants { sampler, levels });
        }
        let design = match s.method {
            Method::LatinHypercube => Design::LatinHypercube,
            Method::Halton => Design::Halton,
            _ => Design::Random,
        };
        let sampler = Sampler::new(design, v.variables.len(), s.samples, s.seed).map_err(study)?;
        Ok(Variants {
            sampler,
            levels: Vec::new(),
        })
    }

    /// Variants in all.
    pub fn total(&self) -> usize {
        self.sampler.count()
    }

    /// Variant `index`'s variable values (SI).
    pub fn values(&self, v: &VariationStudy, index: usize, out: &mut Vec<f64>) {
        out.clear();
        let mut u = vec![0.0; v.variables.len()];
        if self.sampler.point(index, &mut u).is_err() {
            // Out of range (not reachable from `run`): NaN values make the row an error.
            out.extend(v.variables.iter().map(|_| f64::NAN));
            return;
        }
        for (k, (x, &u)) in v.variables.iter().zip(&u).enumerate() {
            out.push(match (&x.domain, self.levels.get(k)) {
                // A grid level of a distribution is its level's mid-quantile (the grid's ends
                // would be ±∞): level `d = u (L − 1)` → `(d + ½) / L`.
                (Domain::Normal { .. } | Domain::LogNormal { .. }, Some(&l)) => {
                    let d = if l > 1 { (u * (l - 1) as f64).round() } else { 0.0 };
                    x.value((d + 0.5) / l as f64)
                }
                // Ranges take `u` as it is; a list's `values[⌊u n⌋]` is level `d` for `u = d/(n−1)`.
                _ => x.value(u),
            });
        }
    }
}

/// The variables' values expanded to `(parameter, value)`.
pub fn assignments<'a>(v: &'a VariationStudy, values: &[f64]) -> Vec<(&'a str, f64)> {
    let mut out = Vec::new();
    for (x, &val) in v.variables.iter().zip(values) {
        for p in &x.parameters {
            out.push((p.as_str(), val));
        }
    }
    out
}

/// The identification line of a run's CSV.
pub fn identification(v: &VariationStudy, design_total: usize, shard: Shard) -> String {
    let s = v.sampling.unwrap_or(super::spec::Sampling {
        method: Method::Grid,
        samples: 0,
        levels: 0,
        seed: 0,
    });
    format!(
        "# ridegen sweep: study={} fingerprint={:016x} method={} variants={} seed={} shard={}/{}",
        v.study.name,
        v.fingerprint,
        s.method.name(),
        design_total,
        s.seed,
        shard.index,
        shard.count
    )
}

/// The column header.
pub fn header(v: &VariationStudy) -> String {
    let mut h = String::from("index");
    for x in &v.variables {
        let _ = write!(h, ",{}", x.name);
    }
    h.push_str(",objective,feasible,violation");
    for c in &v.constraints {
        let _ = write!(h, ",{}_max", c.name);
        if c.min.is_some() {
            let _ = write!(h, ",{}_min", c.name);
        }
    }
    let st = &v.study;
    for c in &v.objective.cases {
        let _ = write!(
            h,
            ",{}/{}/{}",
            st.roads[c.road].name, st.loads[c.load].name, st.speeds_kmh[c.speed]
        );
    }
    h.push_str(",error");
    h
}

/// One row.
pub fn row(
    v: &VariationStudy,
    index: usize,
    values: &[f64],
    result: &Result<Evaluation, EvalError>,
) -> String {
    let mut r = index.to_string();
    for x in values {
        let _ = write!(r, ",{x}");
    }
    match result {
        Ok(e) => {
            let _ = write!(r, ",{},{},{}", e.objective, e.feasible(), e.violation);
            for (c, (hi, lo)) in v.constraints.iter().zip(&e.constraint_values) {
                let _ = write!(r, ",{hi}");
                if c.min.is_some() {
                    let _ = write!(r, ",{lo}");
                }
            }
            for x in &e.case_values {
                let _ = write!(r, ",{x}");
            }
            r.push(',');
        }
        Err(err) => {
            r.push_str(",,false,");
            for c in &v.constraints {
                r.push(',');
                if c.min.is_some() {
                    r.push(',');
                }
            }
            for _ in &v.objective.cases {
                r.push(',');
            }
            // CSV-quote the message.
            let _ = write!(r, ",\"{}\"", err.0.replace('"', "\"\""));
        }
    }
    r
}

/// Options of a sweep run.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Continue an interrupted run.
    pub resume: bool,
    /// Which part to run.
    pub shard: Shard,
}

/// What a sweep run did.
#[derive(Debug, Clone)]
pub struct SweepRun {
    /// The CSV file.
    pub csv: PathBuf,
    /// Variants in the shard.
    pub variants: usize,
    /// Variants evaluated by this invocation (the rest were in the file already).
    pub evaluated: usize,
    /// Wall time of this invocation's evaluations.
    pub elapsed: Duration,
}

/// Reads the rows already in `path` for a resume: checks the identification and header lines,
/// truncates a partial last row, and returns the next index to evaluate.
fn resume_point(
    path: &Path,
    ident: &str,
    head: &str,
    range: &std::ops::Range<usize>,
) -> Result<usize, SweepError> {
    let mut text = String::new();
    File::open(path)
        .and_then(|mut f| f.read_to_string(&mut text))
        .map_err(io(path))?;
    // A run killed while writing its first two lines leaves a prefix of them (possibly
    // nothing): write them again, whole, and start from the first variant.
    let preamble = format!("{ident}\n{head}\n");
    if preamble.starts_with(text.as_str()) {
        let mut f = OpenOptions::new().write(true).open(path).map_err(io(path))?;
        f.set_len(0).map_err(io(path))?;
        f.seek(SeekFrom::Start(0)).map_err(io(path))?;
        f.write_all(preamble.as_bytes()).map_err(io(path))?;
        f.sync_all().map_err(io(path))?;
        return Ok(range.start);
    }
    let mut lines = text.split_inclusive('\n');
    let first = lines.next().unwrap_or("");
    if first.trim_end() != ident || !first.ends_with('\n') {
        return Err(SweepError::Mismatch(format!(
            "{} belongs to another run:\n  found:    {}\n  expected: {ident}\n(the study, the model, the design or the shard changed); move it away or use another --out",
            path.display(),
            first.trim_end()
        )));
    }
    let second = lines.next().unwrap_or("");
    if second != format!("{head}\n") {
        return Err(SweepError::Mismatch(format!(
            "{}: the column header differs from this study's",
            path.display()
        )));
    }
    let mut keep = first.len() + second.len();
    let mut next = range.start;
    for line in lines {
        if !line.ends_with('\n') {
            break; // a partial row from a killed run
        }
        let index: Option<usize> = line.split(',').next().and_then(|s| s.parse().ok());
        if index != Some(next) {
            return Err(SweepError::Mismatch(format!(
                "{}: expected the row of variant {next}, found '{}'",
                path.display(),
                line.chars().take(40).collect::<String>()
            )));
        }
        keep += line.len();
        next += 1;
        if next == range.end {
            break;
        }
    }
    let f = OpenOptions::new().write(true).open(path).map_err(io(path))?;
    f.set_len(keep as u64).map_err(io(path))?;
    Ok(next)
}

/// Evaluates variants `range` of `design` in parallel (rayon's current pool; one backend clone
/// and workspace per worker) and returns their CSV rows in index order.
pub fn evaluate_rows<B: Backend + Sync>(
    v: &VariationStudy,
    plan: &CasePlan,
    backend: &B,
    design: &Variants,
    range: std::ops::Range<usize>,
) -> Vec<String> {
    range
        .into_par_iter()
        .map_init(
            || (backend.clone(), Workspace::default(), Vec::new()),
            |(b, work, values), i| {
                design.values(v, i, values);
                let result = evaluate(plan, &v.study, b, &assignments(v, values), work);
                row(v, i, values, &result)
            },
        )
        .collect()
}

/// Runs (or resumes) a sweep shard with `backend` cloned per worker thread.
pub fn run<B: Backend + Sync>(
    v: &VariationStudy,
    plan: &CasePlan,
    backend: &B,
    options: &SweepOptions,
    progress: &dyn super::Progress,
) -> Result<SweepRun, SweepError> {
    let design = Variants::new(v)?;
    let range = options.shard.range(design.total());
    if range.is_empty() {
        return Err(SweepError::Study(format!(
            "shard {}/{} has no variants: the design has {} (use at most {} shards)",
            options.shard.index,
            options.shard.count,
            design.total(),
            design.total()
        )));
    }
    std::fs::create_dir_all(&options.out).map_err(io(&options.out))?;
    let csv = options.out.join(options.shard.file_name());
    let ident = identification(v, design.total(), options.shard);
    let head = header(v);
    let start = if csv.exists() {
        if !options.resume {
            return Err(SweepError::Mismatch(format!(
                "{} exists; pass --resume to continue that run, or move it away (nothing is overwritten)",
                csv.display()
            )));
        }
        resume_point(&csv, &ident, &head, &range)?
    } else {
        // One write, so a kill leaves a prefix of it, which a resume rewrites.
        let mut f = File::create(&csv).map_err(io(&csv))?;
        f.write_all(format!("{ident}\n{head}\n").as_bytes())
            .map_err(io(&csv))?;
        f.sync_all().map_err(io(&csv))?;
        range.start
    };
    let mut file = OpenOptions::new().append(true).open(&csv).map_err(io(&csv))?;
    progress.start(
        "variants",
        (range.end - range.start) as u64,
        (start - range.start) as u64,
    );
    let began = Instant::now();
    let mut last_sync = Instant::now();
    let batch = (rayon::current_num_threads() * 32).max(64);
    let mut at = start;
    while at < range.end {
        let end = (at + batch).min(range.end);
        let rows = evaluate_rows(v, plan, backend, &design, at..end);
        let mut text = String::with_capacity(rows.iter().map(|r| r.len() + 1).sum());
        for r in &rows {
            text.push_str(r);
            text.push('\n');
        }
        file.write_all(text.as_bytes()).map_err(io(&csv))?;
        if last_sync.elapsed() > Duration::from_secs(2) {
            file.sync_data().map_err(io(&csv))?;
            last_sync = Instant::now();
        }
        progress.advance((end - at) as u64);
        at = end;
    }
    file.sync_all().map_err(io(&csv))?;
    progress.finish();
    Ok(SweepRun {
        csv,
        variants: range.end - range.start,
        evaluated: range.end - start,
        elapsed: began.elapsed(),
    })
}

/// A parsed row of a sweep CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Variant index.
    pub index: usize,
    /// Variable values.
    pub values: Vec<f64>,
    /// Objective (NaN on error).
    pub objective: f64,
    /// Feasible.
    pub feasible: bool,
    /// Violation.
    pub violation: f64,
    /// The remaining numeric columns (constraints, cases).
    pub rest: Vec<f64>,
    /// Error message, if the evaluation failed.
    pub error: Option<String>,
}

/// Reads a complete sweep CSV of study `v`: identification line, header, rows. The header must
/// be this study's (so the variables are the study's, whatever their names — a variable may be
/// called `objective`); a last row without its newline is a run that was cut off.
pub fn read_csv(path: &Path, v: &VariationStudy) -> Result<(String, String, Vec<Row>, String), SweepError> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    let mut lines = text.lines();
    let ident = lines.next().unwrap_or("").to_string();
    let head = lines.next().unwrap_or("").to_string();
    if !ident.starts_with("# ridegen sweep:") || head.is_empty() {
        return Err(SweepError::Mismatch(format!(
            "{} is not a ridegen sweep file",
            path.display()
        )));
    }
    if head != header(v) {
        return Err(SweepError::Mismatch(format!(
            "{}: the column header differs from this study's",
            path.display()
        )));
    }
    if !text.ends_with('\n') {
        return Err(SweepError::Mismatch(format!(
            "{} is incomplete: its last row was cut off (a killed run); finish it with --resume",
            path.display()
        )));
    }
    let columns = head.split(',').count();
    let nvars = v.variables.len();
    let mut rows = Vec::new();
    for line in lines {
        let (fields, error) = match line.find(",\"") {
            Some(q) => (
                &line[..q],
                Some(line[q + 2..].trim_end_matches('"').replace("\"\"", "\"")),
            ),
            None => (line.strip_suffix(',').unwrap_or(line), None),
        };
        let f: Vec<&str> = fields.split(',').collect();
        let bad = || {
            SweepError::Mismatch(format!(
                "{}: malformed row '{}'",
                path.display(),
                line.chars().take(60).collect::<String>()
            ))
        };
        if f.len() + 1 != columns && error.is_none() {
            return Err(bad());
        }
        let num = |s: &str| {
            if s.is_empty() {
                f64::NAN
            } else {
                s.parse().unwrap_or(f64::NAN)
            }
        };
        let index = f[0].parse().map_err(|_| bad())?;
        rows.push(Row {
            index,
            values: f
                .get(1..1 + nvars)
                .ok_or_else(bad)?
                .iter()
                .map(|s| num(s))
                .collect(),
            objective: f.get(1 + nvars).map_or(f64::NAN, |s| num(s)),
            feasible: f.get(2 + nvars) == Some(&"true"),
            violation: f.get(3 + nvars).map_or(f64::NAN, |s| num(s)),
            rest: f
                .get(4 + nvars..)
                .map(|r| r.iter().map(|s| num(s)).collect())
                .unwrap_or_default(),
            error,
        });
    }
    Ok((ident, head, rows, text))
}

/// The best row: feasible first, then the smaller violation, then the smaller objective, then
/// the smaller index.
pub fn best(rows: &[Row]) -> Option<&Row> {
    rows.iter()
        .filter(|r| r.error.is_none() && r.objective.is_finite())
        .min_by(|a, b| {
            (a.violation, a.objective, a.index)
                .partial_cmp(&(b.violation, b.objective, b.index))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
}

/// Joins shard files into `out/sweep.csv`: they must be shards 1..N of one run, complete.
pub fn merge(v: &VariationStudy, shards: &[PathBuf], out: &Path) -> Result<PathBuf, SweepError> {
    let design = Variants::new(v)?;
    let total = design.total();
    let mut parts: Vec<(Shard, Vec<String>)> = Vec::new();
    let head = header(v);
    for path in shards {
        let (ident, h, rows, text) = read_csv(path, v)?;
        let shard_text = ident.rsplit("shard=").next().unwrap_or("");
        let shard = Shard::parse(shard_text)
            .map_err(|_| SweepError::Mismatch(format!("{}: no shard in '{ident}'", path.display())))?;
        if ident != identification(v, total, shard) {
            return Err(SweepError::Mismatch(format!(
                "{} is not a shard of this study's sweep:\n  found:    {ident}\n  expected: {}",
                path.display(),
                identification(v, total, shard)
            )));
        }
        if h != head {
            return Err(SweepError::Mismatch(format!(
                "{}: the column header differs from this study's",
                path.display()
            )));
        }
        let range = shard.range(total);
        let indices: Vec<usize> = rows.iter().map(|r| r.index).collect();
        if indices != range.clone().collect::<Vec<_>>() {
            return Err(SweepError::Mismatch(format!(
                "{} is incomplete: shard {}/{} has variants {}..{}, the file {} rows; finish it with --resume",
                path.display(),
                shard.index,
                shard.count,
                range.start,
                range.end,
                rows.len()
            )));
        }
        if parts.iter().any(|(s, _)| *s == shard) {
            return Err(SweepError::Mismatch(format!(
                "shard {}/{} is given twice",
                shard.index, shard.count
            )));
        }
        parts.push((shard, text.lines().skip(2).map(str::to_string).collect()));
    }
    let Some(count) = parts.first().map(|(s, _)| s.count) else {
        return Err(SweepError::Study("no shard files given".into()));
    };
    if parts.iter().any(|(s, _)| s.count != count) {
        return Err(SweepError::Mismatch(
            "the shards split the run differently (their N differ)".into(),
        ));
    }
    let missing: Vec<String> = (1..=count)
        .filter(|k| !parts.iter().any(|(s, _)| s.index == *k))
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Mismatch(format!(
            "missing shards: {}",
            missing.join(", ")
        )));
    }
    parts.sort_by_key(|(s, _)| s.index);
    let mut text = format!("{}\n{head}\n", identification(v, total, Shard::WHOLE));
    for (_, rows) in &parts {
        for r in rows {
            text.push_str(r);
            text.push('\n');
        }
    }
    std::fs::create_dir_all(out).map_err(io(out))?;
    let path = out.join(Shard::WHOLE.file_name());
    crate::output::write_atomic(&path, text.as_bytes()).map_err(io(&path))?;
    Ok(path)
}
