//! Compaction.fmu stand-alone in FMPy: the three soils of Table 4-6 give the regimes of section 4.7,
//! and FMPy's run equals the model stepped in-process through its own variable table.

use fmu_compaction::CompactionFmu;
use interop_tests::{fmpy_simulate, in_process, worst_relative_difference};

#[test]
fn fmpy_runs_compaction_stand_alone_and_equals_the_model() {
    let outputs = ["soil.force", "drum.z", "soil.plastic", "regime"];
    let h: f64 = 2e-4;
    let stop = 1.5;
    let steps = (stop / h).round() as usize;
    // Regime codes: 1 continuous contact, 2 partial uplift, 3 double jump.
    for (eps, regime) in [(0.34, 1.0), (0.72, 2.0), (0.87, 3.0)] {
        let start = [("mode", 0.0), ("eps", eps)];
        let fmpy = fmpy_simulate("Compaction", &start, None, h, stop, &outputs);
        let ours = in_process::<CompactionFmu>(&start, |_| Vec::new(), h, steps, &outputs);
        let worst = worst_relative_difference(&ours, &fmpy);
        assert!(worst < 1e-9, "eps {eps}: FMPy vs in-process differ by {worst:e} of the peaks");
        assert_eq!(fmpy.last().unwrap()[4], regime, "eps {eps}: regime at the end of the run");
    }
}
