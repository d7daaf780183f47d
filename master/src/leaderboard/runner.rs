//! The runs of a leaderboard as child processes: each (entry, record) pair is one `marths
//! run` (the arguments of board.rs) in its own process, `workers` at a time, each under a
//! wall-clock timeout after which it is killed. A child that exits non-zero, dies of a
//! signal or times out is a failed run with its reason; so is one that leaves no readable
//! indices.json. The other runs go on.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use crate::indices::Indices;
use crate::run_report::Report;

/// One child run.
#[derive(Clone, Debug)]
pub struct Job {
    /// Its result folder (OUT/ENTRY/RECORD), emptied of an earlier run's indices.json and
    /// error.txt before it starts.
    pub dir: PathBuf,
    /// The arguments after the program.
    pub args: Vec<String>,
}

/// Why a run failed.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    /// One line: the first `error:` line of its stderr, the signal, the timeout, or what is
    /// wrong with its indices.json.
    pub reason: String,
    /// The run's error.txt, when it wrote one.
    pub error_txt: Option<String>,
}

/// What a child run gave.
#[derive(Clone, Debug)]
pub struct Finished {
    /// Wall time of the child [s].
    pub wall_s: f64,
    /// Every trial's indices, or why there are none.
    pub outcome: Result<Vec<Indices>, Failure>,
}

/// Poll interval of a running child.
const POLL: Duration = Duration::from_millis(20);

/// The name of a signal (Linux numbering), or "signal N"; a child ends by a signal on Unix only.
#[cfg(unix)]
pub fn signal_name(n: i32) -> String {
    const NAMES: [&str; 16] = [
        "", "SIGHUP", "SIGINT", "SIGQUIT", "SIGILL", "SIGTRAP", "SIGABRT", "SIGBUS", "SIGFPE",
        "SIGKILL", "SIGUSR1", "SIGSEGV", "SIGUSR2", "SIGPIPE", "SIGALRM", "SIGTERM",
    ];
    match usize::try_from(n).ok().and_then(|i| NAMES.get(i)) {
        Some(s) if cfg!(target_os = "linux") && !s.is_empty() => s.to_string(),
        _ => format!("signal {n}"),
    }
}

/// The reason of a child that did not exit with status 0.
fn reason(status: ExitStatus, stderr: &str) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(s) = status.signal() {
            return format!("killed by {}", signal_name(s));
        }
    }
    let first = stderr
        .lines()
        .find_map(|l| l.trim().strip_prefix("error:"))
        .map(|l| l.trim().to_string());
    let last = stderr.lines().rev().find(|l| !l.trim().is_empty());
    match (first, status.code(), last) {
        (Some(e), _, _) => e,
        (None, Some(c), Some(l)) => format!("exit status {c}: {}", l.trim()),
        (None, Some(c), None) => format!("exit status {c}"),
        (None, None, _) => format!("ended without a status ({status})"),
    }
}

/// Every trial's indices from the indices.json in `dir`.
fn read_indices(dir: &Path) -> Result<Vec<Indices>, String> {
    let path = dir.join("indices.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("the run left no readable {}: {e}", path.display()))?;
    let report: Report = serde_json::from_str(&text)
        .map_err(|e| format!("{} is not an indices.json: {e}", path.display()))?;
    if report.trials.is_empty() {
        return Err(
            "the run has no J1..J10 (its system lacks the benchmark's instances)".to_string(),
        );
    }
    Ok(report.trials.into_iter().map(|t| t.indices).collect())
}

/// Run `program` with the job's arguments, killed after `timeout`.
pub fn run_one(program: &Path, job: &Job, timeout: Duration) -> Finished {
    let begin = Instant::now();
    let outcome = (|| {
        std::fs::create_dir_all(&job.dir)
            .map_err(|e| format!("cannot create {}: {e}", job.dir.display()))?;
        for stale in ["indices.json", "error.txt"] {
            let _ = std::fs::remove_file(job.dir.join(stale));
        }
        // stderr into a file, not a pipe: nothing to drain while it runs, and a process the
        // child started cannot keep the leaderboard waiting on the pipe after a kill
        let log = job.dir.join("stderr.txt");
        let file = std::fs::File::create(&log)
            .map_err(|e| format!("cannot create {}: {e}", log.display()))?;
        let mut child = Command::new(program)
            .args(&job.args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(file)
            .spawn()
            .map_err(|e| format!("cannot start {}: {e}", program.display()))?;
        let status = loop {
            match child.try_wait() {
                Ok(Some(s)) => break Ok(s),
                Ok(None) if begin.elapsed() >= timeout => {
                    let _ = child.kill();
                    let _ = child.wait();
                    break Err(format!(
                        "timed out after {} s of wall time (killed)",
                        timeout.as_secs_f64()
                    ));
                }
                Ok(None) => std::thread::sleep(POLL),
                Err(e) => {
                    let _ = child.kill();
                    break Err(format!("cannot wait for the run: {e}"));
                }
            }
        };
        let stderr = std::fs::read(&log)
            .map(|b| String::from_utf8_lossy(&b).into_owned())
            .unwrap_or_default();
        if stderr.trim().is_empty() {
            let _ = std::fs::remove_file(&log);
        }
        match status? {
            s if s.success() => read_indices(&job.dir),
            s => Err(reason(s, &stderr)),
        }
    })();
    Finished {
        wall_s: begin.elapsed().as_secs_f64(),
        outcome: outcome.map_err(|reason| Failure {
            reason,
            error_txt: std::fs::read_to_string(job.dir.join("error.txt"))
                .ok()
                .map(|t| t.trim_end().to_string())
                .filter(|t| !t.is_empty()),
        }),
    }
}

/// Run every job, `workers` at a time (a progress bar on stderr when `progress`); the
/// results in the order of `jobs`.
pub fn run_all(
    program: &Path,
    jobs: &[Job],
    workers: usize,
    timeout: Duration,
    progress: bool,
) -> Result<Vec<Finished>, String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers.max(1))
        .build()
        .map_err(|e| format!("cannot start {workers} worker threads: {e}"))?;
    let bar = crate::progress::bar(
        jobs.len() as u64,
        "leaderboard runs [{bar:40}] {pos}/{len} {elapsed} {msg}",
        progress,
    );
    let failed = std::sync::atomic::AtomicUsize::new(0);
    let mut done: Vec<Option<Finished>> = vec![None; jobs.len()];
    pool.scope(|s| {
        for (job, slot) in jobs.iter().zip(done.iter_mut()) {
            let (bar, failed) = (&bar, &failed);
            s.spawn(move |_| {
                let f = run_one(program, job, timeout);
                if f.outcome.is_err() {
                    let n = failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    bar.set_message(format!("{n} failed"));
                }
                bar.inc(1);
                *slot = Some(f);
            });
        }
    });
    bar.finish_and_clear();
    Ok(done.into_iter().flatten().collect())
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    fn sh(dir: &Path, script: &str, timeout: f64) -> Finished {
        let job = Job {
            dir: dir.to_path_buf(),
            args: vec!["-c".into(), script.into()],
        };
        run_one(Path::new("/bin/sh"), &job, Duration::from_secs_f64(timeout))
    }

    fn failure(f: &Finished) -> &Failure {
        f.outcome.as_ref().expect_err("the run should have failed")
    }

    /// The four ways a child fails, each with its reason, and error.txt kept beside it.
    #[test]
    fn failed_children_say_why() {
        let d = tempfile::tempdir().unwrap();
        // the child runs in the parent's folder: it writes error.txt by its absolute path
        let dir = d.path().display().to_string();
        let f = sh(
            d.path(),
            &format!("echo note >&2; echo 'error: unknown variable controller.nope' >&2; echo the detail > {dir}/error.txt; exit 1"),
            30.0,
        );
        assert_eq!(
            failure(&f),
            &Failure {
                reason: "unknown variable controller.nope".into(),
                error_txt: Some("the detail".into())
            }
        );
        assert!(std::fs::read_to_string(d.path().join("stderr.txt"))
            .unwrap()
            .contains("controller.nope"));
        // an old error.txt does not outlive the next run
        let f = sh(d.path(), "echo last words >&2; exit 3", 30.0);
        assert_eq!(
            failure(&f),
            &Failure {
                reason: "exit status 3: last words".into(),
                error_txt: None
            }
        );
        assert_eq!(
            failure(&sh(d.path(), "kill -SEGV $$", 30.0)).reason,
            "killed by SIGSEGV"
        );
        // the shell is killed; the sleep it started outlives it without holding anything up
        let f = sh(d.path(), "sleep 3; echo done", 0.3);
        assert_eq!(
            failure(&f).reason,
            "timed out after 0.3 s of wall time (killed)"
        );
        assert!(f.wall_s < 2.5, "{}", f.wall_s);
        // exit 0 without indices.json
        assert!(failure(&sh(d.path(), "exit 0", 30.0))
            .reason
            .contains("left no readable"));
    }

    #[test]
    fn a_run_that_writes_indices_gives_its_trials_and_runs_go_in_parallel() {
        let d = tempfile::tempdir().unwrap();
        let json = r#"{"trials": [{"trial": 0, "J1": [1, 2], "J2": [null, 3], "J3": [], "J4": [], "J5": [], "J6": [], "J7": [], "J8": [], "J9": [], "J10": []}], "mean": {"J1": [], "J2": [], "J3": [], "J4": [], "J5": [], "J6": [], "J7": [], "J8": [], "J9": [], "J10": []}, "tracker": null, "wall_s": 1, "realtime_factor": 2}"#;
        let jobs: Vec<Job> = (0..4)
            .map(|k| {
                let dir = d.path().join(format!("r{k}"));
                let script = format!(
                    "sleep 0.5; printf '%s' '{json}' > {}/indices.json",
                    dir.display()
                );
                Job {
                    dir,
                    args: vec!["-c".into(), script],
                }
            })
            .collect();
        let begin = Instant::now();
        let done = run_all(
            Path::new("/bin/sh"),
            &jobs,
            4,
            Duration::from_secs(30),
            false,
        )
        .unwrap();
        assert!(
            begin.elapsed() < Duration::from_millis(1800),
            "{:?}",
            begin.elapsed()
        );
        assert_eq!(done.len(), 4);
        let t = done[3].outcome.as_ref().unwrap();
        assert_eq!(t[0].J1, [1.0, 2.0]);
        assert!(t[0].J2[0].is_nan() && t[0].J2[1] == 3.0);
    }

    #[cfg(unix)]
    #[test]
    fn signals_have_their_names() {
        assert_eq!(signal_name(9), "SIGKILL");
        assert_eq!(signal_name(6), "SIGABRT");
        assert_eq!(signal_name(40), "signal 40");
    }
}
