//! Per particle, the mesh triangles within reach: a Verlet list of triangles.
//!
//! Built at each mesh proximity check from the meshes' triangle grids, it lists for every
//! particle the triangles (of every mesh) closer to its surface than `reach`. While no particle
//! and no mesh point has moved more than half of `reach` since the build, every triangle a
//! sphere touches is in its list, so the contact stage reads the list instead of a grid cell:
//! no frame change and no cell lookup for a particle near no mesh, and only the few triangles
//! actually near a sphere for one that is (a cell of a finely tessellated mesh lists dozens).

use crate::math::DVec3;
use crate::wall::MeshWall;
use rayon::prelude::*;

/// Particles per block of the list; the blocks are built in parallel and kept between builds,
/// so that a rebuild reuses their memory.
const BLOCK: usize = 256;

/// The list: for particle p, entries `start[k]..start[k + 1]` of its block (k = p mod
/// `BLOCK`), sorted by mesh and then by triangle.
#[derive(Debug, Clone, Default)]
pub struct TriangleList {
    blocks: Vec<Block>,
    particles: usize,
}

/// The entries of `BLOCK` consecutive particles.
#[derive(Debug, Clone, Default)]
struct Block {
    start: Vec<u32>,
    mesh: Vec<u32>,
    triangle: Vec<u32>,
}

impl TriangleList {
    /// Rebuilds the list for spheres at `positions` (m) with `radii` (m) and the `meshes` at
    /// their current poses: every triangle whose closest point is nearer than radius + `reach`
    /// (m) to a sphere's centre. A mesh without a grid contributes nothing.
    pub fn rebuild(&mut self, meshes: &[MeshWall], positions: &[DVec3], radii: &[f64], reach: f64) {
        let n = positions.len();
        self.particles = n;
        self.blocks.resize_with(n.div_ceil(BLOCK), Block::default);
        self.blocks
            .par_iter_mut()
            .enumerate()
            .for_each(|(b, block)| {
                block.start.clear();
                block.mesh.clear();
                block.triangle.clear();
                block.start.push(0);
                for p in b * BLOCK..((b + 1) * BLOCK).min(n) {
                    let limit = radii[p] + reach;
                    for (m, wall) in meshes.iter().enumerate() {
                        let Some(grid) = &wall.grid else { continue };
                        let y = wall.to_mesh_frame(positions[p]);
                        for &t in grid.near(y) {
                            if wall.mesh.closest_within(t as usize, y, limit).is_some() {
                                block.mesh.push(m as u32);
                                block.triangle.push(t);
                            }
                        }
                    }
                    block.start.push(block.triangle.len() as u32);
                }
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
