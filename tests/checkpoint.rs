//! Invariant: a run continued from its checkpoint writes the same bytes as a run that was never
//! stopped (issue 6, item 2), whether it was stopped by a signal or killed with SIGKILL between
//! checkpoints; a damaged checkpoint is refused, never resumed from.
//! Catches: forces re-evaluated at the resume with the wrong velocities, ledger sums restarted
//! from zero, rows written after the checkpoint left in the file, statistics of the second half
//! lost, a checkpoint half-written when the process died.

mod support;
use support::{pdamp, succeeds};

use pdamp::io::checkpoint::CheckpointError;
use pdamp::study::error::Error;
use pdamp::study::run::{resume, run, RunOptions};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pdamp-ckpt-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn physics(summary: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(summary).unwrap()).unwrap();
    let o = v.as_object_mut().unwrap();
    for k in [
        "wall_time_s",
        "particle_steps_per_s",
        "resumed_from_step",
        "settled_from_cache",
    ] {
        o.remove(k);
    }
    v
}

#[test]
fn an_interrupted_run_resumes_bit_identically() {
    // Conformance suite: each engine keeps its own bit-identical resume (issue 18).
    for kind in support::engines() {
        resumes_bit_identically(kind);
    }
}

fn resumes_bit_identically(kind: pdamp::scene::EngineKind) {
    let name = |n: &str| format!("{n}-{}", kind.name());
    let mut scene = support::with_engine(&support::small_scene(60), kind);
    scene.primary.motion = pdamp::scene::Motion::Coupled;
    scene.run.duration_s = 0.012;
    scene.run.output_interval_s = 2e-4;
    let opts = |d: &Path| RunOptions {
        out_dir: d.to_path_buf(),
        checkpoint_every_s: Some(0.003),
        ..Default::default()
    };
    let start = || pdamp::dem::prepare::start_state(&scene, &pdamp::dem::prepare::fill(&scene));
    let whole = temp(&name("whole"));
    let s = run(
        &scene,
        start(),
        None,
        &opts(&whole),
        &AtomicBool::new(false),
    )
    .unwrap();
    assert!(s.complete, "{:?}", s.stopped_because);
    assert!(
        !whole.join("checkpoint.json").exists(),
        "a complete run keeps no checkpoint"
    );

    // Stopped at its first sample by an interrupt, then resumed, interrupted, resumed again.
    let parts = temp(&name("parts"));
    let s = run(&scene, start(), None, &opts(&parts), &AtomicBool::new(true)).unwrap();
    assert!(!s.complete);
    assert!(s.stopped_because.as_deref().unwrap().contains("--resume"));
    let s = resume(&parts, &RunOptions::default(), &AtomicBool::new(true)).unwrap();
    assert!(!s.complete);
    // Rows written after the checkpoint by a process that then died: cut on resume.
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(parts.join("series.csv"))
        .unwrap();
    std::io::Write::write_all(&mut f, b"0.5,1.25,3").unwrap();
    let s = resume(&parts, &RunOptions::default(), &AtomicBool::new(false)).unwrap();
    assert!(s.complete, "{:?}", s.stopped_because);
    assert!(s.resumed_from_step.unwrap() > 0);

    let a = std::fs::read(whole.join("series.csv")).unwrap();
    let b = std::fs::read(parts.join("series.csv")).unwrap();
    assert!(a.len() > 3000);
    assert!(
        a == b,
        "the resumed series differs from the uninterrupted one"
    );
    assert_eq!(
        physics(&whole.join("summary.json")),
        physics(&parts.join("summary.json"))
    );
}

/// A run of `n` grains with checkpoints, stopped by the interrupt at its first sample, so that
/// its checkpoint stays; its directory.
fn interrupted_run(n: usize, name: &str) -> PathBuf {
    let mut scene = support::small_scene(n);
    scene.run.duration_s = 0.01;
    let d = temp(name);
    let state = pdamp::dem::prepare::start_state(&scene, &pdamp::dem::prepare::fill(&scene));
    let o = RunOptions {
        out_dir: d.clone(),
        checkpoint_every_s: Some(0.002),
        ..Default::default()
    };
    run(&scene, state, None, &o, &AtomicBool::new(true)).unwrap();
    d
}

#[test]
fn a_damaged_checkpoint_is_refused() {
    let d = interrupted_run(30, "damaged");
    let path = d.join("checkpoint.json");
    let text = std::fs::read_to_string(&path).unwrap();
    // One digit of one number changed: still JSON, no longer the checkpoint that was written.
    let from = text.find("\"step\":").unwrap() + 7;
    let at = from + text[from..].find(|c: char| !c.is_ascii_digit()).unwrap() - 1;
    let mut bytes = text.into_bytes();
    bytes[at] = if bytes[at] == b'1' { b'2' } else { b'1' };
    std::fs::write(&path, &bytes).unwrap();
    // Each refusal is of its kind, and its message says why.
    let damaged = |e: Error| match e {
        Error::Checkpoint(CheckpointError::Damaged { what, .. }) => what,
        other => panic!("{other:?}"),
    };
    let e = damaged(resume(&d, &RunOptions::default(), &AtomicBool::new(false)).unwrap_err());
    assert!(e.contains("checksum"), "{e}");
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = damaged(resume(&d, &RunOptions::default(), &AtomicBool::new(false)).unwrap_err());
    assert!(e.contains("not a pdamp checkpoint"), "{e}");
    let e = resume(
        &temp("none"),
        &RunOptions::default(),
        &AtomicBool::new(false),
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::Checkpoint(CheckpointError::Missing { .. })),
        "{e:?}"
    );
    assert!(e.to_string().contains("--checkpoint-every"), "{e}");
}

/// SIGKILL between checkpoints: the rows after the last checkpoint are lost and redone.
#[test]
fn a_run_killed_with_sigkill_resumes_bit_identically() {
    let d = temp("kill");
    let scene = d.join("small.toml");
    std::fs::write(
        &scene,
        pdamp::scene::PAPER_SCENE
            .replace("count = 250", "count = 40")
            .replace("output_interval_s = 2.5e-4", "output_interval_s = 1e-4"),
    )
    .unwrap();
    let args = |out: &str| {
        let mut c = pdamp();
        c.args([
            "run",
            scene.to_str().unwrap(),
            "--duration",
            "0.04",
            "--freq",
            "12",
        ])
        .args(["--checkpoint-every", "0.004", "--out"])
        .arg(d.join(out))
        .arg("--cache")
        .arg(d.join("cache"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
        c
    };
    assert!(args("whole").status().unwrap().success());
    let mut child = args("killed").spawn().unwrap();
    let cp = d.join("killed/checkpoint.json");
    let started = std::time::Instant::now();
    while !cp.exists() {
        assert!(
            started.elapsed().as_secs() < 300,
            "no checkpoint was written"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(150));
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert!(
        !status.success(),
        "the run ended before it could be killed; make it longer"
    );
    let summary = std::fs::read_to_string(d.join("killed/summary.json")).unwrap();
    assert!(summary.contains("\"complete\": false"), "{summary}");
    succeeds(pdamp().args(["run", "--resume"]).arg(d.join("killed")));
    let a = std::fs::read(d.join("whole/series.csv")).unwrap();
    let b = std::fs::read(d.join("killed/series.csv")).unwrap();
    assert!(a == b, "the series resumed after SIGKILL differs");
    assert_eq!(
        physics(&d.join("whole/summary.json")),
        physics(&d.join("killed/summary.json"))
    );
}

/// Cut at every 1/16 of its length, and one byte flipped at 64 places: every damaged checkpoint
/// is refused with a message naming the file, or, where a flipped last digit rounds to the same
/// double, reads back as exactly the checkpoint that was written (issue 8, item 3).
#[test]
fn every_cut_and_every_flip_of_a_checkpoint_is_caught() {
    let d = interrupted_run(20, "cut-flip");
    let text = std::fs::read_to_string(d.join("checkpoint.json")).unwrap();
    let good = pdamp::io::checkpoint::parse(&text, "cp.json").unwrap();
    let same = |cp: &pdamp::io::checkpoint::Checkpoint| {
        serde_json::to_string(cp).unwrap() == serde_json::to_string(&good).unwrap()
    };
    for k in 0..16 {
        let cut = &text[..text.len() * k / 16];
        let e = pdamp::io::checkpoint::parse(cut, "cp.json").unwrap_err();
        assert!(
            matches!(e, pdamp::io::checkpoint::CheckpointError::Damaged { .. }),
            "cut at {k}/16: {e:?}"
        );
        assert!(e.to_string().starts_with("cp.json"), "cut at {k}/16: {e}");
    }
    let (mut refused, mut same_value) = (0, 0);
    for k in 0..64 {
        let at = text.len() * k / 64 + 7;
        let mut bytes = text.clone().into_bytes();
        bytes[at] ^= 0x01;
        let Ok(flipped) = String::from_utf8(bytes) else {
            continue;
        };
        match pdamp::io::checkpoint::parse(&flipped, "cp.json") {
            Err(e) => {
                assert!(e.to_string().starts_with("cp.json"), "flip at {at}: {e}");
                refused += 1;
            }
            Ok(cp) => {
                assert!(
                    same(&cp),
                    "flip at byte {at} was read as another checkpoint"
                );
                same_value += 1;
            }
        }
    }
    assert!(refused >= 56, "{refused} refused, {same_value} harmless");
}
