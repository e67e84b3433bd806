//! The Parquet dataset a campaign writes: tables, their columns, file layout and metadata.
//!
//! Layout of a run directory `OUT/NAME/`:
//!
//! ```text
//! OUT/NAME/data/cases/part-s0000-of-0001-c00000.parquet      one row per case
//! OUT/NAME/data/harmonics/part-s0000-of-0001-c00000.parquet  long table of harmonics
//! OUT/NAME/data/histories/...                                 only with [output] histories
//! OUT/NAME/data/deltas/part-00000.parquet                     derived by finalize: faulted - baseline
//! OUT/NAME/data/features/part-00000.parquet                   derived by finalize: one wide row per case
//! OUT/NAME/manifest.json, OUT/NAME/_SUCCESS                   written by finalize
//! OUT/NAME/README.md                                          dataset card, written by finalize
//! OUT/NAME/.staging/                                          staging files, renamed into data/
//! OUT/NAME/.lock, OUT/NAME/.lock.sSSSS-of-NNNN                advisory locks ([`lock`])
//! ```
//!
//! `data/` holds only `.parquet` files, so `read_parquet('OUT/NAME/data/cases/*.parquet')`
//! (DuckDB), `pl.scan_parquet` (Polars) and `pyarrow.dataset` read it as it is. A file is
//! chunk `c` of shard `s` of `n`: the shard's cases in plan order, `cases_per_file` at a time,
//! so its name and its content (wall times aside) depend only on the campaign and the shard
//! count: a retried or duplicated task overwrites a file with the same content.
//!
//! Every page of every file carries a CRC-32 ([`checksum`]), which every read verifies;
//! `manifest.json` holds each file's SHA-256, which `finalize --verify` checks
//! ([`finalize::verify`]). A failing finalize leaves neither `_SUCCESS` nor `manifest.json`,
//! so `_SUCCESS` always means the files were checked as they are ([`is_complete`]).
//!
//! Each table's columns are defined once, in [`tables`]; `schemas/*.md` documents them and a
//! test checks that the files' Arrow schema is the documented one.

pub mod card;
pub mod checksum;
pub mod compact;
pub mod derived;
pub mod finalize;
pub mod io;
pub mod lock;
pub mod read;
pub mod remote;
pub mod rows;
pub mod schema1;
pub mod tables;

use std::path::{Path, PathBuf};

/// Version of the table schemas; additive changes only within a version. Files of version 1
/// are still read ([`schema1`]).
pub const SCHEMA_VERSION: &str = "2";

/// The conventions, stored in every file's metadata.
pub const CONVENTIONS: &str = "rotation counter-clockwise from above; psi = 0 with blade 1 over the tail; \
blade k at psi + 2 pi (k-1)/Nb; hub frame x aft, y starboard, z up; harmonics X = X0 + \
sum(Xnc cos n psi + Xns sin n psi), magnitude = hypot(Xnc, Xns), phase_deg = atan2(Xns, Xnc); \
tip flap positive up, lag positive toward the leading edge, torsion positive nose up; units: \
forces lb, moments lb-in, tip displacements in, angles deg";

/// The tables of a dataset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Table {
    Cases,
    Harmonics,
    Histories,
}

impl Table {
    pub const ALL: [Table; 3] = [Table::Cases, Table::Harmonics, Table::Histories];
    pub fn name(self) -> &'static str {
        match self {
            Table::Cases => "cases",
            Table::Harmonics => "harmonics",
            Table::Histories => "histories",
        }
    }
}

/// Where a run's files live.
#[derive(Clone, Debug)]
pub struct Layout {
    /// `OUT/NAME`.
    pub root: PathBuf,
    /// The object store the directory mirrors ([`remote`]): every file installed in it is
    /// uploaded, every file removed from it deleted there.
    pub remote: Option<std::sync::Arc<remote::Remote>>,
}

impl Layout {
    pub fn new(out: &Path, campaign: &str) -> Self {
        Layout::at(&out.join(campaign))
    }
    /// The run directory `root` itself.
    pub fn at(root: &Path) -> Self {
        Layout {
            root: root.to_path_buf(),
            remote: None,
        }
    }
    /// The local copy of an object-store dataset, which the store follows.
    pub fn mirrored(remote: std::sync::Arc<remote::Remote>) -> Self {
        Layout {
            root: remote.root().to_path_buf(),
            remote: Some(remote),
        }
    }
    /// Removes the file `p` of the directory if it is there (and its object, when mirrored);
    /// a directory in its place is an error, not removed.
    pub fn remove(&self, p: &Path) -> Result<(), io::DatasetError> {
        io::remove_if_present(p)?;
        match &self.remote {
            Some(r) => r.remove(p),
            None => Ok(()),
        }
    }
    pub fn data(&self) -> PathBuf {
        self.root.join("data")
    }
    pub fn table_dir(&self, t: Table) -> PathBuf {
        self.data().join(t.name())
    }
    /// The directory of a table derived at finalize ([`derived`]).
    pub fn derived_dir(&self, d: derived::Derived) -> PathBuf {
        self.data().join(d.name())
    }
    /// The dataset card (`README.md`, which Hugging Face `datasets` reads), written by finalize.
    pub fn card(&self) -> PathBuf {
        self.root.join("README.md")
    }
    pub fn staging(&self) -> PathBuf {
        self.root.join(".staging")
    }
    pub fn manifest(&self) -> PathBuf {
        self.root.join("manifest.json")
    }
    pub fn success(&self) -> PathBuf {
        self.root.join("_SUCCESS")
    }
    /// The file of chunk `chunk` of shard `shard` of `count` in table `t`.
    pub fn part(&self, t: Table, chunk: ChunkId) -> PathBuf {
        self.table_dir(t).join(chunk.file_name())
    }
}

/// Whether the dataset at `dir` (a run directory `OUT/NAME`, or its `data/`) was finalized:
/// its `_SUCCESS` is a file. One without may be partial, or its files may have changed since.
pub fn is_complete(dir: &Path) -> bool {
    let root = if !dir.join("data").is_dir() && dir.file_name().is_some_and(|n| n == "data") {
        dir.parent().unwrap_or(dir)
    } else {
        dir
    };
    root.join("_SUCCESS").is_file()
}

/// One file's place in the run: shard `shard` of `shard_count`, chunk `chunk`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ChunkId {
    pub shard: usize,
    pub shard_count: usize,
    pub chunk: usize,
}

impl ChunkId {
    pub fn file_name(&self) -> String {
        format!(
            "part-s{:04}-of-{:04}-c{:05}.parquet",
            self.shard, self.shard_count, self.chunk
        )
    }
    /// Whether the chunk belongs to shard `index` of `count`, as the shard's run owns files:
    /// an unsharded run (`count` 1) owns every chunk of the directory, including those of an
    /// earlier sharded layout.
    pub fn owned_by(&self, index: usize, count: usize) -> bool {
        count == 1 || (self.shard == index && self.shard_count == count)
    }
    /// Parses a file name written by [`ChunkId::file_name`].
    pub fn parse(name: &str) -> Option<Self> {
        let rest = name.strip_prefix("part-s")?.strip_suffix(".parquet")?;
        let (s, rest) = rest.split_once("-of-")?;
        let (n, c) = rest.split_once("-c")?;
        let id = ChunkId {
            shard: s.parse().ok()?,
            shard_count: n.parse().ok()?,
            chunk: c.parse().ok()?,
        };
        (id.file_name() == name).then_some(id)
    }
}

/// A chunk: its id and the cases it holds, as positions `first..first + len` within its shard
/// (position `j` of shard `s` of `n` is case `s + j n` of the plan).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChunkSpan {
    pub id: ChunkId,
    pub first: usize,
    pub len: usize,
}

impl ChunkSpan {
    /// Plan indices of the chunk's cases, in order.
    pub fn indices(&self) -> impl Iterator<Item = usize> + use<> {
        let (s, n, first) = (self.id.shard, self.id.shard_count, self.first);
        (0..self.len).map(move |j| s + (first + j) * n)
    }
}

/// Number of cases of shard `shard` of `count` when the plan has `total` cases.
pub fn shard_size(total: usize, shard: usize, count: usize) -> usize {
    if shard >= total {
        0
    } else {
        (total - shard).div_ceil(count.max(1))
    }
}

/// The chunks of shard `shard` of `count`, `per_file` cases each (the last one shorter).
pub fn shard_chunks(total: usize, shard: usize, count: usize, per_file: usize) -> Vec<ChunkSpan> {
    let m = shard_size(total, shard, count);
    let k = per_file.max(1);
    (0..m.div_ceil(k))
        .map(|c| ChunkSpan {
            id: ChunkId {
                shard,
                shard_count: count,
                chunk: c,
            },
            first: c * k,
            len: k.min(m - c * k),
        })
        .collect()
}

/// The code version stored in files: the crate version and, when the build saw a git checkout,
/// the commit.
pub fn code_version() -> (String, Option<&'static str>) {
    (
        env!("CARGO_PKG_VERSION").to_string(),
        option_env!("ROTORFAULT_GIT_COMMIT").filter(|s| !s.is_empty()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunk_names_round_trip() {
        let c = ChunkId {
            shard: 3,
            shard_count: 4,
            chunk: 12,
        };
        assert_eq!(c.file_name(), "part-s0003-of-0004-c00012.parquet");
        assert_eq!(ChunkId::parse(&c.file_name()), Some(c));
        assert_eq!(ChunkId::parse("part-s3-of-4-c12.parquet"), None);
        assert_eq!(
            ChunkId::parse(".part-s0003-of-0004-c00012.parquet.tmp"),
            None
        );
    }
}
