//! The independent reference for head-on collisions: the 1-D contact ODE of paper eq. 1
//! integrated by an adaptive Dormand–Prince 5(4) method at a tolerance of 1e-12, the end of the
//! contact (α back to 0) located by bisection on the step size. It shares no code with the
//! engine's step, so the engine's tests (tests/restitution.rs) and the speed–accuracy chart
//! (issue 7) can measure the engine against it.

use crate::scene::Scene;

/// One reference collision: coefficient of restitution and contact duration (α > 0).
#[derive(Debug, Clone, Copy)]
pub struct ReferenceCollision {
    pub e: f64,
    pub contact_time: f64,
}

/// Normal force of paper eq. 1 on the 1-D relative coordinate (positive repulsive).
fn force(k: f64, g: f64, clamp: bool, a: f64, a_dot: f64) -> f64 {
    if a <= 0.0 {
        return 0.0;
    }
    let s = a.sqrt();
    let f = k * a * s + g * a_dot * s;
    if clamp {
        f.max(0.0)
    } else {
        f
    }
}

/// m* α̈ = −F_n(α, α̇), α(0) = 0, α̇(0) = v.
pub fn reference_collision(
    m_star: f64,
    k: f64,
    gamma: f64,
    clamp: bool,
    v: f64,
) -> ReferenceCollision {
    let rhs = |y: [f64; 2]| [y[1], -force(k, gamma, clamp, y[0], y[1]) / m_star];
    // Dormand–Prince 5(4) tableau.
    const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
    const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    const B5: [f64; 7] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ];
    const B4: [f64; 7] = [
        5179.0 / 57600.0,
        0.0,
        7571.0 / 16695.0,
        393.0 / 640.0,
        -92097.0 / 339200.0,
        187.0 / 2100.0,
        1.0 / 40.0,
    ];
    let _ = C;
    let step = |y: [f64; 2], h: f64| -> ([f64; 2], [f64; 2]) {
        let mut ks = [[0.0; 2]; 7];
        for s in 0..7 {
            let mut yi = y;
            for (j, kj) in ks.iter().enumerate().take(s) {
                yi[0] += h * A[s][j] * kj[0];
                yi[1] += h * A[s][j] * kj[1];
            }
            ks[s] = rhs(yi);
        }
        let mut y5 = y;
        let mut y4 = y;
        for s in 0..7 {
            y5[0] += h * B5[s] * ks[s][0];
            y5[1] += h * B5[s] * ks[s][1];
            y4[0] += h * B4[s] * ks[s][0];
            y4[1] += h * B4[s] * ks[s][1];
        }
        (y5, [y5[0] - y4[0], y5[1] - y4[1]])
    };
    // Scales: the elastic overlap and the speed.
    let a_scale = (5.0 * m_star * v * v / (4.0 * k)).powf(0.4);
    let t_scale = a_scale / v;
    let tol = 1e-12;
    let mut y = [0.0, v];
    let mut t = 0.0;
    let mut h = 1e-4 * t_scale;
    loop {
        let (y_new, err) = step(y, h);
        let e = (err[0].abs() / (tol * a_scale)).max(err[1].abs() / (tol * v));
        if e > 1.0 {
            h *= (0.9 * e.powf(-0.2)).max(0.1);
            continue;
        }
        if y_new[0] <= 0.0 && t > 0.0 {
            // The contact ends inside this step: bisect on the step length.
            let (mut lo, mut hi) = (0.0, h);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if step(y, mid).0[0] > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let y_end = step(y, hi).0;
            return ReferenceCollision {
                e: -y_end[1] / v,
                contact_time: t + hi,
            };
        }
        t += h;
        y = y_new;
        h *= (0.9 * e.max(1e-10).powf(-0.2)).min(5.0);
    }
}

/// Reference collision for the paper scene's material: pp (m* = m/2) or pw (m* = m).
pub fn reference_for(scene: &Scene, wall: bool, clamp: bool, v: f64) -> ReferenceCollision {
    let m = scene.particle_mass();
    let r = scene.particles.radius_m;
    let (m_star, r_star) = if wall { (m, r) } else { (0.5 * m, 0.5 * r) };
    let k = crate::dem::contact::hertz_stiffness(
        scene.particles.youngs_modulus_pa,
        scene.particles.poisson_ratio,
        r_star,
    );
    reference_collision(m_star, k, scene.contact.normal_damping, clamp, v)
}
