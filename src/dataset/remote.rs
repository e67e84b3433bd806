//! Datasets on object storage (`s3://`, `gs://`, `az://`), through the `object_store` crate.
//!
//! A run, a finalize or a reader works on a local copy of the dataset, the mirror (under
//! [`cache_root`]), with every guarantee of a local dataset (its locks, atomic installs, the
//! manifest as the journal of a compaction), and the object store follows the copy in an order
//! that keeps the store's dataset as safe as the local one:
//!
//! - a part file the runner installs is one PUT of its bytes as soon as it is installed (a PUT
//!   is atomic, so the store needs no staging name), the chunk's `cases` file last, so that a
//!   `cases` object means its chunk is complete there too;
//! - a file the run removes (a stale `_SUCCESS`, manifest, card or derived table) is deleted in
//!   the store at once;
//! - [`Remote::sync`], after a finalize: `_SUCCESS` deleted first, then the new and changed
//!   files, then `manifest.json`, then the deletions (the chunk files a compaction replaced),
//!   then `_SUCCESS` last: a `_SUCCESS` object always stands beside the manifest it vouches for,
//!   and a sync cut short leaves a dataset that the next finalize completes;
//! - [`Remote::pull`] before any of these: the objects whose ETag changed are downloaded, the
//!   copy's files that the store no longer holds are removed, so the copy is the store's
//!   dataset. A resume therefore sees what the store holds, whichever machine wrote it.
//!
//! The copy is held under a lock ([`super::lock::mirror`]) from its update to the store's, so
//! that a reader's update never removes a file a finalize is about to upload. Only the
//! dataset's files move: `data/**`, and beside it [`ROOT_FILES`]; anything else in the copy
//! (the signature index a diagnosis caches there, hidden names) stays local, and the store's
//! other objects are left alone. Before `_SUCCESS`, the store is listed again: it must hold
//! exactly the copy's files, as uploaded, or the sync stops without `_SUCCESS` (another machine
//! changed the dataset meanwhile: finalize again).
//!
//! Credentials and endpoints come from the environment, as each store's SDK reads them
//! (`AWS_ACCESS_KEY_ID`, `AWS_REGION`, `AWS_ENDPOINT_URL`, `AWS_ALLOW_HTTP`; `GOOGLE_*`;
//! `AZURE_*`). Two processes running the same shard against one store on different machines
//! are not detected (the store has no lock); a batch system runs one task per shard index.
//! Hidden names (`.staging/`, `.lock*`, the mirror's state) stay in the copy.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};
use std::sync::{Arc, Mutex};

use futures::StreamExt;
use object_store::path::Path as Key;
use object_store::{ObjectStore, ObjectStoreExt, PutPayload};

use super::io::DatasetError;

/// The URL schemes read and written through `object_store` (`file://` is a local path).
pub const SCHEMES: [&str; 7] = ["s3", "s3a", "gs", "az", "azure", "abfs", "abfss"];

/// Transfers in flight at once.
const CONCURRENCY: usize = 16;

/// The copy's record of the store, beside the copy.
const STATE: &str = ".rotorfault-mirror.json";

/// The dataset's files beside `data/` that move between the copy and the store (the card,
/// the manifest, `_SUCCESS`, and `evaluate --calibrate`'s calibration).
pub const ROOT_FILES: [&str; 4] = ["README.md", "manifest.json", "_SUCCESS", "calibration.toml"];

/// Whether `rel` (a path in the dataset, `/`-separated) is one of the files that move.
fn moves(rel: &str) -> bool {
    let hidden = rel.split('/').any(|p| p.starts_with('.') || p.is_empty());
    !hidden && (rel.starts_with("data/") || ROOT_FILES.contains(&rel))
}

/// Whether the file at `rel` in a dataset concerns shard `index` of `count`: its chunk files
/// (every chunk file when unsharded) and every file that is not a chunk file.
pub fn of_shard(rel: &str, index: usize, count: usize) -> bool {
    let name = rel.rsplit('/').next().unwrap_or(rel);
    match super::ChunkId::parse(name) {
        Some(id) if rel.starts_with("data/") => id.owned_by(index, count),
        _ => true,
    }
}

/// Whether the dataset file `rel` is one that the readers (`featuremap`, `diagnose --db`,
/// `evaluate --db`, `report`) use: every file outside `data/`, and the `cases` and `harmonics`
/// tables; not `histories` or the derived tables, which can be most of a dataset's bytes.
pub fn read_by_readers(rel: &str) -> bool {
    !rel.starts_with("data/")
        || rel.starts_with("data/cases/")
        || rel.starts_with("data/harmonics/")
}

/// Whether `s` names an object-store dataset (one of [`SCHEMES`], any case).
pub fn is_url(s: &str) -> bool {
    s.split_once("://")
        .is_some_and(|(scheme, _)| SCHEMES.iter().any(|k| k.eq_ignore_ascii_case(scheme)))
}

/// Where mirrors live: `ROTORFAULT_CACHE_DIR`, else `XDG_CACHE_HOME/rotorfault`, else
/// `~/.cache/rotorfault`, else the temporary directory's `rotorfault-cache`.
pub fn cache_root() -> PathBuf {
    let var = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    var("ROTORFAULT_CACHE_DIR")
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("rotorfault")))
        .or_else(|| var("HOME").map(|d| d.join(".cache").join("rotorfault")))
        .unwrap_or_else(|| std::env::temp_dir().join("rotorfault-cache"))
}

/// What the copy knows of one object: its ETag in the store and the local file's size and
/// modification time when the two were last the same bytes.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct Known {
    e_tag: Option<String>,
    /// The store's modification time (RFC 3339), for a store without ETags.
    #[serde(default)]
    last_modified: Option<String>,
    size: u64,
    mtime_ns: u128,
}

#[derive(Default, serde::Serialize, serde::Deserialize)]
struct State {
    url: String,
    objects: BTreeMap<String, Known>,
}

/// What a [`Remote::pull`] or [`Remote::sync`] moved.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Moved {
    /// Files downloaded (pull) or uploaded (sync).
    pub files: usize,
    pub bytes: u64,
    /// Files removed from the copy (pull) or objects deleted from the store (sync).
    pub removed: usize,
    /// Files left as they were.
    pub unchanged: usize,
}

/// A dataset in an object store and its local copy.
pub struct Remote {
    url: String,
    store: Arc<dyn ObjectStore>,
    prefix: Key,
    root: PathBuf,
    rt: tokio::runtime::Runtime,
    state: Mutex<State>,
}

impl std::fmt::Debug for Remote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Remote")
            .field("url", &self.url)
            .field("copy", &self.root)
            .finish()
    }
}

fn remote_error(url: &str, what: &str, e: impl std::fmt::Display) -> DatasetError {
    DatasetError::Remote {
        url: url.to_string(),
        message: format!("{what}: {e}"),
    }
}

/// The store's path of `url` (its part after the bucket or container) and the copy's
/// directory, both checked: no empty, `.` or `..` component.
fn split_url(url: &str) -> Result<(String, String, String), DatasetError> {
    let bad = |why: &str| DatasetError::Remote {
        url: url.to_string(),
        message: why.to_string(),
    };
    let (scheme, rest) = url
        .split_once("://")
        .ok_or_else(|| bad("not a URL (scheme://bucket/path)"))?;
    let rest = rest.trim_end_matches('/');
    let (bucket, path) = rest.split_once('/').unwrap_or((rest, ""));
    if bucket.is_empty() {
        return Err(bad("no bucket or container after the scheme"));
    }
    for part in std::iter::once(bucket).chain(path.split('/').filter(|_| !path.is_empty())) {
        if part.is_empty() || part == "." || part == ".." || part.contains(['\\', '\0']) {
            return Err(bad(&format!(
                "the path component {part:?} cannot name a dataset (empty, `.`, `..`, a backslash or NUL)"
            )));
        }
    }
    Ok((
        scheme.to_ascii_lowercase(),
        bucket.to_string(),
        path.to_string(),
    ))
}

/// The client of the store that holds `url` (its `scheme` from [`split_url`]), configured from
/// the environment; no request is made.
fn store_of(url: &str, scheme: &str) -> Result<Arc<dyn ObjectStore>, DatasetError> {
    let err = |e: object_store::Error| remote_error(url, "cannot configure the store", e);
    Ok(match scheme {
        "s3" | "s3a" => Arc::new(
            object_store::aws::AmazonS3Builder::from_env()
                .with_url(url)
                .build()
                .map_err(err)?,
        ),
        "gs" => Arc::new(
            object_store::gcp::GoogleCloudStorageBuilder::from_env()
                .with_url(url)
                .build()
                .map_err(err)?,
        ),
        _ => Arc::new(
            object_store::azure::MicrosoftAzureBuilder::from_env()
                .with_url(url)
                .build()
                .map_err(err)?,
        ),
    })
}

impl Remote {
    /// The dataset at `url`, with its copy under [`cache_root`]. Builds the store's client
    /// from the environment; no request is made yet.
    pub fn open(url: &str) -> Result<Remote, DatasetError> {
        let url = url.trim_end_matches('/').to_string();
        let (scheme, bucket, path) = split_url(&url)?;
        let store = store_of(&url, &scheme)?;
        let root = cache_root().join(&scheme).join(&bucket).join(&path);
        Remote::with_store(&url, store, &path, &root)
    }

    /// The dataset at `prefix` of `store`, copied at `root`; `url` names it in messages.
    pub fn with_store(
        url: &str,
        store: Arc<dyn ObjectStore>,
        prefix: &str,
        root: &Path,
    ) -> Result<Remote, DatasetError> {
        let prefix = Key::parse(prefix).map_err(|e| remote_error(url, "not a store path", e))?;
        std::fs::create_dir_all(root).map_err(|e| DatasetError::io(root, e))?;
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .map_err(|e| DatasetError::io(root, e))?;
        let state = match std::fs::read(root.join(STATE)) {
            Ok(b) => serde_json::from_slice::<State>(&b)
                .ok()
                .filter(|s| s.url == url)
                .unwrap_or_default(),
            Err(_) => State::default(),
        };
        Ok(Remote {
            url: url.to_string(),
            store,
            prefix,
            root: root.to_path_buf(),
            rt,
            state: Mutex::new(State {
                url: url.to_string(),
                ..state
            }),
        })
    }

    pub fn url(&self) -> &str {
        &self.url
    }

    /// The local copy's directory.
    pub fn root(&self) -> &Path {
        &self.root
    }

    fn key(&self, rel: &str) -> Result<Key, DatasetError> {
        let full = if self.prefix.as_ref().is_empty() {
            rel.to_string()
        } else {
            format!("{}/{rel}", self.prefix.as_ref())
        };
        Key::parse(&full).map_err(|e| remote_error(&self.url, rel, e))
    }

    /// `local`'s path in the dataset (`data/cases/part-….parquet`), if it is one of the
    /// copy's files that the store holds (not hidden, inside the copy).
    fn rel(&self, local: &Path) -> Option<String> {
        let r = local.strip_prefix(&self.root).ok()?;
        let mut parts = Vec::new();
        for c in r.components() {
            match c {
                Component::Normal(s) => {
                    let s = s.to_str()?;
                    if s.starts_with('.') {
                        return None;
                    }
                    parts.push(s);
                }
                _ => return None,
            }
        }
        let rel = parts.join("/");
        moves(&rel).then_some(rel)
    }

    fn local(&self, rel: &str) -> PathBuf {
        rel.split('/').fold(self.root.clone(), |p, s| p.join(s))
    }

    fn stamp(path: &Path) -> Option<(u64, u128)> {
        let m = std::fs::metadata(path).ok()?;
        let t = m
            .modified()
            .ok()?
            .duration_since(std::time::UNIX_EPOCH)
            .ok()?;
        Some((m.len(), t.as_nanos()))
    }

    /// The store's objects under the dataset, by their path in it (hidden names left out).
    fn list(&self) -> Result<BTreeMap<String, object_store::ObjectMeta>, DatasetError> {
        let prefix = (!self.prefix.as_ref().is_empty()).then_some(&self.prefix);
        let metas: Vec<object_store::ObjectMeta> = self
            .rt
            .block_on(async {
                let mut s = self.store.list(prefix);
                let mut out = Vec::new();
                while let Some(m) = s.next().await {
                    out.push(m?);
                }
                Ok::<_, object_store::Error>(out)
            })
            .map_err(|e| remote_error(&self.url, "cannot list the dataset", e))?;
        let skip = self.prefix.parts().count();
        let mut out = BTreeMap::new();
        for m in metas {
            let parts: Vec<String> = m
                .location
                .parts()
                .skip(skip)
                .map(|p| p.as_ref().to_string())
                .collect();
            let rel = parts.join("/");
            if moves(&rel) {
                out.insert(rel, m);
            }
        }
        // A "directory marker" (an empty object named like a directory that the S3 console,
        // s3fs or Hadoop leave) lists as a file whose name is a directory of other objects.
        let dirs: std::collections::BTreeSet<String> = out
            .keys()
            .flat_map(|k| {
                k.match_indices('/')
                    .map(|(i, _)| k[..i].to_string())
                    .collect::<Vec<_>>()
            })
            .collect();
        out.retain(|k, _| !dirs.contains(k));
        Ok(out)
    }

    fn save(&self, state: &State) -> Result<(), DatasetError> {
        let path = self.root.join(STATE);
        let bytes = serde_json::to_vec(state).expect("the state serialises");
        crate::atomic::write_atomic(&path, &bytes).map_err(|e| DatasetError::io(&path, e))
    }

    /// Makes the copy the store's dataset: downloads the objects `want`s (by their path in
    /// the dataset) that changed since the copy last saw them, and removes the copy's files
    /// the store no longer holds.
    pub fn pull(&self, want: impl Fn(&str) -> bool) -> Result<Moved, DatasetError> {
        let listed = self.list()?;
        let mut state = self.state.lock().expect("state lock");
        let mut moved = Moved::default();
        // The copy's files the store does not hold go (an upload a killed process never made),
        // of those wanted only: another process sharing the copy may be about to upload its own.
        for local in walk(&self.root)? {
            if let Some(rel) = self.rel(&local)
                && want(&rel)
                && !listed.contains_key(&rel)
            {
                super::io::remove_if_present(&local)?;
                state.objects.remove(&rel);
                moved.removed += 1;
            }
        }
        state.objects.retain(|rel, _| listed.contains_key(rel));
        let mut todo = Vec::new();
        for (rel, meta) in &listed {
            if !want(rel) {
                continue;
            }
            let fresh = state.objects.get(rel).is_some_and(|k| {
                k.e_tag == meta.e_tag
                    && (k.e_tag.is_some()
                        || k.last_modified.as_deref()
                            == Some(meta.last_modified.to_rfc3339().as_str()))
                    && k.size == meta.size
                    && Self::stamp(&self.local(rel)) == Some((k.size, k.mtime_ns))
            });
            if fresh {
                moved.unchanged += 1;
            } else {
                todo.push((rel.clone(), self.key(rel)?, meta.clone()));
            }
        }
        let staging = self.root.join(".staging");
        std::fs::create_dir_all(&staging).map_err(|e| DatasetError::io(&staging, e))?;
        // Written as they arrive (at most CONCURRENCY objects in memory), and what arrived is
        // recorded even when a download fails, so that a retry fetches only the rest.
        let stored: Result<(), DatasetError> = self.rt.block_on(async {
            let mut downloads = futures::stream::iter(todo.into_iter().map(|(rel, key, meta)| {
                let store = Arc::clone(&self.store);
                let url = self.url.clone();
                async move {
                    let got = store.get(&key).await;
                    let bytes = match got {
                        Ok(g) => g.bytes().await,
                        Err(e) => Err(e),
                    }
                    .map_err(|e| remote_error(&url, &format!("cannot download {rel}"), e))?;
                    Ok::<_, DatasetError>((rel, meta, bytes))
                }
            }))
            .buffer_unordered(CONCURRENCY);
            while let Some(r) = downloads.next().await {
                let (rel, meta, bytes) = r?;
                let local = self.local(&rel);
                if let Some(d) = local.parent() {
                    std::fs::create_dir_all(d).map_err(|e| DatasetError::io(d, e))?;
                }
                crate::atomic::write_atomic_via(&local, &staging, &bytes)
                    .map_err(|e| DatasetError::io(&local, e))?;
                let (size, mtime_ns) = Self::stamp(&local).unwrap_or((bytes.len() as u64, 0));
                state.objects.insert(
                    rel,
                    Known {
                        e_tag: meta.e_tag,
                        last_modified: Some(meta.last_modified.to_rfc3339()),
                        size,
                        mtime_ns,
                    },
                );
                moved.files += 1;
                moved.bytes += bytes.len() as u64;
            }
            Ok(())
        });
        self.save(&state)?;
        stored?;
        Ok(moved)
    }

    /// Uploads `bytes`, just installed at `local` in the copy, as one PUT.
    pub fn put(&self, local: &Path, bytes: &[u8]) -> Result<(), DatasetError> {
        let Some(rel) = self.rel(local) else {
            return Ok(());
        };
        let key = self.key(&rel)?;
        let payload = PutPayload::from(bytes::Bytes::copy_from_slice(bytes));
        let r = self
            .rt
            .block_on(self.store.put(&key, payload))
            .map_err(|e| remote_error(&self.url, &format!("cannot upload {rel}"), e))?;
        self.uploaded(rel, local, r.e_tag, bytes.len() as u64);
        Ok(())
    }

    /// Records that the copy's file `local` (`rel` in the dataset, `n` bytes) is now the
    /// store's object with `e_tag`.
    fn uploaded(&self, rel: String, local: &Path, e_tag: Option<String>, n: u64) {
        let (size, mtime_ns) = Self::stamp(local).unwrap_or((n, 0));
        self.state.lock().expect("state lock").objects.insert(
            rel,
            Known {
                e_tag,
                last_modified: None,
                size,
                mtime_ns,
            },
        );
    }

    /// Deletes `local`'s object (the copy's file was just removed); one the copy never saw
    /// stays (another shard's, written since the pull).
    pub fn remove(&self, local: &Path) -> Result<(), DatasetError> {
        let Some(rel) = self.rel(local) else {
            return Ok(());
        };
        if self
            .state
            .lock()
            .expect("state lock")
            .objects
            .remove(&rel)
            .is_none()
        {
            return Ok(());
        }
        self.delete(&rel)
    }

    fn delete(&self, rel: &str) -> Result<(), DatasetError> {
        let key = self.key(rel)?;
        match self.rt.block_on(self.store.delete(&key)) {
            Ok(()) | Err(object_store::Error::NotFound { .. }) => Ok(()),
            Err(e) => Err(remote_error(&self.url, &format!("cannot delete {rel}"), e)),
        }
    }

    /// Makes the store's dataset the copy's, in the order of the module's notes: `_SUCCESS`
    /// deleted, the new and changed files uploaded, the manifest, the deletions, `_SUCCESS`.
    /// Objects the copy never saw (another shard's) are left alone.
    pub fn sync(&self) -> Result<Moved, DatasetError> {
        const SUCCESS: &str = "_SUCCESS";
        const MANIFEST: &str = "manifest.json";
        let mut local_files = BTreeMap::new();
        for p in walk(&self.root)? {
            if let Some(rel) = self.rel(&p) {
                local_files.insert(rel, p);
            }
        }
        let (changed, gone): (Vec<String>, Vec<String>) = {
            let state = self.state.lock().expect("state lock");
            let changed = local_files
                .iter()
                .filter(|(rel, p)| {
                    state
                        .objects
                        .get(*rel)
                        .is_none_or(|k| Self::stamp(p) != Some((k.size, k.mtime_ns)))
                })
                .map(|(rel, _)| rel.clone())
                .collect();
            let gone = state
                .objects
                .keys()
                .filter(|rel| !local_files.contains_key(*rel))
                .cloned()
                .collect();
            (changed, gone)
        };
        let mut moved = Moved {
            unchanged: local_files.len() - changed.len(),
            ..Moved::default()
        };
        if changed.is_empty() && gone.is_empty() {
            return Ok(moved);
        }
        // Any change at all: the store's `_SUCCESS` goes first and comes back last.
        self.state
            .lock()
            .expect("state lock")
            .objects
            .remove(SUCCESS);
        self.delete(SUCCESS)?;
        let data: Vec<&str> = changed
            .iter()
            .map(String::as_str)
            .filter(|r| *r != SUCCESS && *r != MANIFEST)
            .collect();
        moved.bytes += self.upload(&data, &local_files)?;
        if local_files.contains_key(MANIFEST) {
            moved.bytes += self.upload(&[MANIFEST], &local_files)?;
        }
        for rel in gone.iter().filter(|r| *r != SUCCESS) {
            self.state.lock().expect("state lock").objects.remove(rel);
            self.delete(rel)?;
            moved.removed += 1;
        }
        if local_files.contains_key(SUCCESS) {
            self.check_holds(&local_files)?;
            moved.bytes += self.upload(&[SUCCESS], &local_files)?;
        }
        moved.files = changed.len();
        let state = self.state.lock().expect("state lock");
        self.save(&state)?;
        Ok(moved)
    }

    /// That the store holds exactly the copy's files (`_SUCCESS` aside), each as this copy
    /// last saw it (its ETag, else its size): what `_SUCCESS` is about to vouch for.
    fn check_holds(&self, files: &BTreeMap<String, PathBuf>) -> Result<(), DatasetError> {
        let listed = self.list()?;
        let state = self.state.lock().expect("state lock");
        let changed = |why: String| DatasetError::Remote {
            url: self.url.clone(),
            message: format!(
                "the store's dataset changed while this copy was being uploaded ({why}), so _SUCCESS was not written: run finalize again"
            ),
        };
        for rel in files.keys().filter(|r| *r != "_SUCCESS") {
            let (Some(m), Some(k)) = (listed.get(rel), state.objects.get(rel)) else {
                return Err(changed(format!("{rel} is not there")));
            };
            if m.size != k.size || (k.e_tag.is_some() && m.e_tag != k.e_tag) {
                return Err(changed(format!("{rel} was replaced")));
            }
        }
        if let Some(extra) = listed
            .keys()
            .find(|r| *r != "_SUCCESS" && !files.contains_key(*r))
        {
            return Err(changed(format!("{extra} appeared")));
        }
        Ok(())
    }

    /// Uploads the copy's files `rels` (their paths in the dataset; `files` maps them to the
    /// copy's), several at once, one PUT each. Returns the bytes sent.
    fn upload(
        &self,
        rels: &[&str],
        files: &BTreeMap<String, PathBuf>,
    ) -> Result<u64, DatasetError> {
        let results: Vec<Result<u64, DatasetError>> = self.rt.block_on(async {
            futures::stream::iter(rels.iter().map(|rel| async move {
                let local = &files[*rel];
                let bytes = std::fs::read(local).map_err(|e| DatasetError::io(local, e))?;
                let key = self.key(rel)?;
                let n = bytes.len() as u64;
                let r = self
                    .store
                    .put(&key, PutPayload::from(bytes))
                    .await
                    .map_err(|e| remote_error(&self.url, &format!("cannot upload {rel}"), e))?;
                self.uploaded(rel.to_string(), local, r.e_tag, n);
                Ok(n)
            }))
            .buffer_unordered(CONCURRENCY)
            .collect()
            .await
        });
        results.into_iter().sum()
    }

    /// Saves what the copy knows of the store (after a run's uploads).
    pub fn save_state(&self) -> Result<(), DatasetError> {
        let state = self.state.lock().expect("state lock");
        self.save(&state)
    }
}

/// Every file under `root`, hidden directories included (the caller filters), symlinks not
/// followed.
fn walk(root: &Path) -> Result<Vec<PathBuf>, DatasetError> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(d) = stack.pop() {
        let rd = match std::fs::read_dir(&d) {
            Ok(rd) => rd,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => return Err(DatasetError::io(&d, e)),
        };
        for entry in rd {
            let entry = entry.map_err(|e| DatasetError::io(&d, e))?;
            let ft = entry.file_type().map_err(|e| DatasetError::io(&d, e))?;
            if ft.is_dir() {
                stack.push(entry.path());
            } else if ft.is_file() {
                out.push(entry.path());
            }
        }
    }
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use object_store::memory::InMemory;
    use object_store::{
        CopyOptions, GetOptions, GetResult, ListResult, MultipartUpload, ObjectMeta,
        PutMultipartOptions, PutOptions, PutResult,
    };

    /// An in-memory store that records each PUT and DELETE, in order.
    #[derive(Debug, Default)]
    struct Recording {
        inner: InMemory,
        log: Arc<Mutex<Vec<String>>>,
    }

    impl std::fmt::Display for Recording {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("Recording")
        }
    }

    #[async_trait::async_trait]
    impl ObjectStore for Recording {
        async fn put_opts(
            &self,
            location: &Key,
            payload: PutPayload,
            opts: PutOptions,
        ) -> object_store::Result<PutResult> {
            self.log.lock().unwrap().push(format!("put {location}"));
            self.inner.put_opts(location, payload, opts).await
        }
        async fn put_multipart_opts(
            &self,
            location: &Key,
            opts: PutMultipartOptions,
        ) -> object_store::Result<Box<dyn MultipartUpload>> {
            self.inner.put_multipart_opts(location, opts).await
        }
        async fn get_opts(
            &self,
            location: &Key,
            options: GetOptions,
        ) -> object_store::Result<GetResult> {
            self.inner.get_opts(location, options).await
        }
        fn delete_stream(
            &self,
            locations: futures::stream::BoxStream<'static, object_store::Result<Key>>,
        ) -> futures::stream::BoxStream<'static, object_store::Result<Key>> {
            let log = Arc::clone(&self.log);
            let logged = locations.inspect(move |k| {
                if let Ok(k) = k {
                    log.lock().unwrap().push(format!("delete {k}"));
                }
            });
            self.inner.delete_stream(logged.boxed())
        }
        fn list(
            &self,
            prefix: Option<&Key>,
        ) -> futures::stream::BoxStream<'static, object_store::Result<ObjectMeta>> {
            self.inner.list(prefix)
        }
        async fn list_with_delimiter(
            &self,
            prefix: Option<&Key>,
        ) -> object_store::Result<ListResult> {
            self.inner.list_with_delimiter(prefix).await
        }
        async fn copy_opts(
            &self,
            from: &Key,
            to: &Key,
            options: CopyOptions,
        ) -> object_store::Result<()> {
            self.inner.copy_opts(from, to, options).await
        }
    }

    fn write(root: &Path, rel: &str, bytes: &[u8]) {
        let p = root.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, bytes).unwrap();
    }

    /// A finalized copy's three files: one chunk file, the manifest, `_SUCCESS`. Returns the
    /// chunk file's path in the dataset.
    fn finalized(root: &Path) -> &'static str {
        let part = "data/cases/part-s0000-of-0001-c00000.parquet";
        for (rel, b) in [
            (part, &b"one"[..]),
            ("manifest.json", b"{}"),
            ("_SUCCESS", b"h\n"),
        ] {
            write(root, rel, b);
        }
        part
    }

    fn taken(store: &Recording) -> Vec<String> {
        std::mem::take(&mut *store.log.lock().unwrap())
    }

    #[test]
    fn sync_puts_the_data_then_the_manifest_then_deletes_and_success_last() {
        let dir = tempfile::tempdir().unwrap();
        let store = Arc::new(Recording::default());
        let r = Remote::with_store("mem://b/p", store.clone(), "p/ds", dir.path()).unwrap();
        let part = finalized(dir.path());
        write(dir.path(), ".lock", b"");
        write(dir.path(), ".staging/.x.tmp", b"half");
        r.sync().unwrap();
        assert_eq!(
            taken(&store),
            [
                "delete p/ds/_SUCCESS".to_string(),
                format!("put p/ds/{part}"),
                "put p/ds/manifest.json".into(),
                "put p/ds/_SUCCESS".into(),
            ],
            "hidden files stay in the copy"
        );
        // Nothing changed: nothing is sent.
        assert_eq!(r.sync().unwrap().files, 0);
        assert!(taken(&store).is_empty());
        // A compaction: a new file and manifest, the chunk file gone.
        std::fs::remove_file(dir.path().join(part)).unwrap();
        write(
            dir.path(),
            "data/cases/fault_kind=none/part-00000.parquet",
            b"all",
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
        write(dir.path(), "manifest.json", b"{\"compacted\": true}");
        let m = r.sync().unwrap();
        assert_eq!((m.files, m.removed), (2, 1));
        assert_eq!(
            taken(&store),
            [
                "delete p/ds/_SUCCESS".to_string(),
                "put p/ds/data/cases/fault_kind=none/part-00000.parquet".into(),
                "put p/ds/manifest.json".into(),
                format!("delete p/ds/{part}"),
                "put p/ds/_SUCCESS".into(),
            ]
        );
        // A second copy sees exactly the store's files.
        let other = tempfile::tempdir().unwrap();
        let r2 = Remote::with_store("mem://b/p", store.clone(), "p/ds", other.path()).unwrap();
        let pulled = r2.pull(|_| true).unwrap();
        assert_eq!((pulled.files, pulled.removed), (3, 0));
        let names = |d: &Path| -> Vec<String> {
            let mut v: Vec<String> = walk(d)
                .unwrap()
                .iter()
                .filter_map(|p| r.rel(&dir.path().join(p.strip_prefix(d).unwrap())))
                .collect();
            v.sort();
            v
        };
        assert_eq!(names(other.path()), names(dir.path()));
        assert_eq!(
            std::fs::read(other.path().join("manifest.json")).unwrap(),
            b"{\"compacted\": true}"
        );
        // Pulled again: nothing downloaded (same ETags), a file the store lost is removed.
        assert_eq!(r2.pull(|_| true).unwrap().files, 0);
        r.rt.block_on(store.inner.delete(&Key::parse("p/ds/_SUCCESS").unwrap()))
            .unwrap();
        let p = r2.pull(|_| true).unwrap();
        assert_eq!((p.files, p.removed), (0, 1));
        assert!(!other.path().join("_SUCCESS").exists());
    }

    #[test]
    fn an_object_the_copy_never_saw_is_not_deleted() {
        let dir = tempfile::tempdir().unwrap();
        let store = Arc::new(Recording::default());
        let theirs = Key::parse("ds/data/cases/part-s0001-of-0002-c00000.parquet").unwrap();
        let r = Remote::with_store("mem://b", store.clone(), "ds", dir.path()).unwrap();
        r.rt.block_on(store.inner.put(&theirs, PutPayload::from_static(b"x")))
            .unwrap();
        // Shard 0's pull leaves shard 1's file in the store only.
        r.pull(|rel| of_shard(rel, 0, 2)).unwrap();
        assert!(!dir.path().join("data/cases").exists());
        let mine = dir
            .path()
            .join("data/cases/part-s0000-of-0002-c00000.parquet");
        write(
            dir.path(),
            "data/cases/part-s0000-of-0002-c00000.parquet",
            b"y",
        );
        r.put(&mine, b"y").unwrap();
        // Written by another machine after this copy's pull: never seen, never deleted.
        let later = Key::parse("ds/data/cases/part-s0001-of-0002-c00001.parquet").unwrap();
        r.rt.block_on(store.inner.put(&later, PutPayload::from_static(b"z")))
            .unwrap();
        std::fs::remove_file(&mine).unwrap();
        r.remove(&mine).unwrap();
        r.remove(
            &dir.path()
                .join("data/cases/part-s0001-of-0002-c00000.parquet"),
        )
        .unwrap();
        r.sync().unwrap();
        let log = taken(&store);
        assert!(!log.iter().any(|l| l.contains("s0001")), "{log:?}");
        assert!(
            log.iter()
                .any(|l| l == "delete ds/data/cases/part-s0000-of-0002-c00000.parquet")
        );
        assert!(r.rt.block_on(store.inner.head(&theirs)).is_ok());
        assert!(r.rt.block_on(store.inner.head(&later)).is_ok());
        let mine_key = Key::parse("ds/data/cases/part-s0000-of-0002-c00000.parquet").unwrap();
        assert!(r.rt.block_on(store.inner.head(&mine_key)).is_err());
    }

    #[test]
    fn success_only_beside_the_files_it_vouches_for() {
        let dir = tempfile::tempdir().unwrap();
        let store = Arc::new(Recording::default());
        let r = Remote::with_store("mem://b", store.clone(), "ds", dir.path()).unwrap();
        finalized(dir.path());
        // Only the dataset's files move: a cached index and a user's note stay in the copy.
        write(dir.path(), "signatures.rfidx", b"index");
        write(dir.path(), "notes.txt", b"mine");
        r.sync().unwrap();
        let log = taken(&store);
        assert_eq!(log.len(), 4, "{log:?}");
        // Another machine adds a file between this copy's pull and its upload: no _SUCCESS.
        let extra = Key::parse("ds/data/cases/part-s0000-of-0001-c00001.parquet").unwrap();
        r.rt.block_on(store.inner.put(&extra, PutPayload::from_static(b"new")))
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(5));
        write(dir.path(), "manifest.json", b"{\"again\": 1}");
        let e = r.sync().unwrap_err().to_string();
        assert!(e.contains("changed") && e.contains("c00001"), "{e}");
        let success = Key::parse("ds/_SUCCESS").unwrap();
        assert!(r.rt.block_on(store.inner.head(&success)).is_err());
        // A directory marker (an empty object named like a directory) is not a file.
        let marker = Key::parse("ds/data").unwrap();
        r.rt.block_on(store.inner.put(&marker, PutPayload::from_static(b"")))
            .unwrap();
        let other = tempfile::tempdir().unwrap();
        let r2 = Remote::with_store("mem://b", store.clone(), "ds", other.path()).unwrap();
        r2.pull(|_| true).unwrap();
        assert!(other.path().join("data/cases").is_dir());
        assert!(!other.path().join("signatures.rfidx").exists());
    }

    #[test]
    fn the_copy_lock_is_exclusive_or_shared_by_shards() {
        use super::super::lock::mirror;
        let dir = tempfile::tempdir().unwrap();
        let a = mirror(dir.path(), true, "shard 0").unwrap();
        let b = mirror(dir.path(), true, "shard 1").unwrap();
        let e = mirror(dir.path(), false, "reader").unwrap_err();
        assert!(e.to_string().contains("in use"), "{e}");
        drop((a, b));
        let _x = mirror(dir.path(), false, "finalize").unwrap();
        let e = mirror(dir.path(), true, "shard 2").unwrap_err();
        assert!(e.to_string().contains("finalize"), "{e}");
    }

    #[test]
    fn a_store_builds_its_https_client() {
        // The client of an https endpoint (its TLS configuration included) is built before
        // any request is made.
        store_of("s3://bucket/some/dataset", "s3").unwrap();
    }

    #[test]
    fn urls_and_shards() {
        for u in [
            "s3://b/x",
            "S3://b",
            "gs://b/p/q",
            "az://c/d",
            "abfss://c@a.dfs/p",
        ] {
            assert!(is_url(u), "{u}");
        }
        for u in ["file:///tmp/x", "http://h/p", "/tmp/s3://x", "s3:/b"] {
            assert!(!is_url(u), "{u}");
        }
        assert_eq!(
            split_url("s3://b/runs/smoke/").unwrap(),
            ("s3".into(), "b".into(), "runs/smoke".into())
        );
        // The container is part of the copy's path: two containers of one account, two copies.
        assert_eq!(
            split_url("abfss://c@acct.dfs.core.windows.net/p")
                .unwrap()
                .1,
            "c@acct.dfs.core.windows.net"
        );
        for bad in ["s3://", "s3:///x", "s3://b/../x", "s3://b//x", "s3://b/./x"] {
            assert!(split_url(bad).is_err(), "{bad}");
        }
        let c = "data/cases/part-s0001-of-0004-c00002.parquet";
        assert!(of_shard(c, 1, 4) && !of_shard(c, 0, 4) && !of_shard(c, 1, 2));
        assert!(of_shard(c, 0, 1), "an unsharded run owns every chunk file");
        for other in [
            "manifest.json",
            "_SUCCESS",
            "data/deltas/part-00000.parquet",
        ] {
            assert!(of_shard(other, 3, 4), "{other}");
        }
        // Readers fetch cases, harmonics and the files beside data/, nothing else.
        for (rel, read) in [
            (c, true),
            ("data/harmonics/fault_kind=tab/part-00000.parquet", true),
            ("manifest.json", true),
            ("calibration.toml", true),
            ("data/histories/part-s0000-of-0001-c00000.parquet", false),
            ("data/features/part-00000.parquet", false),
            ("data/deltas/part-00000.parquet", false),
        ] {
            assert_eq!(read_by_readers(rel), read, "{rel}");
        }
    }
}
