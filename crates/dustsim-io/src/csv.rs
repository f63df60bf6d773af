//! The CSV time series of a run: one row per output time with energies, counts and wall loads.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use dustsim_core::model::law::ForceLaw;
use dustsim_core::pipeline::World;

/// The columns of each wall, after the wall's name and an underscore: force on the wall (N),
/// torque on it about its motion pivot (N m), and the power its drive delivers to the particles
/// (W: minus the torque times the wall's angular velocity, minus the force times its velocity).
pub const WALL_COLUMNS: [&str; 7] = [
    "force_x_N",
    "force_y_N",
    "force_z_N",
    "torque_x_Nm",
    "torque_y_Nm",
    "torque_z_Nm",
    "power_W",
];

/// The columns before the walls'. `dropped_contacts` is the number of mesh contacts (and
/// candidate triangles) the fixed limits of the sphere-mesh search dropped since the start of
/// the run ([`World::dropped_contacts`]): zero unless a sphere touched more than they allow.
pub const WORLD_COLUMNS: [&str; 8] = [
    "time_s",
    "step",
    "kinetic_translational_J",
    "kinetic_rotational_J",
    "particles",
    "pair_contacts",
    "wall_contacts",
    "dropped_contacts",
];

/// Writes `timeseries.csv`: time and step, kinetic energies (free spheres and clumps), the
/// number of particles (free spheres plus clumps: a clump counts once), contact counts, the
/// contacts dropped so far by the mesh contact limits, and for
/// every wall (analytic walls, then meshes) the [`WALL_COLUMNS`]. Header and rows are made from
/// the same column lists, so every row has the header's width.
pub struct TimeSeries {
    path: PathBuf,
    out: BufWriter<File>,
    walls: usize,
}

impl TimeSeries {
    /// The header line for walls named `wall_names` (without the line end).
    pub fn header(wall_names: &[String]) -> String {
        let mut header = WORLD_COLUMNS.join(",");
        for name in wall_names {
            for q in WALL_COLUMNS {
                header.push_str(&format!(",{name}_{q}"));
            }
        }
        header
    }

    /// Creates the file with its header; `wall_names` name the wall columns (analytic walls,
    /// then meshes, as the world holds them).
    pub fn create(path: &Path, wall_names: &[String]) -> std::io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "{}", Self::header(wall_names))?;
        Ok(Self {
            path: path.to_path_buf(),
            out,
            walls: wall_names.len(),
        })
    }

    /// Opens an existing file to continue it after a resume from the checkpoint at step
    /// `resume_step`: the rows of later steps (written after that checkpoint, before the run
    /// stopped) are dropped, and so is a last line cut short by a crash. The header must be the
    /// one `wall_names` give.
    pub fn resume(path: &Path, wall_names: &[String], resume_step: u64) -> std::io::Result<Self> {
        let text = std::fs::read_to_string(path)?;
        let header = Self::header(wall_names);
        let mut lines = text.split_inclusive('\n');
        if lines.next().map(str::trim_end) != Some(header.as_str()) {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "{}: its columns are not the ones this version writes (written by an older dustsim, or edited)",
                    path.display()
                ),
            ));
        }
        let width = WORLD_COLUMNS.len() + WALL_COLUMNS.len() * wall_names.len();
        let mut kept = header.clone() + "\n";
        for line in lines {
            let complete = line.ends_with('\n') && line.trim_end().split(',').count() == width;
            let step = line.split(',').nth(1).and_then(|s| s.parse::<u64>().ok());
            match step {
                Some(step) if complete && step <= resume_step => kept.push_str(line),
                _ => break,
            }
        }
        std::fs::write(path, kept)?;
        let out = BufWriter::new(OpenOptions::new().append(true).open(path)?);
        Ok(Self {
            path: path.to_path_buf(),
            out,
            walls: wall_names.len(),
        })
    }

    /// Appends the row of the world's current state.
    pub fn row<L: ForceLaw>(&mut self, world: &World<L>) -> std::io::Result<()> {
        let loads = world.wall_loads();
        if loads.len() != self.walls {
            return Err(std::io::Error::other(format!(
                "{}: the header names {} walls, the world has {}",
                self.path.display(),
                self.walls,
                loads.len()
            )));
        }
        let mut row = format!(
            "{:.9e},{},{:.9e},{:.9e},{},{},{},{}",
            world.time(),
            world.step_count(),
            world.translational_kinetic_energy(),
            world.rotational_kinetic_energy(),
            world.body_count(),
            world.pair_contact_count(),
            world.wall_contact_count(),
            world.dropped_contacts().total()
        );
        let poses = world
            .walls()
            .iter()
            .map(|w| w.pose)
            .chain(world.meshes().iter().map(|m| m.pose));
        for (load, pose) in loads.iter().zip(poses) {
            // NOTE: `0.0 - x`, not `-x`: a wall at rest has power 0, not -0.
            let power =
                0.0 - (load.torque.dot(pose.angular_velocity) + load.force.dot(pose.velocity));
            let values: [f64; WALL_COLUMNS.len()] = [
                load.force.x,
                load.force.y,
                load.force.z,
                load.torque.x,
                load.torque.y,
                load.torque.z,
                power,
            ];
            for v in values {
                row.push_str(&format!(",{v:.9e}"));
            }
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
