//! Validation cases: small simulations with analytic or published answers.
