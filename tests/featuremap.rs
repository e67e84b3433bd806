//! Feature maps from a real dataset: the hover map of ganguli1995_hover against seed 000
//! Table 6 and the mu = 0.3 map of ganguli1995_forward against Tables 7-9 (the agreement
//! shares and which cells agree, explained in docs/validation.md sections 6 and 7), formats,
//! and thresholds as configuration.

use std::path::PathBuf;

use crate::util::{run, run_campaign_ok, shipped_campaign};

fn hover_dataset() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let ds = run_campaign_ok(
        &shipped_campaign("ganguli1995_hover.toml"),
        dir.path(),
        "ganguli1995_hover",
    );
    (dir, ds)
}

/// `featuremap DS --compare seed000 --format FORMAT`, which must succeed: its output.
fn compare_seed000_as(ds: &std::path::Path, format: &str) -> String {
    let out = run(&[
        "featuremap",
        ds.to_str().unwrap(),
        "--compare",
        "seed000",
        "--format",
        format,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// `featuremap DS --compare seed000 --format json`, which must succeed.
fn compare_seed000(ds: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&compare_seed000_as(ds, "json")).unwrap()
}

#[test]
fn hover_map_against_seed000_table6() {
    let (_dir, ds) = hover_dataset();
    let v = compare_seed000(&ds);
    assert_eq!(v["schema_version"], 1);
    let cells = v["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 30, "six faults x five Table 6 quantities");
    // 20 of 30 agree. The ten that do not, each explained in docs/validation.md section 6 (and
    // section 4's notes); a change in any of them must update that text. Since issue 13 (the
    // SC1095's cm0 and cl0, Prandtl's tip loss keeping the tip element, kappa 1.15) the damaged
    // pitch control agrees in four cells it missed and the damaged flap, now carried over its
    // whole 0.94-1.0 R span, is larger than the seed's in three.
    let disagree: Vec<(String, String)> = cells
        .iter()
        .filter(|c| c["agrees"] == false)
        .map(|c| {
            (
                c["fault_name"].as_str().unwrap().to_string(),
                c["quantity"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let want: Vec<(String, String)> = [
        ("moisture", "steady tip flap"),
        ("trim_mass_loss", "steady tip lag"),
        ("trim_mass_loss", "steady tip flap"),
        ("trim_mass_loss", "1/rev Fx"),
        ("pitch_link", "1/rev Fx"),
        ("pitch_link", "1/rev Mx"),
        ("damaged_flap", "steady tip lag"),
        ("damaged_flap", "1/rev Fx"),
        ("damaged_flap", "1/rev Mx"),
        ("pitch_control", "steady tip torsion"),
    ]
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .to_vec();
    assert_eq!(disagree, want);
    assert!((v["agreement_percent"].as_f64().unwrap() - 200.0 / 3.0).abs() < 1e-9);
    // Class agreements that are only "negligible = negligible": 11 of the 20. Signs, where the
    // seed gives one to a steady change: tip flap agrees (4), tip lag is opposite (4; section
    // 6 of docs/validation.md explains why ours is the physical one).
    let a = &v["agreement"];
    assert_eq!(a["class"], 20);
    assert_eq!(a["negligible_both"], 11);
    assert_eq!(
        (a["signed"].as_u64(), a["sign"].as_u64()),
        (Some(8), Some(4))
    );
    for c in cells.iter().filter(|c| c["sign_agrees"].is_boolean()) {
        let lag = c["quantity"] == "steady tip lag";
        assert_eq!(c["sign_agrees"] == false, lag, "{c}");
    }
    // The lag damper is invisible in hover by construction (no lag velocity): every cell "-".
    assert!(
        cells
            .iter()
            .filter(|c| c["fault_name"] == "lag_damper")
            .all(|c| c["ours"] == "negligible")
    );
}

#[test]
fn map_formats_and_thresholds() {
    let (dir, ds) = hover_dataset();
    let md = run(&["featuremap", ds.to_str().unwrap(), "--severity", "2.74"]);
    let text = String::from_utf8_lossy(&md.stdout);
    assert!(
        md.status.success(),
        "{}",
        String::from_utf8_lossy(&md.stderr)
    );
    assert!(
        text.contains("| moisture 2.74% (blade 1, 0 kt) | 0-● |"),
        "{text}"
    );
    let csv = run(&[
        "featuremap",
        ds.to_str().unwrap(),
        "--fault",
        "moisture",
        "--format",
        "csv",
    ]);
    let text = String::from_utf8_lossy(&csv.stdout);
    assert_eq!(
        text.lines().count(),
        1 + 6,
        "header and six severities: {text}"
    );
    let html = run(&[
        "featuremap",
        ds.to_str().unwrap(),
        "--severity",
        "2.74",
        "--format",
        "html",
    ]);
    let text = String::from_utf8_lossy(&html.stdout);
    assert!(
        text.starts_with("<!DOCTYPE html>") && text.contains("<td class=\"s\">0-●</td>"),
        "{text}"
    );
    // Thresholds are configuration: raising the force threshold drops moisture's 1/rev Fx
    // (2,084 lb) from significant to negligible.
    let t = dir.path().join("t.toml");
    std::fs::write(
        &t,
        rotorfault::classify::TABLE4_TOML
            .replace("moderate = 170.0", "moderate = 3000.0")
            .replace("significant = 340.0", "significant = 6000.0"),
    )
    .unwrap();
    let j = run(&[
        "featuremap",
        ds.to_str().unwrap(),
        "--severity",
        "2.74",
        "--thresholds",
        t.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&j.stdout).unwrap();
    assert_eq!(
        v["rows"][0]["cells"][3]["text"], "-",
        "{}",
        v["rows"][0]["cells"][3]
    );
    // Not a dataset: exit 2.
    let bad = run(&["featuremap", dir.path().join("nothing").to_str().unwrap()]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn forward_map_against_seed000_tables_7_to_9() {
    let dir = tempfile::tempdir().unwrap();
    let ds = run_campaign_ok(
        &shipped_campaign("ganguli1995_forward.toml"),
        dir.path(),
        "ganguli1995_forward",
    );
    let v = compare_seed000(&ds);
    let cells = v["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 51, "every cell the seed's prose names");
    assert!(cells.iter().all(|c| c["table"] == "Tables 7-9"));
    // 15 of 51 agree (11 before issue 13: the damaged pitch control's six cells came with the
    // SC1095's nose-down cm0, which its softer control system turns into twist; 17 with the
    // polar on the flat plate: on the UH-60A airframe the pitch control's 1/rev in-plane
    // forces drop from significant to moderate, 407 to 237 lb, the airframe's trim most of
    // that); the 36 that do not are explained by group in docs/validation.md section 7. A
    // change in which cells agree must update that text.
    let agree: Vec<(String, String)> = cells
        .iter()
        .filter(|c| c["agrees"] == true)
        .map(|c| {
            (
                c["fault_name"].as_str().unwrap().to_string(),
                c["quantity"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let want: Vec<(String, String)> = [
        ("moisture", "steady tip lag"),
        ("moisture", "1/rev Fx"),
        ("moisture", "1/rev Fy"),
        ("trim_mass_loss", "steady tip lag"),
        ("trim_mass_loss", "steady tip flap"),
        ("trim_mass_loss", "1/rev Fx"),
        ("trim_mass_loss", "1/rev Fy"),
        ("trim_mass_loss", "1/rev Mx"),
        ("pitch_link", "steady tip flap"),
        ("damaged_flap", "steady tip flap"),
        ("damaged_flap", "1/rev tip flap"),
        ("pitch_control", "steady tip flap"),
        ("pitch_control", "1/rev Fz"),
        ("pitch_control", "1/rev Mx"),
        ("pitch_control", "1/rev My"),
    ]
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .to_vec();
    assert_eq!(agree, want);
    // Of the 15, 3 are "negligible = negligible"; every sign the seed gives a steady change
    // (7 cells where ours is not negligible) agrees.
    let a = &v["agreement"];
    assert_eq!(
        (a["class"].as_u64(), a["negligible_both"].as_u64()),
        (Some(15), Some(3))
    );
    assert_eq!(
        (a["signed"].as_u64(), a["sign"].as_u64()),
        (Some(7), Some(7))
    );
    // The centrifugal 1/rev in-plane forces agree in class for the right reason: they are the
    // blade's first-moment change times Omega^2 in both codes.
    for f in ["moisture", "trim_mass_loss"] {
        let fx = cells
            .iter()
            .find(|c| c["fault_name"] == f && c["quantity"] == "1/rev Fx")
            .unwrap();
        assert_eq!(fx["ours"], "significant", "{fx}");
    }
}

/// Issue 12: one classification of a change. Under a thresholds file that is not Table 4, the
/// classes `case --thresholds` prints for a case and the classes of the same case in the
/// feature map (from the dataset's signatures) agree, every hub and faulty-blade tip harmonic,
/// magnitude and phase.
#[test]
fn case_and_feature_map_classes_agree_under_a_thresholds_file() {
    let (dir, ds) = hover_dataset();
    let t = dir.path().join("t.toml");
    std::fs::write(
        &t,
        rotorfault::classify::TABLE4_TOML
            .replace("moderate = 170.0", "moderate = 3000.0")
            .replace("significant = 340.0", "significant = 6000.0")
            .replace(
                "moderate = 0.25\nsignificant = 0.5",
                "moderate = 0.05\nsignificant = 0.1",
            )
            .replace("moderate = 10.0", "moderate = 2.0"),
    )
    .unwrap();
    let ts = t.to_str().unwrap();
    let map = run(&[
        "featuremap",
        ds.to_str().unwrap(),
        "--fault",
        "moisture",
        "--severity",
        "2.74",
        "--thresholds",
        ts,
        "--format",
        "json",
    ]);
    assert!(
        map.status.success(),
        "{}",
        String::from_utf8_lossy(&map.stderr)
    );
    let map: serde_json::Value = serde_json::from_slice(&map.stdout).unwrap();
    assert_eq!(map["schema_version"], 1);
    let cells = map["rows"][0]["cells"].as_array().unwrap();
    let case = |thresholds: Option<&str>| {
        let mut args = vec![
            "case",
            "--rotor",
            "sh60",
            "--speed-kt",
            "0",
            "--weight-lb",
            "16000",
            "--fault",
            "moisture:2.74%",
            "--blade",
            "1",
            "--format",
            "json",
        ];
        if let Some(t) = thresholds {
            args.extend(["--thresholds", t]);
        }
        let out = run(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let v = case(Some(ts));
    let columns = rotorfault::diagnose::featuremap::COLUMNS;
    let (mut compared, mut counted) = (0, 0);
    for (col, (title, q, _)) in columns.iter().enumerate() {
        let (source, Some(component)) = (q.source, q.component) else {
            continue; // seat vibration: no class in `case`
        };
        let entries = v["delta"][source].as_array().unwrap();
        for e in entries
            .iter()
            .filter(|e| e["component"] == component && (source == "hub" || e["blade"] == 1))
        {
            let on_map = cells[col]["entries"]
                .as_array()
                .unwrap()
                .iter()
                .find(|m| m["harmonic"] == e["harmonic"]);
            let (class, phase) = on_map.map_or(("negligible", "negligible"), |m| {
                (
                    m["class"].as_str().unwrap(),
                    m["phase_class"].as_str().unwrap(),
                )
            });
            assert_eq!(
                (
                    e["class"].as_str().unwrap(),
                    e["phase_class"].as_str().unwrap()
                ),
                (class, phase),
                "{title} {}/rev: case {e}, map {on_map:?}",
                e["harmonic"]
            );
            compared += 1;
            counted += usize::from(on_map.is_some());
        }
    }
    assert_eq!(compared, 3 * 6 + 6 * 11, "tip 0-5/rev, hub 0-10/rev");
    assert!(counted > 0, "some changes are above negligible");
    // The file is in force: moisture's 1/rev Fx (2,084 lb) is significant under Table 4 and
    // negligible under the file, in `case` as in the map.
    let fx1 = |v: &serde_json::Value| {
        v["delta"]["hub"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["component"] == "fx" && e["harmonic"] == 1)
            .unwrap()["class"]
            .clone()
    };
    assert_eq!(fx1(&v), "negligible");
    assert_eq!(fx1(&case(None)), "significant");
}

/// `--compare seed000` in every format says the same cells: CSV a row per cell with the same
/// agreement count as the JSON, HTML a titled page naming the dataset with a row per cell
/// (before, CSV and HTML printed the Markdown table).
#[test]
fn the_seed000_comparison_in_csv_and_html() {
    let (_dir, ds) = hover_dataset();
    let v = compare_seed000(&ds);
    let agree = v["agreement"]["class"].as_u64().unwrap() as usize;
    let csv = compare_seed000_as(&ds, "csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("seed 000,fault,quantity,ours,seed,class agrees,sign (ours / seed)")
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 30, "{csv}");
    assert!(!csv.contains("|---"), "{csv}");
    assert_eq!(rows.iter().filter(|r| r.contains(",yes,")).count(), agree);
    let html = compare_seed000_as(&ds, "html");
    assert!(html.starts_with("<!DOCTYPE html>"), "{html}");
    assert!(
        html.contains("<title>") && html.contains("ganguli1995_hover"),
        "{html}"
    );
    assert_eq!(html.matches("<tr").count(), 31, "a header and 30 cells");
    assert!(
        html.contains(&format!("class agreement: {agree} of 30 cells")),
        "{html}"
    );
}
