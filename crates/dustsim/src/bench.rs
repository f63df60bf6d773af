//! `dustsim bench`: throughput of the engine's benchmark cases, in particle-steps per second.

use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, ValueEnum};
use dustsim_core::model::law::ContactLaw;
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::RelativeConstantTorque;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_testers::scene::{settled_bed, settled_pellet_bed};

/// The law of the benchmark beds.
type BenchLaw = ContactLaw<Hertz, Mindlin, RelativeConstantTorque>;

/// Options of `dustsim bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Threads of the multi-threaded measurement (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Cases to run (default: all).
    #[arg(long = "case", value_enum)]
    cases: Vec<Case>,
    /// Scale the number of timed steps (e.g. 0.2 for a quick look).
    #[arg(long, default_value_t = 1.0)]
    steps_scale: f64,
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
}

impl Case {
    fn name(self) -> &'static str {
        match self {
            Case::Bed10k => "bed-10k",
            Case::Bed100k => "bed-100k",
            Case::Drum2k => "drum-2k",
            Case::Drum50k => "drum-50k",
            Case::Pellets20k => "pellets-20k",
        }
    }

    fn count(self) -> usize {
        match self {
            Case::Bed10k => 10_000,
            Case::Bed100k => 100_000,
            Case::Drum2k => 2_000,
            Case::Drum50k => 50_000,
            Case::Pellets20k => 20_000,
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
    format!(
        r#"[simulation]
duration = "1 s"
contact = {{ law = "hertz-mindlin", rolling = "relative" }}
[materials.pe]
density = "950 kg/m^3"
poisson_ratio = 0.4
shear_modulus = "1e7 Pa"
[materials.steel]
density = "7800 kg/m^3"
poisson_ratio = 0.3
shear_modulus = "70 GPa"
[[interactions]]
pair = ["pe", "pe"]
restitution = 0.5
friction = 0.2
rolling_friction = 0.05
[[interactions]]
pair = ["pe", "steel"]
restitution = 0.6
friction = 0.3
rolling_friction = 0.05
[[interactions]]
pair = ["steel", "steel"]
restitution = 0.6
friction = 0.3
[shapes.pellet]
diameter = "3.8 mm"
material = "pe"
[geometry.drum]
{geometry}
material = "steel"
motion = {{ rotate = {{ axis = [1, 0, 0], speed = "4 rpm" }} }}
[[fill]]
shape = "pellet"
count = {count}
arrangement = "lattice"
region = {{ cylinder = {{ base = ["3 mm", 0, 0], axis = [1, 0, 0], radius = "146 mm", length = "224 mm" }} }}
"#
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

/// Measures a drum case: mesh and analytic drum, on 1 thread and on `threads`, timed in
/// alternating rounds ([`compare`]) so that the machine's load falls on all three alike.
fn run_drum(case: Case, threads: usize, steps_scale: f64) -> Result<(), String> {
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
            world.particles.len(),
            world.pair_contact_count(),
            world.wall_contact_count(),
            case.settle_time()
        );
        worlds.push(world);
    }
    let mut rates = Vec::new();
    for t in [1, threads].into_iter().filter(|&t| t == 1 || threads > 1) {
        let measured = compare(&worlds, t, steps)?;
        for (walls, (rate, shares)) in variants.iter().zip(&measured) {
            tell!(
                "{}-{}/{t}-thread{}: {rate:.3e} particle-steps/s",
                case.name(),
                walls.label(),
                if t == 1 { "" } else { "s" }
            );
            say!("#   stages: {shares}");
        }
        rates.push((t, measured.iter().map(|(r, _)| *r).collect::<Vec<_>>()));
    }
    for (t, r) in rates {
        tell!(
            "{}/mesh-slowdown: {:.2} with vanes, {:.2} without, {:.2} finely tessellated (analytic rate / mesh rate on {t} thread{})",
            case.name(),
            r[3] / r[0],
            r[3] / r[1],
            r[3] / r[2],
            if t == 1 { "" } else { "s" }
        );
    }
    Ok(())
}

/// Rounds of [`compare`]: each world runs a tenth of its steps per round, in turn.
const ROUNDS: u64 = 10;

/// Particle-steps per second of each of `worlds` over `steps` steps on `threads` threads, and
/// the share of each stage: the worlds run in turn, a tenth of the steps at a time, so that a
/// change of the machine's load during the measurement affects them alike.
fn compare(
    worlds: &[World<BenchLaw>],
    threads: usize,
    steps: u64,
) -> Result<Vec<(f64, String)>, String> {
    pool(threads)?.install(|| {
        let mut copies: Vec<World<BenchLaw>> = worlds.to_vec();
        for world in &mut copies {
            world.run_steps(10).map_err(|e| e.to_string())?;
            world.reset_stage_timings();
        }
        let per_round = steps.div_ceil(ROUNDS);
        let mut elapsed = vec![0.0; copies.len()];
        for _ in 0..ROUNDS {
            for (world, time) in copies.iter_mut().zip(&mut elapsed) {
                let start = Instant::now();
                world.run_steps(per_round).map_err(|e| e.to_string())?;
                *time += start.elapsed().as_secs_f64();
            }
        }
        Ok(copies
            .iter()
            .zip(&elapsed)
            .map(|(world, time)| {
                let rate = world.particles.len() as f64 * (per_round * ROUNDS) as f64 / time;
                (rate, stage_shares(world))
            })
            .collect())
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
fn run_pellets(case: Case, threads: usize, steps_scale: f64) -> Result<(), String> {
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
            pellets.particles.len(),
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
            world.particles.len(),
            contacts as f64 / world.particles.len() as f64,
            world.candidate_pairs().len(),
            world.time_step()
        );
    }
    let worlds = [pellets, spheres];
    for t in [1, threads].into_iter().filter(|&t| t == 1 || threads > 1) {
        let measured = compare(&worlds, t, steps)?;
        for (label, (rate, shares)) in labels.iter().zip(&measured) {
            tell!(
                "{}-{label}/{t}-thread{}: {rate:.3e} sphere-steps/s",
                case.name(),
                if t == 1 { "" } else { "s" }
            );
            say!("#   stages: {shares}");
        }
        tell!(
            "{}/clump-ratio: {:.2} on {t} thread{} (clump sphere-steps/s over sphere sphere-steps/s)",
            case.name(),
            measured[0].0 / measured[1].0,
            if t == 1 { "" } else { "s" }
        );
    }
    Ok(())
}

fn pool(threads: usize) -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| format!("cannot start {threads} threads: {e}"))
}

/// Particle-steps per second of `steps` steps on `threads` threads, and the share of each stage.
fn throughput(
    world: &World<BenchLaw>,
    threads: usize,
    steps: u64,
) -> Result<(f64, String), String> {
    pool(threads)?.install(|| {
        let mut world = world.clone();
        world.run_steps(10).map_err(|e| e.to_string())?;
        world.reset_stage_timings();
        let start = Instant::now();
        world.run_steps(steps).map_err(|e| e.to_string())?;
        let elapsed = start.elapsed().as_secs_f64();
        Ok((
            world.particles.len() as f64 * steps as f64 / elapsed,
            stage_shares(&world),
        ))
    })
}

/// The share of each stage in the world's stage timings, as text.
fn stage_shares(world: &World<BenchLaw>) -> String {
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
pub fn run(args: &BenchArgs) -> Result<ExitCode, String> {
    let all = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let threads = args.threads.unwrap_or(all).max(1);
    let cases = if args.cases.is_empty() {
        vec![
            Case::Bed10k,
            Case::Bed100k,
            Case::Drum2k,
            Case::Drum50k,
            Case::Pellets20k,
        ]
    } else {
        args.cases.clone()
    };
    for case in cases {
        if matches!(case, Case::Drum2k | Case::Drum50k) {
            run_drum(case, threads, args.steps_scale)?;
            continue;
        }
        if case == Case::Pellets20k {
            run_pellets(case, threads, args.steps_scale)?;
            continue;
        }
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
        let contacts = world.pair_contact_count() + world.wall_contact_count();
        say!(
            "# {}: {} spheres, {} contacts ({:.2} per sphere), {} candidate pairs, dt = {:.3e} s",
            case.name(),
            world.particles.len(),
            contacts,
            contacts as f64 / world.particles.len() as f64,
            world.candidate_pairs().len(),
            world.time_step()
        );
        let steps = ((case.steps() as f64 * args.steps_scale).round() as u64).max(1);
        let (single, shares) = throughput(&world, 1, steps)?;
        tell!("{}/1-thread: {single:.3e} particle-steps/s", case.name());
        say!("#   stages: {shares}");
        if threads > 1 {
            let (multi, shares) = throughput(&world, threads, steps)?;
            say!("#   stages: {shares}");
            tell!(
                "{}/{threads}-threads: {multi:.3e} particle-steps/s",
                case.name()
            );
            tell!(
                "{}/speed-up: {:.2} on {threads} threads",
                case.name(),
                multi / single
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
