//! The contact law: Hertz–Kuwabara–Kono normal force and the viscous-capped Coulomb
//! tangential force of Schäfer et al. (paper eqs. 1–2, SPEC §2).
//!
//! This is a pure function of one contact's geometry and kinematics; the loop over contacts
//! lives in [`crate::dem::reference`]. No contact history is kept (there is no tangential
//! spring), so the law needs nothing but the current overlap and velocities.

use crate::dem::Vec3;
use crate::scene::Clamp;

/// Constants of one pair type (particle–particle or particle–wall), computed once when the
/// scene is built (SPEC §2). Units in the field docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// Hertz stiffness k_n = (4/3) E* √R*, N m^-3/2.
    pub k_n: f64,
    /// Normal damping γ_n, kg s^-1 m^-1/2.
    pub gamma_n: f64,
    /// Shear damping γ_s, kg s^-1 m^-1/2.
    pub gamma_s: f64,
    /// Dynamic friction coefficient μ_d.
    pub mu: f64,
    pub clamp: Clamp,
}

/// The result of one contact evaluation. Forces and torques in N and N m; powers in W.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    /// Total force on body i (normal + tangential). Body j receives the opposite.
    pub force_on_i: Vec3,
    /// Signed normal force magnitude along n (positive = repulsive), after the clamp.
    pub normal: f64,
    /// Tangential force on i (already included in `force_on_i`).
    pub tangential: Vec3,
    /// Torque on i about its centre, `ℓ_i (−n) × F_t`.
    pub torque_on_i: Vec3,
    /// Torque on j about its centre, `ℓ_j (−n) × F_t` (same sign, its own frame: SPEC §2).
    pub torque_on_j: Vec3,
    /// Elastic Hertz energy stored in the contact, (2/5) k_n α^{5/2}, J.
    pub elastic_energy: f64,
    /// Power taken out by the normal force beyond the elastic part, `(F_n − k α^{3/2}) α̇`, W.
    /// With the clamp active this includes the elastic energy lost when the force is cut.
    pub normal_dissipation: f64,
    /// Power taken out by friction, `−F_t · v_t ≥ 0`, W.
    pub friction_dissipation: f64,
}

/// Kinematics of one contact as the law sees it.
#[derive(Clone, Copy, Debug)]
pub struct ContactKinematics {
    /// Overlap α > 0, m.
    pub overlap: f64,
    /// Unit normal pointing from j (or the wall) to i.
    pub normal: Vec3,
    /// Centre velocity of i minus that of j (or the wall), m/s.
    pub relative_velocity: Vec3,
    /// Angular velocity of i, rad/s.
    pub spin_i: Vec3,
    /// Angular velocity of j (zero for a wall), rad/s.
    pub spin_j: Vec3,
    /// Lever arm from the centre of i to the contact point, m.
    pub lever_i: f64,
    /// Lever arm of j (zero for a wall), m.
    pub lever_j: f64,
}

impl ContactLaw {
    /// Evaluate paper eqs. 1–2 for one contact (SPEC §2).
    ///
    /// `F_n = k_n α^{3/2} + γ_n α̇ √α` with α̇ = −(v_i − v_j)·n the rate of overlap, clamped
    /// at zero if [`Clamp::On`]; `F_t = −min(γ_s |v_t| √α, μ_d |F_n|) v_t/|v_t|` with v_t the
    /// tangential part of the contact-point velocity `v_c = (v_i − v_j) − (ℓ_i ω_i + ℓ_j ω_j) × n`.
    #[inline(always)]
    pub fn evaluate(&self, c: &ContactKinematics) -> ContactForce {
        let n = c.normal;
        let Normal {
            f_n,
            elastic,
            overlap_rate,
            sqrt_a,
        } = self.normal_part(c);

        let arm = (c.spin_i * c.lever_i + c.spin_j * c.lever_j).cross(&n);
        let v_c = c.relative_velocity - arm;
        let v_t = v_c - n * v_c.dot(&n);
        // min(γ_s |v_t| √α, μ|F_n|) decided on squares: the viscous branch needs no |v_t|,
        // so the common slow-slip contact takes no square root or division here.
        let slip2 = v_t.norm_squared();
        let viscous = self.gamma_s * sqrt_a;
        let coulomb = self.mu * f_n.abs();
        let (f_t, friction_power) = if viscous * viscous * slip2 <= coulomb * coulomb {
            (v_t * -viscous, viscous * slip2)
        } else {
            let slip = slip2.sqrt();
            (v_t * (-coulomb / slip), coulomb * slip)
        };

        let lever_torque = (-n).cross(&f_t);
        ContactForce {
            force_on_i: n * f_n + f_t,
            normal: f_n,
            tangential: f_t,
            torque_on_i: lever_torque * c.lever_i,
            torque_on_j: lever_torque * c.lever_j,
            elastic_energy: 0.4 * elastic * c.overlap,
            normal_dissipation: (f_n - elastic) * overlap_rate,
            friction_dissipation: friction_power,
        }
    }

    /// The normal force alone, for scenes with friction off (the engine does not pay for it).
    #[inline(always)]
    pub fn evaluate_normal(&self, c: &ContactKinematics) -> ContactForce {
        let Normal {
            f_n,
            elastic,
            overlap_rate,
            ..
        } = self.normal_part(c);
        ContactForce {
            force_on_i: c.normal * f_n,
            normal: f_n,
            elastic_energy: 0.4 * elastic * c.overlap,
            normal_dissipation: (f_n - elastic) * overlap_rate,
            ..Default::default()
        }
    }

    /// [`ContactLaw::evaluate`] (or [`ContactLaw::evaluate_normal`] without `friction`) for
    /// a flat wall at rest in the frame of `relative_velocity`, whose normal is `sign` (±1)
    /// times the unit vector of coordinate `axis`: the box's walls. It takes the same
    /// operations in the same order with the terms that the normal's zero components make
    /// zero left out, so it gives the same values (up to the sign of a zero;
    /// `tests/contact_friction.rs`), at a fraction of the cost. `spin` and `lever` are ω_i and
    /// ℓ_i; the wall has neither. The axis is a constant so that the components stay in
    /// registers (indexed at run time, they went through memory: a fifth of the walls' time).
    #[inline(always)]
    pub fn evaluate_on_axis<const AXIS: usize>(
        &self,
        sign: f64,
        overlap: f64,
        relative_velocity: [f64; 3],
        spin: [f64; 3],
        lever: f64,
        friction: bool,
    ) -> ContactForce {
        let (a, b, c) = (AXIS, (AXIS + 1) % 3, (AXIS + 2) % 3);
        let v = relative_velocity;
        let sqrt_a = overlap.sqrt();
        let overlap_rate = -(v[a] * sign);
        let elastic = self.k_n * overlap * sqrt_a;
        let raw = elastic + self.gamma_n * overlap_rate * sqrt_a;
        let f_n = match self.clamp {
            Clamp::On => raw.max(0.0),
            Clamp::Off => raw,
        };
        let mut force = [0.0; 3];
        force[a] = sign * f_n;
        let mut out = ContactForce {
            normal: f_n,
            elastic_energy: 0.4 * elastic * overlap,
            normal_dissipation: (f_n - elastic) * overlap_rate,
            ..Default::default()
        };
        if friction {
            // (ℓω) × n has components s u_c along b and −s u_b along c; the tangential
            // velocity is v_c without its a component.
            let u = spin.map(|w| w * lever);
            let (vb, vc) = (v[b] - u[c] * sign, v[c] - -(u[b] * sign));
            let slip2 = vb * vb + vc * vc;
            let viscous = self.gamma_s * sqrt_a;
            let coulomb = self.mu * f_n.abs();
            let (k, friction_power) = if viscous * viscous * slip2 <= coulomb * coulomb {
                (-viscous, viscous * slip2)
            } else {
                let slip = slip2.sqrt();
                (-coulomb / slip, coulomb * slip)
            };
            let (fb, fc) = (vb * k, vc * k);
            let mut tangential = [0.0; 3];
            (tangential[b], tangential[c]) = (fb, fc);
            (force[b], force[c]) = (fb, fc);
            // (−n) × F_t has components s F_c along b and −s F_b along c.
            let mut torque = [0.0; 3];
            (torque[b], torque[c]) = (sign * fc * lever, -(sign * fb) * lever);
            out.tangential = Vec3::from(tangential);
            out.friction_dissipation = friction_power;
            out.torque_on_i = Vec3::from(torque);
        }
        out.force_on_i = Vec3::from(force);
        out
    }

    /// Paper eq. 1 along n: `F_n = k_n α^{3/2} + γ_n α̇ √α`, clamped at zero if [`Clamp::On`].
    #[inline(always)]
    fn normal_part(&self, c: &ContactKinematics) -> Normal {
        let sqrt_a = c.overlap.sqrt();
        let overlap_rate = -c.relative_velocity.dot(&c.normal);
        let elastic = self.k_n * c.overlap * sqrt_a;
        let raw = elastic + self.gamma_n * overlap_rate * sqrt_a;
        let f_n = match self.clamp {
            Clamp::On => raw.max(0.0),
            Clamp::Off => raw,
        };
        Normal {
            f_n,
            elastic,
            overlap_rate,
            sqrt_a,
        }
    }
}

/// The normal part of one evaluation: force after the clamp and its elastic part (N), rate of
/// overlap α̇ (m/s), √α.
struct Normal {
    f_n: f64,
    elastic: f64,
    overlap_rate: f64,
    sqrt_a: f64,
}

/// Hertz stiffness k_n = (4/3) E* √R*, N m^-3/2, with E* = E / (2(1−ν²)) for two bodies of
/// the same material. For two equal spheres R* = R/2, which is the paper's (2/3) E √(R/2) / (1−ν²);
/// for a sphere on a flat wall R* = R (SPEC §2).
pub fn hertz_stiffness(youngs_pa: f64, poisson: f64, reduced_radius_m: f64) -> f64 {
    4.0 / 3.0 * effective_modulus(youngs_pa, poisson) * reduced_radius_m.sqrt()
}

/// E* = E / (2(1−ν²)), Pa, for two bodies of the same material (SPEC §2).
pub fn effective_modulus(youngs_pa: f64, poisson: f64) -> f64 {
    youngs_pa / (2.0 * (1.0 - poisson * poisson))
}
