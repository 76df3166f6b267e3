//! The one rule for names that become Rust identifiers in generated code.
//!
//! `ridegen::model!` and `ridegen generate` turn every parameter name into a field of the
//! generated `<Type>Params` struct, and the model name (in UpperCamelCase) into the type name.
//! Loading checks both with the functions here, and the code generator uses the same functions,
//! so `check` accepts exactly the models `generate` can emit.
//!
//! - A parameter name must be an identifier (letters, digits, `_`, not starting with a digit)
//!   and not `_`, `self`, `Self`, `super` or `crate`, which Rust cannot use as a field name in
//!   any form. Every other Rust keyword (strict, reserved, or reserved in some edition: `type`,
//!   `async`, `try`, `gen`, …) is emitted as a raw identifier (`r#type`).
//! - The model name must give a usable type name: [`type_name_for`] of it must start with a
//!   letter and must not be a keyword (`model: self` would give `Self`; `model: _` gives
//!   nothing; `model: _1` gives `1`).

/// Names Rust cannot use as identifiers, not even raw ones.
pub const UNUSABLE: &[&str] = &["_", "self", "Self", "super", "crate"];

/// Strict and reserved keywords of every edition (2015–2024), excluding [`UNUSABLE`]; the code
/// generator writes these as raw identifiers.
pub const KEYWORDS: &[&str] = &[
    "as", "break", "const", "continue", "else", "enum", "extern", "false", "fn", "for", "if", "impl", "in",
    "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "static", "struct", "trait",
    "true", "type", "unsafe", "use", "where", "while", "async", "await", "dyn", "abstract", "become", "box",
    "do", "final", "macro", "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
];

/// Whether `s` is made of letters, digits and `_` and does not start with a digit.
pub fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Whether the code generator must write `name` as a raw identifier (`r#name`).
pub fn needs_raw_identifier(name: &str) -> bool {
    KEYWORDS.contains(&name)
}

/// A name problem: what is wrong and how to fix it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NameProblem {
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub hint: String,
}

/// Why a parameter name cannot be a field of the generated parameter struct, if it cannot.
pub fn parameter_name_problem(name: &str) -> Option<NameProblem> {
    if !is_identifier(name) {
        return Some(NameProblem {
            message: format!("'{name}' is not a valid parameter name"),
            hint: "names start with a letter or '_' and contain only letters, digits and '_'".into(),
        });
    }
    if UNUSABLE.contains(&name) {
        return Some(NameProblem {
            message: format!(
                "parameter name '{name}' is reserved in Rust: the generated code cannot have a field named '{name}'"
            ),
            hint: format!(
                "rename the parameter (e.g. '{}'), here and where it is used",
                if name == "_" {
                    "p_1".to_string()
                } else {
                    format!("{name}_1")
                }
            ),
        });
    }
    None
}

/// Why a model name cannot name the generated type, if it cannot.
pub fn model_name_problem(name: &str) -> Option<NameProblem> {
    if !is_identifier(name) {
        return Some(NameProblem {
            message: format!("model name '{name}' is not an identifier"),
            hint: "use letters, digits and '_', e.g. tractor_semitrailer".into(),
        });
    }
    let ty = type_name_for(name);
    type_name_problem(&ty).map(|why| NameProblem {
        message: format!("model name '{name}' gives the Rust type name '{ty}', which {why}"),
        hint: "start the name with a letter and avoid Rust keywords, e.g. quarter_car".into(),
    })
}

/// Why `ty` cannot be the generated type's name (`is empty`, `is a keyword`, …), if it cannot.
pub fn type_name_problem(ty: &str) -> Option<&'static str> {
    if ty.is_empty() {
        Some("is empty")
    } else if !is_identifier(ty) || ty.starts_with(|c: char| c.is_ascii_digit()) {
        Some("is not an identifier")
    } else if UNUSABLE.contains(&ty) || KEYWORDS.contains(&ty) {
        Some("is a Rust keyword")
    } else {
        None
    }
}

/// A Rust type name for a model name: `tractor_semitrailer` → `TractorSemitrailer`.
pub fn type_name_for(model: &str) -> String {
    model
        .split('_')
        .filter(|s| !s.is_empty())
        .map(|s| {
            let mut c = s.chars();
            c.next()
                .map_or(String::new(), |f| f.to_ascii_uppercase().to_string() + c.as_str())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_names_rust_cannot_use_are_refused() {
        for bad in ["self", "Self", "super", "crate", "_", "1a", "a-b", ""] {
            assert!(parameter_name_problem(bad).is_some(), "{bad}");
        }
        for good in ["k_s", "type", "async", "gen", "try", "__", "_k", "union", "r"] {
            assert!(parameter_name_problem(good).is_none(), "{good}");
        }
        assert!(needs_raw_identifier("type") && needs_raw_identifier("gen"));
        assert!(!needs_raw_identifier("k_s"));
    }

    #[test]
    fn model_names_must_give_a_type_name() {
        for bad in ["self", "_", "__", "_1", "a b", "Self"] {
            assert!(model_name_problem(bad).is_some(), "{bad}");
        }
        for good in ["quarter_car", "crate", "super", "x_1", "_x", "type"] {
            assert!(model_name_problem(good).is_none(), "{good}");
        }
        assert_eq!(type_name_for("tractor_semitrailer"), "TractorSemitrailer");
    }
}
