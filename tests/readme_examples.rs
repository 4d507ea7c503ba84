//! The README shows example scripts verbatim: each block equals its file (the file is
//! what the rclpy suite runs).
#![allow(clippy::unwrap_used)]

use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The text of the fenced code block of `lang` that follows the first line of the
/// README containing `marker`.
fn block_after(readme: &str, marker: &str, lang: &str) -> Option<String> {
    let start = readme.find(marker)?;
    let rest = &readme[start..];
    let open = format!("```{lang}\n");
    let body = &rest[rest.find(&open)? + open.len()..];
    let end = body.find("\n```")?;
    Some(format!("{}\n", &body[..end]))
}

#[test]
fn the_readme_action_script_is_the_file_the_tests_run() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let file =
        std::fs::read_to_string(root().join("examples/rclpy/run_mission_action.py")).unwrap();
    let block = block_after(&readme, "### Sending a mission as an action", "python")
        .expect("README: no python block after \"### Sending a mission as an action\"");
    assert_eq!(
        block, file,
        "the README's block differs from examples/rclpy/run_mission_action.py"
    );
}

#[test]
fn block_extraction_finds_the_block_and_notices_a_difference() {
    let text = "intro\n### S\ntext\n```python\nprint(1)\n```\nafter\n";
    assert_eq!(block_after(text, "### S", "python").unwrap(), "print(1)\n");
    assert_ne!(block_after(text, "### S", "python").unwrap(), "print(2)\n");
    assert!(block_after(text, "### T", "python").is_none());
}
