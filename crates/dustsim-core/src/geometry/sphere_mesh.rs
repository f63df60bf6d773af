//! Sphere-mesh contact: which contacts a sphere has with a triangle mesh (exactly one per
//! touched surface patch), which remembered contact each one continues, and what the fixed
//! limits of that search drop.
//!
//! Contact rule: for every triangle near the sphere, the closest point and its feature (face,
//! edge, vertex) are found. A face contact always counts. An edge contact counts only when the
//! triangle across that edge also finds its closest point on the same edge (the sphere is in the
//! edge's own region: a convex edge), and then once; a vertex contact counts only when every
//! triangle around the vertex finds its closest point at that vertex, and then once. So a sphere
//! on coplanar triangles gets one contact wherever it sits (face, edge or vertex), a sphere on a
//! convex edge or tip gets one, and a sphere in a concave corner gets one from each face.
//!
//! Memory: each particle remembers up to [`MESH_SLOTS`] mesh contacts ([`MeshSlot`]: the mesh,
//! the contact normal in the mesh frame and the law's history). A new contact continues the
//! remembered contact with the same mesh whose normal is closest to its own, within 60 degrees
//! ([`continued_contact`]), so that history survives the contact moving onto the next triangle.
//!
//! Limits: a search keeps at most [`MAX_CANDIDATES`] triangles within reach (the nearest) and
//! [`MAX_MESH_CONTACTS`] contacts per mesh, and a particle at most [`MESH_SLOTS`] contacts over
//! all meshes. What each limit drops is counted ([`DroppedContacts`]), never silently lost.

use crate::geometry::sphere_triangle::Feature;
use crate::math::DVec3;
use crate::wall::mesh::TriangleMesh;

/// Most triangles within reach one sphere search keeps (the nearest; more are dropped and
/// counted in [`DroppedContacts::triangle_candidates`]).
pub const MAX_CANDIDATES: usize = 48;
/// Most contacts one sphere can have with one mesh (more are dropped and counted in
/// [`DroppedContacts::contacts_per_mesh`]).
pub const MAX_MESH_CONTACTS: usize = 4;
/// Mesh contacts remembered per particle, over all meshes (more are dropped and counted in
/// [`DroppedContacts::contacts_per_particle`]).
pub const MESH_SLOTS: usize = 6;

/// The contacts the fixed limits of the sphere-mesh contact search dropped, by limit (counts,
/// dimensionless). A dropped contact exerts no force and keeps no history.
///
/// Aligned to a cache line (64 bytes), as [`crate::wall::WallLoad`]: the chunks of the
/// per-particle stage write theirs side by side, and two threads' entries on one line would
/// pass it between their cores at every step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[repr(align(64))]
pub struct DroppedContacts {
    /// Contacts lost because more triangles were within reach of a sphere than the
    /// [`MAX_CANDIDATES`] a search keeps (the farthest are dropped): the contacts the rule
    /// finds among all triangles within reach less those it finds among the kept ones (at the
    /// centre of a fan the face under the sphere is kept, and nothing is lost).
    pub triangle_candidates: u64,
    /// Contacts of a sphere with one mesh beyond [`MAX_MESH_CONTACTS`].
    pub contacts_per_mesh: u64,
    /// Contacts of a particle over all meshes beyond [`MESH_SLOTS`].
    pub contacts_per_particle: u64,
}

impl DroppedContacts {
    /// The sum over the limits.
    #[inline]
    pub fn total(&self) -> u64 {
        self.triangle_candidates + self.contacts_per_mesh + self.contacts_per_particle
    }

    /// Adds another count, limit by limit.
    #[inline]
    pub fn add(&mut self, other: &DroppedContacts) {
        self.triangle_candidates += other.triangle_candidates;
        self.contacts_per_mesh += other.contacts_per_mesh;
        self.contacts_per_particle += other.contacts_per_particle;
    }
}

/// One sphere-mesh contact, in the mesh's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshContact {
    /// The closest point on the mesh, m.
    pub point: DVec3,
    /// Unit normal from the mesh to the sphere's centre.
    pub normal: DVec3,
    /// Distance from the point to the sphere's centre, m.
    pub distance: f64,
}

/// A triangle within reach of a sphere: its index, closest point, the feature that point lies
/// on, and the squared distance to the sphere's centre (m^2).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    triangle: u32,
    point: DVec3,
    feature: Feature,
    distance_sq: f64,
}

/// Working storage of [`sphere_mesh_contacts`]: the candidate triangles and the contacts found,
/// and what the searches with it dropped so far. Made once and reused for many spheres, so that
/// a search does not clear kilobytes of candidate slots it will not use.
#[derive(Debug, Clone)]
pub struct MeshSearch {
    candidates: [Candidate; MAX_CANDIDATES],
    contacts: [MeshContact; MAX_MESH_CONTACTS],
    dropped: DroppedContacts,
}

impl Default for MeshSearch {
    fn default() -> Self {
        Self {
            candidates: [Candidate {
                triangle: 0,
                point: DVec3::ZERO,
                feature: Feature::Face,
                distance_sq: 0.0,
            }; MAX_CANDIDATES],
            contacts: [MeshContact {
                point: DVec3::ZERO,
                normal: DVec3::ZERO,
                distance: 0.0,
            }; MAX_MESH_CONTACTS],
            dropped: DroppedContacts::default(),
        }
    }
}

impl MeshSearch {
    /// The contacts the searches with this storage dropped since it was made or last taken
    /// from (to the candidate and the per-mesh limits; the per-particle limit is the caller's).
    pub fn dropped(&self) -> DroppedContacts {
        self.dropped
    }

    /// [`Self::dropped`], and sets the count back to zero.
    pub fn take_dropped(&mut self) -> DroppedContacts {
        std::mem::take(&mut self.dropped)
    }
}

/// The contacts of a sphere at `x` (mesh frame, m) of `radius` (m) with the mesh, by the rule in
/// the module documentation (at most [`MAX_MESH_CONTACTS`]), found among `triangles` (indices in
/// ascending order, including every triangle closer to `x` than `radius`: a cell of a
/// [`TriangleGrid`](crate::wall::mesh::TriangleGrid) whose margin is at least the radius, or a
/// particle's [`TriangleList`](crate::neighbour::TriangleList) entries) with the working storage
/// `search`, which also counts what the limits dropped.
#[inline(always)]
pub fn sphere_mesh_contacts<'s>(
    mesh: &TriangleMesh,
    triangles: &[u32],
    x: DVec3,
    radius: f64,
    search: &'s mut MeshSearch,
) -> &'s [MeshContact] {
    let MeshSearch {
        candidates,
        contacts,
        dropped,
    } = search;
    let mut n = 0;
    let mut overflowed = false;
    for &t in triangles {
        let Some((point, feature, distance_sq)) = mesh.closest_within(t as usize, x, radius) else {
            continue;
        };
        let candidate = Candidate {
            triangle: t,
            point,
            feature,
            distance_sq,
        };
        if n < MAX_CANDIDATES {
            candidates[n] = candidate;
            n += 1;
        } else {
            // More triangles within reach than the list holds (the centre of a fan, where many
            // triangles meet): keep the nearest, so that the face under the sphere is never
            // the one dropped. (The contacts this loses are counted below.)
            overflowed = true;
            let farthest = (0..n)
                .max_by(|&i, &j| {
                    candidates[i]
                        .distance_sq
                        .total_cmp(&candidates[j].distance_sq)
                })
                .expect("the list is full");
            if distance_sq < candidates[farthest].distance_sq {
                candidates[farthest] = candidate;
            }
        }
    }
    let candidates = &candidates[..n];
    let feature_of = |t: usize| {
        candidates
            .iter()
            .find(|c| c.triangle as usize == t)
            .map(|c| c.feature)
    };
    let mut count = 0;
    let mut accepted_count = 0u64;
    for &Candidate {
        triangle,
        point,
        feature,
        distance_sq,
    } in candidates
    {
        let t = triangle as usize;
        if !accepted(mesh, t, feature, feature_of) {
            continue;
        }
        accepted_count += 1;
        if count == MAX_MESH_CONTACTS {
            dropped.contacts_per_mesh += 1;
            continue;
        }
        let distance = distance_sq.sqrt();
        let normal = if distance > 0.0 {
            (x - point) * (1.0 / distance)
        } else {
            mesh.normals[t]
        };
        contacts[count] = MeshContact {
            point,
            normal,
            distance,
        };
        count += 1;
    }
    if overflowed {
        // Rare (the centre of a fan, a mesh finer than the spheres): the rule again over every
        // triangle within reach, to count the contacts the full list lost. Dropping a triangle
        // never adds a contact, so the difference is what was lost.
        dropped.triangle_candidates +=
            contacts_without_limit(mesh, triangles, x, radius).saturating_sub(accepted_count);
    }
    &contacts[..count]
}

/// Whether the closest point of triangle `t`, on `feature`, is a contact by the rule in the
/// module documentation, given the feature each other triangle within reach finds
/// (`feature_of`: `None` for a triangle out of reach).
#[inline(always)]
fn accepted(
    mesh: &TriangleMesh,
    t: usize,
    feature: Feature,
    feature_of: impl Fn(usize) -> Option<Feature>,
) -> bool {
    match feature {
        Feature::Face => true,
        Feature::Edge(e) => match mesh.neighbour(t, e as usize) {
            None => true,
            Some(u) => {
                // The neighbour must find its closest point on the same edge; count it once,
                // from the triangle with the lower index.
                let shared = mesh.triangles[t][e as usize];
                let on_same_edge = match feature_of(u) {
                    Some(Feature::Edge(f)) => {
                        let ends = [
                            mesh.triangles[u][f as usize],
                            mesh.triangles[u][(f as usize + 1) % 3],
                        ];
                        ends.contains(&shared)
                            && ends.contains(&mesh.triangles[t][(e as usize + 1) % 3])
                    }
                    _ => false,
                };
                on_same_edge && t < u
            }
        },
        Feature::Vertex(v) => {
            let vertex = mesh.triangles[t][v as usize];
            let around = mesh.triangles_at(vertex);
            let all_at_vertex = around.iter().all(|&u| match feature_of(u as usize) {
                Some(Feature::Vertex(w)) => mesh.triangles[u as usize][w as usize] == vertex,
                _ => false,
            });
            all_at_vertex && around.iter().all(|&u| u as usize >= t)
        }
    }
}

/// The number of contacts the rule finds for a sphere at `x` (m) of `radius` (m) among every
/// triangle of `triangles` (ascending) within reach, with no limit on candidates or contacts.
/// Recomputes each neighbour's closest point instead of storing them: for counting only.
#[cold]
fn contacts_without_limit(mesh: &TriangleMesh, triangles: &[u32], x: DVec3, radius: f64) -> u64 {
    let feature_of = |u: usize| {
        triangles.binary_search(&(u as u32)).ok()?;
        mesh.closest_within(u, x, radius).map(|(_, f, _)| f)
    };
    triangles
        .iter()
        .filter(|&&t| {
            mesh.closest_within(t as usize, x, radius)
                .is_some_and(|(_, f, _)| accepted(mesh, t as usize, f, feature_of))
        })
        .count() as u64
}

/// The memory of one sphere-mesh contact of a particle: which mesh, the contact normal in the
/// mesh frame (to recognise the same contact next step, even on the next triangle), and the
/// contact law's history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshSlot<H> {
    /// Mesh index, or `u32::MAX` when the slot is free.
    pub mesh: u32,
    /// Contact normal in the mesh frame (unit).
    pub normal: DVec3,
    /// Contact history.
    pub history: H,
}

impl<H: Default> Default for MeshSlot<H> {
    fn default() -> Self {
        Self {
            mesh: u32::MAX,
            normal: DVec3::ZERO,
            history: H::default(),
        }
    }
}

/// The remembered contact (index into `remembered`) that a new contact with mesh `mesh` and
/// unit `normal` (mesh frame) continues: the one with the same mesh whose normal is closest,
/// if within 60 degrees (cosine above 0.5); the first such on a tie.
#[inline]
pub fn continued_contact<H>(remembered: &[MeshSlot<H>], mesh: u32, normal: DVec3) -> Option<usize> {
    let mut best = 0.5;
    let mut best_slot = None;
    for (s, old) in remembered.iter().enumerate() {
        let alignment = old.normal.dot(normal);
        if old.mesh == mesh && alignment > best {
            best = alignment;
            best_slot = Some(s);
        }
    }
    best_slot
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wall::mesh::TriangleGrid;

    /// A square [0, side]^2 in the plane z = 0 split into `n` x `n` cells of two triangles each,
    /// normal +z.
    fn square(n: usize, side: f64) -> TriangleMesh {
        let mut vertices = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                vertices.push(DVec3::new(
                    side * i as f64 / n as f64,
                    side * j as f64 / n as f64,
                    0.0,
                ));
            }
        }
        let at = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        TriangleMesh::new(vertices, triangles).unwrap().0
    }

    fn search_at(mesh: &TriangleMesh, x: DVec3, r: f64) -> (Vec<MeshContact>, DroppedContacts) {
        let grid = TriangleGrid::new(mesh, 2.0 * r, r);
        let mut search = MeshSearch::default();
        let contacts = sphere_mesh_contacts(mesh, grid.near(x), x, r, &mut search).to_vec();
        (contacts, search.take_dropped())
    }

    #[test]
    fn one_contact_on_face_edge_and_vertex_of_coplanar_triangles() {
        let mesh = square(4, 1.0);
        for (x, y) in [
            (0.3, 0.1),
            (0.25, 0.1),
            (0.25, 0.25),
            (0.5, 0.5),
            (0.1, 0.1),
            (0.3, 0.3),
        ] {
            let (c, dropped) = search_at(&mesh, DVec3::new(x, y, 0.05), 0.06);
            assert_eq!(c.len(), 1, "at ({x}, {y}): {c:?}");
            assert!((c[0].normal - DVec3::Z).length() < 1e-12);
            assert!((c[0].distance - 0.05).abs() < 1e-15);
            assert_eq!(dropped, DroppedContacts::default());
        }
    }

    /// A flat fan of `n` triangles around the origin in the plane z = 0 (normal +z).
    fn fan(n: usize) -> TriangleMesh {
        let mut vertices = vec![DVec3::ZERO];
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            vertices.push(DVec3::new(a.cos(), a.sin(), 0.0));
        }
        let triangles = (0..n as u32)
            .map(|k| [0, 1 + k, 1 + (k + 1) % n as u32])
            .collect();
        TriangleMesh::new(vertices, triangles).unwrap().0
    }

    #[test]
    fn candidates_beyond_the_limit_are_counted() {
        // 48 triangles around a vertex: every one is a candidate, nothing dropped, one contact.
        let (c, dropped) = search_at(&fan(MAX_CANDIDATES), DVec3::new(0.0, 0.0, 0.05), 0.06);
        assert_eq!((c.len(), dropped.total()), (1, 0), "{c:?} {dropped:?}");
        // 60: twelve are dropped, and with them the vertex contact (the vertex rule no longer
        // sees every triangle around the vertex): one contact lost.
        let (c, dropped) = search_at(&fan(60), DVec3::new(0.0, 0.0, 0.05), 0.06);
        assert_eq!(c.len(), 0, "{c:?}");
        assert_eq!(
            dropped,
            DroppedContacts {
                triangle_candidates: 1,
                ..Default::default()
            }
        );
        // Off the centre, over one face: the face is kept, nothing is lost.
        let (c, dropped) = search_at(&fan(60), DVec3::new(0.004, 0.0003, 0.05), 0.06);
        assert_eq!((c.len(), dropped.total()), (1, 0), "{c:?} {dropped:?}");
    }

    /// Six separate triangles facing the origin from +-x, +-y, +-z at distance `d`.
    fn box_of_faces(d: f64) -> TriangleMesh {
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
            for sign in [1.0, -1.0] {
                let n = axis * sign;
                let (u, v) = n.any_orthonormal_pair();
                let c = n * d;
                let k = vertices.len() as u32;
                vertices.extend([c - 0.5 * u - 0.5 * v, c + u, c + v - 0.5 * u]);
                // Counter-clockwise seen from the origin (the normal points to -n).
                let tri = [k, k + 1, k + 2];
                let corners = tri.map(|i| vertices[i as usize]);
                let normal = (corners[1] - corners[0]).cross(corners[2] - corners[0]);
                triangles.push(if normal.dot(n) < 0.0 {
                    tri
                } else {
                    [k, k + 2, k + 1]
                });
            }
        }
        TriangleMesh::new(vertices, triangles).unwrap().0
    }

    #[test]
    fn contacts_beyond_the_limit_are_counted() {
        let mesh = box_of_faces(0.9);
        let (c, dropped) = search_at(&mesh, DVec3::ZERO, 1.0);
        assert_eq!(c.len(), MAX_MESH_CONTACTS);
        assert_eq!(
            dropped,
            DroppedContacts {
                contacts_per_mesh: 6 - MAX_MESH_CONTACTS as u64,
                ..Default::default()
            }
        );
        // Five faces in reach: one dropped.
        let (c, dropped) = search_at(&mesh, DVec3::new(0.0, 0.0, 0.05), 0.92);
        assert_eq!((c.len(), dropped.contacts_per_mesh), (4, 1), "{c:?}");
        // Three faces in reach: nothing dropped.
        let (c, dropped) = search_at(&mesh, DVec3::splat(0.05), 0.9);
        assert_eq!((c.len(), dropped.total()), (3, 0), "{c:?}");
    }

    #[test]
    fn a_contact_continues_the_closest_remembered_normal() {
        let slot = |mesh: u32, normal: DVec3| MeshSlot {
            mesh,
            normal: normal.normalize(),
            history: 0u8,
        };
        let remembered = [
            slot(0, DVec3::new(1.0, 0.0, 1.0)),
            slot(1, DVec3::Z),
            slot(0, DVec3::new(0.0, 0.1, 1.0)),
        ];
        assert_eq!(continued_contact(&remembered, 0, DVec3::Z), Some(2));
        assert_eq!(continued_contact(&remembered, 1, DVec3::Z), Some(1));
        assert_eq!(continued_contact(&remembered, 0, -DVec3::Z), None);
        assert_eq!(continued_contact(&remembered, 2, DVec3::Z), None);
    }
}
