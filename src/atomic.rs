//! Atomic file writes: a staging file beside the target (or in a staging directory on the same
//! file system), fsync, then rename, so a killed process never leaves a half-written file
//! under the final name.
//!
//! A staging file is created exclusively (`O_CREAT | O_EXCL`, by `tempfile`) under a random
//! name (`.NAME.` and 12 random characters, `.tmp`), so a name planted in a shared directory,
//! such as a symlink to another user's file, is never opened: creation fails on it and another
//! name is drawn. Its permissions are 0666 less the umask, as with `File::create`. The rename
//! replaces a symlink at the target itself, never the file it points to.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically (same directory staging file, fsync, rename, and an
/// fsync of the directory where the platform allows it).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = parent(path);
    write_atomic_via(path, &dir, bytes)
}

fn parent(path: &Path) -> std::path::PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    }
}

/// A new, empty staging file in `dir` whose name starts with `.PREFIX.`: created exclusively,
/// never through a symlink; removed when dropped unless persisted.
pub fn staging_file(dir: &Path, prefix: &str) -> std::io::Result<tempfile::NamedTempFile> {
    let prefix = format!(".{prefix}.");
    let mut b = tempfile::Builder::new();
    b.prefix(&prefix).suffix(".tmp").rand_bytes(12);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir)
}

/// Like [`write_atomic`], with the staging file in `staging_dir` (which must be on the same
/// file system), so that the target's directory never holds anything but finished files.
pub fn write_atomic_via(path: &Path, staging_dir: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = parent(path);
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "no file name"))?;
    // Removed on every error path when dropped.
    let mut f = staging_file(staging_dir, &name.to_string_lossy())?;
    f.write_all(bytes)?;
    f.as_file().sync_all()?;
    f.persist(path).map_err(|e| e.error)?;
    if let Ok(d) = std::fs::File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn writes_and_replaces() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.txt");
        super::write_atomic(&p, b"one").unwrap();
        super::write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "no staging file left behind");
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_at_the_target_is_replaced_not_followed() {
        let d = tempfile::tempdir().unwrap();
        let victim = d.path().join("victim");
        std::fs::write(&victim, "precious").unwrap();
        let p = d.path().join("a.txt");
        std::os::unix::fs::symlink(&victim, &p).unwrap();
        super::write_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
        assert!(
            !std::fs::symlink_metadata(&p)
                .unwrap()
                .file_type()
                .is_symlink()
        );
    }

    #[test]
    fn a_failed_write_leaves_no_staging_file() {
        let d = tempfile::tempdir().unwrap();
        // The target is a directory: the rename fails.
        let p = d.path().join("dir");
        std::fs::create_dir_all(p.join("x")).unwrap();
        assert!(super::write_atomic(&p, b"x").is_err());
        let names: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }
}
