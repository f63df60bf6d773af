//! Criterion benchmarks of the step's team of threads (`team::Team`): the time of one job of
//! eight tasks (the chunks of the EN 15051 pellet test's 1 668 spheres, `pipeline::step::Chunks`),
//! with empty tasks (what the team itself costs per job) and with tasks of about a microsecond
//! of arithmetic each, on one and on two threads. The step runs three such jobs.

use criterion::{Criterion, criterion_group, criterion_main};
use dustsim_core::team::Team;
use std::hint::black_box;

/// About a microsecond of dependent floating-point work.
fn work(k: usize) -> f64 {
    let mut x = k as f64 + 1.0;
    for _ in 0..800 {
        x = x * 0.999_999 + 1e-9;
    }
    x
}

fn team_job(c: &mut Criterion) {
    let mut group = c.benchmark_group("team-job-8-tasks");
    group.sample_size(50);
    for threads in [1, 2] {
        let team = Team::for_threads(threads);
        group.bench_function(format!("empty/{threads}-threads"), |b| {
            b.iter(|| {
                team.run(8, &|k| {
                    black_box(k);
                })
            })
        });
        group.bench_function(format!("1us-tasks/{threads}-threads"), |b| {
            b.iter(|| {
                team.run(8, &|k| {
                    black_box(work(k));
                })
            })
        });
    }
    group.finish();
}

criterion_group!(benches, team_job);
criterion_main!(benches);
