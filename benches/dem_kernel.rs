//! Criterion bench of the DEM kernel: 100 steps of a settled bed under the conventional law, on 1
//! and 2 threads. The quick bed keeps `cargo bench` short; `lugdem bench` measures the seed-size
//! bed that the LIGGGHTS comparison uses.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use lugdem::dem::{presets, ContactLaw};

fn kernel(c: &mut Criterion) {
    let mut spec = presets::bed("quick-standard").expect("preset");
    spec.world.contact.law = ContactLaw::Conventional;
    let (settled, _) = spec.prepare().expect("settles");
    let steps = 100u64;
    let mut group = c.benchmark_group("dem_kernel");
    group.throughput(Throughput::Elements(settled.discs().len() as u64 * steps));
    group.sample_size(20);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        group.bench_with_input(
            BenchmarkId::new("quick-standard-conventional", threads),
            &threads,
            |b, _| {
                b.iter_batched(
                    || settled.clone(),
                    |mut w| pool.install(|| w.run(steps)).expect("steps"),
                    criterion::BatchSize::LargeInput,
                )
            },
        );
    }
    group.finish();
}

criterion_group!(benches, kernel);
criterion_main!(benches);
