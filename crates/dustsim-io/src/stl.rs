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
    let bytes = std::fs::read(path).map_err(read_error)?;
    let invalid = |why: String| StlError::Read {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, why),
    };
    check_layout(&bytes).map_err(invalid)?;
    let indexed = stl_io::read_stl(&mut std::io::Cursor::new(&bytes)).map_err(|e| {
        invalid(if looks_ascii(&bytes) {
            format!("not a valid ASCII STL file ({e})")
        } else {
            format!("not a valid STL file ({e})")
        })
    })?;
    if let Some(k) = indexed
        .vertices
        .iter()
        .position(|v| !v.0.iter().all(|c| c.is_finite()))
    {
        return Err(invalid(format!(
            "vertex {k} has a coordinate that is not a finite number; the file is damaged"
        )));
    }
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

/// Whether the file starts as an ASCII STL does (`solid`, then a `facet` or `endsolid`).
fn looks_ascii(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(512)];
    let text = String::from_utf8_lossy(head);
    text.trim_start().starts_with("solid") && (text.contains("facet") || text.contains("endsolid"))
}

/// Checks the length of a binary STL file against the triangle count in its header (stl_io
/// only says "failed to fill whole buffer" for a truncated file); the reason as text.
fn check_layout(bytes: &[u8]) -> Result<(), String> {
    if bytes.is_empty() {
        return Err("the file is empty".into());
    }
    if looks_ascii(bytes) {
        return Ok(());
    }
    if bytes.len() < 84 {
        return Err(format!(
            "{} bytes: shorter than the 84-byte header of a binary STL file, and not ASCII STL (which starts with `solid` and lists facets)",
            bytes.len()
        ));
    }
    let triangles = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
    let expected = 84 + 50 * triangles;
    let found = bytes.len() as u64;
    if found < expected {
        return Err(format!(
            "truncated: its header announces {triangles} triangles ({expected} bytes), the file has {found} bytes"
        ));
    }
    if found > expected {
        return Err(format!(
            "{found} bytes, but its header announces {triangles} triangles ({expected} bytes): the file is damaged, or not STL"
        ));
    }
    Ok(())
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
