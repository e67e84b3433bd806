//! C81 airfoil tables: lift, drag and pitching-moment coefficients against angle of attack and
//! Mach number, in the card-image format the rotorcraft comprehensive codes read (C81 is the
//! name of the Bell program that introduced it; CAMRAD II, RCAS, FLIGHTLAB, MBDyn and DUST
//! read it today). Reading ([`C81Table::parse`]), writing ([`C81Table::to_c81_string`]),
//! interpolation ([`C81Table::coefficients`]) and the shipped tables ([`C81Table::shipped`]).
//! Parsing and interpolation are pure; only [`C81Table::from_file`] reads a file.
//!
//! # Layout (fixed columns, as Fortran reads it)
//!
//! ```text
//! line 1             title (columns 1-30), then ML NL MD ND MM NM     A30,6I2
//! lift Mach row      7 blank columns, ML Mach numbers, 9 per line      7X,9F7.0 (continued)
//! NL lift rows       alpha (deg), then ML values of cl, 9 per line    10F7.0/(7X,9F7.0)
//! drag Mach row      as for lift, with MD values
//! ND drag rows       alpha, MD values of cd
//! moment Mach row    as for lift, with MM values
//! NM moment rows     alpha, MM values of cm (about the quarter chord)
//! ```
//!
//! ML, NL: numbers of Mach numbers and of angles of the lift table (MD, ND drag, MM, NM
//! moment), each in a 2-column integer field. Every number sits in a 7-column field. A row of
//! more than 9 Mach numbers or values continues on the next lines, each beginning with 7 blank
//! columns and holding up to 9 more. The layout is the one MBDyn documents
//! (`mbdyn/aero/c81data.txt`, read by `c81data.cc`) and the Fortran formats of the public
//! libC81 reader (cibinjoseph/C81-Interface), which also ships example tables; the Python
//! c81utils package reads the same files by splitting on blanks.
//!
//! # Variants accepted
//!
//! - Fixed 7-column fields, the layout above; a number may fill its field, so that numbers run
//!   together (`-1.0725-1.055`), and may sit anywhere in its field. Fortran's `D` exponent
//!   (`1.5D-02`) is read as `E`. A field with blanks inside (`- 1.5`, which Fortran reads as
//!   -1.5) is not.
//! - Whitespace-separated numbers: a line that does not read as fixed fields is read as
//!   numbers separated by blanks or tabs (what c81utils reads, and what writers that let a
//!   field overflow produce), line by line in the layout above; a row may also hold all its
//!   values on one line instead of 9 per line. Where the two readings of a line give the same
//!   count they give the same numbers; where they do not, the fixed reading is taken only if
//!   every place where numbers touch across a field boundary has a full field (7 non-blank
//!   columns) on one side, which is how fixed-width writers run numbers together, and not how
//!   a blank-separated number is cut by a boundary. A blank-separated line whose long numbers
//!   happen to fill whole 7-column fields could still be misread as fixed; a file written in
//!   neither layout gets an error, not a guess.
//! - A header whose counts are separated by blanks rather than in columns 31-42 (the last six
//!   numbers of the line; the title is what precedes them), which also allows counts above 99.
//! - MBDyn's free format: a first line `# FREE FORMAT`, then `title; ML NL MD ND MM NM`, then
//!   the same numbers in the same order separated by any white space, line breaks anywhere.
//!
//! Not accepted: comment lines (the format has none), blank lines inside the tables, text after
//! the moment table other than blank lines, and card sequence numbers in columns 73-80.
//!
//! # Checks
//!
//! Every error names the origin, the 1-based line, the table (lift, drag, moment) and the field,
//! and says why: a missing or short Mach row, a missing or short row, a non-numeric field, NaN
//! or infinity, a coefficient of magnitude above [`MAX_COEFFICIENT`], a negative Mach number, Mach
//! numbers or angles not strictly increasing, angles not covering -180 to 180 deg, counts of
//! zero (or one angle), counts above [`MAX_COUNT`], a file that ends inside a table, and text
//! after the last table. Nothing is allocated beyond what the text holds: a count larger than
//! the remaining lines can satisfy fails where the text runs out.
//!
//! # Precision of the writer
//!
//! [`C81Table::to_c81_string`] writes the fixed layout, every number in a 7-column field that
//! begins with a blank (so that blank-splitting readers read it too), leaving 6 characters: the
//! value with as many decimals as fit, leading zero dropped (`.00812`, `-.1234`, `1.2345`,
//! `-172.5`). The written number is within half a unit of its last decimal of the value, which
//! is at most `5e-4 * max(|x|, 0.1)` for |x| < 1e5 (absolute 5e-5 below 1 in magnitude;
//! relative 5e-4 above); larger magnitudes (never a real coefficient) are written in exponent
//! form with 2 to 3 significant digits. Reading the text back gives the numbers written, and
//! writing those again gives the same text byte for byte. Counts above 99 are written in the
//! blank-separated header, which Fortran readers of `6I2` do not accept.

use std::path::{Path, PathBuf};

/// The most Mach numbers or angles in one table.
pub const MAX_COUNT: usize = 10_000;

/// The largest coefficient magnitude accepted (a larger one is a damaged field; the bound also
/// keeps the interpolation finite).
pub const MAX_COEFFICIENT: f64 = 1e6;

/// Which of the three tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Block {
    Lift,
    Drag,
    Moment,
}

impl Block {
    pub const ALL: [Block; 3] = [Block::Lift, Block::Drag, Block::Moment];
    pub fn name(self) -> &'static str {
        match self {
            Block::Lift => "lift",
            Block::Drag => "drag",
            Block::Moment => "moment",
        }
    }
    fn coefficient(self) -> &'static str {
        match self {
            Block::Lift => "cl",
            Block::Drag => "cd",
            Block::Moment => "cm",
        }
    }
}

fn block_prefix(b: &Option<Block>) -> String {
    b.map_or(String::new(), |b| format!("{} table, ", b.name()))
}

/// An unreadable or invalid airfoil table.
#[derive(Debug, thiserror::Error)]
pub enum C81Error {
    /// The text is not a valid table: where (origin, 1-based line, table, field) and why.
    #[error("{origin}:{line}: {}{field}: {why}", block_prefix(.block))]
    Format {
        origin: String,
        line: usize,
        block: Option<Block>,
        field: String,
        why: String,
    },
    /// The file could not be read.
    #[error("{}: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl C81Error {
    /// The line of a format error.
    pub fn line(&self) -> Option<usize> {
        match self {
            C81Error::Format { line, .. } => Some(*line),
            C81Error::Io { .. } => None,
        }
    }
}

/// One coefficient against angle of attack and Mach number.
#[derive(Clone, Debug, PartialEq)]
pub struct Table2 {
    /// Mach numbers, strictly increasing, non-negative.
    pub mach: Vec<f64>,
    /// Angles of attack, deg, strictly increasing, from -180 or below to 180 or above.
    pub alpha_deg: Vec<f64>,
    /// Alpha-major: the value at `alpha_deg[i]`, `mach[j]` is `values[i * mach.len() + j]`.
    pub values: Vec<f64>,
    /// Where to start looking for an angle's interval (built by [`Table2::new`]); only a hint:
    /// [`Table2::at`] corrects it, so a table whose angles were changed after it was built
    /// still reads right.
    alpha_index: GridIndex,
    /// The same for the Mach numbers.
    mach_index: GridIndex,
}

impl Table2 {
    /// A table from its Mach numbers, angles (deg) and alpha-major values (see the fields).
    pub fn new(mach: Vec<f64>, alpha_deg: Vec<f64>, values: Vec<f64>) -> Table2 {
        let alpha_index = GridIndex::new(&alpha_deg);
        let mach_index = GridIndex::new(&mach);
        Table2 {
            mach,
            alpha_deg,
            values,
            alpha_index,
            mach_index,
        }
    }

    /// The value at an angle (deg) and Mach number, interpolated bilinearly. The angle is
    /// wrapped into [-180, 180] by whole turns (angles already in it are used as they are); the
    /// Mach number is clamped to the table's range (the end columns hold beyond it: no
    /// extrapolation). A non-finite argument gives NaN; a table that does not satisfy the checks
    /// of [`C81Table::parse`] (mismatched lengths) gives NaN rather than a panic.
    pub fn at(&self, alpha_deg: f64, mach: f64) -> f64 {
        let (na, nm) = (self.alpha_deg.len(), self.mach.len());
        if !alpha_deg.is_finite()
            || !mach.is_finite()
            || na == 0
            || nm == 0
            || self.values.len() != na * nm
        {
            return f64::NAN;
        }
        let a = wrap_deg(alpha_deg);
        let (i, t) = self.alpha_index.bracket(&self.alpha_deg, a);
        let (j, s) = self.mach_index.bracket(&self.mach, mach);
        let v = |i: usize, j: usize| self.values.get(i * nm + j).copied().unwrap_or(f64::NAN);
        let i1 = (i + 1).min(na - 1);
        let j1 = (j + 1).min(nm - 1);
        let lo = v(i, j) + s * (v(i, j1) - v(i, j));
        let hi = v(i1, j) + s * (v(i1, j1) - v(i1, j));
        lo + t * (hi - lo)
    }

    fn check_shape(&self) -> bool {
        !self.mach.is_empty()
            && !self.alpha_deg.is_empty()
            && self.values.len() == self.mach.len() * self.alpha_deg.len()
    }
}

/// Wraps an angle (deg) into [-180, 180] by whole turns; inside it, the angle as it is.
fn wrap_deg(a: f64) -> f64 {
    if (-180.0..=180.0).contains(&a) {
        a
    } else {
        (a + 180.0).rem_euclid(360.0) - 180.0
    }
}

/// The interval of the sorted `xs` holding `x`, as its lower index and the fraction through it
/// (0 at the lower node, exactly), with `x` clamped to the range.
fn bracket(xs: &[f64], x: f64) -> (usize, f64) {
    let n = xs.len();
    if n < 2 || x <= xs[0] {
        return (0, 0.0);
    }
    if x >= xs[n - 1] {
        return (n - 2, 1.0);
    }
    // xs[k] <= x < xs[k + 1], 0 <= k <= n - 2.
    let k = xs.partition_point(|&v| v <= x).saturating_sub(1).min(n - 2);
    let (a, b) = (xs[k], xs[k + 1]);
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    (k, if t.is_finite() { t } else { 0.0 })
}

/// A uniform binning of a sorted grid: `start[b]` is the last node at or below the start of
/// bin `b`, so that an interval is found by one division and a step or two instead of a binary
/// search (the table lookup was half the cost of a case with tables). The bins are no wider
/// than the grid's smallest spacing, capped at [`GridIndex::MAX_BINS`].
#[derive(Clone, Debug, Default, PartialEq)]
struct GridIndex {
    lo: f64,
    bins_per_unit: f64,
    start: Vec<u32>,
}

impl GridIndex {
    const MAX_BINS: usize = 8192;

    fn new(xs: &[f64]) -> GridIndex {
        let n = xs.len();
        let (Some(&lo), Some(&hi)) = (xs.first(), xs.last()) else {
            return GridIndex::default();
        };
        let h = xs
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let span_ok = (hi - lo).is_finite() && hi - lo > 0.0;
        if n < 3 || !span_ok || h.is_nan() || h <= 0.0 || !h.is_finite() {
            return GridIndex::default();
        }
        let bins = ((hi - lo) / h).ceil().clamp(1.0, Self::MAX_BINS as f64) as usize;
        let bins_per_unit = bins as f64 / (hi - lo);
        let mut start = Vec::with_capacity(bins);
        let mut k = 0usize;
        for b in 0..bins {
            let x = lo + b as f64 / bins_per_unit;
            while k + 2 < n && xs[k + 1] <= x {
                k += 1;
            }
            start.push(k as u32);
        }
        GridIndex {
            lo,
            bins_per_unit,
            start,
        }
    }

    /// [`bracket`]'s answer, found from the bin of `x` and corrected by walking.
    fn bracket(&self, xs: &[f64], x: f64) -> (usize, f64) {
        let n = xs.len();
        if self.start.is_empty() || n < 3 || x <= xs[0] || x >= xs[n - 1] {
            return bracket(xs, x);
        }
        let b = ((x - self.lo) * self.bins_per_unit) as usize;
        let mut k = self
            .start
            .get(b.min(self.start.len() - 1))
            .map_or(0, |&k| k as usize)
            .min(n - 2);
        while k > 0 && xs[k] > x {
            k -= 1;
        }
        while k + 2 < n && xs[k + 1] <= x {
            k += 1;
        }
        let (a, c) = (xs[k], xs[k + 1]);
        let t = ((x - a) / (c - a)).clamp(0.0, 1.0);
        (k, if t.is_finite() { t } else { 0.0 })
    }
}

/// An airfoil's C81 table: lift, drag and quarter-chord pitching moment coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct C81Table {
    /// The title (at most 30 characters in the fixed header), trailing blanks removed.
    pub title: String,
    pub lift: Table2,
    pub drag: Table2,
    pub moment: Table2,
}

/// Names of the shipped tables ([`C81Table::shipped`]).
pub const SHIPPED: [&str; 3] = ["naca0012", "sc1095", "sc1094r8"];

impl C81Table {
    /// The text of a shipped table by name (one of [`SHIPPED`]). They are representative
    /// tables built from published section parameters, not wind-tunnel tables: see
    /// `src/aero/tables/README.md`.
    pub fn shipped(name: &str) -> Option<&'static str> {
        match name {
            "naca0012" => Some(include_str!("tables/naca0012.c81")),
            "sc1095" => Some(include_str!("tables/sc1095.c81")),
            "sc1094r8" => Some(include_str!("tables/sc1094r8.c81")),
            _ => None,
        }
    }

    /// A shipped table parsed, by name.
    pub fn load_shipped(name: &str) -> Option<Result<C81Table, C81Error>> {
        Self::shipped(name).map(|t| Self::parse(t, &format!("<shipped table {name}>")))
    }

    /// Reads and parses a table file; errors name the path.
    pub fn from_file(path: &Path) -> Result<C81Table, C81Error> {
        let bytes = crate::input::read_file(path, crate::input::FileKind::AirfoilTable).map_err(
            |source| C81Error::Io {
                path: path.to_path_buf(),
                source,
            },
        )?;
        // The format is ASCII; a stray byte of another encoding (in a title) is not fatal.
        let text = String::from_utf8_lossy(&bytes);
        Self::parse(&text, &path.display().to_string())
    }

    /// (cl, cd, cm) at an angle of attack (rad) and Mach number: each table interpolated
    /// bilinearly by [`Table2::at`] (angle wrapped into [-180, 180] deg, Mach clamped to each
    /// table's range).
    pub fn coefficients(&self, alpha_rad: f64, mach: f64) -> (f64, f64, f64) {
        let a = alpha_rad.to_degrees();
        (
            self.lift.at(a, mach),
            self.drag.at(a, mach),
            self.moment.at(a, mach),
        )
    }

    /// cl alone, as [`C81Table::coefficients`] gives it.
    pub fn lift_at(&self, alpha_rad: f64, mach: f64) -> f64 {
        self.lift.at(alpha_rad.to_degrees(), mach)
    }

    /// (cd, cm) alone, as [`C81Table::coefficients`] gives them.
    pub fn drag_moment_at(&self, alpha_rad: f64, mach: f64) -> (f64, f64) {
        let a = alpha_rad.to_degrees();
        (self.drag.at(a, mach), self.moment.at(a, mach))
    }

    /// Parses a table from its text (any of the variants of the module documentation);
    /// `origin` names it in errors (a path, or `<shipped table ...>`).
    pub fn parse(text: &str, origin: &str) -> Result<C81Table, C81Error> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut p = Parser {
            origin,
            lines: text.lines().collect(),
            pos: 0,
        };
        let first = p.lines.first().copied().unwrap_or("");
        if first
            .trim_start()
            .to_ascii_uppercase()
            .starts_with("# FREE FORMAT")
        {
            return p.free_format();
        }
        let (title, counts) = p.header()?;
        p.pos = 1;
        let mut tables = Vec::with_capacity(3);
        for (k, b) in Block::ALL.into_iter().enumerate() {
            tables.push(p.block(b, counts[2 * k], counts[2 * k + 1])?);
        }
        p.trailing()?;
        let mut it = tables.into_iter();
        match (it.next(), it.next(), it.next()) {
            (Some(lift), Some(drag), Some(moment)) => Ok(C81Table {
                title,
                lift,
                drag,
                moment,
            }),
            _ => Err(p.err(1, None, "tables", "three tables expected")),
        }
    }

    /// The fixed-column text of the table (see the module documentation for its precision).
    /// Titles are cut to 30 characters, with non-ASCII and control characters replaced by `?`
    /// and blanks. What the writer is given it writes: a NaN is written as such (and refused by
    /// [`C81Table::parse`]).
    pub fn to_c81_string(&self) -> String {
        let title: String = self
            .title
            .chars()
            .map(|c| {
                if c.is_ascii_control() {
                    ' '
                } else if c.is_ascii() {
                    c
                } else {
                    '?'
                }
            })
            .take(30)
            .collect();
        let counts = [
            self.lift.mach.len(),
            self.lift.alpha_deg.len(),
            self.drag.mach.len(),
            self.drag.alpha_deg.len(),
            self.moment.mach.len(),
            self.moment.alpha_deg.len(),
        ];
        let mut out = format!("{title:<30}");
        if counts.iter().all(|&c| c <= 99) {
            for c in counts {
                out.push_str(&format!("{c:>2}"));
            }
        } else {
            for c in counts {
                out.push_str(&format!(" {c}"));
            }
        }
        out.push('\n');
        for t in [&self.lift, &self.drag, &self.moment] {
            let nm = t.mach.len();
            write_row(&mut out, None, &t.mach);
            for (i, &a) in t.alpha_deg.iter().enumerate() {
                let row = t.values.get(i * nm..(i + 1) * nm).unwrap_or(&[]);
                write_row(&mut out, Some(a), row);
            }
        }
        out
    }
}

/// One row: the lead field (an angle, or 7 blanks) and the values, 9 per line.
fn write_row(out: &mut String, lead: Option<f64>, values: &[f64]) {
    let mut line = match lead {
        Some(a) => format!("{:>7}", field(a)),
        None => " ".repeat(7),
    };
    for (k, &v) in values.iter().enumerate() {
        if k > 0 && k % 9 == 0 {
            out.push_str(&line);
            out.push('\n');
            line = " ".repeat(7);
        }
        line.push_str(&format!("{:>7}", field(v)));
    }
    out.push_str(&line);
    out.push('\n');
}

/// A number in at most 6 characters, as precisely as they allow (module documentation).
pub fn field(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let mut best: Option<(f64, String)> = None;
    for d in (0..=5).rev() {
        let mut s = compact(&format!("{x:.d$}"));
        if s.len() == 7 && s.ends_with('.') {
            // A whole number read as such (Fortran's F7.0 reads "-12345" as -12345.0).
            s.pop();
        }
        if s.len() <= 6 {
            let e = s.parse::<f64>().map_or(f64::INFINITY, |y| (y - x).abs());
            if best.as_ref().is_none_or(|b| e < b.0) {
                best = Some((e, s));
            }
        }
    }
    if let Some((_, s)) = best {
        return s;
    }
    // Beyond +-99999: exponent form with as many mantissa digits as fit.
    for p in (0..=3).rev() {
        let s = format!("{x:.p$e}").replace('e', "E");
        if s.len() <= 6 {
            return s;
        }
    }
    format!("{x:.0e}").replace('e', "E")
}

/// `0.25` -> `.25`, `-0.25` -> `-.25`, `1.5000` -> `1.5`, `-180.0` -> `-180.`, `0.000` -> `0.`.
fn compact(s: &str) -> String {
    let (sign, body) = match s.strip_prefix('-') {
        Some(b) => ("-", b),
        None => ("", s),
    };
    let (int, frac) = match body.split_once('.') {
        Some((i, f)) => (i, f.trim_end_matches('0')),
        None => (body, ""),
    };
    if frac.is_empty() {
        format!("{sign}{int}.")
    } else if int == "0" {
        format!("{sign}.{frac}")
    } else {
        format!("{sign}{int}.{frac}")
    }
}

/// A number of a field: Fortran's `D` exponent read as `E`; anything that is not one number
/// is `None`.
fn number(s: &str) -> Option<f64> {
    let t = s.trim();
    if t.is_empty() || t.chars().any(char::is_whitespace) {
        return None;
    }
    let t = t.replace(['D', 'd'], "E");
    t.parse::<f64>().ok()
}

/// The first and last columns (1-based) of a fixed field.
type Columns = (usize, usize);

/// A number with its line and, when read in fixed fields, its columns.
type Located = (f64, usize, Option<Columns>);

/// What the first field of a line is.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Lead {
    /// Seven blank columns (a Mach row, or a continuation line).
    Blank,
    /// The angle of attack.
    Alpha,
}

/// Where a value sits, for messages.
#[derive(Clone, Copy)]
enum Slot {
    Mach(usize),
    Alpha(usize),
    Value(usize, usize),
}

struct Parser<'a> {
    origin: &'a str,
    lines: Vec<&'a str>,
    /// The next line to read (0-based).
    pos: usize,
}

/// One line's numbers, and their columns (1-based, inclusive) when read in fixed fields.
struct Read {
    values: Vec<f64>,
    columns: Option<Vec<(usize, usize)>>,
}

impl<'a> Parser<'a> {
    fn err(&self, line: usize, block: Option<Block>, field: &str, why: &str) -> C81Error {
        C81Error::Format {
            origin: self.origin.to_string(),
            line,
            block,
            field: field.to_string(),
            why: why.to_string(),
        }
    }

    /// The title and the six counts of line 1.
    fn header(&self) -> Result<(String, [usize; 6]), C81Error> {
        let Some(line) = self.lines.first() else {
            return Err(self.err(1, None, "header", "empty file"));
        };
        let cs: Vec<char> = line.chars().collect();
        let fixed = || -> Option<[usize; 6]> {
            if cs.len() < 42 || cs[42..].iter().any(|c| !c.is_whitespace()) {
                return None;
            }
            let mut n = [0usize; 6];
            for (k, v) in n.iter_mut().enumerate() {
                let f: String = cs[30 + 2 * k..32 + 2 * k].iter().collect();
                let t = f.trim();
                if t.is_empty() || !t.bytes().all(|b| b.is_ascii_digit()) {
                    return None;
                }
                *v = t.parse().ok()?;
            }
            Some(n)
        };
        let (title, counts) = if let Some(n) = fixed() {
            (cs[..30].iter().collect::<String>(), n)
        } else {
            // Blank-separated counts: the last six tokens of the line.
            let toks: Vec<&str> = line.split_whitespace().collect();
            let tail = toks.len().checked_sub(6).map(|k| &toks[k..]);
            let parsed: Option<Vec<usize>> = tail.and_then(|t| {
                t.iter()
                    .map(|s| {
                        if s.bytes().all(|b| b.is_ascii_digit()) {
                            s.parse::<usize>().ok().or(Some(usize::MAX))
                        } else {
                            None
                        }
                    })
                    .collect()
            });
            let Some(v) = parsed else {
                return Err(self.err(
                    1,
                    None,
                    "header",
                    "expected a title (columns 1-30) and six counts ML NL MD ND MM NM (2 \
                     columns each, 31-42, or separated by blanks)",
                ));
            };
            let mut n = [0usize; 6];
            n.copy_from_slice(&v);
            // The title: the line up to the start of the first of those six tokens.
            let mut rest = *line;
            for _ in 0..(toks.len() - 6) {
                rest = rest.trim_start();
                let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
                rest = &rest[end..];
            }
            let title_len = line.len() - rest.len();
            (line[..title_len].to_string(), n)
        };
        const NAMES: [&str; 6] = ["ML", "NL", "MD", "ND", "MM", "NM"];
        for (k, &c) in counts.iter().enumerate() {
            let what = if k % 2 == 0 { "Mach numbers" } else { "angles" };
            let b = Some(Block::ALL[k / 2]);
            let field = format!("count {} (number of {what})", NAMES[k]);
            if c == 0 {
                return Err(self.err(1, b, &field, "zero"));
            }
            if k % 2 == 1 && c < 2 {
                return Err(self.err(
                    1,
                    b,
                    &field,
                    "1: at least two angles are needed to cover -180 to 180 deg",
                ));
            }
            if c > MAX_COUNT {
                return Err(self.err(
                    1,
                    b,
                    &field,
                    &format!("{}: more than {MAX_COUNT}", show_count(c)),
                ));
            }
        }
        Ok((title.trim_end().to_string(), counts))
    }

    /// The next line (1-based number and text), or an error saying what was expected where
    /// the file ends or a blank line stands.
    fn next_line(&mut self, b: Block, what: &str) -> Result<(usize, &'a str), C81Error> {
        let n = self.pos + 1;
        match self.lines.get(self.pos) {
            None => Err(self.err(
                self.lines.len().max(1),
                Some(b),
                what,
                "missing: the file ends here (truncated, or the counts in the header are \
                 larger than the table)",
            )),
            Some(l) if l.trim().is_empty() => Err(self.err(
                n,
                Some(b),
                what,
                "blank line where it was expected (blank lines are not allowed inside a table)",
            )),
            Some(l) => {
                self.pos += 1;
                Ok((n, l))
            }
        }
    }

    /// A Mach row or a data row: `count` values after the lead field, 9 per line (or all on
    /// the first line when blank-separated). Returns the lead angle (for data rows), the
    /// values with their lines and columns, and the line the row starts on.
    fn row(
        &mut self,
        b: Block,
        lead: Lead,
        count: usize,
        what: &str,
    ) -> Result<(usize, Option<f64>, Vec<Located>), C81Error> {
        let mut vals = Vec::with_capacity(count.min(9));
        let (first_line, text) = self.next_line(b, what)?;
        let on_first = count.min(9);
        let r = self.read_line(b, text, first_line, lead, on_first, count, what)?;
        let mut it = r.values.into_iter();
        let mut cols = r.columns.map(Vec::into_iter);
        let mut alpha = None;
        if lead == Lead::Alpha {
            alpha = it.next();
            if let Some(c) = cols.as_mut() {
                c.next();
            }
        }
        for v in it {
            let c = cols.as_mut().and_then(Iterator::next);
            vals.push((v, first_line, c));
        }
        while vals.len() < count {
            let n = (count - vals.len()).min(9);
            let (ln, text) = self.next_line(
                b,
                &format!(
                    "{what}, continuation line (values {} to {} of {count})",
                    vals.len() + 1,
                    vals.len() + n
                ),
            )?;
            let r = self.read_line(b, text, ln, Lead::Blank, n, n, what)?;
            let mut cols = r.columns.map(Vec::into_iter);
            for v in r.values {
                let c = cols.as_mut().and_then(Iterator::next);
                vals.push((v, ln, c));
            }
        }
        Ok((first_line, alpha, vals))
    }

    /// The numbers of one line: `n` values after the lead (or `all` when blank-separated and
    /// the row is on one line). Fixed fields first, then blank-separated.
    #[allow(clippy::too_many_arguments)]
    fn read_line(
        &self,
        b: Block,
        text: &str,
        ln: usize,
        lead: Lead,
        n: usize,
        all: usize,
        what: &str,
    ) -> Result<Read, C81Error> {
        let lead_n = usize::from(lead == Lead::Alpha);
        let fixed = fixed_fields(text, lead, n);
        let toks: Vec<&str> = text.split_whitespace().collect();
        if let Ok((values, columns)) = &fixed {
            // A fixed reading agrees with the blank-separated one when the counts agree; when
            // they do not, only numbers that fill their field may run into the next one.
            if toks.len() == values.len() || runs_only_beside_full_fields(text, columns) {
                return Ok(Read {
                    values: values.clone(),
                    columns: Some(columns.clone()),
                });
            }
        }
        if toks.len() == lead_n + n || (toks.len() == lead_n + all && all != n) {
            let mut values = Vec::with_capacity(toks.len());
            for (k, t) in toks.iter().enumerate() {
                match number(t) {
                    Some(v) => values.push(v),
                    None => {
                        return Err(self.err(
                            ln,
                            Some(b),
                            &format!("{what}, number {} of the line", k + 1),
                            &format!("{t:?} is not a number"),
                        ));
                    }
                }
            }
            return Ok(Read {
                values,
                columns: None,
            });
        }
        let expect = match lead {
            Lead::Blank => format!("7 blank columns and {n} numbers in 7-column fields"),
            Lead::Alpha => format!("an angle and {n} numbers in 7-column fields"),
        };
        let why = match fixed {
            Err(e) => e,
            Ok(_) => "a number crosses a field boundary".to_string(),
        };
        Err(self.err(
            ln,
            Some(b),
            what,
            &format!(
                "expected {expect} ({why}), or {} numbers separated by blanks (found {})",
                lead_n + n,
                toks.len()
            ),
        ))
    }

    /// Appends the angle `a` of row `i` (of `na`, on line `ln`) to `alpha`, which must
    /// increase strictly.
    fn push_angle(
        &self,
        b: Block,
        alpha: &mut Vec<f64>,
        a: f64,
        ln: usize,
        i: usize,
        na: usize,
    ) -> Result<(), C81Error> {
        if let Some(&prev) = alpha.last()
            && a <= prev
        {
            return Err(self.err(
                ln,
                Some(b),
                &format!("angle of row {} of {na}", i + 1),
                &format!("{a} deg after {prev} deg: angles must increase strictly"),
            ));
        }
        alpha.push(a);
        Ok(())
    }

    /// One of the three tables.
    fn block(&mut self, b: Block, nm: usize, na: usize) -> Result<Table2, C81Error> {
        let (_, _, mach) = self.row(b, Lead::Blank, nm, "Mach row")?;
        let mut mach_v = Vec::with_capacity(mach.len());
        for (j, (v, ln, c)) in mach.iter().enumerate() {
            mach_v.push(self.check_value(b, *v, *ln, *c, Slot::Mach(j))?);
        }
        for j in 1..mach_v.len() {
            if mach_v[j] <= mach_v[j - 1] {
                return Err(self.err(
                    mach[j].1,
                    Some(b),
                    &format!("Mach number {} of {nm}", j + 1),
                    &format!(
                        "{} after {}: Mach numbers must increase strictly (is this line the Mach \
                         row?)",
                        mach_v[j],
                        mach_v[j - 1]
                    ),
                ));
            }
        }
        // Capacity bounded by what the remaining lines can hold.
        let per_row = nm.div_ceil(9).max(1);
        let room = self.lines.len().saturating_sub(self.pos) / per_row + 1;
        let mut alpha = Vec::with_capacity(na.min(room));
        let mut values = Vec::with_capacity(na.min(room).saturating_mul(nm));
        let mut row_lines = Vec::with_capacity(na.min(room));
        for i in 0..na {
            let what = format!("row {} of {na}", i + 1);
            let (ln, a, vals) = self.row(b, Lead::Alpha, nm, &what)?;
            let a = a.unwrap_or(f64::NAN);
            let a = self.check_value(b, a, ln, None, Slot::Alpha(i))?;
            for (j, (v, vln, c)) in vals.iter().enumerate() {
                values.push(self.check_value(b, *v, *vln, *c, Slot::Value(i, j))?);
            }
            self.push_angle(b, &mut alpha, a, ln, i, na)?;
            row_lines.push(ln);
        }
        self.cover(b, &alpha, &row_lines)?;
        Ok(Table2::new(mach_v, alpha, values))
    }

    /// The angles reach -180 and 180 deg.
    fn cover(&self, b: Block, alpha: &[f64], lines: &[usize]) -> Result<(), C81Error> {
        let (Some(&lo), Some(&hi)) = (alpha.first(), alpha.last()) else {
            return Ok(());
        };
        let n = alpha.len();
        if lo > -180.0 {
            return Err(self.err(
                lines.first().copied().unwrap_or(1),
                Some(b),
                &format!("angle of row 1 of {n}"),
                &format!(
                    "the angles run from {lo} to {hi} deg: a C81 table must cover -180 to 180 deg \
                     (the first angle -180 or below)"
                ),
            ));
        }
        if hi < 180.0 {
            return Err(self.err(
                lines.last().copied().unwrap_or(1),
                Some(b),
                &format!("angle of row {n} of {n}"),
                &format!(
                    "the angles run from {lo} to {hi} deg: a C81 table must cover -180 to 180 deg \
                     (the last angle 180 or above)"
                ),
            ));
        }
        Ok(())
    }

    /// A number's range checks, with its place for the message.
    fn check_value(
        &self,
        b: Block,
        v: f64,
        ln: usize,
        cols: Option<(usize, usize)>,
        slot: Slot,
    ) -> Result<f64, C81Error> {
        let mut field = match slot {
            Slot::Mach(j) => format!("Mach number {}", j + 1),
            Slot::Alpha(i) => format!("angle of row {}", i + 1),
            Slot::Value(i, j) => format!(
                "{} of row {}, Mach column {}",
                b.coefficient(),
                i + 1,
                j + 1
            ),
        };
        if let Some((c0, c1)) = cols {
            field.push_str(&format!(" (columns {c0}-{c1})"));
        }
        let why = if v.is_nan() {
            Some("NaN is not a value".to_string())
        } else if v.is_infinite() {
            Some("infinite (or beyond the range of a number)".to_string())
        } else {
            match slot {
                Slot::Mach(_) if v < 0.0 => Some(format!("{v}: a Mach number is not negative")),
                Slot::Value(..) if v.abs() > MAX_COEFFICIENT => Some(format!(
                    "{}: above {MAX_COEFFICIENT:e} in magnitude (a damaged field?)",
                    crate::input::show_number(v)
                )),
                _ => None,
            }
        };
        match why {
            Some(w) => Err(self.err(ln, Some(b), &field, &w)),
            None => Ok(v),
        }
    }

    /// Only blank lines may follow the moment table.
    fn trailing(&self) -> Result<(), C81Error> {
        for (k, l) in self.lines.iter().enumerate().skip(self.pos) {
            if !l.trim().is_empty() {
                return Err(self.err(
                    k + 1,
                    None,
                    "after the moment table",
                    "text after the last table (the counts in the header may be smaller than \
                     the tables)",
                ));
            }
        }
        Ok(())
    }

    /// MBDyn's free format: `# FREE FORMAT`, `title; ML NL MD ND MM NM`, then the numbers in
    /// order, separated by any white space.
    fn free_format(&mut self) -> Result<C81Table, C81Error> {
        let Some(head) = self.lines.get(1).copied() else {
            return Err(self.err(
                1,
                None,
                "header",
                "free format: the line `title; ML NL MD ND MM NM` is missing",
            ));
        };
        let Some((title, counts)) = head.split_once(';') else {
            return Err(self.err(
                2,
                None,
                "header",
                "free format: expected `title; ML NL MD ND MM NM` (no `;`)",
            ));
        };
        let toks: Vec<&str> = counts.split_whitespace().collect();
        let parsed: Option<Vec<usize>> = toks
            .iter()
            .map(|s| {
                if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) {
                    Some(s.parse::<usize>().unwrap_or(usize::MAX))
                } else {
                    None
                }
            })
            .collect();
        let counts = match parsed {
            Some(v) if v.len() == 6 => v,
            _ => {
                return Err(self.err(
                    2,
                    None,
                    "header",
                    "free format: expected six counts ML NL MD ND MM NM after the `;`",
                ));
            }
        };
        // Reuse the header checks on a synthesized fixed-layout count line.
        let mut n = [0usize; 6];
        n.copy_from_slice(&counts);
        for (k, &c) in n.iter().enumerate() {
            let b = Some(Block::ALL[k / 2]);
            if c == 0 || (k % 2 == 1 && c < 2) || c > MAX_COUNT {
                return Err(self.err(
                    2,
                    b,
                    &format!("count {}", ["ML", "NL", "MD", "ND", "MM", "NM"][k]),
                    &format!(
                        "{}: must be from 1 (2 for angles) to {MAX_COUNT}",
                        show_count(c)
                    ),
                ));
            }
        }
        let tokens: Vec<(usize, &str)> = self
            .lines
            .iter()
            .enumerate()
            .skip(2)
            .flat_map(|(k, l)| l.split_whitespace().map(move |t| (k + 1, t)))
            .collect();
        let mut pos = 0usize;
        let last_line = self.lines.len().max(1);
        let mut take = |b: Block, what: &str| -> Result<(usize, f64), C81Error> {
            let Some(&(ln, t)) = tokens.get(pos) else {
                return Err(C81Error::Format {
                    origin: self.origin.to_string(),
                    line: last_line,
                    block: Some(b),
                    field: what.to_string(),
                    why: "missing: the file ends here (truncated, or the counts are larger \
                          than the table)"
                        .to_string(),
                });
            };
            pos += 1;
            number(t).map(|v| (ln, v)).ok_or_else(|| C81Error::Format {
                origin: self.origin.to_string(),
                line: ln,
                block: Some(b),
                field: what.to_string(),
                why: format!("{t:?} is not a number"),
            })
        };
        let mut tables = Vec::with_capacity(3);
        for (k, b) in Block::ALL.into_iter().enumerate() {
            let (nm, na) = (n[2 * k], n[2 * k + 1]);
            let room = tokens.len() + 1;
            let mut mach = Vec::with_capacity(nm.min(room));
            let mut mach_lines = Vec::with_capacity(nm.min(room));
            for j in 0..nm {
                let (ln, v) = take(b, &format!("Mach number {} of {nm}", j + 1))?;
                mach.push(self.check_value(b, v, ln, None, Slot::Mach(j))?);
                mach_lines.push(ln);
            }
            for j in 1..mach.len() {
                if mach[j] <= mach[j - 1] {
                    return Err(self.err(
                        mach_lines[j],
                        Some(b),
                        &format!("Mach number {} of {nm}", j + 1),
                        &format!(
                            "{} after {}: Mach numbers must increase strictly",
                            mach[j],
                            mach[j - 1]
                        ),
                    ));
                }
            }
            let mut alpha: Vec<f64> = Vec::with_capacity(na.min(room));
            let mut lines = Vec::with_capacity(na.min(room));
            let mut values = Vec::with_capacity(na.min(room).saturating_mul(nm).min(room));
            for i in 0..na {
                let (ln, a) = take(b, &format!("angle of row {} of {na}", i + 1))?;
                let a = self.check_value(b, a, ln, None, Slot::Alpha(i))?;
                self.push_angle(b, &mut alpha, a, ln, i, na)?;
                lines.push(ln);
                for j in 0..nm {
                    let what = format!(
                        "{} of row {}, Mach column {}",
                        b.coefficient(),
                        i + 1,
                        j + 1
                    );
                    let (ln, v) = take(b, &what)?;
                    values.push(self.check_value(b, v, ln, None, Slot::Value(i, j))?);
                }
            }
            self.cover(b, &alpha, &lines)?;
            tables.push(Table2::new(mach, alpha, values));
        }
        if let Some(&(ln, _)) = tokens.get(pos) {
            return Err(self.err(
                ln,
                None,
                "after the moment table",
                "text after the last table (the counts may be smaller than the tables)",
            ));
        }
        let mut it = tables.into_iter();
        match (it.next(), it.next(), it.next()) {
            (Some(lift), Some(drag), Some(moment)) => {
                let t = C81Table {
                    title: title.trim().to_string(),
                    lift,
                    drag,
                    moment,
                };
                debug_assert!(
                    [&t.lift, &t.drag, &t.moment]
                        .iter()
                        .all(|x| x.check_shape())
                );
                Ok(t)
            }
            _ => Err(self.err(1, None, "tables", "three tables expected")),
        }
    }
}

fn show_count(c: usize) -> String {
    if c == usize::MAX {
        "a count too large to hold".to_string()
    } else {
        c.to_string()
    }
}

/// The fixed-field reading of a line: the lead (an angle, or 7 blank columns) and `n` numbers
/// in 7-column fields, nothing after them; with each number's columns (1-based). An error says
/// what does not fit.
fn fixed_fields(text: &str, lead: Lead, n: usize) -> Result<(Vec<f64>, Vec<Columns>), String> {
    if text.contains('\t') {
        return Err("a tab in the line".to_string());
    }
    let cs: Vec<char> = text.chars().collect();
    let slice = |k: usize| -> String {
        let a = (7 * k).min(cs.len());
        let b = (7 * k + 7).min(cs.len());
        cs[a..b].iter().collect()
    };
    let mut values = Vec::with_capacity(n + 1);
    let mut cols = Vec::with_capacity(n + 1);
    let first_value = match lead {
        Lead::Blank => {
            if !slice(0).trim().is_empty() {
                return Err("columns 1-7 are not blank".to_string());
            }
            1
        }
        Lead::Alpha => 0,
    };
    for k in first_value..=n {
        let s = slice(k);
        let (c0, c1) = (7 * k + 1, 7 * k + 7);
        if s.trim().is_empty() {
            return Err(format!("columns {c0}-{c1} are blank"));
        }
        match number(&s) {
            Some(v) => {
                values.push(v);
                cols.push((c0, c1));
            }
            None => {
                return Err(format!(
                    "columns {c0}-{c1} hold {:?}, not a number",
                    s.trim()
                ));
            }
        }
    }
    let rest_from = (7 * (n + 1)).min(cs.len());
    if cs[rest_from..].iter().any(|c| !c.is_whitespace()) {
        return Err(format!(
            "text after column {}, where the line should end",
            7 * (n + 1)
        ));
    }
    Ok((values, cols))
}

/// Whether every place where numbers run together (a non-blank on both sides of a field
/// boundary) has a field filled from its first column to its last on one side: how fixed-width
/// writers run numbers together (`-1.0725-1.055`, `    0.-.01400`), and not how a
/// blank-separated number is cut by a boundary (`0.1234|5678`).
fn runs_only_beside_full_fields(text: &str, cols: &[(usize, usize)]) -> bool {
    let cs: Vec<char> = text.chars().collect();
    let full = |(c0, c1): (usize, usize)| {
        cs.get(c0 - 1..c1)
            .is_some_and(|f| f.iter().all(|c| !c.is_whitespace()))
    };
    cols.windows(2).all(|w| {
        let a1 = w[0].1;
        let left_end = cs.get(a1 - 1).is_some_and(|c| !c.is_whitespace());
        let right_start = cs.get(a1).is_some_and(|c| !c.is_whitespace());
        !(left_end && right_start) || full(w[0]) || full(w[1])
    })
}

#[cfg(test)]
mod tests;
