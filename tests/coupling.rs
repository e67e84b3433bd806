//! Two-way rotor-fuselage coupling (issue 16): the limits with closed forms.

use std::ops::{Add, Div, Mul};
use std::sync::Arc;

use rotorfault::case::{CaseResult, CaseSpec, Condition, Coupling, ModelOptions, Speed, run_case};
use rotorfault::fuselage::{C, Fuselage, Mode, Station, presets};
use rotorfault::rotor::{RootKind, Rotor, presets as rotors};
use rotorfault::units::N_PER_LBF;

fn run(spec: &CaseSpec, coupling: Coupling) -> CaseResult {
    let mut s = spec.clone();
    s.options.coupling = coupling;
    run_case(&s).unwrap()
}

/// The model's ratio of coupled to uncoupled response `got` against the closed form's `want`,
/// to `tol` of its size.
fn assert_ratio(got: C, want: C, tol: f64) {
    let err = got.add(want.scale(-1.0)).abs() / want.abs();
    assert!(
        err < tol,
        "coupled / uncoupled {got:?}, closed form {want:?} (|want| {:.3}): {err:.2e} (tolerance {tol:.1e})",
        want.abs()
    );
}

fn quasi_steady() -> ModelOptions {
    ModelOptions::for_aero(rotorfault::aero::AeroKind::QuasiSteady)
}

/// An airframe a trillion times heavier than the shipped one hardly moves, so the two-way
/// case is the one-way case: the same hub loads and trim to the solvers' tolerances (periodic
/// responses 1e-8 of the largest load, trim 1e-7 of the weight; the coupled rotor is also
/// solved blade by blade where the one-way case shares the healthy blades' solution), and its
/// seat response the one-way response of that airframe.
#[test]
fn an_infinitely_heavy_airframe_gives_the_uncoupled_answer() {
    let mut heavy = presets::load("sh60").unwrap().unwrap();
    let k = 1e12;
    heavy.mass_kg *= k;
    heavy.inertia_kg_m2 = heavy.inertia_kg_m2.map(|r| r.map(|v| v * k));
    for m in &mut heavy.modes {
        m.generalized_mass_kg *= k;
    }
    let spec = CaseSpec {
        rotor: rotors::load("sh60-bifilar").unwrap().unwrap(),
        condition: Condition::propulsive(Speed::Knots(120.0), 16_500.0 * N_PER_LBF),
        faults: vec![("pitch_link:0.5deg".parse().unwrap(), 1)],
        options: quasi_steady(),
        fuselage: Some(Arc::new(heavy)),
    };
    let (one, two) = (run(&spec, Coupling::OneWay), run(&spec, Coupling::TwoWay));
    assert_eq!(one.convergence.coupling_iterations, 0);
    assert!(two.convergence.coupling_iterations >= 1);
    let largest = (one.hub.iter().flatten())
        .map(|h| h.magnitude())
        .fold(0.0f64, f64::max);
    let mut worst = 0.0f64;
    for c in 0..6 {
        for (a, b) in one.hub[c].iter().zip(&two.hub[c]) {
            worst = worst.max(a.minus(b).magnitude());
        }
    }
    // Measured: 1.1e-9 N of 7.6e4 N (1.4e-14): the airframe moves 1e-12 of the shipped one's.
    assert!(
        worst < 1e-11 * largest,
        "hub loads differ by {worst:.3e} N (largest {largest:.3e})"
    );
    assert!((one.trim.theta0_deg - two.trim.theta0_deg).abs() < 1e-5);
    for (a, b) in one.stations.iter().zip(&two.stations) {
        for (x, y) in a.velocity_m_s.iter().zip(&b.velocity_m_s) {
            let scale = x.magnitude().max(1e-30);
            assert!(
                x.minus(y).magnitude() < 1e-5 * scale,
                "{}: {x:?} {y:?}",
                a.name
            );
        }
    }
}

/// The SH-60 rotor made rigid: cantilevered blades 10,000 times stiffer in flap, lag and
/// torsion (the first lag mode far above 2/rev), at low density (0.11 kg/m^3: aerodynamic
/// in-plane damping a twelfth of sea level's).
fn rigid_rotor() -> Rotor {
    let mut rotor = rotors::load("sh60").unwrap().unwrap();
    rotor.helicopter = None;
    for b in &mut rotor.blades {
        b.root.kind = RootKind::Hingeless;
        b.root.pitch_link_stiffness_n_per_m *= 1e4;
        for s in &mut b.sections {
            s.ei_flap_n_m2 *= 1e4;
            s.ei_lag_n_m2 *= 1e4;
            s.gj_n_m2 *= 1e4;
        }
    }
    rotor
}

/// A single-mode airframe coupled to a rigid rotor against the closed-form coupled frequency
/// response. A 4 lb mass imbalance on a rigid rotor in hover whirls a 1/rev force F around the
/// hub. The airframe is an immovable rigid body with one lateral mode (hub shape 1 in y,
/// generalized mass m, frequency 1.3/rev, damping 2 %). A still hub (one-way) passes F to the
/// mode: eta = F_y / (m D), D = w_j^2 - W^2 + 2 i z w_j W at W = Omega. On a moving hub the
/// rotor's whole mass M_r moves with it and adds its inertia: eta = F_y / (m D - M_r W^2).
/// With m = 2 M_r the mode's response grows 3.5-fold; the model's ratio of the two hub
/// motions must be the closed form's.
///
/// Measured: 1.4e-3 relative at 0.11 kg/m^3 and 2.8e-3 at 0.22 kg/m^3. The residual grows
/// with density, so it is the in-plane aerodynamic damping of the whirling rotor that the
/// closed form leaves out (the structural part, extrapolated to zero density, is about 5e-5).
/// Tolerance 2.5e-3: twice the density-proportional term at this density, far below the 250 %
/// a missing coupling term would make.
#[test]
fn a_rigid_rotor_on_a_one_mode_airframe_is_the_closed_form() {
    let rotor = rigid_rotor();
    let omega = rotor.omega_rad_s;
    let faults = vec![("mass_imbalance:4lb".parse().unwrap(), 1)];
    let damaged = rotorfault::fault::apply(&rotor, &faults).unwrap();
    let m_r: f64 = damaged.blades.iter().map(|b| b.mass_kg()).sum();
    let (got, d) = coupled_over_uncoupled(rotor, faults, 1.3, 2.0 * m_r, 0.11);
    let want = d.div(d.add(C::new(-m_r * omega * omega, 0.0)));
    assert_ratio(got, want, 2.5e-3);
}

/// The same with the articulated SH-60 rotor (lag damper removed, density 0.11 kg/m^3): the
/// blades lag about their hinges as the hub moves, and the rotor's apparent mass at 1/rev is
/// no longer its mass. A lateral hub motion Y cos(W t) at W = Omega is half a progressive and
/// half a regressive whirl; in the rotating frame the lag of blade k (first moment S_k and
/// inertia I_k about the hinge, lag frequency nu_k^2 = e S_k / I_k per rev^2) is forced at 0
/// and 2/rev, and the 1/rev lateral force of all blades is that of a mass
/// M_r + sum_k S_k^2 / (4 I_k) (1 / nu_k^2 + 1 / (nu_k^2 - 4)) (Coleman's ground-resonance
/// algebra): about 3.5 times the rotor's mass for the SH-60's nu = 0.27/rev, because the soft
/// lag follows the progressive whirl 1 / nu^2 times over.
///
/// Measured: ratio 1.3305 - 0.0142i against 1.3304 - 0.0117i (1.9e-3); at 0.22 kg/m^3 4.1e-3,
/// the difference in the imaginary part doubling with density (the in-plane aerodynamic
/// damping the closed form leaves out), the real part within 1e-4 at both. Taking the blades
/// as rigid (apparent mass M_r) would give 1.091, 18 % off. Tolerance 4e-3: twice the
/// measured error, a twentieth of what a missing lag term would make.
#[test]
fn an_articulated_rotor_on_a_one_mode_airframe_lags_as_coleman_says() {
    let mut rotor = rotors::load("sh60").unwrap().unwrap();
    rotor.helicopter = None;
    for b in &mut rotor.blades {
        b.root.lag_damper_n_s_per_m = 0.0;
    }
    let omega = rotor.omega_rad_s;
    let faults = vec![("mass_imbalance:4lb".parse().unwrap(), 1)];
    let damaged = rotorfault::fault::apply(&rotor, &faults).unwrap();
    let m_r: f64 = damaged.blades.iter().map(|b| b.mass_kg()).sum();
    let lag: f64 = (damaged.blades.iter())
        .map(|b| {
            let (s, i) = (b.flap_first_moment_kg_m(), b.flap_inertia_kg_m2());
            let nu2 = b.root.lag_hinge_m * s / i;
            s * s / (4.0 * i) * (1.0 / nu2 + 1.0 / (nu2 - 4.0))
        })
        .sum();
    let apparent = m_r + lag;
    let (got, d) = coupled_over_uncoupled(rotor, faults, 2.0, 4.0 * m_r, 0.11);
    let want = d.div(d.add(C::new(-apparent * omega * omega, 0.0)));
    assert_ratio(got, want, 4e-3);
}

/// The ratio of the two-way to the one-way hub motion under a `faults` rotor in hover
/// (wind-tunnel trim, CT/sigma 0.07, `density`) on an immovable airframe with one lateral mode
/// (hub shape 1 in y, frequency `per_rev` x Omega, generalized mass `m`, damping 2 %), and
/// the mode's m D = m (w_j^2 - W^2 + 2 i z w_j W) at W = Omega.
fn coupled_over_uncoupled(
    rotor: Rotor,
    faults: Vec<(rotorfault::fault::Fault, usize)>,
    per_rev: f64,
    m: f64,
    density: f64,
) -> (C, C) {
    let omega = rotor.omega_rad_s;
    let (wj, zeta) = (per_rev * omega, 0.02);
    let airframe = Fuselage {
        name: "one lateral mode".into(),
        mass_kg: 1e15,
        inertia_kg_m2: [[1e15, 0.0, 0.0], [0.0, 1e15, 0.0], [0.0, 0.0, 1e15]],
        cg_m: [0.0; 3],
        stations: vec![Station {
            name: "hub_y".into(),
            position_m: [0.0; 3],
            direction: [0.0, 1.0, 0.0],
        }],
        combinations: vec![],
        modes: vec![Mode {
            name: "lateral".into(),
            frequency_hz: wj / (2.0 * std::f64::consts::PI),
            damping_ratio: zeta,
            generalized_mass_kg: m,
            hub: [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            stations: vec![1.0],
        }],
    };
    let mut condition = Condition::wind_tunnel(Speed::AdvanceRatio(0.0), 0.07, 0.0);
    condition.density_kg_m3 = density;
    let spec = CaseSpec {
        rotor,
        condition,
        faults,
        options: quasi_steady(),
        fuselage: Some(Arc::new(airframe)),
    };
    let (one, two) = (run(&spec, Coupling::OneWay), run(&spec, Coupling::TwoWay));
    let v = |r: &CaseResult| C::of(&r.stations[0].velocity_m_s[0]);
    let d = C::new(wj * wj - omega * omega, 2.0 * zeta * wj * omega).scale(m);
    (v(&two).div(v(&one)), d)
}

/// `absorbers = false` (`--absorbers off`) runs the rotor without its bifilars: the
/// `sh60-bifilar` preset so is the `sh60` preset, one-way and two-way, to the last bit.
#[test]
fn absorbers_off_is_the_rotor_without_them() {
    let spec = |rotor: &str, coupling: Coupling, absorbers: bool| CaseSpec {
        rotor: rotors::load(rotor).unwrap().unwrap(),
        condition: Condition::propulsive(Speed::Knots(120.0), 16_500.0 * N_PER_LBF),
        faults: vec![],
        options: ModelOptions {
            coupling,
            absorbers,
            ..quasi_steady()
        },
        fuselage: Some(Arc::new(presets::load("sh60").unwrap().unwrap())),
    };
    for coupling in [Coupling::OneWay, Coupling::TwoWay] {
        let bare = run_case(&spec("sh60", coupling, true)).unwrap();
        let off = run_case(&spec("sh60-bifilar", coupling, false)).unwrap();
        let on = run_case(&spec("sh60-bifilar", coupling, true)).unwrap();
        assert_eq!(bare.hub, off.hub, "{coupling:?}");
        assert_eq!(bare.stations, off.stations, "{coupling:?}");
        assert_ne!(bare.stations, on.stations, "{coupling:?}");
    }
}

/// A healthy rotor in hover is axisymmetric: its hub carries no vibration, so its hub's motion
/// is rounding and the two-way case is the one-way case (the iteration's test has an absolute
/// floor, else the relative change of rounding never settles).
#[test]
fn an_axisymmetric_rotor_converges_at_once() {
    let mut rotor = rotors::load("sh60").unwrap().unwrap();
    rotor.helicopter = None;
    let spec = CaseSpec {
        rotor,
        condition: Condition::wind_tunnel(Speed::AdvanceRatio(0.0), 0.07, 0.0),
        faults: vec![],
        options: quasi_steady(),
        fuselage: Some(Arc::new(presets::load("sh60").unwrap().unwrap())),
    };
    let (one, two) = (run(&spec, Coupling::OneWay), run(&spec, Coupling::TwoWay));
    assert!(
        two.convergence.coupling_iterations <= 2,
        "{:?}",
        two.convergence
    );
    for c in 0..6 {
        for (a, b) in one.hub[c].iter().zip(&two.hub[c]) {
            assert!(a.minus(b).magnitude() < 1e-6, "{c}: {a:?} {b:?}");
        }
    }
}

/// The hub's tilt, the Coriolis terms of the base motion and the hub-moment path against a
/// closed form. A pitch link 0.5 deg off on blade 1 of the articulated SH-60 in hover whirls a
/// 1/rev hub moment M around the hub (progressive). The airframe is immovable but for two
/// identical modes, hub roll and hub pitch, each of inertia I_m, frequency 1.3/rev, damping 2 %.
/// Under a progressive tilt every blade sees a steady tilt in its own frame, its flap follows
/// (the tip-path plane keeps its place in space), and the blades' centrifugal forces, now
/// oblique to the hub, push back through the hinge offset e: a moment -K Theta with
/// K = (Nb / 2) e Omega^2 int_e^R m r dr. So Theta = M / (I_m D + K) coupled against
/// M / (I_m D) on a still hub, and with I_m Omega^2 = K the ratio is D / (D + Omega^2) =
/// 0.4088 + 0.0182i (D = w_j^2 - W^2 + 2 i z w_j W at W = Omega). Leaving out the Coriolis
/// terms would give -2.14 - 0.53i, their sign flipped -0.30 - 0.03i; a wrong phase convention
/// would answer the regressive whirl.
///
/// The blades' aerodynamic damping adds to K in proportion to the density (1 / ratio is linear
/// in it), so the ratio is taken at 0.11 and 0.22 kg/m^3 and extrapolated to zero density.
/// Measured: 0.40884 + 0.01843i against 0.40884 + 0.01819i, 5.8e-4 (at 0.11 and 0.22 kg/m^3
/// the ratio itself is 0.4086 + 0.0045i and 0.4074 - 0.0093i). The closed form leaves out the
/// blades' lag; tolerance 5e-3, a hundredth of what a missing or flipped Coriolis term makes.
#[test]
fn a_tilting_hub_is_held_by_the_blades_centrifugal_forces() {
    let mut rotor = rotors::load("sh60").unwrap().unwrap();
    rotor.helicopter = None;
    let omega = rotor.omega_rad_s;
    let nb = rotor.num_blades() as f64;
    let faults = vec![("pitch_link:0.5deg".parse().unwrap(), 1)];
    // K from the healthy blade (the fault changes no mass).
    let b = &rotor.blades[0];
    let e = b.root.flap_hinge_m;
    let k = 0.5 * nb * e * omega * omega * b.mass_moment(e, b.tip_m(), 1);
    let (wj, zeta) = (1.3 * omega, 0.02);
    let i_m = k / (omega * omega);
    let mode = |name: &str, axis: usize, shapes: Vec<f64>| {
        let mut hub = [0.0; 6];
        hub[axis] = 1.0;
        Mode {
            name: name.into(),
            frequency_hz: wj / (2.0 * std::f64::consts::PI),
            damping_ratio: zeta,
            generalized_mass_kg: i_m,
            hub,
            stations: shapes,
        }
    };
    let station = |name: &str| Station {
        name: name.into(),
        position_m: [0.0; 3],
        direction: [0.0, 0.0, 1.0],
    };
    let airframe = Arc::new(Fuselage {
        name: "hub roll and pitch".into(),
        mass_kg: 1e15,
        inertia_kg_m2: [[1e15, 0.0, 0.0], [0.0, 1e15, 0.0], [0.0, 0.0, 1e15]],
        cg_m: [0.0; 3],
        stations: vec![station("roll"), station("pitch")],
        combinations: vec![],
        modes: vec![
            mode("roll", 3, vec![1.0, 0.0]),
            mode("pitch", 4, vec![0.0, 1.0]),
        ],
    });
    let ratio = |density: f64| -> C {
        let mut condition = Condition::wind_tunnel(Speed::AdvanceRatio(0.0), 0.07, 0.0);
        condition.density_kg_m3 = density;
        let spec = CaseSpec {
            rotor: rotor.clone(),
            condition,
            faults: faults.clone(),
            options: quasi_steady(),
            fuselage: Some(airframe.clone()),
        };
        let (one, two) = (run(&spec, Coupling::OneWay), run(&spec, Coupling::TwoWay));
        let v = |r: &CaseResult| C::of(&r.stations[0].velocity_m_s[0]);
        // A progressive whirl: the pitch station reads -i times the roll station.
        let (roll, pitch) = (
            two.stations[0].velocity_m_s[0],
            two.stations[1].velocity_m_s[0],
        );
        let (r, p) = (C::of(&roll), C::of(&pitch));
        let progressive = p.add(r.mul(C::new(0.0, 1.0))).abs() / r.abs();
        assert!(progressive < 1e-6, "{density}: roll {r:?} pitch {p:?}");
        v(&two).div(v(&one))
    };
    let one = C::new(1.0, 0.0);
    let (r1, r2) = (ratio(0.11), ratio(0.22));
    // 1 / R linear in the density: 1 / R0 = 2 / R(0.11) - 1 / R(0.22).
    let inv0 = one.div(r1).scale(2.0).add(one.div(r2).scale(-1.0));
    let got = one.div(inv0);
    let d = C::new(wj * wj - omega * omega, 2.0 * zeta * wj * omega).scale(1.0 / (omega * omega));
    let want = d.div(d.add(one));
    assert_ratio(got, want, 5e-3);
}
