//! The library's module graph has no cycles: no module imports from a module that
//! imports it back (directly or around a longer loop), so every stage can be read, tested
//! and replaced from the bottom up. And no source file grows past ~600 lines without
//! saying at its top why.
//!
//! The graph is read from the sources: every `use crate::...`, `use super::...` and
//! inline `crate::a::b::` path names the module it reaches (the longest prefix that is a
//! module of the crate). A parent's `mod child;` declaration is not an import; its
//! `pub use child::X` re-export is.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Module path (`["sampler", "ewa"]`) -> source file.
fn modules(src: &Path) -> BTreeMap<Vec<String>, PathBuf> {
    let mut out = BTreeMap::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let rel = path.strip_prefix(src).unwrap();
            let mut parts: Vec<String> = rel
                .iter()
                .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
                .collect();
            if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
                parts.pop();
            }
            out.insert(parts, path);
        }
    }
    out
}

/// The module-path tokens after `prefix` in `line` (e.g. `crate::sampler::ewa::X` ->
/// `[sampler, ewa, X]`), for every occurrence; `{a, b}` groups expand to each member.
fn paths_after(line: &str, prefix: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().last();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // e.g. `$crate::`, `mycrate::`
        }
        let mut base: Vec<String> = Vec::new();
        let mut chars = rest;
        loop {
            let end = chars
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(chars.len());
            if end == 0 {
                break;
            }
            base.push(chars[..end].to_string());
            chars = &chars[end..];
            if let Some(next) = chars.strip_prefix("::") {
                chars = next;
            } else {
                break;
            }
        }
        if chars.starts_with('{') {
            // `use crate::a::{b, c::d}`: one path per member (first segment is enough).
            let group = &chars[1..chars.find('}').unwrap_or(chars.len())];
            for member in group.split(',') {
                let member = member.trim();
                let first: String = member
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if first == "self" {
                    out.push(base.clone());
                } else if !first.is_empty() {
                    let mut p = base.clone();
                    p.push(first);
                    out.push(p);
                }
            }
            continue;
        }
        out.push(base);
    }
    out
}

/// The modules `module` (defined in `file`) imports, among `all`.
fn imports(module: &[String], file: &Path, all: &BTreeSet<Vec<String>>) -> BTreeSet<Vec<String>> {
    let text = std::fs::read_to_string(file).unwrap();
    let mut out = BTreeSet::new();
    let parent: Vec<String> = module[..module.len().saturating_sub(1)].to_vec();
    // `super` of a file module is its parent; a `#[cfg(test)] mod tests { use super::* }`
    // inside a file refers to the file itself: skip everything from such a block on.
    let body = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => &text[..],
    };
    for line in body.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut targets = paths_after(code, "crate::");
        for p in paths_after(code, "super::") {
            let mut full = parent.clone();
            full.extend(p);
            targets.push(full);
        }
        for mut p in paths_after(code, "use ") {
            // `use child::X` / `pub use child::X` / `use self::child`: relative to this
            // module (`use crate::` and `use super::` paths were read above).
            if p.first().is_some_and(|s| s == "self") {
                p.remove(0);
            }
            let mut full = module.to_vec();
            full.extend(p);
            targets.push(full);
        }
        // Inline paths into a child module: `html::page(...)` in `report`.
        for child in all
            .iter()
            .filter(|m| m.len() == module.len() + 1 && m.starts_with(module))
        {
            let name = format!("{}::", child[module.len()]);
            if paths_after(code, &name).iter().any(|_| true) {
                targets.push(child.clone());
            }
        }
        for t in targets {
            // The longest prefix that is a module.
            if let Some(m) = (1..=t.len())
                .rev()
                .map(|n| t[..n].to_vec())
                .find(|m| all.contains(m))
            {
                if m != module {
                    out.insert(m);
                }
            }
        }
    }
    out
}

#[test]
fn no_module_imports_a_module_that_imports_it_back() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mods = modules(&src);
    let all: BTreeSet<Vec<String>> = mods.keys().cloned().collect();
    assert!(all.contains(&vec!["pipeline".to_string()]), "{all:?}");
    let graph: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = mods
        .iter()
        .map(|(m, f)| (m.clone(), imports(m, f, &all)))
        .collect();
    // A sanity check that the reader sees imports at all.
    assert!(graph[&vec!["pipeline".to_string()]].contains(&vec!["raster".to_string()]));
    // Depth-first search for a cycle.
    let mut cycles = Vec::new();
    for start in graph.keys() {
        let mut stack = vec![(start.clone(), vec![start.clone()])];
        let mut seen = BTreeSet::new();
        while let Some((m, path)) = stack.pop() {
            for next in &graph[&m] {
                if next == start {
                    let names: Vec<String> = path.iter().map(|p| p.join("::")).collect();
                    cycles.push(format!("{} -> {}", names.join(" -> "), start.join("::")));
                } else if seen.insert(next.clone()) {
                    let mut p = path.clone();
                    p.push(next.clone());
                    stack.push((next.clone(), p));
                }
            }
        }
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn long_files_say_why_at_the_top() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut long = Vec::new();
    for dir in ["src", "tests", "benches"] {
        for (_, file) in modules(&root.join(dir)) {
            let text = std::fs::read_to_string(&file).unwrap();
            let head: String = text.lines().take(30).collect::<Vec<_>>().join("\n");
            if text.lines().count() > 600 && !head.contains("Why this file is long") {
                long.push(format!(
                    "{} ({} lines)",
                    file.display(),
                    text.lines().count()
                ));
            }
        }
    }
    assert!(
        long.is_empty(),
        "files over 600 lines with no \"Why this file is long\" note in their first 30 lines:\n{}",
        long.join("\n")
    );
}
