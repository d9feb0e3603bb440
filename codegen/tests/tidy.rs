//! The layering of `codegen/src/` (rust-analyzer's tidy tests do the same for
//! their crates): each folder is a stage of the pipeline, and a file may use only
//! its own stage and the stages before it, in this order:
//!
//! ```text
//! algebra < front < mechanics < program < emit < paper < pipeline < files < identify < import
//! ```
//!
//! Within a stage the modules form no cycle (a module's `mod.rs` may use its
//! children, which then must not use it back). A new import against the order, or
//! a new cycle, fails here with the file and the path that crosses.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

const STAGES: &[&str] = &[
    "algebra",
    "front",
    "mechanics",
    "program",
    "emit",
    "paper",
    "pipeline",
    "files",
    "identify",
    "import",
];

fn rank(stage: &str) -> Option<usize> {
    STAGES.iter().position(|s| *s == stage)
}

/// `(stage, module)` of a source file: `mechanics/basis.rs` is `(mechanics, basis)`,
/// `mechanics/mod.rs` is `(mechanics, mod)`, `pipeline.rs` is `(pipeline, mod)`.
fn module_of(rel: &str) -> Option<(String, String)> {
    let rel = rel.strip_suffix(".rs")?;
    match rel.split_once('/') {
        Some((stage, module)) => Some((stage.to_string(), module.to_string())),
        None if rank(rel).is_some() => Some((rel.to_string(), "mod".to_string())),
        None => None,
    }
}

/// The code of a file without comments (doc links are not imports) and without its
/// unit tests (whose `super::` is the file itself).
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(at) => &text[..at],
        None => text,
    };
    text.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Identifiers following `prefix` (`crate::`, `super::`) in some code.
fn paths_after<'t>(code: &'t str, prefix: &str) -> Vec<(&'t str, &'t str)> {
    let mut out = Vec::new();
    for (i, _) in code.match_indices(prefix) {
        if code[..i]
            .chars()
            .last()
            .is_some_and(|c| c.is_alphanumeric() || c == '_')
        {
            continue;
        }
        let rest = &code[i + prefix.len()..];
        let first: &str = rest
            .split(|c: char| !(c.is_alphanumeric() || c == '_'))
            .next()
            .unwrap_or("");
        let after = &rest[first.len()..];
        let second = after
            .strip_prefix("::")
            .map(|r| {
                r.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .next()
                    .unwrap_or("")
            })
            .unwrap_or("");
        out.push((first, second));
    }
    out
}

/// The crate root's re-exports: item name → the stage that defines it.
fn root_items(lib: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for line in lib.lines().filter(|l| l.starts_with("pub use ")) {
        let rest = &line["pub use ".len()..];
        let stage = rest.split("::").next().unwrap_or("").to_string();
        let items = rest
            .split_once('{')
            .map(|(_, i)| i.trim_end_matches("};").to_string())
            .unwrap_or_else(|| {
                rest.rsplit("::")
                    .next()
                    .unwrap_or("")
                    .trim_end_matches(';')
                    .to_string()
            });
        for item in items.split(',') {
            out.insert(item.trim().to_string(), stage.clone());
        }
    }
    out
}

/// Every violation in a set of files `(path relative to src, text)`.
fn violations(files: &[(String, String)]) -> Vec<String> {
    let lib = files
        .iter()
        .find(|(p, _)| p == "lib.rs")
        .map(|(_, t)| t.as_str())
        .unwrap_or("");
    let roots = root_items(lib);
    let mut out = Vec::new();
    let mut edges: BTreeMap<(String, String), BTreeSet<String>> = BTreeMap::new();
    for (rel, text) in files {
        let Some((stage, module)) = module_of(rel) else {
            continue;
        };
        let own = rank(&stage).unwrap_or_else(|| panic!("{rel}: `{stage}` is not a stage"));
        let code = code(text);
        for (first, second) in paths_after(&code, "crate::") {
            let target = if rank(first).is_some() {
                first.to_string()
            } else if let Some(s) = roots.get(first) {
                s.clone()
            } else {
                out.push(format!(
                    "{rel}: `crate::{first}` is neither a stage nor a re-export"
                ));
                continue;
            };
            if rank(&target).unwrap() > own {
                out.push(format!(
                    "{rel} ({stage}) uses `crate::{first}::{second}` of the later stage {target}"
                ));
            }
            if target == stage && !second.is_empty() {
                edges
                    .entry((stage.clone(), module.clone()))
                    .or_default()
                    .insert(second.to_string());
            }
        }
        for (first, _) in paths_after(&code, "super::") {
            if module == "mod" {
                continue;
            }
            let sibling = files.iter().any(|(p, _)| {
                p == &format!("{stage}/{first}.rs") || p == &format!("{stage}/{first}/mod.rs")
            });
            let to = if sibling { first } else { "mod" };
            edges
                .entry((stage.clone(), module.clone()))
                .or_default()
                .insert(to.to_string());
        }
    }
    // A stage's mod.rs declares (and may use) its children.
    for (rel, _) in files {
        if let Some((stage, module)) = module_of(rel)
            && module != "mod"
        {
            edges
                .entry((stage, "mod".to_string()))
                .or_default()
                .insert(module);
        }
    }
    // Cycles between the modules of one stage, by depth-first search.
    let mut done: BTreeSet<(String, String)> = BTreeSet::new();
    for start in edges.keys() {
        let mut path = vec![start.clone()];
        find_cycle(&edges, &mut path, &mut done, &mut out);
    }
    out.sort();
    out.dedup();
    out
}

fn find_cycle(
    edges: &BTreeMap<(String, String), BTreeSet<String>>,
    path: &mut Vec<(String, String)>,
    done: &mut BTreeSet<(String, String)>,
    out: &mut Vec<String>,
) {
    let here = path.last().unwrap().clone();
    if done.contains(&here) {
        return;
    }
    for next in edges.get(&here).into_iter().flatten() {
        let node = (here.0.clone(), next.clone());
        if let Some(at) = path.iter().position(|p| *p == node) {
            let cycle: Vec<String> = path[at..].iter().map(|(_, m)| m.clone()).collect();
            out.push(format!(
                "{}: the modules {} -> {} form a cycle",
                here.0,
                cycle.join(" -> "),
                next
            ));
            continue;
        }
        path.push(node);
        find_cycle(edges, path, done, out);
        path.pop();
    }
    done.insert(here);
}

fn sources(dir: &Path, root: &Path, out: &mut Vec<(String, String)>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, root, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            let rel = path
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            out.push((rel, std::fs::read_to_string(&path).unwrap()));
        }
    }
}

#[test]
fn stages_import_only_earlier_stages_and_modules_form_no_cycle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&root, &root, &mut files);
    for (rel, _) in &files {
        assert!(
            rel == "lib.rs" || rel == "main.rs" || module_of(rel).is_some(),
            "{rel} is in no stage: put it in one of {STAGES:?}"
        );
    }
    let v = violations(&files);
    assert!(v.is_empty(), "layering violations:\n  {}", v.join("\n  "));
}

/// The check itself: a later stage's import and a cycle are both found.
#[test]
fn the_check_finds_a_backward_import_and_a_cycle() {
    let files = vec![
        (
            "lib.rs".to_string(),
            "pub use algebra::normal::{Poly};\n".to_string(),
        ),
        (
            "algebra/normal.rs".to_string(),
            "use crate::emit::c::x;\nuse crate::Poly;\n".to_string(),
        ),
        (
            "mechanics/a.rs".to_string(),
            "use super::b::f;\n".to_string(),
        ),
        (
            "mechanics/b.rs".to_string(),
            "use crate::mechanics::a::g;\n".to_string(),
        ),
        (
            "mechanics/mod.rs".to_string(),
            "mod a;\nmod b;\n".to_string(),
        ),
        (
            "emit/c.rs".to_string(),
            "// use crate::files::x; in a comment is no import\n".to_string(),
        ),
    ];
    let v = violations(&files);
    assert_eq!(
        v,
        [
            "algebra/normal.rs (algebra) uses `crate::emit::c` of the later stage emit",
            "mechanics: the modules a -> b -> a form a cycle",
        ],
        "{v:#?}"
    );
}

/// A file that grows past a few hundred lines is doing more than one job: none in the
/// library may pass this many (split it by what it does, as `emit/picture/` is).
const MAX_FILE_LINES: usize = 700;

#[test]
fn no_library_file_is_over_700_lines() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&root, &root, &mut files);
    let long: Vec<String> = files
        .iter()
        .map(|(rel, text)| (rel, text.lines().count()))
        .filter(|&(_, n)| n > MAX_FILE_LINES)
        .map(|(rel, n)| format!("codegen/src/{rel}: {n} lines"))
        .collect();
    assert!(
        long.is_empty(),
        "over {MAX_FILE_LINES} lines:\n  {}",
        long.join("\n  ")
    );
}
