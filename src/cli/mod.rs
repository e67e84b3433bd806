//! The command line: the only layer that reads arguments, prints and chooses exit codes.
//!
//! Exit codes (documented in `--help` and the README):
//! - 0: success;
//! - 1: the command ran but some cases failed (campaign runs);
//! - 2: usage or configuration error: a bad flag, rotor file, fault or campaign, an output
//!   directory in use or that cannot be written (permission, read-only file system, a
//!   directory where a file belongs, another file system): do not retry;
//! - 3: I/O error while writing results (retry may help).
//!
//! Every error and warning goes through [`clean_message`]: control characters (ANSI escapes
//! in a fault name, say) are escaped and very long values cut.

mod campaign;
mod case;
mod convert;
mod diagnose;
mod featuremap;
mod hhc;
mod modes;
mod report;
mod shell;

use std::ffi::OsString;
use std::io::Write;
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use crate::fault::{Fault, FaultKind};

const AFTER_HELP: &str = "\
Exit codes: 0 success; 1 some cases failed; 2 usage or configuration error, output directory in
use or not writable (do not retry); 3 I/O error writing results (retry may help).

Conventions: rotation counter-clockwise from above; psi = 0 with blade 1 over the tail; hub
frame x aft, y starboard, z up; harmonics X = X0 + sum(Xnc cos n psi + Xns sin n psi), phase =
atan2(Xns, Xnc).";

/// `--version`: the crate version, the git commit the build saw (when it saw one) and the build
/// date, e.g. "0.1.0 (commit 0a225240e660, built 2026-12-15)".
static VERSION: std::sync::LazyLock<String> = std::sync::LazyLock::new(|| {
    let (crate_version, commit) = crate::dataset::code_version();
    let date = option_env!("ROTORFAULT_BUILD_EPOCH")
        .and_then(|s| s.parse::<u64>().ok())
        .map_or_else(
            || "on an unknown date".to_string(),
            |secs| crate::dataset::lock::utc(secs)[..10].to_string(),
        );
    match commit {
        Some(c) => format!(
            "{crate_version} (commit {}, built {date})",
            &c[..c.len().min(12)]
        ),
        None => format!("{crate_version} (built {date})"),
    }
});

/// rotorfault: seeded-fault rotor dynamics and fault diagnosis for helicopter HUMS.
#[derive(Debug, Parser)]
#[command(name = "rotorfault", version = VERSION.as_str(), about, long_about = None, after_help = AFTER_HELP)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Rotating natural frequencies of the blades, with and without faults, and a fan plot.
    Modes(modes::ModesArgs),
    /// One trimmed case: response and hub loads of the damaged rotor beside the baseline.
    Case(case::CaseArgs),
    /// Count a campaign's cases per fault and shard, with its hash and a run-time estimate.
    Plan(campaign::PlanArgs),
    /// Run a campaign (or one shard of it) into a Parquet dataset.
    Run(campaign::RunArgs),
    /// Check a run directory's shards and write manifest.json and _SUCCESS.
    Finalize(campaign::FinalizeArgs),
    /// Feature maps (seed 000 Tables 6-9) of a dataset, optionally beside the seed's.
    Featuremap(featuremap::FeaturemapArgs),
    /// One self-contained HTML page of a dataset: provenance, feature maps and the seeds' figures.
    Report(report::ReportArgs),
    /// Diagnose a measured record (seat vibration and track) against a signature database.
    Diagnose(diagnose::DiagnoseArgs),
    /// Score the classifier on records built from a hold-out campaign.
    Evaluate(diagnose::EvaluateArgs),
    /// Convert a raw record between CSV, Parquet and UFF58 (ASCII or binary 58b).
    Convert(convert::ConvertArgs),
    /// Higher-harmonic control: the flap inputs that minimise the Nb/rev hub loads.
    Hhc(hhc::HhcArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions(shell::CompletionsArgs),
    /// Print the man page, or write every page (one per subcommand) into a directory.
    Man(shell::ManArgs),
}

/// How a command failed, which decides the exit code.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: a flag, a file, a fault (exit 2).
    Config(anyhow::Error),
    /// Writing results failed (exit 3).
    Io(anyhow::Error),
    /// The computation failed (a case that did not converge, exit 1).
    Failed(anyhow::Error),
    /// The command ran and has output, but some cases failed (exit 1).
    SomeFailed {
        output: String,
        error: anyhow::Error,
    },
}

impl CliError {
    pub fn config(e: impl Into<anyhow::Error>) -> Self {
        CliError::Config(e.into())
    }
    /// A dataset error: exit 3 when a retry may help, 2 when it cannot (see [`retry_may_help`]).
    pub fn dataset(e: crate::dataset::io::DatasetError) -> Self {
        match &e {
            crate::dataset::io::DatasetError::Io { error, .. } if !retry_may_help(error) => {
                CliError::Config(e.into())
            }
            _ => CliError::Io(e.into()),
        }
    }
    pub fn io(e: impl Into<anyhow::Error>) -> Self {
        CliError::Io(e.into())
    }
    fn code(&self) -> u8 {
        match self {
            CliError::Config(_) => 2,
            CliError::Io(_) => 3,
            CliError::Failed(_) | CliError::SomeFailed { .. } => 1,
        }
    }
    fn error(&self) -> &anyhow::Error {
        match self {
            CliError::Config(e) | CliError::Io(e) | CliError::Failed(e) => e,
            CliError::SomeFailed { error, .. } => error,
        }
    }
}

/// Entry point of the binary.
pub fn main() -> ExitCode {
    run(std::env::args_os())
}

/// Parses `args` (program name first) and runs the command.
pub fn run<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let matches = match Cli::command().try_get_matches_from(args) {
        Ok(m) => m,
        Err(e) => {
            // --help and --version print and succeed; usage errors exit 2.
            let _ = e.print();
            return ExitCode::from(e.exit_code().clamp(0, 255) as u8);
        }
    };
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(2);
        }
    };
    let sub = matches.subcommand().map(|(_, m)| m);
    let sub = sub.ok_or_else(|| CliError::config(anyhow::anyhow!("missing subcommand arguments")));
    let result = sub.and_then(|m| match &cli.command {
        Command::Modes(a) => modes::run(a, m),
        Command::Case(a) => case::run(a, m),
        Command::Plan(a) => campaign::plan(a),
        Command::Run(a) => campaign::run(a),
        Command::Finalize(a) => campaign::finalize_cmd(a),
        Command::Featuremap(a) => featuremap::run(a),
        Command::Report(a) => report::run(a),
        Command::Diagnose(a) => diagnose::run(a),
        Command::Evaluate(a) => diagnose::evaluate(a),
        Command::Convert(a) => convert::run(a),
        Command::Hhc(a) => hhc::run(a, m),
        Command::Completions(a) => shell::completions(a),
        Command::Man(a) => shell::man(a),
    });
    match result {
        Ok(out) => match write_stdout(&out) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => report(&CliError::io(e)),
        },
        Err(CliError::SomeFailed { output, error }) => match write_stdout(&output) {
            Ok(()) => report(&CliError::Failed(error)),
            Err(e) => report(&CliError::io(e)),
        },
        Err(e) => report(&e),
    }
}

/// Whether an I/O error may go away by itself (exit 3) rather than need a change first
/// (exit 2): permissions, a read-only file system, a directory where a file belongs (or the
/// reverse), another file system, a symlink loop do not.
pub fn retry_may_help(e: &std::io::Error) -> bool {
    use std::io::ErrorKind as K;
    #[cfg(unix)]
    if e.raw_os_error() == Some(libc::ELOOP) {
        return false;
    }
    !matches!(
        e.kind(),
        K::PermissionDenied
            | K::ReadOnlyFilesystem
            | K::IsADirectory
            | K::NotADirectory
            | K::CrossesDevices
            | K::AlreadyExists
            | K::InvalidInput
            | K::InvalidFilename
            | K::Unsupported
            | K::TooManyLinks
    )
}

fn report(e: &CliError) -> ExitCode {
    let mut msg = format!("error: {}", e.error());
    for cause in e.error().chain().skip(1) {
        msg.push_str(&format!("\n  caused by: {cause}"));
    }
    let _ = writeln!(std::io::stderr(), "{}", clean_message(&msg));
    ExitCode::from(e.code())
}

/// Longest line of a message, in characters, and most lines.
const MAX_LINE: usize = 800;
const MAX_LINES: usize = 200;

/// A message fit for a terminal: control characters (but newlines and tabs) and bidirectional
/// overrides escaped as `\u{..}`, lines over `MAX_LINE` characters cut in the middle, and
/// at most `MAX_LINES` lines.
pub fn clean_message(s: &str) -> String {
    let lines: Vec<&str> = s.split('\n').collect();
    let mut out = String::with_capacity(s.len().min(MAX_LINE * 4));
    for (i, line) in lines.iter().enumerate() {
        if i == MAX_LINES {
            out.push_str(&format!("\n... and {} more lines", lines.len() - i));
            break;
        }
        if i > 0 {
            out.push('\n');
        }
        let chars: Vec<char> = line.chars().collect();
        let mut push = |c: char| {
            if (c.is_control() && c != '\t')
                || matches!(c, '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
            {
                out.push_str(&format!("\\u{{{:x}}}", c as u32));
            } else {
                out.push(c);
            }
        };
        if chars.len() > MAX_LINE {
            let (head, tail) = (MAX_LINE * 3 / 4, MAX_LINE / 4);
            chars[..head].iter().for_each(|&c| push(c));
            for c in format!(" [... {} characters cut ...] ", chars.len() - head - tail).chars() {
                push(c);
            }
            chars[chars.len() - tail..].iter().for_each(|&c| push(c));
        } else {
            chars.iter().for_each(|&c| push(c));
        }
    }
    out
}

/// Warns on stderr when `dir` is a dataset without `_SUCCESS`: never finalized, or its last
/// finalize failed; its files may be partial or changed.
/// `shown` names the dataset as the user gave it (a store's URL, not its local copy).
pub(crate) fn warn_if_incomplete(dir: &std::path::Path, shown: &dyn std::fmt::Display) {
    if !crate::dataset::is_complete(dir) {
        let msg = format!(
            "warning: {shown}: no _SUCCESS: the dataset was not finalized or its last finalize failed, so it may be partial or damaged (`rotorfault finalize` it)"
        );
        let _ = writeln!(std::io::stderr(), "{}", clean_message(&msg));
    }
}

/// A picture file named by `flag` goes into an existing directory: none is created (a typo
/// would otherwise leave a directory, at the filesystem root for /nonexistent/x.svg), and a
/// missing one is the user's error (exit 2), said before any work is done.
pub(crate) fn existing_parent(flag: &str, path: &std::path::Path) -> Result<(), CliError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        return Err(CliError::config(anyhow::anyhow!(
            "{flag} {}: the directory {} does not exist (create it first)",
            path.display(),
            dir.display()
        )));
    }
    Ok(())
}

/// Whether an output file named on the command line is `-`, the standard output: the file's
/// contents are then the command's output, in place of its table.
pub(crate) fn is_stdout(path: &std::path::Path) -> bool {
    path == std::path::Path::new("-")
}

/// At most one input of a command is `-`: the standard input is read once, and two inputs
/// from it would be the same bytes (a record diagnosed against itself as its own baseline).
/// `inputs` are (flag, path) pairs; the error names the flags.
pub(crate) fn one_stdin(inputs: &[(&str, Option<&std::path::Path>)]) -> Result<(), CliError> {
    let from_stdin: Vec<&str> = inputs
        .iter()
        .filter(|(_, p)| p.is_some_and(|p| p == std::path::Path::new(crate::input::STDIN)))
        .map(|(flag, _)| *flag)
        .collect();
    if from_stdin.len() > 1 {
        return Err(CliError::config(anyhow::anyhow!(
            "{} all read the standard input (`-`), which holds one file: give the others as \
             files (`./-` names a file called -)",
            from_stdin.join(", ")
        )));
    }
    Ok(())
}

/// Writes the command's output; a closed pipe (`| head`) is not an error.
fn write_stdout(s: &str) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(s.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r,
    }
}

/// A dataset or an output directory on the command line: a local path, or an object-store URL
/// (`s3://`, `gs://`, `az://`), read and written through a local copy that the store follows
/// ([`crate::dataset::remote`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Place {
    Local(std::path::PathBuf),
    /// The URL, without a trailing `/`.
    Store(String),
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::Local(p) => write!(f, "{}", p.display()),
            Place::Store(u) => f.write_str(u),
        }
    }
}

impl Place {
    /// `self/name`.
    pub fn join(&self, name: &str) -> Place {
        match self {
            Place::Local(p) => Place::Local(p.join(name)),
            Place::Store(u) => Place::Store(format!("{u}/{name}")),
        }
    }

    /// The store's dataset and its local copy, the client configured from the environment
    /// (`None` for a local path). A URL that cannot name a dataset is the user's error.
    pub fn remote(
        &self,
    ) -> Result<Option<std::sync::Arc<crate::dataset::remote::Remote>>, CliError> {
        match self {
            Place::Local(_) => Ok(None),
            Place::Store(u) => crate::dataset::remote::Remote::open(u)
                .map(|r| Some(std::sync::Arc::new(r)))
                .map_err(CliError::config),
        }
    }

    /// The dataset's directory to read: the path itself, or the copy of the store's dataset
    /// brought up to date (what changed is downloaded; stderr says how much), as far as the
    /// readers need it ([`crate::dataset::remote::read_by_readers`]).
    pub fn fetch(&self) -> Result<std::path::PathBuf, CliError> {
        Ok(self.open()?.dir)
    }

    /// The whole dataset's directory (every table: what `finalize` works on), and the store's
    /// dataset whose copy it is (to upload what the command then writes into the copy), with
    /// the copy's lock ([`crate::dataset::lock::mirror`], exclusive) held until the returned
    /// lock is dropped.
    pub fn open_locked(&self, what: &str) -> Result<Opened, CliError> {
        self.open_locked_for(what, |_| true)
    }

    /// [`Place::open_locked`] for a reader: only the files readers use are brought up to date.
    pub fn open_locked_to_read(&self, what: &str) -> Result<Opened, CliError> {
        self.open_locked_for(what, crate::dataset::remote::read_by_readers)
    }

    fn open_locked_for(&self, what: &str, want: fn(&str) -> bool) -> Result<Opened, CliError> {
        // `URL/data` names the dataset at URL, as a local `DIR/data` does.
        let (place, sub) = match self {
            Place::Store(u) if u.ends_with("/data") => {
                (Place::Store(u.trim_end_matches("/data").to_string()), true)
            }
            other => (other.clone(), false),
        };
        match (&place, place.remote()?) {
            (_, Some(r)) => {
                let lock = crate::dataset::lock::mirror(r.root(), false, what)
                    .map_err(CliError::config)?;
                pull(&r, want)?;
                let root = r.root().to_path_buf();
                Ok(Opened {
                    dir: if sub { root.join("data") } else { root },
                    remote: Some(r),
                    _lock: Some(lock),
                })
            }
            (Place::Local(p), None) => Ok(Opened {
                dir: p.clone(),
                remote: None,
                _lock: None,
            }),
            (Place::Store(_), None) => unreachable!("a store place has a remote"),
        }
    }

    /// [`Place::open_locked_to_read`], the lock released once the copy is up to date.
    pub fn open(&self) -> Result<Opened, CliError> {
        let mut o = self.open_locked_to_read(&format!("rotorfault updating its copy of {self}"))?;
        o._lock = None;
        Ok(o)
    }
}

/// A dataset opened for a command: its directory (a store's, the local copy's) and the store.
pub struct Opened {
    pub dir: std::path::PathBuf,
    pub remote: Option<std::sync::Arc<crate::dataset::remote::Remote>>,
    _lock: Option<crate::dataset::lock::RunLock>,
}

/// [`crate::dataset::remote::Remote::pull`], with a line on stderr when anything moved.
pub(crate) fn pull(
    r: &crate::dataset::remote::Remote,
    want: impl Fn(&str) -> bool,
) -> Result<(), CliError> {
    let m = r.pull(want).map_err(CliError::dataset)?;
    if m.files + m.removed > 0 {
        let _ = writeln!(
            std::io::stderr(),
            "{}: {} file(s) ({:.1} MB) fetched into {}, {} unchanged, {} removed there",
            r.url(),
            m.files,
            m.bytes as f64 / 1e6,
            r.root().display(),
            m.unchanged,
            m.removed
        );
    }
    Ok(())
}

/// [`Place`] from the command line: an object-store URL or a local path (`file://` gives its
/// path); another `scheme://` is refused rather than taken as a relative directory `scheme:`.
pub fn place(s: &str) -> Result<Place, String> {
    if crate::dataset::remote::is_url(s) {
        let url = s.trim_end_matches('/');
        if url
            .split_once("://")
            .is_none_or(|(_, rest)| rest.is_empty())
        {
            return Err(format!("{s}: no bucket or container after the scheme"));
        }
        return Ok(Place::Store(url.to_string()));
    }
    local_path(s).map(Place::Local)
}

/// An output directory: [`place`], and not `-` (a directory cannot go to the standard output;
/// `./-` names a directory called -).
pub fn output_place(s: &str) -> Result<Place, String> {
    match crate::dataset::remote::is_url(s) {
        true => place(s),
        false => output_dir(s).map(Place::Local),
    }
}

/// A local path from the command line. An object-store URL or any other `scheme://` is
/// refused here rather than taken as a relative directory named `s3:`; `file://` gives its
/// path.
pub fn local_path(s: &str) -> Result<std::path::PathBuf, String> {
    if let Some((scheme, rest)) = s.split_once("://") {
        let is_scheme = scheme
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic())
            && scheme
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c));
        if is_scheme {
            if scheme.eq_ignore_ascii_case("file") {
                return Ok(std::path::PathBuf::from(rest));
            }
            let what = if crate::dataset::remote::is_url(s) {
                "object storage, which only dataset arguments (run --out, finalize, featuremap, \
                 report, diagnose --db, evaluate --db) read and write"
            } else {
                "not a scheme this tool reads (s3://, gs://, az:// for datasets; file:// or a \
                 path for files)"
            };
            return Err(format!("{scheme}:// is {what}; give a local path here"));
        }
    }
    Ok(std::path::PathBuf::from(s))
}

/// An output directory from the command line: [`local_path`], and not `-` (a directory cannot
/// go to the standard output; `./-` names a directory called -).
pub fn output_dir(s: &str) -> Result<std::path::PathBuf, String> {
    if s == crate::input::STDIN {
        return Err(
            "a directory of files cannot be the standard output (`./-` names a directory called -)"
                .into(),
        );
    }
    local_path(s)
}

/// Help text listing the fault kinds and their units.
pub fn fault_help() -> String {
    let kinds: Vec<String> = FaultKind::ALL.iter().map(|k| k.help_line()).collect();
    format!(
        "Fault KIND:VALUE[UNIT][@STATION], repeatable, each on the --blade that follows it (the \
         first unit listed is the default): {}",
        kinds.join("; ")
    )
}

/// Pairs each `--fault` (arg id `faults`) with the `--blade` (arg id `blades`) that follows it (before the next `--fault`); a
/// fault without its own `--blade` goes on blade 1.
pub fn pair_faults(
    faults: &[String],
    blades: &[usize],
    matches: &clap::ArgMatches,
    num_blades: usize,
) -> Result<Vec<(Fault, usize)>, CliError> {
    let fault_idx: Vec<usize> = matches
        .indices_of("faults")
        .map(|i| i.collect())
        .unwrap_or_default();
    let blade_idx: Vec<usize> = matches
        .indices_of("blades")
        .map(|i| i.collect())
        .unwrap_or_default();
    if !blades.is_empty() && faults.is_empty() {
        return Err(CliError::config(anyhow::anyhow!(
            "--blade needs a --fault before it"
        )));
    }
    let mut used = vec![false; blades.len()];
    let mut out = Vec::new();
    for (i, text) in faults.iter().enumerate() {
        let fault: Fault = text
            .parse()
            .map_err(|e| CliError::config(anyhow::anyhow!("--fault {e}")))?;
        let here = fault_idx.get(i).copied().unwrap_or(0);
        let next = fault_idx.get(i + 1).copied().unwrap_or(usize::MAX);
        let mine: Vec<usize> = (0..blades.len())
            .filter(|&j| blade_idx.get(j).is_some_and(|&b| b > here && b < next))
            .collect();
        if mine.len() > 1 {
            return Err(CliError::config(anyhow::anyhow!(
                "--fault {text} is followed by {} --blade flags; give one --blade per --fault",
                mine.len()
            )));
        }
        let blade = match mine.first() {
            Some(&j) => {
                used[j] = true;
                blades[j]
            }
            None => 1,
        };
        if blade < 1 || blade > num_blades {
            return Err(CliError::config(anyhow::anyhow!(
                "--blade {blade}: the rotor has {num_blades} blades (1..={num_blades})"
            )));
        }
        out.push((fault, blade));
    }
    if let Some(j) = used.iter().position(|u| !u) {
        return Err(CliError::config(anyhow::anyhow!(
            "--blade {} comes before any --fault; write --fault KIND:SEVERITY --blade K",
            blades[j]
        )));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls_are_places_of_datasets_and_local_paths_kept() {
        for url in ["s3://b/x", "gs://b", "az://c/d", "S3://b"] {
            assert!(
                local_path(url).unwrap_err().contains("object storage"),
                "{url}"
            );
            assert_eq!(place(url).unwrap(), Place::Store(url.to_string()), "{url}");
        }
        assert_eq!(
            place("s3://b/x/").unwrap().join("smoke"),
            Place::Store("s3://b/x/smoke".into())
        );
        assert!(place("s3://").unwrap_err().contains("no bucket"));
        for url in ["hdfs+x://n/p", "http://h/p"] {
            assert!(
                local_path(url).unwrap_err().contains("not a scheme"),
                "{url}"
            );
            assert!(place(url).is_err(), "{url}");
        }
        assert_eq!(
            place("./out").unwrap(),
            Place::Local(std::path::PathBuf::from("./out"))
        );
        for (arg, path) in [
            ("out", "out"),
            ("/scratch/rf", "/scratch/rf"),
            ("./a://b", "./a://b"),
            ("file:///tmp/x", "/tmp/x"),
        ] {
            assert_eq!(local_path(arg).unwrap(), std::path::PathBuf::from(path));
        }
    }

    #[test]
    fn errors_a_retry_cannot_mend_exit_2() {
        use std::io::{Error, ErrorKind as K};
        for k in [
            K::PermissionDenied,
            K::ReadOnlyFilesystem,
            K::IsADirectory,
            K::CrossesDevices,
        ] {
            assert!(!retry_may_help(&Error::from(k)), "{k:?}");
            let e = crate::dataset::io::DatasetError::io(std::path::Path::new("x"), Error::from(k));
            assert_eq!(CliError::dataset(e).code(), 2, "{k:?}");
        }
        #[cfg(unix)]
        assert!(!retry_may_help(&Error::from_raw_os_error(libc::EROFS)));
        #[cfg(unix)]
        assert!(!retry_may_help(&Error::from_raw_os_error(libc::EXDEV)));
        for k in [K::Interrupted, K::StorageFull, K::TimedOut, K::Other] {
            let e = crate::dataset::io::DatasetError::io(std::path::Path::new("x"), Error::from(k));
            assert_eq!(CliError::dataset(e).code(), 3, "{k:?}");
        }
    }

    #[test]
    fn messages_are_escaped_and_cut() {
        assert_eq!(clean_message("a\u{1b}[31mb\tc\nd"), "a\\u{1b}[31mb\tc\nd");
        assert_eq!(clean_message("x\u{202e}y"), "x\\u{202e}y");
        let long = "y".repeat(100_000);
        let m = clean_message(&long);
        assert!(
            m.len() < 1000 && m.contains("characters cut"),
            "{}",
            m.len()
        );
        let many = "l\n".repeat(1000);
        assert!(clean_message(&many).lines().count() <= MAX_LINES + 1);
    }
}
