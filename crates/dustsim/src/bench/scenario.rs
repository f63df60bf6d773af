//! `dustsim bench --scenario FILE`: the throughput of any scenario, stepped exactly as
//! `dustsim run` steps it, on each of several thread counts in alternating rounds.

use std::path::{Path, PathBuf};
use std::time::Instant;

use dustsim_core::model::law::ForceLaw;
use dustsim_core::model::select::LawVisitor;
use dustsim_core::pipeline::{World, WorldState};
use dustsim_io::checkpoint::load_run_checkpoint;
use dustsim_io::scenario::Scenario;
use dustsim_io::units::{Dimension, parse_quantity};

use super::account::{accounted, tell_team};
use crate::run::{Failure, human_time, load, prepared_world, restored_world, step_pool, stepping};

/// Where the scenario to time comes from.
pub enum Source {
    /// A scenario file (`--scenario`).
    File(PathBuf),
    /// A run folder whose checkpoint the timing starts from, with the scenario stored in it
    /// (`--from-checkpoint`).
    Checkpoint(PathBuf),
    /// A built-in case's scenario text, with the case's name.
    Text {
        /// The case's name.
        name: &'static str,
        /// The scenario.
        text: String,
    },
}

impl Source {
    fn label(&self) -> String {
        match self {
            Source::File(p) | Source::Checkpoint(p) => p.display().to_string(),
            Source::Text { name, .. } => name.to_string(),
        }
    }
}

/// What to time: a scenario from its start (optionally run on to a time first), or a run
/// folder's checkpoint with the scenario stored in it.
pub struct ScenarioBench {
    /// The scenario.
    pub source: Source,
    /// Simulated time to run the scenario to before timing (`--after`), as given.
    pub after: Option<String>,
    /// Timed steps per thread count.
    pub steps: u64,
    /// Rounds the timed steps are split into (at least one): each round runs every thread
    /// count in turn.
    pub rounds: u64,
    /// Thread counts, timed in turn.
    pub threads: Vec<usize>,
}

/// Rounds of the alternating measurement by default: each thread count runs a tenth of the
/// steps per round.
pub const ROUNDS: u64 = 10;

/// Steps run on each thread count before timing (caches, neighbour lists, thread start).
const WARM_UP_STEPS: u64 = 20;

impl ScenarioBench {
    /// Loads the scenario (or the checkpoint) and times it; returns the sphere-steps per
    /// second on each thread count, in the order given.
    pub fn run(self) -> Result<Vec<f64>, Failure> {
        if self.steps == 0 {
            return Err(Failure::input("--steps 0: give 1 or more steps to time"));
        }
        let (scenario, state) = match &self.source {
            Source::Checkpoint(dir) => {
                let loaded = load_run_checkpoint(dir).map_err(|e| {
                    Failure::input(format!(
                        "--from-checkpoint {}: {e} (give the folder of a run that wrote a checkpoint)",
                        dir.display()
                    ))
                })?;
                let scenario = load(
                    &format!("{} (the scenario stored in it)", loaded.path.display()),
                    &loaded.record.scenario,
                    dir,
                )?;
                (scenario, Some(Box::new(loaded.state)))
            }
            Source::File(file) => {
                let source = std::fs::read_to_string(file)
                    .map_err(|e| Failure::input(format!("cannot read {}: {e}", file.display())))?;
                let base = file.parent().map_or(PathBuf::from("."), Path::to_path_buf);
                (load(&file.display().to_string(), &source, &base)?, None)
            }
            Source::Text { name, text } => (load(name, text, Path::new("."))?, None),
        };
        let after = match &self.after {
            Some(text) => Some(parse_quantity(text, Dimension::Time).map_err(|_| {
                Failure::input(format!(
                    "--after {text:?} is not a time; give the simulated time to run to before timing, e.g. --after \"1.5 s\" ({})",
                    Dimension::Time.accepted_units()
                ))
            })?),
            None => None,
        };
        let contact = scenario.simulation.contact;
        contact.visit(Timer {
            bench: self,
            scenario,
            state,
            after,
        })
    }
}

/// The law-specific half of the scenario bench.
struct Timer {
    bench: ScenarioBench,
    scenario: Scenario,
    state: Option<Box<WorldState>>,
    after: Option<f64>,
}

impl LawVisitor for Timer {
    type Output = Result<Vec<f64>, Failure>;

    fn visit<L: ForceLaw>(self, law: L) -> Self::Output {
        let Timer {
            bench,
            scenario,
            state,
            after,
        } = self;
        let resident_before = resident_bytes();
        let mut world: World<L> = match state {
            Some(state) => restored_world(&scenario, law, *state)?,
            None => prepared_world(&scenario, law)?,
        };
        if let Some(t) = after.filter(|&t| t > world.time()) {
            let most = *bench.threads.iter().max().unwrap_or(&1);
            let start = Instant::now();
            let steps = ((t - world.time()) / world.time_step() - 1e-9).ceil() as u64;
            say!("# running {steps} steps to t = {t} s before timing, on {most} thread(s)");
            step_pool(most)?.install(|| stepping(&mut world, steps))?;
            say!(
                "# reached t = {:.6} s in {}",
                world.time(),
                human_time(start.elapsed().as_secs_f64())
            );
        }
        let resident_built = resident_bytes();
        let spheres = world.particles().len();
        say!(
            "# {}: timing {} steps on {:?} threads ({})",
            bench.source.label(),
            bench.steps,
            bench.threads,
            super::build_kind()
        );
        let pools = bench
            .threads
            .iter()
            .map(|&t| step_pool(t))
            .collect::<Result<Vec<_>, _>>()?;
        let mut copies: Vec<World<L>> = Vec::with_capacity(pools.len());
        for pool in &pools {
            let mut copy = world.clone();
            pool.install(|| stepping(&mut copy, WARM_UP_STEPS))?;
            copy.reset_stage_timings();
            copies.push(copy);
        }
        say!(
            "# {}: {} bodies, {spheres} spheres, {} pair and {} wall contacts, {:.2} candidate pairs and {:.2} listed triangles per sphere at t = {:.6} s, dt = {:.3e} s",
            bench.source.label(),
            copies[0].body_count(),
            copies[0].pair_contact_count(),
            copies[0].wall_contact_count(),
            copies[0].candidate_pairs().len() as f64 / spheres.max(1) as f64,
            copies[0].listed_triangles() as f64 / spheres.max(1) as f64,
            copies[0].time(),
            copies[0].time_step()
        );
        let rounds = bench.rounds.max(1);
        let per_round = bench.steps.div_ceil(rounds);
        let counts_before = (
            copies[0].neighbour_rebuilds(),
            copies[0].mesh_proximity_checks(),
        );
        // Seconds of each round, per thread count.
        let mut round_times = vec![Vec::with_capacity(rounds as usize); copies.len()];
        // Before each round, when more than one thread count is timed: how far apart the
        // cores are (`cores::round_trip`), seconds.
        let several = bench.threads.iter().any(|&t| t > 1);
        let mut trips = Vec::with_capacity(rounds as usize);
        // What each thread count's team did in each round.
        let mut accounts = vec![Vec::with_capacity(rounds as usize); copies.len()];
        for _ in 0..rounds {
            if several && let Some(trip) = super::cores::round_trip() {
                trips.push(trip.as_secs_f64());
            }
            for (((copy, pool), times), (&threads, accounts)) in copies
                .iter_mut()
                .zip(&pools)
                .zip(&mut round_times)
                .zip(bench.threads.iter().zip(&mut accounts))
            {
                let start = Instant::now();
                let (stepped, account) =
                    accounted(threads, || pool.install(|| stepping(copy, per_round)));
                stepped?;
                times.push(start.elapsed().as_secs_f64());
                accounts.push(account);
            }
        }
        let steps = per_round * rounds;
        let rate_of = |seconds: f64, steps: u64| spheres as f64 * steps as f64 / seconds;
        let rates: Vec<f64> = round_times
            .iter()
            .map(|times| rate_of(times.iter().sum(), steps))
            .collect();
        let label = bench.source.label();
        for (((&threads, rate), copy), times) in bench
            .threads
            .iter()
            .zip(&rates)
            .zip(&copies)
            .zip(&round_times)
        {
            let per_round_rates: Vec<f64> = times.iter().map(|&t| rate_of(t, per_round)).collect();
            tell!(
                "{label}/{threads}-thread{}: {rate:.3e} sphere-steps/s ({:.1} us per step over {steps} steps; {})",
                if threads == 1 { "" } else { "s" },
                1e6 * spheres as f64 / rate,
                Spread::of(&per_round_rates).describe(rounds, |x| format!("{x:.3e}"))
            );
            say!("#   stages: {}", super::stage_shares(copy));
        }
        say!(
            "#   {} neighbour rebuilds and {} mesh proximity checks in the {steps} timed steps",
            copies[0].neighbour_rebuilds() - counts_before.0,
            copies[0].mesh_proximity_checks() - counts_before.1
        );
        if let Some(base) = bench.threads.iter().position(|&t| t == 1) {
            for ((&threads, rate), times) in bench.threads.iter().zip(&rates).zip(&round_times) {
                if threads != 1 {
                    // Each round's own ratio: the two counts ran one after the other in it.
                    let ratios: Vec<f64> = round_times[base]
                        .iter()
                        .zip(times)
                        .map(|(one, many)| one / many)
                        .collect();
                    tell!(
                        "{label}/speed-up: {:.2} on {threads} threads (over 1 thread; in each round: {})",
                        rate / rates[base],
                        Spread::of(&ratios).describe(rounds, |x| format!("{x:.2}"))
                    );
                    tell_ratios_by_trip(&trips, &ratios);
                }
            }
        }
        tell_team(&label, &bench.threads, &accounts, per_round);
        tell_round_trips(&trips);
        let same = copies
            .windows(2)
            .all(|w| w[0].particles().positions() == w[1].particles().positions());
        if copies.len() > 1 {
            tell_same(same);
        }
        if let (Some(before), Some(built)) = (resident_before, resident_built) {
            let bytes = built.saturating_sub(before) as f64;
            say!(
                "#   memory: {:.0} bytes per sphere (the process's resident memory grew by {:.1} MB as the world was built and prepared)",
                bytes / spheres.max(1) as f64,
                bytes / 1e6
            );
        }
        Ok(rates)
    }
}

/// The median and the range of a set of per-round figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Spread {
    median: f64,
    min: f64,
    max: f64,
}

impl Spread {
    /// The spread of `values` (at least one).
    pub(super) fn of(values: &[f64]) -> Self {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        Self {
            median,
            min: sorted[0],
            max: sorted[n - 1],
        }
    }

    /// "median M, R rounds from A to B" of `rounds` rounds, each figure written by `show`.
    pub(super) fn describe(&self, rounds: u64, show: fn(f64) -> String) -> String {
        format!(
            "median {}, {rounds} round{} from {} to {}",
            show(self.median),
            if rounds == 1 { "" } else { "s" },
            show(self.min),
            show(self.max)
        )
    }
}

/// Prints the round trips measured before the rounds (`cores::round_trip`, seconds), if any.
pub(super) fn tell_round_trips(trips: &[f64]) {
    if !trips.is_empty() {
        say!(
            "#   a cache line's round trip between two threads, before each round: {} (two-thread rates depend on where the host puts the cores: docs/performance.md, \"Chunks of equal size\" and \"How far apart the cores are\")",
            Spread::of(trips).describe(trips.len() as u64, |x| format!("{:.0} ns", 1e9 * x))
        );
    }
}

/// Prints whether the results were bitwise the same on every thread count timed.
pub(super) fn tell_same(same: bool) {
    tell!(
        "results on every thread count: {}",
        if same {
            "bitwise equal"
        } else {
            "DIFFERENT (a determinism bug)"
        }
    );
}

/// Prints each round's speed-up beside the round trip measured before it, in order of the
/// round trip (when every round has one), so that a speed-up can be read against how far apart
/// the cores were.
pub(super) fn tell_ratios_by_trip(trips: &[f64], ratios: &[f64]) {
    if trips.is_empty() || trips.len() != ratios.len() {
        return;
    }
    let mut rounds: Vec<(f64, f64)> = trips.iter().copied().zip(ratios.iter().copied()).collect();
    rounds.sort_by(|a, b| a.0.total_cmp(&b.0));
    let pairs: Vec<String> = rounds
        .iter()
        .map(|(trip, ratio)| format!("{:.0} ns {ratio:.2}", 1e9 * trip))
        .collect();
    say!(
        "#   each round's speed-up after its round trip, by round trip: {}",
        pairs.join(", ")
    );
}

/// The process's resident memory, bytes (Linux: `VmRSS` of /proc/self/status; None elsewhere).
pub(super) fn resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}
