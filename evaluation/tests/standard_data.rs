//! The embedded data file against the project's reference transcription (reference/), and the analog weighting
//! definition against the standard's band tables.

use evaluation::data::{FilterDef, Iso2631, ISO2631_TOML, iso2631};
use evaluation::{Band, Weighting};

fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

fn same_filter(a: &FilterDef, b: &FilterDef) -> bool {
    [(a.f1, b.f1), (a.f2, b.f2), (a.f3, b.f3), (a.f4, b.f4), (a.q4, b.q4), (a.f5, b.f5), (a.q5, b.q5), (a.f6, b.f6), (a.q6, b.q6), (a.k, b.k)]
        .iter()
        .all(|(x, y)| same(*x, *y))
}

#[test]
fn data_file_equals_shared_reference() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../reference/iso2631.toml");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("the reference transcription {path} must be readable: {e}"));
    let shared = Iso2631::parse(&text).unwrap();
    let ours = Iso2631::parse(ISO2631_TOML).unwrap();
    assert_eq!(shared.filters.keys().collect::<Vec<_>>(), ours.filters.keys().collect::<Vec<_>>());
    for (name, f) in &shared.filters {
        assert!(same_filter(f, &ours.filters[name]), "filter {name} differs from the reference transcription");
    }
    assert_eq!(shared.bands, ours.bands);
    assert_eq!(shared.evaluation, ours.evaluation);
}

#[test]
fn bands_of_the_table_are_the_iec_61260_nominal_bands() {
    let bands = evaluation::third_octave_bands(0.5, 80.0).unwrap();
    let nominal: Vec<f64> = bands.iter().map(|b| b.nominal).collect();
    assert_eq!(nominal.len(), iso2631().bands.f_nominal.len());
    for (n, t) in nominal.iter().zip(&iso2631().bands.f_nominal) {
        assert!((n - t).abs() < 1e-9 * t, "nominal {n} vs table {t}");
    }
}

/// The analog definition at the nominal centres reproduces Tables 3/4 to their printed
/// precision (three significant digits: <= 0.5 % relative).
#[test]
fn analog_definition_reproduces_band_tables() {
    let t = &iso2631().bands;
    for w in [Weighting::Wk, Weighting::Wd, Weighting::We] {
        for f in &t.f_nominal {
            let table = w.table_factor(*f).unwrap();
            let analog = w.magnitude(*f);
            assert!((analog / table - 1.0).abs() < 5e-3, "{} at {f} Hz: analog {analog} vs table {table}", w.name());
        }
    }
}

/// Closed form of the analog definition at one frequency, stage by stage: Hh at its corner
/// f1 is 1/sqrt 2 (Q1 = 1/sqrt 2), Ht and Hl from their magnitude formulas.
#[test]
fn analog_closed_forms() {
    // Hh alone at f1 = 0.4 Hz: |H| = 1/sqrt 2; Ht(0.4 Hz) for Wd with f3 = f4 = 2 Hz, Q4 = 0.63:
    let d = Weighting::Wd.definition();
    let r = 0.4 / d.f4;
    let ht = ((1.0 + r * r) / ((1.0 - r * r).powi(2) + (r / d.q4).powi(2))).sqrt();
    let hl = 1.0 / (1.0 + (0.4f64 / d.f2).powi(4)).sqrt();
    let expect = std::f64::consts::FRAC_1_SQRT_2 * ht * hl;
    assert!((Weighting::Wd.magnitude(0.4) - expect).abs() < 1e-12);
}

#[test]
fn band_edges_are_contiguous_and_base_ten() {
    let bands = evaluation::third_octave_bands(0.5, 100.0).unwrap();
    for pair in bands.windows(2) {
        assert!((pair[0].upper - pair[1].lower).abs() < 1e-12 * pair[1].lower);
        assert!((pair[1].centre / pair[0].centre - 10f64.powf(0.1)).abs() < 1e-12);
    }
    let b1 = Band::from_nominal(1.0).unwrap();
    assert_eq!(b1.index, -30);
    assert!((b1.centre - 1.0).abs() < 1e-12);
    assert!(Band::from_nominal(0.7).is_none());
    assert!(evaluation::third_octave_bands(0.7, 80.0).unwrap_err().to_string().contains("f_min"));
    assert!(evaluation::third_octave_bands(80.0, 0.5).unwrap_err().to_string().contains("f_max"));
}
