//! Reading user-written TOML files with errors that say which file, line and key, and why.
//!
//! A file is parsed twice from the same text: once by serde into typed raw structs (unknown
//! keys, missing keys and wrong types are caught there, with the span toml reports), and once
//! by `toml_edit` to keep the position of every key, so that semantic checks done later on the
//! typed values (a negative mass, stations out of order) can still point at the offending line.

use std::fmt;
use std::path::{Path, PathBuf};

/// One step of a path into a TOML document: a key or an array index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seg {
    Key(String),
    Index(usize),
}

/// A dotted path such as `blade[0].sections[3].mass_kg_per_m`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct KeyPath(pub Vec<Seg>);

impl KeyPath {
    pub fn root() -> Self {
        KeyPath(Vec::new())
    }
    /// This path with a key appended.
    pub fn key(&self, k: &str) -> Self {
        let mut v = self.0.clone();
        v.push(Seg::Key(k.to_string()));
        KeyPath(v)
    }
    /// This path with an index appended.
    pub fn index(&self, i: usize) -> Self {
        let mut v = self.0.clone();
        v.push(Seg::Index(i));
        KeyPath(v)
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        for s in &self.0 {
            match s {
                Seg::Key(k) if first => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(i) => write!(f, "[{i}]")?,
            }
            first = false;
        }
        Ok(())
    }
}

/// An error in a user's input file.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("{}: cannot read: {error}", file.display())]
    Io {
        file: PathBuf,
        /// Shown in the message (not as a separate cause, which would repeat it).
        error: std::io::Error,
    },
    #[error("{}{}: {}{message}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default(), if key.is_empty() { String::new() } else { format!("{key}: ") })]
    Invalid {
        file: PathBuf,
        line: Option<usize>,
        /// The key path (empty when the parser could not name one).
        key: String,
        message: String,
    },
}

impl InputError {
    /// The file the error is about.
    pub fn file(&self) -> &Path {
        match self {
            InputError::Io { file, .. } | InputError::Invalid { file, .. } => file,
        }
    }
    /// The 1-based line, when known.
    pub fn line(&self) -> Option<usize> {
        match self {
            InputError::Io { .. } => None,
            InputError::Invalid { line, .. } => *line,
        }
    }
}

/// A TOML text with positions, for locating keys named by a [`KeyPath`].
pub struct TomlSource {
    pub file: PathBuf,
    pub text: String,
    doc: Option<toml_edit::Document<String>>,
}

impl TomlSource {
    /// Reads a file from disk.
    pub fn read(file: &Path) -> Result<Self, InputError> {
        let text = std::fs::read_to_string(file).map_err(|error| InputError::Io {
            file: file.to_path_buf(),
            error,
        })?;
        Ok(Self::from_text(file, text))
    }

    /// Wraps text already in memory (a shipped preset, a test).
    pub fn from_text(file: &Path, text: String) -> Self {
        let doc = toml_edit::Document::parse(text.clone()).ok();
        TomlSource {
            file: file.to_path_buf(),
            text,
            doc,
        }
    }

    /// Deserializes the whole document, mapping toml's error into an [`InputError`].
    pub fn deserialize<T: serde::de::DeserializeOwned>(&self) -> Result<T, InputError> {
        toml::from_str(&self.text).map_err(|e| InputError::Invalid {
            file: self.file.clone(),
            line: e.span().map(|s| self.line_of(s.start)),
            key: String::new(),
            message: e.message().trim().to_string(),
        })
    }

    /// 1-based line of a byte offset.
    pub fn line_of(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    /// Line of the deepest element of `path` that exists in the document.
    pub fn line_of_path(&self, path: &KeyPath) -> Option<usize> {
        let doc = self.doc.as_ref()?;
        let mut best = None;
        let mut cur = Node::Item(doc.as_item());
        for seg in &path.0 {
            let next = match (&cur, seg) {
                (Node::Item(it), Seg::Key(k)) => match it {
                    toml_edit::Item::Table(t) => {
                        if let Some(span) = t.key(k).and_then(|key| key.span()) {
                            best = Some(span.start);
                        }
                        t.get(k).map(Node::Item)
                    }
                    toml_edit::Item::Value(toml_edit::Value::InlineTable(t)) => {
                        if let Some(span) = t.key(k).and_then(|key| key.span()) {
                            best = Some(span.start);
                        }
                        t.get(k).map(Node::Value)
                    }
                    _ => None,
                },
                (Node::Value(toml_edit::Value::InlineTable(t)), Seg::Key(k)) => {
                    if let Some(span) = t.key(k).and_then(|key| key.span()) {
                        best = Some(span.start);
                    }
                    t.get(k).map(Node::Value)
                }
                (Node::Item(toml_edit::Item::ArrayOfTables(a)), Seg::Index(i)) => {
                    a.get(*i).map(|t| {
                        if let Some(span) = t.span() {
                            best = Some(span.start);
                        }
                        Node::Table(t)
                    })
                }
                (Node::Table(t), Seg::Key(k)) => {
                    if let Some(span) = t.key(k).and_then(|key| key.span()) {
                        best = Some(span.start);
                    }
                    t.get(k).map(Node::Item)
                }
                (Node::Item(toml_edit::Item::Value(toml_edit::Value::Array(a))), Seg::Index(i))
                | (Node::Value(toml_edit::Value::Array(a)), Seg::Index(i)) => a.get(*i).map(|v| {
                    if let Some(span) = v.span() {
                        best = Some(span.start);
                    }
                    Node::Value(v)
                }),
                _ => None,
            };
            match next {
                Some(n) => cur = n,
                None => break,
            }
        }
        best.map(|o| self.line_of(o))
    }

    /// An [`InputError`] about the key at `path`.
    pub fn error(&self, path: &KeyPath, message: impl Into<String>) -> InputError {
        InputError::Invalid {
            file: self.file.clone(),
            line: self.line_of_path(path),
            key: path.to_string(),
            message: message.into(),
        }
    }
}

enum Node<'a> {
    Item(&'a toml_edit::Item),
    Table(&'a toml_edit::Table),
    Value(&'a toml_edit::Value),
}

/// Checks shared by all input files: finite, positive, non-negative values and ranges.
pub struct Checker<'a> {
    pub src: &'a TomlSource,
}

impl Checker<'_> {
    /// The file's `units` key must say SI; `kind` and `example` name the file kind and one of
    /// its unit-bearing keys for the message.
    pub fn si_units(
        &self,
        path: &KeyPath,
        units: &str,
        kind: &str,
        example: &str,
    ) -> Result<(), InputError> {
        if units.eq_ignore_ascii_case("si") {
            Ok(())
        } else {
            Err(self.src.error(
                path,
                format!("{kind} files are SI (keys such as {example}); got units = {units:?}"),
            ))
        }
    }
    pub fn finite(&self, path: &KeyPath, v: f64) -> Result<f64, InputError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self
                .src
                .error(path, format!("must be a finite number, got {v}")))
        }
    }
    pub fn positive(&self, path: &KeyPath, v: f64) -> Result<f64, InputError> {
        self.finite(path, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.src.error(path, format!("must be positive, got {v}")))
        }
    }
    pub fn non_negative(&self, path: &KeyPath, v: f64) -> Result<f64, InputError> {
        self.finite(path, v)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self
                .src
                .error(path, format!("must not be negative, got {v}")))
        }
    }
    pub fn in_range(&self, path: &KeyPath, v: f64, lo: f64, hi: f64) -> Result<f64, InputError> {
        self.finite(path, v)?;
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(self
                .src
                .error(path, format!("must lie in [{lo}, {hi}], got {v}")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "a = 1\n[t]\nx = 2\nrows = [\n  { m = 1.0 },\n  { m = -2.0 },\n]\n[[arr]]\nk = 3\n[[arr]]\nk = 4\n";

    #[test]
    fn locates_nested_keys() {
        let src = TomlSource::from_text(Path::new("f.toml"), DOC.to_string());
        let p = KeyPath::root().key("t").key("rows").index(1).key("m");
        assert_eq!(src.line_of_path(&p), Some(6));
        assert_eq!(
            src.line_of_path(&KeyPath::root().key("t").key("x")),
            Some(3)
        );
        let p = KeyPath::root().key("arr").index(1).key("k");
        assert_eq!(src.line_of_path(&p), Some(11));
        // A missing leaf points at its deepest existing parent.
        let p = KeyPath::root().key("t").key("nope");
        assert_eq!(src.line_of_path(&p), Some(2));
        assert_eq!(p.to_string(), "t.nope");
    }

    #[test]
    fn serde_errors_carry_a_line() {
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct S {
            a: i32,
        }
        let src = TomlSource::from_text(Path::new("f.toml"), "a = 1\nb = 2\n".into());
        let e = src.deserialize::<S>().unwrap_err();
        assert_eq!(e.line(), Some(2));
        assert!(e.to_string().contains("unknown field `b`"), "{e}");
    }
}
