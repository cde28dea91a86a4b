//! The primary system: mass M on a spring K and damper C whose base moves as u = U cos ωt
//! (paper eq. 3, SPEC §1). z is measured from the static equilibrium of the empty box.
//!
//! ```
//! // The empty primary system of the paper's scene: resonance near 15 Hz (eq. 4).
//! let primary = pdamp::scene::Scene::paper().primary_system();
//! let f_n = primary.natural_frequency_hz();
//! assert!(f_n > 14.0 && f_n < 16.0, "f_n = {f_n}");
//! ```

use std::f64::consts::PI;

/// Parameters of the SDoF primary system and its base excitation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimarySystem {
    /// M, kg.
    pub mass_kg: f64,
    /// K, N/m.
    pub stiffness_n_m: f64,
    /// C, N s/m.
    pub damping_n_s_m: f64,
    /// U, m.
    pub base_amplitude_m: f64,
    /// ω, rad/s.
    pub omega_rad_s: f64,
}

impl PrimarySystem {
    /// Base displacement and velocity (u, u̇) at time t, s.
    #[inline]
    pub fn base(&self, t: f64) -> (f64, f64) {
        let (s, c) = (self.omega_rad_s * t).sin_cos();
        (
            self.base_amplitude_m * c,
            -self.base_amplitude_m * self.omega_rad_s * s,
        )
    }

    /// Force of spring and damper on the mass, −K(z−u) − C(ż−u̇), N.
    #[inline]
    pub fn spring_damper_force(&self, z: f64, z_dot: f64, t: f64) -> f64 {
        let (u, u_dot) = self.base(t);
        -self.stiffness_n_m * (z - u) - self.damping_n_s_m * (z_dot - u_dot)
    }

    /// Steady-state amplitude of the linear system with mass `mass_kg` and damping `c`
    /// (paper eq. 4): X = U [(K² + (Cω)²) / ((K − Mω²)² + (Cω)²)]^{1/2}.
    pub fn amplitude(k: f64, c: f64, mass_kg: f64, u: f64, omega: f64) -> f64 {
        let cw = c * omega;
        let d = k - mass_kg * omega * omega;
        u * ((k * k + cw * cw) / (d * d + cw * cw)).sqrt()
    }

    /// Steady-state amplitude of this system without particles, m.
    pub fn empty_amplitude(&self) -> f64 {
        Self::amplitude(
            self.stiffness_n_m,
            self.damping_n_s_m,
            self.mass_kg,
            self.base_amplitude_m,
            self.omega_rad_s,
        )
    }

    /// The steady state (z, ż) at time t of the empty system: z = Re(Z e^{iωt}) with
    /// Z = U (K + iCω) / (K − Mω² + iCω).
    pub fn steady_state(&self, t: f64) -> (f64, f64) {
        let (k, c, m, w) = (
            self.stiffness_n_m,
            self.damping_n_s_m,
            self.mass_kg,
            self.omega_rad_s,
        );
        let (ar, ai) = (k, c * w);
        let (br, bi) = (k - m * w * w, c * w);
        let den = br * br + bi * bi;
        let zr = self.base_amplitude_m * (ar * br + ai * bi) / den;
        let zi = self.base_amplitude_m * (ai * br - ar * bi) / den;
        let (s, co) = (w * t).sin_cos();
        (zr * co - zi * s, -w * (zr * s + zi * co))
    }

    /// Natural frequency √(K/M)/2π, Hz.
    pub fn natural_frequency_hz(&self) -> f64 {
        (self.stiffness_n_m / self.mass_kg).sqrt() / (2.0 * PI)
    }
}

#[cfg(test)]
mod tests {
    //! The primary system's formulas on numbers chosen so that each term is distinct: the
    //! base motion and the spring–damper force as their docs write them, and the steady
    //! state as the solution of M z̈ = −K(z − u) − C(ż − u̇) whose amplitude is eq. 4's.
    use super::*;
    use approx::assert_relative_eq;

    // M ≠ 1, so that a product and a quotient by M differ.
    const P: PrimarySystem = PrimarySystem {
        mass_kg: 0.5,
        stiffness_n_m: 3.0,
        damping_n_s_m: 0.5,
        base_amplitude_m: 2.0,
        omega_rad_s: 2.0,
    };

    #[test]
    fn the_base_moves_as_u_cos_omega_t() {
        for t in [0.0, 0.3, 1.1, 2.5] {
            let (u, u_dot) = P.base(t);
            assert_relative_eq!(u, 2.0 * (2.0 * t).cos(), epsilon = 1e-15);
            assert_relative_eq!(u_dot, -4.0 * (2.0 * t).sin(), epsilon = 1e-15);
        }
    }

    #[test]
    fn the_force_is_minus_k_stretch_minus_c_stretch_rate() {
        let t = 0.3;
        let (u, u_dot) = P.base(t);
        let f = P.spring_damper_force(5.0, 7.0, t);
        assert_relative_eq!(f, -3.0 * (5.0 - u) - 0.5 * (7.0 - u_dot), epsilon = 1e-14);
    }

    #[test]
    fn the_amplitude_is_eq_4() {
        // Cω = 1, K − Mω² = 1: X = U √((9 + 1) / (1 + 1)).
        assert_relative_eq!(
            PrimarySystem::amplitude(3.0, 0.5, 0.5, 2.0, 2.0),
            2.0 * 5f64.sqrt()
        );
        assert_eq!(
            P.empty_amplitude(),
            PrimarySystem::amplitude(3.0, 0.5, 0.5, 2.0, 2.0)
        );
        assert_relative_eq!(P.natural_frequency_hz(), 6f64.sqrt() / (2.0 * PI));
    }

    #[test]
    fn the_steady_state_solves_the_equation_of_motion_at_the_eq_4_amplitude() {
        let w = P.omega_rad_s;
        for t in [0.0, 0.2, 0.7, 1.9] {
            let (z, z_dot) = P.steady_state(t);
            // Harmonic at ω: z̈ = −ω² z, and ż is z's derivative (by a central difference).
            let h = 1e-6;
            let derivative = (P.steady_state(t + h).0 - P.steady_state(t - h).0) / (2.0 * h);
            assert_relative_eq!(z_dot, derivative, epsilon = 1e-8);
            let residual = P.mass_kg * (-w * w * z) - P.spring_damper_force(z, z_dot, t);
            assert!(residual.abs() < 1e-13, "t = {t}: residual {residual}");
            // The phase-plane ellipse's semi-axis in z is X.
            let x = (z * z + (z_dot / w) * (z_dot / w)).sqrt();
            assert_relative_eq!(x, P.empty_amplitude(), epsilon = 1e-14);
        }
    }
}
