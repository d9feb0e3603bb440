//! The Rust module: tokens built with `quote` (what the proc-macro expands to),
//! and with the `render` feature a formatted file for `generated/src/`.

use crate::emit::{Function, arg_name, description, functions, uses};
use crate::lagrange::Dynamics;
use crate::program::{Arg, Id, Node, Program, Programs};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

/// The module's items (without a `mod` wrapper); the API mirrors the C header.
pub fn tokens(d: &Dynamics, p: &Programs) -> TokenStream {
    let m = &d.model;
    let nq = m.generalized.len();
    let nr = m.prescribed.len();
    let na = m.inputs.len();
    let nk = p.coefficients.len();
    let docs: Vec<String> = description(d, p)
        .into_iter()
        .map(|l| format!(" {l}"))
        .collect();
    let (nq, nr, na, nk) = (
        Literal::usize_unsuffixed(nq),
        Literal::usize_unsuffixed(nr),
        Literal::usize_unsuffixed(na),
        Literal::usize_unsuffixed(nk),
    );
    let field_names: Vec<Ident> = m
        .parameters
        .iter()
        .map(|p| Ident::new(&p.name, Span::call_site()))
        .collect();
    let field_docs: Vec<String> = m
        .parameters
        .iter()
        .map(|p| format!(" {} [{}]", p.description, p.unit))
        .collect();
    let values: Vec<Literal> = m
        .parameters
        .iter()
        .map(|p| Literal::f64_suffixed(p.value))
        .collect();
    let coeffs_body = body(d, &p.coeffs, &[]);
    let fns = functions(p).map(|f| function(d, &f));
    quote! {
        #(#![doc = #docs])*
        // Parameter names follow the model file (`I1`), not Rust's case conventions.
        #![allow(non_snake_case)]

        /// Number of generalized coordinates `q`.
        pub const NQ: usize = #nq;
        /// Number of prescribed coordinates `r`.
        pub const NR: usize = #nr;
        /// Number of inputs `a`.
        pub const NA: usize = #na;
        /// Number of lumped coefficients `k`.
        pub const NK: usize = #nk;

        /// The physical parameters.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params<T> {
            #(#[doc = #field_docs] pub #field_names: T,)*
        }

        /// The model file's parameter values.
        pub const PARAMS: Params<f64> = Params { #(#field_names: #values,)* };

        impl<T: ::nalgebra::RealField + Copy> Params<T> {
            /// Converts parameters given in `f64` (e.g. [`PARAMS`]).
            pub fn from_f64(p: &Params<f64>) -> Self {
                Params { #(#field_names: ::nalgebra::convert(p.#field_names),)* }
            }
        }

        impl From<Params<f64>> for Params<f32> {
            fn from(p: Params<f64>) -> Self {
                Params::from_f64(&p)
            }
        }

        /// The lumped coefficients `k`, computed once per parameter set by [`coeffs`].
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Coeffs<T> {
            /// `k[i]`.
            pub k: [T; NK],
        }

        /// The lumped coefficients from the physical parameters.
        pub fn coeffs<T: ::nalgebra::RealField + Copy>(p: &Params<T>) -> Coeffs<T> {
            #coeffs_body
        }

        #(#fns)*
    }
}

fn function(d: &Dynamics, f: &Function) -> TokenStream {
    let name = format_ident!("{}", f.name);
    let doc = format!(" {}.", f.doc);
    let args = f.inputs.iter().map(|&a| {
        let n = format_ident!("{}", arg_name(a));
        let len = dim(a);
        quote!(#n: &::nalgebra::SVector<T, #len>)
    });
    let outs: Vec<TokenStream> = f
        .program
        .outputs
        .iter()
        .map(|o| match o.name {
            "M" => quote!(::nalgebra::SMatrix<T, NQ, NQ>),
            "G" => quote!(::nalgebra::SMatrix<T, NQ, NA>),
            _ => quote!(::nalgebra::SVector<T, NQ>),
        })
        .collect();
    let ret = if outs.len() == 1 {
        quote!(#(#outs)*)
    } else {
        quote!((#(#outs),*))
    };
    let unused: Vec<Arg> = f
        .inputs
        .iter()
        .copied()
        .filter(|&a| !uses(f.program, a))
        .collect();
    let body = body(d, f.program, &unused);
    quote! {
        #[doc = #doc]
        pub fn #name<T: ::nalgebra::RealField + Copy>(k: &Coeffs<T>, #(#args),*) -> #ret {
            #body
        }
    }
}

fn dim(a: Arg) -> TokenStream {
    match a {
        Arg::Q | Arg::Qd | Arg::Qdd => quote!(NQ),
        Arg::R | Arg::Rd => quote!(NR),
        _ => quote!(NA),
    }
}

/// An operand of a statement, written into the statement's tokens directly
/// (building and cloning a `TokenStream` per operand is what made emission slow).
#[derive(Clone)]
enum Operand {
    /// A temporary `tN`.
    Temp(Ident),
    /// `p.m1`, `k.k[3]`, `q[1]`: an argument element.
    Field(Ident, Ident),
    Index(Ident, Option<Ident>, Literal),
    /// `::nalgebra::convert::<f64, T>(0.5f64)`.
    Const(Literal),
}

impl quote::ToTokens for Operand {
    fn to_tokens(&self, out: &mut TokenStream) {
        match self {
            Operand::Temp(t) => t.to_tokens(out),
            Operand::Field(a, f) => {
                quote::quote_spanned!(Span::call_site() => #a.#f).to_tokens(out)
            }
            Operand::Index(a, None, i) => quote!(#a[#i]).to_tokens(out),
            Operand::Index(a, Some(f), i) => quote!(#a.#f[#i]).to_tokens(out),
            Operand::Const(x) => quote!(::nalgebra::convert::<f64, T>(#x)).to_tokens(out),
        }
    }
}

fn body(d: &Dynamics, prog: &Program, unused: &[Arg]) -> TokenStream {
    let live = prog.live();
    let mut names: Vec<Option<Operand>> = vec![None; prog.nodes().len()];
    let mut out = TokenStream::new();
    for &a in unused {
        let n = format_ident!("{}", arg_name(a));
        out.extend(quote!(let _ = #n;));
    }
    let ident = |s: &str| Ident::new(s, Span::call_site());
    let k = ident("k");
    let mut next = 0usize;
    for (i, node) in prog.nodes().iter().enumerate() {
        let n = |id: Id| names[id.0 as usize].clone().expect("operands come first");
        let stmt = |t: &Ident, expr: TokenStream| quote!(let #t = #expr;);
        let t = format_ident!("t{}", next);
        let tokens = match *node {
            Node::Input(Arg::Param, j) => {
                names[i] = Some(Operand::Field(
                    ident("p"),
                    ident(&d.model.parameters[j as usize].name),
                ));
                continue;
            }
            Node::Input(Arg::Coeff, j) => {
                names[i] = Some(Operand::Index(
                    k.clone(),
                    Some(k.clone()),
                    Literal::u32_unsuffixed(j),
                ));
                continue;
            }
            Node::Input(a, j) => {
                names[i] = Some(Operand::Index(
                    ident(arg_name(a)),
                    None,
                    Literal::u32_unsuffixed(j),
                ));
                continue;
            }
            Node::Const(num, den) => {
                names[i] = Some(Operand::Const(Literal::f64_suffixed(
                    num as f64 / den as f64,
                )));
                continue;
            }
            _ if !live[i] => continue,
            Node::Add(a, b) => {
                let (a, b) = (n(a), n(b));
                stmt(&t, quote!(#a + #b))
            }
            Node::Sub(a, b) => {
                let (a, b) = (n(a), n(b));
                stmt(&t, quote!(#a - #b))
            }
            Node::Mul(a, b) => {
                let (a, b) = (n(a), n(b));
                stmt(&t, quote!(#a * #b))
            }
            Node::Neg(a) => {
                let a = n(a);
                stmt(&t, quote!(-#a))
            }
            Node::Sin(a) => {
                let a = n(a);
                stmt(&t, quote!(#a.sin()))
            }
            Node::Cos(a) => {
                let a = n(a);
                stmt(&t, quote!(#a.cos()))
            }
        };
        out.extend(tokens);
        names[i] = Some(Operand::Temp(t));
        next += 1;
    }
    let results: Vec<TokenStream> = prog
        .outputs
        .iter()
        .map(|o| {
            let vals = o
                .values
                .iter()
                .map(|v| names[v.0 as usize].clone().expect("outputs are built"));
            match o.name {
                "k" => quote!(Coeffs { k: [#(#vals),*] }),
                "M" => quote!(::nalgebra::SMatrix::<T, NQ, NQ>::from_row_slice(&[#(#vals),*])),
                "G" => quote!(::nalgebra::SMatrix::<T, NQ, NA>::from_row_slice(&[#(#vals),*])),
                _ => quote!(::nalgebra::SVector::<T, NQ>::from_column_slice(&[#(#vals),*])),
            }
        })
        .collect();
    if results.len() == 1 {
        out.extend(results);
    } else {
        out.extend(quote!((#(#results),*)));
    }
    out
}

/// The formatted file `generated/src/<model>.rs`: the provenance comment, then the
/// module's items through `syn` (which doubles as a check that the tokens are
/// valid Rust) and `prettyplease`.
#[cfg(feature = "render")]
pub fn render(d: &Dynamics, p: &Programs, provenance: &crate::generate::Provenance) -> String {
    let file: syn::File = syn::parse2(tokens(d, p)).expect("the emitter produces valid Rust");
    let [l1, l2] = provenance.lines();
    format!("// {l1}\n// {l2}\n\n{}", prettyplease::unparse(&file))
}
