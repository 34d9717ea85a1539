//! `docs/architecture.md` shows every crate and every source file.
//!
//! The rule:
//! * every directory `crates/<name>` is named as `crates/<name>` under the heading `## Layers`
//!   (up to the next `## ` heading), and every `crates/<name>` the document names exists;
//! * each crate has a section, begun by a line `**<package>** (`crates/<name>/src`)…` and
//!   ended by the next such line or a heading;
//! * in its crate's section, every `.rs` file under `src` (at any depth; `lib.rs`, `main.rs`
//!   and `mod.rs` included) is named in backticks by its path relative to `src`
//!   (`` `interval.rs` ``, `` `estimator/robust.rs` ``), or by its file name alone
//!   (`` `ops.rs` ``) in an item that names its directory (`` `tape/` ``). An item is a `- `
//!   bullet, or a paragraph; a name alone in an item that names directories is the file of that
//!   name in them, or, if they have none, the one directly in `src`;
//! * every `.rs` name in backticks in a section is a file of that crate (nothing stale).

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

const DOC: &str = "docs/architecture.md";

/// The `.rs` files under `dir`, as paths relative to `base` with `/` separators.
fn rust_files(base: &Path, dir: &Path, out: &mut BTreeSet<String>) {
    let entries = fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in entries {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(base, &path, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            let rel = path.strip_prefix(base).unwrap();
            let parts: Vec<_> = rel
                .iter()
                .map(|p| p.to_string_lossy().into_owned())
                .collect();
            out.insert(parts.join("/"));
        }
    }
}

/// The names `x` of every `crates/x` in `text` (a bare `crates/` is skipped).
fn crate_dirs_named(text: &str) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    for (at, _) in text.match_indices("crates/") {
        let rest = &text[at + "crates/".len()..];
        let end = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '-' || c == '_'))
            .unwrap_or(rest.len());
        if end > 0 {
            names.insert(rest[..end].to_string());
        }
    }
    names
}

/// The text under the heading `## Layers`, up to the next `## ` heading.
fn layers(doc: &str) -> String {
    let mut out = String::new();
    let mut inside = false;
    for line in doc.lines() {
        if line.starts_with("## ") {
            inside = line.starts_with("## Layers");
        } else if inside {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// The crate directory a section header names: `**pkg** (`crates/<name>/src`)…`.
fn section_header(line: &str) -> Option<String> {
    if !line.starts_with("**") {
        return None;
    }
    let start = line.find("(`crates/")? + "(`crates/".len();
    let end = start + line[start..].find("/src`)")?;
    Some(line[start..end].to_string())
}

/// The code spans of an item (its lines joined).
fn code_spans(item: &str) -> impl Iterator<Item = &str> {
    item.split('`').skip(1).step_by(2)
}

/// The sections of the document: crate directory → its items.
fn sections(doc: &str) -> BTreeMap<String, Vec<String>> {
    let mut out: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut current: Option<String> = None;
    let mut item: Option<String> = None;
    let mut flush = |current: &Option<String>, item: &mut Option<String>| {
        if let (Some(name), Some(text)) = (current, item.take()) {
            out.entry(name.clone()).or_default().push(text);
        }
    };
    for line in doc.lines() {
        if let Some(name) = section_header(line) {
            flush(&current, &mut item);
            current = Some(name);
            item = Some(line.to_string());
        } else if line.starts_with('#') {
            flush(&current, &mut item);
            current = None;
        } else if current.is_none() {
            continue;
        } else if line.trim().is_empty() {
            flush(&current, &mut item);
        } else if line.starts_with("- ") || item.is_none() {
            flush(&current, &mut item);
            item = Some(line.to_string());
        } else if let Some(text) = item.as_mut() {
            text.push(' ');
            text.push_str(line);
        }
    }
    flush(&current, &mut item);
    out
}

#[test]
fn architecture_names_every_crate_and_source_file() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = fs::read_to_string(root.join(DOC)).unwrap_or_else(|e| panic!("{DOC}: {e}"));

    let mut crates = BTreeSet::new();
    for entry in fs::read_dir(root.join("crates")).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            crates.insert(path.file_name().unwrap().to_string_lossy().into_owned());
        }
    }
    let named = crate_dirs_named(&doc);
    let in_layers = crate_dirs_named(&layers(&doc));
    let sections = sections(&doc);

    let mut missing = Vec::new();
    let mut stale = Vec::new();
    for name in named.difference(&crates) {
        stale.push(format!("crates/{name} (no such directory)"));
    }
    for name in &crates {
        if !in_layers.contains(name) {
            missing.push(format!("crates/{name} (the crate, under `## Layers`)"));
        }
        let src = root.join("crates").join(name).join("src");
        let mut files = BTreeSet::new();
        if src.is_dir() {
            rust_files(&src, &src, &mut files);
        }
        if files.is_empty() {
            continue;
        }
        let Some(items) = sections.get(name) else {
            missing.push(format!(
                "crates/{name}/src (a section `**<package>** (`crates/{name}/src`)`)"
            ));
            missing.extend(files.iter().map(|f| format!("crates/{name}/src/{f}")));
            continue;
        };
        let mut covered = BTreeSet::new();
        for item in items {
            let dirs: Vec<&str> = code_spans(item)
                .filter(|s| s.ends_with('/') && !s.contains(' '))
                .collect();
            for span in code_spans(item).filter(|s| s.ends_with(".rs") && !s.contains(' ')) {
                let mut hits: Vec<String> = if span.contains('/') {
                    vec![span.to_string()]
                } else {
                    dirs.iter()
                        .map(|d| format!("{d}{span}"))
                        .filter(|f| files.contains(f))
                        .collect()
                };
                if hits.is_empty() {
                    hits.push(span.to_string());
                }
                for hit in hits {
                    if files.contains(&hit) {
                        covered.insert(hit);
                    } else {
                        stale.push(format!(
                            "`{span}` in the section of crates/{name} (no such file)"
                        ));
                    }
                }
            }
        }
        missing.extend(
            files
                .difference(&covered)
                .map(|f| format!("crates/{name}/src/{f}")),
        );
    }

    let mut message = String::new();
    if !missing.is_empty() {
        message += &format!(
            "{DOC} does not show {} crate(s) or source file(s); add a line for each to {DOC} \
             (the rule is in crates/setloc/tests/architecture.rs):\n",
            missing.len()
        );
        for m in &missing {
            message += &format!("  {m}\n");
        }
    }
    if !stale.is_empty() {
        message += &format!(
            "{DOC} names {} thing(s) that do not exist; correct or remove them:\n",
            stale.len()
        );
        for s in &stale {
            message += &format!("  {s}\n");
        }
    }
    assert!(message.is_empty(), "\n{message}");
}
