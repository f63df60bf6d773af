//! Elastic frictionless gas in a closed box: total energy (kinetic plus Hertz elastic energy
//! (8/15) E* sqrt(R*) d^(5/2)) deviates from its initial value by less than 0.1 % over
//! 100 000 steps.

use dustsim_validation::energy::elastic_gas;

#[test]
fn elastic_gas_conserves_energy() {
    let report = elastic_gas();
    assert!(report.passes(), "{:#?}", report.failures());
}
