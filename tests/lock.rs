//! One writer per run directory (`pdamp::io::lock`, issue 17 item 3). Invariants: a live
//! holder's lock is never taken, a dead holder's always is (and the taker is told whose it
//! was), a lock from another host is trusted for a week, and a dropped lock leaves no file.
//! Catches: two processes interleaving rows in one series.csv, and a SIGKILLed sweep whose
//! stale lock blocks every rerun.

use pdamp::io::lock::{acquire, read, Attempt, Holder, FOREIGN_STALE_S};

fn temp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("pdamp-lock-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d.join("f-010.000Hz.lock")
}

fn write(path: &std::path::Path, h: &Holder) {
    std::fs::write(path, serde_json::to_string(h).unwrap()).unwrap();
}

#[test]
fn a_live_holder_keeps_its_lock_and_dropping_it_frees_it() {
    let path = temp("live");
    let Attempt::Taken { lock, took_over } = acquire(&path).unwrap() else {
        panic!("a free lock is taken")
    };
    assert!(took_over.is_none());
    assert_eq!(read(&path).unwrap().pid, std::process::id());
    match acquire(&path).unwrap() {
        Attempt::Busy(h) => assert_eq!(h.pid, std::process::id()),
        Attempt::Taken { .. } => panic!("a live holder's lock was taken"),
    }
    drop(lock);
    assert!(!path.exists(), "a dropped lock leaves no file");
    assert!(matches!(acquire(&path).unwrap(), Attempt::Taken { .. }));
}

#[test]
fn a_dead_holders_lock_is_taken_over_and_named() {
    let path = temp("dead");
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let dead_pid = child.id();
    child.wait().unwrap();
    let dead = Holder {
        pid: dead_pid,
        ..Holder::me()
    };
    write(&path, &dead);
    match acquire(&path).unwrap() {
        Attempt::Taken { took_over, .. } => assert_eq!(took_over.unwrap().pid, dead_pid),
        Attempt::Busy(h) => panic!("the lock of a dead process blocks: {}", h.describe()),
    }
    // A reused PID is told apart by its start time: this process is alive, but it did not
    // take this lock.
    let path = temp("reused");
    write(
        &path,
        &Holder {
            process_start: Holder::me().process_start + 1,
            ..Holder::me()
        },
    );
    assert!(matches!(
        acquire(&path).unwrap(),
        Attempt::Taken {
            took_over: Some(_),
            ..
        }
    ));
}

#[test]
fn another_hosts_lock_is_trusted_for_a_week() {
    let path = temp("foreign");
    let other = Holder {
        host: "another-node".into(),
        ..Holder::me()
    };
    write(&path, &other);
    assert!(matches!(acquire(&path).unwrap(), Attempt::Busy(_)));
    let old = Holder {
        since_unix_s: other.since_unix_s - FOREIGN_STALE_S - 1,
        ..other
    };
    write(&path, &old);
    assert!(matches!(
        acquire(&path).unwrap(),
        Attempt::Taken {
            took_over: Some(_),
            ..
        }
    ));
}

#[test]
fn an_unreadable_lock_is_stale() {
    let path = temp("garbage");
    std::fs::write(&path, b"{\"pid\": 12").unwrap();
    assert!(matches!(
        acquire(&path).unwrap(),
        Attempt::Taken {
            took_over: None,
            ..
        }
    ));
}
