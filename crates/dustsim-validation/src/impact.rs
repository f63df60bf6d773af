//! Normal impacts: the elastic Hertz impact and the restitution of damped impacts.
//!
//! Hertz (Johnson 1985): d_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5),
//! F_max = (4/3) E* sqrt(R*) d_max^(3/2), t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5).
//! Restitution: the rebound speed over the approach speed of a normal impact on a wall.

use super::{CaseReport, Check, hertz_mindlin, linear, material_from_youngs, two_materials};
use dustsim_core::body::SphereSpec;
use dustsim_core::material::{InteractionProperties, MaterialId, MaterialTable, PairCoefficients};
use dustsim_core::math::DVec3;
use dustsim_core::model::law::ForceLaw;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::timestep::{
    TimeStepChoice, hertz_contact_time, hertz_max_force, hertz_max_overlap,
};
use dustsim_testers::scene::POLYETHYLENE;

/// Elastic, frictionless interaction.
const ELASTIC: InteractionProperties = InteractionProperties {
    restitution: 1.0,
    friction: 0.0,
    rolling_friction: 0.0,
};

/// Measured figures of one normal impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactMeasurement {
    /// Largest overlap, m.
    pub max_overlap: f64,
    /// Largest normal force, N.
    pub max_force: f64,
    /// Contact duration (overlap zero crossings interpolated), s.
    pub duration: f64,
    /// Rebound speed over approach speed.
    pub restitution: f64,
}

/// Runs a head-on impact at approach speed `speed` (m/s) along x: two spheres of `radius` (m)
/// moving towards each other, or one sphere onto a plane wall. Material 0 is the sphere's,
/// material 1 the wall's. `dt` in s.
pub fn normal_impact<L: ForceLaw>(
    law: L,
    materials: MaterialTable,
    radius: f64,
    speed: f64,
    against_wall: bool,
    dt: f64,
) -> ImpactMeasurement {
    let settings = WorldSettings {
        gravity: DVec3::ZERO,
        time_step: TimeStepChoice::Fixed(dt),
        skin: Some(0.1 * radius),
        expected_impact_speed: speed,
    };
    let mut world = World::new(materials, law, settings).expect("valid settings");
    let gap = 1e-3 * radius;
    if against_wall {
        world.add_wall(super::floor(DVec3::X)).expect("valid wall");
        let mut s = SphereSpec::at_rest(radius, MaterialId(0), DVec3::new(radius + gap, 0.0, 0.0));
        s.velocity = DVec3::new(-speed, 0.0, 0.0);
        world.add_sphere(s).expect("valid sphere");
    } else {
        for sign in [-1.0, 1.0] {
            let mut s = SphereSpec::at_rest(
                radius,
                MaterialId(0),
                DVec3::new(sign * (radius + 0.5 * gap), 0.0, 0.0),
            );
            s.velocity = DVec3::new(-sign * 0.5 * speed, 0.0, 0.0);
            world.add_sphere(s).expect("valid sphere");
        }
    }
    let overlap_of = |w: &World<L>| {
        let p = w.particles();
        if against_wall {
            radius - p.positions()[0].x
        } else {
            2.0 * radius - (p.positions()[1].x - p.positions()[0].x)
        }
    };
    let relative_speed = |w: &World<L>| {
        let p = w.particles();
        if against_wall {
            p.velocities()[0].x
        } else {
            p.velocities()[1].x - p.velocities()[0].x
        }
    };
    let (mut max_overlap, mut max_force) = (0.0f64, 0.0f64);
    let (mut start, mut end) = (None, None);
    let mut previous = (world.time(), overlap_of(&world));
    let limit = 10_000_000u64;
    for _ in 0..limit {
        world.step().expect("impact stays finite");
        let (t, d) = (world.time(), overlap_of(&world));
        max_overlap = max_overlap.max(d);
        max_force = max_force.max(world.particles().forces()[0].length());
        if previous.1 <= 0.0 && d > 0.0 && start.is_none() {
            start = Some(previous.0 + (t - previous.0) * (-previous.1) / (d - previous.1));
        }
        if previous.1 > 0.0 && d <= 0.0 {
            end = Some(previous.0 + (t - previous.0) * previous.1 / (previous.1 - d));
            break;
        }
        previous = (t, d);
    }
    // Let a clipped contact's last few steps finish (no force acts once separated).
    world.step().expect("impact stays finite");
    let duration = match (start, end) {
        (Some(a), Some(b)) => b - a,
        _ => f64::NAN,
    };
    ImpactMeasurement {
        max_overlap,
        max_force,
        duration,
        restitution: relative_speed(&world) / speed,
    }
}

/// Elastic Hertz impact: sphere-sphere (Chung and Ooi 2011 test 1 materials: R = 10 mm,
/// E = 48 GPa, v = 0.2, 2800 kg/m^3, 10 m/s) or sphere-wall (their test 2: R = 0.1 m,
/// 2699 kg/m^3, E = 70 GPa, v = 0.3, 0.2 m/s). Tolerance 1 %.
pub fn hertz_impact(against_wall: bool) -> CaseReport {
    let (material, radius, speed) = if against_wall {
        (material_from_youngs(70e9, 0.3, 2699.0), 0.1f64, 0.2)
    } else {
        (material_from_youngs(48e9, 0.2, 2800.0), 0.01, 10.0)
    };
    let materials = two_materials(material, material, ELASTIC);
    let e_star = PairCoefficients::new(&material, &material, &ELASTIC).effective_youngs_modulus;
    let mass = material.density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let (m_star, r_star) = if against_wall {
        (mass, radius)
    } else {
        (0.5 * mass, 0.5 * radius)
    };
    let t_c = hertz_contact_time(m_star, r_star, e_star, speed);
    let m = normal_impact(
        hertz_mindlin(false),
        materials,
        radius,
        speed,
        against_wall,
        t_c / 2000.0,
    );
    let tol = 0.01;
    CaseReport {
        title: format!(
            "Hertz elastic impact, {}",
            if against_wall {
                "sphere-wall"
            } else {
                "sphere-sphere"
            }
        ),
        description: format!(
            "R = {radius} m, E* = {e_star:.4e} Pa, m* = {m_star:.4e} kg, approach speed {speed} m/s, \
             e = 1, dt = t_c / 2000; analytic values from Johnson (1985)."
        ),
        checks: vec![
            Check::within(
                "maximum overlap (m)",
                m.max_overlap,
                hertz_max_overlap(m_star, r_star, e_star, speed),
                tol,
            ),
            Check::within(
                "maximum force (N)",
                m.max_force,
                hertz_max_force(m_star, r_star, e_star, speed),
                tol,
            ),
            Check::within("contact duration (s)", m.duration, t_c, tol),
            Check::within("restitution", m.restitution, 1.0, 1e-4),
        ],
    }
}

/// Restitution recovered by a normal impact of a polyethylene sphere (R = 1.9 mm, 1 m/s) on a
/// wall of the same material, for the given law, input restitution, and clipping.
pub fn recovered_restitution(linear_law: bool, restitution: f64, clip_attractive: bool) -> f64 {
    let interaction = InteractionProperties {
        restitution,
        friction: 0.0,
        rolling_friction: 0.0,
    };
    let radius: f64 = 1.9e-3;
    let speed = 1.0;
    let materials = two_materials(POLYETHYLENE, POLYETHYLENE, interaction);
    let e_star =
        PairCoefficients::new(&POLYETHYLENE, &POLYETHYLENE, &interaction).effective_youngs_modulus;
    let mass = POLYETHYLENE.density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let t_c = hertz_contact_time(mass, radius, e_star, speed);
    let dt = t_c / 1000.0;
    if linear_law {
        // Stiffness that gives the same maximum overlap as Hertz at this speed.
        let k_n = mass * speed * speed / hertz_max_overlap(mass, radius, e_star, speed).powi(2);
        normal_impact(
            linear(k_n, clip_attractive),
            materials,
            radius,
            speed,
            true,
            dt,
        )
        .restitution
    } else {
        normal_impact(
            hertz_mindlin(clip_attractive),
            materials,
            radius,
            speed,
            true,
            dt,
        )
        .restitution
    }
}

/// Input restitution values of the restitution table.
pub const RESTITUTIONS: [f64; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];

/// Restitution of both laws for e in {0.1, 0.3, 0.5, 0.7, 0.9}, within 1 % (unclipped), and the
/// restitution the clipped variants give (reported, not checked against e).
pub fn restitution_table() -> CaseReport {
    let mut checks = Vec::new();
    for &e in &RESTITUTIONS {
        checks.push(Check::within(
            format!("Hertz-Mindlin, e = {e}"),
            recovered_restitution(false, e, false),
            e,
            0.01,
        ));
        checks.push(Check::within(
            format!("linear spring-dashpot, e = {e}"),
            recovered_restitution(true, e, false),
            e,
            0.01,
        ));
    }
    for &e in &RESTITUTIONS {
        for (linear_law, name) in [(false, "Hertz-Mindlin"), (true, "linear spring-dashpot")] {
            let clipped = recovered_restitution(linear_law, e, true);
            checks.push(Check::between(
                format!("{name} clipped at zero, e = {e} (reported)"),
                clipped,
                e,
                1.0,
            ));
        }
    }
    CaseReport {
        title: "Restitution of a normal impact".into(),
        description: "Polyethylene sphere, R = 1.9 mm, onto a polyethylene wall at 1 m/s, no friction, \
                      dt = t_c / 1000; e = rebound speed / approach speed. The linear law's stiffness \
                      gives Hertz's maximum overlap. Unclipped laws must recover e within 1 %; the \
                      clipped variants (normal force never attractive) recover a larger e, tabulated."
            .into(),
        checks,
    }
}
