//! Time-step estimates: the Rayleigh time and the Hertz contact time.
//!
//! Rayleigh time (the time a Rayleigh surface wave needs to cross a particle):
//! T_R = pi R sqrt(rho / G) / (0.1631 v + 0.8766), with v the Poisson ratio; usual practice is a
//! time step of 10-40 % of T_R (EDEM recommends up to 20 %).
//! Hertz contact time of an elastic impact at approach speed v (Johnson 1985):
//! t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5).

use crate::math::portable::powf;

/// Rayleigh time of a sphere of radius `radius` (m) of a material with `density` (kg/m^3),
/// `shear_modulus` (Pa) and `poisson_ratio`, s.
pub fn rayleigh_time(radius: f64, density: f64, shear_modulus: f64, poisson_ratio: f64) -> f64 {
    std::f64::consts::PI * radius * (density / shear_modulus).sqrt()
        / (0.1631 * poisson_ratio + 0.8766)
}

/// Duration of an elastic Hertz impact, s, for effective mass m* (kg), effective radius R* (m),
/// effective Young's modulus E* (Pa) and approach speed v (m/s).
pub fn hertz_contact_time(
    effective_mass: f64,
    effective_radius: f64,
    effective_youngs_modulus: f64,
    speed: f64,
) -> f64 {
    2.868
        * powf(
            effective_mass * effective_mass
                / (effective_radius * effective_youngs_modulus * effective_youngs_modulus * speed),
            0.2,
        )
}

/// Maximum overlap of an elastic Hertz impact, m: (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
pub fn hertz_max_overlap(
    effective_mass: f64,
    effective_radius: f64,
    effective_youngs_modulus: f64,
    speed: f64,
) -> f64 {
    powf(
        15.0 * effective_mass * speed * speed
            / (16.0 * effective_youngs_modulus * effective_radius.sqrt()),
        0.4,
    )
}

/// Maximum force of an elastic Hertz impact, N: (4/3) E* sqrt(R*) d_max^(3/2).
pub fn hertz_max_force(
    effective_mass: f64,
    effective_radius: f64,
    effective_youngs_modulus: f64,
    speed: f64,
) -> f64 {
    let d = hertz_max_overlap(
        effective_mass,
        effective_radius,
        effective_youngs_modulus,
        speed,
    );
    4.0 / 3.0 * effective_youngs_modulus * effective_radius.sqrt() * powf(d, 1.5)
}

/// How the time step is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStepChoice {
    /// A fixed time step, s.
    Fixed(f64),
    /// A fraction of the smallest Rayleigh time of the particles present.
    RayleighFraction(f64),
}

/// The time step and the figures that judge it.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeStepReport {
    /// The time step in use, s.
    pub time_step: f64,
    /// Smallest Rayleigh time over the particles, s.
    pub rayleigh_time: f64,
    /// Hertz contact time of the smallest, softest pair at the expected impact speed, s.
    pub contact_time: f64,
    /// The expected impact speed the contact time was computed for, m/s.
    pub impact_speed: f64,
    /// Warnings about the step, in words.
    pub warnings: Vec<String>,
}

/// Largest time step as a fraction of the Rayleigh time before a warning.
pub const RAYLEIGH_FRACTION_LIMIT: f64 = 0.4;
/// Fewest time steps per contact before a warning.
pub const STEPS_PER_CONTACT_LIMIT: f64 = 10.0;

impl TimeStepReport {
    /// Judges `time_step` against the Rayleigh and contact times.
    pub fn new(time_step: f64, rayleigh_time: f64, contact_time: f64, impact_speed: f64) -> Self {
        let mut warnings = Vec::new();
        let fraction = time_step / rayleigh_time;
        if fraction > RAYLEIGH_FRACTION_LIMIT {
            warnings.push(format!(
                "time step {time_step:.3e} s is {:.0} % of the Rayleigh time ({rayleigh_time:.3e} s); stay below {:.0} %",
                100.0 * fraction,
                100.0 * RAYLEIGH_FRACTION_LIMIT
            ));
        }
        let steps = contact_time / time_step;
        if steps < STEPS_PER_CONTACT_LIMIT {
            warnings.push(format!(
                "an impact at {impact_speed} m/s lasts {contact_time:.3e} s, only {steps:.1} time steps; use at least {STEPS_PER_CONTACT_LIMIT:.0}"
            ));
        }
        Self {
            time_step,
            rayleigh_time,
            contact_time,
            impact_speed,
            warnings,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rayleigh_time_of_the_seed_pellet() {
        // testers.md section 5: R = 1.9 mm, rho = 950, v = 0.4: 62 us at G = 1e7 Pa, 20 us at 1e8 Pa.
        let t7 = rayleigh_time(1.9e-3, 950.0, 1e7, 0.4);
        let t8 = rayleigh_time(1.9e-3, 950.0, 1e8, 0.4);
        assert!((t7 - 62e-6).abs() < 1e-6, "{t7}");
        assert!((t8 - 19.6e-6).abs() < 0.5e-6, "{t8}");
    }

    #[test]
    fn report_warns_on_large_steps() {
        assert!(
            TimeStepReport::new(1e-6, 1e-5, 1e-4, 1.0)
                .warnings
                .is_empty()
        );
        assert_eq!(TimeStepReport::new(5e-6, 1e-5, 4e-5, 1.0).warnings.len(), 2);
    }
}
