//! The shipped presets: calibrated to the seeds' frequency tables (the tests below hold each
//! fit at the precision it reaches, which is a check of the fit, not a verification), and one
//! independent check of the published blade data the SH-60 preset starts from.

use std::path::Path;

use rotorfault::rotor::{file, presets};
use rotorfault::structure::calibrate::{S76_TARGETS, SH60_TARGETS, frequency_of};
use rotorfault::structure::{ModeKind, ModeOptions, blade_modes};

fn opts(omega: f64, count: usize) -> ModeOptions {
    ModeOptions::at(omega).count(count)
}

#[test]
fn sh60_is_calibrated_to_seed000_table3() {
    // Calibrated, not verified: four scale factors (flap EI, lag EI, inboard mass, pitch-link
    // stiffness) were fitted to these nine frequencies (examples/calibrate.rs). Held at the
    // precision the fit reaches: Table 3's seven within 1 % (largest residual 0.83 %, third
    // flap), Table 5's fifth flap within 1.5 % (-1.43 %: the UH-60A mass distribution places it
    // lower whatever the stiffness factors) and third lag within 1 %; kinds in Table 3's order.
    let r = presets::load("sh60").unwrap().unwrap();
    let m = blade_modes(&r.blades[0], &opts(r.omega_rad_s, 9)).unwrap();
    let want = [
        (ModeKind::Lag, 0.271, 0.01),
        (ModeKind::Flap, 1.036, 0.01),
        (ModeKind::Flap, 2.75, 0.01),
        (ModeKind::Torsion, 4.29, 0.01),
        (ModeKind::Lag, 4.51, 0.01),
        (ModeKind::Flap, 5.08, 0.01),
        (ModeKind::Flap, 7.84, 0.01),
        (ModeKind::Flap, 11.61, 0.015),
        (ModeKind::Lag, 12.04, 0.01),
    ];
    for (i, (kind, per_rev, tol)) in want.iter().enumerate() {
        let got = m.per_rev(i);
        assert_eq!(m.modes[i].kind, *kind, "mode {} kind", i + 1);
        assert!(
            (got / per_rev - 1.0).abs() < *tol,
            "mode {} ({kind:?}): {got:.4} vs {per_rev}",
            i + 1
        );
    }
    // The targets the calibration fits are this table, mode for mode.
    assert_eq!(SH60_TARGETS.len(), want.len());
    for t in SH60_TARGETS {
        let got = frequency_of(&m, t.kind, t.nth).expect("target mode present");
        let (_, per_rev, tol) = want
            .iter()
            .filter(|w| w.0 == t.kind)
            .nth(t.nth)
            .expect("target in the table");
        assert_eq!(t.per_rev, *per_rev, "{:?} {}", t.kind, t.nth + 1);
        assert!((got / per_rev - 1.0).abs() < *tol);
    }
}

#[test]
fn the_published_uh60a_blade_data_reproduce_an_independent_finite_element_solution() {
    // Independent of the calibration: the UH-60A property set (Yeo) the SH-60 preset starts
    // from, without the fitted factors, with coupling removed (no twist, no chordwise CG
    // offset), against an independent uncoupled finite-element solution of the same data
    // (docs/references.md section 4: flap 1.035, 2.839, 5.035, 7.892 /rev at 27 rad/s, three
    // decimals). Held to 0.0006 /rev: the reference's rounding (0.0005) plus our mesh error
    // (1e-5); measured within 0.0004 (second flap 2.8393).
    let text = presets::text("sh60").unwrap();
    let mut rotor = file::parse_str_unscaled(Path::new("sh60"), text).unwrap();
    let b = &mut rotor.blades[0];
    for s in &mut b.sections {
        s.twist_rad = 0.0;
        s.cg_offset_m = 0.0;
    }
    let m = blade_modes(b, &opts(27.0, 12)).unwrap();
    for (i, want) in [1.035, 2.839, 5.035, 7.892].iter().enumerate() {
        let got = frequency_of(&m, ModeKind::Flap, i).unwrap();
        assert!(
            (got - want).abs() < 6e-4,
            "flap {}: {got:.5} vs {want}",
            i + 1
        );
    }
}

#[test]
fn sh60_lock_number_and_geometry() {
    let r = presets::load("sh60").unwrap().unwrap();
    let lock = r.lock_number(0);
    assert!((lock / 8.0 - 1.0).abs() < 0.05, "Lock number {lock}");
    // Solidity 0.0826 (seed 001 Table 1) from chord 20.76 in and R = 26.83 ft within 1 %: the
    // seed's own chord and radius give 4 c/(pi R) = 0.0822, 0.5 % below its stated value.
    assert!(
        (r.solidity() / 0.0826 - 1.0).abs() < 0.01,
        "{}",
        r.solidity()
    );
    // Tip speed 725 ft/s (seed 001) within 0.2 %.
    let tip_ft_s = r.tip_speed_m_s() / rotorfault::units::M_PER_FT;
    assert!((tip_ft_s / 725.0 - 1.0).abs() < 0.002, "{tip_ft_s}");
    assert_eq!(r.num_blades(), 4);
    assert!(r.blades_identical());
}

#[test]
fn s76_is_calibrated_to_seed002_table1() {
    // Calibrated: flap EI, lag EI and the pitch-link stiffness of a uniform blade fitted to
    // these six. Held at the precision the fit reaches: 1.6 %, except the second flap at 3.5 %
    // (-3.45 %): a uniform blade with this hinge offset cannot place both the second and third
    // flap modes (their ratio is 1.70 in the table, at least 1.79 for any uniform stiffness),
    // so the fit splits the difference between them.
    let r = presets::load("s76").unwrap().unwrap();
    let m = blade_modes(&r.blades[0], &opts(r.omega_rad_s, 10)).unwrap();
    for t in S76_TARGETS {
        let got = frequency_of(&m, t.kind, t.nth).expect("mode present");
        let tol = if t.kind == ModeKind::Flap && t.nth == 1 {
            0.035
        } else {
            0.016
        };
        assert!(
            (got / t.per_rev - 1.0).abs() < tol,
            "{:?} {}: {got:.4} vs {}",
            t.kind,
            t.nth + 1,
            t.per_rev
        );
    }
    let lock = r.lock_number(0);
    assert!((lock / 10.8 - 1.0).abs() < 0.01, "Lock number {lock}");
    assert!(
        (r.solidity() / 0.07476 - 1.0).abs() < 0.005,
        "{}",
        r.solidity()
    );
    assert!((r.blades[0].root.delta3_rad.to_degrees() - 17.0).abs() < 1e-9);
}

/// The presets' section and inflow data are the sourced ones (issue 13, defects 2 and 3): the
/// SC1095's cm_c/4 = -0.014 and zero-lift angle -0.72 deg (cl0 = 5.73 x 0.72 deg), and the
/// induced-power factor 1.15; a rotor file that does not state kappa gets ideal momentum
/// theory.
#[test]
fn presets_carry_the_sc1095_moment_and_camber_and_kappa() {
    for name in ["sh60", "s76"] {
        let r = rotorfault::rotor::presets::load(name).unwrap().unwrap();
        let a = &r.airfoils[0];
        assert_eq!(a.name, "SC1095");
        assert_eq!(a.cm0, -0.014);
        let alpha0_deg = -(a.cl0 / a.lift_slope_per_rad).to_degrees();
        assert!((alpha0_deg + 0.72).abs() < 0.005, "{name}: {alpha0_deg}");
        assert_eq!(r.induced_power_factor, 1.15);
    }
    let text = rotorfault::rotor::presets::text("sh60").unwrap();
    let at = text.find("induced_power_factor").unwrap();
    let end = at + text[at..].find('\n').unwrap();
    let without = format!("{}{}", &text[..at], &text[end + 1..]);
    let r = rotorfault::rotor::file::parse_str(std::path::Path::new("r.toml"), &without).unwrap();
    assert_eq!(r.induced_power_factor, 1.0);
}

/// The preset's shipped SC1095 C81 table (issue 13, build item 1), `[[airfoil]] c81 =
/// "sc1095"`, against the SC1095 polar it carried before: the rotor file reads it, the summary
/// polar read off the table is the polar's (the table was built from the same published
/// section data), and
/// the trimmed cases come close to the polar's: collective 9.51 against 9.62 deg in hover,
/// 12.77 against 12.80 deg at 140 kt (measured; held to 0.2 and 1 deg). A check that the
/// table reaches the blade elements, not of the table: the two differ by what the table adds
/// (its own lift-slope and stall variation with Mach, drag rise and moment break), which
/// src/aero/tables/README.md states as representative.
#[test]
fn a_rotor_file_names_a_c81_table_for_its_section() {
    use rotorfault::case::{CaseSpec, Condition, ModelOptions, Speed, run_case};
    use rotorfault::rotor::presets::{
        sh60_rotor_alone, sh60_text_with_polar, sh60_without_airframe,
    };
    // Both without the airframe (the flat plate these trims were measured with).
    let r = sh60_rotor_alone().unwrap();
    let foil = &r.airfoils[0];
    assert!(foil.table.is_some());
    let path = std::path::Path::new("r.toml");
    let polar = sh60_without_airframe(
        rotorfault::rotor::file::parse_str(path, &sh60_text_with_polar()).unwrap(),
    );
    assert!(polar.airfoils[0].table.is_none());
    let p = &polar.airfoils[0];
    assert!(
        (foil.lift_slope_per_rad / p.lift_slope_per_rad - 1.0).abs() < 0.01,
        "{foil:?}"
    );
    assert!(
        (foil.cl0 - p.cl0).abs() < 0.005 && (foil.cm0 - p.cm0).abs() < 0.002,
        "{foil:?}"
    );
    let trim = |rotor: &rotorfault::rotor::Rotor, kt: f64| {
        let spec = CaseSpec {
            fuselage: None,
            rotor: rotor.clone(),
            condition: Condition::propulsive(Speed::Knots(kt), 16_000.0 * 4.448_221_615_260_5),
            faults: vec![],
            options: ModelOptions::default(),
        };
        run_case(&spec).unwrap().trim
    };
    for (kt, tol) in [(0.0, 0.2), (140.0, 1.0)] {
        let (t, q) = (trim(&r, kt), trim(&polar, kt));
        assert!(
            (t.theta0_deg - q.theta0_deg).abs() < tol,
            "{kt} kt: {t:?} vs {q:?}"
        );
    }
    // The polar's keys beside a table are refused, naming the key and its line; so is an
    // unknown table, naming it.
    let with_table = rotorfault::rotor::presets::SH60_TOML;
    let both = with_table.replace("c81 = \"sc1095\"", "c81 = \"sc1095\"\ncm0 = -0.02");
    let e = rotorfault::rotor::file::parse_str(path, &both)
        .unwrap_err()
        .to_string();
    assert!(e.contains("cm0") && e.contains("r.toml:"), "{e}");
    let missing = with_table.replace("c81 = \"sc1095\"", "c81 = \"no_such.c81\"");
    let e = rotorfault::rotor::file::parse_str(path, &missing)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no_such.c81"), "{e}");
    let half = with_table.replace("c81 = \"sc1095\"", "lift_slope_per_rad = 5.73");
    let e = rotorfault::rotor::file::parse_str(path, &half)
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing cl0"), "{e}");
}

/// Propulsive trim beside UH-60A level-flight tests (issue 13, defect 4; docs/validation.md
/// section 9): the SH-60 rotor with the SC1095 table on GenHel's UH-60A airframe at the flight
/// test's weight, CG and density altitude, the stabilator at its measured incidence. The
/// fuselage pitch attitude lies within 2 deg of the flight test's at 50-163 kt (measured
/// 1.6 deg at most; the digitized attitude is read to about 0.1 deg: the bound is a
/// comparison's, not a reference's precision), and
/// at 50-72 kt, where the airframe sits in the rotor's wash, the flat plate alone is at least
/// 2.5 deg more nose-up than the test (measured 3.1-4.4): the airframe model's fuselage moment
/// and stabilator are what bring it there. Power: within 10 % at 50-72 kt, short by at most
/// 35 % above (measured 32 % at 163 kt: the seeds' SH-60 blade, a representative table). A
/// comparison with flight data, not a verification.
#[test]
fn the_trim_beside_uh60a_level_flight_tests() {
    use rotorfault::case::{CaseSpec, Condition, ModelOptions, Speed, run_case};
    let text = std::fs::read_to_string(crate::util::repo(
        "tests/data/uh60a/ballin_b1_level_flight.csv",
    ))
    .unwrap();
    let rows: Vec<Vec<f64>> = (text.lines())
        .filter(|l| !l.starts_with('#') && !l.starts_with("speed"))
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 9);
    let rho = rotorfault::units::isa_density_kg_m3(5250.0 * 0.3048).unwrap();
    let trim = |kt: f64, stab: f64, airframe: bool| {
        let mut rotor =
            rotorfault::rotor::presets::sh60_on_uh60a_airframe(351.0, 231.5, Some(stab)).unwrap();
        if !airframe {
            let h = rotor.helicopter.as_mut().unwrap();
            h.airframe = None;
            h.flat_plate_area_m2 = 24.6 * 0.3048 * 0.3048;
        }
        let mut condition =
            Condition::propulsive(Speed::Knots(kt), 16_000.0 * rotorfault::units::N_PER_LBF);
        condition.density_kg_m3 = rho;
        let spec = CaseSpec {
            fuselage: None,
            rotor,
            condition,
            faults: vec![],
            options: ModelOptions::default(),
        };
        let t = run_case(&spec).unwrap().trim;
        (
            3.0 - t.alpha_s_deg,
            t.main_rotor_power_w / rotorfault::units::W_PER_HP,
        )
    };
    for r in rows.iter().filter(|r| r[0] > 40.0) {
        let (kt, pitch, stab, hp) = (r[0], r[4], r[7], r[8]);
        let (ours, power) = trim(kt, stab, true);
        assert!(
            (ours - pitch).abs() < 2.0,
            "{kt} kt: pitch {ours} vs {pitch}"
        );
        let short = 1.0 - power / hp;
        let bound = if kt < 80.0 { 0.10 } else { 0.35 };
        assert!(short.abs() < bound, "{kt} kt: power {power} vs {hp}");
        if kt < 80.0 {
            let (plate, _) = trim(kt, stab, false);
            assert!(
                plate - pitch > 2.5,
                "{kt} kt: flat plate {plate} vs {pitch}"
            );
        }
    }
}
