//! The seams of the model, tested by plugging in components written only here: an inflow
//! model that is neither of the shipped ones goes through `run_case_with` and the trim
//! problems without any change to the solver files.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use rotorfault::aero::inflow::{Inflow, InflowField, InflowModel, InflowPoint, glauert};
use rotorfault::case::{CaseSpec, Condition, ModelOptions, Speed, run_case, run_case_with};
use rotorfault::rotor::presets;
use rotorfault::units::N_PER_LBF;

/// A toy field: uniform momentum inflow with a lateral gradient of the induced part,
/// lambda = lambda_c + lambda_i (1 + g r sin psi).
#[derive(Debug)]
struct ToyField {
    lambda_c: f64,
    lambda_i: f64,
    g: f64,
}

impl Inflow for ToyField {
    fn ratio(&self, r: f64, psi: f64) -> f64 {
        self.lambda_c + self.lambda_i * (1.0 + self.g * r * psi.sin())
    }
    fn induced_mean(&self) -> f64 {
        self.lambda_i
    }
}

/// The toy model: Glauert's mean, the toy field about it, and a count of the updates it is
/// given (the thrust it was last told).
#[derive(Debug, Clone)]
struct ToyInflow {
    g: f64,
    updates: Arc<AtomicUsize>,
    last_ct: Arc<std::sync::Mutex<f64>>,
}

impl InflowModel for ToyInflow {
    fn name(&self) -> &str {
        "toy"
    }
    fn field(&self, at: &InflowPoint) -> InflowField {
        let lambda_c = at.mu * at.alpha_s.tan();
        if self.g == 0.0 {
            // Exactly the shipped uniform field, so the seam can be checked bit for bit.
            return InflowField::Uniform(rotorfault::aero::inflow::Uniform {
                lambda: at.lambda,
                lambda_i: at.lambda - lambda_c,
            });
        }
        InflowField::Custom(Arc::new(ToyField {
            lambda_c,
            lambda_i: at.lambda - lambda_c,
            g: self.g,
        }))
    }
    fn mean_inflow(&self, ct: f64, mu: f64, alpha_s: f64) -> f64 {
        glauert(ct, mu, alpha_s)
    }
    fn update(&mut self, at: &InflowPoint) -> f64 {
        self.updates.fetch_add(1, Ordering::Relaxed);
        *self.last_ct.lock().unwrap() = at.ct;
        0.0
    }
    fn boxed_clone(&self) -> Box<dyn InflowModel> {
        Box::new(self.clone())
    }
}

fn spec() -> CaseSpec {
    CaseSpec {
        fuselage: None,
        rotor: presets::load("sh60").unwrap().unwrap(),
        condition: Condition::propulsive(Speed::Knots(100.0), 16_000.0 * N_PER_LBF),
        faults: vec![("pitch_link:-5clicks".parse().unwrap(), 2)],
        options: ModelOptions::default(),
    }
}

fn toy(g: f64) -> ToyInflow {
    ToyInflow {
        g,
        updates: Arc::new(AtomicUsize::new(0)),
        last_ct: Arc::new(std::sync::Mutex::new(0.0)),
    }
}

#[test]
fn a_toy_inflow_model_plugs_into_the_trim_and_the_solver() {
    // With no gradient the toy is the uniform model: the same trim to the last bit.
    let shipped = run_case(&spec()).unwrap();
    let flat = toy(0.0);
    let same = run_case_with(&spec(), Box::new(flat.clone())).unwrap();
    assert_eq!(same.trim, shipped.trim);
    assert_eq!(same.hub, shipped.hub);
    // The trim told the model the rotor's thrust at every trim point it evaluated (not at the
    // Jacobian's columns), the last of them the trimmed thrust.
    let n = flat.updates.load(Ordering::Relaxed);
    assert!(n >= shipped.convergence.trim_iterations, "{n} updates");
    let ct = *flat.last_ct.lock().unwrap();
    assert!(
        (ct / shipped.trim.ct - 1.0).abs() < 1e-6,
        "{ct} vs {}",
        shipped.trim.ct
    );
    // A lateral gradient is seen by the blades through the solver: it trims, to other
    // controls. The extra inflow on the advancing side acts like a sine-cyclic pitch change
    // (in hover, rigid blade: beta1c = lambda_y - theta1s), so the trim answers mostly in
    // longitudinal cyclic: 0.25 deg here, against a trim tolerance of 1e-7.
    let skewed = run_case_with(&spec(), Box::new(toy(0.5))).unwrap();
    assert!(skewed.convergence.trim_residual < 1e-7);
    let d1s = skewed.trim.theta1s_deg - shipped.trim.theta1s_deg;
    let d1c = skewed.trim.theta1c_deg - shipped.trim.theta1c_deg;
    assert!(
        d1s > 0.1 && d1s.abs() > 10.0 * d1c.abs(),
        "theta1s {d1s}, theta1c {d1c} deg"
    );
    // The mean inflow is the model's (Glauert's) in both.
    assert!((skewed.trim.ct / shipped.trim.ct - 1.0).abs() < 1e-3);
}
