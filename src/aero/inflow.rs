//! Inflow models behind two contracts: [`Inflow`], the field the blade elements see at a
//! station and azimuth (fixed during one periodic solve), and [`InflowModel`], the stateful
//! model that makes that field at each trim point and may update itself from the rotor's
//! loads between trim evaluations. Uniform momentum inflow and Drees' linear inflow are the two
//! shipped models; a dynamic-inflow or wake model is a third implementation of
//! [`InflowModel`] (one new file) plus an [`InflowKind`] variant that names it for campaigns
//! and the command line; the periodic solver and the trim problems do not change. A model
//! whose field depends on the rotor's loads through equations of its own (Pitt-Peters'
//! first-harmonic inflow, [`super::pitt_peters`]) declares states: the trim solves for them
//! beside its own unknowns, with the model's state equations as residuals.
//!
//! All ratios are to the tip speed Omega R, positive down through the disk. The free-stream
//! part mu tan(alpha_s) of the shaft-normal inflow is included, so lambda is the total
//! inflow ratio of the blade-element velocities (U_P = lambda Omega R + blade motion).
//!
//! - Uniform momentum inflow: hover lambda = sqrt(CT/2); forward flight Glauert,
//!   lambda = mu tan(alpha) + CT / (2 sqrt(mu^2 + lambda^2)), solved by Newton.
//! - Linear inflow (Drees 1949, in the form of Leishman, *Principles of Helicopter
//!   Aerodynamics*, 2nd ed., Table 3.2): lambda_i(r, psi) = lambda_i0 (1 + kx r cos psi +
//!   ky r sin psi), kx = (4/3)(1 - cos chi - 1.8 mu^2)/sin chi, ky = -2 mu, wake skew
//!   chi = atan(mu / lambda). With psi = 0 downstream, kx > 0 puts more inflow at the rear of
//!   the disk.

/// The inflow seen by the blade elements.
pub trait Inflow: Send + Sync + std::fmt::Debug {
    /// Total inflow ratio at r/R and azimuth psi (rad).
    fn ratio(&self, r_over_r: f64, psi: f64) -> f64;
    /// Mean induced part, for reports.
    fn induced_mean(&self) -> f64;
    /// Disk-average total inflow ratio, for reports: by default the value at the hub centre,
    /// which is the mean of a field linear in r cos(psi) and r sin(psi).
    fn mean(&self) -> f64 {
        self.ratio(0.0, 0.0)
    }
}

/// Which inflow model a case uses.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum InflowKind {
    /// Glauert's uniform momentum inflow.
    Uniform,
    /// Drees' linear inflow about Glauert's mean.
    Linear,
    /// Pitt-Peters' finite-state inflow in its steady state: the mean and first-harmonic
    /// inflow from the rotor's thrust and aerodynamic moments (module `aero::pitt_peters`).
    Dynamic,
    /// A free-vortex wake: every blade's tip vortex relaxed in the periodic frame and the
    /// inflow it induces at the blades, iterated with the trim (module `aero::free_wake`).
    FreeWake,
}

/// Glauert's momentum inflow: the total shaft-normal inflow ratio lambda = mu tan(alpha_s) +
/// lambda_i for thrust coefficient `ct`, in-plane advance ratio `mu` and shaft angle `alpha_s`
/// (rad, positive for a forward tilt, which makes the free stream flow down through the
/// disk). Newton on f(l) = l - mu tan(alpha_s) - ct / (2 sqrt(mu^2 + l^2)).
pub fn glauert(ct: f64, mu: f64, alpha_s: f64) -> f64 {
    let lc = mu * alpha_s.tan();
    let mut l = (ct.abs() / 2.0).sqrt() + lc;
    for _ in 0..50 {
        let s = (mu * mu + l * l).sqrt().max(1e-12);
        let f = l - lc - ct / (2.0 * s);
        let df = 1.0 + ct * l / (2.0 * s * s * s);
        let step = f / df;
        l -= step;
        if step.abs() < 1e-14 {
            break;
        }
    }
    l
}

/// Uniform inflow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uniform {
    pub lambda: f64,
    pub lambda_i: f64,
}

impl Uniform {
    pub fn momentum(ct: f64, mu: f64, alpha_s: f64) -> Self {
        let lambda = glauert(ct, mu, alpha_s);
        Uniform {
            lambda,
            lambda_i: lambda - mu * alpha_s.tan(),
        }
    }
}

impl Inflow for Uniform {
    fn ratio(&self, _r: f64, _psi: f64) -> f64 {
        self.lambda
    }
    fn induced_mean(&self) -> f64 {
        self.lambda_i
    }
}

/// Drees linear inflow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drees {
    pub lambda_c: f64,
    pub lambda_i0: f64,
    pub kx: f64,
    pub ky: f64,
}

impl Drees {
    pub fn momentum(ct: f64, mu: f64, alpha_s: f64) -> Self {
        let u = Uniform::momentum(ct, mu, alpha_s);
        let (kx, ky) = drees_gradients(mu, u.lambda);
        Drees {
            lambda_c: mu * alpha_s.tan(),
            lambda_i0: u.lambda_i,
            kx,
            ky,
        }
    }
}

impl Drees {
    /// Drees' field about the mean total inflow of trim point `at`.
    pub fn about(at: &InflowPoint) -> Self {
        let lambda_c = at.mu * at.alpha_s.tan();
        let (kx, ky) = drees_gradients(at.mu, at.lambda);
        Drees {
            lambda_c,
            lambda_i0: at.lambda - lambda_c,
            kx,
            ky,
        }
    }
}

/// Drees' gradients (kx, ky) for advance ratio mu and total inflow lambda.
pub fn drees_gradients(mu: f64, lambda: f64) -> (f64, f64) {
    let chi = mu.atan2(lambda.abs().max(1e-12));
    let kx = if chi.sin().abs() < 1e-9 {
        0.0
    } else {
        4.0 / 3.0 * (1.0 - chi.cos() - 1.8 * mu * mu) / chi.sin()
    };
    (kx, -2.0 * mu)
}

/// An inflow field: one of the built-in forms as a value, or any other model's field.
#[derive(Clone, Debug)]
pub enum InflowField {
    Uniform(Uniform),
    Linear(Drees),
    /// A field of another [`InflowModel`] (a wake, dynamic inflow).
    Custom(std::sync::Arc<dyn Inflow>),
}

impl PartialEq for InflowField {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (InflowField::Uniform(a), InflowField::Uniform(b)) => a == b,
            (InflowField::Linear(a), InflowField::Linear(b)) => a == b,
            (InflowField::Custom(a), InflowField::Custom(b)) => std::sync::Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

impl InflowField {
    /// Ideal momentum inflow (kappa = 1) of the given kind.
    pub fn momentum(kind: InflowKind, ct: f64, mu: f64, alpha_s: f64) -> Self {
        kind.model(1.0).field(&InflowPoint {
            ct,
            mu,
            alpha_s,
            lambda: glauert(ct, mu, alpha_s),
            states: &[],
        })
    }
}

/// Where the trim stands when it asks an inflow model for its field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InflowPoint<'a> {
    /// Thrust coefficient of the rotor's current loads (the target, before any evaluation).
    pub ct: f64,
    /// In-plane advance ratio.
    pub mu: f64,
    /// Shaft angle, rad, positive forward tilt (the free stream's mu tan(alpha_s) flows down
    /// through the disk).
    pub alpha_s: f64,
    /// The trim's mean total inflow ratio (an unknown of the propulsive trim; the momentum
    /// value of the target thrust in wind-tunnel trim).
    pub lambda: f64,
    /// The model's own states at this trim point ([`InflowModel::states`] of them; empty for
    /// a model without states).
    pub states: &'a [f64],
}

/// The rotor's aerodynamic loads a dynamic inflow model answers, as coefficients over
/// rho A (Omega R)^2 (and R for the moments).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotorAeroLoads {
    /// Thrust coefficient.
    pub ct: f64,
    /// First moment of lift in sin(psi): positive with more lift on the advancing side.
    pub cs: f64,
    /// First moment of lift in cos(psi): positive with more lift over the rear of the disk
    /// (psi = 0 downstream).
    pub cc: f64,
}

/// A stateful inflow model: makes the field at each trim point, says what mean inflow it
/// holds consistent with a thrust, and may learn from the rotor's loads after each trim
/// evaluation (a wake's geometry, a dynamic inflow's states). What the periodic solver
/// assumes: the field is fixed during one periodic solve, so its Jacobian and preconditioner
/// are taken with the inflow held; the loads-to-inflow coupling is closed by the trim.
pub trait InflowModel: Send + Sync + std::fmt::Debug {
    /// Short name for reports.
    fn name(&self) -> &str;
    /// The field at a trim point whose mean total inflow is `at.lambda`.
    fn field(&self, at: &InflowPoint) -> InflowField;
    /// The mean total inflow the model holds consistent with thrust `ct` at (mu, alpha_s):
    /// the propulsive trim's inflow equation is lambda = mean_inflow(...).
    fn mean_inflow(&self, ct: f64, mu: f64, alpha_s: f64) -> f64 {
        glauert(ct, mu, alpha_s)
    }
    /// Learns from the rotor's loads at a trim point (`at.ct` is the thrust they give);
    /// returns the largest relative change of the field it caused (0: stateless). Not called
    /// for finite-difference columns of the trim Jacobian.
    fn update(&mut self, _at: &InflowPoint) -> f64 {
        0.0
    }
    /// How many states the trim solves for with its own unknowns (0: the field follows from
    /// the trim point alone).
    fn states(&self) -> usize {
        0
    }
    /// The states' initial guess at trim point `at` (its states empty): zeros unless the
    /// model knows better.
    fn initial_states(&self, _at: &InflowPoint) -> Vec<f64> {
        vec![0.0; self.states()]
    }
    /// The residuals of the states' equations (one per state, in inflow-ratio units, zero at
    /// the model's equilibrium with the loads) at trim point `at`, whose states are
    /// `at.states`, given the rotor's aerodynamic loads there.
    fn state_residuals(&self, _at: &InflowPoint, _loads: &RotorAeroLoads) -> Vec<f64> {
        Vec::new()
    }
    /// A wake model relaxes its wake to the loads `loads` of a trimmed rotor at trim point
    /// `at` (`at.ct` the thrust they give) and returns the largest change of the field it
    /// caused over the mean induced inflow; the case then trims again until that change is
    /// below the model's tolerance. None: the model has no wake (the default).
    fn relax(&mut self, _at: &InflowPoint, _loads: &WakeLoads) -> Option<f64> {
        None
    }
    /// The tolerance on [`Self::relax`]'s change at which the case stops trimming again.
    fn relax_tolerance(&self) -> f64 {
        0.0
    }
    /// Why the model cannot fly advance ratio `mu`, if it cannot.
    fn check(&self, _mu: f64) -> Result<(), String> {
        Ok(())
    }
    /// What a wake model reports of its wake (none without one).
    fn wake_summary(&self) -> Option<super::free_wake::WakeSummary> {
        None
    }
    /// Takes over the state of `warm`, the model a neighbouring case (the baseline of a
    /// damaged rotor) left, when it is the same model with the same options: a wake starts
    /// from the relaxed geometry instead of a rigid one. Only a start; the default ignores it.
    fn start_from(&mut self, _warm: &dyn InflowModel) {}
    /// The model as `Any`, for [`Self::start_from`] (none: the model takes over no state).
    fn as_any(&self) -> Option<&dyn std::any::Any> {
        None
    }
    /// A fresh copy with the same state (each case owns its model).
    fn boxed_clone(&self) -> Box<dyn InflowModel>;
}

/// What a wake model learns from a trimmed rotor ([`InflowModel::relax`]).
#[derive(Clone, Debug)]
pub struct WakeLoads<'a> {
    /// Each blade's bound circulation in radial bins (root first) over its own azimuth (equal
    /// samples from 0), m^2/s.
    pub circulation_m2_s: Vec<&'a [[f64; crate::dynamics::model::CIRCULATION_BINS]]>,
    /// Each blade's tip height above the hub plane at the same samples, m.
    pub tip_flap_m: Vec<&'a [f64]>,
    pub radius_m: f64,
    pub omega_rad_s: f64,
    /// The blade's chord at the tip, m (the vortex core's scale).
    pub tip_chord_m: f64,
    /// Where the blade's aerodynamic span begins, r/R.
    pub root_cutout: f64,
}

/// Glauert's uniform momentum inflow as a model, with the induced-power factor `kappa`:
/// lambda = mu tan(alpha_s) + kappa CT / (2 sqrt(mu^2 + lambda^2)) (kappa = 1 is ideal
/// momentum theory; about 1.15 accounts for the nonuniform inflow and tip losses of a real
/// rotor in hover: Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed., chapter 2;
/// docs/references.md section 7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformModel {
    pub kappa: f64,
}

impl Default for UniformModel {
    fn default() -> Self {
        UniformModel { kappa: 1.0 }
    }
}

impl InflowModel for UniformModel {
    fn name(&self) -> &str {
        "uniform"
    }
    fn field(&self, at: &InflowPoint) -> InflowField {
        InflowField::Uniform(Uniform {
            lambda: at.lambda,
            lambda_i: at.lambda - at.mu * at.alpha_s.tan(),
        })
    }
    fn mean_inflow(&self, ct: f64, mu: f64, alpha_s: f64) -> f64 {
        glauert(self.kappa * ct, mu, alpha_s)
    }
    fn boxed_clone(&self) -> Box<dyn InflowModel> {
        Box::new(*self)
    }
}

/// Drees' linear inflow about Glauert's mean (with the induced-power factor `kappa`, as
/// [`UniformModel`]) as a model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DreesModel {
    pub kappa: f64,
}

impl Default for DreesModel {
    fn default() -> Self {
        DreesModel { kappa: 1.0 }
    }
}

impl InflowModel for DreesModel {
    fn name(&self) -> &str {
        "linear"
    }
    fn field(&self, at: &InflowPoint) -> InflowField {
        InflowField::Linear(Drees::about(at))
    }
    fn mean_inflow(&self, ct: f64, mu: f64, alpha_s: f64) -> f64 {
        glauert(self.kappa * ct, mu, alpha_s)
    }
    fn boxed_clone(&self) -> Box<dyn InflowModel> {
        Box::new(*self)
    }
}

impl InflowKind {
    /// The name campaigns and the command line use.
    pub fn name(self) -> &'static str {
        match self {
            InflowKind::Uniform => "uniform",
            InflowKind::Linear => "linear",
            InflowKind::Dynamic => "dynamic",
            InflowKind::FreeWake => "free-wake",
        }
    }

    /// The model this kind names (the registration of a new model), with the rotor's
    /// induced-power factor `kappa` for the momentum models.
    pub fn model(self, kappa: f64) -> Box<dyn InflowModel> {
        self.model_with(kappa, &super::free_wake::WakeOptions::default())
    }

    /// [`Self::model`] with the wake's options (used by the free wake only).
    pub fn model_with(
        self,
        kappa: f64,
        wake: &super::free_wake::WakeOptions,
    ) -> Box<dyn InflowModel> {
        match self {
            InflowKind::Uniform => Box::new(UniformModel { kappa }),
            InflowKind::Linear => Box::new(DreesModel { kappa }),
            InflowKind::Dynamic => Box::new(super::pitt_peters::PittPeters { kappa }),
            InflowKind::FreeWake => Box::new(super::free_wake::FreeWake::new(kappa, *wake)),
        }
    }
}

impl Inflow for InflowField {
    fn ratio(&self, r: f64, psi: f64) -> f64 {
        match self {
            InflowField::Uniform(u) => u.ratio(r, psi),
            InflowField::Linear(d) => d.ratio(r, psi),
            InflowField::Custom(c) => c.ratio(r, psi),
        }
    }
    fn induced_mean(&self) -> f64 {
        match self {
            InflowField::Uniform(u) => u.induced_mean(),
            InflowField::Linear(d) => d.induced_mean(),
            InflowField::Custom(c) => c.induced_mean(),
        }
    }
    fn mean(&self) -> f64 {
        match self {
            InflowField::Uniform(u) => u.mean(),
            InflowField::Linear(d) => d.mean(),
            InflowField::Custom(c) => c.mean(),
        }
    }
}

impl Inflow for Drees {
    fn ratio(&self, r: f64, psi: f64) -> f64 {
        self.lambda_c + self.lambda_i0 * (1.0 + self.kx * r * psi.cos() + self.ky * r * psi.sin())
    }
    fn induced_mean(&self) -> f64 {
        self.lambda_i0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The induced-power factor (issue 13, defect 3): in hover lambda = kappa CT / (2 lambda),
    /// so lambda = sqrt(kappa CT / 2); in fast edgewise flight lambda_i = kappa CT / (2 mu) to
    /// first order. Both models hold the same mean; kappa = 1 is Glauert's ideal inflow.
    #[test]
    fn kappa_scales_the_induced_inflow() {
        let (ct, kappa) = (0.006, 1.15);
        for m in [
            InflowKind::Uniform.model(kappa),
            InflowKind::Linear.model(kappa),
        ] {
            let hover = m.mean_inflow(ct, 0.0, 0.0);
            assert!(
                (hover - (kappa * ct / 2.0).sqrt()).abs() < 1e-12,
                "{}",
                m.name()
            );
            let (mu, alpha) = (0.35, 0.0);
            let li = m.mean_inflow(ct, mu, alpha);
            let first_order = kappa * ct / (2.0 * mu);
            // The neglected lambda^2 under the root: (lambda / mu)^2 / 2 = 3e-4 relative here.
            assert!((li / first_order - 1.0).abs() < 1e-3, "{li} {first_order}");
        }
        assert_eq!(
            InflowKind::Uniform.model(1.0).mean_inflow(ct, 0.2, 0.05),
            glauert(ct, 0.2, 0.05)
        );
    }

    #[test]
    fn momentum_references() {
        // Hover: sqrt(CT/2).
        assert!((glauert(0.006, 0.0, 0.0) - (0.003f64).sqrt()).abs() < 1e-12);
        // Edgewise, lambda_i/lambda_h at mu/lambda_h = 0.5, 1, 2, 3 (docs/references.md section 3).
        let ct = 0.008;
        let lh = (ct / 2.0f64).sqrt();
        for (x, want) in [
            (0.5, 0.93956),
            (1.0, 0.78615),
            (2.0, 0.48587),
            (3.0, 0.33132),
        ] {
            let l = glauert(ct, x * lh, 0.0);
            assert!((l / lh - want).abs() < 5e-5, "{x}: {}", l / lh);
        }
        // Worked trim rows: mu 0.1 shaft 2 deg -> 0.03206; mu 0.3, 6 deg -> 0.04144.
        assert!((glauert(0.006, 0.1, 2f64.to_radians()) - 0.03206).abs() < 1e-5);
        assert!((glauert(0.006, 0.3, 6f64.to_radians()) - 0.04144).abs() < 1e-5);
    }

    /// A definition pin, not a verification: it holds which of the two Drees forms of the
    /// literature (docs/references.md section 3) the code uses, Leishman's, and that the field
    /// keeps the momentum mean. How the solver applies a linear field is verified against the
    /// full flap equation in tests/rigid_flapping.rs.
    #[test]
    fn drees_reduces_to_uniform_in_hover_and_has_the_stated_gradients() {
        let d = Drees::momentum(0.006, 0.0, 0.0);
        assert_eq!(d.kx, 0.0);
        assert!((d.ratio(0.7, 1.0) - glauert(0.006, 0.0, 0.0)).abs() < 1e-12);
        let d = Drees::momentum(0.006, 0.2, 0.0);
        let chi = (0.2f64).atan2(glauert(0.006, 0.2, 0.0));
        let kx = 4.0 / 3.0 * (1.0 - chi.cos() - 1.8 * 0.04) / chi.sin();
        assert!((d.kx - kx).abs() < 1e-12 && (d.ky + 0.4).abs() < 1e-12);
        // Mean over the disk azimuth equals the uniform value.
        let mean: f64 = (0..360)
            .map(|i| d.ratio(0.75, (i as f64).to_radians()))
            .sum::<f64>()
            / 360.0;
        assert!((mean - glauert(0.006, 0.2, 0.0)).abs() < 1e-12);
    }
}
