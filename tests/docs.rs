//! The documents are checked like the code:
//!
//! - README.md stays short enough for a newcomer to read in ten minutes (at most 300 lines);
//! - every relative link and image in README.md and docs/*.md reaches a file of the repository
//!   that exists, and every `#anchor` a heading of its target (GitHub's slugs);
//! - every guide in docs/ is linked from the README;
//! - the operation counts in docs/firmware.md are those of the biped fixture's header;
//! - the Rust example of docs/proc-macro.md is the code of a test here, which compiles and runs.
//!
//! The C examples of the README, docs/firmware.md and docs/control.md are compiled and run by
//! `tests/c_header.rs`.

#[path = "support/markdown.rs"]
mod markdown;

use markdown::{code_block_under, read, root};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Component, Path, PathBuf};

const README_MAX_LINES: usize = 300;

#[test]
fn the_readme_is_at_most_300_lines() {
    let lines = read("README.md").lines().count();
    assert!(
        lines <= README_MAX_LINES,
        "README.md has {lines} lines, more than {README_MAX_LINES}: move the detail into a guide \
         in docs/ and link it"
    );
}

// ---------------------------------------------------------------------------------------------
// Links

/// A link or image target found in a document, with its line.
#[derive(Debug, PartialEq)]
struct Link {
    line: usize,
    target: String,
}

/// The inline links and images (`[text](target)`, `![alt](target)`) of a Markdown text, outside
/// fenced code blocks and inline code spans. A title after the target (`(x "title")`) is dropped.
fn links(text: &str) -> Vec<Link> {
    let mut out = Vec::new();
    let mut fenced = false;
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") || line.trim_start().starts_with("~~~") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        let prose = without_code_spans(line);
        let mut rest = prose.as_str();
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let Some(end) = after.find(')') else { break };
            let target = after[..end].split_whitespace().next().unwrap_or("");
            out.push(Link {
                line: i + 1,
                target: target.trim_matches(['<', '>']).to_string(),
            });
            rest = &after[end..];
        }
    }
    out
}

/// A line with its inline code spans (`` `x` ``, ``` ``x`` ```) blanked out.
fn without_code_spans(line: &str) -> String {
    let mut out = String::new();
    let mut rest = line;
    while let Some(start) = rest.find('`') {
        out.push_str(&rest[..start]);
        let ticks = rest[start..].bytes().take_while(|&b| b == b'`').count();
        let fence = &rest[start..start + ticks];
        let inner = &rest[start + ticks..];
        match inner.find(fence) {
            Some(end) => rest = &inner[end + ticks..],
            None => {
                out.push_str(&rest[start..]);
                return out;
            }
        }
    }
    out.push_str(rest);
    out
}

/// GitHub's anchor for a heading's text: lower case, every character that is not a letter, a
/// digit, `-`, `_` or a space dropped, spaces turned into `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphabetic() || c.is_ascii_digit() || matches!(c, '-' | '_' | ' '))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a document's headings, a repeated one numbered as GitHub does (`x`, `x-1`).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") || line.trim_start().starts_with("~~~") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        if let Some(level) = markdown::heading_level(line) {
            let base = slug(line[level..].trim().trim_end_matches('#'));
            let n = seen.entry(base.clone()).or_insert(0);
            out.insert(if *n == 0 {
                base.clone()
            } else {
                format!("{base}-{n}")
            });
            *n += 1;
        }
    }
    out
}

/// `a/b/../c` as `a/c`; `None` when the path climbs out of its start.
fn normalise(path: &Path) -> Option<PathBuf> {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::ParentDir => {
                if !out.pop() {
                    return None;
                }
            }
            Component::CurDir => {}
            Component::Normal(p) => out.push(p),
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    Some(out)
}

/// What is wrong with the relative links of one document (`rel`, relative to `root`), one line
/// per broken link; links to other sites are not followed.
fn broken_links(root: &Path, rel: &str, text: &str) -> Vec<String> {
    let mut problems = Vec::new();
    let dir = Path::new(rel).parent().unwrap_or(Path::new(""));
    for link in links(text) {
        let t = &link.target;
        if t.is_empty() {
            problems.push(format!("{rel}:{}: a link with no target", link.line));
            continue;
        }
        if t.contains("://") || t.starts_with("mailto:") {
            continue;
        }
        let (path, anchor) = match t.split_once('#') {
            Some((p, a)) => (p, Some(a)),
            None => (t.as_str(), None),
        };
        let target_rel = if path.is_empty() {
            Some(PathBuf::from(rel))
        } else {
            normalise(&dir.join(path))
        };
        let Some(target_rel) = target_rel else {
            problems.push(format!("{rel}:{}: `{t}` leaves the repository", link.line));
            continue;
        };
        let target = root.join(&target_rel);
        if !target.exists() {
            problems.push(format!(
                "{rel}:{}: `{t}`: {} does not exist",
                link.line,
                target_rel.display()
            ));
            continue;
        }
        if let Some(anchor) = anchor {
            if target.extension().is_none_or(|x| x != "md") {
                problems.push(format!(
                    "{rel}:{}: `{t}`: an anchor into a file that is not Markdown",
                    link.line
                ));
                continue;
            }
            let headings = if path.is_empty() {
                anchors(text)
            } else {
                anchors(&std::fs::read_to_string(&target).unwrap())
            };
            if !headings.contains(anchor) {
                problems.push(format!(
                    "{rel}:{}: `{t}`: {} has no heading with the anchor `#{anchor}` (it has {})",
                    link.line,
                    target_rel.display(),
                    headings
                        .iter()
                        .map(|h| format!("#{h}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
        }
    }
    problems
}

fn documents() -> Vec<String> {
    let mut docs = vec!["README.md".to_string()];
    docs.extend(markdown::guides());
    docs
}

#[test]
fn every_relative_link_reaches_a_file_and_a_heading() {
    let root = root();
    let problems: Vec<String> = documents()
        .iter()
        .flat_map(|rel| broken_links(&root, rel, &read(rel)))
        .collect();
    assert!(
        problems.is_empty(),
        "broken links:\n{}",
        problems.join("\n")
    );
}

#[test]
fn every_guide_is_linked_from_the_readme() {
    let linked: BTreeSet<PathBuf> = links(&read("README.md"))
        .iter()
        .filter_map(|l| normalise(Path::new(l.target.split('#').next().unwrap())))
        .collect();
    let guides = markdown::guides();
    assert!(!guides.is_empty(), "docs/ holds no guide");
    let missing: Vec<&String> = guides
        .iter()
        .filter(|g| !linked.contains(Path::new(g.as_str())))
        .collect();
    assert!(
        missing.is_empty(),
        "README.md links no {missing:?}: a guide nobody can find from the README is not read"
    );
}

/// The checker itself finds what it should: a missing file, a missing heading, a link out of
/// the repository, and it skips code and other sites.
#[test]
fn the_link_checker_finds_broken_links() {
    assert_eq!(slug("The C header"), "the-c-header");
    assert_eq!(
        slug("The whole robot: `model/wheel_legged.toml`"),
        "the-whole-robot-modelwheel_leggedtoml"
    );
    assert_eq!(
        slug("Control: forward dynamics, `A`, `B` and a balance controller"),
        "control-forward-dynamics-a-b-and-a-balance-controller"
    );
    let doc = "# Title\n## Part\n## Part\n";
    assert_eq!(
        anchors(doc),
        BTreeSet::from(["title".into(), "part".into(), "part-1".into()])
    );
    let text = "See [a](missing.md), [b](README.md#nowhere), [c](../../x.md), [d](#part-1), \
                [e](https://example.com/x), `[f](not-a-link.md)`, ![g](docs/firmware.md).\n\
                ```md\n[h](inside-a-fence.md)\n```\n";
    let root = root();
    let found = broken_links(&root, "README.md", &format!("{text}## Part\n## Part\n"));
    assert_eq!(found.len(), 3, "{found:#?}");
    assert!(
        found[0].contains("missing.md does not exist"),
        "{}",
        found[0]
    );
    assert!(found[1].contains("`#nowhere`"), "{}", found[1]);
    assert!(found[2].contains("leaves the repository"), "{}", found[2]);
}

#[test]
fn code_block_extraction() {
    let text = "# T\n```c\nint wrong;\n```\n## The C header\nText.\n```sh\n# not a heading\n```\n\
                ### Sub\n```cpp\nint no;\n```\n```c\n#include <x.h>\nint yes;\n```\n## Next\n";
    assert_eq!(
        code_block_under(text, "C header", "c").as_deref(),
        Some("#include <x.h>\nint yes;\n")
    );
    assert_eq!(
        code_block_under(
            "## The C header\n## Rust\n```c\nint no;\n```\n",
            "c header",
            "c"
        ),
        None
    );
    assert_eq!(
        code_block_under("# lagrangen\n```c\nint no;\n```\n", "c header", "c"),
        None
    );
}

// ---------------------------------------------------------------------------------------------
// The operation counts of docs/firmware.md

/// `name → [add, mul, neg, div, sin, cos]` from a header's "Floating-point operations per call"
/// comment.
fn header_counts(header: &str) -> Vec<(String, [u32; 6])> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in header.lines() {
        let line = line.trim_start_matches([' ', '*']).trim();
        if line.starts_with("Floating-point operations per call") {
            inside = true;
            continue;
        }
        if !inside {
            continue;
        }
        if line.is_empty() {
            break;
        }
        let (name, rest) = line.split_once(' ').expect("`name  counts`");
        let mut counts = [0; 6];
        for part in rest.split(',') {
            let (n, what) = part.trim().split_once(' ').expect("`N what`");
            let at = ["add", "mul", "neg", "div", "sin", "cos"]
                .iter()
                .position(|w| *w == what)
                .unwrap_or_else(|| panic!("an unknown count `{what}`"));
            counts[at] = n.parse().unwrap();
        }
        out.push((name.to_string(), counts));
    }
    out
}

/// The same from the table of a document's section: the first code span of each row names the
/// function, the other cells are the six counts.
fn table_counts(text: &str, heading: &str) -> Vec<(String, [u32; 6])> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        if markdown::heading_level(line).is_some() {
            inside = line.to_lowercase().contains(heading);
            continue;
        }
        if !inside || !line.starts_with("| `") {
            continue;
        }
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let name = cells[0].split('`').nth(1).unwrap().to_string();
        let counts: Vec<u32> = cells[1..].iter().map(|c| c.parse().unwrap()).collect();
        out.push((name, counts.try_into().expect("six counts")));
    }
    out
}

#[test]
fn the_firmware_guides_operation_counts_are_the_biped_fixtures() {
    let rel = "tests/fixtures/wheeled_biped.toml";
    let bytes = std::fs::read(root().join(rel)).unwrap();
    let header = lagrangen::generate(rel, &bytes)
        .unwrap_or_else(|e| panic!("{e}"))
        .c_header();
    let want = header_counts(&header);
    assert!(want.len() > 10, "the header lists its counts:\n{header}");
    let got = table_counts(&read("docs/firmware.md"), "what the code costs");
    assert_eq!(
        got, want,
        "docs/firmware.md, \"What the code costs\": the table is not the header's comment of \
         {rel}; copy the header's counts into it"
    );
}

// ---------------------------------------------------------------------------------------------
// The Rust example of docs/proc-macro.md

/// Each line trimmed, blank lines dropped: how a block and this file's code are compared, so
/// that indentation does not matter and everything else does.
fn lines_of(code: &str) -> Vec<&str> {
    code.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect()
}

#[test]
fn the_rust_example_is_the_code_of_a_test_here() {
    let example = markdown::example("docs/proc-macro.md", "the generated module", "rust");
    let want = lines_of(&example);
    let this_file = include_str!("docs.rs");
    let have = lines_of(this_file);
    assert!(
        have.windows(want.len()).any(|w| w == want.as_slice()),
        "the ```rust block under \"The generated module\" in docs/proc-macro.md is not the \
         body of `rust_module_example` in tests/docs.rs: change both together\n--- block \
         ---\n{example}---"
    );
}

/// The example of docs/proc-macro.md, "The generated module", line for line, then what it
/// computes checked.
#[test]
fn rust_module_example() {
    use lagrangen_generated::wheeled_biped as biped;
    use nalgebra::{SVector, Vector3};

    let k = biped::coeffs(&biped::PARAMS); // once per parameter set
    let q = Vector3::new(0.1, -0.4, 0.3);
    let qd = Vector3::new(0.5, 0.0, -0.2);
    let qdd = Vector3::zeros();
    let r = SVector::<f64, 1>::new(0.05); // th0, the prescribed base angle
    let rd = SVector::<f64, 1>::zeros();
    let a = Vector3::new(0.0, 9.81, 0.0); // (ẍ0, ÿ0 + g, θ̈0)
    let tau = biped::inverse_dynamics(&k, &q, &qd, &qdd, &r, &rd, &a);
    let (m, c, g) = biped::dynamics(&k, &q, &qd, &r, &rd); // tau = m * qdd + c + g * a

    // The same functions in f32: the parameters converted, the arguments cast.
    let k32 = biped::coeffs(&biped::Params::<f32>::from_f64(&biped::PARAMS));
    let m32 = biped::mass_matrix(&k32, &q.cast(), &r.cast());

    assert!((m * qdd + c + g * a - tau).amax() <= 1e-12 * tau.amax());
    assert!((m32.cast::<f64>() - m).amax() <= 1e-6 * m.amax());
}

// ---------------------------------------------------------------------------------------------
// The dependency lines a downstream crate copies

/// The README's and docs/proc-macro.md's `[dependencies]` lines for a crate of one's own name
/// crates of this repository by a path that exists beside a clone called `lagrangen`, and the
/// nalgebra version the generated modules are written against (`generated/Cargo.toml`).
#[test]
fn the_dependency_lines_name_real_paths_and_the_generated_modules_nalgebra() {
    let generated = read("generated/Cargo.toml");
    let nalgebra = generated
        .lines()
        .find_map(|l| l.strip_prefix("nalgebra = { version = \""))
        .and_then(|rest| rest.split('"').next())
        .expect("generated/Cargo.toml names its nalgebra version");
    for (doc, heading) in [
        ("README.md", "From a Rust crate of your own"),
        (
            "docs/proc-macro.md",
            "The proc-macro, for a crate of your own",
        ),
    ] {
        let block = code_block_under(&read(doc), heading, "toml")
            .unwrap_or_else(|| panic!("{doc} has a ```toml block under '{heading}'"));
        let mut paths = 0;
        for line in block.lines() {
            if let Some(rest) = line.split("path = \"../lagrangen/").nth(1) {
                let rel = rest.split('"').next().unwrap();
                assert!(
                    root().join(rel).join("Cargo.toml").is_file(),
                    "{doc}: `{rel}` is no crate of this repository"
                );
                paths += 1;
            }
            if line.starts_with("nalgebra") {
                assert!(
                    line.contains(&format!("version = \"{nalgebra}\"")),
                    "{doc}: `{line}` is not the generated modules' nalgebra {nalgebra}"
                );
            }
        }
        assert!(
            paths > 0,
            "{doc}: the block names no crate by path:\n{block}"
        );
        assert!(
            block.contains("lagrangen-macros"),
            "{doc}: no lagrangen-macros line:\n{block}"
        );
    }
}
