//! Poured pellets (issue test 5): 2 000 pellet-4s and 2 000 pellet-1s poured into a cylinder come
//! to rest, none leaves it, and the core's solid fraction is that of a random loose packing; the
//! bulk densities are printed beside the seed's 560 kg/m^3 (docs/validation.md).

use dustsim_validation::poured_pellets::poured_pellets;

#[test]
fn poured_pellets_settle_inside_with_random_loose_packing() {
    let report = poured_pellets(2000, 1);
    println!("{}", report.description);
    assert!(report.passes(), "{:#?}", report.failures());
}
