//! The benchmark cases of the real tests (`dustsim bench --case en15051-spheres` and the
//! others): scenario texts timed by [`super::scenario`], through the code path `dustsim run`
//! steps a world with.

/// The `[simulation]` section and the materials of polyethylene pellets on steel (the seed's
/// figures, as `examples/en15051-test` states them: Hertz-Mindlin with the rolling form
/// `rolling`, pellet-pellet rolling friction `pe_rolling_friction`, 0.05 on steel).
pub fn pe_on_steel(rolling: &str, pe_rolling_friction: f64) -> String {
    format!(
        r#"[simulation]
duration = "100 s"
time_step = {{ rayleigh_fraction = 0.2 }}
contact = {{ law = "hertz-mindlin", rolling = "{rolling}" }}
gravity = [0, 0, -9.81]
seed = 1
[materials.pe]
density = "950 kg/m^3"
poisson_ratio = 0.4
shear_modulus = "1e7 Pa"
[materials.steel]
density = "7800 kg/m^3"
poisson_ratio = 0.3
shear_modulus = "70 GPa"
[[interactions]]
pair = ["pe", "pe"]
restitution = 0.5
friction = 0.2
rolling_friction = {pe_rolling_friction}
[[interactions]]
pair = ["pe", "steel"]
restitution = 0.6
friction = 0.3
rolling_friction = 0.05
[[interactions]]
pair = ["steel", "steel"]
restitution = 0.6
friction = 0.3
"#
    )
}

/// The source paper's materials: its rolling form (own spin, EDEM's) with 0.1 between pellets.
fn paper_materials() -> String {
    pe_on_steel("own-spin", 0.1)
}

/// A steel drum (the `[geometry.drum]` keys `geometry`), turning at 4 rpm from the start, with
/// `count` particles of `shape` (the `[shapes.pellet]` keys, of polyethylene) in staggered
/// layers from its bottom, in `materials` (a `[simulation]` section and the materials).
pub fn drum(materials: &str, shape: &str, geometry: &str, count: usize) -> String {
    format!(
        r#"{materials}
[shapes.pellet]
{shape}
material = "pe"
[geometry.drum]
{geometry}
material = "steel"
motion = {{ rotate = {{ axis = [1, 0, 0], speed = "4 rpm" }} }}
[[fill]]
shape = "pellet"
count = {count}
arrangement = "lattice"
region = {{ cylinder = {{ base = ["3 mm", 0, 0], axis = [1, 0, 0], radius = "146 mm", length = "224 mm" }} }}
"#
    )
}

/// The EN 15051 drum (mesh with its eight vanes) with `count` particles of `shape`, in the
/// source paper's materials.
fn en15051(shape: &str, count: usize) -> String {
    drum(&paper_materials(), shape, "preset = \"en15051\"", count)
}

/// The EN 15051 drum with `count` spheres of 3.7 mm, turning at 4 rpm.
pub fn en15051_spheres(count: usize) -> String {
    en15051("diameter = \"3.7 mm\"", count)
}

/// The EN 15051 drum with 417 rigid pellet-4s clumps of 47 mg (the 35 cm^3 sample).
pub fn en15051_pellets() -> String {
    en15051(
        "kind = \"clump\"\ntemplate = \"pellet-4s\"\nparticle_mass = \"47 mg\"",
        417,
    )
}

/// The slump test's column: a steel tube of 60 mm inner diameter on a steel floor, filled with
/// 3 500 spheres of 3.7 mm (about 90 mm deep once settled).
pub fn slump_column() -> String {
    format!(
        r#"{}
[shapes.pellet]
diameter = "3.7 mm"
material = "pe"
[geometry.tube]
kind = "cylinder"
base = [0, 0, 0]
axis = [0, 0, 1]
diameter = "60 mm"
length = "250 mm"
capped = true
material = "steel"
[[fill]]
shape = "pellet"
count = 3500
arrangement = "lattice"
region = {{ cylinder = {{ base = [0, 0, "2 mm"], axis = [0, 0, 1], radius = "28 mm", length = "240 mm" }} }}
"#,
        paper_materials()
    )
}
