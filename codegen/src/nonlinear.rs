//! The time domain's piecewise-linear elements ([`Derivation::nonlinear`]) → the
//! `ridegen_runtime::Nonlinear` impl: the elements' rows and law values as straight-line
//! matrix builders over the parameters (the same emitter as M, C, K), and the laws built from
//! them. The stepping itself is the runtime's (`nonlinear::Fixed`), shared with nothing but the
//! scheme: the generated code evaluates, the runtime solves.

use crate::emit;
use proc_macro2::{Literal, TokenStream};
use quote::quote;
use ridegen_model_spec::derive::{Derivation, NonlinearKind, SymMatrix};
use ridegen_model_spec::symbolic::Expr;

/// Scalar columns before the law's points: `g_x, g_v, k_in, c_in, below, above, threshold`.
const SCALARS: usize = 7;

/// The `Nonlinear` impl of the model type `ty` (and, if it has elements, the inherent
/// builders it calls).
pub(crate) fn emit(
    d: &Derivation,
    ty: &TokenStream,
    params_ty: &TokenStream,
    rt: &TokenStream,
) -> TokenStream {
    let (n, r, o, e) = (
        d.coordinates.len(),
        d.inputs.len(),
        d.outputs.len(),
        d.nonlinear.len(),
    );
    let [nl, rl, ol, el] = [n, r, o, e].map(Literal::usize_unsuffixed);
    let names = d.nonlinear.iter().map(|x| {
        let (name, state) = (Literal::string(&x.name), Literal::string(x.kind.state()));
        quote!((#name, #state))
    });
    let corrected: Vec<TokenStream> = d
        .model
        .outputs
        .iter()
        .enumerate()
        .filter_map(|(oi, out)| {
            let ridegen_model_spec::spec::OutputKind::DynamicTireForce(a) = out.kind else {
                return None;
            };
            let ei = d
                .nonlinear
                .iter()
                .position(|x| x.kind == NonlinearKind::LiftOff(a))?;
            let (oi, ei) = (Literal::usize_unsuffixed(oi), Literal::usize_unsuffixed(ei));
            Some(quote!((#oi, #ei)))
        })
        .collect();
    // A joint force's coefficients of the elements' corrections (`JointForce::corrections`):
    // generated only for a model that has such an output, so the default (from
    // `CORRECTED_OUTPUTS`) serves every other.
    let mut gains = SymMatrix {
        rows: o,
        cols: e,
        entries: vec![Expr::zero(); o * e],
    };
    let mut joint_gains = false;
    for (oi, out) in d.model.outputs.iter().enumerate() {
        match out.kind {
            ridegen_model_spec::spec::OutputKind::DynamicTireForce(a) => {
                if let Some(ei) = d
                    .nonlinear
                    .iter()
                    .position(|x| x.kind == NonlinearKind::LiftOff(a))
                {
                    gains.entries[oi * e + ei] = Expr::one();
                }
            }
            ridegen_model_spec::spec::OutputKind::JointForce(j, c) => {
                let Some(f) = d.joint_forces.iter().find(|f| f.joint == j && f.component == c) else {
                    continue;
                };
                for (ei, g) in f.corrections.iter().enumerate() {
                    if !g.is_zero() {
                        gains.entries[oi * e + ei] = g.clone();
                        joint_gains = true;
                    }
                }
            }
            _ => {}
        }
    }
    let gains_fn = if joint_gains {
        let body = emit::matrix_fn(&gains, o, e, rt);
        quote! {
            fn output_corrections(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #ol, #el> { #body }
        }
    } else {
        quote!()
    };
    let header = quote! {
        const NONLINEAR: [(&'static str, &'static str); #el] = [#(#names),*];
        const CORRECTED_OUTPUTS: &'static [(usize, usize)] = &[#(#corrected),*];
        #gains_fn
    };
    if e == 0 {
        return quote! {
            impl #rt::Nonlinear<#nl, #rl, #ol, 0> for #ty {
                #header
                fn nonlinear_elements(_: &#params_ty) -> ::core::option::Option<#rt::nonlinear::Elements<#nl, 0>> {
                    ::core::option::Option::Some(#rt::nonlinear::Elements { elements: [], reading: [], force: [] })
                }
            }
        };
    }
    let points = d.nonlinear.iter().map(|x| x.points.len()).max().unwrap_or(0);
    let cols = SCALARS + 2 * points;
    let mut scalars = Vec::with_capacity(e * cols);
    for x in &d.nonlinear {
        let (k, c) = x
            .input
            .as_ref()
            .map_or((Expr::zero(), Expr::zero()), |(_, k, c)| (k.clone(), c.clone()));
        scalars.extend([
            x.gain_x.clone(),
            x.gain_v.clone(),
            k,
            c,
            x.below.clone(),
            x.above.clone(),
            x.threshold.clone(),
        ]);
        for i in 0..points {
            match x.points.get(i) {
                Some([y, l]) => scalars.extend([y.clone(), l.clone()]),
                None => scalars.extend([Expr::zero(), Expr::zero()]),
            }
        }
    }
    let matrix = |entries: Vec<Expr>, cols: usize| {
        emit::matrix_fn(
            &SymMatrix {
                rows: e,
                cols,
                entries,
            },
            e,
            cols,
            rt,
        )
    };
    let scalar_fn = matrix(scalars, cols);
    let reading_fn = matrix(d.nonlinear.iter().flat_map(|x| x.reading.clone()).collect(), n);
    let force_fn = matrix(d.nonlinear.iter().flat_map(|x| x.force.clone()).collect(), n);
    let cl = Literal::usize_unsuffixed(cols);
    let statics = d
        .nonlinear
        .iter()
        .any(|x| matches!(x.kind, NonlinearKind::LiftOff(_)));
    let q_s = if statics {
        quote!(let q_s = Self::static_deflection(p)?;)
    } else {
        quote!()
    };
    let elements = d.nonlinear.iter().enumerate().map(|(i, x)| {
        let il = Literal::usize_unsuffixed(i);
        let at = |c: usize| {
            let cl = Literal::usize_unsuffixed(c);
            quote!(s[(#il, #cl)])
        };
        let [gx, gv, k, c, below, above, threshold] = [0, 1, 2, 3, 4, 5, 6].map(at);
        let pts = (0..x.points.len()).map(|j| {
            let (y, l) = (at(SCALARS + 2 * j), at(SCALARS + 2 * j + 1));
            quote!([#y, #l])
        });
        // A tire's static load `P = −k_t J·q_s` (its linear force at the static deflection).
        let offset = match x.kind {
            NonlinearKind::LiftOff(_) => quote!(-(#k) * reading[#il].dot(&q_s)),
            _ => quote!(0.0),
        };
        let input = match &x.input {
            Some((contact, ..)) => {
                let cl = Literal::usize_unsuffixed(*contact);
                quote!(::core::option::Option::Some((#cl, #k, #c)))
            }
            None => quote!(::core::option::Option::None),
        };
        let above_state = x.state_above;
        quote! {
            #rt::nonlinear::Element {
                gain_x: #gx,
                gain_v: #gv,
                offset: #offset,
                input: #input,
                law: #rt::nonlinear::Law::new(&[#(#pts),*], #below, #above)?,
                state_above: #above_state,
                threshold: #threshold,
            }
        }
    });
    let rows = |name: TokenStream| {
        let r = (0..e).map(move |i| {
            let il = Literal::usize_unsuffixed(i);
            quote!(#name.row(#il).transpose())
        });
        quote!([#(#r),*])
    };
    let (reading_rows, force_rows) = (rows(quote!(reading_m)), rows(quote!(force_m)));
    quote! {
        impl #ty {
            /// The nonlinear elements' scalars: `g_x, g_v, k_in, c_in, below, above,
            /// threshold`, then the law's points `(y, λ)`, one row per element.
            pub fn nonlinear_scalars(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #el, #cl> { #scalar_fn }
            /// The nonlinear elements' reading rows `R` over q.
            pub fn nonlinear_reading(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #el, #nl> { #reading_fn }
            /// The nonlinear elements' force rows `F` over q.
            pub fn nonlinear_force(p: &#params_ty) -> #rt::nalgebra::SMatrix<f64, #el, #nl> { #force_fn }
        }

        impl #rt::Nonlinear<#nl, #rl, #ol, #el> for #ty {
            #header
            fn nonlinear_elements(p: &#params_ty) -> ::core::option::Option<#rt::nonlinear::Elements<#nl, #el>> {
                let s = Self::nonlinear_scalars(p);
                let reading_m = Self::nonlinear_reading(p);
                let force_m = Self::nonlinear_force(p);
                let reading: [#rt::nalgebra::SVector<f64, #nl>; #el] = #reading_rows;
                let force: [#rt::nalgebra::SVector<f64, #nl>; #el] = #force_rows;
                #q_s
                ::core::option::Option::Some(#rt::nonlinear::Elements {
                    elements: [#(#elements),*],
                    reading,
                    force,
                })
            }
        }
    }
}
