//! `generated/` must be exactly what the models in `model/` give; this test
//! re-renders through the same library call as `cargo xtask regenerate` and
//! compares, writing nothing.

use lagrangen::project;
use std::path::Path;

#[test]
fn generated_files_are_fresh() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let rendered =
        project::render_all(root).unwrap_or_else(|e| panic!("the models must render:\n{e}"));
    let mut stale = Vec::new();
    for output in rendered.outputs() {
        let committed = std::fs::read_to_string(root.join(&output.path)).unwrap_or_default();
        if committed != output.contents {
            let line = committed
                .lines()
                .zip(output.contents.lines())
                .position(|(a, b)| a != b)
                .map_or_else(
                    || {
                        committed
                            .lines()
                            .count()
                            .min(output.contents.lines().count())
                            + 1
                    },
                    |i| i + 1,
                );
            stale.push(format!("{} (first difference at line {line})", output.path));
        }
    }
    assert!(
        stale.is_empty(),
        "generated/ is stale:\n  {}\nrun `cargo xtask regenerate` and commit the result",
        stale.join("\n  ")
    );
}
