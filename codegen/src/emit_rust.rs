//! The Rust module: tokens built with `quote` (what the proc-macro expands to),
//! and with the `render` feature a formatted file for `generated/src/`.

use crate::emit::{Function, arg_name, description, functions, trig_pairs, uses};
use crate::lagrange::Dynamics;
use crate::program::{Arg, Node, Program, Programs};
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

/// An operand as the token trees it is written with: `t3`, or `p.m1`, `k.k[3]`,
/// `q[1]`, `::nalgebra::convert::<f64, T>(0.5f64)`. Built once per node and
/// cloned on each use (a group clones by reference count; an identifier clone is
/// one small allocation, the least a token can cost).
#[derive(Clone, Default)]
enum Operand {
    #[default]
    Unset,
    Temp(Ident),
    Trees(Vec<TokenTree>),
}

impl Operand {
    fn push_to(&self, out: &mut Vec<TokenTree>) {
        match self {
            Operand::Unset => unreachable!("operands come first"),
            Operand::Temp(t) => out.push(TokenTree::Ident(t.clone())),
            Operand::Trees(trees) => out.extend(trees.iter().cloned()),
        }
    }
}

fn ident(s: &str) -> TokenTree {
    TokenTree::Ident(Ident::new(s, Span::call_site()))
}

fn punct(c: char) -> TokenTree {
    TokenTree::Punct(Punct::new(c, Spacing::Alone))
}

/// `[i]`.
fn index(i: u32) -> TokenTree {
    TokenTree::Group(Group::new(
        Delimiter::Bracket,
        TokenTree::Literal(Literal::u32_unsuffixed(i)).into(),
    ))
}

/// The identifier `t<n>`, formatted without `format!`.
fn temp(n: usize) -> Ident {
    let mut buf = [0u8; 21];
    let mut i = buf.len();
    let mut n = n;
    loop {
        i -= 1;
        buf[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    i -= 1;
    buf[i] = b't';
    Ident::new(
        std::str::from_utf8(&buf[i..]).expect("ASCII"),
        Span::call_site(),
    )
}

fn body(d: &Dynamics, prog: &Program, unused: &[Arg], trig: TrigMode) -> TokenStream {
    let live = prog.live();
    let mut names: Vec<Operand> = vec![Operand::Unset; prog.nodes().len()];
    let mut trees: Vec<TokenTree> = Vec::with_capacity(8 * prog.nodes().len());
    for &a in unused {
        trees.extend([
            ident("let"),
            ident("_"),
            punct('='),
            ident(arg_name(a)),
            punct(';'),
        ]);
    }
    let mut next = 0usize;
    let pairs = if trig == TrigMode::Inline {
        trig_pairs(prog)
    } else {
        Vec::new()
    };
    let (let_, eq, semi) = (ident("let"), punct('='), punct(';'));
    for (i, node) in prog.nodes().iter().enumerate() {
        if !live[i] {
            continue;
        }
        if let (Node::Sin(a) | Node::Cos(a), Some(Some((s, c)))) = (*node, pairs.get(i)) {
            // One inline call gives both; the second node of the pair is named already.
            if matches!(names[i], Operand::Unset) {
                let (ts, tc) = (temp(next), temp(next + 1));
                next += 2;
                let mut a_trees = Vec::new();
                names[a.0 as usize].push_to(&mut a_trees);
                let a = TokenStream::from_iter(a_trees);
                trees.extend(quote!(let (#ts, #tc) = #a.sin_cos_inline();));
                for (idx, t) in [(*s, ts), (*c, tc)] {
                    if let Some(idx) = idx {
                        names[idx] = Operand::Temp(t);
                    }
                }
            }
            continue;
        }
        let (a, op, b) = match *node {
            Node::Input(Arg::Param, j) => {
                names[i] = Operand::Trees(vec![
                    ident("p"),
                    punct('.'),
                    ident(&d.model.parameters[j as usize].name),
                ]);
                continue;
            }
            Node::Input(Arg::Coeff, j) => {
                names[i] = Operand::Trees(vec![ident("k"), punct('.'), ident("k"), index(j)]);
                continue;
            }
            Node::Input(a, j) => {
                names[i] = Operand::Trees(vec![ident(arg_name(a)), index(j)]);
                continue;
            }
            Node::Const(num, den) => {
                let x = Literal::f64_suffixed(num as f64 / den as f64);
                names[i] = Operand::Trees(
                    quote!(::nalgebra::convert::<f64, T>(#x))
                        .into_iter()
                        .collect(),
                );
                continue;
            }
            Node::Add(a, b) => (Some(a), '+', Some(b)),
            Node::Sub(a, b) => (Some(a), '-', Some(b)),
            Node::Mul(a, b) => (Some(a), '*', Some(b)),
            Node::Neg(a) => (None, '-', Some(a)),
            Node::Sin(a) => (Some(a), 's', None),
            Node::Cos(a) => (Some(a), 'c', None),
        };
        let t = temp(next);
        next += 1;
        trees.extend([let_.clone(), TokenTree::Ident(t.clone()), eq.clone()]);
        if let Some(a) = a {
            names[a.0 as usize].push_to(&mut trees);
        }
        match op {
            's' | 'c' => trees.extend([
                punct('.'),
                ident(if op == 's' { "sin" } else { "cos" }),
                TokenTree::Group(Group::new(Delimiter::Parenthesis, TokenStream::new())),
            ]),
            _ => trees.push(punct(op)),
        }
        if let Some(b) = b {
            names[b.0 as usize].push_to(&mut trees);
        }
        trees.push(semi.clone());
        names[i] = Operand::Temp(t);
    }
    let results: Vec<TokenStream> = prog
        .outputs
        .iter()
        .map(|o| {
            // `a, b, c` of the output's values.
            let mut vals: Vec<TokenTree> = Vec::with_capacity(4 * o.values.len());
            for (j, v) in o.values.iter().enumerate() {
                if j > 0 {
                    vals.push(punct(','));
                }
                names[v.0 as usize].push_to(&mut vals);
            }
            let list = TokenStream::from_iter(vals);
            match o.name {
                "k" => quote!(Coeffs { k: [#list] }),
                "M" => quote!(::nalgebra::SMatrix::<T, NQ, NQ>::from_row_slice(&[#list])),
                "G" => quote!(::nalgebra::SMatrix::<T, NQ, NA>::from_row_slice(&[#list])),
                _ => quote!(::nalgebra::SVector::<T, NQ>::from_column_slice(&[#list])),
            }
        })
        .collect();
    if results.len() == 1 {
        trees.extend(results.into_iter().flatten());
    } else {
        trees.push(TokenTree::Group(Group::new(
            Delimiter::Parenthesis,
            quote!(#(#results),*),
        )));
    }
    trees.into_iter().collect()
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
