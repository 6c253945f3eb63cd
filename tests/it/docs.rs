//! The documentation's links and paths: every relative link of README.md, ARCHITECTURE.md,
//! docs/*.md and studies/README.md reaches a file of the repository, every `#anchor` a
//! heading of that file (as GitHub names headings), and every `src/…` or `tests/…` path in
//! backticks exists.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use crate::common::root;

/// The documents, relative to the repository.
fn documents() -> Vec<PathBuf> {
    let mut list: Vec<PathBuf> = ["README.md", "ARCHITECTURE.md", "studies/README.md"]
        .iter()
        .map(PathBuf::from)
        .collect();
    for entry in std::fs::read_dir(root().join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            list.push(path.strip_prefix(root()).unwrap().to_path_buf());
        }
    }
    list.sort();
    list
}

/// GitHub's anchor of a heading: lower case, letters, digits, `-`, `_` and spaces kept, spaces
/// as `-`; a repeated heading gets `-1`, `-2`, ….
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut set = BTreeSet::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.starts_with("```") {
            fenced = !fenced;
        }
        let Some(heading) = line.strip_prefix('#').filter(|_| !fenced) else {
            continue;
        };
        let heading = heading.trim_start_matches('#').trim();
        let slug: String = heading
            .to_lowercase()
            .chars()
            .filter(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | ' '))
            .map(|c| if c == ' ' { '-' } else { c })
            .collect();
        let n = seen.entry(slug.clone()).or_insert(0);
        set.insert(if *n == 0 { slug } else { format!("{slug}-{n}") });
        *n += 1;
    }
    set
}

/// The relative links `](target)` of a document outside code spans and fences: (line, target).
fn links(text: &str) -> Vec<(usize, String)> {
    let mut list = Vec::new();
    let mut fenced = false;
    for (i, line) in text.lines().enumerate() {
        if line.starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        for piece in line.split("](").skip(1) {
            let Some(end) = piece.find(')') else { continue };
            let target = &piece[..end];
            if !target.contains("://") && !target.starts_with("mailto:") {
                list.push((i + 1, target.to_string()));
            }
        }
    }
    list
}

/// What is wrong with the links of `doc` (its `text`), one line each.
fn broken_links(doc: &Path, text: &str) -> Vec<String> {
    let mut problems = Vec::new();
    for (line, target) in links(text) {
        let (file, anchor) = match target.split_once('#') {
            Some((file, anchor)) => (file, Some(anchor)),
            None => (target.as_str(), None),
        };
        let path = if file.is_empty() {
            doc.to_path_buf()
        } else {
            doc.parent().unwrap().join(file)
        };
        let full = root().join(&path);
        if !full.exists() {
            problems.push(format!("{}:{line}: {target}: no such file", doc.display()));
            continue;
        }
        if let Some(anchor) = anchor {
            let text = std::fs::read_to_string(&full).unwrap();
            if !anchors(&text).contains(anchor) {
                problems.push(format!(
                    "{}:{line}: {target}: no such heading",
                    doc.display()
                ));
            }
        }
    }
    problems
}

#[test]
fn every_link_reaches_a_file_and_a_heading() {
    let mut problems = Vec::new();
    for doc in documents() {
        let text = std::fs::read_to_string(root().join(&doc)).unwrap();
        problems.extend(broken_links(&doc, &text));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn every_source_and_test_path_in_backticks_exists() {
    let mut problems = Vec::new();
    for doc in documents() {
        let text = std::fs::read_to_string(root().join(&doc)).unwrap();
        for (i, line) in text.lines().enumerate() {
            for span in line.split('`').skip(1).step_by(2) {
                let looks_like_path = (span.starts_with("src/") || span.starts_with("tests/"))
                    && span.ends_with(".rs")
                    && !span.contains(' ');
                if looks_like_path && !root().join(span).exists() {
                    problems.push(format!("{}:{}: {span}: no such file", doc.display(), i + 1));
                }
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The checker itself: GitHub's anchors of known headings, and a broken file, a broken anchor
/// and a link inside a code fence (ignored) on a made-up document.
#[test]
fn the_link_checker_finds_broken_links() {
    let names = anchors(
        "# Outputs of `simulate`\n## 11. Verification mode: the kinematic turn\n### Threshold searches (`threshold`, `min_vsa`)\n## Notes\n## Notes\n",
    );
    for expected in [
        "outputs-of-simulate",
        "11-verification-mode-the-kinematic-turn",
        "threshold-searches-threshold-min_vsa",
        "notes",
        "notes-1",
    ] {
        assert!(names.contains(expected), "{expected}: {names:?}");
    }
    let doc = Path::new("docs/made_up.md");
    let text = "See [a](formats.md#outputs-of-simulate), [b](nowhere.md), \
                [c](formats.md#no-such-heading).\n```\n[d](nowhere.md)\n```\n";
    let problems = broken_links(doc, text);
    assert_eq!(problems.len(), 2, "{problems:?}");
    assert!(
        problems[0].contains("nowhere.md: no such file"),
        "{problems:?}"
    );
    assert!(problems[1].contains("no such heading"), "{problems:?}");
}
