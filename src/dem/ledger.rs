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

#[cfg(test)]
mod tests {
    //! The ledger's arithmetic is the formula its docs state, term by term: each energy and
    //! flow a distinct power of two, so that a dropped, swapped or negated term changes the
    //! sum (the physics tests check only that the balance is small, which a wrong scale or a
    //! wrong ratio also passes).
    use super::*;

    const START: Energies = Energies {
        kinetic_translational_j: 1.0,
        kinetic_rotational_j: 2.0,
        gravitational_j: 4.0,
        elastic_j: 8.0,
        box_kinetic_j: 16.0,
        spring_j: 32.0,
    };

    #[test]
    fn the_energies_are_the_sums_their_docs_name() {
        assert_eq!(START.total(), 63.0);
        assert_eq!(START.grains(), 15.0);
        assert_eq!(START.motion(), 59.0);
    }

    #[test]
    fn a_trapezoid_adds_half_a_step_times_the_two_powers_to_each_flow() {
        let mut f = Flows {
            normal_dissipated_j: 1.0,
            friction_dissipated_j: 2.0,
            damper_dissipated_j: 3.0,
            base_work_j: 4.0,
        };
        f.add_trapezoid(0.5, &[2.0, 4.0, 8.0, 16.0], &[6.0, 12.0, 24.0, 48.0]);
        assert_eq!(
            f,
            Flows {
                normal_dissipated_j: 1.0 + 0.5 * 8.0,
                friction_dissipated_j: 2.0 + 0.5 * 16.0,
                damper_dissipated_j: 3.0 + 0.5 * 32.0,
                base_work_j: 4.0 + 0.5 * 64.0,
            }
        );
        assert_eq!(f.dissipated(), 5.0 + 10.0 + 19.0);
    }

    #[test]
    fn the_balance_is_the_residual_over_the_scale_its_doc_states() {
        let now = Energies {
            kinetic_translational_j: 3.0,
            spring_j: 64.0,
            ..START
        };
        let flows = Flows {
            normal_dissipated_j: 0.5,
            friction_dissipated_j: 0.25,
            damper_dissipated_j: 0.125,
            base_work_j: -2.0,
        };
        let b = balance(&START, &now, &flows);
        // E_now − E_start = 2 + 32; dissipated 0.875; work in −2.
        assert_eq!(b.residual_j, 34.0 + 0.875 + 2.0);
        // dissipated + |work| + the larger motion energy (now's: 59 + 34).
        assert_eq!(b.scale_j, 0.875 + 2.0 + 93.0);
        assert_eq!(b.relative, b.residual_j / b.scale_j);
        // The scale takes the start's motion when it is the larger.
        assert_eq!(balance(&now, &START, &flows).scale_j, 0.875 + 2.0 + 93.0);
        // Nothing held, nothing flowed: a zero residual, not 0/0.
        let zero = balance(
            &Energies::default(),
            &Energies::default(),
            &Flows::default(),
        );
        assert_eq!(
            (zero.residual_j, zero.scale_j, zero.relative),
            (0.0, 0.0, 0.0)
        );
    }
}
