//! The polyethylene pellet models of the source paper (its Figure 3; testers.md section 3):
//! clumps of 1, 2, 3 or 4 spheres of 1.9 mm radius, collinear along x and symmetric about the
//! origin, and the pellet's measured mass.

use dustsim_core::body::clump::ClumpTemplate;

/// Radius of the spheres of the paper's pellet models, m (1.9 mm).
pub const PELLET_SPHERE_RADIUS: f64 = 1.9e-3;

/// Mass of one polyethylene pellet of the paper, kg (47 mg), for
/// `DensityConvention::ParticleMass`.
pub const PELLET_MASS: f64 = 47e-6;

/// The names of the pellet models, as scenarios give them (`template = "pellet-4s"`).
pub const TEMPLATE_NAMES: [&str; 4] = ["pellet-1s", "pellet-2s", "pellet-3s", "pellet-4s"];

/// The template of a pellet model of the paper, by name ([`TEMPLATE_NAMES`]); all use
/// spheres of [`PELLET_SPHERE_RADIUS`], collinear along x and symmetric about the origin:
///
/// - `pellet-1s`: one sphere;
/// - `pellet-2s`: two spheres, centres 0.48 mm apart (overall length 4.28 mm);
/// - `pellet-3s`: three spheres, centres 0.65 mm apart (overall length 5.1 mm);
/// - `pellet-4s`: four spheres, overall length 5.2 mm (the paper says "about 5.2 mm"):
///   our choice is equal spacing (5.2 - 3.8)/3 mm = 0.4667 mm between centres.
pub fn pellet_template(name: &str) -> Option<ClumpTemplate> {
    let r = PELLET_SPHERE_RADIUS;
    let (n, spacing) = match name {
        "pellet-1s" => (1, 0.0),
        "pellet-2s" => (2, 0.48e-3),
        "pellet-3s" => (3, 0.65e-3),
        "pellet-4s" => (4, (5.2e-3 - 2.0 * r) / 3.0),
        _ => return None,
    };
    ClumpTemplate::collinear(n, spacing, r).ok()
}
