//! Pass-to-pass compaction (issue 16): passes forward and back over one strip, each starting from the soil
//! the last one left, along the compaction path through the three Table 4-6 soils.

use fmu_compaction::*;

#[test]
fn passes_compact_the_strip_until_the_drum_double_jumps() {
    let d = Data::load().unwrap();
    let r = sim::passes(&baseline(0.34).unwrap(), d.rolling, sim::PassPlan { eps0: 0.34, f_v: 33.0, speed: d.speed, length: 10.0, margin: 1.0, n: 10 }).unwrap();
    for s in &r {
        eprintln!("pass {}: rut {:.2} mm (+{:.2}), strain {:.4}, eps {:.3}, {:?} {:?}", s.pass, s.rut * 1e3, s.rut_added * 1e3, s.kappa, s.eps, s.regime(), s.regime_share);
    }
    // The loose soil: continuous contact in the first pass (Figure 4-12).
    assert_eq!(r[0].regime(), Regime::ContinuousContact);
    for w in r.windows(2) {
        // Every pass deepens the rut by less than the one before, and stiffens the soil.
        assert!(w[1].rut_added > 0.0 && w[1].rut_added < w[0].rut_added, "pass {}: {} after {}", w[1].pass, w[1].rut_added, w[0].rut_added);
        assert!(w[1].kappa > w[0].kappa && w[1].eps > w[0].eps);
        // The regime only moves on: continuous -> partial uplift -> double jump.
        assert!(w[1].regime() as i32 >= w[0].regime() as i32, "pass {}: {:?} after {:?}", w[1].pass, w[1].regime(), w[0].regime());
    }
    // Continued compaction starts the double jump (the thesis's reason for lower amplitudes in the final
    // passes, section 5.3.1) once the soil is near the stationary model's onset (0.853 for the continuous
    // law): passes mostly in double jump have eps > 0.84, passes below 0.83 have none.
    let last = r.last().unwrap();
    assert_eq!(last.regime(), Regime::DoubleJump, "{last:?}");
    // Every cell of the middle: the drum on soil that compacts under it does not read as double jump or
    // chaos before pass 10 (pass 3 read 36% double jump and 15% chaotic when cycles only had to repeat
    // every other cycle to 1%), and pass 10 double-jumps all along (measured 100%).
    for s in &r[..r.len() - 1] {
        assert_eq!((s.regime_share[3], s.regime_share[4]), (0.0, 0.0), "pass {}", s.pass);
    }
    assert!(last.regime_share[3] > 0.99, "{last:?}");
    for s in &r {
        if s.regime() == Regime::DoubleJump {
            assert!(s.eps > 0.84, "pass {}: double jump at eps {}", s.pass, s.eps);
        }
        if s.eps < 0.83 {
            assert!(s.regime() as i32 <= Regime::PartialUplift as i32, "pass {}", s.pass);
        }
    }
    // The compaction-meter values along the path: RMV flags the double jump only (0.09 there, <= 0.01
    // before), k_b rises with every pass until then (17.5 -> 31.1 MN/m), CMV rises over the partial-
    // uplift passes (3.5 -> 11.5) and is higher in the double jump (12.6) than in continuous contact (3.7).
    for s in &r {
        if s.regime() == Regime::DoubleJump {
            assert!(s.rmv > 0.05, "pass {}: RMV {}", s.pass, s.rmv);
        } else {
            assert!(s.rmv < 0.03, "pass {}: RMV {}", s.pass, s.rmv);
        }
    }
    let before_dj: Vec<_> = r.iter().filter(|s| s.regime() != Regime::DoubleJump).collect();
    for w in before_dj.windows(2) {
        assert!(w[1].k_b > w[0].k_b, "pass {}: k_b {} after {}", w[1].pass, w[1].k_b, w[0].k_b);
    }
    let uplift: Vec<_> = r.iter().filter(|s| s.regime() == Regime::PartialUplift && s.regime_share[2] > 0.6).collect();
    assert!(uplift.len() >= 4);
    for w in uplift.windows(2) {
        assert!(w[1].cmv > w[0].cmv, "pass {}: CMV {} after {}", w[1].pass, w[1].cmv, w[0].cmv);
    }
    let cont_max = r.iter().filter(|s| s.regime() == Regime::ContinuousContact).map(|s| s.cmv).fold(0.0, f64::max);
    assert!(last.cmv > 2.0 * cont_max, "CMV {} vs continuous contact {cont_max}", last.cmv);
    assert!(last.k_b > r[0].k_b);
    // Uplift appears between the loose and the medium soil (stationary continuous-law boundary 0.71).
    let first_uplift = r.iter().find(|s| s.regime() == Regime::PartialUplift).unwrap();
    assert!((0.69..0.80).contains(&first_uplift.eps), "uplift from eps {}", first_uplift.eps);
}
