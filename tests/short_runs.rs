//! Invariant (issue 37, items 2–3): every (frequency, duration, transient, output interval)
//! that pdamp's options accept ends in a row of the analysis — a regime, or "undecided" with
//! the reason — never a failed analysis; what they do not accept is refused before the run with
//! exit 2, naming the option and the bound: a window too short for the analysis, a forcing
//! period of fewer than 100 steps or 8 output intervals, a duration shorter than one step, an
//! amplitude whose impacts would press grains past the overlap guard. A frequency that did
//! fail is reported as failed, with its message, not as "not started".
//! Catches: a short window that passes the options and then fails the analysis (the
//! first-harmonic fit of a half holding one sample), a refusal that names no option, a failure
//! forgotten by the next run.

use pdamp::analysis::response::{analyse, check_window, RunSeries, Setting};
use pdamp::dem::stability::{check_duration, check_forcing};
use proptest::prelude::*;
use std::process::Command;

/// What the options accept, as `pdamp sweep` checks it before running.
fn accepted(f: f64, duration: f64, transient: f64, h: f64) -> bool {
    let mut s = pdamp::scene::Scene::paper();
    s.excitation.frequency_hz = f;
    s.run.duration_s = duration;
    s.run.output_interval_s = h;
    s.validate().is_ok()
        && transient < duration
        && check_duration(&s).is_ok()
        && check_forcing(&s).is_ok()
        && check_window(f, duration, transient, h).is_ok()
}

/// A run's series sampled every h: a box and a bed moving at f, with a little of 2f.
fn series(f: f64, duration: f64, h: f64) -> RunSeries {
    let n = (duration / h).floor() as usize + 1;
    let w = 2.0 * std::f64::consts::PI * f;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * h).collect();
    let z: Vec<f64> = t.iter().map(|t| 4e-3 * (w * t).cos()).collect();
    RunSeries {
        z_com: t
            .iter()
            .map(|t| 0.02 + 3e-3 * (w * t + 0.3).cos() + 2e-4 * (2.0 * w * t).sin())
            .collect(),
        v_com: t.iter().map(|t| -3e-3 * w * (w * t + 0.3).sin()).collect(),
        floor_contacts: t
            .iter()
            .map(|t| if (w * t).cos() > 0.0 { 40.0 } else { 0.0 })
            .collect(),
        ceiling_contacts: vec![0.0; n],
        grain_dissipated_j: t.iter().map(|t| 0.01 * t).collect(),
        f_part: z.iter().map(|z| -0.2 * w * w * z).collect(),
        z,
        t,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// Tiny and odd values: durations of a fraction of a period to a few periods, transients
    /// from 0 to the duration, output intervals from a thousandth of a period to past an
    /// eighth of it.
    #[test]
    fn whatever_the_options_accept_ends_in_a_row(
        f in 0.5f64..400.0,
        periods in prop_oneof![Just(0.5), Just(1.0), Just(1.01), Just(2.0), 0.05f64..6.0],
        at in prop_oneof![Just(0.0), Just(0.5), Just(1.0), Just(0.999), 0.0f64..1.0],
        per_sample in prop_oneof![Just(8.0), Just(8.5), 2.0f64..1000.0, 100.0f64..4000.0],
    ) {
        let duration = periods / f;
        let transient = at * duration;
        let h = 1.0 / (f * per_sample);
        if accepted(f, duration, transient, h) {
            let set = Setting { frequency_hz: f, transient_s: transient, stiffness_n_m: 21_500.0 };
            let r = analyse(&series(f, duration, h), &set);
            prop_assert!(r.is_ok(), "accepted f = {f}, duration {duration}, transient \
                {transient}, h {h}, but the analysis failed: {:?}", r.err());
        } else if let Err(e) = check_window(f, duration, transient, h) {
            let e = match e {
                pdamp::analysis::AnalysisError::Input(m) => m,
                other => panic!("{other:?}"),
            };
            prop_assert!(e.contains("--duration") && e.contains("--transient"), "{e}");
        }
    }
}

fn pdamp(args: &[&str]) -> (Option<i32>, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_pdamp"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn absurd_physics_is_refused_before_the_run_naming_the_key() {
    let dir = std::env::temp_dir().join(format!("pdamp-short-{}", std::process::id()));
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    let big = dir.join("big.toml");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        &big,
        pdamp::scene::PAPER_SCENE.replace("amplitude_m = 0.0045 ", "amplitude_m = 0.45 "),
    )
    .unwrap();
    let big = big.to_str().unwrap();
    for (args, key) in [
        (
            vec!["run", "--freq", "1e9", "--duration", "0.001"],
            "excitation.frequency_hz",
        ),
        (
            vec!["run", "--freq", "1000", "--duration", "0.001"],
            "output intervals",
        ),
        (vec!["run", "--duration", "1e-8"], "run.duration_s"),
        (
            vec!["run", big, "--duration", "0.001"],
            "excitation.amplitude_m",
        ),
        (
            vec!["sweep", "--freqs", "10,1e9", "--duration", "0.1"],
            "1000000000 Hz",
        ),
        (
            vec![
                "sweep",
                "--freqs",
                "10",
                "--duration",
                "0.1",
                "--transient",
                "0.09",
            ],
            "--transient",
        ),
        (vec!["gap-scan", "--duration", "0.01"], "--duration"),
        (vec!["twins", "--freq", "1e9"], "excitation.frequency_hz"),
    ] {
        let mut all = args.clone();
        all.extend(["--out", out]);
        let (code, _, err) = pdamp(&all);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(key), "{args:?} should name {key}: {err}");
        assert!(
            !std::path::Path::new(out).exists(),
            "{args:?} wrote before refusing"
        );
    }
    // --force turns the amplitude refusal into a warning (the run's own guard then stops it).
    let (_, _, err) = pdamp(&["run", big, "--duration", "1e-5", "--force", "--out", out]);
    assert!(
        err.contains("warning (--force)") && err.contains("excitation.amplitude_m"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The command: one forcing period at 10 Hz gives a row, and a failure recorded in a
/// frequency's partial directory is reported as failed by the next look, with its message.
#[test]
fn one_period_ends_in_a_row_and_a_failure_is_reported_as_failed() {
    let dir = std::env::temp_dir().join(format!("pdamp-short-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("D");
    let cache = dir.join("cache");
    let (o, c) = (out.to_str().unwrap(), cache.to_str().unwrap());
    let args = [
        "sweep",
        "--freqs",
        "10,12",
        "--duration",
        "0.1",
        "--no-figures",
        "--out",
        o,
        "--cache",
        c,
    ];
    let (code, stdout, err) = pdamp(&args);
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("FAILED"), "{err}");
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(
        csv.lines()
            .filter(|l| l.starts_with("10,") || l.starts_with("12,"))
            .count(),
        2,
        "{csv}\n{stdout}"
    );

    // 12 Hz as a failed run leaves it: no analysis, a partial directory with the reason.
    std::fs::remove_dir_all(out.join("f-012.000Hz")).unwrap();
    let partial = out.join("f-012.000Hz.partial");
    std::fs::create_dir_all(&partial).unwrap();
    std::fs::write(
        partial.join(pdamp::study::sweep::FAILED_FILE),
        "analysis: boom\n",
    )
    .unwrap();
    let said = || {
        let (_, stdout, err) = pdamp(&["sweep", "collect", o]);
        stdout + &err
    };
    let text = said();
    assert!(text.contains("12 Hz: FAILED: analysis: boom"), "{text}");
    std::fs::remove_file(partial.join(pdamp::study::sweep::FAILED_FILE)).unwrap();
    let text = said();
    assert!(text.contains("12 Hz: started, not finished"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
