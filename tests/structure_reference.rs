//! The beam finite elements against independent references (REFERENCES.md section 1).
//!
//! Every case is a uniform beam of unit length, unit mass per length and unit bending
//! stiffness, so frequencies in rad/s are the non-dimensional omega sqrt(m L^4 / EI) and the
//! rotation speed is the non-dimensional rotation W sqrt(m L^4 / EI). Tolerances: the tabulated
//! references are given to 5-6 significant figures, so 0.01 % (non-rotating, exact roots) and
//! 0.05 % (Wright et al.) are what the tables support; the derived hinged-beam and torsion
//! tables carry 4-5 figures, hence 0.2 %.

use rotorfault::rotor::RootKind;
use rotorfault::structure::ModeKind;

use crate::util::{modes, of_kind, rel, uniform_blade};

/// Mesh named by the tests: 20 equal elements.
const MESH: usize = 20;

#[test]
fn nonrotating_cantilever_beta_l() {
    // beta_n L with omega = (beta L)^2 sqrt(EI/(m L^4)) (Thomson, App. D), to 0.01 %.
    let b = uniform_blade(RootKind::Hingeless, 0.0, 1.0, 1.0, 1.0, Some(50.0), 1e4);
    let m = modes(&b, 0.0, MESH, 12);
    let flap = of_kind(&m, ModeKind::Flap);
    for (i, want) in [1.8751_f64, 4.6941, 7.8548].iter().enumerate() {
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
    // Wright, Smith, Thresher & Wang (1982), via Bir (2009) Table 3a; modes 1-3 to 0.05 %.
    let table = [
        (6.0, [7.3604, 26.8091, 66.6839]),
        (12.0, [13.1702, 37.6031, 79.6145]),
    ];
    let b = uniform_blade(RootKind::Hingeless, 0.0, 1.0, 1.0, 1.0, Some(50.0), 1e4);
    for (rot, want) in table {
        let m = modes(&b, rot, MESH, 16);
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
    // EI -> 0, pinned at the root: omega_k = W sqrt(k (2k - 1)) (Bir 2009, III.B).
    // With EI/(m W^2 L^4) = 1e-7 the bending contribution is below 1e-5 of the tension term.
    let b = uniform_blade(RootKind::Articulated, 0.0, 1.0, 1.0, 1e-7, Some(1.0), 1e4);
    let m = modes(&b, 1.0, 40, 12);
    let flap = of_kind(&m, ModeKind::Flap);
    for k in 1..=3 {
        let want = ((k * (2 * k - 1)) as f64).sqrt();
        assert!(
            rel(flap[k - 1], want) < 1e-3,
            "cable mode {k}: {} vs {want}",
            flap[k - 1]
        );
    }
}

#[test]
fn rigid_articulated_blade_sh60_offset() {
    // nu_flap^2 = 1 + 1.5 e/(1-e), nu_lag^2 = 1.5 e/(1-e): e/R = 0.0466 gives 1.0360 and
    // 0.2708 (REFERENCES.md section 1), to 0.1 %. A stiff blade (S = EI/(m W^2 R^4) = 10) is
    // rigid to about 1e-6 (the elastic correction falls as 1/S: 1e-3 at S = 0.01).
    let e = 0.0466;
    let b = uniform_blade(RootKind::Articulated, e, 1.0, 1.0, 10.0, None, 1e3);
    let m = modes(&b, 1.0, MESH, 6);
    let flap = of_kind(&m, ModeKind::Flap);
    let lag = of_kind(&m, ModeKind::Lag);
    assert!(rel(flap[0], 1.0360) < 1e-3, "flap {}", flap[0]);
    assert!(rel(lag[0], 0.2708) < 1e-3, "lag {}", lag[0]);
    // And the exact closed forms to 1e-5, from below (Rayleigh: the rigid shape is admissible).
    let nf = (1.0 + 1.5 * e / (1.0 - e)).sqrt();
    let nl = (1.5 * e / (1.0 - e)).sqrt();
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
    // REFERENCES.md section 1 (derived, FE-verified), flap per rev against S = EI/(m W^2 R^4).
    let rows: [(f64, f64, [f64; 4]); 6] = [
        (0.0, 1e-3, [1.0000, 2.5186, 4.3587, 6.6734]),
        (0.0, 5e-3, [1.0000, 2.7249, 5.4653, 9.4712]),
        (0.0, 1e-2, [1.0000, 2.9444, 6.5255, 12.0146]),
        (0.05, 1e-3, [1.0386, 2.6152, 4.5679, 7.0541]),
        (0.05, 5e-3, [1.0386, 2.8572, 5.8392, 10.2424]),
        (0.05, 1e-2, [1.0387, 3.1124, 7.0470, 13.1121]),
    ];
    for (e, s, want) in rows {
        let b = uniform_blade(RootKind::Articulated, e, 1.0, 1.0, s, Some(50.0 * s), 1e4);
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
    // Lag, e/R = 0.05, no spring (w_lag^2 = w_flap^2 - W^2 exactly).
    for (s, want) in [
        (5e-3, [0.2807, 2.6765, 5.7529]),
        (1e-2, [0.2807, 2.9473, 6.9757]),
    ] {
        let b = uniform_blade(RootKind::Articulated, 0.05, 1.0, 1.0, s, None, 1e4);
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
    // w^2 = W^2 + (GJ/(Ip L^2)) x^2, x tan x = kL/GJ (REFERENCES.md section 1), to 0.2 %.
    // Unit GJ, Ip, L and W; the spring is the control system (pitch link k times arm^2).
    for (k, roots) in [
        (1.0, [0.86033, 3.42562, 6.43730]),
        (10.0, [1.42887, 4.30580, 7.22811]),
    ] {
        let mut b = uniform_blade(RootKind::Articulated, 0.0, 1.0, 1.0, 1e3, None, 1.0);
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
    let b = uniform_blade(RootKind::Hingeless, 0.0, 1.0, 1.0, 1.0, Some(50.0), 1e4);
    let want = [13.1702, 37.6031, 79.6145];
    let mut prev = [f64::INFINITY; 3];
    let mut prev_err = [f64::INFINITY; 3];
    for n in [2, 4, 8, 16, 32] {
        let m = modes(&b, 12.0, n, 16);
        let flap = of_kind(&m, ModeKind::Flap);
        for i in 0..3 {
            assert!(flap[i] <= prev[i] + 1e-9, "n={n} mode {} rose", i + 1);
            let err = (flap[i] - want[i]).abs();
            assert!(
                err <= prev_err[i] + 1e-4 * want[i],
                "n={n} mode {} error grew",
                i + 1
            );
            prev[i] = flap[i];
            prev_err[i] = err;
        }
    }
    assert!(prev_err.iter().zip(want).all(|(e, w)| e / w < 2e-4));
}
