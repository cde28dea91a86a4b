//! Invariant: pdamp agrees with LIGGGHTS 3.8 on the same enclosure, contact law, time step and
//! initial state, using the reference data committed in reference/liggghts/ (made by
//! `pdamp liggghts regen` from decks pdamp writes): to round-off with LIGGGHTS' conventions,
//! and within the explained convention differences with pdamp's (src/liggghts/reference.rs).
//! The reference inputs are re-hashed from pdamp's own setup, so stale data is reported, not
//! compared. The shaken box (chaotic) is compared by steady-state statistics of three-run
//! ensembles within their measured spread. When LIGGGHTS is installed, three collisions are
//! rerun live and must reproduce the file, and the settled bed is rerun with `mpirun -np 2`.
//! Catches: a coefficient mapped wrongly (SPEC §4), a changed contact law, a changed deck or
//! initial state without regenerated reference data, a parser that misreads the dump.

use pdamp::dem::collide::{collide, Pair};
use pdamp::dem::State;
use pdamp::liggghts::cases::{self, Kind};
use pdamp::liggghts::{reference, steady};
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

fn check(name: &str) {
    let scene = Scene::paper();
    let case = cases::find(name).unwrap();
    let bed = case.kind.needs_settled_bed().then(bed);
    let setups = cases::ensemble(&case, &scene, bed).unwrap();
    let r = reference::parse(Path::new(&format!("reference/liggghts/{name}.csv"))).unwrap();
    assert!(
        r.liggghts_version.contains("3.8.0"),
        "{}",
        r.liggghts_version
    );
    let rows = reference::compare(&case, &setups, &r).unwrap();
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
    let scene = Scene::paper();
    for (f, _) in cases::SHAKEN {
        let name = format!("shaken-{f}");
        let case = cases::find(&name).unwrap();
        let setups = cases::ensemble(&case, &scene, Some(bed())).unwrap();
        let r = reference::parse(Path::new(&format!("reference/liggghts/{name}.csv"))).unwrap();
        reference::check_fresh(&case, &setups, &r).unwrap();
        assert_eq!(steady::runs_of(&r.values).unwrap().len(), steady::ENSEMBLE);
    }
}

/// Case e in full: both codes' three-run ensembles at 5.5 (the resting bed, 0.64 g), 14.5
/// (chaotic) and 21 Hz agree within the tolerance made of both measured spreads (14.5 and
/// 21 Hz measured passing; see reference/liggghts/README.md). Nine pdamp runs, ≈ 25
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
    if std::process::Command::new("liggghts")
        .arg("-h")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_err()
    {
        println!("SKIPPED live LIGGGHTS comparison: `liggghts` not on PATH (apt-get install -y liggghts); the committed reference data were still checked");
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
            reference::parse(Path::new(&format!("reference/liggghts/{name}.csv"))).unwrap();
        assert_eq!(
            live, committed.values,
            "{name}: live LIGGGHTS differs from the committed reference"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// The path for scenes too large for one process: the settled bed in the paper's box run by
/// `mpirun -np 2` reproduces the committed serial reference within the case's 1 %, and the
/// two processes really ran (LIGGGHTS' own "on 2 procs").
#[test]
fn live_liggghts_mpi_reproduces_the_settled_bed() {
    for (program, package) in [("liggghts", "liggghts"), ("mpirun", "openmpi-bin")] {
        if std::process::Command::new("sh")
            .args(["-c", &format!("command -v {program}")])
            .stdout(std::process::Stdio::null())
            .status()
            .map_or(true, |s| !s.success())
        {
            println!("SKIPPED live MPI comparison: `{program}` not on PATH (apt-get install -y {package})");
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
    let committed = reference::parse(Path::new("reference/liggghts/settled-bed.csv")).unwrap();
    for ((q, l), (_, c)) in live.iter().zip(&committed.values) {
        assert!(
            (l - c).abs() <= 0.01 * c.abs(),
            "settled bed {q}: mpirun -np 2 gives {l}, the serial reference {c}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
