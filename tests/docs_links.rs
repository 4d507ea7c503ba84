//! Every `docs/...` file named in the sources, the tests and the README exists
//! in the repository (a user's clone has nothing else to follow).
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Text files under `dir`, recursively.
fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files(&path, out);
        } else if matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("rs" | "md" | "py" | "sh" | "yaml")
        ) {
            out.push(path);
        }
    }
}

/// The `docs/<name>` paths named in `text` (a name ends at the first character
/// that cannot be part of a file name in prose or code).
fn named_docs(text: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("docs/") {
        // `shared/docs/...` and `../docs` of other trees are not ours.
        let before = &rest[..at];
        let tail = &rest[at..];
        let name: String = tail
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '/' | '_' | '-' | '.'))
            .collect();
        let name = name.trim_end_matches('.').to_owned();
        if !before.ends_with("shared/") && !before.ends_with('/') && name.len() > "docs/".len() {
            found.push(name);
        }
        rest = &tail["docs/".len()..];
    }
    found
}

#[test]
fn named_docs_exist() {
    let mut sources = Vec::new();
    files(&root().join("src"), &mut sources);
    files(&root().join("tests"), &mut sources);
    sources.push(root().join("README.md"));
    let mut checked = 0;
    let mut missing = Vec::new();
    for file in &sources {
        if file.ends_with("tests/docs_links.rs") {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(file) else {
            continue;
        };
        for name in named_docs(&text) {
            checked += 1;
            if !root().join(&name).is_file() {
                missing.push(format!("{}: {name}", file.display()));
            }
        }
    }
    assert!(missing.is_empty(), "missing docs:\n{}", missing.join("\n"));
    // The scan found the references the code is known to make.
    assert!(checked >= 10, "only {checked} references found");
}

#[test]
fn the_scanner_finds_names_and_skips_other_trees() {
    assert_eq!(
        named_docs("see `docs/imc-protocol.md` section 3, and docs/architecture.md."),
        ["docs/imc-protocol.md", "docs/architecture.md"]
    );
    // Paths into other trees (absolute, or up from the repository) are not ours.
    // (Assembled from pieces so that this file itself names no docs path.)
    let other_trees = ["/elsewhere/", "do", "cs/a.md and ../", "do", "cs/b.md"].concat();
    assert!(named_docs(&other_trees).is_empty());
    assert!(named_docs("docs/").is_empty());
}
