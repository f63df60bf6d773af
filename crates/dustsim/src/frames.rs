//! The frames of a run (`frames.bin`): which bodies a world holds, in a fixed order, and their
//! states at a step, for the drum metrics and the pictures.

use dustsim_analysis::frames::{BodyShape, FramesHeader};
use dustsim_core::body::{NO_CLUMP, ParticleId};
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::model::law::ForceLaw;
use dustsim_core::pipeline::World;
use dustsim_io::scenario::model::{Calibration, Scenario};
use dustsim_io::scenario::parse::particle_count;

/// The bodies of a world in creation order (the order of the fills), each by the id of its
/// first sphere (a free sphere's own id, a clump's first member's: ids survive reordering and
/// removals), and the map from particle ids to their current index, rebuilt per frame. A body
/// removed from the world (`[[remove]]`) stays in the list; its frames record NaN.
pub struct Bodies {
    bodies: Vec<ParticleId>,
    index_of_id: Vec<u32>,
}

/// A body of the world now: a free sphere or a clump (by their current index).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Body {
    Sphere(usize),
    Clump(usize),
}

impl Bodies {
    /// The bodies of `world`, each at the place of its first sphere's id.
    pub fn of<L: ForceLaw>(world: &World<L>) -> Self {
        let p = world.particles();
        let clumps = world.clumps();
        let mut first: Vec<ParticleId> = (0..p.len())
            .filter(|&k| p.clumps()[k] == NO_CLUMP)
            .map(|k| p.ids()[k])
            .collect();
        first.extend((0..clumps.len()).filter_map(|c| {
            clumps
                .members_of(c)
                .iter()
                .map(|&k| p.ids()[k as usize])
                .min()
        }));
        first.sort_unstable();
        Self::with_ids(first)
    }

    /// The bodies whose first sphere has these ids (a frames file's [`FramesHeader::body_ids`]).
    pub fn with_ids(ids: Vec<ParticleId>) -> Self {
        Self {
            bodies: ids,
            index_of_id: Vec::new(),
        }
    }

    /// Body `b` in the world now (None once removed; call after `refresh`).
    fn now<L: ForceLaw>(&self, world: &World<L>, b: usize) -> Option<Body> {
        let k = *self.index_of_id.get(self.bodies[b].0 as usize)?;
        if k == u32::MAX {
            return None;
        }
        let k = k as usize;
        Some(match world.particles().clumps()[k] {
            NO_CLUMP => Body::Sphere(k),
            c => Body::Clump(c as usize),
        })
    }

    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// The header describing these bodies: shapes, masses, sizes, fills.
    pub fn header<L: ForceLaw>(
        &mut self,
        world: &World<L>,
        scenario: &Scenario,
        impact_kinds: Vec<String>,
        walls: Vec<String>,
    ) -> FramesHeader {
        self.refresh(world);
        let p = world.particles();
        let clumps = world.clumps();
        // The fill of each body: fills place their particles in order, one body per particle.
        let mut group = Vec::with_capacity(self.len());
        let mut shape = Vec::with_capacity(self.len());
        for (k, fill) in scenario.fills.iter().enumerate() {
            let s = &scenario.shapes[fill.shape].1;
            let n = particle_count(fill, s, &scenario.materials[s.material].1);
            group.extend(std::iter::repeat_n(k as u32, n as usize));
            shape.extend(std::iter::repeat_n(fill.shape as u32, n as usize));
        }
        let groups: Vec<String> = if group.len() == self.len() {
            scenario
                .fills
                .iter()
                .enumerate()
                .map(|(k, f)| f.label(k))
                .collect()
        } else {
            // Bodies not made by the fills (a world built otherwise): one group, one shape
            // per kind of body.
            group = vec![0; self.len()];
            shape = (0..self.len())
                .map(|b| matches!(self.now(world, b), Some(Body::Clump(_))) as u32)
                .collect();
            vec!["all".into()]
        };
        let mut shapes: Vec<Option<BodyShape>> = if groups.len() == 1 && groups[0] == "all" {
            vec![None, None]
        } else {
            vec![None; scenario.shapes.len()]
        };
        let mut mass = Vec::with_capacity(self.len());
        let mut size = Vec::with_capacity(self.len());
        for b in 0..self.len() {
            let slot = &mut shapes[shape[b] as usize];
            // The header is written when a run starts, before any removal (a resumed run
            // goes on with its file's header); a body already gone has no mass or size.
            match self.now(world, b) {
                None => {
                    mass.push(0.0);
                    size.push(0.0);
                }
                Some(Body::Sphere(k)) => {
                    mass.push(p.masses()[k]);
                    size.push(2.0 * p.radii()[k]);
                    slot.get_or_insert_with(|| BodyShape {
                        name: shape_name(scenario, shape[b] as usize, "sphere"),
                        members: vec![[0.0, 0.0, 0.0, p.radii()[k]]],
                        sphere: true,
                    });
                }
                Some(Body::Clump(c)) => {
                    let m = clumps.masses()[c];
                    mass.push(m);
                    size.push((6.0 * m / (clumps.densities()[c] * std::f64::consts::PI)).cbrt());
                    slot.get_or_insert_with(|| {
                        let mut members: Vec<(ParticleId, [f64; 4])> = clumps
                            .members_of(c)
                            .iter()
                            .map(|&k| {
                                let (o, r) = (p.clump_offsets()[k as usize], p.radii()[k as usize]);
                                (p.ids()[k as usize], [o.x, o.y, o.z, r])
                            })
                            .collect();
                        members.sort_by_key(|(id, _)| *id);
                        BodyShape {
                            name: shape_name(scenario, shape[b] as usize, "clump"),
                            members: members.into_iter().map(|(_, m)| m).collect(),
                            sphere: false,
                        }
                    });
                }
            }
        }
        FramesHeader {
            shapes: shapes
                .into_iter()
                .enumerate()
                .map(|(k, s)| {
                    s.unwrap_or_else(|| BodyShape {
                        name: shape_name(scenario, k, "unused"),
                        members: Vec::new(),
                        sphere: true,
                    })
                })
                .collect(),
            shape,
            mass,
            size,
            group,
            groups,
            body_ids: self.bodies.iter().map(|id| id.0).collect(),
            angular_velocity: true,
            impact_kinds,
            drum: scenario.tester.as_ref().map(|t| t.drum.clone()),
            slump: scenario.calibration.as_ref().and_then(|c| match c {
                Calibration::Slump { spec, .. } => Some(spec.clone()),
                _ => None,
            }),
            bulk: scenario.calibration.as_ref().and_then(|c| match c {
                Calibration::BulkDensity { spec, .. } => Some(spec.clone()),
                _ => None,
            }),
            drop: scenario.calibration.as_ref().and_then(|c| match c {
                Calibration::Drop { spec, .. } => Some(spec.clone()),
                _ => None,
            }),
            tilt: scenario.calibration.as_ref().and_then(|c| match c {
                Calibration::TiltingPlate { spec, .. } => Some(spec.clone()),
                _ => None,
            }),
            gravity: scenario.simulation.gravity.to_array(),
            walls,
            metrics: scenario
                .tester
                .as_ref()
                .map(|t| t.metrics)
                .unwrap_or_default(),
        }
    }

    fn refresh<L: ForceLaw>(&mut self, world: &World<L>) {
        let p = world.particles();
        self.index_of_id.clear();
        self.index_of_id.resize(p.next_id().0 as usize, u32::MAX);
        for (k, &id) in p.ids().iter().enumerate() {
            self.index_of_id[id.0 as usize] = k as u32;
        }
    }

    /// Each body's centre of mass, velocity, orientation and angular velocity now.
    pub fn states<'a, L: ForceLaw>(
        &'a mut self,
        world: &'a World<L>,
    ) -> impl Iterator<Item = (DVec3, DVec3, DQuat, DVec3)> + 'a {
        self.refresh(world);
        let p = world.particles();
        let clumps = world.clumps();
        (0..self.len()).map(move |b| match self.now(world, b) {
            Some(Body::Sphere(k)) => (
                p.positions()[k],
                p.velocities()[k],
                DQuat::IDENTITY,
                p.angular_velocities()[k],
            ),
            Some(Body::Clump(c)) => (
                clumps.positions()[c],
                clumps.velocities()[c],
                clumps.orientations()[c],
                clumps.angular_velocities()[c],
            ),
            None => (
                DVec3::NAN,
                DVec3::NAN,
                DQuat::from_xyzw(f64::NAN, f64::NAN, f64::NAN, f64::NAN),
                DVec3::NAN,
            ),
        })
    }
}

fn shape_name(scenario: &Scenario, k: usize, fallback: &str) -> String {
    scenario
        .shapes
        .get(k)
        .map_or_else(|| fallback.to_string(), |(n, _)| n.clone())
}

/// The drum's rotation angle (rad, positive in its direction of rotation) from the pose of its
/// shell: the pose's rotation about the axis, unwrapped to the turn nearest the nominal angle
/// at time `t` (so that a resumed run continues the count of turns).
pub fn drum_angle(spec: &dustsim_analysis::tester::DrumSpec, rotation: DQuat, t: f64) -> f64 {
    let axis = spec.axis();
    let q = rotation.normalize();
    let about = 2.0 * DVec3::new(q.x, q.y, q.z).dot(axis).atan2(q.w);
    let measured = spec.sense * about;
    let nominal = spec.nominal_angle(t);
    let tau = std::f64::consts::TAU;
    measured + tau * ((nominal - measured) / tau).round()
}
