//! The module rule of ARCHITECTURE.md: each top-level module of `src/` uses exactly the
//! modules its edges table lists (no more, and none listed in vain), and the modules inside
//! `vehicle`, `study` and `report` use each other in one direction. Reads every `crate::name` path in the sources (grouped imports
//! `use crate::{…}` are refused so that every path is seen).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The edges table of ARCHITECTURE.md (section "The edges"): module → the modules it uses,
/// in rows `| \`module\` | \`a\`, \`b\` |` (`—` for none).
fn documented_edges() -> BTreeMap<String, BTreeSet<String>> {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("ARCHITECTURE.md"))
            .unwrap();
    let section = doc
        .split("\n## The edges\n")
        .nth(1)
        .expect("ARCHITECTURE.md has a section \"The edges\"");
    let names = |cell: &str| -> BTreeSet<String> {
        cell.split(',')
            .map(|n| n.trim().trim_matches('`').to_string())
            .filter(|n| !n.is_empty() && n != "—")
            .collect()
    };
    let mut edges = BTreeMap::new();
    for line in section.lines().take_while(|l| !l.starts_with("## ")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() == 4 && cells[1].starts_with('`') {
            edges.insert(cells[1].trim_matches('`').to_string(), names(cells[2]));
        }
    }
    assert!(
        !edges.is_empty(),
        "no rows in ARCHITECTURE.md's edges table"
    );
    edges
}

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
fn modules_use_exactly_the_modules_architecture_md_lists() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let documented = documented_edges();
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut problems = Vec::new();
    let mut used_by: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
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
        let Some(may_use) = documented.get(&module) else {
            problems.push(format!(
                "{}: module '{module}' is not in ARCHITECTURE.md's edges",
                file.display()
            ));
            continue;
        };
        for u in used.into_iter().filter(|u| *u != module) {
            if !may_use.contains(&u) {
                problems.push(format!("{}: '{module}' uses '{u}'", file.display()));
            }
            used_by.entry(module.clone()).or_default().insert(u);
        }
    }
    // An edge the table grants that no file uses would let a new dependency pass silently.
    for (module, listed) in &documented {
        let used = used_by.get(module).cloned().unwrap_or_default();
        for unused in listed.difference(&used) {
            problems.push(format!(
                "ARCHITECTURE.md lists '{module}' → '{unused}', which no file of '{module}' uses"
            ));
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

/// The use graph of the files inside `src/<top>/`, each file its own module named by its
/// path (`dynamic::eval`; a folder's `mod.rs`, which only declares and re-exports, is left
/// out): each `crate::<top>::…` and `super::…` path resolved to the longest module it names.
fn file_graph(top: &str) -> BTreeMap<String, BTreeSet<String>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src").join(top);
    let mut files = Vec::new();
    sources(&dir, &mut files);
    let module_of = |file: &Path| -> Vec<String> {
        let rel = file.strip_prefix(&dir).unwrap().with_extension("");
        rel.components()
            .map(|c| c.as_os_str().to_string_lossy().to_string())
            .collect()
    };
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(f)).collect();
    let resolve = |path: Vec<String>| -> Option<String> {
        (1..=path.len()).rev().find_map(|k| {
            let head = path[..k].to_vec();
            let mut as_folder = head.clone();
            as_folder.push("mod".into());
            (modules.contains(&head) || modules.contains(&as_folder)).then(|| head.join("::"))
        })
    };
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in &files {
        let own = module_of(file);
        if own.last().is_some_and(|n| n == "mod") {
            continue;
        }
        let name = own.join("::");
        let text = std::fs::read_to_string(file).unwrap();
        let code: String = text
            .split("#[cfg(test)]")
            .next()
            .unwrap_or("")
            .lines()
            .map(|l| l.split("//").next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join("\n");
        let word = |rest: &str| -> Vec<String> {
            let path: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            path.split("::")
                .filter(|p| !p.is_empty())
                .map(String::from)
                .collect()
        };
        let mut uses = BTreeSet::new();
        let crate_prefix = format!("crate::{top}::");
        for (i, _) in code.match_indices(&crate_prefix) {
            uses.extend(resolve(word(&code[i + crate_prefix.len()..])));
        }
        for (i, _) in code.match_indices("super::") {
            if code[..i].ends_with("super::") {
                continue;
            }
            let rest = &code[i..];
            let ups = rest.matches("super::").count().min(
                rest.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == ':'))
                    .next()
                    .unwrap_or("")
                    .matches("super")
                    .count(),
            );
            let base = &own[..own.len().saturating_sub(ups)];
            let tail = word(&rest["super::".len() * ups..]);
            uses.extend(resolve([base.to_vec(), tail].concat()));
        }
        uses.retain(|u| *u != name && !name.starts_with(&format!("{u}::")));
        graph.entry(name).or_default().extend(uses);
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
fn the_modules_inside_vehicle_study_and_report_use_each_other_in_one_direction() {
    // `vehicle`'s two models are folders of several concepts each (the quasi-static model's
    // step and run, the dynamic model's parameters, evaluation and run), which the run
    // skeleton and the validated vehicle use one by one: its rule is between files.
    let vehicle = file_graph("vehicle");
    assert!(vehicle["dynamic::run"].contains("run"), "{vehicle:?}");
    assert_eq!(cycles(&vehicle), Vec::<(String, String)>::new());
    assert_eq!(
        cycles(&sibling_graph("report")),
        Vec::<(String, String)>::new()
    );
    assert_eq!(
        cycles(&sibling_graph("study")),
        Vec::<(String, String)>::new()
    );
    let graph = sibling_graph("study");
    assert!(graph["kinds"].contains("session") && graph["session"].contains("output"));
    assert!(!graph["session"].contains("kinds"), "{graph:?}");
}
