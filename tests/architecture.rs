//! The architecture lint: every `use` and path of `common/src` and `world/src` checked against ARCHITECTURE.md's
//! room tables (`## Rooms`), no circle of files in any crate, no file over 600 lines, at most 4 files at a top.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const ROOMED: [&str; 2] = ["common/src", "world/src"];
const CRATES: [&str; 5] = ["common/src", "world/src", "agent/src", "net/src", "plots/src"];
const MAX_LINES: usize = 600;
const MAX_TOP_FILES: usize = 4;

/// One room table: each room and the rooms it may import.
type Rooms = BTreeMap<String, BTreeSet<String>>;
/// A module path, `["model", "policy"]` for `crate::model::policy`.
type Module = Vec<String>;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn is_rs(p: &Path) -> bool {
    p.is_file() && p.extension().is_some_and(|x| x == "rs")
}

/// Every `.rs` file under `dir`, sorted.
fn rs_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = vec![];
    for p in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())).map(|e| e.unwrap().path()) {
        if p.is_dir() {
            out.extend(rs_files(&p));
        } else if is_rs(&p) {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// The tables under `## Rooms`, keyed by the `### ` heading above each (`common/src`, `world/src`).
fn parse_rooms(md: &str) -> Result<BTreeMap<String, Rooms>, String> {
    let start = md.lines().position(|l| l.trim() == "## Rooms").ok_or("ARCHITECTURE.md has no `## Rooms` section")?;
    let (mut tables, mut heading) = (BTreeMap::<String, Vec<Vec<String>>>::new(), None);
    for line in md.lines().skip(start + 1).take_while(|l| !l.starts_with("## ")) {
        if let Some(h) = line.strip_prefix("### ") {
            heading = Some(h.replace('`', "").trim().to_string());
        } else if line.trim_start().starts_with('|') {
            let h = heading.clone().ok_or_else(|| format!("## Rooms: a table before any `### crate/src`: {line}"))?;
            let cells = line.trim().trim_matches('|').split('|').map(|c| c.trim().replace('`', "")).collect();
            tables.entry(h).or_default().push(cells);
        }
    }
    let mut out = BTreeMap::new();
    for (h, rows) in tables {
        let rule = |r: &Vec<String>| r.iter().all(|c| !c.is_empty() && c.chars().all(|ch| ch == '-' || ch == ':'));
        if rows.len() < 3 || rows[0] != ["room", "what it holds", "may import"] || !rule(&rows[1]) {
            return Err(format!("## Rooms, {h}: expected `| room | what it holds | may import |`, a rule, then rows"));
        }
        let mut rooms = Rooms::new();
        for r in &rows[2..] {
            if r.len() != 3 || r[0].is_empty() || r[2].is_empty() {
                return Err(format!("## Rooms, {h}: malformed row (3 cells, `—` for none): {r:?}"));
            }
            let may = r[2].split(',').map(str::trim).filter(|s| !["—", "-"].contains(s)).map(String::from).collect();
            if rooms.insert(r[0].clone(), may).is_some() {
                return Err(format!("## Rooms, {h}: room {} has two rows", r[0]));
            }
        }
        out.insert(h, rooms);
    }
    Ok(out)
}

/// The code without comments (`//`, `///`, `//!`, `/* */`), every string and char literal emptied.
fn strip(src: &str) -> String {
    let c: Vec<char> = src.chars().collect();
    let ident = |i: usize| c[i].is_alphanumeric() || c[i] == '_';
    let find = |from: usize, pat: &str| {
        let pat: Vec<char> = pat.chars().collect();
        (from..c.len()).find(|&j| c[j..].starts_with(&pat)).unwrap_or(c.len())
    };
    let (mut out, mut i) = (String::new(), 0);
    while i < c.len() {
        let next = |k: usize| c.get(i + k).copied();
        let raw_start = i == 0 || !ident(i - 1) || (c[i - 1] == 'b' && (i < 2 || !ident(i - 2)));
        let hashes = (i + 1..c.len()).take_while(|&j| c[j] == '#').count();
        if c[i] == '/' && next(1) == Some('/') {
            i = find(i, "\n");
        } else if c[i] == '/' && next(1) == Some('*') {
            i = find(i + 2, "*/") + 2;
        } else if c[i] == 'r' && raw_start && next(hashes + 1) == Some('"') {
            i = find(i + hashes + 2, &format!("\"{}", "#".repeat(hashes))) + hashes + 1;
            out.push_str("\"\"");
        } else if c[i] == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' && (next(1) == Some('\\') || next(2) == Some('\'')) {
            i = if next(1) == Some('\\') { find(i + 3, "'") + 1 } else { i + 3 };
            out.push_str("' '");
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// The code without its `#[cfg(test)]` items (`mod tests { .. }`, `mod tests;`).
fn without_tests(code: &str) -> String {
    let mut out = code.to_string();
    while let Some(at) = out.find("#[cfg(test)]") {
        let rest = &out[at..];
        let end = match rest.find([';', '{']) {
            Some(k) if rest.as_bytes()[k] == b';' => at + k + 1,
            Some(k) => {
                let mut depth = 0;
                let close = rest[k..].char_indices().find(|&(_, ch)| {
                    depth += (ch == '{') as i32 - (ch == '}') as i32;
                    ch == '}' && depth == 0
                });
                close.map_or(out.len(), |(j, _)| at + k + j + 1)
            }
            None => out.len(),
        };
        out.replace_range(at..end, "");
    }
    out
}

/// `a::b::self` and `a::b::*` as the module `a::b`; an alias (`a::b as c`) dropped.
fn segs_of(path: &str) -> Module {
    let path = path.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut v: Module = path.split(" as ").next().unwrap().split("::").map(|s| s.trim().to_string()).collect();
    v.retain(|s| !s.is_empty());
    if v.last().is_some_and(|x| x == "self" || x == "*") {
        v.pop();
    }
    v
}

/// The leaves of a use tree: `crate::{a::b, c::{self, d as e}}` is `crate::a::b`, `crate::c`, `crate::c::d`.
fn expand(tree: &str) -> Vec<Module> {
    let (mut parts, mut depth, mut cur) = (vec![], 0, String::new());
    for ch in tree.chars() {
        depth += (ch == '{') as i32 - (ch == '}') as i32;
        if ch == ',' && depth == 0 {
            parts.push(std::mem::take(&mut cur));
        } else {
            cur.push(ch);
        }
    }
    parts.push(cur);
    let mut out = vec![];
    for p in parts.iter().map(|p| p.trim()).filter(|p| !p.is_empty()) {
        match (p.find('{'), p.rfind('}')) {
            (Some(open), Some(close)) => {
                let prefix = segs_of(&p[..open]);
                out.extend(expand(&p[open + 1..close]).into_iter().map(|s| [prefix.clone(), s].concat()));
            }
            _ => out.push(segs_of(p)),
        }
    }
    out
}

/// Every path of the (stripped) code: each leaf of every `use`, and each inline path from `crate`, `super` or `self`.
fn paths(code: &str) -> Vec<Module> {
    let after_ident = |at: usize| code[..at].chars().next_back().is_some_and(|ch| ch.is_alphanumeric() || ch == '_');
    let mut out = vec![];
    for (at, _) in code.match_indices("use ").filter(|&(at, _)| !after_ident(at)) {
        let body = &code[at + 4..];
        out.extend(expand(&body[..body.find(';').unwrap_or(body.len())]));
    }
    for root in ["crate::", "super::", "self::"] {
        for (at, _) in code.match_indices(root).filter(|&(at, _)| !after_ident(at)) {
            let end = at + code[at..].find(|ch: char| !ch.is_alphanumeric() && ch != '_' && ch != ':').unwrap_or(0);
            // `crate::a::{..}` is a use tree, expanded above.
            if end > at && !code[end..].starts_with('{') {
                out.push(segs_of(&code[at..end]));
            }
        }
    }
    out
}

/// A file's module path: `a/b.rs` and `a/b/mod.rs` are `a::b`, `lib.rs` and `main.rs` the root.
fn module_of(rel: &Path) -> Module {
    let mut m: Module = rel.with_extension("").iter().map(|s| s.to_string_lossy().into_owned()).collect();
    if m.last().is_some_and(|x| ["mod", "lib", "main"].contains(&x.as_str())) {
        m.pop();
    }
    m
}

/// A path made absolute from `module`; a path from a child (`use child::x`) too; `None` outside the crate.
fn absolute(path: &[String], module: &[String], modules: &BTreeSet<Module>) -> Option<Module> {
    let ups = path.iter().take_while(|s| *s == "super").count();
    match path.first()?.as_str() {
        "crate" => Some(path[1..].to_vec()),
        "self" => Some([module, &path[1..]].concat()),
        "super" => Some([&module[..module.len().saturating_sub(ups)], &path[ups..]].concat()),
        _ if modules.contains(&[module, &path[..1]].concat()) => Some([module, path].concat()),
        _ => None,
    }
}

/// One crate's files under `src`: (module path, path relative to `src`, stripped code); and every module path.
fn crate_files(src: &Path) -> (Vec<(Module, PathBuf, String)>, BTreeSet<Module>) {
    let files: Vec<_> = rs_files(src)
        .into_iter()
        .map(|p| {
            (module_of(p.strip_prefix(src).unwrap()), p.strip_prefix(src).unwrap().to_path_buf(), strip(&read(&p)))
        })
        .collect();
    let modules = files.iter().map(|f| f.0.clone()).collect();
    (files, modules)
}

/// The file→file graph of a crate, `tests.rs` files and `#[cfg(test)]` items left out: each path leads to the
/// longest prefix that is a file (the crate root, which everyone's paths start from, is never one).
fn file_graph(src: &Path) -> (Vec<PathBuf>, Vec<BTreeSet<usize>>) {
    let (files, modules) = crate_files(src);
    let files: Vec<_> = files.into_iter().filter(|f| !f.1.ends_with("tests.rs")).collect();
    let index: BTreeMap<&[String], usize> =
        files.iter().enumerate().filter(|(_, f)| !f.0.is_empty()).map(|(i, f)| (f.0.as_slice(), i)).collect();
    let edges = files.iter().enumerate().map(|(i, (module, _, code))| {
        let abs = paths(&without_tests(code)).into_iter().filter_map(|p| absolute(&p, module, &modules));
        abs.filter_map(|a| (1..=a.len()).rev().find_map(|k| index.get(&a[..k]).copied())).filter(|&j| j != i).collect()
    });
    let edges = edges.collect();
    (files.into_iter().map(|f| f.1).collect(), edges)
}

/// Tarjan's strongly connected components of more than one node (each sorted): the circles.
fn cycles(edges: &[BTreeSet<usize>]) -> Vec<Vec<usize>> {
    struct Tarjan<'a> {
        edges: &'a [BTreeSet<usize>],
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        stack: Vec<usize>,
        out: Vec<Vec<usize>>,
    }
    fn visit(t: &mut Tarjan, v: usize, next: &mut usize) {
        (t.index[v], t.low[v], *next) = (Some(*next), *next, *next + 1);
        t.stack.push(v);
        let edges = t.edges;
        for &w in &edges[v] {
            if t.index[w].is_none() {
                visit(t, w, next);
                t.low[v] = t.low[v].min(t.low[w]);
            } else if t.stack.contains(&w) {
                t.low[v] = t.low[v].min(t.index[w].unwrap());
            }
        }
        if Some(t.low[v]) == t.index[v] {
            let at = t.stack.iter().position(|&x| x == v).unwrap();
            let mut component = t.stack.split_off(at);
            component.sort();
            if component.len() > 1 {
                t.out.push(component);
            }
        }
    }
    let n = edges.len();
    let mut t = Tarjan { edges, index: vec![None; n], low: vec![0; n], stack: vec![], out: vec![] };
    let mut next = 0;
    for v in 0..n {
        if t.index[v].is_none() {
            visit(&mut t, v, &mut next);
        }
    }
    t.out
}

/// The room of a top-level name of `src`: its folder, else its file `NAME.rs`.
fn room_of(src: &Path, name: &str) -> Option<String> {
    if src.join(name).is_dir() {
        return Some(name.to_string());
    }
    src.join(format!("{name}.rs")).is_file().then(|| format!("{name}.rs"))
}

#[test]
fn every_import_is_allowed_by_architecture_md() {
    let tables = parse_rooms(&read(&repo().join("ARCHITECTURE.md"))).unwrap_or_else(|e| panic!("{e}"));
    let mut bad = vec![];
    for krate in ROOMED {
        let Some(rooms) = tables.get(krate) else {
            bad.push(format!("ARCHITECTURE.md, ## Rooms: no table under `### {krate}`"));
            continue;
        };
        let src = repo().join(krate);
        let found: BTreeSet<String> = std::fs::read_dir(&src)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != "lib.rs" && n != "main.rs")
            .filter_map(|n| room_of(&src, n.strip_suffix(".rs").unwrap_or(&n)))
            .collect();
        let rows: BTreeSet<String> = rooms.keys().cloned().collect();
        bad.extend(found.difference(&rows).map(|r| format!("{krate}/{r}: a room with no row in ARCHITECTURE.md")));
        bad.extend(rows.difference(&found).map(|r| format!("ARCHITECTURE.md: room {r} does not exist in {krate}")));
        for (r, may) in rooms {
            bad.extend(may.difference(&rows).map(|m| format!("ARCHITECTURE.md: room {r} may import {m}, not a room")));
        }
        let (files, modules) = crate_files(&src);
        for (module, rel, code) in &files {
            let Some(own) = module.first().and_then(|m| room_of(&src, m)) else { continue };
            let may = rooms.get(&own).cloned().unwrap_or_default();
            let allowed =
                if may.is_empty() { "none".into() } else { may.iter().cloned().collect::<Vec<_>>().join(", ") };
            let used: BTreeSet<String> = (paths(code).iter().filter_map(|p| absolute(p, module, &modules)))
                .filter_map(|a| room_of(&src, a.first()?))
                .filter(|r| *r != own && !may.contains(r))
                .collect();
            bad.extend(used.iter().map(|r| {
                let file = format!("{krate}/{}", rel.display());
                format!("{file}: imports {r}, which ARCHITECTURE.md does not allow for room {own} (allowed: {allowed})")
            }));
        }
    }
    assert!(bad.is_empty(), "the room map is broken:\n{}", bad.join("\n"));
}

#[test]
fn no_circle_of_files_in_any_crate() {
    let mut bad = vec![];
    for krate in CRATES {
        let (files, edges) = file_graph(&repo().join(krate));
        for c in cycles(&edges) {
            let names: Vec<String> = c.iter().map(|&i| files[i].display().to_string()).collect();
            bad.push(format!("{krate}: a circle of files: {}", names.join(", ")));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn files_stay_small_and_tops_stay_short() {
    let mut bad = vec![];
    for krate in CRATES {
        for p in rs_files(&repo().join(krate)).iter().filter(|p| !p.ends_with("tests.rs")) {
            let n = read(p).lines().count();
            if n > MAX_LINES {
                bad.push(format!("{}: {n} lines, more than {MAX_LINES}", p.strip_prefix(repo()).unwrap().display()));
            }
        }
    }
    for krate in ROOMED {
        let n = std::fs::read_dir(repo().join(krate)).unwrap().filter(|e| is_rs(&e.as_ref().unwrap().path())).count();
        if n > MAX_TOP_FILES {
            bad.push(format!("{krate}: {n} .rs files at the top, more than {MAX_TOP_FILES}: make a room"));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

// The lint's own parts: a lint that cannot fail is worthless.

fn leaves(code: &str) -> BTreeSet<String> {
    paths(&without_tests(&strip(code))).iter().map(|p| p.join("::")).collect()
}

#[test]
fn a_grouped_use_expands_to_its_leaves() {
    let got = leaves("pub(crate) use crate::{a::b, c::{self, d as e, f::*}};\nfn x() { crate::g::h::i(); }");
    assert_eq!(
        got,
        ["crate::a::b", "crate::c", "crate::c::d", "crate::c::f", "crate::g::h::i"].map(String::from).into()
    );
}

#[test]
fn comments_strings_and_test_items_are_not_code() {
    let code = "/// crate::a\n//! crate::b\nlet s = \"crate::c // x\"; let r = r#\"crate::d\"#; let q = '\"';\n\
                crate::e::f(); // crate::g\n/* crate::h */ #[cfg(test)]\nmod tests { use crate::i; fn f() { {} } }";
    assert_eq!(leaves(code), ["crate::e::f".to_string()].into());
}

#[test]
fn paths_resolve_from_their_module() {
    let m = |s: &str| segs_of(s);
    let modules: BTreeSet<_> = [m("a"), m("a::b")].into();
    assert_eq!(absolute(&m("super::super::x::y"), &m("a::b::c"), &modules), Some(m("a::x::y")));
    assert_eq!(absolute(&m("b::z"), &m("a"), &modules), Some(m("a::b::z")));
    assert_eq!(absolute(&m("std::fmt"), &m("a"), &modules), None);
    assert_eq!(module_of(Path::new("a/b/mod.rs")), m("a::b"));
}

#[test]
fn a_circle_of_files_is_found_and_a_chain_is_not() {
    let g = |e: &[&[usize]]| e.iter().map(|s| s.iter().copied().collect()).collect::<Vec<BTreeSet<usize>>>();
    assert!(cycles(&g(&[&[1], &[2], &[]])).is_empty());
    let src = std::env::temp_dir().join(format!("uavca-architecture-{}", std::process::id()));
    let files = [
        ("lib.rs", "mod a;\nmod b;\npub use a::X;"),
        ("a.rs", "use crate::b::f; // a → b/mod.rs"),
        ("b/mod.rs", "mod c;\nmod tests;\npub use self::c::g; // b/mod.rs → b/c.rs"),
        ("b/c.rs", "use super::super::a::X; // b/c.rs → a.rs\n#[cfg(test)]\nmod t { use crate::d::Y; }"),
        ("b/tests.rs", "use crate::d::Y;"),
        ("d.rs", "use crate::{a::X, b::tests::Z};"),
    ];
    for (name, code) in files {
        std::fs::create_dir_all(src.join(name).parent().unwrap()).unwrap();
        std::fs::write(src.join(name), code).unwrap();
    }
    let (names, edges) = file_graph(&src);
    std::fs::remove_dir_all(&src).unwrap();
    let found: Vec<Vec<String>> =
        cycles(&edges).iter().map(|c| c.iter().map(|&i| names[i].display().to_string()).collect()).collect();
    assert_eq!(found, vec![vec!["a.rs", "b/c.rs", "b/mod.rs"]]);
}

#[test]
fn a_malformed_room_table_is_refused() {
    let ok = "## Rooms\n### `x/src`\n| room | what it holds | may import |\n| --- | --- | --- |\n\
              | `a` | it | — |\n| `b` | it | `a`, c |\n## Next\n";
    let t = parse_rooms(ok).unwrap();
    assert_eq!(t["x/src"]["b"], ["a", "c"].map(String::from).into());
    assert!(t["x/src"]["a"].is_empty());
    assert!(parse_rooms("## Other\n").is_err());
    assert!(parse_rooms(&ok.replace("may import", "imports")).is_err());
    assert!(parse_rooms(&ok.replace("| it | — |", "| it |")).is_err());
    assert!(parse_rooms(&ok.replace("### `x/src`\n", "")).is_err());
}
