//! Energy conservation: an elastic (e = 1), frictionless gas of spheres in a closed box. The
//! total energy, kinetic plus the elastic energy stored in the contacts (Hertz:
//! U = (8/15) E* sqrt(R*) d^(5/2)), must drift by less than 0.1 % over 100 000 steps.

use super::{CaseReport, Check, hertz_mindlin, two_materials};
use dustsim_core::body::SphereSpec;
use dustsim_core::material::{InteractionProperties, MaterialId};
use dustsim_core::math::DVec3;
use dustsim_core::model::law::ForceLaw;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::random::SplitMix64;
use dustsim_core::timestep::{TimeStepChoice, hertz_contact_time};
use dustsim_core::wall::WallShape;
use dustsim_testers::scene::{POLYETHYLENE, box_walls, lattice};

/// Total energy of a world under a Hertz law: kinetic plus elastic, J (brute force, for tests).
pub fn total_energy_hertz<L: ForceLaw>(world: &World<L>) -> f64 {
    let p = world.particles();
    let table = world.materials();
    let mut elastic = 0.0;
    let hertz_u =
        |e_star: f64, r_star: f64, d: f64| 8.0 / 15.0 * e_star * r_star.sqrt() * d.powf(2.5);
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let d = p.radii()[i] + p.radii()[j] - p.positions()[i].distance(p.positions()[j]);
            if d > 0.0 {
                let e = table
                    .pair(p.materials()[i], p.materials()[j])
                    .effective_youngs_modulus;
                elastic += hertz_u(
                    e,
                    p.radii()[i] * p.radii()[j] / (p.radii()[i] + p.radii()[j]),
                    d,
                );
            }
        }
        for wall in world.walls() {
            if let WallShape::Plane { point, normal } = wall.current {
                let d = p.radii()[i] - (p.positions()[i] - point).dot(normal);
                if d > 0.0 {
                    let e = table
                        .pair(p.materials()[i], wall.material)
                        .effective_youngs_modulus;
                    elastic += hertz_u(e, p.radii()[i], d);
                }
            }
        }
    }
    world.kinetic_energy() + elastic
}

/// Steps of the energy case.
pub const STEPS: u64 = 100_000;

/// The largest relative deviation of the total energy from its initial value, sampled every
/// 100 steps over `steps` steps, and the number of contacts that happened (pair plus wall,
/// counted at the samples).
pub fn energy_drift(steps: u64) -> (f64, usize) {
    let interaction = InteractionProperties {
        restitution: 1.0,
        friction: 0.0,
        rolling_friction: 0.0,
    };
    let materials = two_materials(POLYETHYLENE, POLYETHYLENE, interaction);
    let radius: f64 = 4e-3;
    let speed = 1.0;
    let mass = POLYETHYLENE.density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let e_star = materials
        .pair(MaterialId(0), MaterialId(0))
        .effective_youngs_modulus;
    let dt = hertz_contact_time(0.5 * mass, 0.5 * radius, e_star, 2.0 * speed) / 50.0;
    let settings = WorldSettings {
        gravity: DVec3::ZERO,
        time_step: TimeStepChoice::Fixed(dt),
        skin: None,
        expected_impact_speed: 2.0 * speed,
    };
    let mut world = World::new(materials, hertz_mindlin(false), settings).expect("valid");
    let (lo, hi) = (DVec3::ZERO, DVec3::splat(0.1));
    for wall in box_walls(lo, hi, MaterialId(1)) {
        world.add_wall(wall).expect("valid wall");
    }
    let mut rng = SplitMix64::new(7);
    for x in lattice(lo, hi, 0.02, 125) {
        let mut s = SphereSpec::at_rest(radius, MaterialId(0), x);
        let dir = DVec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        s.velocity = dir.normalize_or_zero() * speed;
        world.add_sphere(s).expect("valid sphere");
    }
    world.prepare().expect("valid");
    let e0 = total_energy_hertz(&world);
    let mut worst = 0.0f64;
    let mut contacts = 0;
    for _ in 0..steps / 100 {
        world.run_steps(100).expect("finite");
        worst = worst.max((total_energy_hertz(&world) - e0).abs() / e0);
        contacts += world.pair_contact_count() + world.wall_contact_count();
    }
    (worst, contacts)
}

/// The energy case.
pub fn elastic_gas() -> CaseReport {
    let (drift, contacts) = energy_drift(STEPS);
    CaseReport {
        title: "Energy of an elastic frictionless gas".into(),
        description: format!(
            "125 polyethylene spheres R = 4 mm at 1 m/s in random directions in a closed 0.1 m box, e = 1, \
             mu = 0, Hertz, dt = t_c / 50 at 2 m/s, {STEPS} steps; energy sampled every 100 steps \
             ({contacts} contacts seen at the samples)."
        ),
        checks: vec![
            Check::below("largest relative deviation of total energy", drift, 1e-3),
            Check::between(
                "contacts seen at the samples (the gas collides)",
                contacts as f64,
                100.0,
                f64::INFINITY,
            ),
        ],
    }
}
