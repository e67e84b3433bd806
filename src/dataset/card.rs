//! The dataset card: `OUT/NAME/README.md`, written by finalize. Its YAML front matter names one
//! `configs:` entry per table, so that Hugging Face `datasets` loads each table by name
//! (`load_dataset("OUT/NAME", "features")`); its body says what the dataset is, how to read it
//! and what every column means, so that the directory stands alone once copied away.
//!
//! Pure: text in, text out.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::derived::{DELTAS, FEATURE_LABELS};
use super::tables::{ColumnDoc, columns};
use super::{CONVENTIONS, SCHEMA_VERSION, Table};

/// What the card says about one dataset.
pub struct CardInput<'a> {
    pub campaign_name: &'a str,
    pub description: &'a str,
    pub crate_version: &'a str,
    pub git_commit: Option<&'a str>,
    pub status_counts: &'a BTreeMap<String, usize>,
    /// (table, rows, files, glob), as in the manifest.
    pub tables: &'a [(String, usize, usize, String)],
    /// The Hive partition column of a compacted dataset.
    pub partition_by: Option<&'a str>,
    /// The schema version of the run's tables' files (the derived tables are always the
    /// current one).
    pub schema_version: &'a str,
}

/// The first line of a card's front matter after `---`: how finalize knows a `README.md` is
/// one it wrote (and may replace) rather than the user's own.
const MARK: &str = "pretty_name: \"rotorfault dataset ";

/// Whether the file at `path` is a card finalize wrote.
pub fn ours(path: &std::path::Path) -> bool {
    std::fs::read_to_string(path).is_ok_and(|t| t.starts_with(&format!("---\n{MARK}")))
}

/// The campaign file's top-level `description`, if it has one.
pub fn description_of(campaign_text: &str) -> Option<String> {
    let doc = toml_edit::Document::parse(campaign_text).ok()?;
    doc.get("description")?.as_str().map(str::to_string)
}

/// What one row of each table is.
fn row_of(table: &str) -> &'static str {
    match table {
        "cases" => "one case: its fault, condition, model, status and trim",
        "harmonics" => "one harmonic of one quantity of one case (long format)",
        "histories" => "one azimuth sample of one quantity of one case",
        "deltas" => "one harmonic of a faulted case minus its baseline's (long format)",
        "features" => "one case: labels, regime and every harmonic as columns (wide)",
        _ => "",
    }
}

fn column_table(out: &mut String, cols: &[ColumnDoc]) {
    out.push_str("| column | type | unit | meaning |\n|---|---|---|---|\n");
    for c in cols {
        let unit = if c.unit.is_empty() { "-" } else { c.unit };
        let _ = writeln!(
            out,
            "| `{}` | {}{} | {unit} | {} |",
            c.name,
            c.kind.text(),
            if c.nullable { ", nullable" } else { "" },
            c.meaning.replace('|', "\\|")
        );
    }
}

/// A YAML double-quoted scalar.
fn yaml_str(s: &str) -> String {
    let mut o = String::from("\"");
    for ch in s.chars() {
        match ch {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\x{:02x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// The card's text.
pub fn card(c: &CardInput) -> String {
    let mut o = String::new();
    o.push_str("---\n");
    let _ = writeln!(
        o,
        "pretty_name: {}",
        yaml_str(&format!("rotorfault dataset {}", c.campaign_name))
    );
    o.push_str(
        "tags:\n- rotorcraft\n- helicopter\n- vibration\n- health-monitoring\n- simulation\n",
    );
    o.push_str("configs:\n");
    for (t, _, _, glob) in c.tables {
        let _ = writeln!(o, "- config_name: {t}");
        let _ = writeln!(o, "  data_files: {}", yaml_str(glob));
        if t == "cases" {
            o.push_str("  default: true\n");
        }
    }
    o.push_str("---\n\n");
    let _ = writeln!(o, "# rotorfault dataset `{}`\n", c.campaign_name);
    if !c.description.is_empty() {
        let _ = writeln!(o, "{}\n", c.description.trim());
    }
    let cases: usize = c.status_counts.values().sum();
    let status: Vec<String> = c
        .status_counts
        .iter()
        .map(|(k, v)| format!("{v} {k}"))
        .collect();
    let _ = writeln!(
        o,
        "Simulated seeded-fault rotor cases written by rotorfault {}{}, schema version {}: {cases} cases, {}. `manifest.json` beside this card lists every file with its rows, bytes and SHA-256; `rotorfault finalize --verify` checks them.\n",
        c.crate_version,
        c.git_commit
            .map(|g| format!(" (commit {g})"))
            .unwrap_or_default(),
        c.schema_version,
        status.join(", ")
    );
    if c.schema_version != SCHEMA_VERSION {
        let _ = writeln!(
            o,
            "The files of `cases`, `harmonics` and `histories` are schema version {}, whose types differ from the version-{SCHEMA_VERSION} columns listed below (unsigned integers, plain strings, `fault_blades` and `faults` as text, `histories` one row per sample); rotorfault reads them as version {SCHEMA_VERSION}, and `rotorfault finalize --compact` rewrites them in it. `deltas` and `features` are version {SCHEMA_VERSION}.\n",
            c.schema_version
        );
    }
    o.push_str("| table | rows | files | a row is |\n|---|---|---|---|\n");
    for (t, rows, files, _) in c.tables {
        let _ = writeln!(o, "| `{t}` | {rows} | {files} | {} |", row_of(t));
    }
    if let Some(p) = c.partition_by {
        let _ = writeln!(
            o,
            "\nCompacted (`finalize --compact`): `cases`, `harmonics` and `histories` are Hive-partitioned by `{p}` (`data/TABLE/{p}=VALUE/part-NNNNN.parquet`), the column in the directory names only; DuckDB (`hive_partitioning = true`), Polars (`hive_partitioning=True`), pyarrow, pandas and Spark read it back from there; Hugging Face `datasets` does not (join on `case_id` with `features` or `deltas`, which carry `fault_kind`)."
        );
    }
    o.push_str("\n## Reading it\n\n");
    o.push_str("```python\nfrom datasets import load_dataset  # Hugging Face datasets\nfeatures = load_dataset(\"path/to/this/directory\", \"features\", split=\"train\")\n\nimport polars as pl\ncases = pl.read_parquet(\"data/cases/*.parquet\")\n```\n\n");
    o.push_str("```sql\n-- DuckDB\nSELECT fault_kind, count(*) FROM 'data/cases/*.parquet' GROUP BY ALL;\n```\n\n");
    let _ = writeln!(o, "Conventions: {CONVENTIONS}.\n");
    o.push_str("## Columns\n\n");
    for (t, _, _, _) in c.tables {
        let _ = writeln!(o, "### `{t}`\n");
        match t.as_str() {
            "cases" => column_table(&mut o, &columns(Table::Cases)),
            "harmonics" => column_table(&mut o, &columns(Table::Harmonics)),
            "histories" => column_table(&mut o, &columns(Table::Histories)),
            "deltas" => column_table(&mut o, DELTAS),
            "features" => {
                let _ = writeln!(
                    o,
                    "The `cases` columns {}, with `baseline_case_id` after `condition_id` (null for a baseline, and for a faulted case whose condition has none), then one float64 column per quantity, harmonic and part, named `SOURCE_COMPONENT[_bBLADE]_Np_PART_UNIT`: `hub_fz_4p_cos_lb`, `hub_fz_4p_sin_lb`, `hub_fz_4p_mag_lb`, `hub_fz_4p_phase_deg`, `tip_flap_b2_1p_mag_in`, `station_pilot_vertical_1p_mag_in_s`; harmonic 0 has one column, the mean (`hub_fz_0p_lb`; track rows: `track_flap_b1_0p_in`); a quantity given in two units (station velocity `in_s` and acceleration `g`) has the unit after `phase_deg` too. The values are the `harmonics` table's `cos`, `sin`, `magnitude` and `phase_deg`; each field's metadata carries its unit, source, component, blade, harmonic and part. A case without harmonics (not converged) has nulls.",
                    FEATURE_LABELS
                        .iter()
                        .map(|n| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            }
            _ => {}
        }
        o.push('\n');
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_card_names_a_config_per_table_and_its_description() {
        let counts = BTreeMap::from([("converged".to_string(), 9), ("failed".to_string(), 1)]);
        let g = |t: &str| format!("data/{t}/*.parquet");
        let tables = vec![
            ("cases".to_string(), 10, 2, g("cases")),
            ("deltas".to_string(), 900, 1, g("deltas")),
            ("features".to_string(), 10, 1, g("features")),
            ("harmonics".to_string(), 1800, 2, g("harmonics")),
        ];
        let text = card(&CardInput {
            campaign_name: "smoke",
            description: "Two \"speeds\"",
            crate_version: "0.1.0",
            git_commit: Some("abc"),
            status_counts: &counts,
            tables: &tables,
            partition_by: None,
            schema_version: SCHEMA_VERSION,
        });
        let front = text.split("---\n").nth(1).unwrap();
        for t in ["cases", "deltas", "features", "harmonics"] {
            assert!(front.contains(&format!(
                "- config_name: {t}\n  data_files: \"data/{t}/*.parquet\"\n"
            )));
        }
        assert_eq!(front.matches("default: true").count(), 1);
        assert!(front.contains("pretty_name: \"rotorfault dataset smoke\""));
        assert!(text.contains("Two \"speeds\""));
        assert!(text.contains("10 cases, 9 converged, 1 failed"));
        assert!(text.contains("| `severity` | float64, nullable | severity_unit |"));
        assert!(text.contains("| `baseline_case_id` | string |"));
    }

    #[test]
    fn descriptions_come_from_the_campaign_text() {
        assert_eq!(
            description_of("name = \"x\"\ndescription = \"A sweep\"\n").as_deref(),
            Some("A sweep")
        );
        assert_eq!(description_of("name = \"x\"\n"), None);
        assert_eq!(description_of("not toml ["), None);
    }
}
