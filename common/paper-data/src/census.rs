//! The census of the tests that need the paper's data: every call of [`MARKER`] in the
//! workspace's sources, with the files it names. `bha-paper-data-check`'s build script reports
//! from it how many tests cannot run, and its test checks that each call is the gate of exactly
//! one test, so the count is a count of tests.

use std::fs;
use std::path::{Path, PathBuf};

/// The call that gates a test on the paper's data ([`crate::test_files`]), written out in full
/// in every test so the census finds it. (Built with `concat!` so this line is not a call.)
pub const MARKER: &str = concat!("bha_paper_data", "::test_files(");

/// One gated test: where the call is and the files it names.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Use {
    /// The source file.
    pub source: PathBuf,
    /// The line of the call (1-based).
    pub line: usize,
    /// The files it names, as in [`crate::FILES`].
    pub files: Vec<String>,
    /// The function the call is in, when the lines above it are `#[test]` (or
    /// `#[tokio::test…]`) attributes.
    pub test: Option<String>,
}

/// The workspace's gated tests and the source folders they were read from.
#[derive(Clone, Debug, Default)]
pub struct Census {
    /// Every call of [`MARKER`], in source order.
    pub uses: Vec<Use>,
    /// The folders read (each member's `src/`, `tests/`, `benches/`, `examples/` that exist): a
    /// build script reruns when they change.
    pub folders: Vec<PathBuf>,
}

/// Takes the census of the workspace at `root`: the members listed in its `Cargo.toml`.
///
/// # Errors
/// A message naming the file when the manifest or a source cannot be read, or a call of
/// [`MARKER`] does not take an array of string literals.
pub fn take(root: &Path) -> Result<Census, String> {
    let manifest = root.join("Cargo.toml");
    let text = fs::read_to_string(&manifest)
        .map_err(|e| format!("{}: cannot read: {e}", manifest.display()))?;
    let members = members(&text).map_err(|e| format!("{}: {e}", manifest.display()))?;
    let mut census = Census::default();
    for member in members {
        for sub in ["src", "tests", "benches", "examples"] {
            let folder = root.join(&member).join(sub);
            if folder.is_dir() {
                let mut sources = Vec::new();
                rust_files(&folder, &mut sources)?;
                sources.sort();
                for source in sources {
                    let text = fs::read_to_string(&source)
                        .map_err(|e| format!("{}: cannot read: {e}", source.display()))?;
                    census.uses.extend(
                        uses_in(&source, &text).map_err(|e| format!("{}:{e}", source.display()))?,
                    );
                }
                census.folders.push(folder);
            }
        }
    }
    Ok(census)
}

/// The `members = [...]` of a workspace manifest.
///
/// # Errors
/// If there is no such list or it holds anything but string literals.
pub fn members(manifest: &str) -> Result<Vec<String>, String> {
    let start = manifest
        .lines()
        .scan(0, |offset, line| {
            let at = *offset;
            *offset += line.len() + 1;
            Some((at, line))
        })
        .find(|(_, line)| {
            line.trim_start()
                .strip_prefix("members")
                .is_some_and(|r| r.trim_start().starts_with('='))
        })
        .map(|(at, line)| at + line.find('=').unwrap_or(0) + 1)
        .ok_or("no `members = [...]` in [workspace]")?;
    let (list, _) = string_array(&manifest[start..]).ok_or("`members` is not a list of strings")?;
    Ok(list)
}

/// Collects the `.rs` files under `folder`.
fn rust_files(folder: &Path, out: &mut Vec<PathBuf>) -> Result<(), String> {
    let entries =
        fs::read_dir(folder).map_err(|e| format!("{}: cannot list: {e}", folder.display()))?;
    for entry in entries {
        let path = entry
            .map_err(|e| format!("{}: cannot list: {e}", folder.display()))?
            .path();
        if path.is_dir() {
            rust_files(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    Ok(())
}

/// The calls of [`MARKER`] in the text of `source`, outside `//` comments: their line, the files
/// they name and the test function they are in.
///
/// # Errors
/// `LINE: …` when a call does not take an array of string literals.
pub fn uses_in(source: &Path, text: &str) -> Result<Vec<Use>, String> {
    let lines: Vec<&str> = text.lines().collect();
    let mut offset = 0;
    let mut found = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        if let Some(col) = code.find(MARKER) {
            let rest = &text[offset + col + MARKER.len()..];
            let files = string_array(rest)
                .filter(|(_, after)| after.trim_start().starts_with(')'))
                .map(|(files, _)| files)
                .or_else(|| the_morphologies(rest))
                .ok_or_else(|| {
                    format!(
                        "{}: {MARKER}…) must take an array of string literals or \
                         {MORPHOLOGIES_NAME} (the census of the tests that need the paper's data \
                         reads them)",
                        i + 1
                    )
                })?;
            found.push(Use {
                source: source.to_path_buf(),
                line: i + 1,
                files,
                test: enclosing_test(&lines[..=i]),
            });
        }
        offset += line.len() + 1;
    }
    Ok(found)
}

/// The name of the function the last of `lines` is in, if the lines just above its `fn` line are
/// attributes among which is `#[test]` or `#[tokio::test…]`.
fn enclosing_test(lines: &[&str]) -> Option<String> {
    let at = lines.iter().rposition(|l| fn_name(l).is_some())?;
    let name = fn_name(lines[at])?;
    let attributes = lines[..at]
        .iter()
        .rev()
        .map(|l| l.trim())
        .take_while(|l| l.starts_with("#[") || l.starts_with("//"));
    attributes
        .into_iter()
        .any(|a| a == "#[test]" || a.starts_with("#[tokio::test"))
        .then(|| name.to_owned())
}

/// The name declared by a line that starts a function (`fn x(`, `pub fn x(`, `async fn x(`).
fn fn_name(line: &str) -> Option<&str> {
    let mut rest = line.trim_start();
    for prefix in ["pub(crate) ", "pub ", "async "] {
        rest = rest.strip_prefix(prefix).unwrap_or(rest);
    }
    let rest = rest.strip_prefix("fn ")?;
    let end = rest.find(|c: char| !(c.is_alphanumeric() || c == '_'))?;
    Some(&rest[..end])
}

/// How a gate names the paper's three catheters ([`crate::MORPHOLOGIES`]).
const MORPHOLOGIES_NAME: &str = concat!("bha_paper_data", "::MORPHOLOGIES");

/// The paper's three catheters when `text` starts with [`MORPHOLOGIES_NAME`] and the call's `)`.
fn the_morphologies(text: &str) -> Option<Vec<String>> {
    let after = text.trim_start().strip_prefix(MORPHOLOGIES_NAME)?;
    after.trim_start().starts_with(')').then(|| {
        crate::MORPHOLOGIES
            .iter()
            .map(|f| (*f).to_owned())
            .collect()
    })
}

/// A `[ "a", "b", ]` array of string literals (without escapes) at the start of `text` (after
/// whitespace), and the text after its `]`.
fn string_array(text: &str) -> Option<(Vec<String>, &str)> {
    let mut rest = text.trim_start().strip_prefix('[')?;
    let mut items = Vec::new();
    loop {
        rest = rest.trim_start();
        if let Some(after) = rest.strip_prefix(']') {
            return Some((items, after));
        }
        let body = rest.strip_prefix('"')?;
        let end = body.find(['"', '\\'])?;
        if body[end..].starts_with('\\') {
            return None;
        }
        items.push(body[..end].to_owned());
        rest = body[end + 1..].trim_start();
        rest = rest.strip_prefix(',').unwrap_or(rest);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_each_gate_with_its_files_and_test() {
        let text = format!(
            "//! {MARKER}[\"doc\"])\n\
             #[test]\n\
             fn one() {{\n    let Some([p]) = {MARKER}[\"morphologies/catheter_1.json\"]) else {{ return }};\n}}\n\
             \n\
             #[tokio::test(flavor = \"multi_thread\")]\n\
             // a comment\n\
             async fn two() {{\n    if {MARKER}[\n        \"reference/a\",\n        \"reference/b\",\n    ])\n    .is_none() {{ return; }}\n}}\n\
             fn helper() {{ {MARKER}[]); }}\n\
             #[test]\n\
             fn three() {{ {MARKER}{MORPHOLOGIES_NAME}); }}\n"
        );
        let uses: Vec<_> = uses_in(Path::new("t.rs"), &text)
            .unwrap()
            .into_iter()
            .map(|u| (u.line, u.files, u.test))
            .collect();
        assert_eq!(
            uses,
            vec![
                (
                    4,
                    vec!["morphologies/catheter_1.json".to_owned()],
                    Some("one".to_owned())
                ),
                (
                    10,
                    vec!["reference/a".to_owned(), "reference/b".to_owned()],
                    Some("two".to_owned())
                ),
                (16, vec![], None),
                (
                    18,
                    crate::MORPHOLOGIES.map(str::to_owned).to_vec(),
                    Some("three".to_owned())
                ),
            ]
        );
    }

    #[test]
    fn a_gate_without_literal_files_is_refused_with_its_line() {
        let text = format!("#[test]\nfn t() {{\n    {MARKER}FILES);\n}}\n");
        let err = uses_in(Path::new("t.rs"), &text).unwrap_err();
        assert!(err.starts_with("3: "), "{err}");
        let text = format!("fn t() {{ {MARKER}[\"a\\\"b\"]); }}\n");
        assert!(uses_in(Path::new("t.rs"), &text).is_err());
    }

    #[test]
    fn reads_the_members_of_a_manifest() {
        let manifest =
            "[workspace]\nresolver = \"2\"\nmembers = [\"proto\",\n  \"common/sim\", ]\n";
        assert_eq!(members(manifest).unwrap(), vec!["proto", "common/sim"]);
        assert!(members("[workspace]\n").is_err());
        assert!(members("[workspace]\nmembers = [proto]\n").is_err());
    }
}
