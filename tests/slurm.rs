//! Invariant: the cluster path gives the same sweep as the local one (issue 6, item 8): a
//! plan emitted as a Slurm job array, run by a real single-node Slurm (slurmctld, slurmd and
//! munged started here under a temporary directory), and merged with `pdamp sweep collect`,
//! writes the same sweep.csv bytes as `pdamp sweep` on this machine; resubmitting the
//! finished array redoes nothing.
//! The plan's directory is named with blanks, quotes, `$( )`, `%` and `#` (issue 40): Slurm
//! must read its #SBATCH --output whole, with one log a task, and the shell run none of it.
//! Catches: a task index that maps to the wrong frequency, tasks that settle different beds,
//! a collect that depends on where the runs happened, a script that cannot run unattended,
//! a path Slurm or the shell reads other than as it was written.
//!
//! Needs the Debian packages slurm-wlm and munge (`.ci/run` installs them and sets
//! PDAMP_REQUIRE_SLURM=1, which turns their absence into a failure instead of a skip).

mod support;
use support::{pdamp, succeeds};

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn have(program: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {program}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The daemons, stopped when the test ends however it ends.
struct Cluster {
    dir: PathBuf,
    children: Vec<Child>,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for c in &mut self.children {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Cluster {
    fn conf(&self) -> PathBuf {
        self.dir.join("slurm.conf")
    }

    fn start(dir: &Path) -> Cluster {
        let host = String::from_utf8(Command::new("hostname").arg("-s").output().unwrap().stdout)
            .unwrap()
            .trim()
            .to_string();
        for d in ["state", "spool", "munge", "log"] {
            std::fs::create_dir_all(dir.join(d)).unwrap();
        }
        let key = dir.join("munge/munge.key");
        let bytes: Vec<u8> = (0..1024u32)
            .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
            .collect();
        std::fs::write(&key, bytes).unwrap();
        let chmod = |mode: &str, p: &Path| {
            assert!(Command::new("chmod")
                .arg(mode)
                .arg(p)
                .status()
                .unwrap()
                .success())
        };
        chmod("400", &key);
        chmod("700", &dir.join("munge"));
        let socket = dir.join("munge/munge.socket");
        let mut cluster = Cluster {
            dir: dir.to_path_buf(),
            children: vec![],
        };
        let log = |name: &str| std::fs::File::create(dir.join("log").join(name)).unwrap();
        cluster.children.push(
            Command::new("munged")
                .args(["--foreground", "--force"])
                .arg(format!("--key-file={}", key.display()))
                .arg(format!("--socket={}", socket.display()))
                .arg(format!(
                    "--pid-file={}",
                    dir.join("munge/munged.pid").display()
                ))
                .arg(format!(
                    "--log-file={}",
                    dir.join("log/munged.log").display()
                ))
                .arg(format!("--seed-file={}", dir.join("munge/seed").display()))
                .stdout(log("munged.out"))
                .stderr(log("munged.err"))
                .spawn()
                .expect("munged"),
        );
        let t = Instant::now();
        while !socket.exists() {
            assert!(
                t.elapsed() < Duration::from_secs(20),
                "munged did not start"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        let port = 20000 + (std::process::id() % 20000) as u16;
        let d = dir.display();
        let conf = format!(
            "ClusterName=pdamp-test\nSlurmctldHost={host}\nSlurmUser=root\nSlurmdUser=root\n\
             AuthType=auth/munge\nAuthInfo=socket={}\nCredType=cred/munge\n\
             StateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\n\
             SlurmctldPidFile={d}/slurmctld.pid\nSlurmdPidFile={d}/slurmd.pid\n\
             SlurmctldPort={port}\nSlurmdPort={}\n\
             SlurmctldLogFile={d}/log/slurmctld.log\nSlurmdLogFile={d}/log/slurmd.log\n\
             ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
             JobAcctGatherType=jobacct_gather/none\nSelectType=select/cons_tres\n\
             SelectTypeParameters=CR_Core\nMpiDefault=none\nReturnToService=2\n\
             SchedulerType=sched/builtin\n\
             NodeName={host} CPUs=2 State=UNKNOWN\n\
             PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n",
            socket.display(),
            port + 1
        );
        std::fs::write(cluster.conf(), conf).unwrap();
        for (daemon, name) in [("slurmctld", "ctld"), ("slurmd", "d")] {
            cluster.children.push(
                Command::new(daemon)
                    .arg("-D")
                    .arg("-f")
                    .arg(cluster.conf())
                    .stdout(log(&format!("{name}.out")))
                    .stderr(log(&format!("{name}.err")))
                    .spawn()
                    .expect(daemon),
            );
        }
        // Wait for the node to be up.
        let t = Instant::now();
        loop {
            let out = cluster
                .slurm("sinfo")
                .args(["-h", "-o", "%t"])
                .output()
                .unwrap();
            let state = String::from_utf8_lossy(&out.stdout).trim().to_string();
            if state == "idle" || state == "mix" || state == "alloc" {
                break;
            }
            assert!(
                t.elapsed() < Duration::from_secs(60),
                "the Slurm node never came up (state {state:?}); logs in {}",
                dir.join("log").display()
            );
            std::thread::sleep(Duration::from_millis(250));
        }
        cluster
    }

    fn slurm(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", self.conf());
        c
    }

    /// Submit and wait for every task of the array to leave the queue.
    fn run_array(&self, script: &Path) {
        let out = self
            .slurm("sbatch")
            .arg("--parsable")
            .arg(script)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "sbatch: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let job = String::from_utf8(out.stdout).unwrap().trim().to_string();
        let t = Instant::now();
        loop {
            let q = self
                .slurm("squeue")
                .args(["-h", "-j", &job])
                .output()
                .unwrap();
            if String::from_utf8_lossy(&q.stdout).trim().is_empty() {
                break;
            }
            assert!(
                t.elapsed() < Duration::from_secs(900),
                "job {job} still queued after 15 min"
            );
            std::thread::sleep(Duration::from_millis(500));
        }
    }
}

#[test]
fn a_slurm_job_array_gives_the_local_sweep_bit_for_bit() {
    let needed = ["munged", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo"];
    if let Some(missing) = needed.iter().find(|p| !have(p)) {
        assert!(
            std::env::var_os("PDAMP_REQUIRE_SLURM").is_none(),
            "{missing} not found, and PDAMP_REQUIRE_SLURM is set (apt-get install -y slurm-wlm munge)"
        );
        eprintln!("skipped: {missing} not found (apt-get install -y slurm-wlm munge)");
        return;
    }
    let d = std::env::temp_dir().join(format!("pdamp-slurm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let scene = d.join("small.toml");
    std::fs::write(
        &scene,
        pdamp::scene::PAPER_SCENE
            .replace("count = 250", "count = 40")
            .replace("dt_s = 8.75e-8 ", "dt_s = 3.5e-7 ")
            .replace("settle_min_s = 0.25", "settle_min_s = 0.1"),
    )
    .unwrap();
    let common = [
        "--freqs",
        "9,14.5,21",
        "--duration",
        "0.06",
        "--transient",
        "0.02",
    ];

    let local = d.join("local");
    succeeds(
        pdamp()
            .arg("sweep")
            .arg(&scene)
            .args(common)
            .arg("--out")
            .arg(&local)
            .arg("--cache")
            .arg(d.join("local-cache")),
    );

    let cluster = Cluster::start(&d.join("slurm"));
    // A directory name hostile to a naive script (issue 40): blanks, both quotes, a command
    // substitution that would leave a file in $HOME, a `%` Slurm would expand, a `#` that
    // would start a comment on the #SBATCH line.
    let pwned =
        std::path::Path::new(&std::env::var("HOME").unwrap_or("/root".into())).join("pdamp-pwned");
    let _ = std::fs::remove_file(&pwned);
    let remote = d.join("remote 'q' \"dq\" $(cd;touch pdamp-pwned) 50%A #x");
    succeeds(
        pdamp()
            .arg("sweep")
            .arg(&scene)
            .args(common)
            .arg("--emit")
            .arg("slurm")
            .arg(&remote),
    );
    let script = remote.join("sweep.slurm");
    cluster.run_array(&script);
    let out = pdamp()
        .args(["sweep", "collect"])
        .arg(&remote)
        .output()
        .unwrap();
    let logs: String = std::fs::read_dir(&remote)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("slurm-"))
        .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
        .collect();
    assert!(
        out.status.success(),
        "collect: {}\n{}\ntask logs:\n{logs}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!pwned.exists(), "the directory's name ran as code");
    let logs_named: Vec<String> = std::fs::read_dir(&remote)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("slurm-") && n.ends_with(".log"))
        .collect();
    assert!(
        logs_named.len() == 3 && logs_named.iter().all(|n| !n.contains('%')),
        "Slurm did not write one log a task in the directory: {logs_named:?}"
    );
    let a = std::fs::read(local.join("sweep.csv")).unwrap();
    let b = std::fs::read(remote.join("sweep.csv")).unwrap();
    assert!(a == b, "the Slurm sweep differs from the local one");

    // Resubmitted: every task finds its frequency done.
    let before = std::fs::metadata(remote.join("f-014.500Hz/series.csv"))
        .unwrap()
        .modified()
        .unwrap();
    cluster.run_array(&script);
    let after = std::fs::metadata(remote.join("f-014.500Hz/series.csv"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(
        before, after,
        "a resubmitted array redid a finished frequency"
    );
    drop(cluster);
    let _ = std::fs::remove_dir_all(&d);
}
