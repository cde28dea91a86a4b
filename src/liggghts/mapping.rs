//! The paper's coefficients in LIGGGHTS' and LAMMPS' parametrisation (SPEC §4).
//!
//! LIGGGHTS `hertz/stiffness`: F_n = kn √(R*δ) δ − gamman m* √(R*δ) v_n, so with pdamp's
//! k_n = (4/3)E*√R*: `kn` = (4/3)E*, `gamman` = γ_n/(m*√R*), `gammat` = γ_s/(m*√R*), with
//! m* = m/2, R* = R/2 for a pair and m* = m, R* = R for a wall.

use crate::scene::Scene;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// (4/3) E*, Pa.
    pub kn: f64,
    pub gamman_pp: f64,
    pub gamman_pw: f64,
    pub gammat_pp: f64,
    pub gammat_pw: f64,
    pub friction: f64,
    /// E*-free Young's modulus for LAMMPS `hertz/material`, Pa.
    pub youngs: f64,
    pub poisson: f64,
}

pub fn coefficients(scene: &Scene) -> Coefficients {
    let p = &scene.particles;
    let m = scene.particle_mass();
    let r = p.radius_m;
    let e_star = crate::dem::contact::effective_modulus(p.youngs_modulus_pa, p.poisson_ratio);
    let (mpp, rpp) = (0.5 * m, 0.5 * r);
    let (mpw, rpw) = (m, r);
    let gs = if scene.physics.friction {
        scene.contact.shear_damping
    } else {
        0.0
    };
    Coefficients {
        kn: 4.0 / 3.0 * e_star,
        gamman_pp: scene.contact.normal_damping / (mpp * rpp.sqrt()),
        gamman_pw: scene.contact.normal_damping / (mpw * rpw.sqrt()),
        gammat_pp: gs / (mpp * rpp.sqrt()),
        gammat_pw: gs / (mpw * rpw.sqrt()),
        friction: if scene.physics.friction {
            scene.contact.friction
        } else {
            0.0
        },
        youngs: p.youngs_modulus_pa,
        poisson: p.poisson_ratio,
    }
}
