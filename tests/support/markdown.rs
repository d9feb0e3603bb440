//! Reading the project's Markdown (README.md and docs/*.md) the way the tests need it: the
//! fenced code block of a language under a heading, so that the examples the documents show
//! are the ones the tests compile and run.

// Each test binary that includes this module uses a different part of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The repository root (the root package's manifest folder).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A document of the repository by its relative path, e.g. `docs/firmware.md`.
pub fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("cannot read {rel}: {e}"))
}

/// The ATX heading level of a Markdown line (`## Title` is 2), if it is a heading.
pub fn heading_level(line: &str) -> Option<usize> {
    let level = line.bytes().take_while(|&b| b == b'#').count();
    let rest = &line[level..];
    ((1..=6).contains(&level) && (rest.is_empty() || rest.starts_with([' ', '\t'])))
        .then_some(level)
}

/// The first fenced block whose info string starts with `lang`, in the section whose heading
/// contains `needle` (compared in lower case), up to the next heading of the same or a higher
/// level. Fenced blocks are skipped when looking for headings, so `#include` or a `# comment`
/// inside one is not a heading.
pub fn code_block_under(text: &str, needle: &str, lang: &str) -> Option<String> {
    let needle = needle.to_lowercase();
    let mut section: Option<usize> = None;
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        let trimmed = line.trim_start();
        if let Some(info) = trimmed.strip_prefix("```") {
            let wanted = info.split_whitespace().next() == Some(lang);
            let mut body = String::new();
            for inner in lines.by_ref() {
                if inner.trim_start().starts_with("```") {
                    break;
                }
                body.push_str(inner);
                body.push('\n');
            }
            if wanted && section.is_some() {
                return Some(body);
            }
        } else if let Some(level) = heading_level(line) {
            if line.to_lowercase().contains(&needle) {
                section = Some(level);
            } else if section.is_some_and(|s| level <= s) {
                section = None;
            }
        }
    }
    None
}

/// [`code_block_under`] of a document of the repository, or a panic that names the document,
/// the heading and the language, so that a moved or deleted example fails its test.
pub fn example(rel: &str, needle: &str, lang: &str) -> String {
    code_block_under(&read(rel), needle, lang).unwrap_or_else(|| {
        panic!("{rel} has no ```{lang} block under a heading containing '{needle}'")
    })
}

/// `docs/*.md`, sorted, relative to the root.
pub fn guides() -> Vec<String> {
    let mut out: Vec<String> = std::fs::read_dir(root().join("docs"))
        .expect("a docs/ folder")
        .map(|e| e.expect("a docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .map(|p| rel(&p))
        .collect();
    out.sort();
    out
}

fn rel(path: &Path) -> String {
    path.strip_prefix(root())
        .expect("under the root")
        .to_string_lossy()
        .replace('\\', "/")
}
