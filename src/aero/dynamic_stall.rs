//! Leishman-Beddoes dynamic stall (Leishman & Beddoes 1989, J. AHS 34(3); Leishman,
//! Principles of Helicopter Aerodynamics, ch. 9), in the indicial, semichord-time form, with
//! its static data taken from the section's own airfoil (a C81 table or the polar).
//!
//! The chain, per step of ds semichords at Mach number M (beta^2 = 1 - M^2):
//! 1. Attached flow: the effective angle alpha_E = alpha - X - Y of the Wagner deficiency
//!    ([`super::indicial`], the caller's), and the circulatory normal force
//!    C_N^C = C_Na (alpha_E - alpha_0).
//! 2. Leading-edge pressure lag: C_N' = C_N^C - D_p, D_p <- D_p e^(-ds/Tp) + dC_N^C w(ds/Tp),
//!    w(y) = (1 - e^-y)/y (exact for an input linear over the step; e^(-y/2) to second order);
//!    the angle of the lagged pressure, alpha_f = C_N'/C_Na + alpha_0.
//! 3. Trailing-edge separation (Kirchhoff): the static separation point f(alpha_f), read off
//!    the airfoil's static normal force by inverting
//!    C_N = C_Na ((1 + sqrt f) / 2)^2 (alpha - alpha_0); the boundary layer's lag
//!    f'' = f' - D_f, D_f <- D_f e^(-ds/Tf) + df' w(ds/Tf) (Tf halved while the vortex
//!    convects past the trailing edge, doubled while the flow reattaches); then
//!    C_N^f = C_Na ((1 + sqrt f'') / 2)^2 (alpha_E - alpha_0),
//!    the chord force C_C = eta C_N^C tan(alpha_E) sqrt f_c(f'') (the attached suction of a
//!    lift normal to the flow, cambered sections included), where f_c(f) is the
//!    airfoil's static suction (C_C = C_l sin alpha - (C_d - C_d0) cos alpha against its
//!    attached value) at the angle whose static separation point is f (the table's suction
//!    follows the separation state: with sqrt f'' in its place the static drag of the
//!    shipped NACA 0012 at 16 deg came out twice the table's), and the moment
//!    C_m^f = C_m0 + x(f'') C_N^f, where x(f) is the static centre of pressure (ahead of the
//!    quarter chord positive) as a function of the separation point, from the airfoil's static
//!    moment.
//! 4. Leading-edge vortex: once |C_N'| exceeds the critical C_N1 the vortex time tau_v starts;
//!    while the vortex is over the chord (tau_v <= Tvl) and the criterion holds, its lift
//!    accumulates the circulation the separation sheds, C_v = C_N^C (1 - ((1 + sqrt f'')/2)^2),
//!    while that grows:
//!    C_N^v <- C_N^v e^(-ds/Tv) + dC_v w(ds/Tv); otherwise it decays (with Tv/2 once the
//!    vortex has passed the trailing edge). Its centre of pressure moves aft,
//!    x_v = 0.2 (1 - cos(pi tau_v / Tvl)) chords behind the quarter chord, C_m^v = -x_v C_N^v.
//!    While the criterion holds, secondary vortices follow, each Tvl + 2 (1 - f'')/St
//!    semichords after the last (St = 0.19).
//!
//! The model's outputs enter the section as increments over the airfoil's static
//! coefficients at the same angle (as comprehensive codes apply a dynamic-stall model to a
//! table): dC = C(dynamic states) - C(the same model with every lag settled at alpha), so that
//! the static limit is the table exactly, and in attached flow the lift increment is the
//! indicial deficiency and the drag increment the induced drag of the lag, about
//! C_l (alpha - alpha_E). Beyond the criterion the chord force's excess over its settled value
//! collapses as f''^(D_f (|C_N'| - C_N1)) (the suction lost when the leading edge separates,
//! Leishman-Beddoes' exponent, taken relative to the settled state so that the static limit
//! holds; on a downstroke the suction then recovers toward the static airfoil's while the
//! normal force is still separated, which puts the drag below the published loops'). The
//! increments fade out between 30 and 45 deg of |alpha| (the model's
//! small-angle normal-force forms do not hold further); in the rotor the model applies in
//! normal flow within 45 deg only and holds its states settled elsewhere (reversed flow reads
//! the table). C_N1 is the static normal force at the airfoil's stall (the first maximum of
//! |C_N| out from the zero-lift angle, within 25 deg, at the Mach number) unless given.

use super::indicial::exp_small;

/// Time constants (semichords) and criteria of the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LbConstants {
    /// Leading-edge pressure lag.
    pub tp: f64,
    /// Boundary-layer (separation point) lag.
    pub tf: f64,
    /// Vortex lift decay.
    pub tv: f64,
    /// Vortex passage time from leading to trailing edge.
    pub tvl: f64,
    /// Chord-force (leading-edge suction) recovery factor.
    pub eta: f64,
    /// Rate D_f of the suction's collapse once the leading edge separates: beyond the
    /// criterion the chord force's excess over its settled value is multiplied by
    /// f''^(D_f (|C_N'| - C_N1)).
    pub df: f64,
    /// Strouhal number of the secondary vortices: while the criterion still holds, a new
    /// vortex starts Tvl + 2 (1 - f'') / St semichords after the last one.
    pub strouhal: f64,
    /// Critical normal force of leading-edge separation (positive; used as +/-); `None`: the
    /// airfoil's static stall normal force at the Mach number.
    pub cn1: Option<f64>,
}

/// Leishman & Beddoes (1989) for the NACA 0012 at M = 0.3: Tp = 1.7, Tf = 3, Tv = 6, Tvl = 7.
pub const LEISHMAN_BEDDOES_1989: LbConstants = LbConstants {
    tp: 1.7,
    tf: 3.0,
    tv: 6.0,
    tvl: 7.0,
    eta: 0.95,
    df: 8.0,
    strouhal: 0.19,
    cn1: None,
};

/// Angles (|alpha|, rad) between which the increments fade out: 30 and 45 deg.
pub const DS_FADE_RAD: (f64, f64) = (std::f64::consts::FRAC_PI_6, std::f64::consts::FRAC_PI_4);

/// Half-width of the angle grid of the static data, deg.
const GRID_DEG: f64 = 50.0;
/// Step of the angle grid, deg.
const STEP_DEG: f64 = 0.25;
/// Points of the centre-of-pressure curve x(f), f = 0..1.
const F_POINTS: usize = 51;

/// The static data at one Mach number.
#[derive(Clone, Debug, PartialEq)]
struct Slice {
    mach: f64,
    alpha0: f64,
    cn_alpha: f64,
    cm0: f64,
    /// Critical normal forces (positive, negative side).
    cn1: (f64, f64),
    /// Separation point on the angle grid.
    f: Vec<f64>,
    /// Centre of pressure x(f) on the f grid, positive and negative branch.
    x_pos: Vec<f64>,
    x_neg: Vec<f64>,
    /// The chord force's separation point f_c(f) on the f grid, each branch.
    fc_pos: Vec<f64>,
    fc_neg: Vec<f64>,
}

/// An airfoil's static data, as the model reads it: per Mach number, the zero-lift angle, the
/// normal-force slope, the separation point f(alpha) and the centre of pressure x(f).
#[derive(Clone, Debug, PartialEq)]
pub struct LbStatic {
    slices: Vec<Slice>,
}

/// The model's quantities at one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LbOutput {
    pub cn: f64,
    pub cc: f64,
    pub cm: f64,
    /// Lagged separation point f''.
    pub f: f64,
    /// Vortex normal force.
    pub cn_v: f64,
}

impl LbOutput {
    /// Lift and drag coefficients at angle `alpha` (drag without its zero-lift part).
    pub fn cl_cd(&self, alpha: f64) -> (f64, f64) {
        let (s, c) = alpha.sin_cos();
        (self.cn * c + self.cc * s, self.cn * s - self.cc * c)
    }
}

/// Interpolation weights of `x` in the increasing `xs` (clamped).
fn bracket(xs: impl Fn(usize) -> f64, n: usize, x: f64) -> (usize, f64) {
    if n < 2 || x <= xs(0) {
        return (0, 0.0);
    }
    if x >= xs(n - 1) {
        return (n - 2, 1.0);
    }
    let (mut lo, mut hi) = (0, n - 1);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if xs(mid) <= x { lo = mid } else { hi = mid }
    }
    (lo, (x - xs(lo)) / (xs(hi) - xs(lo)))
}

impl LbStatic {
    /// Builds the static data from the airfoil's static coefficients `coefficients(alpha_rad,
    /// mach) -> (cl, cd, cm)` at the Mach numbers `machs` (increasing).
    pub fn new(
        coefficients: impl Fn(f64, f64) -> (f64, f64, f64),
        machs: &[f64],
        constants: &LbConstants,
    ) -> LbStatic {
        let n = (2.0 * GRID_DEG / STEP_DEG).round() as usize + 1;
        let grid = |i: usize| (-GRID_DEG + STEP_DEG * i as f64).to_radians();
        let slices = machs
            .iter()
            .map(|&mach| {
                let cn_at = |a: f64| {
                    let (cl, cd, _) = coefficients(a, mach);
                    cl * a.cos() + cd * a.sin()
                };
                // Zero-lift angle by bisection of C_N within +/-10 deg (0 if none), the slope
                // over +/-2 deg about it.
                let (mut lo, mut hi) = (-10f64.to_radians(), 10f64.to_radians());
                let alpha0 = if cn_at(lo) < 0.0 && cn_at(hi) > 0.0 {
                    for _ in 0..60 {
                        let mid = 0.5 * (lo + hi);
                        if cn_at(mid) < 0.0 { lo = mid } else { hi = mid }
                    }
                    0.5 * (lo + hi)
                } else {
                    0.0
                };
                let h = 2f64.to_radians();
                let cn_alpha = ((cn_at(alpha0 + h) - cn_at(alpha0 - h)) / (2.0 * h)).max(1e-3);
                let cm0 = coefficients(alpha0, mach).2;
                let kirchhoff = |a: f64| {
                    let lin = cn_alpha * (a - alpha0);
                    if lin.abs() < 1e-3 * cn_alpha {
                        return 1.0;
                    }
                    let ratio = (cn_at(a) / lin).max(0.0);
                    (2.0 * ratio.sqrt() - 1.0).clamp(0.0, 1.0).powi(2)
                };
                let f: Vec<f64> = (0..n).map(|i| kirchhoff(grid(i))).collect();
                let cd0 = coefficients(alpha0, mach).1;
                // The chord force's separation point: the static suction
                // C_C = C_l sin alpha - (C_d - C_d0) cos alpha against its attached value.
                let fc_at = |a: f64| {
                    let d = a - alpha0;
                    let full = constants.eta * cn_alpha * d * a.tan();
                    if full < 1e-6 {
                        return 1.0;
                    }
                    let (cl, cd, _) = coefficients(a, mach);
                    let cc = cl * a.sin() - (cd - cd0) * a.cos();
                    (cc / full).clamp(0.0, 1.0).powi(2)
                };
                // The stall normal forces: the first local maximum of |C_N| walking out from
                // alpha_0 on each side (within 25 deg; the largest value there if none).
                let stall = |sign: f64| {
                    let h = STEP_DEG.to_radians();
                    let mut best = 0.0f64;
                    let mut a = alpha0 + sign * h;
                    while (a - alpha0).abs() <= 25f64.to_radians() {
                        let (c, next) = (sign * cn_at(a), sign * cn_at(a + sign * h));
                        best = best.max(c);
                        if c > 0.0 && next < c {
                            return c;
                        }
                        a += sign * h;
                    }
                    best
                };
                let cn1 = match constants.cn1 {
                    Some(c) => (c.abs(), c.abs()),
                    None => (stall(1.0), stall(-1.0)),
                };
                // The centre of pressure x(f) along each branch, from the settled model's
                // normal force: the angle walks away from alpha_0 and f's running minimum
                // maps f to the first angle reaching it.
                // Along each branch, the centre of pressure and the chord force's separation
                // point as functions of f: the angle walks away from alpha_0 and f's running
                // minimum maps f to the first angle reaching it.
                let branch = |sign: f64| -> (Vec<f64>, Vec<f64>) {
                    let mut pts: Vec<(f64, f64, f64)> = Vec::new();
                    let mut fmin = f64::INFINITY;
                    let start = 2f64.to_radians();
                    let mut a = alpha0 + sign * start;
                    while (a - alpha0).abs() <= GRID_DEG.to_radians() {
                        let fa = kirchhoff(a);
                        let cn_k = cn_alpha * ((1.0 + fa.sqrt()) / 2.0).powi(2) * (a - alpha0);
                        if cn_k.abs() > 1e-6 && fa < fmin {
                            fmin = fa;
                            pts.push((fa, (coefficients(a, mach).2 - cm0) / cn_k, fc_at(a)));
                        }
                        a += sign * STEP_DEG.to_radians();
                    }
                    let at = |fk: f64| -> (f64, f64) {
                        match pts.iter().position(|p| p.0 <= fk) {
                            None => pts.last().map_or((0.0, 0.0), |p| (p.1, p.2)),
                            Some(0) => (pts[0].1, pts[0].2),
                            Some(j) => {
                                let (p, q) = (pts[j - 1], pts[j]);
                                let t = if p.0 > q.0 {
                                    (p.0 - fk) / (p.0 - q.0)
                                } else {
                                    1.0
                                };
                                (p.1 + t * (q.1 - p.1), p.2 + t * (q.2 - p.2))
                            }
                        }
                    };
                    (0..F_POINTS)
                        .map(|k| at(k as f64 / (F_POINTS - 1) as f64))
                        .unzip()
                };
                let ((x_pos, fc_pos), (x_neg, fc_neg)) = (branch(1.0), branch(-1.0));
                Slice {
                    mach,
                    alpha0,
                    cn_alpha,
                    cm0,
                    cn1,
                    f,
                    x_pos,
                    x_neg,
                    fc_pos,
                    fc_neg,
                }
            })
            .collect();
        LbStatic { slices }
    }

    /// The static data of an airfoil as the section model reads it
    /// ([`super::static_coefficients`]), at the table's Mach numbers (to 0.95) or, for a polar,
    /// every 0.05 from 0 to 0.9 (Mach 0 alone without compressibility).
    pub fn for_airfoil(airfoil: &super::Airfoil, opts: &super::AeroOptions) -> LbStatic {
        let machs: Vec<f64> = match (&airfoil.table, opts.compressibility) {
            (_, false) => vec![0.0],
            (Some(t), true) => {
                let m: Vec<f64> = t.lift.mach.iter().copied().filter(|&m| m <= 0.95).collect();
                if m.is_empty() {
                    vec![t.lift.mach[0]]
                } else {
                    m
                }
            }
            (None, true) => (0..=18).map(|i| 0.05 * f64::from(i)).collect(),
        };
        LbStatic::new(
            |a, m| super::static_coefficients(airfoil, a, m, opts),
            &machs,
            &opts.dynamic_stall,
        )
    }

    /// The data interpolated to Mach `mach`: (alpha0, cn_alpha, cm0, cn1+, cn1-) and the
    /// bracketing slices with their weight.
    fn at_mach(&self, mach: f64) -> MachPoint<'_> {
        let (j, t) = bracket(|k| self.slices[k].mach, self.slices.len(), mach);
        let a = &self.slices[j];
        let b = self.slices.get(j + 1).unwrap_or(a);
        let mix = |x: f64, y: f64| x + t * (y - x);
        MachPoint {
            a,
            b,
            t,
            alpha0: mix(a.alpha0, b.alpha0),
            cn_alpha: mix(a.cn_alpha, b.cn_alpha),
            cm0: mix(a.cm0, b.cm0),
            cn1: (mix(a.cn1.0, b.cn1.0), mix(a.cn1.1, b.cn1.1)),
        }
    }
}

/// The static data at one Mach number.
struct MachPoint<'a> {
    a: &'a Slice,
    b: &'a Slice,
    t: f64,
    alpha0: f64,
    cn_alpha: f64,
    cm0: f64,
    cn1: (f64, f64),
}

impl MachPoint<'_> {
    /// Static separation point at angle `alpha` (rad).
    fn f(&self, alpha: f64) -> f64 {
        let x = (alpha.to_degrees() + GRID_DEG) / STEP_DEG;
        let n = self.a.f.len();
        let i = (x.max(0.0) as usize).min(n - 2);
        let s = (x - i as f64).clamp(0.0, 1.0);
        let at = |v: &[f64]| v[i] + s * (v[i + 1] - v[i]);
        let (fa, fb) = (at(&self.a.f), at(&self.b.f));
        fa + self.t * (fb - fa)
    }

    /// Centre of pressure ahead of the quarter chord (chords) at separation point `f` on the
    /// branch of the normal force's sign.
    fn x(&self, f: f64, positive: bool) -> f64 {
        self.on_f_grid(f, |sl| if positive { &sl.x_pos } else { &sl.x_neg })
    }

    /// The chord force's separation point at the normal force's `f`, on the branch of the
    /// normal force's sign.
    fn fc(&self, f: f64, positive: bool) -> f64 {
        self.on_f_grid(f, |sl| if positive { &sl.fc_pos } else { &sl.fc_neg })
    }

    fn on_f_grid(&self, f: f64, v: impl Fn(&Slice) -> &Vec<f64>) -> f64 {
        let x = f.clamp(0.0, 1.0) * (F_POINTS - 1) as f64;
        let i = (x as usize).min(F_POINTS - 2);
        let s = x - i as f64;
        let pick = |sl: &Slice| {
            let v = v(sl);
            v[i] + s * (v[i + 1] - v[i])
        };
        let (xa, xb) = (pick(self.a), pick(self.b));
        xa + self.t * (xb - xa)
    }

    /// The model with every lag settled at `alpha`: its static normal force, chord force and
    /// moment.
    fn settled(&self, alpha: f64, c: &LbConstants) -> LbOutput {
        self.kirchhoff(alpha, self.f(alpha), c.eta)
    }

    fn kirchhoff(&self, alpha_e: f64, f: f64, eta: f64) -> LbOutput {
        let sf = f.clamp(0.0, 1.0).sqrt();
        let d = alpha_e - self.alpha0;
        let cn = self.cn_alpha * (0.25 * (1.0 + sf) * (1.0 + sf)) * d;
        let fc = self.fc(f, d >= 0.0);
        LbOutput {
            cn,
            cc: eta * self.cn_alpha * d * alpha_e.tan() * fc.clamp(0.0, 1.0).sqrt(),
            cm: self.cm0 + self.x(f, cn >= 0.0) * cn,
            f,
            cn_v: 0.0,
        }
    }
}

/// The model's states of one section.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LbState {
    cn_c: f64,
    dp: f64,
    f1: f64,
    df: f64,
    cv: f64,
    cn_v: f64,
    tau: f64,
    /// A vortex is convecting (tau counts).
    vortex: bool,
    /// f'' and the criterion's excess |C_N'| - C_N1 of the last step.
    f2: f64,
    excess: f64,
}

/// One step's inputs.
#[derive(Clone, Copy, Debug)]
pub struct LbInput {
    /// Angle of attack (three-quarter chord), rad.
    pub alpha: f64,
    /// Effective angle of the attached flow (alpha less the Wagner deficiency), rad.
    pub alpha_e: f64,
    /// Semichords travelled since the previous step.
    pub ds: f64,
    pub mach: f64,
}

/// The model on one airfoil.
#[derive(Clone, Copy, Debug)]
pub struct LeishmanBeddoes<'a> {
    pub data: &'a LbStatic,
    pub constants: LbConstants,
}

impl LeishmanBeddoes<'_> {
    /// The states settled at a steady angle (every lag converged, no vortex).
    pub fn settled_state(&self, input: &LbInput) -> LbState {
        let p = self.data.at_mach(input.mach);
        let cn_c = p.cn_alpha * (input.alpha_e - p.alpha0);
        let f1 = p.f(input.alpha_e);
        LbState {
            cn_c,
            dp: 0.0,
            f1,
            df: 0.0,
            cv: cn_c * (1.0 - 0.25 * (1.0 + f1.clamp(0.0, 1.0).sqrt()).powi(2)),
            cn_v: 0.0,
            tau: 0.0,
            vortex: false,
            f2: f1.clamp(0.0, 1.0),
            excess: 0.0,
        }
    }

    /// Advances the states by one step; returns the dynamic output and the settled model's
    /// output at the same angle (their difference is the increment over the static airfoil).
    pub fn step(&self, s: &mut LbState, input: &LbInput) -> (LbOutput, LbOutput) {
        self.advance(s, input);
        self.output(s, input)
    }

    /// Advances the states by one step (without forming the loads).
    pub fn advance(&self, s: &mut LbState, input: &LbInput) {
        self.advance_at(&self.data.at_mach(input.mach), s, input);
    }

    fn advance_at(&self, p: &MachPoint, s: &mut LbState, input: &LbInput) {
        let c = &self.constants;
        let ds = input.ds.max(0.0);
        // 1-2. Attached circulatory normal force and its pressure lag.
        let cn_c = p.cn_alpha * (input.alpha_e - p.alpha0);
        let (ep, wp) = lag(ds, c.tp);
        s.dp = ep * s.dp + (cn_c - s.cn_c) * wp;
        s.cn_c = cn_c;
        let cn_p = cn_c - s.dp;
        let excess = if cn_p > 0.0 {
            cn_p - p.cn1.0
        } else {
            -cn_p - p.cn1.1
        };
        let stalled = excess > 0.0;
        // Vortex time.
        let secondary = c.tvl + 2.0 * (1.0 - s.f2) / c.strouhal;
        if stalled && (!s.vortex || s.tau > secondary) {
            s.vortex = true;
            s.tau = 0.0;
        } else if s.vortex {
            s.tau += ds;
            if !stalled && s.tau > 2.0 * c.tvl {
                s.vortex = false;
            }
        }
        // 3. Separation point of the lagged pressure, and the boundary layer's lag.
        let f1 = p.f(cn_p / p.cn_alpha + p.alpha0);
        let tf = if s.vortex && s.tau > c.tvl && s.tau <= 2.0 * c.tvl {
            0.5 * c.tf
        } else if !stalled && f1 > s.f1 {
            2.0 * c.tf
        } else {
            c.tf
        };
        let (ef, wf) = lag(ds, tf);
        s.df = ef * s.df + (f1 - s.f1) * wf;
        s.f1 = f1;
        s.f2 = (f1 - s.df).clamp(0.0, 1.0);
        s.excess = excess;
        // 4. Vortex lift.
        let sf = s.f2.sqrt();
        let cv = cn_c * (1.0 - 0.25 * (1.0 + sf) * (1.0 + sf));
        let on_chord = s.vortex && s.tau <= c.tvl;
        // The vortex gathers the circulation the separation sheds, not the reverse.
        if stalled && on_chord && (cv - s.cv) * cn_c >= 0.0 {
            let (ev, wv) = lag(ds, c.tv);
            s.cn_v = ev * s.cn_v + (cv - s.cv) * wv;
        } else {
            // Past the trailing edge (tau > Tvl, the vortex flag or not) the lift decays twice
            // as fast.
            let tv = if s.tau > c.tvl { 0.5 * c.tv } else { c.tv };
            s.cn_v *= exp_small(-ds / tv);
        }
        s.cv = cv;
    }

    /// The loads of the current states ([`Self::advance`] with the same `input`): the dynamic
    /// output and the settled model's at the same angle.
    pub fn output(&self, s: &LbState, input: &LbInput) -> (LbOutput, LbOutput) {
        self.output_at(&self.data.at_mach(input.mach), s, input)
    }

    fn output_at(&self, p: &MachPoint, s: &LbState, input: &LbInput) -> (LbOutput, LbOutput) {
        let c = &self.constants;
        let mut out = p.kirchhoff(input.alpha_e, s.f2, c.eta);
        let settled = p.settled(input.alpha, c);
        if s.excess > 0.0 {
            // The suction's collapse once the leading edge separates.
            out.cc = settled.cc + (out.cc - settled.cc) * s.f2.powf(c.df * s.excess);
        }
        let xv = if c.tvl > 0.0 {
            0.2 * (1.0 - (std::f64::consts::PI * s.tau.min(c.tvl) / c.tvl).cos())
        } else {
            0.0
        };
        out.cn += s.cn_v;
        out.cm -= xv * s.cn_v;
        out.cn_v = s.cn_v;
        (out, settled)
    }
}

/// One step of a first-order lag of time constant `t` over `ds` semichords: the decay
/// e^(-ds/t) and the weight (t/ds)(1 - e^(-ds/t)) of the input's change, exact for an input
/// that changes linearly over the step (the weight tends to 1 as ds/t -> 0).
fn lag(ds: f64, t: f64) -> (f64, f64) {
    if t <= 0.0 {
        return (0.0, 1.0);
    }
    let y = ds / t;
    let e = exp_small(-y);
    let w = if y < 1e-6 {
        1.0 - 0.5 * y
    } else {
        (1.0 - e) / y
    };
    (e, w)
}

/// The weight of the increments at angle `alpha`: 1 to 30 deg, a raised cosine to 0 at 45.
pub fn fade(alpha: f64) -> f64 {
    let (a1, a2) = DS_FADE_RAD;
    let x = alpha.abs();
    if x <= a1 {
        1.0
    } else if x >= a2 {
        0.0
    } else {
        0.5 * (1.0 + (std::f64::consts::PI * (x - a1) / (a2 - a1)).cos())
    }
}

/// Increments (dcl, dcd, dcm) over the static coefficients from one step's outputs.
pub fn increments(dynamic: &LbOutput, settled: &LbOutput, alpha: f64) -> (f64, f64, f64) {
    let w = fade(alpha);
    let (cl_d, cd_d) = dynamic.cl_cd(alpha);
    let (cl_s, cd_s) = settled.cl_cd(alpha);
    (
        w * (cl_d - cl_s),
        w * (cd_d - cd_s),
        w * (dynamic.cm - settled.cm),
    )
}

/// One revolution of a section's inputs at `n` steps, for [`periodic_increments`].
#[derive(Clone, Copy, Debug)]
pub struct Revolution<'a> {
    /// Angle of attack (three-quarter chord, device-shifted), rad.
    pub alpha: &'a [f64],
    /// Semichords travelled from step k-1 to step k.
    pub ds: &'a [f64],
    /// 1 - M^2 over the step into k (the Wagner recursion's compressibility).
    pub beta2: &'a [f64],
    pub mach: &'a [f64],
    /// Where the model applies: normal flow (U_T > 0) within the fade's 45 deg. Elsewhere the
    /// increments are zero, the states are held settled, and the angle the Wagner deficiency
    /// sees is bridged linearly between the model's range on either side, so that reversed
    /// flow and the angle's passage through +/-90 deg leave no memory.
    pub active: &'a [bool],
}

/// The periodic increments of one section over one revolution, at every `every`-th step
/// (k = 0, every, 2 every, ...). The Wagner deficiency of the angle (`indicial`) is periodic
/// in closed form; the nonlinear states start settled a quarter revolution before step 0
/// (their memory is a few semichords; a quarter revolution is 7 at the SH-60's root cutout
/// and 49 at its tip) and are marched over revolutions until the state at step 0 repeats (to
/// 1e-9 in every state) or the increments of two revolutions agree to 1e-9 (at most
/// `max_revs` revolutions; the last revolution's increments otherwise). Returns
/// (dcl, dcd, dcm) per output step.
pub fn periodic_increments(
    model: &LeishmanBeddoes,
    indicial: &super::indicial::Indicial,
    rev: &Revolution,
    every: usize,
    (min_revs, max_revs): (usize, usize),
) -> Vec<(f64, f64, f64)> {
    let n = rev.alpha.len();
    let every = every.max(1);
    let mut out = vec![(0.0, 0.0, 0.0); n.div_ceil(every)];
    let Some(first) = rev.active.iter().position(|&a| a) else {
        return out;
    };
    // The angle the deficiency sees: the model's angles, bridged linearly across the steps
    // where it does not apply.
    let mut bridged = rev.alpha.to_vec();
    let mut k = first;
    for _ in 0..n {
        let next = (k + 1) % n;
        if rev.active[k] && !rev.active[next] {
            let mut end = next;
            let mut gap = 1;
            while !rev.active[end] {
                end = (end + 1) % n;
                gap += 1;
            }
            let (a0, a1) = (rev.alpha[k], rev.alpha[end]);
            for g in 1..gap {
                bridged[(k + g) % n] = a0 + (a1 - a0) * g as f64 / gap as f64;
            }
        }
        k = next;
    }
    // The Wagner deficiency in closed periodic form (its steps run from k to k + 1).
    let fwd = |v: &[f64]| -> Vec<f64> { (0..n).map(|k| v[(k + 1) % n]).collect() };
    let x = indicial.periodic_deficiency(&bridged, &fwd(rev.ds), &fwd(rev.beta2));
    // The static data at each step's Mach number, once.
    let points: Vec<MachPoint> = rev.mach.iter().map(|&m| model.data.at_mach(m)).collect();
    let input = |k: usize| LbInput {
        alpha: bridged[k],
        alpha_e: bridged[k] - x[k],
        ds: rev.ds[k],
        mach: rev.mach[k],
    };
    let warm = (n - n / 4).min(n - 1);
    let mut s = model.settled_state(&input(warm));
    // One step of the nonlinear states; inactive, or entering the model's range: settled.
    let step = |k: usize, s: &mut LbState| {
        if rev.active[k] && rev.active[(k + n - 1) % n] {
            model.advance_at(&points[k], s, &input(k));
        } else {
            *s = model.settled_state(&input(k));
        }
    };
    for k in warm + 1..n {
        step(k, &mut s);
    }
    let revs = max_revs.max(1);
    for r in 0..revs {
        let last = s;
        let mut change = 0.0f64;
        // The increments of revolution r matter when they are returned (the last), when the
        // march may stop after r, or when the next revolution's change is measured against
        // them: skipping the others leaves the answer unchanged.
        let decides = |r: usize| r + 1 < revs && r + 1 >= min_revs;
        let wanted = r + 1 == revs || decides(r) || decides(r + 1);
        for k in 0..n {
            step(k, &mut s);
            if wanted && k % every == 0 {
                let inc = if rev.active[k] {
                    let (d, st) = model.output_at(&points[k], &s, &input(k));
                    increments(&d, &st, bridged[k])
                } else {
                    (0.0, 0.0, 0.0)
                };
                let o = &mut out[k / every];
                change = change
                    .max((inc.0 - o.0).abs())
                    .max((inc.1 - o.1).abs())
                    .max((inc.2 - o.2).abs());
                *o = inc;
            }
        }
        // Periodic: the states repeat, or (where states that no longer matter are slow to)
        // the increments do, after at least `min_revs` revolutions (a fixed count keeps the
        // loads a smooth function of the inputs for the Newton solvers' difference quotients).
        if r + 1 >= min_revs && (s.repeats(&last, 1e-9) || (r > 0 && change < 1e-9)) {
            break;
        }
    }
    out
}

impl LbState {
    /// Whether every state is within `tol` of `other`'s (and the vortex phase the same).
    fn repeats(&self, other: &LbState, tol: f64) -> bool {
        let pairs = [
            (self.dp, other.dp),
            (self.f1, other.f1),
            (self.df, other.df),
            (self.cn_v, other.cn_v),
            (self.cv, other.cv),
            (self.tau, other.tau),
        ];
        self.vortex == other.vortex && pairs.iter().all(|(a, b)| (a - b).abs() <= tol)
    }
}

/// A pitching-airfoil case: alpha = mean + amplitude sin(k s), s in semichords travelled,
/// k the reduced frequency omega c / (2 U), at Mach number `mach`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PitchingCase {
    pub mean_deg: f64,
    pub amplitude_deg: f64,
    pub k: f64,
    pub mach: f64,
    /// Steps per cycle (the step in semichords is 2 pi / (k steps)).
    pub steps_per_cycle: usize,
    pub cycles: usize,
    /// Add the noncirculatory loads of thin-airfoil theory about the quarter chord
    /// (Theodorsen's pi rho b^2 U alpha_dot and -(pi/2) rho b^3 U alpha_dot... as coefficients
    /// the lift pi d(alpha)/ds and the moment -(pi/2) d(alpha)/ds): the rotor's section model
    /// has the moment (its pitch-rate option) and not the lift.
    pub noncirculatory: bool,
}

/// One point of a pitching loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopPoint {
    pub phase_deg: f64,
    /// Geometric (quarter-chord) angle, deg.
    pub alpha_deg: f64,
    pub cl: f64,
    pub cd: f64,
    pub cm: f64,
    pub cn: f64,
    /// The lagged separation point f'' and the vortex normal force.
    pub f: f64,
    pub cn_v: f64,
}

/// The last cycle of a pitching airfoil with the section model the rotor uses: the
/// three-quarter-chord angle alpha + d(alpha)/ds, the Wagner deficiency `indicial` on it, the
/// airfoil's static coefficients `coefficients(alpha, mach)` at that angle plus the model's
/// increments ([`increments`]), and, if asked, the noncirculatory loads of thin-airfoil
/// theory ([`PitchingCase::noncirculatory`]).
pub fn pitching_loop(
    model: &LeishmanBeddoes,
    coefficients: impl Fn(f64, f64) -> (f64, f64, f64),
    indicial: &super::indicial::Indicial,
    case: &PitchingCase,
) -> Vec<LoopPoint> {
    let n = case.steps_per_cycle.max(8);
    let ds = 2.0 * std::f64::consts::PI / (case.k * n as f64);
    let beta2 = 1.0 - case.mach * case.mach;
    let (mean, amp) = (case.mean_deg.to_radians(), case.amplitude_deg.to_radians());
    let at = |j: usize| {
        let ph = 2.0 * std::f64::consts::PI * (j % n) as f64 / n as f64;
        let a = mean + amp * ph.sin();
        let rate = amp * case.k * ph.cos();
        (ph, a, a + rate, rate)
    };
    let (_, _, a34_0, _) = at(0);
    let mut x = (0.0, 0.0);
    let mut prev = a34_0;
    let mut s = model.settled_state(&LbInput {
        alpha: a34_0,
        alpha_e: a34_0,
        ds,
        mach: case.mach,
    });
    let mut out = Vec::with_capacity(n);
    for j in 1..=n * case.cycles.max(1) {
        let (ph, a, a34, rate) = at(j);
        x = indicial.step(x, a34 - prev, ds, beta2);
        prev = a34;
        let input = LbInput {
            alpha: a34,
            alpha_e: a34 - x.0 - x.1,
            ds,
            mach: case.mach,
        };
        let (d, st) = model.step(&mut s, &input);
        if j > n * (case.cycles.max(1) - 1) {
            let (dcl, dcd, dcm) = increments(&d, &st, a34);
            let (cl, cd, cm) = coefficients(a34, case.mach);
            let (cl_nc, cm_nc) = if case.noncirculatory {
                (
                    std::f64::consts::PI * rate,
                    -std::f64::consts::FRAC_PI_2 * rate,
                )
            } else {
                (0.0, 0.0)
            };
            out.push(LoopPoint {
                phase_deg: ph.to_degrees(),
                alpha_deg: a.to_degrees(),
                cl: cl + dcl + cl_nc,
                cd: cd + dcd,
                cm: cm + dcm + cm_nc,
                cn: (cl + dcl + cl_nc) * a34.cos() + (cd + dcd) * a34.sin(),
                f: d.f,
                cn_v: d.cn_v,
            });
        }
    }
    out.sort_by(|p, q| p.phase_deg.total_cmp(&q.phase_deg));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric airfoil with a Kirchhoff stall: f = 1 to 12 deg, then falling.
    fn kirchhoff_foil(a: f64, _m: f64) -> (f64, f64, f64) {
        let a1 = 12f64.to_radians();
        let f = if a.abs() <= a1 {
            1.0
        } else {
            (1.0 - 0.3 * ((a.abs() - a1) / 0.05).min(3.0)).max(0.05)
        };
        let cn = 6.0 * 0.25 * (1.0 + f64::sqrt(f)).powi(2) * a;
        (cn * a.cos(), cn * a.sin() + 0.01, -0.1 * (1.0 - f) * cn)
    }

    #[test]
    fn the_static_data_recover_the_kirchhoff_airfoil() {
        let d = LbStatic::new(kirchhoff_foil, &[0.0, 0.5], &LEISHMAN_BEDDOES_1989);
        let p = d.at_mach(0.3);
        assert!(p.alpha0.abs() < 1e-9);
        // The slope of C_N over +/- 2 deg (6, and 0.01 of the profile drag's normal part
        // cd0 sin alpha), and the separation point, to the 0.25 deg grid.
        assert!((p.cn_alpha - 6.01).abs() < 1e-4, "{}", p.cn_alpha);
        assert!((p.f(0.1) - 1.0).abs() < 1e-4);
        for deg in [13.0f64, 14.5, 16.0, -15.0] {
            let a = deg.to_radians();
            let exact = (1.0 - 0.3 * ((a.abs() - 12f64.to_radians()) / 0.05)).max(0.05);
            assert!(
                (p.f(a) - exact).abs() < 0.01,
                "{deg}: {} vs {exact}",
                p.f(a)
            );
        }
        // The settled model reproduces the static normal force and moment.
        for deg in [5.0f64, 14.0, 18.0, -16.0] {
            let a = deg.to_radians();
            let s = p.settled(a, &LEISHMAN_BEDDOES_1989);
            let (cl, cd, cm) = kirchhoff_foil(a, 0.3);
            let cn = cl * a.cos() + (cd - 0.01) * a.sin();
            assert!(
                (s.cn - cn).abs() < 0.02 * cn.abs(),
                "{deg}: {} vs {cn}",
                s.cn
            );
            assert!((s.cm - cm).abs() < 0.01, "{deg}: {} vs {cm}", s.cm);
        }
    }

    #[test]
    fn a_steady_angle_gives_no_increment() {
        let d = LbStatic::new(kirchhoff_foil, &[0.0, 0.5], &LEISHMAN_BEDDOES_1989);
        let m = LeishmanBeddoes {
            data: &d,
            constants: LEISHMAN_BEDDOES_1989,
        };
        for deg in [4.0f64, 14.0, 20.0, -17.0] {
            let a = deg.to_radians();
            let n = 64;
            let rev = Revolution {
                alpha: &[a; 64],
                ds: &[0.8; 64],
                beta2: &[0.91; 64],
                mach: &[0.3; 64],
                active: &[true; 64],
            };
            let inc = periodic_increments(&m, &super::super::indicial::LEISHMAN, &rev, 1, (1, 4));
            assert_eq!(inc.len(), n);
            for (cl, cd, cm) in inc {
                assert!(cl.abs() < 1e-12 && cd.abs() < 1e-12 && cm.abs() < 1e-12);
            }
        }
    }

    /// Where the model does not apply (reversed flow, past 45 deg) it adds nothing and
    /// leaves no memory: a steady 5 deg interrupted by a block at 50 deg gets no increment
    /// anywhere, where marching through the block would leave the lag of a 45 deg step.
    #[test]
    fn inactive_steps_add_nothing_and_leave_no_memory() {
        let d = LbStatic::new(kirchhoff_foil, &[0.0, 0.5], &LEISHMAN_BEDDOES_1989);
        let m = LeishmanBeddoes {
            data: &d,
            constants: LEISHMAN_BEDDOES_1989,
        };
        let n = 96;
        let alpha: Vec<f64> = (0..n)
            .map(|k| if (40..50).contains(&k) { 50.0 } else { 5.0 })
            .map(f64::to_radians)
            .collect();
        let active: Vec<bool> = (0..n).map(|k| !(40..50).contains(&k)).collect();
        let rev = Revolution {
            alpha: &alpha,
            ds: &[0.8; 96],
            beta2: &[0.91; 96],
            mach: &[0.3; 96],
            active: &active,
        };
        let inc = periodic_increments(&m, &super::super::indicial::LEISHMAN, &rev, 1, (1, 6));
        assert!(
            inc.iter().all(|v| v.0 == 0.0 && v.1 == 0.0 && v.2 == 0.0),
            "{inc:?}"
        );
        // Everything active: the 45 deg steps leave their lag.
        let rev = Revolution {
            active: &[true; 96],
            ..rev
        };
        let inc = periodic_increments(&m, &super::super::indicial::LEISHMAN, &rev, 1, (1, 6));
        assert!(inc[50].0.abs() > 0.1, "{:?}", inc[50]);
    }

    #[test]
    fn the_fade_is_one_then_zero() {
        assert_eq!(fade(0.3), 1.0);
        assert_eq!(fade(-0.5), 1.0);
        assert_eq!(fade(0.8), 0.0);
        assert!((fade(37.5f64.to_radians()) - 0.5).abs() < 1e-12);
    }
}
