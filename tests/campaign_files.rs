//! Campaign files: the JSON Schema and the parser agree, every shipped campaign is valid, the
//! planner is deterministic, and bad campaigns get file, line and key with exit code 2.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::util::run;
use rotorfault::campaign::{self, file::raw};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn schema() -> Value {
    let text = std::fs::read_to_string(root().join("schemas/campaign.schema.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn shipped() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("campaigns"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

// --- A validator for the subset of JSON Schema 2020-12 the campaign schema uses. A keyword it
// does not know fails the test, so the schema cannot silently outgrow the check.

const KNOWN: &[&str] = &[
    "$schema",
    "$id",
    "$ref",
    "$defs",
    "title",
    "description",
    "type",
    "properties",
    "required",
    "additionalProperties",
    "items",
    "enum",
    "minimum",
    "maximum",
    "exclusiveMinimum",
    "exclusiveMaximum",
    "minItems",
    "pattern",
    "oneOf",
];

fn resolve<'a>(root: &'a Value, s: &'a Value) -> &'a Value {
    match s.get("$ref").and_then(Value::as_str) {
        Some(r) => {
            let name = r.strip_prefix("#/$defs/").expect("local $ref");
            &root["$defs"][name]
        }
        None => s,
    }
}

fn validate(root: &Value, schema: &Value, v: &Value, at: &str, errors: &mut Vec<String>) {
    let s = resolve(root, schema);
    for k in s.as_object().unwrap().keys() {
        assert!(
            KNOWN.contains(&k.as_str()),
            "schema keyword {k} unknown to the test validator"
        );
    }
    if let Some(t) = s.get("type").and_then(Value::as_str) {
        let ok = match t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "string" => v.is_string(),
            "number" => v.is_number(),
            "integer" => v.is_i64() || v.is_u64(),
            "boolean" => v.is_boolean(),
            other => panic!("type {other}"),
        };
        if !ok {
            errors.push(format!("{at}: expected {t}, got {v}"));
            return;
        }
    }
    if let Some(e) = s.get("enum").and_then(Value::as_array)
        && !e.contains(v)
    {
        errors.push(format!("{at}: {v} not in {e:?}"));
    }
    if let Some(x) = v.as_f64() {
        if let Some(m) = s.get("minimum").and_then(Value::as_f64)
            && x < m
        {
            errors.push(format!("{at}: {x} < {m}"));
        }
        if let Some(m) = s.get("maximum").and_then(Value::as_f64)
            && x > m
        {
            errors.push(format!("{at}: {x} > {m}"));
        }
        if let Some(m) = s.get("exclusiveMinimum").and_then(Value::as_f64)
            && x <= m
        {
            errors.push(format!("{at}: {x} <= {m}"));
        }
        if let Some(m) = s.get("exclusiveMaximum").and_then(Value::as_f64)
            && x >= m
        {
            errors.push(format!("{at}: {x} >= {m}"));
        }
    }
    if let (Some(p), Some(text)) = (s.get("pattern").and_then(Value::as_str), v.as_str()) {
        // The only pattern in the schema: a name of letters, digits, '_', '-', '.'.
        assert_eq!(p, "^[A-Za-z0-9_.-]+$");
        if text.is_empty()
            || !text
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_.-".contains(c))
        {
            errors.push(format!("{at}: {text:?} does not match {p}"));
        }
    }
    if let Some(a) = v.as_array() {
        if let Some(n) = s.get("minItems").and_then(Value::as_u64)
            && (a.len() as u64) < n
        {
            errors.push(format!("{at}: fewer than {n} items"));
        }
        if let Some(items) = s.get("items") {
            for (i, x) in a.iter().enumerate() {
                validate(root, items, x, &format!("{at}[{i}]"), errors);
            }
        }
    }
    if let Some(o) = v.as_object() {
        let props = s.get("properties").and_then(Value::as_object);
        for r in s
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let r = r.as_str().unwrap();
            if !o.contains_key(r) {
                errors.push(format!("{at}: missing {r}"));
            }
        }
        for (k, x) in o {
            match props.and_then(|p| p.get(k)) {
                Some(ps) => validate(root, ps, x, &format!("{at}.{k}"), errors),
                None if s.get("additionalProperties") == Some(&Value::Bool(false)) => {
                    errors.push(format!("{at}: unknown key {k}"))
                }
                None => {}
            }
        }
        if let Some(one) = s.get("oneOf").and_then(Value::as_array) {
            let passing = one
                .iter()
                .filter(|alt| {
                    let mut e = Vec::new();
                    validate(root, alt, v, at, &mut e);
                    e.is_empty()
                })
                .count();
            if passing != 1 {
                errors.push(format!(
                    "{at}: {passing} of the oneOf alternatives hold, not 1"
                ));
            }
        }
    }
}

fn schema_errors(toml_text: &str) -> Vec<String> {
    let v: toml::Value = toml::from_str(toml_text).unwrap();
    let j = serde_json::to_value(v).unwrap();
    let s = schema();
    let mut e = Vec::new();
    validate(&s, &s, &j, "campaign", &mut e);
    e
}

#[test]
fn every_shipped_campaign_is_valid_by_schema_and_parser() {
    let files = shipped();
    assert!(files.len() >= 4, "{files:?}");
    for name in [
        "smoke",
        "ganguli1995_hover",
        "ganguli1995_forward",
        "training_grid",
    ] {
        assert!(
            files.iter().any(|f| f.file_stem().unwrap() == name),
            "{name}.toml is shipped"
        );
    }
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let e = schema_errors(&text);
        assert!(e.is_empty(), "{}: {e:?}", f.display());
        let c = campaign::load(&f).unwrap_or_else(|e| panic!("{e}"));
        assert!(c.case_count() > 0);
    }
}

#[test]
fn the_schema_rejects_what_the_parser_rejects() {
    // A sanity check of the validator itself on typical mistakes.
    let good = "rotor = \"sh60\"\n[conditions]\nspeed_kt = [0]\n";
    assert!(schema_errors(good).is_empty());
    assert!(
        !schema_errors("rotor = \"sh60\"\n[conditions]\nspeed_kt = [0]\nmu = [0.1]\n").is_empty()
    );
    assert!(!schema_errors("rotor = \"sh60\"\n[conditions]\nspeed_kt = []\n").is_empty());
    assert!(
        !schema_errors("rotor = \"sh60\"\nrotr = 1\n[conditions]\nspeed_kt = [0]\n").is_empty()
    );
    assert!(
        !schema_errors(
            "rotor = \"sh60\"\n[conditions]\nspeed_kt = [0]\n[[fault]]\nkind = \"dent\"\nseverity = [1]\n"
        )
        .is_empty()
    );
}

// --- The parser's keys, read from serde's own field lists.

/// The field names serde uses for struct `T`, obtained by a deserializer that records them.
fn fields<T: serde::de::DeserializeOwned>() -> BTreeSet<String> {
    struct Grab(std::cell::RefCell<Vec<&'static str>>);
    #[derive(Debug)]
    struct Stop;
    impl std::fmt::Display for Stop {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("stop")
        }
    }
    impl std::error::Error for Stop {}
    impl serde::de::Error for Stop {
        fn custom<M: std::fmt::Display>(_: M) -> Self {
            Stop
        }
    }
    impl<'de> serde::Deserializer<'de> for &Grab {
        type Error = Stop;
        fn deserialize_any<V: serde::de::Visitor<'de>>(self, _: V) -> Result<V::Value, Stop> {
            Err(Stop)
        }
        fn deserialize_struct<V: serde::de::Visitor<'de>>(
            self,
            _: &'static str,
            f: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Stop> {
            self.0.borrow_mut().extend_from_slice(f);
            Err(Stop)
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
            byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map enum
            identifier ignored_any
        }
    }
    let g = Grab(std::cell::RefCell::new(Vec::new()));
    let _ = T::deserialize(&g);
    g.0.borrow().iter().map(|s| s.to_string()).collect()
}

fn schema_keys(def: Option<&str>) -> BTreeSet<String> {
    let s = schema();
    let node = match def {
        None => &s,
        Some(d) => &s["$defs"][d],
    };
    node["properties"]
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect()
}

#[test]
fn parser_and_schema_know_the_same_keys() {
    let pairs: Vec<(Option<&str>, BTreeSet<String>)> = vec![
        (None, fields::<raw::Campaign>()),
        (Some("conditions"), fields::<raw::Conditions>()),
        (Some("model"), fields::<raw::Model>()),
        (Some("fault"), fields::<raw::FaultGrid>()),
        (Some("combined"), fields::<raw::Combined>()),
        (Some("component"), fields::<raw::Component>()),
        (Some("dissimilarity"), fields::<raw::Dissimilarity>()),
        (Some("output"), fields::<raw::Output>()),
        (Some("range"), fields::<raw::Range>()),
    ];
    for (def, parser) in pairs {
        assert!(!parser.is_empty());
        assert_eq!(parser, schema_keys(def), "keys of {def:?}");
    }
}

// --- The planner.

const GRID: &str = r#"
name = "grid"
seed = 11
rotor = "sh60"
[conditions]
speed_kt = [0, 60]
weight_lb = [15000, 16000]
[[fault]]
kind = "moisture"
severity_range = { start = 1, stop = 3, count = 3 }
blades = [1, 3]
[[combined]]
name = "pair"
faults = [
  { kind = "mass_imbalance", severity = 5, unit = "lb", blade = 2 },
  { kind = "mass_imbalance", severity = -3, unit = "lb", blade = 4 },
]
[dissimilarity]
draws = 2
mass_sd_lb = 0.2
pitch_sd_deg = 0.02
"#;

#[test]
fn plan_is_the_full_product_with_stable_distinct_ids() {
    let c = campaign::parse_str(Path::new("grid.toml"), GRID).unwrap();
    let plan = c.plan();
    // 2 draws x 4 conditions x (1 baseline + 3 severities x 2 blades + 1 combined).
    assert_eq!(plan.len(), 2 * 4 * 8);
    assert_eq!(c.case_count(), plan.len());
    let ids: BTreeSet<&str> = plan.iter().map(|p| p.id.as_str()).collect();
    assert_eq!(ids.len(), plan.len(), "ids are distinct");
    // The same text gives the same plan; comments do not change ids or the hash.
    let again =
        campaign::parse_str(Path::new("elsewhere.toml"), &format!("# a comment\n{GRID}")).unwrap();
    assert_eq!(again.plan(), plan);
    assert_eq!(again.hash(), c.hash());
    // Random access agrees with the plan.
    for p in &plan {
        assert_eq!(&c.case(p.index), p);
    }
    let names: usize = c.cases_per_fault_name().iter().map(|(_, k)| k).sum();
    assert_eq!(names, plan.len());
    // A faulted case shares its condition id with its baseline, within one draw.
    for p in &plan {
        let base = plan
            .iter()
            .find(|b| b.is_baseline() && b.condition_id == p.condition_id)
            .unwrap();
        assert_eq!(base.draw, p.draw);
        assert_eq!(base.condition, p.condition);
        assert_eq!(base.dissimilarity, p.dissimilarity);
    }
    // Dissimilarity: every blade of every draw has mass and pitch differences; the draws differ
    // and are the same at every condition.
    let d0 = c.draw_faults(0);
    let d1 = c.draw_faults(1);
    assert_eq!(d0.len(), 4 * 2);
    assert_ne!(d0, d1);
    assert_eq!(d0, c.draw_faults(0));
    // A different seed draws differently.
    let other =
        campaign::parse_str(Path::new("g.toml"), &GRID.replace("seed = 11", "seed = 12")).unwrap();
    assert_ne!(other.draw_faults(0), d0);
    // The range is written exactly: 1, 2, 3.
    let sev: BTreeSet<String> = plan
        .iter()
        .filter(|p| p.fault_name == "moisture")
        .map(|p| p.faults[0].0.severity.to_string())
        .collect();
    assert_eq!(
        sev,
        ["1%", "2%", "3%"].map(String::from).into_iter().collect()
    );
}

#[test]
fn shards_partition_the_plan() {
    let c = campaign::parse_str(
        Path::new("grid.toml"),
        &format!("{GRID}[output]\ncases_per_file = 5\n"),
    )
    .unwrap();
    let plan = c.plan();
    for n in [1, 3, 4, 7] {
        let mut seen = BTreeSet::new();
        for s in 0..n {
            let shard = rotorfault::runner::Shard { index: s, count: n };
            for ch in rotorfault::runner::chunks(&c, shard) {
                assert!(ch.len <= 5);
                for i in ch.indices() {
                    assert!(seen.insert(plan[i].id.clone()), "case in two shards");
                }
            }
        }
        assert_eq!(seen.len(), plan.len());
    }
}

#[test]
fn plan_command_counts_faults_and_shards() {
    let out = run(&[
        "plan",
        root().join("campaigns/smoke.toml").to_str().unwrap(),
        "--shard-count",
        "3",
        "--calibrate",
        "1",
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["schema_version"], 1);
    let total = v["cases"].as_u64().unwrap();
    assert_eq!(total, 10);
    let by_fault: u64 = v["by_fault"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["cases"].as_u64().unwrap())
        .sum();
    let by_shard: u64 = v["shards"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["cases"].as_u64().unwrap())
        .sum();
    assert_eq!((by_fault, by_shard), (total, total));
    assert_eq!(v["hash"].as_str().unwrap().len(), 16);
    assert!(v["calibration"]["mean_case_s"].as_f64().unwrap() > 0.0);
}

// --- Bad campaigns: file, line, key; exit 2; nothing written.

const BASE: &str = "rotor = \"sh60\"\n[conditions]\nspeed_kt = [0]\nweight_lb = [16000]\n[[fault]]\nkind = \"moisture\"\nunit = \"%\"\nseverity = [2.74]\nblades = [1]\n";

fn expect_bad(text: &str, line: usize, key: &str, why: &str) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, text).unwrap();
    let out_dir = dir.path().join("out");
    let out = run(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--progress",
        "none",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    let at = format!("bad.toml:{line}: {key}");
    assert!(err.contains(&at), "expected {at:?} in: {err}");
    assert!(err.contains(why), "expected {why:?} in: {err}");
    assert!(!out_dir.exists(), "nothing is written for a bad campaign");
}

#[test]
fn unknown_key_is_named_with_its_line() {
    expect_bad(
        &BASE.replace("blades = [1]", "blades = [1]\nseverty = [1]"),
        10,
        "",
        "unknown field `severty`",
    );
}

#[test]
fn two_way_coupling_needs_an_airframe_and_a_known_name() {
    let coupled = |fuselage: &str, coupling: &str| {
        format!("{fuselage}{BASE}[model]\naero = \"quasi-steady\"\ncoupling = \"{coupling}\"\n")
    };
    expect_bad(
        &coupled("fuselage = \"none\"\n", "two-way"),
        13,
        "model.coupling",
        "give a fuselage",
    );
    expect_bad(
        &coupled("", "both-ways"),
        12,
        "model.coupling",
        "\"one-way\" or \"two-way\"",
    );
    expect_bad(
        &format!("{BASE}[model]\nabsorbers = \"no\"\n"),
        11,
        "model.absorbers",
        "expected a boolean",
    );
}

#[test]
fn wrong_unit() {
    expect_bad(
        &BASE.replace("unit = \"%\"", "unit = \"lb\""),
        7,
        "fault[0].unit",
        "moisture takes \"%\", not \"lb\"",
    );
}

#[test]
fn empty_grid() {
    expect_bad(
        &BASE.replace("speed_kt = [0]", "speed_kt = []"),
        3,
        "conditions.speed_kt",
        "empty grid",
    );
}

#[test]
fn unknown_fault_kind() {
    expect_bad(
        &BASE.replace("kind = \"moisture\"", "kind = \"dent\""),
        6,
        "fault[0].kind",
        "unknown fault kind \"dent\"",
    );
}

#[test]
fn severity_out_of_range() {
    expect_bad(
        &BASE.replace("severity = [2.74]", "severity = [2.74, 80]"),
        8,
        "fault[0].severity[1]",
        "outside [-50, 50]",
    );
}

#[test]
fn blade_beyond_the_rotor() {
    expect_bad(
        &BASE.replace("blades = [1]", "blades = [1, 5]"),
        9,
        "fault[0].blades[1]",
        "blade 5 does not exist: the rotor has blades 1..=4",
    );
}

#[test]
fn unwritable_output_directory_is_a_configuration_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("ok.toml");
    std::fs::write(&file, BASE).unwrap();
    // A path below a regular file cannot be created, even by root.
    let blocker = dir.path().join("not-a-dir");
    std::fs::write(&blocker, "x").unwrap();
    let out = run(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        blocker.join("out").to_str().unwrap(),
        "--progress",
        "none",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("cannot create the output directory"), "{err}");
}

/// The free wake's options: `[model.wake]` is read with the free wake only, checked with its
/// key's line, and enters the case ids only when the free wake flies (other campaigns' ids
/// stay as they were).
#[test]
fn the_free_wakes_options_are_read_checked_and_named() {
    let with = |inflow: &str, wake: &str| format!("{BASE}[model]\ninflow = \"{inflow}\"\n{wake}");
    let c = campaign::parse_str(
        Path::new("w.toml"),
        &with("free-wake", "[model.wake]\nstep_deg = 10\nturns = 6\n"),
    )
    .unwrap();
    let o = c.model.options();
    assert_eq!(o.inflow, rotorfault::aero::inflow::InflowKind::FreeWake);
    assert_eq!((o.wake.step_deg, o.wake.turns), (10.0, 6.0));
    assert_eq!(o.wake.core_chords, 2.0, "unstated keys keep their defaults");
    let id = |text: &str| {
        campaign::parse_str(Path::new("w.toml"), text)
            .unwrap()
            .plan()[0]
            .id
            .clone()
    };
    let fine = id(&with("free-wake", "[model.wake]\nstep_deg = 10\n"));
    let coarse = id(&with("free-wake", "[model.wake]\nstep_deg = 20\n"));
    assert_ne!(fine, coarse);
    assert_eq!(
        id(&with("linear", "")),
        id(&format!("{BASE}[model]\ninflow = \"linear\"\n"))
    );
    expect_bad(
        &with("linear", "[model.wake]\nturns = 6\n"),
        12,
        "model.wake",
        "need inflow = \"free-wake\"",
    );
    expect_bad(
        &with("free-wake", "[model.wake]\nstep_deg = 0.1\n"),
        12,
        "model.wake",
        "must be in [1, 45]",
    );
    expect_bad(
        &with("free-wake", "[model.wake]\nsteps = 10\n"),
        13,
        "",
        "unknown field `steps`",
    );
}
