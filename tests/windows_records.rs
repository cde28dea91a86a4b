//! Invariant: `pdamp analyze windows` and `pdamp analyze states` on the committed 196.83-s
//! records print, digit for digit, the tables committed beside them
//! (reference/paper/long/paper-dt/windows.txt, reference/paper/long/ensemble-13/states.txt), and
//! the ranges reference/paper/README.md quotes from them (the paper's δt at 8, 10.5 and 11 Hz
//! window by window; the 13-Hz bed's two states) are those of the rows (issue 36, item 4).
//! Catches: a change to the windowed amplitude, the windows' cut, the periods' assignment to
//! windows or the record reader that moves a committed number, and a README sentence that
//! no longer says what the records give.

use pdamp::study::windows::{self, Band, StateRule, WindowReading, WindowState};
use std::path::{Path, PathBuf};
use std::process::Command;

fn long() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/paper/long")
}

/// Each "# $ pdamp …" line of a committed table and the lines that follow it up to the next.
fn blocks(text: &str) -> Vec<(Vec<String>, Vec<String>)> {
    let mut out: Vec<(Vec<String>, Vec<String>)> = Vec::new();
    for line in text.lines() {
        if let Some(cmd) = line.strip_prefix("# $ pdamp ") {
            out.push((
                cmd.split_whitespace().map(String::from).collect(),
                Vec::new(),
            ));
        } else if let Some((_, printed)) = out.last_mut() {
            printed.push(line.to_string());
        }
    }
    out
}

fn reruns(dir: &Path, file: &str, expected_blocks: usize) {
    let committed = std::fs::read_to_string(dir.join(file)).unwrap();
    let blocks = blocks(&committed);
    assert_eq!(blocks.len(), expected_blocks, "{file}");
    for (args, table) in blocks {
        let out = Command::new(env!("CARGO_BIN_EXE_pdamp"))
            .args(&args)
            .current_dir(dir)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let printed = String::from_utf8(out.stdout).unwrap();
        assert_eq!(printed.lines().collect::<Vec<_>>(), table, "{args:?}");
    }
}

#[test]
fn the_committed_window_tables_are_what_the_commands_print() {
    reruns(&long().join("paper-dt"), "windows.txt", 2);
    reruns(&long().join("ensemble-13"), "states.txt", 1);
}

/// "lo–hi" of `x` at `decimals`, or the one value when both print alike.
fn range(x: impl IntoIterator<Item = f64>, decimals: usize) -> String {
    let v: Vec<f64> = x.into_iter().collect();
    let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (a, b) = (format!("{lo:.decimals$}"), format!("{hi:.decimals$}"));
    if a == b {
        a
    } else {
        format!("{a}–{b}")
    }
}

fn readme() -> String {
    // The README wraps its lines; a sentence is searched for with its line breaks as spaces.
    let text =
        std::fs::read_to_string(long().join("../README.md")).expect("reference/paper/README.md");
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn says(readme: &str, phrase: &str) {
    assert!(
        readme.contains(phrase),
        "reference/paper/README.md does not say {phrase:?}"
    );
}

fn window_rows(run: &str, band: &str) -> Vec<WindowReading> {
    let rec = pdamp::io::record::read(&long().join(run)).unwrap();
    windows::windows(&rec, 10.0, 10.0, &Band::parse(band).unwrap(), 2).unwrap()
}

/// The ranges over `rows` of the two peaks' frequencies (Hz, 2 decimals) and amplitudes (mm,
/// `mm` decimals), the box's half peak-to-peak (mm, `box_decimals`) and the floor impacts.
fn ranges(rows: &[WindowReading], mm: usize, box_decimals: usize) -> [String; 6] {
    let peak = |k: usize| rows.iter().map(move |r| r.peaks[k]);
    [
        range(peak(0).map(|p| p.frequency_hz), 2),
        range(peak(1).map(|p| p.frequency_hz), 2),
        range(peak(0).map(|p| 1e3 * p.amplitude), mm),
        range(peak(1).map(|p| 1e3 * p.amplitude), mm),
        range(
            rows.iter().map(|r| 1e3 * r.box_half_peak_to_peak_m),
            box_decimals,
        ),
        range(rows.iter().map(|r| r.floor_impacts_per_period), 2),
    ]
}

#[test]
fn the_readme_quotes_the_window_ranges_of_the_records() {
    let text = readme();
    // 10.5 Hz: both runs together.
    let mut both = window_rows("paper-dt/f-010.500Hz", "0.3f,0.7f");
    both.extend(window_rows("f-010.500Hz", "0.3f,0.7f"));
    assert_eq!(both.len(), 36);
    let [f0, f1, a0, a1, half, floor] = ranges(&both, 1, 2);
    says(
        &text,
        &format!("the two largest z_com peaks sit at {f0} and {f1} Hz, with {a0} mm and {a1} mm;"),
    );
    says(&text, &format!("the box's half peak-to-peak is {half} mm;"));
    says(&text, &format!("the floor impacts are {floor} a period."));
    // 11 Hz and 8 Hz: run by run.
    for (f, band, box_decimals) in [("011.000", "0.3f,0.7f", 3), ("008.000", "0.1f,0.95f", 3)] {
        let paper = ranges(
            &window_rows(&format!("paper-dt/f-{f}Hz"), band),
            2,
            box_decimals,
        );
        let sweep = ranges(&window_rows(&format!("f-{f}Hz"), band), 2, box_decimals);
        if f == "011.000" {
            says(&text, &format!(
                "the two largest z_com peaks sit at {} and {} Hz at the paper's δt ({} and {} mm), and at {} and {} Hz at the sweep's ({} and {} mm);",
                paper[0], paper[1], paper[2], paper[3], sweep[0], sweep[1], sweep[2], sweep[3]
            ));
        } else {
            says(&text, &format!(
                "the two largest z_com peaks sit at {} Hz ({} mm) and {} Hz ({} mm) at the paper's δt, and at {} Hz ({} mm) and {} Hz ({} mm) at the sweep's",
                paper[0], paper[2], paper[1], paper[3], sweep[0], sweep[2], sweep[1], sweep[3]
            ));
        }
        says(&text, &format!("is {} mm and {} mm;", paper[4], sweep[4]));
        assert_eq!(
            (paper[5].as_str(), sweep[5].as_str()),
            ("1.00", "1.00"),
            "{f} Hz"
        );
    }
}

#[test]
fn the_readme_quotes_the_states_of_the_13_hz_records() {
    let text = readme();
    let rule = StateRule {
        band: Band::parse("4.0,4.7").unwrap(),
        other: Band::parse("6.0,7.0").unwrap(),
        above: 10e-3,
        below: 5e-3,
    };
    let read = |run: &str| {
        let rec = pdamp::io::record::read(&long().join("ensemble-13").join(run)).unwrap();
        windows::states(&rec, 5.0, 10.0, &rule).unwrap()
    };
    let runs = ["../f-013.000Hz", "seed2/f-013.000Hz", "seed3/f-013.000Hz"];
    let read3: Vec<_> = runs.iter().map(|r| read(r)).collect();
    let means = |s: WindowState, which: &[usize]| {
        which
            .iter()
            .filter_map(|&k| read3[k].1.iter().find(|m| m.state == s).cloned())
            .collect::<Vec<_>>()
    };
    // A over seeds 2 and 3: seed 1's one A window after the transient (15–20 s) holds its
    // switch to B, as its f/3 amplitude says (the README says so too).
    let a = means(WindowState::A, &[1, 2]);
    says(&text, &format!(
        "≈ {} mm at f/3 and ≈ {} mm at f/2; {} floor and {} ceiling impacts a period; z_com rises to ≈ {} mm; the box moves {} mm half peak-to-peak",
        range(a.iter().map(|m| 1e3 * m.band_amplitude_m), 0),
        range(a.iter().map(|m| 1e3 * m.other_amplitude_m), 0),
        range(a.iter().map(|m| m.floor_impacts_per_period), 2),
        range(a.iter().map(|m| m.ceiling_impacts_per_period), 2),
        range(a.iter().map(|m| 1e3 * m.z_com_max_m), 0),
        range(a.iter().map(|m| 1e3 * m.box_half_peak_to_peak_m), 1),
    ));
    let seed1_a = means(WindowState::A, &[0]);
    says(&text, &format!(
        "seed 1's one A window after the transient (15–20 s), with {:.1} mm at f/3, holds its switch to B",
        1e3 * seed1_a[0].band_amplitude_m
    ));
    let b = means(WindowState::B, &[0, 1, 2]);
    says(
        &text,
        &format!(
            "{} floor and {} ceiling impacts a period; z_com reaches {} mm; the box {} mm",
            range(b.iter().map(|m| m.floor_impacts_per_period), 2),
            range(b.iter().map(|m| m.ceiling_impacts_per_period), 2),
            range(b.iter().map(|m| 1e3 * m.z_com_max_m), 0),
            range(b.iter().map(|m| 1e3 * m.box_half_peak_to_peak_m), 2),
        ),
    );
    let after_in = |k: usize, s: WindowState| {
        read3[k]
            .0
            .iter()
            .filter(|w| w.after_transient && w.state == s)
            .count()
    };
    let after = |k: usize| read3[k].0.iter().filter(|w| w.after_transient).count();
    says(
        &text,
        &format!(
            "{} of its {} windows after the transient",
            after_in(2, WindowState::A),
            after(2)
        ),
    );
    // The start from rest: B in every window; the paper's δt: B in every window after 10 s.
    let (rest, _) = read("rest/f-013.000Hz");
    assert!(rest.iter().all(|w| w.state == WindowState::B));
    says(
        &text,
        &format!("is in B in every one of its {} 5-s windows", rest.len()),
    );
    let (paper, _) = read("paper-dt/f-013.000Hz");
    let paper_after: Vec<_> = paper.iter().filter(|w| w.after_transient).collect();
    assert!(paper_after.iter().all(|w| w.state == WindowState::B));
    says(&text, &format!("in B in all {} after", paper_after.len()));
}
