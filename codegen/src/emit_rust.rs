//! The Rust module: tokens built with `quote` (what the proc-macro expands to),
//! and with the `render` feature a formatted file for `generated/src/`.

use crate::emit::{Function, arg_name, description, functions, trig_pairs, uses};
use crate::lagrange::Dynamics;
use crate::program::{Arg, Id, Node, Program, Programs};
use crate::trig::{self, TrigMode};
use proc_macro2::{Delimiter, Group, Ident, Literal, Punct, Spacing, Span, TokenStream, TokenTree};
use quote::{format_ident, quote};

/// The module's items (without a `mod` wrapper); the API mirrors the C header.
pub fn tokens(d: &Dynamics, p: &Programs, trig: TrigMode) -> TokenStream {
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
    let inline_trig = if trig == TrigMode::Inline {
        inline_trig_items()
    } else {
        TokenStream::new()
    };
    // The bodies are moved into the output, never interpolated: `quote!` takes
    // what it interpolates by reference, and copying a shared stream clones
    // every token in it.
    let coeffs_body = brace(body(d, &p.coeffs, &[], trig));
    let mut out = quote! {
        #(#![doc = #docs])*
        // Parameter names follow the model file (`I1`), not Rust's case conventions;
        // the inline sine's constants are written to full precision on purpose.
        #![allow(non_snake_case, clippy::approx_constant, clippy::excessive_precision)]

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
        pub fn coeffs<T: ::nalgebra::RealField + Copy>(p: &Params<T>) -> Coeffs<T>
    };
    out.extend([coeffs_body]);
    out.extend([inline_trig]);
    out.extend(functions(p).map(|f| function(d, &f, trig)));
    out
}

/// `{ body }`, taking the body by value.
fn brace(body: TokenStream) -> TokenTree {
    TokenTree::Group(Group::new(Delimiter::Brace, body))
}

fn function(d: &Dynamics, f: &Function, trig: TrigMode) -> TokenStream {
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
    let body = body(d, f.program, &unused, trig);
    let bound = match trig {
        TrigMode::Libm => quote!(::nalgebra::RealField + Copy),
        TrigMode::Inline => quote!(::nalgebra::RealField + Copy + InlineTrig),
    };
    let mut out = quote! {
        #[doc = #doc]
        pub fn #name<T: #bound>(k: &Coeffs<T>, #(#args),*) -> #ret
    };
    out.extend([brace(body)]);
    out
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
        let mut trees = Vec::new();
        self.push(&mut trees);
        out.extend(trees);
    }
}

impl Operand {
    /// Appends the operand's token trees (cheaper than building a stream per operand).
    fn push(&self, out: &mut Vec<TokenTree>) {
        let dot = || TokenTree::Punct(Punct::new('.', Spacing::Alone));
        let index = |i: &Literal| {
            TokenTree::Group(Group::new(
                Delimiter::Bracket,
                TokenTree::Literal(i.clone()).into(),
            ))
        };
        match self {
            Operand::Temp(t) => out.push(TokenTree::Ident(t.clone())),
            Operand::Field(a, f) => out.extend([
                TokenTree::Ident(a.clone()),
                dot(),
                TokenTree::Ident(f.clone()),
            ]),
            Operand::Index(a, None, i) => out.extend([TokenTree::Ident(a.clone()), index(i)]),
            Operand::Index(a, Some(f), i) => out.extend([
                TokenTree::Ident(a.clone()),
                dot(),
                TokenTree::Ident(f.clone()),
                index(i),
            ]),
            Operand::Const(x) => out.extend(quote!(::nalgebra::convert::<f64, T>(#x))),
        }
    }
}

/// `let t = a op b;` (or `let t = -a;`, `let t = a.sin();`) as token trees.
fn statement(out: &mut Vec<TokenTree>, t: &Ident, expr: &[Piece]) {
    let punct = |c| TokenTree::Punct(Punct::new(c, Spacing::Alone));
    out.push(TokenTree::Ident(Ident::new("let", Span::call_site())));
    out.push(TokenTree::Ident(t.clone()));
    out.push(punct('='));
    for piece in expr {
        match piece {
            Piece::Operand(o) => o.push(out),
            Piece::Punct(c) => out.push(punct(*c)),
            Piece::Call(name) => {
                out.push(punct('.'));
                out.push(TokenTree::Ident(Ident::new(name, Span::call_site())));
                out.push(TokenTree::Group(Group::new(
                    Delimiter::Parenthesis,
                    TokenStream::new(),
                )));
            }
        }
    }
    out.push(punct(';'));
}

/// A piece of a statement's right-hand side.
enum Piece {
    Operand(Operand),
    Punct(char),
    /// `.name()`.
    Call(&'static str),
}

fn body(d: &Dynamics, prog: &Program, unused: &[Arg], trig: TrigMode) -> TokenStream {
    let live = prog.live();
    let mut names: Vec<Option<Operand>> = vec![None; prog.nodes().len()];
    let mut trees: Vec<TokenTree> = Vec::new();
    for &a in unused {
        let n = format_ident!("{}", arg_name(a));
        trees.extend(quote!(let _ = #n;));
    }
    let ident = |s: &str| Ident::new(s, Span::call_site());
    let k = ident("k");
    let mut next = 0usize;
    let pairs = if trig == TrigMode::Inline {
        trig_pairs(prog)
    } else {
        Vec::new()
    };
    for (i, node) in prog.nodes().iter().enumerate() {
        if !live[i] {
            continue;
        }
        let n = |id: Id| names[id.0 as usize].clone().expect("operands come first");
        if let (Node::Sin(a) | Node::Cos(a), Some(Some((s, c)))) = (*node, pairs.get(i)) {
            // One inline call gives both; the second node of the pair is named already.
            if names[i].is_none() {
                let (ts, tc) = (format_ident!("t{}", next), format_ident!("t{}", next + 1));
                next += 2;
                let a = n(a);
                trees.extend(quote!(let (#ts, #tc) = #a.sin_cos_inline();));
                for (idx, t) in [(*s, ts), (*c, tc)] {
                    if let Some(idx) = idx {
                        names[idx] = Some(Operand::Temp(t));
                    }
                }
            }
            continue;
        }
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
            Node::Add(a, b) => vec![
                Piece::Operand(n(a)),
                Piece::Punct('+'),
                Piece::Operand(n(b)),
            ],
            Node::Sub(a, b) => vec![
                Piece::Operand(n(a)),
                Piece::Punct('-'),
                Piece::Operand(n(b)),
            ],
            Node::Mul(a, b) => vec![
                Piece::Operand(n(a)),
                Piece::Punct('*'),
                Piece::Operand(n(b)),
            ],
            Node::Neg(a) => vec![Piece::Punct('-'), Piece::Operand(n(a))],
            Node::Sin(a) => vec![Piece::Operand(n(a)), Piece::Call("sin")],
            Node::Cos(a) => vec![Piece::Operand(n(a)), Piece::Call("cos")],
        };
        statement(&mut trees, &t, &tokens);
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
    let mut out: TokenStream = trees.into_iter().collect();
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
pub fn render(
    d: &Dynamics,
    p: &Programs,
    provenance: &crate::generate::Provenance,
    trig: TrigMode,
) -> String {
    let file: syn::File = syn::parse2(tokens(d, p, trig)).expect("the emitter produces valid Rust");
    let [l1, l2] = provenance.lines();
    format!("// {l1}\n// {l2}\n\n{}", prettyplease::unparse(&file))
}

/// The inline sine/cosine of [`crate::trig`] as a trait implemented for `f64` and
/// `f32` in the emitted module.
fn inline_trig_items() -> TokenStream {
    let imp = |k: &trig::Kernel,
               ty: TokenStream,
               bits: TokenStream,
               int: TokenStream,
               sign: u32,
               lit: &dyn Fn(f64) -> Literal| {
        let (shift, two_over_pi) = (lit(k.shift), lit(k.two_over_pi));
        let [p1, p2, p3] = k.pio2.map(lit);
        let horner = |cs: &[f64]| {
            let mut e = {
                let c = lit(*cs.last().expect("coefficients"));
                quote!(#c)
            };
            for &c in cs.iter().rev().skip(1) {
                let c = lit(c);
                e = quote!(#c + z * (#e));
            }
            e
        };
        let (sin, cos) = (horner(k.sin), horner(k.cos));
        let (one, half) = (lit(1.0), lit(0.5));
        quote! {
            impl InlineTrig for #ty {
                #[inline]
                fn sin_cos_inline(self) -> (Self, Self) {
                    let x = self;
                    let k = (x * #two_over_pi + #shift) - #shift;
                    let r = ((x - k * #p1) - k * #p2) - k * #p3;
                    let z = r * r;
                    let sr = r + r * z * (#sin);
                    let cr = (#one - #half * z) + z * z * (#cos);
                    let q = k as #int as #bits;
                    let swap = (0 as #bits).wrapping_sub(q & 1);
                    let (bs, bc) = (sr.to_bits(), cr.to_bits());
                    let s = ((bs & !swap) | (bc & swap)) ^ ((q & 2) << #sign);
                    let c = ((bc & !swap) | (bs & swap)) ^ ((q.wrapping_add(1) & 2) << #sign);
                    (<#ty>::from_bits(s), <#ty>::from_bits(c))
                }
            }
        }
    };
    let f64_impl = imp(
        &trig::F64,
        quote!(f64),
        quote!(u64),
        quote!(i64),
        62,
        &Literal::f64_suffixed,
    );
    let f32_impl = imp(
        &trig::F32,
        quote!(f32),
        quote!(u32),
        quote!(i32),
        30,
        &|x| Literal::f32_suffixed(x as f32),
    );
    quote! {
        /// `sin` and `cos` at once with no branch and no library call: `k = round(x·2/π)`
        /// by adding and subtracting 1.5·2^52 (2^23 for `f32`), `r = x − k·π/2` in three
        /// parts, minimax polynomials on |r| ≤ π/4, and the quadrant `k mod 4` applied
        /// with bit masks. Valid for |x| < 1.6e6 (`f64`), 1e4 (`f32`).
        pub trait InlineTrig: Copy {
            /// `(sin x, cos x)`.
            fn sin_cos_inline(self) -> (Self, Self);
        }

        #f64_impl
        #f32_impl
    }
}
