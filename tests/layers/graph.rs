//! The library's file-level import graph: every library file of `src/` (the binary and the
//! unit tests left out) is a node, named by its module (`src/a/b.rs` and `src/a/b/mod.rs` are
//! `a::b`; `line.rs` beside a `line/` folder is `line`, whose children live in the folder),
//! and a file imports from another when a path it writes (`crate::`, `self::`, `super::`, or
//! a `use` alias of such a path; in a `use`, a glob included, or anywhere in its code) names
//! that file's module or an item in it. A re-export is not followed: `super::Section` names
//! the parent module's file, whatever file defines `Section`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use super::imports::{imports, Imports};

/// A module path, `["scan", "line"]`; the crate root is empty.
pub type Module = Vec<String>;

/// One library file.
#[derive(Debug)]
pub struct File {
    /// As the report prints it: `src/scan/line.rs`.
    pub name: String,
    pub module: Module,
    pub imports: Imports,
}

/// The files of a crate and the edges between them.
#[derive(Debug, Default)]
pub struct Graph {
    pub files: Vec<File>,
    by_module: BTreeMap<Module, usize>,
    /// Modules of unit tests (`tests.rs`, `*tests*.rs`): paths into them are not imports.
    tests: BTreeSet<Module>,
    /// `edges[from][to]` = the names through which `from` imports from `to`.
    pub edges: BTreeMap<usize, BTreeMap<usize, BTreeSet<String>>>,
}

/// Whether a file (by its path relative to `src/`) holds only unit tests.
pub fn is_test_file(rel: &str) -> bool {
    let stem = rel
        .rsplit('/')
        .next()
        .unwrap_or(rel)
        .trim_end_matches(".rs");
    stem.contains("tests")
}

/// The module of a file, by its path relative to `src/` (`/`-separated).
pub fn module_of(rel: &str) -> Module {
    let rel = rel.trim_end_matches(".rs");
    let mut parts: Vec<String> = rel.split('/').map(str::to_string).collect();
    if matches!(parts.last().map(String::as_str), Some("mod" | "lib")) {
        parts.pop();
    }
    parts
}

impl Graph {
    /// The graph of `files`: (path relative to `src/`, `/`-separated; text). Files under
    /// `bin/` are left out, test files kept only to know that paths into them are not imports.
    pub fn new(files: &[(String, String)]) -> Graph {
        let mut g = Graph::default();
        for (rel, text) in files {
            if rel.starts_with("bin/") {
                continue;
            }
            let module = module_of(rel);
            if is_test_file(rel) {
                g.tests.insert(module);
                continue;
            }
            g.by_module.insert(module.clone(), g.files.len());
            g.files.push(File {
                name: format!("src/{rel}"),
                module,
                imports: imports(text),
            });
        }
        for from in 0..g.files.len() {
            for (to, name) in g.references(from) {
                if to != from {
                    let names = g.edges.entry(from).or_default().entry(to).or_default();
                    names.insert(name);
                }
            }
        }
        g
    }

    /// Reads every `.rs` file under `src`.
    pub fn of_dir(src: &Path) -> Graph {
        let mut files = Vec::new();
        read_dir(src, src, &mut files);
        files.sort();
        Graph::new(&files)
    }

    /// The file of a module, if it is a library file.
    pub fn file(&self, module: &[String]) -> Option<usize> {
        self.by_module.get(module).copied()
    }

    /// Every file `from` imports from, with the path written (as in `use`, groups expanded).
    fn references(&self, from: usize) -> Vec<(usize, String)> {
        let f = &self.files[from];
        let uses = f.imports.uses.iter().map(|u| &u.path);
        let mut out = Vec::new();
        let target = |p: &[String]| self.absolute(from, p, 0).and_then(|m| self.resolve(&m));
        for p in uses.chain(&f.imports.paths) {
            let Some(to) = target(p) else {
                continue;
            };
            let alias = f
                .imports
                .uses
                .iter()
                .find(|u| u.alias.as_ref() == Some(&p[0]));
            if alias.is_some_and(|u| target(&u.path) == Some(to)) {
                continue; // `Warm::default` after `use super::surface::Warm`: named by the use
            }
            out.push((to, p.join("::")));
        }
        out
    }

    /// A path written in file `f`, made absolute: `crate::`, `self::`, `super::` (repeated),
    /// or a `use` alias of the file whose own path starts so (`use super::linked;` then
    /// `linked::axes::X`). `None` for anything else: another crate, a local name, the
    /// prelude, and a bare `child::X` (the module's own face, not an import).
    fn absolute(&self, f: usize, path: &[String], depth: usize) -> Option<Module> {
        let file = &self.files[f];
        let first = path.first()?;
        match first.as_str() {
            "crate" => Some(path[1..].to_vec()),
            "self" => Some([file.module.clone(), path[1..].to_vec()].concat()),
            "super" => {
                let mut base = file.module.clone();
                let mut rest = path;
                while rest.first().is_some_and(|s| s == "super") {
                    base.pop()?;
                    rest = &rest[1..];
                }
                Some([base, rest.to_vec()].concat())
            }
            _ if depth > 0 => None,
            _ => {
                let uses = &file.imports.uses;
                let u = uses.iter().find(|u| u.alias.as_deref() == Some(first))?;
                let target = self.absolute(f, &u.path, depth + 1)?;
                Some([target, path[1..].to_vec()].concat())
            }
        }
    }

    /// The file of the module an absolute path names: the deepest module on it that is a
    /// file (`scan::axes::linked::AxesTicks::new` is `src/scan/axes/linked.rs`'s, `path::Section` is
    /// `src/path/mod.rs`'s even when that file re-exports it). `None` for a path into the
    /// unit tests.
    fn resolve(&self, abs: &[String]) -> Option<usize> {
        let n = (0..=abs.len())
            .rev()
            .find(|&n| self.by_module.contains_key(&abs[..n]) || self.tests.contains(&abs[..n]))?;
        self.file(&abs[..n])
    }

    /// The library files whose parent module's file does not declare them (`mod x;`): the
    /// module a file is given by its path must be the one the crate gives it.
    pub fn undeclared(&self) -> Vec<&str> {
        let declared = |f: &File| match f.module.split_last() {
            None => true,
            Some((name, parent)) => self
                .file(parent)
                .is_some_and(|p| self.files[p].imports.children.contains(name)),
        };
        let files = self.files.iter().filter(|f| !declared(f));
        files.map(|f| f.name.as_str()).collect()
    }

    /// The strongly connected parts of more than one file (Tarjan), each sorted by name,
    /// the parts sorted by their first file.
    pub fn circles(&self, within: impl Fn(&File) -> bool) -> Vec<Vec<usize>> {
        let nodes: Vec<usize> = (0..self.files.len())
            .filter(|&i| within(&self.files[i]))
            .collect();
        let next = |v: usize| -> Vec<usize> {
            self.edges
                .get(&v)
                .map(|m| {
                    m.keys()
                        .copied()
                        .filter(|&w| within(&self.files[w]))
                        .collect()
                })
                .unwrap_or_default()
        };
        let parts = strongly_connected(&nodes, next);
        let mut circles: Vec<Vec<usize>> = parts
            .into_iter()
            .filter(|p| p.len() > 1)
            .map(|mut p| {
                p.sort_by(|&a, &b| self.files[a].name.cmp(&self.files[b].name));
                p
            })
            .collect();
        circles.sort_by(|a, b| self.files[a[0]].name.cmp(&self.files[b[0]].name));
        circles
    }

    /// A circle as the report prints it: its files, then every import inside it as
    /// `file -> file: names`.
    pub fn describe(&self, circle: &[usize]) -> String {
        let names: Vec<&str> = circle
            .iter()
            .map(|&i| self.files[i].name.as_str())
            .collect();
        let mut text = format!("{} files: {}\n", circle.len(), names.join(", "));
        for &a in circle {
            for (b, why) in self.edges.get(&a).into_iter().flatten() {
                if circle.contains(b) {
                    let why: Vec<&str> = why.iter().map(String::as_str).collect();
                    text += &format!(
                        "  {} -> {}: {}\n",
                        self.files[a].name,
                        self.files[*b].name,
                        why.join(", ")
                    );
                }
            }
        }
        text
    }
}

/// Tarjan's strongly connected components of the graph on `nodes` with successors `next`.
pub fn strongly_connected(nodes: &[usize], next: impl Fn(usize) -> Vec<usize>) -> Vec<Vec<usize>> {
    struct State {
        index: BTreeMap<usize, usize>,
        low: BTreeMap<usize, usize>,
        stack: Vec<usize>,
        on_stack: BTreeSet<usize>,
        parts: Vec<Vec<usize>>,
    }
    fn visit(v: usize, s: &mut State, next: &dyn Fn(usize) -> Vec<usize>) {
        let i = s.index.len();
        s.index.insert(v, i);
        s.low.insert(v, i);
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in next(v) {
            if !s.index.contains_key(&w) {
                visit(w, s, next);
                let low = s.low[&v].min(s.low[&w]);
                s.low.insert(v, low);
            } else if s.on_stack.contains(&w) {
                let low = s.low[&v].min(s.index[&w]);
                s.low.insert(v, low);
            }
        }
        if s.low[&v] == s.index[&v] {
            let mut part = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(&w);
                part.push(w);
                if w == v {
                    break;
                }
            }
            s.parts.push(part);
        }
    }
    let mut s = State {
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        parts: Vec::new(),
    };
    for &v in nodes {
        if !s.index.contains_key(&v) {
            visit(v, &mut s, &next);
        }
    }
    s.parts
}

fn read_dir(src: &Path, dir: &Path, out: &mut Vec<(String, String)>) {
    for entry in std::fs::read_dir(dir).expect("src/ is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            read_dir(src, &path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let rel = path.strip_prefix(src).expect("under src/");
            let rel = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            let text = std::fs::read_to_string(&path).expect("a source file");
            out.push((rel, text));
        }
    }
}
