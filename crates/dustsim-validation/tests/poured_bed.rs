//! Poured bed: 2 000 frictional spheres poured into a cylinder come to rest (kinetic energy below
//! 1e-6 of the potential energy released), none leaves the container, and the solid fraction of
//! the core lies between 0.55 and 0.64.

use dustsim_validation::poured_bed::poured_bed;

#[test]
fn poured_bed_settles_inside_with_random_packing_fraction() {
    let report = poured_bed(2000, 1);
    assert!(report.passes(), "{:#?}", report.failures());
}
