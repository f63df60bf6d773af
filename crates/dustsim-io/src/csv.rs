//! The CSV time series of a run: one row per output time with energies, counts and wall loads.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use dustsim_core::model::law::ForceLaw;
use dustsim_core::pipeline::World;

/// Writes `timeseries.csv`: time, kinetic energies (free spheres and clumps), the number of
/// particles (free spheres plus clumps: a clump counts once), contact counts, and for every
/// wall (analytic walls, then meshes) the force and torque on it (torque about its motion pivot)
/// and the power its drive delivers to the particles, W (minus the torque times the wall's
/// angular velocity, minus the force times its velocity).
pub struct TimeSeries {
    path: PathBuf,
    out: BufWriter<File>,
}

impl TimeSeries {
    /// Creates the file with its header; `wall_names` name the wall columns.
    pub fn create(path: &Path, wall_names: &[String]) -> std::io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        let mut header = String::from(
            "time_s,kinetic_translational_J,kinetic_rotational_J,particles,pair_contacts,wall_contacts",
        );
        for name in wall_names {
            for q in [
                "force_x_N",
                "force_y_N",
                "force_z_N",
                "torque_x_Nm",
                "torque_y_Nm",
                "torque_z_Nm",
            ] {
                header.push_str(&format!(",{name}_{q}"));
            }
        }
        writeln!(out, "{header}")?;
        Ok(Self {
            path: path.to_path_buf(),
            out,
        })
    }

    /// Opens an existing file to continue it after a resume at time `resume_time` (s): rows
    /// after that time (written after the checkpoint, before the interruption) are dropped.
    pub fn resume(path: &Path, resume_time: f64) -> std::io::Result<Self> {
        let text = std::fs::read_to_string(path)?;
        let kept: Vec<&str> = text
            .lines()
            .enumerate()
            .filter(|(k, line)| {
                *k == 0
                    || line
                        .split(',')
                        .next()
                        .and_then(|t| t.parse::<f64>().ok())
                        .is_some_and(|t| t <= resume_time)
            })
            .map(|(_, l)| l)
            .collect();
        std::fs::write(path, kept.join("\n") + "\n")?;
        let out = BufWriter::new(OpenOptions::new().append(true).open(path)?);
        Ok(Self {
            path: path.to_path_buf(),
            out,
        })
    }

    /// Appends the row of the world's current state.
    pub fn row<L: ForceLaw>(&mut self, world: &World<L>) -> std::io::Result<()> {
        let mut row = format!(
            "{:.9e},{:.9e},{:.9e},{},{},{}",
            world.time(),
            world.translational_kinetic_energy(),
            world.rotational_kinetic_energy(),
            world.body_count(),
            world.pair_contact_count(),
            world.wall_contact_count()
        );
        let poses = world
            .walls()
            .iter()
            .map(|w| w.pose)
            .chain(world.meshes().iter().map(|m| m.pose));
        for (load, pose) in world.wall_loads().iter().zip(poses) {
            for v in [load.force, load.torque] {
                row.push_str(&format!(",{:.9e},{:.9e},{:.9e}", v.x, v.y, v.z));
            }
            let power = -(load.torque.dot(pose.angular_velocity) + load.force.dot(pose.velocity));
            row.push_str(&format!(",{power:.9e}"));
        }
        writeln!(self.out, "{row}")
    }

    /// Flushes the rows written so far to the file.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
