//! The campaign runner and its dataset, driven through the real binary: documented schemas,
//! partial failure, kill -9 and resume, shards equal to the unsharded run.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int32Type, Int64Type};
use arrow_array::{Array, RecordBatch};
use arrow_schema::DataType;

use crate::util::{rf, run_campaign};
use rotorfault::dataset::io::{self, keys};
use rotorfault::dataset::{Table, tables};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Every row of a table as column -> value strings, keyed by (case_id, row within case).
/// `skip` columns (wall time) are left out.
fn rows(data: &Path, t: Table, skip: &[&str]) -> BTreeMap<(String, usize), Vec<(String, String)>> {
    let mut out = BTreeMap::new();
    let listing = io::list(&data.join(t.name())).unwrap();
    assert!(listing.strays.is_empty(), "{:?}", listing.strays);
    for p in io::table_files(&data.join(t.name())).unwrap() {
        for b in io::read(&p, t).unwrap() {
            add_rows(&b, skip, &mut out);
        }
    }
    out
}

/// Row `i` of `c` as text (a dictionary's value, not its key; lists and structs spelled out),
/// for the types the dataset's tables have.
fn value_text(c: &dyn Array, i: usize) -> String {
    if c.is_null(i) {
        return "NULL".to_string();
    }
    match c.data_type() {
        DataType::Utf8 => c.as_string::<i32>().value(i).to_string(),
        DataType::Dictionary(..) => {
            let d = c.as_any_dictionary();
            value_text(d.values().as_ref(), d.normalized_keys()[i])
        }
        DataType::Int32 => c.as_primitive::<Int32Type>().value(i).to_string(),
        DataType::Int64 => c.as_primitive::<Int64Type>().value(i).to_string(),
        DataType::Float64 => c.as_primitive::<Float64Type>().value(i).to_string(),
        DataType::List(_) => {
            let v = c.as_list::<i32>().value(i);
            let items: Vec<String> = (0..v.len()).map(|k| value_text(v.as_ref(), k)).collect();
            format!("[{}]", items.join(", "))
        }
        DataType::Struct(fields) => {
            let s = c.as_struct();
            let items: Vec<String> = fields
                .iter()
                .zip(s.columns())
                .map(|(f, col)| format!("{}: {}", f.name(), value_text(col.as_ref(), i)))
                .collect();
            format!("{{{}}}", items.join(", "))
        }
        t => panic!("no text for a {t} column"),
    }
}

fn add_rows(
    b: &RecordBatch,
    skip: &[&str],
    out: &mut BTreeMap<(String, usize), Vec<(String, String)>>,
) {
    let schema = b.schema();
    let ids = b.column_by_name("case_id").unwrap();
    for i in 0..b.num_rows() {
        let id = value_text(ids, i);
        let mut vals = Vec::new();
        for (f, c) in schema.fields().iter().zip(b.columns()) {
            if skip.contains(&f.name().as_str()) {
                continue;
            }
            let v = if c.is_null(i) {
                "NULL".to_string()
            } else {
                value_text(c, i)
            };
            vals.push((f.name().clone(), v));
        }
        let k = (0..)
            .find(|k| !out.contains_key(&(id.clone(), *k)))
            .unwrap();
        out.insert((id, k), vals);
    }
}

/// Forward-flight cases at 60-100 kt, a few tens of milliseconds each.
fn forward_campaign(name: &str, per_file: usize) -> String {
    format!(
        r#"name = "{name}"
seed = 3
rotor = "sh60"
[conditions]
speed_kt = [60, 100]
weight_lb = [16000]
[[fault]]
kind = "moisture"
severity = [1, 2, 3]
blades = [1, 2]
[[fault]]
kind = "pitch_link"
unit = "deg"
severity = [-1, 1]
blades = [1, 3]
[[fault]]
kind = "tab"
unit = "in"
severity = [0.015]
[output]
cases_per_file = {per_file}
"#
    )
}

// --- The documented schemas.

/// The `rotorfault.columns` footer key of a file's facts: column name to (type, unit,
/// description).
fn footer_columns(columns: &str) -> BTreeMap<String, (String, String, String)> {
    let v: serde_json::Value = serde_json::from_str(columns).unwrap();
    assert_eq!(v["schema_version"], rotorfault::dataset::SCHEMA_VERSION);
    v["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let s = |k: &str| c[k].as_str().unwrap().to_string();
            (s("name"), (s("type"), s("unit"), s("description")))
        })
        .collect()
}

/// Parses the column table of `schemas/TABLE.md`: (name, type, nullable, unit).
fn documented(t: Table) -> Vec<(String, String, bool, String)> {
    documented_in(t.name())
}

/// Parses the column table of `schemas/NAME.md`: (name, type, nullable, unit).
fn documented_in(name: &str) -> Vec<(String, String, bool, String)> {
    let text = std::fs::read_to_string(root().join(format!("schemas/{name}.md"))).unwrap();
    let mut out = Vec::new();
    let mut in_columns = false;
    for line in text.lines() {
        if line.starts_with("## ") {
            in_columns = line == "## Columns";
            continue;
        }
        if !in_columns || !line.starts_with("| `") {
            continue;
        }
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        let unit = if cells[3] == "-" { "" } else { cells[3] };
        out.push((
            cells[0].trim_matches('`').to_string(),
            cells[1].to_string(),
            match cells[2] {
                "yes" => true,
                "no" => false,
                other => panic!("nullable {other}"),
            },
            unit.to_string(),
        ));
    }
    assert!(!out.is_empty(), "no columns documented for {name}");
    out
}

#[test]
fn written_files_have_the_documented_schema_and_metadata() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(
        dir.path(),
        "h.toml",
        "name = \"h\"\nrotor = \"sh60\"\n[conditions]\nspeed_kt = [0]\nweight_lb = [16000]\n[[fault]]\nkind = \"moisture\"\nseverity = [2.74]\nblades = [1]\n[output]\nhistories = true\n",
    );
    let out = dir.path().join("out");
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(0), "{err}");
    let data = out.join("h/data");
    for t in Table::ALL {
        let doc = documented(t);
        let listing = io::list(&data.join(t.name())).unwrap();
        assert_eq!(listing.parts.len(), 1, "{}", t.name());
        let path = &listing.parts[0].1;
        // The file's Arrow schema, read back with the parquet crate, is the documented one.
        let f = std::fs::File::open(path).unwrap();
        let b = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
        let got: Vec<(String, String, bool)> = b
            .schema()
            .fields()
            .iter()
            .map(|f| {
                (
                    f.name().clone(),
                    tables::type_text(f.data_type()),
                    f.is_nullable(),
                )
            })
            .collect();
        let want: Vec<(String, String, bool)> = doc
            .iter()
            .map(|(n, t, nl, _)| (n.clone(), t.clone(), *nl))
            .collect();
        assert_eq!(got, want, "{}", t.name());
        // Units and meanings: documented = the library's column list = each field's
        // metadata = the footer's column list.
        let facts = io::facts(path, t).unwrap();
        let footer = footer_columns(facts.get(keys::COLUMNS).unwrap());
        assert_eq!(footer.len(), doc.len());
        for (((name, _, _, unit), col), field) in doc
            .iter()
            .zip(tables::columns(t))
            .zip(b.schema().fields().iter())
        {
            assert_eq!(unit, col.unit, "{name}");
            let md = |k: &str| field.metadata().get(k).cloned().unwrap_or_default();
            assert_eq!(
                (md("unit"), md("description")),
                (unit.clone(), col.meaning.to_string()),
                "{name}"
            );
            let (ftype, funit, fdesc) = &footer[name];
            assert_eq!(ftype, &tables::type_text(field.data_type()), "{name}");
            assert_eq!((funit, fdesc), (unit, &col.meaning.to_string()), "{name}");
        }
        assert!(
            facts.get(keys::UNITS).is_none(),
            "units live in rotorfault.columns"
        );
        // Footer metadata.
        assert_eq!(facts.get(keys::SCHEMA_VERSION), Some("2"));
        assert_eq!(facts.get(keys::TABLE), Some(t.name()));
        assert_eq!(facts.get(keys::CAMPAIGN_NAME), Some("h"));
        let text = b
            .metadata()
            .file_metadata()
            .key_value_metadata()
            .unwrap()
            .iter()
            .find(|kv| kv.key == keys::CAMPAIGN)
            .and_then(|kv| kv.value.clone())
            .unwrap();
        assert!(
            text.contains("[[fault]]"),
            "the campaign text is in the footer"
        );
        assert_eq!(
            facts.get(keys::CRATE_VERSION),
            Some(env!("CARGO_PKG_VERSION"))
        );
        assert!(facts.get(keys::CONVENTIONS).unwrap().contains("atan2"));
        assert_eq!(facts.get(keys::SHARD), Some("0"));
        let created = facts.get(keys::CREATED_AT).unwrap_or_default();
        assert!(
            created.len() == 20 && created.starts_with("20") && created.ends_with('Z'),
            "{created:?}"
        );
    }
    // Hover: 2 cases; per case 6 hub x 11 harmonics, 4 blades x (3 tip + 1 pitch link) x 6,
    // 4 stations and combinations of the sh60 airframe x 8 harmonics x (velocity,
    // acceleration), 4 blades x 2 track components.
    assert_eq!(rows(&data, Table::Cases, &[]).len(), 2);
    assert_eq!(
        rows(&data, Table::Harmonics, &[]).len(),
        2 * (66 + 96 + 64 + 8)
    );
    // Only .parquet files in data/, manifest and _SUCCESS beside it.
    assert!(out.join("h/_SUCCESS").exists());
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("h/manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["plan_cases"], 2);
    assert_eq!(m["status_counts"]["converged"], 2);
}

/// A file's fields as (name, type, nullable, unit metadata).
fn fields(path: &Path) -> Vec<(String, String, bool, String)> {
    let f = std::fs::File::open(path).unwrap();
    let b = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
    b.schema()
        .fields()
        .iter()
        .map(|f| {
            let unit = f.metadata().get("unit").cloned().unwrap_or_default();
            (
                f.name().clone(),
                tables::type_text(f.data_type()),
                f.is_nullable(),
                unit,
            )
        })
        .collect()
}

#[test]
fn finalize_derives_the_documented_deltas_and_features_and_a_dataset_card() {
    let dir = tempfile::tempdir().unwrap();
    // 60,000 lb is beyond rotor stall: its baseline and its faulted case fail, so one faulted
    // case has deltas and two rows of features are null.
    let c = write(
        dir.path(),
        "d.toml",
        "name = \"d\"\nrotor = \"sh60\"\n[conditions]\nspeed_kt = [0]\nweight_lb = [16000, 60000]\n[[fault]]\nkind = \"pitch_link\"\nunit = \"deg\"\nseverity = [-1]\nblades = [1]\n[output]\nhistories = true\n",
    );
    let out = dir.path().join("out");
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(1), "{err}");
    let root_d = out.join("d");
    let data = root_d.join("data");
    // deltas: the documented columns, types, nullability and units (field metadata and the
    // footer's units map).
    let deltas = data.join("deltas/part-00000.parquet");
    let got = fields(&deltas);
    assert_eq!(got, documented_in("deltas"));
    let facts = io::facts(
        &data.join("cases/part-s0000-of-0001-c00000.parquet"),
        Table::Cases,
    )
    .unwrap();
    let f = std::fs::File::open(&deltas).unwrap();
    let b = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
    let kv: BTreeMap<String, String> = b
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .unwrap()
        .iter()
        .filter_map(|kv| Some((kv.key.clone(), kv.value.clone()?)))
        .collect();
    assert_eq!(kv[keys::TABLE], "deltas");
    assert_eq!(kv[keys::DERIVED_FROM], "cases,harmonics");
    assert_eq!(
        Some(kv[keys::CAMPAIGN_HASH].as_str()),
        facts.get(keys::CAMPAIGN_HASH)
    );
    let footer = footer_columns(&kv[keys::COLUMNS]);
    for (name, _, _, unit) in documented_in("deltas") {
        assert_eq!(&footer[&name].1, &unit, "{name}");
    }
    // One converged faulted case beside a converged baseline: one row per quantity they have.
    let harmonics_per_case = 66 + 96 + 64 + 8;
    let rows: usize = b.build().unwrap().map(|b| b.unwrap().num_rows()).sum();
    assert_eq!(rows, harmonics_per_case);
    // features: the documented label columns, then Float64 columns with units.
    let got = fields(&data.join("features/part-00000.parquet"));
    let doc = documented_in("features");
    let cases_units: BTreeMap<_, _> = documented(Table::Cases)
        .into_iter()
        .map(|(n, _, _, u)| (n, u))
        .collect();
    for (g, d) in got.iter().zip(&doc) {
        assert_eq!((&g.0, &g.1, g.2), (&d.0, &d.1, d.2));
        assert_eq!(g.3, d.3, "{}", d.0);
        if d.0 != "baseline_case_id" {
            assert_eq!(cases_units[&d.0], d.3, "{}: as in cases", d.0);
        }
    }
    let features = &got[doc.len()..];
    // Hub 6 x (1 mean + 10 x 4), tips 4 x 3 x (1 + 5 x 4), pitch links 4 x (1 + 5 x 4),
    // stations 4 x 8 x 2 units x 4, track 4 x 2.
    assert_eq!(
        features.len(),
        6 * 41 + 12 * 21 + 4 * 21 + 4 * 8 * 2 * 4 + 8
    );
    assert!(
        features
            .iter()
            .all(|f| f.1 == "Float64" && f.2 && !f.3.is_empty())
    );
    assert!(
        features
            .iter()
            .any(|f| f.0 == "hub_mx_1p_mag_lb_in" && f.3 == "lb-in")
    );
    assert!(
        features
            .iter()
            .any(|f| f.0 == "station_pilot_vertical_4p_phase_deg_g")
    );
    // The card names a config per table.
    let card = std::fs::read_to_string(root_d.join("README.md")).unwrap();
    for t in ["cases", "harmonics", "histories", "deltas", "features"] {
        assert!(
            card.contains(&format!(
                "- config_name: {t}\n  data_files: \"data/{t}/*.parquet\""
            )),
            "{t}"
        );
    }
    assert!(card.contains("4 cases, 2 converged, 2 failed"), "{card}");
    // A README.md of the user's own is neither removed nor replaced.
    std::fs::write(root_d.join("README.md"), "my notes\n").unwrap();
    let (code, _, err) = rf(&["finalize", root_d.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(
        std::fs::read_to_string(root_d.join("README.md")).unwrap(),
        "my notes\n"
    );
    std::fs::remove_file(root_d.join("README.md")).unwrap();
    let (code, _, err) = rf(&["finalize", root_d.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    // --no-derived: neither table, nor their configs or manifest entries.
    let (code, stdout, err) = rf(&["finalize", "--no-derived", root_d.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert!(!stdout.contains("deltas"), "{stdout}");
    assert!(!data.join("deltas").exists() && !data.join("features").exists());
    let card = std::fs::read_to_string(root_d.join("README.md")).unwrap();
    assert!(!card.contains("config_name: deltas"));
    let m = std::fs::read_to_string(root_d.join("manifest.json")).unwrap();
    assert!(!m.contains("deltas") && !m.contains("features"));
    let (code, _, err) = rf(&["finalize", "--verify", root_d.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    // A stray file in a derived table's directory: finalize refuses rather than delete it.
    std::fs::create_dir_all(data.join("features")).unwrap();
    std::fs::write(data.join("features/mine.parquet"), b"x").unwrap();
    let (code, _, err) = rf(&["finalize", root_d.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("holds files finalize did not write"), "{err}");
    assert!(data.join("features/mine.parquet").exists());
    assert!(!root_d.join("_SUCCESS").exists());
}

#[test]
fn compaction_partitions_by_fault_kind_and_every_reader_here_sees_the_same_rows() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "k.toml", &forward_campaign("k", 2));
    let out = dir.path().join("out");
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(0), "{err}");
    let root = out.join("k");
    let chunked = dir.path().join("chunked");
    crate::util::copy_tree(&root, &chunked);
    let before_map = rf(&["featuremap", root.to_str().unwrap()]);
    assert_eq!(before_map.0, Some(0), "{}", before_map.2);
    // A compaction killed after writing some compacted files: the chunk files are the data,
    // the stray partition is removed and written again.
    let stray = root.join("data/cases/fault_kind=tab");
    std::fs::create_dir_all(&stray).unwrap();
    std::fs::write(stray.join("part-00000.parquet"), b"half a file").unwrap();
    // 5 kB files: several per partition. Without the derived tables, finalize itself
    // creates nothing in the staging directory, which the run's own finalize removed.
    let (code, stdout, err) = rf(&[
        "finalize",
        root.to_str().unwrap(),
        "--compact",
        "--no-derived",
        "--target-size-mb",
        "0.005",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(stdout.contains("compacted cases into"), "{stdout}");
    let data = root.join("data");
    for t in [Table::Cases, Table::Harmonics] {
        let l = io::list(&data.join(t.name())).unwrap();
        assert!(l.parts.is_empty() && l.strays.is_empty(), "{l:?}");
        assert!(
            l.compacted.len() > 4,
            "{}: {} files",
            t.name(),
            l.compacted.len()
        );
        for p in &l.compacted {
            let kind = p.parent().unwrap().file_name().unwrap().to_string_lossy();
            assert!(kind.starts_with("fault_kind="), "{}", p.display());
        }
        // Our readers: the same rows as the chunked dataset (the partition column from the path).
        assert_eq!(
            rows(&data, t, &[]),
            rows(&chunked.join("data"), t, &[]),
            "{}",
            t.name()
        );
    }
    // The files leave the partition column out and declare their order.
    let first = &io::list(&data.join("cases")).unwrap().compacted[0];
    let f = std::fs::File::open(first).unwrap();
    let b = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
    assert!(b.schema().field_with_name("fault_kind").is_err());
    let sorting = b.metadata().row_group(0).sorting_columns().unwrap().clone();
    let names: Vec<&str> = sorting
        .iter()
        .map(|s| b.schema().field(s.column_idx as usize).name().as_str())
        .collect();
    assert_eq!(names, ["speed_kt", "case_id"]);
    // Cases sorted by speed, then case id, within each file.
    let speeds = rows(&data, Table::Cases, &[]);
    for p in io::list(&data.join("cases")).unwrap().compacted {
        let ids = io::case_ids(&p).unwrap();
        let key = |id: &String| {
            let r = &speeds[&(id.clone(), 0)];
            let s = &r.iter().find(|(k, _)| k == "speed_kt").unwrap().1;
            (s.parse::<f64>().unwrap() as i64, id.clone())
        };
        let keys: Vec<_> = ids.iter().map(key).collect();
        assert!(keys.windows(2).all(|w| w[0] <= w[1]), "{}", p.display());
    }
    // The feature map, the manifest, --verify; a second finalize and a resume are refused.
    let after_map = rf(&["featuremap", root.to_str().unwrap()]);
    assert_eq!(after_map.1, before_map.1);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["partition_by"], "fault_kind");
    assert_eq!(m["tables"]["cases"]["glob"], "data/cases/**/*.parquet");
    let (code, stdout, err) = rf(&["finalize", "--verify", root.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert!(stdout.contains("match manifest.json"), "{stdout}");
    // A compaction killed while removing the chunk files (one left, no _SUCCESS): finalize
    // completes it from its manifest; on a finished one it is a re-check.
    let leftover = data.join("cases/part-s0000-of-0001-c00000.parquet");
    std::fs::copy(
        chunked.join("data/cases/part-s0000-of-0001-c00000.parquet"),
        &leftover,
    )
    .unwrap();
    std::fs::remove_file(root.join("_SUCCESS")).unwrap();
    let manifest_before = std::fs::read(root.join("manifest.json")).unwrap();
    let (code, _, err) = rf(&["finalize", root.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert!(!leftover.exists() && root.join("_SUCCESS").exists());
    assert_eq!(
        std::fs::read(root.join("manifest.json")).unwrap(),
        manifest_before
    );
    let (code, _, err) = rf(&["finalize", root.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    // A compacted file that changed: nothing is removed, the mismatch is the error.
    let victim = io::list(&data.join("harmonics")).unwrap().compacted[0].clone();
    let clean = std::fs::read(&victim).unwrap();
    std::fs::write(&victim, &clean[..clean.len() - 1]).unwrap();
    std::fs::copy(
        chunked.join("data/cases/part-s0000-of-0001-c00000.parquet"),
        &leftover,
    )
    .unwrap();
    let (code, _, err) = rf(&["finalize", root.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("nothing was removed") && leftover.exists(),
        "{err}"
    );
    std::fs::write(&victim, &clean).unwrap();
    std::fs::remove_file(&leftover).unwrap();
    let (code, _, err) = rf(&["finalize", root.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = run_campaign(&c, &out, &["--resume"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("holds compacted files"), "{err}");
    // A compacted file outside its partition directory is an error, not rows of no kind.
    let moved = data.join("cases/part-00000.parquet");
    std::fs::rename(first, &moved).unwrap();
    let err = io::read(&moved, Table::Cases).unwrap_err().to_string();
    assert!(
        err.contains("outside its fault_kind=VALUE directory"),
        "{err}"
    );
    let (code, _, err) = rf(&["finalize", "--verify", root.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
}

// --- Exit codes and existing output.

#[test]
fn partly_failing_campaign_exits_1_with_a_valid_dataset() {
    let dir = tempfile::tempdir().unwrap();
    // 60,000 lb on one SH-60 rotor is beyond rotor stall (CT/sigma > 0.16): those cases fail.
    let c = write(
        dir.path(),
        "p.toml",
        "name = \"p\"\nrotor = \"sh60\"\n[conditions]\nspeed_kt = [0]\nweight_lb = [16000, 60000]\n[[fault]]\nkind = \"pitch_link\"\nunit = \"deg\"\nseverity = [-1]\nblades = [1]\n",
    );
    let out = dir.path().join("out");
    let (code, stdout, err) = run_campaign(&c, &out, &["-v"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        stdout.contains("2 converged, 0 not converged, 2 failed"),
        "{stdout}"
    );
    // -v: a line per case on stderr, the failed ones with their reason.
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("case ")).collect();
    assert_eq!(lines.len(), 4, "{err}");
    assert!(
        lines
            .iter()
            .any(|l| l.contains("pitch_link -1 deg blade 1, 0 kt, 60000 lb: failed (")),
        "{err}"
    );
    assert_eq!(
        lines.iter().filter(|l| l.contains(": converged, ")).count(),
        2
    );
    assert!(
        err.contains("2 of 4 cases did not converge or failed"),
        "{err}"
    );
    let cases = rows(&out.join("p/data"), Table::Cases, &[]);
    assert_eq!(cases.len(), 4);
    let failed: Vec<_> = cases
        .values()
        .filter(|r| r.iter().any(|(k, v)| k == "status" && v == "failed"))
        .collect();
    assert_eq!(failed.len(), 2);
    for r in failed {
        let msg = &r.iter().find(|(k, _)| k == "message").unwrap().1;
        assert!(msg.contains("CT/sigma"), "{msg}");
    }
    assert!(
        out.join("p/_SUCCESS").exists(),
        "the dataset is still complete"
    );
    // A second run refuses to overwrite without --resume or --force (exit 2) ...
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--resume") && err.contains("--force"), "{err}");
    // ... and --resume of a complete run reruns nothing.
    let (code, stdout, _) = run_campaign(&c, &out, &["--resume"]);
    assert_eq!(code, Some(0), "{stdout}");
    assert!(stdout.contains("ran 0 (4 kept"), "{stdout}");
    // A changed campaign cannot be resumed into the same directory.
    std::fs::write(
        &c,
        std::fs::read_to_string(&c)
            .unwrap()
            .replace("[-1]", "[-0.5]"),
    )
    .unwrap();
    let (code, _, err) = run_campaign(&c, &out, &["--resume"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("different campaign hash"), "{err}");
}

// --- Kill -9 and resume: crash consistency.

/// What a killed process may leave: in data/ only complete, readable files of this layout; a
/// `_SUCCESS` only beside a manifest that matches the files.
fn assert_consistent(root: &Path, what: &str) {
    for t in [Table::Cases, Table::Harmonics] {
        let l = io::list(&root.join("data").join(t.name())).unwrap();
        assert!(l.strays.is_empty(), "{what}: {:?}", l.strays);
        for (_, p) in l.parts {
            io::read(&p, t).unwrap_or_else(|e| panic!("{what}: {e}"));
        }
    }
    if root.join("_SUCCESS").exists() {
        let text = std::fs::read_to_string(root.join("manifest.json"))
            .unwrap_or_else(|e| panic!("{what}: _SUCCESS without a manifest: {e}"));
        let m: serde_json::Value = serde_json::from_str(&text).unwrap();
        for t in ["cases", "harmonics"] {
            for f in m["tables"][t]["files"].as_array().unwrap() {
                let p = root.join(f["path"].as_str().unwrap());
                let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{what}: {e}"));
                assert_eq!(Some(bytes.len() as u64), f["bytes"].as_u64(), "{what}: {f}");
            }
        }
    }
}

fn spawn(args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_rotorfault"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

#[test]
fn kill_9_at_random_moments_then_resume_loses_and_repeats_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "k.toml", &forward_campaign("k", 2));
    let cs = c.to_str().unwrap();
    // The uninterrupted run (on one thread, like the killed ones), timed.
    let clean = dir.path().join("clean");
    let t0 = Instant::now();
    let (code, _, err) = run_campaign(&c, &clean, &["--jobs", "1"]);
    let full = t0.elapsed();
    assert_eq!(code, Some(0), "{err}");
    let want_cases = rows(&clean.join("k/data"), Table::Cases, &["wall_time_s"]);
    let want_harmonics = rows(&clean.join("k/data"), Table::Harmonics, &[]);
    // 2 speeds x (1 + 6 + 4 + 4) = 30 cases in 15 files.
    assert_eq!(want_cases.len(), 30);

    // Runs killed at seeded random moments from the start to just past the end (so that some
    // land in the finalize that ends an unsharded run), each resumed to completion. The timed
    // run may have shared the cores with other tests and the killed ones not: if fewer than
    // three of the six were cut short, further trials kill within the first half of the time
    // (at most six more), so that the test always sees interrupted runs resume.
    let mut rng = rotorfault::hash::SplitMix64::new(18);
    let mut cut_short = 0;
    for trial in 0..12 {
        if trial >= 6 && cut_short >= 3 {
            break;
        }
        let out = dir.path().join(format!("trial{trial}"));
        let os = out.to_str().unwrap();
        let span = if trial < 6 { 1.0 } else { 0.45 };
        let delay = full.mul_f64(0.05 + span * rng.next_f64());
        let mut child = spawn(&["run", cs, "--out", os, "--jobs", "1", "--progress", "none"]);
        std::thread::sleep(delay);
        let finished = child.try_wait().unwrap().is_some();
        child.kill().ok(); // SIGKILL on Unix
        child.wait().unwrap();
        let what = format!("trial {trial}, killed after {delay:?}");
        assert_consistent(&out.join("k"), &what);
        if !finished && !out.join("k/_SUCCESS").exists() {
            cut_short += 1;
        }
        let (code, stdout, err) = rf(&["run", cs, "--out", os, "--resume", "--progress", "log"]);
        assert_eq!(code, Some(0), "{what}: {err}");
        assert!(stdout.contains("kept from a previous run"), "{stdout}");
        assert!(err.contains("progress: 30/30 cases"), "{what}: {err}");
        let got = rows(&out.join("k/data"), Table::Cases, &["wall_time_s"]);
        assert!(got.keys().all(|(_, k)| *k == 0), "{what}: a case twice");
        assert_eq!(got, want_cases, "{what}: cases row for row");
        assert_eq!(
            rows(&out.join("k/data"), Table::Harmonics, &[]),
            want_harmonics,
            "{what}: harmonics row for row"
        );
        assert!(out.join("k/_SUCCESS").exists(), "{what}");
    }
    assert!(cut_short >= 3, "only {cut_short} runs were cut short");

    // finalize killed at random moments: never a _SUCCESS without its manifest, and a
    // finalize afterwards succeeds.
    let root = clean.join("k");
    let rs = root.to_str().unwrap();
    let t0 = Instant::now();
    let (code, _, err) = rf(&["finalize", rs]);
    let finalize_time = t0.elapsed();
    assert_eq!(code, Some(0), "{err}");
    for trial in 0..6 {
        let delay = finalize_time.mul_f64(rng.next_f64());
        let mut child = spawn(&["finalize", rs]);
        std::thread::sleep(delay);
        child.kill().ok();
        child.wait().unwrap();
        let what = format!("finalize trial {trial}, killed after {delay:?}");
        assert_consistent(&root, &what);
        let (code, _, err) = rf(&["finalize", rs]);
        assert_eq!(code, Some(0), "{what}: {err}");
        assert_consistent(&root, &what);
        assert!(root.join("_SUCCESS").exists(), "{what}");
    }
}

// --- Shards.

#[test]
fn four_shards_in_separate_processes_equal_the_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "s.toml", &forward_campaign("s", 3));
    let sharded = dir.path().join("sharded");
    let children: Vec<_> = (0..4)
        .map(|i| {
            let mut cmd = Command::new(env!("CARGO_BIN_EXE_rotorfault"));
            cmd.args([
                "run",
                c.to_str().unwrap(),
                "--out",
                sharded.to_str().unwrap(),
                "--jobs",
                "1",
                "--shard-count",
                "4",
                "--progress",
                "none",
            ]);
            // Shard 3 takes its index from a Kubernetes Indexed Job's environment.
            if i == 3 {
                cmd.env("JOB_COMPLETION_INDEX", "3");
            } else {
                cmd.args(["--shard-index", &i.to_string()]);
            }
            cmd.stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for ch in children {
        let o = ch.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stdout).contains("rotorfault finalize"));
    }
    // Not finalized until asked; then complete.
    assert!(!sharded.join("s/_SUCCESS").exists());
    let (code, stdout, err) = rf(&["finalize", sharded.join("s").to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert!(stdout.contains("30 cases in 4 shard(s)"), "{stdout}");
    assert!(sharded.join("s/_SUCCESS").exists());

    let whole = dir.path().join("whole");
    let (code, _, err) = run_campaign(&c, &whole, &[]);
    assert_eq!(code, Some(0), "{err}");
    for t in [Table::Cases, Table::Harmonics] {
        let a = rows(&sharded.join("s/data"), t, &["wall_time_s"]);
        let b = rows(&whole.join("s/data"), t, &["wall_time_s"]);
        assert!(!a.is_empty());
        assert_eq!(a, b, "{} case for case, value for value", t.name());
    }
}

/// A faulted case run alone (`rotorfault plan --calibrate`, a rerun of one case) starts from
/// its baseline as the campaign does, so its rows are the campaign's bit for bit, whichever
/// chunk held it (with 3 cases per file, chunks hold a condition's fault sets without its
/// baseline row).
#[test]
fn a_faulted_case_run_alone_equals_its_campaign_rows_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "a.toml", &forward_campaign("a", 3));
    let out = dir.path().join("out");
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(0), "{err}");
    let stored = rows(&out.join("a/data"), Table::Harmonics, &[]);
    let campaign = rotorfault::campaign::load(&c).unwrap();
    let faulted: Vec<usize> = (0..campaign.case_count())
        .filter(|&i| !campaign.case(i).is_baseline())
        .collect();
    // One early in its condition's run, one late (another chunk), one at the other speed.
    for &i in &[faulted[0], faulted[4], faulted[faulted.len() - 1]] {
        let alone = rotorfault::runner::run_one(&campaign, &campaign.case(i));
        assert!(!alone.harmonics.is_empty());
        let id = &alone.harmonics[0].case_id;
        let kept: Vec<&Vec<(String, String)>> = stored
            .iter()
            .filter(|((cid, _), _)| cid == id)
            .map(|(_, v)| v)
            .collect();
        assert_eq!(kept.len(), alone.harmonics.len(), "case {id}");
        for (h, row) in alone.harmonics.iter().zip(kept) {
            let get = |name: &str| -> f64 {
                let v = &row.iter().find(|(n, _)| n == name).unwrap().1;
                v.parse().unwrap()
            };
            assert_eq!(get("harmonic") as u32, h.harmonic, "case {id}");
            assert_eq!(get("cos").to_bits(), h.cos.to_bits(), "case {id} {h:?}");
            assert_eq!(get("sin").to_bits(), h.sin.to_bits(), "case {id} {h:?}");
        }
    }
}

/// PATH with `dirs` first, then the directory of the binary under test, then the caller's.
fn path_with(dirs: &[&Path]) -> String {
    let bin = Path::new(env!("CARGO_BIN_EXE_rotorfault"));
    let mut parts: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
    parts.push(bin.parent().unwrap().display().to_string());
    parts.push(std::env::var("PATH").unwrap_or_default());
    parts.join(":")
}

/// A stand-in command `name` (bash running `body`) in `dir`/bin, executable; returns that bin.
fn stub_command(dir: &Path, name: &str, body: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let f = bin.join(name);
    std::fs::write(&f, format!("#!/bin/bash\n{body}")).unwrap();
    std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o755)).unwrap();
    bin
}

/// Runs `docs/batch/SCRIPT` by bash with `args`, PATH `path` and `env`: exit code, stdout, stderr.
fn run_script(
    script: &str,
    args: &[&str],
    path: &str,
    env: &[(&str, &str)],
) -> (Option<i32>, String, String) {
    let o = Command::new("bash")
        .arg(crate::util::repo(&format!("docs/batch/{script}")))
        .args(args)
        .env("PATH", path)
        .envs(env.iter().copied())
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// `docs/batch/slurm_array.sh` as Slurm runs it when failed tasks 1 and 3 of a 4-shard run are
/// resubmitted (`sbatch --array=1,3 ... 4`): the environment Slurm sets for task 3, the
/// script's own `rotorfault run`, and shard 3 of 4 written, not shard 1.
#[test]
fn the_slurm_script_runs_the_resubmitted_task_s_own_shard() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "r.toml", &forward_campaign("r", 3));
    let out = dir.path().join("out");
    let bin = std::path::Path::new(env!("CARGO_BIN_EXE_rotorfault"));
    let path = path_with(&[]);
    let (code, so, se) = run_script(
        "slurm_array.sh",
        &[c.to_str().unwrap(), out.to_str().unwrap(), "4"],
        &path,
        &[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "3"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
            ("SLURM_CPUS_PER_TASK", "1"),
            ("SLURM_JOB_ID", "1"),
        ],
    );
    assert_eq!(code, Some(0), "{so}\n{se}");
    assert!(format!("{so}{se}").contains("shard 3/4"), "{so}\n{se}");
    // Without the count the binary refuses such an array rather than guess.
    let (code, _, err) = {
        let o = Command::new(bin)
            .args(["run", c.to_str().unwrap(), "--out"])
            .arg(dir.path().join("other"))
            .args(["--progress", "none"])
            .env("SLURM_ARRAY_TASK_ID", "3")
            .env("SLURM_ARRAY_TASK_MIN", "1")
            .env("SLURM_ARRAY_TASK_MAX", "3")
            .env("SLURM_ARRAY_TASK_COUNT", "2")
            .output()
            .unwrap();
        (
            o.status.code(),
            String::new(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--shard-count"), "{err}");
}

/// `docs/batch/slurm_submit.sh` against a stand-in `sbatch` that records its arguments: the
/// array 0-(N-1) of the array script with the shard count, then a finalize of the campaign's
/// own directory that depends on the whole array.
#[test]
fn the_slurm_submit_script_submits_the_array_then_its_finalize() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "sub.toml", &forward_campaign("subm", 3));
    let log = dir.path().join("sbatch.log");
    let stub = stub_command(
        dir.path(),
        "sbatch",
        &format!(
            "printf '%s\\n' \"$*\" >> '{l}'\nn=$(wc -l < '{l}')\necho \"$((4000 + n));cluster\"\n",
            l = log.display()
        ),
    );
    let path = path_with(&[&stub]);
    let (code, so, se) = run_script(
        "slurm_submit.sh",
        &[c.to_str().unwrap(), "/shared/out", "8"],
        &path,
        &[],
    );
    assert_eq!(code, Some(0), "{so}\n{se}");
    let calls = std::fs::read_to_string(&log).unwrap();
    let calls: Vec<&str> = calls.lines().collect();
    assert_eq!(calls.len(), 2, "{calls:?}");
    assert!(calls[0].contains("--array=0-7"), "{calls:?}");
    assert!(
        calls[0].contains("slurm_array.sh") && calls[0].ends_with("/shared/out 8"),
        "{calls:?}"
    );
    assert!(calls[1].contains("--dependency=afterok:4001"), "{calls:?}");
    assert!(
        calls[1].contains("rotorfault finalize '/shared/out/subm'"),
        "{calls:?}"
    );
    assert!(
        so.contains("array job 4001") && so.contains("finalize job 4002"),
        "{so}"
    );
}

/// `--out s3://bucket/x` used to write a local directory `./s3:` and print a query for the
/// bucket. Now an object-store URL is the store's (tests/object_store.rs and CI's
/// check_s3.py drive one): a store that does not answer is an I/O error (exit 3) naming the
/// URL, a URL that cannot name a dataset or a scheme this tool does not read exits 2; nothing
/// is written where the command runs, the local copy only under ROTORFAULT_CACHE_DIR.
#[test]
fn an_object_store_url_is_the_stores_never_a_local_directory() {
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path().join("cwd");
    std::fs::create_dir(&cwd).unwrap();
    let c = crate::util::repo("campaigns/smoke.toml");
    let bin = env!("CARGO_BIN_EXE_rotorfault");
    let cases: [(&[&str], i32, &str); 6] = [
        (
            &["run", c.to_str().unwrap(), "--out", "s3://bucket/x"],
            3,
            "s3://bucket/x/smoke",
        ),
        (
            &["finalize", "s3://bucket/x/smoke"],
            3,
            "s3://bucket/x/smoke",
        ),
        (
            &["featuremap", "s3://bucket/x/smoke"],
            3,
            "s3://bucket/x/smoke",
        ),
        (&["finalize", "s3://bucket/../x"], 2, "\"..\""),
        (&["featuremap", "hdfs://n/x"], 2, "not a scheme"),
        (
            &["run", c.to_str().unwrap(), "--out", "s3://"],
            2,
            "no bucket",
        ),
    ];
    for (args, code, says) in cases {
        let o = Command::new(bin)
            .args(args)
            .current_dir(&cwd)
            .env("ROTORFAULT_CACHE_DIR", dir.path().join("cache"))
            .env("AWS_ACCESS_KEY_ID", "k")
            .env("AWS_SECRET_ACCESS_KEY", "s")
            .env("AWS_REGION", "us-east-1")
            // Nothing listens on port 1: refused at once (and retried a few times).
            .env("AWS_ENDPOINT_URL", "http://127.0.0.1:1")
            .env("AWS_ALLOW_HTTP", "true")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(
            std::fs::read_dir(&cwd).unwrap().count(),
            0,
            "{args:?} wrote"
        );
    }
}

/// The Kubernetes files fit together: the shard job and the finalize job mount the claim the
/// claim file defines, ReadWriteMany; the finalize reads the directory the shards write; the
/// shard count is the job's completions.
#[test]
fn the_kubernetes_files_share_one_read_write_many_claim() {
    let read =
        |f: &str| std::fs::read_to_string(crate::util::repo(&format!("docs/batch/{f}"))).unwrap();
    let (claim, shards, fin) = (
        read("k8s_data_claim.yaml"),
        read("k8s_indexed_job.yaml"),
        read("k8s_finalize_job.yaml"),
    );
    assert!(
        claim.contains("kind: PersistentVolumeClaim") && claim.contains("name: rotorfault-data")
    );
    assert!(claim.contains("accessModes: [ReadWriteMany]"));
    for job in [&shards, &fin] {
        assert!(job.contains("claimName: rotorfault-data"));
        assert!(job.contains("mountPath: /data"));
    }
    assert!(shards.contains("--out /data/out") && fin.contains("\"/data/out/training_grid\""));
    assert!(shards.contains("completions: 16") && shards.contains("--shard-count 16"));
}

/// `docs/batch/aws_batch_submit.sh` against a stand-in `aws` that records its arguments: an
/// array job of N children, then a finalize depending on the array; and the array's container
/// command, run as a child would run it (AWS_BATCH_JOB_ARRAY_INDEX=2), writes shard 2 of 4.
#[test]
fn the_aws_batch_script_submits_an_array_whose_children_run_their_shards() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "aws.toml", &forward_campaign("awsb", 3));
    let out = dir.path().join("out");
    let log = dir.path().join("aws.log");
    let stub = stub_command(
        dir.path(),
        "aws",
        &format!(
            "for a in \"$@\"; do printf '%s\\n' \"$a\"; done >> '{l}'\necho '---' >> '{l}'\necho \"job-$(grep -c -- '^---$' '{l}')\"\n",
            l = log.display()
        ),
    );
    let path = path_with(&[&stub]);
    let args = |n| [c.to_str().unwrap(), out.to_str().unwrap(), n];
    let (code, so, se) = run_script(
        "aws_batch_submit.sh",
        &[&["q"][..], &args("4")].concat(),
        &path,
        &[],
    );
    assert_eq!(code, Some(0), "{so}\n{se}");
    assert!(
        so.contains("array job job-1") && so.contains("finalize job job-2"),
        "{so}"
    );
    let text = std::fs::read_to_string(&log).unwrap();
    let calls: Vec<Vec<&str>> = text
        .split("---\n")
        .filter(|c| !c.is_empty())
        .map(|c| c.lines().collect())
        .collect();
    assert_eq!(calls.len(), 2, "{calls:?}");
    let arg = |call: &[&str], flag: &str| -> String {
        let i = call.iter().position(|a| *a == flag).expect(flag);
        call[i + 1].to_string()
    };
    assert_eq!(arg(&calls[0], "--array-properties"), "size=4");
    assert_eq!(arg(&calls[1], "--depends-on"), "jobId=job-1");
    let command = |call: &[&str]| -> String {
        let v: serde_json::Value =
            serde_json::from_str(&arg(call, "--container-overrides")).unwrap();
        assert_eq!(v["command"][0], "/bin/sh");
        v["command"][2].as_str().unwrap().to_string()
    };
    assert!(command(&calls[1]).contains(&format!("finalize '{}/awsb'", out.display())));
    // Child 2 of the array, as Batch runs it.
    let o = Command::new("/bin/sh")
        .args(["-c", &command(&calls[0])])
        .env("PATH", &path)
        .env("AWS_BATCH_JOB_ARRAY_INDEX", "2")
        .output()
        .unwrap();
    let all = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success(), "{all}");
    assert!(all.contains("shard 2/4"), "{all}");
    // One shard is no array.
    let (code, _, _) = run_script(
        "aws_batch_submit.sh",
        &[&["q"][..], &args("1")].concat(),
        &path,
        &[],
    );
    assert_eq!(code, Some(2));
}

#[test]
fn finalize_reports_a_missing_shard() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(
        dir.path(),
        "m.toml",
        "name = \"m\"\nrotor = \"sh60\"\n[conditions]\nspeed_kt = [0]\nweight_lb = [16000]\n[[fault]]\nkind = \"moisture\"\nseverity = [1, 2, 3]\n",
    );
    let out = dir.path().join("out");
    let (code, _, err) = run_campaign(&c, &out, &["--shard-index", "1", "--shard-count", "3"]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = rf(&["finalize", out.join("m").to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("shards with missing files: 0, 2"), "{err}");
    let (code, _, err) = rf(&["finalize", dir.path().to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    // An unsharded run refuses the directory, then --force clears the sharded files too.
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(2), "{err}");
    let (code, stdout, err) = run_campaign(&c, &out, &["--force"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(stdout.contains("manifest:"), "{stdout}");
    let l = io::list(&out.join("m/data/cases")).unwrap();
    assert!(
        l.parts.iter().all(|(id, _)| id.shard_count == 1),
        "{:?}",
        l.parts
    );
}
