//! Hardening of the run and dataset machinery (issue 18): no stale success, exclusive staging
//! files, a lock on the run directory, page checksums and file hashes, plausible rotor files and
//! a cheap plan, exit codes and messages, and campaign texts that stay one per dataset.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::util::{rf, run_campaign};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Four hover cases (a few milliseconds each), `per_file` to a file.
fn hover(name: &str, per_file: usize) -> String {
    format!(
        "name = \"{name}\"\ndescription = \"four hover cases\"\nrotor = \"sh60\"\n[conditions]\nspeed_kt = [0]\nweight_lb = [16000]\n[[fault]]\nkind = \"moisture\"\nseverity = [1, 2, 3]\nblades = [1]\n[output]\ncases_per_file = {per_file}\n"
    )
}

/// 45 forward-flight cases, long enough (a second or two on one thread) to be caught running.
fn forward(name: &str) -> String {
    format!(
        "name = \"{name}\"\nrotor = \"sh60\"\n[conditions]\nspeed_kt = [60, 80, 100]\nweight_lb = [16000]\n[[fault]]\nkind = \"moisture\"\nseverity = [1, 2, 3]\nblades = [1, 2]\n[[fault]]\nkind = \"pitch_link\"\nunit = \"deg\"\nseverity = [-1, 1]\nblades = [1, 3]\n[[fault]]\nkind = \"tab\"\nunit = \"in\"\nseverity = [0.015]\n[output]\ncases_per_file = 2\n"
    )
}

fn spawn_run(campaign: &Path, out: &Path, extra: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_rotorfault"))
        .args([
            "run",
            campaign.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--jobs", "1", "--progress", "none"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn wait_for_files(dir: &Path, n: usize, child: &mut std::process::Child) {
    let t0 = Instant::now();
    while std::fs::read_dir(dir).map_or(0, |d| d.count()) < n {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended too soon"
        );
        assert!(t0.elapsed() < Duration::from_secs(120), "no progress");
        std::thread::sleep(Duration::from_millis(5));
    }
}

// --- Item 2: a failing finalize leaves no stale _SUCCESS; readers warn without one.

#[test]
fn a_failing_finalize_removes_success_and_manifest_and_readers_warn() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "h.toml", &hover("h", 1));
    let out = dir.path().join("out");
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(0), "{err}");
    let root = out.join("h");
    assert!(root.join("_SUCCESS").exists() && root.join("manifest.json").exists());
    std::fs::remove_file(root.join("data/harmonics/part-s0000-of-0001-c00001.parquet")).unwrap();
    let (code, _, err) = rf(&["finalize", root.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("missing"), "{err}");
    assert!(
        !root.join("_SUCCESS").exists(),
        "stale _SUCCESS after a failed finalize"
    );
    assert!(!root.join("manifest.json").exists(), "stale manifest.json");
    // featuremap still reads what is there, but says that the dataset is not complete.
    let (code, _, err) = rf(&["featuremap", root.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("warning") && err.contains("_SUCCESS"),
        "no warning about the incomplete dataset: {err}"
    );
    // A complete dataset draws no warning.
    let (code, _, err) = run_campaign(&c, &out, &["--resume"]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = rf(&["featuremap", root.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("warning"), "{err}");
}

// --- Item 3: staging files are created exclusively, never through a planted symlink.

#[test]
fn staging_files_never_follow_a_planted_symlink() {
    let dir = tempfile::tempdir().unwrap();
    let victim = write(dir.path(), "victim.txt", "precious");
    let staging = dir.path().join("staging");
    let data = dir.path().join("data");
    std::fs::create_dir_all(&staging).unwrap();
    std::fs::create_dir_all(&data).unwrap();
    // Every name the old scheme (.NAME.PID.N.tmp) could pick in this process.
    let pid = std::process::id();
    for n in 0..3000 {
        let _ = std::os::unix::fs::symlink(&victim, staging.join(format!(".a.bin.{pid}.{n}.tmp")));
        let _ = std::os::unix::fs::symlink(&victim, data.join(format!(".b.bin.{pid}.{n}.tmp")));
    }
    rotorfault::atomic::write_atomic_via(&data.join("a.bin"), &staging, b"new").unwrap();
    rotorfault::atomic::write_atomic(&data.join("b.bin"), b"new").unwrap();
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert_eq!(std::fs::read(data.join("a.bin")).unwrap(), b"new");
    assert_eq!(std::fs::read(data.join("b.bin")).unwrap(), b"new");

    // A run's probe file and finalize's manifest and _SUCCESS, in process.
    let c = rotorfault::campaign::parse_str(&dir.path().join("h.toml"), &hover("h", 4)).unwrap();
    let layout = rotorfault::dataset::Layout::new(&dir.path().join("out"), "h");
    std::fs::create_dir_all(layout.staging()).unwrap();
    let _ = std::os::unix::fs::symlink(&victim, layout.staging().join(format!(".probe.{pid}")));
    for n in 0..3000 {
        for name in ["manifest.json", "_SUCCESS"] {
            let _ = std::os::unix::fs::symlink(
                &victim,
                layout.root.join(format!(".{name}.{pid}.{n}.tmp")),
            );
        }
    }
    rotorfault::runner::run_shard(
        &c,
        &layout,
        rotorfault::runner::Shard::WHOLE,
        1,
        rotorfault::runner::Existing::Refuse,
        &|_| {},
    )
    .unwrap();
    rotorfault::dataset::finalize::finalize(&layout.root).unwrap();
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert!(layout.success().is_file());
}

// --- Item 4: one run at a time in a run directory (shards excepted).

#[test]
fn a_second_run_into_a_busy_directory_exits_2_naming_the_holder() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "f.toml", &forward("f"));
    let out = dir.path().join("out");
    let mut first = spawn_run(&c, &out, &[]);
    wait_for_files(&out.join("f/data/cases"), 1, &mut first);
    let holder = format!("pid {}", first.id());
    for extra in [&["--force"][..], &["--resume"][..]] {
        let (code, _, err) = run_campaign(&c, &out, extra);
        assert_eq!(code, Some(2), "{extra:?}: {err}");
        assert!(err.contains(&holder), "{extra:?}: who holds it? {err}");
    }
    let (code, _, err) = rf(&["finalize", out.join("f").to_str().unwrap()]);
    assert_eq!(code, Some(2), "finalize of a running directory: {err}");
    assert!(err.contains(&holder), "{err}");
    assert!(
        first.try_wait().unwrap().is_none(),
        "the first run was still running"
    );
    let o = first.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("f/_SUCCESS").exists());
}

// --- Item 9: page checksums, file hashes in the manifest, finalize --verify.

/// Byte ranges of the column chunks of a Parquet file.
fn chunk_ranges(path: &Path) -> Vec<(String, u64, u64)> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let r = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut out = Vec::new();
    for rg in r.metadata().row_groups() {
        for col in rg.columns() {
            let start = col
                .dictionary_page_offset()
                .unwrap_or(col.data_page_offset()) as u64;
            out.push((
                col.column_path().string(),
                start,
                col.compressed_size() as u64,
            ));
        }
    }
    out
}

fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[test]
fn bit_flips_in_data_pages_are_caught_on_every_read() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "b.toml", &hover("b", 4));
    let out = dir.path().join("out");
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(0), "{err}");
    let root = out.join("b");
    let harm = root.join("data/harmonics/part-s0000-of-0001-c00000.parquet");
    let clean = std::fs::read(&harm).unwrap();
    // Positions inside the pages of the value columns (past any page header).
    let mut positions = Vec::new();
    for (name, start, len) in chunk_ranges(&harm) {
        if name == "cos" || name == "sin" || name == "magnitude" {
            for k in [5, 6, 7] {
                positions.push(start + len * k / 8);
            }
        }
    }
    assert!(positions.len() >= 6, "{positions:?}");
    let mut missed = Vec::new();
    for (i, &pos) in positions.iter().enumerate() {
        let mut bytes = clean.clone();
        bytes[pos as usize] ^= 1 << (i % 8);
        std::fs::write(&harm, &bytes).unwrap();
        let (code, _, err) = rf(&["finalize", root.to_str().unwrap()]);
        if code == Some(0) {
            missed.push(format!("finalize passed a flip at byte {pos}"));
        } else {
            assert!(!root.join("_SUCCESS").exists(), "{err}");
        }
        let (code, _, _) = rf(&["featuremap", root.to_str().unwrap()]);
        if code == Some(0) {
            missed.push(format!("featuremap passed a flip at byte {pos}"));
        }
        // --resume runs the chunk again, which restores the file.
        let (code, stdout, err) = run_campaign(&c, &out, &["--resume"]);
        assert_eq!(code, Some(0), "{err}");
        if !stdout.contains("ran 4 (0 kept") {
            missed.push(format!("--resume kept a flip at byte {pos}: {stdout}"));
        }
        std::fs::write(&harm, &clean).unwrap();
    }
    assert!(missed.is_empty(), "{missed:#?}");
    assert!(
        parquet::file::reader::SerializedFileReader::new(std::fs::File::open(&harm).unwrap())
            .is_ok()
    );
}

#[test]
fn the_manifest_holds_each_files_sha256_and_finalize_verify_checks_them() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "v.toml", &hover("v", 2));
    let out = dir.path().join("out");
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(0), "{err}");
    let root = out.join("v");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("manifest.json")).unwrap())
            .unwrap();
    let mut n = 0;
    // The run's tables and the two finalize derives from them.
    for t in ["cases", "harmonics", "deltas", "features"] {
        for f in m["tables"][t]["files"].as_array().unwrap() {
            let bytes = std::fs::read(root.join(f["path"].as_str().unwrap())).unwrap();
            assert_eq!(
                f["sha256"].as_str(),
                Some(sha256_hex(&bytes).as_str()),
                "{f}"
            );
            n += 1;
        }
    }
    assert_eq!(n, 6);
    assert_eq!(m["tables"]["deltas"]["derived_from"], "cases,harmonics");
    // Timestamps: UTC, YYYY-MM-DDTHH:MM:SSZ; the data's are not after the manifest's.
    let stamp = |v: &serde_json::Value| {
        let s = v.as_str().unwrap_or_default().to_string();
        let b = s.as_bytes();
        assert!(
            b.len() == 20 && b[4] == b'-' && b[10] == b'T' && b[19] == b'Z',
            "{s:?}"
        );
        s
    };
    assert!(stamp(&m["data_created_at"]) <= stamp(&m["created_at"]));
    assert!(m["partition_by"].is_null());
    assert!(m["tables"]["cases"].get("derived_from").is_none());
    // Every key is documented in schemas/manifest.md, and every documented key is written.
    let doc = std::fs::read_to_string(crate::util::repo("schemas/manifest.md")).unwrap();
    let section = |title: &str| -> std::collections::BTreeSet<String> {
        doc.split(&format!("## {title}\n"))
            .nth(1)
            .unwrap_or_else(|| panic!("## {title}"))
            .lines()
            .take_while(|l| !l.starts_with("## "))
            .filter_map(|l| l.strip_prefix("| `"))
            .filter_map(|l| l.split('`').next())
            .map(String::from)
            .collect()
    };
    let keys = |v: &serde_json::Value| -> std::collections::BTreeSet<String> {
        v.as_object().unwrap().keys().cloned().collect()
    };
    assert_eq!(keys(&m), section("Keys"));
    let entries: std::collections::BTreeSet<String> = m["tables"]
        .as_object()
        .unwrap()
        .values()
        .flat_map(&keys)
        .collect();
    assert_eq!(entries, section("Table entries"));
    assert_eq!(
        keys(&m["tables"]["cases"]["files"][0]),
        section("File entries")
    );
    let (code, stdout, err) = rf(&["finalize", "--verify", root.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert!(stdout.contains("6 files"), "{stdout}");
    // A derived table changed after finalize is caught too, and a finalize writes it again.
    let features = root.join("data/features/part-00000.parquet");
    let clean = std::fs::read(&features).unwrap();
    let mut flipped = clean.clone();
    flipped[clean.len() / 2] ^= 1;
    std::fs::write(&features, &flipped).unwrap();
    let (code, _, err) = rf(&["finalize", "--verify", root.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("features/part-00000.parquet: SHA-256"),
        "{err}"
    );
    let (code, _, err) = rf(&["finalize", root.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(
        std::fs::read(&features).unwrap(),
        clean,
        "derived again, byte for byte"
    );
    // A flip in the footer (the campaign text), which no page checksum covers.
    let p = root.join("data/cases/part-s0000-of-0001-c00001.parquet");
    let mut bytes = std::fs::read(&p).unwrap();
    let at = bytes
        .windows(9)
        .rposition(|w| w == b"[[fault]]")
        .expect("campaign text in the footer");
    bytes[at + 2] ^= 0x20;
    std::fs::write(&p, &bytes).unwrap();
    let (code, _, err) = rf(&["finalize", "--verify", root.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("part-s0000-of-0001-c00001.parquet") && err.contains("SHA-256"),
        "{err}"
    );
    // --verify only reads: the directory is as it was.
    assert!(root.join("_SUCCESS").exists());
}

// --- Item 10: implausible rotor and fuselage properties; planning a large campaign.

#[test]
fn implausible_rotor_and_fuselage_properties_are_errors_naming_line_and_key() {
    // The preset with its polar section (the keys of a polar airfoil, cm0 among them).
    let sh60 = &rotorfault::rotor::presets::sh60_text_with_polar();
    let file = Path::new("r.toml");
    for (key, value) in [
        ("mass_kg_per_m", "1.8e19"),
        ("ei_flap_n_m2", "3.0e25"),
        ("gj_n_m2", "1e-30"),
        ("chord_m", "400.0"),
        ("radius_m", "9000.0"),
        ("rotor_speed_rad_per_s", "1.0e7"),
        ("induced_power_factor", "0.5"),
        ("cm0", "3.0"),
    ] {
        let at = sh60
            .find(&format!("{key} = "))
            .unwrap_or_else(|| panic!("{key} in the preset"));
        let start = at + key.len() + 3;
        let end = start + sh60[start..].find([',', '}', '\n', ' ']).unwrap();
        let text = format!("{}{value}{}", &sh60[..start], &sh60[end..]);
        let line = sh60[..at].matches('\n').count() + 1;
        let t0 = Instant::now();
        let e = rotorfault::rotor::file::parse_str(file, &text)
            .err()
            .unwrap_or_else(|| panic!("{key} = {value} accepted"));
        assert!(t0.elapsed() < Duration::from_secs(1));
        let msg = e.to_string();
        assert!(
            msg.contains(key) && msg.contains("r.toml") && msg.contains(&format!(":{line}")),
            "{key}: {msg}"
        );
    }
    let fus = rotorfault::fuselage::presets::text("sh60").unwrap();
    let at = fus.find("mass_kg = ").unwrap() + "mass_kg = ".len();
    let end = at + fus[at..].find('\n').unwrap();
    let text = format!("{}1.0e30{}", &fus[..at], &fus[end..]);
    let e = rotorfault::fuselage::file::parse_str(Path::new("f.toml"), &text)
        .expect_err("a 1e30 kg airframe accepted");
    assert!(e.to_string().contains("mass_kg"), "{e}");
}

#[test]
fn a_million_case_campaign_is_planned_in_well_under_a_second_per_pass() {
    // 2000 conditions x (1 baseline + 500 faults) = 1,002,000 cases.
    let text = "name = \"big\"\nrotor = \"sh60\"\n[conditions]\nspeed_kt_range = { start = 0.0, stop = 150.0, count = 500 }\nweight_lb = [14000, 15000, 16000, 17000]\n[[fault]]\nkind = \"moisture\"\nseverity_range = { start = 0.5, stop = 5.0, count = 125 }\n";
    let t0 = Instant::now();
    let c = rotorfault::campaign::parse_str(Path::new("big.toml"), text).unwrap();
    assert_eq!(c.case_count(), 1_002_000);
    let h1 = c.hash();
    let h2 = c.hash();
    let dt = t0.elapsed();
    assert_eq!(h1, h2);
    assert!(
        dt < Duration::from_secs(3),
        "loading and hashing 1e6 cases took {dt:?}"
    );
}

// --- Item 11: exit codes and messages.

#[test]
fn a_success_marker_that_is_a_directory_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "d.toml", &hover("d", 4));
    let out = dir.path().join("out");
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(0), "{err}");
    let success = out.join("d/_SUCCESS");
    std::fs::remove_file(&success).unwrap();
    std::fs::create_dir(&success).unwrap();
    let (code, _, err) = run_campaign(&c, &out, &["--force"]);
    assert_eq!(code, Some(2), "{err}");
    let (code, _, err) = rf(&["finalize", out.join("d").to_str().unwrap()]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("_SUCCESS"), "{err}");
}

#[test]
fn a_symlinked_staging_directory_and_a_dangling_out_exit_2_with_a_reason() {
    let dir = tempfile::tempdir().unwrap();
    let c = write(dir.path(), "s.toml", &hover("s", 4));
    // --out a symlink to nothing: not "File exists".
    let out = dir.path().join("out");
    std::os::unix::fs::symlink(dir.path().join("nowhere/at/all"), &out).unwrap();
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(!err.contains("File exists"), "{err}");
    assert!(err.contains("symlink") && err.contains("nowhere"), "{err}");
    // .staging a symlink (to another file system, or anywhere): refused before any case runs.
    let out = dir.path().join("out2");
    std::fs::create_dir_all(out.join("s")).unwrap();
    let elsewhere =
        tempfile::tempdir_in("/dev/shm").unwrap_or_else(|_| tempfile::tempdir().unwrap());
    std::os::unix::fs::symlink(elsewhere.path(), out.join("s/.staging")).unwrap();
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains(".staging"), "{err}");
}

#[test]
fn messages_cut_long_values_and_escape_control_characters() {
    let dir = tempfile::tempdir().unwrap();
    // A 100 KB fault name (invalid: it holds a quote).
    let long = format!("a\\\"{}", "x".repeat(100_000));
    let text = hover("m", 4).replace(
        "blades = [1]\n",
        &format!("blades = [1]\nname = \"{long}\"\n"),
    );
    let c = write(dir.path(), "m.toml", &text);
    let (code, _, err) = run_campaign(&c, &dir.path().join("out"), &[]);
    assert_eq!(code, Some(2), "{}", &err[..err.len().min(500)]);
    assert!(err.len() < 4000, "a {} byte message", err.len());
    // A fault name with an ANSI escape never reaches the terminal raw.
    let text = hover("e", 4).replace(
        "blades = [1]\n",
        "blades = [1]\nname = \"\\u001b[31mred\\u001b[0m\"\n",
    );
    let c = write(dir.path(), "e.toml", &text);
    let (_, stdout, err) = run_campaign(&c, &dir.path().join("out"), &[]);
    assert!(
        !stdout.contains('\u{1b}') && !err.contains('\u{1b}'),
        "{stdout:?} {err:?}"
    );
    // Nor a path that holds one.
    let (code, _, err) = rf(&["finalize", "/nonexistent/\u{1b}[2Jx"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        !err.contains('\u{1b}') && err.contains("\\u{1b}"),
        "{err:?}"
    );
}

// --- Item 13: a resumed run keeps one campaign text.

#[test]
fn resume_and_finalize_refuse_a_changed_campaign_text() {
    let dir = tempfile::tempdir().unwrap();
    let text = hover("t", 1);
    let c = write(dir.path(), "t.toml", &text);
    let out = dir.path().join("out");
    let (code, _, err) = run_campaign(&c, &out, &[]);
    assert_eq!(code, Some(0), "{err}");
    // The same cases (same hash), another description and a comment.
    let edited = format!(
        "# edited\n{}",
        text.replace("four hover cases", "four hover cases, edited")
    );
    std::fs::write(&c, &edited).unwrap();
    let (code, _, err) = run_campaign(&c, &out, &["--resume"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("campaign text"), "{err}");
    // A shard does not join the files of another text, and finalize refuses files of two
    // texts brought together.
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    std::fs::write(&c, &text).unwrap();
    let (code, _, err) = run_campaign(&c, &a, &["--shard-index", "0", "--shard-count", "2"]);
    assert_eq!(code, Some(0), "{err}");
    std::fs::write(&c, &edited).unwrap();
    let (code, _, err) = run_campaign(&c, &a, &["--shard-index", "1", "--shard-count", "2"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("campaign text"), "{err}");
    let (code, _, err) = run_campaign(&c, &b, &["--shard-index", "1", "--shard-count", "2"]);
    assert_eq!(code, Some(0), "{err}");
    for t in ["cases", "harmonics"] {
        for e in std::fs::read_dir(b.join("t/data").join(t)).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), a.join("t/data").join(t).join(e.file_name())).unwrap();
        }
    }
    let (code, _, err) = rf(&["finalize", a.join("t").to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("campaign text"), "{err}");
}
