//! Datasets of schema version 1 (`tests/data/schema1/`, written by the last build of that
//! version): read, verified and diagnosed from as they are, never mixed with version 2 by a run,
//! and rewritten by `finalize --compact` into exactly what a run of this build writes.

use std::path::{Path, PathBuf};

use arrow_array::RecordBatch;
use arrow_select::concat::concat_batches;

use crate::util::{diagnose_json, repo, rf, run_campaign, run_campaign_ok, tempdir};
use rotorfault::dataset::io::{self, keys};
use rotorfault::dataset::{SCHEMA_VERSION, Table, read, schema1, tables};

/// A copy of the version-1 dataset in `dir` (`dir/schema1`), and its campaign file.
fn version_1(dir: &Path) -> (PathBuf, PathBuf) {
    let root = dir.join("schema1");
    crate::util::copy_tree(&repo("tests/data/schema1/schema1"), &root);
    let campaign = dir.join("schema1.toml");
    std::fs::copy(repo("tests/data/schema1/schema1.toml"), &campaign).unwrap();
    (root, campaign)
}

/// The same campaign run by this build, into `dir/fresh/schema1`.
fn version_2(dir: &Path, campaign: &Path) -> PathBuf {
    run_campaign_ok(campaign, &dir.join("fresh"), "schema1")
}

fn version_of(p: &Path, t: Table) -> String {
    io::facts(p, t)
        .unwrap()
        .get(keys::SCHEMA_VERSION)
        .unwrap()
        .to_string()
}

#[test]
fn a_version_1_dataset_is_read_as_version_2_rows_verified_and_diagnosed_from() {
    let dir = tempdir();
    let (old, campaign) = version_1(dir.path());
    let new = version_2(dir.path(), &campaign);
    let first = old.join("data/cases/part-s0000-of-0001-c00000.parquet");
    assert_eq!(version_of(&first, Table::Cases), schema1::VERSION);
    // The file's own schema is version 1's (which the reader checks exactly)...
    let f = std::fs::File::open(&first).unwrap();
    let b = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
    assert_eq!(b.schema().fields(), schema1::schema(Table::Cases).fields());
    // ...and what the library reads from it is what it reads from this build's run.
    assert_eq!(read::cases(&old).unwrap(), read::cases(&new).unwrap());
    assert_eq!(
        read::harmonics(&old).unwrap(),
        read::harmonics(&new).unwrap()
    );
    for t in Table::ALL {
        let p = old.join(format!(
            "data/{}/part-s0000-of-0001-c00001.parquet",
            t.name()
        ));
        for b in io::read(&p, t).unwrap() {
            let want = tables::schema(t);
            assert_eq!(b.schema().fields(), want.fields(), "{}", t.name());
        }
    }
    let (code, out, err) = rf(&["finalize", "--verify", old.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{out}{err}");
    let map = |d: &Path| {
        let (code, out, err) = rf(&["featuremap", d.to_str().unwrap()]);
        assert_eq!(code, Some(0), "{err}");
        out
    };
    assert_eq!(map(&old), map(&new));
    // A hand-written record at the datasets' regime is diagnosed alike against both (the
    // signature index of each built from its own files).
    let record = dir.path().join("record.json");
    std::fs::write(&record, RECORD).unwrap();
    assert_eq!(diagnose_json(&record, &old), diagnose_json(&record, &new));
}

/// A hover record of 1/rev vibration and a blade out of track, at the fixture's weight.
const RECORD: &str = r#"{
  "rotor": "sh60",
  "weight_lb": 16000,
  "regimes": [{
    "regime": "hover",
    "vibration": [
      {"sensor": "copilot_vertical", "harmonic": 1, "magnitude_in_s": 0.3, "phase_clock": "4:55"},
      {"sensor": "pilot_vertical", "harmonic": 1, "magnitude_in_s": 0.3, "phase_clock": "1:31"}
    ],
    "track": [
      {"blade": 1, "flap_mm": 12, "lag_mm": -8},
      {"blade": 2, "flap_mm": -4, "lag_mm": 3},
      {"blade": 3, "flap_mm": -4, "lag_mm": 3},
      {"blade": 4, "flap_mm": -4, "lag_mm": 2}
    ]
  }]
}"#;

/// Every compacted file of table directory `dir`, by its name under the directory, read with
/// the library (so version-2 types), the `wall_time_s` column left out.
fn compacted(dir: &Path, t: Table) -> Vec<(String, RecordBatch)> {
    let mut out = Vec::new();
    for p in io::table_files(dir).unwrap() {
        let name = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
        assert_eq!(version_of(&p, t), SCHEMA_VERSION, "{name}");
        let batches = io::read(&p, t).unwrap();
        let all = concat_batches(&batches[0].schema(), &batches).unwrap();
        let keep: Vec<usize> = (0..all.num_columns())
            .filter(|&i| all.schema().field(i).name() != "wall_time_s")
            .collect();
        out.push((name, all.project(&keep).unwrap()));
    }
    out
}

/// The batches of a derived table's one file, read with the parquet crate.
fn derived(root: &Path, name: &str) -> Vec<RecordBatch> {
    let f = std::fs::File::open(root.join(format!("data/{name}/part-00000.parquet"))).unwrap();
    parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f)
        .unwrap()
        .build()
        .unwrap()
        .map(Result::unwrap)
        .collect()
}

#[test]
fn finalize_compact_rewrites_a_version_1_dataset_as_this_build_writes_it() {
    let dir = tempdir();
    let (old, campaign) = version_1(dir.path());
    let new = version_2(dir.path(), &campaign);
    // Finalized as it is first: the run tables stay version 1, the derived ones are this
    // build's, and the manifest says which is which.
    let (code, _, err) = rf(&["finalize", old.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let manifest = |root: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(root.join("manifest.json")).unwrap()).unwrap()
    };
    let m = manifest(&old);
    assert_eq!(m["schema_version"], "1");
    assert_eq!(m["tables"]["cases"]["schema_version"], "1");
    assert_eq!(m["tables"]["features"]["schema_version"], SCHEMA_VERSION);
    let card = std::fs::read_to_string(old.join("README.md")).unwrap();
    assert!(
        card.contains("schema version 1:") && card.contains("are schema version 1, whose types"),
        "the card says which version the files are"
    );
    for d in ["deltas", "features"] {
        assert_eq!(derived(&old, d), derived(&new, d), "{d}");
    }
    for root in [&old, &new] {
        let (code, _, err) = rf(&["finalize", root.to_str().unwrap(), "--compact"]);
        assert_eq!(code, Some(0), "{err}");
    }
    assert_eq!(manifest(&old)["schema_version"], SCHEMA_VERSION);
    let p = &io::table_files(&old.join("data/cases")).unwrap()[0];
    let (version, _) = rotorfault::dataset::code_version();
    let facts = io::facts(p, Table::Cases).unwrap();
    assert!(
        facts
            .get(keys::REWRITTEN_BY)
            .is_some_and(|v| v.starts_with(&version)),
        "a compacted file names the build that rewrote it"
    );
    assert_eq!(facts.get(keys::CRATE_VERSION), Some("0.1.0"));
    for t in Table::ALL {
        let a = compacted(&old.join("data").join(t.name()), t);
        let b = compacted(&new.join("data").join(t.name()), t);
        assert!(!a.is_empty());
        // Histories: 180 series (10 cases x (6 hub + 4 blades x 3 tip)), not 180 x 72 rows.
        if t == Table::Histories {
            let rows: usize = a.iter().map(|(_, b)| b.num_rows()).sum();
            assert_eq!(rows, 180);
        }
        assert_eq!(a, b, "{}", t.name());
    }
    for d in ["deltas", "features"] {
        assert_eq!(derived(&old, d), derived(&new, d), "{d}");
    }
    let (code, out, err) = rf(&["finalize", "--verify", old.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{out}{err}");
}

#[test]
fn a_run_does_not_add_version_2_files_to_a_version_1_dataset() {
    let dir = tempdir();
    let (old, campaign) = version_1(dir.path());
    let before: Vec<(PathBuf, Vec<u8>)> = io::table_files(&old.join("data/cases"))
        .unwrap()
        .into_iter()
        .map(|p| (p.clone(), std::fs::read(&p).unwrap()))
        .collect();
    // Remove one chunk, as an interrupted run would have left it: resume must still refuse.
    std::fs::remove_file(old.join("data/harmonics/part-s0000-of-0001-c00002.parquet")).unwrap();
    let out = dir.path();
    let (code, _, err) = run_campaign(&campaign, out, &["--resume"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("schema version 1") && err.contains("--force"),
        "{err}"
    );
    for (p, bytes) in &before {
        assert_eq!(&std::fs::read(p).unwrap(), bytes, "{}", p.display());
    }
    // --force starts again, in this build's version.
    let (code, _, err) = run_campaign(&campaign, out, &["--force"]);
    assert_eq!(code, Some(0), "{err}");
    for t in Table::ALL {
        for p in io::table_files(&old.join("data").join(t.name())).unwrap() {
            assert_eq!(version_of(&p, t), SCHEMA_VERSION, "{}", p.display());
        }
    }
}

#[test]
fn a_file_of_an_unknown_schema_version_is_refused_by_name() {
    let dir = tempdir();
    let (old, _) = version_1(dir.path());
    // The footer's version key rewritten in place (same length: "1" to "9").
    let p = old.join("data/cases/part-s0000-of-0001-c00000.parquet");
    let mut bytes = std::fs::read(&p).unwrap();
    let key = b"rotorfault.schema_version";
    let at = bytes
        .windows(key.len())
        .position(|w| w == key)
        .expect("the key is in the footer");
    let value = bytes[at + key.len()..]
        .iter()
        .position(|&b| b == b'1')
        .unwrap()
        + at
        + key.len();
    bytes[value] = b'9';
    std::fs::write(&p, &bytes).unwrap();
    let e = io::facts(&p, Table::Cases).unwrap_err().to_string();
    assert!(
        e.contains("schema version \"9\"") && e.contains("reads versions 1 and 2"),
        "{e}"
    );
}

/// `t` with every field's metadata left out, nested fields' too.
fn bare(t: &arrow_schema::DataType) -> arrow_schema::DataType {
    use arrow_schema::{DataType, Field};
    let field = |f: &Field| Field::new(f.name(), bare(f.data_type()), f.is_nullable());
    match t {
        DataType::List(f) => DataType::List(std::sync::Arc::new(field(f))),
        DataType::Struct(fs) => DataType::Struct(fs.iter().map(|f| field(f)).collect()),
        t => t.clone(),
    }
}

#[test]
fn a_file_whose_descriptions_differ_is_still_this_version_and_reads_with_the_current_ones() {
    let dir = tempdir();
    let (_, campaign) = version_1(dir.path());
    let new = version_2(dir.path(), &campaign);
    let p = new.join("data/cases/part-s0000-of-0001-c00000.parquet");
    let f = std::fs::File::open(&p).unwrap();
    let b = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
    let meta: Vec<_> = b
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .unwrap()
        .iter()
        .filter(|kv| kv.key.starts_with("rotorfault."))
        .cloned()
        .collect();
    let batches: Vec<RecordBatch> = b.build().unwrap().map(Result::unwrap).collect();
    // The same columns, written by a tool that keeps no field metadata (or an older wording).
    let fields: Vec<arrow_schema::Field> = batches[0]
        .schema()
        .fields()
        .iter()
        .map(|f| arrow_schema::Field::new(f.name(), bare(f.data_type()), f.is_nullable()))
        .collect();
    let schema = std::sync::Arc::new(arrow_schema::Schema::new(fields));
    let stripped: Vec<RecordBatch> = batches
        .iter()
        .map(|b| tables::conform(b.clone(), &schema).unwrap())
        .collect();
    assert!(stripped[0].schema().field(0).metadata().is_empty());
    let bytes = io::encode_batches(
        "cases",
        schema,
        stripped.into_iter().map(Ok::<_, io::DatasetError>),
        meta,
        Vec::new(),
    )
    .unwrap();
    std::fs::write(&p, bytes).unwrap();
    assert_eq!(version_of(&p, Table::Cases), SCHEMA_VERSION);
    let read = io::read(&p, Table::Cases).unwrap();
    assert_eq!(
        read[0].schema().fields(),
        tables::schema(Table::Cases).fields()
    );
    assert_eq!(
        read, batches,
        "the same rows, labelled as the current schema labels them"
    );
}
