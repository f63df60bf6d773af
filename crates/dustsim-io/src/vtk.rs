//! VTK output for ParaView: particles and walls as XML unstructured grids (`.vtu`) and the
//! `.pvd` index that strings the files of a run into a time series.
//!
//! Data arrays are written as ASCII (`format="ascii"`), each float as the shortest decimal that
//! reads back to the same `f64`, so nothing is lost on the way to ParaView or Python. Every file
//! is first written to `<path>.partial` and then renamed over `<path>`, so that a reader, or a
//! run that is interrupted, never sees a half-written file. SI units: m, m/s, rad/s, s.

use std::fmt::Display;
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use dustsim_core::body::clumps::Clumps;
use dustsim_core::body::{NO_CLUMP, Particles};
use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::wall::WallShape;
use thiserror::Error;

/// Number of segments around the circumference of a tessellated cylinder wall.
pub const CYLINDER_SEGMENTS: usize = 64;

/// VTK cell type of a single point.
const VTK_VERTEX: u8 = 1;
/// VTK cell type of a triangle.
const VTK_TRIANGLE: u8 = 5;

/// What went wrong in writing or reading a VTK file.
#[derive(Debug, Error)]
pub enum VtkError {
    /// The file could not be created, written, renamed into place or read.
    #[error("I/O error on {}: {source}", .path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: io::Error,
    },
    /// The data cannot be written as asked, or a file read back is not in the expected form.
    #[error("{}: {reason}", .path.display())]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong, in words.
        reason: String,
    },
}

fn format_error(path: &Path, reason: impl Into<String>) -> VtkError {
    VtkError::Format {
        path: path.to_owned(),
        reason: reason.into(),
    }
}

/// Writes the particles as a `.vtu` file: one VTK_VERTEX cell per sphere (free spheres and the
/// member spheres of clumps) at its centre, with the point data `velocity` (m/s),
/// `angular_velocity` (rad/s), `radius` (m), `particle_id`, `material`, `clump_id` (the index
/// of the sphere's clump now, -1 for a free sphere: the world's spatial sort renumbers the
/// clumps, so across files a clump is named by its members' `particle_id`), `orientation`
/// (the clump's orientation as a unit quaternion w, x, y, z; the identity for a free sphere),
/// `axis` (the clump's first principal axis, that of the smallest moment: the long axis of a
/// pellet; zero for a free sphere) and `speed` (m/s).
///
/// A clump index or material index too large for VTK's signed integers, or a clump index
/// that `clumps` does not hold, is a [`VtkError::Format`] and no file is written.
pub fn write_particles(
    path: &Path,
    particles: &Particles,
    clumps: &Clumps,
) -> Result<(), VtkError> {
    let n = particles.len();
    let material: Vec<i32> =
        to_signed(path, "material", particles.materials().iter().map(|m| m.0))?;
    if let Some(c) = particles
        .clumps()
        .iter()
        .find(|&&c| c != NO_CLUMP && c as usize >= clumps.len())
    {
        return Err(format_error(
            path,
            format!("clump_id {c} is not one of the {} clumps", clumps.len()),
        ));
    }
    let clump = |k: usize| match particles.clumps()[k] {
        NO_CLUMP => None,
        c => Some(c as usize),
    };
    let vertices: Vec<usize> = (0..n).collect();
    let cells = Cells {
        vtk_type: VTK_VERTEX,
        size: 1,
        connectivity: &vertices,
    };
    write_atomically(path, |out| {
        write_unstructured_grid(out, particles.positions(), cells, |out| {
            write_data_array(out, "velocity", 3, components(particles.velocities()))?;
            write_data_array(
                out,
                "angular_velocity",
                3,
                components(particles.angular_velocities()),
            )?;
            write_data_array(out, "radius", 1, particles.radii().iter().copied())?;
            write_data_array(out, "particle_id", 1, particles.ids().iter().map(|id| id.0))?;
            write_data_array(out, "material", 1, material.iter().copied())?;
            let clump_id = |k: usize| clump(k).map_or(-1, |c| c as i64);
            write_data_array(out, "clump_id", 1, (0..n).map(clump_id))?;
            let quaternion = |k: usize| {
                let q = clump(k).map_or(DQuat::IDENTITY, |c| clumps.orientations()[c]);
                [q.w, q.x, q.y, q.z]
            };
            write_data_array(out, "orientation", 4, (0..n).flat_map(quaternion))?;
            let axis = |k: usize| {
                clump(k)
                    .map_or(DVec3::ZERO, |c| clumps.orientations()[c] * DVec3::X)
                    .to_array()
            };
            write_data_array(out, "axis", 3, (0..n).flat_map(axis))?;
            let speed = particles.velocities().iter().map(|v| v.length());
            write_data_array(out, "speed", 1, speed)
        })
    })
}

/// Writes a triangle-mesh wall at `pose` (its current pose) as a `.vtu` surface of VTK_TRIANGLE
/// cells.
pub fn write_mesh(
    path: &Path,
    mesh: &dustsim_core::wall::mesh::TriangleMesh,
    pose: &dustsim_core::wall::Pose,
) -> Result<(), VtkError> {
    let points: Vec<DVec3> = mesh.vertices.iter().map(|v| pose.point(*v)).collect();
    let connectivity: Vec<usize> = mesh
        .triangles
        .iter()
        .flat_map(|t| t.map(|i| i as usize))
        .collect();
    let cells = Cells {
        vtk_type: VTK_TRIANGLE,
        size: 3,
        connectivity: &connectivity,
    };
    write_atomically(path, |out| {
        write_unstructured_grid(out, &points, cells, |_| Ok(()))
    })
}

/// Writes a wall at the pose its `shape` describes (pass `Wall::current` for the current pose)
/// as a `.vtu` surface of VTK_TRIANGLE cells. An infinite plane is drawn as a square patch of
/// side `extent` (m) centred on its point; a cylinder as its inner surface of
/// [`CYLINDER_SEGMENTS`] segments around, plus its two end discs when capped (`extent` is not
/// used). Triangles are wound so that their normals point to the particle side.
pub fn write_wall(path: &Path, shape: &WallShape, extent: f64) -> Result<(), VtkError> {
    let mesh = match *shape {
        WallShape::Plane { point, normal } => {
            if !(extent.is_finite() && extent > 0.0) {
                return Err(format_error(
                    path,
                    format!("plane patch extent {extent} m is not a positive length"),
                ));
            }
            plane_patch(point, normal, extent)
        }
        WallShape::Cylinder {
            base,
            axis,
            radius,
            length,
            capped,
        } => cylinder_surface(base, axis, radius, length, capped),
    };
    let cells = Cells {
        vtk_type: VTK_TRIANGLE,
        size: 3,
        connectivity: mesh.triangles.as_flattened(),
    };
    write_atomically(path, |out| {
        write_unstructured_grid(out, &mesh.points, cells, |_| Ok(()))
    })
}

/// One step of a time series: the simulated time and its data file.
#[derive(Debug, Clone, PartialEq)]
pub struct PvdEntry {
    /// Simulated time, s.
    pub time: f64,
    /// The data file, relative to the directory of the `.pvd` file.
    pub file: String,
}

/// The `.pvd` index of a time series, rewritten in full after every added step so that it is a
/// valid file at all times.
#[derive(Debug, Clone, PartialEq)]
pub struct PvdIndex {
    path: PathBuf,
    entries: Vec<PvdEntry>,
}

impl PvdIndex {
    /// An empty index to be written at `path` (replacing any file there on the first
    /// [`add`](Self::add)); nothing is written yet.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self {
            path: path.into(),
            entries: Vec::new(),
        }
    }

    /// Loads the index at `path`, so that a resumed run appends to it.
    pub fn open(path: impl Into<PathBuf>) -> Result<Self, VtkError> {
        let path = path.into();
        let text = fs::read_to_string(&path).map_err(|source| VtkError::Io {
            path: path.clone(),
            source,
        })?;
        let entries = parse_pvd(&text).map_err(|reason| format_error(&path, reason))?;
        Ok(Self { path, entries })
    }

    /// Appends the step at `time` (s) stored in `file_name` (relative to the directory of the
    /// `.pvd` file) and rewrites the index. On an error the index is left as it was.
    pub fn add(&mut self, time: f64, file_name: &str) -> Result<(), VtkError> {
        if !time.is_finite() {
            return Err(format_error(
                &self.path,
                format!("time {time} s of {file_name} is not finite"),
            ));
        }
        self.entries.push(PvdEntry {
            time,
            file: file_name.to_owned(),
        });
        let written = write_atomically(&self.path, |out| write_pvd(out, &self.entries));
        if written.is_err() {
            self.entries.pop();
        }
        written
    }

    /// Forgets the steps after `time` (s): a resumed run drops what the stopped run wrote after
    /// its last checkpoint (the file is rewritten at the next `add`).
    pub fn truncate_after(&mut self, time: f64) {
        self.entries.retain(|e| e.time <= time);
    }

    /// The steps in the order they were added.
    pub fn entries(&self) -> &[PvdEntry] {
        &self.entries
    }

    /// Where the index is written.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

fn write_pvd(out: &mut impl Write, entries: &[PvdEntry]) -> io::Result<()> {
    writeln!(out, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        out,
        r#"<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">"#
    )?;
    writeln!(out, "<Collection>")?;
    for entry in entries {
        writeln!(
            out,
            r#"<DataSet timestep="{}" group="" part="0" file="{}"/>"#,
            entry.time,
            escape_xml(&entry.file)
        )?;
    }
    writeln!(out, "</Collection>")?;
    writeln!(out, "</VTKFile>")
}

/// The `DataSet` entries of a `.pvd` file, or what is wrong with it.
fn parse_pvd(text: &str) -> Result<Vec<PvdEntry>, String> {
    if !text.contains(r#"type="Collection""#) {
        return Err("not a VTK Collection (.pvd) file".to_owned());
    }
    text.split("<DataSet")
        .skip(1)
        .map(|rest| {
            let (tag, _) = rest.split_once('>').ok_or("unterminated DataSet element")?;
            let time = attribute(tag, "timestep")?;
            let time = time
                .parse()
                .map_err(|_| format!("timestep \"{time}\" is not a number"))?;
            let file = unescape_xml(attribute(tag, "file")?);
            Ok(PvdEntry { time, file })
        })
        .collect()
}

/// The value of the double-quoted attribute `name` in the text of an XML start tag.
fn attribute<'a>(tag: &'a str, name: &str) -> Result<&'a str, String> {
    let key = format!("{name}=\"");
    let missing = || format!("DataSet element without a {name} attribute");
    let start = tag
        .match_indices(&key)
        .find(|(at, _)| tag[..*at].ends_with(char::is_whitespace))
        .map(|(at, _)| at + key.len())
        .ok_or_else(missing)?;
    tag[start..]
        .split_once('"')
        .map(|(value, _)| value)
        .ok_or_else(missing)
}

fn escape_xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

fn unescape_xml(text: &str) -> String {
    text.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// `values` converted to the signed integer type VTK (and ParaView) expect.
fn to_signed<U, S>(
    path: &Path,
    name: &str,
    values: impl IntoIterator<Item = U>,
) -> Result<Vec<S>, VtkError>
where
    U: Copy + Display,
    S: TryFrom<U>,
{
    values
        .into_iter()
        .map(|value| {
            S::try_from(value).map_err(|_| {
                format_error(
                    path,
                    format!("{name} {value} does not fit the file's signed integers"),
                )
            })
        })
        .collect()
}

/// Writes to `<path>.partial`, then renames it to `path`.
fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> Result<(), VtkError> {
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    let partial = PathBuf::from(partial);
    File::create(&partial)
        .and_then(|file| {
            let mut out = BufWriter::new(file);
            write(&mut out)?;
            out.flush()
        })
        .and_then(|()| fs::rename(&partial, path))
        .map_err(|source| {
            let _ = fs::remove_file(&partial);
            VtkError::Io {
                path: path.to_owned(),
                source,
            }
        })
}

/// The cells of an unstructured grid, all of one VTK type with `size` points each.
#[derive(Clone, Copy)]
struct Cells<'a> {
    vtk_type: u8,
    size: usize,
    connectivity: &'a [usize],
}

/// Writes a one-piece UnstructuredGrid file; `point_data` writes the point data arrays.
fn write_unstructured_grid<W: Write>(
    out: &mut W,
    points: &[DVec3],
    cells: Cells<'_>,
    point_data: impl FnOnce(&mut W) -> io::Result<()>,
) -> io::Result<()> {
    let cell_count = cells.connectivity.len() / cells.size;
    writeln!(out, r#"<?xml version="1.0"?>"#)?;
    writeln!(
        out,
        r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#
    )?;
    writeln!(out, "<UnstructuredGrid>")?;
    writeln!(
        out,
        r#"<Piece NumberOfPoints="{}" NumberOfCells="{cell_count}">"#,
        points.len()
    )?;
    writeln!(out, "<PointData>")?;
    point_data(out)?;
    writeln!(out, "</PointData>")?;
    writeln!(out, "<Points>")?;
    write_data_array(out, "position", 3, components(points))?;
    writeln!(out, "</Points>")?;
    writeln!(out, "<Cells>")?;
    write_data_array(out, "connectivity", 1, cells.connectivity.iter().copied())?;
    let offsets = (1..=cell_count).map(|k| k * cells.size);
    write_data_array(out, "offsets", 1, offsets)?;
    write_data_array(out, "types", 1, (0..cell_count).map(|_| cells.vtk_type))?;
    writeln!(out, "</Cells>")?;
    writeln!(out, "</Piece>")?;
    writeln!(out, "</UnstructuredGrid>")?;
    writeln!(out, "</VTKFile>")
}

fn components(vectors: &[DVec3]) -> impl Iterator<Item = f64> + '_ {
    vectors.iter().flat_map(|v| v.to_array())
}

/// A number as it appears in an ASCII data array.
trait AsciiValue: Copy {
    /// The data array's `type` attribute.
    const VTK_TYPE: &'static str;
    /// Writes the value in decimal.
    fn write_ascii(self, out: &mut impl Write) -> io::Result<()>;
}

impl AsciiValue for f64 {
    const VTK_TYPE: &'static str = "Float64";
    /// The shortest decimal that reads back to the same value, in exponent form so that tiny and
    /// huge values stay short.
    fn write_ascii(self, out: &mut impl Write) -> io::Result<()> {
        write!(out, "{self:e}")
    }
}

macro_rules! ascii_integer {
    ($($rust:ty => $vtk:literal),*) => {$(
        impl AsciiValue for $rust {
            const VTK_TYPE: &'static str = $vtk;
            fn write_ascii(self, out: &mut impl Write) -> io::Result<()> {
                write!(out, "{self}")
            }
        }
    )*};
}

// Indices are written as Int64 (VTK's id type): a Vec's length never exceeds isize::MAX, so
// every point index and cell offset fits.
ascii_integer!(u8 => "UInt8", i32 => "Int32", i64 => "Int64", u64 => "UInt64", usize => "Int64");

/// Writes one data array, one tuple of `components` values per line.
fn write_data_array<T: AsciiValue>(
    out: &mut impl Write,
    name: &str,
    components: usize,
    values: impl IntoIterator<Item = T>,
) -> io::Result<()> {
    writeln!(
        out,
        r#"<DataArray type="{}" Name="{name}" NumberOfComponents="{components}" format="ascii">"#,
        T::VTK_TYPE
    )?;
    for (k, value) in values.into_iter().enumerate() {
        if k > 0 {
            let separator = if k % components == 0 { "\n" } else { " " };
            out.write_all(separator.as_bytes())?;
        }
        value.write_ascii(out)?;
    }
    writeln!(out, "\n</DataArray>")
}

/// A surface of triangles, each a triple of indices into `points` (a drawing of an analytic
/// wall).
struct Surface {
    points: Vec<DVec3>,
    triangles: Vec<[usize; 3]>,
}

/// The square of side `extent` (m) centred on `point` in the plane of unit `normal`, as two
/// triangles whose normals point along `normal`.
fn plane_patch(point: DVec3, normal: DVec3, extent: f64) -> Surface {
    let half_side = 0.5 * extent * normal.any_orthonormal_vector();
    let other_half_side = normal.cross(half_side);
    Surface {
        points: vec![
            point - half_side - other_half_side,
            point + half_side - other_half_side,
            point + half_side + other_half_side,
            point - half_side + other_half_side,
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// The inner surface of the cylinder from `base` along unit `axis` for `length` m, of `radius`
/// m, with its end discs when `capped`; normals point inwards, to the particles.
fn cylinder_surface(base: DVec3, axis: DVec3, radius: f64, length: f64, capped: bool) -> Surface {
    let n = CYLINDER_SEGMENTS;
    let first = axis.any_orthonormal_vector();
    let second = axis.cross(first);
    let rim = |k: usize| {
        let angle = std::f64::consts::TAU * k as f64 / n as f64;
        radius * (angle.cos() * first + angle.sin() * second)
    };
    let top = base + length * axis;
    // Points 0..n: the ring at the base; n..2n: the ring at the top.
    let mut points: Vec<DVec3> = (0..n)
        .map(|k| base + rim(k))
        .chain((0..n).map(|k| top + rim(k)))
        .collect();
    let mut triangles = Vec::with_capacity(4 * n);
    for k in 0..n {
        let next = (k + 1) % n;
        triangles.push([k, n + next, next]);
        triangles.push([k, n + k, n + next]);
    }
    if capped {
        let (base_centre, top_centre) = (points.len(), points.len() + 1);
        points.extend([base, top]);
        for k in 0..n {
            let next = (k + 1) % n;
            triangles.push([base_centre, k, next]);
            triangles.push([top_centre, n + next, n + k]);
        }
    }
    Surface { points, triangles }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dustsim_core::body::SphereSpec;
    use dustsim_testers::scene::{PE, pellet_materials};

    fn scratch_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("dustsim-vtk-{}-{name}", std::process::id()));
        fs::create_dir_all(&dir).expect("temporary directory");
        dir
    }

    fn unit_normal(mesh: &Surface, [a, b, c]: [usize; 3]) -> DVec3 {
        let p = &mesh.points;
        (p[b] - p[a]).cross(p[c] - p[a]).normalize()
    }

    #[test]
    fn pvd_round_trip_appends_after_reopening() {
        let dir = scratch_dir("pvd");
        let path = dir.join("run.pvd");
        let mut index = PvdIndex::new(&path);
        index.add(0.0, "particles_0.vtu").expect("first step");
        index
            .add(1.25e-3, "a&b \"quoted\" <1>.vtu")
            .expect("second step");
        let mut resumed = PvdIndex::open(&path).expect("reopen");
        assert_eq!(resumed, index);
        resumed.add(2.0e-7, "particles_2.vtu").expect("third step");
        let entries = PvdIndex::open(&path).expect("reopen").entries().to_vec();
        let times: Vec<f64> = entries.iter().map(|e| e.time).collect();
        assert_eq!(times, [0.0, 1.25e-3, 2.0e-7]);
        assert_eq!(entries[1].file, "a&b \"quoted\" <1>.vtu");
        assert!(!path.with_extension("pvd.partial").exists());
        let _ = fs::remove_dir_all(dir);
    }

    #[test]
    fn reading_a_file_that_is_not_a_pvd_is_a_format_error() {
        let dir = scratch_dir("not-pvd");
        let path = dir.join("grid.pvd");
        fs::write(&path, r#"<VTKFile type="UnstructuredGrid"/>"#).expect("write");
        assert!(matches!(
            PvdIndex::open(&path),
            Err(VtkError::Format { .. })
        ));
        let _ = fs::remove_dir_all(dir);
    }

    #[test]
    fn plane_patch_is_two_triangles_facing_the_particles() {
        let normal = DVec3::new(1.0, 2.0, 2.0) / 3.0;
        let point = DVec3::new(0.1, -0.2, 0.3);
        let mesh = plane_patch(point, normal, 0.5);
        assert_eq!(mesh.triangles.len(), 2);
        for corner in &mesh.points {
            assert!((*corner - point).dot(normal).abs() < 1e-15);
            assert!(((*corner - point).length() - 0.5 / 2f64.sqrt()).abs() < 1e-15);
        }
        for &triangle in &mesh.triangles {
            assert!((unit_normal(&mesh, triangle) - normal).length() < 1e-12);
        }
    }

    #[test]
    fn tessellated_cylinder_has_its_triangles_on_the_wall_facing_inwards() {
        let (base, axis, radius, length) = (DVec3::new(0.0, 0.1, 0.0), DVec3::X, 0.15, 0.23);
        let open = cylinder_surface(base, axis, radius, length, false);
        assert_eq!(open.triangles.len(), 2 * CYLINDER_SEGMENTS);
        let capped = cylinder_surface(base, axis, radius, length, true);
        assert_eq!(capped.triangles.len(), 4 * CYLINDER_SEGMENTS);
        for &[a, b, c] in &capped.triangles {
            let centroid = (capped.points[a] + capped.points[b] + capped.points[c]) / 3.0;
            let centre = base + (length / 2.0) * axis;
            assert!(unit_normal(&capped, [a, b, c]).dot(centre - centroid) > 0.0);
        }
        for point in &capped.points[..2 * CYLINDER_SEGMENTS] {
            let radial = (*point - base) - (*point - base).dot(axis) * axis;
            assert!((radial.length() - radius).abs() < 1e-15);
        }
    }

    #[test]
    fn a_bad_plane_extent_is_a_format_error() {
        let dir = scratch_dir("extent");
        let path = dir.join("plane.vtu");
        let plane = WallShape::Plane {
            point: DVec3::ZERO,
            normal: DVec3::Z,
        };
        for extent in [0.0, -1.0, f64::NAN] {
            let written = write_wall(&path, &plane, extent);
            assert!(matches!(written, Err(VtkError::Format { .. })));
        }
        let _ = fs::remove_dir_all(dir);
    }

    #[test]
    fn a_sphere_of_a_missing_clump_is_an_error_and_writes_nothing() {
        let materials = pellet_materials();
        let mut sphere = Particles::default();
        sphere.add_sphere(SphereSpec::at_rest(0.002, PE, DVec3::ZERO), &materials);
        let mut arrays = sphere.into_arrays();
        arrays.clump[0] = 0;
        let particles = Particles::from_arrays(arrays).unwrap();
        let dir = scratch_dir("mismatch");
        let path = dir.join("particles.vtu");
        let written = write_particles(&path, &particles, &Clumps::default());
        assert!(matches!(written, Err(VtkError::Format { .. })));
        assert!(!path.exists());
        let _ = fs::remove_dir_all(dir);
    }

    #[test]
    fn writing_into_a_missing_directory_is_an_io_error_naming_the_file() {
        let dir = scratch_dir("missing");
        let path = dir.join("no-such-dir").join("particles.vtu");
        match write_particles(&path, &Particles::default(), &Clumps::default()) {
            Err(VtkError::Io { path: reported, .. }) => assert_eq!(reported, path),
            other => panic!("expected an I/O error, got {other:?}"),
        }
        let _ = fs::remove_dir_all(dir);
    }
}
