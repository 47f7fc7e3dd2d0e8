//! The full recompute (decoupling, roots, events, clocks, approximations, exact
//! integral) of the 3-DOF Table 1 u scenario, M_w row (i), at 2k, 20k and 200k
//! samples: the cost should be linear in the samples.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use vtol_transition::analysis::solve;
use vtol_transition::scenario::Scenario;

/// The allocator of the `vtol` binary (see its main.rs), so the numbers agree.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn recompute(c: &mut Criterion) {
    let text = include_str!("../assets/scenarios/table1-3dof-u-mw1.toml");
    let base = Scenario::from_toml_str(text, "table1-3dof-u-mw1.toml").expect("valid");
    let mut group = c.benchmark_group("recompute_3dof_u_mw1");
    for samples in [2001usize, 20_001, 200_001] {
        let mut s = base.clone();
        s.time.samples = samples;
        group.sample_size(if samples > 100_000 { 10 } else { 30 });
        group.bench_with_input(BenchmarkId::from_parameter(samples), &s, |b, s| {
            b.iter(|| black_box(solve(black_box(s)).expect("solves")))
        });
    }
    group.finish();
}

criterion_group!(benches, recompute);
criterion_main!(benches);
