//! Criterion benchmarks of the engine: a whole time step of a settled bed of 10 000 spheres
//! (Hertz-Mindlin with the relative constant rolling torque), and one neighbour-list rebuild of it.
//! Throughput is reported in particle-steps (elements) per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dustsim_core::model::law::ContactLaw;
use dustsim_core::model::normal::Hertz;
use dustsim_core::model::rolling::RelativeConstantTorque;
use dustsim_core::model::tangential::Mindlin;
use dustsim_core::neighbour::VerletList;
use dustsim_core::neighbour::verlet_list::ExtraSkin;
use dustsim_core::pipeline::WorldSettings;
use dustsim_testers::scene::settled_bed;

type Law = ContactLaw<Hertz, Mindlin, RelativeConstantTorque>;

fn bed_step(c: &mut Criterion) {
    let mut world =
        settled_bed(Law::default(), 10_000, WorldSettings::default(), 0.08, 1).expect("bed builds");
    let n = world.particles().len();
    let mut group = c.benchmark_group("bed-10k");
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(20);
    group.bench_function("step", |b| b.iter(|| world.step().expect("finite")));
    let mut list = VerletList::new(0.5 * world.particles().max_radius());
    let mut pairs = Vec::new();
    group.bench_function("neighbour-rebuild", |b| {
        b.iter(|| {
            list.rebuild(
                world.particles().positions(),
                world.particles().radii(),
                world.particles().clumps(),
                ExtraSkin::None,
                &mut pairs,
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bed_step);
criterion_main!(benches);
