//! No heap allocation in the master's stepping loop: a counting global allocator around runs of
//! real systems (the packaged Ride, Seat, Terrain and Compaction FMUs, `cargo xtask fmu`).
//!
//! A run is initialisation (which may allocate, a fixed amount) plus the stepping loop; so the
//! allocations of a run of 2N steps minus those of a run of N steps are the loop's for N steps,
//! and must be zero. Counted on this thread only (other tests may run in parallel). The FMUs are
//! separate shared libraries with their own allocator (libc malloc), so this counts the master:
//! slot copies, signals (the built-in terrain library is compiled into the harness), guard,
//! recording into a sink, the FMU wrappers' status checks.

use cosim::master::{Master, RunOptions, Sink};
use std::alloc::{GlobalAlloc, Layout, System as SystemAlloc};
use std::cell::Cell;
use std::path::Path;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    // try_with: the thread-locals may be gone while a thread shuts down.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { SystemAlloc.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { SystemAlloc.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { SystemAlloc.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { SystemAlloc.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Keeps a checksum of the rows, so the recording path is exercised without storing rows.
struct Checksum(f64, u64);

impl Sink for Checksum {
    fn row(&mut self, t: f64, values: &[f64]) -> cosim::Result<()> {
        self.0 += t + values.iter().sum::<f64>();
        self.1 += 1;
        Ok(())
    }
}

/// Allocations during `run_into` of `steps` steps (Master::new not counted), and rows seen.
fn allocations(system: &Path, steps: usize, sets: &[&str]) -> (u64, u64) {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let mut sys = harness::bench::load_system(system, None, &sets).unwrap_or_else(|e| panic!("{}: {e} (the FMUs: cargo xtask fmu)", system.display()));
    sys.experiment.stop = sys.experiment.start + steps as f64 * sys.experiment.step;
    let mut master = Master::new(&sys).unwrap_or_else(|e| panic!("{e}"));
    let mut sink = Checksum(0.0, 0);
    COUNT.with(|c| c.set(0));
    COUNTING.with(|c| c.set(true));
    let r = master.run_into(&RunOptions { progress: false }, &mut sink);
    COUNTING.with(|c| c.set(false));
    r.unwrap_or_else(|e| panic!("{e}"));
    assert!(sink.0.is_finite());
    (COUNT.with(|c| c.get()), sink.1)
}

fn check(system: &str, sets: &[&str], n: usize) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(system);
    let (a, rows_a) = allocations(&path, n, sets);
    let (b, rows_b) = allocations(&path, 2 * n, sets);
    assert!(rows_b > rows_a, "{system}: the longer run recorded no more rows ({rows_a} vs {rows_b})");
    assert_eq!(
        b,
        a,
        "{system} {sets:?}: {} heap allocations in {n} extra steps of the stepping loop ({a} for {n} steps, {b} for {})",
        b as i64 - a as i64,
        2 * n
    );
}

/// A sink that allocates per row: the difference method must see it.
struct Allocating(Vec<Vec<f64>>);

impl Sink for Allocating {
    fn row(&mut self, _t: f64, values: &[f64]) -> cosim::Result<()> {
        self.0.push(values.to_vec());
        Ok(())
    }
}

#[test]
fn an_allocating_sink_is_detected() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/systems/transit12.toml");
    let count = |steps: usize| {
        let mut sys = harness::bench::load_system(&path, None, &[]).unwrap_or_else(|e| panic!("{e}"));
        sys.experiment.stop = steps as f64 * sys.experiment.step;
        let mut master = Master::new(&sys).unwrap_or_else(|e| panic!("{e}"));
        let mut sink = Allocating(Vec::new());
        COUNT.with(|c| c.set(0));
        COUNTING.with(|c| c.set(true));
        master.run_into(&RunOptions { progress: false }, &mut sink).unwrap();
        COUNTING.with(|c| c.set(false));
        COUNT.with(|c| c.get())
    };
    // At least one allocation per extra row (the row's vector).
    assert!(count(400) >= count(200) + 200);
}

#[test]
fn the_counter_sees_allocations() {
    // Without this the test below could pass with a counter that never counts.
    COUNT.with(|c| c.set(0));
    COUNTING.with(|c| c.set(true));
    let v: Vec<u64> = (0..100).collect();
    COUNTING.with(|c| c.set(false));
    assert_eq!(v.len(), 100);
    assert!(COUNT.with(|c| c.get()) >= 1);
}

#[test]
fn no_allocation_in_the_stepping_loop() {
    // Jacobi, built-in terrain signal, 12-DOF ride, suspension seat, every step recorded.
    check("benches/systems/transit12.toml", &[], 2000);
    // Three FMUs, terrain as Terrain.fmu.
    check("benches/systems/transit12-fmu.toml", &[], 2000);
    // Gauss-Seidel with the shipped scenario (7-DOF, cushion seat, progress bar off).
    check("scenarios/transit.toml", &[], 2000);
    // Gauss-Seidel over three FMUs with a constant signal, every 10th step recorded.
    check("scenarios/compaction.toml", &[], 2000);
}
