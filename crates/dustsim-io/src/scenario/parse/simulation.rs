//! `[simulation]`: duration, time step, gravity, the contact model, skin, seed; and the time step
//! against the Rayleigh time of the smallest particle.

use dustsim_core::material::{InteractionProperties, Material, PairCoefficients};
use dustsim_core::math::DVec3;
use dustsim_core::model::select::{ContactLawChoice, ContactModelChoice, RollingChoice};
use dustsim_core::timestep::{RAYLEIGH_FRACTION_LIMIT, TimeStepChoice, rayleigh_time};

use super::common::positive;
use crate::scenario::diagnostics::Diagnostics;
use crate::scenario::model::{Shape, Simulation};
use crate::scenario::reader::Node;
use crate::units::Dimension::*;

/// The `[simulation]` section; `None` when it is missing or has an error.
pub(super) fn read_simulation(root: &Node<'_>, d: &mut Diagnostics) -> Option<Simulation> {
    let Some(sim) = root.child(d, "simulation") else {
        root.missing(
            d,
            "simulation",
            "add a [simulation] section with at least duration = \"1 s\"",
        );
        return None;
    };
    let duration = sim.required_quantity(d, "duration", Time, "\"60 s\"");
    if let Some(t) = duration {
        positive(d, &sim, "duration", t, "a positive time");
    }
    let time_step = read_time_step(&sim, d);
    let gravity = sim
        .vector(d, "gravity", Acceleration)
        .unwrap_or(DVec3::new(0.0, 0.0, -9.81));
    let contact = read_contact(&sim, d);
    let skin = sim.quantity(d, "skin", Length);
    if let Some(s) = skin
        && s < 0.0
    {
        d.error(
            &sim.path_of("skin"),
            sim.span.clone(),
            format!("= {s} m is negative"),
            Some("use a skin >= 0, e.g. a quarter of the radius".into()),
        );
    }
    let expected_impact_speed = sim
        .quantity(d, "expected_impact_speed", Velocity)
        .unwrap_or(1.0);
    let seed = sim.count(d, "seed").unwrap_or(1);
    sim.finish(
        d,
        &[
            "duration",
            "time_step",
            "gravity",
            "contact",
            "skin",
            "expected_impact_speed",
            "seed",
        ],
    );
    Some(Simulation {
        duration: duration?,
        time_step: time_step?,
        gravity,
        contact: contact?,
        skin,
        expected_impact_speed,
        seed,
    })
}

fn read_time_step(sim: &Node<'_>, d: &mut Diagnostics) -> Option<TimeStepChoice> {
    if !sim.has("time_step") {
        return Some(TimeStepChoice::RayleighFraction(0.2));
    }
    let found = sim.value("time_step")?;
    if found.item.is_table_like() {
        let node = sim.child(d, "time_step")?;
        let fraction = node.quantity(d, "rayleigh_fraction", Dimensionless);
        node.finish(d, &["rayleigh_fraction"]);
        let f = fraction?;
        if !(f > 0.0 && f <= 1.0) {
            d.error(
                &node.path_of("rayleigh_fraction"),
                found.span,
                format!("= {f} is outside (0, 1]"),
                Some("0.1-0.4 is usual; 0.2 is the default".into()),
            );
            return None;
        }
        return Some(TimeStepChoice::RayleighFraction(f));
    }
    let dt = sim.quantity(d, "time_step", Time)?;
    if dt <= 0.0 {
        d.error(
            &found.path,
            found.span,
            format!("= {dt} s is not positive"),
            Some("give a time step in s, or { rayleigh_fraction = 0.2 }".into()),
        );
        return None;
    }
    Some(TimeStepChoice::Fixed(dt))
}

fn read_contact(sim: &Node<'_>, d: &mut Diagnostics) -> Option<ContactModelChoice> {
    let default = ContactModelChoice {
        law: ContactLawChoice::HertzMindlin,
        rolling: RollingChoice::default(),
        clip_attractive: false,
    };
    if !sim.has("contact") {
        return Some(default);
    }
    let node = sim.child(d, "contact")?;
    let law_name = node
        .choice(d, "law", &["hertz-mindlin", "linear"])
        .unwrap_or_else(|| "hertz-mindlin".into());
    let rolling = read_rolling(&node, d);
    let clip_attractive = node.boolean(d, "clip_attractive").unwrap_or(false);
    let law = if law_name == "linear" {
        let stiffness = node.quantity(d, "normal_stiffness", Stiffness);
        if stiffness.is_none() && !node.has("normal_stiffness") {
            node.missing(
                d,
                "normal_stiffness",
                "the linear law needs normal_stiffness = \"1e4 N/m\"",
            );
        }
        let ratio = node
            .quantity(d, "tangential_stiffness_ratio", Dimensionless)
            .unwrap_or(2.0 / 7.0);
        let k = stiffness.filter(|k| {
            let ok = *k > 0.0;
            if !ok {
                d.error(
                    &node.path_of("normal_stiffness"),
                    node.span.clone(),
                    format!("= {k} N/m is not positive"),
                    None,
                );
            }
            ok
        })?;
        ContactLawChoice::LinearSpringDashpot {
            normal_stiffness: k,
            tangential_stiffness_ratio: ratio,
        }
    } else {
        ContactLawChoice::HertzMindlin
    };
    let allowed: &[&str] = if law_name == "linear" {
        &[
            "law",
            "rolling",
            "clip_attractive",
            "normal_stiffness",
            "tangential_stiffness_ratio",
        ]
    } else {
        &["law", "rolling", "clip_attractive"]
    };
    node.finish(d, allowed);
    Some(ContactModelChoice {
        law,
        rolling,
        clip_attractive,
    })
}

/// The rolling resistance model named by `contact.rolling` (docs/scenario.md), the default
/// (the source paper's own-spin form) when it is not given or not valid.
///
/// `"cdt"` keeps the meaning it had before the forms were told apart, the relative form with
/// twisting (`"relative"`), so that scenarios and checkpoints written then run as they did; it
/// warns, since LIGGGHTS' `cdt` is `"relative-rolling"`.
fn read_rolling(node: &Node<'_>, d: &mut Diagnostics) -> RollingChoice {
    let mut names: Vec<&str> = RollingChoice::ALL.iter().map(|c| c.name()).collect();
    names.push("cdt");
    let name = node.choice(d, "rolling", &names);
    match name.as_deref() {
        Some("cdt") => {
            let span = node.value("rolling").and_then(|found| found.span);
            d.warning(
                &node.path_of("rolling"),
                span,
                "= \"cdt\" is read as \"relative\" (constant torque against w_i - w_j, R*, \
                 twisting included), the meaning it had; LIGGGHTS' cdt (twisting removed) is \
                 \"relative-rolling\", the source paper's and EDEM's form \"own-spin\"",
                Some("write rolling = \"relative\" to keep this model without the warning".into()),
            );
            RollingChoice::Relative
        }
        Some(name) => RollingChoice::from_name(name).unwrap_or_default(),
        None => RollingChoice::default(),
    }
}

/// The time step against the Rayleigh time of the smallest particle: an error above the Rayleigh
/// time, a warning above the usual limit.
pub(super) fn check_time_step(
    root: &Node<'_>,
    d: &mut Diagnostics,
    sim: &Simulation,
    shapes: &[(String, Shape)],
    materials: &[(String, Material)],
) {
    let TimeStepChoice::Fixed(dt) = sim.time_step else {
        return;
    };
    let rayleigh = shapes
        .iter()
        .filter(|(_, shape)| shape.material < materials.len())
        .map(|(_, shape)| {
            let m = &materials[shape.material].1;
            rayleigh_time(
                shape.min_radius(),
                shape.density(m.density),
                m.shear_modulus,
                m.poisson_ratio,
            )
        })
        .fold(f64::INFINITY, f64::min);
    if !rayleigh.is_finite() {
        return;
    }
    let span = root
        .child(&mut Diagnostics::default(), "simulation")
        .and_then(|n| n.value("time_step"))
        .and_then(|f| f.span);
    let fraction = dt / rayleigh;
    let hint = Some(format!(
        "use time_step = {{ rayleigh_fraction = 0.2 }} or at most \"{:.3e} s\"",
        RAYLEIGH_FRACTION_LIMIT * rayleigh
    ));
    let message = format!(
        "= {dt:.3e} s is {:.0} % of the Rayleigh time ({rayleigh:.3e} s)",
        100.0 * fraction
    );
    if fraction > 1.0 {
        d.error(
            "simulation.time_step",
            span,
            format!("{message}: above the stable limit"),
            hint,
        );
    } else if fraction > RAYLEIGH_FRACTION_LIMIT {
        d.warning(
            "simulation.time_step",
            span,
            format!(
                "{message}; stay below {:.0} %",
                100.0 * RAYLEIGH_FRACTION_LIMIT
            ),
            hint,
        );
    }
}

/// The effective Young's modulus of a pair, for the time-step report.
pub fn effective_modulus(a: &Material, b: &Material) -> f64 {
    let i = InteractionProperties {
        restitution: 1.0,
        friction: 0.0,
        rolling_friction: 0.0,
    };
    PairCoefficients::new(a, b, &i).effective_youngs_modulus
}
