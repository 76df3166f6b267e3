//! Docs that cannot rot: every `ridegen` command shown in the README and in `docs/*.md` runs
//! here, and its shown output is checked, with [trycmd] reading the Markdown files.
//!
//! **The format** (trycmd's): a ```` ```console ```` block holds `$ ridegen …` lines, each
//! followed by the command's output (stdout and stderr merged, in order); a `? 1` (or
//! `? failed`) line after a command expects that exit status instead of success; an output that
//! ends with a newline, as every `ridegen` output does, ends with an empty line before the
//! closing fence (trycmd drops the block's last newline). In the expected
//! output `[..]` matches the rest of a line up to what follows it and a line `...` matches any
//! lines; the docs use them only for what changes from run to run — timings and rates
//! (`in 1.23 s`, `variants/s`), the thread count — and say so where they do. Every other
//! character is compared.
//!
//! **Files the docs write.** A model or study shown in a doc as ```` ```yaml file=NAME ```` is
//! written to `NAME` before the doc's commands run; ```` ```diff file=NAME from=BASE ```` writes
//! a changed copy of `BASE` (each run of `-` lines, found exactly once in `BASE`, replaced by the
//! `+` lines after it; ` ` context lines must be in `BASE` too). The commands of each doc run in
//! a folder of their own in a temporary directory (trycmd's `<doc>.in/` beside a copy of the
//! doc), laid out as the repository's root: a copy of `models/` and `studies/` plus the doc's
//! files; so nothing is written into the repository and nothing outside it is read. A doc's
//! commands run in order in that one folder (a later command sees an earlier one's results).
//!
//! **Commands that are not run** stay in plain ```` ```sh ```` blocks. A line of such a block
//! that calls `ridegen` must be listed in [`NOT_RUN`] with the reason; any other one fails the
//! test. Not run, apart from those: `cargo run --release` (the default job, a release build:
//! CI runs the README's test command instead, which runs `tests/study_snapshots.rs`), `cargo
//! test --workspace` (the suite itself), `cargo install` (writes into the user's cargo root;
//! checked by hand), `cargo build`/`cargo bench` and the long fuzz runs (minutes to hours; CI
//! runs the bounded one), `pip`/`maturin`/`python` (need a Python environment), `cargo run --
//! matrices … --symbolic` in `docs/paper-errata.md` (176 lines, pinned by
//! `tests/snapshots/tractor_semitrailer@symbolic.snap`), and shell scripts with variables (the
//! Slurm array, the CI review step).
//!
//! `TRYCMD=overwrite cargo test --test docs` writes the real outputs into the docs (then put
//! back the `[..]` of the volatile parts by hand, and review the diff).
//!
//! The test prints the number of commands it checked and fails if a doc that must have
//! commands has none (a silently skipped file, a block whose info string changed).
//!
//! [trycmd]: https://docs.rs/trycmd

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `ridegen` lines in plain (not executed) blocks, as `(file, line prefix, why not run)`.
const NOT_RUN: &[(&str, &str, &str)] = &[
    (
        "docs/fmi.md",
        "target/release/ridegen fmu",
        "a release build with the FMU library beside it; fmu/tests/check_fmu.py checks FMUs in CI",
    ),
    (
        "docs/reviewing-changes.md",
        "git config diff.ridegen.",
        "changes the user's git configuration",
    ),
    (
        "docs/reviewing-changes.md",
        "ridegen diff main:",
        "needs a git checkout with a `main` branch; tests/diff.rs runs revisions in a scratch repository",
    ),
    (
        "docs/reviewing-changes.md",
        "ridegen diff old.yaml new.yaml",
        "placeholders for the user's files, with shell redirection",
    ),
    (
        "docs/reviewing-changes.md",
        "ridegen diff \"$base:$model\"",
        "a CI script with shell variables",
    ),
    (
        "docs/reviewing-changes.md",
        "ridegen card \"$model\"",
        "a CI script with shell variables",
    ),
    (
        "docs/variation.md",
        "ridegen sweep studies/best_comfort.yaml --out shards",
        "a Slurm array job script (shell variables, 4096 variants)",
    ),
    (
        "docs/variation.md",
        "ridegen merge studies/best_comfort.yaml --out merged",
        "needs the 16 shards of the Slurm run and a shell glob",
    ),
];

/// Docs that must show executed commands (a file whose blocks silently stopped being read
/// fails here).
const MUST_HAVE_COMMANDS: &[&str] = &[
    "README.md",
    "docs/tutorial.md",
    "docs/study-format.md",
    "docs/model-format.md",
    "docs/variation.md",
    "docs/reviewing-changes.md",
];

/// The least number of commands checked over all docs.
const MIN_COMMANDS: usize = 19;

/// A fenced block of a Markdown file.
struct Block {
    /// The info string after the fence.
    info: String,
    /// The 1-based line of the opening fence.
    line: usize,
    /// The lines inside the fence.
    body: Vec<String>,
}

fn blocks(text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut open: Option<(String, Block)> = None;
    for (i, line) in text.lines().enumerate() {
        let ticks = line.len() - line.trim_start_matches('`').len();
        match &mut open {
            None if ticks >= 3 => {
                open = Some((
                    "`".repeat(ticks),
                    Block {
                        info: line[ticks..].trim().to_string(),
                        line: i + 1,
                        body: Vec::new(),
                    },
                ));
            }
            None => {}
            Some((fence, _))
                if line.starts_with(fence.as_str()) && line.trim_start_matches('`').trim().is_empty() =>
            {
                out.push(open.take().expect("open").1);
            }
            Some((_, block)) => block.body.push(line.to_string()),
        }
    }
    assert!(open.is_none(), "a fenced block is not closed");
    out
}

/// The value of `key=` in an info string.
fn attribute<'a>(info: &'a str, key: &str) -> Option<&'a str> {
    info.split_whitespace()
        .skip(1)
        .find_map(|w| w.strip_prefix(key)?.strip_prefix('='))
}

/// Whether trycmd reads the block (its parser: no info string, or `console`/`trycmd` without
/// `ignore`).
fn executed(info: &str) -> bool {
    let mut parts = info.split(',');
    let lang = parts.next().unwrap_or("").trim();
    info.is_empty() || ((lang == "console" || lang == "trycmd") && !parts.any(|p| p.trim() == "ignore"))
}

/// `BASE` with the diff block's changes applied.
fn apply_diff(base: &str, diff: &[String], place: &str) -> String {
    let mut lines: Vec<String> = base.lines().map(str::to_string).collect();
    let mut i = 0;
    while i < diff.len() {
        let line = &diff[i];
        if let Some(context) = line.strip_prefix(' ') {
            assert!(
                lines.iter().any(|l| l == context),
                "{place}: context line not in the base file: {context:?}"
            );
            i += 1;
            continue;
        }
        assert!(
            line.starts_with('-'),
            "{place}: expected a `-`, `+` or ` ` line, got {line:?}"
        );
        let removed: Vec<&str> = diff[i..]
            .iter()
            .take_while(|l| l.starts_with('-'))
            .map(|l| &l[1..])
            .collect();
        i += removed.len();
        let added: Vec<String> = diff[i..]
            .iter()
            .take_while(|l| l.starts_with('+'))
            .map(|l| l[1..].to_string())
            .collect();
        i += added.len();
        let at: Vec<usize> = (0..lines.len())
            .filter(|&k| {
                lines
                    .get(k..k + removed.len())
                    .is_some_and(|w| w.iter().zip(&removed).all(|(a, b)| a == b))
            })
            .collect();
        assert_eq!(
            at.len(),
            1,
            "{place}: the removed lines {removed:?} are not in the base file exactly once"
        );
        lines.splice(at[0]..at[0] + removed.len(), added);
    }
    let mut text = lines.join("\n");
    text.push('\n');
    text
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("create the sandbox folder");
    for entry in std::fs::read_dir(from).expect("read a repository folder") {
        let entry = entry.expect("a folder entry");
        let target = to.join(entry.file_name());
        if entry.file_type().expect("a file type").is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).expect("copy a repository file");
        }
    }
}

/// The docs: the README and every `docs/*.md`, as paths relative to the repository.
fn doc_files(root: &Path) -> Vec<String> {
    let mut files = vec!["README.md".to_string()];
    let mut docs: Vec<String> = std::fs::read_dir(root.join("docs"))
        .expect("docs/")
        .map(|e| {
            e.expect("a docs/ entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

#[test]
fn every_command_in_the_docs_runs_with_its_shown_output() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sandbox = tempfile::tempdir().expect("a temporary directory");
    let cases = trycmd::TestCases::new();
    cases.register_bin("ridegen", PathBuf::from(env!("CARGO_BIN_EXE_ridegen")));
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut unlisted = Vec::new();
    let mut copies: Vec<(PathBuf, PathBuf)> = Vec::new();
    for doc in doc_files(root) {
        let text = std::fs::read_to_string(root.join(&doc)).expect("read a doc");
        let blocks = blocks(&text);
        let mut commands = 0;
        for b in &blocks {
            if executed(&b.info) {
                commands += b.body.iter().filter(|l| l.starts_with("$ ")).count();
                for l in b.body.iter().filter(|l| l.starts_with("$ ")) {
                    assert!(
                        l.starts_with("$ ridegen "),
                        "{doc}:{}: an executed block runs `ridegen` only, got {l:?}",
                        b.line
                    );
                }
            } else {
                for l in &b.body {
                    let command = l.trim_start().trim_start_matches("$ ");
                    let calls = command.starts_with("ridegen ")
                        || command.starts_with("target/release/ridegen ")
                        || command.starts_with("git config diff.ridegen");
                    let listed = NOT_RUN
                        .iter()
                        .any(|(file, prefix, _)| *file == doc && command.starts_with(prefix));
                    if calls && !b.info.starts_with("yaml") && !listed {
                        unlisted.push(format!("{doc}:{}: {command}", b.line));
                    }
                }
            }
        }
        counts.insert(doc.clone(), commands);
        if commands == 0 {
            continue;
        }
        // The doc's folder: the repository's models and studies, and the files the doc writes.
        let stem = Path::new(&doc)
            .file_stem()
            .expect("a file name")
            .to_string_lossy()
            .into_owned();
        let dir = sandbox.path().join(&stem);
        let work = dir.join(format!("{stem}.in"));
        copy_dir(&root.join("models"), &work.join("models"));
        copy_dir(&root.join("studies"), &work.join("studies"));
        for b in &blocks {
            let Some(name) = attribute(&b.info, "file") else {
                continue;
            };
            assert!(
                !name.contains("..") && !name.starts_with('/'),
                "{doc}:{}: file={name} must stay in the doc's folder",
                b.line
            );
            let place = format!("{doc}:{}", b.line);
            let content = match attribute(&b.info, "from") {
                Some(base) => {
                    let base = std::fs::read_to_string(work.join(base)).unwrap_or_else(|e| {
                        panic!("{place}: from={base}: {e} (write it in an earlier block)")
                    });
                    apply_diff(&base, &b.body, &place)
                }
                None => b.body.join("\n") + "\n",
            };
            let target = work.join(name);
            std::fs::create_dir_all(target.parent().expect("a parent")).expect("create a folder");
            std::fs::write(target, content).expect("write a doc's file");
        }
        let copy = dir.join(format!("{stem}.md"));
        std::fs::write(&copy, &text).expect("copy the doc");
        println!("{doc}: {commands} command(s), run in {}", work.display());
        cases.case(&copy);
        copies.push((copy, root.join(&doc)));
    }
    assert!(
        unlisted.is_empty(),
        "`ridegen` in blocks that are not executed (make them ```console blocks with the output, or list them in NOT_RUN with the reason):\n{}",
        unlisted.join("\n")
    );
    for doc in MUST_HAVE_COMMANDS {
        assert!(
            counts.get(*doc).is_some_and(|&n| n > 0),
            "{doc} shows no executed `ridegen` command: {counts:?}"
        );
    }
    let total: usize = counts.values().sum();
    println!(
        "docs: {total} ridegen commands checked in {} files",
        counts.values().filter(|&&n| n > 0).count()
    );
    assert!(
        total >= MIN_COMMANDS,
        "only {total} commands checked, fewer than {MIN_COMMANDS}: {counts:?}"
    );
    cases.run();
    // `TRYCMD=overwrite cargo test --test docs` rewrites the shown outputs with the real ones
    // (trycmd's own workflow), in the copies: bring them back to the docs, on request only.
    if std::env::var("TRYCMD").is_ok_and(|v| v == "overwrite") {
        for (copy, doc) in &copies {
            std::fs::copy(copy, doc).expect("write the updated doc back");
        }
    }
}
