//! Invariant: twin runs of the DEM (study::twins, issue 35 item 1) compare like with like and
//! depend only on their plan: null twins (δ₀ = 0) stay bit-identical to the reference member
//! at every sample (the second member resumes the reference's state and carry, and samples
//! at the same steps); the files are the same bytes with one job or two; a rerun reads what
//! is on disk and redoes nothing; an interrupted pair is not reported done and a rerun
//! completes it; a moved grain does separate the pair; a plan that cannot
//! make an ensemble, or a directory holding another plan, is refused naming the option.
//! Catches: a second member sampled a step off the reference (a false separation floor), a
//! resume that is not bit-identical, results that depend on thread scheduling, a rerun that
//! mixes two plans.

use pdamp::study::error::Error;
use pdamp::study::twins::{run, TwinPlan};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pdamp-twins-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// 40 grains of the paper scene, at 13 Hz, with the fast engine.
fn scene() -> pdamp::scene::Scene {
    let text = pdamp::scene::PAPER_SCENE
        .replace("count = 250", "count = 40")
        .replace("dt_s = 8.75e-8 ", "dt_s = 3.5e-7 ")
        .replace("settle_min_s = 0.25", "settle_min_s = 0.1");
    let mut s = pdamp::scene::Scene::from_toml(&text).unwrap();
    s.excitation.frequency_hz = 13.0;
    s.run.engine = pdamp::scene::EngineKind::Fast;
    s
}

fn plan(delta0_m: f64) -> TwinPlan {
    TwinPlan {
        transient_s: 0.1,
        pairs: 3,
        spacing_periods: 1.0,
        horizon_periods: 3.0,
        delta0_m,
        per_period: 8,
    }
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = ["fsle.csv", "separations.csv", "reference.csv"]
        .iter()
        .map(|n| (n.to_string(), std::fs::read(dir.join(n)).unwrap()))
        .collect();
    for k in 0..3 {
        let n = format!("pairs/pair-{k:03}.csv");
        v.push((n.clone(), std::fs::read(dir.join(&n)).unwrap()));
    }
    v
}

#[test]
fn null_twins_stay_identical_and_moved_grains_separate() {
    let s = scene();
    let (bed, _) = pdamp::dem::prepare::settle(&s, |_, _| true).unwrap();
    let stop = AtomicBool::new(false);

    let null = temp("null");
    let t = run(&s, &bed, &plan(0.0), &null, 2, &stop, |_| {}).unwrap();
    for (k, d) in t.separations.iter().enumerate() {
        assert!(
            d.iter().all(|v| *v == 0.0),
            "null pair {k} left the reference member: {d:?}"
        );
    }

    let one = temp("one");
    let two = temp("two");
    let a = run(&s, &bed, &plan(1e-9), &one, 1, &stop, |_| {}).unwrap();
    run(&s, &bed, &plan(1e-9), &two, 2, &stop, |_| {}).unwrap();
    assert!(files(&one) == files(&two), "the files depend on --jobs");
    assert!(
        a.separations.iter().any(|d| d.last().unwrap() > &1e-6),
        "a grain moved by 1 nm changed nothing in three periods: {:?}",
        a.separations
    );

    // A rerun reads the reference and every pair from disk.
    let before = std::fs::metadata(one.join("pairs/pair-001.csv"))
        .unwrap()
        .modified()
        .unwrap();
    let mut heard = Vec::new();
    run(&s, &bed, &plan(1e-9), &one, 2, &stop, |l| {
        heard.push(l.to_string())
    })
    .unwrap();
    let after = std::fs::metadata(one.join("pairs/pair-001.csv"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(before, after, "a rerun redid a finished pair");
    assert!(
        heard.iter().any(|l| l.contains("read from the last run")),
        "a rerun ran the reference member again: {heard:?}"
    );
    assert!(files(&one) == files(&two), "a rerun changed the results");

    // Another plan in the same directory is refused.
    match run(&s, &bed, &plan(2e-9), &one, 1, &stop, |_| {}).unwrap_err() {
        Error::Option { option, message } if option == "--out" => {
            assert!(message.contains("another plan"), "{message}")
        }
        other => panic!("{other:?}"),
    }
    for d in [null, one, two] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Ctrl-C between pairs: the pair it cut is not reported done, the error says to rerun, and
/// the rerun keeps the finished pair and ends with the files of a run never interrupted.
#[test]
fn an_interrupted_pair_is_not_reported_done_and_a_rerun_completes_it() {
    let s = scene();
    let (bed, _) = pdamp::dem::prepare::settle(&s, |_, _| true).unwrap();
    let stop = AtomicBool::new(false);
    let cut = temp("cut");
    let mut heard = Vec::new();
    let err = run(&s, &bed, &plan(1e-9), &cut, 1, &stop, |l| {
        if l.contains("pair 0 done") {
            stop.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        heard.push(l.to_string())
    })
    .unwrap_err();
    assert!(matches!(err.root(), Error::Interrupted(_)), "{err:?}");
    assert!(
        err.to_string().contains("pair 1") && err.to_string().contains("rerun to continue"),
        "the error does not name the cut pair and say how to continue: {err}"
    );
    assert!(
        heard.iter().filter(|l| l.contains(" done (")).count() == 1,
        "only pair 0 ended, but: {heard:?}"
    );
    assert!(cut.join("pairs/pair-000.csv").exists());
    assert!(!cut.join("pairs/pair-002.csv").exists());

    stop.store(false, std::sync::atomic::Ordering::Relaxed);
    run(&s, &bed, &plan(1e-9), &cut, 1, &stop, |_| {}).unwrap();
    let whole = temp("whole");
    run(&s, &bed, &plan(1e-9), &whole, 1, &stop, |_| {}).unwrap();
    assert!(files(&cut) == files(&whole), "the resumed run differs");
    for d in [cut, whole] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn plans_that_cannot_make_an_ensemble_are_refused_by_option() {
    let base = plan(1e-9);
    for (p, option) in [
        (TwinPlan { pairs: 1, ..base }, "--pairs"),
        (
            TwinPlan {
                horizon_periods: 1.0,
                ..base
            },
            "--horizon",
        ),
        (
            TwinPlan {
                spacing_periods: 0.0,
                ..base
            },
            "--spacing",
        ),
        (
            TwinPlan {
                delta0_m: -1e-9,
                ..base
            },
            "--delta0",
        ),
        (
            TwinPlan {
                delta0_m: f64::NAN,
                ..base
            },
            "--delta0",
        ),
        (
            TwinPlan {
                transient_s: f64::INFINITY,
                ..base
            },
            "--transient",
        ),
        (
            TwinPlan {
                per_period: 2,
                ..base
            },
            "--per-period",
        ),
    ] {
        match p.check().unwrap_err() {
            Error::Option {
                option: named,
                message,
            } => {
                assert_eq!(named, option);
                assert!(message.starts_with(option), "{option}: {message}");
            }
            other => panic!("{option}: {other:?}"),
        }
    }
}

/// `pdamp twins --freqs` (issue 35, item 7): each frequency's twins in OUT/f-FREQ, then
/// OUT/exponent.csv with a row a frequency, in order, whose growth law is the one its
/// twins.json states; a rerun skips the finished frequencies (not even their reference
/// member, which git does not keep) and writes the same table; `--figures` draws the
/// exponent against frequency, with a sweep's response beside it, and refuses a file that is
/// not a sweep.csv by naming the option.
#[test]
fn several_frequencies_make_an_exponent_table_and_its_figure() {
    let root = temp("freqs");
    std::fs::create_dir_all(&root).unwrap();
    let scene_path = root.join("scene.toml");
    let text = pdamp::scene::PAPER_SCENE
        .replace("count = 250", "count = 40")
        .replace("settle_min_s = 0.25", "settle_min_s = 0.1");
    std::fs::write(&scene_path, text).unwrap();
    let out = root.join("out");
    let twins = |extra: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_pdamp"))
            .arg("twins")
            .arg(&scene_path)
            .args([
                "--freqs",
                "14.5,13",
                "--transient",
                "0.1",
                "--pairs",
                "2",
                "--spacing",
                "1",
                "--horizon",
                "2",
                "--per-period",
                "4",
                "--dt",
                "3.5e-7",
                "--jobs",
                "2",
            ])
            .arg("--out")
            .arg(&out)
            .arg("--cache")
            .arg(root.join("cache"))
            .args(extra)
            .output()
            .unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (code, err) = twins(&[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("reference member, transient"), "{err}");
    let table = std::fs::read_to_string(out.join("exponent.csv")).unwrap();
    let rows: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with(char::is_numeric))
        .collect();
    assert_eq!(rows.len(), 2, "{table}");
    for (row, f) in rows.iter().zip(["13", "14.5"]) {
        let law = pdamp::study::twins::read_growth_law(&out.join(format!("f-{f}"))).unwrap();
        let name = format!("{law:?}").to_lowercase();
        let cols: Vec<&str> = row.split(',').collect();
        assert_eq!(cols[0], f, "{table}");
        assert!(
            name.starts_with(cols[1]),
            "{f} Hz: table says {}, twins.json {name}",
            cols[1]
        );
        assert_eq!(cols[2].is_empty(), cols[1] != "exponential", "{row}");
    }
    // What a run writes is what a reread of its files gives: it read the digits it wrote.
    let reading = || -> Vec<Vec<u8>> {
        ["f-13", "f-14.5"]
            .iter()
            .flat_map(|f| ["fsle.csv", "twins.json"].map(|n| out.join(f).join(n)))
            .map(|p| std::fs::read(p).unwrap())
            .collect()
    };
    let before = reading();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_pdamp"))
        .args(["twins", "--reread"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(before == reading(), "a reread changed a fresh run's files");
    let (code, err) = twins(&[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        !err.contains("reference member") && err.matches("finished earlier").count() == 2,
        "the rerun ran again: {err}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("exponent.csv")).unwrap(),
        table
    );

    let sweep = concat!(env!("CARGO_MANIFEST_DIR"), "/reference/paper/sweep-12s.csv");
    let drawn = pdamp::study::twins::figures(&out, Some(Path::new(sweep))).unwrap();
    assert!(
        drawn.iter().any(|p| p.ends_with("exponent-vs-f.svg")),
        "{drawn:?}"
    );
    let err = pdamp::study::twins::figures(&out, Some(&scene_path)).unwrap_err();
    assert!(
        matches!(&err, Error::Option { option, message }
            if option == "--frf" && message.starts_with("--frf") && message.contains("x_half_pp_m")),
        "{err:?}"
    );
    let _ = std::fs::remove_dir_all(root);
}

/// The committed twins of the paper's sweep (reference/paper/long/twins) are what the current
/// rule reads from their committed separations: `pdamp twins --reread` on a copy rewrites
/// every f-FREQ/fsle.csv, twins.json and exponent.csv to the committed bytes. Catches a change
/// to λ(δ), the growth law or the sign test that moves a committed verdict without the files
/// and the README being redone; and a reread that is not a pure function of separations.csv.
#[test]
fn the_committed_twins_are_what_a_reread_gives() {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/paper/long/twins");
    let copy = temp("reread");
    let mut dirs = 0;
    for entry in std::fs::read_dir(&committed).unwrap().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if !name.starts_with("f-") || !entry.path().join("twins.json").exists() {
            continue;
        }
        std::fs::create_dir_all(copy.join(&name)).unwrap();
        for f in [
            "twins.json",
            "separations.csv",
            "fsle.csv",
            "twins-plan.json",
        ] {
            std::fs::copy(entry.path().join(f), copy.join(&name).join(f)).unwrap();
        }
        dirs += 1;
    }
    assert!(dirs >= 10, "{dirs} committed frequencies");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_pdamp"))
        .args(["twins", "--reread"])
        .arg(&copy)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).lines().count(),
        dirs + 1,
        "a line a frequency and the table's"
    );
    for entry in std::fs::read_dir(&copy).unwrap().flatten() {
        if !entry.path().is_dir() {
            continue;
        }
        for f in ["twins.json", "fsle.csv"] {
            let (ours, theirs) = (
                std::fs::read_to_string(entry.path().join(f)).unwrap(),
                std::fs::read_to_string(committed.join(entry.file_name()).join(f)).unwrap(),
            );
            assert!(
                ours == theirs,
                "{:?}/{f} differs from the committed",
                entry.file_name()
            );
        }
    }
    assert_eq!(
        std::fs::read_to_string(copy.join("exponent.csv")).unwrap(),
        std::fs::read_to_string(committed.join("exponent.csv")).unwrap()
    );
    let _ = std::fs::remove_dir_all(&copy);
}
