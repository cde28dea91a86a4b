//! Invariant: the command line answers bad input with a clear error and a non-zero exit,
//! never a panic; a run that fails midway keeps its flushed output and says it is incomplete.
//! Catches: unwraps on user input, a guard that writes garbage instead of stopping, a summary
//! that claims completion after a blow-up.

mod support;
use support::{pdamp, succeeds};

use std::path::PathBuf;
use std::process::Command;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pdamp-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn small_scene_file(dir: &std::path::Path, n: usize) -> PathBuf {
    let text = pdamp::scene::PAPER_SCENE.replace("count = 250", &format!("count = {n}"));
    let p = dir.join("small.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn dt_above_the_bound_is_refused_naming_the_key() {
    let out = pdamp()
        .args(["run", "--dt", "1e-5", "--duration", "0.001"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("run.dt_s") && err.contains("--force"), "{err}");
}

#[test]
fn missing_and_broken_scene_files_are_clear_errors() {
    let d = temp("broken");
    let out = pdamp()
        .args(["run", d.join("nope.toml").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read scene"));
    let p = d.join("bad.toml");
    std::fs::write(&p, "[particles]\ncount = 'x'\n").unwrap();
    let out = pdamp()
        .args(["info", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("count") && !err.contains("panicked"), "{err}");
}

#[test]
fn collide_reports_e_and_contact_time_as_json() {
    let out = pdamp()
        .args(["collide", "--pair", "pw", "--speed", "1", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let e = v["e"].as_f64().unwrap();
    assert!((e - 0.925).abs() < 1e-3, "e = {e}");
    assert!(v["contact_time"].as_f64().unwrap() > 2e-5);
    let bad = pdamp().args(["collide", "--speed", "-1"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn a_forced_unstable_run_stops_with_the_guard_and_keeps_its_output() {
    let d = temp("forced");
    let scene = small_scene_file(&d, 40);
    let out = pdamp()
        .args([
            "run",
            scene.to_str().unwrap(),
            "--dt",
            "2e-5",
            "--force",
            "--duration",
            "0.05",
            "--freq",
            "15",
        ])
        .arg("--out")
        .arg(d.join("out"))
        .arg("--cache")
        .arg(d.join("cache"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("INCOMPLETE") && stdout.contains("time step is too large"),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["complete"], false);
    assert!(
        summary["stopped_because"]
            .as_str()
            .unwrap()
            .contains("overlap")
            || summary["stopped_because"]
                .as_str()
                .unwrap()
                .contains("non-finite")
    );
    let series = std::fs::read_to_string(d.join("out/series.csv")).unwrap();
    // Header lines plus at least the initial row, every row complete and finite.
    let rows: Vec<&str> = series
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    assert!(!rows.is_empty());
    for r in rows {
        assert_eq!(r.split(',').count(), 25, "truncated row: {r}");
        assert!(
            r.split(',')
                .all(|c| c.parse::<f64>().map(|v| v.is_finite()).unwrap_or(false)),
            "garbage row: {r}"
        );
    }
}

#[test]
fn analyze_reads_a_column_and_reports_json() {
    let d = temp("analyze");
    let data = d.join("lorenz.csv");
    assert!(pdamp()
        .args(["generate", "lorenz", "-n", "20000", "-o"])
        .arg(&data)
        .status()
        .unwrap()
        .success());
    let out = succeeds(
        pdamp()
            .args(["analyze", "mutual"])
            .arg(&data)
            .args(["-c", "x", "-D", "40", "--json"]),
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let tau = v["first_minimum"].as_u64().unwrap();
    assert!((10..=25).contains(&tau), "first minimum {tau}");
    assert_eq!(v["curve"].as_array().unwrap().len(), 41);
    // An unknown column and a broken cell are errors naming them, exit 2.
    let bad = pdamp()
        .args(["analyze", "fnn"])
        .arg(&data)
        .args(["-c", "nope"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("`nope`"));
    let broken = d.join("broken.csv");
    std::fs::write(&broken, "t,x\n0,1\n1,oops\n2,3\n").unwrap();
    let bad = pdamp()
        .args(["analyze", "spectrum"])
        .arg(&broken)
        .args(["-c", "x"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("line 3") && err.contains("oops"), "{err}");
}

/// Ctrl-C (SIGINT) and SIGTERM (what Slurm sends before it kills) stop a run at the next
/// sample: exit 1, the series flushed with whole rows, a final checkpoint at that step, the
/// summary marked incomplete with the reason.
#[test]
fn a_signal_stops_the_run_and_keeps_its_output() {
    for signal in ["INT", "TERM"] {
        let d = temp(&format!("signal-{signal}"));
        let scene = small_scene_file(&d, 30);
        let child = pdamp()
            .args([
                "run",
                scene.to_str().unwrap(),
                "--duration",
                "100",
                "--freq",
                "10",
                "--checkpoint-every",
                "1000",
            ])
            .arg("--out")
            .arg(d.join("out"))
            .arg("--cache")
            .arg(d.join("cache"))
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the run has written rows (settling done), then signal it.
        let series = d.join("out/series.csv");
        let start = std::time::Instant::now();
        while std::fs::read_to_string(&series)
            .map(|s| s.lines().count() < 5)
            .unwrap_or(true)
        {
            assert!(
                start.elapsed().as_secs() < 120,
                "the run never started writing"
            );
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        assert!(Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap()
            .success());
        let out = child.wait_with_output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(1),
            "SIG{signal}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("out/summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["complete"], false);
        assert!(
            summary["stopped_because"]
                .as_str()
                .unwrap()
                .contains("interrupted"),
            "{summary}"
        );
        let text = std::fs::read_to_string(&series).unwrap();
        for r in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
            assert_eq!(r.split(',').count(), 25, "SIG{signal}: truncated row {r}");
        }
        // The signal, not the (1000 s) schedule, wrote a final checkpoint at the stop.
        let cp = pdamp::io::checkpoint::read(&d.join("out")).unwrap();
        assert_eq!(cp.step, summary["steps"].as_u64().unwrap(), "SIG{signal}");
        assert!(cp.step > 0);
    }
}

/// A Ctrl-C while the bed settles stops the settling too (it used to run on to the end).
#[test]
fn a_signal_during_settling_stops_it() {
    let d = temp("signal-settle");
    let text = pdamp::scene::PAPER_SCENE
        .replace("settle_min_s = 0.25", "settle_min_s = 2.5")
        .replace("settle_max_s = 3.0", "settle_max_s = 30.0");
    let scene = d.join("slow.toml");
    std::fs::write(&scene, text).unwrap();
    let child = pdamp()
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(d.join("out"))
        .arg("--cache")
        .arg(d.join("cache"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    assert!(Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success());
    let t = std::time::Instant::now();
    let out = child.wait_with_output().unwrap();
    assert!(
        t.elapsed().as_secs() < 20,
        "settling went on after the signal"
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("settling interrupted"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !d.join("cache").exists() || std::fs::read_dir(d.join("cache")).unwrap().count() == 0,
        "an interrupted bed was cached"
    );
}

/// Disk full, simulated by a file-size limit (`ulimit -f`, SIGXFSZ ignored so that writes fail
/// with EFBIG as on a full disk): the run ends with exit 1 and a message naming the file, the
/// series keeps only whole rows, and the summary says the run is incomplete.
#[test]
fn a_full_disk_ends_the_run_with_its_output_intact() {
    let d = temp("disk-full");
    let scene = small_scene_file(&d, 30);
    let script = format!(
        "trap '' XFSZ; ulimit -f 64; exec {} run {} --duration 2 --freq 10 --out {} --cache {}",
        env!("CARGO_BIN_EXE_pdamp"),
        scene.display(),
        d.join("out").display(),
        d.join("cache").display()
    );
    let out = Command::new("sh").args(["-c", &script]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr) + String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("cannot write") && err.contains("series.csv"),
        "the message does not name the file: {err}"
    );
    let text = std::fs::read_to_string(d.join("out/series.csv")).unwrap();
    assert!(text.len() <= 64 * 512 && text.ends_with('\n'));
    let rows: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert!(rows.len() > 10, "nothing was kept");
    for r in &rows[1..] {
        assert_eq!(r.split(',').count(), 25, "a partial row was kept: {r}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["complete"], false);
    assert!(summary["stopped_because"]
        .as_str()
        .unwrap()
        .contains("cannot write"));
}

/// `pdamp verify` (issue 7, item 6): pdamp's own collision passes against its reference, a
/// candidate 1 % off in e fails with exit 1, an unknown case or a missing column is exit 2
/// with a message naming it.
#[test]
fn verify_passes_pdamp_and_fails_a_wrong_candidate() {
    let d = temp("verify");
    let scene = pdamp::scene::Scene::paper();
    let dt = 3.5e-7;
    let c = pdamp::dem::collide::collide(&scene, pdamp::dem::collide::Pair::Pw, 1.0, dt).unwrap();
    let good = d.join("good.csv");
    std::fs::write(
        &good,
        format!("dt_s,e,contact_time_s\n{dt},{},{}\n", c.e, c.contact_time),
    )
    .unwrap();
    let out = pdamp()
        .arg("verify")
        .arg("pw-1")
        .arg(&good)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let bad = d.join("bad.csv");
    std::fs::write(
        &bad,
        format!(
            "dt_s,e,contact_time_s\n{dt},{},{}\n",
            0.99 * c.e,
            c.contact_time
        ),
    )
    .unwrap();
    let out = pdamp()
        .arg("verify")
        .arg("pw-1")
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("FAIL"));
    let out = pdamp()
        .arg("verify")
        .arg("pw-7")
        .arg(&good)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("the cases are"));
    let out = pdamp()
        .arg("verify")
        .arg("driven-14.5")
        .arg(&good)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("x_m"));
}

/// The driven cases of `pdamp verify` against the committed full chart: a candidate that
/// reports the chart's own reference X and power passes, one with X 5 % off fails (the
/// sweep's 1 % and the chart's measured spread are both smaller).
#[test]
fn verify_driven_uses_the_committed_chart() {
    let d = temp("verify-driven");
    let chart = std::fs::read_to_string("reference/accuracy/chart.csv").unwrap();
    assert!(
        !chart.lines().next().unwrap().contains("--quick"),
        "the committed chart is the full one"
    );
    let reference = |observable: &str| -> f64 {
        chart
            .lines()
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|c| c.len() > 6 && c[1] == observable && c[2] == "verlet-predicted")
            .unwrap_or_else(|| panic!("no `{observable}` row in chart.csv"))[6]
            .parse()
            .unwrap()
    };
    let (x, p) = (reference("X 14.5 Hz"), reference("grain power 14.5 Hz"));
    for (name, factor, code) in [("good", 1.0, 0), ("bad", 1.05, 1)] {
        let path = d.join(format!("{name}.csv"));
        std::fs::write(
            &path,
            format!("dt_s,x_m,grain_power_w\n3.5e-7,{},{p}\n", factor * x),
        )
        .unwrap();
        let out = pdamp()
            .args(["verify", "driven-14.5"])
            .arg(&path)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(code),
            "{name}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

/// `--model lumped|impact` (issue 7, item 5): `pdamp run --model lumped` gives eq. 4's amplitude
/// with M + N m exactly, and `pdamp sweep --model impact` writes X(f) for every frequency
/// without running the DEM.
#[test]
fn the_cheap_models_run_from_run_and_sweep() {
    let d = temp("models");
    let scene_path = small_scene_file(&d, 30);
    let out = succeeds(
        pdamp()
            .args([
                "run",
                scene_path.to_str().unwrap(),
                "--model",
                "lumped",
                "--freq",
                "10",
                "--json",
            ])
            .arg("--out")
            .arg(d.join("lumped")),
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut scene = pdamp::scene::Scene::load(&scene_path).unwrap();
    scene.excitation.frequency_hz = 10.0;
    let want = pdamp::models::lumped_amplitude(
        &scene.primary_system(),
        30.0 * scene.particle_mass(),
        scene.omega(),
    );
    assert_eq!(v["x_first_harmonic_m"].as_f64().unwrap(), want);
    assert!(d.join("lumped/model.csv").exists());
    succeeds(
        pdamp()
            .args([
                "sweep",
                scene_path.to_str().unwrap(),
                "--model",
                "impact",
                "--freqs",
                "5,20",
                "--duration",
                "1",
            ])
            .arg("--out")
            .arg(d.join("impact"))
            .arg("--cache")
            .arg(d.join("cache")),
    );
    let csv = std::fs::read_to_string(d.join("impact/sweep-impact.csv")).unwrap();
    let rows: Vec<&str> = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    assert_eq!(rows.len(), 2, "{csv}");
    for r in rows {
        let x: f64 = r.split(',').nth(1).unwrap().parse().unwrap();
        assert!(x.is_finite() && x > 0.0, "{r}");
    }
}
