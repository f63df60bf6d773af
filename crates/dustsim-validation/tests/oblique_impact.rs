//! Chung and Ooi (2011) test 4, oblique impacts of an alumina sphere on an aluminium-alloy wall:
//! from 45 deg the rebound angular velocity w2 = 5 mu (1 + e) v_n / (2 R) and contact-point
//! velocity v_t2 = v_t1 - 3.5 mu (1 + e) v_n within 1 % (gross sliding); below, the contact-point
//! velocity never exceeds the incident one, reverses (negative) at intermediate angles, and the
//! angular velocity peaks between 20 and 40 deg.

use dustsim_validation::oblique::chung_ooi_oblique;

#[test]
fn oblique_impacts_follow_sliding_theory_and_the_published_trend() {
    let report = chung_ooi_oblique();
    assert!(report.passes(), "{:#?}", report.failures());
}
