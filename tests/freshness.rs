//! `generated/` must be exactly what the models in `model/` give (their balance
//! design included); this test re-renders through the same library call as
//! `cargo xtask regenerate` and compares, writing nothing.

use lagrangen::internal::files::project;
use lagrangen_control::render_workspace;
use std::path::Path;

#[test]
fn generated_files_are_fresh() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let rendered =
        render_workspace(root, &|_| {}).unwrap_or_else(|e| panic!("the models must render:\n{e}"));
    let stale: Vec<String> = rendered.stale(root).iter().map(|s| s.to_string()).collect();
    assert!(
        stale.is_empty(),
        "generated/ is stale:\n  {}\nrun `cargo xtask regenerate` and commit the result",
        stale.join("\n  ")
    );
}

/// The freshness check itself: in a copy of the workspace's models and outputs,
/// an edited output and a generated file no model produces are both reported.
#[test]
fn stale_outputs_and_orphans_are_reported() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let copy = Path::new(env!("CARGO_TARGET_TMPDIR")).join("freshness");
    let _ = std::fs::remove_dir_all(&copy);
    for dir in ["model", "generated", "tests/reference"] {
        copy_dir(&root.join(dir), &copy.join(dir));
    }
    let rendered = render_workspace(&copy, &|_| {}).unwrap();
    assert_eq!(rendered.stale(&copy), [], "a fresh copy");
    let header = copy.join("generated/include/cart_pole.h");
    let text = std::fs::read_to_string(&header).unwrap();
    // A line inserted after the first: the first difference is line 2.
    std::fs::write(&header, text.replacen("\n", "\n// edited\n", 1)).unwrap();
    std::fs::copy(
        copy.join("generated/cart_pole.md"),
        copy.join("generated/removed_model.md"),
    )
    .unwrap();
    // The balance design's files are checked like the model's own.
    let gains = copy.join("generated/control/wheel_legged_lqr.h");
    let text = std::fs::read_to_string(&gains).unwrap();
    std::fs::write(&gains, text.replacen("\n", "\n// edited\n", 1)).unwrap();
    std::fs::copy(
        copy.join("generated/control/wheel_legged_push.svg"),
        copy.join("generated/control/old_design.svg"),
    )
    .unwrap();
    // Not generated (no marker): never reported.
    std::fs::write(copy.join("generated/NOTES.txt"), "hand-written\n").unwrap();
    assert_eq!(
        rendered.stale(&copy),
        [
            project::Stale::Differs {
                path: "generated/include/cart_pole.h".into(),
                line: 2,
            },
            project::Stale::Differs {
                path: "generated/control/wheel_legged_lqr.h".into(),
                line: 2,
            },
            project::Stale::Orphan {
                path: "generated/control/old_design.svg".into(),
            },
            project::Stale::Orphan {
                path: "generated/removed_model.md".into(),
            },
        ]
    );
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_dir(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}
