//! `rotorfault modes` through the real binary: output formats and bad input.

use std::path::Path;

use rotorfault::rotor::presets::S76_TOML;

use crate::util::{rf, run, tempdir};

/// Writes `text` as a rotor file and returns its path.
fn write_rotor(dir: &Path, text: &str) -> String {
    let p = dir.join("rotor.toml");
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

/// 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let off = text.find(needle).expect("needle in text");
    text[..off].matches('\n').count() + 1
}

/// Runs `modes --rotor FILE` on a broken file and checks exit 2, file, line, key, no panic.
fn expect_rotor_error(text: &str, line: usize, key: &str) {
    let dir = tempdir();
    let path = write_rotor(dir.path(), text);
    let out = run(&["modes", "--rotor", &path]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        stderr.contains(&format!("{path}:{line}:")),
        "want {path}:{line}: in {stderr}"
    );
    assert!(stderr.contains(key), "want key {key} in {stderr}");
    assert!(out.stdout.is_empty());
}

#[test]
fn missing_key() {
    let text = S76_TOML.replacen("chord_m = 0.3937, ", "", 1);
    let line = line_of(&text, "{ r_m = 0.2548");
    expect_rotor_error(&text, line, "chord_m");
}

#[test]
fn unknown_key() {
    let text = S76_TOML.replacen(
        "radius_m = 6.7056",
        "radius_m = 6.7056\ncolour = \"red\"",
        1,
    );
    expect_rotor_error(&text, line_of(&text, "colour"), "colour");
}

#[test]
fn negative_mass() {
    let text = S76_TOML.replacen("mass_kg_per_m = 5.78", "mass_kg_per_m = -5.78", 1);
    let line = line_of(&text, "-5.78");
    expect_rotor_error(&text, line, "blade[0].sections[0].mass_kg_per_m");
}

#[test]
fn nan_in_a_rotor_file() {
    let text = S76_TOML.replacen("gj_n_m2 = 4.44e4", "gj_n_m2 = nan", 2);
    let line = line_of(&text, "nan");
    expect_rotor_error(&text, line, "blade[0].sections[0].gj_n_m2");
}

#[test]
fn stations_out_of_order() {
    // Move the 0.5 R station (3.3528 m) outboard of the 0.7 R one.
    let text = S76_TOML.replacen("r_m = 3.3528", "r_m = 5.0", 1);
    let line = line_of(&text, "r_m = 4.6939");
    expect_rotor_error(&text, line, "blade[0].sections[3].r_m");
}

#[test]
fn hinge_offset_beyond_the_tip() {
    let text = S76_TOML.replacen("flap_hinge_m = 0.2548", "flap_hinge_m = 9.0", 1);
    expect_rotor_error(&text, line_of(&text, "flap_hinge_m"), "root.flap_hinge_m");
}

#[test]
fn fault_on_a_missing_blade() {
    let out = run(&[
        "modes",
        "--rotor",
        "sh60",
        "--fault",
        "moisture:2%",
        "--blade",
        "5",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr.contains("--blade 5") && stderr.contains("4 blades"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"));
}

#[test]
fn bad_fault_text_and_unknown_preset() {
    for (args, want) in [
        (
            vec!["modes", "--fault", "humidity:3%"],
            "unknown fault kind",
        ),
        (vec!["modes", "--fault", "moisture:3lb"], "takes %"),
        (
            vec!["modes", "--rotor", "nope.toml"],
            "nope.toml: cannot read",
        ),
        (vec!["modes", "--modes", "0"], "--modes"),
        (vec!["modes", "--blade", "2"], "--blade"),
    ] {
        let out = run(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(want), "{args:?}: want {want} in {stderr}");
        assert!(!stderr.contains("panicked"));
    }
}

#[test]
fn json_output_has_modes_and_blades() {
    let out = run(&[
        "modes",
        "--rotor",
        "sh60",
        "--fault",
        "moisture:2.74%",
        "--blade",
        "1",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["schema_version"], 1);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 9);
    assert_eq!(modes[0]["kind"], "lag");
    assert!((modes[0]["per_rev"].as_f64().unwrap() - 0.271).abs() < 0.003);
    let hz = modes[1]["hz"].as_f64().unwrap();
    let per_rev = modes[1]["per_rev"].as_f64().unwrap();
    let omega = v["rotor_speed_rad_per_s"].as_f64().unwrap();
    assert!((hz - per_rev * omega / (2.0 * std::f64::consts::PI)).abs() < 1e-9);
    let blades = v["blades"].as_array().unwrap();
    assert_eq!(blades.len(), 4);
    assert_eq!(blades[0]["faults"][0], "moisture:2.74%");
    // The damaged blade's third mode is lower than the reference's.
    let d = blades[0]["modes"][2]["per_rev"].as_f64().unwrap();
    assert!(d < modes[2]["per_rev"].as_f64().unwrap());
    // Blades identical without faults: no blades array.
    let out = run(&["modes", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v.get("blades").is_none());
    assert!((v["properties"]["lock_number"].as_f64().unwrap() - 7.75).abs() < 0.05);
}

#[test]
fn csv_output_and_fan_plot() {
    let dir = tempdir();
    let svg = dir.path().join("fan.svg");
    let out = run(&[
        "modes",
        "--rotor",
        "s76",
        "--format",
        "csv",
        "--fan-plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "blade,faults,mode,kind,hz,per_rev,energy_flap,energy_lag,energy_torsion"
    );
    assert_eq!(lines.count(), 9);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg") && s.contains("8/rev") && s.contains("torsion 1"));
    // Only the SVG is left in the directory (atomic write, no staging file).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn help_lists_exit_codes_and_conventions() {
    let out = run(&["--help"]);
    assert_eq!(out.status.code(), Some(0));
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("Exit codes") && s.contains("psi = 0 with blade 1 over the tail"));
    let out = run(&["modes", "--help"]);
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("--fan-plot") && s.contains("KIND:SEVERITY"));
}

/// `rotorfault case` bad input: exit 2, a clear message, no panic.
#[test]
fn case_rejects_bad_input() {
    let dir = tempdir();
    let nan_rotor = write_rotor(
        dir.path(),
        &S76_TOML.replacen("mass_kg_per_m = 5.78", "mass_kg_per_m = nan", 1),
    );
    for (args, want) in [
        (
            vec![
                "case",
                "--mu",
                "0.1",
                "--trim",
                "windtunnel",
                "--ct-sigma",
                "0.3",
            ],
            "ct_over_sigma",
        ),
        (vec!["case", "--speed-kt", "-20"], "speed_kt"),
        (
            vec!["case", "--mu", "0", "--rotor", nan_rotor.as_str()],
            "mass_kg_per_m",
        ),
        (
            vec!["case", "--mu", "0", "--fault", "dent:3%"],
            "unknown fault kind",
        ),
        (
            vec![
                "case",
                "--mu",
                "0",
                "--fault",
                "moisture:2%",
                "--blade",
                "7",
            ],
            "--blade 7",
        ),
        (vec!["case"], "--speed-kt V or --mu MU"),
        (
            vec![
                "case",
                "--mu",
                "0.2",
                "--fuselage",
                "none",
                "--coupling",
                "two-way",
            ],
            "--coupling two-way needs an airframe",
        ),
        (vec!["case", "--mu", "0.2", "--coupling", "both"], "one-way"),
    ] {
        let out = run(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(want), "{args:?}: want {want} in {stderr}");
        assert!(!stderr.contains("panicked"));
    }
}

/// `--coupling two-way` iterates the rotor with the airframe and says how many iterations it
/// took; the seat's 4/rev differs from the one-way case's but stays of the same size.
#[test]
fn case_coupling_two_way_reports_its_iterations() {
    let seat = |coupling: &str| -> (f64, u64) {
        let out = run(&[
            "case",
            "--speed-kt",
            "120",
            "--aero",
            "quasi-steady",
            "--coupling",
            coupling,
            "--format",
            "json",
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{err}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let base = &v["baseline"];
        let pilot = base["stations"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["station"] == "pilot_vertical" && e["harmonic"] == 4)
            .unwrap_or_else(|| panic!("no pilot_vertical 4/rev in {}", base["stations"]));
        (
            pilot["magnitude"].as_f64().unwrap(),
            base["coupling_iterations"].as_u64().unwrap(),
        )
    };
    let (one, n1) = seat("one-way");
    let (two, n2) = seat("two-way");
    assert_eq!(n1, 0);
    assert!((2..40).contains(&n2), "{n2} iterations");
    assert!(one > 0.0 && two > 0.0);
    assert!(
        (two / one - 1.0).abs() > 1e-3 && (two / one - 1.0).abs() < 0.5,
        "{one} {two}"
    );
}

#[test]
fn case_json_has_trim_baseline_damaged_and_delta() {
    let out = run(&[
        "case",
        "--rotor",
        "sh60",
        "--mu",
        "0",
        "--weight-lb",
        "16000",
        "--fault",
        "trim_mass_loss:25%",
        "--blade",
        "1",
        "--format",
        "json",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["schema_version"], 1);
    assert!(v["trim"]["theta0_deg"].as_f64().unwrap() > 5.0);
    for part in ["baseline", "damaged"] {
        let hub = v[part]["hub"].as_array().unwrap();
        assert_eq!(hub.len(), 6 * 11);
        let tip = v[part]["tip"].as_array().unwrap();
        assert_eq!(tip.len(), 4 * 3 * 6);
        assert_eq!(v[part]["status"], "converged");
        assert!(v[part]["iterations"].as_u64().is_some());
    }
    // Loss of trim mass in hover: a 1/rev in-plane hub force within 3 % of the centrifugal
    // estimate (tests/seed000.rs says why), 25 % of the first mass moment of the 1 %R element at 0.94 R times Omega^2
    // (about 430 lb with this preset's tip mass; the seed reports about 300 lb for its
    // lighter tip).
    let fx1 = v["delta"]["hub"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["component"] == "fx" && e["harmonic"] == 1)
        .unwrap();
    let m = fx1["magnitude"].as_f64().unwrap();
    let rotor = rotorfault::rotor::presets::load("sh60").unwrap().unwrap();
    let r = rotor.radius_m;
    let want = crate::util::centrifugal_lb(&rotor, 0.25, 0.935 * r, 0.945 * r);
    assert!((m / want - 1.0).abs() < 0.03, "{m:.1} lb vs {want:.1}");
    assert_eq!(fx1["unit"], "lb");
    // The class follows Table 4 (170 / 340 lb).
    let want = if m > 340.0 { "significant" } else { "moderate" };
    assert_eq!(fx1["class"], want);
}

#[test]
fn case_runs_pitch_link_free_play_with_a_smaller_effect_than_the_pitch_link() {
    // Seed 001: a 0.015 in bearing clearance on blade 1 changes track much less than the
    // pitch link 11 clicks down, in the same direction (blade low and leading in hover).
    let flap_of = |fault: &str| -> (f64, f64) {
        let out = run(&[
            "case",
            "--mu",
            "0",
            "--weight-lb",
            "19000",
            "--fault",
            fault,
            "--format",
            "json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let get = |c: &str| {
            v["delta"]["track"]
                .as_array()
                .unwrap()
                .iter()
                .find(|t| t["blade"] == 1 && t["component"] == c)
                .unwrap()["value"]
                .as_f64()
                .unwrap()
        };
        (get("flap"), get("lag"))
    };
    let (fp_flap, fp_lag) = flap_of("freeplay:0.015in");
    let (pl_flap, pl_lag) = flap_of("pitch_link:-11clicks");
    assert!(pl_flap < 0.0 && pl_lag > 0.0, "{pl_flap} {pl_lag}");
    assert!(fp_flap < 0.0 && fp_lag > 0.0, "{fp_flap} {fp_lag}");
    assert!(
        fp_flap.abs() < 0.5 * pl_flap.abs(),
        "{fp_flap} vs {pl_flap}"
    );
}

/// Issue 18 item 12: `--fan-plot` into a directory that does not exist is a usage error (exit
/// 2) and creates nothing; before, the directory was created (at the filesystem root for
/// `/nonexistent/x.svg`).
#[test]
fn fan_plot_into_a_missing_directory_is_refused_and_creates_nothing() {
    let dir = tempdir();
    let svg = dir.path().join("missing/fan.svg");
    let out = run(&[
        "modes",
        "--rotor",
        "sh60",
        "--fan-plot",
        svg.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("missing") && err.contains("does not exist"),
        "{err}"
    );
    assert!(!dir.path().join("missing").exists());
}

/// `--version` says the crate version, the commit the build saw (when it saw a checkout) and the
/// build date.
#[test]
fn version_names_the_commit_and_the_build_date() {
    let o = run(&["--version"]);
    assert!(o.status.success());
    let v = String::from_utf8_lossy(&o.stdout).trim().to_string();
    let prefix = format!("rotorfault {} (", env!("CARGO_PKG_VERSION"));
    assert!(v.starts_with(&prefix) && v.ends_with(')'), "{v}");
    let date = v.rsplit("built ").next().unwrap().trim_end_matches(')');
    let parts: Vec<&str> = date.split('-').collect();
    assert!(
        parts.len() == 3 && parts.iter().all(|p| p.chars().all(|c| c.is_ascii_digit())),
        "{v}"
    );
    if let (_, Some(commit)) = rotorfault::dataset::code_version() {
        assert!(v.contains(&format!("commit {}", &commit[..12])), "{v}");
    }
}

/// `--progress bar` with stderr not a terminal (a batch job's log) used to print nothing: it
/// says so and writes log lines instead.
#[test]
fn a_bar_off_a_terminal_becomes_log_lines() {
    let dir = tempdir();
    let out = dir.path().join("out");
    let o = run(&[
        "run",
        crate::util::repo("campaigns/smoke.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--progress",
        "bar",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("not a terminal"), "{err}");
    assert!(err.contains("progress: 10/10 cases"), "{err}");
}

/// `completions SHELL` prints a script that names every subcommand and their flags, from the same
/// definition as `--help`; bash parses the bash one (`bash -n`), zsh's starts as a `#compdef`
/// file. A shell clap does not know is a usage error.
#[test]
fn completions_name_every_subcommand_and_bash_parses_them() {
    let subcommands = [
        "modes",
        "case",
        "plan",
        "run",
        "finalize",
        "featuremap",
        "diagnose",
        "evaluate",
        "convert",
        "hhc",
        "completions",
        "man",
    ];
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let (code, out, err) = rf(&["completions", shell]);
        assert_eq!(code, Some(0), "{shell}: {err}");
        for s in subcommands {
            assert!(out.contains(s), "{shell}: no {s}");
        }
        assert!(
            out.contains("shard-count") && out.contains("holdout"),
            "{shell}"
        );
    }
    let (_, zsh, _) = rf(&["completions", "zsh"]);
    assert!(zsh.starts_with("#compdef rotorfault"), "{}", &zsh[..40]);
    let dir = tempdir();
    let script = dir.path().join("rotorfault.bash");
    std::fs::write(&script, rf(&["completions", "bash"]).1).unwrap();
    if let Ok(o) = std::process::Command::new("bash")
        .arg("-n")
        .arg(&script)
        .output()
    {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (code, _, err) = rf(&["completions", "tcsh"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("possible values"), "{err}");
}

/// `man` prints rotorfault(1) as roff; `man -o DIR` writes it and one page per subcommand, each
/// titled as man(1) expects (rotorfault-run(1)) and carrying its own options; a directory that
/// cannot be made is an error naming it, exit 3 or 2, nothing half-written.
#[test]
fn man_pages_for_the_tool_and_every_subcommand() {
    let (code, page, err) = rf(&["man"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(page.contains(".TH rotorfault 1"), "{}", &page[..200]);
    assert!(page.contains(".SH SUBCOMMANDS") && page.contains("featuremap"));
    let dir = tempdir();
    let out = dir.path().join("man1");
    let (code, listed, err) = rf(&["man", "-o", out.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let mut files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files.len(), 14, "{files:?}");
    assert_eq!(listed.lines().count(), 14, "{listed}");
    let run = std::fs::read_to_string(out.join("rotorfault-run.1")).unwrap();
    assert!(run.contains(".TH rotorfault-run 1"), "{}", &run[..200]);
    assert!(
        run.contains("shard\\-count") && run.contains("resume"),
        "{run}"
    );
    assert!(!files.iter().any(|f| f.contains("help")), "{files:?}");
    // A file where the directory should be.
    let blocked = dir.path().join("file");
    std::fs::write(&blocked, "x").unwrap();
    let (code, _, err) = rf(&["man", "-o", blocked.join("man1").to_str().unwrap()]);
    assert!(matches!(code, Some(2) | Some(3)), "{code:?} {err}");
    assert!(err.contains("file"), "{err}");
}

/// The short flags: `run -o OUT -j 1 -q` is `--out OUT --jobs 1 --progress none` (nothing on
/// stderr), and `-q` with `--progress` is a usage error.
#[test]
fn short_flags_of_run() {
    let dir = tempdir();
    let out = dir.path().join("out");
    let campaign = crate::util::repo("campaigns/smoke.toml");
    let (code, stdout, err) = rf(&[
        "run",
        campaign.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-j",
        "1",
        "-q",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
    assert!(out.join("smoke/_SUCCESS").exists(), "{stdout}");
    let (code, _, err) = rf(&["run", campaign.to_str().unwrap(), "-q", "--progress", "log"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("cannot be used with"), "{err}");
}

/// `modes` with a fault sets each of the faulty blade's modes beside the reference's mode of the
/// same kind and order within its kind. A pitch control 70 % softer puts the second torsion
/// mode (10.8 /rev) below the reference's fourth flap mode (11.4 /rev); by position the two
/// were compared (-5.6 %), and now the torsion mode has no counterpart among the reference's
/// nine modes.
#[test]
fn modes_compares_a_faulty_blades_modes_by_kind() {
    let (code, out, err) = rf(&[
        "modes",
        "--rotor",
        "sh60",
        "--fault",
        "pitch_control:70%",
        "--blade",
        "1",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let rows = |header: &str| -> Vec<Vec<String>> {
        out.split(header)
            .nth(1)
            .unwrap()
            .lines()
            .skip(1)
            .take_while(|l| !l.trim().is_empty())
            .map(|l| l.split_whitespace().map(String::from).collect())
            .collect()
    };
    // The reference table: mode, kind, Hz, /rev, energies.
    let reference = rows("mode  kind        Hz");
    let faulty = rows("change %");
    assert_eq!(faulty.len(), reference.len(), "{out}");
    let nth = |t: &[Vec<String>], i: usize| t[..i].iter().filter(|r| r[1] == t[i][1]).count();
    let mut unmatched = 0;
    for (i, row) in faulty.iter().enumerate() {
        let kind = &row[1];
        let same: Vec<&Vec<String>> = reference.iter().filter(|r| &r[1] == kind).collect();
        match same.get(nth(&faulty, i)) {
            Some(r) => {
                let (a, b): (f64, f64) = (row[2].parse().unwrap(), r[3].parse().unwrap());
                assert!((a - b).abs() < 1e-3, "{row:?} beside {r:?}");
            }
            None => {
                assert_eq!(row[2], "-", "{row:?}");
                unmatched += 1;
            }
        }
    }
    assert_eq!(unmatched, 1, "{out}");
    assert!(
        faulty.iter().any(|r| r[1] == "torsion" && r[2] == "-"),
        "{out}"
    );
}

/// `-` is the standard input wherever a file is read and the standard output for a picture
/// (in place of the table); the names other subcommands and the campaign files use are taken
/// as aliases (`--ct-over-sigma`, `modes --svg`, `featuremap --format table`).
#[test]
fn dash_is_stdin_and_stdout_and_names_are_consistent() {
    use crate::util::run_stdin;
    // A campaign on standard input plans as the file does.
    let file = crate::util::shipped_campaign("ganguli1995_forward.toml");
    let text = std::fs::read(&file).unwrap();
    let from_file = run(&["plan", file.to_str().unwrap()]);
    let from_stdin = run_stdin(&["plan", "-"], &text);
    assert_eq!(from_file.status.code(), Some(0));
    // The same campaign hash and plan; the first line names the file (`-`), the estimate's
    // timings are this machine's.
    let plan = |o: &std::process::Output| {
        let t = String::from_utf8_lossy(&o.stdout).into_owned();
        let hash = t
            .lines()
            .next()
            .and_then(|l| l.split_once("hash"))
            .map(|x| x.1.to_string());
        let body: Vec<String> = (t.lines().skip(1))
            .filter(|l| !l.starts_with("estimate:"))
            .map(String::from)
            .collect();
        (hash, body)
    };
    assert!(
        String::from_utf8_lossy(&from_stdin.stdout).starts_with("campaign ganguli1995_forward (-)")
    );
    assert_eq!(plan(&from_stdin), plan(&from_file));
    // A rotor file on standard input: its errors name it as `-`, with the line.
    let bad = S76_TOML.replacen("radius_m", "radius_mm", 1);
    let out = run_stdin(&["modes", "--rotor", "-"], bad.as_bytes());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("-:") && err.contains("radius_mm"), "{err}");
    let good = run_stdin(
        &["modes", "--rotor", "-", "--format", "json"],
        S76_TOML.as_bytes(),
    );
    assert_eq!(good.status.code(), Some(0));
    // One input from `-` at most; a campaign on standard input names itself.
    let two = run_stdin(
        &["case", "--rotor", "-", "--thresholds", "-"],
        S76_TOML.as_bytes(),
    );
    let err = String::from_utf8_lossy(&two.stderr);
    assert_eq!(two.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--rotor, --thresholds all read the standard input"),
        "{err}"
    );
    // A directory of outputs cannot be the standard output (no directory named `-` appears).
    let dir = tempdir();
    for args in [&["run", "x.toml", "-o", "-"][..], &["man", "-o", "-"][..]] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_rotorfault"))
            .args(args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("cannot be the standard output"), "{err}");
        assert!(!dir.path().join("-").exists());
    }
    // A record against itself as its own baseline would be "no fault" whatever it holds.
    let same = run_stdin(&["diagnose", "-", "--baseline", "-"], b"{}");
    let err = String::from_utf8_lossy(&same.stderr);
    assert_eq!(same.status.code(), Some(2), "{err}");
    assert!(err.contains("RECORD, --baseline all read"), "{err}");
    let nameless = String::from_utf8_lossy(&text).replacen("name = \"ganguli1995_forward\"", "", 1);
    let out = run_stdin(&["plan", "-"], nameless.as_bytes());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("needs a `name`"), "{err}");
    // The fan plot on standard output, through the alias --svg, in place of the table.
    let fan = run(&["modes", "--rotor", "s76", "--svg", "-"]);
    let svg = String::from_utf8_lossy(&fan.stdout);
    assert!(svg.trim_start().starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(
        !svg.contains("per_rev") && !svg.contains("| mode"),
        "no table beside it"
    );
    // The campaign key's name for the thrust target.
    let thrust = |flag: &str| {
        run(&[
            "case",
            "--rotor",
            "s76",
            "--mu",
            "0.2",
            "--trim",
            "windtunnel",
            flag,
            "0.07",
            "--aero",
            "quasi-steady",
            "--format",
            "json",
        ])
    };
    let (a, b) = (thrust("--ct-sigma"), thrust("--ct-over-sigma"));
    assert_eq!(a.status.code(), Some(0));
    assert_eq!(a.stdout, b.stdout);
    // featuremap's Markdown table is also --format table.
    let dir = tempdir();
    let ds = crate::util::run_campaign_ok(
        &crate::util::shipped_campaign("smoke.toml"),
        dir.path(),
        "smoke",
    );
    let md = run(&["featuremap", ds.to_str().unwrap(), "--format", "md"]);
    let table = run(&["featuremap", ds.to_str().unwrap(), "--format", "table"]);
    assert_eq!(md.status.code(), Some(0));
    assert_eq!(md.stdout, table.stdout);
}
