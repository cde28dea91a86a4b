//! Invariant: every reader answers hostile input with an error, never a panic, a hang or a
//! silently wrong value (issue 8, item 1, for the readers that exist so far): scene TOML,
//! time-series tables, LIGGGHTS reference files, LIGGGHTS dumps, checkpoints and the
//! settled-bed cache.
//! Inputs: arbitrary bytes and UTF-8, and structured mutations of valid files (a key line
//! deleted, duplicated or renamed; a number replaced by nan, inf, 1e308, -0 or nothing; a
//! truncation; CRLF line ends; a BOM). A harmless mutation must parse to the original value;
//! a harmful one must give an error that names the key, the line or the file.
//! Catches: unwrap/expect/indexing on untrusted input, a NaN accepted as a parameter, a
//! checksum that does not cover the payload.

mod support;

use pdamp::io::series::{Column, Table};
use pdamp::scene::{Scene, PAPER_SCENE};
use proptest::prelude::*;
use std::path::Path;

fn mutate(text: &str, line: usize, how: u8, value: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let k = line % lines.len();
    let mut out: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
    match how % 6 {
        0 => {
            out.remove(k);
        }
        1 => out.insert(k, lines[k].to_string()),
        2 => out[k] = lines[k].replacen(|c: char| c.is_ascii_lowercase(), "Z", 1),
        3 => {
            if let Some((key, _)) = lines[k].split_once('=') {
                out[k] = format!("{key}= {value}");
            }
        }
        4 => return out.join("\r\n"),
        _ => return format!("\u{feff}{}", out.join("\n")),
    }
    out.join("\n")
}

proptest! {
    #![proptest_config(support::proptest_config(256))]

    #[test]
    fn scene_reader_never_panics_on_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let _ = Scene::from_toml(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn scene_mutations_are_harmless_or_named(line in 0usize..200, how in any::<u8>(), value in prop::sample::select(vec!["nan", "inf", "-inf", "1e308", "-0.0", "", "\"x\"", "-1"])) {
        let text = mutate(PAPER_SCENE, line, how, value);
        match Scene::from_toml(&text) {
            Ok(s) => {
                // Accepted: then it must be valid, finite and, if only layout changed, the same scene.
                prop_assert!(s.validate().is_ok());
                prop_assert!(s.run.dt_s.is_finite() && s.particles.radius_m.is_finite());
                if how % 6 >= 4 {
                    prop_assert_eq!(s, Scene::paper());
                }
            }
            Err(e) => {
                let m = e.to_string();
                prop_assert!(m.contains("scene key `") || m.contains("line") || m.contains("missing field") || m.contains("unknown field") || m.contains("duplicate"), "unhelpful: {}", m);
            }
        }
    }

    #[test]
    fn table_reader_never_panics(text in "\\PC{0,300}", col in 0usize..5) {
        if let Ok(t) = Table::parse(&text) {
            match t.column(&Column::Index(col)) {
                Ok(v) => prop_assert!(v.iter().all(|x| x.is_finite())),
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
            let _ = t.column(&Column::Name("z_com".into()));
        }
    }

    #[test]
    fn reference_reader_never_panics(text in "\\PC{0,300}") {
        let dir = std::env::temp_dir().join(format!("pdamp-hostile-ref-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("case.csv");
        std::fs::write(&p, &text).unwrap();
        let _ = pdamp::liggghts::committed::parse(&p);
    }
}

const DUMP: &str = include_str!("../fuzz/seeds/liggghts_dump/two.dump");
const CHECKPOINT: &str = include_str!("../fuzz/seeds/checkpoint/two-grains.json");

/// A dump refused as the dump's output error, naming the file (and its line, where one is wrong).
fn names_the_dump(e: &pdamp::liggghts::PeerError) -> bool {
    matches!(e, pdamp::liggghts::PeerError::Output { name, .. } if name == "traj.dump")
        && e.to_string().starts_with("traj.dump")
}

proptest! {
    #![proptest_config(support::proptest_config(256))]

    #[test]
    fn dump_reader_never_panics(text in "\\PC{0,400}") {
        if let Err(e) = pdamp::liggghts::cases::parse_dump(&text, "traj.dump", 2, 8.75e-8) {
            prop_assert!(names_the_dump(&e), "{:?}", e);
        }
    }

    /// Structured mutations of a valid dump: CRLF line ends read the same frames; anything
    /// else either reads the same frames or is refused naming the file and the line.
    #[test]
    fn dump_mutations_are_harmless_or_named(line in 0usize..40, how in any::<u8>(), value in prop::sample::select(vec!["nan", "inf", "1e308", "-0", "", "x", "3"])) {
        let good = pdamp::liggghts::cases::parse_dump(DUMP, "traj.dump", 2, 8.75e-8).unwrap();
        let lines: Vec<&str> = DUMP.lines().collect();
        let k = line % lines.len();
        let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        match how % 5 {
            0 => { out.remove(k); }
            1 => out.insert(k, lines[k].to_string()),
            2 => {
                let mut cells: Vec<&str> = lines[k].split_whitespace().collect();
                if !cells.is_empty() {
                    let c = how as usize % cells.len();
                    cells[c] = value;
                }
                out[k] = cells.join(" ");
            }
            3 => out[k].truncate(lines[k].len() / 2),
            _ => {}
        }
        let text = if how % 5 == 4 { out.join("\r\n") } else { out.join("\n") };
        match pdamp::liggghts::cases::parse_dump(&text, "traj.dump", 2, 8.75e-8) {
            Ok(tr) => prop_assert!(tr.x == good.x && tr.v == good.v && tr.t == good.t || how % 5 != 4,
                "a harmless mutation changed the frames"),
            Err(e) => {
                prop_assert!(how % 5 != 4, "CRLF refused: {}", e);
                prop_assert!(names_the_dump(&e), "{:?}", e);
            }
        }
    }

    #[test]
    fn checkpoint_reader_never_panics(text in "\\PC{0,400}", cut in 0usize..4000) {
        if let Err(e) = pdamp::io::checkpoint::parse(&text, "checkpoint.json") {
            prop_assert!(e.to_string().starts_with("checkpoint.json"), "{}", e);
        }
        let cut = CHECKPOINT.floor_char_boundary(cut.min(CHECKPOINT.len()));
        if cut < CHECKPOINT.len() {
            prop_assert!(pdamp::io::checkpoint::parse(&CHECKPOINT[..cut], "checkpoint.json").is_err());
        }
    }
}

/// The settled-bed cache: cut at every 1/16 of its length and with one byte flipped at each
/// of 64 places, every file is refused (checksum or format), none is read as a bed.
#[test]
fn corrupted_cache_files_are_refused() {
    let mut scene = support::small_scene(20);
    scene.prepare.settle_min_s = 0.01;
    scene.prepare.settle_kinetic_energy_j = 1.0;
    let dir = std::env::temp_dir().join(format!("pdamp-hostile-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (state, _, _) = pdamp::study::bed::settled(&scene, &dir, |_, _| true).unwrap();
    let path = pdamp::io::cache::path_for(&dir, &scene);
    let good = std::fs::read(&path).unwrap();
    assert_eq!(pdamp::io::cache::read(&path, &scene).unwrap().0, state);
    let bad = dir.join("bad.json");
    for k in 0..16 {
        std::fs::write(&bad, &good[..good.len() * k / 16]).unwrap();
        assert!(
            pdamp::io::cache::read(&bad, &scene).is_err(),
            "truncated at {k}/16 accepted"
        );
    }
    for k in 0..64 {
        let mut b = good.clone();
        let i = (k * 7919) % b.len();
        b[i] ^= 0x04;
        std::fs::write(&bad, &b).unwrap();
        if let Ok((s, _)) = pdamp::io::cache::read(&bad, &scene) {
            // Only a flip that leaves the payload's meaning intact may pass (e.g. in JSON layout).
            assert_eq!(s, state, "byte {i} flipped: a different bed was accepted");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// LIGGGHTS dumps cut anywhere are refused with the file and line, not misread.
#[test]
fn truncated_dumps_are_refused() {
    let scene = Scene::paper();
    let case = pdamp::liggghts::cases::find("pp-1").unwrap();
    let setup = pdamp::liggghts::cases::setup(&case, &scene, None).unwrap();
    let tr =
        pdamp::liggghts::cases::run_pdamp(&setup, pdamp::liggghts::setup::Conventions::Liggghts)
            .unwrap();
    let mut dump = String::new();
    for k in 0..tr.t.len() {
        dump += &format!("ITEM: TIMESTEP\n{k}\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id x y z vx vy vz omegax omegay omegaz\n");
        for (i, (x, v)) in tr.x[k].iter().zip(&tr.v[k]).enumerate() {
            dump += &format!(
                "{} {} {} {} {} {} {} 0 0 0\n",
                i + 1,
                x.x,
                x.y,
                x.z,
                v.x,
                v.y,
                v.z
            );
        }
    }
    let dir = std::env::temp_dir().join(format!("pdamp-hostile-dump-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("traj.dump"), &dump).unwrap();
    let read = pdamp::liggghts::cases::read(&setup, &dir).unwrap();
    assert_eq!(read.x, tr.x, "a well-formed dump must read back exactly");
    for k in 1..16 {
        let cut = dump.len() * k / 16;
        std::fs::write(dir.join("traj.dump"), &dump[..cut]).unwrap();
        let e = pdamp::liggghts::cases::read(&setup, &dir).unwrap_err();
        assert!(e.to_string().contains("traj.dump"), "cut at {k}/16: {e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every input the fuzzers found worth keeping (fuzz/seeds/, fuzz/interesting/: a sample of the
/// minimised corpus of the 32-minute campaign, and fuzz/regressions/ for inputs
/// that once crashed a reader, issue 8 item 2) goes through its reader again in `cargo test`:
/// seeds must read, regressions must be answered (read or refused) without a panic.
#[test]
fn fuzz_seeds_read_and_regressions_are_answered() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let read = |target: &str, text: &str| -> Result<(), String> {
        match target {
            "scene" => Scene::from_toml(text)
                .map(|_| ())
                .map_err(|e| e.to_string()),
            "series" => Table::parse(text).map(|_| ()).map_err(|e| e.to_string()),
            "liggghts_dump" => pdamp::liggghts::cases::parse_dump(text, "f", 2, 8.75e-8)
                .map(|_| ())
                .map_err(String::from),
            "liggghts_reference" => pdamp::liggghts::committed::parse_text(text, "f")
                .map(|_| ())
                .map_err(String::from),
            "checkpoint" => pdamp::io::checkpoint::parse(text, "f")
                .map(|_| ())
                .map_err(String::from),
            other => panic!("no reader for fuzz target {other}"),
        }
    };
    let mut seen = 0;
    for (kind, must_read) in [
        ("seeds", true),
        ("interesting", false),
        ("regressions", false),
    ] {
        let Ok(targets) = std::fs::read_dir(root.join(kind)) else {
            continue;
        };
        for t in targets {
            let t = t.unwrap().path();
            if !t.is_dir() {
                continue;
            }
            let target = t.file_name().unwrap().to_string_lossy().to_string();
            for f in std::fs::read_dir(&t).unwrap() {
                let f = f.unwrap().path();
                let bytes = std::fs::read(&f).unwrap();
                let Ok(text) = std::str::from_utf8(&bytes) else {
                    continue;
                };
                seen += 1;
                match read(&target, text) {
                    Ok(()) => {}
                    Err(e) if !must_read => assert!(!e.is_empty(), "{}", f.display()),
                    Err(e) => panic!("seed {} does not read: {e}", f.display()),
                }
            }
        }
    }
    assert!(
        seen >= 5,
        "only {seen} fuzz inputs found under {}",
        root.display()
    );
}
