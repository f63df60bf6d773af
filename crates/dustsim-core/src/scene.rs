//! Ready-made scenes shared by the validation cases, the tests and the benchmarks.
