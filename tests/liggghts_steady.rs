//! Invariant: the steady-state statistics that compare chaotic runs of pdamp and LIGGGHTS
//! (issue 4 e, src/liggghts/steady.rs) measure what they say on records whose answer is known,
//! read LIGGGHTS' record file exactly or refuse it with the line named, and keep every run of
//! an ensemble through the reference file. Catches: a window that includes the transient, an
//! envelope over partial periods, a sign or box-height error in z_com, a record reader that
//! accepts garbage, an ensemble whose runs are merged or reordered.

use pdamp::liggghts::setup::Shake;
use pdamp::liggghts::steady::{self, SteadyTrace};
use proptest::prelude::*;

/// A record of a bed whose centre rises and falls as c + b sin ωt on a box at rest, with a
/// constant force and power, sampled every δt·EVERY.
fn synthetic(shake: &Shake, c: f64, b: f64, force: f64, power: f64) -> SteadyTrace {
    let step = 8.75e-8 * pdamp::liggghts::setup::EVERY as f64;
    let n = ((shake.transient_s + shake.window_s) / step).round() as usize;
    let mut r = SteadyTrace::default();
    for k in 1..=n {
        let t = k as f64 * step;
        r.t.push(t);
        // A transient that the window must not see.
        let junk = if t <= shake.transient_s { 1.0 } else { 0.0 };
        r.z_com_m.push(c + b * (shake.omega() * t).sin() + junk);
        r.force_n.push(force + 1e3 * junk);
        r.power_w.push(power + 1e3 * junk);
    }
    r
}

fn get(stats: &[(String, f64)], q: &str) -> f64 {
    stats.iter().find(|(n, _)| n == q).unwrap().1
}

#[test]
fn statistics_of_a_known_record() {
    let shake = Shake::at(14.5, 0.0);
    let (c, b) = (0.02, 0.003);
    let s = steady::statistics(&synthetic(&shake, c, b, -2.5, 0.7), &shake).unwrap();
    approx::assert_abs_diff_eq!(get(&s, "force_mean_n"), -2.5, epsilon = 1e-12);
    approx::assert_abs_diff_eq!(get(&s, "force_rms_n"), 0.0, epsilon = 1e-9);
    approx::assert_abs_diff_eq!(get(&s, "power_w"), 0.7, epsilon = 1e-12);
    // Whole periods: the mean of a sine is c, its RMS b/√2, its envelope c ± b, to the
    // sampling (2·10³ samples per period).
    approx::assert_abs_diff_eq!(get(&s, "z_com_mean_m"), c, epsilon = 1e-8);
    approx::assert_abs_diff_eq!(get(&s, "z_com_rms_m"), b / 2f64.sqrt(), epsilon = 1e-8);
    approx::assert_abs_diff_eq!(get(&s, "z_low_m"), c - b, epsilon = 1e-8);
    approx::assert_abs_diff_eq!(get(&s, "z_high_m"), c + b, epsilon = 1e-8);
}

#[test]
fn window_rule_is_whole_periods() {
    for f in [0.5, 5.5, 14.5, 21.0, 30.0] {
        let s = Shake::at(f, 0.0);
        for x in [s.transient_s * f, s.window_s * f] {
            approx::assert_abs_diff_eq!(x, x.round(), epsilon = 1e-9);
        }
        assert!(
            s.transient_s >= 0.25 && s.window_s * f >= 4.0 - 1e-9,
            "{f} Hz: {s:?}"
        );
    }
}

#[test]
fn liggghts_record_is_read_exactly_and_garbage_is_named() {
    let shake = Shake::at(21.0, 4.9e-3);
    let dt = 8.75e-8;
    let text = "200 0.0201 -87.4 54.9\n400 0.0202 -5.3 3.3\n";
    let r = steady::parse_record(text, "record.txt", &shake, dt).unwrap();
    assert_eq!(r.force_n, vec![-87.4, -5.3]);
    assert_eq!(r.power_w, vec![54.9, 3.3]);
    // z_com is returned relative to the floor A sin ωt.
    let t = 400.0 * dt;
    assert_eq!(r.z_com_m[1], 0.0202 - 4.9e-3 * (shake.omega() * t).sin());
    for bad in ["200 0.02 -87.4\n", "200 0.02 nan 1\n", "200 x -87.4 1\n"] {
        let e = steady::parse_record(bad, "record.txt", &shake, dt).unwrap_err();
        assert!(
            matches!(&e, pdamp::liggghts::PeerError::Output { name, line: Some(1), .. } if name == "record.txt"),
            "{e:?}"
        );
        assert!(e.to_string().starts_with("record.txt:1:"), "{e}");
    }
}

#[test]
fn tolerance_grows_with_both_spreads() {
    assert_eq!(steady::tolerance(2.0, 0.0, 0.0), 2e-3);
    assert!(steady::tolerance(2.0, 0.1, 0.0) > steady::tolerance(2.0, 0.0, 0.0));
    assert!(steady::tolerance(2.0, 0.1, 0.2) > steady::tolerance(2.0, 0.1, 0.0));
}

proptest! {
    #[test]
    fn ensemble_rows_round_trip(values in prop::collection::vec(prop::collection::vec(-1e6f64..1e6, 7), 1..5)) {
        let names = ["a", "b", "c", "d", "e", "f", "g"];
        let runs: Vec<Vec<(String, f64)>> = values
            .iter()
            .map(|r| names.iter().zip(r).map(|(n, v)| (n.to_string(), *v)).collect())
            .collect();
        prop_assert_eq!(steady::runs_of(&steady::ensemble_rows(&runs)).unwrap(), runs);
    }

    #[test]
    fn record_reader_never_panics(text in "\\PC{0,300}") {
        let _ = steady::parse_record(&text, "record.txt", &Shake::at(14.5, 0.03), 8.75e-8);
    }
}
