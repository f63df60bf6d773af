//! Neighbour search: a cell grid, a Verlet pair list with a skin, a Verlet list of mesh
//! triangles, and a brute-force oracle for tests.

pub mod brute_force;
pub mod cell_grid;
pub mod triangle_list;
pub mod verlet_list;

pub use cell_grid::CellGrid;
pub use triangle_list::TriangleList;
pub use verlet_list::VerletList;
