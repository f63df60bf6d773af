//! Hertz elastic head-on impact (Johnson 1985), sphere-sphere and sphere-wall:
//! d_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), F_max = (4/3) E* sqrt(R*) d_max^(3/2),
//! t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5). Tolerance: 1 % on each (and e = 1 within 1e-4).

use dustsim_validation::impact::hertz_impact;

#[test]
fn sphere_sphere_impact_matches_hertz() {
    let report = hertz_impact(false);
    assert!(report.passes(), "{:#?}", report.failures());
}

#[test]
fn sphere_wall_impact_matches_hertz() {
    let report = hertz_impact(true);
    assert!(report.passes(), "{:#?}", report.failures());
}
