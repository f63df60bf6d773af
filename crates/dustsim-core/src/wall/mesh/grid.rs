//! The triangle grid of a mesh: a static uniform grid in the mesh's own frame that lists, per
//! cell, the triangles near it, so that a sphere reads one cell to find every triangle within
//! the grid's margin. The mesh moves rigidly, so the grid is built once per mesh (and again
//! only when the particle sizes need a wider margin); the per-particle
//! [`TriangleList`](crate::neighbour::TriangleList) is rebuilt from it at each proximity check.
//!
//! It lives with the mesh (not in `neighbour`) because it is a property of one mesh in its own
//! frame, held by the [`MeshWall`](crate::wall::MeshWall), while `neighbour` holds the
//! structures rebuilt as the particles move.

use crate::math::DVec3;
use crate::wall::mesh::TriangleMesh;

/// A uniform grid over the mesh's bounding box listing the triangles near each cell, in the
/// mesh's own frame (the mesh moves rigidly, so the grid never needs rebuilding).
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleGrid {
    origin: DVec3,
    cell: f64,
    inverse_cell: f64,
    margin: f64,
    dims: [usize; 3],
    /// `dims` as floating-point numbers, for the range check of a cell coordinate.
    extent: DVec3,
    start: Vec<u32>,
    items: Vec<u32>,
}

/// Most cells a triangle grid may have.
const MAX_GRID_CELLS: f64 = 4.0e6;

impl TriangleGrid {
    /// A grid of cells at least `cell` (m) wide over the mesh's bounding box grown by `margin`
    /// (m), each listing the triangles whose bounding box, grown by `margin`, overlaps it.
    pub fn new(mesh: &TriangleMesh, cell: f64, margin: f64) -> Self {
        let margin = margin.max(0.0);
        let (lo, hi) = mesh.bounds();
        let origin = lo - DVec3::splat(margin);
        let extent = hi - lo + DVec3::splat(2.0 * margin);
        let mut cell = cell.max(1e-9 * extent.max_element()).max(f64::MIN_POSITIVE);
        let dims_for = |c: f64| {
            (extent / c)
                .ceil()
                .max(DVec3::ONE)
                .as_uvec3()
                .to_array()
                .map(|d| d as usize)
        };
        let mut dims = dims_for(cell);
        while dims.iter().map(|&d| d as f64).product::<f64>() > MAX_GRID_CELLS {
            cell *= 1.25;
            dims = dims_for(cell);
        }
        let n_cells = dims[0] * dims[1] * dims[2];
        let mut grid = Self {
            origin,
            cell,
            inverse_cell: 1.0 / cell,
            margin,
            dims,
            extent: DVec3::new(dims[0] as f64, dims[1] as f64, dims[2] as f64),
            start: vec![0; n_cells + 1],
            items: Vec::new(),
        };
        let ranges: Vec<[std::ops::RangeInclusive<usize>; 3]> = (0..mesh.triangles.len())
            .map(|t| {
                let c = mesh.corners(t);
                let tlo = c[0].min(c[1]).min(c[2]) - DVec3::splat(margin);
                let thi = c[0].max(c[1]).max(c[2]) + DVec3::splat(margin);
                grid.cell_range(tlo, thi)
            })
            .collect();
        for r in &ranges {
            for cell in cells_in(dims, r) {
                grid.start[cell + 1] += 1;
            }
        }
        for k in 0..n_cells {
            grid.start[k + 1] += grid.start[k];
        }
        let mut cursor = grid.start.clone();
        grid.items = vec![0; grid.start[n_cells] as usize];
        for (t, r) in ranges.iter().enumerate() {
            for cell in cells_in(dims, r) {
                grid.items[cursor[cell] as usize] = t as u32;
                cursor[cell] += 1;
            }
        }
        grid
    }

    fn cell_range(&self, lo: DVec3, hi: DVec3) -> [std::ops::RangeInclusive<usize>; 3] {
        let a = ((lo - self.origin) / self.cell).floor();
        let b = ((hi - self.origin) / self.cell).floor();
        let clamp = |v: f64, d: usize| (v.max(0.0) as usize).min(d - 1);
        [0, 1, 2].map(|k| clamp(a[k], self.dims[k])..=clamp(b[k], self.dims[k]))
    }

    /// The triangles listed in the cell of `x`: every triangle whose bounding box, grown by the
    /// grid's margin, contains `x`, so every triangle closer to `x` than the margin (each once).
    /// Empty when `x` is outside the grid.
    #[inline]
    pub fn near(&self, x: DVec3) -> &[u32] {
        // Truncation is the floor for the non-negative coordinates that remain (and NaN gives
        // zero, a valid cell: a non-finite state is reported by the step anyway).
        let c = (x - self.origin) * self.inverse_cell;
        if c.cmplt(DVec3::ZERO).any() || c.cmpge(self.extent).any() {
            return &[];
        }
        // In range, so the casts are exact truncations (casts to u32 are cheaper than to usize).
        let [i, j, k] = [
            c.x as u32 as usize,
            c.y as u32 as usize,
            c.z as u32 as usize,
        ];
        let cell = (k * self.dims[1] + j) * self.dims[0] + i;
        &self.items[self.start[cell] as usize..self.start[cell + 1] as usize]
    }

    /// Calls `visit` with the triangles listed in each cell that the box of half-width `range`
    /// (m) around `x` overlaps (a triangle may come in several). With those of the cell of
    /// `x`, they hold every triangle closer to `x` than the margin plus `range`: the point a
    /// margin short of the triangle on the way to it lies in one of the cells.
    pub fn for_each_cell_within(&self, x: DVec3, range: f64, mut visit: impl FnMut(&[u32])) {
        let (lo, hi) = (x - DVec3::splat(range), x + DVec3::splat(range));
        let (a, b) = (lo - self.origin, hi - self.origin);
        let size = self.extent * self.cell;
        // (A box wholly outside the grid holds no listed cell; nor does a non-finite one.)
        if !(b.cmpge(DVec3::ZERO).all() && a.cmplt(size).all()) {
            return;
        }
        for cell in cells_in(self.dims, &self.cell_range(lo, hi)) {
            visit(&self.items[self.start[cell] as usize..self.start[cell + 1] as usize]);
        }
    }

    /// The margin triangles were grown by when listed, m: the largest sphere radius the grid
    /// finds every contact for.
    pub fn margin(&self) -> f64 {
        self.margin
    }
}

/// The linear indices of the cells in the index ranges `r` of a grid of `dims` cells.
fn cells_in(
    dims: [usize; 3],
    r: &[std::ops::RangeInclusive<usize>; 3],
) -> impl Iterator<Item = usize> + use<> {
    let [rx, ry, rz] = r.clone();
    rz.flat_map(move |z| {
        let rx = rx.clone();
        ry.clone()
            .flat_map(move |y| rx.clone().map(move |x| (z * dims[1] + y) * dims[0] + x))
    })
}
