//! Invariant: `pdamp witnesses` on the nine committed 196.83-s records, with the committed
//! twins, prints, digit for digit, the tables committed in reference/paper/long/witnesses.txt
//! (the witnesses and the regime decided with the twins), which reference/paper/README.md
//! quotes (issue 35 items 4–5: the time-series witnesses and the verdict of every detail
//! frequency).
//! Catches: a change to the 0-1 test, the surrogates, the section, the record reader or the
//! verdict rule that moves a committed number or regime without the table and the README
//! being redone.

mod support;
use support::succeeds;

#[test]
fn the_committed_witness_table_is_what_the_command_prints() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/paper/long");
    let committed = std::fs::read_to_string(dir.join("witnesses.txt")).unwrap();
    let mut lines = committed.lines();
    let command = lines.next().unwrap();
    let runs: Vec<&str> = command
        .trim_start_matches("# pdamp witnesses ")
        .split("   (")
        .next()
        .unwrap()
        .split_whitespace()
        .collect();
    assert_eq!(runs.len(), 9, "{command}");
    // The options, as the header's "(in reference/paper/long; OPTIONS)" gives them.
    let options: Vec<&str> = command
        .rsplit("; ")
        .next()
        .unwrap()
        .trim_end_matches(')')
        .split_whitespace()
        .collect();
    assert!(options.contains(&"--twins"), "{command}");
    let out = succeeds(
        support::pdamp()
            .arg("witnesses")
            .args(&runs)
            .args(&options)
            .current_dir(&dir),
    );
    let printed = String::from_utf8(out.stdout).unwrap();
    let table: Vec<&str> = lines.collect();
    assert_eq!(printed.lines().collect::<Vec<_>>(), table);
}
