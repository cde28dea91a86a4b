//! Invariant: pdamp agrees with LIGGGHTS 3.8 on the same enclosure, contact law, time step and
//! initial state, using the reference data committed in reference/liggghts/ (made by
//! `pdamp liggghts regen` from decks pdamp writes): to round-off with LIGGGHTS' conventions,
//! and within the explained convention differences with pdamp's (src/liggghts/committed.rs).
//! The reference inputs are re-hashed from pdamp's own setup, so stale data is reported, not
//! compared. The shaken and the coupled box (chaotic) are compared by steady-state statistics
//! of three-run ensembles within their measured spread (in full with `--ignored`); by default
//! their references are checked fresh and the committed LIGGGHTS runs must show the damper
//! working. When LIGGGHTS is installed, three collisions are rerun live and must reproduce the
//! file, and the settled bed is rerun with `mpirun -np 2`.
//! Catches: a coefficient mapped wrongly (SPEC §4), a changed contact law, a changed deck or
//! initial state without regenerated reference data, a parser that misreads the dump.

use pdamp::dem::collide::{collide, Pair};
use pdamp::dem::{DemEngine, State};
use pdamp::liggghts::cases::{self, Kind};
use pdamp::liggghts::{committed, steady};
use pdamp::scene::{DampingVelocity, Scene};
use std::path::Path;
use std::sync::OnceLock;

/// The paper's bed, settled now, once per test binary: not from a cache, because the bed
/// must be this code's (settling is chaotic).
fn bed() -> &'static State {
    static BED: OnceLock<State> = OnceLock::new();
    BED.get_or_init(|| {
        pdamp::dem::prepare::settle(&Scene::paper(), |_, _| true)
            .unwrap()
            .0
    })
}

/// Whether `program` is missing from PATH; if so, say plainly which test was skipped and why.
/// Looked up with `command -v`, not run: LIGGGHTS writes `log.liggghts` into the working
/// directory whenever it starts.
fn missing(program: &str, package: &str, what: &str) -> bool {
    let missing = std::process::Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .stdout(std::process::Stdio::null())
        .status()
        .map_or(true, |s| !s.success());
    if missing {
        println!("SKIPPED {what}: `{program}` not on PATH (apt-get install -y {package})");
    }
    missing
}

/// Whether `liggghts` is missing (see [`missing`]).
fn liggghts_missing(what: &str) -> bool {
    missing("liggghts", "liggghts", what)
}

fn check(name: &str) {
    let scene = Scene::paper();
    let case = cases::find(name).unwrap();
    let bed = case.kind.needs_settled_bed().then(bed);
    let setups = cases::ensemble(&case, &scene, bed).unwrap();
    let r = committed::parse(Path::new(&format!("reference/liggghts/{name}.csv"))).unwrap();
    assert!(
        r.liggghts_version.contains("3.8.0"),
        "{}",
        r.liggghts_version
    );
    let rows = committed::compare(&case, &setups, &r).unwrap();
    assert!(!rows.is_empty());
    for row in &rows {
        assert!(
            row.pass,
            "{name} {} ({} conventions): pdamp {} ± {:e} LIGGGHTS {} ± {:e} differ by {:e} > {:e}",
            row.quantity,
            row.conventions,
            row.pdamp,
            row.pdamp_spread,
            row.liggghts,
            row.liggghts_spread,
            row.difference,
            row.tolerance
        );
    }
    if case.kind == Kind::SettledBed {
        // The floor carries the weight: mean wall force within 1 % of −N m g in both codes.
        let weight = r.values.iter().find(|(q, _)| q == "weight_n").unwrap().1;
        for row in rows.iter().filter(|r| r.quantity == "wall_force_z_n") {
            for f in [row.pdamp, row.liggghts] {
                assert!(
                    (f - weight).abs() < 0.01 * weight.abs(),
                    "wall force {f} vs weight {weight}"
                );
            }
        }
    }
}

#[test]
fn head_on_pp() {
    for s in cases::SPEEDS {
        check(&format!("pp-{s}"));
    }
}

#[test]
fn head_on_pw() {
    for s in cases::SPEEDS {
        check(&format!("pw-{s}"));
    }
}

#[test]
fn oblique_and_sliding() {
    check("oblique");
    check("sliding");
}

#[test]
fn settled_bed() {
    check("settled-bed");
}

/// Case e in the default run, without running it: the committed shaken-box references were
/// made from exactly the decks and data files pdamp writes now (input hash), so the full
/// comparison below still compares the same runs. (A one-run pdamp check against LIGGGHTS'
/// ensemble with pdamp's spread taken equal to LIGGGHTS' was tried and failed: three runs
/// measured the 21 Hz power's spread as 0.0048 W in LIGGGHTS and ≈ 0.04 W in pdamp, so one
/// code's spread cannot stand in for the other's; only the full comparison is sound.)
#[test]
fn shaken_box_references_are_fresh() {
    for (f, _) in cases::SHAKEN {
        fresh_ensemble(&format!("shaken-{f}"));
    }
}

/// The runs of the committed reference of steady case `name`, after checking that it was made
/// from exactly the decks pdamp writes now (input hash) and holds a whole ensemble.
fn fresh_ensemble(name: &str) -> Vec<Vec<(String, f64)>> {
    let case = cases::find(name).unwrap();
    let setups = cases::ensemble(&case, &Scene::paper(), Some(bed())).unwrap();
    let r = committed::parse(Path::new(&format!("reference/liggghts/{name}.csv"))).unwrap();
    committed::check_fresh(&case, &setups, &r).unwrap();
    let runs = steady::runs_of(&r.values).unwrap();
    assert_eq!(runs.len(), steady::ENSEMBLE, "{name}");
    runs
}

/// Case e in full: both codes' three-run ensembles at 5.5 (the resting bed, 0.64 g), 14.5
/// (chaotic) and 21 Hz agree within the tolerance made of both measured spreads (measured
/// passing; see reference/liggghts/README.md). Nine pdamp runs, ≈ 25
/// core-minutes: run with
/// `cargo test --release --test liggghts_reference -- --ignored`.
#[test]
#[ignore]
fn shaken_box_ensembles_agree_within_their_measured_spreads() {
    check("shaken-5.5");
    check("shaken-14.5");
    check("shaken-21");
}

/// Case f's proxy atom, validated on the empty box: LIGGGHTS' X agrees with pdamp's and with
/// eq. 4 within 1e-4 at 10 and 15 Hz (the compare rows include eq. 4).
#[test]
fn coupled_empty_box_proxy_matches_eq4() {
    check("coupled-empty-10");
    check("coupled-empty-15");
}

/// Case f with grains, in the default run from the committed data: the coupled-15 reference
/// was made from exactly the decks pdamp writes now, and in every LIGGGHTS run the grains
/// hold the box's steady amplitude X below half the empty box's (issue 4: about 0.032 m
/// against 0.115 m): the damper works in LIGGGHTS too. pdamp's side is compared in
/// `coupled_box_ensembles_agree_within_their_measured_spreads`.
#[test]
fn coupled_box_reference_is_fresh_and_the_grains_damp_it() {
    let runs = fresh_ensemble("coupled-15");
    let x_of = |values: &[(String, f64)]| values.iter().find(|(q, _)| q == "x_m").unwrap().1;
    let empty = x_of(
        &committed::parse(Path::new("reference/liggghts/coupled-empty-15.csv"))
            .unwrap()
            .values,
    );
    for run in &runs {
        let x = x_of(run);
        assert!(
            x > 0.0 && x < 0.5 * empty,
            "LIGGGHTS coupled-15: X = {x} m with grains, {empty} m empty"
        );
    }
}

/// Case f in full: pdamp's three-run ensemble of the coupled box at 15 Hz agrees with
/// LIGGGHTS' in X, box force, z_com, envelope and power within both measured spreads. Three
/// pdamp runs of 2 s, ≈ 17 core-minutes: run with
/// `cargo test --release --test liggghts_reference -- --ignored`.
#[test]
#[ignore]
fn coupled_box_ensembles_agree_within_their_measured_spreads() {
    check("coupled-15");
}

/// The explanation of the contact-time difference, tested: pdamp's `half-step` mode
/// reproduces LIGGGHTS bit for bit (above), and its contact durations differ from pdamp's
/// predicted-velocity ones by a first-order term that halves with δt.
#[test]
fn half_step_contact_time_difference_is_first_order() {
    let scene = Scene::paper();
    let mut half = scene.clone();
    half.contact.damping_velocity = DampingVelocity::HalfStep;
    for pair in [Pair::Pp, Pair::Pw] {
        let gap = |dt: f64| {
            collide(&scene, pair, 1.0, dt).unwrap().contact_time
                - collide(&half, pair, 1.0, dt).unwrap().contact_time
        };
        let (g1, g2) = (gap(8.75e-8), gap(4.375e-8));
        let ratio = g1 / g2;
        assert!(
            g1 > 0.0 && (1.7..2.3).contains(&ratio),
            "{pair:?}: {g1:e} then {g2:e} (ratio {ratio})"
        );
    }
}

#[test]
fn live_liggghts_reproduces_the_committed_reference() {
    if liggghts_missing(
        "live LIGGGHTS comparison (the committed reference data were still checked)",
    ) {
        return;
    }
    let scene = Scene::paper();
    for name in ["pp-1", "pw-0.3", "oblique"] {
        let case = cases::find(name).unwrap();
        let setup = cases::setup(&case, &scene, None).unwrap();
        let dir = std::env::temp_dir().join(format!("pdamp-live-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        cases::write(&setup, &dir).unwrap();
        pdamp::liggghts::runner::run(pdamp::liggghts::Peer::Liggghts, &dir, "in.case").unwrap();
        let live = cases::evaluate(&case, &setup, &cases::read(&setup, &dir).unwrap()).unwrap();
        let committed =
            committed::parse(Path::new(&format!("reference/liggghts/{name}.csv"))).unwrap();
        assert_eq!(
            live, committed.values,
            "{name}: live LIGGGHTS differs from the committed reference"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// The coupled deck's proxy feels this step's grain force, and LIGGGHTS' set-up step is the
/// only other difference: over the first 20 steps of `coupled-15` the box-height difference
/// between LIGGGHTS and pdamp (LIGGGHTS' conventions) grows by the same amount every step, the
/// constant velocity offset of one wrong half kick at t = 0 (LIGGGHTS' walls at rest at set-up;
/// reference/liggghts/README.md). The `f_box[3]` coupling, one step late, made every later
/// increment 4.4 times the first, far off the line; this test fails on it (checked).
#[test]
fn live_liggghts_coupled_proxy_has_no_lag() {
    if liggghts_missing("live coupled-proxy check") {
        return;
    }
    const STEPS: usize = 20;
    let scene = Scene::paper();
    let case = cases::find("coupled-15").unwrap();
    let setup = cases::ensemble(&case, &scene, Some(bed()))
        .unwrap()
        .remove(0);
    let dir = std::env::temp_dir().join(format!("pdamp-live-proxy-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    cases::write(&setup, &dir).unwrap();
    // The same deck, recording every step for STEPS steps.
    let deck = std::fs::read_to_string(dir.join("in.case")).unwrap();
    let every = format!("{}", pdamp::liggghts::setup::EVERY);
    let deck: String = deck
        .lines()
        .map(|l| {
            if l.starts_with("run ") {
                format!("run {STEPS}")
            } else {
                l.replace(&format!("ave/time 1 {every} {every}"), "ave/time 1 1 1")
                    .replace(&format!("print {every} "), "print 1 ")
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("in.case"), deck + "\n").unwrap();
    pdamp::liggghts::runner::run(pdamp::liggghts::Peer::Liggghts, &dir, "in.case").unwrap();
    let record = std::fs::read_to_string(dir.join("record.txt")).unwrap();
    let liggghts: Vec<f64> = record
        .lines()
        .map(|l| l.split_whitespace().last().unwrap().parse().unwrap())
        .collect();
    assert_eq!(liggghts.len(), STEPS, "{record}");
    let scene = pdamp::liggghts::setup::with_conventions(
        &setup.scene,
        pdamp::liggghts::setup::Conventions::Liggghts,
    );
    let mut engine = pdamp::dem::ReferenceEngine::new(&scene, setup.state.clone()).unwrap();
    let mut gap = vec![0.0];
    for z in &liggghts {
        engine.step().unwrap();
        gap.push(engine.state.box_z - z);
    }
    // A straight line through the origin, to a tenth of a step's growth: LIGGGHTS prints 15
    // significant digits, 1e-16 m of a 0.05 m height, ≈ 2 % of one step's growth.
    let slope = gap[STEPS] / STEPS as f64;
    assert!(
        slope.abs() > 1e-16,
        "no set-up difference at all: {slope:e} m per step"
    );
    for (n, g) in gap.iter().enumerate() {
        assert!(
            (g - n as f64 * slope).abs() < 0.1 * slope.abs(),
            "box-height gap {g:e} m at step {n}, off the line {slope:e} m per step: {gap:?}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The path for scenes too large for one process: the settled bed in the paper's box run by
/// `mpirun -np 2` reproduces the committed serial reference within the case's 1 %, and the
/// two processes really ran (LIGGGHTS' own "on 2 procs").
#[test]
fn live_liggghts_mpi_reproduces_the_settled_bed() {
    for (program, package) in [("liggghts", "liggghts"), ("mpirun", "openmpi-bin")] {
        if missing(program, package, "live MPI comparison") {
            return;
        }
    }
    let scene = Scene::paper();
    let case = cases::find("settled-bed").unwrap();
    let setup = cases::setup(&case, &scene, Some(bed())).unwrap();
    let dir = std::env::temp_dir().join(format!("pdamp-live-mpi-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    cases::write(&setup, &dir).unwrap();
    let log = pdamp::liggghts::runner::run_np(pdamp::liggghts::Peer::Liggghts, &dir, "in.case", 2)
        .unwrap();
    assert!(
        log.lines()
            .any(|l| l.starts_with("Loop time of") && l.contains(" on 2 procs")),
        "LIGGGHTS did not report two processes:\n{log}"
    );
    let live = cases::evaluate(&case, &setup, &cases::read(&setup, &dir).unwrap()).unwrap();
    let committed = committed::parse(Path::new("reference/liggghts/settled-bed.csv")).unwrap();
    for ((q, l), (_, c)) in live.iter().zip(&committed.values) {
        assert!(
            (l - c).abs() <= 0.01 * c.abs(),
            "settled bed {q}: mpirun -np 2 gives {l}, the serial reference {c}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
