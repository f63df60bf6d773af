//! What a world reports about its state: the kinetic and potential energies, the contact counts
//! and statistics, the time step against the Rayleigh and Hertz contact times, and the likely
//! cause when a particle's state goes non-finite.

use crate::body::NO_CLUMP;
use crate::contact::impacts::ImpactStatistics;
use crate::error::DemError;
use crate::material::MaterialId;
use crate::model::law::ForceLaw;
use crate::pipeline::World;
use crate::pipeline::step;
use crate::pipeline::world::invalid;
use crate::timestep::{self, TimeStepReport};
use crate::wall::DroppedContacts;

impl<L: ForceLaw> World<L> {
    /// Number of touching particle pairs in the last force evaluation.
    pub fn pair_contact_count(&self) -> usize {
        self.contacts.touching_count()
    }

    /// Number of sphere-wall contacts in the last force evaluation.
    pub fn wall_contact_count(&self) -> usize {
        self.wall_loads.iter().map(|l| l.contacts as usize).sum()
    }

    /// Mesh contacts (and candidate triangles) the fixed limits of the sphere-mesh search
    /// dropped, summed over every force evaluation since the start of the run (carried through
    /// a snapshot), by limit; see [`DroppedContacts`]. Zero unless a sphere touches more than
    /// the limits allow.
    pub fn dropped_contacts(&self) -> DroppedContacts {
        self.dropped_contacts
    }

    /// Impacts since the start of the run (carried through a snapshot): per contact kind
    /// (particle-particle, then each analytic wall, then each mesh), the contacts that began
    /// (first touch) and the distributions of their normal impact speeds and energies; see
    /// [`crate::contact::impacts`]. Sized to the world's kinds once it is prepared.
    pub fn impacts(&self) -> &ImpactStatistics {
        &self.impacts
    }

    /// Candidate pairs in the Verlet list.
    pub fn candidate_pairs(&self) -> &[[u32; 2]] {
        &self.contacts.pairs
    }

    /// The (particle, triangle) entries of the mesh triangle lists: the triangles the contact
    /// stage tests each step.
    pub fn listed_triangles(&self) -> usize {
        self.mesh_list.len()
    }

    /// Number of neighbour list rebuilds so far.
    pub fn neighbour_rebuilds(&self) -> u64 {
        self.neighbours.rebuilds
    }

    /// Number of mesh proximity checks (builds of the triangle lists) so far.
    pub fn mesh_proximity_checks(&self) -> u64 {
        self.mesh_list.builds()
    }

    /// Total kinetic energy (translational plus rotational, free spheres and clumps), J.
    pub fn kinetic_energy(&self) -> f64 {
        self.translational_kinetic_energy() + self.rotational_kinetic_energy()
    }

    /// Translational kinetic energy of the free spheres and the clumps, J.
    pub fn translational_kinetic_energy(&self) -> f64 {
        self.particles.translational_kinetic_energy() + self.clumps.translational_kinetic_energy()
    }

    /// Rotational kinetic energy of the free spheres and the clumps, J.
    pub fn rotational_kinetic_energy(&self) -> f64 {
        self.particles.rotational_kinetic_energy() + self.clumps.rotational_kinetic_energy()
    }

    /// Gravitational potential energy of the free spheres and the clumps in the current
    /// gravity, J (zero at the origin).
    pub fn potential_energy(&self) -> f64 {
        let g = self.settings.gravity;
        self.particles.potential_energy(g) + self.clumps.potential_energy(g)
    }

    /// Number of rigid bodies: free spheres plus clumps.
    pub fn body_count(&self) -> usize {
        self.particles
            .clump
            .iter()
            .filter(|&&c| c == NO_CLUMP)
            .count()
            + self.clumps.len()
    }

    /// Smallest Rayleigh time over the particles, s.
    pub fn rayleigh_time(&self) -> Result<f64, DemError> {
        let p = &self.particles;
        let t = (0..p.len())
            .map(|k| {
                let m = self.materials.material(p.material[k]);
                let density = match p.clump[k] {
                    NO_CLUMP => m.density,
                    c => self.clumps.density[c as usize],
                };
                timestep::rayleigh_time(p.radius[k], density, m.shear_modulus, m.poisson_ratio)
            })
            .fold(f64::INFINITY, f64::min);
        if t.is_finite() {
            Ok(t)
        } else {
            Err(invalid(
                "time_step.rayleigh_fraction",
                f64::NAN,
                "a world with particles",
            ))
        }
    }

    /// The time step in use and the Rayleigh and Hertz contact times that judge it. The
    /// contact time is that of the lightest particle against the stiffest partner material at
    /// the expected impact speed.
    pub fn time_step_report(&self) -> Result<TimeStepReport, DemError> {
        let rayleigh = self.rayleigh_time()?;
        let dt = self.resolve_time_step()?;
        let p = &self.particles;
        let lightest = (0..p.len())
            .min_by(|&a, &b| p.mass[a].total_cmp(&p.mass[b]))
            .expect("rayleigh_time checked that particles exist");
        let stiffest = (0..self.materials.len() as u32)
            .map(|m| {
                self.materials
                    .pair(p.material[lightest], MaterialId(m))
                    .effective_youngs_modulus
            })
            .fold(0.0, f64::max);
        let speed = self.settings.expected_impact_speed;
        let contact = timestep::hertz_contact_time(
            0.5 * p.mass[lightest],
            0.5 * p.radius[lightest],
            stiffest,
            speed,
        );
        Ok(TimeStepReport::new(dt, rayleigh, contact, speed))
    }

    /// The error for the first particle whose state is not finite.
    pub(crate) fn non_finite_error(&self) -> DemError {
        let (index, quantity) = step::first_non_finite(&self.particles).unwrap_or((0, "state"));
        step::non_finite_error(
            self.particles.id[index].0,
            quantity,
            self.time,
            self.step_count,
            self.diagnose(index),
        )
    }

    /// The likely cause of particle `index` going non-finite.
    fn diagnose(&self, index: usize) -> String {
        let report = self.time_step_report();
        if let Ok(report) = report
            && !report.warnings.is_empty()
        {
            return format!("time step too large: {}", report.warnings.join("; "));
        }
        let radius = self.particles.radius[index];
        let p = &self.particles;
        let deepest = self
            .contacts
            .pairs_of(index)
            .map(|c| {
                let [i, j] = self.contacts.pairs[c].map(|k| k as usize);
                p.radius[i] + p.radius[j] - p.position[i].distance(p.position[j])
            })
            .filter(|d| d.is_finite())
            .fold(0.0, f64::max);
        if deepest > 0.05 * radius {
            return format!(
                "overlap too deep: {:.1} % of the radius; particles created overlapping, or contacts too soft for the load",
                100.0 * deepest / radius
            );
        }
        "unknown: check the initial positions, velocities and material parameters".into()
    }
}
