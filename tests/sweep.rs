//! Invariant: a sweep's results depend only on its plan (issue 6, items 1, 2 and 4): the same
//! plan gives the same sweep.csv bytes with one job or two, a rerun skips what is complete,
//! a sweep killed with SIGKILL and rerun ends with the same bytes as one never stopped, a
//! damaged frequency is left out of sweep.csv and redone (issue 8, item 3), a directory
//! holding another scene's sweep is refused rather than mixed, and one frequency has one
//! writer (issue 17, item 3): two sweeps on one --out, or a Slurm task started twice, end
//! with the bytes of one sweep, and a SIGKILLed holder's lock does not block the rerun.
//! Catches: results that depend on thread scheduling, a partial directory mistaken for a
//! finished one, a rerun that silently mixes two scenes, frequency lists built by summation,
//! two processes interleaving rows in one series.csv.

mod support;
use support::succeeds;

use pdamp::analysis::poincare::SectionVerdict;
use pdamp::study::error::Error;
use pdamp::study::sweep::{
    collect, open, parse_frequencies, run_local, Outcome, Plan, SettledBed, Start,
};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::AtomicBool;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pdamp-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const SMALL: [(&str, &str); 4] = [
    ("count = 250", "count = 40"),
    ("dt_s = 8.75e-8 ", "dt_s = 3.5e-7 "),
    ("duration_s = 0.25 ", "duration_s = 0.06 "),
    ("settle_min_s = 0.25", "settle_min_s = 0.1"),
];

/// The paper scene with the SMALL replacements, as TOML.
fn small_scene_text() -> String {
    let mut text = pdamp::scene::PAPER_SCENE.to_string();
    for (a, b) in SMALL {
        assert!(text.contains(a), "the paper scene no longer has {a:?}");
        text = text.replace(a, b);
    }
    text
}

fn small_scene() -> pdamp::scene::Scene {
    pdamp::scene::Scene::from_toml(&small_scene_text()).unwrap()
}

/// The small scene written to `dir/small.toml`, for the command-line tests.
fn small_scene_file(dir: &Path) -> PathBuf {
    let path = dir.join("small.toml");
    std::fs::write(&path, small_scene_text()).unwrap();
    path
}

fn bed(scene: &pdamp::scene::Scene) -> SettledBed {
    let (state, report) = pdamp::dem::prepare::settle(scene, |_, _| true).unwrap();
    SettledBed {
        state,
        report,
        from_cache: false,
    }
}

#[test]
fn frequency_lists_are_exact_and_bad_ones_are_named() {
    let f = parse_frequencies("0.5:30:0.5").unwrap();
    assert_eq!(f.len(), 60);
    assert_eq!(f[59], 30.0);
    assert_eq!(f[20], 10.5);
    assert_eq!(
        parse_frequencies("14.5, 5.5,1:3:1,5.5").unwrap(),
        vec![1.0, 2.0, 3.0, 5.5, 14.5]
    );
    for (bad, says) in [
        ("", "no frequencies"),
        ("ten", "\"ten\" is not a number"),
        ("0", "> 0"),
        ("5:1:1", "backwards"),
        ("1:2", "neither"),
        ("-3", "> 0"),
        ("nan", "> 0"),
    ] {
        // The kind names the option; its message says what is wrong with the value.
        match parse_frequencies(bad).unwrap_err() {
            Error::Option { option, message } => {
                assert_eq!(option, "--freqs");
                assert!(message.contains(says), "{bad:?}: {message}");
            }
            other => panic!("{bad:?}: {other:?}"),
        }
    }
}

#[test]
fn same_plan_same_bytes_with_any_number_of_jobs_and_reruns_skip() {
    let scene = small_scene();
    let plan = Plan::new(&scene, vec![9.0, 14.5, 21.0], 0.02, None).unwrap();
    let b = bed(&scene);
    let never = AtomicBool::new(false);
    let mut csv = Vec::new();
    for jobs in [1, 2] {
        let out = temp(&format!("jobs{jobs}"));
        let plan = open(&out, &plan).unwrap();
        let r = run_local(&plan, &plan.frequencies_hz, &b, &out, jobs, &never, |_| {});
        assert!(
            r.iter().all(|(_, o)| matches!(o, Outcome::Done(_))),
            "{r:?}"
        );
        let c = collect(&out, false).unwrap();
        assert!(c.missing.is_empty());
        csv.push(std::fs::read(out.join("sweep.csv")).unwrap());
        // Rerun: nothing is redone.
        let r = run_local(&plan, &plan.frequencies_hz, &b, &out, jobs, &never, |_| {});
        assert!(
            r.iter().all(|(_, o)| matches!(o, Outcome::Skipped)),
            "{r:?}"
        );
        // Collecting again, reanalysing from the series, gives the same file.
        collect(&out, true).unwrap();
        assert_eq!(
            std::fs::read(out.join("sweep.csv")).unwrap(),
            csv[csv.len() - 1]
        );
        // One digit of a finished frequency's analysis changed: collect leaves that frequency
        // out and says why; the next sweep redoes it and the file is whole again.
        let damaged = pdamp::study::sweep::finished_dir(&out, 14.5).join("analysis.json");
        let text = std::fs::read_to_string(&damaged).unwrap();
        let at = text.find("\"x_first_harmonic_m\": ").unwrap() + 22;
        let mut bytes = text.into_bytes();
        bytes[at + 3] = if bytes[at + 3] == b'7' { b'3' } else { b'7' };
        std::fs::write(&damaged, &bytes).unwrap();
        let c = collect(&out, false).unwrap();
        assert_eq!(c.missing.len(), 1, "{:?}", c.missing);
        assert!(c.missing[0].1.contains("checksum"), "{:?}", c.missing);
        assert!(c.rows.iter().all(|r| r.response.frequency_hz != 14.5));
        let r = run_local(&plan, &plan.frequencies_hz, &b, &out, jobs, &never, |_| {});
        assert!(matches!(r[1], (_, Outcome::Done(_))), "{r:?}");
        collect(&out, false).unwrap();
        assert_eq!(
            std::fs::read(out.join("sweep.csv")).unwrap(),
            csv[csv.len() - 1]
        );
    }
    assert!(
        csv[0] == csv[1],
        "one job and two jobs wrote different sweeps"
    );
    let text = String::from_utf8(csv[0].clone()).unwrap();
    assert_eq!(text.lines().filter(|l| !l.starts_with('#')).count(), 4);
}

/// The small scene swept with `--model auto` at `freqs` in a fresh directory, every run done.
fn auto_sweep(freqs: &[f64], name: &str) -> PathBuf {
    let mut plan = Plan::new(&small_scene(), freqs.to_vec(), 0.02, None).unwrap();
    plan.model = pdamp::models::Model::Auto;
    swept(plan, name)
}

/// `plan` of the small scene run to its end in a fresh directory `name`.
fn swept(plan: Plan, name: &str) -> PathBuf {
    let scene = small_scene();
    let out = temp(name);
    let plan = open(&out, &plan).unwrap();
    let never = AtomicBool::new(false);
    let r = run_local(
        &plan,
        &plan.frequencies_hz,
        &bed(&scene),
        &out,
        1,
        &never,
        |_| {},
    );
    assert!(r.iter().all(|x| matches!(x.1, Outcome::Done(_))), "{r:?}");
    out
}

#[test]
fn a_reanalysis_keeps_the_model_chosen_when_the_run_started() {
    // `--model auto` chooses at the start of a run; `collect --reanalyse` redoes only the
    // analysis, so the DEM row keeps its reason and sweep.csv its bytes.
    let out = auto_sweep(&[21.0], "reanalyse-auto");
    let first = collect(&out, false).unwrap();
    let reason = first.rows[0].response.model_reason.clone();
    assert!(reason.contains("leave the floor"), "{reason:?}");
    let csv = std::fs::read(out.join("sweep.csv")).unwrap();
    let again = collect(&out, true).unwrap();
    assert_eq!(again.rows[0].response.model_reason, reason);
    assert!(std::fs::read(out.join("sweep.csv")).unwrap() == csv);
}

#[test]
fn another_scene_in_the_same_directory_is_refused() {
    let scene = small_scene();
    let out = temp("mixed");
    open(&out, &Plan::new(&scene, vec![10.0], 0.02, None).unwrap()).unwrap();
    let mut other = scene.clone();
    other.enclosure.lz_m = 0.1;
    // A conflict is an error of --out (another directory is the way out), whose message names
    // what differs.
    let conflict = |plan: &Plan| match open(&out, plan).unwrap_err() {
        Error::Option { option, message } if option == "--out" => message,
        other => panic!("{other:?}"),
    };
    let e = conflict(&Plan::new(&other, vec![10.0], 0.02, None).unwrap());
    assert!(e.contains("another scene"), "{e}");
    let e = conflict(&Plan::new(&scene, vec![10.0], 0.03, None).unwrap());
    assert!(e.contains("--transient"), "{e}");
    let mut at_rest = Plan::new(&scene, vec![10.0], 0.02, None).unwrap();
    at_rest.start = Start::Rest;
    let e = conflict(&at_rest);
    assert!(e.contains("--start"), "{e}");
    // Same scene, more frequencies: the plan grows.
    let p = open(&out, &Plan::new(&scene, vec![12.0], 0.02, None).unwrap()).unwrap();
    assert_eq!(p.frequencies_hz, vec![10.0, 12.0]);
}

/// Whether two files hold the same bytes.
fn same_bytes(a: &Path, b: &Path) -> bool {
    std::fs::read(a).unwrap() == std::fs::read(b).unwrap()
}

/// Two processes' stderr, one after the other.
fn both_stderr(a: &std::process::Output, b: &std::process::Output) -> String {
    format!(
        "{}\n{}",
        String::from_utf8_lossy(&a.stderr),
        String::from_utf8_lossy(&b.stderr)
    )
}

fn sweep_cmd(scene: &Path, out: &Path, cache: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pdamp"));
    c.args(["sweep", scene.to_str().unwrap(), "--freqs", "10,13,16,19"])
        .args(["--duration", "0.08", "--transient", "0.02", "--jobs", "2"])
        .args(["--checkpoint-every", "0.01", "--out"])
        .arg(out)
        .arg("--cache")
        .arg(cache)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    c
}

/// kill -9 at some moment: at most the frequencies in flight are redone, and with
/// checkpoints they continue where they were; the merged result is the same bytes.
#[test]
fn a_sweep_killed_with_sigkill_and_rerun_gives_the_same_bytes() {
    let d = temp("kill");
    let scene = small_scene_file(&d);
    let cache = d.join("cache");
    assert!(sweep_cmd(&scene, &d.join("whole"), &cache)
        .status()
        .unwrap()
        .success());
    // A sweep ends with its figures (SVG always; PNG when rsvg-convert is installed).
    assert!(d.join("whole/figures/fig2-frf.svg").exists());
    let killed = d.join("killed");
    let mut child = sweep_cmd(&scene, &killed, &cache).spawn().unwrap();
    // Wait for a checkpoint inside a frequency in flight, then kill.
    let started = std::time::Instant::now();
    let in_flight = || {
        std::fs::read_dir(&killed).ok().is_some_and(|rd| {
            rd.flatten()
                .any(|e| e.path().join("checkpoint.json").exists())
        })
    };
    while !in_flight() {
        assert!(started.elapsed().as_secs() < 300, "no checkpoint appeared");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().unwrap();
    assert!(
        !child.wait().unwrap().success(),
        "the sweep ended before the kill"
    );
    // The killed holder's locks stay behind; they must not block the rerun.
    let locks = || {
        std::fs::read_dir(&killed)
            .unwrap()
            .flatten()
            .filter(|e| e.path().extension().is_some_and(|x| x == "lock"))
            .count()
    };
    assert!(locks() > 0, "a killed sweep leaves its locks");
    let rerun = sweep_cmd(&scene, &killed, &cache)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&rerun.stderr);
    assert!(rerun.status.success(), "{err}");
    assert!(err.contains("taking over the lock of pid"), "{err}");
    assert_eq!(locks(), 0, "a finished sweep leaves no lock");
    assert!(
        same_bytes(&d.join("whole/sweep.csv"), &killed.join("sweep.csv")),
        "the sweep resumed after SIGKILL differs from the uninterrupted one"
    );
}

/// `pdamp gap-scan`: one row per height that fits, the one that does not is named, and the
/// run says it is incomplete.
#[test]
fn gap_scan_reports_each_height_and_names_the_one_that_cannot_be_filled() {
    let d = temp("gap");
    let scene = small_scene_file(&d);
    let out = Command::new(env!("CARGO_BIN_EXE_pdamp"))
        .args(["gap-scan", scene.to_str().unwrap(), "--freq", "14.5"])
        .args([
            "--lz",
            "0.01:0.05:3",
            "--transient",
            "0.02",
            "--svg-only",
            "--out",
        ])
        .arg(d.join("out"))
        .arg("--cache")
        .arg(d.join("cache"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("particles.count") && err.contains("INCOMPLETE"),
        "{err}"
    );
    let csv = std::fs::read_to_string(d.join("out/gap-scan.csv")).unwrap();
    let rows: Vec<&str> = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    assert_eq!(rows.len(), 2, "{csv}");
    assert!(
        rows[0].starts_with("0.03,") && rows[1].starts_with("0.05,"),
        "{csv}"
    );
    assert!(d.join("out/gap-scan.svg").exists());
}

/// Two identical sweeps started together on one --out split the frequencies between them
/// (each skips what the other holds) and end with the sweep.csv bytes of a single sweep.
#[test]
fn two_sweeps_on_one_out_end_with_the_bytes_of_one() {
    let d = temp("twice");
    let scene = small_scene_file(&d);
    let cache = d.join("cache");
    assert!(sweep_cmd(&scene, &d.join("single"), &cache)
        .status()
        .unwrap()
        .success());
    let both = d.join("both");
    let piped = |mut c: Command| {
        c.stderr(std::process::Stdio::piped());
        c.spawn().unwrap()
    };
    let a = piped(sweep_cmd(&scene, &both, &cache));
    let b = piped(sweep_cmd(&scene, &both, &cache));
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let err = both_stderr(&a, &b);
    assert!(
        err.contains("skipped here: running in pid"),
        "the two sweeps never met on a frequency: {err}"
    );
    assert!(a.status.success() || b.status.success(), "{err}");
    assert!(
        same_bytes(&d.join("single/sweep.csv"), &both.join("sweep.csv")),
        "two sweeps on one --out differ from one sweep: {err}"
    );
    // Windows of 0.06 s (0.6–1.1 forcing periods) give no verdict (issue 17, item 4): each
    // row is undecided, "too short", never the period-1 that a one-peak spectrum suggested.
    let csv = std::fs::read_to_string(both.join("sweep.csv")).unwrap();
    let rows: Vec<&str> = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    assert_eq!(rows.len(), 4, "{csv}");
    for row in rows {
        assert!(
            row.contains(",undecided,") && row.contains("too short"),
            "{row}"
        );
    }
}

/// A Slurm array task started twice (a requeue while the first copy lives): one copy runs the
/// frequency, the other says who does and leaves it; the result is the single run's.
#[test]
fn a_slurm_task_started_twice_does_not_corrupt_its_frequency() {
    let d = temp("task-twice");
    let scene = small_scene_file(&d);
    let cache = d.join("cache");
    let plan_in = |dir: &Path| {
        succeeds(
            Command::new(env!("CARGO_BIN_EXE_pdamp"))
                .arg("sweep")
                .arg(&scene)
                .args(["--freqs", "13", "--duration", "0.08", "--transient", "0.02"])
                .args(["--checkpoint-every", "0.01", "--emit", "slurm"])
                .arg(dir),
        );
    };
    let task = |dir: &Path| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_pdamp"));
        c.args(["sweep", "--task", "0", "--out"])
            .arg(dir)
            .arg("--cache")
            .arg(&cache)
            .stderr(std::process::Stdio::piped());
        c
    };
    let single = d.join("single");
    plan_in(&single);
    assert!(task(&single).status().unwrap().success());
    let twice = d.join("twice");
    plan_in(&twice);
    let a = task(&twice).spawn().unwrap();
    let b = task(&twice).spawn().unwrap();
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let err = both_stderr(&a, &b);
    assert!(a.status.success() || b.status.success(), "{err}");
    let collect = |dir: &Path| {
        succeeds(
            Command::new(env!("CARGO_BIN_EXE_pdamp"))
                .args(["sweep", "collect"])
                .arg(dir),
        );
        std::fs::read(dir.join("sweep.csv")).unwrap()
    };
    assert!(collect(&single) == collect(&twice), "{err}");
    let series = |dir: &Path| std::fs::read(dir.join("f-013.000Hz/series.csv")).unwrap();
    assert!(
        series(&single) == series(&twice),
        "the series was written by two processes: {err}"
    );
}

#[test]
fn a_lumped_frequency_keeps_the_record_of_its_rigid_motion_and_draws_its_figures() {
    // `--model auto` gives 5.5 Hz to the lumped model (the bed rests). Its analysis is the
    // model's closed form, which `collect --reanalyse` keeps (it once stopped at "series.csv:
    // no such file"); its compact record is the bed carried rigidly by the box, which the
    // figures draw like any run (the paper's Figs. 3 and 8 begin at 5.5 Hz).
    let out = auto_sweep(&[5.5, 21.0], "lumped-figures");
    let kept = collect(&out, false).unwrap().rows[0].response.clone();
    assert_eq!(kept.model, "lumped", "{:?}", kept.model_reason);
    let c = collect(&out, true).unwrap();
    assert_eq!(format!("{kept:?}"), format!("{:?}", c.rows[0].response));

    let (files, absent) = pdamp::study::figures::draw(&out, &out.join("figures"), false).unwrap();
    for name in [
        "fig2-frf.svg",
        "fig-detail-f-005.500Hz.svg",
        "fig-detail-f-021.000Hz.svg",
        "fig8-attractors.svg",
    ] {
        assert!(
            files.contains(&out.join("figures").join(name)),
            "{name} not in {files:?}"
        );
    }
    assert_eq!(absent, [7.5, 8.0, 10.0, 10.5, 11.0, 13.0, 14.5]);
}

#[test]
fn the_record_of_the_lumped_motion_analyses_as_the_lumped_model_says() {
    // The rows `lumped_rows` writes for a lumped frequency, through the sweep's analysis:
    // X = X_lumped, a section of one point (period 1), no impacts, no grain dissipation, and
    // the grains' force a mass N m moving with the box. Catches a sign or phase slip in the
    // rigid motion (a wrong f_part gives another grain mass, a wrong v_com a cloud).
    let mut scene = small_scene();
    scene.excitation.frequency_hz = 5.5;
    scene.run.duration_s = 4.0;
    let bed = bed(&scene);
    let rows = pdamp::study::auto::lumped_rows(&scene, &bed.state).unwrap();
    let interval = pdamp::study::run::output_interval(&scene);
    let rec = pdamp::analysis::record::Record::compact(5.5, interval, rows);
    let set = pdamp::analysis::response::Setting {
        frequency_hz: 5.5,
        transient_s: 1.0,
        stiffness_n_m: scene.primary.stiffness_n_m,
    };
    let r = pdamp::analysis::response::analyse_record(&rec, &set).unwrap();
    let grains = scene.particles.count as f64 * scene.particle_mass();
    let x_lumped = pdamp::models::lumped_amplitude(&scene.primary_system(), grains, scene.omega());
    let x = r.x_first_harmonic_m;
    assert!(
        (x / x_lumped - 1.0).abs() < 1e-9,
        "X {x} against {x_lumped}"
    );
    assert!(
        matches!(r.section, SectionVerdict::Periodic { period: 1, .. }),
        "{:?}",
        r.section
    );
    assert_eq!(r.floor_impacts_per_period, 0.0);
    assert_eq!(r.grain_power_w, 0.0);
    let m = r.grain_mass_re_kg;
    assert!(
        (m / grains - 1.0).abs() < 1e-6,
        "grain mass {m} against N m = {grains}"
    );
    assert!(
        r.grain_mass_im_kg.abs() < 1e-6 * grains,
        "{}",
        r.grain_mass_im_kg
    );
}

#[test]
fn a_sweep_started_at_rest_starts_with_the_box_at_rest() {
    // `--start rest` (issue 16, item 5): the box at rest on its spring with the settled bed,
    // against the default start on the lumped steady state, which moves. Catches the option
    // lost between the plan and the run.
    let scene = small_scene();
    let first_row = |start: Start, name: &str| {
        let mut plan = Plan::new(&scene, vec![21.0], 0.02, None).unwrap();
        plan.start = start;
        let out = swept(plan, name);
        let text = std::fs::read_to_string(out.join("f-021.000Hz/series.csv")).unwrap();
        let mut rows = text.lines().filter(|l| !l.starts_with('#'));
        let names: Vec<String> = rows.next().unwrap().split(',').map(String::from).collect();
        let row: Vec<f64> = rows
            .next()
            .unwrap()
            .split(',')
            .map(|c| c.parse().unwrap())
            .collect();
        let col = |n: &str| row[names.iter().position(|c| c == n).unwrap()];
        (col("z_dot"), col("v_com"))
    };
    // The settled bed's own residual motion is the same in both; the lumped start adds the
    // box's velocity to every grain.
    let (rest_box, rest_bed) = first_row(Start::Rest, "start-rest");
    let (v_box, v_bed) = first_row(Start::Lumped, "start-lumped");
    assert_eq!(rest_box, 0.0);
    assert!(
        v_box.abs() > 0.01,
        "the lumped start moves the box: {v_box} m/s"
    );
    assert!(
        (v_bed - v_box - rest_bed).abs() < 1e-12,
        "{v_box} {v_bed} {rest_bed}"
    );
}
