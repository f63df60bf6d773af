//! Runs a batch of scenario files as independent single-threaded `dustsim` processes, as many
//! at once as asked, each in its own run folder with its log and command line beside it;
//! finished runs are skipped and stopped ones resumed. Shared by `dustsim study` and
//! `dustsim calibrate`.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::run::{Failure, human_time};

/// Where a run folder stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// Not started.
    New,
    /// Started and stopped: it resumes.
    Stopped,
    /// Finished.
    Finished,
}

impl State {
    /// The state of the run folder `dir`, from its log's last status line.
    pub fn of(dir: &Path) -> State {
        let log = std::fs::read_to_string(dir.join("run.log")).unwrap_or_default();
        match log.lines().rev().find(|l| l.starts_with("status: ")) {
            Some("status: finished") => State::Finished,
            Some(_) => State::Stopped,
            None if dir.join("checkpoint.dsc").exists() => State::Stopped,
            None => State::New,
        }
    }

    /// In words, for listings.
    pub fn name(self) -> &'static str {
        match self {
            State::New => "to run",
            State::Stopped => "stopped (resumes)",
            State::Finished => "finished",
        }
    }
}

/// One run of a batch.
#[derive(Debug, Clone)]
pub struct Job {
    /// Its name in messages.
    pub name: String,
    /// The scenario file it runs.
    pub scenario: PathBuf,
    /// Its run folder.
    pub dir: PathBuf,
    /// Where its output goes (appended), and its command line (`.command` beside it).
    pub log: PathBuf,
    /// Another run's folder whose state it starts from (`dustsim run --start-from`).
    pub start_from: Option<PathBuf>,
}

/// How a batch ended.
#[derive(Debug, Clone, Default)]
pub struct Outcome {
    /// The names of the runs that failed.
    pub failed: Vec<String>,
    /// Whether it was interrupted (Ctrl-C) before every run finished.
    pub stopped: bool,
}

/// The simulated time a run has reached, from the last row of its time series.
pub fn simulated_time(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap_or_default();
    text.lines()
        .last()
        .and_then(|l| l.split(',').next())
        .and_then(|t| t.parse::<f64>().ok())
        .map_or("?".into(), |t| format!("{t:.1} s"))
}

/// Runs the jobs not finished yet, `at_once` at a time, until all have ended or `interrupted`
/// is set (the runs, in the same process group, stop themselves at Ctrl-C and keep their
/// checkpoints). `finished` gives the line printed after a run that finished.
pub fn run_jobs(
    jobs: &[Job],
    at_once: usize,
    interrupted: &AtomicBool,
    finished: &dyn Fn(&Job) -> String,
) -> Result<Outcome, Failure> {
    let exe = std::env::current_exe().map_err(|e| Failure::run(e.to_string()))?;
    let mut queue: Vec<usize> = (0..jobs.len())
        .filter(|&k| State::of(&jobs[k].dir) != State::Finished)
        .collect();
    queue.reverse();
    let mut running: Vec<(usize, Child, Instant)> = Vec::new();
    let mut outcome = Outcome::default();
    let started = Instant::now();
    let mut last_report = Instant::now();
    loop {
        while running.len() < at_once.max(1) && !interrupted.load(Ordering::SeqCst) {
            let Some(k) = queue.pop() else { break };
            let job = &jobs[k];
            let log = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&job.log)
                .map_err(|e| Failure::run(format!("{}: {e}", job.log.display())))?;
            let mut command = Command::new(&exe);
            match State::of(&job.dir) {
                State::New => {
                    command
                        .arg("run")
                        .arg(&job.scenario)
                        .arg("--out")
                        .arg(&job.dir)
                        .arg("--force");
                    if let Some(from) = &job.start_from {
                        command.arg("--start-from").arg(from);
                    }
                    &mut command
                }
                _ => command.arg("resume").arg(&job.dir),
            };
            command.args(["--threads", "1"]);
            let line = format!("{command:?}");
            let _ = std::fs::write(job.log.with_extension("command"), format!("{line}\n"));
            let child = command
                .stdin(Stdio::null())
                .stdout(log.try_clone().map_err(|e| Failure::run(e.to_string()))?)
                .stderr(log)
                .spawn()
                .map_err(|e| Failure::run(format!("cannot start {line}: {e}")))?;
            say!("started  {} ({} of {})", job.name, k + 1, jobs.len());
            running.push((k, child, Instant::now()));
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(200));
        let mut k = 0;
        while k < running.len() {
            let status = running[k]
                .1
                .try_wait()
                .map_err(|e| Failure::run(e.to_string()))?;
            match status {
                None => k += 1,
                Some(status) => {
                    let (index, _, since) = running.swap_remove(k);
                    let job = &jobs[index];
                    let took = human_time(since.elapsed().as_secs_f64());
                    if status.success() {
                        say!("finished {} in {took}: {}", job.name, finished(job));
                    } else if status.code() == Some(130) {
                        say!(
                            "stopped  {} after {took} (resumes when run again)",
                            job.name
                        );
                    } else {
                        say!(
                            "failed   {} after {took} (exit {:?}); see {}",
                            job.name,
                            status.code(),
                            job.log.display()
                        );
                        outcome.failed.push(job.name.clone());
                    }
                }
            }
        }
        if last_report.elapsed() > Duration::from_secs(60) && !running.is_empty() {
            last_report = Instant::now();
            let now: Vec<String> = running
                .iter()
                .map(|(k, _, _)| {
                    format!("{} at t = {}", jobs[*k].name, simulated_time(&jobs[*k].dir))
                })
                .collect();
            say!(
                "after {}: {} to start; running {}",
                human_time(started.elapsed().as_secs_f64()),
                queue.len(),
                now.join(", ")
            );
        }
    }
    outcome.stopped = interrupted.load(Ordering::SeqCst) || !queue.is_empty();
    Ok(outcome)
}
