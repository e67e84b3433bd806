//! Reading user-written TOML files with errors that say which file, line and key, and why;
//! and [`read_file`], the one way the library reads any input file (regular files only, with a
//! size cap per kind of file; `-` is the standard input, read once and kept).
//!
//! A file is parsed twice from the same text: once by serde into typed raw structs (unknown
//! keys, missing keys and wrong types are caught there, with the span toml reports), and once
//! by `toml_edit` to keep the position of every key, so that semantic checks done later on the
//! typed values (a negative mass, stations out of order) can still point at the offending line.

use std::fmt;
use std::io::Read as _;
use std::path::{Path, PathBuf};

/// The kinds of input file, each with the largest size read ([`FileKind::cap`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A rotor, fuselage, campaign, thresholds or likelihood-calibration file (TOML).
    Toml,
    /// A fuselage's mode table (CSV).
    ModeTable,
    /// A measured record: reduced (CSV, JSON) or raw (CSV, Parquet, UFF58).
    Record,
    /// A dataset's signature index (`signatures.rfidx`).
    SignatureIndex,
    /// An airfoil table (C81, `crate::aero::c81`).
    AirfoilTable,
    /// An evaluation's JSON (`evaluate --format json`), read by `report --evaluation`.
    Evaluation,
}

const MIB: u64 = 1 << 20;

impl FileKind {
    /// The size cap, bytes. TOML: 8 MiB, 500 times the largest shipped file (the sh60 rotor,
    /// 16 KB; a rotor table of 10,000 stations is about 1 MB). Mode table: 64 MiB (a thousand
    /// modes at a thousand stations is about 20 MB). Record: 1 GiB (a raw record of 8
    /// accelerometers sampled at 10 kHz for 10 minutes is about 0.6 GB of CSV; a reduced record
    /// is kilobytes). Signature index: 4 GiB (a campaign at the planner's limit of 5 million
    /// cases, with 4 stations x 8 harmonics and 4 blades, is about 3.2 GB). Airfoil table:
    /// 8 MiB (the largest the fixed C81 header can describe, 99 Mach numbers by 99 angles in
    /// each of the three tables, is about 0.3 MB). Evaluation: 256 MiB (its per-record outcomes
    /// are about 1 KB each: a quarter of a million records).
    pub const fn cap(self) -> u64 {
        match self {
            FileKind::Toml => 8 * MIB,
            FileKind::ModeTable => 64 * MIB,
            FileKind::Record => 1024 * MIB,
            FileKind::SignatureIndex => 4096 * MIB,
            FileKind::AirfoilTable => 8 * MIB,
            FileKind::Evaluation => 256 * MIB,
        }
    }
    fn name(self) -> &'static str {
        match self {
            FileKind::Toml => "an input TOML file",
            FileKind::ModeTable => "a mode table",
            FileKind::Record => "a record",
            FileKind::SignatureIndex => "a signature index",
            FileKind::AirfoilTable => "an airfoil table",
            FileKind::Evaluation => "an evaluation",
        }
    }
}

fn human(bytes: u64) -> String {
    if bytes >= MIB {
        format!("{:.0} MiB", bytes as f64 / MIB as f64)
    } else {
        format!("{bytes} bytes")
    }
}

/// What a non-regular file is, for the message.
fn what(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if t.is_fifo() {
            return "a named pipe (FIFO)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "a special file"
    }
}

fn not_regular(t: std::fs::FileType) -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!(
            "not a regular file but {}: only regular files are read (symbolic links followed)",
            what(t)
        ),
    )
}

/// The path that names the standard input.
pub const STDIN: &str = "-";

/// The standard input, read to its end once (at most the first reader's `cap` bytes) and
/// kept, so that a reader that looks at its input twice sees the same bytes. Input cut at the
/// first reader's cap is too large for every reader (its end was never seen). One command
/// reads at most one of its inputs from `-` (the command line refuses two).
fn stdin_bytes(cap: u64) -> std::io::Result<Vec<u8>> {
    type Kept = Result<(Vec<u8>, bool), (std::io::ErrorKind, String)>;
    static STDIN_BYTES: std::sync::OnceLock<Kept> = std::sync::OnceLock::new();
    let kept = STDIN_BYTES.get_or_init(|| {
        let mut out = Vec::new();
        std::io::stdin()
            .lock()
            .take(cap + 1)
            .read_to_end(&mut out)
            .map(|_| {
                let cut = out.len() as u64 > cap;
                (out, cut)
            })
            .map_err(|e| (e.kind(), e.to_string()))
    });
    match kept {
        Ok((b, cut)) if *cut || b.len() as u64 > cap => Err(std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            format!("the standard input is larger than the {} cap", human(cap)),
        )),
        Ok((b, _)) => Ok(b.clone()),
        Err((kind, message)) => Err(std::io::Error::new(*kind, message.clone())),
    }
}

/// Reads a whole input file: only a regular file (symbolic links followed), at most
/// `kind.cap()` bytes; the path `-` reads the standard input ([`STDIN`]). A FIFO, a device, a socket or a directory is refused before it is opened
/// (and opened without blocking, should it be swapped for a FIFO in between); a file above the
/// cap is refused, and so is one that grows beyond it while it is read.
///
/// Errors are `std::io::Error`s: `InvalidInput` for a file that is not regular, `FileTooLarge`
/// for one above its cap, and what the system says otherwise (`NotFound`, ...).
pub fn read_file(path: &Path, kind: FileKind) -> std::io::Result<Vec<u8>> {
    if path == Path::new(STDIN) {
        return stdin_bytes(kind.cap());
    }
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(not_regular(meta.file_type()));
    }
    let mut opts = std::fs::OpenOptions::new();
    opts.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt as _;
        opts.custom_flags(libc::O_NONBLOCK);
    }
    let f = opts.open(path)?;
    let meta = f.metadata()?;
    if !meta.is_file() {
        return Err(not_regular(meta.file_type()));
    }
    let cap = kind.cap();
    let too_large = |what: String| {
        std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            format!(
                "{what}, larger than the {} cap for {}",
                human(cap),
                kind.name()
            ),
        )
    };
    if meta.len() > cap {
        return Err(too_large(human(meta.len())));
    }
    let mut out = Vec::with_capacity(meta.len() as usize);
    f.take(cap + 1).read_to_end(&mut out)?;
    if out.len() as u64 > cap {
        return Err(too_large("it grew while being read".into()));
    }
    Ok(out)
}

/// [`read_file`] of a UTF-8 text file.
pub fn read_text(path: &Path, kind: FileKind) -> std::io::Result<String> {
    String::from_utf8(read_file(path, kind)?).map_err(|_| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "not UTF-8 text (is it the right file?)",
        )
    })
}

/// A number for a message: as written when it is of ordinary size, in exponent form when it
/// is huge or tiny (1e308 is not shown as 309 digits).
pub fn show_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Whether a read error is about the file named (missing, not readable, not a regular file,
/// too large, not text), which the user has to fix, rather than a failure a retry may cure.
pub fn is_permanent(e: &std::io::Error) -> bool {
    use std::io::ErrorKind as K;
    matches!(
        e.kind(),
        K::NotFound
            | K::PermissionDenied
            | K::InvalidInput
            | K::InvalidData
            | K::FileTooLarge
            | K::IsADirectory
            | K::NotADirectory
            | K::InvalidFilename
    )
}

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
    /// Reads a file from disk ([`read_file`], [`FileKind::Toml`]).
    pub fn read(file: &Path) -> Result<Self, InputError> {
        let text = read_text(file, FileKind::Toml).map_err(|error| InputError::Io {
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
            // A wrong type or value names the key whose value it is (`bifilar.count`).
            key: e
                .span()
                .and_then(|s| self.key_at(s.start))
                .map(|k| k.to_string())
                .unwrap_or_default(),
            message: e.message().trim().to_string(),
        })
    }

    /// The path of the deepest key whose value holds byte `offset`, if any.
    pub fn key_at(&self, offset: usize) -> Option<KeyPath> {
        fn holds(span: Option<std::ops::Range<usize>>, offset: usize) -> bool {
            span.is_some_and(|s| s.contains(&offset))
        }
        fn in_value(v: &toml_edit::Value, offset: usize, at: KeyPath) -> Option<KeyPath> {
            match v {
                toml_edit::Value::InlineTable(t) => t
                    .iter()
                    .find_map(|(k, x)| {
                        holds(x.span(), offset).then(|| in_value(x, offset, at.key(k)))
                    })
                    .flatten()
                    .or(Some(at)),
                toml_edit::Value::Array(a) => a
                    .iter()
                    .enumerate()
                    .find_map(|(i, x)| {
                        holds(x.span(), offset).then(|| in_value(x, offset, at.index(i)))
                    })
                    .flatten()
                    .or(Some(at)),
                _ => Some(at),
            }
        }
        fn in_table(t: &toml_edit::Table, offset: usize, at: &KeyPath) -> Option<KeyPath> {
            t.iter().find_map(|(k, item)| match item {
                toml_edit::Item::Value(v) if holds(v.span(), offset) => {
                    in_value(v, offset, at.key(k))
                }
                toml_edit::Item::Table(sub) => in_table(sub, offset, &at.key(k)),
                toml_edit::Item::ArrayOfTables(a) => a
                    .iter()
                    .enumerate()
                    .find_map(|(i, sub)| in_table(sub, offset, &at.key(k).index(i))),
                _ => None,
            })
        }
        in_table(self.doc.as_ref()?.as_table(), offset, &KeyPath::root())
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
    /// `v` (already checked finite) within `(lo, hi)` (a plausibility bound), else an error
    /// naming the key.
    pub fn within(
        &self,
        p: &KeyPath,
        v: f64,
        (lo, hi): (f64, f64),
        unit: &str,
    ) -> Result<f64, InputError> {
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            let u = if unit.is_empty() {
                String::new()
            } else {
                format!(" {unit}")
            };
            Err(self.src.error(
                p,
                format!("{v}{u} is not a plausible value: expected {lo} to {hi}{u}"),
            ))
        }
    }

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
    fn only_regular_files_within_the_cap_are_read() {
        use std::io::ErrorKind;
        let dir = std::env::temp_dir().join(format!("rotorfault-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ok = dir.join("ok.toml");
        std::fs::write(&ok, "a = 1\n").unwrap();
        assert_eq!(read_text(&ok, FileKind::Toml).unwrap(), "a = 1\n");
        let e = read_file(&dir, FileKind::Toml).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidInput);
        assert!(e.to_string().contains("a directory"), "{e}");
        // A sparse file one byte above the cap: refused without reading it.
        let big = dir.join("big.toml");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(FileKind::Toml.cap() + 1).unwrap();
        let e = read_file(&big, FileKind::Toml).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::FileTooLarge);
        assert!(e.to_string().contains("8 MiB cap"), "{e}");
        let bad = dir.join("bad.toml");
        std::fs::write(&bad, [0xff, 0xfe]).unwrap();
        assert_eq!(
            read_text(&bad, FileKind::Toml).unwrap_err().kind(),
            ErrorKind::InvalidData
        );
        let e = read_file(&dir.join("missing"), FileKind::Toml).unwrap_err();
        assert!(is_permanent(&e));
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(show_number(1e308), "1e308");
        assert_eq!(show_number(0.42), "0.42");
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

    /// A value of the wrong type names its key, however deep: a table's, an inline table's,
    /// an array element's, an array of tables' entry's.
    #[test]
    fn serde_type_errors_name_the_key() {
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct T {
            n: i64,
            v: [f64; 2],
            i: std::collections::BTreeMap<String, f64>,
        }
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct S {
            t: T,
            row: Vec<T>,
        }
        let good = "[t]\nn = 1\nv = [1.0, 2.0]\ni = { a = 1.0 }\n[[row]]\nn = 2\nv = [0.0, 0.0]\ni = {}\n[[row]]\nn = 3\nv = [0.0, 0.0]\ni = {}\n";
        let src = TomlSource::from_text(Path::new("f.toml"), good.into());
        assert!(src.deserialize::<S>().is_ok());
        for (from, to, key, line) in [
            ("n = 1", "n = 1.5", "t.n", 2),
            ("v = [1.0, 2.0]", "v = [1.0, \"x\"]", "t.v[1]", 3),
            ("i = { a = 1.0 }", "i = { a = true }", "t.i.a", 4),
            ("n = 3", "n = \"three\"", "row[1].n", 10),
        ] {
            let text = good.replacen(from, to, 1);
            let e = TomlSource::from_text(Path::new("f.toml"), text)
                .deserialize::<S>()
                .unwrap_err();
            assert_eq!(e.line(), Some(line), "{e}");
            assert!(
                e.to_string()
                    .starts_with(&format!("f.toml:{line}: {key}: ")),
                "{e}"
            );
        }
    }
}
