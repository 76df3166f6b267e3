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
//! <road>/<load>/<speed>… (the objective's quantity per case), error`. Lines are written and
//! read by the `csv` crate (fields quoted where needed; an error message's newlines become
//! spaces, so every row is one line). Floats are written in Rust's shortest round-trip form,
//! so a resumed or merged file is byte-identical to an uninterrupted one. Rows are appended a batch at a time and flushed; after a kill, the
//! last line may be partial: `--resume` checks the identification line, drops a partial last
//! row and continues with the next index. The summary (`sweep.json`) is written atomically
//! at the end, from the rows in the file.

use rayon::prelude::*;
use std::fs::OpenOptions;
use std::io::{Seek, SeekFrom, Write};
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

/// One CSV line (with its newline) through the `csv` crate: fields quoted where they need it.
/// A field never spans lines (newlines in error messages become spaces), so a row is one line
/// and a resume can cut the file at a line boundary.
fn csv_line<S: AsRef<str>>(fields: &[S]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let one_line = fields.iter().map(|f| f.as_ref().replace(['\r', '\n'], " "));
    // Writing to a Vec cannot fail; the fields are valid UTF-8, so the bytes are too.
    let _ = w.write_record(one_line);
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

/// The column names.
fn columns(v: &VariationStudy) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    h.extend(v.variables.iter().map(|x| x.name.clone()));
    h.extend(["objective", "feasible", "violation"].map(String::from));
    for c in &v.constraints {
        h.push(format!("{}_max", c.name));
        if c.min.is_some() {
            h.push(format!("{}_min", c.name));
        }
    }
    h.extend((0..v.objective.cases.len()).map(|i| v.objective.case_label(&v.study, i)));
    h.push("error".into());
    h
}

/// The column header line (without its newline).
pub fn header(v: &VariationStudy) -> String {
    let mut h = csv_line(&columns(v));
    h.pop();
    h
}

/// One row (without its newline). Floats in Rust's shortest round-trip form; a failed
/// evaluation leaves the numeric columns empty and gives its message in `error`.
pub fn row(
    v: &VariationStudy,
    index: usize,
    values: &[f64],
    result: &Result<Evaluation, EvalError>,
) -> String {
    let mut r = vec![index.to_string()];
    r.extend(values.iter().map(f64::to_string));
    match result {
        Ok(e) => {
            r.push(e.objective.to_string());
            r.push(e.feasible().to_string());
            r.push(e.violation.to_string());
            for (c, (hi, lo)) in v.constraints.iter().zip(&e.constraint_values) {
                r.push(hi.to_string());
                if c.min.is_some() {
                    r.push(lo.to_string());
                }
            }
            r.extend(e.case_values.iter().map(f64::to_string));
            r.push(String::new());
        }
        Err(err) => {
            r.extend(["", "false", ""].map(String::from));
            for c in &v.constraints {
                r.push(String::new());
                if c.min.is_some() {
                    r.push(String::new());
                }
            }
            r.extend(v.objective.cases.iter().map(|_| String::new()));
            r.push(err.0.clone());
        }
    }
    let mut line = csv_line(&r);
    line.pop();
    line
}

/// Options of a sweep run.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Continue an interrupted run.
    pub resume: bool,
    /// Replace the shard file of an earlier sweep (one whose first line is a sweep's
    /// identification: ridegen wrote it) instead of refusing; not with `resume`.
    pub overwrite: bool,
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
    /// The shard's lock, held while this value lives (so the summary written after the run is
    /// this run's too).
    pub lock: std::sync::Arc<crate::output::Lock>,
}

/// The largest sweep file read (a resumed shard, a shard to merge): 4 GiB, some ten million
/// variants of a study with a few cases.
pub const MAX_SWEEP_BYTES: u64 = 4 * 1024 * 1024 * 1024;

/// A sweep file's text through the one input policy (a regular file, at most
/// [`MAX_SWEEP_BYTES`], UTF-8): a FIFO is refused at once, never opened.
fn read_sweep_file(path: &Path) -> Result<String, SweepError> {
    ridegen_model_spec::source::read_text(path, MAX_SWEEP_BYTES).map_err(|e| match e.pos {
        // Only the encoding error does not name the file.
        Some((line, column)) => SweepError::Mismatch(format!("{}:{line}:{column}: {e}", path.display())),
        None => SweepError::Mismatch(e.to_string()),
    })
}

/// Reads the rows already in `path` for a resume: checks the identification and header lines,
/// truncates a partial last row, and returns the next index to evaluate.
fn resume_point(
    path: &Path,
    ident: &str,
    head: &str,
    range: &std::ops::Range<usize>,
) -> Result<usize, SweepError> {
    crate::output::check_target(path).map_err(io(path))?;
    let text = read_sweep_file(path)?;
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

/// Removes an earlier sweep's shard file for `--overwrite` — only one whose first line is a
/// sweep's identification (see [`identification`]), so a file ridegen did not write is never
/// deleted.
fn replace_sweep_file(csv: &Path) -> Result<(), SweepError> {
    use std::io::{BufRead, Read};
    let f = std::fs::File::open(csv).map_err(io(csv))?;
    let mut first = String::new();
    std::io::BufReader::new(f)
        .take(4096)
        .read_line(&mut first)
        .map_err(io(csv))?;
    if !first.starts_with("# ridegen sweep: study=") {
        return Err(SweepError::Mismatch(format!(
            "{} is not a sweep file ridegen wrote (its first line is not a sweep's \
             identification); --overwrite replaces only those — move it away",
            csv.display()
        )));
    }
    std::fs::remove_file(csv).map_err(io(csv))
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
    // One run per shard file at a time: a second one (a re-submitted batch job) refuses here,
    // before it reads or writes anything.
    let lock = crate::output::lock(
        &options.out,
        &options.shard.file_name(),
        &csv.display().to_string(),
    )
    .map_err(|e| SweepError::Mismatch(e.to_string()))?;
    let ident = identification(v, design.total(), options.shard);
    let head = header(v);
    crate::output::check_target(&csv).map_err(io(&csv))?;
    if options.overwrite && std::fs::symlink_metadata(&csv).is_ok() {
        replace_sweep_file(&csv)?;
    }
    let start = if std::fs::symlink_metadata(&csv).is_ok() {
        if !options.resume {
            return Err(SweepError::Mismatch(format!(
                "{} exists; pass --resume to continue that run, --overwrite to replace it (after \
                 editing the study), or move it away (nothing is overwritten)",
                csv.display()
            )));
        }
        resume_point(&csv, &ident, &head, &range)?
    } else {
        // One write, so a kill leaves a prefix of it, which a resume rewrites.
        let mut f = crate::output::create_new(&csv).map_err(io(&csv))?;
        f.write_all(format!("{ident}\n{head}\n").as_bytes())
            .map_err(io(&csv))?;
        f.sync_all().map_err(io(&csv))?;
        range.start
    };
    let mut file = crate::output::open_append(&csv).map_err(io(&csv))?;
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
        lock: std::sync::Arc::new(lock),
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
    let text = read_sweep_file(path)?;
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
    let columns = columns(v).len();
    let nvars = v.variables.len();
    let body = text.splitn(3, '\n').nth(2).unwrap_or("");
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(body.as_bytes());
    let mut rows = Vec::new();
    for record in reader.records() {
        let bad = |what: &str| {
            SweepError::Mismatch(format!(
                "{}: malformed row{} ({what})",
                path.display(),
                rows.last()
                    .map_or(String::new(), |r: &Row| format!(" after variant {}", r.index))
            ))
        };
        let f = record.map_err(|e| bad(&e.to_string()))?;
        if f.len() != columns {
            return Err(bad(&format!("{} fields, the header has {columns}", f.len())));
        }
        let num = |i: usize| match &f[i] {
            "" => f64::NAN,
            s => s.parse().unwrap_or(f64::NAN),
        };
        let index = f[0].parse().map_err(|_| bad(&format!("index '{}'", &f[0])))?;
        let error = &f[columns - 1];
        rows.push(Row {
            index,
            values: (1..1 + nvars).map(num).collect(),
            objective: num(1 + nvars),
            feasible: &f[2 + nvars] == "true",
            violation: num(3 + nvars),
            rest: (4 + nvars..columns - 1).map(num).collect(),
            error: (!error.is_empty()).then(|| error.to_string()),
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

/// Which limit of a constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// `max`: the largest value over the cases and outputs must not exceed it.
    Max,
    /// `min`: the smallest value must not fall below it.
    Min,
}

/// How close the variants of a sweep came to one limit of one constraint: what a report needs
/// to say why a run is infeasible.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintReach {
    /// Index into the study's constraints.
    pub constraint: usize,
    /// Which limit.
    pub bound: Bound,
    /// The limit (SI or dimensionless).
    pub limit: f64,
    /// Evaluated variants (rows without an error).
    pub evaluated: usize,
    /// Of those, the variants that satisfy this limit.
    pub met: usize,
    /// The best value any variant achieved (smallest against a `max`, largest against a
    /// `min`) and that variant's index; `None` when no variant has a finite value.
    pub best: Option<(f64, usize)>,
}

/// Every limit of every constraint, over the rows of a sweep, in the study's order (`max`
/// before `min`). A limit is met by the evaluation's rule ([`super::engine::excess`]).
pub fn constraint_reach(v: &VariationStudy, rows: &[Row]) -> Vec<ConstraintReach> {
    let ok: Vec<&Row> = rows.iter().filter(|r| r.error.is_none()).collect();
    let mut out = Vec::new();
    let mut column = 0;
    for (ci, c) in v.constraints.iter().enumerate() {
        let limits = [(Bound::Max, c.max, column), (Bound::Min, c.min, column + 1)];
        column += 1 + usize::from(c.min.is_some());
        for (bound, limit, col) in limits {
            let Some(limit) = limit else { continue };
            let mut met = 0;
            let mut best: Option<(f64, usize)> = None;
            for r in &ok {
                let Some(&x) = r.rest.get(col) else { continue };
                if !x.is_finite() {
                    continue;
                }
                let inside = match bound {
                    Bound::Max => super::engine::excess(Some(limit), None, x, x),
                    Bound::Min => super::engine::excess(None, Some(limit), x, x),
                }
                .is_some_and(|(over, under)| over + under <= 0.0);
                met += usize::from(inside);
                let better = best.is_none_or(|(b, _)| match bound {
                    Bound::Max => x < b,
                    Bound::Min => x > b,
                });
                if better {
                    best = Some((x, r.index));
                }
            }
            out.push(ConstraintReach {
                constraint: ci,
                bound,
                limit,
                evaluated: ok.len(),
                met,
                best,
            });
        }
    }
    out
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
    // The same lock a whole sweep into `out` takes: a merge and a sweep never write one file.
    let _lock = crate::output::lock(out, &Shard::WHOLE.file_name(), &path.display().to_string())
        .map_err(|e| SweepError::Mismatch(e.to_string()))?;
    if std::fs::symlink_metadata(&path).is_ok() {
        return Err(SweepError::Mismatch(format!(
            "{} exists; merge writes a new file and overwrites nothing — move it away or choose another --out",
            path.display()
        )));
    }
    crate::output::write_atomic(&path, text.as_bytes()).map_err(io(&path))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variation::spec::load_variation_str;

    fn study() -> VariationStudy {
        let text = r#"
study: csv_round_trip
model: ../models/quarter_car.yaml
outputs:
  body_vertical: {weighting: Wk}
grid: {points: 20}
speeds_kmh: [60]
roads:
  paved: {road: "gd0=1.61e-4,w=2"}
loads:
  nominal: {set: {}}
variables:
  objective: {set: [k_s], range: [10 N/mm, 30 N/mm]}
sampling: {method: grid, levels: 2}
objective: {output: body_vertical, quantity: weighted_rms}
"#;
        load_variation_str(text, Path::new("../studies/csv_round_trip.yaml")).expect("the study loads")
    }

    /// Rows written by `row` read back by `read_csv` field for field, through the csv
    /// crate's quoting: an error message with a comma, a quote and a newline, a variable named
    /// like a fixed column, floats at the limits of their shortest form.
    #[test]
    fn rows_round_trip_through_the_csv_file() {
        let v = study();
        let dir = tempfile::tempdir().expect("a temporary folder");
        let path = dir.path().join("sweep.csv");
        let ok = Evaluation {
            objective: 0.123_456_789_012_345_67,
            violation: 0.0,
            constraint_values: vec![],
            case_values: vec![0.123_456_789_012_345_67],
        };
        let message = "cannot evaluate k_s, \"the stiffness\":\nnot finite";
        let rows = [
            row(&v, 0, &[1.0e-300], &Ok(ok.clone())),
            row(&v, 1, &[2.5e300], &Err(EvalError(message.into()))),
        ];
        assert!(rows.iter().all(|r| !r.contains('\n')), "{rows:?}");
        let text = format!(
            "{}\n{}\n{}\n{}\n",
            identification(&v, 2, Shard::WHOLE),
            header(&v),
            rows[0],
            rows[1]
        );
        std::fs::write(&path, text).expect("written");
        let (_, head, read, _) = read_csv(&path, &v).expect("read back");
        assert!(head.starts_with("index,objective,objective,"), "{head}");
        assert_eq!(read.len(), 2);
        assert_eq!(read[0].index, 0);
        assert_eq!(read[0].values, vec![1.0e-300]);
        assert_eq!(read[0].objective, ok.objective);
        assert!(read[0].feasible && read[0].error.is_none());
        assert_eq!(read[0].rest, ok.case_values);
        assert_eq!(read[1].values, vec![2.5e300]);
        assert!(read[1].objective.is_nan() && !read[1].feasible);
        assert_eq!(
            read[1].error.as_deref(),
            Some(message.replace('\n', " ").as_str())
        );
    }
}
