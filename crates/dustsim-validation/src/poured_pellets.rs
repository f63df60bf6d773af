//! Poured pellets: the seed's polyethylene pellets, as rigid clumps of a named template
//! (`pellet-4s`, ...), poured at random orientations into a steel cylinder must come to rest
//! (kinetic energy below 1e-6 of the potential energy released) with none outside the container.
//! The packing is reported as the solid fraction of the bed's core and as bulk densities, beside
//! the seed's loose-poured 560 kg/m^3 (literature 550-600).
//!
//! Bulk density rho_b = phi rho_p depends on the particle density rho_p, which the density
//! convention sets: with the material density (950 kg/m^3) a pellet model is lighter than the
//! 47 mg pellet (its union of spheres is smaller than the 49.6 mm^3 cylinder); with the pellet's
//! mass it is denser. Both are reported. The "struck-off" bulk density is that of the
//! loose-poured test: the mass of the pellets whose centre of mass lies below a rim (two bounding
//! diameters below the highest pellet) over the cylinder's volume up to the rim.

use super::{CaseReport, Check};
use dustsim_core::body::clump::{ClumpTemplate, DensityConvention};
use dustsim_core::body::clumps::ClumpSpec;
use dustsim_core::error::DemError;
use dustsim_core::material::{InteractionProperties, MaterialId, MaterialTable};
use dustsim_core::math::DVec3;
use dustsim_core::model::law::{ContactLaw, ForceLaw};
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::OwnSpinConstantTorque;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::random::{SplitMix64, random_orientation};
use dustsim_core::timestep::TimeStepChoice;
use dustsim_core::wall::{Motion, Wall, WallShape};
use dustsim_testers::pellets::{PELLET_MASS, TEMPLATE_NAMES, pellet_template};
use dustsim_testers::scene::{POLYETHYLENE, STAINLESS_STEEL, lattice};
use std::f64::consts::PI;

/// Cylinder inner radius, m.
pub const CYLINDER_RADIUS: f64 = 0.03;
/// Cylinder height, m.
pub const CYLINDER_HEIGHT: f64 = 0.4;
/// The seed's loose-poured bulk density, kg/m^3.
pub const SEED_BULK_DENSITY: f64 = 560.0;

/// Measurements of a bed of poured pellets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PouredPellets {
    /// Kinetic energy over the potential energy released, at the end.
    pub kinetic_ratio: f64,
    /// Pellets whose centre of mass is outside the container at the end.
    pub escaped: usize,
    /// Solid fraction of the core (pellets whose centre of mass lies two bounding diameters
    /// away from the wall, the floor and the surface).
    pub solid_fraction: f64,
    /// Bulk density of the core at the material density (950 kg/m^3), kg/m^3.
    pub bulk_density_material: f64,
    /// Bulk density of the core at the pellet's mass (47 mg), kg/m^3.
    pub bulk_density_pellet_mass: f64,
    /// Struck-off bulk density at the material density (mass below the rim / volume), kg/m^3.
    pub struck_off_material: f64,
    /// Simulated time until rest, s.
    pub settle_time: f64,
    /// Height of the highest pellet top, m.
    pub bed_height: f64,
}

/// The law of the case: Hertz-Mindlin with the constant rolling torque against each body's own
/// spin (the seed's eq. 2, as its commercial code defines it).
pub type PouredPelletsLaw = ContactLaw<Hertz, Mindlin, OwnSpinConstantTorque>;

/// Pours `count` pellets of the named `template` (seed material: 950 kg/m^3, G = 1e7 Pa,
/// Poisson 0.4; pellet-pellet e = 0.5, mu = 0.2, mu_r = `rolling_friction`; pellet-steel e = 0.6,
/// mu = 0.3, mu_r = 0.05) from a loose lattice at random orientations into a capped steel
/// cylinder of radius 30 mm, and lets them settle until at rest or `max_time` s.
pub fn pour_pellets(
    template: &str,
    rolling_friction: f64,
    count: usize,
    seed: u64,
    max_time: f64,
) -> Result<(World<PouredPelletsLaw>, PouredPellets), DemError> {
    let template = pellet_template(template).ok_or_else(|| DemError::InvalidParameter {
        name: "template".into(),
        value: f64::NAN,
        allowed: TEMPLATE_NAMES.join(", "),
    })?;
    let pellet_pellet = InteractionProperties {
        restitution: 0.5,
        friction: 0.2,
        rolling_friction,
    };
    let pellet_steel = InteractionProperties {
        restitution: 0.6,
        friction: 0.3,
        rolling_friction: 0.05,
    };
    let materials = MaterialTable::new(
        vec![POLYETHYLENE, STAINLESS_STEEL],
        &[
            (MaterialId(0), MaterialId(0), pellet_pellet),
            (MaterialId(0), MaterialId(1), pellet_steel),
            (MaterialId(1), MaterialId(1), pellet_steel),
        ],
    )?;
    let settings = WorldSettings {
        gravity: DVec3::new(0.0, 0.0, -9.81),
        time_step: TimeStepChoice::RayleighFraction(0.2),
        skin: None,
        expected_impact_speed: 2.0,
    };
    let mut world = World::new(materials, PouredPelletsLaw::default(), settings)?;
    world.add_wall(Wall::new(
        WallShape::Cylinder {
            base: DVec3::ZERO,
            axis: DVec3::Z,
            radius: CYLINDER_RADIUS,
            length: CYLINDER_HEIGHT,
            capped: true,
        },
        MaterialId(1),
        Motion::Fixed,
    ))?;
    let bound = template.bounding_radius();
    let spacing = 2.1 * bound;
    let reach = CYLINDER_RADIUS - 1.05 * bound;
    let lo = DVec3::new(-reach, -reach, 1.05 * bound);
    let hi = DVec3::new(reach, reach, CYLINDER_HEIGHT - 1.05 * bound);
    let mut rng = SplitMix64::new(seed);
    let sites: Vec<DVec3> = lattice(lo, hi, spacing, usize::MAX)
        .into_iter()
        .filter(|x| x.truncate().length() < reach)
        .take(count)
        .collect();
    if sites.len() < count {
        return Err(DemError::InvalidParameter {
            name: "pellet count".into(),
            value: count as f64,
            allowed: format!("at most {} in the cylinder", sites.len()),
        });
    }
    for x in sites {
        let mut spec = ClumpSpec::at_rest(
            MaterialId(0),
            DensityConvention::Material,
            x,
            random_orientation(&mut rng),
        );
        spec.velocity = DVec3::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05), 0.0);
        world.add_clump(&template, spec)?;
    }
    world.sort_particles_spatially()?;
    world.prepare()?;
    let initial_potential = world.potential_energy();
    let mut kinetic_ratio = f64::INFINITY;
    while world.time() < max_time {
        world.run_for(0.05)?;
        let released = initial_potential - world.potential_energy();
        kinetic_ratio = world.kinetic_energy() / released;
        if world.time() > 0.3 && kinetic_ratio < 1e-6 {
            break;
        }
    }
    let bed = measure(&world, &template, kinetic_ratio);
    Ok((world, bed))
}

/// The packing figures of a settled bed of clumps of `template`.
fn measure<L: ForceLaw>(
    world: &World<L>,
    template: &ClumpTemplate,
    kinetic_ratio: f64,
) -> PouredPellets {
    let c = world.clumps();
    let centres = c.positions();
    let escaped = centres
        .iter()
        .filter(|x| x.truncate().length() > CYLINDER_RADIUS || x.z < 0.0 || x.z > CYLINDER_HEIGHT)
        .count();
    let p = world.particles();
    let bed_height = (0..p.len())
        .map(|k| p.positions()[k].z + p.radii()[k])
        .fold(0.0, f64::max);
    let volume = template.volume();
    let margin = 4.0 * template.bounding_radius();
    let (r_core, z_lo, z_hi) = (CYLINDER_RADIUS - margin, margin, bed_height - margin);
    let core_volume = PI * r_core * r_core * (z_hi - z_lo);
    let in_core = centres
        .iter()
        .filter(|x| x.truncate().length() < r_core && x.z > z_lo && x.z < z_hi)
        .count();
    let solid_fraction = in_core as f64 * volume / core_volume;
    let rim = bed_height - margin;
    let below_rim = centres.iter().filter(|x| x.z < rim).count();
    let struck_off_fraction = below_rim as f64 * volume / (PI * CYLINDER_RADIUS.powi(2) * rim);
    PouredPellets {
        kinetic_ratio,
        escaped,
        solid_fraction,
        bulk_density_material: solid_fraction * POLYETHYLENE.density,
        bulk_density_pellet_mass: solid_fraction * PELLET_MASS / volume,
        struck_off_material: struck_off_fraction * POLYETHYLENE.density,
        settle_time: world.time(),
        bed_height,
    }
}

/// The poured-pellets case: `count` pellets of each of `pellet-4s` (mu_r = 0.1, the seed's
/// figure for clusters) and `pellet-1s` (mu_r = 0.05, its figure for single spheres), poured the
/// same way.
pub fn poured_pellets(count: usize, seed: u64) -> CaseReport {
    let mut checks = Vec::new();
    let mut lines = Vec::new();
    for (template, rolling_friction) in [("pellet-4s", 0.1), ("pellet-1s", 0.05)] {
        let (world, bed) =
            pour_pellets(template, rolling_friction, count, seed, 3.0).expect("the pour runs");
        lines.push(format!(
            "{template} (mu_r = {rolling_friction}): at rest after {:.2} s, bed {:.1} mm high, {} pair contacts; \
             solid fraction {:.3}; bulk density {:.0} kg/m^3 at 950 kg/m^3 ({:+.0} % against {SEED_BULK_DENSITY}), \
             {:.0} kg/m^3 at 47 mg per pellet ({:+.0} %), struck off {:.0} kg/m^3 at 950 kg/m^3",
            bed.settle_time,
            1e3 * bed.bed_height,
            world.pair_contact_count(),
            bed.solid_fraction,
            bed.bulk_density_material,
            100.0 * (bed.bulk_density_material / SEED_BULK_DENSITY - 1.0),
            bed.bulk_density_pellet_mass,
            100.0 * (bed.bulk_density_pellet_mass / SEED_BULK_DENSITY - 1.0),
            bed.struck_off_material,
        ));
        checks.push(Check::below(
            format!("{template}: kinetic / released potential energy"),
            bed.kinetic_ratio,
            1e-6,
        ));
        checks.push(Check::below(
            format!("{template}: pellets outside the container"),
            bed.escaped as f64,
            0.5,
        ));
        // Random loose packings of frictional spheres and short spherocylinders (aspect ratio
        // up to 1.4): 0.55-0.66 (Onoda and Liniger 1990; Williams and Philipse 2003).
        checks.push(Check::between(
            format!("{template}: solid fraction of the core"),
            bed.solid_fraction,
            0.55,
            0.66,
        ));
    }
    CaseReport {
        title: format!("Poured pellets: {count} pellet-4s and {count} pellet-1s"),
        description: format!(
            "The seed's pellets (950 kg/m^3, G = 1e7 Pa, pellet-pellet e = 0.5, mu = 0.2; steel \
             e = 0.6, mu = 0.3, mu_r = 0.05) as rigid clumps at random orientations, poured from a loose \
             lattice into a capped steel cylinder of radius 30 mm; Hertz-Mindlin with the \
             seed's rolling torque (own spin), dt = 0.2 T_R. {}. The seed's loose-poured bulk density is \
             {SEED_BULK_DENSITY} kg/m^3 (550-600 in the literature).",
            lines.join(". ")
        ),
        checks,
    }
}
