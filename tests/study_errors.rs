//! Invariant: the studies' errors (`pdamp::study::error::Error`, issue 36 item 3) are of the
//! kind of their cause — a file that cannot be read, a file pdamp did not write so, an option
//! out of its bounds, nothing to work on, a checkpoint's carry that does not fit — and carry
//! what their message names (the path, the option); the command line prints that message.
//! Catches: an error built as text again (a caller can then only print it), a kind that names
//! another file or option than the message, a conversion at the edge that changes the words.

mod support;

use pdamp::io::FileError;
use pdamp::study::error::Error;
use pdamp::study::sweep::{self, Plan};
use pdamp::study::windows::Band;
use std::path::PathBuf;

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pdamp-errors-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn file_errors_name_their_file_and_what_is_wrong() {
    let dir = temp("files");
    // No plan: the plan file cannot be read.
    match sweep::read_plan(&dir).unwrap_err() {
        Error::File(FileError::Io { action, path, .. }) => {
            assert_eq!(action, "");
            assert_eq!(path, dir.join("plan.json"));
        }
        other => panic!("{other:?}"),
    }
    // A plan that is not one.
    std::fs::write(dir.join("plan.json"), "{\"format\": 3}").unwrap();
    match sweep::read_plan(&dir).unwrap_err() {
        Error::File(FileError::Malformed { path, what }) => {
            assert_eq!(path, dir.join("plan.json"));
            assert!(what.contains("not a pdamp sweep plan"), "{what}");
        }
        other => panic!("{other:?}"),
    }
    // A frequency's analysis cut short is malformed, and says so by its checksum or its JSON.
    std::fs::write(dir.join("analysis.json"), "{\"checksum\": \"00\", \"payl").unwrap();
    match sweep::read_analysis(&dir).unwrap_err() {
        FileError::Malformed { path, what } => {
            assert_eq!(path, dir.join("analysis.json"));
            assert!(what.contains("not a pdamp frequency analysis"), "{what}");
        }
        other => panic!("{other:?}"),
    }
    // Nothing to read under a root: unavailable, not a file error.
    let e = pdamp::study::twins::finished_under(&dir).unwrap_err();
    assert!(matches!(e, Error::Unavailable(_)), "{e:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn option_errors_name_the_option_their_message_names() {
    let mut scene = support::small_scene(8);
    scene.run.duration_s = 1.0;
    let e = Plan::new(&scene, vec![10.0], scene.run.duration_s, None).unwrap_err();
    assert!(
        matches!(&e, Error::Option { option, message } if option == "--transient" && message.starts_with("--transient")),
        "{e:?}"
    );
    let e = Plan::new(&scene, vec![], 0.0, None).unwrap_err();
    assert!(
        matches!(&e, Error::Option { option, .. } if option == "--freqs"),
        "{e:?}"
    );
    let e = Plan::new(&scene, vec![10.0], 0.0, None)
        .unwrap()
        .with_model(pdamp::models::Model::Lumped)
        .unwrap_err();
    assert!(
        matches!(&e, Error::Option { option, .. } if option == "--model"),
        "{e:?}"
    );
    for bad in ["4.0", "x,1", "1,-2", "0.3f,0.2f"] {
        let e = Band::parse(bad).and_then(|b| b.hz(10.0)).unwrap_err();
        assert!(
            matches!(&e, Error::Option { option, .. } if option == "band"),
            "{bad}: {e:?}"
        );
    }
}

#[test]
fn a_carry_that_does_not_fit_its_state_is_a_resume_error() {
    let scene = support::small_scene(8);
    for kind in support::engines() {
        let s = support::with_engine(&scene, kind);
        let state = pdamp::dem::prepare::fill(&s);
        let engine = support::engine(&s, kind, state.clone());
        let mut carry = engine.carry();
        carry.force.pop();
        let e = pdamp::dem::select::resume(&s, state, carry).err().unwrap();
        assert!(e.what.contains("forces for 7"), "{kind:?}: {e}");
        // Through a study it keeps its kind.
        let e = Error::from(e);
        assert!(matches!(e, Error::Resume(_)), "{e:?}");
    }
}

#[test]
fn the_command_line_prints_the_errors_message() {
    let e = sweep::parse_frequencies("5:1:1").unwrap_err();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pdamp"))
        .args(["sweep", "--freqs", "5:1:1", "--duration", "1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&e.to_string()), "{stderr} / {e}");
}

#[test]
fn a_refused_scene_is_a_scene_error_naming_its_key_and_in_a_sweep_its_frequency() {
    use pdamp::scene::SceneError;
    use pdamp::study::admit::{admit, Checks};
    let mut scene = pdamp::scene::Scene::paper();
    scene.excitation.frequency_hz = 1e9;
    let strict = Checks {
        duration: true,
        force: false,
    };
    // At its own frequency: the key, no frequency prefix.
    match admit(&scene, None, strict).unwrap_err() {
        Error::Scene(SceneError::Invalid { key, .. }) => assert_eq!(key, "excitation.frequency_hz"),
        e => panic!("expected a scene error, got {e:?}"),
    }
    // In a sweep: the first frequency refused, named, with the same kind under it.
    let e = admit(&scene, Some(&[10.0, 1e9]), strict).unwrap_err();
    assert!(e.to_string().starts_with("1000000000 Hz: "), "{e}");
    assert!(
        matches!(e.root(), Error::Scene(SceneError::Invalid { key, .. }) if *key == "excitation.frequency_hz")
    );
    // --force turns each refusal into a warning; the duration check stays a refusal.
    let forced = Checks {
        duration: true,
        force: true,
    };
    assert_eq!(admit(&scene, Some(&[10.0, 1e9]), forced).unwrap().len(), 1);
    scene.run.duration_s = scene.run.dt_s / 2.0;
    match admit(&scene, None, forced).unwrap_err() {
        Error::Scene(SceneError::Invalid { key, .. }) => assert_eq!(key, "run.duration_s"),
        e => panic!("expected the duration refused, got {e:?}"),
    }
}
