//! The scenario as the program uses it: every value resolved to SI, every name to an index,
//! every default filled in.

use dustsim_analysis::tester::{DrumSpec, MetricSettings};
use dustsim_core::body::clump::{ClumpTemplate, DensityConvention};
use dustsim_core::material::{InteractionProperties, Material};
use dustsim_core::math::DVec3;
use dustsim_core::math::portable::{cos, sin};
use dustsim_core::model::select::ContactModelChoice;
use dustsim_core::timestep::TimeStepChoice;
use dustsim_core::wall::mesh::TriangleMesh;
use dustsim_core::wall::{Motion, Wall};
use dustsim_testers::geometry::{Drum, Vessel};
use dustsim_testers::placement::SamplePlacement;

use crate::stl::Placement;

/// Where a mesh wall comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshSource {
    /// An STL file (absolute path) and its placement.
    File {
        /// The file.
        path: std::path::PathBuf,
        /// Scale and translation applied to the file's coordinates.
        placement: Placement,
    },
    /// A generated drum with lifters, its axis along +x from `base`.
    Drum {
        /// The drum's dimensions.
        drum: Drum,
        /// Centre of its front end, m.
        base: DVec3,
    },
    /// A generated vessel of a laboratory test (tube, container, hopper), upright (its axis
    /// along +z) from `base`.
    Vessel {
        /// The vessel.
        vessel: Vessel,
        /// Centre of its bottom, m.
        base: DVec3,
        /// Segments around.
        segments: usize,
    },
}

/// Which part of its source a mesh wall is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshPart {
    /// All of it (a file).
    Whole,
    /// A drum's cylindrical shell.
    DrumShell,
    /// A drum's end walls, reported apart as `<name>-ends`.
    DrumEnds,
    /// A drum's lifters, reported apart as `<name>-vanes`.
    DrumLifters,
}

/// A triangle-mesh wall of a scenario: its source, material, motion and the mesh itself.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshGeometry {
    /// Where the mesh comes from.
    pub source: MeshSource,
    /// Which part of the source this wall is.
    pub part: MeshPart,
    /// Material index.
    pub material: usize,
    /// Prescribed motion.
    pub motion: Motion,
    /// The checked mesh, in place.
    pub mesh: std::sync::Arc<TriangleMesh>,
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Run settings.
    pub simulation: Simulation,
    /// Materials by name, in file order.
    pub materials: Vec<(String, Material)>,
    /// Interactions between materials (indices into `materials`).
    pub interactions: Vec<(usize, usize, InteractionProperties)>,
    /// Particle shapes by name.
    pub shapes: Vec<(String, Shape)>,
    /// Analytic walls by name.
    pub walls: Vec<(String, Wall)>,
    /// Triangle-mesh walls by name (their loads follow the analytic walls').
    pub meshes: Vec<(String, MeshGeometry)>,
    /// How particles are created, in order.
    pub fills: Vec<Fill>,
    /// What is written and how often.
    pub output: Output,
    /// The drum tester whose metrics the run records, if any: `[tester]`.
    pub tester: Option<Tester>,
    /// Bodies removed during the run, in time order: `[[remove]]`.
    pub removals: Vec<Removal>,
    /// The laboratory test the scenario is, whose result the run computes: `[calibration]`.
    pub calibration: Option<Calibration>,
}

/// A laboratory (calibration) test: `[calibration]`.
#[derive(Debug, Clone, PartialEq)]
pub enum Calibration {
    /// The translating-tube slump test: heap profile and angle of repose.
    Slump {
        /// The `[geometry.NAME]` analytic cylinder that is the tube.
        tube: String,
        /// The `[geometry.NAME]` plane that is the floor.
        floor: String,
        /// The test as the analysis sees it.
        spec: dustsim_analysis::heap::SlumpSpec,
    },
    /// The loose-poured bulk density test: bulk density and solid fraction in a container.
    BulkDensity {
        /// The `[geometry.NAME]` container (`kind = "container"`).
        container: String,
        /// The test as the analysis sees it.
        spec: dustsim_analysis::bulk::BulkSpec,
    },
    /// The drop test: restitution from rebound heights.
    Drop {
        /// The `[geometry.NAME]` plane that is the plate.
        plate: String,
        /// The test as the analysis sees it.
        spec: dustsim_analysis::drop_test::DropSpec,
    },
    /// The tilting plate test: the angle at which each body starts to roll or slide.
    TiltingPlate {
        /// The `[geometry.NAME]` plane that is the plate (tilted by its motion).
        plate: String,
        /// The test as the analysis sees it.
        spec: dustsim_analysis::tilt::TiltSpec,
    },
}

/// A removal: `[[remove]]`. At time `at` every body whose centre (a clump's centre of mass)
/// lies in the region is removed (`World::remove_bodies`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Removal {
    /// When, s.
    pub at: f64,
    /// Where.
    pub region: RemovalRegion,
}

/// Where a removal takes bodies from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RemovalRegion {
    /// A box or cylinder (the centre inside it).
    Region(Region),
    /// Above a height: the centre's height along `up` (the unit vector against gravity) is
    /// more than `height` (m).
    Above {
        /// Height, m, along `up` from the origin.
        height: f64,
        /// Unit vector up (against gravity).
        up: DVec3,
    },
}

impl RemovalRegion {
    /// Whether a body centred at `x` (m) is removed.
    pub fn holds(&self, x: DVec3) -> bool {
        match *self {
            RemovalRegion::Region(region) => region.contains(x, 0.0),
            RemovalRegion::Above { height, up } => x.dot(up) > height,
        }
    }
}

/// The drum tester of a scenario: which geometry is the drum, its description for the
/// metrics, and the metrics' thresholds.
#[derive(Debug, Clone, PartialEq)]
pub struct Tester {
    /// The `[geometry.NAME]` entry that is the drum.
    pub geometry: String,
    /// The drum as the analysis sees it (axis, bottom, vanes, speed, its walls by part).
    pub drum: DrumSpec,
    /// Whether the drum's description comes from a generated drum (`true`: written back as
    /// the geometry's name alone) or from the section's own keys.
    pub generated: bool,
    /// Thresholds of the metrics.
    pub metrics: MetricSettings,
}

/// Run settings: `[simulation]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Simulation {
    /// Simulated duration, s.
    pub duration: f64,
    /// Time step choice.
    pub time_step: TimeStepChoice,
    /// Gravity, m/s^2.
    pub gravity: DVec3,
    /// Contact model.
    pub contact: ContactModelChoice,
    /// Verlet skin, m (None: a quarter of the largest radius).
    pub skin: Option<f64>,
    /// Fastest impact speed expected, m/s.
    pub expected_impact_speed: f64,
    /// Seed of the random numbers (insertion positions, size distributions).
    pub seed: u64,
}

/// A particle shape: `[shapes.NAME]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Material index (of every sphere of the particle).
    pub material: usize,
    /// A sphere or a rigid clump of spheres.
    pub kind: ShapeKind,
}

/// What a particle is.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeKind {
    /// A sphere, radius uniform in `radius` (1 +- `radius_spread`).
    Sphere {
        /// Mean radius, m.
        radius: f64,
        /// Relative half-width of the uniform radius distribution (0: all equal).
        radius_spread: f64,
    },
    /// A rigid clump of spheres.
    Clump(Box<ClumpShape>),
}

/// A rigid clump shape: its template, where the template comes from, and how its mass follows
/// from the material.
#[derive(Debug, Clone, PartialEq)]
pub struct ClumpShape {
    /// The template (members in the principal frame, mass properties).
    pub template: ClumpTemplate,
    /// Where the template comes from (written back into the scenario as run).
    pub source: TemplateSource,
    /// Material density, or the density that gives a stated particle mass.
    pub density: DensityConvention,
}

/// Where a clump template comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum TemplateSource {
    /// A named template (`pellet-1s` ... `pellet-4s`).
    Named(String),
    /// A sphere-list file (absolute path): one `x y z r` line per sphere, m.
    File(std::path::PathBuf),
    /// N equal spheres fitted along the axis of a cylinder.
    Cylinder {
        /// Cylinder diameter, m.
        diameter: f64,
        /// Cylinder length, m.
        length: f64,
        /// Number of spheres.
        spheres: usize,
    },
}

impl Scenario {
    /// Every file the scenario reads (mesh files, sphere-list files), as the paths it holds, so
    /// that a run can point them at its own copies. A file used by several walls (a drum's
    /// shell and lifters come from one source) appears once per wall.
    pub fn input_files_mut(&mut self) -> Vec<&mut std::path::PathBuf> {
        let meshes = self
            .meshes
            .iter_mut()
            .filter_map(|(_, m)| match &mut m.source {
                MeshSource::File { path, .. } => Some(path),
                MeshSource::Drum { .. } | MeshSource::Vessel { .. } => None,
            });
        let templates = self
            .shapes
            .iter_mut()
            .filter_map(|(_, s)| match &mut s.kind {
                ShapeKind::Clump(clump) => match &mut clump.source {
                    TemplateSource::File(path) => Some(path),
                    _ => None,
                },
                ShapeKind::Sphere { .. } => None,
            });
        meshes.chain(templates).collect()
    }
}

impl Shape {
    /// Mean volume of one particle, m^3 (spheres: uniform radius distribution; clumps: the
    /// union of the member spheres).
    pub fn mean_volume(&self) -> f64 {
        match &self.kind {
            // E[r^3] for r uniform in [R(1 - s), R(1 + s)]: R^3 (1 + s^2).
            ShapeKind::Sphere {
                radius,
                radius_spread,
            } => 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) * (1.0 + radius_spread.powi(2)),
            ShapeKind::Clump(c) => c.template.volume(),
        }
    }

    /// Density of the particle for a material of `material_density` (kg/m^3), kg/m^3.
    pub fn density(&self, material_density: f64) -> f64 {
        match &self.kind {
            ShapeKind::Sphere { .. } => material_density,
            ShapeKind::Clump(c) => c
                .density
                .density(&c.template, material_density)
                .unwrap_or(material_density),
        }
    }

    /// Mean mass of one particle for a material of `material_density` (kg/m^3), kg.
    pub fn mean_mass(&self, material_density: f64) -> f64 {
        self.density(material_density) * self.mean_volume()
    }

    /// Smallest sphere radius (members of a clump included), m.
    pub fn min_radius(&self) -> f64 {
        match &self.kind {
            ShapeKind::Sphere {
                radius,
                radius_spread,
            } => radius * (1.0 - radius_spread),
            ShapeKind::Clump(c) => c
                .template
                .members()
                .iter()
                .map(|m| m.radius)
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Largest sphere radius (members of a clump included), m.
    pub fn max_radius(&self) -> f64 {
        match &self.kind {
            ShapeKind::Sphere {
                radius,
                radius_spread,
            } => radius * (1.0 + radius_spread),
            ShapeKind::Clump(c) => c
                .template
                .members()
                .iter()
                .map(|m| m.radius)
                .fold(0.0, f64::max),
        }
    }

    /// Radius of the smallest sphere about the particle's centre (of mass) that holds it, m.
    pub fn bounding_radius(&self) -> f64 {
        match &self.kind {
            ShapeKind::Sphere { .. } => self.max_radius(),
            ShapeKind::Clump(c) => c.template.bounding_radius(),
        }
    }
}

/// How many particles a fill creates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Amount {
    /// A number of particles.
    Count(u64),
    /// A total mass, kg.
    Mass(f64),
    /// A bulk volume (m^3) at a bulk density (kg/m^3).
    BulkVolume {
        /// Bulk volume, m^3.
        volume: f64,
        /// Loose bulk density, kg/m^3.
        bulk_density: f64,
    },
}

/// A region particles are placed in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Region {
    /// An axis-aligned box.
    Box {
        /// Lower corner, m.
        min: DVec3,
        /// Upper corner, m.
        max: DVec3,
    },
    /// A cylinder from `base` along unit `axis`.
    Cylinder {
        /// Centre of one end, m.
        base: DVec3,
        /// Unit axis.
        axis: DVec3,
        /// Radius, m.
        radius: f64,
        /// Length, m.
        length: f64,
    },
}

impl Region {
    /// Volume, m^3.
    pub fn volume(&self) -> f64 {
        match *self {
            Region::Box { min, max } => (max - min).element_product(),
            Region::Cylinder { radius, length, .. } => {
                std::f64::consts::PI * radius * radius * length
            }
        }
    }

    /// Points that outline the region (corners of the box; points around both ends of the
    /// cylinder), for checking that it lies inside the geometry.
    pub fn outline(&self) -> Vec<DVec3> {
        match *self {
            Region::Box { min, max } => (0..8)
                .map(|k| {
                    DVec3::new(
                        if k & 1 == 0 { min.x } else { max.x },
                        if k & 2 == 0 { min.y } else { max.y },
                        if k & 4 == 0 { min.z } else { max.z },
                    )
                })
                .collect(),
            Region::Cylinder {
                base,
                axis,
                radius,
                length,
            } => {
                let u = axis.any_orthonormal_vector();
                let v = axis.cross(u);
                let mut out = Vec::new();
                for end in [0.0, length] {
                    for k in 0..16 {
                        let a = k as f64 * std::f64::consts::TAU / 16.0;
                        out.push(base + end * axis + radius * (cos(a) * u + sin(a) * v));
                    }
                }
                out
            }
        }
    }

    /// Whether a sphere at `x` of `radius` (m) lies wholly inside the region.
    pub fn contains(&self, x: DVec3, radius: f64) -> bool {
        match *self {
            Region::Box { min, max } => {
                (x - min).cmpge(DVec3::splat(radius)).all()
                    && (max - x).cmpge(DVec3::splat(radius)).all()
            }
            Region::Cylinder {
                base,
                axis,
                radius: r,
                length,
            } => {
                let s = (x - base).dot(axis);
                let rho = (x - base - s * axis).length();
                s >= radius && s <= length - radius && rho <= r - radius
            }
        }
    }

    /// A uniformly random point inside, kept `margin` (m) from the boundary, from two uniform
    /// numbers in [0, 1) per axis supplied by `uniform`.
    pub fn sample(&self, margin: f64, mut uniform: impl FnMut() -> f64) -> DVec3 {
        match *self {
            Region::Box { min, max } => {
                let lo = min + DVec3::splat(margin);
                let hi = max - DVec3::splat(margin);
                lo + (hi - lo) * DVec3::new(uniform(), uniform(), uniform())
            }
            Region::Cylinder {
                base,
                axis,
                radius,
                length,
            } => {
                let u = axis.any_orthonormal_vector();
                let v = axis.cross(u);
                let r = (radius - margin).max(0.0) * uniform().sqrt();
                let a = std::f64::consts::TAU * uniform();
                let s = margin + (length - 2.0 * margin).max(0.0) * uniform();
                base + s * axis + r * (cos(a) * u + sin(a) * v)
            }
        }
    }
}

/// One `[[fill]]`: particles of one shape placed without overlap in a region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fill {
    /// Shape index.
    pub shape: usize,
    /// How many.
    pub amount: Amount,
    /// Where.
    pub region: Region,
    /// Initial velocity, m/s.
    pub velocity: DVec3,
    /// Seed of this fill's random numbers.
    pub seed: u64,
    /// How the particles are arranged in the region.
    pub arrangement: Arrangement,
    /// The named starting location in the drum the region was derived from, if any.
    pub placement: Option<SamplePlacement>,
}

impl Fill {
    /// The fill's label in the metrics and pictures: its placement's name, or `fill N`
    /// (counting from 1).
    pub fn label(&self, index: usize) -> String {
        match self.placement {
            Some(p) => p.name().to_string(),
            None => format!("fill {}", index + 1),
        }
    }
}

/// How a fill places its particles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arrangement {
    /// At random positions without overlap (a loose cloud, about a third of the region solid at
    /// most), to be poured.
    Random,
    /// On staggered layers 2.3 largest radii apart, each sphere in the hollow of four below,
    /// filled from the lowest layer (z) up (about half the region solid): a dense start that
    /// settles quickly.
    Lattice,
}

/// What is written and how often: `[output]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output {
    /// Interval of ParaView files, s (None: none).
    pub vtk_every: Option<f64>,
    /// Interval of CSV rows, s.
    pub csv_every: f64,
    /// Interval of checkpoints, s (None: only at the end and when interrupted).
    pub checkpoint_every: Option<f64>,
    /// Interval of the frames (`frames.bin`) the metrics and pictures are made from, s
    /// (None: none; default 0.05 s with a `[tester]`, none without).
    pub frames_every: Option<f64>,
}
