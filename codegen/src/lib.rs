//! # ridegen-codegen
//!
//! Turns a [`Derivation`] into Rust: a parameter struct, fixed-size matrix builders with common
//! subexpressions hoisted, output maps, and a structure-specialised solver for the dynamic
//! stiffness `K − ω²M + iωC`, all implementing `ridegen_runtime::Model`. A plain library over
//! proc_macro2 (as pest_generator is), so it is unit-tested without a compiler and also
//! drives `ridegen generate`; the proc macro is a few lines around it.
//!
//! Generated code refers to the runtime through a configurable path
//! ([`Options::runtime_path`], `::ridegen::runtime` by default) and uses only `core`
//! arithmetic, so it builds under `#![no_std]`.

mod emit;
mod nonlinear;
mod solver;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use ridegen_model_spec::derive::{Derivation, SymMatrix};
use ridegen_model_spec::spec::names;

pub use solver::{EliminationPlan, elimination_plan};

/// Code generation options.
#[derive(Debug, Clone)]
pub struct Options {
    /// Path of the runtime crate in the generated code.
    pub runtime_path: TokenStream,
    /// Emit the structure-specialised `solve_dynamic` (otherwise the runtime's LU default).
    pub specialised_solver: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            runtime_path: quote!(::ridegen::runtime),
            specialised_solver: true,
        }
    }
}

/// Why code could not be generated.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CodegenError(pub String);

impl std::fmt::Display for CodegenError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CodegenError {}

/// A parameter's field name: the rule is model-spec's (`spec::names`), which loading applies
/// too, so a model `check` accepts always generates.
fn ident(name: &str) -> Result<Ident, CodegenError> {
    if let Some(problem) = names::parameter_name_problem(name) {
        return Err(CodegenError(format!("{}; {}", problem.message, problem.hint)));
    }
    Ok(if names::needs_raw_identifier(name) {
        Ident::new_raw(name, Span::call_site())
    } else {
        Ident::new(name, Span::call_site())
    })
}

fn strs(names: impl Iterator<Item = String>) -> TokenStream {
    let lits = names.map(|n| Literal::string(&n));
    quote!([#(#lits),*])
}

/// Generates the model type `type_name`, its `<type_name>Params` and the `Model` impl.
pub fn generate(d: &Derivation, type_name: &str, options: &Options) -> Result<TokenStream, CodegenError> {
    let rt = &options.runtime_path;
    if let Some(why) = names::type_name_problem(type_name) {
        return Err(CodegenError(format!(
            "'{type_name}' cannot name the generated type: it {why}"
        )));
    }
    let ty = Ident::new(type_name, Span::call_site());
    let params_ty = format_ident!("{}Params", ty);
    let n = d.coordinates.len();
    let r = d.inputs.len();
    let o = d.outputs.len();
    let (nl, rl, ol) = (
        Literal::usize_unsuffixed(n),
        Literal::usize_unsuffixed(r),
        Literal::usize_unsuffixed(o),
    );
    let n2l = Literal::usize_unsuffixed(2 * n);

    // Parameter struct.
    let params = &d.model.parameters;
    let mut fields = Vec::new();
    let mut defaults = Vec::new();
    let mut names = Vec::new();
    for p in params {
        let id = ident(&p.name)?;
        let mut doc = format!(" {}", p.description.clone().unwrap_or_else(|| p.name.clone()));
        doc.push_str(&format!(" [{}]", p.dimension.si_unit()));
        if let Some(s) = &p.source {
            doc.push_str(&format!(" — source: {s}"));
        }
        if p.assumed {
            doc.push_str(" — assumed");
            if let Some(n) = &p.note {
                doc.push_str(&format!(": {n}"));
            }
        }
        if !p.value.is_finite() {
            return Err(CodegenError(format!(
                "parameter '{}' has the value {}, which is not a finite number",
                p.name, p.value
            )));
        }
        let value = Literal::f64_suffixed(p.value);
        fields.push(quote!(#[doc = #doc] pub #id: f64));
        defaults.push(quote!(#id: #value));
        names.push((p.name.clone(), id));
    }
    let pcount = Literal::usize_unsuffixed(params.len());
    let name_lits: Vec<Literal> = names.iter().map(|(n, _)| Literal::string(n)).collect();
    let name_ids: Vec<&Ident> = names.iter().map(|(_, i)| i).collect();
    let params_doc = format!(
        " Parameters of the `{}` model (SI units), defaults from the model file.",
        d.model.name
    );

    let coords = strs(d.coordinates.iter().map(|c| c.name.clone()));
    let inputs = strs(d.inputs.iter().map(|c| c.name.clone()));
    let outputs = strs(d.outputs.iter().map(|c| c.name.clone()));
    let model_name = Literal::string(&d.model.name);

    let mat = |m: &SymMatrix, rows: usize, cols: usize| -> TokenStream { emit::matrix_fn(m, rows, cols, rt) };
    let mass = mat(&d.mass, n, n);
    let damping = mat(&d.damping, n, n);
    let stiffness = mat(&d.stiffness, n, n);
    let kq = mat(&d.input_stiffness, n, r);
    let cq = mat(&d.input_damping, n, r);
    let row_matrix =
        |pick: &dyn Fn(usize) -> Vec<ridegen_model_spec::symbolic::Expr>, cols: usize| -> TokenStream {
            let entries: Vec<_> = (0..o).flat_map(pick).collect();
            let m = SymMatrix {
                rows: o,
                cols,
                entries,
            };
            emit::matrix_fn(&m, o, cols, rt)
        };
    let out_q = row_matrix(&|i| d.outputs[i].displacement.clone(), n);
    let out_v = row_matrix(&|i| d.outputs[i].velocity.clone(), n);
    let out_a = row_matrix(&|i| d.outputs[i].acceleration.clone(), n);
    let out_r = row_matrix(&|i| d.outputs[i].road.clone(), r);
    let out_rv = row_matrix(&|i| d.outputs[i].road_rate.clone(), r);
    let gravity = emit::matrix_fn(
        &SymMatrix {
            rows: n,
            cols: 1,
            entries: d.gravity_force.clone(),
        },
        n,
        1,
        rt,
    );
    let solver = if options.specialised_solver {
        let plan = solver::elimination_plan(d);
        let body = solver::emit_solver(&plan, rt);
        let needed_body = solver::emit_solver_needed(&plan, rt);
        let factor = solver::emit_dynamic_factor(&plan, rt);
        let solve = solver::emit_dynamic_solve(&plan);
        let factor_x4 = kernel(
            rt,
            &quote!(factor_dynamic_x4),
            &[
                (quote!(matrices), Arg::Ref(quote!(#rt::Matrices<#nl, #rl>))),
                (quote!(omega), Arg::Val(quote!(#rt::lanes::F64x4))),
                (quote!(factor), Arg::Mut(quote!(#rt::model::DynamicFactorX4<#nl>))),
            ],
            &quote!(bool),
            &solver::emit_dynamic_factor_x4(&plan, rt),
        );
        let solve_x4 = kernel(
            rt,
            &quote!(solve_factored_x4),
            &[
                (quote!(factor), Arg::Ref(quote!(#rt::model::DynamicFactorX4<#nl>))),
                (quote!(b), Arg::Mut(quote!([#rt::lanes::C64x4; #nl]))),
                (quote!(needed), Arg::Ref(quote!([bool; #nl]))),
            ],
            &quote!(()),
            &solver::emit_dynamic_solve_x4(&plan),
        );
        let respond_x4 = kernel(
            rt,
            &quote!(respond_x4),
            &[
                (quote!(matrices), Arg::Ref(quote!(#rt::Matrices<#nl, #rl>))),
                (quote!(maps), Arg::Ref(quote!(#rt::OutputMaps<#nl, #rl, #ol>))),
                (quote!(factor), Arg::Ref(quote!(#rt::model::DynamicFactorX4<#nl>))),
                (quote!(omega), Arg::Val(quote!(#rt::lanes::F64x4))),
                (quote!(inputs), Arg::Ref(quote!([#rt::lanes::C64x4; #rl]))),
                (quote!(needed), Arg::Ref(quote!([bool; #nl]))),
                (quote!(indices), Arg::Ref(quote!([usize]))),
                (quote!(out), Arg::Mut(quote!([#rt::lanes::C64x4]))),
            ],
            &quote!(()),
            &solver::emit_respond_x4(d, &plan, rt),
        );
        quote! {
            fn solve_dynamic(
                matrices: &#rt::Matrices<#nl, #rl>,
                omega: f64,
                b: &mut #rt::nalgebra::SVector<#rt::nalgebra::Complex<f64>, #nl>,
            ) -> bool {
                #body
            }
            fn solve_dynamic_needed(
                matrices: &#rt::Matrices<#nl, #rl>,
                omega: f64,
                b: &mut #rt::nalgebra::SVector<#rt::nalgebra::Complex<f64>, #nl>,
                needed: &[bool; #nl],
            ) -> bool {
                #needed_body
            }
            fn factor_dynamic(
                matrices: &#rt::Matrices<#nl, #rl>,
                omega: f64,
                factor: &mut #rt::model::DynamicFactor<#nl>,
            ) -> bool {
                #factor
            }
            fn solve_factored(
                factor: &#rt::model::DynamicFactor<#nl>,
                b: &mut #rt::nalgebra::SVector<#rt::nalgebra::Complex<f64>, #nl>,
                needed: &[bool; #nl],
            ) {
                #solve
            }

            #factor_x4

            #solve_x4

            #respond_x4
        }
    } else {
        quote!()
    };
    let input_rhs = solver::emit_input_rhs(d, rt);
    let input_rhs_x4 = kernel(
        rt,
        &quote!(input_rhs_x4),
        &[
            (quote!(matrices), Arg::Ref(quote!(#rt::Matrices<#nl, #rl>))),
            (quote!(omega), Arg::Val(quote!(#rt::lanes::F64x4))),
            (quote!(inputs), Arg::Ref(quote!([#rt::lanes::C64x4; #rl]))),
        ],
        &quote!([#rt::lanes::C64x4; #nl]),
        &solver::emit_input_rhs_x4(d, rt),
    );
    let outputs_x4 = kernel(
        rt,
        &quote!(outputs_x4),
        &[
            (quote!(maps), Arg::Ref(quote!(#rt::OutputMaps<#nl, #rl, #ol>))),
            (quote!(indices), Arg::Ref(quote!([usize]))),
            (quote!(omega), Arg::Val(quote!(#rt::lanes::F64x4))),
            (quote!(x), Arg::Ref(quote!([#rt::lanes::C64x4; #nl]))),
            (quote!(inputs), Arg::Ref(quote!([#rt::lanes::C64x4; #rl]))),
            (quote!(out), Arg::Mut(quote!([#rt::lanes::C64x4]))),
        ],
        &quote!(()),
        &solver::emit_outputs_x4(d, rt),
    );
    let plan = solver::elimination_plan(d);
    let real_factor = solver::emit_real_factor(&plan, rt);
    let real_solve = solver::emit_real_solve(&plan);
    let apply_mass = solver::emit_sym_matvec(&plan.mass, &quote!(mass), n, rt);
    let apply_damping = solver::emit_sym_matvec(&plan.damping, &quote!(damping), n, rt);
    let input_force = solver::emit_input_force(d, rt);
    let effective_force = solver::emit_effective_force(d, &plan, rt);
    let output_real = solver::emit_output_real(d);
    let output_fn = solver::emit_output(d, rt);
    let nonlinear_impl = nonlinear::emit(d, &quote!(#ty), &quote!(#params_ty), rt);
    let type_doc = format!(
        " The `{}` ride model: {n} coordinates, {r} road inputs, {o} outputs. Generated by ridegen from the model file; see `{}Params` for its parameters.",
        d.model.name, ty
    );

    Ok(quote! {
        #[doc = #params_doc]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #params_ty {
            #(#fields,)*
        }

        impl ::core::default::Default for #params_ty {
            fn default() -> Self {
                Self { #(#defaults,)* }
            }
        }

        impl #params_ty {
            /// Parameter names, in declared order.
            pub const NAMES: [&'static str; #pcount] = [#(#name_lits),*];

            /// Sets a parameter by name (SI value).
            pub fn set(&mut self, name: &str, value: f64) -> ::core::result::Result<(), #rt::model::UnknownParameter> {
                match name {
                    #(#name_lits => self.#name_ids = value,)*
                    _ => return ::core::result::Result::Err(#rt::model::UnknownParameter),
                }
                ::core::result::Result::Ok(())
            }

            /// A parameter's value by name.
            pub fn get(&self, name: &str) -> ::core::option::Option<f64> {
                match name {
                    #(#name_lits => ::core::option::Option::Some(self.#name_ids),)*
                    _ => ::core::option::Option::None,
                }
            }
        }

        #[doc = #type_doc]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
        pub struct #ty;

        impl #ty {
            /// Degrees of freedom N.
            pub const DOF: usize = #nl;
            /// Road inputs R.
            pub const INPUTS: usize = #rl;
            /// Outputs O.
            pub const OUTPUTS: usize = #ol;

            /// M.
            pub fn mass(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #nl, #nl> { #mass }
            /// C.
            pub fn damping(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #nl, #nl> { #damping }
            /// K.
            pub fn stiffness(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #nl, #nl> { #stiffness }
            /// Kq.
            pub fn input_stiffness(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #nl, #rl> { #kq }
            /// Cq.
            pub fn input_damping(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #nl, #rl> { #cq }
            /// Output coefficients of q.
            pub fn output_displacement(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #ol, #nl> { #out_q }
            /// Output coefficients of q̇.
            pub fn output_velocity(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #ol, #nl> { #out_v }
            /// Output coefficients of q̈.
            pub fn output_acceleration(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #ol, #nl> { #out_a }
            /// Output coefficients of r.
            pub fn output_road(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #ol, #rl> { #out_r }
            /// Output coefficients of ṙ.
            pub fn output_road_rate(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #ol, #rl> { #out_rv }
            /// Generalised gravity force.
            pub fn gravity(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #nl, 1> { #gravity }

            /// Undamped natural frequencies (rad/s, ascending) and M-orthonormal shapes
            /// (columns), fixed-size; `None` if M is not positive definite.
            pub fn undamped_modes(
                matrices: &#rt::Matrices<#nl, #rl>,
            ) -> ::core::option::Option<(#rt::nalgebra::SVector<f64, #nl>, #rt::nalgebra::SMatrix<f64, #nl, #nl>)> {
                #rt::fixed_modes::undamped::<#nl>(&matrices.mass, &matrices.stiffness)
            }

            /// Static equilibrium under gravity, `K q_s = f_g`, from the unloaded geometry
            /// (m or rad per coordinate). `None` if K is not positive definite (a free
            /// fore-aft coordinate, or a mechanism at these parameters).
            pub fn static_deflection(
                p: &#params_ty,
            ) -> ::core::option::Option<#rt::nalgebra::SVector<f64, #nl>> {
                let k = Self::stiffness(p);
                let factor = <Self as #rt::Model<#nl, #rl, #ol>>::factor_symmetric(&k)?;
                let mut q = Self::gravity(p);
                <Self as #rt::Model<#nl, #rl, #ol>>::solve_symmetric(&factor, &mut q);
                ::core::option::Option::Some(q)
            }

            /// The 2N damped poles (eigenvalues of the state matrix), fixed-size.
            pub fn poles(
                matrices: &#rt::Matrices<#nl, #rl>,
            ) -> ::core::option::Option<[#rt::nalgebra::Complex<f64>; #n2l]> {
                #rt::fixed_modes::poles::<#nl, #rl, #n2l>(matrices)
            }
        }

        impl #rt::Model<#nl, #rl, #ol> for #ty {
            type Params = #params_ty;
            const NAME: &'static str = #model_name;
            const COORDINATES: [&'static str; #nl] = #coords;
            const INPUTS: [&'static str; #rl] = #inputs;
            const OUTPUTS: [&'static str; #ol] = #outputs;

            fn matrices(p: &#params_ty) -> #rt::Matrices<#nl, #rl> {
                #rt::Matrices {
                    mass: Self::mass(p),
                    damping: Self::damping(p),
                    stiffness: Self::stiffness(p),
                    input_stiffness: Self::input_stiffness(p),
                    input_damping: Self::input_damping(p),
                }
            }

            fn output_maps(p: &#params_ty) -> #rt::OutputMaps<#nl, #rl, #ol> {
                #rt::OutputMaps {
                    displacement: Self::output_displacement(p),
                    velocity: Self::output_velocity(p),
                    acceleration: Self::output_acceleration(p),
                    road: Self::output_road(p),
                    road_rate: Self::output_road_rate(p),
                }
            }

            fn gravity_force(p: &#params_ty) -> #rt::nalgebra::SVector<f64, #nl> {
                Self::gravity(p)
            }

            #solver

            fn input_rhs(
                matrices: &#rt::Matrices<#nl, #rl>,
                omega: f64,
                inputs: &[#rt::nalgebra::Complex<f64>; #rl],
            ) -> #rt::nalgebra::SVector<#rt::nalgebra::Complex<f64>, #nl> {
                #input_rhs
            }

            #input_rhs_x4

            #outputs_x4

            fn apply_mass(
                matrices: &#rt::Matrices<#nl, #rl>,
                x: &#rt::nalgebra::SVector<f64, #nl>,
            ) -> #rt::nalgebra::SVector<f64, #nl> {
                #apply_mass
            }

            fn apply_damping(
                matrices: &#rt::Matrices<#nl, #rl>,
                x: &#rt::nalgebra::SVector<f64, #nl>,
            ) -> #rt::nalgebra::SVector<f64, #nl> {
                #apply_damping
            }

            fn input_force(
                matrices: &#rt::Matrices<#nl, #rl>,
                r: &[f64; #rl],
                rd: &[f64; #rl],
            ) -> #rt::nalgebra::SVector<f64, #nl> {
                #input_force
            }

            // Inlined into the stepper, so a step's force, solve and update stay in
            // registers instead of passing through memory between calls.
            #[inline(always)]
            #[allow(clippy::too_many_arguments)]
            fn effective_force(
                matrices: &#rt::Matrices<#nl, #rl>,
                m: &[f64; 3],
                c: &[f64; 3],
                q: &#rt::nalgebra::SVector<f64, #nl>,
                v: &#rt::nalgebra::SVector<f64, #nl>,
                a: &#rt::nalgebra::SVector<f64, #nl>,
                r: &[f64; #rl],
                rd: &[f64; #rl],
            ) -> #rt::nalgebra::SVector<f64, #nl> {
                #effective_force
            }

            fn factor_symmetric(
                a: &#rt::nalgebra::SMatrix<f64, #nl, #nl>,
            ) -> ::core::option::Option<#rt::model::SymmetricFactor<#nl>> {
                #real_factor
            }

            #[inline(always)]
            fn solve_symmetric(
                factor: &#rt::model::SymmetricFactor<#nl>,
                b: &mut #rt::nalgebra::SVector<f64, #nl>,
            ) {
                #real_solve
            }

            fn output_real(
                maps: &#rt::OutputMaps<#nl, #rl, #ol>,
                index: usize,
                q: &#rt::nalgebra::SVector<f64, #nl>,
                v: &#rt::nalgebra::SVector<f64, #nl>,
                a: &#rt::nalgebra::SVector<f64, #nl>,
                r: &[f64; #rl],
                rd: &[f64; #rl],
            ) -> f64 {
                #output_real
            }

            fn output(
                maps: &#rt::OutputMaps<#nl, #rl, #ol>,
                index: usize,
                omega: f64,
                x: &#rt::nalgebra::SVector<#rt::nalgebra::Complex<f64>, #nl>,
                inputs: &[#rt::nalgebra::Complex<f64>; #rl],
            ) -> #rt::nalgebra::Complex<f64> {
                #output_fn
            }
        }

        #nonlinear_impl
    })
}

/// How a [`kernel`] argument is passed.
enum Arg {
    /// `&T`.
    Ref(TokenStream),
    /// `&mut T`.
    Mut(TokenStream),
    /// `T` by value.
    Val(TokenStream),
}

/// A four-lane `Model` method `name(args…, isa) -> output` whose body is a
/// `ridegen_runtime::lanes::Kernel`: the arguments are moved into a local struct whose
/// `#[inline(always)]` `run` holds `body` (with the arguments in scope by name), and
/// `lanes::run` instantiates it for the requested instruction set. The body is written once;
/// the AVX2 and the baseline builds are two instantiations of it.
fn kernel(
    rt: &TokenStream,
    name: &TokenStream,
    args: &[(TokenStream, Arg)],
    output: &TokenStream,
    body: &TokenStream,
) -> TokenStream {
    let names: Vec<&TokenStream> = args.iter().map(|(n, _)| n).collect();
    let (params, fields): (Vec<TokenStream>, Vec<TokenStream>) = args
        .iter()
        .map(|(_, a)| match a {
            Arg::Ref(t) => (quote!(&#t), quote!(&'a #t)),
            Arg::Mut(t) => (quote!(&mut #t), quote!(&'a mut #t)),
            Arg::Val(t) => (quote!(#t), quote!(#t)),
        })
        .unzip();
    let ret = if output.to_string() == "()" {
        quote!()
    } else {
        quote!(-> #output)
    };
    quote! {
        fn #name(#(#names: #params,)* isa: #rt::lanes::Isa) #ret {
            struct Kernel<'a> {
                #(#names: #fields,)*
            }
            impl #rt::lanes::Kernel for Kernel<'_> {
                type Output = #output;
                #[inline(always)]
                fn run(self) #ret {
                    let Kernel { #(#names,)* } = self;
                    #body
                }
            }
            #rt::lanes::run(isa, Kernel { #(#names,)* })
        }
    }
}

/// [`generate`], formatted as a Rust source file (prettyplease) for inspection and review.
pub fn generate_pretty(d: &Derivation, type_name: &str, options: &Options) -> Result<String, CodegenError> {
    let tokens = generate(d, type_name, options)?;
    let text = tokens.to_string();
    let file: syn::File = syn::parse2(tokens)
        .map_err(|e| CodegenError(format!("generated code does not parse: {e}\n{text}")))?;
    Ok(prettyplease::unparse(&file))
}

/// A Rust type name for a model name: `tractor_semitrailer` → `TractorSemitrailer` (the rule
/// loading checks model names with).
pub fn type_name_for(model: &str) -> String {
    names::type_name_for(model)
}
