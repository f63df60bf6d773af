//! Per particle, the mesh triangles within reach: a Verlet list of triangles.
//!
//! Built at each mesh proximity check from the meshes' triangle grids, it lists for every
//! particle the triangles (of every mesh) closer to its surface than `reach`. While no particle
//! and no mesh point has moved more than half of `reach` since the build, every triangle a
//! sphere touches is in its list, so the contact stage reads the list instead of a grid cell:
//! no frame change and no cell lookup for a particle near no mesh, and only the few triangles
//! actually near a sphere for one that is (a cell of a finely tessellated mesh lists dozens).

use crate::math::DVec3;
use crate::team::{Parts, Team};
use crate::wall::MeshWall;

/// Particles per block of the list; the blocks are built in parallel and kept between builds,
/// so that a rebuild reuses their memory.
const BLOCK: usize = 256;

/// The list: for particle p, entries `start[k]..start[k + 1]` of its block (k = p mod
/// `BLOCK`), sorted by mesh and then by triangle.
///
/// It also keeps, per particle, where the particle was at the build and how far its surface
/// then was from the nearest listed triangle (its gap), and how far the meshes may have moved
/// since: a particle that has moved less than its gap less that bound touches none of its
/// triangles ([`Self::out_of_reach`]), so the contact stage skips its mesh search.
#[derive(Debug, Clone, Default)]
pub struct TriangleList {
    blocks: Vec<Block>,
    particles: usize,
    mesh_moved: f64,
    builds: u64,
}

/// The entries of `BLOCK` consecutive particles.
#[derive(Debug, Clone, Default)]
struct Block {
    start: Vec<u32>,
    mesh: Vec<u32>,
    triangle: Vec<u32>,
    /// Per particle: its centre at the build, m.
    at: Vec<DVec3>,
    /// Per particle: the distance from its surface to the nearest listed triangle at the
    /// build (m, negative when touching; infinite when none is listed), less a margin far
    /// above the rounding of the distances.
    gap: Vec<f64>,
    /// Working storage of a build: the triangles of the cells around a particle that reaches
    /// beyond its grid's margin.
    around: Vec<u32>,
}

/// What the gaps are reduced by, m: far above the rounding of a distance computed in a frame
/// within a few metres of the origin (1e-16 relative), far below any particle's size.
const GAP_MARGIN: f64 = 1e-9;

impl TriangleList {
    /// Rebuilds the list for spheres at `positions` (m) with `radii` (m) and the `meshes` at
    /// their current poses: every triangle whose closest point is nearer than radius +
    /// `reach(p)` (m) to sphere p's centre. A mesh without a grid contributes nothing. A sphere
    /// whose radius plus reach is within a grid's margin reads the cell of its centre; one that
    /// reaches further reads the cells around it.
    #[allow(unsafe_code)] // each task takes its own block (see `Parts`)
    pub fn rebuild(
        &mut self,
        meshes: &[MeshWall],
        positions: &[DVec3],
        radii: &[f64],
        reach: impl Fn(usize) -> f64 + Sync,
    ) {
        let n = positions.len();
        self.particles = n;
        self.mesh_moved = 0.0;
        self.builds += 1;
        self.blocks.resize_with(n.div_ceil(BLOCK), Block::default);
        let blocks = Parts::new(&mut self.blocks);
        // The blocks are tasks of the step's team (as the Verlet list's chunks).
        Team::current().run(blocks.len(), &|b| {
            // SAFETY: task b takes block b only.
            let block = unsafe { blocks.one(b) };
            block.start.clear();
            block.mesh.clear();
            block.triangle.clear();
            block.at.clear();
            block.gap.clear();
            block.start.push(0);
            let mut around = std::mem::take(&mut block.around);
            for p in b * BLOCK..((b + 1) * BLOCK).min(n) {
                let limit = radii[p] + reach(p);
                let mut nearest_sq = f64::INFINITY;
                for (m, wall) in meshes.iter().enumerate() {
                    let Some(grid) = &wall.grid else { continue };
                    let y = wall.to_mesh_frame(positions[p]);
                    let beyond = limit - grid.margin();
                    let near = if beyond > 0.0 {
                        around.clear();
                        grid.for_each_cell_within(y, beyond, |t| around.extend_from_slice(t));
                        around.sort_unstable();
                        around.dedup();
                        &around[..]
                    } else {
                        grid.near(y)
                    };
                    for &t in near {
                        if let Some((_, _, d_sq)) = wall.mesh.closest_within(t as usize, y, limit) {
                            block.mesh.push(m as u32);
                            block.triangle.push(t);
                            nearest_sq = nearest_sq.min(d_sq);
                        }
                    }
                }
                block.start.push(block.triangle.len() as u32);
                block.at.push(positions[p]);
                block.gap.push(nearest_sq.sqrt() - radii[p] - GAP_MARGIN);
            }
            block.around = around;
        });
    }

    /// The entries of particle `p`: the meshes and the triangles (parallel slices, sorted by
    /// mesh, then triangle). Empty for a particle beyond the last build.
    #[inline(always)]
    pub fn of(&self, p: usize) -> (&[u32], &[u32]) {
        if p >= self.particles {
            return (&[], &[]);
        }
        let block = &self.blocks[p / BLOCK];
        let k = p % BLOCK;
        let range = block.start[k] as usize..block.start[k + 1] as usize;
        (&block.mesh[range.clone()], &block.triangle[range])
    }

    /// Records that no point of any mesh has moved more than `bound` (m) since the build.
    pub fn set_mesh_moved(&mut self, bound: f64) {
        self.mesh_moved = bound;
    }

    /// True when particle `p`, now at `x` (m), can touch none of its listed triangles: it has
    /// moved less than its gap at the build less the meshes' movement since (the distance to a
    /// triangle shrinks by at most the two movements). A particle beyond the last build is
    /// never out of reach.
    #[inline(always)]
    pub fn out_of_reach(&self, p: usize, x: DVec3) -> bool {
        if p >= self.particles {
            return false;
        }
        let block = &self.blocks[p / BLOCK];
        let k = p % BLOCK;
        let room = block.gap[k] - self.mesh_moved;
        room > 0.0 && x.distance_squared(block.at[k]) < room * room
    }

    /// Builds of the list so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// The number of (particle, triangle) entries over all particles.
    pub fn len(&self) -> usize {
        self.blocks.iter().map(|b| b.triangle.len()).sum()
    }

    /// True when no particle has a triangle in its list.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True when particle `p` has a triangle of mesh `m` in its list.
    #[inline]
    pub fn near_mesh(&self, p: usize, m: u32) -> bool {
        self.of(p).0.contains(&m)
    }
}

/// The runs of one mesh in a particle's entries: `(mesh, triangles)` in mesh order.
pub fn mesh_runs<'a>(
    meshes: &'a [u32],
    triangles: &'a [u32],
) -> impl Iterator<Item = (u32, &'a [u32])> + 'a {
    let mut k = 0;
    std::iter::from_fn(move || {
        let &m = meshes.get(k)?;
        let end = k + meshes[k..].iter().take_while(|&&n| n == m).count();
        let run = &triangles[k..end];
        k = end;
        Some((m, run))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wall::Motion;
    use crate::wall::mesh::{TriangleGrid, TriangleMesh};
    use std::sync::Arc;

    /// A square of two triangles in the plane z = 0, 0.1 m wide, with its grid.
    fn square() -> MeshWall {
        let vertices = vec![
            DVec3::new(-0.05, -0.05, 0.0),
            DVec3::new(0.05, -0.05, 0.0),
            DVec3::new(0.05, 0.05, 0.0),
            DVec3::new(-0.05, 0.05, 0.0),
        ];
        let (mesh, _) = TriangleMesh::new(vertices, vec![[0, 1, 2], [0, 2, 3]]).unwrap();
        let mut wall = MeshWall::new(Arc::new(mesh), Default::default(), Motion::Fixed);
        wall.grid = Some(TriangleGrid::new(&wall.mesh, 0.01, 0.01));
        wall
    }

    #[test]
    fn a_particle_is_out_of_reach_until_it_or_the_mesh_has_moved_its_gap() {
        let meshes = [square()];
        let (r, reach) = (0.002, 0.004);
        // The surface is 3 mm above the square: within reach (listed), 3 mm short of touching.
        let x = DVec3::new(0.002, 0.0, 0.005);
        let mut list = TriangleList::default();
        list.rebuild(&meshes, &[x], &[r], |_| reach);
        assert_eq!(list.of(0).1.len(), 2);
        assert!(list.out_of_reach(0, x));
        // 2.9 mm down (or sideways and down, less than the gap in all): still out of reach.
        assert!(list.out_of_reach(0, x - DVec3::new(0.0, 0.0, 0.0029)));
        assert!(list.out_of_reach(0, x + DVec3::new(0.002, 0.0, -0.002)));
        // 3 mm down it touches: no longer out of reach.
        assert!(!list.out_of_reach(0, x - DVec3::new(0.0, 0.0, 0.003)));
        // The meshes may have moved 1 mm: the room left is 2 mm.
        list.set_mesh_moved(0.001);
        assert!(list.out_of_reach(0, x - DVec3::new(0.0, 0.0, 0.0019)));
        assert!(!list.out_of_reach(0, x - DVec3::new(0.0, 0.0, 0.0021)));
        list.set_mesh_moved(0.003);
        assert!(!list.out_of_reach(0, x));
        // A rebuild starts again from no movement; a touching sphere is never out of reach,
        // nor is a particle the list was not built for.
        let touching = DVec3::new(0.002, 0.0, 0.0015);
        list.rebuild(&meshes, &[touching], &[r], |_| reach);
        assert!(!list.out_of_reach(0, touching));
        assert!(!list.out_of_reach(1, x));
    }

    /// A wavy sheet of 20 by 20 squares (800 triangles), 0.1 m wide, with a grid of 4 mm
    /// cells and a margin of 3 mm.
    fn sheet() -> MeshWall {
        let n = 20;
        let vertices: Vec<DVec3> = (0..=n)
            .flat_map(|i| (0..=n).map(move |j| (i, j)))
            .map(|(i, j)| {
                let (x, y) = (i as f64 * 0.005 - 0.05, j as f64 * 0.005 - 0.05);
                DVec3::new(x, y, 0.004 * (60.0 * x).sin() * (45.0 * y).cos())
            })
            .collect();
        let at = |i: usize, j: usize| (i * (n + 1) + j) as u32;
        let triangles: Vec<[u32; 3]> = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .flat_map(|(i, j)| {
                [
                    [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                    [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
                ]
            })
            .collect();
        let (mesh, _) = TriangleMesh::new(vertices, triangles).unwrap();
        let mut wall = MeshWall::new(Arc::new(mesh), Default::default(), Motion::Fixed);
        wall.grid = Some(TriangleGrid::new(&wall.mesh, 0.004, 0.003));
        wall
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Spheres whose radius plus reach is within the grid's margin and spheres that reach
        /// up to seven times beyond it list exactly the triangles a search over all triangles
        /// finds within their reach.
        #[test]
        fn a_particle_reaching_beyond_the_grids_margin_lists_every_triangle_in_reach(
            spheres in proptest::collection::vec(
                ((-0.06f64..0.06, -0.06f64..0.06, -0.02f64..0.02), 0.0005f64..0.001,
                 0.0f64..0.02), 1..40),
        ) {
            let meshes = [sheet()];
            let positions: Vec<DVec3> =
                spheres.iter().map(|((x, y, z), ..)| DVec3::new(*x, *y, *z)).collect();
            let radii: Vec<f64> = spheres.iter().map(|(_, r, _)| *r).collect();
            let reach: Vec<f64> = spheres.iter().map(|(.., reach)| *reach).collect();
            let mut list = TriangleList::default();
            list.rebuild(&meshes, &positions, &radii, |p| reach[p]);
            let mesh = &meshes[0].mesh;
            for (p, x) in positions.iter().enumerate() {
                let limit = radii[p] + reach[p];
                let expected: Vec<u32> = (0..mesh.triangles.len())
                    .filter(|&t| mesh.closest_within(t, *x, limit).is_some())
                    .map(|t| t as u32)
                    .collect();
                proptest::prop_assert_eq!(list.of(p).1, &expected[..], "particle {}", p);
            }
        }
    }

    #[test]
    fn runs_split_the_entries_by_mesh() {
        let meshes = [0, 0, 2, 2, 2, 5];
        let triangles = [3, 9, 1, 4, 7, 0];
        let runs: Vec<(u32, Vec<u32>)> = mesh_runs(&meshes, &triangles)
            .map(|(m, t)| (m, t.to_vec()))
            .collect();
        assert_eq!(
            runs,
            vec![(0, vec![3, 9]), (2, vec![1, 4, 7]), (5, vec![0])]
        );
        assert_eq!(mesh_runs(&[], &[]).count(), 0);
    }
}
