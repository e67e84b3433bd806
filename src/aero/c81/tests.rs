use super::*;
use proptest::prelude::*;

/// The writer's bound on the rounding of one number (module documentation): half a unit of
/// the last of 6 characters, at most 5e-4 max(|x|, 0.1) below 1e5.
fn tol(x: f64) -> f64 {
    5e-4 * x.abs().max(0.1)
}

/// A closed-form polar over -180..180 deg: flat-plate-like lift pi sin 2a with a
/// Prandtl-Glauert factor, drag 0.01 + 1.8 sin^2 a, moment -0.1 sin 2a (1 + M).
fn closed_form(mach: &[f64], alpha: &[f64]) -> C81Table {
    let mk = |f: &dyn Fn(f64, f64) -> f64| {
        Table2::new(
            mach.to_vec(),
            alpha.to_vec(),
            alpha
                .iter()
                .flat_map(|&a| mach.iter().map(move |&m| (a, m)))
                .map(|(a, m)| f(a.to_radians(), m))
                .collect(),
        )
    };
    C81Table {
        title: "closed form".into(),
        lift: mk(&|a, m| std::f64::consts::PI * (2.0 * a).sin() / (1.0 - m * m).sqrt()),
        drag: mk(&|a, _| 0.01 + 1.8 * a.sin().powi(2)),
        moment: mk(&|a, m| -0.1 * (2.0 * a).sin() * (1.0 + m)),
    }
}

fn grid(step: f64) -> Vec<f64> {
    let n = (360.0 / step).round() as usize;
    (0..=n).map(|k| -180.0 + step * k as f64).collect()
}

fn assert_close(a: &C81Table, b: &C81Table) {
    for (x, y) in [
        (&a.lift, &b.lift),
        (&a.drag, &b.drag),
        (&a.moment, &b.moment),
    ] {
        assert_eq!(x.mach.len(), y.mach.len());
        assert_eq!(x.alpha_deg.len(), y.alpha_deg.len());
        for (p, q) in x
            .mach
            .iter()
            .chain(&x.alpha_deg)
            .chain(&x.values)
            .zip(y.mach.iter().chain(&y.alpha_deg).chain(&y.values))
        {
            assert!((p - q).abs() <= tol(*p), "{p} read back as {q}");
        }
    }
}

#[test]
fn a_closed_form_polar_reads_back_within_the_field_rounding() {
    // 5 Mach numbers (one line per row) and 12 (a continuation line per row).
    for mach in [
        vec![0.0, 0.3, 0.5, 0.7, 0.8],
        vec![
            0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85,
        ],
    ] {
        let t = closed_form(&mach, &grid(5.0));
        let text = t.to_c81_string();
        let back = C81Table::parse(&text, "cf.c81").unwrap();
        assert_eq!(back.title, "closed form");
        // Each number within half a unit of its last written decimal.
        assert_close(&t, &back);
        // Written again: the same text, byte for byte, and the same numbers, bit for bit.
        let again = back.to_c81_string();
        assert_eq!(again, text);
        assert_eq!(C81Table::parse(&again, "cf.c81").unwrap(), back);
        // The layout: header columns, 7-column fields, at most 70 columns.
        let first = text.lines().next().unwrap();
        assert_eq!(first.len(), 42);
        assert!(
            text.lines()
                .all(|l| l.len() <= 70 && l.len() % 7 == 0 || l == first)
        );
    }
}

#[test]
fn fields_use_six_characters_as_precisely_as_they_allow() {
    for (x, s) in [
        (0.0, "0."),
        (-180.0, "-180."),
        (-172.5, "-172.5"),
        (0.3, ".3"),
        (0.008123, ".00812"),
        (-0.12345, "-.1235"),
        (1.23456, "1.2346"),
        (-1.23456, "-1.235"),
        (0.999996, "1."),
        (12345.4, "12345."),
        (-12345.4, "-12345"),
    ] {
        assert_eq!(field(x), s, "{x}");
    }
    // Beyond the fixed range: exponent form that reads back.
    let big = field(1.234e7);
    assert!(big.len() <= 6 && (big.parse::<f64>().unwrap() / 1.234e7 - 1.0).abs() < 0.01);
}

#[test]
fn interpolation_reproduces_the_nodes_and_is_linear_between_them() {
    let t = C81Table::parse(
        &closed_form(&[0.0, 0.4, 0.8], &grid(10.0)).to_c81_string(),
        "i.c81",
    )
    .unwrap();
    let l = &t.lift;
    let nm = l.mach.len();
    for (i, &a) in l.alpha_deg.iter().enumerate() {
        for (j, &m) in l.mach.iter().enumerate() {
            assert_eq!(l.at(a, m), l.values[i * nm + j]);
        }
    }
    // Linear in alpha at a node Mach, in Mach at a node alpha, bilinear inside a cell.
    let v = |i: usize, j: usize| l.values[i * nm + j];
    let (i, j) = (20, 1);
    let (a0, a1) = (l.alpha_deg[i], l.alpha_deg[i + 1]);
    let (m0, m1) = (l.mach[j], l.mach[j + 1]);
    for f in [0.25, 0.5, 0.9] {
        let a = a0 + f * (a1 - a0);
        let m = m0 + f * (m1 - m0);
        let lin_a = v(i, j) + f * (v(i + 1, j) - v(i, j));
        let lin_m = v(i, j) + f * (v(i, j + 1) - v(i, j));
        assert!((l.at(a, m0) - lin_a).abs() < 1e-12);
        assert!((l.at(a0, m) - lin_m).abs() < 1e-12);
        let bil = (1.0 - f) * (1.0 - f) * v(i, j)
            + f * (1.0 - f) * v(i + 1, j)
            + (1.0 - f) * f * v(i, j + 1)
            + f * f * v(i + 1, j + 1);
        assert!((l.at(a, m) - bil).abs() < 1e-12);
    }
    // Mach clamped to the table's range; alpha wrapped by whole turns.
    assert_eq!(l.at(33.0, -0.5), l.at(33.0, 0.0));
    assert_eq!(l.at(33.0, 2.0), l.at(33.0, 0.8));
    assert!((l.at(33.0 + 360.0, 0.3) - l.at(33.0, 0.3)).abs() < 1e-12);
    assert!((l.at(-33.0 - 720.0, 0.3) - l.at(-33.0, 0.3)).abs() < 1e-12);
    assert!(l.at(f64::NAN, 0.3).is_nan() && l.at(0.0, f64::INFINITY).is_nan());
    // coefficients takes radians.
    let (cl, cd, cm) = t.coefficients(33f64.to_radians(), 0.3);
    assert!((cl - l.at(33.0, 0.3)).abs() < 1e-12);
    assert!((cd - t.drag.at(33.0, 0.3)).abs() < 1e-12);
    assert!((cm - t.moment.at(33.0, 0.3)).abs() < 1e-12);
}

/// A small valid table: 2 Mach numbers, angles -180, 0, 180 in each table.
const SMALL: &str = "\
SMALL                          2 3 2 3 2 3
          0.     .5
  -180.     0.     0.
     0.     .1     .2
   180.     0.     0.
          0.     .5
  -180.    .02    .02
     0.   .008    .01
   180.    .02    .02
          0.     .5
  -180.     0.     0.
     0.  -.014  -.015
   180.     0.     0.
";

fn err(text: &str) -> String {
    C81Table::parse(text, "t.c81").unwrap_err().to_string()
}

fn replace_line(text: &str, n: usize, with: Option<&str>) -> String {
    let mut out = String::new();
    for (k, l) in text.lines().enumerate() {
        if k + 1 == n {
            if let Some(w) = with {
                out.push_str(w);
                out.push('\n');
            }
        } else {
            out.push_str(l);
            out.push('\n');
        }
    }
    out
}

#[test]
fn the_small_table_reads() {
    let t = C81Table::parse(SMALL, "t.c81").unwrap();
    assert_eq!(t.title, "SMALL");
    assert_eq!(t.lift.mach, [0.0, 0.5]);
    assert_eq!(t.lift.alpha_deg, [-180.0, 0.0, 180.0]);
    assert_eq!(t.lift.values, [0.0, 0.0, 0.1, 0.2, 0.0, 0.0]);
    assert_eq!(t.moment.values[2..4], [-0.014, -0.015]);
    // cl halfway in alpha and Mach.
    assert!((t.lift.at(90.0, 0.25) - 0.075).abs() < 1e-15);
}

#[test]
fn malformed_tables_are_errors_naming_the_line_table_and_field() {
    // Missing Mach row (of the drag table): its first row is read as the Mach row.
    let e = err(&replace_line(SMALL, 6, None));
    assert!(e.starts_with("t.c81:6: drag table, Mach row:"), "{e}");
    assert!(e.contains("7 blank columns"), "{e}");
    // Non-monotone alpha.
    let e = err(&replace_line(SMALL, 4, Some("  -190.     .1     .2")));
    assert!(
        e.starts_with("t.c81:4: lift table, angle of row 2 of 3:"),
        "{e}"
    );
    assert!(e.contains("increase strictly"), "{e}");
    // Non-monotone Mach.
    let e = err(&replace_line(SMALL, 2, Some("          .5      0.")));
    assert!(
        e.starts_with("t.c81:2: lift table, Mach number 2 of 2:"),
        "{e}"
    );
    // NaN (and infinity) in a field.
    let e = err(&replace_line(SMALL, 8, Some("     0.    NaN    .01")));
    assert!(
        e.starts_with("t.c81:8: drag table, cd of row 2, Mach column 1 (columns 8-14): NaN"),
        "{e}"
    );
    let e = err(&replace_line(SMALL, 12, Some("     0.    inf    .01")));
    assert!(e.starts_with("t.c81:12: moment table, cm of row 2"), "{e}");
    assert!(e.contains("infinite"), "{e}");
    // Non-numeric field.
    let e = err(&replace_line(SMALL, 3, Some("  -180.     0.    abc")));
    assert!(e.starts_with("t.c81:3: lift table, row 1 of 3"), "{e}");
    assert!(e.contains("\"abc\"") && e.contains("not a number"), "{e}");
    // Truncated file: ends inside the moment table.
    let cut: String = SMALL.lines().take(11).map(|l| format!("{l}\n")).collect();
    let e = err(&cut);
    assert!(
        e.starts_with("t.c81:11: moment table, row 2 of 3: missing"),
        "{e}"
    );
    assert!(e.contains("truncated"), "{e}");
    // A row cut short.
    let e = err(&replace_line(SMALL, 4, Some("     0.     .1")));
    assert!(e.starts_with("t.c81:4: lift table, row 2 of 3:"), "{e}");
    // Alpha not covering -180..180.
    let e = err(&replace_line(SMALL, 5, Some("   170.     0.     0.")));
    assert!(
        e.starts_with("t.c81:5: lift table, angle of row 3 of 3:"),
        "{e}"
    );
    assert!(e.contains("cover -180 to 180"), "{e}");
    let e = err(&replace_line(SMALL, 7, Some("  -170.    .02    .02")));
    assert!(
        e.starts_with("t.c81:7: drag table, angle of row 1 of 3:"),
        "{e}"
    );
    // Wrong counts: too many rows claimed (the file ends), too few (text after the end).
    let e = err(&SMALL.replacen(" 2 3 2 3 2 3", " 2 3 2 3 2 4", 1));
    assert!(
        e.starts_with("t.c81:13: moment table, row 4 of 4: missing"),
        "{e}"
    );
    let e = err(&SMALL.replacen(" 2 3 2 3 2 3", " 2 2 2 3 2 3", 1));
    assert!(
        e.starts_with("t.c81:4: lift table, angle of row 2 of 2:"),
        "{e}"
    );
    let e = err(&format!("{SMALL}  999.     0.     0.\n"));
    assert!(
        e.starts_with("t.c81:14: after the moment table: text after"),
        "{e}"
    );
    // Counts of zero, one angle, absurd counts, no header.
    let e = err(&SMALL.replacen(" 2 3 2 3 2 3", " 2 3 0 3 2 3", 1));
    assert!(e.starts_with("t.c81:1: drag table, count MD"), "{e}");
    assert!(e.contains("zero"), "{e}");
    let e = err(&SMALL.replacen(" 2 3 2 3 2 3", " 2 1 2 3 2 3", 1));
    assert!(e.starts_with("t.c81:1: lift table, count NL"), "{e}");
    let e = err(&SMALL.replacen(
        "SMALL                          2 3 2 3 2 3",
        "SMALL 2 3 2 3 99999999999999999999999 3",
        1,
    ));
    assert!(e.starts_with("t.c81:1: moment table, count MM"), "{e}");
    let e = err(&SMALL.replacen(
        "SMALL                          2 3 2 3 2 3",
        "SMALL 2 3 2 3 20000 3",
        1,
    ));
    assert!(e.contains("more than 10000"), "{e}");
    assert!(err("").starts_with("t.c81:1: header: empty file"));
    assert!(err("NACA 0012\n").starts_with("t.c81:1: header: expected a title"));
    // A huge coefficient, a negative Mach number, a blank line inside a table.
    let e = err(&replace_line(SMALL, 4, Some("     0.   2e22     .2")));
    assert!(e.contains("above 1e6 in magnitude"), "{e}");
    let e = err(&replace_line(SMALL, 2, Some("         -.1     .5")));
    assert!(e.contains("not negative"), "{e}");
    let e = err(&replace_line(SMALL, 4, Some("")));
    assert!(
        e.starts_with("t.c81:4: lift table, row 2 of 3: blank line"),
        "{e}"
    );
}

#[test]
fn variants_read_the_same_table() {
    let t = C81Table::parse(SMALL, "t.c81").unwrap();
    // Blank-separated numbers, tabs, a blank-separated header with a title of any length.
    let ws = "\
SMALL 2 3 2 3 2 3
0 0.5
-180 0 0
0 0.1 0.2
180\t0\t0
0.0 0.5
-180 0.02 0.02
0 0.008 0.01
180 0.02 0.02
0 .5
-180 0 0
0 -1.4D-2 -0.015
180 0 0
";
    assert_eq!(C81Table::parse(ws, "ws.c81").unwrap(), t);
    // MBDyn's free format: line breaks anywhere.
    let ff = "# FREE FORMAT\nSMALL; 2 3 2 3 2 3\n0 0.5 -180 0 0 0 0.1\n0.2 180 0 0\n\
              0 .5 -180 .02 .02 0 .008 .01 180 .02 .02\n0 .5 -180 0 0 0 -.014 -.015 180 0 0\n";
    assert_eq!(C81Table::parse(ff, "ff.c81").unwrap(), t);
    let e = err("# FREE FORMAT\nSMALL; 2 3 2 3 2 3\n0 0.5 -180 0 0 0 0.1\n");
    assert!(
        e.starts_with("t.c81:3: lift table, cl of row 2, Mach column 2: missing"),
        "{e}"
    );
    // Fixed fields that run together (a number filling its field), left-aligned fields, and
    // the 2-column header counts zero-padded (libC81's `I0.2`).
    let fx = SMALL
        .replacen(" 2 3 2 3 2 3", "020302030203", 1)
        .replace("     0.  -.014  -.015", "     0.-.01400-.01500")
        .replace("  -180.    .02    .02", "-180.  .02    .02    ");
    assert_eq!(C81Table::parse(&fx, "fx.c81").unwrap(), t);
    // A blank-separated line that 7-column fields would cut mid-number is not misread.
    let cut = replace_line(SMALL, 4, Some("0.0 0.1000000001 0.2"));
    let c = C81Table::parse(&cut, "c.c81").unwrap();
    assert_eq!(c.lift.values[2], 0.1000000001);
    // More than 9 Mach numbers on one line when blank-separated; continuation lines when
    // fixed.
    let mach: Vec<f64> = (0..11).map(|k| 0.08 * k as f64).collect();
    let cf = closed_form(&mach, &grid(30.0));
    let fixed = C81Table::parse(&cf.to_c81_string(), "f.c81").unwrap();
    assert_close(&cf, &fixed);
    let mut joined = String::from("closed form");
    for t in [&cf.lift, &cf.drag, &cf.moment] {
        joined.push_str(&format!(" {} {}", t.mach.len(), t.alpha_deg.len()));
    }
    joined.push('\n');
    let show = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for t in [&cf.lift, &cf.drag, &cf.moment] {
        joined.push_str(&format!("{}\n", show(&t.mach)));
        for (i, a) in t.alpha_deg.iter().enumerate() {
            let row = &t.values[i * t.mach.len()..(i + 1) * t.mach.len()];
            joined.push_str(&format!("{a} {}\n", show(row)));
        }
    }
    assert_eq!(C81Table::parse(&joined, "j.c81").unwrap(), cf);
}

#[test]
fn the_shipped_tables_say_what_their_readme_says() {
    use std::f64::consts::PI;
    // (name, lift slope per rad at M 0, zero-lift angle deg, cl_max at M 0.3, cd0, Mdd, cm0)
    for (name, a0, alpha0, clmax, cd0, mdd, cm0) in [
        ("naca0012", 0.107 * 180.0 / PI, 0.0, 1.5, 0.008, 0.75, 0.0),
        ("sc1095", 5.73, -0.72, 1.4, 0.008, 0.80, -0.014),
        ("sc1094r8", 5.73, -0.72, 1.6, 0.008, 0.78, -0.014),
    ] {
        let t = C81Table::load_shipped(name).unwrap().unwrap();
        assert!(
            t.title.to_lowercase().contains("representative"),
            "{}",
            t.title
        );
        let m = 0.3;
        let beta = (1.0f64 - m * m).sqrt();
        // Lift slope from the nodes at -2 and 2 deg, against the Prandtl-Glauert slope.
        let slope = (t.lift.at(2.0, m) - t.lift.at(-2.0, m)) / 4f64.to_radians();
        assert!((slope * beta / a0 - 1.0).abs() < 2e-3, "{name}: {slope}");
        // Zero lift at alpha0 (within the rounding of the fields).
        let cl_at = t.lift.at(alpha0, m);
        assert!(cl_at.abs() < 2e-3, "{name}: cl({alpha0}) = {cl_at}");
        // Maximum lift: the smooth stall limit stays within 0.024 of cl_max (its knee).
        let peak = (0..=400)
            .map(|k| t.lift.at(k as f64 * 0.05, m))
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            peak <= clmax + 1e-3 && peak > clmax - 0.03,
            "{name}: {peak}"
        );
        // Drag: cd0 at zero angle below the drag rise, rising through Mdd.
        assert!((t.drag.at(0.0, 0.3) - cd0).abs() < 1e-5, "{name}");
        let d = |mm: f64| t.drag.at(0.0, mm);
        assert!(d(mdd - 0.15) - cd0 < 1e-4, "{name}: no rise well below Mdd");
        assert!(d(0.9) > d(mdd) && d(mdd) > d(0.3), "{name}");
        // Moment: cm0 in attached flow below Mdd, nose-down break above.
        assert!((t.moment.at(2.0, 0.3) - cm0).abs() < 1e-4, "{name}");
        assert!(t.moment.at(2.0, 0.9) < cm0 - 0.01, "{name}");
        // Flat plate at 90 deg; zero lift at +-180.
        assert!((t.drag.at(90.0, 0.3) - 2.0).abs() < 1e-3);
        assert!(t.lift.at(180.0, 0.3).abs() < 1e-9 && t.lift.at(-180.0, 0.3).abs() < 1e-9);
        // The shipped text is what the writer writes for it.
        assert_eq!(t.to_c81_string(), C81Table::shipped(name).unwrap());
    }
    // The higher-lift section lifts more, and diverges earlier.
    let hi = |n: &str| {
        let t = C81Table::load_shipped(n).unwrap().unwrap();
        (0..=400)
            .map(|k| t.lift.at(k as f64 * 0.05, 0.3))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert!(hi("sc1094r8") > hi("sc1095") + 0.15);
    assert!(C81Table::shipped("sc1096").is_none());
}

#[test]
fn from_file_names_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("missing.c81");
    let e = C81Table::from_file(&p).unwrap_err().to_string();
    assert!(e.starts_with(&p.display().to_string()), "{e}");
    let q = dir.path().join("bad.c81");
    std::fs::write(&q, replace_line(SMALL, 4, Some("     0.    NaN     .2"))).unwrap();
    let e = C81Table::from_file(&q).unwrap_err();
    assert_eq!(e.line(), Some(4));
    assert!(
        e.to_string()
            .starts_with(&format!("{}:4: lift", q.display()))
    );
    std::fs::write(&q, SMALL).unwrap();
    assert_eq!(
        C81Table::from_file(&q).unwrap(),
        C81Table::parse(SMALL, "x").unwrap()
    );
}

fn random_table() -> impl Strategy<Value = C81Table> {
    let one = (1usize..14, 0usize..12).prop_flat_map(|(nm, interior)| {
        (
            prop::collection::btree_set(0u32..1000, nm),
            prop::collection::btree_set(1u32..3600, interior),
            prop::collection::vec(-20.0f64..20.0, nm * (interior + 2)),
        )
            .prop_map(|(m, a, v)| {
                let mach: Vec<f64> = m.into_iter().map(|k| k as f64 / 1000.0).collect();
                let mut alpha = vec![-180.0];
                alpha.extend(a.into_iter().map(|k| -180.0 + k as f64 / 10.0));
                alpha.push(180.0);
                Table2::new(mach, alpha, v)
            })
    });
    (one.clone(), one.clone(), one, "[ -~]{0,40}").prop_map(|(lift, drag, moment, title)| {
        C81Table {
            title,
            lift,
            drag,
            moment,
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn random_tables_round_trip(t in random_table()) {
        let text = t.to_c81_string();
        let back = C81Table::parse(&text, "r.c81").unwrap();
        let want: String = t.title.chars().take(30).collect();
        prop_assert_eq!(back.title.as_str(), want.trim_end());
        assert_close(&t, &back);
        prop_assert_eq!(back.to_c81_string(), text);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]
    /// The binned lookup finds the interval the binary search finds, on grids with spacings
    /// from 1e-6 to 100 deg (more bins than the cap included), at nodes, between them and
    /// outside, and still when the angles were changed after the index was built.
    #[test]
    fn the_binned_lookup_is_the_binary_search(
        steps in prop::collection::vec((0u8..4, 1u32..1000), 2..80),
        probes in prop::collection::vec(-1.2f64..1.2, 1..40),
        shift in -5.0f64..5.0,
    ) {
        let mut xs = vec![-180.0];
        for (scale, k) in steps {
            let h = f64::from(k) * [1e-6, 1e-3, 0.1, 0.1][scale as usize];
            xs.push(xs[xs.len() - 1] + h);
        }
        let idx = GridIndex::new(&xs);
        let (lo, hi) = (xs[0], xs[xs.len() - 1]);
        let mut stale = xs.clone();
        for x in stale.iter_mut().skip(1) {
            *x += shift.abs();
        }
        for p in probes {
            let x = lo + (p + 0.1) / 1.2 * (hi - lo);
            prop_assert_eq!(idx.bracket(&xs, x), bracket(&xs, x), "x = {}", x);
            prop_assert_eq!(idx.bracket(&stale, x), bracket(&stale, x), "stale, x = {}", x);
            for &node in &xs {
                prop_assert_eq!(idx.bracket(&xs, node), bracket(&xs, node));
            }
        }
    }
}
