//! Restitution of a normal impact: both laws (Hertz with damping -2 sqrt(5/6) beta sqrt(S_n m*) v_n,
//! linear with C_n = 2 beta sqrt(m* k_n), beta = -ln e / sqrt(ln^2 e + pi^2)) recover
//! e in {0.1, 0.3, 0.5, 0.7, 0.9} within 1 %. Clipping the normal force at zero recovers a larger
//! e: for e = 0.5 about 0.55 (within 0.01).

use dustsim_validation::impact::{recovered_restitution, restitution_table};

#[test]
fn both_laws_recover_the_input_restitution() {
    let report = restitution_table();
    assert!(report.passes(), "{:#?}", report.failures());
}

#[test]
fn clipping_raises_restitution_of_one_half_to_about_0_55() {
    for linear in [false, true] {
        let e = recovered_restitution(linear, 0.5, true);
        assert!((e - 0.55).abs() < 0.01, "linear = {linear}: e = {e}");
    }
}
