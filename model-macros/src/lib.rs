//! `ridegen::model!`: a YAML vehicle model becomes a typed, fixed-size Rust model at compile
//! time. This crate only parses the macro input, reads the file and reports errors; the model
//! pipeline is `ridegen-model-spec` and the code is `ridegen-codegen`.
//!
//! ```ignore
//! ridegen::model!(TractorSemitrailer, "models/tractor_semitrailer.yaml");
//! ridegen::model!(Quarter, yaml = r#"model: quarter ... "#);
//! // In a `no_std` crate that depends on ridegen-macros and ridegen-runtime only:
//! ridegen_macros::model!(Quarter, "quarter.yaml", runtime = ridegen_runtime);
//! ```
//!
//! The path is resolved against `CARGO_MANIFEST_DIR`; the expansion `include_bytes!`s the file
//! so cargo rebuilds when it changes. Every model error becomes one compile error spanned at the
//! path literal, carrying the YAML file, line, column, key path and hint.

use proc_macro::TokenStream;
use proc_macro2::Span;
use quote::quote;
use ridegen_model_spec::diagnostics::Diagnostics;
use ridegen_model_spec::spec::LoadError;
use syn::parse::{Parse, ParseStream};
use syn::{Ident, LitStr, Token};

struct Input {
    name: Ident,
    source: Source,
    /// `runtime = path`: where the generated code finds the runtime crate (default
    /// `::ridegen::runtime`; `ridegen_runtime` for `no_std` users of the runtime alone).
    runtime: Option<syn::Path>,
}

enum Source {
    File(LitStr),
    Inline(LitStr),
}

impl Parse for Input {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let name: Ident = input.parse()?;
        input.parse::<Token![,]>()?;
        let source = if input.peek(Ident) {
            let key: Ident = input.parse()?;
            if key != "yaml" {
                return Err(syn::Error::new(
                    key.span(),
                    "expected a path string or `yaml = \"...\"`",
                ));
            }
            input.parse::<Token![=]>()?;
            Source::Inline(input.parse()?)
        } else {
            Source::File(input.parse()?)
        };
        let mut runtime = None;
        while input.parse::<Option<Token![,]>>()?.is_some() && !input.is_empty() {
            let key: Ident = input.parse()?;
            if key != "runtime" {
                return Err(syn::Error::new(
                    key.span(),
                    "unknown option; the only option is `runtime = path`",
                ));
            }
            input.parse::<Token![=]>()?;
            runtime = Some(input.parse()?);
        }
        Ok(Input {
            name,
            source,
            runtime,
        })
    }
}

/// Generates a ride model type from a YAML model: `model!(Name, "path.yaml")` or
/// `model!(Name, yaml = "...")`. See the crate docs.
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream {
    let input = syn::parse_macro_input!(input as Input);
    match expand(&input) {
        Ok(ts) => ts.into(),
        Err(e) => e.to_compile_error().into(),
    }
}

fn expand(input: &Input) -> syn::Result<proc_macro2::TokenStream> {
    let (text, file_label, tracked, span, inline_at) = match &input.source {
        Source::File(lit) => {
            let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
            let path = std::path::Path::new(&dir).join(lit.value());
            let text = ridegen_model_spec::source::read_source(&path).map_err(|e| {
                syn::Error::new(
                    lit.span(),
                    // The input policy's message names the file and what is wrong with it.
                    match &e.hint {
                        Some(h) => format!(
                            "model file: {}\n  = hint: {h}; the path is relative to the crate's CARGO_MANIFEST_DIR ({dir})",
                            e.message
                        ),
                        None => format!(
                            "model file: {}\n  = hint: the path is relative to the crate's CARGO_MANIFEST_DIR ({dir})",
                            e.message
                        ),
                    },
                )
            })?;
            (
                text,
                lit.value(),
                Some(path.display().to_string()),
                lit.span(),
                None,
            )
        }
        Source::Inline(lit) => {
            // Diagnostics name the Rust file and count lines from it: the literal's own line
            // and column, shifted past its opening quote (`"`, `r"`, `r#"`, …).
            let at = lit.span().unwrap();
            let token = lit.token().to_string();
            let prefix = token.find('"').map_or(1, |i| i + 1);
            let label = format!("{} (inline YAML)", at.file());
            (
                lit.value(),
                label,
                None,
                lit.span(),
                Some((at.line(), at.column() + prefix)),
            )
        }
    };
    // Line `l`, column `c` of the YAML text is line `line + l − 1` of the Rust file, and on
    // the literal's first line, column `column + c − 1` (exact for raw strings; escapes in a
    // plain string shift columns after them).
    let relocate = |mut d: Diagnostics| -> Diagnostics {
        if let Some((line, column)) = inline_at {
            for item in &mut d.items {
                if item.pos.line >= 1 {
                    if item.pos.line == 1 {
                        item.pos.column += column as u64 - 1;
                    }
                    item.pos.line += line as u64 - 1;
                }
            }
        }
        d
    };
    let model = ridegen_model_spec::spec::load(&text, &file_label).map_err(|e| match e {
        LoadError::Invalid(d) => error(span, &relocate(d).to_string()),
        other => error(span, &other.to_string()),
    })?;
    let derivation =
        ridegen_model_spec::derive::derive(&model).map_err(|d| error(span, &relocate(d).to_string()))?;
    let mut options = ridegen_codegen::Options::default();
    if let Some(path) = &input.runtime {
        options.runtime_path = quote!(#path);
    }
    let code = ridegen_codegen::generate(&derivation, &input.name.to_string(), &options)
        .map_err(|e| error(span, &e.to_string()))?;
    let track = tracked.map(|p| {
        quote!(
            const _: &[u8] = include_bytes!(#p);
        )
    });
    Ok(quote! {
        #track
        #code
    })
}

fn error(span: Span, message: &str) -> syn::Error {
    syn::Error::new(span, format!("ridegen model error:\n{message}"))
}
