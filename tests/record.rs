//! Invariant: a run's compact record (issue 16) holds what its analysis reads: the record a
//! run writes as it goes equals the one compacted afterwards from its series.csv, so both give
//! the same analysis; and a run that keeps only the record, stopped and moved to another
//! directory (as a partial run committed on one machine and resumed on another), ends with the
//! same bytes as a run never stopped.
//! Catches: an online accumulator that drifts from the offline one (a period boundary, a
//! section point or an impact attributed differently), recorder state lost or doubled at a
//! checkpoint, record rows written after the checkpoint kept on resume, absolute paths in a
//! checkpoint; a record of the older format 2 (with a resampled z column) that `pdamp upgrade`
//! converts to other bytes than this pdamp writes, or whose checkpoint then points at another
//! row, so that the resumed run differs from one never stopped.

mod support;

use pdamp::analysis::response::{analyse_record, Setting};
use pdamp::io::record;
use pdamp::scene::{Motion, Scene};
use pdamp::study::run::{resume, run, RunOptions};
use pdamp::study::sweep::compact_series;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pdamp-record-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// 60 grains in the coupled box at 40 Hz: 12 forcing periods, 125 samples each, with floor
/// and ceiling impacts.
fn scene() -> Scene {
    let mut s = support::small_scene(60);
    s.primary.motion = Motion::Coupled;
    s.excitation.frequency_hz = 40.0;
    s.run.dt_s = 1.75e-7;
    s.run.duration_s = 0.3;
    s.run.output_interval_s = 2e-4;
    s
}

fn start(s: &Scene) -> pdamp::dem::State {
    pdamp::dem::prepare::start_state(s, &pdamp::dem::prepare::fill(s))
}

const FILES: [&str; 4] = [
    record::PERIODS_FILE,
    record::RESAMPLED_FILE,
    record::TAIL_FILE,
    record::HEADER_FILE,
];

#[test]
fn a_run_analyses_the_same_from_its_series_and_from_its_record() {
    let s = scene();
    let d = temp("full");
    let o = RunOptions {
        out_dir: d.clone(),
        ..Default::default()
    };
    let summary = run(&s, start(&s), None, &o, &AtomicBool::new(false)).unwrap();
    assert!(summary.complete, "{:?}", summary.stopped_because);
    let online = record::read(&d).unwrap();
    let offline = compact_series(&d, &s).unwrap();
    // Debug text: NaN (a section point after the run's end) compares equal to itself there.
    assert_eq!(format!("{online:?}"), format!("{offline:?}"));
    assert_eq!(
        online.periods.len(),
        13,
        "12 whole periods and the last sample's"
    );
    let impacts: u32 = online.periods.iter().map(|p| p.floor_impacts).sum();
    assert!(impacts > 0, "the test should see the bed land");
    let set = Setting {
        frequency_hz: 40.0,
        transient_s: 0.1,
        stiffness_n_m: s.primary.stiffness_n_m,
    };
    let a = serde_json::to_string(&analyse_record(&online, &set).unwrap()).unwrap();
    let b = serde_json::to_string(&analyse_record(&offline, &set).unwrap()).unwrap();
    assert_eq!(a, b);
    // What makes it compact: the record is a small part of the series.
    let size = |n: &str| std::fs::metadata(d.join(n)).unwrap().len();
    let rec: u64 = FILES.iter().map(|n| size(n)).sum();
    assert!(
        rec * 3 < size("series.csv"),
        "record {rec} B, series {} B",
        size("series.csv")
    );
}

fn files(d: &Path) -> Vec<Vec<u8>> {
    FILES
        .iter()
        .map(|n| std::fs::read(d.join(n)).unwrap())
        .collect()
}

fn record_only(d: &Path, steps: Option<Arc<AtomicU64>>) -> RunOptions {
    RunOptions {
        out_dir: d.to_path_buf(),
        checkpoint_every_s: Some(0.04),
        record_only: true,
        step_counter: steps,
        ..Default::default()
    }
}

/// The scene run whole into a new directory `name`, keeping only its record.
fn whole_run(s: &Scene, name: &str) -> PathBuf {
    let whole = temp(name);
    let r = run(
        s,
        start(s),
        None,
        &record_only(&whole, None),
        &AtomicBool::new(false),
    )
    .unwrap();
    assert!(r.complete, "{:?}", r.stopped_because);
    whole
}

/// The scene run into a new directory `name` and stopped by an interrupt late (mid-period,
/// mid-checkpoint interval, within the tail).
fn stopped_run(s: &Scene, name: &str) -> PathBuf {
    let here = temp(name);
    let steps = Arc::new(AtomicU64::new(0));
    let stop = Arc::new(AtomicBool::new(false));
    let total = (s.run.duration_s / s.run.dt_s).round() as u64;
    let watch = {
        let (steps, stop) = (steps.clone(), stop.clone());
        std::thread::spawn(move || {
            while steps.load(Ordering::Relaxed) < total * 17 / 20 {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
            stop.store(true, Ordering::SeqCst);
        })
    };
    let r = run(s, start(s), None, &record_only(&here, Some(steps)), &stop).unwrap();
    watch.join().unwrap();
    assert!(!r.complete);
    assert!(here.join("checkpoint.json").exists());
    assert!(
        !here.join(record::HEADER_FILE).exists(),
        "a partial record has no header yet"
    );
    here
}

#[test]
fn a_compact_run_moved_to_another_directory_resumes_to_the_same_bytes() {
    let s = scene();
    let whole = whole_run(&s, "whole");
    assert!(
        !whole.join("series.csv").exists(),
        "--record analysis keeps no series"
    );
    let here = stopped_run(&s, "machine-a");
    // Rows a dying process wrote after its checkpoint: cut on resume.
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(here.join(record::RESAMPLED_FILE))
        .unwrap();
    std::io::Write::write_all(&mut f, b"1.5e-2\n1.6").unwrap();
    drop(f);

    // The directory moved elsewhere (a commit checked out on another machine).
    let there = temp("machine-b").join("f-040.000Hz.partial");
    std::fs::rename(&here, &there).unwrap();
    let r = resume(&there, &RunOptions::default(), &AtomicBool::new(false)).unwrap();
    assert!(r.complete, "{:?}", r.stopped_because);
    assert!(r.resumed_from_step.unwrap() > 0);
    assert!(
        files(&whole) == files(&there),
        "the resumed record differs from the uninterrupted one"
    );
}

/// `text` of a resampled file as format 2 wrote it: a z column before z_com.
fn as_format_2(text: &str) -> String {
    let mut columns_seen = false;
    text.split_inclusive('\n')
        .map(|l| {
            if l.starts_with('#') {
                l.replacen("z_com at", "z and z_com at", 1)
            } else if !columns_seen {
                columns_seen = true;
                "z,z_com\n".to_string()
            } else {
                format!("{:.8e},{l}", -4.1e-3)
            }
        })
        .collect()
}

#[test]
fn a_format_2_record_upgraded_reads_and_resumes_to_the_same_bytes() {
    use pdamp::io::{checkpoint, record::Upgraded};
    let s = scene();
    let whole = whole_run(&s, "v3-whole");

    // A finished run of format 2: refused with the remedy, then upgraded to this pdamp's bytes.
    let old = temp("v2-finished");
    for n in FILES {
        std::fs::copy(whole.join(n), old.join(n)).unwrap();
    }
    let path = old.join(record::RESAMPLED_FILE);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, as_format_2(&text)).unwrap();
    let header = old.join(record::HEADER_FILE);
    let json = std::fs::read_to_string(&header).unwrap();
    std::fs::write(&header, json.replace("pdamp-record 3", "pdamp-record 2")).unwrap();
    let e = record::read(&old).unwrap_err();
    assert!(
        matches!(
            e,
            record::RecordError::OldFormat {
                resuming: false,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("pdamp upgrade"), "{e}");
    assert_eq!(record::upgrade(&old).unwrap(), Upgraded::Finished);
    assert!(files(&whole) == files(&old), "the upgraded record differs");
    assert_eq!(record::upgrade(&old).unwrap(), Upgraded::Current);

    // A run in progress of format 2, with its checkpoint's length of the old file.
    let here = stopped_run(&s, "v2-partial");
    let path = here.join(record::RESAMPLED_FILE);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut cp = checkpoint::read(&here).unwrap();
    let at = cp.driver.record_bytes.1 as usize;
    cp.driver.record_bytes.1 = as_format_2(&text[..at]).len() as u64;
    checkpoint::write(&here, &cp).unwrap();
    std::fs::write(&path, as_format_2(&text)).unwrap();
    let e = resume(&here, &RunOptions::default(), &AtomicBool::new(false)).unwrap_err();
    assert!(
        matches!(
            e,
            pdamp::study::error::Error::Record(record::RecordError::OldFormat {
                resuming: true,
                ..
            })
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("pdamp upgrade"), "{e}");
    assert_eq!(record::upgrade(&here).unwrap(), Upgraded::Partial);
    assert_eq!(record::upgrade(&here).unwrap(), Upgraded::Current);
    let r = resume(&here, &RunOptions::default(), &AtomicBool::new(false)).unwrap();
    assert!(r.complete, "{:?}", r.stopped_because);
    assert!(
        files(&whole) == files(&here),
        "the upgraded and resumed record differs from the uninterrupted one"
    );
}

#[test]
fn a_damaged_record_is_an_error_naming_the_file_and_line() {
    let s = scene();
    let d = temp("damaged");
    let o = RunOptions {
        out_dir: d.clone(),
        record_only: true,
        ..Default::default()
    };
    run(&s, start(&s), None, &o, &AtomicBool::new(false)).unwrap();
    let path = d.join(record::PERIODS_FILE);
    let text = std::fs::read_to_string(&path).unwrap();
    let cut = text.rfind(',').unwrap();
    std::fs::write(&path, &text[..cut]).unwrap();
    // The kind names the file and the line (typed, issue 36 item 3), and so does the message.
    let e = record::read(&d).unwrap_err();
    assert!(
        matches!(&e, record::RecordError::Malformed { path: p, line: Some(_), column: None, .. }
            if p.ends_with(record::PERIODS_FILE)),
        "{e:?}"
    );
    let m = e.to_string();
    assert!(
        m.contains(record::PERIODS_FILE) && m.contains("line"),
        "{m}"
    );
    std::fs::write(&path, text.replacen(",0,", ",zero,", 1)).unwrap();
    let e = record::read(&d).unwrap_err();
    assert!(
        matches!(
            &e,
            record::RecordError::Malformed {
                column: Some(_),
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("not a number"), "{e}");
}
