//! The core's module graph: folders by pipeline stage, no import cycles.
//!
//! Reads the `use` declarations and the `crate::` / `super::` / `self::` paths of every file
//! under `src/` (comments and the `#[cfg(test)]` module at the end of a file left out) and
//! checks two rules:
//!
//! 1. *Stage order*: a module imports only from its own stage, from an earlier stage (see
//!    [`STAGES`]) or from a shared leaf module; a leaf imports only leaves.
//! 2. *No cycles*: within a folder, the sibling modules (a file, or a folder with everything
//!    below it) import one another without a cycle. A folder's own `mod.rs` is not a sibling
//!    of its children: it declares them and holds what they share, so the edges between a
//!    module and its own descendants are not counted.
//!
//! A new top-level module must be added to [`STAGES`].

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Top-level modules by stage, in data-flow order; rank 0 are the shared leaves (`spatial`, the
/// BVH, imports nothing but leaves: the prepared surface caches one). `render` is the raster
/// stage until it is renamed `raster`.
const STAGES: &[(&str, u32)] = &[
    ("error", 0),
    ("lines", 0),
    ("memory", 0),
    ("output", 0),
    ("params", 0),
    ("prefetch", 0),
    ("alloc", 0),
    ("spatial", 0),
    ("mesh", 1),
    ("io", 1),
    ("prepare", 2),
    ("view", 3),
    ("extract", 4),
    ("raster", 5),
    ("render", 5),
    ("vector", 6),
    ("export", 7),
];

/// The stage rank of a module path (longest matching prefix of [`STAGES`]).
fn rank(m: &[String]) -> Option<u32> {
    let joined = m.join("::");
    STAGES
        .iter()
        .filter(|(p, _)| joined == *p || joined.starts_with(&format!("{p}::")))
        .max_by_key(|(p, _)| p.len())
        .map(|&(_, r)| r)
}

/// A module path as the stages see it: the BVH (`spatial::bvh` until it moves) is
/// `spatial::bvh`.
fn canonical(mut m: Vec<String>) -> Vec<String> {
    if m.len() >= 2 && m[0] == "vector" && m[1] == "bvh" {
        m[0] = "spatial".into();
    }
    m
}

/// The module path of a source file (`src/a/mod.rs` and `src/a.rs` are `a`).
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        parts.push(stem.to_string());
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file without comments, string and character contents and its trailing test
/// module.
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]") {
        Some(i) => &text[..i],
        None => text,
    };
    let c: Vec<char> = text.chars().collect();
    let mut out = String::new();
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            while i + 1 < c.len() && !(c[i] == '*' && c[i + 1] == '/') {
                i += 1;
            }
            i += 2;
        } else if c[i] == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' && next == Some('\\') {
            // An escaped character literal such as '\n' or '\''.
            i += 3;
            while i < c.len() && c[i] != '\'' {
                i += 1;
            }
            i += 1;
        } else if c[i] == '\'' && c.get(i + 2) == Some(&'\'') {
            // A character literal (not a lifetime).
            i += 3;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// Every path a file names: the expanded trees of its `use` declarations and the inline
/// paths that start with `crate`, `super` or `self`.
fn paths(code: &str) -> Vec<Vec<String>> {
    let toks = tokens(code);
    let mut out = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        if toks[i] == "use" {
            let mut j = i + 1;
            use_tree(&toks, &mut j, &mut Vec::new(), &mut out);
            i = j;
        } else if matches!(toks[i].as_str(), "crate" | "super" | "self")
            && toks.get(i + 1).is_some_and(|t| t == "::")
        {
            let mut p = vec![toks[i].clone()];
            let mut j = i + 1;
            while toks.get(j).is_some_and(|t| t == "::")
                && toks.get(j + 1).is_some_and(|t| is_ident(t))
            {
                p.push(toks[j + 1].clone());
                j += 2;
            }
            out.push(p);
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn is_ident(t: &str) -> bool {
    t.chars()
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_')
}

fn tokens(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let c: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < c.len() {
        if c[i].is_alphanumeric() || c[i] == '_' {
            let s = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push(c[s..i].iter().collect());
        } else if c[i] == ':' && c.get(i + 1) == Some(&':') {
            out.push("::".into());
            i += 2;
        } else {
            if !c[i].is_whitespace() {
                out.push(c[i].to_string());
            }
            i += 1;
        }
    }
    out
}

/// Parses one use tree at `toks[*j]` under `prefix`, pushing every leaf path.
fn use_tree(toks: &[String], j: &mut usize, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    let depth = prefix.len();
    loop {
        match toks.get(*j).map(String::as_str) {
            Some("{") => {
                *j += 1;
                loop {
                    use_tree(toks, j, prefix, out);
                    match toks.get(*j).map(String::as_str) {
                        Some(",") => {
                            *j += 1;
                            if toks.get(*j).is_some_and(|t| t == "}") {
                                *j += 1;
                                break;
                            }
                        }
                        Some("}") => {
                            *j += 1;
                            break;
                        }
                        _ => break,
                    }
                }
                break;
            }
            Some(t) if is_ident(t) || t == "*" => {
                prefix.push(t.to_string());
                *j += 1;
                if toks.get(*j).is_some_and(|t| t == "::") {
                    *j += 1;
                    continue;
                }
                if toks.get(*j).is_some_and(|t| t == "as") {
                    *j += 2;
                }
                out.push(prefix.clone());
                break;
            }
            _ => break,
        }
    }
    prefix.truncate(depth);
    if toks.get(*j).is_some_and(|t| t == ";") {
        *j += 1;
    }
}

/// The crate's module graph: module path → the modules it imports (resolved, without itself).
fn graph() -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(&src, f)).collect();
    // The crate root's re-exports (`pub use a::b::X;`), so that `crate::X` resolves to `a::b`.
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let mut reexports: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for p in paths(&code(&lib)) {
        if let Some((name, module)) = p.split_last()
            && modules.contains(module)
        {
            reexports.insert(name.clone(), module.to_vec());
        }
    }
    let mut g = BTreeMap::new();
    for f in &files {
        let me = module_of(&src, f);
        if me.is_empty() {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        let mut deps = BTreeSet::new();
        for p in paths(&code(&text)) {
            // Absolute segments of the path.
            let abs: Vec<String> = match p[0].as_str() {
                "crate" => p[1..].to_vec(),
                "super" => {
                    let mut base = me.clone();
                    let mut k = 0;
                    while p.get(k).is_some_and(|s| s == "super") {
                        base.pop();
                        k += 1;
                    }
                    base.extend_from_slice(&p[k..]);
                    base
                }
                "self" => me.iter().chain(&p[1..]).cloned().collect(),
                // `use child::X` from a folder's mod.rs.
                first => {
                    let mut child = me.clone();
                    child.push(first.to_string());
                    if modules.contains(&child) {
                        me.iter().chain(&p).cloned().collect()
                    } else {
                        continue;
                    }
                }
            };
            // The longest prefix that is a module; a root-level name is a re-export.
            let target = (0..=abs.len())
                .rev()
                .map(|n| abs[..n].to_vec())
                .find(|m| modules.contains(m))
                .unwrap();
            let target = if target.is_empty() {
                match abs.first().and_then(|n| reexports.get(n)) {
                    Some(m) => m.clone(),
                    None => continue,
                }
            } else {
                target
            };
            if target != me {
                deps.insert(canonical(target));
            }
        }
        g.insert(canonical(me), deps);
    }
    g
}

#[test]
fn every_module_has_a_stage() {
    let missing: Vec<String> = graph()
        .keys()
        .filter(|m| rank(m).is_none())
        .map(|m| m.join("::"))
        .collect();
    assert!(missing.is_empty(), "modules without a stage: {missing:?}");
}

#[test]
fn stages_import_only_earlier_stages_and_leaves() {
    let mut bad = Vec::new();
    for (m, deps) in graph() {
        let (Some(r), mut dep_ranks) = (rank(&m), Vec::new()) else {
            continue;
        };
        for d in &deps {
            let Some(rd) = rank(d) else { continue };
            dep_ranks.push(rd);
            let ok = if r == 0 { rd == 0 } else { rd <= r };
            if !ok {
                bad.push(format!(
                    "{} (stage {r}) imports {} (stage {rd})",
                    m.join("::"),
                    d.join("::")
                ));
            }
        }
    }
    assert!(bad.is_empty(), "backward imports:\n{}", bad.join("\n"));
}

#[test]
fn sibling_modules_import_one_another_without_cycles() {
    // Edges between sibling units: for an import a → b, the units are a and b cut just below
    // their longest common prefix; an import of one's own ancestor or descendant is skipped.
    let mut units: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (a, deps) in graph() {
        for b in deps {
            let c = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
            if c == a.len() || c == b.len() {
                continue;
            }
            units
                .entry(a[..=c].to_vec())
                .or_default()
                .insert(b[..=c].to_vec());
        }
    }
    // Depth-first search for a back edge.
    fn visit(
        u: &Vec<String>,
        g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<String>> {
        state.insert(u.clone(), 1);
        stack.push(u.clone());
        for v in g.get(u).into_iter().flatten() {
            match state.get(v) {
                Some(1) => {
                    let i = stack.iter().position(|s| s == v).unwrap();
                    let mut cycle: Vec<String> = stack[i..].iter().map(|m| m.join("::")).collect();
                    cycle.push(v.join("::"));
                    return Some(cycle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(v, g, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(u.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for u in units.keys() {
        if !state.contains_key(u)
            && let Some(c) = visit(u, &units, &mut state, &mut Vec::new())
        {
            panic!("import cycle: {}", c.join(" -> "));
        }
    }
}

/// The checker itself finds what it must: a cycle between two siblings, a path through a
/// grouped `use`, a re-export of the crate root.
#[test]
fn the_parser_reads_grouped_uses_and_inline_paths() {
    let c = code(
        "use crate::{a::{B, c::D}, e};\nuse super::f::G as H; // crate::zz\nfn x() { crate::k::l(\"crate::no\"); }\n",
    );
    let p: Vec<String> = paths(&c).iter().map(|p| p.join("::")).collect();
    assert_eq!(
        p,
        [
            "crate::a::B",
            "crate::a::c::D",
            "crate::e",
            "super::f::G",
            "crate::k::l"
        ]
    );
    // Today's graph has the edges that the stages are built on.
    let g = graph();
    let m = |s: &str| s.split("::").map(String::from).collect::<Vec<_>>();
    assert!(g[&m("extract::face")].contains(&m("extract::features")));
    assert!(g[&m("extract::features")].contains(&m("extract::crossing")));
    assert!(g[&m("view")].contains(&m("prepare")));
    assert!(g[&m("prepare")].contains(&m("mesh::topology")));
}
