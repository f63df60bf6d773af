//! A uniform grid of cubic cells over the particles' bounding box, filled by counting sort.
//!
//! Cells are at least `cell_size` wide, so that every pair closer than `cell_size` lies in the
//! same or adjacent cells. The grid never has more than [`CELLS_PER_PARTICLE`] cells per
//! particle: when the particles spread out further (one escaped far away), the cells grow
//! instead, so memory stays O(N) (4 bytes per cell).

use crate::math::DVec3;

/// Most cells per particle. A turning drum's charge is spread thinly over the drum (cascading
/// pellets above the bed): at the end of the EN 15051 pellet test the particles' bounding box
/// holds 36 cells of the least size per particle, and a cap of 4 made the cells 2.4 times
/// wider, with 74 particles visited per particle instead of 24.
pub const CELLS_PER_PARTICLE: usize = 64;

/// The particles near a point as at most nine runs of [`CellGrid::cell_particles`]: the
/// first `count` entries of `runs`, each a range [start, end).
#[derive(Debug, Clone, Copy)]
pub struct RunsNear {
    /// Start and end of each run.
    pub runs: [[u32; 2]; 9],
    /// Number of runs.
    pub count: usize,
}

impl RunsNear {
    /// The runs, as ranges.
    #[inline]
    pub fn ranges(&self) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        self.runs[..self.count]
            .iter()
            .map(|&[a, b]| a as usize..b as usize)
    }

    /// The number of particles in all runs.
    #[inline]
    pub fn len(&self) -> usize {
        self.runs[..self.count]
            .iter()
            .map(|&[a, b]| (b - a) as usize)
            .sum()
    }

    /// Whether the runs hold no particle.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The cell grid. Particles of a cell are listed in ascending index order.
#[derive(Debug, Clone, Default)]
pub struct CellGrid {
    origin: DVec3,
    cell_size: f64,
    dims: [usize; 3],
    cell_start: Vec<u32>,
    cell_particles: Vec<u32>,
    particle_cell: Vec<u32>,
}

impl CellGrid {
    /// Rebuilds the grid for `positions` with cells at least `min_cell_size` (m) wide.
    pub fn build(&mut self, positions: &[DVec3], min_cell_size: f64) {
        let n = positions.len();
        // NOTE: the bounds and the cell of each particle take a few nanoseconds per particle,
        // one thread's work even at a million particles (the pair search that follows is a
        // hundred times more); in parallel they cost a wake-up of the other threads at every
        // rebuild of a small system.
        let (lo, hi) = positions.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &x| {
                // Non-finite positions (a blown-up state, reported by the step) are kept out of
                // the bounds; they land in a corner cell.
                if crate::math::is_finite(x) {
                    (lo.min(x), hi.max(x))
                } else {
                    (lo, hi)
                }
            },
        );
        let (lo, hi) = if n == 0 {
            (DVec3::ZERO, DVec3::ZERO)
        } else {
            (lo, hi)
        };
        let extent = hi - lo;
        let max_cells = (CELLS_PER_PARTICLE * n).max(64) as f64;
        let mut cell = min_cell_size.max(1e-12);
        let dims_for = |cell: f64| {
            [
                (extent.x / cell).floor() as usize + 1,
                (extent.y / cell).floor() as usize + 1,
                (extent.z / cell).floor() as usize + 1,
            ]
        };
        let mut dims = dims_for(cell);
        while (dims[0] as f64) * (dims[1] as f64) * (dims[2] as f64) > max_cells {
            cell *= 1.25;
            dims = dims_for(cell);
        }
        self.origin = lo;
        self.cell_size = cell;
        self.dims = dims;
        let n_cells = dims[0] * dims[1] * dims[2];

        self.particle_cell.resize(n, 0);
        let inv = 1.0 / cell;
        for (c, &x) in self.particle_cell.iter_mut().zip(positions) {
            *c = linear_index(cell_coords(x, lo, inv, dims), dims) as u32;
        }

        // Counting sort: each cell's count, summed so that `cell_start[c]` is the end of cell
        // c; then the particles in descending order, each taking the last free place of its
        // cell, which leaves `cell_start[c]` at the cell's start (and each cell's particles in
        // ascending order) with no second array.
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        for &c in &self.particle_cell {
            self.cell_start[c as usize] += 1;
        }
        // (The running sum stays in a register: reading back the entry just written would
        // wait on the store, several cycles per cell, and a drum's grid has ~40 cells per
        // particle.)
        let mut end = 0;
        for entry in &mut self.cell_start {
            end += *entry;
            *entry = end;
        }
        self.cell_particles.resize(n, 0);
        for (p, &c) in self.particle_cell.iter().enumerate().rev() {
            let end = &mut self.cell_start[c as usize];
            *end -= 1;
            self.cell_particles[*end as usize] = p as u32;
        }
    }

    /// Calls `visit(j)` for every particle j in the cell of `x` and the 26 cells around it.
    #[inline]
    pub fn for_each_near(&self, x: DVec3, mut visit: impl FnMut(u32)) {
        let near = self.runs_near(x);
        for &[a, b] in &near.runs[..near.count] {
            for &j in &self.cell_particles[a as usize..b as usize] {
                visit(j);
            }
        }
    }

    /// Whether the cells of `a` and `b` (m) are the same or next to each other (within one
    /// along each axis): whether [`Self::runs_near`] of either visits the other's cell.
    #[inline]
    pub fn adjacent(&self, a: DVec3, b: DVec3) -> bool {
        let inv = 1.0 / self.cell_size;
        let (ca, cb) = (
            cell_coords(a, self.origin, inv, self.dims),
            cell_coords(b, self.origin, inv, self.dims),
        );
        (0..3).all(|k| ca[k].abs_diff(cb[k]) <= 1)
    }

    /// Calls `visit(j)` for every particle j in the cells that a ball of radius `range` (m)
    /// around `x` reaches (the cells of the box around it), row by row along x.
    pub fn for_each_within(&self, x: DVec3, range: f64, mut visit: impl FnMut(u32)) {
        if self.cell_particles.is_empty() {
            return;
        }
        let inv = 1.0 / self.cell_size;
        let lo = cell_coords(x - DVec3::splat(range), self.origin, inv, self.dims);
        let hi = cell_coords(x + DVec3::splat(range), self.origin, inv, self.dims);
        for cz in lo[2]..=hi[2] {
            for cy in lo[1]..=hi[1] {
                let row = linear_index([0, cy, cz], self.dims);
                let (a, b) = (
                    self.cell_start[row + lo[0]],
                    self.cell_start[row + hi[0] + 1],
                );
                for &j in &self.cell_particles[a as usize..b as usize] {
                    visit(j);
                }
            }
        }
    }

    /// The runs of particles that [`Self::for_each_near`] visits one by one (the particles of
    /// the three cells of one row along x, for each of the nine rows of the 27 cells), in the
    /// same order: `count` ranges of [`Self::cell_particles`] in `runs`.
    #[inline]
    pub fn runs_near(&self, x: DVec3) -> RunsNear {
        let c = cell_coords(x, self.origin, 1.0 / self.cell_size, self.dims);
        let range = |k: usize, d: usize| k.saturating_sub(1)..=(k + 1).min(d - 1);
        // The three cells of a row along x are consecutive in the cell order, and so are their
        // particles: one run of `cell_particles` per row.
        let (first, last) = (c[0].saturating_sub(1), (c[0] + 1).min(self.dims[0] - 1));
        let mut near = RunsNear {
            runs: [[0; 2]; 9],
            count: 0,
        };
        for cz in range(c[2], self.dims[2]) {
            for cy in range(c[1], self.dims[1]) {
                let row = linear_index([0, cy, cz], self.dims);
                near.runs[near.count] = [
                    self.cell_start[row + first],
                    self.cell_start[row + last + 1],
                ];
                near.count += 1;
            }
        }
        near
    }

    /// Every particle, cell by cell (each cell's in ascending order); [`Self::runs_near`]
    /// gives ranges of it.
    pub fn cell_particles(&self) -> &[u32] {
        &self.cell_particles
    }

    /// Cell edge length actually used, m.
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }

    /// Number of cells along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }
}

#[inline]
fn cell_coords(x: DVec3, origin: DVec3, inv_cell: f64, dims: [usize; 3]) -> [usize; 3] {
    let r = (x - origin) * inv_cell;
    let clamp = |v: f64, d: usize| (v.max(0.0) as usize).min(d - 1);
    [
        clamp(r.x, dims[0]),
        clamp(r.y, dims[1]),
        clamp(r.z, dims[2]),
    ]
}

#[inline]
fn linear_index(c: [usize; 3], dims: [usize; 3]) -> usize {
    (c[2] * dims[1] + c[1]) * dims[0] + c[0]
}
