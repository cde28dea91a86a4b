//! The speed–accuracy chart (issue 7): every observable against its best reference, for every
//! integrator variant, over a ladder of time steps from the paper's δt up until the variant
//! fails; cost measured on one core. Writes chart.csv (one row per point), costs.csv,
//! instability.csv, chart.md (the tables and what they show) and chart.svg/png.
//!
//! References: collisions against the independent ODE solution (`accuracy::ode`); the settled
//! floor force against the weight; the undriven, frictionless, undamped box against exact
//! conservation; everything else against the finest δt of pdamp's default variant, with the
//! chaotic spread measured by perturbing one grain of the initial state by 1 nm.

use crate::accuracy::{
    ladder, meets_sweep_accuracy, ode, order, Status, Variant, ENERGY_GROWTH_LIMIT, PAPER_DT_S,
};
use crate::dem::collide::{collide, Pair};
use crate::dem::prepare::{self, lumped_start};
use crate::dem::rng::SplitMix64;
use crate::dem::stability;
use crate::dem::{State, Vec3};
use crate::io::plot::{save_panels, Figure};
use crate::scene::{Motion, Scene};
use crate::study::error::Error;
use crate::study::sweep::{self, Outcome, Plan, SettledBed};
use serde::{Deserialize, Deserializer, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// What the chart covers: `quick` is the CI version (small bed, factor-2 ladder, short runs).
#[derive(Clone, Debug)]
pub struct ChartOptions {
    pub quick: bool,
    pub out_dir: PathBuf,
    /// Where the driven runs keep their directories (reused by a rerun).
    pub work_dir: PathBuf,
    pub cache_dir: PathBuf,
    pub jobs: usize,
    pub show_progress: bool,
    /// The variants to chart ([`Variant::of_engines`]; all by default).
    pub variants: Vec<Variant>,
}

/// The sizes of one chart.
struct Plan7 {
    grains: usize,
    factor: f64,
    rungs: usize,
    probe_s: f64,
    drift_grains: usize,
    drift_s: f64,
    driven_hz: Vec<f64>,
    driven_s: f64,
    driven_transient_s: f64,
    /// Rungs of the driven runs (from the first), per variant, before failure.
    driven_rungs: usize,
    /// Time steps of the settled bed (its finest is the reference): settling the paper's bed
    /// at the paper's δt takes minutes, and the packing is chaotic anyway (see the spread).
    settle_dts: Vec<f64>,
    spread_runs: usize,
    regime_hz: Vec<f64>,
    regime_s: f64,
    regime_transient_s: f64,
    regime_dts: Vec<f64>,
}

impl Plan7 {
    fn new(quick: bool) -> Plan7 {
        if quick {
            Plan7 {
                grains: 60,
                factor: 2.0,
                rungs: 9,
                probe_s: 2e-3,
                drift_grains: 40,
                drift_s: 0.01,
                driven_hz: vec![14.5],
                driven_s: 0.1,
                driven_transient_s: 0.04,
                driven_rungs: 9,
                settle_dts: ladder(PAPER_DT_S, 2.0, 5),
                spread_runs: 2,
                regime_hz: vec![],
                regime_s: 0.0,
                regime_transient_s: 0.0,
                regime_dts: vec![],
            }
        } else {
            Plan7 {
                grains: 250,
                factor: std::f64::consts::SQRT_2,
                rungs: 17,
                probe_s: 0.02,
                drift_grains: 250,
                drift_s: 0.05,
                driven_hz: vec![14.5, 21.0],
                driven_s: 0.6,
                driven_transient_s: 0.2,
                driven_rungs: 17,
                settle_dts: ladder(2.0 * PAPER_DT_S, 2.0, 6),
                spread_runs: 3,
                regime_hz: vec![5.5, 13.0, 14.5],
                regime_s: 1.5,
                regime_transient_s: 0.5,
                // The paper's δt, the sweep's default and twice that: a resting bed at 5.5 Hz
                // runs at ~1e7 particle-steps/s, so each regime run at the paper's δt is minutes.
                regime_dts: vec![
                    PAPER_DT_S,
                    2.0 * PAPER_DT_S,
                    4.0 * PAPER_DT_S,
                    8.0 * PAPER_DT_S,
                ],
            }
        }
    }
}

/// One point of the chart.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Point {
    pub group: String,
    pub observable: String,
    pub variant: Variant,
    pub dt_s: f64,
    #[serde(deserialize_with = "nan_from_null")]
    pub value: f64,
    #[serde(deserialize_with = "nan_from_null")]
    pub reference: f64,
    /// |value − reference|, relative where the observable says so.
    #[serde(deserialize_with = "nan_from_null")]
    pub error: f64,
    /// Measured chaotic spread of the reference (same units as `error`), where there is one.
    pub spread: Option<f64>,
    pub status: Status,
    /// A label the observable carries (the regime verdict).
    pub note: String,
}

/// Measured cost of one variant at one δt on the shaken bed, one core.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Cost {
    pub variant: Variant,
    pub physics: String,
    pub dt_s: f64,
    pub wall_s_per_sim_s: f64,
    pub particle_steps_per_s: f64,
}

/// Where a variant failed, beside the bound of SPEC §3.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Instability {
    pub variant: Variant,
    pub last_stable_dt_s: Option<f64>,
    pub failed_at_dt_s: Option<f64>,
    pub how: String,
    pub bound_dt_s: f64,
    pub allowed_dt_s: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Chart {
    pub quick: bool,
    pub grains: usize,
    pub points: Vec<Point>,
    pub costs: Vec<Cost>,
    pub instability: Vec<Instability>,
    /// Measured order per (observable, variant) where three or more points lie above the
    /// floor (round-off or spread).
    pub orders: Vec<(String, Variant, f64)>,
    /// Per variant, the largest δt that meets the sweep's accuracy at every smaller rung too.
    pub choices: Vec<DtChoice>,
    pub wall_s: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DtChoice {
    pub variant: Variant,
    pub dt_s: f64,
    pub wall_s_per_sim_s: f64,
    /// Cost of the default variant at the paper's δt over this one's.
    pub speedup_vs_paper: f64,
}

impl Chart {
    /// Cost of `variant` at `dt` with all of the scene's physics on. The δt match is relative
    /// (1e-9): the settling ladder 1.75e-7·2ᵏ and the √2 ladder reach the same δt by
    /// different roundings.
    pub fn cost(&self, variant: Variant, dt: f64) -> Option<&Cost> {
        self.costs.iter().find(|c| {
            c.variant == variant && (c.dt_s - dt).abs() <= 1e-9 * dt && c.physics == "all"
        })
    }

    pub fn instability(&self, variant: Variant) -> &Instability {
        self.instability
            .iter()
            .find(|i| i.variant == variant)
            .expect("every variant has a row")
    }
}

const SPEEDS: [f64; 3] = [0.1, 1.0, 3.0];

/// JSON has no NaN: serde_json writes it as null, and a failed point's value is NaN.
fn nan_from_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A chart written by [`write()`] (its chart.json), to draw and tabulate again.
pub fn read(dir: &Path) -> Result<Chart, Error> {
    let path = dir.join("chart.json");
    let text = std::fs::read_to_string(&path).map_err(Error::io("", &path))?;
    serde_json::from_str(&text)
        .map_err(|e| Error::malformed(&path, format!("not a pdamp chart ({e})")))
}

/// Build the chart for `scene` (the paper scene, normally).
pub fn chart(scene: &Scene, o: &ChartOptions, interrupt: &AtomicBool) -> Result<Chart, Error> {
    let started = Instant::now();
    let plan = Plan7::new(o.quick);
    let mut base = scene.clone();
    base.particles.count = plan.grains;
    let dts = ladder(PAPER_DT_S, plan.factor, plan.rungs);
    let report = stability::report(&base);
    say(o, &format!(
        "pdamp chart{}: {} grains, δt from {PAPER_DT_S:e} s ×{:.3} per rung; bound {:.3e} s, allowed {:.3e} s",
        if o.quick { " --quick" } else { "" },
        plan.grains,
        plan.factor,
        report.bound_dt_s,
        report.allowed_dt_s
    ));
    let (bed_state, bed_report, _) = crate::study::bed::settled(&base, &o.cache_dir, |_, _| {
        !interrupt.load(Ordering::SeqCst)
    })?;
    let bed = SettledBed {
        state: bed_state,
        report: bed_report,
        from_cache: true,
    };
    let mut failure = Failures::new();

    let costs = costs(o, &plan, &base, &bed.state, &dts, interrupt, &mut failure)?;

    let mut points = Vec::new();
    collision_points(o, scene, &dts, interrupt, &mut failure, &mut points)?;
    drift_points(o, scene, &plan, &dts, interrupt, &mut failure, &mut points)?;

    let mut tasks = long_tasks(o, &plan, &dts);
    // Cheapest first within a kind is not needed; the most expensive first keeps both cores
    // busy to the end.
    tasks.sort_by(|a, b| b.cost().total_cmp(&a.cost()));
    say(
        o,
        &format!(
            "{} runs (settling, driven, regime), {} at a time …",
            tasks.len(),
            o.jobs
        ),
    );
    let results = run_tasks(&tasks, &base, &bed, &plan, o, interrupt)?;

    settled_points(&results, &plan, &base, &mut failure, &mut points);
    driven_points(&results, &plan, &mut failure, &mut points);
    regime_points(&results, &plan, &mut points);

    let instability = instabilities(o, &dts, &failure, &report);
    let orders = orders_of(&points);
    let mut c = Chart {
        quick: o.quick,
        grains: plan.grains,
        points,
        costs,
        instability,
        orders,
        choices: vec![],
        wall_s: 0.0,
    };
    c.choices = choices(&c, &dts);
    c.wall_s = started.elapsed().as_secs_f64();
    Ok(c)
}

/// Per variant, the smallest δt it failed at and how.
type Failures = BTreeMap<Variant, (f64, String)>;

/// The cost of every variant on the ladder, and what the physics switches save, on the
/// shaken bed; one core, nothing else of ours running.
fn costs(
    o: &ChartOptions,
    plan: &Plan7,
    base: &Scene,
    bed: &State,
    dts: &[f64],
    interrupt: &AtomicBool,
    failure: &mut Failures,
) -> Result<Vec<Cost>, Error> {
    say(o, "cost on the shaken bed (one core) …");
    let mut costs = Vec::new();
    for v in o.variants.iter().copied() {
        for &dt in dts {
            check(interrupt)?;
            match probe(&v.apply(base), bed, dt, plan.probe_s) {
                Ok((wall, ps)) => costs.push(Cost {
                    variant: v,
                    physics: "all".into(),
                    dt_s: dt,
                    wall_s_per_sim_s: wall,
                    particle_steps_per_s: ps,
                }),
                Err(e) => {
                    note_failure(v, dt, &format!("shaken bed: {e}"), failure);
                    break;
                }
            }
        }
    }
    // What the physics switches save (SPEC: the engine does not pay for what is off).
    for (name, friction, rotation) in [("no rotation", true, false), ("no friction", false, false)]
    {
        let mut s = Variant::VerletPredicted.apply(base);
        s.physics.friction = friction;
        s.physics.rotation = rotation;
        for dt in [PAPER_DT_S, 4.0 * PAPER_DT_S] {
            if let Ok((wall, ps)) = probe(&s, bed, dt, plan.probe_s) {
                costs.push(Cost {
                    variant: Variant::VerletPredicted,
                    physics: name.into(),
                    dt_s: dt,
                    wall_s_per_sim_s: wall,
                    particle_steps_per_s: ps,
                });
            }
        }
    }

    Ok(costs)
}

/// The pair and wall collisions of every variant on the ladder against the ODE reference.
fn collision_points(
    o: &ChartOptions,
    scene: &Scene,
    dts: &[f64],
    interrupt: &AtomicBool,
    failure: &mut Failures,
    points: &mut Vec<Point>,
) -> Result<(), Error> {
    say(o, "collisions against the ODE reference …");
    for v in o.variants.iter().copied() {
        let s = v.apply(scene);
        for pair in [Pair::Pp, Pair::Pw] {
            let tag = if pair == Pair::Pp { "pp" } else { "pw" };
            for speed in SPEEDS {
                let want = ode::reference_for(&s, pair == Pair::Pw, true, speed);
                for &dt in dts {
                    check(interrupt)?;
                    let (e_name, t_name) = (
                        format!("e {tag} {speed} m/s"),
                        format!("contact time {tag} {speed} m/s"),
                    );
                    let why = match collide(&s, pair, speed, dt) {
                        Ok(c) if c.e.is_finite() && c.contact_time.is_finite() => {
                            points.push(point("collision e", &e_name, v, dt, c.e, want.e, false));
                            points.push(point(
                                "collision contact time",
                                &t_name,
                                v,
                                dt,
                                c.contact_time,
                                want.contact_time,
                                true,
                            ));
                            continue;
                        }
                        Ok(_) => format!("{tag} {speed} m/s: no separation"),
                        Err(e) => format!("{tag} {speed} m/s: {e}"),
                    };
                    // The first step that fails ends this speed's ladder: coarser fail too.
                    points.push(failed("collision e", &e_name, v, dt, &why));
                    note_failure(v, dt, &why, failure);
                    break;
                }
            }
        }
    }

    Ok(())
}

/// The energy drift of the undriven, frictionless, undamped box, every variant on the ladder.
fn drift_points(
    o: &ChartOptions,
    scene: &Scene,
    plan: &Plan7,
    dts: &[f64],
    interrupt: &AtomicBool,
    failure: &mut Failures,
    points: &mut Vec<Point>,
) -> Result<(), Error> {
    say(o, "undriven, frictionless, undamped box: energy drift …");
    for v in o.variants.iter().copied() {
        let (s, state) = undriven_box(&v.apply(scene), plan.drift_grains);
        for &dt in dts {
            check(interrupt)?;
            let name = "energy drift, undriven box (1/s)";
            let why = match drift(&s, &state, dt, plan.drift_s) {
                Ok((rate, growth)) if growth <= ENERGY_GROWTH_LIMIT => {
                    points.push(point("energy drift", name, v, dt, rate, 0.0, false));
                    continue;
                }
                Ok((_, growth)) => format!("undriven box: energy grew by {:.1} %", 100.0 * growth),
                Err(e) => format!("undriven box: {e}"),
            };
            // The first step that fails ends this variant's ladder: coarser fail too.
            points.push(failed("energy drift", name, v, dt, &why));
            note_failure(v, dt, &why, failure);
            break;
        }
    }

    Ok(())
}

/// The runs that take time (settling, driven, regime), run `jobs` at a time.
fn long_tasks(o: &ChartOptions, plan: &Plan7, dts: &[f64]) -> Vec<Task> {
    let mut tasks: Vec<Task> = Vec::new();
    for v in o.variants.iter().copied() {
        for &dt in &plan.settle_dts {
            tasks.push(Task::Settle {
                variant: v,
                dt,
                seed: 0,
            });
        }
        for &dt in dts.iter().take(plan.driven_rungs) {
            for &f in &plan.driven_hz {
                tasks.push(Task::Driven {
                    variant: v,
                    dt,
                    f,
                    perturb: 0,
                });
            }
        }
    }
    for k in 1..=plan.spread_runs {
        tasks.push(Task::Settle {
            variant: Variant::VerletPredicted,
            dt: plan.settle_dts[0],
            seed: k as u64,
        });
    }
    for &f in &plan.driven_hz {
        for k in 1..=plan.spread_runs {
            tasks.push(Task::Driven {
                variant: Variant::VerletPredicted,
                dt: PAPER_DT_S,
                f,
                perturb: k,
            });
        }
    }
    for &f in &plan.regime_hz {
        for &dt in &plan.regime_dts {
            tasks.push(Task::Regime { dt, f });
        }
    }
    tasks
}

/// The settled beds' height (against the finest δt, with the spread of other packings) and
/// floor force (against the weight).
fn settled_points(
    results: &[TaskResult],
    plan: &Plan7,
    base: &Scene,
    failure: &mut Failures,
    points: &mut Vec<Point>,
) {
    let weight = plan.grains as f64 * base.particle_mass() * base.physics.gravity_m_s2;
    let settled = |seed: u64| {
        results.iter().find_map(|(t, r)| match (t, r) {
            (
                Task::Settle {
                    variant,
                    dt,
                    seed: k,
                },
                Ok(Done::Settled { height, .. }),
            ) if *variant == Variant::VerletPredicted
                && *dt == plan.settle_dts[0]
                && *k == seed =>
            {
                Some(*height)
            }
            _ => None,
        })
    };
    let finest_height = settled(0).unwrap_or(f64::NAN);
    // Another seed is another packing: the spread of the bed height.
    let height_spread = (1..=plan.spread_runs as u64)
        .filter_map(settled)
        .map(|h| err(h, finest_height, true))
        .fold(None, |a: Option<f64>, e| Some(a.map_or(e, |a| a.max(e))));
    for (t, r) in results {
        if let Task::Settle {
            variant,
            dt,
            seed: 0,
        } = t
        {
            match r {
                Ok(Done::Settled { height, floor }) => {
                    let mut p = point(
                        "settled bed",
                        "bed height",
                        *variant,
                        *dt,
                        *height,
                        finest_height,
                        true,
                    );
                    p.spread = height_spread;
                    if height_spread.is_some_and(|s| p.error <= s) {
                        p.status = Status::WithinSpread;
                    }
                    points.push(p);
                    points.push(point(
                        "settled bed",
                        "floor force / weight",
                        *variant,
                        *dt,
                        *floor / weight,
                        1.0,
                        false,
                    ));
                }
                Ok(_) => {}
                Err(e) => {
                    points.push(failed(
                        "settled bed",
                        "bed height",
                        *variant,
                        *dt,
                        &e.to_string(),
                    ));
                    note_failure(*variant, *dt, &format!("settling: {e}"), failure);
                }
            }
        }
    }
}

/// The driven runs' X, grain power and ledger residual against the finest δt of the default
/// variant, with the spread measured by perturbed starts.
fn driven_points(
    results: &[TaskResult],
    plan: &Plan7,
    failure: &mut Failures,
    points: &mut Vec<Point>,
) {
    for &f in &plan.driven_hz {
        let get = |v: Variant, dt: f64, k: usize| {
            results.iter().find_map(|(t, r)| match (t, r) {
                (
                    Task::Driven {
                        variant,
                        dt: d,
                        f: g,
                        perturb,
                    },
                    Ok(Done::Driven(m)),
                ) if *variant == v && *d == dt && *g == f && *perturb == k => Some(*m),
                _ => None,
            })
        };
        let Some(reference) = get(Variant::VerletPredicted, PAPER_DT_S, 0) else {
            continue;
        };
        let spread_of = |pick: fn(&Measured) -> f64, rel: bool| {
            (1..=plan.spread_runs)
                .filter_map(|k| get(Variant::VerletPredicted, PAPER_DT_S, k))
                .map(|m| err(pick(&m), pick(&reference), rel))
                .fold(None, |a: Option<f64>, e| Some(a.map_or(e, |a| a.max(e))))
        };
        let observables: [Observable; 3] = [
            ("X", |m| m.x_m, true),
            ("grain power", |m| m.power_w, true),
            ("ledger residual", |m| m.residual_rel, false),
        ];
        for (t, r) in results {
            let Task::Driven {
                variant,
                dt,
                f: g,
                perturb: 0,
            } = t
            else {
                continue;
            };
            if *g != f {
                continue;
            }
            for (name, pick, rel) in observables {
                let obs = format!("{name} {f} Hz");
                match r {
                    Ok(Done::Driven(m)) => {
                        // The ledger residual's reference is zero, not the finest run.
                        let (want, spread) = if name == "ledger residual" {
                            (0.0, None)
                        } else {
                            (pick(&reference), spread_of(pick, rel))
                        };
                        let mut p = point("driven", &obs, *variant, *dt, pick(m), want, rel);
                        p.spread = spread;
                        if spread.is_some_and(|s| p.error <= s) {
                            p.status = Status::WithinSpread;
                        }
                        points.push(p);
                    }
                    Ok(_) => {}
                    Err(e) => {
                        points.push(failed("driven", &obs, *variant, *dt, &e.to_string()));
                        note_failure(*variant, *dt, &format!("driven {f} Hz: {e}"), failure);
                    }
                }
            }
        }
    }
}

/// The regime verdicts against the finest δt's.
fn regime_points(results: &[TaskResult], plan: &Plan7, points: &mut Vec<Point>) {
    for &f in &plan.regime_hz {
        let verdict = |dt: f64| {
            results.iter().find_map(|(t, r)| match (t, r) {
                (Task::Regime { dt: d, f: g }, r) if *d == dt && *g == f => Some(r.clone()),
                _ => None,
            })
        };
        let finest = match verdict(plan.regime_dts[0]) {
            Some(Ok(Done::Regime(r))) => r,
            _ => continue,
        };
        for &dt in &plan.regime_dts {
            let obs = format!("regime {f} Hz");
            match verdict(dt) {
                Some(Ok(Done::Regime(r))) => {
                    let same = r == finest;
                    let mut p = point(
                        "regime",
                        &obs,
                        Variant::VerletPredicted,
                        dt,
                        !same as u8 as f64,
                        0.0,
                        false,
                    );
                    p.note = format!("{r} (finest: {finest})");
                    points.push(p);
                }
                Some(Err(e)) => points.push(failed(
                    "regime",
                    &obs,
                    Variant::VerletPredicted,
                    dt,
                    &e.to_string(),
                )),
                _ => {}
            }
        }
    }
}

/// Where each variant failed on the ladder, beside the bound of SPEC §3.
fn instabilities(
    o: &ChartOptions,
    dts: &[f64],
    failure: &Failures,
    report: &stability::StabilityReport,
) -> Vec<Instability> {
    o.variants
        .iter()
        .map(|&v| {
            let failed = failure.get(&v).cloned();
            let last_stable = dts
                .iter()
                .copied()
                .rfind(|&dt| failed.as_ref().is_none_or(|(f, _)| dt < *f));
            Instability {
                variant: v,
                last_stable_dt_s: last_stable,
                failed_at_dt_s: failed.as_ref().map(|f| f.0),
                how: failed
                    .map(|f| f.1)
                    .unwrap_or_else(|| "did not fail on the ladder".into()),
                bound_dt_s: report.bound_dt_s,
                allowed_dt_s: report.allowed_dt_s,
            }
        })
        .collect()
}

/// The measured order per (observable, variant) where three or more points lie above the
/// round-off floor.
fn orders_of(points: &[Point]) -> Vec<(String, Variant, f64)> {
    let mut orders = Vec::new();
    let mut keys: Vec<(String, Variant)> = points
        .iter()
        .filter(|p| p.group != "regime")
        .map(|p| (p.observable.clone(), p.variant))
        .collect();
    keys.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.name().cmp(b.1.name())));
    keys.dedup();
    for (obs, v) in keys {
        let pts: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| p.observable == obs && p.variant == v && p.status == Status::Ok)
            .map(|p| (p.dt_s, p.error))
            .collect();
        if let Some(q) = order(&pts, ROUND_OFF) {
            orders.push((obs, v, q));
        }
    }
    orders
}

/// For each variant, the largest rung up to which every driven and regime point meets the
/// sweep's accuracy, with its measured cost.
fn choices(c: &Chart, dts: &[f64]) -> Vec<DtChoice> {
    let paper = c
        .cost(Variant::VerletPredicted, PAPER_DT_S)
        .map_or(f64::NAN, |k| k.wall_s_per_sim_s);
    let mut out = Vec::new();
    for v in Variant::ALL {
        let mut best = None;
        for &dt in dts {
            let here: Vec<&Point> = c
                .points
                .iter()
                .filter(|p| p.variant == v && (p.dt_s - dt).abs() <= 1e-9 * dt)
                .filter(|p| p.group == "driven" || p.group == "regime")
                .collect();
            let good = !here.is_empty()
                && here.iter().all(|p| {
                    !matches!(p.status, Status::Failed(_))
                        && meets_sweep_accuracy(&p.observable, p.error, p.spread)
                });
            if !good {
                break;
            }
            best = Some(dt);
        }
        if let Some(dt) = best {
            if let Some(k) = c.cost(v, dt) {
                out.push(DtChoice {
                    variant: v,
                    dt_s: dt,
                    wall_s_per_sim_s: k.wall_s_per_sim_s,
                    speedup_vs_paper: paper / k.wall_s_per_sim_s,
                });
            }
        }
    }
    out.sort_by(|a, b| a.wall_s_per_sim_s.total_cmp(&b.wall_s_per_sim_s));
    out
}

/// Record that `v` failed at `dt` (the smallest such δt is kept).
fn note_failure(v: Variant, dt: f64, how: &str, failure: &mut BTreeMap<Variant, (f64, String)>) {
    let e = failure.entry(v).or_insert((dt, how.to_string()));
    if dt < e.0 {
        *e = (dt, how.to_string());
    }
}

/// Window over which the settled bed's floor force is averaged, s.
const FLOOR_WINDOW_S: f64 = 0.01;

/// Errors below this are round-off, not the method (e is near 1, times ~1e-13 relative).
pub const ROUND_OFF: f64 = 1e-12;

fn say(o: &ChartOptions, line: &str) {
    if o.show_progress {
        eprintln!("{line}");
    }
}

fn check(interrupt: &AtomicBool) -> Result<(), Error> {
    if interrupt.load(Ordering::SeqCst) {
        Err(Error::Interrupted("interrupted".into()))
    } else {
        Ok(())
    }
}

fn err(value: f64, reference: f64, relative: bool) -> f64 {
    let d = (value - reference).abs();
    if relative {
        d / reference.abs()
    } else {
        d
    }
}

fn point(
    group: &str,
    obs: &str,
    v: Variant,
    dt: f64,
    value: f64,
    reference: f64,
    rel: bool,
) -> Point {
    Point {
        group: group.into(),
        observable: obs.into(),
        variant: v,
        dt_s: dt,
        value,
        reference,
        error: err(value, reference, rel),
        spread: None,
        status: Status::Ok,
        note: String::new(),
    }
}

fn failed(group: &str, obs: &str, v: Variant, dt: f64, why: &str) -> Point {
    Point {
        group: group.into(),
        observable: obs.into(),
        variant: v,
        dt_s: dt,
        value: f64::NAN,
        reference: f64::NAN,
        error: f64::NAN,
        spread: None,
        status: Status::Failed(why.into()),
        note: String::new(),
    }
}

/// Wall seconds per simulated second and particle-steps per second of `scene` at `dt`, coupled
/// at 14.5 Hz from the lumped steady state on the settled bed, over `seconds` of simulated time.
fn probe(scene: &Scene, bed: &State, dt: f64, seconds: f64) -> Result<(f64, f64), Error> {
    let mut s = scene.clone();
    s.run.dt_s = dt;
    s.primary.motion = Motion::Coupled;
    s.excitation.frequency_hz = 14.5;
    let mut engine = crate::dem::select::build(&s, lumped_start(&s, bed))?;
    let steps = ((seconds / dt).round() as u64).max(20);
    let t0 = Instant::now();
    for _ in 0..steps {
        engine.step()?;
    }
    let wall = t0.elapsed().as_secs_f64();
    let n = engine.len() as f64;
    Ok((wall / (steps as f64 * dt), n * steps as f64 / wall))
}

/// The undriven box of the chart: fixed walls, gravity, no friction, no damping, no rotation;
/// grains on the filling lattice with random velocities of up to 0.5 m/s per component, so
/// that they collide many times (a granular gas that must keep its energy).
pub fn undriven_box(scene: &Scene, grains: usize) -> (Scene, State) {
    let mut s = scene.clone();
    s.particles.count = grains;
    s.primary.motion = Motion::Fixed;
    s.physics.friction = false;
    s.physics.rotation = false;
    s.contact.normal_damping = 0.0;
    s.contact.shear_damping = 0.0;
    let mut state = prepare::fill(&s);
    let mut rng = SplitMix64::new(7);
    for v in &mut state.velocities {
        *v = Vec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * 0.5;
    }
    (s, state)
}

/// Relative energy drift per simulated second of `scene` from `state` at `dt` over `seconds`:
/// the least-squares slope of (E(t) − E(0)) / E(0) against t, sampled every 10 µs (a slope, not
/// the end point, because the energy mid-contact carries an O(δt²) fluctuation that is not
/// drift); and the largest relative growth seen at any sample.
pub fn drift(scene: &Scene, state: &State, dt: f64, seconds: f64) -> Result<(f64, f64), Error> {
    let mut s = scene.clone();
    s.run.dt_s = dt;
    let mut engine = crate::dem::select::build(&s, state.clone())?;
    let e0 = engine.energies().total();
    let steps = ((seconds / dt).round() as u64).max(20);
    let every = ((1e-5 / dt).round() as u64).max(1);
    let mut samples = vec![(0.0, 0.0)];
    let mut growth: f64 = 0.0;
    for k in 1..=steps {
        engine.step()?;
        if k % every == 0 || k == steps {
            let rel = (engine.energies().total() - e0) / e0;
            growth = growth.max(rel);
            samples.push((engine.time(), rel));
        }
    }
    let (t, e): (Vec<f64>, Vec<f64>) = samples.into_iter().unzip();
    Ok((crate::analysis::slope(&t, &e).0, growth))
}

#[derive(Clone, Debug)]
enum Task {
    /// `seed` is added to the filling's seed: another packing, for the spread.
    Settle {
        variant: Variant,
        dt: f64,
        seed: u64,
    },
    Driven {
        variant: Variant,
        dt: f64,
        f: f64,
        perturb: usize,
    },
    Regime {
        dt: f64,
        f: f64,
    },
}

impl Task {
    /// Relative cost, for the order of the queue.
    fn cost(&self) -> f64 {
        match self {
            // Simulated seconds per run (settling: measured, about 1.5 s for the paper bed).
            Task::Settle { dt, .. } => 1.5 / dt,
            Task::Driven { dt, .. } => 0.6 / dt,
            Task::Regime { dt, .. } => 2.0 / dt,
        }
    }

    fn dir(&self, work: &Path) -> PathBuf {
        match self {
            Task::Settle { .. } => work.to_path_buf(),
            Task::Driven {
                variant,
                dt,
                f,
                perturb,
            } => work.join(format!(
                "driven-{}-dt{dt:e}-f{f}-p{perturb}",
                variant.name()
            )),
            Task::Regime { dt, f } => work.join(format!("regime-dt{dt:e}-f{f}")),
        }
    }
}

/// An observable of a [`Measured`] run: its name, how to read it, and whether it is an error
/// against the reference (else a bare value).
type Observable = (&'static str, fn(&Measured) -> f64, bool);

/// A task with what it gave.
type TaskResult = (Task, Result<Done, Error>);

#[derive(Clone, Copy, Debug)]
struct Measured {
    x_m: f64,
    power_w: f64,
    residual_rel: f64,
}

#[derive(Clone, Debug)]
enum Done {
    Settled { height: f64, floor: f64 },
    Driven(Measured),
    Regime(crate::analysis::regime::Regime),
}

fn run_tasks(
    tasks: &[Task],
    base: &Scene,
    bed: &SettledBed,
    plan: &Plan7,
    o: &ChartOptions,
    interrupt: &AtomicBool,
) -> Result<Vec<TaskResult>, Error> {
    let mut bar = o
        .show_progress
        .then(|| crate::io::progress::StudyProgress::new("chart", 0));
    let mut finished = 0;
    let results = crate::parallel::map(
        tasks,
        o.jobs,
        interrupt,
        |task| {
            let t0 = Instant::now();
            let r = run_task(task.item, base, bed, plan, o, interrupt);
            (r, t0.elapsed().as_secs_f64())
        },
        |event| {
            let (Some(bar), crate::parallel::Event::Finished { index, result }) = (&mut bar, event)
            else {
                return;
            };
            finished += 1;
            let how = match result {
                Ok((Ok(_), s)) => format!("ok ({s:.0} s)"),
                Ok((Err(e), s)) => format!("failed: {e} ({s:.0} s)"),
                Err(p) => format!("failed: {p}"),
            };
            bar.update(finished as f64 / tasks.len() as f64, &[]);
            bar.println(&format!(
                "  [{}/{}] {:?}: {how}",
                index + 1,
                tasks.len(),
                tasks[index]
            ));
        },
    );
    if let Some(bar) = &mut bar {
        bar.finish();
    }
    let results: Vec<_> = results
        .into_iter()
        .map(|r| r.map(|r| r.map(|(r, _)| r)))
        .collect();
    check(interrupt)?;
    Ok(tasks
        .iter()
        .zip(results)
        .filter_map(|(t, r)| {
            r.map(|r| {
                (
                    t.clone(),
                    r.unwrap_or_else(|p| Err(Error::Bug(p.to_string()))),
                )
            })
        })
        .collect())
}

fn run_task(
    task: &Task,
    base: &Scene,
    bed: &SettledBed,
    plan: &Plan7,
    o: &ChartOptions,
    interrupt: &AtomicBool,
) -> Result<Done, Error> {
    match *task {
        Task::Settle { variant, dt, seed } => {
            let mut s = variant.apply(base);
            s.prepare.dt_s = dt;
            s.prepare.seed += seed;
            let (state, report) = prepare::settle(&s, |_, _| !interrupt.load(Ordering::SeqCst))?;
            // The force on the floor at one instant rings with the bed's elastic modes: its
            // mean over FLOOR_WINDOW_S is what must equal the weight.
            let mut engine = crate::dem::select::build(&prepare::settling_scene(&s), state)?;
            let steps = (FLOOR_WINDOW_S / dt).round() as u64;
            let mut sum = 0.0;
            for _ in 0..steps {
                engine.step()?;
                sum += engine.particle_force_on_box();
            }
            Ok(Done::Settled {
                height: report.bed_height_m,
                // The grains push the floor down: F_part < 0.
                floor: -sum / steps as f64,
            })
        }
        Task::Driven {
            variant,
            dt,
            f,
            perturb,
        } => {
            let mut s = variant.apply(base);
            s.run.dt_s = dt;
            s.run.duration_s = plan.driven_s;
            s.run.output_interval_s = output_interval(dt);
            let mut start = SettledBed {
                state: bed.state.clone(),
                report: bed.report,
                from_cache: bed.from_cache,
            };
            // A 1 nm shift of one grain per perturbation: the chaotic spread.
            start.state.positions[0].x += 1e-9 * perturb as f64;
            let r = driven(
                &s,
                f,
                plan.driven_transient_s,
                &start,
                &task.dir(&o.work_dir),
                interrupt,
            )?;
            Ok(Done::Driven(r.0))
        }
        Task::Regime { dt, f } => {
            let mut s = Variant::VerletPredicted.apply(base);
            s.run.dt_s = dt;
            s.run.duration_s = plan.regime_s;
            s.run.output_interval_s = output_interval(dt);
            let r = driven(
                &s,
                f,
                plan.regime_transient_s,
                bed,
                &task.dir(&o.work_dir),
                interrupt,
            )?;
            Ok(Done::Regime(r.1))
        }
    }
}

/// The sweep's output interval (2.5e-4 s), a whole number of steps of `dt`.
fn output_interval(dt: f64) -> f64 {
    ((2.5e-4 / dt).round().max(1.0)) * dt
}

/// One driven run through the sweep's machinery (the same run and analysis a sweep makes).
fn driven(
    scene: &Scene,
    f: f64,
    transient: f64,
    bed: &SettledBed,
    dir: &Path,
    interrupt: &AtomicBool,
) -> Result<(Measured, crate::analysis::regime::Regime), Error> {
    let plan = sweep::open(dir, &Plan::new(scene, vec![f], transient, None)?)?;
    let response = match sweep::run_frequency(&plan, f, bed, dir, interrupt, None) {
        Outcome::Done(r) => *r,
        Outcome::Skipped => sweep::read_analysis(&sweep::finished_dir(dir, f))?,
        Outcome::Failed(e) => return Err(e),
        Outcome::Interrupted(e) => return Err(Error::Interrupted(e)),
        Outcome::Busy(e) => return Err(Error::Unavailable(e)),
    };
    let summary_path = sweep::finished_dir(dir, f).join("summary.json");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&summary_path).map_err(Error::io("", &summary_path))?,
    )
    .map_err(|e| Error::malformed(&summary_path, e.to_string()))?;
    Ok((
        Measured {
            x_m: response.x_first_harmonic_m,
            power_w: response.grain_power_w,
            residual_rel: summary["balance_residual_rel"]
                .as_f64()
                .unwrap_or(f64::NAN)
                .abs(),
        },
        response.regime,
    ))
}

/// chart.csv: one row per point.
pub fn points_csv(c: &Chart) -> String {
    let mut s = format!(
        "# pdamp chart{}: {} grains; errors relative for X, power, contact time and bed height, \
         absolute otherwise; cost from costs.csv; `pdamp chart{}`\n",
        if c.quick { " --quick" } else { "" },
        c.grains,
        if c.quick { " --quick" } else { "" }
    );
    s.push_str("group,observable,variant,dt_s,dt_over_paper,value,reference,error,spread,status,wall_s_per_sim_s,note\n");
    for p in &c.points {
        let cost = c
            .cost(p.variant, p.dt_s)
            .map_or(f64::NAN, |k| k.wall_s_per_sim_s);
        let status = p.status.label();
        let _ = writeln!(
            s,
            "{},{},{},{:e},{:.4},{:e},{:e},{:e},{},{},{:e},{}",
            p.group,
            p.observable,
            p.variant.name(),
            p.dt_s,
            p.dt_s / PAPER_DT_S,
            p.value,
            p.reference,
            p.error,
            p.spread.map_or(String::new(), |v| format!("{v:e}")),
            csv_field(&status),
            cost,
            csv_field(&p.note)
        );
    }
    s
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

pub fn costs_csv(c: &Chart) -> String {
    let mut s = String::from("# measured on one core, shaken bed at 14.5 Hz; `pdamp chart`\nvariant,physics,dt_s,wall_s_per_sim_s,particle_steps_per_s\n");
    for k in &c.costs {
        let _ = writeln!(
            s,
            "{},{},{:e},{:e},{:e}",
            k.variant.name(),
            k.physics,
            k.dt_s,
            k.wall_s_per_sim_s,
            k.particle_steps_per_s
        );
    }
    s
}

pub fn instability_csv(c: &Chart) -> String {
    let mut s = String::from("# `pdamp chart`; bound and allowed δt from `pdamp info` (SPEC §3)\nvariant,last_stable_dt_s,failed_at_dt_s,bound_dt_s,allowed_dt_s,how\n");
    let f = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:e}"));
    for i in &c.instability {
        let _ = writeln!(
            s,
            "{},{},{},{:e},{:e},{}",
            i.variant.name(),
            f(i.last_stable_dt_s),
            f(i.failed_at_dt_s),
            i.bound_dt_s,
            i.allowed_dt_s,
            csv_field(&i.how)
        );
    }
    s
}

/// The error–cost figure: one panel per observable, one line per variant, δt (in paper δt)
/// beside each point, the instability point marked on the cost axis.
pub fn figure(c: &Chart) -> Vec<Figure> {
    let mut observables: Vec<&str> = c
        .points
        .iter()
        .filter(|p| p.group != "regime")
        .map(|p| p.observable.as_str())
        .collect();
    observables.dedup();
    let mut seen = std::collections::HashSet::new();
    observables.retain(|o| seen.insert(*o));
    let mut panels = Vec::new();
    for obs in observables {
        let mut fig = Figure::new(obs, "wall s per simulated s (one core)", "error")
            .log_log()
            .with_size(560.0, 380.0);
        for v in Variant::ALL {
            let pts: Vec<(f64, f64, f64)> = c
                .points
                .iter()
                .filter(|p| {
                    p.observable == obs && p.variant == v && !matches!(p.status, Status::Failed(_))
                })
                // The reference run itself has error 0: nothing to draw on a log axis.
                .filter(|p| p.error > 0.0)
                .filter_map(|p| {
                    c.cost(v, p.dt_s)
                        .map(|k| (k.wall_s_per_sim_s, p.error, p.dt_s))
                })
                .collect();
            if pts.is_empty() {
                continue;
            }
            let fail = c.instability(v).failed_at_dt_s.map_or(String::new(), |f| {
                format!(", fails at {:.0}×", f / PAPER_DT_S)
            });
            fig = fig.line(
                &format!("{}{fail}", v.name()),
                pts.iter().map(|p| (p.0, p.1)).collect(),
            );
            if v == Variant::VerletPredicted {
                for p in &pts {
                    fig = fig.note(
                        p.0,
                        p.1,
                        &format!("{:.3}×", p.2 / PAPER_DT_S).replace(".000×", "×"),
                    );
                }
            }
            if let Some(sp) = c
                .points
                .iter()
                .find(|p| p.observable == obs && p.spread.is_some())
                .and_then(|p| p.spread)
            {
                let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
                let (lo, hi) = (
                    xs.iter().cloned().fold(f64::INFINITY, f64::min),
                    xs.iter().cloned().fold(0.0, f64::max),
                );
                if v == Variant::VerletPredicted {
                    fig = fig.line(
                        "chaotic spread",
                        vec![(lo, sp.max(1e-16)), (hi, sp.max(1e-16))],
                    );
                }
            }
        }
        panels.push(fig);
    }
    // The cost itself: per variant, and what switching physics off saves.
    let mut cost = Figure::new("cost on one core", "δt (s)", "wall s per simulated s")
        .log_log()
        .with_size(560.0, 380.0);
    let mut series: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for k in &c.costs {
        let label = if k.physics == "all" {
            k.variant.name().to_string()
        } else {
            format!("{}, {}", k.variant.name(), k.physics)
        };
        match series.iter_mut().find(|s| s.0 == label) {
            Some(s) => s.1.push((k.dt_s, k.wall_s_per_sim_s)),
            None => series.push((label, vec![(k.dt_s, k.wall_s_per_sim_s)])),
        }
    }
    for (label, pts) in series {
        cost = cost.line(&label, pts);
    }
    panels.push(cost);
    panels
}

/// chart.md: the tables and what they show, worked out from the numbers.
pub fn markdown(c: &Chart) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Generated by `pdamp chart{}` in {:.0} s ({} grains).\n",
        if c.quick { " --quick" } else { "" },
        c.wall_s,
        c.grains
    );
    let _ = writeln!(s, "| variant | last stable δt | failed at | how | SPEC §3 bound | allowed (`pdamp run`) |\n|---|---|---|---|---|---|");
    for i in &c.instability {
        let f = |v: Option<f64>| {
            v.map_or("—".into(), |v| {
                format!("{v:.3e} s ({:.1}×)", v / PAPER_DT_S)
            })
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.3e} s | {:.3e} s |",
            i.variant.name(),
            f(i.last_stable_dt_s),
            f(i.failed_at_dt_s),
            i.how,
            i.bound_dt_s,
            i.allowed_dt_s
        );
    }
    let _ = writeln!(s, "\nThe sweep's accuracy (X within 1 %, grain power within 5 %, each or within the chaotic spread; ledger within 1e-3; regime unchanged) at the least cost:\n\n| variant | largest δt meeting it at every rung below | wall s / simulated s | faster than verlet-predicted at the paper's δt |\n|---|---|---|---|");
    for k in &c.choices {
        let _ = writeln!(
            s,
            "| {} | {:.3e} s ({:.2}×) | {:.2} | {:.1}× |",
            k.variant.name(),
            k.dt_s,
            k.dt_s / PAPER_DT_S,
            k.wall_s_per_sim_s,
            k.speedup_vs_paper
        );
    }
    let _ = writeln!(s, "\nMeasured order (slope of log error against log δt, points above round-off or spread):\n\n| observable | variant | order |\n|---|---|---|");
    for (obs, v, q) in &c.orders {
        let _ = writeln!(s, "| {obs} | {} | {q:.2} |", v.name());
    }
    let _ = writeln!(s, "\nCost on one core (shaken bed at 14.5 Hz):\n\n| variant | physics | δt | wall s / simulated s | particle-steps/s |\n|---|---|---|---|---|");
    for k in &c.costs {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3e} s | {:.1} | {:.3e} |",
            k.variant.name(),
            k.physics,
            k.dt_s,
            k.wall_s_per_sim_s,
            k.particle_steps_per_s
        );
    }
    let _ = writeln!(s, "\nDriven and regime points:\n\n| observable | variant | δt / paper | value | error | spread | status |\n|---|---|---|---|---|---|---|");
    for p in c
        .points
        .iter()
        .filter(|p| p.group == "driven" || p.group == "regime" || p.group == "settled bed")
    {
        let status = p.status.label();
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} | {:.5e} | {:.2e} | {} | {}{} |",
            p.observable,
            p.variant.name(),
            p.dt_s / PAPER_DT_S,
            p.value,
            p.error,
            p.spread.map_or("—".into(), |v| format!("{v:.2e}")),
            status,
            if p.note.is_empty() {
                String::new()
            } else {
                format!(" ({})", p.note)
            }
        );
    }
    s
}

/// Write every file of the chart into `dir`.
pub fn write(c: &Chart, dir: &Path) -> Result<(), Error> {
    std::fs::create_dir_all(dir).map_err(Error::io("cannot create", dir))?;
    let put = |name: &str, text: &str| {
        crate::io::write_atomic(&dir.join(name), text.as_bytes())
            .map_err(Error::io("cannot write", dir.join(name)))
    };
    put("chart.csv", &points_csv(c))?;
    put("costs.csv", &costs_csv(c))?;
    put("instability.csv", &instability_csv(c))?;
    put("chart.md", &markdown(c))?;
    put(
        "chart.json",
        &serde_json::to_string_pretty(c).expect("serialises"),
    )?;
    Ok(save_panels(&figure(c), 3, &dir.join("chart.svg"), true)?)
}
