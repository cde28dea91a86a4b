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
