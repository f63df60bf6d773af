//! Oblique impacts of Chung and Ooi (2011, Granular Matter 13:643), their test 4: an alumina
//! sphere (R = 2.5 mm, E = 380 GPa, v = 0.23, 4000 kg/m^3) hits an aluminium-alloy wall
//! (E = 70 GPa, v = 0.25) at 3.9 m/s at a range of incidence angles, friction 0.092; here
//! elastic in the normal direction (e = 1), as in the Maw, Barber and Fawcett (1976) theory the
//! test compares with.
//!
//! At large angles the sphere slides throughout the impact and rigid-body impulse theory is
//! exact: the rebound angular velocity is w2 = 5 mu (1 + e) v_n / (2 R) and the contact-point
//! tangential velocity v_t2 = v_t1 - 3.5 mu (1 + e) v_n (solid sphere). This holds when
//! tan(theta) > 3.5 mu (1 + e) = 0.644 (theta > 32.8 deg). At small angles the Mindlin spring
//! sticks, the contact-point tangential velocity reverses (v_t2 < 0) and w2 falls below the
//! sliding value: the published trend.

use super::{CaseReport, Check, hertz_mindlin, material_from_youngs};
use dustsim_core::body::SphereSpec;
use dustsim_core::material::{InteractionProperties, MaterialId, MaterialTable};
use dustsim_core::math::DVec3;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::timestep::{TimeStepChoice, hertz_contact_time};

/// Radius of the alumina sphere, m.
pub const RADIUS: f64 = 2.5e-3;
/// Impact speed, m/s.
pub const SPEED: f64 = 3.9;
/// Friction coefficient.
pub const FRICTION: f64 = 0.092;

/// Rebound of one oblique impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObliqueRebound {
    /// Incidence angle from the wall normal, rad.
    pub angle: f64,
    /// Incident normal speed, m/s.
    pub normal_speed: f64,
    /// Incident tangential speed, m/s.
    pub tangential_speed: f64,
    /// Rebound tangential velocity of the contact point, m/s.
    pub contact_tangential_velocity: f64,
    /// Rebound angular velocity about the axis normal to the plane of incidence, rad/s.
    pub angular_velocity: f64,
}

fn materials() -> MaterialTable {
    let alumina = material_from_youngs(380e9, 0.23, 4000.0);
    let alloy = material_from_youngs(70e9, 0.25, 2700.0);
    let i = InteractionProperties {
        restitution: 1.0,
        friction: FRICTION,
        rolling_friction: 0.0,
    };
    MaterialTable::new(
        vec![alumina, alloy],
        &[
            (MaterialId(0), MaterialId(0), i),
            (MaterialId(0), MaterialId(1), i),
            (MaterialId(1), MaterialId(1), i),
        ],
    )
    .expect("valid")
}

/// Runs one impact at incidence `angle` (rad from the normal).
pub fn oblique_impact(angle: f64) -> ObliqueRebound {
    let table = materials();
    let e_star = table
        .pair(MaterialId(0), MaterialId(1))
        .effective_youngs_modulus;
    let mass = 4000.0 * 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3);
    let (vn, vt) = (SPEED * angle.cos(), SPEED * angle.sin());
    let dt = hertz_contact_time(mass, RADIUS, e_star, vn) / 2000.0;
    let settings = WorldSettings {
        gravity: DVec3::ZERO,
        time_step: TimeStepChoice::Fixed(dt),
        skin: Some(0.1 * RADIUS),
        expected_impact_speed: SPEED,
    };
    let mut world = World::new(table, hertz_mindlin(false), settings).expect("valid");
    world.add_wall(super::floor(DVec3::Z)).expect("valid wall");
    let mut s = SphereSpec::at_rest(RADIUS, MaterialId(0), DVec3::new(0.0, 0.0, RADIUS * 1.0001));
    s.velocity = DVec3::new(vt, 0.0, -vn);
    world.add_sphere(s).expect("valid sphere");
    let mut touched = false;
    for _ in 0..1_000_000 {
        world.step().expect("finite");
        let in_contact = world.wall_contact_count() > 0;
        if in_contact {
            touched = true;
        } else if touched {
            break;
        }
    }
    let v = world.particles().velocities()[0];
    let w = world.particles().angular_velocities()[0];
    ObliqueRebound {
        angle,
        normal_speed: vn,
        tangential_speed: vt,
        contact_tangential_velocity: v.x - RADIUS * w.y,
        angular_velocity: w.y,
    }
}

/// Incidence angles of the sweep, degrees.
pub const ANGLES_DEG: [f64; 13] = [
    1.0, 2.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 45.0, 50.0, 60.0, 80.0,
];

/// Smallest angle at which the sliding-theory checks apply, degrees (gross sliding starts at
/// 32.8 deg in rigid-body theory; the elastic contact sticks briefly at the end of the impact
/// just above that, so the 1 % checks start at 45 deg).
pub const SLIDING_FROM_DEG: f64 = 45.0;

/// The sweep over incidence angles: sliding theory at large angles, no tangential energy gain
/// anywhere, and the reversal of the contact-point velocity at intermediate angles.
pub fn chung_ooi_oblique() -> CaseReport {
    let e = 1.0;
    let sweep: Vec<ObliqueRebound> = ANGLES_DEG
        .iter()
        .map(|a| oblique_impact(a.to_radians()))
        .collect();
    let mut checks = Vec::new();
    for r in &sweep {
        let deg = r.angle.to_degrees().round();
        let ratio = r.contact_tangential_velocity / r.normal_speed;
        let w_sliding = 5.0 * FRICTION * (1.0 + e) * r.normal_speed / (2.0 * RADIUS);
        if deg >= SLIDING_FROM_DEG {
            let vt_sliding = r.tangential_speed - 3.5 * FRICTION * (1.0 + e) * r.normal_speed;
            checks.push(Check::within(
                format!("{deg} deg: rebound angular velocity (rad/s), sliding theory"),
                r.angular_velocity,
                w_sliding,
                0.01,
            ));
            checks.push(Check::within(
                format!("{deg} deg: rebound contact-point v_t / v_n, sliding theory"),
                ratio,
                vt_sliding / r.normal_speed,
                0.01,
            ));
        } else {
            checks.push(Check::between(
                format!("{deg} deg: rebound contact-point v_t / v_n, at most the incident tan t"),
                ratio,
                -r.tangential_speed / r.normal_speed,
                1.001 * r.tangential_speed / r.normal_speed,
            ));
            checks.push(Check::between(
                format!("{deg} deg: rebound angular velocity (rad/s), at most the sliding value"),
                r.angular_velocity,
                0.0,
                w_sliding * 1.001,
            ));
        }
    }
    let by = |f: fn(&ObliqueRebound) -> f64| {
        sweep
            .iter()
            .min_by(|a, b| f(a).total_cmp(&f(b)))
            .expect("non-empty sweep")
    };
    let most_reversed = by(|r| r.contact_tangential_velocity / r.normal_speed);
    checks.push(Check::below(
        "smallest rebound contact-point v_t / v_n over the sweep (reversal: below 0)",
        most_reversed.contact_tangential_velocity / most_reversed.normal_speed,
        0.0,
    ));
    checks.push(Check::between(
        "angle of the strongest reversal (deg)",
        most_reversed.angle.to_degrees(),
        10.0,
        35.0,
    ));
    // The angular velocity rises with the angle while the contact sticks, peaks near the onset
    // of gross sliding, and falls with v_n beyond.
    let peak = by(|r| -r.angular_velocity);
    checks.push(Check::between(
        "angle of the largest rebound angular velocity (deg)",
        peak.angle.to_degrees(),
        20.0,
        40.0,
    ));
    CaseReport {
        title: "Oblique impacts (Chung and Ooi 2011, test 4)".into(),
        description: "Alumina sphere R = 2.5 mm on an aluminium-alloy wall at 3.9 m/s, mu = 0.092, e = 1, \
                      Hertz-Mindlin no-slip, dt = t_c / 2000. From 45 deg the sphere slides throughout and \
                      rigid-body theory is exact: w2 = 5 mu (1 + e) v_n / (2 R), v_t2 = v_t1 - 3.5 mu (1 + e) \
                      v_n. Below, the tangential spring sticks for part of the impact and the contact-point \
                      velocity reverses (the published trend); at the smallest angles it sticks throughout \
                      and completes about one tangential oscillation, so the rebound nearly equals the \
                      incidence (an independent integration of the same equations agrees)."
            .into(),
        checks,
    }
}
