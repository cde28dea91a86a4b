//! Invariant: pdamp agrees with LIGGGHTS 3.8 on the same enclosure, contact law, time step and
//! initial state, using the reference data committed in reference/liggghts/ (made by
//! `pdamp liggghts regen` from decks pdamp writes): to round-off with LIGGGHTS' conventions,
//! and within the explained convention differences with pdamp's (src/liggghts/reference.rs).
//! The reference inputs are re-hashed from pdamp's own setup, so stale data is reported, not
//! compared. When LIGGGHTS is installed, one case is rerun live and must reproduce the file.
//! Catches: a coefficient mapped wrongly (SPEC §4), a changed contact law, a changed deck or
//! initial state without regenerated reference data, a parser that misreads the dump.

use pdamp::dem::collide::{collide, Pair};
use pdamp::liggghts::cases::{self, Kind};
use pdamp::liggghts::reference;
use pdamp::scene::{DampingVelocity, Scene};
use std::path::Path;

fn check(name: &str) {
    let scene = Scene::paper();
    let case = cases::find(name).unwrap();
    // Settled now, not from a cache: the bed must be this code's (settling is chaotic).
    let bed = (case.kind == Kind::SettledBed)
        .then(|| pdamp::dem::prepare::settle(&scene, |_, _| true).unwrap().0);
    let setup = cases::setup(&case, &scene, bed.as_ref()).unwrap();
    let r = reference::parse(Path::new(&format!("reference/liggghts/{name}.csv"))).unwrap();
    assert!(
        r.liggghts_version.contains("3.8.0"),
        "{}",
        r.liggghts_version
    );
    let rows = reference::compare(&case, &setup, &r).unwrap();
    assert!(!rows.is_empty());
    for row in &rows {
        assert!(
            row.pass,
            "{name} {} ({} conventions): pdamp {} LIGGGHTS {} differ by {:e} > {:e}",
            row.quantity, row.conventions, row.pdamp, row.liggghts, row.difference, row.tolerance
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
