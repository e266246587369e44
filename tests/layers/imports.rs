//! What one source file imports, read from its text without a Rust parser: the file is cut
//! into tokens (comments, strings and character literals dropped), its library part kept (up
//! to `#[cfg(test)]`, which starts the unit tests), and from the tokens come its `use`
//! declarations (grouped, nested, renamed and glob), the paths it names elsewhere
//! (`super::linked::AxesTicks::new`) and its `mod x;` children.

use std::collections::BTreeSet;

/// A token of Rust source, as far as imports need one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Tok {
    /// An identifier or keyword (`r#` dropped from raw identifiers).
    Ident(String),
    /// `::`
    PathSep,
    /// Any other punctuation, one character at a time.
    Punct(char),
}

/// The tokens of `text`: comments (line, doc and nested block comments), string literals
/// (plain, byte, C and raw with any number of `#`), character literals and numbers dropped;
/// lifetimes dropped too.
pub fn tokens(text: &str) -> Vec<Tok> {
    let c: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let ident_start = |ch: char| ch.is_alphabetic() || ch == '_';
    let ident_char = |ch: char| ch.is_alphanumeric() || ch == '_';
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied();
        if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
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
                    i += 1;
                }
            }
        } else if ch == '"' {
            i = skip_string(&c, i + 1);
        } else if let Some(end) = raw_string(&c, i) {
            i = end;
        } else if (ch == 'b' || ch == 'c') && next == Some('"') {
            i = skip_string(&c, i + 2);
        } else if ch == 'b' && next == Some('\'') {
            i = skip_char(&c, i + 1).unwrap_or(i + 2);
        } else if ch == '\'' {
            // a character literal, else a lifetime or label (its name is dropped)
            i = match skip_char(&c, i) {
                Some(end) => end,
                None => {
                    let mut j = i + 1;
                    while j < c.len() && ident_char(c[j]) {
                        j += 1;
                    }
                    j
                }
            };
        } else if ch.is_ascii_digit() {
            while i < c.len() && (ident_char(c[i]) || c[i] == '.' && c.get(i + 1) != Some(&'.')) {
                i += 1;
            }
        } else if ident_start(ch) {
            let mut j = i;
            if ch == 'r' && next == Some('#') && c.get(i + 2).is_some_and(|&d| ident_start(d)) {
                j += 2;
            }
            let start = j;
            while j < c.len() && ident_char(c[j]) {
                j += 1;
            }
            out.push(Tok::Ident(c[start..j].iter().collect()));
            i = j;
        } else if ch == ':' && next == Some(':') {
            out.push(Tok::PathSep);
            i += 2;
        } else {
            out.push(Tok::Punct(ch));
            i += 1;
        }
    }
    out
}

/// The index after the closing quote of a string whose body starts at `i`.
fn skip_string(c: &[char], mut i: usize) -> usize {
    while i < c.len() {
        match c[i] {
            '\\' => i += 2,
            '"' => return i + 1,
            _ => i += 1,
        }
    }
    i
}

/// The end of a raw string starting at `i` (`r"…"`, `r#"…"#`, `br#"…"#`, `cr"…"`), if one
/// starts there.
fn raw_string(c: &[char], i: usize) -> Option<usize> {
    let mut j = i;
    if matches!(c.get(j), Some('b' | 'c')) {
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
    if c.get(j) != Some(&'"') {
        return None;
    }
    j += 1;
    while j < c.len() {
        if c[j] == '"' && (1..=hashes).all(|k| c.get(j + k) == Some(&'#')) {
            return Some(j + 1 + hashes);
        }
        j += 1;
    }
    Some(j)
}

/// The end of a character literal whose opening quote is at `i`, or `None` if a lifetime
/// starts there.
fn skip_char(c: &[char], i: usize) -> Option<usize> {
    match c.get(i + 1) {
        Some('\\') => {
            let mut j = i + 2;
            while j < c.len() && c[j] != '\'' {
                j += 1;
            }
            Some(j + 1)
        }
        Some(_) if c.get(i + 2) == Some(&'\'') => Some(i + 3),
        _ => None,
    }
}

/// The library part of a file's tokens: up to its first `#[cfg(test)]`, after which (by the
/// crate's convention) only unit tests follow.
pub fn library_part(mut toks: Vec<Tok>) -> Vec<Tok> {
    let p = |ch| Tok::Punct(ch);
    let id = |s: &str| Tok::Ident(s.to_string());
    let cfg_test = [
        p('#'),
        p('['),
        id("cfg"),
        p('('),
        id("test"),
        p(')'),
        p(']'),
    ];
    if let Some(i) = toks.windows(cfg_test.len()).position(|w| w == cfg_test) {
        toks.truncate(i);
    }
    toks
}

/// One name a `use` declaration brings in: `use super::{a, b::c as d, e::*}` gives three.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UseItem {
    /// The path as written (`["super", "b", "c"]`); for `self` in a group, the group's path.
    pub path: Vec<String>,
    /// The name it is known by here (`d`; `_` for `as _`); `None` for a glob.
    pub alias: Option<String>,
}

/// What a file's library code imports, names and defines.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Imports {
    /// Every name its `use` declarations bring in, `pub use` included.
    pub uses: Vec<UseItem>,
    /// Every path outside `use` declarations, as written: `super::linked::AxesTicks::new`
    /// gives `["super", "linked", "AxesTicks", "new"]`, a bare name one segment.
    pub paths: Vec<Vec<String>>,
    /// Its `mod x;` declarations (file modules, not inline `mod x { … }`).
    pub children: BTreeSet<String>,
}

/// Keywords that are never the first segment of a path to an item.
const KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "continue", "dyn", "else", "enum", "extern", "false", "fn",
    "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref",
    "return", "static", "struct", "trait", "true", "type", "union", "unsafe", "use", "where",
    "while", "const",
];

/// Reads the imports of a file's library code (its whole text; the unit tests are cut off).
pub fn imports(text: &str) -> Imports {
    let toks = library_part(tokens(text));
    let ident = |i: usize| match toks.get(i) {
        Some(Tok::Ident(s)) => Some(s.as_str()),
        _ => None,
    };
    let mut found = Imports::default();
    let mut i = 0;
    while i < toks.len() {
        let Some(word) = ident(i) else {
            i += 1;
            continue;
        };
        let after_sep = i > 0 && toks[i - 1] == Tok::PathSep;
        match word {
            "use" if !after_sep => {
                i = use_tree(&toks, i + 1, &[], &mut found.uses);
                continue;
            }
            "mod" if toks.get(i + 2) == Some(&Tok::Punct(';')) => {
                if let Some(name) = ident(i + 1) {
                    found.children.insert(name.to_string());
                }
                i += 3;
                continue;
            }
            _ => {}
        }
        let visibility = i >= 2
            && toks[i - 1] == Tok::Punct('(')
            && matches!(&toks[i - 2], Tok::Ident(p) if p == "pub");
        let in_path = i >= 1
            && matches!(&toks[i - 1], Tok::Ident(p) if p == "in")
            && i >= 3
            && toks[i - 2] == Tok::Punct('(')
            && matches!(&toks[i - 3], Tok::Ident(p) if p == "pub");
        if after_sep || KEYWORDS.contains(&word) || visibility || in_path {
            // `pub(crate)`, `pub(super)`, `pub(in crate::scan)` say who sees, not what is used
            i += 1;
            continue;
        }
        // a path: ident (:: ident)*
        let mut path = vec![word.to_string()];
        let mut j = i + 1;
        while toks.get(j) == Some(&Tok::PathSep) {
            match ident(j + 1) {
                Some(s) => path.push(s.to_string()),
                None => break, // `Vec::<T>` or `a::{`, which only a `use` has
            }
            j += 2;
        }
        if !(path.len() == 1 && matches!(word, "crate" | "self" | "super")) {
            found.paths.push(path); // not `self.x`
        }
        i = j;
    }
    found
}

/// Reads one use tree from `i` (after `use`, or inside a group) with `prefix` before it;
/// returns the index after it (after the `;` at the top level).
fn use_tree(toks: &[Tok], mut i: usize, prefix: &[String], out: &mut Vec<UseItem>) -> usize {
    let mut path = prefix.to_vec();
    if toks.get(i) == Some(&Tok::PathSep) {
        i += 1; // `use ::std::…`
    }
    loop {
        match toks.get(i) {
            Some(Tok::Ident(s)) if s == "self" && !path.is_empty() => {
                i += 1;
                let alias = rename(toks, &mut i).unwrap_or_else(|| path[path.len() - 1].clone());
                out.push(UseItem {
                    path: path.clone(),
                    alias: Some(alias),
                });
                break;
            }
            Some(Tok::Ident(s)) => {
                path.push(s.clone());
                i += 1;
                if toks.get(i) == Some(&Tok::PathSep) {
                    i += 1;
                    continue;
                }
                let alias = rename(toks, &mut i).unwrap_or_else(|| s.clone());
                out.push(UseItem {
                    path: path.clone(),
                    alias: Some(alias),
                });
                break;
            }
            Some(Tok::Punct('*')) => {
                out.push(UseItem {
                    path: path.clone(),
                    alias: None,
                });
                i += 1;
                break;
            }
            Some(Tok::Punct('{')) => {
                i += 1;
                while i < toks.len() && toks[i] != Tok::Punct('}') {
                    i = use_tree(toks, i, &path, out);
                    if toks.get(i) == Some(&Tok::Punct(',')) {
                        i += 1;
                    }
                }
                i += 1;
                break;
            }
            _ => break,
        }
    }
    if prefix.is_empty() {
        // the top level: on to the `;`
        while i < toks.len() && toks[i] != Tok::Punct(';') {
            i += 1;
        }
        i += 1;
    }
    i
}

/// `as name` (or `as _`) at `i`, consumed.
fn rename(toks: &[Tok], i: &mut usize) -> Option<String> {
    if toks.get(*i) != Some(&Tok::Ident("as".to_string())) {
        return None;
    }
    *i += 1;
    match toks.get(*i) {
        Some(Tok::Ident(s)) => {
            *i += 1;
            Some(s.clone())
        }
        _ => None,
    }
}
