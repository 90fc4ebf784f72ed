//! Criterion benchmarks of the performance issue (the `harness bench` command prints the same
//! quantities as one table, with the third-party masters and the goals; see BENCHMARKS.md).
//!
//!   cargo bench -p harness --bench vehicle -- --measurement-time 10
//!
//! Needs the packaged FMUs (`cargo xtask fmu`). The transit runs are 10 s simulated here (10 000
//! macro steps per iteration) to keep a criterion sample short; `harness bench` runs the 120 s.

use criterion::{Criterion, criterion_group, criterion_main};
use harness::bench::{DirectLoop, Monolithic, TrivialSlave, bench_system, load_system, repo_root};
use cosim::master::{Master, RunOptions};
use std::hint::black_box;

fn transit(c: &mut Criterion) {
    let builtin = bench_system("transit12.toml", Some(10.0)).expect("transit12.toml");
    let three = bench_system("transit12-fmu.toml", Some(10.0)).expect("transit12-fmu.toml");
    let mut g = c.benchmark_group("transit 12-DOF + suspension seat, 1 ms, 10 s, every step recorded");
    g.sample_size(10);
    // Load (unpack, dlopen, instantiate) outside the timing: a run is initialise + step + record.
    g.bench_function("master, built-in terrain", |b| {
        b.iter_batched(
            || Master::new(&builtin).unwrap(),
            |mut m| black_box(m.run(&RunOptions { progress: false }).unwrap()),
            criterion::BatchSize::PerIteration,
        )
    });
    g.bench_function("master, Terrain.fmu", |b| {
        b.iter_batched(
            || Master::new(&three).unwrap(),
            |mut m| black_box(m.run(&RunOptions { progress: false }).unwrap()),
            criterion::BatchSize::PerIteration,
        )
    });
    g.bench_function("minimal FMI loop, Terrain.fmu (time inside the FMUs)", |b| {
        b.iter_batched(
            || DirectLoop::new(&three).unwrap(),
            |mut d| black_box(d.run().unwrap()),
            criterion::BatchSize::PerIteration,
        )
    });
    g.bench_function("monolithic in-process, no FMI", |b| {
        b.iter_batched(
            || Monolithic::new(&builtin).unwrap(),
            |mut m| black_box(m.run().unwrap()),
            criterion::BatchSize::PerIteration,
        )
    });
    g.finish();
}

fn compaction(c: &mut Criterion) {
    let sys = load_system(&repo_root().join("harness/scenarios/compaction.toml"), Some(0.5), &[]).expect("compaction.toml");
    let mut g = c.benchmark_group("compaction vehicle, 1e-4 s, 0.5 s");
    g.sample_size(10);
    g.bench_function("master", |b| {
        b.iter_batched(
            || Master::new(&sys).unwrap(),
            |mut m| black_box(m.run(&RunOptions { progress: false }).unwrap()),
            criterion::BatchSize::PerIteration,
        )
    });
    g.finish();
}

fn boundary(c: &mut Criterion) {
    let mut s = TrivialSlave::new().unwrap();
    let (vr, mut out) = ([0u32], [0.0]);
    let mut g = c.benchmark_group("FMI boundary, fmi2-slave, trivial model");
    g.bench_function("fmi2DoStep", |b| b.iter(|| black_box(s.do_step(1e-3))));
    g.bench_function("fmi2SetReal (1 value)", |b| b.iter(|| black_box(s.set_real(&vr, &[1.0]))));
    g.bench_function("fmi2GetReal (1 value)", |b| b.iter(|| black_box(s.get_real(&vr, &mut out))));
    g.finish();
}

/// modelDescription.xml of 100 000 parameters (14 MB), as the hostile-archive test builds it:
/// the importer's parse must stay well under a second (issue: it was quadratic, then 0.67 s).
fn description(c: &mut Criterion) {
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"Many\" guid=\"{many}\">\n  <CoSimulation modelIdentifier=\"Many\"/>\n  <ModelVariables>\n");
    for k in 1..=100_000 {
        xml += &format!("    <ScalarVariable name=\"block{}.p{k}\" valueReference=\"{k}\" causality=\"parameter\" variability=\"fixed\"><Real start=\"{k}.5\" unit=\"m\"/></ScalarVariable>\n", k % 100);
    }
    xml += "  </ModelVariables>\n  <ModelStructure/>\n</fmiModelDescription>\n";
    let mut g = c.benchmark_group("model description");
    g.sample_size(10);
    g.bench_function("parse 100 000 variables", |b| b.iter(|| black_box(cosim::fmu::description::ModelDescription::parse(&xml, "many").unwrap().variables.len())));
    g.finish();
}

criterion_group!(benches, boundary, transit, compaction, description);
criterion_main!(benches);
