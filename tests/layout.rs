//! The layout of rust/src: no import circle between its files, directly or through others,
//! and no file over [`MAX_LINES`] lines but test files.
//!
//! The graph: a file is a node (a folder's `mod.rs`, and `lib.rs`, stand for their module);
//! an edge goes from a file to the file that defines what it names through `use crate::…`,
//! `use super::…`, an inline `crate::…` or `super::…` path, or, in a `mod.rs` or `lib.rs`, an
//! inline path through one of its own child modules. A name that a `mod.rs` or `lib.rs`
//! re-exports from a child module is followed to that child's file (so that a re-export is
//! no edge of the parent, and its users depend on the file that defines it). Comments and
//! test code (`#[cfg(test)]` modules, inline or in their own files) are not read: the tests
//! of a module may use the crate's top-level API.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The longest file allowed in rust/src, tests apart.
const MAX_LINES: usize = 700;

/// A file of the crate: its path under rust/src ("dynamics/mod.rs") and its text.
struct File {
    path: String,
    text: String,
}

/// The module path of a file ("dynamics/mod.rs" → ["dynamics"], "lib.rs" → []).
fn module_of(path: &str) -> Vec<String> {
    let mut parts: Vec<String> = path.trim_end_matches(".rs").split('/').map(str::to_string).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

/// Whether a file is a module's root for its children (`lib.rs`, `mod.rs`).
fn is_root(path: &str) -> bool {
    path == "lib.rs" || path.ends_with("/mod.rs")
}

/// `text` without comments, string literals' contents and `#[cfg(test)]` items.
fn code_of(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            let end = text[i + 2..].find("*/").map_or(b.len(), |e| i + 2 + e + 2);
            i = end;
        } else if b[i] == b'\'' && (b.get(i + 2) == Some(&b'\'') || b.get(i + 1) == Some(&b'\\')) {
            // a char literal ('"', '\'', '\n'), not a lifetime
            let end = text[i + 2..].find('\'').map_or(b.len(), |e| i + 2 + e + 1);
            i = end;
        } else if b[i..].starts_with(b"r#\"") {
            let end = text[i + 3..].find("\"#").map_or(b.len(), |e| i + 3 + e + 2);
            i = end;
            out.push_str("\"\"");
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i..].starts_with(b"#[cfg(test)]") || b[i..].starts_with(b"#[cfg(all(test") {
            // skip the attribute and the item it gates: up to its `;` or its braces' end
            let mut depth = 0usize;
            let mut seen_item = false;
            i += 2;
            while i < b.len() {
                match b[i] {
                    b'[' | b'(' if !seen_item => depth += 1,
                    b']' | b')' if !seen_item => {
                        depth -= 1;
                        if depth == 0 {
                            seen_item = true;
                        }
                    }
                    b'{' if seen_item => depth += 1,
                    b'}' if seen_item => {
                        depth -= 1;
                        if depth == 0 {
                            i += 1;
                            break;
                        }
                    }
                    b';' if seen_item && depth == 0 => {
                        i += 1;
                        break;
                    }
                    _ => {}
                }
                i += 1;
            }
        } else {
            let c = text[i..].chars().next().expect("in the text");
            out.push(c);
            i += c.len_utf8();
        }
    }
    out
}

/// The paths a use tree names, each as its segments, with the name it binds (the last
/// segment, or its alias): `a::{b, c::{d as e}}` gives (a::b, b) and (a::c::d, e).
fn use_paths(tree: &str) -> Vec<(Vec<String>, String)> {
    let tree = tree.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut out = Vec::new();
    expand(&[], &tree, &mut out);
    out
}

fn expand(prefix: &[String], tree: &str, out: &mut Vec<(Vec<String>, String)>) {
    match tree.find('{') {
        Some(open) => {
            let mut base = prefix.to_vec();
            base.extend(tree[..open].split("::").map(str::trim).filter(|s| !s.is_empty()).map(str::to_string));
            let inner = &tree[open + 1..tree.rfind('}').expect("a closed use tree")];
            let mut depth = 0;
            let mut start = 0;
            for (i, c) in inner.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        expand(&base, &inner[start..i], out);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            if start < inner.len() {
                expand(&base, &inner[start..], out);
            }
        }
        None if tree.trim().is_empty() => {}
        None => {
            let (path, alias) = match tree.split_once(" as ") {
                Some((p, a)) => (p, Some(a.trim())),
                None => (tree, None),
            };
            let mut segs = prefix.to_vec();
            segs.extend(path.split("::").map(str::trim).filter(|s| !s.is_empty()).map(str::to_string));
            if segs.last().map(String::as_str) == Some("self") {
                segs.pop();
            }
            let name = alias.map(str::to_string).or_else(|| segs.last().cloned()).unwrap_or_default();
            out.push((segs, name));
        }
    }
}

/// The `use` trees of `code` (their text after `use`, up to the `;`).
fn use_trees(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(at) = find_word(rest, "use") {
        let after = &rest[at + 3..];
        let end = after.find(';').unwrap_or(after.len());
        out.push(after[..end].trim().to_string());
        rest = &after[end..];
    }
    out
}

/// The first place of `word` in `s` as a whole word.
fn find_word(s: &str, word: &str) -> Option<usize> {
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut from = 0;
    while let Some(i) = s[from..].find(word).map(|i| i + from) {
        let before = s[..i].chars().next_back().is_none_or(|c| !ident(c));
        let after = s[i + word.len()..].chars().next().is_none_or(|c| !ident(c));
        if before && after {
            return Some(i);
        }
        from = i + word.len();
    }
    None
}

/// The inline paths of `code` that start with `first` (`crate`, `super`, a child module),
/// outside `use` trees, as their segments.
fn inline_paths(code: &str, first: &str) -> Vec<Vec<String>> {
    let mut without_uses = String::new();
    let mut rest = code;
    while let Some(at) = find_word(rest, "use") {
        without_uses.push_str(&rest[..at]);
        let after = &rest[at..];
        let end = after.find(';').unwrap_or(after.len());
        rest = &after[end..];
    }
    without_uses.push_str(rest);
    let mut out = Vec::new();
    let pattern = format!("{first}::");
    let mut from = 0;
    while let Some(i) = without_uses[from..].find(&pattern).map(|i| i + from) {
        let before = without_uses[..i].chars().next_back();
        from = i + pattern.len();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':' || c == '$') {
            continue;
        }
        let tail: String =
            without_uses[i..].chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':').collect();
        out.push(tail.split("::").filter(|s| !s.is_empty()).map(str::to_string).collect());
    }
    out
}

/// The crate's graph: for each file, the files it depends on.
struct Graph {
    edges: BTreeMap<String, BTreeSet<String>>,
}

impl Graph {
    fn new(files: &[File]) -> Self {
        let by_module: BTreeMap<Vec<String>, &File> = files.iter().map(|f| (module_of(&f.path), f)).collect();
        let codes: BTreeMap<&str, String> = files.iter().map(|f| (f.path.as_str(), code_of(&f.text))).collect();
        // the names each module root re-exports from its children: name → absolute path
        let mut reexports: BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>> = BTreeMap::new();
        for f in files.iter().filter(|f| is_root(&f.path)) {
            let module = module_of(&f.path);
            let children = children_of(&module, &by_module);
            let map = reexports.entry(module.clone()).or_default();
            for tree in use_trees(&codes[f.path.as_str()]) {
                for (segs, name) in use_paths(&tree) {
                    let segs = if segs.first().map(String::as_str) == Some("self") { segs[1..].to_vec() } else { segs };
                    if segs.first().is_some_and(|s| children.contains(s)) {
                        let mut abs = module.clone();
                        abs.extend(segs);
                        map.insert(name, abs);
                    }
                }
            }
        }
        let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for f in files {
            let module = module_of(&f.path);
            let code = &codes[f.path.as_str()];
            let mut paths: Vec<Vec<String>> = Vec::new();
            for tree in use_trees(code) {
                // a root's `use self::…` is a re-export, like its `use child::…`
                paths.extend(
                    use_paths(&tree).into_iter().map(|(s, _)| s).filter(|s| s.first().is_none_or(|s| s != "self")),
                );
            }
            paths.extend(inline_paths(code, "crate"));
            paths.extend(inline_paths(code, "super"));
            if is_root(&f.path) {
                for child in children_of(&module, &by_module) {
                    paths.extend(inline_paths(code, &child).into_iter().map(|mut p| {
                        p.insert(0, "self".to_string());
                        p
                    }));
                }
            }
            let out = edges.entry(f.path.clone()).or_default();
            for p in paths {
                let abs = match p.first().map(String::as_str) {
                    Some("crate") => p[1..].to_vec(),
                    Some("super") => {
                        let ups = p.iter().take_while(|s| *s == "super").count();
                        if ups > module.len() {
                            continue;
                        }
                        let mut base = module[..module.len() - ups].to_vec();
                        base.extend(p[ups..].iter().cloned());
                        base
                    }
                    Some("self") if is_root(&f.path) => {
                        let mut base = module.clone();
                        base.extend(p[1..].iter().cloned());
                        base
                    }
                    _ => continue, // an external crate, or a path of this file's own
                };
                if let Some(target) = resolve(&abs, &by_module, &reexports, 0) {
                    if target != f.path {
                        out.insert(target);
                    }
                }
            }
        }
        Graph { edges }
    }

    /// The circles: each strongly connected set of two files or more, sorted.
    fn circles(&self) -> Vec<Vec<String>> {
        let nodes: Vec<&String> = self.edges.keys().collect();
        let reach = |from: &String| -> BTreeSet<String> {
            let mut seen = BTreeSet::new();
            let mut stack = vec![from.clone()];
            while let Some(n) = stack.pop() {
                for m in self.edges.get(&n).into_iter().flatten() {
                    if seen.insert(m.clone()) {
                        stack.push(m.clone());
                    }
                }
            }
            seen
        };
        let reaches: BTreeMap<&String, BTreeSet<String>> = nodes.iter().map(|&n| (n, reach(n))).collect();
        let mut circles: BTreeSet<Vec<String>> = BTreeSet::new();
        for &n in &nodes {
            if reaches[n].contains(n) {
                let set: Vec<String> = nodes
                    .iter()
                    .filter(|&&m| reaches[n].contains(m) && reaches[m].contains(n))
                    .map(|m| m.to_string())
                    .collect();
                circles.insert(set);
            }
        }
        circles.into_iter().collect()
    }
}

/// The child modules of `module` that have a file.
fn children_of(module: &[String], by_module: &BTreeMap<Vec<String>, &File>) -> BTreeSet<String> {
    by_module
        .keys()
        .filter(|m| m.len() == module.len() + 1 && m.starts_with(module))
        .map(|m| m[module.len()].clone())
        .collect()
}

/// The file that defines what the absolute path `abs` names: the deepest module of its
/// prefix with a file, then through that module's re-exports.
fn resolve(
    abs: &[String],
    by_module: &BTreeMap<Vec<String>, &File>,
    reexports: &BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>>,
    depth: usize,
) -> Option<String> {
    let n = (0..=abs.len()).rev().find(|&n| by_module.contains_key(&abs[..n]))?;
    let module = &abs[..n];
    if depth < 8 {
        if let Some(target) = abs.get(n).and_then(|name| reexports.get(module).and_then(|m| m.get(name))) {
            let mut next = target.clone();
            next.extend(abs[n + 1..].iter().cloned());
            return resolve(&next, by_module, reexports, depth + 1);
        }
    }
    Some(by_module[module].path.clone())
}

/// Whether a file under rust/src is a test file (a `tests.rs` module, or under `tests/`).
fn is_test_file(path: &str) -> bool {
    path.ends_with("/tests.rs") || path.contains("/tests/")
}

/// Every .rs file under `dir`, its path relative to `root`.
fn read_files(root: &Path, dir: &Path, out: &mut Vec<File>) {
    let mut entries: Vec<_> =
        std::fs::read_dir(dir).expect("rust/src is readable").map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            read_files(root, &p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let path = p.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/");
            out.push(File { path, text: std::fs::read_to_string(&p).unwrap() });
        }
    }
}

/// The violations of the layout: the circles, and the long files.
fn violations(files: &[File]) -> Vec<String> {
    let code_files: Vec<File> = files
        .iter()
        .filter(|f| !is_test_file(&f.path))
        .map(|f| File { path: f.path.clone(), text: f.text.clone() })
        .collect();
    let mut out: Vec<String> =
        Graph::new(&code_files).circles().into_iter().map(|c| format!("circle: {}", c.join(", "))).collect();
    for f in &code_files {
        if f.text.lines().count() > MAX_LINES {
            out.push(format!("over {MAX_LINES} lines: {}", f.path));
        }
    }
    out.sort();
    out
}

#[test]
fn no_circle_and_no_long_file_in_rust_src() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("rust/src");
    let mut files = Vec::new();
    read_files(&root, &root, &mut files);
    assert!(files.iter().any(|f| f.path == "lib.rs"), "rust/src/lib.rs is read");
    let found = violations(&files);
    assert!(found.is_empty(), "layout violations: {found:#?}");
}

/// Synthetic crates: `files` as (path, text).
fn crate_of(files: &[(&str, &str)]) -> Vec<File> {
    files.iter().map(|(p, t)| File { path: p.to_string(), text: t.to_string() }).collect()
}

#[test]
fn a_circle_is_found_directly_and_through_others() {
    let direct = crate_of(&[
        ("lib.rs", "pub mod a;\npub mod b;\n"),
        ("a.rs", "use crate::b::B;\npub struct A;\n"),
        ("b.rs", "pub struct B(crate::a::A);\n"),
    ]);
    assert_eq!(violations(&direct), ["circle: a.rs, b.rs"]);
    // through a folder's re-export and a third file, with super:: paths
    let through = crate_of(&[
        ("lib.rs", "pub mod m;\npub mod c;\n"),
        ("m/mod.rs", "mod x;\nmod y;\npub use x::X;\npub(crate) use y::{Y as Why};\n"),
        ("m/x.rs", "use super::super::c::C;\npub struct X(C);\n"),
        ("m/y.rs", "pub struct Y;\n"),
        (
            "c.rs",
            "// use crate::m::Why; (a comment)\npub struct C(crate::m::Why);\nfn f() -> crate::m::X { todo!() }\n",
        ),
    ]);
    assert_eq!(violations(&through), ["circle: c.rs, m/x.rs"]);
}

#[test]
fn layers_are_no_circle() {
    // a child using its parent's types while the parent re-exports it; test code ignored
    let layers = crate_of(&[
        ("lib.rs", "pub mod m;\npub use m::Z;\n"),
        ("m/mod.rs", "mod z;\npub use z::Z;\npub struct Sum;\n#[cfg(test)]\nmod tests {\n    use crate::Z;\n}\n"),
        ("m/z.rs", "use super::Sum;\npub struct Z(Sum);\n"),
        ("m/tests.rs", "use crate::m::z::Z;\n"),
    ]);
    assert!(violations(&layers).is_empty(), "{:?}", violations(&layers));
    let g = Graph::new(&layers);
    assert_eq!(g.edges["m/z.rs"], BTreeSet::from(["m/mod.rs".to_string()]));
    assert!(g.edges["m/mod.rs"].is_empty() && g.edges["lib.rs"].is_empty());
}

#[test]
fn a_long_file_is_found_but_not_a_test_file() {
    let long = "fn f() {}\n".repeat(MAX_LINES + 1);
    let files = crate_of(&[("lib.rs", "mod a;\n"), ("a.rs", &long), ("a/tests.rs", &long)]);
    assert_eq!(violations(&files), [format!("over {MAX_LINES} lines: a.rs")]);
}
