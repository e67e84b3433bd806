//! Trim: the problem (unknowns, initial guess, operating point, residuals; [`problem`]), the
//! rotor it evaluates ([`rotor::RotorModel`]: distinct blades, warm starts, Jacobians) and
//! Newton's method with a finite-difference Jacobian and Broyden updates ([`newton`]), put
//! together by [`solve`]. Two problems ship:
//!
//! - wind-tunnel trim (seed 002): theta0, theta1c, theta1s for a target CT/sigma and zero
//!   first-harmonic flapping (the blade-average 1/rev hinge flapping, cosine and sine) at a
//!   given shaft angle; the inflow follows from the target thrust;
//! - propulsive (free-flight) trim (seeds 000/001): theta0, theta1c, theta1s, shaft pitch
//!   alpha_s (positive forward tilt), shaft roll phi_s (positive starboard down) and the inflow
//!   ratio, from force equilibrium of hub force, weight and fuselage drag (equivalent
//!   flat-plate area) in the shaft frame (the earth frame pitched nose down by alpha_s, then
//!   rolled by phi_s), zero pitching and rolling moment about the CG, and
//!   Glauert's momentum inflow for the rotor's own thrust. No tail rotor, no fuselage lift.

pub mod problem;
pub mod rotor;

use crate::dynamics::periodic::PeriodicOptions;
use problem::TrimProblem;
use rotor::{Evaluation, RotorModel, RotorModelError};

/// Which trim.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum TrimMode {
    Propulsive,
    WindTunnel {
        /// Shaft angle, rad, positive forward tilt.
        shaft_rad: f64,
    },
}

/// Outcome of a Newton trim.
#[derive(Clone, Debug, PartialEq)]
pub struct TrimOutcome {
    pub x: Vec<f64>,
    pub residual: Vec<f64>,
    pub iterations: usize,
    pub converged: bool,
    pub norm: f64,
    /// The Jacobian the iteration ended with (row-major n x n: finite differences with
    /// Broyden updates), for warm-starting a neighbouring problem.
    pub jacobian: Vec<f64>,
    /// Finite-difference Jacobians taken (the borrowed one, if any, not counted).
    pub jacobians_taken: usize,
}

fn norm(r: &[f64]) -> f64 {
    r.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

/// How accurately an evaluation of the residual is needed, for the inner (periodic) solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Accuracy {
    /// A finite-difference column: the change to about 1e-3 of itself.
    Column,
    /// A trial point, to about this much of the residual's scale (relative): inexact Newton,
    /// loose while the residual is large. 0 asks for the inner solve's own tolerance.
    Point(f64),
}

/// Largest relative inaccuracy asked of a trial point's residual.
pub const LOOSEST_POINT: f64 = 1e-5;

/// Inner tolerance of finite-difference trim columns, and of the point they are taken about:
/// perturbations of 1e-4 rad change the response by about 1e-4 of itself, so 1e-6 resolves the
/// change to 1 %.
pub const COLUMN_ACCURACY: f64 = 1e-6;

/// Solves r(x) = 0 by Newton with an initial finite-difference Jacobian (steps `h`), or the
/// borrowed `j0` (n x n row-major, from a neighbouring problem), and Broyden updates; a fresh
/// Jacobian is taken when a step fails to reduce the residual or reduces it by less than half;
/// a trial point where `f` fails counts as a failed trial. `f(x, accuracy)` is told how
/// accurately the residual is needed: finite-difference columns loosely; trial points to a
/// thousandth of the current residual (at most [`LOOSEST_POINT`]), so that the inner solves are
/// loose far from trim and tight near it (inexact Newton); convergence is declared only on a
/// residual evaluated at the inner solve's own tolerance (`Point(0.0)`), re-evaluating at the
/// same point when the one that passed was looser. Accuracies at or below `inner_tol` (the
/// inner solve's own tolerance) are asked as `Point(0.0)`: they are that already, and the point
/// that passes needs no second look. The columns of every Jacobian are taken right after a
/// point evaluation at the same x, so that a model may take them about the state that
/// evaluation left (the rotor model does: see `RotorModel::evaluate`).
#[allow(clippy::too_many_arguments)]
pub fn newton<E>(
    x0: &[f64],
    h: &[f64],
    tol: f64,
    inner_tol: f64,
    max_iterations: usize,
    j0: Option<&[f64]>,
    mut f: impl FnMut(&[f64], Accuracy) -> Result<Vec<f64>, E>,
) -> Result<TrimOutcome, E> {
    let n = x0.len();
    let mut x = x0.to_vec();
    let borrowed = j0.filter(|j| j.len() == n * n && j.iter().all(|v| v.is_finite()));
    // About a point where a Jacobian is to be taken, the residual as accurately as its columns.
    let mut accuracy = if borrowed.is_some() {
        LOOSEST_POINT
    } else {
        COLUMN_ACCURACY
    };
    let mut r = f(&x, Accuracy::Point(accuracy))?;
    let mut taken = 0;
    let point = |r: &[f64]| {
        let a = (1e-3 * norm(r)).min(LOOSEST_POINT);
        if a <= inner_tol { 0.0 } else { a }
    };
    type Residual<'a, E> = dyn FnMut(&[f64], Accuracy) -> Result<Vec<f64>, E> + 'a;
    let jac = |x: &[f64], r: &[f64], f: &mut Residual<E>| {
        let mut j = vec![0.0; n * n];
        for c in 0..n {
            let mut xp = x.to_vec();
            xp[c] += h[c];
            let rp = f(&xp, Accuracy::Column)?;
            for i in 0..n {
                j[i * n + c] = (rp[i] - r[i]) / h[c];
            }
        }
        Ok::<_, E>(j)
    };
    let mut j = match borrowed {
        Some(j) => j.to_vec(),
        None => {
            taken += 1;
            jac(&x, &r, &mut f)?
        }
    };
    let mut it = 0;
    while it < max_iterations {
        if norm(&r) < tol && accuracy > 0.0 {
            // Passed on a loose evaluation: look again at full accuracy.
            accuracy = 0.0;
            r = f(&x, Accuracy::Point(0.0))?;
            continue;
        }
        if norm(&r) < tol {
            return Ok(TrimOutcome {
                norm: norm(&r),
                x,
                residual: r,
                iterations: it,
                converged: true,
                jacobian: j,
                jacobians_taken: taken,
            });
        }
        it += 1;
        let neg: Vec<f64> = r.iter().map(|v| -v).collect();
        let dx = match crate::linalg::Lu::new(&j, n) {
            Some(lu) => lu.solve(&neg),
            None => break,
        };
        // Backtracking on the max-norm.
        let mut lam = 1.0;
        let mut accepted = None;
        let trial = point(&r);
        for _ in 0..6 {
            let xt: Vec<f64> = x.iter().zip(&dx).map(|(a, b)| a + lam * b).collect();
            // A trial point where the residual cannot be evaluated (the periodic response
            // does not converge that far from trim) is a failed trial: shorten the step.
            if let Ok(rt) = f(&xt, Accuracy::Point(trial))
                && (norm(&rt) < norm(&r) || norm(&rt) < tol)
            {
                accepted = Some((xt, rt));
                break;
            }
            lam *= 0.5;
        }
        match accepted {
            Some((xt, rt)) => {
                // Broyden's good update with the step actually taken.
                let s: Vec<f64> = xt.iter().zip(&x).map(|(a, b)| a - b).collect();
                let y: Vec<f64> = rt.iter().zip(&r).map(|(a, b)| a - b).collect();
                let ss: f64 = s.iter().map(|v| v * v).sum();
                if ss > 0.0 {
                    for i in 0..n {
                        let js: f64 = (0..n).map(|c| j[i * n + c] * s[c]).sum();
                        let k = (y[i] - js) / ss;
                        for c in 0..n {
                            j[i * n + c] += k * s[c];
                        }
                    }
                }
                // A step that did not at least halve the residual means the (Broyden or
                // borrowed) Jacobian has gone stale: take a fresh one at the new point.
                let stale = norm(&rt) > 0.5 * norm(&r) && norm(&rt) >= tol;
                x = xt;
                r = rt;
                accuracy = trial;
                if stale {
                    if accuracy > COLUMN_ACCURACY {
                        accuracy = COLUMN_ACCURACY;
                        r = f(&x, Accuracy::Point(accuracy))?;
                    }
                    taken += 1;
                    j = jac(&x, &r, &mut f)?;
                }
            }
            None => {
                // No descent: refresh the Jacobian at the current point and retry, evaluated
                // again there first (the trials moved the model's state away from it).
                accuracy = accuracy.min(COLUMN_ACCURACY);
                r = f(&x, Accuracy::Point(accuracy))?;
                taken += 1;
                j = jac(&x, &r, &mut f)?;
            }
        }
    }
    Ok(TrimOutcome {
        norm: norm(&r),
        converged: norm(&r) < tol && accuracy == 0.0,
        x,
        residual: r,
        iterations: it,
        jacobian: j,
        jacobians_taken: taken,
    })
}

/// How [`solve`] iterates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    /// Tolerance on the max-norm of the scaled residual.
    pub tol: f64,
    pub max_iterations: usize,
    /// The periodic solves of trim points, and of finite-difference columns (which need the
    /// change to about 1e-3, not the value to 1e-8).
    pub periodic: PeriodicOptions,
    pub column_periodic: PeriodicOptions,
    /// Iterate only the unknowns of the problem's axisymmetric reduction (the others are
    /// zero).
    pub axisymmetric: bool,
}

/// A solved (or abandoned: see `outcome.converged`) trim: the Newton outcome over the iterated
/// unknowns, and the full unknowns.
pub struct Solved {
    pub outcome: TrimOutcome,
    pub x: Vec<f64>,
}

/// Where a trim starts when a neighbouring problem has been solved (the baseline of a damaged
/// rotor, the previous point of a sweep): its full unknowns and its final Jacobian over the
/// iterated ones. Only a start: the trim converges to its own tolerance from it.
#[derive(Clone, Debug, PartialEq)]
pub struct TrimStart {
    pub x: Vec<f64>,
    pub jacobian: Vec<f64>,
    /// Whether it came from an axisymmetric reduction (its Jacobian is then over the reduced
    /// unknowns).
    pub axisymmetric: bool,
}

/// Trims `model` to `problem`: Newton on the problem's residuals, each evaluation one periodic
/// solve per distinct blade at the problem's operating point. The coupling loop of any model
/// whose state depends on the loads (a wake, a flap controller, a coupled fuselage) belongs in
/// the problem's residual.
pub fn solve(
    problem: &mut dyn TrimProblem,
    model: &mut RotorModel,
    opts: &SolveOptions,
    start: Option<&TrimStart>,
) -> Result<Solved, RotorModelError> {
    let guess = problem.initial_guess();
    // A start from a problem of the same shape replaces the rigid-blade guess.
    let start = start.filter(|s| s.x.len() == guess.len() && s.axisymmetric == opts.axisymmetric);
    let x0 = start.map_or(guess, |s| s.x.clone());
    let steps = problem.steps();
    // Unknowns actually iterated: all, or in the axisymmetric case collective (and inflow).
    let (free, rows) = if opts.axisymmetric {
        problem.axisymmetric_reduction()
    } else {
        ((0..x0.len()).collect(), (0..x0.len()).collect())
    };
    let mut full = x0;
    if opts.axisymmetric {
        for (i, v) in full.iter_mut().enumerate() {
            if !free.contains(&i) {
                *v = 0.0;
            }
        }
    }
    let expand = |y: &[f64], base: &[f64]| -> Vec<f64> {
        let mut x = base.to_vec();
        for (k, &i) in free.iter().enumerate() {
            x[i] = y[k];
        }
        x
    };
    let y0: Vec<f64> = free.iter().map(|&i| full[i]).collect();
    let ysteps: Vec<f64> = free.iter().map(|&i| steps[i]).collect();
    let j0 = start.map(|s| s.jacobian.as_slice());
    let outcome = newton(
        &y0,
        &ysteps,
        opts.tol,
        opts.periodic.tol,
        opts.max_iterations,
        j0,
        |y, accuracy| {
            let x = expand(y, &full);
            let column = accuracy == Accuracy::Column;
            let popts = match accuracy {
                Accuracy::Column => opts.column_periodic,
                Accuracy::Point(a) => PeriodicOptions {
                    tol: opts.periodic.tol.max(a),
                    ..opts.periodic
                },
            };
            let e: Evaluation = model.evaluate(&problem.operating(&x), &popts, column)?;
            let r_all = problem.residuals(&x, &e, column);
            Ok::<_, RotorModelError>(rows.iter().map(|&i| r_all[i]).collect())
        },
    )?;
    let x = expand(&outcome.x, &full);
    Ok(Solved { outcome, x })
}

#[cfg(test)]
mod tests {
    #[test]
    fn newton_solves_a_nonlinear_system() {
        let out = super::newton(&[1.0, 1.0], &[1e-6, 1e-6], 1e-12, 0.0, 50, None, |x, _| {
            Ok::<_, ()>(vec![x[0] * x[0] + x[1] - 3.0, x[0] - x[1] * x[1] + 1.0])
        })
        .unwrap();
        assert!(out.converged);
        // Solution (1.3247..., 1.2451...) of x^2 + y = 3, x = y^2 - 1.
        let (x, y) = (out.x[0], out.x[1]);
        assert!((x * x + y - 3.0).abs() < 1e-10 && (x - y * y + 1.0).abs() < 1e-10);
    }

    /// The contract the rotor model's held dynamic-stall columns rest on: every column is
    /// taken about the point evaluated last. Here r = sign(x) |x|^0.01, whose Newton step
    /// (-100 x) fails all six trials, so each fresh Jacobian comes after six trial points
    /// that are not the point it is taken about (before the fix, its columns were taken
    /// right after the last failed trial).
    #[test]
    fn every_jacobian_follows_a_point_evaluation_at_its_point() {
        use super::Accuracy;
        let mut calls: Vec<(f64, bool)> = Vec::new();
        let out = super::newton(&[1.0], &[1e-6], 1e-12, 0.0, 3, None, |x, a| {
            calls.push((x[0], a == Accuracy::Column));
            Ok::<_, ()>(vec![x[0].signum() * x[0].abs().powf(0.01)])
        })
        .unwrap();
        assert!(!out.converged && out.jacobians_taken > 1);
        let mut columns = 0;
        for k in 1..calls.len() {
            if calls[k].1 {
                columns += 1;
                let (base, col) = (calls[k - 1].0, calls[k].0);
                assert!(
                    !calls[k - 1].1 && (col - base - 1e-6).abs() < 1e-12,
                    "{calls:?}"
                );
            }
        }
        assert_eq!(columns, out.jacobians_taken);
    }
}
