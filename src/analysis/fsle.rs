//! The finite-size Lyapunov exponent λ(δ) of an ensemble of twin runs (issue 35; Aurell,
//! Boffetta, Crisanti, Paladin & Vulpiani, J. Phys. A 30, 1 (1997), "Predictability in the
//! large"), and the growth law it shows at the scales above the noise.
//!
//! Input: for each pair of twins, the separation d(t) of its two members on one time grid
//! (t_k = k·dt from the pair's start), in units in which the attractor's spread is 1 (the
//! caller normalises each collective variable by its standard deviation along the run, and d
//! is the RMS of the normalised differences; two independent points of the attractor are then
//! ≈ √2 apart). Thresholds δ_n = δ_first·rⁿ; τ_r(δ_n) is the time a pair takes from its first
//! crossing of δ_n to its first crossing of δ_{n+1} (crossings interpolated in ln d between
//! samples), and λ(δ_n) = ln r / ⟨τ_r(δ_n)⟩ over the pairs that cross both within the horizon.
//!
//! The growth law ([`growth_law`]), read only between the noise floor and the saturation. The
//! floor is where the microscopic noise alone holds the twins apart: each pair's largest
//! separation over its microscopic growth ([`pair_floors`]: its first period and any
//! following period over which it grew by more than [`MICRO_GROWTH`] e-foldings), the noise
//! floor their median; λ(δ) is then read over the pairs past their own floor at each δ
//! ([`fsle_above_floors`]), since the pairs' floors spread over up to two decades.
//! - **saturating**: the pairs stay below [`SATURATED_BELOW`] of the attractor's scale √2
//!   at the end of the horizon and have stopped separating ([`still_growing`]: no significant
//!   majority of pairs further apart in the horizon's last quarter than in its second): a
//!   regular orbit, its deviations held at the noise level — or a growth bounded below the
//!   attractor's scale, which `analysis::verdict` weighs against the record;
//! - otherwise λ(δ) over the range is fitted by λ(δ) = λ_c + D/δ² (exponential growth plus the
//!   noise's diffusion), each coefficient significant when it exceeds [`SIGNIFICANT`] standard
//!   errors: **exponential** when λ_c > 0 is (chaos, λ_c the collective exponent);
//!   **diffusive** when λ_c is not and D is (the phase of a torus or a free oscillation
//!   wandering under the noise, with no exponential growth);
//! - **undecided**: fewer than [`MIN_THRESHOLDS`] thresholds between the floor and the range's
//!   top, or neither coefficient significant.
//!
//! Failure modes, measured on the known systems (`tests/twins_known_systems.rs`):
//! - a chaotic system whose exponent is small against the noise's diffusion over the same
//!   scales reads diffusive or undecided: the noise, not the chaos, then moves the pairs apart;
//! - the thresholds near saturation bend λ(δ) down whatever the dynamics (the attractor is
//!   bounded); the range stops at [`TOP_OF_RANGE`] of the pairs' final separation for that
//!   reason, and a system that saturates barely above the floor leaves no range (undecided);
//! - a separation that oscillates within a period (two points of a torus or a cycle with a
//!   small phase difference, compressed and stretched along the orbit) crosses thresholds on
//!   its excursions: first crossings then read fast growth near the excursions' size, λ(δ)
//!   falls at a slope between the plateau's and diffusion's, and the fit can find λ_c > 0
//!   (the DEM at 8 Hz: 15 of 16 pairs crossed 0.1 of the spread while their median ended at
//!   0.008; `analysis::verdict` names the conflict with a regular section);
//! - a microscopic growth that outlasts the first period (the DEM at 18.5 Hz: 11 of 16 pairs
//!   grew by more than 4 e-foldings from their first period to their second, their floors
//!   1e-3 to 0.25 of the spread) is caught by [`pair_floors`] when it exceeds [`MICRO_GROWTH`]
//!   e-foldings a period. The floor of the first period alone, the rule before, read the
//!   grains' rate as the collective one (λ_c = 204 1/s at 18.5 Hz, where λ(δ) is 15–40 1/s
//!   above 0.02; on the known systems a torus read exponential and Lorenz 20–30× its
//!   exponent). A microscopic growth slower than that, or a collective one faster (more
//!   than 4 e-foldings a period), is not told apart: the known torus with micro states
//!   separating at 3 e-foldings a period still reads exponential (tests/twins_known_systems.rs);
//!   the DEM's collective rates are at most 2.2 e-foldings a period (18 Hz);
//! - pairs that do not reach a threshold within the horizon are left out of its mean, which
//!   biases λ up at the largest δ: the count of pairs per threshold is reported, and a threshold
//!   reached by fewer than half of the pairs is not used.

use super::AnalysisError;

/// The pairs' final separation below this fraction of the attractor's scale: saturating.
pub const SATURATED_BELOW: f64 = 0.15;
/// The one-sided level of the sign test of [`still_growing`]: the chance that an ensemble
/// which has stopped separating is read as still separating.
pub const GROWTH_LEVEL: f64 = 0.05;
/// The range's top, as a fraction of the pairs' final separation (median over pairs), or of
/// the attractor's scale √2 when the pairs are still separating at the end.
pub const TOP_OF_RANGE: f64 = 0.5;
/// The range's bottom, as a multiple of the noise floor.
pub const ABOVE_FLOOR: f64 = 2.0;
/// Standard errors a fitted coefficient must exceed to count as non-zero.
pub const SIGNIFICANT: f64 = 2.0;
/// A period over which a pair's largest separation grows by more than this many e-foldings
/// is still the microscopic growth ([`pair_floors`]). The collective motion grows by at most
/// 2.2 a forcing period in the DEM (18 Hz, λ ≈ 40 1/s) and by 0.9, 0.6 and 0.4 a period in
/// Lorenz, Ueda and Rössler; the grains' growth from the first period to the second at
/// 18.5 Hz was 2.2 to 28 e-foldings by pair, above 4 in 11 of 16: the pairs below stay at
/// their first period's floor, and the median takes the floor from the majority.
pub const MICRO_GROWTH: f64 = 4.0;
/// Thresholds needed in the range to read a slope.
pub const MIN_THRESHOLDS: usize = 4;

/// λ(δ) of an ensemble.
#[derive(Clone, Debug, PartialEq)]
pub struct Fsle {
    /// Sample interval of the separations (time unit of λ).
    pub dt: f64,
    /// Ratio between consecutive thresholds.
    pub r: f64,
    /// The thresholds δ_n (normalised units).
    pub delta: Vec<f64>,
    /// λ(δ_n), 1/time unit of `dt` (NaN where fewer than 2 pairs crossed δ_n and δ_{n+1}).
    pub lambda: Vec<f64>,
    /// Standard error of λ(δ_n) from the spread of τ over the pairs (delta method).
    pub stderr: Vec<f64>,
    /// Pairs that crossed δ_n and then δ_{n+1} within the horizon.
    pub pairs: Vec<usize>,
    /// Pairs in the ensemble.
    pub ensemble: usize,
}

/// The time at which `d` first reaches `level`, interpolated in ln d between the two samples
/// around the crossing; `None` if it never does.
fn first_crossing(d: &[f64], dt: f64, level: f64) -> Option<f64> {
    let k = d.iter().position(|&v| v >= level)?;
    if k == 0 {
        return Some(0.0);
    }
    let (a, b) = (d[k - 1].max(f64::MIN_POSITIVE), d[k]);
    let frac = if b > a {
        ((level.ln() - a.ln()) / (b.ln() - a.ln())).clamp(0.0, 1.0)
    } else {
        1.0
    };
    Some((k as f64 - 1.0 + frac) * dt)
}

/// λ(δ) of the ensemble `separations` (one curve a pair, sampled every `dt`), at thresholds
/// `delta_first`·rⁿ up to `delta_last`, every pair counted at every threshold it crosses.
pub fn fsle(
    separations: &[Vec<f64>],
    dt: f64,
    delta_first: f64,
    delta_last: f64,
    r: f64,
) -> Result<Fsle, AnalysisError> {
    fsle_above_floors(separations, &[], dt, delta_first, delta_last, r)
}

/// As [`fsle`], each pair counted only at the thresholds above its own floor (`floors[p]`,
/// [`pair_floors`]; an empty slice counts every pair everywhere): its crossings below are its
/// microscopic growth, which is not the collective motion's, however fast.
pub fn fsle_above_floors(
    separations: &[Vec<f64>],
    floors: &[f64],
    dt: f64,
    delta_first: f64,
    delta_last: f64,
    r: f64,
) -> Result<Fsle, AnalysisError> {
    if !floors.is_empty() && floors.len() != separations.len() {
        return Err(AnalysisError::Input(format!(
            "fsle: {} floors for {} pairs",
            floors.len(),
            separations.len()
        )));
    }
    if separations.len() < 2 {
        return Err(AnalysisError::TooShort {
            needed: 2,
            got: separations.len(),
            what: "pairs of twins".into(),
        });
    }
    if !(dt > 0.0 && r > 1.0 && delta_first > 0.0 && delta_last > delta_first) {
        return Err(AnalysisError::Input(format!(
            "fsle: needs dt > 0, r > 1 and 0 < delta_first < delta_last (got dt = {dt}, r = \
             {r}, {delta_first}..{delta_last})"
        )));
    }
    if let Some(v) = separations
        .iter()
        .flatten()
        .find(|v| !v.is_finite() || **v < 0.0)
    {
        return Err(AnalysisError::Input(format!(
            "fsle: a separation is {v}; separations are finite and non-negative"
        )));
    }
    let n = ((delta_last / delta_first).ln() / r.ln()).floor() as usize;
    let delta: Vec<f64> = (0..=n).map(|k| delta_first * r.powi(k as i32)).collect();
    let (mut lambda, mut stderr, mut pairs) = (vec![], vec![], vec![]);
    for &level in &delta {
        let taus: Vec<f64> = separations
            .iter()
            .enumerate()
            .filter(|&(p, _)| floors.get(p).is_none_or(|&floor| level > floor))
            .filter_map(|(_, d)| {
                let t0 = first_crossing(d, dt, level)?;
                let t1 = first_crossing(d, dt, level * r)?;
                Some((t1 - t0).max(0.0))
            })
            .collect();
        let m = taus.len();
        pairs.push(m);
        if m < 2 {
            lambda.push(f64::NAN);
            stderr.push(f64::NAN);
            continue;
        }
        let mean = taus.iter().sum::<f64>() / m as f64;
        let var = taus.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / (m - 1) as f64;
        let l = r.ln() / mean;
        lambda.push(l);
        stderr.push(l * (var / m as f64).sqrt() / mean);
    }
    Ok(Fsle {
        dt,
        r,
        delta,
        lambda,
        stderr,
        pairs,
        ensemble: separations.len(),
    })
}

/// Each pair's floor: its largest separation over its microscopic growth, which spans its
/// first period (`per_period` samples; for the DEM, a forcing period) and every following
/// period whose largest separation exceeds the one before by more than [`MICRO_GROWTH`]
/// e-foldings. The grains make the twins' microscopic randomness independent within one
/// forcing period at most frequencies, and then a pair's floor is its first period's largest
/// separation; at 18.5 Hz most pairs took two (module doc).
pub fn pair_floors(separations: &[Vec<f64>], per_period: usize) -> Vec<f64> {
    let growth = MICRO_GROWTH.exp();
    separations
        .iter()
        .map(|d| {
            let mut maxima = d
                .chunks(per_period.max(1))
                .map(|p| p.iter().cloned().fold(0.0, f64::max));
            let mut floor = maxima.next().unwrap_or(0.0);
            for m in maxima {
                if m > growth * floor {
                    floor = m;
                } else {
                    break;
                }
            }
            floor
        })
        .collect()
}

/// The noise floor of an ensemble: the median of its [`pair_floors`] (the scale the
/// microscopic noise alone sets before any collective growth).
pub fn noise_floor(separations: &[Vec<f64>], per_period: usize) -> f64 {
    median(pair_floors(separations, per_period))
}

/// The pairs' final separation: the median over pairs of their mean over the last quarter of
/// the horizon.
pub fn final_separation(separations: &[Vec<f64>]) -> f64 {
    median(
        separations
            .iter()
            .map(|d| {
                let tail = &d[d.len() - (d.len() / 4).max(1)..];
                tail.iter().sum::<f64>() / tail.len() as f64
            })
            .collect(),
    )
}

/// The pairs further apart over the last quarter of the horizon than over its second (each
/// pair's mean separation over the two), and the pairs with four samples or more.
pub fn growing_pairs(separations: &[Vec<f64>]) -> (usize, usize) {
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let long: Vec<&Vec<f64>> = separations.iter().filter(|d| d.len() >= 4).collect();
    let up = long
        .iter()
        .filter(|d| {
            let q = d.len() / 4;
            mean(&d[3 * q..]) > mean(&d[q..2 * q])
        })
        .count();
    (up, long.len())
}

/// Whether the pairs were still separating at the end: a sign test over the pairs of
/// [`growing_pairs`], significant at [`GROWTH_LEVEL`] (a pair of a saturated ensemble is as
/// likely further apart late as mid-horizon; a random walk, d ∝ √t, is later further apart
/// in most pairs). A threshold on the median of the late-to-mid ratio, the rule before,
/// flipped on the ensemble's noise: the DEM at 13 Hz read 1.29 with δ₀ = 1e-9 m and 0.99
/// with 1e-7 m, the two ensembles levelling at the same 0.16 (reference/paper/README.md).
pub fn still_growing(separations: &[Vec<f64>]) -> bool {
    let (up, n) = growing_pairs(separations);
    n > 0 && binomial_upper_tail(up, n) < GROWTH_LEVEL
}

/// P(X ≥ k) for X ~ Binomial(n, ½).
fn binomial_upper_tail(k: usize, n: usize) -> f64 {
    // ln C(n, i) by sums of logarithms: exact enough for the ensembles' n ≤ a few thousand.
    let ln_fact = |m: usize| (1..=m).map(|v| (v as f64).ln()).sum::<f64>();
    let ln_half_n = n as f64 * 0.5f64.ln();
    (k..=n)
        .map(|i| (ln_fact(n) - ln_fact(i) - ln_fact(n - i) + ln_half_n).exp())
        .sum::<f64>()
        .min(1.0)
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// How the twins separate at macroscopic scales.
#[derive(Clone, Debug, PartialEq)]
pub enum GrowthLaw {
    /// Held below the attractor's scale, no longer separating: a regular orbit with noise, or a
    /// growth bounded below the attractor's scale (`analysis::verdict`). `level` is the final
    /// separation (normalised).
    Saturating { level: f64 },
    /// A plateau of λ(δ): chaos; `lambda` ± `stderr` is the plateau (1/time unit).
    Exponential {
        lambda: f64,
        stderr: f64,
        slope: f64,
    },
    /// λ(δ) ∝ δ^slope with slope near −2: phase diffusion.
    Diffusive { slope: f64 },
    /// The evidence does not decide; the reason names the conflict.
    Undecided { reason: String },
}

impl GrowthLaw {
    /// A short name for tables: saturating, exponential, diffusive, undecided.
    pub fn name(&self) -> &'static str {
        match self {
            GrowthLaw::Saturating { .. } => "saturating",
            GrowthLaw::Exponential { .. } => "exponential",
            GrowthLaw::Diffusive { .. } => "diffusive",
            GrowthLaw::Undecided { .. } => "undecided",
        }
    }
}

/// What the growth law was read from.
#[derive(Clone, Debug, PartialEq)]
pub struct Reading {
    pub law: GrowthLaw,
    pub noise_floor: f64,
    pub final_separation: f64,
    /// The scales used, [low, high] (normalised); empty when saturating.
    pub range: (f64, f64),
    /// Indices into the [`Fsle`]'s thresholds that the fit was made over.
    pub used: Vec<usize>,
    /// The fit λ(δ) = λ_c + D/δ² over them (None when saturating or too few thresholds).
    pub fit: Option<Fit>,
    /// λ(δ) over the pairs past their own microscopic growth ([`fsle_above_floors`]): what
    /// the range and the fit read.
    pub above_floors: Fsle,
}

/// λ(δ) = λ_c + D/δ² fitted over the range: the exponent of the collective motion and the
/// noise's diffusion, with their standard errors, and the log-log slope for reference
/// (0 for a plateau, −2 for pure diffusion).
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    pub lambda_c: f64,
    pub lambda_c_stderr: f64,
    pub diffusion: f64,
    pub diffusion_stderr: f64,
    pub slope: f64,
}

/// The growth law of `f` (made from `separations`) between the noise floor (the end of the
/// microscopic growth, `per_period` samples a period) and saturation; see the module's doc
/// for the rule and its limits.
pub fn growth_law(f: &Fsle, separations: &[Vec<f64>], per_period: usize) -> Reading {
    let floors = pair_floors(separations, per_period);
    let floor = median(floors.clone());
    let last = final_separation(separations);
    let scale = std::f64::consts::SQRT_2;
    // λ(δ) over the pairs past their own microscopic growth at each δ: the pairs' floors
    // spread over two decades (18.5 Hz: 1e-3 to 0.25), so a cut at the median floor alone
    // would leave half of the pairs' microscopic crossings in the range.
    let above = f
        .delta
        .last()
        .ok_or_else(|| "no thresholds".to_string())
        .and_then(|&last_delta| {
            // Half a step past the last threshold, so that rounding in the count of steps
            // cannot lose it: the same thresholds as `f`'s.
            let past_last = last_delta * f.r.sqrt();
            fsle_above_floors(separations, &floors, f.dt, f.delta[0], past_last, f.r)
                .map_err(|e| e.to_string())
        });
    let above = match above {
        Ok(a) => a,
        Err(e) => {
            return Reading {
                law: GrowthLaw::Undecided {
                    reason: format!("λ(δ) above the pairs' floors: {e}"),
                },
                noise_floor: floor,
                final_separation: last,
                range: (f64::NAN, f64::NAN),
                used: vec![],
                fit: None,
                above_floors: f.clone(),
            }
        }
    };
    let mut reading = Reading {
        law: GrowthLaw::Saturating { level: last },
        noise_floor: floor,
        final_separation: last,
        range: (ABOVE_FLOOR * floor, TOP_OF_RANGE * last),
        used: vec![],
        fit: None,
        above_floors: above,
    };
    // Disjoint from the fields set below.
    let f = &reading.above_floors;
    let growing = still_growing(separations);
    if last < SATURATED_BELOW * scale && !growing {
        reading.range = (f64::NAN, f64::NAN);
        return reading;
    }
    if growing {
        // Not saturated within the horizon: the final separation is no bound on the scales
        // below saturation, which lie below the attractor's; the thresholds that fewer than
        // half of the pairs reach are left out below.
        reading.range.1 = TOP_OF_RANGE * scale;
    }
    let (lo, hi) = reading.range;
    let used: Vec<usize> = (0..f.delta.len())
        .filter(|&k| {
            f.delta[k] >= lo
                && f.delta[k] * f.r <= hi
                && f.lambda[k].is_finite()
                && f.lambda[k] > 0.0
                && 2 * f.pairs[k] >= f.ensemble
        })
        .collect();
    reading.used = used.clone();
    if used.len() < MIN_THRESHOLDS {
        reading.law = GrowthLaw::Undecided {
            reason: format!(
                "{} thresholds between 2× the noise floor ({floor:.3}) and {TOP_OF_RANGE} of \
                 the final separation ({last:.3}); {MIN_THRESHOLDS} needed",
                used.len()
            ),
        };
        return reading;
    }
    // λ(δ) = λ_c + D/δ²: the exponential growth at rate λ_c plus the noise's kicks, which
    // add a fixed amount to d² per unit time (dd²/dt = 2λ_c d² + 2D) and so a rate D/δ² at
    // scale δ. Fitted by least squares over the range, unweighted (weights from each point's
    // error, which is proportional to λ, would favour the small λ at the top of the range).
    let m = used.len() as f64;
    let xs: Vec<f64> = used.iter().map(|&k| f.delta[k].powi(-2)).collect();
    let ys: Vec<f64> = used.iter().map(|&k| f.lambda[k]).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / m, ys.iter().sum::<f64>() / m);
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    let b = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / sxx;
    let a = my - b * mx;
    let rss: f64 = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (y - a - b * x).powi(2))
        .sum();
    // The residual scatter, and no less than the thresholds' own errors (a fit through
    // few points can pass closer than the data deserve).
    let own = used.iter().map(|&k| f.stderr[k].powi(2)).sum::<f64>() / m;
    let s2 = (rss / (m - 2.0)).max(own);
    let se_a = (s2 * (1.0 / m + mx * mx / sxx)).sqrt();
    let se_b = (s2 / sxx).sqrt();
    let slope = {
        let lx: Vec<f64> = used.iter().map(|&k| f.delta[k].ln()).collect();
        let ly: Vec<f64> = used.iter().map(|&k| f.lambda[k].ln()).collect();
        let (mlx, mly) = (lx.iter().sum::<f64>() / m, ly.iter().sum::<f64>() / m);
        lx.iter()
            .zip(&ly)
            .map(|(x, y)| (x - mlx) * (y - mly))
            .sum::<f64>()
            / lx.iter().map(|x| (x - mlx).powi(2)).sum::<f64>()
    };
    reading.fit = Some(Fit {
        lambda_c: a,
        lambda_c_stderr: se_a,
        diffusion: b,
        diffusion_stderr: se_b,
        slope,
    });
    reading.law = if a > SIGNIFICANT * se_a {
        GrowthLaw::Exponential {
            lambda: a,
            stderr: se_a,
            slope,
        }
    } else if a.abs() <= SIGNIFICANT * se_a && b > SIGNIFICANT * se_b {
        GrowthLaw::Diffusive { slope }
    } else {
        GrowthLaw::Undecided {
            reason: format!(
                "λ(δ) = λ_c + D/δ² with λ_c = {a:.3e} ± {se_a:.1e} and D = {b:.3e} ± \
                 {se_b:.1e}: neither a positive exponent nor diffusion alone"
            ),
        }
    };
    reading
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sign test's tail against values computed by hand: P(X ≥ 12 | 16) = 2517/65536,
    /// P(X ≥ 11 | 16) = 6885/65536, P(X ≥ 0) = 1; so 12 of 16 pairs growing is significant at
    /// 5 % and 11 is not.
    #[test]
    fn the_sign_test_has_the_binomial_tail() {
        assert!((binomial_upper_tail(12, 16) - 2517.0 / 65536.0).abs() < 1e-12);
        assert!((binomial_upper_tail(11, 16) - 6885.0 / 65536.0).abs() < 1e-12);
        assert_eq!(binomial_upper_tail(0, 16), 1.0);
        assert!((binomial_upper_tail(16, 16) - 0.5f64.powi(16)).abs() < 1e-18);
        let curve = |late: f64| vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0, late, late];
        let ensemble = |up: usize| -> Vec<Vec<f64>> {
            (0..16)
                .map(|k| curve(if k < up { 2.0 } else { 0.5 }))
                .collect()
        };
        assert_eq!(growing_pairs(&ensemble(12)), (12, 16));
        assert!(still_growing(&ensemble(12)));
        assert!(!still_growing(&ensemble(11)));
        // Too short a curve to have quarters is not counted.
        assert_eq!(growing_pairs(&[vec![1.0, 2.0, 3.0]]), (0, 0));
        assert!(!still_growing(&[vec![1.0, 2.0, 3.0]]));
    }

    /// A pair's floor extends over the periods it grows through by more than MICRO_GROWTH
    /// e-foldings and stops at the first it does not; a pair is counted only at the
    /// thresholds above its floor.
    #[test]
    fn the_floor_follows_the_microscopic_growth() {
        let fast = vec![1e-9, 1e-8, 1e-4, 1e-3, 2e-3, 1e-3, 1.0, 1.0];
        let slow = vec![1e-3, 2e-3, 3e-3, 5e-3, 1e-2, 2e-2, 4e-2, 8e-2];
        assert_eq!(
            pair_floors(&[fast.clone(), slow.clone()], 2),
            vec![1e-3, 2e-3]
        );
        assert_eq!(noise_floor(&[fast.clone(), slow.clone()], 2), 1.5e-3);
        let curves = [fast, slow.clone(), slow];
        let all = fsle(&curves, 1.0, 1e-9, 0.5, 2.0).unwrap();
        let above = fsle_above_floors(&curves, &[1e-3, 2e-3, 2e-3], 1.0, 1e-9, 0.5, 2.0).unwrap();
        assert_eq!(all.delta, above.delta);
        for k in 0..all.delta.len() {
            let expected = (all.delta[k] > 1e-3) as usize + 2 * (all.delta[k] > 2e-3) as usize;
            let crossing = all.pairs[k];
            assert!(
                above.pairs[k] == expected.min(crossing),
                "δ = {}",
                all.delta[k]
            );
        }
        assert!(fsle_above_floors(&curves, &[0.0], 1.0, 1e-9, 0.5, 2.0).is_err());
    }

    /// Pure exponential growth at rate 0.5 from 1e-6: λ(δ) = 0.5 at every threshold.
    #[test]
    fn an_exponential_curve_gives_its_rate_at_every_scale() {
        let dt = 0.01;
        let curves: Vec<Vec<f64>> = (0..4)
            .map(|p| {
                (0..4000)
                    .map(|k| {
                        (1e-6 * (0.5 * k as f64 * dt).exp() * (1.0 + 0.01 * p as f64)).min(1.0)
                    })
                    .collect()
            })
            .collect();
        let f = fsle(&curves, dt, 1e-5, 0.5, 2f64.sqrt()).unwrap();
        for (l, d) in f.lambda.iter().zip(&f.delta) {
            assert!((l - 0.5).abs() < 1e-3, "λ({d}) = {l}");
        }
    }
}
