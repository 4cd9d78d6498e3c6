//! The documentation's front door holds together: README.md stays a landing page (at most 200
//! lines), and every relative Markdown link and every repository path quoted in backticks in
//! README.md, ARCHITECTURE.md, CONTRIBUTING.md, BENCHMARKS.md, CHANGELOG.md, `docs/guide/*.md`
//! and `docs/design/*.md` names a file or folder of the repository; a link's `#anchor` into a
//! Markdown file names one of its headings. Every chapter of the guide is reachable from its
//! index. This is the guide's build check (the chapters are plain Markdown, read on GitHub or
//! in any viewer).

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

/// The most lines README.md may have.
const README_MAX_LINES: usize = 200;

/// Top-level folders of the repository: a backticked path starting with one of them is a
/// reference to a file of the repository and must exist.
const REPOSITORY_FOLDERS: [&str; 11] = [
    "common/",
    "server/",
    "worker/",
    "proto/",
    "tests/",
    "deploy/",
    "docs/",
    "data/",
    "experiments/",
    "fuzz/",
    ".ci/",
];

/// Files linked from the guide that another part of the repository generates: the NEAT config
/// key table is written from `common/evo`'s key declarations (issue 34, item 2). A link to one
/// of these is checked only once the file exists.
const GENERATED: [&str; 1] = ["docs/guide/neat-config-keys.md"];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .unwrap()
}

/// The documentation files the check covers, relative to the repository root.
fn documents() -> Vec<PathBuf> {
    let root = root();
    let mut files: Vec<PathBuf> = [
        "README.md",
        "ARCHITECTURE.md",
        "CONTRIBUTING.md",
        "BENCHMARKS.md",
        "CHANGELOG.md",
    ]
    .iter()
    .map(PathBuf::from)
    .collect();
    for folder in ["docs/guide", "docs/design"] {
        let mut chapters: Vec<PathBuf> = std::fs::read_dir(root.join(folder))
            .unwrap_or_else(|e| panic!("{folder}: {e}"))
            .map(|entry| entry.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "md"))
            .map(|p| p.strip_prefix(&root).unwrap().to_path_buf())
            .collect();
        chapters.sort();
        assert!(!chapters.is_empty(), "{folder} holds no chapter");
        files.extend(chapters);
    }
    files
}

fn read(relative: &Path) -> String {
    let path = root().join(relative);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The text outside fenced code blocks, line by line (numbered from 1); code spans are kept.
fn prose_lines(text: &str) -> Vec<(usize, &str)> {
    let mut fenced = false;
    let mut lines = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            lines.push((i + 1, line));
        }
    }
    lines
}

/// The line with its code spans removed, and the code spans themselves.
fn split_code_spans(line: &str) -> (String, Vec<&str>) {
    let mut prose = String::new();
    let mut spans = Vec::new();
    let mut rest = line;
    while let Some(open) = rest.find('`') {
        prose.push_str(&rest[..open]);
        let ticks = rest[open..].chars().take_while(|&c| c == '`').count();
        let fence = &rest[open..open + ticks];
        let after = &rest[open + ticks..];
        match after.find(fence) {
            Some(close) => {
                spans.push(after[..close].trim());
                rest = &after[close + ticks..];
            }
            None => {
                rest = after;
            }
        }
    }
    prose.push_str(rest);
    (prose, spans)
}

/// The targets of the inline links and images `[text](target)` / `![alt](target)` of a line.
fn link_targets(prose: &str) -> Vec<String> {
    let mut targets = Vec::new();
    let mut rest = prose;
    while let Some(at) = rest.find("](") {
        let after = &rest[at + 2..];
        let Some(close) = after.find(')') else { break };
        let target = after[..close].trim();
        // `[text](target "title")`: the title is not part of the target.
        let target = target.split_whitespace().next().unwrap_or("");
        targets.push(target.trim_matches(['<', '>']).to_string());
        rest = &after[close + 1..];
    }
    targets
}

/// GitHub's anchor of a heading: lower case, spaces to `-`, punctuation other than `-` and `_`
/// dropped.
fn anchor_of(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of a Markdown file's headings (a repeated heading gets `-1`, `-2`, … as on
/// GitHub).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    for (_, line) in prose_lines(text) {
        let Some(heading) = line.strip_prefix('#') else {
            continue;
        };
        let heading = heading.trim_start_matches('#');
        if !heading.starts_with(' ') {
            continue;
        }
        let base = anchor_of(&strip_links(heading));
        let mut anchor = base.clone();
        let mut n = 0;
        while seen.contains(&anchor) {
            n += 1;
            anchor = format!("{base}-{n}");
        }
        seen.insert(anchor);
    }
    seen
}

/// A heading's text as GitHub renders it: backticks and link targets removed.
fn strip_links(heading: &str) -> String {
    let mut out = String::new();
    let mut rest = heading;
    while let Some(at) = rest.find("](") {
        out.push_str(&rest[..at]);
        let after = &rest[at + 2..];
        match after.find(')') {
            Some(close) => rest = &after[close + 1..],
            None => rest = "",
        }
    }
    out.push_str(rest);
    out.replace(['`', '[', ']', '*'], "")
}

/// `base/relative` with `.` and `..` resolved, relative to the repository root; `None` when it
/// leaves the repository.
fn resolve(base: &Path, relative: &str) -> Option<PathBuf> {
    let joined = base.join(relative);
    let mut parts: Vec<Component> = Vec::new();
    for component in joined.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => {
                parts.pop()?;
            }
            c => parts.push(c),
        }
    }
    Some(parts.iter().collect())
}

/// Whether a backticked span is a path into the repository (and not a placeholder, a glob or a
/// command line).
fn repository_path(span: &str) -> Option<&str> {
    if span.contains(|c: char| c.is_whitespace() || "<>*{}|$=,".contains(c)) {
        return None;
    }
    let path = span.trim_end_matches(':');
    REPOSITORY_FOLDERS
        .iter()
        .any(|folder| path.starts_with(folder))
        .then_some(path)
}

#[test]
fn the_readme_is_a_landing_page() {
    let readme = read(Path::new("README.md"));
    let lines = readme.lines().count();
    assert!(
        lines <= README_MAX_LINES,
        "README.md has {lines} lines, more than {README_MAX_LINES}: move the detail into docs/guide/"
    );
    for needed in [
        "cargo run --release -p bha-server -- evolve",
        "cargo test --workspace --locked",
        "BHA_PAPER_DATA",
        "docs/guide/",
        "ARCHITECTURE.md",
    ] {
        assert!(
            readme.contains(needed),
            "README.md does not mention {needed}"
        );
    }
}

#[test]
fn every_link_and_repository_path_resolves() {
    let root = root();
    let mut broken = Vec::new();
    let mut checked = 0;
    for document in documents() {
        let text = read(&document);
        let folder = document.parent().unwrap_or(Path::new(""));
        for (number, line) in prose_lines(&text) {
            let (prose, spans) = split_code_spans(line);
            let at = format!("{}:{number}", document.display());
            for target in link_targets(&prose) {
                if target.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                    continue;
                }
                checked += 1;
                let (file, anchor) = match target.split_once('#') {
                    Some((file, anchor)) => (file, Some(anchor)),
                    None => (target.as_str(), None),
                };
                let path = if file.is_empty() {
                    Some(document.clone())
                } else {
                    resolve(folder, file)
                };
                let Some(path) = path else {
                    broken.push(format!("{at}: {target} leaves the repository"));
                    continue;
                };
                if GENERATED.iter().any(|g| Path::new(g) == path) && !root.join(&path).exists() {
                    continue;
                }
                if !root.join(&path).exists() {
                    broken.push(format!("{at}: {target}: no {}", path.display()));
                    continue;
                }
                if let Some(anchor) = anchor {
                    if path.extension().is_some_and(|e| e == "md")
                        && !anchors(&read(&path)).contains(anchor)
                    {
                        broken.push(format!("{at}: {target}: no heading #{anchor}"));
                    }
                }
            }
            for span in spans {
                let Some(path) = repository_path(span) else {
                    continue;
                };
                checked += 1;
                let file = path.split_once(['#', ':']).map_or(path, |(f, _)| f);
                if !root.join(file).exists() {
                    broken.push(format!("{at}: `{span}`: no such file or folder"));
                }
            }
        }
    }
    assert!(checked > 100, "only {checked} links and paths found");
    assert!(
        broken.is_empty(),
        "{} broken links or paths:\n{}",
        broken.len(),
        broken.join("\n")
    );
}

#[test]
fn every_guide_chapter_is_reachable_from_its_index() {
    let root = root();
    let index = read(Path::new("docs/guide/index.md"));
    let linked: BTreeSet<String> = prose_lines(&index)
        .into_iter()
        .flat_map(|(_, line)| link_targets(&split_code_spans(line).0))
        .map(|t| t.split('#').next().unwrap_or("").to_string())
        .collect();
    for chapter in documents() {
        let Ok(name) = chapter.strip_prefix("docs/guide") else {
            continue;
        };
        let name = name.to_str().unwrap();
        if name == "index.md" {
            continue;
        }
        assert!(
            linked.contains(name),
            "docs/guide/{name} is not linked from docs/guide/index.md"
        );
        assert!(root.join(&chapter).is_file());
    }
    for generated in GENERATED {
        let name = generated.strip_prefix("docs/guide/").unwrap();
        assert!(
            linked.contains(name),
            "docs/guide/index.md does not link {name}"
        );
    }
}

#[test]
fn the_anchor_rule_is_githubs() {
    assert_eq!(anchor_of("The paper's data"), "the-papers-data");
    assert_eq!(
        anchor_of(&strip_links("Evolving a controller: `bha-server evolve`")),
        "evolving-a-controller-bha-server-evolve"
    );
    assert_eq!(
        anchors("# A\n## A\n```\n# not a heading\n```\n"),
        ["a", "a-1"].into_iter().map(String::from).collect()
    );
    assert_eq!(
        link_targets("see [x](a.md#b) and ![y](../f.png \"t\")"),
        ["a.md#b", "../f.png"]
    );
    assert_eq!(
        resolve(Path::new("docs/guide"), "../../README.md"),
        Some(PathBuf::from("README.md"))
    );
    assert_eq!(resolve(Path::new("docs"), "../../x"), None);
}
