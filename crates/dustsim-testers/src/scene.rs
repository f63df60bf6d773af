//! Ready-made materials and scenes shared by the validation cases, the tests and the
//! benchmarks: the seed's polyethylene and stainless steel, lattices of
//! spheres, closed boxes and settled beds.

use crate::pellets::{PELLET_MASS, pellet_template};
use dustsim_core::body::SphereSpec;
use dustsim_core::body::clump::DensityConvention;
use dustsim_core::body::clumps::ClumpSpec;
use dustsim_core::error::DemError;
use dustsim_core::material::{InteractionProperties, Material, MaterialId, MaterialTable};
use dustsim_core::math::DVec3;
use dustsim_core::model::law::ForceLaw;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::random::{SplitMix64, random_orientation};
use dustsim_core::wall::{Motion, Wall, WallShape};

/// Polyethylene pellets (testers.md section 3): 950 kg/m^3, Poisson 0.4, G = 1e7 Pa.
pub const POLYETHYLENE: Material = Material {
    density: 950.0,
    poisson_ratio: 0.4,
    shear_modulus: 1e7,
};

/// Stainless steel: 7800 kg/m^3, Poisson 0.3, G = 7e10 Pa.
pub const STAINLESS_STEEL: Material = Material {
    density: 7800.0,
    poisson_ratio: 0.3,
    shear_modulus: 7e10,
};

/// Pellet-pellet interaction of the seed: e = 0.5, mu = 0.2, mu_r = 0.1.
pub const PE_PE: InteractionProperties = InteractionProperties {
    restitution: 0.5,
    friction: 0.2,
    rolling_friction: 0.1,
};

/// Pellet-steel interaction (defaults of testers.md): e = 0.6, mu = 0.3, mu_r = 0.05.
pub const PE_STEEL: InteractionProperties = InteractionProperties {
    restitution: 0.6,
    friction: 0.3,
    rolling_friction: 0.05,
};

/// Material index of polyethylene in [`pellet_materials`].
pub const PE: MaterialId = MaterialId(0);
/// Material index of steel in [`pellet_materials`].
pub const STEEL: MaterialId = MaterialId(1);

/// The seed's two materials and their three interactions.
pub fn pellet_materials() -> MaterialTable {
    MaterialTable::new(
        vec![POLYETHYLENE, STAINLESS_STEEL],
        &[
            (PE, PE, PE_PE),
            (PE, STEEL, PE_STEEL),
            (STEEL, STEEL, PE_STEEL),
        ],
    )
    .expect("the built-in materials are valid")
}

/// Sphere centres on a cubic lattice of `spacing` (m) filling the box [lo, hi] (with half a
/// spacing of margin), in x-fastest order, at most `count` of them.
pub fn lattice(lo: DVec3, hi: DVec3, spacing: f64, count: usize) -> Vec<DVec3> {
    let n = ((hi - lo) / spacing).floor();
    let (nx, ny, nz) = (n.x as usize, n.y as usize, n.z as usize);
    let mut out = Vec::with_capacity(count.min(nx * ny * nz));
    'fill: for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                if out.len() == count {
                    break 'fill;
                }
                out.push(lo + spacing * DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5));
            }
        }
    }
    out
}

/// The six inward-facing planes of the box [lo, hi].
pub fn box_walls(lo: DVec3, hi: DVec3, material: MaterialId) -> [Wall; 6] {
    let plane =
        |point, normal| Wall::new(WallShape::Plane { point, normal }, material, Motion::Fixed);
    [
        plane(lo, DVec3::X),
        plane(lo, DVec3::Y),
        plane(lo, DVec3::Z),
        plane(hi, -DVec3::X),
        plane(hi, -DVec3::Y),
        plane(hi, -DVec3::Z),
    ]
}

/// Sphere centres in square layers of `spacing` (m), alternate layers shifted by half a
/// spacing in x and y so that each sphere sits in the hollow of four below (a body-centred
/// stacking), `layer_height` (m) apart, filling the floor [lo.x, hi.x] x [lo.y, hi.y] upwards
/// from lo.z, `count` of them.
pub fn staggered_layers(
    lo: DVec3,
    hi: DVec3,
    spacing: f64,
    layer_height: f64,
    count: usize,
) -> Vec<DVec3> {
    let nx = ((hi.x - lo.x) / spacing - 0.5).floor().max(1.0) as usize;
    let ny = ((hi.y - lo.y) / spacing - 0.5).floor().max(1.0) as usize;
    let mut out = Vec::with_capacity(count);
    let mut k = 0;
    while out.len() < count {
        let shift = if k % 2 == 1 { 0.5 } else { 0.0 };
        for j in 0..ny {
            for i in 0..nx {
                if out.len() == count {
                    return out;
                }
                out.push(DVec3::new(
                    lo.x + spacing * (i as f64 + 0.5 + shift),
                    lo.y + spacing * (j as f64 + 0.5 + shift),
                    lo.z + 0.5 * spacing + layer_height * k as f64,
                ));
            }
        }
        k += 1;
    }
    out
}

/// Mean radius of the spheres of [`settled_bed`], m (the seed pellet's equivalent sphere).
pub const BED_RADIUS: f64 = 1.9e-3;

/// A world of the seed's materials with a steel box open at the top, its square floor sized for
/// `count` bodies about 20 layers deep, and the `count` sites of staggered layers for them,
/// `spacing` (m) apart in a layer and `layer_height` (m) between layers.
fn open_box_with_layers<L: ForceLaw>(
    law: L,
    settings: WorldSettings,
    count: usize,
    spacing: f64,
    layer_height: f64,
) -> Result<(World<L>, Vec<DVec3>), DemError> {
    let per_layer = (count as f64 / 20.0).ceil();
    let side = (per_layer.sqrt().ceil() + 1.0) * spacing;
    let layers = (count as f64 / ((side / spacing - 0.5).floor().powi(2))).ceil();
    let lo = DVec3::ZERO;
    let hi = DVec3::new(side, side, (layers + 2.0) * layer_height + spacing);
    let mut world = World::new(pellet_materials(), law, settings)?;
    for wall in box_walls(lo, hi, STEEL).into_iter().take(5) {
        world.add_wall(wall)?;
    }
    Ok((
        world,
        staggered_layers(lo, hi, spacing, layer_height, count),
    ))
}

/// A bed of `count` polyethylene spheres (radius 1.9 mm +- 5 %, seeded) in a steel box open at
/// the top, with a square floor sized for a bed about 20 layers deep. The spheres start in
/// staggered layers 2.3 mean radii apart (each in the hollow of four below, just clear of them,
/// with a random lateral offset) and settle under gravity for `settle_time` s, which leaves a
/// bed with about four contacts per sphere. The settings' time step is used throughout.
pub fn settled_bed<L: ForceLaw>(
    law: L,
    count: usize,
    settings: WorldSettings,
    settle_time: f64,
    seed: u64,
) -> Result<World<L>, DemError> {
    let radius = BED_RADIUS;
    let spacing = 2.3 * radius;
    let layer_height = ((2.0 * 1.06 * radius).powi(2) - 0.5 * spacing * spacing).sqrt();
    let (mut world, sites) = open_box_with_layers(law, settings, count, spacing, layer_height)?;
    let mut rng = SplitMix64::new(seed);
    for x in sites {
        let r = radius * rng.range(0.95, 1.05);
        let jitter = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0) * 0.05 * radius;
        world.add_sphere(SphereSpec::at_rest(r, PE, x + jitter))?;
    }
    world.run_for(settle_time)?;
    Ok(world)
}

/// A bed of `count` rigid `pellet-4s` clumps (the seed's polyethylene at its material density,
/// random orientations, seeded) in a steel box open at the top, with a square floor sized for a
/// bed about 20 pellet layers deep. The pellets start in staggered layers whose bounding spheres
/// are 2.05 bounding radii apart and settle under gravity for `settle_time` s.
pub fn settled_pellet_bed<L: ForceLaw>(
    law: L,
    count: usize,
    settings: WorldSettings,
    settle_time: f64,
    seed: u64,
) -> Result<World<L>, DemError> {
    let pellet = pellet_template("pellet-4s").expect("built-in template");
    let bound = pellet.bounding_radius();
    let spacing = 2.05 * bound;
    let layer_height = ((2.0 * 1.03 * bound).powi(2) - 0.5 * spacing * spacing).sqrt();
    let (mut world, sites) = open_box_with_layers(law, settings, count, spacing, layer_height)?;
    let mut rng = SplitMix64::new(seed);
    for x in sites {
        let q = random_orientation(&mut rng);
        world.add_clump(
            &pellet,
            ClumpSpec::at_rest(PE, DensityConvention::Material, x, q),
        )?;
    }
    world.sort_particles_spatially()?;
    world.run_for(settle_time)?;
    Ok(world)
}

/// A small steel drum: a capped cylinder of radius 30 mm and length 30 mm along +x from the
/// origin, turning at 4 rad/s from time zero (10 ms ramp), without particles; the seed's
/// materials. Used by the snapshot and checkpoint tests.
pub fn small_drum<L: ForceLaw>(law: L) -> Result<World<L>, DemError> {
    let mut world = World::new(pellet_materials(), law, WorldSettings::default())?;
    world.add_wall(Wall::new(
        WallShape::Cylinder {
            base: DVec3::ZERO,
            axis: DVec3::X,
            radius: 0.03,
            length: 0.03,
            capped: true,
        },
        STEEL,
        Motion::Rotate {
            pivot: DVec3::ZERO,
            axis: DVec3::X,
            angular_speed: 4.0,
            start: 0.0,
            ramp: 0.01,
        },
    ))?;
    Ok(world)
}

/// [`small_drum`] with 120 polyethylene spheres (radius 1.71-1.9 mm) and 120 `pellet-4s`
/// clumps (mass 47 mg, random orientations) alternating on a lattice 5.4 mm apart, seeded.
pub fn small_filled_drum<L: ForceLaw>(law: L) -> Result<World<L>, DemError> {
    let mut world = small_drum(law)?;
    let mut rng = SplitMix64::new(5);
    let r = BED_RADIUS;
    let pellet = pellet_template("pellet-4s").expect("built-in template");
    for (k, x) in lattice(
        DVec3::new(0.0, -0.02, -0.02),
        DVec3::new(0.03, 0.02, 0.02),
        5.4e-3,
        240,
    )
    .into_iter()
    .enumerate()
    {
        if k % 2 == 0 {
            world.add_sphere(SphereSpec::at_rest(r * rng.range(0.9, 1.0), PE, x))?;
        } else {
            let spec = ClumpSpec::at_rest(
                PE,
                DensityConvention::ParticleMass(PELLET_MASS),
                x,
                random_orientation(&mut rng),
            );
            world.add_clump(&pellet, spec)?;
        }
    }
    Ok(world)
}
