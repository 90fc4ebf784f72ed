//! The data file, the soil relation k_sp(eps), k_se(eps) and the parameter checks.

use fmu_compaction::*;

#[test]
fn data_file_parses_and_holds_table_4_6() {
    let d = Data::load().unwrap();
    assert_eq!(d.machine.m_1, 6100.0);
    assert_eq!(d.machine.m_d, 3300.0);
    assert_eq!(d.soils.c_se, 70e3);
    // F_cent = m_v e w^2 = 245 kN at 33 Hz (Table 4-6), to its 3 printed digits.
    let p = d.params(0.72).unwrap();
    assert!((p.f_cent(33.0) - 245e3).abs() < 0.5e3, "{}", p.f_cent(33.0));
    // Every value carries a source.
    assert_eq!(params::DATA_TOML.matches("value =").count(), params::DATA_TOML.matches("source =").count() - 3);
}

#[test]
fn soil_relation_is_exact_at_the_table_and_monotone_between() {
    let d = Data::load().unwrap();
    for pt in &d.soils.points {
        let s = d.soils.soil(pt.eps).unwrap();
        assert_eq!((s.k_sp, s.k_se), (pt.k_sp, pt.k_se));
    }
    let mut prev = d.soils.soil(0.05).unwrap();
    let mut e = 0.06;
    while e <= 0.97 {
        let s = d.soils.soil(e).unwrap();
        assert!(s.k_sp > prev.k_sp && s.k_se > prev.k_se, "not monotone at eps {e}");
        if d.soils.points.iter().all(|p| (p.eps - e).abs() > 1e-9) {
            assert!((s.eps() - e).abs() < 1e-12, "eps {e} gives {}", s.eps());
        }
        prev = s;
        e += 0.01;
    }
    // Next to a table soil the interpolated k_sp is within 0.1% of the printed one.
    let near = d.soils.soil(0.72 + 1e-7).unwrap();
    assert!((near.k_sp - 82.1e6).abs() / 82.1e6 < 1e-3);
}

#[test]
fn bad_values_are_refused_with_name_and_range() {
    let d = Data::load().unwrap();
    let e = d.soils.soil(1.0).unwrap_err().to_string();
    assert!(e.contains("eps") && e.contains("0.97"), "{e}");
    let mut p = d.params(0.5).unwrap();
    p.machine.k_d = -1.0;
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("k_d") && e.contains("N/m"), "{e}");
    let mut p = d.params(0.5).unwrap();
    p.soil.c_se = f64::INFINITY;
    assert!(p.validate().unwrap_err().to_string().contains("c_se"));
    assert!(Data::parse("[machine]\nm_1 = 1").unwrap_err().to_string().contains("data file"));
}

#[test]
fn the_model_stays_bounded_over_the_parameter_box() {
    // Corners of the accepted ranges that matter: the stiffest soil with the largest moments and
    // frequencies (chaotic hopping) and the softest soil. No error, finite outputs.
    use fmu_compaction::engine::{Engine, Mode};
    for (eps, scale, f) in [(0.97, 3.0, 26.0), (0.97, 1.0, 60.0), (0.05, 2.0, 33.0), (0.9, 0.0, 33.0), (0.95, 1.5, 20.0)] {
        let mut p = baseline(eps).unwrap();
        p.machine.eccentric_moment *= scale;
        let mut e = Engine::new(p, Mode::StandAlone, f, 0.0).unwrap();
        for _ in 0..1000 {
            e.advance(1e-3).unwrap();
        }
        assert!(e.x.iter().all(|v| v.is_finite()), "eps {eps} x{scale} {f} Hz");
        assert!(e.accel().is_finite());
    }
}
