//! The installed tool outside its build tree: the harness binary copied into a prefix outside
//! the repository (`<prefix>/bin/harness`, the FMUs in `<prefix>/fmu`), run from another folder
//! with its own HOME and TMPDIR. It must find its FMUs and reference data without the checkout,
//! write only where it is told, and leave no scratch files behind.

use std::path::{Path, PathBuf};
use std::process::Command;

fn packaged_fmus() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"))
        .join("fmu")
}

struct Prefix {
    _dir: tempfile::TempDir,
    bin: PathBuf,
    work: PathBuf,
    home: PathBuf,
    tmp: PathBuf,
}

/// `<tmp>/prefix/{bin/harness, fmu/*.fmu}`, a working folder, a HOME and a TMPDIR, all outside
/// the repository.
fn install() -> Prefix {
    let dir = tempfile::Builder::new().prefix("harness-installed-").tempdir_in(std::env::temp_dir()).unwrap();
    let root = dir.path().to_path_buf();
    assert!(!root.starts_with(Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap()), "the prefix must lie outside the repository");
    let (bin_dir, fmu_dir) = (root.join("prefix/bin"), root.join("prefix/fmu"));
    for d in [&bin_dir, &fmu_dir, &root.join("work"), &root.join("home"), &root.join("tmp")] {
        std::fs::create_dir_all(d).unwrap();
    }
    let bin = bin_dir.join("harness");
    std::fs::copy(env!("CARGO_BIN_EXE_harness"), &bin).unwrap();
    for name in ["Ride.fmu", "Seat.fmu", "Terrain.fmu", "Compaction.fmu"] {
        let from = packaged_fmus().join(name);
        std::fs::copy(&from, fmu_dir.join(name)).unwrap_or_else(|e| panic!("{}: {e} (package the FMUs first: cargo xtask fmu)", from.display()));
    }
    Prefix { bin, work: root.join("work"), home: root.join("home"), tmp: root.join("tmp"), _dir: dir }
}

fn harness(p: &Prefix, args: &[&str]) -> (bool, String) {
    let (code, out) = harness_code(p, args);
    (code == Some(0), out)
}

fn harness_code(p: &Prefix, args: &[&str]) -> (Option<i32>, String) {
    let o = Command::new(&p.bin)
        .args(args)
        .current_dir(&p.work)
        .env_clear()
        .env("PATH", "/usr/bin:/bin")
        .env("HOME", &p.home)
        .env("TMPDIR", &p.tmp)
        .output()
        .expect("running the installed harness");
    (o.status.code(), format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr)))
}

#[test]
fn an_installed_harness_runs_a_copied_scenario_and_reproduces_outside_the_checkout() {
    let p = install();
    // A shipped scenario copied out of the checkout: its FMU paths (../../target/fmu/X.fmu) do not
    // exist there, so the FMUs are found by name on the search path (<binary>/../fmu).
    let scenario = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/transit.toml")).unwrap();
    std::fs::write(p.work.join("transit.toml"), scenario).unwrap();
    let (ok, out) = harness(&p, &["run", "transit.toml", "--stop", "15", "--out", "runs", "--quiet"]);
    assert!(ok, "{out}");
    assert!(p.work.join("runs/transit.csv").is_file(), "{out}");

    // The main job: reference data embedded, FMUs from the prefix, results in ./results. With
    // --strict the exit status is 4 exactly when a statement fails or a model table misses its
    // target (the summary says which), 0 otherwise; the results are written either way.
    let (code, out) = harness_code(&p, &["reproduce", "--quick", "--quiet", "--strict"]);
    let statements = out.lines().find_map(|l| l.trim().strip_prefix("statements: ")).unwrap_or_else(|| panic!("no statements line: {out}"));
    let n: Vec<usize> = statements.split_whitespace().filter_map(|w| w.parse().ok()).collect();
    let tables_missed = out.lines().filter(|l| l.trim_start().starts_with("Table ") && !l.contains("not in the fit target")).any(|l| {
        let w: Vec<&str> = l.split_whitespace().collect();
        let rms: f64 = w.get(4).and_then(|x| x.parse().ok()).unwrap_or(f64::NAN);
        let outside = w.get(5).and_then(|x| x.split('/').next()).and_then(|x| x.parse::<usize>().ok()).unwrap_or(1);
        !(rms <= 0.08) || outside > 0
    });
    let missed = n[0] < n[1] || tables_missed;
    assert_eq!(code, Some(if missed { 4 } else { 0 }), "{out}");
    if missed {
        assert!(out.contains("--strict:") && out.contains("target(s) missed"), "{out}");
    }
    assert!(out.contains("Table 4-2"), "{out}");
    assert!(p.work.join("results/REPRODUCTION.md").is_file(), "{out}");
    let report = std::fs::read_to_string(p.work.join("results/REPRODUCTION.md")).unwrap();
    assert!(report.contains("co-simulated through Compaction.fmu"), "the compaction results ran through the installed FMUs");
    // No scratch left in TMPDIR (unpacked FMUs, generated system files).
    let left: Vec<_> = std::fs::read_dir(&p.tmp).unwrap().map(|e| e.unwrap().path()).collect();
    assert!(left.is_empty(), "scratch files left behind: {left:?}");

    // Without the prefix's FMUs the error says where it looked and how to get them.
    std::fs::remove_file(p.bin.parent().unwrap().join("../fmu/Ride.fmu")).unwrap();
    let (ok, out) = harness(&p, &["run", "transit.toml", "--stop", "15", "--out", "runs", "--quiet"]);
    assert!(!ok);
    assert!(out.contains("Ride.fmu not found") && out.contains("--fmu-path") && out.contains("cargo xtask fmu"), "{out}");
}
