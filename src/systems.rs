//! Known dynamical systems, generated deterministically: the reference problems every analysis
//! method is checked against (tests/analysis_*), and the data of the README's worked example
//! (`pdamp generate`). Expected values and their sources are stated in the tests.
//!
//! ```
//! // The Hénon map's x stays on its attractor, within [−1.3, 1.3].
//! let x = pdamp::systems::henon(1000);
//! assert_eq!(x.len(), 1000);
//! assert!(x.iter().all(|v| v.abs() < 1.3));
//! ```

/// Hénon map (a = 1.4, b = 0.3), x component, after 1000 transient iterations.
pub fn henon(n: usize) -> Vec<f64> {
    let (mut x, mut y) = (0.1, 0.1);
    let mut out = Vec::with_capacity(n);
    for k in 0..n + 1000 {
        let xn = 1.0 - 1.4 * x * x + y;
        y = 0.3 * x;
        x = xn;
        if k >= 1000 {
            out.push(x);
        }
    }
    out
}

/// Logistic map x → 4x(1−x), after 1000 transient iterations, started off the unstable orbits.
pub fn logistic(n: usize) -> Vec<f64> {
    let mut x = 0.3141592653589793;
    let mut out = Vec::with_capacity(n);
    for k in 0..n + 1000 {
        x = 4.0 * x * (1.0 - x);
        if k >= 1000 {
            out.push(x);
        }
    }
    out
}

/// A three-dimensional autonomous ODE integrated with classical RK4 at step h between samples
/// every `dt` (h = dt/10): local error O(h⁵), far below what the analysis resolves.
fn integrate(
    f: impl Fn([f64; 3]) -> [f64; 3],
    mut y: [f64; 3],
    dt: f64,
    n: usize,
    transient: usize,
) -> Vec<[f64; 3]> {
    let sub = 10;
    let h = dt / sub as f64;
    let add =
        |a: [f64; 3], b: [f64; 3], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]];
    let mut out = Vec::with_capacity(n);
    for k in 0..n + transient {
        for _ in 0..sub {
            let k1 = f(y);
            let k2 = f(add(y, k1, h / 2.0));
            let k3 = f(add(y, k2, h / 2.0));
            let k4 = f(add(y, k3, h));
            for i in 0..3 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        if k >= transient {
            out.push(y);
        }
    }
    out
}

/// Lorenz (σ = 10, ρ = 28, β = 8/3), x sampled every `dt`, after 50 time units of transient.
pub fn lorenz_x(n: usize, dt: f64) -> Vec<f64> {
    let f = |v: [f64; 3]| {
        [
            10.0 * (v[1] - v[0]),
            v[0] * (28.0 - v[2]) - v[1],
            v[0] * v[1] - 8.0 / 3.0 * v[2],
        ]
    };
    integrate(f, [1.0, 1.0, 20.0], dt, n, (50.0 / dt) as usize)
        .into_iter()
        .map(|v| v[0])
        .collect()
}

/// Rössler (a = b = 0.2, c = 5.7), x sampled every `dt`.
pub fn rossler_x(n: usize, dt: f64) -> Vec<f64> {
    let f = |v: [f64; 3]| [-v[1] - v[2], v[0] + 0.2 * v[1], 0.2 + v[2] * (v[0] - 5.7)];
    integrate(f, [1.0, 1.0, 0.0], dt, n, (100.0 / dt) as usize)
        .into_iter()
        .map(|v| v[0])
        .collect()
}

/// A sine of amplitude `a` and frequency `f` Hz sampled every `dt`.
pub fn sine(n: usize, dt: f64, f: f64, a: f64) -> Vec<f64> {
    (0..n)
        .map(|k| a * (2.0 * std::f64::consts::PI * f * k as f64 * dt).sin())
        .collect()
}

/// Deterministic Gaussian noise (Box–Muller on SplitMix64), unit variance.
pub fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut r = crate::dem::rng::SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            let (u1, u2) = (r.uniform().max(1e-300), r.uniform());
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        })
        .collect()
}

/// Two incommensurate sines (ratio the golden mean): a quasi-periodic signal on a torus.
pub fn quasi_periodic(n: usize, dt: f64, f1: f64) -> (Vec<f64>, f64) {
    let f2 = f1 * (1.0 + 5f64.sqrt()) / 2.0;
    let w = 2.0 * std::f64::consts::PI;
    (
        (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                (w * f1 * t).sin() + 0.6 * (w * f2 * t).sin()
            })
            .collect(),
        f2,
    )
}

/// Ueda's forced Duffing oscillator x'' + k x' + x³ = B cos t (forcing 1/2π Hz), by RK4 with
/// 200 steps per sample interval `dt`, from (x, v) = (1, 0) after 100 forcing periods of
/// transient. Returns (x, v). k = 0.05, B = 7.5 is Ueda's chaotic attractor (Ueda 1979;
/// λ ≈ 0.1 per time unit); at B = 0.5 the motion is a period-1 orbit.
pub fn duffing(n: usize, dt: f64, k: f64, b: f64) -> (Vec<f64>, Vec<f64>) {
    let f = |t: f64, x: f64, v: f64| (v, -k * v - x * x * x + b * t.cos());
    let h = dt / 200.0;
    let (mut t, mut x, mut v) = (0.0, 1.0, 0.0);
    let skip = (100.0 * 2.0 * std::f64::consts::PI / dt).round() as usize;
    let mut xs = Vec::with_capacity(n);
    let mut vs = Vec::with_capacity(n);
    for sample in 0..skip + n {
        if sample >= skip {
            xs.push(x);
            vs.push(v);
        }
        for _ in 0..200 {
            let (a1, b1) = f(t, x, v);
            let (a2, b2) = f(t + 0.5 * h, x + 0.5 * h * a1, v + 0.5 * h * b1);
            let (a3, b3) = f(t + 0.5 * h, x + 0.5 * h * a2, v + 0.5 * h * b2);
            let (a4, b4) = f(t + h, x + h * a3, v + h * b3);
            x += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            v += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
            // Time as step count × h would drift less, but t only enters cos t here.
            t += h;
        }
    }
    (xs, vs)
}

/// A flow for twin runs (issue 35): dy/dt = f(y), y = (y₀, y₁, y₂), of which the first
/// `observed` components are the collective variables (a forced system carries its time as
/// y₂, neither observed nor kicked).
#[derive(Clone, Copy, Debug)]
pub struct Flow {
    pub name: &'static str,
    pub f: fn(&[f64; 3]) -> [f64; 3],
    pub observed: usize,
    pub start: [f64; 3],
    /// The time between kicks of the noise and the unit the horizon is counted in: the
    /// forcing period, or about one turn of an autonomous attractor.
    pub period: f64,
}

fn lorenz_f(v: &[f64; 3]) -> [f64; 3] {
    [
        10.0 * (v[1] - v[0]),
        v[0] * (28.0 - v[2]) - v[1],
        v[0] * v[1] - 8.0 / 3.0 * v[2],
    ]
}

fn rossler_f(v: &[f64; 3]) -> [f64; 3] {
    [-v[1] - v[2], v[0] + 0.2 * v[1], 0.2 + v[2] * (v[0] - 5.7)]
}

fn ueda_f(v: &[f64; 3]) -> [f64; 3] {
    [v[1], -0.05 * v[1] - v[0].powi(3) + 7.5 * v[2].cos(), 1.0]
}

/// A forced, damped oscillator with a cubic spring, on its period-1 orbit: a forced limit
/// cycle (every direction contracts; no phase is free).
fn forced_cycle_f(v: &[f64; 3]) -> [f64; 3] {
    [
        v[1],
        -0.2 * v[1] - v[0] - 0.1 * v[0].powi(3) + 0.5 * v[2].cos(),
        1.0,
    ]
}

/// Van der Pol's oscillator (μ = 0.2) forced weakly at a frequency the golden mean away
/// from its own: outside every locking tongue, so the motion is a torus whose free phase is
/// neutral.
fn vdp_torus_f(v: &[f64; 3]) -> [f64; 3] {
    let w = (1.0 + 5f64.sqrt()) / 2.0;
    [
        v[1],
        0.2 * (1.0 - v[0] * v[0]) * v[1] - v[0] + 0.05 * (w * v[2]).cos(),
        1.0,
    ]
}

/// The known systems of the twin tests, with their expected growth law (tests).
pub const LORENZ: Flow = Flow {
    name: "Lorenz",
    f: lorenz_f,
    observed: 3,
    start: [1.0, 1.0, 20.0],
    period: 1.0,
};
pub const ROSSLER: Flow = Flow {
    name: "Rössler",
    f: rossler_f,
    observed: 3,
    start: [1.0, 1.0, 0.0],
    period: 6.0,
};
pub const UEDA: Flow = Flow {
    name: "Ueda",
    f: ueda_f,
    observed: 2,
    start: [1.0, 0.0, 0.0],
    period: 2.0 * std::f64::consts::PI,
};
pub const FORCED_CYCLE: Flow = Flow {
    name: "forced limit cycle",
    f: forced_cycle_f,
    observed: 2,
    start: [1.0, 0.0, 0.0],
    period: 2.0 * std::f64::consts::PI,
};
pub const VDP_TORUS: Flow = Flow {
    name: "van der Pol torus",
    f: vdp_torus_f,
    observed: 2,
    start: [2.0, 0.0, 0.0],
    period: 2.0 * std::f64::consts::PI,
};

/// How the twins of a [`Flow`] are run.
#[derive(Clone, Copy, Debug)]
pub struct KnownTwinPlan {
    /// Pairs, each started from the reference trajectory `spacing` periods after the last.
    pub pairs: usize,
    pub spacing: f64,
    /// Periods each pair is followed for.
    pub horizon: f64,
    /// Samples of the separation per period.
    pub per_period: usize,
    /// The second member's first component moved by this (normalised units).
    pub delta0: f64,
    /// Dynamical noise: each member of each pair, independently, gets a Gaussian kick of this
    /// fraction of each observed variable's spread once a period (the grains' microscopic
    /// randomness, felt by the collective motion about once a forcing period).
    pub noise: f64,
    /// How the two members' kicks come apart. 0: independent from the first kick. Above 0:
    /// each member reads its kicks from a chaotic micro state of its own (a logistic map,
    /// x ← 4x(1 − x), per observed variable), which the twins share at the start but for
    /// `delta0`, iterated often enough between kicks to separate by this many e-foldings a
    /// period (rounded to whole doublings). The twins' kicks are then alike at first and
    /// independent only after ≈ ln(1/delta0)/micro_rate periods: the grains' own chaos,
    /// which in the DEM takes one forcing period or more to make the twins' microscopic
    /// randomness independent (at 18.5 Hz two; reference/paper/README.md).
    pub micro_rate: f64,
    pub seed: u64,
}

/// The separations of [`KnownTwinPlan::pairs`] twin pairs of `flow`, each normalised per observed
/// variable by its spread along the reference trajectory and combined as an RMS; with the
/// sample interval (time units). Deterministic in `plan.seed`.
pub fn twin_separations(flow: &Flow, plan: &KnownTwinPlan) -> (Vec<Vec<f64>>, f64) {
    let dt = flow.period / plan.per_period as f64;
    let sub = 20;
    let h = dt / sub as f64;
    let rk4 = |y: &mut [f64; 3]| {
        let add = |a: &[f64; 3], b: &[f64; 3], s: f64| {
            [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
        };
        for _ in 0..sub {
            let k1 = (flow.f)(y);
            let k2 = (flow.f)(&add(y, &k1, h / 2.0));
            let k3 = (flow.f)(&add(y, &k2, h / 2.0));
            let k4 = (flow.f)(&add(y, &k3, h));
            for i in 0..3 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    };
    // Transient, then the reference trajectory: the spreads and the pairs' starts.
    let mut y = flow.start;
    for _ in 0..(200 * plan.per_period) {
        rk4(&mut y);
    }
    let starts_every = (plan.spacing * plan.per_period as f64).round().max(1.0) as usize;
    let mut starts = Vec::with_capacity(plan.pairs);
    let (mut s1, mut s2, mut count) = ([0.0; 3], [0.0; 3], 0.0);
    let total = starts_every * plan.pairs + (plan.horizon * plan.per_period as f64) as usize;
    for k in 0..total {
        if k % starts_every == 0 && starts.len() < plan.pairs {
            starts.push(y);
        }
        for i in 0..3 {
            s1[i] += y[i];
            s2[i] += y[i] * y[i];
        }
        count += 1.0;
        rk4(&mut y);
    }
    let sigma: Vec<f64> = (0..flow.observed)
        .map(|i| (s2[i] / count - (s1[i] / count).powi(2)).max(1e-300).sqrt())
        .collect();
    let steps = (plan.horizon * plan.per_period as f64).round() as usize;
    let mut rng = crate::dem::rng::SplitMix64::new(plan.seed);
    let mut gauss = move || {
        let (u1, u2) = (rng.uniform().max(1e-300), rng.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    };
    // The logistic map at 4 separates nearby states by a factor 2 an iteration (λ = ln 2);
    // its values have mean ½ and variance ⅛, so √8 (x − ½) kicks with unit variance.
    let doublings = (plan.micro_rate / std::f64::consts::LN_2).round().max(1.0) as usize;
    let logistic = |x: &mut f64| {
        for _ in 0..doublings {
            *x = 4.0 * *x * (1.0 - *x);
        }
        8f64.sqrt() * (*x - 0.5)
    };
    let curves = starts
        .iter()
        .map(|&y0| {
            let mut a = y0;
            let mut b = y0;
            b[0] += plan.delta0 * sigma[0];
            // Drawn only for a micro state, so that the independent kicks' draws stay as
            // they were.
            let mut micro_a = [0.5; 3];
            if plan.micro_rate > 0.0 {
                for x in micro_a.iter_mut() {
                    *x = 0.1 + 0.8 * (0.5 + 0.2 * gauss()).clamp(0.0, 1.0);
                }
            }
            let mut micro_b = micro_a.map(|x| x + plan.delta0);
            let mut d = Vec::with_capacity(steps);
            for k in 1..=steps {
                rk4(&mut a);
                rk4(&mut b);
                if plan.noise > 0.0 && k % plan.per_period == 0 {
                    for i in 0..flow.observed {
                        let (ka, kb) = if plan.micro_rate > 0.0 {
                            (logistic(&mut micro_a[i]), logistic(&mut micro_b[i]))
                        } else {
                            (gauss(), gauss())
                        };
                        a[i] += plan.noise * sigma[i] * ka;
                        b[i] += plan.noise * sigma[i] * kb;
                    }
                }
                let ss: f64 = (0..flow.observed)
                    .map(|i| ((a[i] - b[i]) / sigma[i]).powi(2))
                    .sum();
                d.push((ss / flow.observed as f64).sqrt());
            }
            d
        })
        .collect();
    (curves, dt)
}
