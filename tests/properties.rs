//! Invariants of the structural solver for arbitrary blades (proptest).

use proptest::prelude::*;
use rotorfault::rotor::{Blade, PointMass, Root, RootKind, Section};
use rotorfault::structure::beam::assemble;
use rotorfault::structure::lanczos::{generalized_eigen, lowest_eigenpairs};
use rotorfault::structure::{BeamOptions, ModeKind, ModeOptions, blade_modes};

/// A random articulated blade: 2-6 stations with positive properties, hinge offset 1-8 % (a zero offset has a zero lag frequency),
/// optional hinge spring, pitch-link spring, twist, CG offsets and a tip mass.
fn blade_strategy(coupled: bool) -> impl Strategy<Value = (Blade, f64)> {
    (
        2usize..=6,
        0.01f64..0.08,
        prop::collection::vec((5.0f64..20.0, 2e4f64..2e5, 3.0f64..40.0, 0.5f64..3.0), 6),
        0.0f64..5e4,
        1e5f64..5e6,
        prop::collection::vec((-0.03f64..0.03, -0.3f64..0.3), 6),
        0.0f64..3.0,
        20.0f64..35.0,
    )
        .prop_map(move |(n, e, props, kflap, kpl, coup, tip, omega)| {
            let radius = 8.0;
            let start = e * radius;
            let sections = (0..n)
                .map(|i| {
                    let r = start + (radius - start) * i as f64 / (n - 1) as f64;
                    let (m, ei, lag_ratio, gj_ratio) = props[i];
                    let (cg, twist) = if coupled { coup[i] } else { (0.0, 0.0) };
                    Section {
                        r_m: r,
                        mass_kg_per_m: m,
                        ei_flap_n_m2: ei,
                        ei_lag_n_m2: ei * lag_ratio,
                        gj_n_m2: ei * gj_ratio,
                        polar_inertia_kg_m: 0.01 * m + m * cg * cg,
                        cg_offset_m: cg,
                        ac_offset_m: 0.0,
                        chord_m: 0.5,
                        twist_rad: twist,
                        airfoil: 0,
                    }
                })
                .collect();
            let blade = Blade {
                sections,
                point_masses: vec![PointMass {
                    r_m: 0.97 * radius,
                    mass_kg: tip,
                    cg_offset_m: 0.0,
                }],
                root: Root {
                    kind: RootKind::Articulated,
                    flap_hinge_m: start,
                    lag_hinge_m: start,
                    flap_spring_n_m_per_rad: kflap,
                    lag_spring_n_m_per_rad: 0.0,
                    precone_rad: 0.0,
                    lag_damper_n_s_per_m: 1e5,
                    lag_damper_arm_m: 0.1,
                    pitch_link_stiffness_n_per_m: kpl,
                    pitch_horn_arm_m: 0.2,
                    delta3_rad: 0.0,
                    pitch_link_freeplay_m: 0.0,
                },
            };
            (blade, omega)
        })
}

fn opts(omega: f64, collective: f64) -> ModeOptions {
    ModeOptions {
        beam: BeamOptions {
            elements: 12,
            omega_rad_s: omega,
            collective_rad: collective,
        },
        count: 8,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn frequencies_positive_sorted_and_modes_m_orthonormal(
        (blade, omega) in blade_strategy(true),
        collective in -0.1f64..0.3,
    ) {
        let m = blade_modes(&blade, &opts(omega, collective)).unwrap();
        let f: Vec<f64> = m.modes.iter().map(|x| x.omega_rad_s).collect();
        prop_assert!(f.iter().all(|&w| w > 0.0 && w.is_finite()), "{f:?}");
        prop_assert!(f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
        let n = m.matrices.n();
        let mass = &m.matrices.mass;
        for (i, a) in m.modes.iter().enumerate() {
            for (j, b) in m.modes.iter().enumerate() {
                let mut s = 0.0;
                for p in 0..n {
                    let mut row = 0.0;
                    for q in 0..n {
                        row += mass[p * n + q] * b.shape[q];
                    }
                    s += a.shape[p] * row;
                }
                let want = if i == j { 1.0 } else { 0.0 };
                prop_assert!((s - want).abs() < 1e-9, "phi{i}' M phi{j} = {s}");
            }
        }
    }

    #[test]
    fn first_flap_never_exceeds_the_rigid_blade(
        (blade, omega) in blade_strategy(false),
    ) {
        // Rayleigh: the rigid rotation about the hinge is admissible, so the lowest flap
        // frequency of the uncoupled elastic blade is at most
        // nu^2 = 1 + e S / I + K_flap / (I Omega^2).
        let m = blade_modes(&blade, &opts(omega, 0.0)).unwrap();
        let flap = m.modes.iter().find(|x| x.kind == ModeKind::Flap).unwrap();
        let (s, i) = (blade.flap_first_moment_kg_m(), blade.flap_inertia_kg_m2());
        let e = blade.root.flap_hinge_m;
        let rigid = (1.0 + e * s / i + blade.root.flap_spring_n_m_per_rad / (i * omega * omega)).sqrt();
        prop_assert!(flap.omega_rad_s / omega <= rigid * (1.0 + 1e-9),
            "{} > rigid {rigid}", flap.omega_rad_s / omega);
    }

    #[test]
    fn lanczos_agrees_with_the_dense_faer_solver(
        (blade, omega) in blade_strategy(true),
        collective in -0.1f64..0.3,
    ) {
        // The fast path (banded shift-invert Lanczos + Sturm check) against faer's dense
        // Cholesky-reduced self-adjoint solver: eigenvalues to 1e-8 relative, or to the dense
        // reference's own precision where that is coarser. A backward-stable dense solver of
        // the reduced pencil is accurate to about n eps lambda_max in absolute terms (Weyl),
        // so a low mode of a stiff blade carries that much error in the reference (a lag mode
        // at 6.0 rad^2/s^2 differed by 6e-8 in a drawn case, kept in the regressions file).
        let m = assemble(&blade, &opts(omega, collective).beam);
        let n = m.n();
        let (fast, _) = lowest_eigenpairs(&m.stiffness, &m.mass, n, 10).unwrap();
        let (dense, _) = generalized_eigen(&m.stiffness, &m.mass, n).unwrap();
        let lambda_max = dense.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let reference = n as f64 * f64::EPSILON * lambda_max;
        for i in 0..10 {
            let tol = (1e-8 * dense[i].abs().max(1.0)).max(reference);
            prop_assert!((fast[i] - dense[i]).abs() <= tol,
                "mode {i}: {} vs {} (tolerance {tol:e})", fast[i], dense[i]);
        }
    }
}

mod blade_index {
    //! Blade-index symmetry of the whole case: a fault on blade k gives the hub loads of the
    //! same fault on blade 1 delayed by the blade spacing, Delta = 2 pi (k - 1)/Nb: equal
    //! magnitudes and phases shifted by -n Delta at every harmonic n (the faulty blade is at
    //! the same fixed-frame azimuth a time Delta later).

    use proptest::prelude::*;
    use rotorfault::case::{CaseResult, CaseSpec, Condition, ModelOptions, Speed, run_case};
    use rotorfault::rotor::presets;
    use rotorfault::units::{N_PER_LBF, wrap_deg};

    fn case(mu: f64, fault: &str, blade: usize) -> CaseResult {
        run_case(&CaseSpec {
            fuselage: None,
            rotor: presets::load("sh60").unwrap().unwrap(),
            condition: Condition::propulsive(Speed::AdvanceRatio(mu), 16_000.0 * N_PER_LBF),
            faults: vec![(fault.parse().unwrap(), blade)],
            options: ModelOptions::default(),
        })
        .unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

        #[test]
        fn a_fault_on_blade_k_is_the_blade_1_signature_delayed(
            fault in prop::sample::select(vec!["moisture:3%", "pitch_link:-0.5deg", "tab:0.02in", "mass_imbalance:4lb"]),
            k in 2usize..=4,
            forward in any::<bool>(),
        ) {
            let mu = if forward { 0.3 } else { 0.0 };
            let one = case(mu, fault, 1);
            let other = case(mu, fault, k);
            let delta = 360.0 * (k - 1) as f64 / 4.0;
            for c in 0..6 {
                let big = one.hub[c].iter().map(|h| h.magnitude()).fold(1e-9f64, f64::max);
                for (a, b) in one.hub[c].iter().zip(&other.hub[c]).skip(1).take(5) {
                    prop_assert!((a.magnitude() - b.magnitude()).abs() < 1e-6 * big,
                        "component {c} harmonic {}: {} vs {}", a.n, a.magnitude(), b.magnitude());
                    if a.magnitude() > 1e-3 * big {
                        let shift = wrap_deg(b.phase_deg() - a.phase_deg() + a.n as f64 * delta);
                        prop_assert!(shift.abs() < 1e-4, "component {c} harmonic {}: {shift}", a.n);
                    }
                }
            }
            // The faulty blade's own tip response does not depend on its index.
            let d = one.blades[0].tip_flap[1].minus(&other.blades[k - 1].tip_flap[1]).magnitude();
            prop_assert!(d < 1e-9);
        }
    }
}
