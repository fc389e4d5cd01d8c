//! `cargo xtask lint-imports`: the host crate's module graph points one way.
//!
//! Every `.rs` file under `host-sim/src` (except the binary's `main.rs`) is a module, named after its
//! path (`sim/rollout.rs` is `sim::rollout`, `sim/mod.rs` is `sim`, `lib.rs` the crate root). The lint
//! reads every path that starts with `crate::`, `super::` or `self::` outside comments and string
//! literals — in `use` trees (`use crate::{a, b::{c, D}}`) and inline (`crate::io::atomic::write(…)`) —
//! and in the intra-doc links of doc comments (`[`crate::cmd`]`, `[text](crate::sim::Scene)`: rustdoc
//! resolves them, so the documentation depends on what they name), and resolves it to the longest module prefix (`crate::sim::rollout::Scene` is a use of
//! `sim::rollout`, `crate::JOINTS` one of the crate root). It then fails on
//!
//! - an import circle between modules (`a` uses `b`, `b` uses `a`, directly or through others);
//! - an edge between folders that [`LAYERS`] does not allow (for example `learn` → `sim`), or a module
//!   whose folder is not in [`LAYERS`] at all;
//! - an external crate that [`FORBIDDEN_CRATES`] keeps out of a folder (for example `rapier2d` in
//!   `learn`).
//!
//! Declaring a child (`pub mod rollout;`) is not a use. Each finding names the file and line.
//!
//! `io` and `sim` are crates of their own (`reprise-files`, `reprise-pusher`), re-exported at the
//! root of `host-sim`: Cargo keeps them from naming the folders above them, and the lint checks
//! their trees ([`HOST_CRATES`]) for circles and the uses into them ([`REEXPORTED`]).

use anyhow::{Context, Result, bail};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The folders of `host-sim/src` and the folders each may use (`""` is the crate root, `lib.rs`,
/// which holds the pusher's shapes). Uses inside one folder are free, but must not form a circle.
pub const LAYERS: &[(&str, &[&str])] = &[
    ("", &[]),
    ("io", &[""]),
    ("plot", &["io"]),
    // the learner is generic over shapes: not even the pusher's constants of the crate root
    ("learn", &["io"]),
    ("sim", &["", "io"]),
    ("eval", &["", "io", "plot", "learn", "sim"]),
    ("cmd", &["", "io", "plot", "learn", "sim", "eval"]),
];

/// Folders of `host-sim/src` that are crates of their own, re-exported at the crate root
/// (`pub use reprise_files::io`, `pub use reprise_pusher::sim`): a path into one is a use of that
/// folder, checked against [`LAYERS`] as if its files were there. What they may use themselves Cargo
/// enforces (their `Cargo.toml`); [`HOST_CRATES`] lints their own trees for circles.
pub const REEXPORTED: &[&str] = &["io", "sim"];

/// The host crates besides `host-sim` whose trees `cargo xtask lint-imports` lints too, with the
/// same [`LAYERS`]: `reprise-files` (`io` and the shapes at its root) and `reprise-pusher` (`sim`,
/// with `io` and the shapes re-exported at its root).
pub const HOST_CRATES: &[&str] = &["host-sim/files", "host-sim/pusher"];

/// External crates a folder must not name.
pub const FORBIDDEN_CRATES: &[(&str, &[&str])] = &[(
    "learn",
    &["rapier2d", "rayon", "plotters", "clap", "indicatif"],
)];

/// One use of a module by another.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Edge {
    /// The using module, `::`-joined (`""` for the crate root).
    pub from: String,
    /// The used module.
    pub to: String,
    /// Where: `file:line`.
    pub at: String,
    /// The path as written, e.g. `crate::sim::rollout::Scene`.
    pub path: String,
}

/// One external crate named by a module.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExternalUse {
    /// The module.
    pub from: String,
    /// The crate.
    pub krate: String,
    /// Where: `file:line`.
    pub at: String,
}

/// Lint the crate whose sources are under `src` (`host-sim/src`).
///
/// # Errors
/// Unreadable files, or any finding (all of them, one per line).
pub fn lint(src: &Path) -> Result<()> {
    let files = read_tree(src)?;
    let findings = check_with(&files, REEXPORTED);
    if !findings.is_empty() {
        bail!(
            "{} breaks the layering of docs/architecture.md:\n{}",
            src.display(),
            findings.join("\n")
        );
    }
    eprintln!(
        "xtask: lint-imports: {} modules of {}, no circle, every edge allowed",
        files.len(),
        src.display()
    );
    Ok(())
}

/// Print the module edges of the crate under `src`, one `from -> to` per line, folders first.
///
/// # Errors
/// Unreadable files.
pub fn print_graph(src: &Path) -> Result<()> {
    let files = read_tree(src)?;
    let modules = modules_of(&files, REEXPORTED);
    let mut folders = BTreeSet::new();
    let mut edges = BTreeSet::new();
    for (file, text) in &files {
        for e in uses(file, text, &modules).0 {
            let (lf, lt) = (layer_of(&e.from), layer_of(&e.to));
            if lf != lt {
                folders.insert((show(lf).to_string(), show(lt).to_string()));
            }
            edges.insert((show(&e.from).to_string(), show(&e.to).to_string()));
        }
    }
    println!("folders:");
    for (a, b) in &folders {
        println!("  {a} -> {b}");
    }
    println!("modules:");
    for (a, b) in &edges {
        println!("  {a} -> {b}");
    }
    Ok(())
}

/// The `.rs` files under `src` as `(path relative to src, text)`, sorted, without `main.rs`.
///
/// # Errors
/// An unreadable folder or file.
pub fn read_tree(src: &Path) -> Result<Vec<(String, String)>> {
    fn walk(dir: &Path, rel: &str, out: &mut Vec<(String, String)>) -> Result<()> {
        for entry in
            std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))?
        {
            let path = entry?.path();
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let rel_name = if rel.is_empty() {
                name.clone()
            } else {
                format!("{rel}/{name}")
            };
            if path.is_dir() {
                walk(&path, &rel_name, out)?;
            } else if name.ends_with(".rs") && rel_name != "main.rs" {
                let text = std::fs::read_to_string(&path)
                    .with_context(|| format!("cannot read {}", path.display()))?;
                out.push((rel_name, text));
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(src, "", &mut out)?;
    out.sort();
    Ok(out)
}

/// The module of a file: `lib.rs` → `[]`, `a/mod.rs` → `[a]`, `a/b.rs` → `[a, b]`.
pub fn module_of(file: &str) -> Vec<String> {
    let mut parts: Vec<String> = file.split('/').map(str::to_string).collect();
    let last = parts.pop().unwrap_or_default();
    let stem = last.trim_end_matches(".rs");
    if !(stem == "mod" || (parts.is_empty() && stem == "lib")) {
        parts.push(stem.to_string());
    }
    parts
}

/// The modules of these files, and the folders `reexported` at the crate root.
fn modules_of(files: &[(String, String)], reexported: &[&str]) -> BTreeSet<Vec<String>> {
    let mut modules: BTreeSet<Vec<String>> = files.iter().map(|(f, _)| module_of(f)).collect();
    modules.extend(reexported.iter().map(|m| vec![(*m).to_string()]));
    modules
}

/// Every finding of the lint on these files, as messages naming file and line.
#[cfg(test)]
pub fn check(files: &[(String, String)]) -> Vec<String> {
    check_with(files, &[])
}

/// Every finding of the lint on these files, as messages naming file and line, with the folders
/// `reexported` at the crate root from other crates ([`REEXPORTED`]) as modules.
pub fn check_with(files: &[(String, String)], reexported: &[&str]) -> Vec<String> {
    let modules = modules_of(files, reexported);
    let mut edges = Vec::new();
    let mut externals = Vec::new();
    for (file, text) in files {
        let (e, x) = uses(file, text, &modules);
        edges.extend(e);
        externals.extend(x);
    }
    let mut findings = Vec::new();
    let layers: BTreeMap<&str, &[&str]> = LAYERS.iter().copied().collect();
    for m in &modules {
        let layer = m.first().map_or("", String::as_str);
        if !layers.contains_key(layer) {
            findings.push(format!(
                "module `{}` lies in folder `{layer}`, which xtask/src/imports.rs LAYERS does not list",
                m.join("::")
            ));
        }
    }
    let mut reported = BTreeSet::new();
    for e in &edges {
        // one finding per line and pair of modules (`use crate::sim::{a, b}` is one use)
        if !reported.insert((e.at.clone(), e.from.clone(), e.to.clone())) {
            continue;
        }
        let (lf, lt) = (layer_of(&e.from), layer_of(&e.to));
        if lf != lt && layers.get(lf).is_some_and(|allowed| !allowed.contains(&lt)) {
            findings.push(format!(
                "{}: `{}` may not use `{}` ({}); {} may use {}",
                e.at,
                show(&e.from),
                show(&e.to),
                e.path,
                show(lf),
                layers
                    .get(lf)
                    .map(|a| {
                        if a.is_empty() {
                            "nothing of the crate".to_string()
                        } else {
                            a.iter().map(|l| show(l)).collect::<Vec<_>>().join(", ")
                        }
                    })
                    .unwrap_or_default()
            ));
        }
    }
    for x in &externals {
        findings.push(format!(
            "{}: `{}` may not use the crate `{}`",
            x.at,
            show(&x.from),
            x.krate
        ));
    }
    for (members, cycle) in cycles(&edges) {
        let hops: Vec<String> = cycle
            .iter()
            .map(|e| {
                format!(
                    "{} -> {} ({}: {})",
                    show(&e.from),
                    show(&e.to),
                    e.at,
                    e.path
                )
            })
            .collect();
        findings.push(format!(
            "import circle among {}, for example:\n  {}",
            members.join(", "),
            hops.join("\n  ")
        ));
    }
    findings
}

fn layer_of(module: &str) -> &str {
    module.split("::").next().unwrap_or("")
}

fn show(module: &str) -> &str {
    if module.is_empty() {
        "crate root"
    } else {
        module
    }
}

/// One circle per strongly connected component of more than one module (Tarjan): the component's
/// modules, and the edges of one shortest circle through its first module.
pub fn cycles(edges: &[Edge]) -> Vec<(Vec<String>, Vec<Edge>)> {
    let mut graph: BTreeMap<&str, BTreeMap<&str, &Edge>> = BTreeMap::new();
    for e in edges {
        if e.from != e.to {
            graph
                .entry(e.from.as_str())
                .or_default()
                .entry(e.to.as_str())
                .or_insert(e);
            graph.entry(e.to.as_str()).or_default();
        }
    }
    let nodes: Vec<&str> = graph.keys().copied().collect();
    let index_of: BTreeMap<&str, usize> = nodes.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    let succ: Vec<Vec<usize>> = nodes
        .iter()
        .map(|n| graph[n].keys().map(|t| index_of[t]).collect())
        .collect();
    let components = tarjan(&succ);
    let mut out = Vec::new();
    for comp in components.into_iter().filter(|c| c.len() > 1) {
        let inside: BTreeSet<usize> = comp.iter().copied().collect();
        let start = *comp.iter().min().unwrap_or(&0);
        // breadth-first from `start` back to `start` inside the component
        let mut prev: BTreeMap<usize, usize> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([start]);
        let mut found = None;
        while let Some(n) = queue.pop_front() {
            for &t in &succ[n] {
                if !inside.contains(&t) {
                    continue;
                }
                if t == start {
                    found = Some(n);
                    break;
                }
                if let std::collections::btree_map::Entry::Vacant(v) = prev.entry(t) {
                    v.insert(n);
                    queue.push_back(t);
                }
            }
            if found.is_some() {
                break;
            }
        }
        let Some(last) = found else { continue };
        let mut back = Vec::new();
        let mut at = last;
        while at != start {
            back.push(at);
            at = prev[&at];
        }
        back.reverse();
        let path: Vec<usize> = std::iter::once(start)
            .chain(back)
            .chain(std::iter::once(start))
            .collect();
        let hops = path
            .windows(2)
            .map(|w| graph[nodes[w[0]]][nodes[w[1]]].clone())
            .collect();
        let mut members: Vec<String> = comp.iter().map(|&i| show(nodes[i]).to_string()).collect();
        members.sort();
        out.push((members, hops));
    }
    out
}

fn tarjan(succ: &[Vec<usize>]) -> Vec<Vec<usize>> {
    struct T<'a> {
        succ: &'a [Vec<usize>],
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on_stack: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        out: Vec<Vec<usize>>,
    }
    fn visit(t: &mut T<'_>, v: usize) {
        t.index[v] = Some(t.next);
        t.low[v] = t.next;
        t.next += 1;
        t.stack.push(v);
        t.on_stack[v] = true;
        for &w in &t.succ[v] {
            match t.index[w] {
                None => {
                    visit(t, w);
                    t.low[v] = t.low[v].min(t.low[w]);
                }
                Some(iw) if t.on_stack[w] => t.low[v] = t.low[v].min(iw),
                Some(_) => {}
            }
        }
        if Some(t.low[v]) == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on_stack[w] = false;
                comp.push(w);
                if w == v {
                    break;
                }
            }
            t.out.push(comp);
        }
    }
    let n = succ.len();
    let mut t = T {
        succ,
        index: vec![None; n],
        low: vec![0; n],
        on_stack: vec![false; n],
        stack: Vec::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in 0..n {
        if t.index[v].is_none() {
            visit(&mut t, v);
        }
    }
    t.out
}

/// A token of the stripped source: an identifier or keyword, `::`, or one punctuation character,
/// with its line.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Tok {
    text: String,
    line: usize,
}

/// The source without comments and string or character literals, as tokens.
fn tokens(text: &str) -> Vec<Tok> {
    let c: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let mut line = 1;
    let is_ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied();
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && next == Some('/') {
            let start = i;
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
            let comment: String = c[start..i].iter().collect();
            let doc = (comment.starts_with("///") && !comment.starts_with("////"))
                || comment.starts_with("//!");
            if doc {
                doc_links(&comment[3..], line, &mut out);
            }
        } else if ch == '/' && next == Some('*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    if c[i] == '\n' {
                        line += 1;
                    }
                    i += 1;
                }
            }
        } else if ch == '"' || ((ch == 'b' || ch == 'c') && next == Some('"')) {
            i += if ch == '"' { 1 } else { 2 };
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    i += 1;
                }
                if c.get(i) == Some(&'\n') {
                    line += 1;
                }
                i += 1;
            }
            i += 1;
        } else if (ch == 'r' || ch == 'b')
            && (next == Some('#') || next == Some('"') || (ch == 'b' && next == Some('r')))
            && raw_string_start(&c, i).is_some()
        {
            let (hashes, body) = raw_string_start(&c, i).unwrap_or((0, i));
            i = body;
            loop {
                if i >= c.len() {
                    break;
                }
                if c[i] == '"' && (0..hashes).all(|h| c.get(i + 1 + h) == Some(&'#')) {
                    i += 1 + hashes;
                    break;
                }
                if c[i] == '\n' {
                    line += 1;
                }
                i += 1;
            }
        } else if ch == '\'' {
            // a character literal ('x', '\n', '\u{1F600}') or a lifetime ('a)
            if next == Some('\\') {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
                while i < c.len() && is_ident(c[i]) {
                    i += 1;
                }
            }
        } else if is_ident(ch) {
            let start = i;
            while i < c.len() && is_ident(c[i]) {
                i += 1;
            }
            out.push(Tok {
                text: c[start..i].iter().collect(),
                line,
            });
        } else if ch == ':' && next == Some(':') {
            out.push(Tok {
                text: "::".into(),
                line,
            });
            i += 2;
        } else {
            out.push(Tok {
                text: ch.to_string(),
                line,
            });
            i += 1;
        }
    }
    out
}

/// The intra-doc links of one line of a doc comment (`///`, `//!`) that name a path of the crate,
/// as tokens followed by `;`: rustdoc resolves `[`crate::a::f`]`, `[crate::a]`, `[text](crate::a::f)`
/// and `[text][crate::a]`, so such a link is a use of the module it names (a link from `learn` to
/// `cmd` makes the documentation depend on `cmd`). A path in plain backticks, not in a link, is
/// text. Block doc comments (`/** */`) are not read: the crate has none.
fn doc_links(text: &str, line: usize, out: &mut Vec<Tok>) {
    let c: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < c.len() {
        let open = c[i];
        let close = match open {
            '[' => ']',
            '(' if i > 0 && c[i - 1] == ']' => ')',
            _ => {
                i += 1;
                continue;
            }
        };
        let Some(len) = c[i + 1..].iter().position(|&x| x == close || x == open) else {
            break;
        };
        if c[i + 1 + len] == open {
            i += 1 + len;
            continue;
        }
        let inner: String = c[i + 1..i + 1 + len].iter().collect();
        let target = inner.trim().trim_matches('`').trim();
        let target = target.strip_suffix("()").unwrap_or(target);
        let target = target.strip_suffix('!').unwrap_or(target);
        let is_path = matches!(target.split("::").next(), Some("crate" | "super" | "self"))
            && target.contains("::")
            && target
                .split("::")
                .all(|s| !s.is_empty() && s.chars().all(|ch| ch.is_alphanumeric() || ch == '_'));
        if is_path {
            for (n, seg) in target.split("::").enumerate() {
                if n > 0 {
                    out.push(Tok {
                        text: "::".into(),
                        line,
                    });
                }
                out.push(Tok {
                    text: seg.to_string(),
                    line,
                });
            }
            out.push(Tok {
                text: ";".into(),
                line,
            });
        }
        i += 2 + len;
    }
}

/// `r"…"`, `r#"…"#`, `br"…"`: the number of `#` and the index after the opening quote.
fn raw_string_start(c: &[char], i: usize) -> Option<(usize, usize)> {
    let mut j = i;
    if c.get(j) == Some(&'b') {
        j += 1;
    }
    if c.get(j) != Some(&'r') {
        return None;
    }
    j += 1;
    let mut hashes = 0;
    while c.get(j) == Some(&'#') {
        hashes += 1;
        j += 1;
    }
    (c.get(j) == Some(&'"')).then_some((hashes, j + 1))
}

/// The module uses and forbidden external crates of one file.
fn uses(file: &str, text: &str, modules: &BTreeSet<Vec<String>>) -> (Vec<Edge>, Vec<ExternalUse>) {
    let toks = tokens(text);
    let here = module_of(file);
    let forbidden: Vec<&str> = FORBIDDEN_CRATES
        .iter()
        .filter(|(layer, _)| here.first().map_or("", String::as_str) == *layer)
        .flat_map(|(_, crates)| crates.iter().copied())
        .collect();
    let mut edges = Vec::new();
    let mut externals = Vec::new();
    // inline modules: (name, brace depth at which they close)
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut i = 0;
    while i < toks.len() {
        let t = toks[i].text.as_str();
        let prev = i.checked_sub(1).map(|p| toks[p].text.as_str());
        let current = || {
            let mut m = here.clone();
            m.extend(inline.iter().map(|(n, _)| n.clone()));
            m
        };
        match t {
            "{" => depth += 1,
            "}" => {
                depth = depth.saturating_sub(1);
                if inline.last().is_some_and(|(_, d)| *d == depth) {
                    inline.pop();
                }
            }
            "mod" if toks.get(i + 2).is_some_and(|n| n.text == "{") => {
                if let Some(name) = toks.get(i + 1) {
                    inline.push((name.text.clone(), depth));
                }
            }
            "use" => {
                let mut paths = Vec::new();
                let end = use_tree(&toks, i + 1, &[], &mut paths);
                for (segs, line) in paths {
                    record(&segs, line, file, &here, &current(), modules, &mut edges);
                    if let Some(first) = segs.first()
                        && forbidden.contains(&first.as_str())
                    {
                        externals.push(ExternalUse {
                            from: here.join("::"),
                            krate: first.clone(),
                            at: format!("{file}:{line}"),
                        });
                    }
                }
                i = end;
                continue;
            }
            _ if prev != Some("::") && toks.get(i + 1).is_some_and(|n| n.text == "::") => {
                if matches!(t, "crate" | "super" | "self") {
                    let mut segs = vec![t.to_string()];
                    let mut j = i + 1;
                    while toks.get(j).is_some_and(|n| n.text == "::")
                        && toks.get(j + 1).is_some_and(|n| is_ident_tok(&n.text))
                    {
                        segs.push(toks[j + 1].text.clone());
                        j += 2;
                    }
                    record(
                        &segs,
                        toks[i].line,
                        file,
                        &here,
                        &current(),
                        modules,
                        &mut edges,
                    );
                    i = j;
                    continue;
                } else if forbidden.contains(&t) {
                    externals.push(ExternalUse {
                        from: here.join("::"),
                        krate: t.to_string(),
                        at: format!("{file}:{}", toks[i].line),
                    });
                }
            }
            // `extern crate rapier2d;`
            _ if prev == Some("crate")
                && forbidden.contains(&t)
                && toks
                    .get(i.wrapping_sub(2))
                    .is_some_and(|p| p.text == "extern") =>
            {
                externals.push(ExternalUse {
                    from: here.join("::"),
                    krate: t.to_string(),
                    at: format!("{file}:{}", toks[i].line),
                });
            }
            _ => {}
        }
        i += 1;
    }
    (edges, externals)
}

fn is_ident_tok(s: &str) -> bool {
    s.chars()
        .next()
        .is_some_and(|c| c.is_alphanumeric() || c == '_')
}

/// Parse a use tree starting at `i` with the path `prefix` so far; push every leaf path with its
/// line; return the index after the tree (after the `;` at the top level).
fn use_tree(
    toks: &[Tok],
    mut i: usize,
    prefix: &[String],
    out: &mut Vec<(Vec<String>, usize)>,
) -> usize {
    let mut segs: Vec<String> = prefix.to_vec();
    let mut line = toks.get(i).map_or(0, |t| t.line);
    while let Some(t) = toks.get(i) {
        match t.text.as_str() {
            "::" => i += 1,
            "{" => {
                i += 1;
                loop {
                    i = use_tree(toks, i, &segs, out);
                    match toks.get(i).map(|t| t.text.as_str()) {
                        Some(",") => i += 1,
                        Some("}") => {
                            i += 1;
                            break;
                        }
                        _ => return i,
                    }
                    if toks.get(i).is_some_and(|t| t.text == "}") {
                        i += 1;
                        break;
                    }
                }
                return skip_to_end(toks, i);
            }
            "*" => {
                out.push((segs, line));
                return skip_to_end(toks, i + 1);
            }
            "as" => {
                out.push((segs, line));
                return skip_to_end(toks, i + 2);
            }
            "," | "}" | ";" => {
                if segs.len() > prefix.len() {
                    out.push((segs, line));
                }
                return if t.text == ";" { i + 1 } else { i };
            }
            s if is_ident_tok(s) => {
                if segs.len() == prefix.len() {
                    line = t.line;
                }
                segs.push(s.to_string());
                i += 1;
            }
            _ => return i + 1,
        }
    }
    i
}

/// After a finished subtree: stop before `,` or `}`, or after `;`.
fn skip_to_end(toks: &[Tok], i: usize) -> usize {
    match toks.get(i).map(|t| t.text.as_str()) {
        Some(";") => i + 1,
        _ => i,
    }
}

/// Resolve a path written in module `current` (file module `here` plus inline modules) and record
/// the use when it names another module of the crate.
fn record(
    segs: &[String],
    line: usize,
    file: &str,
    here: &[String],
    current: &[String],
    modules: &BTreeSet<Vec<String>>,
    edges: &mut Vec<Edge>,
) {
    let mut base: Vec<String> = match segs.first().map(String::as_str) {
        Some("crate") => Vec::new(),
        Some("self") => current.to_vec(),
        Some("super") => current.to_vec(),
        _ => return,
    };
    let mut rest = &segs[1..];
    if segs[0] == "super" {
        base.pop();
        while rest.first().is_some_and(|s| s == "super") {
            base.pop();
            rest = &rest[1..];
        }
    }
    let mut full = base;
    full.extend(rest.iter().cloned());
    let to = (0..=full.len())
        .rev()
        .map(|n| full[..n].to_vec())
        .find(|p| modules.contains(p))
        .unwrap_or_default();
    if to.as_slice() == here {
        return;
    }
    let written = match segs.split_last() {
        Some((last, init)) if last == "self" => init,
        _ => segs,
    };
    edges.push(Edge {
        from: here.join("::"),
        to: to.join("::"),
        at: format!("{file}:{line}"),
        path: written.join("::"),
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn files(list: &[(&str, &str)]) -> Vec<(String, String)> {
        list.iter()
            .map(|(f, t)| (f.to_string(), t.to_string()))
            .collect()
    }

    fn edges_of(list: &[(&str, &str)]) -> Vec<(String, String)> {
        let fs = files(list);
        let modules = fs.iter().map(|(f, _)| module_of(f)).collect();
        let mut out: Vec<(String, String)> = fs
            .iter()
            .flat_map(|(f, t)| uses(f, t, &modules).0)
            .map(|e| (e.from, e.to))
            .collect();
        out.sort();
        out.dedup();
        out
    }

    fn pair(a: &str, b: &str) -> (String, String) {
        (a.to_string(), b.to_string())
    }

    #[test]
    fn module_names_follow_the_files() {
        assert_eq!(module_of("lib.rs"), Vec::<String>::new());
        assert_eq!(module_of("sim/mod.rs"), vec!["sim"]);
        assert_eq!(module_of("sim/rollout.rs"), vec!["sim", "rollout"]);
        assert_eq!(module_of("plot.rs"), vec!["plot"]);
    }

    #[test]
    fn use_trees_inline_paths_and_relative_paths_are_read() {
        let e = edges_of(&[
            (
                "lib.rs",
                "pub mod io; pub mod sim; pub mod cmd; pub const N: usize = 3;",
            ),
            ("io/mod.rs", "pub mod atomic;"),
            ("io/atomic.rs", ""),
            ("sim/mod.rs", "pub mod scene; pub mod rollout;"),
            ("sim/scene.rs", "use crate::N;"),
            (
                "sim/rollout.rs",
                "use crate::{N, sim::scene::{self, X as Y}};\nfn f() { crate::io::atomic::write(); }",
            ),
            ("cmd/mod.rs", "pub mod a; pub mod b;"),
            (
                "cmd/a.rs",
                "fn g() { super::b::h(); }\n#[cfg(test)] mod tests { use super::*; }",
            ),
            ("cmd/b.rs", "pub fn h() {}"),
        ]);
        assert_eq!(
            e,
            vec![
                pair("cmd::a", "cmd::b"),
                pair("sim::rollout", ""),
                pair("sim::rollout", "io::atomic"),
                pair("sim::rollout", "sim::scene"),
                pair("sim::scene", ""),
            ]
        );
    }

    #[test]
    fn comments_strings_and_pub_crate_are_not_uses() {
        let e = edges_of(&[
            ("lib.rs", ""),
            ("a.rs", "pub(crate) fn f() {}"),
            (
                "b.rs",
                "//! `crate::a::f` in backticks, crate::a in words\n// [`crate::a::f`] in a plain comment\n//// [`crate::a`] four slashes\n/* crate::a /* nested */ crate::a */\nconst S: &str = \"crate::a::f\";\nconst R: &str = r#\"crate::a\"#;\nconst C: char = '\"'; fn l<'x>(_: &'x str) {}",
            ),
        ]);
        assert!(e.is_empty(), "{e:?}");
    }

    #[test]
    fn intra_doc_links_are_uses() {
        let fs = [
            ("lib.rs", ""),
            ("a.rs", "pub fn f() {}"),
            ("c.rs", "pub struct T;"),
            ("d.rs", "pub fn g() {}"),
            ("e.rs", "pub fn h() {}"),
            (
                "b.rs",
                "//! See [`crate::a::f()`] and [the type](crate::c::T).\n/// [x][crate::d] [`super::e::h`]\nfn k() {}",
            ),
        ];
        assert_eq!(
            edges_of(&fs),
            vec![
                pair("b", "a"),
                pair("b", "c"),
                pair("b", "d"),
                pair("b", "e")
            ]
        );
        // and a doc link upwards closes a circle, named at its line
        let fs = files(&[
            ("lib.rs", ""),
            ("sim/mod.rs", ""),
            ("sim/dataset.rs", "use crate::sim::rollout::Scene;"),
            (
                "sim/rollout.rs",
                "fn f() {}\n/// Used by [`crate::sim::dataset`].\nfn g() {}",
            ),
        ]);
        let found = check(&fs);
        assert_eq!(found.len(), 1, "{found:?}");
        assert!(found[0].contains("import circle"), "{}", found[0]);
        assert!(found[0].contains("sim/rollout.rs:2"), "{}", found[0]);
    }

    #[test]
    fn a_circle_is_found_and_named() {
        let fs = files(&[
            ("lib.rs", ""),
            ("sim/mod.rs", ""),
            ("sim/dataset.rs", "use crate::sim::rollout::Scene;"),
            (
                "sim/rollout.rs",
                "fn f() {}\nuse crate::sim::dataset::Dataset;",
            ),
        ]);
        let findings = check(&fs);
        assert_eq!(findings.len(), 1, "{findings:?}");
        assert!(findings[0].contains("import circle"), "{}", findings[0]);
        assert!(findings[0].contains("sim/rollout.rs:2"), "{}", findings[0]);
        assert!(
            findings[0].contains("sim::dataset -> sim::rollout"),
            "{}",
            findings[0]
        );
    }

    #[test]
    fn a_longer_circle_is_found() {
        let fs = files(&[
            ("lib.rs", ""),
            ("eval/mod.rs", ""),
            (
                "eval/experiment.rs",
                "fn f() { crate::eval::figure::draw(); }",
            ),
            ("eval/figure.rs", "use crate::eval::sweep::Row;"),
            ("eval/sweep.rs", "use crate::eval::experiment::Setup;"),
        ]);
        let findings = check(&fs);
        assert_eq!(findings.len(), 1, "{findings:?}");
        assert_eq!(findings[0].matches(" -> ").count(), 3, "{}", findings[0]);
        assert!(
            findings[0].contains("among eval::experiment, eval::figure, eval::sweep"),
            "{}",
            findings[0]
        );
    }

    #[test]
    fn one_way_uses_pass() {
        let fs = files(&[
            ("lib.rs", "pub const N: usize = 3;"),
            ("learn/mod.rs", "use crate::io::atomic;"),
            ("io/mod.rs", "pub mod atomic;"),
            ("io/atomic.rs", "use crate::N;"),
            ("sim/mod.rs", ""),
            ("eval/mod.rs", "use crate::learn; use crate::sim;"),
            ("cmd/mod.rs", "use crate::eval;"),
        ]);
        assert_eq!(check(&fs), Vec::<String>::new());
    }

    #[test]
    fn a_forbidden_edge_is_named() {
        let fs = files(&[
            ("lib.rs", ""),
            ("learn/mod.rs", "pub mod episodic;"),
            ("learn/episodic.rs", "\nuse crate::sim::rollout::Scene;"),
            ("sim/mod.rs", "pub mod rollout;"),
            ("sim/rollout.rs", ""),
        ]);
        let findings = check(&fs);
        assert_eq!(findings.len(), 1, "{findings:?}");
        assert!(
            findings[0]
                .starts_with("learn/episodic.rs:2: `learn::episodic` may not use `sim::rollout`"),
            "{}",
            findings[0]
        );
    }

    #[test]
    fn learn_knows_no_shapes_of_the_pusher() {
        let fs = files(&[
            ("lib.rs", "pub const WEIGHTS: usize = 18;"),
            ("learn/mod.rs", "use crate::WEIGHTS;"),
        ]);
        let findings = check(&fs);
        assert_eq!(findings.len(), 1, "{findings:?}");
        assert!(
            findings[0].contains("`learn` may not use `crate root`"),
            "{}",
            findings[0]
        );
    }

    #[test]
    fn the_crate_root_uses_nothing() {
        let fs = files(&[("lib.rs", "pub use crate::sim::N;"), ("sim/mod.rs", "")]);
        let findings = check(&fs);
        assert_eq!(findings.len(), 1, "{findings:?}");
        assert!(
            findings[0].contains("`crate root` may not use `sim`"),
            "{}",
            findings[0]
        );
    }

    #[test]
    fn rapier_in_learn_is_refused() {
        let fs = files(&[
            ("lib.rs", ""),
            ("learn/mod.rs", "use rapier2d::prelude::*;"),
            ("sim/mod.rs", "use rapier2d::prelude::*;"),
            (
                "learn/x.rs",
                "fn f() { let _ = rapier2d::math::Real::MAX; }",
            ),
            ("learn/y.rs", "// rapier2d::x\nextern crate indicatif;"),
        ]);
        let findings = check(&fs);
        assert_eq!(findings.len(), 3, "{findings:?}");
        assert_eq!(
            findings
                .iter()
                .filter(|f| f.contains("the crate `rapier2d`"))
                .count(),
            2
        );
        assert!(findings.iter().any(|f| f.starts_with("learn/x.rs:1")));
        assert!(
            findings.iter().any(
                |f| f.starts_with("learn/y.rs:2: `learn::y` may not use the crate `indicatif`")
            )
        );
    }

    #[test]
    fn an_unlisted_folder_is_refused() {
        let fs = files(&[("lib.rs", ""), ("misc/mod.rs", "")]);
        let findings = check(&fs);
        assert_eq!(findings.len(), 1, "{findings:?}");
        assert!(
            findings[0].contains("LAYERS does not list"),
            "{}",
            findings[0]
        );
    }
}
