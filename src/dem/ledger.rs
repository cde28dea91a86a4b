//! The energy ledger (SPEC §2): energies held by the system now, and energy dissipated or put
//! in by the base, integrated over time. The balance residual says how well they close.

use serde::{Deserialize, Serialize};

/// Energies integrated over time since the start of the run, J.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Flows {
    /// Dissipated by normal damping (and by the clamp cutting the elastic force).
    pub normal_dissipated_j: f64,
    /// Dissipated by friction.
    pub friction_dissipated_j: f64,
    /// Dissipated by the primary damper, ∫ C (ż − u̇)² dt.
    pub damper_dissipated_j: f64,
    /// Work done by the base, ∫ u̇ (K(u − z) + C(u̇ − ż)) dt.
    pub base_work_j: f64,
}

impl Flows {
    /// Trapezoidal step of the flows over one δt = 2h, from the powers (normal, friction,
    /// damper, base; W) at the last evaluation to those at this one.
    pub fn add_trapezoid(&mut self, h: f64, last: &[f64; 4], now: &[f64; 4]) {
        self.normal_dissipated_j += h * (last[0] + now[0]);
        self.friction_dissipated_j += h * (last[1] + now[1]);
        self.damper_dissipated_j += h * (last[2] + now[2]);
        self.base_work_j += h * (last[3] + now[3]);
    }

    pub fn dissipated(&self) -> f64 {
        self.normal_dissipated_j + self.friction_dissipated_j + self.damper_dissipated_j
    }
}

/// Energies held at one instant, J.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Energies {
    pub kinetic_translational_j: f64,
    pub kinetic_rotational_j: f64,
    /// Σ m g z of the grains (zero at z = 0, the floor of the box at rest).
    pub gravitational_j: f64,
    /// Σ (2/5) k_n α^{5/2} over contacts.
    pub elastic_j: f64,
    /// ½ M ż².
    pub box_kinetic_j: f64,
    /// ½ K (z − u)².
    pub spring_j: f64,
}

impl Energies {
    pub fn total(&self) -> f64 {
        self.kinetic_translational_j
            + self.kinetic_rotational_j
            + self.gravitational_j
            + self.elastic_j
            + self.box_kinetic_j
            + self.spring_j
    }

    /// The grains' mechanical energy: kinetic, rotational, gravitational and elastic.
    pub fn grains(&self) -> f64 {
        self.kinetic_translational_j
            + self.kinetic_rotational_j
            + self.gravitational_j
            + self.elastic_j
    }

    /// The reference-free part (everything but gravity), used to scale residuals.
    pub fn motion(&self) -> f64 {
        self.total() - self.gravitational_j
    }
}

/// Energy balance between two instants.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Balance {
    /// (E_now − E_start) + dissipated − work in, J. Zero for exact integration.
    pub residual_j: f64,
    /// The scale the relative residual is taken against: dissipated + |work| + the motion
    /// energy (kinetic, elastic, spring) now, J.
    pub scale_j: f64,
    pub relative: f64,
}

pub fn balance(start: &Energies, now: &Energies, flows: &Flows) -> Balance {
    let residual = now.total() - start.total() + flows.dissipated() - flows.base_work_j;
    let scale = flows.dissipated() + flows.base_work_j.abs() + now.motion().max(start.motion());
    Balance {
        residual_j: residual,
        scale_j: scale,
        relative: if scale > 0.0 { residual / scale } else { 0.0 },
    }
}
