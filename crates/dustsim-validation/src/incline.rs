//! A solid sphere on an incline of angle t (gravity tilted against a fixed plane):
//! it rolls without slip while tan(t) <= 3.5 mu_s, with acceleration (5/7) g sin(t), and slides
//! above that with g (sin t - mu_s cos t). Tolerance 1 %.

use super::{CaseReport, Check, hertz_mindlin, two_materials};
use dustsim_core::body::SphereSpec;
use dustsim_core::material::{InteractionProperties, MaterialId, PairCoefficients};
use dustsim_core::math::DVec3;
use dustsim_core::pipeline::{World, WorldSettings};
use dustsim_core::timestep::TimeStepChoice;
use dustsim_testers::scene::POLYETHYLENE;

const G: f64 = 9.81;
const RADIUS: f64 = 1.9e-3;
/// Friction coefficient of the incline case: rolling below tan(t) = 1.05 (46.4 deg).
pub const FRICTION: f64 = 0.3;

/// Least-squares acceleration of a sphere on an incline of `angle` rad, measured down the slope
/// between 0.05 s and 0.3 s.
pub fn incline_acceleration(angle: f64) -> f64 {
    let interaction = InteractionProperties {
        restitution: 0.5,
        friction: FRICTION,
        rolling_friction: 0.0,
    };
    let materials = two_materials(POLYETHYLENE, POLYETHYLENE, interaction);
    let e_star =
        PairCoefficients::new(&POLYETHYLENE, &POLYETHYLENE, &interaction).effective_youngs_modulus;
    let gravity = G * DVec3::new(angle.sin(), 0.0, -angle.cos());
    let settings = WorldSettings {
        gravity,
        time_step: TimeStepChoice::RayleighFraction(0.1),
        skin: None,
        expected_impact_speed: 0.1,
    };
    let mut world = World::new(materials, hertz_mindlin(false), settings).expect("valid");
    world.add_wall(super::floor(DVec3::Z)).expect("valid wall");
    let mass = POLYETHYLENE.density * 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3);
    // Static Hertz overlap under the normal load m g cos(t).
    let load = mass * G * angle.cos();
    let overlap = (load / (4.0 / 3.0 * e_star * RADIUS.sqrt())).powf(2.0 / 3.0);
    world
        .add_sphere(SphereSpec::at_rest(
            RADIUS,
            MaterialId(0),
            DVec3::new(0.0, 0.0, RADIUS - overlap),
        ))
        .expect("valid sphere");
    world.run_for(0.05).expect("finite");
    let (mut st, mut sx, mut stt, mut stx, mut stt2, mut sttt, mut sttx, mut n) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    // Fit x(t) = x0 + v0 t + a t^2 / 2 by least squares over samples every 20 steps.
    let t0 = world.time();
    while world.time() < 0.3 {
        world.run_steps(20).expect("finite");
        let t = world.time() - t0;
        let x = world.particles().positions()[0].x;
        n += 1.0;
        st += t;
        sx += x;
        stt += t * t;
        stx += t * x;
        sttt += t * t * t;
        stt2 += t * t * t * t;
        sttx += t * t * x;
    }
    // Normal equations for [x0, v0, c] with x = x0 + v0 t + c t^2.
    let m = [[n, st, stt], [st, stt, sttt], [stt, sttt, stt2]];
    let rhs = [sx, stx, sttx];
    2.0 * solve3(m, rhs)[2]
}

fn solve3(m: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let mut mk = m;
        for r in 0..3 {
            mk[r][k] = b[r];
        }
        *o = det(mk) / d;
    }
    out
}

/// Incline angles of the case, degrees: two rolling, two sliding.
pub const ANGLES_DEG: [f64; 4] = [15.0, 40.0, 55.0, 70.0];

/// The incline case.
pub fn sphere_on_incline() -> CaseReport {
    let checks = ANGLES_DEG
        .iter()
        .map(|&deg| {
            let t = f64::to_radians(deg);
            let rolls = t.tan() <= 3.5 * FRICTION;
            let expected = if rolls {
                5.0 / 7.0 * G * t.sin()
            } else {
                G * (t.sin() - FRICTION * t.cos())
            };
            Check::within(
                format!(
                    "{deg} deg, {}: acceleration (m/s^2)",
                    if rolls {
                        "rolls, (5/7) g sin t"
                    } else {
                        "slides, g (sin t - mu cos t)"
                    }
                ),
                incline_acceleration(t),
                expected,
                0.01,
            )
        })
        .collect();
    CaseReport {
        title: "Sphere on an incline".into(),
        description: format!(
            "Polyethylene sphere R = 1.9 mm on a polyethylene plane, Hertz-Mindlin, mu = {FRICTION}, e = 0.5, \
             dt = 0.1 T_R; acceleration fitted to x(t) over 0.05-0.3 s. Rolls without slip while \
             tan t <= 3.5 mu (t <= 46.4 deg)."
        ),
        checks,
    }
}
