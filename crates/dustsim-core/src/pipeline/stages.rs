//! The stages of [`World::step`], as methods of the world: each takes the parts of the world it
//! needs and hands them to the stage's function in [`super::step`] (or in `integrate`), so that
//! the data flow shows in one place. Their order and their names are ARCHITECTURE.md's.

use crate::error::DemError;
use crate::integrate;
use crate::model::law::ForceLaw;
use crate::pipeline::World;
use crate::pipeline::step::{self, BodyView, LawTable, WallContext};

impl<L: ForceLaw> World<L> {
    /// First half-kick and drift of the bodies: each clump moved and its members placed on it,
    /// each free sphere moved (one pass); the clock moves on one step. Returns whether the
    /// neighbour list must be rebuilt (two bodies may have closed a gap of a skin since the
    /// last build, or the particle count changed); an error when some state is no longer
    /// finite.
    pub(crate) fn kick_drift(&mut self) -> Result<bool, DemError> {
        self.drift(false)
    }

    /// The second half-kick of the step before ([`Self::kick`]) and this step's
    /// [`Self::kick_drift`], in one pass (bitwise the two one after the other).
    pub(crate) fn kick_kick_drift(&mut self) -> Result<bool, DemError> {
        self.drift(true)
    }

    /// [`Self::kick_drift`], after the second half-kick of the step before when `kick_first`.
    fn drift(&mut self, kick_first: bool) -> Result<bool, DemError> {
        let dt = self.time_step;
        let centres = self.neighbours.reference_positions();
        let tested = centres.len() == self.particles.len();
        let reference = tested.then_some(integrate::Reference {
            centres,
            extra: self.neighbours.extra_skins(),
            fast_sq: self.neighbours.fast_threshold_sq(),
        });
        let (p, clumps) = (&mut self.particles, &mut self.clumps);
        let pass = integrate::Pass {
            pieces: &self.body_pieces,
            isa: self.instruction_set,
            reports: &mut self.piece_reports,
        };
        let drifted = if kick_first {
            integrate::kick_kick_drift(p, clumps, pass, reference, self.settings.gravity, dt)
        } else {
            integrate::kick_drift(p, clumps, pass, reference, dt)
        };
        self.time += dt;
        self.step_count += 1;
        if drifted.finite {
            let holds = tested
                && (self.neighbours.holds_after(drifted.moves)
                    || self.neighbours.holds_for_fast_pairs(
                        drifted.moves,
                        (
                            &self.particles.position,
                            &self.particles.radius,
                            &self.particles.clump,
                        ),
                        (&self.contacts.pairs, self.contacts.i_starts()),
                    ));
            Ok(!holds)
        } else {
            Err(self.non_finite_error())
        }
    }

    /// Every wall's and mesh's pose and surface velocity at the current time.
    pub(crate) fn move_walls(&mut self) {
        step::move_walls(&mut self.walls, &mut self.meshes, self.time);
    }

    /// The Verlet list, rebuilt when `rebuild` (two bodies may have closed a gap of a skin
    /// since the last build, as the drift found, or a rebuild is forced), with the contact
    /// history carried over; then the mesh proximity check.
    pub(crate) fn refresh_neighbours(&mut self, rebuild: bool) {
        let mesh_moved = self.mesh_moved_since_check();
        let rebuilt = step::refresh_neighbours(
            &mut self.neighbours,
            &mut self.contacts,
            &self.particles,
            self.time_step,
            rebuild,
        );
        self.refresh_mesh_proximity(rebuilt, mesh_moved);
    }

    /// The most any point of any mesh may have moved since the last proximity check, m
    /// (infinite before the first; zero without meshes).
    fn mesh_moved_since_check(&self) -> f64 {
        if self.mesh_checked_at.len() != self.meshes.len() {
            f64::INFINITY
        } else {
            self.meshes
                .iter()
                .zip(&self.mesh_checked_at)
                .map(|(m, then)| m.displacement_bound(then))
                .fold(0.0, f64::max)
        }
    }

    /// Relists the triangles each particle may touch, after a neighbour rebuild (`rebuilt`) or
    /// once some mesh point may have moved half a skin since the last check (`moved_by`, m).
    /// From the last rebuild a particle moves at most the skin plus its extra skin before the
    /// next (under each of the list's tests its reduced displacement stays within the skin), so
    /// from a check at distance d from its centre at the rebuild at most the skin, its extra
    /// skin and d; the meshes move at most half a skin between checks. The check looks that
    /// far beyond each sphere (one and a half skins, its extra skin and d), so a sphere touches
    /// only triangles in its list.
    fn refresh_mesh_proximity(&mut self, rebuilt: bool, moved_by: f64) {
        if self.meshes.is_empty() {
            return;
        }
        let skin = self.neighbours.skin;
        if !(rebuilt || moved_by > 0.5 * skin) {
            self.mesh_list.set_mesh_moved(moved_by);
            return;
        }
        let (centres, extra) = (
            self.neighbours.reference_positions(),
            self.neighbours.extra_skins(),
        );
        let positions = &self.particles.position;
        // (A particle the list was not built for, which a rebuild always comes before, would
        // look everywhere.)
        let reach = |p: usize| match (centres.get(p), extra.get(p)) {
            (Some(&centre), Some(&e)) => 1.5 * skin + e + positions[p].distance(centre),
            _ => f64::INFINITY,
        };
        step::mesh_proximity(
            &self.meshes,
            &self.particles,
            reach,
            &mut self.mesh_list,
            &mut self.mesh_slots,
        );
        self.mesh_checked_at = self.meshes.iter().map(|m| m.pose).collect();
    }

    /// Every touching pair: geometry, force and torque; i's share summed into its force and
    /// torque, j's stored with the pair; first touches tallied per chunk.
    pub(crate) fn pair_contacts(&mut self) {
        let laws = LawTable::new(
            &self.law,
            &self.pair_params,
            self.time_step,
            self.instruction_set,
        );
        let (bodies, force, torque) = BodyView::with_sums(&mut self.particles);
        step::pair_contacts(
            &laws,
            bodies,
            &mut self.contacts,
            force,
            torque,
            &mut self.chunk_pair_impacts,
        );
    }

    /// Per particle, in one pass: the j shares of its pairs, its weight, its contacts with the
    /// analytic walls and with the meshes (the loads on the walls summed per chunk, then over
    /// chunks in order; what the mesh limits dropped, likewise). Then the impacts of this
    /// evaluation (the pairs' and the walls'), chunk by chunk in order, into the world's
    /// statistics when `count_impacts` (not for the evaluation that prepares a world).
    pub(crate) fn surface_contacts(&mut self, count_impacts: bool) {
        let laws = LawTable::new(
            &self.law,
            &self.pair_params,
            self.time_step,
            self.instruction_set,
        );
        let (bodies, force, torque) = BodyView::with_sums(&mut self.particles);
        let walls = WallContext::<L> {
            walls: &self.walls,
            slots: &self.wall_slots,
            history: &mut self.wall_history,
            touching: &mut self.wall_touching,
            meshes: &self.meshes,
            mesh_slots: &mut self.mesh_slots,
            mesh_list: &self.mesh_list,
            chunk_loads: &mut self.chunk_loads,
            chunk_dropped: &mut self.chunk_dropped,
            chunk_impacts: &mut self.chunk_wall_impacts,
        };
        step::surface_contacts(
            &laws,
            bodies,
            &self.contacts,
            self.settings.gravity,
            walls,
            force,
            torque,
        );
        step::sum_wall_loads(&self.chunk_loads, &mut self.wall_loads);
        step::sum_dropped(&self.chunk_dropped, &mut self.dropped_contacts);
        step::sum_impacts(
            &mut self.chunk_pair_impacts,
            &mut self.chunk_wall_impacts,
            self.walls.len() + self.meshes.len(),
            count_impacts.then_some(&mut self.impacts),
        );
    }

    /// Each clump's force and torque from its members' (about its centre of mass, in member
    /// order), and its weight: for the evaluation that prepares a world (in a step, [`Self::kick`]
    /// does it).
    fn reduce_to_bodies(&mut self) {
        if !self.clumps.is_empty() {
            self.clumps
                .gather_forces(&self.particles, self.settings.gravity);
        }
    }

    /// Second half-kick of the bodies: each clump takes its members' forces and its weight, is
    /// kicked, and its members take its velocities; each free sphere is kicked (one pass). An
    /// error when some velocity is no longer finite.
    pub(crate) fn kick(&mut self) -> Result<(), DemError> {
        let pass = integrate::Pass {
            pieces: &self.body_pieces,
            isa: self.instruction_set,
            reports: &mut self.piece_reports,
        };
        let finite = integrate::kick(
            &mut self.particles,
            &mut self.clumps,
            pass,
            self.settings.gravity,
            self.time_step,
        );
        if finite {
            Ok(())
        } else {
            Err(self.non_finite_error())
        }
    }

    /// The forces of the current state (the force stages of a step), for the start of a run:
    /// the contacts it finds are marked touching but are not impacts.
    pub(crate) fn evaluate_forces(&mut self) {
        self.pair_contacts();
        self.surface_contacts(false);
        self.reduce_to_bodies();
    }
}
