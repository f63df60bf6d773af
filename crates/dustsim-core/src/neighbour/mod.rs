//! Neighbour search: a cell grid, a Verlet pair list with a skin, and a brute-force oracle for
//! tests.

pub mod brute_force;
pub mod cell_grid;
pub mod verlet_list;

pub use cell_grid::CellGrid;
pub use verlet_list::VerletList;
