//! STL files (ASCII and binary, parsed by the `stl_io` crate) in and out, with a unit scale and a
//! placement, checked into a `TriangleMesh` (merged vertices, adjacency, orientation).

use std::path::{Path, PathBuf};

use dustsim_core::math::{DQuat, DVec3};
use dustsim_core::wall::mesh::{MeshError, MeshReport, TriangleMesh};
use thiserror::Error;

/// Why an STL file could not be used.
#[derive(Debug, Error)]
pub enum StlError {
    /// The file could not be read or parsed (missing, truncated, not STL).
    #[error("cannot read STL file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file parsed but its mesh cannot be a wall.
    #[error("STL file {path}: {source}")]
    Mesh {
        /// The file.
        path: PathBuf,
        /// What is wrong with the mesh.
        source: MeshError,
    },
    /// The file could not be written.
    #[error("cannot write STL file {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// How to place a mesh read from a file: coordinates are multiplied by `scale` (e.g. 0.001 for
/// a file in millimetres), then rotated, then translated (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Factor from file units to metres.
    pub scale: f64,
    /// Rotation applied after scaling.
    pub rotation: DQuat,
    /// Translation applied last, m.
    pub translation: DVec3,
}

impl Default for Placement {
    fn default() -> Self {
        Self {
            scale: 1.0,
            rotation: DQuat::IDENTITY,
            translation: DVec3::ZERO,
        }
    }
}

/// Reads an ASCII or binary STL file into a checked mesh.
pub fn read_stl(
    path: &Path,
    placement: &Placement,
) -> Result<(TriangleMesh, MeshReport), StlError> {
    let read_error = |source| StlError::Read {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(read_error)?;
    let indexed = stl_io::read_stl(&mut file).map_err(read_error)?;
    let vertices = indexed
        .vertices
        .iter()
        .map(|v| {
            let p = DVec3::new(v.0[0] as f64, v.0[1] as f64, v.0[2] as f64) * placement.scale;
            placement.rotation * p + placement.translation
        })
        .collect();
    let triangles = indexed
        .faces
        .iter()
        .map(|f| f.vertices.map(|i| i as u32))
        .collect();
    TriangleMesh::new(vertices, triangles).map_err(|source| StlError::Mesh {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes a mesh as a binary STL file (metres), so that generated tester geometry can be
/// inspected in any CAD viewer.
pub fn write_stl(path: &Path, mesh: &TriangleMesh) -> Result<(), StlError> {
    let to_f32 = |v: DVec3| stl_io::Vector::new([v.x as f32, v.y as f32, v.z as f32]);
    let triangles: Vec<stl_io::Triangle> = (0..mesh.triangles.len())
        .map(|t| stl_io::Triangle {
            normal: to_f32(mesh.normals[t]),
            vertices: mesh.corners(t).map(to_f32),
        })
        .collect();
    let write_error = |source| StlError::Write {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::create(path).map_err(write_error)?;
    stl_io::write_stl(&mut file, triangles.iter()).map_err(write_error)
}
