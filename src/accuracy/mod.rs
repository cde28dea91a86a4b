//! The speed–accuracy chart's pure part (issue 7): the method variants, the ladder of time
//! steps, the order of a measured error curve, and the verdict on a point. The runs and the
//! files are in `study::chart`; the independent collision reference is [`ode`].
//!
//! ```
//! // The chart's ladder of time steps from the paper's δt, by factors of √2.
//! use pdamp::accuracy::{ladder, PAPER_DT_S};
//! let dts = ladder(PAPER_DT_S, 2f64.sqrt(), 3);
//! assert_eq!(dts.len(), 3);
//! assert!((dts[2] / PAPER_DT_S - 2.0).abs() < 1e-12);
//! ```

pub mod ode;

use crate::scene::{DampingVelocity, EngineKind, Integrator, Scene};
use serde::{Deserialize, Serialize};

/// The paper's time step, s: the first rung of every ladder.
pub const PAPER_DT_S: f64 = 8.75e-8;

/// One way of stepping the equations of motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// Velocity Verlet, damping from the half-step velocity v(n+½) (LIGGGHTS).
    VerletHalfStep,
    /// Velocity Verlet, damping from the predicted v(n+½) + ½δt a(n) (pdamp's default).
    VerletPredicted,
    /// Gear's 5-value predictor–corrector.
    Gear,
    /// The fast engine (`dem::fast`, issue 18): velocity Verlet with predicted damping
    /// velocities, as [`Variant::VerletPredicted`] but in another sum order and layout.
    FastPredicted,
}

impl Variant {
    pub const ALL: [Variant; 4] = [
        Variant::VerletHalfStep,
        Variant::VerletPredicted,
        Variant::Gear,
        Variant::FastPredicted,
    ];

    /// The variants a chart of `engines` draws: each engine's, and always
    /// [`Variant::VerletPredicted`], the reference at the paper's δt that every cost and the
    /// regime runs are measured against.
    pub fn of_engines(engines: &[EngineKind]) -> Vec<Variant> {
        Variant::ALL
            .into_iter()
            .filter(|v| *v == Variant::VerletPredicted || engines.contains(&v.engine()))
            .collect()
    }

    /// The engine that steps this variant.
    pub fn engine(&self) -> EngineKind {
        if *self == Variant::FastPredicted {
            EngineKind::Fast
        } else {
            EngineKind::Reference
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Variant::VerletHalfStep => "verlet-half-step",
            Variant::VerletPredicted => "verlet-predicted",
            Variant::Gear => "gear",
            Variant::FastPredicted => "fast-verlet-predicted",
        }
    }

    /// `scene` stepped by this variant.
    pub fn apply(&self, scene: &Scene) -> Scene {
        let mut s = scene.clone();
        s.run.integrator = match self {
            Variant::Gear => Integrator::Gear,
            _ => Integrator::Verlet,
        };
        match self {
            Variant::VerletHalfStep => s.contact.damping_velocity = DampingVelocity::HalfStep,
            Variant::VerletPredicted | Variant::FastPredicted => {
                s.contact.damping_velocity = DampingVelocity::Predicted
            }
            Variant::Gear => {}
        }
        s.run.engine = self.engine();
        s
    }

    /// Order of the global error in a collision's e and contact time that the method can reach
    /// for this contact law. Verlet with half-step damping velocities is first order in the
    /// damping (SPEC §3), with predicted velocities second order. Gear's fifth-order
    /// corrector assumes a smooth force; the Hertz force α^{3/2} and the damping √α α̇ have
    /// unbounded derivatives at the instant of contact, so its order for a collision is the
    /// order of that start-up error, measured, not the formal five (see
    /// reference/accuracy/README.md).
    pub fn expected_order(&self) -> f64 {
        match self {
            Variant::VerletHalfStep => 1.0,
            Variant::VerletPredicted => 2.0,
            Variant::Gear => 2.0,
            Variant::FastPredicted => 2.0,
        }
    }
}

/// δt_k = first · factor^k for k = 0..rungs, each computed by a power, not a running product.
pub fn ladder(first_s: f64, factor: f64, rungs: usize) -> Vec<f64> {
    (0..rungs)
        .map(|k| first_s * factor.powi(k as i32))
        .collect()
}

/// Points of a ladder over which the order is measured: the smallest δt, where the error is
/// asymptotic; further up, the curve bends towards failure.
pub const ORDER_RUNGS: usize = 4;

/// The least-squares slope of ln(error) against ln(δt) over the [`ORDER_RUNGS`] smallest δt
/// with an error above `floor` (round-off, or the chaotic spread): the measured order. `None`
/// with fewer than three such points.
pub fn order(points: &[(f64, f64)], floor: f64) -> Option<f64> {
    let mut pts: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(dt, e)| *dt > 0.0 && e.is_finite() && *e > floor)
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (x, y): (Vec<f64>, Vec<f64>) = pts
        .iter()
        .take(ORDER_RUNGS)
        .map(|(dt, e)| (dt.ln(), e.ln()))
        .unzip();
    if x.len() < 3 {
        return None;
    }
    Some(crate::analysis::slope(&x, &y).0)
}

/// What became of one point of the chart.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// The error is above the spread of the reference (or there is no spread to compare).
    Ok,
    /// The error is no larger than the chaotic spread: it cannot be told from zero.
    WithinSpread,
    /// The run failed here: the message says how (overlap guard, non-finite, energy growth).
    Failed(String),
}

impl Status {
    /// The status as chart.csv and chart.md write it.
    pub fn label(&self) -> String {
        match self {
            Status::Ok => "ok".into(),
            Status::WithinSpread => "within spread".into(),
            Status::Failed(why) => format!("failed: {why}"),
        }
    }
}

/// Relative energy growth over an undriven run above which the method is called unstable,
/// even if nothing became non-finite: 1 % over the run.
pub const ENERGY_GROWTH_LIMIT: f64 = 0.01;

/// The accuracy a sweep needs, as the chart judges a (variant, δt): the box amplitude X within
/// 1 % of the finest δt (the paper's figures read X to about that), the grains' dissipated
/// power within 5 %, each or within the chaotic spread; the ledger closing to 1e-3 of the
/// energy that flowed; the regime verdict unchanged.
pub const SWEEP_X_TOLERANCE: f64 = 0.01;
pub const SWEEP_POWER_TOLERANCE: f64 = 0.05;
pub const SWEEP_LEDGER_TOLERANCE: f64 = 1e-3;

/// Whether a driven or regime point meets the sweep's accuracy ([`SWEEP_X_TOLERANCE`] …).
pub fn meets_sweep_accuracy(observable: &str, error: f64, spread: Option<f64>) -> bool {
    let tolerance = if observable.starts_with("X ") {
        SWEEP_X_TOLERANCE
    } else if observable.starts_with("grain power") {
        SWEEP_POWER_TOLERANCE
    } else if observable.starts_with("ledger residual") {
        SWEEP_LEDGER_TOLERANCE
    } else {
        // Regime: the error is 0 (same verdict) or 1.
        0.5
    };
    error.is_finite() && error <= tolerance.max(spread.unwrap_or(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_of_a_power_law_is_its_exponent() {
        let pts: Vec<(f64, f64)> = ladder(1e-7, 2f64.sqrt(), 8)
            .into_iter()
            .map(|dt| (dt, 3.0 * dt * dt))
            .collect();
        assert!((order(&pts, 0.0).unwrap() - 2.0).abs() < 1e-12);
        // Below the floor the points do not count.
        assert!(order(&pts, 1.0).is_none());
    }

    #[test]
    fn the_ladder_is_exact_powers() {
        let l = ladder(PAPER_DT_S, 2.0, 5);
        assert_eq!(l[4], PAPER_DT_S * 16.0);
    }
}
