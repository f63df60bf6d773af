//! `dustsim bench`: throughput of the engine's benchmark cases, or of any scenario
//! (`--scenario`), in particle-steps per second.

mod account;
mod cores;
mod scenario;
mod tester_cases;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, ValueEnum};
use dustsim_core::isa::InstructionSet;
use dustsim_core::model::law::{ContactLaw, ForceLaw};
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::RelativeConstantTorque;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::team::TeamAccount;
use dustsim_testers::scene::{settled_bed, settled_pellet_bed};

use scenario::Spread;

/// The law of the benchmark beds.
type BenchLaw = ContactLaw<Hertz, Mindlin, RelativeConstantTorque>;

/// Options of `dustsim bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Thread counts to time, e.g. `1,2` (default: 1 and every core). The built-in cases
    /// time 1 thread and the largest count given.
    #[arg(long, value_delimiter = ',')]
    threads: Vec<usize>,
    /// Cases to run (default: all).
    #[arg(long = "case", value_enum, conflicts_with_all = ["scenario", "from_checkpoint"])]
    cases: Vec<Case>,
    /// Scale the number of timed steps of the built-in cases (e.g. 0.2 for a quick look).
    #[arg(long, default_value_t = 1.0)]
    steps_scale: f64,
    /// Time this scenario file instead of the built-in cases, stepped as `dustsim run` steps it.
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Start the timing from this run folder's checkpoint (with the scenario stored in it),
    /// e.g. a settled bed or a turning drum.
    #[arg(long, value_name = "DIR")]
    from_checkpoint: Option<PathBuf>,
    /// With --scenario: run to this simulated time before timing (e.g. "1.5 s", so that a
    /// poured fill has settled).
    #[arg(long, value_name = "TIME")]
    after: Option<String>,
    /// With --scenario or --from-checkpoint: steps timed on each thread count.
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// Rounds the timed steps are split into: each round runs every thread count (and every
    /// variant of a case) in turn, after measuring how far apart two threads' cores are, and
    /// the report gives the spread over the rounds of each rate and of the speed-up (more
    /// rounds: a steadier median on a busy machine).
    #[arg(long, default_value_t = scenario::ROUNDS, value_parser = parse_rounds)]
    rounds: u64,
    /// The instruction set of the contact loops: `baseline` (SSE2), `avx2` or `avx512`
    /// (default: the widest this CPU has). The results are bitwise the same with each; this
    /// measures one against another.
    #[arg(long, value_name = "SET", value_parser = parse_isa)]
    isa: Option<InstructionSet>,
}

/// An instruction set by its name.
/// A number of rounds for `--rounds`: a whole number, at least one.
fn parse_rounds(text: &str) -> Result<u64, String> {
    match text.parse::<u64>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!(
            "`{text}` is not a number of rounds: give a whole number of at least 1 (each round times every thread count once)"
        )),
    }
}

fn parse_isa(name: &str) -> Result<InstructionSet, String> {
    InstructionSet::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = InstructionSet::ALL.iter().map(|i| i.name()).collect();
        format!("`{name}` is none of {}", names.join(", "))
    })
}

/// A benchmark case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Case {
    /// Settled bed of 10 000 spheres.
    #[value(name = "bed-10k")]
    Bed10k,
    /// Settled bed of 100 000 spheres.
    #[value(name = "bed-100k")]
    Bed100k,
    /// The EN 15051 mesh drum (with vanes, without, and tessellated ten times finer) and the
    /// analytic cylinder of the same size, 2 000 spheres, turning at 4 rpm.
    #[value(name = "drum-2k")]
    Drum2k,
    /// As drum-2k with 50 000 spheres.
    #[value(name = "drum-50k")]
    Drum50k,
    /// Settled bed of 20 000 rigid pellet-4s clumps (80 000 spheres), beside a settled bed of
    /// 80 000 spheres.
    #[value(name = "pellets-20k")]
    Pellets20k,
    /// The EN 15051 drum (mesh, eight vanes) with 400 spheres of 3.7 mm, settled and turning
    /// at 4 rpm: the standard test with one-sphere pellets.
    #[value(name = "en15051-spheres")]
    En15051Spheres,
    /// As en15051-spheres with 1 600 spheres (about the spheres of the pellet sample, as free
    /// spheres: a dense bed).
    #[value(name = "en15051-spheres-1600")]
    En15051Spheres1600,
    /// The EN 15051 drum with the 35 cm^3 sample as 417 rigid pellet-4s clumps (1 668
    /// spheres), settled and turning: the standard test as the source paper runs it.
    #[value(name = "en15051-pellets")]
    En15051Pellets,
    /// The slump test's column: 3 500 spheres of 3.7 mm settled in a 60 mm tube.
    #[value(name = "slump-3500")]
    Slump3500,
    /// Settled bed of 1 000 000 spheres, with the memory per sphere (about 2 GB and 20
    /// minutes on two cores, most of it settling: not in the default set).
    #[value(name = "bed-1m")]
    Bed1m,
}

impl Case {
    fn name(self) -> &'static str {
        match self {
            Case::Bed10k => "bed-10k",
            Case::Bed100k => "bed-100k",
            Case::Drum2k => "drum-2k",
            Case::Drum50k => "drum-50k",
            Case::Pellets20k => "pellets-20k",
            Case::En15051Spheres => "en15051-spheres",
            Case::En15051Spheres1600 => "en15051-spheres-1600",
            Case::En15051Pellets => "en15051-pellets",
            Case::Slump3500 => "slump-3500",
            Case::Bed1m => "bed-1m",
        }
    }

    fn count(self) -> usize {
        match self {
            Case::Bed10k => 10_000,
            Case::Bed100k => 100_000,
            Case::Drum2k => 2_000,
            Case::Drum50k => 50_000,
            Case::Pellets20k => 20_000,
            Case::En15051Spheres => 400,
            Case::En15051Spheres1600 => 1_600,
            Case::En15051Pellets => 417,
            Case::Slump3500 => 3_500,
            Case::Bed1m => 1_000_000,
        }
    }

    /// Timed steps: about 2e7 particle-steps per measurement.
    fn steps(self) -> u64 {
        match self {
            Case::Bed10k => 2000,
            Case::Bed100k => 200,
            Case::Drum2k => 5000,
            Case::Drum50k => 200,
            Case::Pellets20k => 250,
            Case::En15051Spheres => 20_000,
            Case::En15051Spheres1600 => 5_000,
            Case::En15051Pellets => 5_000,
            Case::Slump3500 => 3_000,
            Case::Bed1m => 20,
        }
    }

    /// Simulated time the drum cases run before timing, s (the spheres start in dense layers
    /// from the bottom and settle onto the shell and vanes).
    fn settle_time(self) -> f64 {
        match self {
            Case::Drum50k => 0.1,
            _ => 0.3,
        }
    }

    /// The scenario of a case of the real tests, timed through [`scenario::ScenarioBench`].
    fn tester_scenario(self) -> Option<String> {
        match self {
            Case::En15051Spheres => Some(tester_cases::en15051_spheres(400)),
            Case::En15051Spheres1600 => Some(tester_cases::en15051_spheres(1_600)),
            Case::En15051Pellets => Some(tester_cases::en15051_pellets()),
            Case::Slump3500 => Some(tester_cases::slump_column()),
            _ => None,
        }
    }
}

/// The scenario of a drum case: the EN 15051 drum as a mesh, or as an analytic cylinder of the
/// same size, `count` polyethylene spheres of 3.8 mm in its lower half, turning at 4 rpm.
fn drum_scenario(count: usize, walls: DrumWalls) -> String {
    // Dense staggered layers from the bottom: the bed settles within the settling time.
    let geometry = match walls {
        DrumWalls::MeshWithVanes => "preset = \"en15051\"",
        DrumWalls::MeshWithoutVanes => "preset = \"en15051\"\nlifters = 0",
        DrumWalls::FineMesh => "preset = \"en15051\"\nlifters = 0\nsegments = 960",
        DrumWalls::Analytic => {
            "kind = \"cylinder\"\naxis = [1, 0, 0]\ndiameter = \"300 mm\"\nlength = \"230 mm\""
        }
    };
    tester_cases::drum(
        &tester_cases::pe_on_steel("relative", 0.05),
        "diameter = \"3.8 mm\"",
        geometry,
        count,
    )
}

/// The walls of a drum case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum DrumWalls {
    /// The EN 15051 mesh with its eight vanes.
    MeshWithVanes,
    /// The same mesh without vanes: the cost of mesh contact alone.
    MeshWithoutVanes,
    /// The mesh without vanes tessellated ten times finer (960 segments around, 587 520
    /// triangles): the cost of a fine mesh, such as a CAD file gives.
    FineMesh,
    /// The analytic cylinder of the same size.
    Analytic,
}

impl DrumWalls {
    fn label(self) -> &'static str {
        match self {
            DrumWalls::MeshWithVanes => "mesh",
            DrumWalls::MeshWithoutVanes => "mesh-no-vanes",
            DrumWalls::FineMesh => "mesh-fine",
            DrumWalls::Analytic => "analytic",
        }
    }
}

/// The world of a drum case, run for its settling time.
fn drum_world(case: Case, walls: DrumWalls, threads: usize) -> Result<World<BenchLaw>, String> {
    let text = drum_scenario(case.count(), walls);
    let (scenario, _) =
        dustsim_io::scenario::parse(&text).map_err(|d| d.render("drum case", &text))?;
    pool(threads)?.install(|| {
        let mut world = dustsim_io::build::build_world(&scenario, BenchLaw::default())
            .map_err(|e| e.to_string())?;
        world
            .run_for(case.settle_time())
            .map_err(|e| e.to_string())?;
        Ok(world)
    })
}

/// Measures a drum case: the mesh drums and the analytic one, on 1 thread and on `threads`,
/// timed in paired rounds ([`measure`]) so that the machine's load falls on all alike.
fn run_drum(case: Case, threads: usize, steps_scale: f64, rounds: u64) -> Result<(), String> {
    let steps = ((case.steps() as f64 * steps_scale).round() as u64).max(1);
    let variants = [
        DrumWalls::MeshWithVanes,
        DrumWalls::MeshWithoutVanes,
        DrumWalls::FineMesh,
        DrumWalls::Analytic,
    ];
    let mut worlds = Vec::new();
    for walls in variants {
        let world = drum_world(case, walls, threads)?;
        say!(
            "# {}-{}: {} spheres, {} pair and {} wall contacts after {} s",
            case.name(),
            walls.label(),
            world.particles().len(),
            world.pair_contact_count(),
            world.wall_contact_count(),
            case.settle_time()
        );
        worlds.push(world);
    }
    let measured = measure(worlds, &default_threads(threads), steps, rounds)?;
    for (w, walls) in variants.iter().enumerate() {
        measured.tell(
            w,
            &format!("{}-{}", case.name(), walls.label()),
            "particle-steps",
        );
    }
    for (&t, rates) in measured.threads.iter().zip(&measured.rates) {
        let r: Vec<f64> = rates.iter().map(|(rate, _)| *rate).collect();
        tell!(
            "{}/mesh-slowdown: {:.2} with vanes, {:.2} without, {:.2} finely tessellated (analytic rate / mesh rate on {t} thread{})",
            case.name(),
            r[3] / r[0],
            r[3] / r[1],
            r[3] / r[2],
            if t == 1 { "" } else { "s" }
        );
    }
    measured.tell_machine();
    Ok(())
}

/// Each of a set of worlds timed on each of a set of thread counts ([`measure`]).
struct Measured {
    /// The thread counts, as given.
    threads: Vec<usize>,
    /// Per thread count, per world: particle-steps per second and the share of each stage.
    rates: Vec<Vec<(f64, String)>>,
    /// Per thread count, per world: the seconds of each round.
    times: Vec<Vec<Vec<f64>>>,
    /// The cache line's round trip between two threads before each round, seconds (none
    /// when one thread is timed, or on one core).
    trips: Vec<f64>,
    /// Per world: the particle-steps of one round.
    work_per_round: Vec<f64>,
    /// Per thread count, per world: what the team did in each round.
    accounts: Vec<Vec<Vec<TeamAccount>>>,
    /// Steps of one round.
    steps_per_round: u64,
    /// Whether every world ended bitwise the same on every thread count.
    same: bool,
}

impl Measured {
    /// The speed-up of world `w` on the largest thread count (returned first) over one
    /// thread, the spread of each round's own ratio, and those ratios; None without both
    /// counts.
    fn speed_up(&self, w: usize) -> Option<(usize, f64, Spread, Vec<f64>)> {
        let one = self.threads.iter().position(|&t| t == 1)?;
        let (most, &t) = self.threads.iter().enumerate().max_by_key(|(_, t)| **t)?;
        if t == 1 {
            return None;
        }
        let ratios: Vec<f64> = self.times[one][w]
            .iter()
            .zip(&self.times[most][w])
            .map(|(single, many)| single / many)
            .collect();
        Some((
            t,
            self.rates[most][w].0 / self.rates[one][w].0,
            Spread::of(&ratios),
            ratios,
        ))
    }

    /// Prints world `w`'s rate on each thread count (as `{label}/{t}-thread(s)`, `unit` per
    /// second) with its stage shares, and its speed-up.
    fn tell(&self, w: usize, label: &str, unit: &str) {
        let rounds = self.times[0][w].len() as u64;
        for (k, &t) in self.threads.iter().enumerate() {
            let (rate, shares) = &self.rates[k][w];
            let work = self.work_per_round[w];
            let per_round: Vec<f64> = self.times[k][w].iter().map(|&s| work / s).collect();
            tell!(
                "{label}/{t}-thread{}: {rate:.3e} {unit}/s ({})",
                if t == 1 { "" } else { "s" },
                Spread::of(&per_round).describe(rounds, |x| format!("{x:.3e}"))
            );
            say!("#   stages: {shares}");
        }
        if let Some((t, ratio, spread, ratios)) = self.speed_up(w) {
            tell!(
                "{label}/speed-up: {ratio:.2} on {t} threads (over 1 thread; in each round: {})",
                spread.describe(rounds, |x| format!("{x:.2}"))
            );
            scenario::tell_ratios_by_trip(&self.trips, &ratios);
        }
        let of_world: Vec<Vec<TeamAccount>> =
            self.accounts.iter().map(|per| per[w].clone()).collect();
        account::tell_team(label, &self.threads, &of_world, self.steps_per_round);
    }

    /// Prints the round trips and whether the results were the same on every thread count.
    fn tell_machine(&self) {
        scenario::tell_round_trips(&self.trips);
        if self.threads.len() > 1 {
            scenario::tell_same(self.same);
        }
    }
}

/// Times each of `worlds` over `steps` steps on each of `threads` thread counts, in `rounds`
/// rounds: each round runs every world on every thread count, one after the other, after
/// measuring how far apart the cores are (when a count above one is timed), so that a change
/// of the machine's load, or of where the host puts the cores, falls on all alike, and each
/// round's ratio of two counts is paired. The worlds are taken, so that the last thread count
/// runs them and only the others run copies (as many worlds in memory as thread counts).
fn measure(
    worlds: Vec<World<BenchLaw>>,
    threads: &[usize],
    steps: u64,
    rounds: u64,
) -> Result<Measured, String> {
    let rounds = rounds.max(1);
    let per_round = steps.div_ceil(rounds).max(1);
    let pools = threads
        .iter()
        .map(|&t| pool(t))
        .collect::<Result<Vec<_>, _>>()?;
    let work_per_round: Vec<f64> = worlds
        .iter()
        .map(|world| world.particles().len() as f64 * per_round as f64)
        .collect();
    let mut copies = Vec::with_capacity(threads.len());
    let mut originals = Some(worlds);
    for (k, pool) in pools.iter().enumerate() {
        let mine = if k + 1 == pools.len() {
            originals.take().unwrap_or_default()
        } else {
            originals.as_ref().map_or_else(Vec::new, |w| w.to_vec())
        };
        let warmed = pool.install(|| {
            let mut copies = mine;
            for world in &mut copies {
                world.run_steps(10).map_err(|e| e.to_string())?;
                world.reset_stage_timings();
            }
            Ok::<_, String>(copies)
        })?;
        copies.push(warmed);
    }
    let mut times =
        vec![vec![Vec::with_capacity(rounds as usize); work_per_round.len()]; threads.len()];
    let mut accounts =
        vec![vec![Vec::with_capacity(rounds as usize); work_per_round.len()]; threads.len()];
    let several = threads.iter().any(|&t| t > 1);
    let mut trips = Vec::with_capacity(rounds as usize);
    for _ in 0..rounds {
        if several && let Some(trip) = cores::round_trip() {
            trips.push(trip.as_secs_f64());
        }
        for (((pool, worlds), times), (&t, accounts)) in pools
            .iter()
            .zip(&mut copies)
            .zip(&mut times)
            .zip(threads.iter().zip(&mut accounts))
        {
            pool.install(|| {
                for ((world, times), accounts) in worlds
                    .iter_mut()
                    .zip(times.iter_mut())
                    .zip(accounts.iter_mut())
                {
                    let start = Instant::now();
                    let (stepped, account) = account::accounted(t, || world.run_steps(per_round));
                    stepped.map_err(|e| e.to_string())?;
                    times.push(start.elapsed().as_secs_f64());
                    accounts.push(account);
                }
                Ok::<_, String>(())
            })?;
        }
    }
    let rates = copies
        .iter()
        .zip(&times)
        .map(|(worlds, times)| {
            worlds
                .iter()
                .zip(times)
                .zip(&work_per_round)
                .map(|((world, times), work)| {
                    let seconds: f64 = times.iter().sum();
                    (work * rounds as f64 / seconds, stage_shares(world))
                })
                .collect()
        })
        .collect();
    let same = copies.windows(2).all(|pair| {
        pair[0]
            .iter()
            .zip(&pair[1])
            .all(|(a, b)| a.particles().positions() == b.particles().positions())
    });
    Ok(Measured {
        threads: threads.to_vec(),
        rates,
        times,
        trips,
        work_per_round,
        accounts,
        steps_per_round: per_round,
        same,
    })
}

/// Simulated settling time before timing, s: the bed starts on a loose lattice 2.2 diameters
/// apart and falls about 10 % of its height, so its contacts form.
const SETTLE_TIME: f64 = 0.08;

/// Simulated settling time of the pellet bed before timing, s: its pellets start with their
/// bounding spheres apart (a loose start, about 40 % of a bed's density) and need longer than
/// the spheres to form their contacts (0.8 per sphere after 0.15 s; 0.25 after 0.05 s).
const PELLET_SETTLE_TIME: f64 = 0.15;

/// Measures the pellet case: 20 000 pellet-4s clumps and, for comparison, 80 000 spheres, each
/// settled, on 1 thread and on `threads`; prints sphere-steps per second and the ratio.
fn run_pellets(case: Case, threads: usize, steps_scale: f64, rounds: u64) -> Result<(), String> {
    let steps = ((case.steps() as f64 * steps_scale).round() as u64).max(1);
    let pellets = pool(threads)?.install(|| {
        settled_pellet_bed(
            BenchLaw::default(),
            case.count(),
            WorldSettings::default(),
            PELLET_SETTLE_TIME,
            1,
        )
        .map_err(|e| e.to_string())
    })?;
    let spheres = pool(threads)?.install(|| {
        settled_bed(
            BenchLaw::default(),
            pellets.particles().len(),
            WorldSettings::default(),
            SETTLE_TIME,
            1,
        )
        .map_err(|e| e.to_string())
    })?;
    let labels = ["clumps", "spheres"];
    for (label, world) in labels.iter().zip([&pellets, &spheres]) {
        let contacts = world.pair_contact_count() + world.wall_contact_count();
        say!(
            "# {}-{label}: {} bodies, {} spheres, {contacts} contacts ({:.2} per sphere), {} candidate pairs, dt = {:.3e} s",
            case.name(),
            world.body_count(),
            world.particles().len(),
            contacts as f64 / world.particles().len() as f64,
            world.candidate_pairs().len(),
            world.time_step()
        );
    }
    let worlds = [pellets, spheres];
    let measured = measure(worlds.into(), &default_threads(threads), steps, rounds)?;
    for (w, label) in labels.iter().enumerate() {
        measured.tell(w, &format!("{}-{label}", case.name()), "sphere-steps");
    }
    for (&t, rates) in measured.threads.iter().zip(&measured.rates) {
        tell!(
            "{}/clump-ratio: {:.2} on {t} thread{} (clump sphere-steps/s over sphere sphere-steps/s)",
            case.name(),
            rates[0].0 / rates[1].0,
            if t == 1 { "" } else { "s" }
        );
    }
    measured.tell_machine();
    Ok(())
}

fn pool(threads: usize) -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("cannot start {threads} threads: {e}"))
}

/// The share of each stage in the world's stage timings, as text.
fn stage_shares<L: ForceLaw>(world: &World<L>) -> String {
    let timings = world.stage_timings();
    let total = timings.total().as_secs_f64();
    let shares: Vec<String> = timings
        .stages()
        .iter()
        .map(|(name, t)| format!("{name} {:.0} %", 100.0 * t.as_secs_f64() / total))
        .collect();
    shares.join(", ")
}

/// Runs the benchmark and prints one line per case and thread count.
pub fn run(args: &BenchArgs) -> Result<ExitCode, crate::run::Failure> {
    if args.threads.contains(&0) {
        return Err(crate::run::Failure::input(
            "--threads 0: give thread counts of 1 or more",
        ));
    }
    if let Some(isa) = args.isa {
        dustsim_core::isa::use_for_new_worlds(isa)
            .map_err(|message| crate::run::Failure { code: 2, message })?;
    }
    let all = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let source = if let Some(dir) = &args.from_checkpoint {
        if args.scenario.is_some() {
            say!(
                "note: timing the checkpoint's own scenario (stored in it); --scenario is not used"
            );
        }
        Some(scenario::Source::Checkpoint(dir.clone()))
    } else {
        args.scenario.clone().map(scenario::Source::File)
    };
    if let Some(source) = source {
        let threads = if args.threads.is_empty() {
            default_threads(all)
        } else {
            args.threads.clone()
        };
        scenario::ScenarioBench {
            source,
            after: args.after.clone(),
            steps: args.steps,
            rounds: args.rounds,
            threads,
        }
        .run()?;
        return Ok(ExitCode::SUCCESS);
    }
    run_cases(args, all).map_err(|message| crate::run::Failure { code: 1, message })
}

/// What the timed code runs with, for the reports: the instruction set of the contact loops
/// (chosen at run time: `dustsim_core::isa`) and what the binary was built for (the baseline
/// instruction set of its target, or AVX2 when built with `-C target-cpu=x86-64-v3`).
pub(crate) fn build_kind() -> String {
    let build = if cfg!(target_feature = "avx2") {
        "built for AVX2"
    } else {
        "baseline build"
    };
    format!(
        "contact loops for {}, {build}",
        dustsim_core::isa::Available::for_new_world().get()
    )
}

/// 1 thread and `all` threads (1 alone when `all` is 1).
fn default_threads(all: usize) -> Vec<usize> {
    if all > 1 { vec![1, all] } else { vec![1] }
}

/// The built-in cases.
fn run_cases(args: &BenchArgs, all: usize) -> Result<ExitCode, String> {
    let threads = args.threads.iter().copied().max().unwrap_or(all).max(1);
    let cases = if args.cases.is_empty() {
        vec![
            Case::Bed10k,
            Case::Bed100k,
            Case::Drum2k,
            Case::Drum50k,
            Case::Pellets20k,
            Case::En15051Spheres,
            Case::En15051Spheres1600,
            Case::En15051Pellets,
            Case::Slump3500,
        ]
    } else {
        args.cases.clone()
    };
    say!("# {}", build_kind());
    for case in cases {
        if let Some(text) = case.tester_scenario() {
            let steps = ((case.steps() as f64 * args.steps_scale).round() as u64).max(1);
            scenario::ScenarioBench {
                source: scenario::Source::Text {
                    name: case.name(),
                    text,
                },
                after: Some(format!("{} s", case.settle_time())),
                steps,
                rounds: args.rounds,
                threads: default_threads(threads),
            }
            .run()
            .map_err(|f| f.message)?;
            continue;
        }
        if matches!(case, Case::Drum2k | Case::Drum50k) {
            run_drum(case, threads, args.steps_scale, args.rounds)?;
            continue;
        }
        if case == Case::Pellets20k {
            run_pellets(case, threads, args.steps_scale, args.rounds)?;
            continue;
        }
        let resident_before = scenario::resident_bytes();
        let world = pool(threads)?.install(|| {
            settled_bed(
                BenchLaw::default(),
                case.count(),
                WorldSettings::default(),
                SETTLE_TIME,
                1,
            )
            .map_err(|e| e.to_string())
        })?;
        let resident_built = scenario::resident_bytes();
        let contacts = world.pair_contact_count() + world.wall_contact_count();
        say!(
            "# {}: {} spheres, {} contacts ({:.2} per sphere), {} candidate pairs, dt = {:.3e} s",
            case.name(),
            world.particles().len(),
            contacts,
            contacts as f64 / world.particles().len() as f64,
            world.candidate_pairs().len(),
            world.time_step()
        );
        if let (Some(before), Some(built)) = (resident_before, resident_built) {
            tell!(
                "{}/memory: {:.0} bytes per sphere (resident memory of the settled world)",
                case.name(),
                built.saturating_sub(before) as f64 / world.particles().len() as f64
            );
        }
        let steps = ((case.steps() as f64 * args.steps_scale).round() as u64).max(1);
        let measured = measure(vec![world], &default_threads(threads), steps, args.rounds)?;
        measured.tell(0, case.name(), "particle-steps");
        measured.tell_machine();
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_world_is_timed_on_every_thread_count_in_each_round_with_the_same_results() {
        let world = settled_bed(BenchLaw::default(), 300, WorldSettings::default(), 0.02, 1)
            .expect("a small bed settles");
        let worlds = vec![world.clone(), world];
        let (steps, rounds) = (9, 4);
        let m = measure(worlds.clone(), &[1, 2], steps, rounds).expect("timed");
        // Steps are rounded up to whole rounds: 3 per round.
        assert_eq!(m.work_per_round, vec![300.0 * 3.0; 2]);
        assert_eq!(m.times.len(), 2);
        for (times, rates) in m.times.iter().zip(&m.rates) {
            assert_eq!(times.len(), 2);
            for ((times, (rate, shares)), work) in times.iter().zip(rates).zip(&m.work_per_round) {
                assert_eq!(times.len(), rounds as usize);
                assert!(times.iter().all(|&t| t > 0.0), "{times:?}");
                // The rate over all rounds is the work over the sum of the rounds' times.
                let expected = work * rounds as f64 / times.iter().sum::<f64>();
                assert!(
                    (rate - expected).abs() <= 1e-12 * expected,
                    "{rate} {expected}"
                );
                assert!(shares.contains("pair_contacts "), "{shares}");
            }
        }
        // Each round's ratio pairs that round's two times, and the overall ratio is the rates'.
        let (t, ratio, spread, each) = m.speed_up(1).expect("one and two threads");
        assert_eq!(t, 2);
        assert!((ratio - m.rates[1][1].0 / m.rates[0][1].0).abs() <= 1e-12 * ratio);
        let ratios: Vec<f64> = (0..rounds as usize)
            .map(|r| m.times[0][1][r] / m.times[1][1][r])
            .collect();
        assert_eq!(spread, Spread::of(&ratios));
        assert_eq!(each, ratios);
        assert!(m.same, "a world's state depends on the thread count");
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        assert_eq!(m.trips.len(), if cores > 1 { rounds as usize } else { 0 });
        // One thread count alone: no speed-up, no round trips.
        let m = measure(worlds[..1].to_vec(), &[1], steps, rounds).expect("timed");
        assert!(m.speed_up(0).is_none() && m.trips.is_empty());
    }
}
