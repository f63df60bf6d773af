//! A poured bed: frictional spheres poured into a cylinder must come to rest (kinetic energy
//! below 1e-6 of the potential energy released), none may leave the container, and the solid
//! fraction of the bed's core must lie between 0.55 and 0.64 (random loose to random close
//! packing of frictional spheres; Onoda and Liniger 1990, Scott and Kilgour 1969).

use super::{CaseReport, Check};
use dustsim_core::body::SphereSpec;
use dustsim_core::error::DemError;
use dustsim_core::material::{InteractionProperties, Material, MaterialId, MaterialTable};
use dustsim_core::math::DVec3;
use dustsim_core::model::law::{ContactLaw, ForceLaw};
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::RelativeConstantTorque;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::random::SplitMix64;
use dustsim_core::timestep::TimeStepChoice;
use dustsim_core::wall::{Motion, Wall, WallShape};
use dustsim_testers::scene::lattice;

/// Cylinder inner radius, m.
pub const CYLINDER_RADIUS: f64 = 0.025;
/// Mean sphere radius, m.
pub const RADIUS: f64 = 2e-3;

/// Measurements of a poured bed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PouredBed {
    /// Kinetic energy over potential energy released, at the end.
    pub kinetic_ratio: f64,
    /// Particles outside the container at the end.
    pub escaped: usize,
    /// Solid fraction of the core (away from the wall, floor and surface by two diameters).
    pub solid_fraction: f64,
    /// Simulated time until rest, s.
    pub settle_time: f64,
    /// Height of the bed surface (highest sphere top), m.
    pub bed_height: f64,
}

/// Pours `count` polyethylene-like spheres (softened to G = 1e6 Pa for speed, radius 2 mm
/// +- 10 %, mu = 0.5, mu_r = 0.02 constant torque) from a loose lattice into the cylinder, and
/// lets the bed settle until at rest or `max_time` s.
pub fn pour<L: ForceLaw>(
    law: L,
    count: usize,
    seed: u64,
    max_time: f64,
) -> Result<(World<L>, PouredBed), DemError> {
    let material = Material {
        density: 950.0,
        poisson_ratio: 0.4,
        shear_modulus: 1e6,
    };
    let interaction = InteractionProperties {
        restitution: 0.5,
        friction: 0.5,
        rolling_friction: 0.02,
    };
    let materials = MaterialTable::new(
        vec![material],
        &[(MaterialId(0), MaterialId(0), interaction)],
    )?;
    let settings = WorldSettings {
        gravity: DVec3::new(0.0, 0.0, -9.81),
        time_step: TimeStepChoice::RayleighFraction(0.2),
        skin: None,
        expected_impact_speed: 2.0,
    };
    let mut world = World::new(materials, law, settings)?;
    let height = 0.6;
    world.add_wall(Wall::new(
        WallShape::Cylinder {
            base: DVec3::ZERO,
            axis: DVec3::Z,
            radius: CYLINDER_RADIUS,
            length: height,
            capped: true,
        },
        MaterialId(0),
        Motion::Fixed,
    ))?;
    let spacing = 2.3 * RADIUS;
    let reach = CYLINDER_RADIUS - 1.2 * RADIUS;
    let lo = DVec3::new(-reach, -reach, 0.01);
    let hi = DVec3::new(reach, reach, height - 0.01);
    let mut rng = SplitMix64::new(seed);
    let inside = lattice(lo, hi, spacing, usize::MAX)
        .into_iter()
        .filter(|x| x.truncate().length() < reach)
        .take(count);
    for x in inside {
        let mut s = SphereSpec::at_rest(RADIUS * rng.range(0.9, 1.1), MaterialId(0), x);
        s.velocity = DVec3::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05), 0.0);
        world.add_sphere(s)?;
    }
    world.prepare()?;
    let g = world.settings().gravity;
    let initial_potential = world.particles().potential_energy(g);
    let mut kinetic_ratio = f64::INFINITY;
    while world.time() < max_time {
        world.run_for(0.05)?;
        let released = initial_potential - world.particles().potential_energy(g);
        kinetic_ratio = world.kinetic_energy() / released;
        if world.time() > 0.3 && kinetic_ratio < 1e-6 {
            break;
        }
    }
    let p = world.particles();
    let escaped = (0..p.len())
        .filter(|&k| {
            let x = p.positions()[k];
            x.truncate().length() > CYLINDER_RADIUS || x.z < 0.0 || x.z > height
        })
        .count();
    let bed_height = (0..p.len())
        .map(|k| p.positions()[k].z + p.radii()[k])
        .fold(0.0, f64::max);
    let margin = 4.0 * RADIUS;
    let (r_core, z_lo, z_hi) = (CYLINDER_RADIUS - margin, margin, bed_height - margin);
    let core_volume = std::f64::consts::PI * r_core * r_core * (z_hi - z_lo);
    let solid: f64 = (0..p.len())
        .filter(|&k| {
            let x = p.positions()[k];
            x.truncate().length() < r_core && x.z > z_lo && x.z < z_hi
        })
        .map(|k| 4.0 / 3.0 * std::f64::consts::PI * p.radii()[k].powi(3))
        .sum();
    let bed = PouredBed {
        kinetic_ratio,
        escaped,
        solid_fraction: solid / core_volume,
        settle_time: world.time(),
        bed_height,
    };
    Ok((world, bed))
}

/// The law of the poured-bed case: Hertz-Mindlin with the relative constant rolling torque
/// (twisting included).
pub type PouredBedLaw = ContactLaw<Hertz, Mindlin, RelativeConstantTorque>;

/// The poured-bed case for `count` spheres.
pub fn poured_bed(count: usize, seed: u64) -> CaseReport {
    let law: PouredBedLaw = ContactLaw::default();
    let (world, bed) = pour(law, count, seed, 4.0).expect("the poured bed runs");
    CaseReport {
        title: format!("Poured bed of {count} spheres"),
        description: format!(
            "{count} spheres R = 2 mm +- 10 % (950 kg/m^3, G = 1e6 Pa, mu = 0.5, mu_r = 0.02, e = 0.5) poured \
             from a loose lattice into a capped cylinder of radius 25 mm; Hertz-Mindlin with the \
             relative constant rolling torque, dt = 0.2 T_R. At rest after {:.2} s; bed height {:.1} mm; {} pair contacts.",
            bed.settle_time,
            1e3 * bed.bed_height,
            world.pair_contact_count()
        ),
        checks: vec![
            Check::below(
                "kinetic / released potential energy",
                bed.kinetic_ratio,
                1e-6,
            ),
            Check::below("particles outside the container", bed.escaped as f64, 0.5),
            Check::between("solid fraction of the core", bed.solid_fraction, 0.55, 0.64),
        ],
    }
}
