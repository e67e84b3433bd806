//! `rotorfault report` driven as a user would: a small campaign run into a dataset, its page
//! and standalone figures written, read back as XML and checked value by value against the
//! dataset's own rows; the flags' errors said before any work.

use std::path::Path;

use rotorfault::dataset::read;

use crate::util::{repo, rf, run_campaign_ok, tempdir};

const SECTIONS: [&str; 8] = [
    "provenance",
    "featuremaps",
    "harmonics",
    "trends",
    "clock",
    "severity",
    "carpets",
    "evaluation",
];

fn parse(page: &str) -> roxmltree::Document<'_> {
    roxmltree::Document::parse_with_options(
        page,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .expect("the page is well-formed XML")
}

fn dataset(dir: &Path) -> std::path::PathBuf {
    run_campaign_ok(
        &repo("tests/data/report_campaign.toml"),
        dir,
        "report_check",
    )
}

/// The page and its standalone figures: every section, every figure an SVG that parses with
/// its values, each value the dataset row's quantity against the baseline of its own
/// condition, recomputed here from the rows the library reads.
#[test]
fn the_report_of_a_campaign_shows_its_dataset_values() {
    let tmp = tempdir();
    let ds = dataset(tmp.path());
    let page_path = tmp.path().join("page.html");
    let figs = tmp.path().join("figs");
    // Evaluations as `evaluate` writes them (the campaign diagnosed against itself).
    let holdout = repo("tests/data/report_campaign.toml");
    let eval = tmp.path().join("eval.json");
    let sweep = tmp.path().join("sweep.json");
    for (file, extra) in [(&eval, None), (&sweep, Some("noise"))] {
        let mut args = vec![
            "evaluate",
            "--db",
            ds.to_str().unwrap(),
            "--holdout",
            holdout.to_str().unwrap(),
            "--format",
            "json",
            "-q",
        ];
        if let Some(axis) = extra {
            args.extend(["--sweep", axis]);
        }
        let (code, out, err) = rf(&args);
        assert_eq!(code, Some(0), "{err}");
        std::fs::write(file, out).unwrap();
    }
    let (code, out, err) = rf(&[
        "report",
        ds.to_str().unwrap(),
        "-o",
        page_path.to_str().unwrap(),
        "--svg-dir",
        figs.to_str().unwrap(),
        "--evaluation",
        eval.to_str().unwrap(),
        "--evaluation",
        sweep.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        out.starts_with("wrote ") && out.contains("figures"),
        "{out}"
    );
    let page = std::fs::read_to_string(&page_path).unwrap();
    let doc = parse(&page);
    let ids: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("section"))
        .filter_map(|n| n.attribute("id"))
        .collect();
    assert_eq!(ids, SECTIONS);
    assert!(
        doc.descendants()
            .any(|n| n.has_tag_name("title") && n.text() == Some("rotorfault report: report_check")),
        "the page is titled with the dataset"
    );
    for bad in ["NaN", ">inf<", "-inf", "http://", "https://", "<script"] {
        let hits: Vec<_> = page.match_indices(bad).map(|(i, _)| i).collect();
        // The SVG namespace is the one address the page may name.
        let real = hits
            .iter()
            .filter(|&&i| !page[i..].starts_with("http://www.w3.org/2000/svg"))
            .count();
        assert_eq!(real, 0, "the page has no {bad}");
    }
    // The dataset's rows, as the library reads them.
    let cases = read::cases(&ds).unwrap();
    let rows = read::harmonics(&ds).unwrap();
    let case = |id: &str| cases.iter().find(|c| c.case_id == id);
    let figures: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("figure"))
        .collect();
    assert!(figures.len() >= 15, "{} figures", figures.len());
    let mut checked = 0;
    for f in &figures {
        let id = f.attribute("id").unwrap();
        // The standalone SVG is the page's, byte for byte, and parses.
        let file = std::fs::read_to_string(figs.join(format!("{id}.svg")))
            .unwrap_or_else(|e| panic!("{id}.svg: {e}"));
        roxmltree::Document::parse(&file).unwrap_or_else(|e| panic!("{id}.svg: {e}"));
        assert!(page.contains(file.trim()), "{id}: the page inlines its SVG");
        let table = f
            .descendants()
            .find(|n| n.has_tag_name("table"))
            .unwrap_or_else(|| panic!("{id} has its values' table"));
        let trs: Vec<Vec<String>> = table
            .children()
            .filter(|n| n.has_tag_name("tr"))
            .skip(1)
            .map(|tr| {
                tr.children()
                    .filter(|n| n.has_tag_name("td"))
                    .map(|td| td.text().unwrap_or("").to_string())
                    .collect()
            })
            .collect();
        assert!(!trs.is_empty(), "{id} shows values");
        for r in trs {
            let [label, cid, base, source, comp, blade, n, unit, q, scale, v] = &r[..] else {
                panic!("{id}: a row of eleven cells: {r:?}");
            };
            let v: f64 = v.parse().unwrap();
            if cid.is_empty() {
                assert_eq!(q, "evaluation", "{id}: {label}");
                continue;
            }
            let c = case(cid).unwrap_or_else(|| panic!("{id}: case {cid} is in the dataset"));
            assert_eq!(c.status, "converged", "{id}: {label}");
            let b = (!base.is_empty()).then(|| {
                let b = case(base).expect("the baseline is in the dataset");
                assert!(b.fault_kind.is_none() && b.condition_id == c.condition_id);
                b
            });
            let blade: Option<u32> = (!blade.is_empty()).then(|| blade.parse().unwrap());
            let n: u32 = n.parse().unwrap();
            let scale: f64 = scale.parse().unwrap();
            let of = |case: &str| {
                rows.iter()
                    .filter(|h| {
                        h.case_id == case
                            && h.source == *source
                            && h.component == *comp
                            && h.blade == blade
                            && h.harmonic == n
                            && h.unit == *unit
                    })
                    .collect::<Vec<_>>()
            };
            let ok = of(cid).iter().any(|h| {
                let bh = b.and_then(|b| of(&b.case_id).into_iter().next());
                let deg = 180.0 / std::f64::consts::PI;
                let want = match (q.as_str(), bh) {
                    ("magnitude", _) => (h.cos.powi(2) + h.sin.powi(2)).sqrt(),
                    ("phase_deg", _) => h.sin.atan2(h.cos) * deg,
                    ("cos", _) => h.cos,
                    ("change_magnitude", Some(b)) => {
                        ((h.cos - b.cos).powi(2) + (h.sin - b.sin).powi(2)).sqrt()
                    }
                    ("change_phase_deg", Some(b)) => (h.sin - b.sin).atan2(h.cos - b.cos) * deg,
                    _ => return false,
                } / scale;
                (want - v).abs() <= 1e-12 * v.abs().max(1.0)
            });
            assert!(ok, "{id}: {label}: {q} is {v} in the dataset");
            checked += 1;
        }
    }
    assert!(checked > 300, "{checked} values checked");
    // As many standalone files as figures, nothing else.
    assert_eq!(std::fs::read_dir(&figs).unwrap().count(), figures.len());
    // The evaluation's confusion matrix and the sweep's curve are drawn.
    assert!(page.contains("id=\"evaluation-0-confusion\""));
    assert!(page.contains("id=\"evaluation-1-sweep-0\""));
    assert!(page.contains("accuracy against sensor noise"));
}

/// `-o -` (the default) is the page on the standard output; a speed the dataset lacks is
/// said; the seed's rows the dataset has are compared.
#[test]
fn the_page_goes_to_stdout_and_says_what_it_could_not_show() {
    let tmp = tempdir();
    let ds = dataset(tmp.path());
    let (code, out, err) = rf(&[
        "report",
        ds.to_str().unwrap(),
        "--speed-kt",
        "55",
        "--compare",
        "seed000",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        out.starts_with("<!DOCTYPE html>"),
        "{}",
        &out[..80.min(out.len())]
    );
    parse(&out);
    assert!(
        out.contains(
            "no faulted case at 55 kt: the figures show the nearest speed the dataset has, 80 kt"
        ),
        "the nearest speed is said"
    );
    // Its hover pitch-link rows are seed 000 Table 6's: compared.
    assert!(out.contains("<h3>Against seed 000</h3>") && out.contains("class agreement"));
}

/// Bad flags and inputs: exit 2 with the file and the reason, and no page written.
#[test]
fn bad_inputs_are_refused_with_the_reason() {
    let tmp = tempdir();
    let ds = dataset(tmp.path());
    let d = ds.to_str().unwrap();
    let page = tmp.path().join("p.html");
    let p = page.to_str().unwrap();
    let junk = tmp.path().join("junk.json");
    std::fs::write(&junk, "{\"a\": 1}").unwrap();
    let broken = tmp.path().join("broken.json");
    std::fs::write(&broken, "{\"confusion\": [").unwrap();
    let missing = tmp.path().join("missing.json");
    let nothing = tmp.path().join("nothing");
    let cases: [(Vec<&str>, &str); 7] = [
        (
            vec!["report", d, "-o", p, "--evaluation", junk.to_str().unwrap()],
            "neither an evaluation",
        ),
        (
            vec![
                "report",
                d,
                "-o",
                p,
                "--evaluation",
                broken.to_str().unwrap(),
            ],
            "not evaluate's JSON",
        ),
        (
            vec![
                "report",
                d,
                "-o",
                p,
                "--evaluation",
                missing.to_str().unwrap(),
            ],
            "missing.json",
        ),
        (
            vec!["report", d, "-o", "/nonexistent/dir/p.html"],
            "does not exist",
        ),
        (
            vec!["report", d, "-o", p, "--svg-dir", "/nonexistent/a/b"],
            "does not exist",
        ),
        (vec!["report", d, "-o", p, "--speed-kt", "-3"], "--speed-kt"),
        (
            vec!["report", nothing.to_str().unwrap(), "-o", p],
            "nothing",
        ),
    ];
    for (args, says) in cases {
        let (code, _, err) = rf(&args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!page.exists(), "{args:?} wrote no page");
    }
    let (code, _, err) = rf(&["report", d, "--evaluation", "-", "--evaluation", "-"]);
    assert_eq!(code, Some(2), "{err}");
}
