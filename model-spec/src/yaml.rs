//! A located YAML tree.
//!
//! The model loader does not deserialize straight into typed structs: serde stops at the first
//! problem, and we want to report *every* problem in a model file at once, each with its line,
//! column and key path. So serde-saphyr (a maintained, panic-free YAML parser) first reads the
//! document into this small tree, where every key and every value carries its position ([`Pos`]);
//! the schema layer (`spec`) then walks the tree and accumulates diagnostics.
//!
//! Duplicate keys are passed through by the parser (`DuplicateKeyPolicy::PassThrough`) so that
//! the schema layer can report each duplicate with both locations instead of failing on the
//! first one.

use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_saphyr::Spanned;
use std::fmt;

/// A position in a source document (1-based line and column, in characters).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Pos {
    /// 1-based line; 0 when unknown.
    pub line: u64,
    /// 1-based column; 0 when unknown.
    pub column: u64,
    /// Byte offset into the source, when known.
    pub byte: Option<u64>,
}

impl Pos {
    fn from_saphyr(loc: &serde_saphyr::Location) -> Pos {
        Pos {
            line: loc.line(),
            column: loc.column(),
            byte: loc.span().byte_offset(),
        }
    }
}

/// A YAML value with the location where it was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// The value.
    pub value: Value,
    /// Where the value starts.
    pub pos: Pos,
}

/// A YAML value. Scalars keep what the schema needs: numbers as `f64` (plus their shortest
/// round-trip text, so `0.1` stays exactly `1/10` when read as an exact rational).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `~`, `null` or an empty value.
    Null,
    /// `true` / `false`.
    Bool(bool),
    /// A number, with its decimal text.
    Number(f64, String),
    /// A string scalar.
    Str(String),
    /// A sequence.
    Seq(Vec<Node>),
    /// A mapping, in document order, duplicates kept.
    Map(Vec<(Key, Node)>),
}

/// A mapping key with its location.
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    /// The key text.
    pub name: String,
    /// Where the key starts.
    pub pos: Pos,
}

impl Value {
    /// A short human name for the kind of value, for "expected a mapping, found a number".
    pub fn kind_name(&self) -> &'static str {
        match self {
            Value::Null => "an empty value",
            Value::Bool(_) => "a boolean",
            Value::Number(..) => "a number",
            Value::Str(_) => "a string",
            Value::Seq(_) => "a list",
            Value::Map(_) => "a mapping",
        }
    }
}

/// An error from the YAML parser itself (malformed YAML), located.
#[derive(Debug, Clone)]
pub struct SyntaxError {
    /// Parser message.
    pub message: String,
    /// Where, when known.
    pub pos: Pos,
    /// What to do about it, when there is more to say than the message.
    pub hint: Option<String>,
}

/// Parses a YAML document into a located tree. Never panics.
pub fn parse(source: &str) -> Result<Node, SyntaxError> {
    let mut options = serde_saphyr::options::Options::default();
    options.duplicate_keys = serde_saphyr::options::DuplicateKeyPolicy::PassThrough;
    // YAML 1.2 booleans (`true`, `false`) only: `y`, `n`, `yes`, `on` stay text, so an axis or
    // coordinate named `y` is not the boolean true (YAML 1.1's "Norway problem").
    options.strict_booleans = true;
    match serde_saphyr::from_str_with_options::<Spanned<RawValue>>(source, options) {
        Ok(spanned) => Ok(spanned_to_node(spanned)),
        Err(err) => {
            let pos = err.location().map(|l| Pos::from_saphyr(&l)).unwrap_or_default();
            if let Some((message, hint)) = user_message(&err) {
                return Err(SyntaxError {
                    message,
                    pos,
                    hint: Some(hint),
                });
            }
            // The parser's Display may repeat the location; keep its first line only.
            let text = err.to_string();
            let first = text.lines().next().unwrap_or("malformed YAML");
            Err(SyntaxError {
                message: strip_location_prefix(first).to_string(),
                pos,
                hint: indentation_hint(source, pos.line),
            })
        }
    }
}

/// A hint for a syntax error whose likely cause is indentation: the parser notices a key that
/// does not line up with its siblings only at the next token, often a line later, so the line
/// named here — the error's line or one of the two before it — is the one whose indentation
/// matches no open level (deeper than its predecessor without a `key:` that opens a block, or
/// between two levels). `None` when the indentation up to the error is consistent.
///
/// Lines inside a flow collection (`{ … }`, `[ … ]` continued on the next line) and the body
/// of a block scalar (`key: >-`) have free indentation and are skipped; a list item `- key: v`
/// opens the level of its key as well as its dash.
fn indentation_hint(source: &str, error_line: u64) -> Option<String> {
    // Each open level: its indentation and the first line that set it.
    let mut levels: Vec<(usize, u64)> = vec![(0, 0)];
    // Whether the last content line opens a block (`key:`, `- `, `key: |`) and, for a block
    // scalar, the indentation its body must exceed.
    let mut opens = false;
    let mut scalar_body: Option<usize> = None;
    let mut flow_depth: i64 = 0;
    for (i, raw) in source.lines().enumerate() {
        let number = i as u64 + 1;
        if number > error_line {
            break;
        }
        let text = raw.trim_start_matches(' ');
        let indent = raw.len() - text.len();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        if let Some(body) = scalar_body {
            if indent > body {
                continue;
            }
            scalar_body = None;
        }
        let in_flow = flow_depth > 0;
        let code = strip_comment(text);
        flow_depth += flow_balance(code);
        if in_flow {
            continue;
        }
        let mut popped = None;
        while levels.len() > 1 && levels.last().is_some_and(|&(l, _)| l > indent) {
            popped = levels.pop();
        }
        let (top, top_line) = levels.last().copied().unwrap_or((0, 0));
        let near = number + 2 >= error_line;
        if let Some((inner, inner_line)) = popped
            && indent > top
        {
            let outer = if top_line == 0 {
                format!("{top}")
            } else {
                format!("{top} on line {top_line}")
            };
            return near.then(|| {
                format!(
                    "check the indentation of lines {inner_line} and {number}: line {number} starts \
                     after {indent} space(s), between the levels before it ({inner} on line \
                     {inner_line}, {outer}); YAML nests by indentation, so a key lines up with its \
                     siblings"
                )
            });
        }
        if indent > top {
            if !opens {
                return near.then(|| {
                    format!(
                        "check the indentation of line {number}: it is indented deeper than the line \
                         before, which does not open a block (YAML nests by indentation: a key \
                         lines up with its siblings)"
                    )
                });
            }
            levels.push((indent, number));
        }
        let code = code.trim_end();
        if let Some(item) = code.strip_prefix("- ") {
            // `- key: v`: the item's mapping continues at the key's column.
            let key_at = indent + 2 + (item.len() - item.trim_start().len());
            levels.push((key_at, number));
        }
        opens = code.ends_with(':') || code == "-";
        if code.ends_with('|') || code.ends_with('>') || code.ends_with("|-") || code.ends_with(">-") {
            scalar_body = Some(indent);
            opens = false;
        }
    }
    None
}

/// The text before a `#` comment that is not inside quotes.
fn strip_comment(text: &str) -> &str {
    let (mut single, mut double) = (false, false);
    let bytes = text.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'\'' if !double => single = !single,
            b'"' if !single => double = !double,
            b'#' if !single && !double && (i == 0 || bytes[i - 1] == b' ') => return &text[..i],
            _ => {}
        }
    }
    text
}

/// Opening minus closing brackets of flow collections outside quotes.
fn flow_balance(code: &str) -> i64 {
    let (mut single, mut double, mut n) = (false, false, 0);
    for b in code.bytes() {
        match b {
            b'\'' if !double => single = !single,
            b'"' if !single => double = !double,
            b'{' | b'[' if !single && !double => n += 1,
            b'}' | b']' if !single && !double => n -= 1,
            _ => {}
        }
    }
    n
}

/// The parser's errors whose own text is written for programmers (it names library functions
/// or prints a debug structure), reworded for the user of a model or study file.
fn user_message(err: &serde_saphyr::Error) -> Option<(String, String)> {
    use serde_saphyr::budget::BudgetBreach as B;
    // Unwrap the parser's wrappers (a source snippet, an alias location) to the cause.
    let mut err = err;
    while let serde_saphyr::Error::WithSnippet { error, .. } | serde_saphyr::Error::AliasError { error, .. } =
        err
    {
        err = error;
    }
    match err {
        serde_saphyr::Error::MultipleDocuments { .. } => Some((
            "the file holds more than one YAML document (a second `---` starts another)".into(),
            "a model or study file is a single document: remove the `---` that starts the \
             second document and everything after it, or put each document in a file of its own"
                .into(),
        )),
        serde_saphyr::Error::Budget { breach, .. } => {
            let what = match breach {
                B::Nodes { nodes } => format!("more than {} values", nodes.saturating_sub(1)),
                B::Depth { depth } => format!("nesting deeper than {} levels", depth.saturating_sub(1)),
                B::Events { events } => format!("more than {} parser events", events.saturating_sub(1)),
                B::Aliases { aliases } => {
                    format!("more than {} aliases (`*name`)", aliases.saturating_sub(1))
                }
                B::Anchors { anchors } => {
                    format!("more than {} anchors (`&name`)", anchors.saturating_sub(1))
                }
                B::Documents { documents } => format!("{documents} documents"),
                B::ScalarBytes { total_scalar_bytes } => {
                    format!("{total_scalar_bytes} bytes of text in its values")
                }
                B::MergeKeys { merge_keys } => format!("{merge_keys} merge keys (`<<`)"),
                _ => "more structure than the reader accepts".into(),
            };
            Some((
                format!("the file exceeds the YAML reader's limits: {what}"),
                "model and study files are small; check that this is the intended file, and \
                 remove repeated or generated content (aliases that expand, runaway nesting)"
                    .into(),
            ))
        }
        _ => None,
    }
}

/// The parser's message starts with its own "error: line L column C: "; the diagnostic states
/// the location itself, so drop it.
fn strip_location_prefix(message: &str) -> &str {
    let m = message.strip_prefix("error: ").unwrap_or(message);
    match m.strip_prefix("line ").and_then(|rest| rest.split_once(": ")) {
        Some((location, rest)) if location.contains("column") => rest,
        _ => m,
    }
}

fn spanned_to_node(spanned: Spanned<RawValue>) -> Node {
    let pos = Pos::from_saphyr(&spanned.referenced);
    let value = match spanned.value {
        RawValue::Null => Value::Null,
        RawValue::Bool(b) => Value::Bool(b),
        RawValue::Number(f, text) => Value::Number(f, text),
        RawValue::Str(s) => Value::Str(s),
        RawValue::Seq(items) => Value::Seq(items.into_iter().map(spanned_to_node).collect()),
        RawValue::Map(entries) => Value::Map(
            entries
                .into_iter()
                .map(|(k, v)| {
                    (
                        Key {
                            name: k.value,
                            pos: Pos::from_saphyr(&k.referenced),
                        },
                        spanned_to_node(v),
                    )
                })
                .collect(),
        ),
    };
    Node { value, pos }
}

/// What serde-saphyr deserializes into; converted to [`Node`] afterwards.
enum RawValue {
    Null,
    Bool(bool),
    Number(f64, String),
    Str(String),
    Seq(Vec<Spanned<RawValue>>),
    Map(Vec<(Spanned<String>, Spanned<RawValue>)>),
}

impl<'de> Deserialize<'de> for RawValue {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(RawVisitor)
    }
}

struct RawVisitor;

impl<'de> Visitor<'de> for RawVisitor {
    type Value = RawValue;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a YAML value")
    }
    fn visit_unit<E: de::Error>(self) -> Result<RawValue, E> {
        Ok(RawValue::Null)
    }
    fn visit_none<E: de::Error>(self) -> Result<RawValue, E> {
        Ok(RawValue::Null)
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<RawValue, D::Error> {
        RawValue::deserialize(d)
    }
    fn visit_bool<E: de::Error>(self, v: bool) -> Result<RawValue, E> {
        Ok(RawValue::Bool(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawValue, E> {
        Ok(RawValue::Number(v as f64, v.to_string()))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawValue, E> {
        Ok(RawValue::Number(v as f64, v.to_string()))
    }
    fn visit_i128<E: de::Error>(self, v: i128) -> Result<RawValue, E> {
        Ok(RawValue::Number(v as f64, v.to_string()))
    }
    fn visit_u128<E: de::Error>(self, v: u128) -> Result<RawValue, E> {
        Ok(RawValue::Number(v as f64, v.to_string()))
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawValue, E> {
        // `{}` on f64 prints the shortest text that round-trips, so 0.1 stays "0.1".
        Ok(RawValue::Number(v, format!("{v}")))
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<RawValue, E> {
        Ok(RawValue::Str(v.to_string()))
    }
    fn visit_string<E: de::Error>(self, v: String) -> Result<RawValue, E> {
        Ok(RawValue::Str(v))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawValue, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element::<Spanned<RawValue>>()? {
            items.push(item);
        }
        Ok(RawValue::Seq(items))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawValue, A::Error> {
        let mut entries = Vec::new();
        while let Some(key) = map.next_key::<Spanned<KeyText>>()? {
            let value = map.next_value::<Spanned<RawValue>>()?;
            let key = Spanned::new(key.value.0, key.referenced, key.defined);
            entries.push((key, value));
        }
        Ok(RawValue::Map(entries))
    }
}

/// Keys are read as text whatever their YAML type (`1: ...` is the key "1").
struct KeyText(String);

impl<'de> Deserialize<'de> for KeyText {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = KeyText;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a scalar mapping key")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<KeyText, E> {
                Ok(KeyText(v.to_string()))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<KeyText, E> {
                Ok(KeyText(format!("{v}")))
            }
            fn visit_unit<E: de::Error>(self) -> Result<KeyText, E> {
                Ok(KeyText("~".to_string()))
            }
        }
        deserializer.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_document_and_the_parser_limits_are_worded_for_the_user() {
        let e = parse("a: 1\n---\nb: 2\n").unwrap_err();
        assert!(e.message.contains("more than one YAML document"), "{}", e.message);
        assert!(!e.message.contains("from_str"), "{}", e.message);
        assert!(
            e.hint.as_deref().is_some_and(|h| h.contains("---")),
            "{:?}",
            e.hint
        );
        // The second document's `---` or its first line.
        assert!((2..=3).contains(&e.pos.line), "{:?}", e.pos);

        let many: String = (0..260_000).map(|i| format!("- {i}\n")).collect();
        let e = parse(&many).unwrap_err();
        assert!(
            e.message.contains("exceeds the YAML reader's limits"),
            "{}",
            e.message
        );
        assert!(e.message.contains("values"), "{}", e.message);
        assert!(
            !e.message.contains("budget") && !e.message.contains('{'),
            "{}",
            e.message
        );
        assert!(e.pos.line > 0, "{:?}", e.pos);
        assert!(e.hint.is_some());
    }

    #[test]
    fn locations_and_duplicates_survive() {
        let src = "a: 1\nb:\n  c: \"x\"\n  c: 0.1\nd: [1, two]\n";
        let node = parse(src).expect("valid yaml");
        let Value::Map(entries) = &node.value else {
            panic!("expected map, got {:?}", node.value)
        };
        assert_eq!(entries.len(), 3);
        assert_eq!(entries[1].0.name, "b");
        assert_eq!((entries[1].0.pos.line, entries[1].0.pos.column), (2, 1));
        let Value::Map(inner) = &entries[1].1.value else {
            panic!("expected inner map")
        };
        assert_eq!(inner.len(), 2, "duplicate key kept for the schema layer");
        assert_eq!(inner[1].0.pos.line, 4);
        assert_eq!(inner[1].1.value, Value::Number(0.1, "0.1".into()));
        assert_eq!((inner[0].1.pos.line, inner[0].1.pos.column), (3, 6));
    }

    #[test]
    fn syntax_errors_are_located_not_panics() {
        for bad in ["a: [1, 2", "a:\n  - x\n b: 2", "a: *nope", "{"] {
            let err = parse(bad).expect_err(bad);
            assert!(!err.message.is_empty());
        }
    }
}
