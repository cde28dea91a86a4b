//! Invariant: a path is data, never code (issue 40). Whatever a directory is named — blanks,
//! quotes, `$( )`, backticks, `;`, `*`, a leading `-`, `%`, `#`, non-ASCII letters — the job
//! script `pdamp sweep --emit slurm DIR` writes parses (`bash -n`), runs its task from
//! anywhere, creates nothing outside DIR, and collects the same sweep.csv bytes as a plain
//! directory; the commands pdamp prints to paste (`submit:`, `merge:`) read back, in sh, as
//! the paths they name; every other command that takes a path (`run --out`, `sweep --out`,
//! `gap-scan --out`, `figures`, `liggghts write/run`) works in such a directory; and a name no
//! script can carry (a line break, a backslash, Slurm's `hetjob`) is refused with exit 2
//! before anything is written. The quoting helper itself is checked on arbitrary strings.
//! Catches: a path pasted into a shell line unquoted (code runs on the cluster), a quote that
//! ends early, an `#SBATCH --output` cut at a blank or expanded at a `%`, a printed hint that
//! does not name the directory, a refusal that leaves a half-written plan.

use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Directory names a user can type, each hostile to a naive script in its own way. Run as
/// code, the `$( )`, backtick and `;` names would create `pwned` in the working directory of
/// every command here (`work`), which must stay empty.
fn hostile_names() -> Vec<&'static str> {
    vec![
        "with space",
        "single'quote",
        "double\"quote",
        "sub$(touch pwned)shell",
        "back`touch pwned`tick",
        "semi;touch pwned;colon",
        "star*glob?[a]",
        "-leading-dash",
        "Grünwald-Řeháček-ñ",
        "per%cent%A #hash",
        "all of them ' \" $(touch pwned) `touch pwned` ; * -",
    ]
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pdamp-quote-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// pdamp started in `work`, with no cache named by the environment.
fn pdamp(work: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pdamp"));
    c.env_remove("PDAMP_CACHE").current_dir(work);
    c
}

fn ok(c: &mut Command) -> Output {
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{c:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The paper scene made small and short (40 grains), written into `root`.
fn small_scene(root: &Path) -> PathBuf {
    let path = root.join("small.toml");
    let text = pdamp::scene::PAPER_SCENE
        .replace("count = 250", "count = 40")
        .replace("dt_s = 8.75e-8 ", "dt_s = 3.5e-7 ")
        .replace("settle_min_s = 0.25", "settle_min_s = 0.1");
    std::fs::write(&path, text).unwrap();
    path
}

const SHORT: [&str; 6] = [
    "--freqs",
    "14.5",
    "--duration",
    "0.04",
    "--transient",
    "0.01",
];

/// The entries of `dir`, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The words sh makes of `line`, by sh itself.
fn sh_words(line: &str) -> Vec<String> {
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("for w in {line}; do printf '%s\\0' \"$w\"; done"))
        .output()
        .unwrap();
    assert!(out.status.success(), "sh could not read {line:?}");
    String::from_utf8(out.stdout)
        .unwrap()
        .split('\0')
        .filter(|w| !w.is_empty())
        .map(String::from)
        .collect()
}

/// Emit, check and run the task of a one-frequency plan in `dir`; returns its sweep.csv.
fn emit_run_collect(scene: &Path, dir: &Path, work: &Path) -> Vec<u8> {
    let out = ok(pdamp(work)
        .arg("sweep")
        .arg(scene)
        .args(SHORT)
        .arg("--emit")
        .arg("slurm")
        .arg(dir));
    let script = dir.join("sweep.slurm");
    let syntax = Command::new("bash")
        .arg("-n")
        .arg(&script)
        .output()
        .unwrap();
    assert!(
        syntax.status.success(),
        "bash -n {}: {}",
        script.display(),
        String::from_utf8_lossy(&syntax.stderr)
    );

    // The printed commands read back, in sh, as the paths they name.
    let printed = String::from_utf8(out.stdout).unwrap();
    let line = |tag: &str| {
        printed
            .lines()
            .find_map(|l| l.trim_start().strip_prefix(tag))
            .unwrap_or_else(|| panic!("no {tag:?} line in {printed:?}"))
            .to_string()
    };
    assert_eq!(
        sh_words(&line("submit:")),
        ["sbatch".to_string(), script.display().to_string()]
    );
    assert_eq!(
        sh_words(&line("merge:")),
        ["pdamp", "sweep", "collect"]
            .iter()
            .map(|s| s.to_string())
            .chain([dir.display().to_string()])
            .collect::<Vec<_>>()
    );

    // The task as Slurm runs it, started from another directory.
    ok(Command::new("bash")
        .arg(&script)
        .env("SLURM_ARRAY_TASK_ID", "0")
        .env_remove("PDAMP_CACHE")
        .current_dir(work));
    ok(pdamp(work).args(["sweep", "collect"]).arg(dir));
    std::fs::read(dir.join("sweep.csv")).unwrap()
}

/// A fresh `root/work`, the working directory of every command of a test.
fn work_dir(root: &Path) -> PathBuf {
    let work = root.join("work");
    std::fs::create_dir_all(&work).unwrap();
    work
}

/// After a name's commands: nothing ran as code, nothing was written beside DIR or into the
/// working directory.
fn nothing_outside(name: &str, parent: &Path, work: &Path) {
    assert!(
        entries(work).is_empty(),
        "{name:?}: written into the working directory (a name ran as code?): {:?}",
        entries(work)
    );
    assert_eq!(
        entries(parent),
        [name.to_string()],
        "{name:?}: wrote outside DIR"
    );
}

#[test]
fn emitted_scripts_carry_any_directory_name_as_data() {
    let root = temp("emit");
    let scene = small_scene(&root);
    let work = work_dir(&root);
    let plain = emit_run_collect(&scene, &root.join("plain"), &work);
    let parent = root.join("hostile");
    for name in hostile_names() {
        std::fs::create_dir_all(&parent).unwrap();
        let dir = parent.join(name);
        let bytes = emit_run_collect(&scene, &dir, &work);
        assert!(
            bytes == plain,
            "{name:?}: sweep.csv differs from the plain directory's"
        );
        // The figures of the collected sweep, into the same directory.
        ok(pdamp(&work).arg("figures").arg(&dir).arg("--svg-only"));
        nothing_outside(name, &parent, &work);
        std::fs::remove_dir_all(&parent).unwrap();
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn every_command_that_takes_a_path_works_in_a_hostile_directory() {
    let root = temp("commands");
    let scene = small_scene(&root);
    let work = work_dir(&root);
    let liggghts = Command::new("sh")
        .args(["-c", "command -v liggghts"])
        .output()
        .is_ok_and(|o| o.status.success());
    let parent = root.join("hostile");
    for name in hostile_names() {
        std::fs::create_dir_all(&parent).unwrap();
        let dir = parent.join(name);
        let cache = dir.join("cache");
        ok(pdamp(&work)
            .arg("run")
            .arg(&scene)
            .args(["--freq", "14.5", "--duration", "0.02", "--out"])
            .arg(dir.join("run"))
            .arg("--cache")
            .arg(&cache));
        ok(pdamp(&work)
            .arg("sweep")
            .arg(&scene)
            .args(SHORT)
            .args(["--no-figures", "--jobs", "1", "--out"])
            .arg(dir.join("sweep"))
            .arg("--cache")
            .arg(&cache));
        ok(pdamp(&work)
            .arg("gap-scan")
            .arg(&scene)
            .args([
                "--lz",
                "0.1:0.12:2",
                "--duration",
                "0.03",
                "--transient",
                "0.01",
            ])
            .args(["--svg-only", "--jobs", "1", "--out"])
            .arg(dir.join("gap"))
            .arg("--cache")
            .arg(&cache));
        let case = dir.join("case");
        let out = ok(pdamp(&work)
            .args(["liggghts", "write", "--case", "oblique", "--out"])
            .arg(&case));
        let hint = String::from_utf8(out.stdout).unwrap();
        // Between the first backquote after "run it with " and the line's last one: the
        // name itself may hold backquotes.
        let pasted = hint
            .split_once("run it with `")
            .and_then(|(_, t)| t.trim_end().strip_suffix('`'))
            .unwrap_or_else(|| panic!("no hint in {hint:?}"));
        assert_eq!(
            sh_words(pasted),
            ["pdamp", "liggghts", "run"]
                .iter()
                .map(|s| s.to_string())
                .chain([case.display().to_string()])
                .collect::<Vec<_>>(),
            "the printed hint does not name the case"
        );
        if liggghts {
            ok(pdamp(&work).args(["liggghts", "run"]).arg(&case));
        }
        nothing_outside(name, &parent, &work);
        std::fs::remove_dir_all(&parent).unwrap();
    }
    if !liggghts {
        eprintln!("liggghts run skipped: liggghts not found (apt-get install -y liggghts)");
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn names_no_script_can_carry_are_refused_before_anything_is_written() {
    let root = temp("refused");
    let scene = small_scene(&root);
    let work = work_dir(&root);
    for (name, says) in [
        ("line\nbreak", "line break"),
        ("back\\slash", "backslash"),
        ("my-HetJob-dir", "heterogeneous"),
    ] {
        let dir = root.join(name);
        let out = pdamp(&work)
            .arg("sweep")
            .arg(&scene)
            .args(SHORT)
            .arg("--emit")
            .arg("slurm")
            .arg(&dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name:?}: {err}");
        assert!(
            err.contains(says),
            "{name:?}: the refusal does not say why: {err}"
        );
        assert!(!dir.exists(), "{name:?}: refused, but the plan was written");
    }
    let _ = std::fs::remove_dir_all(&root);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// What sh reads back from the quoted word is the string itself (any text without NUL,
    /// blanks, quotes, newlines and non-ASCII included), and path_arg never starts with `-`.
    #[test]
    fn the_shell_reads_back_what_was_quoted(s in "[^\u{0}]{0,24}") {
        let quoted = pdamp::io::shell::quote(&s);
        for shell in ["sh", "bash"] {
            let out = Command::new(shell)
                .arg("-c")
                .arg(format!("printf '%s' {quoted}"))
                .output()
                .unwrap();
            prop_assert!(out.status.success(), "{shell} rejected {quoted:?}");
            prop_assert_eq!(String::from_utf8_lossy(&out.stdout).into_owned(), s.clone());
        }
        let arg = pdamp::io::shell::path_arg(Path::new(&s));
        prop_assert!(!sh_words(&arg).first().is_some_and(|w| w.starts_with('-')));
    }
}
