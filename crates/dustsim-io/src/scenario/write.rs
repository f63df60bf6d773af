//! The scenario as run: every value resolved to SI and every default filled in, as TOML.

use std::fmt::Write as _;

use dustsim_core::math::DVec3;
use dustsim_core::model::select::ContactLawChoice;
use dustsim_core::timestep::TimeStepChoice;
use dustsim_core::wall::{Motion, WallShape};

use super::model::{
    Amount, Arrangement, Calibration, MeshPart, MeshSource, Region, RemovalRegion, Scenario,
    ShapeKind, TemplateSource,
};
use dustsim_core::body::clump::DensityConvention;
use dustsim_testers::geometry::{DrumEnds, Vessel};

/// Appends a wall's `motion = ...` line (nothing for a fixed wall).
fn write_motion(o: &mut String, motion: &Motion) {
    match *motion {
        Motion::Fixed => {}
        Motion::Rotate {
            pivot,
            axis,
            angular_speed,
            start,
            ramp,
        } => {
            let _ = writeln!(
                o,
                "motion = {{ rotate = {{ axis = {}, pivot = {}, speed = {angular_speed:e}, start = {}, ramp = {ramp:e} }} }}",
                v(axis),
                v(pivot),
                time(start)
            );
        }
        Motion::Translate {
            velocity,
            start,
            stop,
        } => {
            let stop = if stop.is_finite() {
                format!(", stop = {stop:e}")
            } else {
                String::new()
            };
            let _ = writeln!(
                o,
                "motion = {{ translate = {{ velocity = {}, start = {}{stop} }} }}",
                v(velocity),
                time(start)
            );
        }
        Motion::Tilt {
            pivot,
            axis,
            angular_speed,
            start,
            final_angle,
        } => {
            let _ = writeln!(
                o,
                "motion = {{ tilt = {{ axis = {}, pivot = {}, rate = {angular_speed:e}, start = {}, final_angle = {final_angle:e} }} }}",
                v(axis),
                v(pivot),
                time(start)
            );
        }
    }
}

fn v(x: DVec3) -> String {
    format!("[{:e}, {:e}, {:e}]", x.x, x.y, x.z)
}

fn time(t: f64) -> String {
    format!("{t:e}")
}

impl Scenario {
    /// The scenario in TOML with SI values (it parses back to the same scenario).
    pub fn to_toml(&self) -> String {
        let mut o =
            String::from("# The scenario as run: SI units, defaults filled in.\n\n[simulation]\n");
        let s = &self.simulation;
        let _ = writeln!(o, "duration = {:e}", s.duration);
        match s.time_step {
            TimeStepChoice::Fixed(dt) => {
                let _ = writeln!(o, "time_step = {dt:e}");
            }
            TimeStepChoice::RayleighFraction(f) => {
                let _ = writeln!(o, "time_step = {{ rayleigh_fraction = {f} }}");
            }
        }
        let _ = writeln!(o, "gravity = {}", v(s.gravity));
        // Always named: a scenario read back (a checkpoint's) must not depend on the default.
        let rolling = s.contact.rolling.name();
        match s.contact.law {
            ContactLawChoice::HertzMindlin => {
                let _ = writeln!(
                    o,
                    "contact = {{ law = \"hertz-mindlin\", rolling = \"{rolling}\", clip_attractive = {} }}",
                    s.contact.clip_attractive
                );
            }
            ContactLawChoice::LinearSpringDashpot {
                normal_stiffness,
                tangential_stiffness_ratio,
            } => {
                let _ = writeln!(
                    o,
                    "contact = {{ law = \"linear\", rolling = \"{rolling}\", clip_attractive = {}, normal_stiffness = {normal_stiffness:e}, tangential_stiffness_ratio = {tangential_stiffness_ratio} }}",
                    s.contact.clip_attractive
                );
            }
        }
        if let Some(skin) = s.skin {
            let _ = writeln!(o, "skin = {skin:e}");
        }
        let _ = writeln!(
            o,
            "expected_impact_speed = {:e}\nseed = {}\n",
            s.expected_impact_speed, s.seed
        );
        for (name, m) in &self.materials {
            let _ = writeln!(
                o,
                "[materials.{name}]\ndensity = {:e}\npoisson_ratio = {}\nshear_modulus = {:e}\n",
                m.density, m.poisson_ratio, m.shear_modulus
            );
        }
        for &(a, b, p) in &self.interactions {
            let _ = writeln!(
                o,
                "[[interactions]]\npair = [\"{}\", \"{}\"]\nrestitution = {}\nfriction = {}\nrolling_friction = {}\n",
                self.materials[a].0,
                self.materials[b].0,
                p.restitution,
                p.friction,
                p.rolling_friction
            );
        }
        for (name, sh) in &self.shapes {
            let material = &self.materials[sh.material].0;
            match &sh.kind {
                ShapeKind::Sphere {
                    radius,
                    radius_spread,
                } => {
                    let _ = writeln!(
                        o,
                        "[shapes.{name}]\nkind = \"sphere\"\nradius = {radius:e}\nradius_spread = {radius_spread}\nmaterial = \"{material}\"\n",
                    );
                }
                ShapeKind::Clump(c) => {
                    let _ = writeln!(o, "[shapes.{name}]\nkind = \"clump\"");
                    let _ = match &c.source {
                        TemplateSource::Named(t) => writeln!(o, "template = \"{t}\""),
                        TemplateSource::File(path) => {
                            writeln!(o, "template_file = {:?}", path.display().to_string())
                        }
                        TemplateSource::Cylinder {
                            diameter,
                            length,
                            spheres,
                        } => writeln!(
                            o,
                            "cylinder = {{ diameter = {diameter:e}, length = {length:e}, spheres = {spheres} }}"
                        ),
                    };
                    if let DensityConvention::ParticleMass(m) = c.density {
                        let _ = writeln!(o, "particle_mass = {m:e}");
                    }
                    let _ = writeln!(o, "material = \"{material}\"\n");
                }
            }
        }
        for (name, wall) in &self.walls {
            let _ = writeln!(o, "[geometry.{name}]");
            match wall.shape {
                WallShape::Plane { point, normal } => {
                    let _ = writeln!(
                        o,
                        "kind = \"plane\"\npoint = {}\nnormal = {}",
                        v(point),
                        v(normal)
                    );
                }
                WallShape::Cylinder {
                    base,
                    axis,
                    radius,
                    length,
                    capped,
                } => {
                    let _ = writeln!(
                        o,
                        "kind = \"cylinder\"\nbase = {}\naxis = {}\nradius = {radius:e}\nlength = {length:e}\ncapped = {capped}",
                        v(base),
                        v(axis)
                    );
                }
            }
            let _ = writeln!(
                o,
                "material = \"{}\"",
                self.materials[wall.material.index()].0
            );
            write_motion(&mut o, &wall.motion);
            o.push('\n');
        }
        for (name, m) in self
            .meshes
            .iter()
            .filter(|(_, m)| !matches!(m.part, MeshPart::DrumLifters | MeshPart::DrumEnds))
        {
            let _ = writeln!(o, "[geometry.{name}]");
            match &m.source {
                MeshSource::File { path, placement } => {
                    let _ = writeln!(
                        o,
                        "kind = \"mesh\"\nfile = {:?}\nscale = {:e}\ntranslate = {}",
                        path.display().to_string(),
                        placement.scale,
                        v(placement.translation)
                    );
                }
                MeshSource::Vessel {
                    vessel,
                    base,
                    segments,
                } => {
                    let _ = writeln!(o, "kind = \"{}\"", vessel.kind());
                    match *vessel {
                        Vessel::Tube { diameter, height }
                        | Vessel::Container { diameter, height } => {
                            let _ = writeln!(o, "diameter = {diameter:e}\nheight = {height:e}");
                        }
                        Vessel::Hopper {
                            top_diameter,
                            outlet_diameter,
                            height,
                        } => {
                            let _ = writeln!(
                                o,
                                "top_diameter = {top_diameter:e}\noutlet_diameter = {outlet_diameter:e}\nheight = {height:e}"
                            );
                        }
                    }
                    let _ = writeln!(o, "base = {}\nsegments = {segments}", v(*base));
                }
                MeshSource::Drum { drum, base } => {
                    let _ = writeln!(
                        o,
                        "kind = \"drum\"\ndiameter = {:e}\nlength = {:e}\nlifters = {}\nlifter_height = {:e}\nlifter_thickness = {:e}\nlifter_length = {:e}\nsegments = {}\nbase = {}",
                        drum.inner_diameter,
                        drum.length,
                        drum.lifters,
                        drum.lifter_height,
                        drum.lifter_thickness,
                        drum.lifter_length,
                        drum.segments,
                        v(*base)
                    );
                    match drum.ends {
                        DrumEnds::Flat => {
                            let _ = writeln!(o, "ends = \"flat\"");
                        }
                        DrumEnds::Cone {
                            half_angle,
                            opening_diameter,
                        } => {
                            let _ = writeln!(
                                o,
                                "ends = {{ cone = {{ half_angle = {half_angle:e}, opening_diameter = {opening_diameter:e} }} }}"
                            );
                        }
                    }
                }
            }
            let _ = writeln!(o, "material = \"{}\"", self.materials[m.material].0);
            write_motion(&mut o, &m.motion);
            o.push('\n');
        }
        for f in &self.fills {
            let _ = writeln!(o, "[[fill]]\nshape = \"{}\"", self.shapes[f.shape].0);
            match f.amount {
                Amount::Count(n) => {
                    let _ = writeln!(o, "count = {n}");
                }
                Amount::Mass(m) => {
                    let _ = writeln!(o, "mass = {m:e}");
                }
                Amount::BulkVolume {
                    volume,
                    bulk_density,
                } => {
                    let _ = writeln!(
                        o,
                        "bulk_volume = {volume:e}\nbulk_density = {bulk_density:e}"
                    );
                }
            }
            match f.region {
                // The region follows from the placement again when the file is read.
                _ if f.placement.is_some() => {
                    let _ = writeln!(o, "placement = \"{}\"", f.placement.unwrap().name());
                }
                Region::Box { min, max } => {
                    let _ = writeln!(
                        o,
                        "region = {{ box = {{ min = {}, max = {} }} }}",
                        v(min),
                        v(max)
                    );
                }
                Region::Cylinder {
                    base,
                    axis,
                    radius,
                    length,
                } => {
                    let _ = writeln!(
                        o,
                        "region = {{ cylinder = {{ base = {}, axis = {}, radius = {radius:e}, length = {length:e} }} }}",
                        v(base),
                        v(axis)
                    );
                }
            }
            let arrangement = match f.arrangement {
                Arrangement::Random => "random",
                Arrangement::Lattice => "lattice",
            };
            let _ = writeln!(
                o,
                "velocity = {}\nseed = {}\narrangement = \"{arrangement}\"\n",
                v(f.velocity),
                f.seed
            );
        }
        for r in &self.removals {
            let _ = writeln!(o, "[[remove]]\nat = {:e}", r.at);
            match r.region {
                RemovalRegion::Above { height, .. } => {
                    let _ = writeln!(o, "above = {height:e}\n");
                }
                RemovalRegion::Region(Region::Box { min, max }) => {
                    let _ = writeln!(
                        o,
                        "region = {{ box = {{ min = {}, max = {} }} }}\n",
                        v(min),
                        v(max)
                    );
                }
                RemovalRegion::Region(Region::Cylinder {
                    base,
                    axis,
                    radius,
                    length,
                }) => {
                    let _ = writeln!(
                        o,
                        "region = {{ cylinder = {{ base = {}, axis = {}, radius = {radius:e}, length = {length:e} }} }}\n",
                        v(base),
                        v(axis)
                    );
                }
            }
        }
        let out = &self.output;
        let opt = |x: Option<f64>| x.map_or("false".to_string(), |t| format!("{t:e}"));
        let _ = writeln!(
            o,
            "[output]\nvtk_every = {}\ncsv_every = {:e}\ncheckpoint_every = {}\nframes_every = {}",
            opt(out.vtk_every),
            out.csv_every,
            opt(out.checkpoint_every),
            opt(out.frames_every)
        );
        if let Some(Calibration::Slump { tube, floor, spec }) = &self.calibration {
            let _ = writeln!(
                o,
                "\n[calibration]\ntest = \"slump\"\ntube = \"{tube}\"\nfloor = \"{floor}\"\nprofile_bin = {:e}\nsectors = {}\nflank = [{:e}, {:e}]",
                spec.profile_bin, spec.sectors, spec.flank[0], spec.flank[1]
            );
        }
        if let Some(Calibration::TiltingPlate { plate, spec }) = &self.calibration {
            let _ = writeln!(
                o,
                "\n[calibration]\ntest = \"tilting-plate\"\nplate = \"{plate}\"\ndistance = {:e}",
                spec.distance
            );
        }
        if let Some(Calibration::Drop { plate, spec }) = &self.calibration {
            let _ = writeln!(
                o,
                "\n[calibration]\ntest = \"drop\"\nplate = \"{plate}\"\nselection = {:e}",
                spec.selection
            );
        }
        if let Some(Calibration::BulkDensity { container, spec }) = &self.calibration {
            let _ = writeln!(
                o,
                "\n[calibration]\ntest = \"bulk-density\"\ncontainer = \"{container}\"\nslice = {:e}",
                spec.slice
            );
        }
        if let Some(t) = &self.tester {
            let _ = writeln!(o, "\n[tester]\ndrum = \"{}\"", t.geometry);
            if !t.generated {
                let spec = &t.drum;
                let list = |v: &[f64]| {
                    v.iter()
                        .map(|x| format!("{x:e}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                let names = |v: &[String]| {
                    v.iter()
                        .map(|x| format!("{x:?}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                let _ = writeln!(
                    o,
                    "origin = {}\naxis = {}\nradius = {:e}\nlength = {:e}\nvane_angles = [{}]\nvane_height = {:e}\nvane_thickness = {:e}\nvane_walls = [{}]\nend_walls = [{}]",
                    v(DVec3::from_array(spec.origin)),
                    v(DVec3::from_array(spec.axis)),
                    spec.radius,
                    spec.length,
                    list(&spec.vane_angles),
                    spec.vane_height,
                    spec.vane_thickness,
                    names(&spec.vane_walls),
                    names(&spec.end_walls),
                );
            }
            let m = &t.metrics;
            let size = m
                .holdup_particle_size
                .map_or(String::new(), |s| format!(", holdup_particle_size = {s:e}"));
            let _ = writeln!(
                o,
                "metrics = {{ holdup_speed_tolerance = {:e}, discharge_start = {:e}, discharge_empty = {:e}, axial_bin = {:e}, coverage_share = {:e}, flight_gap = {:e}{size} }}",
                m.holdup_speed_tolerance,
                m.discharge_start,
                m.discharge_empty,
                m.axial_bin,
                m.coverage_share,
                m.flight_gap
            );
        }
        o
    }
}
