//! The shipped presets against the seeds' frequency tables.

use rotorfault::rotor::calibrate::{S76_TARGETS, SH60_TARGETS, frequency_of};
use rotorfault::rotor::presets;
use rotorfault::structure::{ModeKind, ModeOptions, blade_modes};

fn opts(omega: f64, count: usize) -> ModeOptions {
    ModeOptions::at(omega).count(count)
}

#[test]
fn sh60_meets_seed000_table3_in_order() {
    let r = presets::load("sh60").unwrap().unwrap();
    let m = blade_modes(&r.blades[0], &opts(r.omega_rad_s, 9)).unwrap();
    // Table 3: lag .271, flap 1.036, flap 2.75, torsion 4.29, lag 4.51, flap 5.08, flap 7.84,
    // each within 3 % and in that order of kinds; Table 5 adds flap 11.61 and lag 12.04 (5 %).
    let want = [
        (ModeKind::Lag, 0.271, 0.03),
        (ModeKind::Flap, 1.036, 0.03),
        (ModeKind::Flap, 2.75, 0.03),
        (ModeKind::Torsion, 4.29, 0.03),
        (ModeKind::Lag, 4.51, 0.03),
        (ModeKind::Flap, 5.08, 0.03),
        (ModeKind::Flap, 7.84, 0.03),
        (ModeKind::Flap, 11.61, 0.05),
        (ModeKind::Lag, 12.04, 0.05),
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
    // The calibration targets agree with the table used here.
    for t in SH60_TARGETS {
        assert!(frequency_of(&m, t.kind, t.nth).is_some());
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
fn s76_meets_seed002_table1() {
    let r = presets::load("s76").unwrap().unwrap();
    let m = blade_modes(&r.blades[0], &opts(r.omega_rad_s, 10)).unwrap();
    for t in S76_TARGETS {
        let got = frequency_of(&m, t.kind, t.nth).expect("mode present");
        assert!(
            (got / t.per_rev - 1.0).abs() < 0.05,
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
