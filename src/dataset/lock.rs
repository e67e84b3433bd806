//! Advisory locks on a run directory, so that two processes never work on the same files: two
//! runs of one shard, an unsharded run (which owns every file: `--force` deletes them all) and
//! anything else, or `finalize` and a run.
//!
//! - `OUT/NAME/.lock`: an unsharded run and `finalize` take it exclusively, a sharded run shared;
//! - `OUT/NAME/.lock.sSSSS-of-NNNN`: a sharded run takes its shard's exclusively.
//!
//! The holder of an exclusive lock writes who it is into the lock file (pid, host, start time,
//! what it does), which a refused process quotes. The locks are the operating system's
//! (`flock` on Unix, through [`std::fs::File::try_lock`]): they end with the process however it
//! ends, so a killed run leaves nothing to clean up. The lock files stay (deleting one would
//! race with its next holder). A lock that the lock file says this very process holds is
//! retried for half a second before it is called busy: a child being spawned on another thread
//! shares the descriptor, and the lock, until its exec. A lock file is opened without following
//! a symlink and must be a regular file with one link, so a planted name cannot redirect the
//! holder's write.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Why a lock could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds it (retrying later may help, but not now: exit 2).
    #[error("{} is in use by {holder}; wait for it to end (or stop it), then try again", dir.display())]
    Busy { dir: PathBuf, holder: String },
    /// The lock file is not one this crate would write.
    #[error("{}: {message}", path.display())]
    Refused { path: PathBuf, message: String },
    #[error("{}: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
}

/// Locks held until dropped.
#[derive(Debug)]
pub struct RunLock {
    _files: Vec<File>,
}

/// The directory lock's file in run directory `root`.
pub fn dir_lock_path(root: &Path) -> PathBuf {
    root.join(".lock")
}

/// A shard's lock file.
pub fn shard_lock_path(root: &Path, shard: usize, count: usize) -> PathBuf {
    root.join(format!(".lock.s{shard:04}-of-{count:04}"))
}

fn open(path: &Path) -> Result<File, LockError> {
    let io = |error| LockError::Io {
        path: path.to_path_buf(),
        error,
    };
    let refused = |m: &str| LockError::Refused {
        path: path.to_path_buf(),
        message: m.to_string(),
    };
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(refused(
            "is a symlink; a lock file must be a regular file (remove it)",
        ));
    }
    let mut o = OpenOptions::new();
    o.read(true).write(true).create(true).truncate(false);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC);
    }
    let f = match o.open(path) {
        Ok(f) => f,
        // Another user's lock file: a read-only descriptor locks as well.
        Err(e) if e.kind() == std::io::ErrorKind::PermissionDenied => {
            let mut o = OpenOptions::new();
            o.read(true);
            #[cfg(unix)]
            {
                use std::os::unix::fs::OpenOptionsExt;
                o.custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC);
            }
            o.open(path).map_err(|_| io(e))?
        }
        Err(e) => return Err(io(e)),
    };
    let m = f.metadata().map_err(io)?;
    if !m.is_file() {
        return Err(refused("is not a regular file; remove it"));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if m.nlink() > 1 {
            return Err(refused(
                "has other hard links; a lock file must be this directory's own (remove it)",
            ));
        }
    }
    Ok(f)
}

/// What a lock file says about its holder (at most one line of 500 characters).
fn holder_of(path: &Path) -> Option<String> {
    let f = open(path).ok()?;
    let mut text = String::new();
    f.take(2000).read_to_string(&mut text).ok()?;
    let line = text.lines().next()?.trim();
    (!line.is_empty()).then(|| line.chars().take(500).collect())
}

/// Writes who holds `f` into it.
fn describe(f: &mut File, what: &str) {
    let host = hostname();
    let line = format!(
        "pid {} on host {host}, since {}: {what}\n",
        std::process::id(),
        utc_now()
    );
    let _ = f.set_len(0).and_then(|_| {
        use std::io::Seek;
        f.seek(std::io::SeekFrom::Start(0))?;
        f.write_all(line.as_bytes())
    });
}

/// Tries the lock (shared or exclusive) on `f`, the file at `path`. When it is held and the file
/// names this very process as the holder, the holder may be a child this process is spawning
/// on another thread: between fork and exec the child shares the lock file's descriptor (it
/// closes on exec), and with it the lock. So retry for up to half a second before calling the
/// lock busy; a lock another process holds is refused at once.
fn try_lock_file(f: &File, path: &Path, shared: bool) -> Result<(), TryLockError> {
    let me = format!("pid {} on host ", std::process::id());
    let attempt = || {
        if shared {
            f.try_lock_shared()
        } else {
            f.try_lock()
        }
    };
    for _ in 0..50 {
        match attempt() {
            Err(TryLockError::WouldBlock)
                if holder_of(path).is_some_and(|h| h.starts_with(&me)) =>
            {
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
            other => return other,
        }
    }
    attempt()
}

fn busy(root: &Path, holder: Option<String>) -> LockError {
    LockError::Busy {
        dir: root.to_path_buf(),
        holder: holder.unwrap_or_else(|| "another process (it left no details)".into()),
    }
}

/// The holders of the shard locks of `root` that are held now.
fn shard_holders(root: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let Ok(rd) = std::fs::read_dir(root) else {
        return out;
    };
    let mut paths: Vec<PathBuf> = rd
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(".lock.s"))
        .map(|e| e.path())
        .collect();
    paths.sort();
    for p in paths {
        if let Ok(f) = open(&p)
            && matches!(f.try_lock_shared(), Err(TryLockError::WouldBlock))
        {
            out.push(holder_of(&p).unwrap_or_else(|| p.display().to_string()));
        }
    }
    out
}

/// Takes the whole directory `root` (an unsharded run, or finalize), `what` saying what for.
pub fn exclusive(root: &Path, what: &str) -> Result<RunLock, LockError> {
    let path = dir_lock_path(root);
    let mut f = open(&path)?;
    match try_lock_file(&f, &path, false) {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let shards = shard_holders(root);
            let holder = if shards.is_empty() {
                holder_of(&path)
            } else {
                Some(format!("sharded runs ({})", shards.join("; ")))
            };
            return Err(busy(root, holder));
        }
        Err(TryLockError::Error(error)) => return Err(LockError::Io { path, error }),
    }
    describe(&mut f, what);
    Ok(RunLock { _files: vec![f] })
}

/// Takes shard `shard` of `count` of `root`, beside other shards.
pub fn shard(root: &Path, shard: usize, count: usize, what: &str) -> Result<RunLock, LockError> {
    let path = dir_lock_path(root);
    let d = open(&path)?;
    match try_lock_file(&d, &path, true) {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => return Err(busy(root, holder_of(&path))),
        Err(TryLockError::Error(error)) => return Err(LockError::Io { path, error }),
    }
    let path = shard_lock_path(root, shard, count);
    let mut f = open(&path)?;
    match try_lock_file(&f, &path, false) {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => return Err(busy(root, holder_of(&path))),
        Err(TryLockError::Error(error)) => return Err(LockError::Io { path, error }),
    }
    describe(&mut f, what);
    Ok(RunLock { _files: vec![d, f] })
}

/// The lock of an object-store dataset's local copy ([`super::remote`]), `OUT/NAME/.lock.mirror`:
/// held from the copy's update to the store's, exclusively (a reader's update, finalize, an
/// unsharded run) or shared (the sharded runs that share one copy, each touching only its own
/// chunk files), so that an update never removes a file another process is about to upload.
pub fn mirror(root: &Path, shared: bool, what: &str) -> Result<RunLock, LockError> {
    let path = root.join(".lock.mirror");
    let mut f = open(&path)?;
    match try_lock_file(&f, &path, shared) {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => return Err(busy(root, holder_of(&path))),
        Err(TryLockError::Error(error)) => return Err(LockError::Io { path, error }),
    }
    if !shared {
        describe(&mut f, what);
    }
    Ok(RunLock { _files: vec![f] })
}

fn hostname() -> String {
    #[cfg(unix)]
    {
        let mut buf = [0u8; 256];
        // SAFETY: the buffer is valid for its length; gethostname writes at most that much.
        let r = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
        if r == 0 {
            let n = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
            let s = String::from_utf8_lossy(&buf[..n]).into_owned();
            if !s.is_empty() {
                return s;
            }
        }
    }
    std::env::var("HOSTNAME").unwrap_or_else(|_| "unknown".into())
}

/// The time now as `YYYY-MM-DDTHH:MM:SSZ`.
pub fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    utc(secs)
}

/// Unix seconds as `YYYY-MM-DDTHH:MM:SSZ` (the proleptic Gregorian calendar).
pub fn utc(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Civil from days (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates() {
        assert_eq!(utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(utc(1_700_000_000), "2023-11-14T22:13:20Z");
    }

    #[test]
    fn an_exclusive_lock_excludes_and_names_its_holder() {
        let d = tempfile::tempdir().unwrap();
        let a = exclusive(d.path(), "test").unwrap();
        let e = exclusive(d.path(), "other").unwrap_err().to_string();
        assert!(e.contains(&format!("pid {}", std::process::id())), "{e}");
        assert!(shard(d.path(), 0, 2, "s").is_err());
        drop(a);
        let s0 = shard(d.path(), 0, 2, "shard 0").unwrap();
        let _s1 = shard(d.path(), 1, 2, "shard 1").unwrap();
        assert!(shard(d.path(), 0, 2, "again").is_err());
        let e = exclusive(d.path(), "x").unwrap_err().to_string();
        assert!(e.contains("sharded runs") && e.contains("shard 0"), "{e}");
        drop(s0);
    }

    #[test]
    fn a_lock_this_process_is_letting_go_of_is_waited_for_briefly() {
        // What a child forked by another thread does (holds the descriptor until its exec),
        // played by a thread that lets the lock go after 100 ms.
        let d = tempfile::tempdir().unwrap();
        let a = exclusive(d.path(), "first").unwrap();
        let t = std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(100));
            drop(a);
        });
        assert!(exclusive(d.path(), "second").is_ok());
        t.join().unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_planted_symlink_is_not_followed() {
        let d = tempfile::tempdir().unwrap();
        let victim = d.path().join("victim");
        std::fs::write(&victim, "precious").unwrap();
        std::os::unix::fs::symlink(&victim, dir_lock_path(d.path())).unwrap();
        assert!(exclusive(d.path(), "x").is_err());
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    }
}
