//! The cross-check cases (issue 4): the same scene and initial state run by pdamp and by
//! LIGGGHTS, both turned into a [`Trajectory`], and one function ([`evaluate`]) that reduces a
//! trajectory to the compared quantities, so the two codes are measured identically.
//!
//! Cases: head-on collisions pp and pw at 0.01, 0.1, 0.3, 1 and 3 m/s (a, b); an oblique
//! impact on the floor with spin, and a sphere sliding into rolling on the floor (c); the
//! settled bed in the paper's box (d); the box shaken at 5.5, 14.5 and 21 Hz (e), compared by
//! steady-state statistics in [`crate::liggghts::steady`].

use crate::dem::collide::{self, Pair};
use crate::dem::DemEngine;
use crate::dem::{ReferenceEngine, State, Vec3};
use crate::io::FileError;
use crate::liggghts::setup::{with_conventions, Conventions, Setup, Shake, EVERY};
use crate::liggghts::steady;
use crate::liggghts::PeerError;
use crate::scene::{Motion, Scene};
use std::fmt::Write as _;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    HeadOn {
        pair: Pair,
        speed: f64,
    },
    /// A sphere hitting the floor at 45°, 1 m/s, with backspin.
    Oblique,
    /// A sphere launched sliding on the floor at 0.5 m/s, ending rolling.
    Sliding,
    /// The paper's settled bed, 0.02 s in the fixed box.
    SettledBed,
    /// The paper's box and bed under prescribed motion z = A sin ωt (case e), compared by
    /// steady-state statistics over an ensemble ([`crate::liggghts::steady`]).
    Shaken {
        frequency_hz: f64,
        amplitude_m: f64,
    },
    /// The coupled box of the paper (case f), carried in LIGGGHTS by a proxy atom (SPEC §4);
    /// empty, it validates the proxy against eq. 4.
    Coupled {
        frequency_hz: f64,
        grains: bool,
    },
}

/// The shaken cases (e): the paper's frequencies 5.5, 14.5 and 21 Hz (periodic, chaotic,
/// quasi-periodic-to-chaotic in the sweep), each at the box amplitude X that the coupled
/// sweep measured there (`reference/paper/sweep-12s.csv`, first harmonic, rounded to 0.1 mm),
/// so the prescribed box moves as the coupled one does: 0.64 g, 12.4 g and 8.7 g peak.
pub const SHAKEN: [(f64, f64); 3] = [(5.5, 5.3e-3), (14.5, 29.3e-3), (21.0, 4.9e-3)];

#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    pub kind: Kind,
}

pub const SPEEDS: [f64; 5] = [0.01, 0.1, 0.3, 1.0, 3.0];

pub fn all() -> Vec<Case> {
    let mut v = Vec::new();
    for (pair, tag) in [(Pair::Pp, "pp"), (Pair::Pw, "pw")] {
        for s in SPEEDS {
            v.push(Case {
                name: format!("{tag}-{s}"),
                kind: Kind::HeadOn { pair, speed: s },
            });
        }
    }
    v.push(Case {
        name: "oblique".into(),
        kind: Kind::Oblique,
    });
    v.push(Case {
        name: "sliding".into(),
        kind: Kind::Sliding,
    });
    v.push(Case {
        name: "settled-bed".into(),
        kind: Kind::SettledBed,
    });
    for (f, a) in SHAKEN {
        v.push(Case {
            name: format!("shaken-{f}"),
            kind: Kind::Shaken {
                frequency_hz: f,
                amplitude_m: a,
            },
        });
    }
    for (f, grains) in COUPLED {
        v.push(Case {
            name: format!("coupled-{}{f}", if grains { "" } else { "empty-" }),
            kind: Kind::Coupled {
                frequency_hz: f,
                grains,
            },
        });
    }
    v
}

/// The coupled cases (f): the empty box at 10 and 15 Hz against eq. 4, and with the grains at
/// 15 Hz, where the issue quotes LIGGGHTS' X ≈ 0.032 m against 0.115 m empty.
pub const COUPLED: [(f64, bool); 3] = [(10.0, false), (15.0, false), (15.0, true)];

impl Kind {
    /// Whether the case starts from the paper's settled bed.
    pub fn needs_settled_bed(&self) -> bool {
        matches!(
            self,
            Kind::SettledBed | Kind::Shaken { .. } | Kind::Coupled { grains: true, .. }
        )
    }
}

pub fn find(name: &str) -> Result<Case, PeerError> {
    all().into_iter().find(|c| c.name == name).ok_or_else(|| {
        PeerError::Case(format!(
            "no case `{name}`; cases: {}",
            all()
                .iter()
                .map(|c| c.name.clone())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })
}

pub fn setup(case: &Case, base: &Scene, settled: Option<&State>) -> Result<Setup, PeerError> {
    let dt = base.run.dt_s;
    Ok(match case.kind {
        Kind::HeadOn { pair, speed } => {
            let (scene, state) = collide::collision_setup(base, pair, speed, dt);
            Setup {
                scene,
                state,
                steps: collide::collision_steps(base, pair, speed, dt),
                every: 1,
                walls: pair == Pair::Pw,
                shake: None,
            }
        }
        Kind::Oblique => {
            let mut scene = collide::collision_scene(base, Pair::Pw, dt);
            let r = scene.particles.radius_m;
            let speed = 1.0;
            let gap = 10.37 * speed * dt;
            let mut state = State::at_rest(vec![Vec3::new(5.0 * r, 10.0 * r, r + gap)]);
            state.velocities = vec![Vec3::new(
                speed * 0.5f64.sqrt(),
                0.0,
                -speed * 0.5f64.sqrt(),
            )];
            state.spins = vec![Vec3::new(0.0, -200.0, 0.0)];
            scene.enclosure.lx_m = 40.0 * r;
            Setup {
                scene,
                state,
                steps: 600,
                every: 1,
                walls: true,
                shake: None,
            }
        }
        Kind::Sliding => {
            let mut scene = collide::collision_scene(base, Pair::Pw, dt);
            scene.physics.gravity_m_s2 = base.physics.gravity_m_s2;
            let r = scene.particles.radius_m;
            scene.enclosure.lx_m = 0.2;
            let m = scene.particle_mass();
            let k = crate::dem::contact::hertz_stiffness(
                scene.particles.youngs_modulus_pa,
                scene.particles.poisson_ratio,
                r,
            );
            let static_overlap = (m * scene.physics.gravity_m_s2 / k).powf(2.0 / 3.0);
            let mut state = State::at_rest(vec![Vec3::new(0.01, 10.0 * r, r - static_overlap)]);
            state.velocities = vec![Vec3::new(0.5, 0.0, 0.0)];
            Setup {
                scene,
                state,
                steps: (0.06 / dt) as u64,
                every: 10_000,
                walls: true,
                shake: None,
            }
        }
        Kind::SettledBed => {
            let mut scene = base.clone();
            scene.primary.motion = Motion::Fixed;
            let state = settled
                .ok_or_else(|| {
                    PeerError::Case("the settled-bed case needs the settled bed".into())
                })?
                .clone();
            let state = crate::dem::prepare::start_state(&scene, &state);
            Setup {
                scene,
                state,
                steps: (0.02 / dt) as u64,
                every: 2000,
                walls: true,
                shake: None,
            }
        }
        Kind::Shaken {
            frequency_hz,
            amplitude_m,
        } => {
            let shake = Shake::at(frequency_hz, amplitude_m);
            let mut scene = base.clone();
            scene.primary.motion = Motion::Prescribed;
            scene.primary.prescribed_amplitude_m = amplitude_m;
            scene.primary.prescribed_phase_rad = -std::f64::consts::FRAC_PI_2;
            scene.excitation.frequency_hz = frequency_hz;
            let bed = settled
                .ok_or_else(|| PeerError::Case("the shaken cases need the settled bed".into()))?;
            let state = crate::dem::prepare::start_state(&scene, bed);
            steady_setup(scene, state, shake)
        }
        Kind::Coupled {
            frequency_hz,
            grains,
        } => {
            let shake = Shake::coupled(frequency_hz, grains);
            let mut scene = base.clone();
            scene.primary.motion = Motion::Coupled;
            scene.excitation.frequency_hz = frequency_hz;
            let state = if grains {
                let bed = settled.ok_or_else(|| {
                    PeerError::Case("the coupled case with grains needs the settled bed".into())
                })?;
                crate::dem::prepare::lumped_start(&scene, bed)
            } else {
                // On eq. 4's steady state at t = 0: X is eq. 4's from the first period on.
                let (z, v) = scene.primary_system().steady_state(0.0);
                State {
                    box_z: z,
                    box_v: v,
                    ..State::at_rest(vec![])
                }
            };
            steady_setup(scene, state, shake)
        }
    })
}

/// A steady case's setup: whole blocks of [`EVERY`] steps covering the transient and
/// the window.
fn steady_setup(scene: Scene, state: State, shake: Shake) -> Setup {
    let blocks = (shake.transient_s + shake.window_s) / scene.run.dt_s / EVERY as f64;
    Setup {
        scene,
        state,
        steps: blocks.ceil() as u64 * EVERY,
        every: EVERY,
        walls: true,
        shake: Some(shake),
    }
}

/// The proxy atom of a coupled setup (the atom after the grains), if any.
pub fn proxy(setup: &Setup) -> Option<crate::liggghts::deck::Proxy> {
    setup
        .shake
        .filter(|s| s.coupled)
        .map(|_| crate::liggghts::deck::Proxy {
            mass_kg: setup.scene.primary.mass_kg,
            z_m: setup.state.box_z,
            v_z_m_s: setup.state.box_v,
        })
}

/// The data file LIGGGHTS reads for a setup (grains, and the proxy when coupled).
pub fn data(setup: &Setup) -> String {
    crate::liggghts::deck::data_file_with(&setup.scene, &setup.state, proxy(setup))
}

/// The runs of a case: one, or for a steady case with grains the [`steady::ENSEMBLE`]
/// perturbed starts.
pub fn ensemble(
    case: &Case,
    base: &Scene,
    settled: Option<&State>,
) -> Result<Vec<Setup>, PeerError> {
    let first = setup(case, base, settled)?;
    if first.shake.is_none_or(|s| !s.grains) {
        return Ok(vec![first]);
    }
    Ok((0..steady::ENSEMBLE)
        .map(|k| Setup {
            state: steady::perturbed(&first.state, k),
            scene: first.scene.clone(),
            ..first
        })
        .collect())
}

/// A recorded run: frames every `every` steps (step 0 included), and the z-force of the
/// grains on the walls averaged over every step of the block that ends at each frame (NaN at
/// frame 0). Averaging every step matters: sampling the force every 2000 steps aliased the
/// bed's fast oscillations into a 1.6 % error of its mean (measured).
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    pub t: Vec<f64>,
    pub x: Vec<Vec<Vec3>>,
    pub v: Vec<Vec<Vec3>>,
    pub w: Vec<Vec<Vec3>>,
    pub wall_force_z: Vec<f64>,
}

/// Run the case with pdamp, recording as the LIGGGHTS deck dumps.
pub fn run_pdamp(setup: &Setup, conventions: Conventions) -> Result<Trajectory, PeerError> {
    let scene = with_conventions(&setup.scene, conventions);
    let mut e = ReferenceEngine::new(&scene, setup.state.clone())?;
    let mut tr = Trajectory::default();
    let record = |e: &ReferenceEngine, tr: &mut Trajectory, force: f64| {
        tr.t.push(e.time());
        tr.x.push(e.state.positions.clone());
        tr.v.push(e.state.velocities.clone());
        tr.w.push(e.state.spins.clone());
        tr.wall_force_z.push(force);
    };
    record(&e, &mut tr, f64::NAN);
    let mut block = 0.0;
    for k in 1..=setup.steps {
        e.step()?;
        block += e.particle_force_on_box();
        if k % setup.every == 0 {
            record(&e, &mut tr, block / setup.every as f64);
            block = 0.0;
        }
    }
    Ok(tr)
}

/// The compared quantities of a case, in a fixed order: (name, value, unit).
pub fn evaluate(
    case: &Case,
    setup: &Setup,
    tr: &Trajectory,
) -> Result<Vec<(String, f64)>, PeerError> {
    let r = setup.scene.particles.radius_m;
    let last =
        tr.t.len()
            .checked_sub(1)
            .ok_or_else(|| PeerError::Case("empty trajectory".into()))?;
    Ok(match case.kind {
        Kind::HeadOn { pair, speed } => {
            let record: Vec<(f64, f64)> = (0..tr.t.len())
                .map(|k| {
                    (
                        tr.t[k],
                        collide::overlap_and_approach(pair, r, &tr.x[k], &tr.v[k]).0,
                    )
                })
                .collect();
            let c = collide::measure(
                pair,
                speed,
                &record,
                collide::overlap_and_approach(pair, r, &tr.x[last], &tr.v[last]).1,
            );
            if !c.contact_time.is_finite() {
                return Err(PeerError::Case(format!(
                    "{}: the spheres did not separate in {} steps",
                    case.name, setup.steps
                )));
            }
            vec![
                ("e".into(), c.e),
                ("contact_time_s".into(), c.contact_time),
                ("max_overlap_m".into(), c.max_overlap),
            ]
        }
        Kind::Oblique | Kind::Sliding => {
            let (v, w) = (tr.v[last][0], tr.w[last][0]);
            vec![("vx".into(), v.x), ("vz".into(), v.z), ("wy".into(), w.y)]
        }
        Kind::SettledBed => {
            let from = tr.t.len() / 2;
            let n = (tr.t.len() - from) as f64;
            let floor = setup.state.box_z;
            let height = (from..tr.t.len())
                .map(|k| {
                    2.0 * tr.x[k].iter().map(|p| p.z - floor).sum::<f64>() / tr.x[k].len() as f64
                })
                .sum::<f64>()
                / n;
            let force = tr.wall_force_z[from..].iter().sum::<f64>() / n;
            let weight = setup.state.positions.len() as f64
                * setup.scene.particle_mass()
                * setup.scene.physics.gravity_m_s2;
            vec![
                ("bed_height_m".into(), height),
                ("wall_force_z_n".into(), force),
                ("weight_n".into(), -weight),
            ]
        }
        Kind::Shaken { .. } | Kind::Coupled { .. } => {
            return Err(PeerError::Case(format!(
                "{} is a steady case: its statistics are steady::statistics of a SteadyTrace",
                case.name
            )))
        }
    })
}

/// The LIGGGHTS deck of a case: the benchmark deck's physics plus a per-frame dump of every
/// atom (17 significant digits) and, with walls, the mesh force.
pub fn deck(setup: &Setup) -> String {
    if let Some(shake) = setup.shake.filter(|s| s.coupled) {
        return crate::liggghts::deck::liggghts_preamble_with_proxy(&setup.scene)
            + &crate::liggghts::deck::liggghts_walls_for_grains(&setup.scene)
            + &steady::coupled_deck(
                &setup.scene,
                &shake,
                setup.state.positions.len() + 1,
                setup.steps,
            );
    }
    let mut d = crate::liggghts::deck::liggghts_preamble(&setup.scene);
    if setup.walls {
        d += &crate::liggghts::deck::liggghts_walls(&setup.scene);
    }
    if let Some(shake) = &setup.shake {
        return d + &steady::deck_outputs(shake, setup.steps);
    }
    let _ = write!(
        d,
        "fix integr all nve/sphere\n\
dump traj all custom {every} traj.dump id x y z vx vy vz omegax omegay omegaz\n\
dump_modify traj sort id format \"%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\"\n",
        every = setup.every
    );
    if setup.walls {
        // The mean over each block of `every` steps, printed at its end (ave/time's own file
        // output has 6 digits only).
        let _ = write!(d, "variable fz equal f_box[3]\nfix favg all ave/time 1 {e} {e} v_fz\nvariable favg equal f_favg\nfix wallforce all print {e} \"${{favg}}\" file wall_force.txt screen no title none\n", e = setup.every);
    }
    let _ = write!(
        d,
        "thermo 100000\nthermo_modify lost error norm no\nrun {}\n",
        setup.steps
    );
    d
}

/// Write a case's deck, data file and mesh into `dir`.
pub fn write(setup: &Setup, dir: &std::path::Path) -> Result<(), PeerError> {
    std::fs::create_dir_all(dir).map_err(FileError::io("cannot create", dir))?;
    let w = |name: &str, text: String| -> Result<(), PeerError> {
        let path = dir.join(name);
        Ok(std::fs::write(&path, text).map_err(FileError::io("cannot write", &path))?)
    };
    w("particles.data", data(setup))?;
    if setup.walls {
        w(
            "box.stl",
            crate::liggghts::deck::box_stl(&setup.scene, setup.state.box_z),
        )?;
    }
    w("in.case", deck(setup))
}

/// Read a LIGGGHTS case directory back into a trajectory. Errors name the file and line.
/// The frames of a LIGGGHTS dump (`id x y z vx vy vz omegax omegay omegaz`, ids 1..=n_atoms,
/// each exactly once per frame); `name` names the file in the error, `dt_s` turns steps into
/// times. Wall forces are not in the dump and are left empty.
pub fn parse_dump(
    text: &str,
    name: &str,
    n_atoms: usize,
    dt_s: f64,
) -> Result<Trajectory, PeerError> {
    let mut tr = Trajectory::default();
    let mut lines = text.lines().enumerate();
    let bad = |k: usize, what: &str| PeerError::at(name, k, what);
    while let Some((k, line)) = lines.next() {
        if line.trim() != "ITEM: TIMESTEP" {
            return Err(bad(
                k,
                &format!("expected `ITEM: TIMESTEP`, found `{line}`"),
            ));
        }
        let (k1, step) = lines
            .next()
            .ok_or_else(|| bad(k, "truncated after TIMESTEP"))?;
        let step: u64 = step
            .trim()
            .parse()
            .map_err(|_| bad(k1, "timestep is not an integer"))?;
        let mut atoms = 0usize;
        loop {
            let (k2, l) = lines
                .next()
                .ok_or_else(|| bad(k1, "truncated frame header"))?;
            if l.starts_with("ITEM: NUMBER OF ATOMS") {
                let (k3, n) = lines.next().ok_or_else(|| bad(k2, "truncated"))?;
                atoms = n
                    .trim()
                    .parse()
                    .map_err(|_| bad(k3, "atom count is not an integer"))?;
            } else if l.starts_with("ITEM: ATOMS") {
                break;
            }
        }
        if atoms != n_atoms {
            return Err(PeerError::output(
                name,
                format!("frame at step {step} has {atoms} atoms, the case {n_atoms}"),
            ));
        }
        let (mut x, mut v, mut w) = (
            vec![Vec3::zeros(); atoms],
            vec![Vec3::zeros(); atoms],
            vec![Vec3::zeros(); atoms],
        );
        let mut seen = vec![false; atoms];
        for _ in 0..atoms {
            let (k4, l) = lines.next().ok_or_else(|| bad(k1, "truncated atom rows"))?;
            let f: Vec<f64> = l
                .split_whitespace()
                .map(|c| c.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| bad(k4, "non-numeric atom row"))?;
            if f.len() != 10 {
                return Err(bad(k4, &format!("{} columns, expected 10", f.len())));
            }
            if let Some(c) = f.iter().position(|x| !x.is_finite()) {
                return Err(bad(k4, &format!("column {} is not finite", c + 1)));
            }
            if f[0].fract() != 0.0 || f[0] < 1.0 || f[0] > atoms as f64 {
                return Err(bad(
                    k4,
                    &format!("atom id {} is not one of 1..={atoms}", f[0]),
                ));
            }
            let id = f[0] as usize;
            if seen[id - 1] {
                return Err(bad(k4, &format!("atom id {id} twice in one frame")));
            }
            seen[id - 1] = true;
            x[id - 1] = Vec3::new(f[1], f[2], f[3]);
            v[id - 1] = Vec3::new(f[4], f[5], f[6]);
            w[id - 1] = Vec3::new(f[7], f[8], f[9]);
        }
        tr.t.push(step as f64 * dt_s);
        tr.x.push(x);
        tr.v.push(v);
        tr.w.push(w);
    }
    Ok(tr)
}

pub fn read(setup: &Setup, dir: &std::path::Path) -> Result<Trajectory, PeerError> {
    let path = dir.join("traj.dump");
    let text = std::fs::read_to_string(&path).map_err(FileError::io("cannot read", &path))?;
    let mut tr = parse_dump(
        &text,
        &path.display().to_string(),
        setup.state.positions.len(),
        setup.scene.run.dt_s,
    )?;
    let expected = (setup.steps / setup.every + 1) as usize;
    if tr.t.len() != expected {
        return Err(PeerError::output(
            path.display(),
            format!(
                "{} frames, expected {expected} (run incomplete?)",
                tr.t.len()
            ),
        ));
    }
    if setup.walls {
        let p = dir.join("wall_force.txt");
        let text = std::fs::read_to_string(&p).map_err(FileError::io("cannot read", &p))?;
        // One block mean per line, at steps every, 2·every, …
        let f: Vec<f64> = text
            .lines()
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| PeerError::output(p.display(), "expected one number per line"))?;
        tr.wall_force_z = std::iter::once(f64::NAN).chain(f).collect();
        tr.wall_force_z.truncate(tr.t.len());
    } else {
        tr.wall_force_z = vec![0.0; tr.t.len()];
    }
    Ok(tr)
}
