//! Structure-aware fuzzing of the `ridegen` binary.
//!
//! Each case belongs to one [`Class`] of input — a bundled model (`models/*.yaml`, every one:
//! pitch-plane, 3-D and nonlinear), a study (`studies/*.yaml`, with their `time_domain:`), a
//! measured two-track profile, a road-input CSV, a model `diff`ed against a git revision, an
//! FMU export — applies one to three mutations that keep most of the structure (a number
//! replaced by a value at the f64 limits, a unit swapped or garbled, a line duplicated or
//! deleted, a key renamed, non-UTF-8 bytes, deep nesting, a second document, truncation, a flag
//! value at the limits, a hostile git revision, an output path onto an input, a link or a
//! folder), runs one cheap command of the binary on it under a timeout and a memory cap, and
//! classifies the outcome ([`Outcome`]), including whether it changed a file it must not
//! have. Everything is drawn from one seeded generator ([`Rng`]), so a seed and a case number
//! reproduce a case exactly.

use std::fmt;

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny, well-mixed, seeded generator; the same
/// sequence on every platform, which is all a reproducible fuzzer needs.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator for `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// One of `items`.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 > 1.0 - p
    }
}

/// Numbers at and near the limits of f64, and other hostile number texts.
pub const EXTREME_NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "4e-324",
    "-4e-324",
    "2.2e-308",
    "0",
    "-0",
    "0.0",
    "-0.0",
    ".nan",
    "nan",
    "NaN",
    ".inf",
    "-.inf",
    "inf",
    "1e309",
    "-1e309",
    "1e99999",
    "1e-99999",
    "1e300",
    "1e-300",
    "-1",
    "1e9",
    "1e-9",
    "9007199254740993",
    "0x10",
    "1_000",
    "18446744073709551616",
    "-9223372036854775809",
    "1e",
    "1.2.3",
    "+-1",
];

/// Units a unit may be swapped for: valid ones of other dimensions, and garbled ones.
pub const UNITS: &[&str] = &[
    "kg", "m", "mm", "km", "N/m", "kN/m", "N/mm", "N*s/m", "kN*s/m", "kg*m^2", "t*m^2", "rad", "deg", "s",
    "Hz", "m/s^2", "N", "1", "", "furlong", "kg^999", "m^-999", "N/m^2^3", "kN/", "/m", "**", "m^(1/2)",
    "µm", "kg m", "N·s/m", "°", "1e308 kg", "m/0", "g", "t",
];

/// Replacement keys: keys of the bundled files (so the schema sees a plausible but misplaced
/// key) and garbled ones.
pub const KEYS: &[&str] = &[
    "value",
    "unit",
    "bodies",
    "axles",
    "springs",
    "dampers",
    "parameters",
    "outputs",
    "mass",
    "inertia",
    "coordinates",
    "model",
    "study",
    "roads",
    "speeds_kmh",
    "loads",
    "band",
    "grid",
    "points",
    "weighting",
    "set",
    "note",
    "kind",
    "from",
    "to",
    "position",
    "self",
    "_",
    "crate",
    "Self",
    "é",
    "a b",
    "<<",
    "?",
    "1",
    "true",
    "null",
    "~",
    "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx",
];

/// Byte sequences that are not UTF-8 (or are, but hostile: a BOM, NUL, a UTF-16 unit).
pub const BAD_BYTES: &[&[u8]] = &[
    b"\xff",
    b"\xfe\xff",
    b"\xc3\x28",
    b"\xed\xa0\x80",
    b"\xf4\x90\x80\x80",
    b"\x80",
    b"\x00",
    b"\xef\xbb\xbf",
    b"\xff\xfe\x00a",
];

/// Scalars YAML 1.1 reads as booleans or nulls, where text or a number is expected.
pub const YAML_ODDITIES: &[&str] = &[
    "no",
    "yes",
    "off",
    "on",
    "~",
    "null",
    "true",
    "[]",
    "{}",
    "*undefined",
    "&a x",
    "!!binary aGk=",
    "!!float 1",
    "|",
    ">",
    "\"\\xff\"",
    "'",
    "\"",
    "@",
    "`",
    "%",
];

/// One mutation applied to a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Mutation {
    /// The `index`-th number replaced by `by`.
    Number { index: usize, by: String },
    /// The `index`-th unit replaced by `by`.
    Unit { index: usize, by: String },
    /// Line `line` duplicated.
    DuplicateLine { line: usize },
    /// Line `line` deleted.
    DeleteLine { line: usize },
    /// The key on line `line` renamed to `to`.
    RenameKey { line: usize, to: String },
    /// Bytes inserted at `at`.
    Bytes { at: usize, bytes: Vec<u8> },
    /// A value nested `depth` levels deep added after line `line`.
    Nest { line: usize, depth: usize, flow: bool },
    /// A second document appended.
    SecondDocument,
    /// The file cut at `at` bytes.
    Truncate { at: usize },
    /// The value on line `line` replaced by `by`.
    Value { line: usize, by: String },
    /// Line `line` repeated `times` times (size limits).
    Repeat { line: usize, times: usize },
}

impl fmt::Display for Mutation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Mutation::Number { index, by } => write!(f, "number #{index} -> {by}"),
            Mutation::Unit { index, by } => write!(f, "unit #{index} -> '{by}'"),
            Mutation::DuplicateLine { line } => write!(f, "duplicate line {}", line + 1),
            Mutation::DeleteLine { line } => write!(f, "delete line {}", line + 1),
            Mutation::RenameKey { line, to } => write!(f, "rename key on line {} -> '{to}'", line + 1),
            Mutation::Bytes { at, bytes } => write!(f, "insert bytes {bytes:02x?} at {at}"),
            Mutation::Nest { line, depth, flow } => {
                write!(
                    f,
                    "nest {depth} deep ({}) after line {}",
                    if *flow { "flow" } else { "block" },
                    line + 1
                )
            }
            Mutation::SecondDocument => f.write_str("second document"),
            Mutation::Truncate { at } => write!(f, "truncate at byte {at}"),
            Mutation::Value { line, by } => write!(f, "value on line {} -> {by}", line + 1),
            Mutation::Repeat { line, times } => write!(f, "repeat line {} x{times}", line + 1),
        }
    }
}

/// Byte ranges of the number tokens in `text` (digits with an optional sign, point and
/// exponent, not inside a word).
pub fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    while i < text.len() {
        let c = text[i];
        let starts = c.is_ascii_digit() || (c == b'-' && text.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts && (i == 0 || !word(text[i - 1]) && text[i - 1] != b'.') {
            let s = i;
            i += 1;
            while i < text.len() && (text[i].is_ascii_digit() || text[i] == b'.') {
                i += 1;
            }
            if i < text.len() && (text[i] == b'e' || text[i] == b'E') {
                let mut j = i + 1;
                if j < text.len() && (text[j] == b'-' || text[j] == b'+') {
                    j += 1;
                }
                if j < text.len() && text[j].is_ascii_digit() {
                    i = j;
                    while i < text.len() && text[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            if i >= text.len() || !word(text[i]) || text[i] == b' ' {
                out.push((s, i));
            }
        } else {
            i += 1;
        }
    }
    out
}

/// Byte ranges of unit texts: what follows a number and a space up to the end of the flow
/// value (`150 kN/m`), and the value of a `unit:` key.
pub fn units(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let stop = |c: u8| matches!(c, b',' | b']' | b'}' | b'\n' | b'#' | b'"' | b'\'');
    for (_, e) in numbers(text) {
        if text.get(e) == Some(&b' ') && text.get(e + 1).is_some_and(|c| c.is_ascii_alphabetic()) {
            let s = e + 1;
            let mut j = s;
            while j < text.len() && !stop(text[j]) && text[j] != b' ' {
                j += 1;
            }
            out.push((s, j));
        }
    }
    let key = b"unit:";
    let mut i = 0;
    while i + key.len() <= text.len() {
        if &text[i..i + key.len()] == key {
            let mut s = i + key.len();
            while s < text.len() && text[s] == b' ' {
                s += 1;
            }
            let mut j = s;
            while j < text.len() && !stop(text[j]) {
                j += 1;
            }
            out.push((s, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out.sort_unstable();
    out
}

/// Line start offsets of `text` (each line includes its newline).
fn lines(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut s = 0;
    for (i, &c) in text.iter().enumerate() {
        if c == b'\n' {
            out.push((s, i + 1));
            s = i + 1;
        }
    }
    if s < text.len() {
        out.push((s, text.len()));
    }
    out
}

/// Draws a mutation that applies to `text`.
pub fn draw(rng: &mut Rng, text: &[u8]) -> Mutation {
    let ls = lines(text);
    let line = if ls.is_empty() { 0 } else { rng.below(ls.len()) };
    loop {
        match rng.below(14) {
            0..=3 => {
                let n = numbers(text);
                if n.is_empty() {
                    continue;
                }
                return Mutation::Number {
                    index: rng.below(n.len()),
                    by: (*rng.pick(EXTREME_NUMBERS)).to_string(),
                };
            }
            4 | 5 => {
                let u = units(text);
                if u.is_empty() {
                    continue;
                }
                return Mutation::Unit {
                    index: rng.below(u.len()),
                    by: (*rng.pick(UNITS)).to_string(),
                };
            }
            6 => return Mutation::DuplicateLine { line },
            7 => return Mutation::DeleteLine { line },
            8 => {
                return Mutation::RenameKey {
                    line,
                    to: (*rng.pick(KEYS)).to_string(),
                };
            }
            9 => {
                return Mutation::Bytes {
                    at: rng.below(text.len().max(1)),
                    bytes: rng.pick(BAD_BYTES).to_vec(),
                };
            }
            10 => {
                let depth = *rng.pick(&[8, 64, 200, 1000, 5000, 100_000]);
                return Mutation::Nest {
                    line,
                    depth,
                    flow: rng.chance(0.5),
                };
            }
            11 => {
                if rng.chance(0.3) {
                    return Mutation::SecondDocument;
                }
                let times = *rng.pick(&[2, 100, 10_000, 300_000]);
                return Mutation::Repeat { line, times };
            }
            12 => {
                return Mutation::Truncate {
                    at: rng.below(text.len().max(1)),
                };
            }
            _ => {
                return Mutation::Value {
                    line,
                    by: (*rng.pick(YAML_ODDITIES)).to_string(),
                };
            }
        }
    }
}

/// Applies `m` to `text`.
pub fn apply(m: &Mutation, text: &[u8]) -> Vec<u8> {
    let ls = lines(text);
    let line_of = |l: usize| ls.get(l).copied().unwrap_or((text.len(), text.len()));
    let splice = |(s, e): (usize, usize), by: &[u8]| {
        let mut out = text[..s].to_vec();
        out.extend_from_slice(by);
        out.extend_from_slice(&text[e..]);
        out
    };
    match m {
        Mutation::Number { index, by } => match numbers(text).get(*index) {
            Some(&r) => splice(r, by.as_bytes()),
            None => text.to_vec(),
        },
        Mutation::Unit { index, by } => match units(text).get(*index) {
            Some(&r) => splice(r, by.as_bytes()),
            None => text.to_vec(),
        },
        Mutation::DuplicateLine { line } => {
            let (s, e) = line_of(*line);
            let mut copy = text[s..e].to_vec();
            if !copy.ends_with(b"\n") {
                copy.push(b'\n');
            }
            splice((s, s), &copy)
        }
        Mutation::DeleteLine { line } => splice(line_of(*line), b""),
        Mutation::RenameKey { line, to } => {
            let (s, e) = line_of(*line);
            let l = &text[s..e];
            let indent = l.iter().take_while(|c| **c == b' ' || **c == b'-').count();
            match l.iter().position(|c| *c == b':') {
                Some(colon) if colon > indent => splice((s + indent, s + colon), to.as_bytes()),
                _ => text.to_vec(),
            }
        }
        Mutation::Bytes { at, bytes } => splice(((*at).min(text.len()), (*at).min(text.len())), bytes),
        Mutation::Nest { line, depth, flow } => {
            let (_, e) = line_of(*line);
            let mut v = Vec::new();
            if !text[..e].ends_with(b"\n") && e > 0 {
                v.push(b'\n');
            }
            if *flow {
                v.extend_from_slice(b"nested: ");
                v.extend(std::iter::repeat_n(b'[', *depth));
                v.extend_from_slice(b"1");
                v.extend(std::iter::repeat_n(b']', *depth));
                v.push(b'\n');
            } else {
                for d in 0..(*depth).min(2000) {
                    v.extend(std::iter::repeat_n(b' ', d));
                    v.extend_from_slice(b"n:\n");
                }
            }
            splice((e, e), &v)
        }
        Mutation::SecondDocument => {
            let mut out = text.to_vec();
            out.extend_from_slice(b"\n---\n");
            out.extend_from_slice(text);
            out
        }
        Mutation::Truncate { at } => text[..(*at).min(text.len())].to_vec(),
        Mutation::Value { line, by: value } => {
            let (s, e) = line_of(*line);
            let l = &text[s..e];
            match l.iter().position(|c| *c == b':') {
                Some(colon) => {
                    let end = l.iter().rposition(|c| *c != b'\n').map_or(l.len(), |p| p + 1);
                    if end > colon + 1 {
                        let mut by = b" ".to_vec();
                        by.extend_from_slice(value.as_bytes());
                        splice((s + colon + 1, s + end), &by)
                    } else {
                        text.to_vec()
                    }
                }
                None => text.to_vec(),
            }
        }
        Mutation::Repeat { line, times } => {
            let (s, e) = line_of(*line);
            let mut copy = text[s..e].to_vec();
            if !copy.ends_with(b"\n") {
                copy.push(b'\n');
            }
            let block: Vec<u8> = copy.repeat(*times);
            splice((s, s), &block)
        }
    }
}

/// What a case feeds the binary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Class {
    /// A mutated model through `check`, `modes`, `static`, `card`, `diff`, `response`,
    /// `simulate`.
    Model,
    /// A mutated study through `study`, `sweep`, `optimize`, `sensitivity`.
    Study,
    /// A mutated two-track profile CSV through `simulate --road-profile` (3-D models).
    Profile,
    /// A mutated road-input CSV through `simulate --road-input`.
    RoadInput,
    /// `diff` of a mutated model against its committed version, by (sometimes hostile) git
    /// revisions.
    Diff,
    /// `fmu` export of a mutated model, with (sometimes hostile) `--out` and `--binary` paths.
    Fmu,
}

impl Class {
    /// Every class, in report order.
    pub const ALL: [Class; 6] = [
        Class::Model,
        Class::Study,
        Class::Profile,
        Class::RoadInput,
        Class::Diff,
        Class::Fmu,
    ];

    /// The name used on the command line and in the summary.
    pub fn name(self) -> &'static str {
        match self {
            Class::Model => "model",
            Class::Study => "study",
            Class::Profile => "profile",
            Class::RoadInput => "road-input",
            Class::Diff => "diff",
            Class::Fmu => "fmu",
        }
    }

    /// The class called `name`.
    pub fn parse(name: &str) -> Option<Class> {
        Class::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// Git revisions a hostile or careless user might give `diff` (besides the good ones): options
/// in disguise, paths out of the repository, revisions that do not exist, shell syntax.
pub const HOSTILE_REVISIONS: &[&str] = &[
    "--output=victim:x",
    "-p",
    "HEAD~99:model.yaml",
    "HEAD:../model.yaml",
    "HEAD:/etc/passwd",
    "HEAD:missing.yaml",
    ":model.yaml",
    "HEAD^{tree}",
    "$(touch victim):model.yaml",
    "HEAD:",
    "nope:model.yaml",
    "HEAD:model.yaml\n",
];

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Outcome {
    /// Exit 0, finite output, JSON (if asked for) well formed.
    Ok,
    /// Exit 1 (or a usage error) with a location: `file:line:column`, or the flag it is about.
    Located,
    /// An error that says neither where in the file nor which flag.
    Unlocated,
    /// A panic (exit 101, or "panicked" on stderr).
    Panic,
    /// Killed by a signal (including an abort on the memory cap).
    Crash,
    /// Still running at the timeout.
    Timeout,
    /// Exit 0 with `inf` or `NaN` printed.
    NonFinite,
    /// `--format json` asked for, and stdout is not the documented document.
    JsonBroken,
    /// A file the command must not write (an input, a link's target, a file outside its
    /// outputs) was changed or created.
    UnsafeWrite,
}

impl Outcome {
    /// Every outcome, in report order.
    pub const ALL: [Outcome; 9] = [
        Outcome::Ok,
        Outcome::Located,
        Outcome::Unlocated,
        Outcome::Panic,
        Outcome::Crash,
        Outcome::Timeout,
        Outcome::NonFinite,
        Outcome::JsonBroken,
        Outcome::UnsafeWrite,
    ];

    /// Whether this outcome breaks one of ridegen's promises.
    pub fn is_failure(self) -> bool {
        !matches!(self, Outcome::Ok | Outcome::Located)
    }

    /// The name used on the command line and for the failure folders.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Ok => "ok",
            Outcome::Located => "located",
            Outcome::Unlocated => "unlocated",
            Outcome::Panic => "panic",
            Outcome::Crash => "crash",
            Outcome::Timeout => "timeout",
            Outcome::NonFinite => "non-finite",
            Outcome::JsonBroken => "json-broken",
            Outcome::UnsafeWrite => "unsafe-write",
        }
    }

    /// The outcome called `name`.
    pub fn parse(name: &str) -> Option<Outcome> {
        Outcome::ALL.into_iter().find(|o| o.name() == name)
    }
}

/// What a finished run produced.
#[derive(Debug, Clone)]
pub struct Run {
    /// Exit code, if it exited.
    pub code: Option<i32>,
    /// Signal, if it was killed by one.
    pub signal: Option<i32>,
    /// Whether the timeout killed it.
    pub timed_out: bool,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
    /// Whether `--format json` was given.
    pub json: bool,
    /// The file name of the mutant as the binary sees it (for the location check).
    pub file: String,
    /// The flag whose value was mutated, if one was.
    pub flag: Option<String>,
    /// The command's arguments: an error that names one of its options (`--confirm-rate`,
    /// a usage error's `unexpected argument '--output'`) is located at it.
    pub args: Vec<String>,
    /// Contents of the output files the command wrote (CSV), checked for non-finite numbers.
    pub outputs: String,
    /// The mutant's text (labels copied from it into the output are not results).
    pub input: String,
    /// The protected files the run changed or created (inputs, a link's target, files outside
    /// its outputs).
    pub unsafe_writes: Vec<String>,
}

/// Whether `text` has `inf` or `NaN` as a token that is not text copied from `input` (a label
/// `GVW inf t` in the input comes out as written): the word before the token and the token
/// must not appear together in the input.
pub fn has_non_finite_not_from(text: &str, input: &str) -> bool {
    // Markdown emphasis and markup around a label (`**GVW inf t**`, `<text>`) separate too.
    // The word before a token and the token, as the same separators split the input (a
    // label `best set (nan digits)` is copied whatever punctuation surrounds it).
    let separator = |c: char| c.is_whitespace() || ",|:=()[]{}\"'`;*#<>".contains(c);
    let words: Vec<&str> = input.split(separator).filter(|t| !t.is_empty()).collect();
    let copied = |before: &str, t: &str| words.windows(2).any(|w| w[0] == before && w[1] == t);
    text.lines().filter(|l| has_non_finite(l)).any(|line| {
        let tokens: Vec<&str> = line.split(separator).filter(|t| !t.is_empty()).collect();
        tokens.iter().enumerate().any(|(i, t)| {
            is_non_finite_token(t.trim_start_matches(['-', '+'])) && !(i > 0 && copied(tokens[i - 1], t))
        })
    })
}

fn is_non_finite_token(t: &str) -> bool {
    matches!(t, "inf" | "NaN" | "nan" | "Infinity")
}

/// Whether `text` has `inf` or `NaN` as a token (not inside a word such as `info`).
pub fn has_non_finite(text: &str) -> bool {
    let bytes = text.as_bytes();
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    for token in ["inf", "NaN", "nan", "Infinity"] {
        let t = token.as_bytes();
        let mut i = 0;
        while let Some(p) = text[i..].find(token) {
            let s = i + p;
            let e = s + t.len();
            let before = s == 0 || !word(bytes[s - 1]);
            let after = e >= bytes.len() || !word(bytes[e]);
            if before && after {
                return true;
            }
            i = e;
        }
    }
    false
}

/// Whether `stderr` places the error in `file` (`file:line:column`).
pub fn located_in(stderr: &str, file: &str) -> bool {
    stderr.match_indices(file).any(|(i, _)| {
        let rest = &stderr[i + file.len()..];
        let mut parts = rest.splitn(3, ':');
        let (_, line, col) = (parts.next(), parts.next(), parts.next());
        let digits =
            |s: Option<&str>| s.is_some_and(|s| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit()));
        let col_digits = col.is_some_and(|c| c.chars().next().is_some_and(|c| c.is_ascii_digit()));
        rest.starts_with(':') && digits(line) && col_digits
    })
}

/// Classifies a run.
pub fn classify(run: &Run) -> Outcome {
    if !run.unsafe_writes.is_empty() {
        return Outcome::UnsafeWrite;
    }
    if run.timed_out {
        return Outcome::Timeout;
    }
    if run.code == Some(101) || run.stderr.contains("panicked") {
        return Outcome::Panic;
    }
    if run.signal.is_some() || run.code.is_none() || run.stderr.contains("memory allocation of") {
        return Outcome::Crash;
    }
    if run.json {
        match serde_json::from_str::<serde_json::Value>(&run.stdout) {
            Ok(v) => {
                let ok = v.get("ok").and_then(serde_json::Value::as_bool);
                let fine = match run.code {
                    Some(0) => ok != Some(false),
                    _ => ok == Some(false) && v.get("diagnostics").is_some_and(serde_json::Value::is_array),
                };
                if !fine {
                    return Outcome::JsonBroken;
                }
            }
            Err(_) => return Outcome::JsonBroken,
        }
    }
    if run.code == Some(0) {
        // Output may legitimately name things with "nan" in them; only tokens count.
        if has_non_finite_not_from(&run.stdout, &run.input)
            || has_non_finite_not_from(&run.outputs, &run.input)
        {
            return Outcome::NonFinite;
        }
        return Outcome::Ok;
    }
    let located = located_in(&run.stderr, &run.file)
        || line_and_column(&run.stderr)
        || whole_file(&run.stderr, &run.file)
        || run.flag.as_deref().is_some_and(|f| run.stderr.contains(f))
        || names_an_option(&run.stderr, &run.args)
        || json_located(run);
    if located {
        Outcome::Located
    } else {
        Outcome::Unlocated
    }
}

/// Whether `stderr` names one of the command's options (`--x`, or `--x=v` as given) as the
/// subject of its first error: `error: --confirm-rate: …` or clap's usage error
/// `unexpected argument '--output' found`.
fn names_an_option(stderr: &str, args: &[String]) -> bool {
    let Some(first) = stderr.lines().find(|l| l.starts_with("error: ")) else {
        return false;
    };
    args.iter()
        .filter(|a| a.starts_with("--") && a.len() > 2)
        .map(|a| a.split('=').next().unwrap_or(a))
        .any(|a| first.starts_with(&format!("error: {a}")) || first.contains(&format!("'{a}'")))
}

/// Whether `stderr` gives a place as `line L, column C` (the form of the non-UTF-8 error,
/// found before the text can be parsed).
pub fn line_and_column(stderr: &str) -> bool {
    stderr.match_indices("line ").any(|(i, _)| {
        let rest = &stderr[i + 5..];
        let digits = rest.chars().take_while(char::is_ascii_digit).count();
        digits > 0
            && rest[digits..].starts_with(", column ")
            && rest[digits + 9..].starts_with(|c: char| c.is_ascii_digit())
    })
}

/// An error about the file as a whole (too large, not a regular file), which has no line but
/// names the file: `cannot read '<file>'`, or `diff`'s `model '<file>' cannot be read`.
pub fn whole_file(stderr: &str, file: &str) -> bool {
    let named = |f: &str| f.ends_with(file);
    stderr
        .match_indices("cannot read '")
        .any(|(i, _)| stderr[i + 13..].split('\'').next().is_some_and(named))
        || stderr.match_indices(" model '").any(|(i, _)| {
            let rest = &stderr[i + 8..];
            rest.split_once('\'')
                .is_some_and(|(f, after)| named(f) && after.starts_with(" cannot be read"))
        })
}

/// A JSON error document whose first diagnostic has a line and column.
fn json_located(run: &Run) -> bool {
    run.json
        && serde_json::from_str::<serde_json::Value>(&run.stdout).is_ok_and(|v| {
            v["diagnostics"]
                .as_array()
                .is_some_and(|d| d.iter().any(|d| d["line"].is_u64() && d["column"].is_u64()))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_generator_is_reproducible() {
        let a: Vec<u64> = {
            let mut r = Rng::new(7);
            (0..4).map(|_| r.next_u64()).collect()
        };
        let mut r = Rng::new(7);
        assert_eq!(a, (0..4).map(|_| r.next_u64()).collect::<Vec<_>>());
        assert_ne!(a[0], a[1]);
    }

    #[test]
    fn numbers_and_units_are_found() {
        let t = b"k_1: {value: 150, unit: kN/m}\nm: 1.5e3 kg\nname: b_1\n";
        let n: Vec<&[u8]> = numbers(t).iter().map(|&(s, e)| &t[s..e]).collect();
        assert_eq!(n, [&b"150"[..], b"1.5e3"]);
        let u: Vec<&[u8]> = units(t).iter().map(|&(s, e)| &t[s..e]).collect();
        assert_eq!(u, [&b"kN/m"[..], b"kg"]);
        let m = apply(
            &Mutation::Number {
                index: 1,
                by: "1e308".into(),
            },
            t,
        );
        assert!(String::from_utf8_lossy(&m).contains("m: 1e308 kg"));
    }

    /// A label holding `inf` is not a result wherever the report puts it; a number is.
    #[test]
    fn labels_copied_from_the_input_are_not_non_finite_results() {
        let input = "medium: {label: \"GVW inf t\"}";
        for text in ["| GVW inf t | 1 |", "**GVW inf t**", "<text>GVW inf t</text>"] {
            assert!(!has_non_finite_not_from(text, input), "{text}");
        }
        assert!(has_non_finite_not_from("a_w = inf m/s^2", input));
        // Copied with other punctuation around it (a source string in a diff's JSON).
        let source = "k: {value: 1, source: \"best set (nan significant digits)\"}";
        assert!(!has_non_finite_not_from(
            "\"new_source\": \"best set (nan significant digits)\"",
            source
        ));
        assert!(has_non_finite_not_from("\"k\": nan", source));
        assert!(has_non_finite_not_from("| low | NaN |", input));
    }

    #[test]
    fn outcomes_are_classified() {
        let run = |code: Option<i32>, stderr: &str, stdout: &str, json: bool| Run {
            code,
            signal: None,
            timed_out: false,
            stdout: stdout.into(),
            stderr: stderr.into(),
            json,
            file: "case.yaml".into(),
            flag: Some("--rate".into()),
            args: ["optimize", "case.yaml", "--confirm-rate", "200"]
                .map(String::from)
                .to_vec(),
            outputs: String::new(),
            input: "label: GVW inf t".into(),
            unsafe_writes: Vec::new(),
        };
        assert_eq!(classify(&run(Some(0), "", "a_w 0.5 info", false)), Outcome::Ok);
        assert_eq!(
            classify(&run(Some(0), "", "a_w inf m/s^2", false)),
            Outcome::NonFinite
        );
        assert_eq!(classify(&run(Some(0), "", "x: NaN", false)), Outcome::NonFinite);
        assert_eq!(
            classify(&run(Some(0), "", "case GVW inf t: 0.5", false)),
            Outcome::Ok
        );
        assert_eq!(
            classify(&run(Some(0), "", "1.0,inf,2.0", false)),
            Outcome::NonFinite
        );
        assert_eq!(
            classify(&run(Some(1), "error: case.yaml:3:7: bad", "", false)),
            Outcome::Located
        );
        assert_eq!(
            classify(&run(Some(1), "error: --rate: too low", "", false)),
            Outcome::Located
        );
        assert_eq!(
            classify(&run(Some(1), "error: not finite", "", false)),
            Outcome::Unlocated
        );
        // An error about an option the command was given is located at it; one about an
        // option it was not given is not.
        assert_eq!(
            classify(&run(
                Some(1),
                "error: --confirm-rate: 200 Hz is too low",
                "",
                false
            )),
            Outcome::Located
        );
        assert_eq!(
            classify(&run(
                Some(2),
                "error: unexpected argument '--confirm-rate' found",
                "",
                false
            )),
            Outcome::Located
        );
        assert_eq!(
            classify(&run(Some(1), "error: --duration: too long", "", false)),
            Outcome::Unlocated
        );
        assert_eq!(classify(&run(Some(101), "", "", false)), Outcome::Panic);
        let mut wrote = run(Some(1), "error: case.yaml:3:7: bad", "", false);
        wrote.unsafe_writes.push("canary.txt".into());
        assert_eq!(classify(&wrote), Outcome::UnsafeWrite);
        for c in Class::ALL {
            assert_eq!(Class::parse(c.name()), Some(c));
        }
        assert_eq!(classify(&run(None, "", "", false)), Outcome::Crash);
        assert_eq!(classify(&run(Some(1), "error: x", "", true)), Outcome::JsonBroken);
        let doc = r#"{"ok": false, "diagnostics": [{"line": 2, "column": 3}]}"#;
        assert_eq!(classify(&run(Some(1), "error: x", doc, true)), Outcome::Located);
        assert!(located_in("case.yaml:12:5: error", "case.yaml"));
        assert!(!located_in("case.yaml: error", "case.yaml"));
        assert!(line_and_column("not UTF-8: line 12, column 3 (byte 9)"));
        assert!(!line_and_column("line x, column 3"));
        assert!(whole_file(
            "error: cannot read './w/case.yaml': too big",
            "case.yaml"
        ));
        assert!(!whole_file(
            "error: cannot read './w/other.yaml': too big",
            "case.yaml"
        ));
        assert!(whole_file(
            "error: the new model '/tmp/w/case.yaml' cannot be read: too big",
            "case.yaml"
        ));
        assert!(!whole_file(
            "error: the new model '/tmp/w/case.yaml' has errors (2 problem(s))",
            "case.yaml"
        ));
    }
}
