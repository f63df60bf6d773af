//! Triangle meshes as walls: the checked mesh (merged vertices, edge adjacency, orientation),
//! with the per-triangle planes that make the closest-point test quick.
//!
//! Beside it: [`grid`] (the static grid of the mesh's triangles, in the mesh frame) and
//! [`crate::geometry::sphere_mesh`] (the sphere-mesh contact rule, re-exported here for the
//! callers that test a sphere against a mesh).

use std::collections::HashMap;

use thiserror::Error;

use crate::geometry::sphere_triangle::{Feature, closest_point_on_triangle};
use crate::math::DVec3;

pub mod grid;

pub use crate::geometry::sphere_mesh::{MeshContact, MeshSearch, sphere_mesh_contacts};
pub use grid::TriangleGrid;

/// No neighbour across an edge (an open edge).
const NONE: u32 = u32::MAX;

/// Why a mesh cannot be used as a wall.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum MeshError {
    /// No triangles.
    #[error("the mesh has no triangles")]
    Empty,
    /// A vertex has a non-finite coordinate.
    #[error("vertex {vertex} has a non-finite coordinate ({position})")]
    NonFinite {
        /// Vertex index (as given).
        vertex: usize,
        /// Its coordinates.
        position: DVec3,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("triangle {triangle} refers to vertex {index}, but there are {count} vertices")]
    IndexOutOfRange {
        /// Triangle index.
        triangle: usize,
        /// The bad vertex index.
        index: u32,
        /// Number of vertices.
        count: usize,
    },
    /// Triangles with (nearly) zero area.
    #[error("{} triangle(s) have zero area: {}", .triangles.len(), list(.triangles))]
    Degenerate {
        /// Their indices.
        triangles: Vec<usize>,
    },
    /// An edge shared by more than two triangles.
    #[error("the edge between vertices {} and {} is shared by {} triangles: {}", .edge.0, .edge.1, .triangles.len(), list(.triangles))]
    NonManifold {
        /// The edge's (merged) vertex indices.
        edge: (u32, u32),
        /// The triangles sharing it.
        triangles: Vec<usize>,
    },
    /// Two neighbouring triangles run their shared edge the same way round (their normals point
    /// to opposite sides).
    #[error("triangles {} and {} are oriented inconsistently (their normals point to opposite sides)", .triangles.0, .triangles.1)]
    InconsistentOrientation {
        /// The two triangles.
        triangles: (usize, usize),
    },
}

fn list(triangles: &[usize]) -> String {
    let shown: Vec<String> = triangles.iter().take(10).map(|t| t.to_string()).collect();
    let more = if triangles.len() > 10 {
        format!(" and {} more", triangles.len() - 10)
    } else {
        String::new()
    };
    format!("{}{more}", shown.join(", "))
}

/// What building a mesh noticed that is not an error.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MeshReport {
    /// Duplicate vertices merged.
    pub merged_vertices: usize,
    /// Edges with one triangle only (the mesh is open there, as a plate is).
    pub open_edges: usize,
    /// The triangles with an open edge, ascending.
    pub open_edge_triangles: Vec<usize>,
}

impl MeshReport {
    /// The triangles with an open edge, as a short list for messages.
    pub fn open_edge_list(&self) -> String {
        list(&self.open_edge_triangles)
    }
}

/// A checked triangle mesh in its own (reference) frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions, m (duplicates merged).
    pub vertices: Vec<DVec3>,
    /// Triangles as vertex indices, counter-clockwise seen from the side the normal points to.
    pub triangles: Vec<[u32; 3]>,
    /// Unit normal of each triangle.
    pub normals: Vec<DVec3>,
    /// The corners of each triangle, stored with it (the contact loop reads them per triangle).
    corner_points: Vec<[DVec3; 3]>,
    /// The plane of each triangle and of its three edges ([`TrianglePlanes`]).
    planes: Vec<TrianglePlanes>,
    /// The triangle across edge k of each triangle, or `u32::MAX` at an open edge.
    neighbours: Vec<[u32; 3]>,
    /// Triangles around vertex v: `vertex_triangles[vertex_start[v]..vertex_start[v + 1]]`.
    vertex_start: Vec<u32>,
    vertex_triangles: Vec<u32>,
}

/// The plane of a triangle (unit normal and offset: points y of the plane have
/// `y . normal = offset`) and the lines of its edges within that plane (unit in-plane normals
/// pointing into the triangle, and offsets), for quick rejection and face tests.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TrianglePlanes {
    normal: DVec3,
    offset: f64,
    edge_normals: [DVec3; 3],
    edge_offsets: [f64; 3],
}

impl TrianglePlanes {
    /// The planes of the triangle with `corners` (counter-clockwise about `normal`).
    fn new(corners: [DVec3; 3], normal: DVec3) -> Self {
        let edge_normals = [0, 1, 2].map(|k| {
            normal
                .cross(corners[(k + 1) % 3] - corners[k])
                .normalize_or_zero()
        });
        Self {
            normal,
            offset: corners[0].dot(normal),
            edge_normals,
            edge_offsets: [0, 1, 2].map(|k| corners[k].dot(edge_normals[k])),
        }
    }
}

impl TriangleMesh {
    /// Builds and checks a mesh: merges vertices closer than 1e-9 of the mesh's size, then
    /// refuses non-finite coordinates, bad indices, zero-area triangles, edges shared by more than
    /// two triangles and inconsistent orientation, naming the triangles.
    pub fn new(
        vertices: Vec<DVec3>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<(Self, MeshReport), MeshError> {
        if triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        if let Some((vertex, &position)) = vertices
            .iter()
            .enumerate()
            .find(|(_, v)| !crate::math::is_finite(**v))
        {
            return Err(MeshError::NonFinite { vertex, position });
        }
        for (triangle, t) in triangles.iter().enumerate() {
            if let Some(&index) = t.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(MeshError::IndexOutOfRange {
                    triangle,
                    index,
                    count: vertices.len(),
                });
            }
        }
        let (vertices, remap) = merge_vertices(&vertices);
        let merged_vertices = remap.len() - vertices.len();
        let triangles: Vec<[u32; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| remap[i as usize]))
            .collect();
        let size = bounding_box(&vertices)
            .map_or(1.0, |(lo, hi)| (hi - lo).length().max(f64::MIN_POSITIVE));
        let mut normals = Vec::with_capacity(triangles.len());
        let mut degenerate = Vec::new();
        for (k, t) in triangles.iter().enumerate() {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            let cross = (b - a).cross(c - a);
            if cross.length() <= 1e-12 * size * size {
                degenerate.push(k);
            }
            normals.push(cross.normalize_or_zero());
        }
        if !degenerate.is_empty() {
            return Err(MeshError::Degenerate {
                triangles: degenerate,
            });
        }
        let (neighbours, open_edges) = edge_adjacency(&triangles)?;
        let mut vertex_start = vec![0u32; vertices.len() + 1];
        for t in &triangles {
            for &v in t {
                vertex_start[v as usize + 1] += 1;
            }
        }
        for v in 0..vertices.len() {
            vertex_start[v + 1] += vertex_start[v];
        }
        let mut cursor = vertex_start.clone();
        let mut vertex_triangles = vec![0u32; triangles.len() * 3];
        for (k, t) in triangles.iter().enumerate() {
            for &v in t {
                vertex_triangles[cursor[v as usize] as usize] = k as u32;
                cursor[v as usize] += 1;
            }
        }
        let corner_points: Vec<[DVec3; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| vertices[i as usize]))
            .collect();
        let planes = corner_points
            .iter()
            .zip(&normals)
            .map(|(&corners, &normal)| TrianglePlanes::new(corners, normal))
            .collect();
        let mesh = Self {
            vertices,
            triangles,
            normals,
            corner_points,
            planes,
            neighbours,
            vertex_start,
            vertex_triangles,
        };
        Ok((
            mesh,
            MeshReport {
                merged_vertices,
                open_edges: open_edges.len(),
                open_edge_triangles: {
                    let mut t = open_edges;
                    t.sort_unstable();
                    t.dedup();
                    t
                },
            },
        ))
    }

    /// The three corners of triangle `t`, m.
    #[inline]
    pub fn corners(&self, t: usize) -> [DVec3; 3] {
        self.corner_points[t]
    }

    /// The point of triangle `t` closest to `x`, its feature and its squared distance from `x`
    /// (m^2), when that distance is below `reach` (m); `None` when it is `reach` or more.
    ///
    /// Most triangles near a sphere are rejected, or found to have the closest point on the
    /// face, by four plane distances; only the rest need the full closest-point routine.
    #[inline(always)]
    pub fn closest_within(&self, t: usize, x: DVec3, reach: f64) -> Option<(DVec3, Feature, f64)> {
        let planes = &self.planes[t];
        let height = x.dot(planes.normal) - planes.offset;
        if height.abs() >= reach {
            return None;
        }
        // Distances of x inside each edge's line (in-plane, positive towards the interior):
        // the triangle lies inside every one, so x a reach or more outside one is out of reach.
        // (Written out: an array map over the three edges compiles to a loop here.)
        let [m0, m1, m2] = planes.edge_normals;
        let [o0, o1, o2] = planes.edge_offsets;
        let (d0, d1, d2) = (x.dot(m0) - o0, x.dot(m1) - o1, x.dot(m2) - o2);
        if d0.min(d1).min(d2) <= -reach {
            return None;
        }
        // Strictly inside every edge: the face region. A point on an edge line (as a sphere
        // exactly over a shared edge) is left to the full routine, which gives both triangles
        // the edge, so that the edge rule counts it once.
        if d0 > 0.0 && d1 > 0.0 && d2 > 0.0 {
            return Some((x - height * planes.normal, Feature::Face, height * height));
        }
        let [a, b, c] = self.corner_points[t];
        let (point, feature) = closest_point_on_triangle(x, a, b, c);
        let distance_sq = point.distance_squared(x);
        (distance_sq < reach * reach).then_some((point, feature, distance_sq))
    }

    /// The triangle across edge `k` of triangle `t`, if the edge is not open.
    #[inline]
    pub fn neighbour(&self, t: usize, k: usize) -> Option<usize> {
        let n = self.neighbours[t][k];
        (n != NONE).then_some(n as usize)
    }

    /// The triangles around vertex `v`.
    #[inline]
    pub fn triangles_at(&self, v: u32) -> &[u32] {
        &self.vertex_triangles
            [self.vertex_start[v as usize] as usize..self.vertex_start[v as usize + 1] as usize]
    }

    /// Lower and upper corners of the mesh's bounding box, m.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        bounding_box(&self.vertices).unwrap_or((DVec3::ZERO, DVec3::ZERO))
    }

    /// Total area, m^2.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }
}

fn bounding_box(points: &[DVec3]) -> Option<(DVec3, DVec3)> {
    let first = *points.first()?;
    Some(
        points
            .iter()
            .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
    )
}

/// Merges vertices closer than 1e-9 of the bounding-box diagonal; returns the kept vertices and
/// the new index of every old one.
fn merge_vertices(vertices: &[DVec3]) -> (Vec<DVec3>, Vec<u32>) {
    let size = bounding_box(vertices).map_or(1.0, |(lo, hi)| (hi - lo).length());
    let tolerance = (1e-9 * size).max(f64::MIN_POSITIVE);
    let key = |p: DVec3| (p / tolerance).round().as_i64vec3().to_array();
    let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let mut kept: Vec<DVec3> = Vec::new();
    let mut remap = Vec::with_capacity(vertices.len());
    for &p in vertices {
        let [x, y, z] = key(p);
        let mut found = None;
        'search: for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Some(list) = cells.get(&[x + dx, y + dy, z + dz])
                        && let Some(&k) = list
                            .iter()
                            .find(|&&k| kept[k as usize].distance(p) <= tolerance)
                    {
                        found = Some(k);
                        break 'search;
                    }
                }
            }
        }
        let index = found.unwrap_or_else(|| {
            kept.push(p);
            let k = (kept.len() - 1) as u32;
            cells.entry([x, y, z]).or_default().push(k);
            k
        });
        remap.push(index);
    }
    (kept, remap)
}

/// The neighbour across each edge, and the number of open edges; refuses non-manifold edges and
/// inconsistent orientation.
fn edge_adjacency(triangles: &[[u32; 3]]) -> Result<(Vec<[u32; 3]>, Vec<usize>), MeshError> {
    // Per edge (lower vertex, higher vertex): (triangle, edge index, runs low to high).
    type Sides = Vec<(usize, usize, bool)>;
    let mut edges: HashMap<(u32, u32), Sides> = HashMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            edges
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push((t, k, a < b));
        }
    }
    let mut neighbours = vec![[NONE; 3]; triangles.len()];
    let mut open = Vec::new();
    let mut keys: Vec<_> = edges.keys().copied().collect();
    keys.sort_unstable();
    for key in keys {
        let sides = &edges[&key];
        match sides.as_slice() {
            [(t, _, _)] => open.push(*t),
            [(t1, k1, f1), (t2, k2, f2)] => {
                if f1 == f2 {
                    return Err(MeshError::InconsistentOrientation {
                        triangles: (*t1.min(t2), *t1.max(t2)),
                    });
                }
                neighbours[*t1][*k1] = *t2 as u32;
                neighbours[*t2][*k2] = *t1 as u32;
            }
            _ => {
                return Err(MeshError::NonManifold {
                    edge: key,
                    triangles: sides.iter().map(|s| s.0).collect(),
                });
            }
        }
    }
    Ok((neighbours, open))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quick tests of `closest_within` (plane, edge lines, face region) agree with the full
    /// closest-point routine: same point, distance and feature, and a rejection exactly when the
    /// distance is the reach or more.
    #[test]
    fn quick_closest_point_agrees_with_the_full_routine() {
        let mut rng = crate::random::SplitMix64::new(7);
        // An equilateral, an obtuse and a thin triangle, in general position.
        let corners = [
            [
                DVec3::new(0.0, 0.0, 0.0),
                DVec3::new(1.0, 0.0, 0.0),
                DVec3::new(0.5, 0.866, 0.1),
            ],
            [
                DVec3::new(0.1, 0.2, 0.3),
                DVec3::new(1.4, 0.1, -0.2),
                DVec3::new(0.2, 0.35, 0.6),
            ],
            [
                DVec3::new(-0.3, 0.0, 0.2),
                DVec3::new(0.9, 0.05, 0.1),
                DVec3::new(0.4, 0.09, 0.25),
            ],
        ];
        let (mut faces, mut rejected) = (0, 0);
        for tri in corners {
            let mesh = TriangleMesh::new(tri.to_vec(), vec![[0, 1, 2]]).unwrap().0;
            let [a, b, c] = tri;
            for _ in 0..20_000 {
                let x = DVec3::new(
                    rng.range(-0.6, 1.6),
                    rng.range(-0.6, 1.2),
                    rng.range(-0.6, 0.8),
                );
                let reach = rng.range(0.01, 0.5);
                let (point, feature) = closest_point_on_triangle(x, a, b, c);
                let distance_sq = point.distance_squared(x);
                match mesh.closest_within(0, x, reach) {
                    None => {
                        assert!(distance_sq.sqrt() >= reach - 1e-12, "{x} {reach}");
                        rejected += 1;
                    }
                    Some((q, f, d)) => {
                        assert!(distance_sq.sqrt() < reach + 1e-12, "{x} {reach}");
                        assert!((q - point).length() < 1e-12, "{x}: {q} against {point}");
                        assert!((d - distance_sq).abs() < 1e-12, "{x}");
                        // (Random points never land on a region boundary.)
                        assert_eq!(f, feature, "{x}");
                        faces += usize::from(f == Feature::Face);
                    }
                }
            }
        }
        // Both paths were exercised.
        assert!(
            faces > 1_000 && rejected > 1_000,
            "{faces} faces, {rejected} rejected"
        );
    }

    #[test]
    fn mesh_checks_name_the_triangles() {
        let v = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)];
        let flipped = TriangleMesh::new(v.clone(), vec![[0, 1, 2], [1, 2, 3]]);
        assert_eq!(
            flipped.unwrap_err(),
            MeshError::InconsistentOrientation { triangles: (0, 1) }
        );
        let flat = TriangleMesh::new(v.clone(), vec![[0, 1, 1]]);
        assert_eq!(
            flat.unwrap_err(),
            MeshError::Degenerate { triangles: vec![0] }
        );
        let nan = TriangleMesh::new(
            vec![DVec3::splat(f64::NAN), DVec3::X, DVec3::Y],
            vec![[0, 1, 2]],
        );
        assert!(matches!(
            nan.unwrap_err(),
            MeshError::NonFinite { vertex: 0, .. }
        ));
        let out = TriangleMesh::new(v.clone(), vec![[0, 1, 7]]);
        assert!(matches!(
            out.unwrap_err(),
            MeshError::IndexOutOfRange {
                triangle: 0,
                index: 7,
                ..
            }
        ));
        let (ok, report) = TriangleMesh::new(
            vec![
                DVec3::ZERO,
                DVec3::X,
                DVec3::Y,
                DVec3::X,
                DVec3::new(1.0, 1.0, 0.0),
                DVec3::Y,
            ],
            vec![[0, 1, 2], [3, 4, 5]],
        )
        .unwrap();
        assert_eq!(
            report,
            MeshReport {
                merged_vertices: 2,
                open_edges: 4,
                open_edge_triangles: vec![0, 1],
            }
        );
        assert_eq!(ok.neighbour(0, 1), Some(1));
    }
}
