//! The module rule of ARCHITECTURE.md: each top-level module of `src/` may use only the
//! modules listed for it. Reads every `crate::name` path in the sources (grouped imports
//! `use crate::{…}` are refused so that every path is seen).

use std::collections::BTreeMap;
use std::path::Path;

/// (module, modules it may use).
const ALLOWED: &[(&str, &[&str])] = &[
    ("error", &[]),
    ("units", &[]),
    ("format", &[]),
    ("rng", &[]),
    ("numerics", &["error"]),
    ("json", &["error"]),
    ("fsio", &["error"]),
    ("screw", &[]),
    ("qp", &["error"]),
    ("pareto", &[]),
    ("nsga2", &["pareto", "rng", "error"]),
    (
        "davies",
        &["screw", "qp", "numerics", "error", "rng", "json"],
    ),
    ("mechanism", &["davies", "screw", "qp", "json", "error"]),
    ("tire", &["numerics", "error", "json", "rng"]),
    (
        "vehicle",
        &[
            "davies", "screw", "qp", "tire", "numerics", "json", "units", "error",
        ],
    ),
    (
        "study",
        &[
            "vehicle", "tire", "pareto", "nsga2", "rng", "numerics", "json", "fsio", "units",
            "format", "error",
        ],
    ),
    (
        "report",
        &[
            "study", "vehicle", "tire", "json", "fsio", "units", "format", "error",
        ],
    ),
];

fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module of a source file (`src/study/runner.rs` → `study`).
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_string_lossy();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_string();
    (name != "lib" && name != "main").then_some(name)
}

/// Every module named by a `crate::name` path in `text`.
fn used_modules(text: &str) -> Result<Vec<String>, String> {
    let mut used = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            if rest.starts_with('{') {
                return Err(format!("line {}: grouped `crate::{{…}}` import", n + 1));
            }
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            // `crate::Error`, `crate::Result`: the root's re-exports of `error`.
            let first_upper = name.chars().next().is_some_and(|c| c.is_ascii_uppercase());
            used.push(if first_upper {
                "error".to_string()
            } else {
                name
            });
        }
    }
    Ok(used)
}

#[test]
fn modules_use_only_the_layers_below_them() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().copied().collect();
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut problems = Vec::new();
    for file in &files {
        let Some(module) = module_of(&src, file) else {
            continue;
        };
        let text = std::fs::read_to_string(file).unwrap();
        let used = match used_modules(&text) {
            Ok(u) => u,
            Err(e) => {
                problems.push(format!("{}: {e}", file.display()));
                continue;
            }
        };
        if module == "cli" {
            continue;
        }
        let Some(may_use) = allowed.get(module.as_str()) else {
            problems.push(format!(
                "{}: module '{module}' is not in the rule",
                file.display()
            ));
            continue;
        };
        for u in used {
            if u != module && !may_use.contains(&u.as_str()) {
                problems.push(format!("{}: '{module}' uses '{u}'", file.display()));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "module rule broken:\n{}",
        problems.join("\n")
    );
}

#[test]
fn only_the_command_layer_prints() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut problems = Vec::new();
    for file in &files {
        let module = module_of(&src, file);
        if module.as_deref() == Some("cli") || module.is_none() {
            continue;
        }
        let text = std::fs::read_to_string(file).unwrap();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            if ["println!", "print!(", "eprintln!", "eprint!(", "stdout()"]
                .iter()
                .any(|p| code.contains(p))
            {
                problems.push(format!("{}:{}: {}", file.display(), n + 1, line.trim()));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "printing outside src/cli:\n{}",
        problems.join("\n")
    );
}

#[test]
fn the_rule_checker_sees_every_form() {
    assert_eq!(
        used_modules("use crate::study::Study;\nlet x = crate::vehicle::GRAVITY; // crate::cli")
            .unwrap(),
        vec!["study", "vehicle"]
    );
    assert!(used_modules("use crate::{study, vehicle};").is_err());
}

/// The modules inside `src/<top>/` that a file of module `own` uses (`depth`: 0 for a file
/// directly in `src/<top>/` or the `mod.rs` of a folder there, 1 for a file in such a
/// folder): each `crate::<top>::name` path, and each `super::name` (depth 0) or
/// `super::super::name` (depth 1).
fn sibling_uses(top: &str, own: &str, depth: usize, text: &str) -> Vec<String> {
    let prefixes = [format!("crate::{top}::"), "super::".repeat(depth + 1)];
    let mut used = Vec::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        for prefix in &prefixes {
            for (i, _) in code.match_indices(prefix.as_str()) {
                // `super::super::x` holds `super::x`, which is not a sibling at depth 1.
                if depth == 0 && code[..i].ends_with("super::") {
                    continue;
                }
                let name: String = code[i + prefix.len()..]
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if name != own && !name.starts_with(char::is_uppercase) && !name.is_empty() {
                    used.push(name);
                }
            }
        }
    }
    used
}

/// The use graph of the modules directly inside `src/<top>/` (a folder is one module).
fn sibling_graph(top: &str) -> BTreeMap<String, std::collections::BTreeSet<String>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src").join(top);
    let mut files = Vec::new();
    sources(&dir, &mut files);
    let mut graph: BTreeMap<String, std::collections::BTreeSet<String>> = BTreeMap::new();
    for file in files {
        let rel = file.strip_prefix(&dir).unwrap();
        let parts: Vec<String> = rel
            .components()
            .map(|c| c.as_os_str().to_string_lossy().to_string())
            .collect();
        let own = parts[0].trim_end_matches(".rs").to_string();
        if own == "mod" {
            continue;
        }
        let depth = usize::from(parts.len() > 1 && parts[parts.len() - 1] != "mod.rs");
        let text = std::fs::read_to_string(&file).unwrap();
        let exists =
            |name: &str| dir.join(format!("{name}.rs")).is_file() || dir.join(name).is_dir();
        let uses = sibling_uses(top, &own, depth, &text);
        let entry = graph.entry(own).or_default();
        entry.extend(uses.into_iter().filter(|u| exists(u)));
    }
    graph
}

/// Each module's siblings that use it back, through any path.
fn cycles(graph: &BTreeMap<String, std::collections::BTreeSet<String>>) -> Vec<(String, String)> {
    let reach = |from: &str| {
        let mut seen = std::collections::BTreeSet::new();
        let mut stack = vec![from.to_string()];
        while let Some(m) = stack.pop() {
            for next in graph.get(&m).into_iter().flatten() {
                if seen.insert(next.clone()) {
                    stack.push(next.clone());
                }
            }
        }
        seen
    };
    let mut found = Vec::new();
    for (m, uses) in graph {
        for u in uses {
            if reach(u).contains(m) {
                found.push((m.clone(), u.clone()));
            }
        }
    }
    found
}

#[test]
fn the_modules_inside_study_and_report_use_each_other_in_one_direction() {
    assert_eq!(
        cycles(&sibling_graph("report")),
        Vec::<(String, String)>::new()
    );
    // The one loop left is the objective's: `objective_for` reads the `Study`, and
    // `validate` checks the spec's metric names against the objective (`dlc` is one).
    let objective = ["dlc", "objective", "validate"];
    let study: Vec<(String, String)> = cycles(&sibling_graph("study"))
        .into_iter()
        .filter(|(a, b)| !(objective.contains(&a.as_str()) && objective.contains(&b.as_str())))
        .collect();
    assert_eq!(study, Vec::<(String, String)>::new());
    let graph = sibling_graph("study");
    assert!(graph["kinds"].contains("session") && graph["session"].contains("output"));
    assert!(!graph["session"].contains("kinds"), "{graph:?}");
}
