//! The beam finite elements against independent references (docs/references.md section 1, held as
//! data in `rotorfault::structure::reference`).
//!
//! Tolerances: the tabulated references are given to 5-6 significant figures, so 0.01 %
//! (non-rotating, exact roots) and 0.05 % (Wright et al.) are what the tables support; the
//! derived hinged-beam and torsion tables carry 4-5 figures, hence 0.2 %; the rigid-blade
//! closed forms are exact and the elastic correction at S = 10 is about 1e-6.

use rotorfault::rotor::{Blade, RootKind};
use rotorfault::structure::ModeKind;
use rotorfault::structure::reference::{
    CANTILEVER_BETA_L, HINGED_FLAP, HINGED_LAG, TORSION_SPRING, WRIGHT_1982, cable_per_rev,
    rigid_uniform_per_rev,
};

use crate::util::{modes, of_kind, rel};

/// Mesh named by the tests: 20 equal elements.
const MESH: usize = 20;

/// A cantilever whose lag and torsion modes stay out of the way of the flap modes.
fn cantilever() -> Blade {
    Blade::uniform(RootKind::Hingeless, 0.0, 1.0, 1.0, 1.0, 50.0, 1e4)
}

#[test]
fn nonrotating_cantilever_beta_l() {
    let m = modes(&cantilever(), 0.0, MESH, 12);
    let flap = of_kind(&m, ModeKind::Flap);
    for (i, want) in CANTILEVER_BETA_L.iter().enumerate() {
        let got = flap[i].sqrt();
        assert!(
            rel(got, *want) < 1e-4,
            "mode {}: beta L {got} vs {want}",
            i + 1
        );
    }
}

#[test]
fn rotating_cantilever_wright_1982() {
    for (rot, want) in WRIGHT_1982.iter().filter(|r| r.0 > 0.0) {
        let m = modes(&cantilever(), *rot, MESH, 16);
        let flap = of_kind(&m, ModeKind::Flap);
        for i in 0..3 {
            assert!(
                rel(flap[i], want[i]) < 5e-4,
                "rotation {rot} mode {}: {} vs {}",
                i + 1,
                flap[i],
                want[i]
            );
        }
    }
}

#[test]
fn spinning_cable_limit() {
    // EI/(m W^2 L^4) = 1e-7: the bending contribution is below 1e-5 of the tension term.
    let b = Blade::uniform(RootKind::Articulated, 0.0, 1.0, 1.0, 1e-7, 1.0, 1e4);
    let m = modes(&b, 1.0, 40, 12);
    let flap = of_kind(&m, ModeKind::Flap);
    for k in 1..=3 {
        let want = cable_per_rev(k);
        assert!(
            rel(flap[k - 1], want) < 1e-3,
            "cable {k}: {} vs {want}",
            flap[k - 1]
        );
    }
}

#[test]
fn rigid_articulated_blade_sh60_offset() {
    // e/R = 0.0466 gives 1.0360 and 0.2708 (docs/references.md), to 0.1 %; a stiff blade (S = 10)
    // meets the exact closed forms to 1e-5, from below (the rigid shape is admissible).
    let e = 0.0466;
    let b = Blade::uniform(RootKind::Articulated, e, 1.0, 1.0, 10.0, 10.0, 1e3);
    let m = modes(&b, 1.0, MESH, 6);
    let flap = of_kind(&m, ModeKind::Flap);
    let lag = of_kind(&m, ModeKind::Lag);
    assert!(rel(flap[0], 1.0360) < 1e-3, "flap {}", flap[0]);
    assert!(rel(lag[0], 0.2708) < 1e-3, "lag {}", lag[0]);
    let (nf, nl) = rigid_uniform_per_rev(e);
    assert!(
        rel(lag[0], nl) < 1e-5 && lag[0] <= nl * (1.0 + 1e-12),
        "lag {} vs {nl}",
        lag[0]
    );
    assert!(
        rel(flap[0], nf) < 1e-5 && flap[0] <= nf * (1.0 + 1e-12),
        "flap {} vs {nf}",
        flap[0]
    );
}

#[test]
fn hinged_uniform_beam_table() {
    for (e, s, want) in HINGED_FLAP {
        let b = Blade::uniform(RootKind::Articulated, e, 1.0, 1.0, s, 50.0 * s, 1e4);
        let m = modes(&b, 1.0, MESH, 16);
        let flap = of_kind(&m, ModeKind::Flap);
        for i in 0..4 {
            assert!(
                rel(flap[i], want[i]) < 2e-3,
                "e={e} S={s} mode {}: {} vs {}",
                i + 1,
                flap[i],
                want[i]
            );
        }
    }
    // Lag with the same EI as flap: w_lag^2 = w_flap^2 - W^2 exactly.
    for (s, want) in HINGED_LAG {
        let b = Blade::uniform(RootKind::Articulated, 0.05, 1.0, 1.0, s, s, 1e4);
        let m = modes(&b, 1.0, MESH, 16);
        let lag = of_kind(&m, ModeKind::Lag);
        let flap = of_kind(&m, ModeKind::Flap);
        for i in 0..3 {
            assert!(
                rel(lag[i], want[i]) < 2e-3,
                "lag S={s} mode {}: {} vs {}",
                i + 1,
                lag[i],
                want[i]
            );
            assert!(rel(lag[i].powi(2), flap[i].powi(2) - 1.0) < 1e-6);
        }
    }
}

#[test]
fn torsion_with_root_spring() {
    // Unit GJ, Ip, L and W; the spring is the control system (pitch link k times arm^2).
    for (k, roots) in TORSION_SPRING {
        let mut b = Blade::uniform(RootKind::Articulated, 0.0, 1.0, 1.0, 1e3, 1e3, 1.0);
        b.root.pitch_link_stiffness_n_per_m = k;
        b.root.pitch_horn_arm_m = 1.0;
        let m = modes(&b, 1.0, MESH, 24);
        let tor = of_kind(&m, ModeKind::Torsion);
        for i in 0..3 {
            let want = (1.0_f64 + roots[i] * roots[i]).sqrt();
            assert!(
                rel(tor[i], want) < 2e-3,
                "k={k} torsion {}: {} vs {want}",
                i + 1,
                tor[i]
            );
        }
    }
}

#[test]
fn mesh_convergence_is_monotone() {
    // Consistent-mass Hermite elements are Rayleigh-Ritz on nested spaces: frequencies fall
    // monotonically toward the exact value as the mesh doubles (rotating cantilever, rotation 12).
    let want = WRIGHT_1982[2].1;
    let mut prev = [f64::INFINITY; 3];
    let mut prev_err = [f64::INFINITY; 3];
    for n in [2, 4, 8, 16, 32] {
        let m = modes(&cantilever(), 12.0, n, 16);
        let flap = of_kind(&m, ModeKind::Flap);
        for i in 0..3 {
            assert!(flap[i] <= prev[i] + 1e-9, "n={n} mode {} rose", i + 1);
            let err = (flap[i] - want[i]).abs();
            // The table's last digit (5e-5 relative) bounds how far the error can be resolved.
            assert!(
                err <= prev_err[i] + 5e-5 * want[i],
                "n={n} mode {} error grew",
                i + 1
            );
            prev[i] = flap[i];
            prev_err[i] = err;
        }
    }
    assert!(prev_err.iter().zip(want).all(|(e, w)| e / w < 2e-4));
}
