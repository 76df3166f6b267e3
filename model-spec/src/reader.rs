//! The located-YAML reader shared by models, studies and the variation sections of studies.
//!
//! In the style of serde's deserializer context, but accumulating: a [`Reader`] holds the file
//! being read and every problem found so far, and its typed getters (mappings with their
//! allowed and required keys, user-named entries, strings, numbers, counts, lists, quantities
//! with units, enumerated choices) report a located [`Diagnostic`] — file, line, column, key
//! path, hint — and return `None` instead of stopping. So a caller reads every part of a
//! document, even after a failure, and [`Reader::finish`] hands back every problem at once.
//! Every format worded through this reader says the same thing for the same mistake.
//!
//! ```
//! use ridegen_model_spec::reader::Reader;
//!
//! let mut r = Reader::new("s.yaml", "band: {lo_hz: -1, hi_hs: 80}\n");
//! let root = r.parse().expect("valid YAML");
//! let top = r.mapping(&root, "", &["band"], &["band"]).expect("a mapping");
//! if let Some(band) = top.get("band")
//!     && let Some(band) = r.mapping(band, "band", &["lo_hz", "hi_hz"], &[])
//! {
//!     let lo = band.get("lo_hz").and_then(|n| r.positive(n, "band.lo_hz", "Hz"));
//!     assert_eq!(lo, None);
//! }
//! let d = r.finish(); // in file order
//! assert_eq!(d.items.len(), 2);
//! assert_eq!(d.items[0].message, "Hz must be positive, got -1");
//! assert_eq!(d.items[1].message, "unknown key 'hi_hs'");
//! assert_eq!(d.items[1].hint.as_deref(), Some("did you mean 'hi_hz'?"));
//! ```

use crate::diagnostics::{Diagnostic, Diagnostics, Note, Severity};
use crate::suggest::did_you_mean;
use crate::units::{Dimension, Unit};
use crate::yaml::{self, Key, Node, Pos, Value};
use std::collections::HashMap;
use std::ops::RangeInclusive;
use std::sync::Arc;

/// A reading context: the file, its text and the problems found so far.
#[derive(Debug)]
pub struct Reader<'s> {
    file: Arc<str>,
    source: &'s str,
    diags: Vec<Diagnostic>,
    /// `(entry path, key)`: a key reported by [`Reader::named_of`] as under-indented after that
    /// entry, whose absence from the entry is therefore not reported again.
    misplaced: Vec<(String, String)>,
}

/// The entries of a mapping that passed [`Reader::mapping`] or [`Reader::entries`]: document
/// order, unknown and duplicate keys dropped (and reported).
#[derive(Debug, Clone)]
pub struct Map<'n> {
    entries: Vec<(&'n Key, &'n Node)>,
    /// Where the mapping starts.
    pub pos: Pos,
    path: String,
    /// Allowed keys that an unknown key was reported as a likely misspelling of.
    misspelled: Vec<String>,
}

impl<'n> Map<'n> {
    /// The value of `key`, if given.
    pub fn get(&self, key: &str) -> Option<&'n Node> {
        self.entry(key).map(|(_, v)| v)
    }

    /// The key and value of `key`, if given.
    pub fn entry(&self, key: &str) -> Option<(&'n Key, &'n Node)> {
        self.entries.iter().find(|(k, _)| k.name == key).copied()
    }

    /// Whether `key` is given.
    pub fn has(&self, key: &str) -> bool {
        self.entry(key).is_some()
    }

    /// Whether `key` is absent because an unknown key was reported as its likely misspelling
    /// (`suspenson` for `suspension`): what follows from its absence — a missing required key,
    /// a reference to what it would have declared — is not reported again.
    pub fn misspelled(&self, key: &str) -> bool {
        self.misspelled.iter().any(|k| k == key)
    }

    /// The entries in document order.
    pub fn iter(&self) -> impl Iterator<Item = (&'n Key, &'n Node)> + '_ {
        self.entries.iter().copied()
    }

    /// The number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the mapping has no entries.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The mapping's key path.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The key path of one of its keys.
    pub fn child(&self, key: &str) -> String {
        join(&self.path, key)
    }
}

/// `path.key`, or `key` at the top.
pub fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// Whether `s` is an identifier: a letter or `_`, then letters, digits and `_`.
pub fn is_identifier(s: &str) -> bool {
    crate::spec::names::is_identifier(s)
}

/// `did you mean 'x'?` for the closest candidate, if one is close.
pub fn suggestion<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    did_you_mean(name, candidates).map(|s| format!("did you mean '{s}'?"))
}

impl<'s> Reader<'s> {
    /// A reader of `source`, named `file` in diagnostics.
    pub fn new(file: &str, source: &'s str) -> Reader<'s> {
        Reader {
            file: Arc::from(file),
            source,
            diags: Vec::new(),
            misplaced: Vec::new(),
        }
    }

    /// The file as named in diagnostics.
    pub fn file(&self) -> &Arc<str> {
        &self.file
    }

    /// Parses the source into a located tree; malformed YAML is reported (`invalid YAML: …`).
    pub fn parse(&mut self) -> Option<Node> {
        match yaml::parse(self.source) {
            Ok(root) => Some(root),
            Err(e) => {
                self.error(e.pos, "", format!("invalid YAML: {}", e.message), e.hint);
                None
            }
        }
    }

    /// Reports an error.
    pub fn error(&mut self, pos: Pos, path: &str, message: impl Into<String>, hint: Option<String>) {
        self.push(Severity::Error, pos, path, message.into(), hint);
    }

    /// Reports a warning.
    pub fn warn(&mut self, pos: Pos, path: &str, message: impl Into<String>, hint: Option<String>) {
        self.push(Severity::Warning, pos, path, message.into(), hint);
    }

    /// Reports an error with notes at other places in the file (e.g. a declaration).
    pub fn error_with_notes(
        &mut self,
        pos: Pos,
        path: &str,
        message: impl Into<String>,
        hint: Option<String>,
        notes: Vec<Note>,
    ) {
        self.push(Severity::Error, pos, path, message.into(), hint);
        if let Some(d) = self.diags.last_mut() {
            d.notes = notes;
        }
    }

    fn push(&mut self, severity: Severity, pos: Pos, path: &str, message: String, hint: Option<String>) {
        self.diags.push(Diagnostic {
            severity,
            file: self.file.clone(),
            pos,
            path: path.to_string(),
            message,
            hint,
            notes: Vec::new(),
        });
    }

    /// Adds problems found elsewhere (e.g. in a model file a study names).
    pub fn extend(&mut self, diagnostics: impl IntoIterator<Item = Diagnostic>) {
        self.diags.extend(diagnostics);
    }

    /// Whether any error has been reported.
    pub fn has_errors(&self) -> bool {
        self.diags.iter().any(|d| d.severity == Severity::Error)
    }

    /// The number of errors reported so far (to tell whether a part of the document added
    /// any).
    pub fn error_count(&self) -> usize {
        self.diags
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count()
    }

    /// Every problem, errors first, each group by file and position, duplicates removed.
    pub fn finish(self) -> Diagnostics {
        let mut items = self.diags;
        items.sort_by(|a, b| {
            (a.severity, &*a.file, a.pos.line, a.pos.column).cmp(&(
                b.severity,
                &*b.file,
                b.pos.line,
                b.pos.column,
            ))
        });
        items.dedup();
        Diagnostics { items }
    }

    /// Reports an error at byte `offset` inside the scalar that starts at `start` (e.g. in an
    /// expression).
    pub fn error_within(
        &mut self,
        start: Pos,
        offset: usize,
        path: &str,
        message: impl Into<String>,
        hint: Option<String>,
    ) {
        let pos = self.inner_pos(start, offset);
        self.error(pos, path, message, hint);
    }

    /// The position of byte `offset` inside a scalar that starts at `pos`, allowing for an
    /// opening quote.
    pub fn inner_pos(&self, pos: Pos, offset: usize) -> Pos {
        let quoted = pos
            .byte
            .and_then(|b| self.source.as_bytes().get(b as usize))
            .is_some_and(|c| *c == b'"' || *c == b'\'');
        Pos {
            line: pos.line,
            column: pos.column + u64::from(quoted) + offset as u64,
            byte: pos.byte.map(|b| b + u64::from(quoted) + offset as u64),
        }
    }

    /// A mapping with only `allowed` keys (an unknown one is reported with a did-you-mean
    /// hint, or the allowed list), every `required` key (a missing one is reported at the
    /// mapping), and no duplicate keys.
    pub fn mapping<'n>(
        &mut self,
        node: &'n Node,
        path: &str,
        allowed: &[&str],
        required: &[&str],
    ) -> Option<Map<'n>> {
        let map = self.read_map(node, path, Some(allowed))?;
        for key in required {
            self.require(&map, key, None);
        }
        Some(map)
    }

    /// A mapping whose keys are not fixed (checked by the caller), duplicates reported.
    pub fn entries<'n>(&mut self, node: &'n Node, path: &str) -> Option<Map<'n>> {
        self.read_map(node, path, None)
    }

    fn read_map<'n>(&mut self, node: &'n Node, path: &str, allowed: Option<&[&str]>) -> Option<Map<'n>> {
        let Value::Map(entries) = &node.value else {
            self.error(
                node.pos,
                path,
                format!("expected a mapping, found {}", node.value.kind_name()),
                allowed
                    .and_then(|a| a.first())
                    .map(|k| format!("write e.g. `{k}: ...` on the next lines")),
            );
            return None;
        };
        let mut map = Map {
            entries: Vec::with_capacity(entries.len()),
            pos: node.pos,
            path: path.to_string(),
            misspelled: Vec::new(),
        };
        for (key, value) in entries {
            let child = join(path, &key.name);
            if let Some(allowed) = allowed
                && !allowed.contains(&key.name.as_str())
            {
                let near = did_you_mean(&key.name, allowed.iter().copied());
                if let Some(k) = near
                    && !entries.iter().any(|(other, _)| other.name == k)
                {
                    map.misspelled.push(k.to_string());
                }
                let hint = near
                    .map(|k| format!("did you mean '{k}'?"))
                    .or_else(|| Some(format!("allowed keys: {}", allowed.join(", "))));
                self.error(key.pos, &child, format!("unknown key '{}'", key.name), hint);
                continue;
            }
            if let Some((first, _)) = map.entry(&key.name) {
                let line = first.pos.line;
                self.error(
                    key.pos,
                    &child,
                    format!("duplicate key '{}' (first given on line {line})", key.name),
                    Some("remove one of the two".into()),
                );
                continue;
            }
            map.entries.push((key, value));
        }
        Some(map)
    }

    /// The value of a required key; a missing one is reported at the mapping.
    pub fn require<'n>(&mut self, map: &Map<'n>, key: &str, hint: Option<&str>) -> Option<&'n Node> {
        let value = map.get(key);
        // A misspelled key is reported as unknown, with this one suggested, and an
        // under-indented one as such: once is enough.
        if value.is_none() && !map.misspelled(key) && !self.is_misplaced(&map.path, key) {
            self.error(
                map.pos,
                &map.path,
                format!("missing required key '{key}'"),
                hint.map(str::to_string),
            );
        }
        value
    }

    /// Whether `key` of the entry at `path` was reported as under-indented after it (see
    /// [`Reader::named_of`]): a check that the entry lacks it would follow from that error.
    pub fn is_misplaced(&self, path: &str, key: &str) -> bool {
        self.misplaced.iter().any(|(p, k)| p == path && k == key)
    }

    /// [`Reader::named`] for a section whose entries are mappings with the keys `item_keys`: an
    /// entry named like one of those keys (after the first) is most likely a key of the entry
    /// before it, indented too little; it is reported as such and left out.
    pub fn named_of<'n>(
        &mut self,
        node: &'n Node,
        path: &str,
        what: &str,
        item_keys: &[&str],
    ) -> Vec<(&'n Key, &'n Node)> {
        let entries = self.named(node, path, what);
        let mut out: Vec<(&'n Key, &'n Node)> = Vec::with_capacity(entries.len());
        for (key, value) in entries {
            if let Some((prev, _)) = out.last()
                && item_keys.contains(&key.name.as_str())
            {
                let a = if what.starts_with(['a', 'e', 'i', 'o', 'u']) {
                    "an"
                } else {
                    "a"
                };
                let message = format!("'{}' is a key of {a} {what}, not {a} {what} name", key.name);
                let hint = format!(
                    "line {} is indented to the level of the {what} names; if it belongs to {what} '{}' \
                     (line {}), indent it to line up with that {what}'s keys",
                    key.pos.line, prev.name, prev.pos.line
                );
                self.error(key.pos, &join(path, &key.name), message, Some(hint));
                self.misplaced.push((join(path, &prev.name), key.name.clone()));
                continue;
            }
            out.push((key, value));
        }
        out
    }

    /// A mapping of user-chosen names (parameters, bodies, roads, …): names must be
    /// identifiers and unique. An empty value is an empty mapping.
    pub fn named<'n>(&mut self, node: &'n Node, path: &str, what: &str) -> Vec<(&'n Key, &'n Node)> {
        let Value::Map(entries) = &node.value else {
            if node.value != Value::Null {
                self.error(
                    node.pos,
                    path,
                    format!(
                        "expected a mapping of {what} names, found {}",
                        node.value.kind_name()
                    ),
                    None,
                );
            }
            return Vec::new();
        };
        let mut seen: HashMap<&str, u64> = HashMap::new();
        let mut out = Vec::new();
        for (key, value) in entries {
            let child = join(path, &key.name);
            if !is_identifier(&key.name) {
                self.error(
                    key.pos,
                    &child,
                    format!("'{}' is not a valid {what} name", key.name),
                    Some("names start with a letter or '_' and contain only letters, digits and '_'".into()),
                );
                continue;
            }
            if let Some(line) = seen.get(key.name.as_str()) {
                self.error(
                    key.pos,
                    &child,
                    format!("duplicate {what} '{}' (first declared on line {line})", key.name),
                    Some(format!("{what} names must be unique")),
                );
                continue;
            }
            seen.insert(&key.name, key.pos.line);
            out.push((key, value));
        }
        out
    }

    /// Text (a number is taken as written).
    pub fn string(&mut self, node: &Node, path: &str) -> Option<String> {
        match &node.value {
            Value::Str(s) => Some(s.clone()),
            Value::Number(_, text) => Some(text.clone()),
            other => {
                // Only `true` and `false` are booleans (YAML 1.2); as text they must be quoted.
                let hint = matches!(other, Value::Bool(_)).then(|| {
                    let written = self.written_at(node.pos).unwrap_or("true");
                    format!("YAML reads `{written}` as a boolean; quote it to mean the text: \"{written}\"")
                });
                self.error(
                    node.pos,
                    path,
                    format!("expected text, found {}", other.kind_name()),
                    hint,
                );
                None
            }
        }
    }

    /// The plain scalar written at `pos` (up to a space, comma, bracket or comment), if the
    /// position is known.
    fn written_at(&self, pos: Pos) -> Option<&'s str> {
        let start = usize::try_from(pos.byte?).ok()?;
        let rest = self.source.get(start..)?;
        let end = rest
            .find(|c: char| c.is_whitespace() || matches!(c, ',' | ']' | '}' | '#'))
            .unwrap_or(rest.len());
        Some(&rest[..end]).filter(|w| !w.is_empty())
    }

    /// `true` or `false`.
    pub fn boolean(&mut self, node: &Node, path: &str) -> Option<bool> {
        match &node.value {
            Value::Bool(b) => Some(*b),
            other => {
                // YAML 1.1 spelled booleans `yes`, `on`, `y`…; ridegen reads YAML 1.2.
                let hint = match other {
                    Value::Str(s)
                        if ["y", "yes", "on", "n", "no", "off"]
                            .contains(&s.to_ascii_lowercase().as_str()) =>
                    {
                        Some(format!("'{s}' is text in YAML 1.2: write true or false"))
                    }
                    _ => None,
                };
                self.error(
                    node.pos,
                    path,
                    format!("expected true or false, found {}", other.kind_name()),
                    hint,
                );
                None
            }
        }
    }

    /// A finite number; `what` says what it is, e.g. `Hz` or `a weight`.
    pub fn number(&mut self, node: &Node, path: &str, what: &str) -> Option<f64> {
        match &node.value {
            Value::Number(v, text) if let Some(problem) = crate::units::unusable_number(*v, 1.0) => {
                self.error(
                    node.pos,
                    path,
                    format!("{text} ({what}) {problem}"),
                    Some("no computation can use it; write 0 or a value of a sensible magnitude".into()),
                );
                None
            }
            Value::Number(v, _) => Some(*v),
            other => {
                self.error(
                    node.pos,
                    path,
                    format!("expected a number ({what}), found {}", other.kind_name()),
                    None,
                );
                None
            }
        }
    }

    /// A number above zero.
    pub fn positive(&mut self, node: &Node, path: &str, what: &str) -> Option<f64> {
        let v = self.number(node, path, what)?;
        if v > 0.0 {
            Some(v)
        } else {
            self.error(node.pos, path, format!("{what} must be positive, got {v}"), None);
            None
        }
    }

    /// A whole number in `range`.
    pub fn count(&mut self, node: &Node, path: &str, range: RangeInclusive<usize>) -> Option<usize> {
        let v = self.number(node, path, "a count")?;
        if v.fract() == 0.0 && (*range.start() as f64..=*range.end() as f64).contains(&v) {
            Some(v as usize)
        } else {
            self.error(
                node.pos,
                path,
                format!(
                    "expected a whole number from {} to {}, got {v}",
                    range.start(),
                    range.end()
                ),
                None,
            );
            None
        }
    }

    /// A random seed: a whole number from 0 to 2^53 (exact in an `f64`).
    pub fn seed(&mut self, node: &Node, path: &str) -> Option<u64> {
        let v = self.number(node, path, "a seed")?;
        if v.fract() == 0.0 && (0.0..=2f64.powi(53)).contains(&v) {
            Some(v as u64)
        } else {
            self.error(
                node.pos,
                path,
                format!("a seed is a whole number from 0 to 2^53, got {v}"),
                None,
            );
            None
        }
    }

    /// A non-empty list of `what`.
    pub fn list<'n>(&mut self, node: &'n Node, path: &str, what: &str) -> Option<&'n [Node]> {
        let items = self.seq(node, path, what)?;
        if items.is_empty() {
            self.error(node.pos, path, format!("the list of {what} is empty"), None);
            return None;
        }
        Some(items)
    }

    /// A list of `what`, possibly empty (an empty value is an empty list).
    pub fn seq<'n>(&mut self, node: &'n Node, path: &str, what: &str) -> Option<&'n [Node]> {
        match &node.value {
            Value::Seq(items) => Some(items),
            Value::Null => Some(&[]),
            other => {
                self.error(
                    node.pos,
                    path,
                    format!("expected a list of {what}, found {}", other.kind_name()),
                    None,
                );
                None
            }
        }
    }

    /// One of `options` (`(spelling, value)`; several spellings may share a value). An
    /// unknown one is reported as `unknown WHAT 'x'` with a did-you-mean hint, or the choices.
    pub fn choose<T: Copy>(
        &mut self,
        node: &Node,
        path: &str,
        what: &str,
        options: &[(&str, T)],
    ) -> Option<T> {
        let text = self.string(node, path)?;
        if let Some((_, v)) = options.iter().find(|(s, _)| *s == text) {
            return Some(*v);
        }
        let names: Vec<&str> = options.iter().map(|(s, _)| *s).collect();
        self.unknown(node.pos, path, what, &text, &names);
        None
    }

    /// Reports `unknown WHAT 'name'` with a did-you-mean hint, or the list of `candidates`.
    pub fn unknown(&mut self, pos: Pos, path: &str, what: &str, name: &str, candidates: &[&str]) {
        let hint = suggestion(name, candidates.iter().copied())
            .or_else(|| Some(format!("one of: {}", candidates.join(", "))));
        self.error(pos, path, format!("unknown {what} '{name}'"), hint);
    }

    /// A quantity of `dimension` in SI: a number (already SI) or text `VALUE UNIT` in a unit
    /// of that dimension. `what` names the quantity in a dimension error, e.g.
    /// `parameter 'k_1'`.
    pub fn quantity(&mut self, node: &Node, path: &str, dimension: Dimension, what: &str) -> Option<f64> {
        let text = match &node.value {
            Value::Number(..) => return self.number(node, path, what),
            Value::Str(s) => s.trim().to_string(),
            other => {
                self.error(
                    node.pos,
                    path,
                    format!(
                        "expected a value (a number in SI, or `VALUE UNIT`), found {}",
                        other.kind_name()
                    ),
                    None,
                );
                return None;
            }
        };
        let split = text
            .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
            .unwrap_or(text.len());
        let (number, unit) = text.split_at(split);
        let value = match number.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                self.error(
                    node.pos,
                    path,
                    format!("'{text}' is not a value (expected `VALUE [UNIT]`)"),
                    None,
                );
                return None;
            }
        };
        let unit = unit.trim();
        if unit.is_empty() {
            if let Some(problem) = crate::units::unusable_number(value, 1.0) {
                self.error(
                    node.pos,
                    path,
                    format!("'{text}' ({what}) {problem}"),
                    Some("no computation can use it; write a value of a sensible magnitude".into()),
                );
                return None;
            }
            return Some(value);
        }
        match Unit::parse(unit) {
            Ok(u) if u.dimension == dimension => match crate::units::unusable_number(value, u.to_si) {
                None => Some(value * u.to_si),
                Some(problem) => {
                    self.error(
                        node.pos,
                        path,
                        format!("'{text}' ({what}) {problem}"),
                        Some("no computation can use it; check the value and its unit".into()),
                    );
                    None
                }
            },
            Ok(u) => {
                self.error(
                    node.pos,
                    path,
                    format!(
                        "unit '{unit}' is {} but {what} is {}",
                        u.dimension.describe(),
                        dimension.describe()
                    ),
                    None,
                );
                None
            }
            Err(e) => {
                self.error(node.pos, path, e.message, e.hint);
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(source: &str, f: impl FnOnce(&mut Reader, &Node)) -> Vec<Diagnostic> {
        let mut r = Reader::new("t.yaml", source);
        let root = r.parse().expect("valid YAML");
        f(&mut r, &root);
        r.finish().items
    }

    fn one(d: &[Diagnostic]) -> (&str, &str, (u64, u64), Option<&str>) {
        assert_eq!(d.len(), 1, "{d:?}");
        let d = &d[0];
        (&d.message, &d.path, (d.pos.line, d.pos.column), d.hint.as_deref())
    }

    /// YAML 1.2: `no`, `off`, `y` are text; a boolean where text is expected is hinted to be
    /// quoted.
    #[test]
    fn yaml_1_1_boolean_spellings_are_text_and_a_boolean_is_hinted_to_be_quoted() {
        let mut texts = Vec::new();
        let d = read("note: no\nother: off # c\ny: y\nflag: true\n", |r, root| {
            let Value::Map(m) = &root.value else { panic!() };
            for (k, v) in m {
                texts.push((k.name.clone(), r.string(v, &k.name)));
            }
        });
        let some = |a: &str, b: &str| (a.to_string(), Some(b.to_string()));
        assert_eq!(
            texts,
            [
                some("note", "no"),
                some("other", "off"),
                some("y", "y"),
                ("flag".into(), None)
            ]
        );
        let (message, path, at, hint) = one(&d);
        assert_eq!(
            (message, path, at),
            ("expected text, found a boolean", "flag", (4, 7))
        );
        let hint = hint.unwrap_or("");
        assert!(hint.contains("`true`") && hint.contains("\"true\""), "{hint}");
    }

    #[test]
    fn malformed_yaml_is_one_located_error() {
        let mut r = Reader::new("t.yaml", "a: [1, 2\n");
        assert!(r.parse().is_none());
        let d = r.finish();
        assert_eq!(d.items.len(), 1);
        assert!(d.items[0].message.starts_with("invalid YAML: "), "{d}");
        assert_eq!(&*d.items[0].file, "t.yaml");
    }

    #[test]
    fn mappings_report_unknown_duplicate_and_missing_keys() {
        let d = read("top:\n  a: 1\n  b: 2\n  a: 3\n  zzz: 4\n", |r, root| {
            let top = r.entries(root, "").unwrap();
            let m = r
                .mapping(top.get("top").unwrap(), "top", &["a", "b", "c"], &["c"])
                .unwrap();
            assert_eq!(m.len(), 2);
            assert_eq!(m.child("a"), "top.a");
        });
        let got: Vec<_> = d
            .iter()
            .map(|d| (d.message.as_str(), d.path.as_str(), d.pos.line, d.hint.as_deref()))
            .collect();
        assert_eq!(
            got,
            [
                ("missing required key 'c'", "top", 2, None),
                (
                    "duplicate key 'a' (first given on line 2)",
                    "top.a",
                    4,
                    Some("remove one of the two")
                ),
                ("unknown key 'zzz'", "top.zzz", 5, Some("allowed keys: a, b, c")),
            ]
        );
    }

    #[test]
    fn choices_suggest_the_closest_or_list_them() {
        let options = [("grid", 0), ("halton", 1)];
        let d = read("m: haltom\n", |r, root| {
            let m = r.entries(root, "").unwrap();
            assert_eq!(r.choose(m.get("m").unwrap(), "m", "method", &options), None);
        });
        assert_eq!(
            one(&d),
            (
                "unknown method 'haltom'",
                "m",
                (1, 4),
                Some("did you mean 'halton'?")
            )
        );
        let d = read("m: sobol\n", |r, root| {
            let m = r.entries(root, "").unwrap();
            assert_eq!(r.choose(m.get("m").unwrap(), "m", "method", &options), None);
        });
        assert_eq!(one(&d).3, Some("one of: grid, halton"));
    }

    #[test]
    fn quantities_convert_units_and_check_dimensions() {
        let d = read("a: 20 mm\nb: 0.5\nc: 3 kg\nd: fast\ne: [1]\n", |r, root| {
            let m = r.entries(root, "").unwrap();
            let q =
                |r: &mut Reader, k: &str| r.quantity(m.get(k).unwrap(), k, Dimension::LENGTH, "this limit");
            assert_eq!(q(r, "a"), Some(0.02));
            assert_eq!(q(r, "b"), Some(0.5));
            assert_eq!(q(r, "c"), None);
            assert_eq!(q(r, "d"), None);
            assert_eq!(q(r, "e"), None);
        });
        let messages: Vec<&str> = d.iter().map(|d| d.message.as_str()).collect();
        assert_eq!(
            messages,
            [
                "unit 'kg' is a mass (kg) but this limit is a length (m)",
                "'fast' is not a value (expected `VALUE [UNIT]`)",
                "expected a value (a number in SI, or `VALUE UNIT`), found a list",
            ]
        );
    }

    #[test]
    fn named_entries_are_identifiers_and_unique() {
        let d = read("roads:\n  a: 1\n  2b: 2\n  a: 3\n", |r, root| {
            let top = r.entries(root, "").unwrap();
            assert_eq!(r.named(top.get("roads").unwrap(), "roads", "road").len(), 1);
        });
        let messages: Vec<&str> = d.iter().map(|d| d.message.as_str()).collect();
        assert_eq!(
            messages,
            [
                "'2b' is not a valid road name",
                "duplicate road 'a' (first declared on line 2)"
            ]
        );
    }

    #[test]
    fn counts_and_seeds_are_whole_numbers_in_range() {
        let d = read("a: 3\nb: 2.5\nc: 0\nd: -1\n", |r, root| {
            let m = r.entries(root, "").unwrap();
            assert_eq!(r.count(m.get("a").unwrap(), "a", 1..=10), Some(3));
            assert_eq!(r.count(m.get("b").unwrap(), "b", 1..=10), None);
            assert_eq!(r.seed(m.get("c").unwrap(), "c"), Some(0));
            assert_eq!(r.seed(m.get("d").unwrap(), "d"), None);
        });
        let messages: Vec<&str> = d.iter().map(|d| d.message.as_str()).collect();
        assert_eq!(
            messages,
            [
                "expected a whole number from 1 to 10, got 2.5",
                "a seed is a whole number from 0 to 2^53, got -1"
            ]
        );
    }

    #[test]
    fn diagnostics_are_sorted_by_file_then_position() {
        let mut r = Reader::new("b.yaml", "");
        let at = |line| Pos {
            line,
            column: 1,
            byte: None,
        };
        r.error(at(5), "", "late", None);
        r.warn(at(1), "", "warning", None);
        r.error(at(2), "", "early", None);
        let mut other = Reader::new("a.yaml", "");
        other.error(at(9), "", "model", None);
        r.extend(other.finish().items);
        assert!(r.has_errors());
        let order: Vec<String> = r.finish().items.into_iter().map(|d| d.message).collect();
        assert_eq!(order, ["model", "early", "late", "warning"]);
    }
}
