//! Rigid clumps in the world (issue tests 2-4): a free clump conserves angular momentum and
//! energy, a 1-sphere clump moves exactly as a sphere, a pellet dropped end-on and flat
//! rebounds as the contact law says (momentum balance exact, restitution against an
//! independent integration of the same contact equations), members of one clump never touch
//! each other, and clumps resting on a plane or in a heap stay at rest for 10 s.

use dustsim_core::body::SphereSpec;
use dustsim_core::body::clump::{ClumpSphere, ClumpTemplate, DensityConvention};
use dustsim_core::body::clumps::ClumpSpec;
use dustsim_core::material::damping_ratio;
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::model::law::ContactLaw;
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::ElasticPlasticSpringDashpot;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::random::SplitMix64;
use dustsim_core::timestep::TimeStepChoice;
use dustsim_core::wall::{Motion, Wall, WallShape};
use dustsim_testers::pellets::pellet_template;
use dustsim_testers::scene::{PE, STEEL, pellet_materials};
use dustsim_validation::{floor, hertz_mindlin};
use std::f64::consts::PI;

type Resting = ContactLaw<Hertz, Mindlin, ElasticPlasticSpringDashpot>;

fn pellet(name: &str) -> ClumpTemplate {
    pellet_template(name).expect("built-in template")
}

fn settings(gravity: DVec3, dt: Option<f64>) -> WorldSettings {
    WorldSettings {
        gravity,
        time_step: dt.map_or(TimeStepChoice::RayleighFraction(0.2), TimeStepChoice::Fixed),
        skin: None,
        expected_impact_speed: 1.0,
    }
}

/// The rotation taking the template's long axis (x) to `axis`.
fn long_axis_along(axis: DVec3) -> DQuat {
    DQuat::from_rotation_arc(DVec3::X, axis.normalize())
}

#[test]
fn free_clump_in_the_world_conserves_angular_momentum_and_energy() {
    // An asymmetric clump (three unequal spheres off a line), no gravity, no walls.
    let template = ClumpTemplate::new(vec![
        ClumpSphere::new(DVec3::new(0.0, 0.0, 0.0), 2e-3),
        ClumpSphere::new(DVec3::new(2.5e-3, 0.0, 0.0), 1.5e-3),
        ClumpSphere::new(DVec3::new(0.0, 1.8e-3, 0.5e-3), 1.2e-3),
    ])
    .unwrap();
    let mut world = World::new(
        pellet_materials(),
        hertz_mindlin(false),
        settings(DVec3::ZERO, Some(2e-5)),
    )
    .unwrap();
    let mut spec = ClumpSpec::at_rest(
        PE,
        DensityConvention::Material,
        DVec3::new(0.1, 0.2, 0.3),
        DQuat::from_rotation_y(0.4),
    );
    spec.velocity = DVec3::new(0.01, -0.02, 0.0);
    spec.angular_velocity = DVec3::new(3.0, 10.0, -2.0);
    world.add_clump(&template, spec).unwrap();
    let l0 = world.clumps().angular_momentum_about_origin();
    let e0 = world.kinetic_energy();
    let period = 2.0 * PI / spec.angular_velocity.length();
    let steps = (100.0 * period / 2e-5) as u64;
    let (mut dl, mut de) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        world.step().unwrap();
        dl = dl.max((world.clumps().angular_momentum_about_origin() - l0).length() / l0.length());
        de = de.max((world.kinetic_energy() - e0).abs() / e0);
    }
    println!("free clump, {steps} steps (100 turns): |dL|/|L| = {dl:.1e}, |dE|/E = {de:.1e}");
    assert!(dl < 1e-9, "angular momentum drift {dl:e}");
    assert!(de < 1e-6, "energy drift {de:e}");
    assert_eq!(
        world.pair_contact_count(),
        0,
        "members of one clump never touch"
    );
    // The members still sit at their body-frame places.
    let c = world.clumps();
    let p = world.particles();
    for (k, member) in template.members().iter().enumerate() {
        let expected = c.positions()[0] + c.orientations()[0] * member.centre;
        assert!((p.positions()[k] - expected).length() < 1e-15);
        let v = c.velocities()[0]
            + c.angular_velocities()[0].cross(p.positions()[k] - c.positions()[0]);
        assert!((p.velocities()[k] - v).length() < 1e-12);
    }
}

#[test]
fn one_sphere_clump_moves_exactly_as_a_sphere() {
    // An oblique, spinning impact on a steel floor, then rolling: sphere and 1-sphere clump
    // side by side (far apart), same state.
    let r = 1.9e-3;
    let mut world = World::new(
        pellet_materials(),
        hertz_mindlin(false),
        settings(DVec3::new(0.0, 0.0, -9.81), None),
    )
    .unwrap();
    world.add_wall(floor(DVec3::Z)).unwrap();
    let v0 = DVec3::new(0.3, 0.1, -0.8);
    let w0 = DVec3::new(20.0, -40.0, 5.0);
    let mut s = SphereSpec::at_rest(r, PE, DVec3::new(0.0, 0.0, 1.2 * r));
    s.velocity = v0;
    s.angular_velocity = w0;
    world.add_sphere(s).unwrap();
    let mut spec = ClumpSpec::at_rest(
        PE,
        DensityConvention::Material,
        DVec3::new(0.5, 0.0, 1.2 * r),
        DQuat::from_rotation_z(0.3),
    );
    spec.velocity = v0;
    spec.angular_velocity = w0;
    world.add_clump(&pellet("pellet-1s"), spec).unwrap();
    let p0 = world.particles().masses()[0];
    assert!((world.clumps().masses()[0] - p0).abs() < 1e-12 * p0);
    for _ in 0..20_000 {
        world.step().unwrap();
    }
    let p = world.particles();
    let c = world.clumps();
    let dx = (p.positions()[0] + DVec3::new(0.5, 0.0, 0.0) - c.positions()[0]).length();
    let dv = (p.velocities()[0] - c.velocities()[0]).length() / p.velocities()[0].length();
    let dw = (p.angular_velocities()[0] - c.angular_velocities()[0]).length()
        / p.angular_velocities()[0].length();
    println!("after 20 000 steps: |dx| = {dx:.1e} m, |dv|/|v| = {dv:.1e}, |dw|/|w| = {dw:.1e}");
    // Equal up to round-off (the clump's rotation goes through its quaternion and angular
    // momentum), amplified by the stick-slip transitions of the impact and the rolling.
    let travelled = (p.positions()[0] - DVec3::new(0.0, 0.0, 1.2 * r)).length();
    assert!(dx < 1e-7 * travelled && dv < 1e-7 && dw < 1e-7);
}

/// Rebound speed ratio of a body of mass `m` (kg) meeting a plane with `n` identical
/// simultaneous Hertz contacts of radius `r` (m), each with effective mass `m` (the clump's),
/// from an independent RK4 integration of m x'' = -n F(delta, delta').
fn hertz_rebound(n: f64, m: f64, r: f64, e_star: f64, beta: f64, speed: f64) -> f64 {
    let force = |d: f64, v: f64| {
        if d <= 0.0 {
            return 0.0;
        }
        let s_n = 2.0 * e_star * (r * d).sqrt();
        4.0 / 3.0 * e_star * r.sqrt() * d.powf(1.5)
            + 2.0 * (5.0f64 / 6.0).sqrt() * beta * (s_n * m).sqrt() * v
    };
    // delta' = v (approach speed), v' = -n F / m.
    let t_c = 2.87 * (m * m / (r * e_star * e_star * speed)).powf(0.2);
    let h = t_c / 20_000.0;
    let (mut d, mut v) = (0.0, speed);
    loop {
        let acc = |d: f64, v: f64| -n * force(d, v) / m;
        let (k1d, k1v) = (v, acc(d, v));
        let (k2d, k2v) = (v + 0.5 * h * k1v, acc(d + 0.5 * h * k1d, v + 0.5 * h * k1v));
        let (k3d, k3v) = (v + 0.5 * h * k2v, acc(d + 0.5 * h * k2d, v + 0.5 * h * k2v));
        let (k4d, k4v) = (v + h * k3v, acc(d + h * k3d, v + h * k3v));
        d += h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if d <= 0.0 && v < 0.0 {
            return -v / speed;
        }
    }
}

struct Drop {
    restitution: f64,
    /// |M dv - impulse| / |M dv|.
    momentum_error: f64,
    /// Largest |w| during and after the impact, rad/s.
    max_spin: f64,
    max_contacts: usize,
}

/// Drops `template` with its long axis along `axis` onto a steel floor at 0.5 m/s (no
/// gravity, so the rebound is the contact's alone).
fn drop(template: &ClumpTemplate, axis: DVec3, dt: f64) -> (Drop, f64, f64) {
    let speed = 0.5;
    let mut world = World::new(
        pellet_materials(),
        hertz_mindlin(false),
        settings(DVec3::ZERO, Some(dt)),
    )
    .unwrap();
    world.add_wall(floor(DVec3::Z)).unwrap();
    let q = long_axis_along(axis);
    let lowest = template
        .members()
        .iter()
        .map(|s| (q * s.centre).z - s.radius)
        .fold(f64::INFINITY, f64::min);
    let mut spec = ClumpSpec::at_rest(
        PE,
        DensityConvention::Material,
        DVec3::new(0.0, 0.0, -lowest + 1e-6),
        q,
    );
    spec.velocity = DVec3::new(0.0, 0.0, -speed);
    world.add_clump(template, spec).unwrap();
    let m = world.clumps().masses()[0];
    let mut impulse = DVec3::ZERO;
    let mut out = Drop {
        restitution: 0.0,
        momentum_error: 0.0,
        max_spin: 0.0,
        max_contacts: 0,
    };
    world.prepare().unwrap();
    let mut load_before = world.wall_loads()[0].force;
    let mut touched = false;
    for _ in 0..1_000_000 {
        world.step().unwrap();
        let load = world.wall_loads()[0].force;
        impulse -= 0.5 * dt * (load_before + load);
        load_before = load;
        let contacts = world.wall_contact_count();
        out.max_contacts = out.max_contacts.max(contacts);
        out.max_spin = out
            .max_spin
            .max(world.clumps().angular_velocities()[0].length());
        touched |= contacts > 0;
        if touched && contacts == 0 {
            break;
        }
    }
    let v = world.clumps().velocities()[0];
    out.restitution = v.z / speed;
    let dp = m * (v - DVec3::new(0.0, 0.0, -speed));
    out.momentum_error = (dp - impulse).length() / dp.length();
    (out, m, speed)
}

#[test]
fn pellet_dropped_end_on_and_flat_rebounds_as_the_contact_law_says() {
    let pair = *pellet_materials().pair(PE, STEEL);
    let beta = damping_ratio(pair.restitution);
    let r = 1.9e-3;
    let dt = 1e-7;
    for (name, axis, n_contacts) in [
        ("pellet-1s", DVec3::Z, 1.0),
        ("pellet-4s", DVec3::Z, 1.0),
        ("pellet-4s", DVec3::X, 4.0),
        ("pellet-2s", DVec3::Y, 2.0),
    ] {
        let (d, m, speed) = drop(&pellet(name), axis, dt);
        let expected = hertz_rebound(n_contacts, m, r, pair.effective_youngs_modulus, beta, speed);
        println!(
            "{name} axis {axis}: {} contacts, e = {:.5} (independent integration {:.5}), momentum balance {:.1e}, max |w| {:.1e} rad/s",
            d.max_contacts, d.restitution, expected, d.momentum_error, d.max_spin
        );
        assert_eq!(d.max_contacts, n_contacts as usize);
        assert!(
            (d.restitution - expected).abs() < 2e-3 * expected,
            "{name}: {} vs {expected}",
            d.restitution
        );
        assert!(d.momentum_error < 1e-9, "{name}: {}", d.momentum_error);
        assert!(d.max_spin < 1e-6, "{name}: spurious spin {}", d.max_spin);
    }
    // The 1-sphere clump rebounds exactly as the sphere does (the restitution of the law).
    let (one, _, _) = drop(&pellet("pellet-1s"), DVec3::Z, dt);
    let sphere = dustsim_validation::impact::normal_impact(
        hertz_mindlin(false),
        pellet_materials(),
        r,
        0.5,
        true,
        dt,
    );
    println!(
        "sphere e = {:.6}, 1-sphere clump e = {:.6}",
        sphere.restitution, one.restitution
    );
    assert!((one.restitution - sphere.restitution).abs() < 1e-6);
}

#[test]
fn two_sphere_clump_on_its_side_stays_at_rest_for_10_s() {
    let mut world = World::new(
        pellet_materials(),
        Resting::default(),
        settings(DVec3::new(0.0, 0.0, -9.81), None),
    )
    .unwrap();
    world.add_wall(floor(DVec3::Z)).unwrap();
    let template = pellet("pellet-2s");
    let q = long_axis_along(DVec3::new(1.0, 1.0, 0.0));
    world
        .add_clump(
            &template,
            ClumpSpec::at_rest(
                PE,
                DensityConvention::ParticleMass(47e-6),
                DVec3::new(0.0, 0.0, 1.9e-3),
                q,
            ),
        )
        .unwrap();
    world.run_for(0.5).unwrap();
    let (x0, q0) = (
        world.clumps().positions()[0],
        world.clumps().orientations()[0],
    );
    let mut max_w = 0.0f64;
    let steps = (10.0 / world.time_step()) as u64;
    for _ in 0..steps {
        world.step().unwrap();
        max_w = max_w.max(world.clumps().angular_velocities()[0].length());
    }
    let c = world.clumps();
    let drift = (c.positions()[0] - x0).length();
    let turn = c.orientations()[0].angle_between(q0);
    println!(
        "10 s at rest: drift {drift:.1e} m, turn {turn:.1e} rad, max |w| {max_w:.1e} rad/s, |v| {:.1e} m/s",
        c.velocities()[0].length()
    );
    assert!(drift < 1e-9, "drift {drift}");
    assert!(turn < 1e-9, "turn {turn}");
    assert!(max_w < 1e-6, "spin {max_w}");
}

#[test]
fn pellets_at_rest_in_a_heap_stay_at_rest_for_10_s() {
    // 40 pellet-4s dropped at random orientations into a 24 mm square box, settled, then 10 s.
    let mut world = World::new(
        pellet_materials(),
        Resting::default(),
        settings(DVec3::new(0.0, 0.0, -9.81), None),
    )
    .unwrap();
    let half = 0.012;
    for (normal, point) in [
        (DVec3::Z, DVec3::ZERO),
        (DVec3::X, DVec3::new(-half, 0.0, 0.0)),
        (-DVec3::X, DVec3::new(half, 0.0, 0.0)),
        (DVec3::Y, DVec3::new(0.0, -half, 0.0)),
        (-DVec3::Y, DVec3::new(0.0, half, 0.0)),
    ] {
        world
            .add_wall(Wall::new(
                WallShape::Plane { point, normal },
                STEEL,
                Motion::Fixed,
            ))
            .unwrap();
    }
    let template = pellet("pellet-4s");
    let mut rng = SplitMix64::new(7);
    let spacing = 2.0 * template.bounding_radius() + 1e-4;
    let mut k = 0;
    'fill: for layer in 0.. {
        for a in 0..3 {
            for b in 0..3 {
                if k == 40 {
                    break 'fill;
                }
                let x = DVec3::new(
                    (a as f64 - 1.0) * spacing,
                    (b as f64 - 1.0) * spacing,
                    spacing * (0.6 + layer as f64),
                );
                let axis = DVec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                );
                let q = long_axis_along(axis) * DQuat::from_rotation_x(rng.range(0.0, 2.0 * PI));
                world
                    .add_clump(
                        &template,
                        ClumpSpec::at_rest(PE, DensityConvention::ParticleMass(47e-6), x, q),
                    )
                    .unwrap();
                k += 1;
            }
        }
    }
    world.run_for(1.5).unwrap();
    let ke_settled = world.kinetic_energy();
    let x0 = world.clumps().positions().to_vec();
    let q0 = world.clumps().orientations().to_vec();
    let steps = (10.0 / world.time_step()) as u64;
    let mut max_ke = 0.0f64;
    for _ in 0..steps {
        world.step().unwrap();
        max_ke = max_ke.max(world.kinetic_energy());
    }
    let c = world.clumps();
    let drift = c
        .positions()
        .iter()
        .zip(&x0)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    let max_turn = c
        .orientations()
        .iter()
        .zip(&q0)
        .map(|(a, b)| a.angle_between(*b))
        .fold(0.0, f64::max);
    let weight = c.masses().iter().sum::<f64>() * 9.81 * 1.9e-3;
    println!(
        "heap of 40 pellet-4s: KE at 1.5 s {ke_settled:.1e} J, max KE over 10 s {max_ke:.1e} J (weight x radius {weight:.1e} J), largest drift {drift:.1e} m, largest turn {max_turn:.1e} rad, {} pair contacts",
        world.pair_contact_count()
    );
    assert!(drift < 1e-5, "a pellet crept by {drift} m");
    assert!(max_ke < 1e-7 * weight, "kinetic energy {max_ke}");
    assert!(max_turn < 1e-3, "a pellet turned by {max_turn} rad");
}
