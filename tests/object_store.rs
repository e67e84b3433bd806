//! A dataset in an object store (object_store's local-file-system implementation; CI runs the
//! same path against an S3 server in tests/python/check_s3.py): sharded runs from different
//! machines, a lost upload resumed from a third, finalize and compaction synchronised into the
//! store, and a stale copy brought back to the store's dataset.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use object_store::local::LocalFileSystem;
use rotorfault::dataset::remote::{Remote, of_shard};
use rotorfault::dataset::{Layout, finalize};
use rotorfault::runner::{Existing, Shard, run_shard};

/// 2 conditions x 3 cases, 2 per file: shard 0 of 2 has chunks of cases 0, 2 | 4; shard 1
/// of 1, 3 | 5.
const CAMPAIGN: &str = "name = \"os\"\nrotor = \"sh60\"\n[conditions]\nspeed_kt = [0]\nweight_lb = [16000, 18000]\n[[fault]]\nkind = \"moisture\"\nseverity = [1, 2]\nblades = [1]\n[output]\ncases_per_file = 2\n";

/// The non-hidden files under `root`, by their path under it, with their bytes.
fn files(root: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in rd {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
            if rel.split('/').any(|c| c.starts_with('.')) {
                continue;
            }
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

struct Bucket {
    dir: tempfile::TempDir,
    store: Arc<LocalFileSystem>,
}

impl Bucket {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let store = Arc::new(LocalFileSystem::new_with_prefix(dir.path()).unwrap());
        Bucket { dir, store }
    }
    /// A machine's view of the dataset `runs/os`: its own copy at `copy`.
    fn machine(&self, copy: &Path) -> Arc<Remote> {
        Arc::new(
            Remote::with_store("file://bucket/runs/os", self.store.clone(), "runs/os", copy)
                .unwrap(),
        )
    }
    /// The store's files of the dataset.
    fn dataset(&self) -> BTreeMap<String, Vec<u8>> {
        files(&self.dir.path().join("runs/os"))
    }
}

fn chunk_files(f: &BTreeMap<String, Vec<u8>>) -> Vec<&str> {
    f.keys()
        .map(String::as_str)
        .filter(|k| k.contains("/part-s"))
        .collect()
}

#[test]
fn shards_from_several_machines_resume_finalize_and_compact_in_the_store() {
    let c = rotorfault::campaign::parse_str(Path::new("os.toml"), CAMPAIGN).unwrap();
    let bucket = Bucket::new();
    let machines = tempfile::tempdir().unwrap();
    let copy = |m: &str| machines.path().join(m);
    let run = |remote: &Arc<Remote>, index: usize, existing: Existing| {
        remote.pull(|rel| of_shard(rel, index, 2)).unwrap();
        let s = run_shard(
            &c,
            &Layout::mirrored(Arc::clone(remote)),
            Shard { index, count: 2 },
            1,
            existing,
            &|_| {},
        )
        .unwrap();
        remote.save_state().unwrap();
        s
    };

    // Shard 0 on machine A: each file is in the store as soon as the run returns, the same
    // bytes as in A's copy, and nothing else (the lock and staging stay local).
    let a = bucket.machine(&copy("A"));
    assert_eq!(run(&a, 0, Existing::Refuse).ran, 3);
    let store = bucket.dataset();
    assert_eq!(store, files(&copy("A")));
    assert_eq!(chunk_files(&store).len(), 4, "{:?}", store.keys());

    // Shard 1 on machine B, which never sees shard 0's files.
    let b = bucket.machine(&copy("B"));
    assert_eq!(run(&b, 1, Existing::Refuse).ran, 3);
    assert!(files(&copy("B")).keys().all(|k| !k.contains("s0000")));
    assert_eq!(chunk_files(&bucket.dataset()).len(), 8);

    // B's last chunk lost its cases upload (the process died between the two PUTs): machine
    // C resumes shard 1 from the store and runs that chunk only.
    let lost = "data/cases/part-s0001-of-0002-c00001.parquet";
    std::fs::remove_file(bucket.dir.path().join("runs/os").join(lost)).unwrap();
    let cm = bucket.machine(&copy("C"));
    let s = run(&cm, 1, Existing::Resume);
    assert_eq!((s.kept, s.ran), (2, 1));
    assert!(bucket.dataset().contains_key(lost));

    // A --force rerun of shard 0 on A replaces shard 0's objects only.
    let before = bucket.dataset();
    assert_eq!(run(&a, 0, Existing::Force).ran, 3);
    let after = bucket.dataset();
    assert_eq!(
        before.keys().collect::<Vec<_>>(),
        after.keys().collect::<Vec<_>>()
    );
    for (k, v) in &before {
        if k.contains("s0001") {
            assert_eq!(&after[k], v, "{k}: shard 1's object is untouched");
        }
    }

    // Finalize on machine D: the store gets the copy's dataset, _SUCCESS included.
    let d = bucket.machine(&copy("D"));
    d.pull(|_| true).unwrap();
    finalize::finalize(d.root()).unwrap();
    d.sync().unwrap();
    let finalized = bucket.dataset();
    assert_eq!(finalized, files(&copy("D")));
    for k in [
        "manifest.json",
        "_SUCCESS",
        "README.md",
        "data/features/part-00000.parquet",
    ] {
        assert!(finalized.contains_key(k), "{k}");
    }

    // Compaction on D: no chunk file left in the store, which verifies from a stale copy.
    finalize::finalize_with(
        d.root(),
        finalize::Options {
            derived: true,
            compact: Some(1 << 20),
        },
    )
    .unwrap();
    d.sync().unwrap();
    let compacted = bucket.dataset();
    assert_eq!(compacted, files(&copy("D")));
    assert!(chunk_files(&compacted).is_empty(), "{:?}", compacted.keys());
    assert!(
        compacted
            .keys()
            .any(|k| k.starts_with("data/cases/fault_kind=moisture/"))
    );
    let a2 = bucket.machine(&copy("A"));
    let p = a2.pull(|_| true).unwrap();
    assert!(p.removed >= 4, "A's chunk files go: {p:?}");
    assert_eq!(files(&copy("A")), compacted);
    finalize::verify(a2.root()).unwrap();
}
