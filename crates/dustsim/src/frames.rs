//! The frames of a run (`frames.bin`): which bodies a world holds, in a fixed order, and their
//! states at a step, for the drum metrics and the pictures.

use dustsim_analysis::frames::{BodyShape, FramesHeader};
use dustsim_core::body::{NO_CLUMP, ParticleId};
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::model::law::ForceLaw;
use dustsim_core::pipeline::World;
use dustsim_io::scenario::model::Scenario;
use dustsim_io::scenario::parse::particle_count;

/// A body of the world: a free sphere (by id, which survives reordering) or a clump (by index,
/// which never changes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Body {
    Sphere(ParticleId),
    Clump(usize),
}

/// The bodies of a world in creation order (the order of the fills), and the map from
/// particle ids to their current index, rebuilt per frame.
pub struct Bodies {
    bodies: Vec<Body>,
    index_of_id: Vec<u32>,
}

impl Bodies {
    /// The bodies of `world`, each at the place of its first sphere's id.
    pub fn of<L: ForceLaw>(world: &World<L>) -> Self {
        let p = &world.particles;
        let clumps = world.clumps();
        let mut first: Vec<(ParticleId, Body)> = (0..p.len())
            .filter(|&k| p.clump[k] == NO_CLUMP)
            .map(|k| (p.id[k], Body::Sphere(p.id[k])))
            .collect();
        first.extend((0..clumps.len()).map(|c| {
            let id = clumps
                .members_of(c)
                .iter()
                .map(|&k| p.id[k as usize])
                .min()
                .unwrap_or(ParticleId::MAX);
            (id, Body::Clump(c))
        }));
        first.sort_by_key(|(id, _)| *id);
        Self {
            bodies: first.into_iter().map(|(_, b)| b).collect(),
            index_of_id: Vec::new(),
        }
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
        let p = &world.particles;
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
            shape = self
                .bodies
                .iter()
                .map(|b| matches!(b, Body::Clump(_)) as u32)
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
        for (b, body) in self.bodies.iter().enumerate() {
            let slot = &mut shapes[shape[b] as usize];
            match *body {
                Body::Sphere(id) => {
                    let k = self.index_of_id[id as usize] as usize;
                    mass.push(p.mass[k]);
                    size.push(2.0 * p.radius[k]);
                    slot.get_or_insert_with(|| BodyShape {
                        name: shape_name(scenario, shape[b] as usize, "sphere"),
                        members: vec![[0.0, 0.0, 0.0, p.radius[k]]],
                        sphere: true,
                    });
                }
                Body::Clump(c) => {
                    let m = clumps.mass[c];
                    mass.push(m);
                    size.push((6.0 * m / (clumps.density[c] * std::f64::consts::PI)).cbrt());
                    slot.get_or_insert_with(|| {
                        let mut members: Vec<(ParticleId, [f64; 4])> = clumps
                            .members_of(c)
                            .iter()
                            .map(|&k| {
                                let (o, r) = (p.clump_offset[k as usize], p.radius[k as usize]);
                                (p.id[k as usize], [o.x, o.y, o.z, r])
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
            impact_kinds,
            drum: scenario.tester.as_ref().map(|t| t.drum.clone()),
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
        let p = &world.particles;
        self.index_of_id.clear();
        self.index_of_id.resize(p.next_id as usize, u32::MAX);
        for (k, &id) in p.id.iter().enumerate() {
            self.index_of_id[id as usize] = k as u32;
        }
    }

    /// Each body's centre of mass, velocity and orientation now.
    pub fn states<'a, L: ForceLaw>(
        &'a mut self,
        world: &'a World<L>,
    ) -> impl Iterator<Item = (DVec3, DVec3, DQuat)> + 'a {
        self.refresh(world);
        let p = &world.particles;
        let clumps = world.clumps();
        let index_of_id = &self.index_of_id;
        self.bodies.iter().map(move |body| match *body {
            Body::Sphere(id) => {
                let k = index_of_id[id as usize] as usize;
                (p.position[k], p.velocity[k], DQuat::IDENTITY)
            }
            Body::Clump(c) => (
                clumps.position[c],
                clumps.velocity[c],
                clumps.orientation[c],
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
