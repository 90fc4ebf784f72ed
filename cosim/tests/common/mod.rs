//! Test fixtures: FMUs built at test time from the sources in tests/data, synthetic archives.
//! Missing tools make the tests fail with a message saying what to install; nothing is skipped.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, MutexGuard, OnceLock};

pub fn data(name: &str) -> PathBuf {
    // From cosim/ or harness/ (whose CLI tests share these fixtures): both are siblings of cosim.
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../cosim/tests/data").join(name)
}

/// The Python with pythonfmu and FMPy: $HARNESS_PYTHON, else the project venv ($VENV or
/// .venv, made by scripts/setup.sh), else /tmp/venvtest, else python3.
pub fn python() -> String {
    let venv = std::env::var("VENV").unwrap_or_else(|_| format!("{}/../.venv", env!("CARGO_MANIFEST_DIR")));
    let candidates =
        [std::env::var("HARNESS_PYTHON").ok(), Some(format!("{venv}/bin/python")), Some("/tmp/venvtest/bin/python".into()), Some("python3".into())];
    for c in candidates.into_iter().flatten() {
        let ok = Command::new(&c).args(["-c", "import pythonfmu"]).output().is_ok_and(|o| o.status.success());
        if ok {
            return c;
        }
    }
    panic!("no Python with pythonfmu found: run `bash scripts/setup.sh` (creates .venv) or set HARNESS_PYTHON to a python that has pythonfmu and fmpy");
}

/// The directory where the tests keep built FMUs and system files (under target/, rebuilt
/// once per test process).
pub fn scratch() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("harness-fixtures");
        std::fs::create_dir_all(&d).expect("creating the fixture directory");
        d
    })
}

/// Builds tests/data/<name>.py with pythonfmu (once per process) and returns the .fmu path.
pub fn pythonfmu(name: &str) -> PathBuf {
    pythonfmu_at(&data(&format!("{name}.py")))
}

/// Builds a pythonfmu script (once per process) and returns the .fmu path.
pub fn pythonfmu_at(script: &Path) -> PathBuf {
    let name = script.file_stem().unwrap().to_string_lossy().into_owned();
    let name = name.as_str();
    static BUILT: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let mut built = BUILT.lock().unwrap_or_else(|e| e.into_inner());
    let out = scratch().join(format!("{name}.fmu"));
    if !built.iter().any(|b| b == name) {
        let o = Command::new(python()).args(["-m", "pythonfmu", "build", "-f"]).arg(script).arg("-d").arg(scratch()).output().expect("running pythonfmu");
        assert!(
            o.status.success() && out.is_file(),
            "pythonfmu build of {name}.py failed:\n{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        built.push(name.to_string());
    }
    out
}

/// pythonfmu binaries use the Python C API of the host process: load libpython once, and
/// serialise the tests that run Python FMUs (one interpreter per process).
pub fn python_runtime() -> MutexGuard<'static, ()> {
    static LOADED: OnceLock<()> = OnceLock::new();
    static LOCK: Mutex<()> = Mutex::new(());
    LOADED.get_or_init(|| {
        let o = Command::new(python())
            .args(["-c", "import sysconfig, os; print(os.path.join(sysconfig.get_config_var('LIBDIR'), sysconfig.get_config_var('LDLIBRARY')))"])
            .output()
            .expect("asking python for libpython");
        let lib = String::from_utf8_lossy(&o.stdout).trim().to_string();
        cosim::fmu::preload(Path::new(&lib)).unwrap_or_else(|e| panic!("cannot preload libpython: {e}"));
    });
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// A zip archive with the given (name, content) entries; links as (name, target) in `links`.
pub fn zip_file(name: &str, files: &[(&str, &[u8])], links: &[(&str, &str)]) -> PathBuf {
    let path = scratch().join(name);
    let mut z = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (n, content) in files {
        z.start_file(*n, opts).unwrap();
        z.write_all(content).unwrap();
    }
    for (n, target) in links {
        z.add_symlink(*n, *target, opts).unwrap();
    }
    z.finish().unwrap();
    path
}

/// Compiles a C file from tests/data into a shared library with the system C compiler.
pub fn c_library(source: &str, defines: &[&str], out_name: &str) -> PathBuf {
    // Tests run in parallel: build each library once, under a lock.
    static BUILT: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let mut built = BUILT.lock().unwrap_or_else(|e| e.into_inner());
    let out = scratch().join(out_name);
    if built.iter().any(|b| b == out_name) {
        return out;
    }
    let mut cmd = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()));
    cmd.args(["-shared", "-fPIC", "-O1", "-I"]).arg(data("fmi2")).arg("-o").arg(&out).arg(data(source));
    for d in defines {
        cmd.arg(format!("-D{d}"));
    }
    let o = cmd.output().expect("running the C compiler (cc): install gcc or set CC");
    assert!(o.status.success(), "compiling {source} failed:\n{}", String::from_utf8_lossy(&o.stderr));
    built.push(out_name.to_string());
    out
}

/// An FMU archive made of a model description and a compiled library.
pub fn c_fmu(name: &str, xml: &str, library: &Path, model_identifier: &str) -> PathBuf {
    static BUILT: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let mut built = BUILT.lock().unwrap_or_else(|e| e.into_inner());
    let done = scratch().join(format!("{name}.fmu"));
    if built.iter().any(|b| b == name) {
        return done;
    }
    built.push(name.to_string());
    let lib = std::fs::read(library).unwrap();
    let so = format!("binaries/linux64/{model_identifier}.so");
    zip_file(&format!("{name}.fmu"), &[("modelDescription.xml", xml.as_bytes()), (&so, &lib)], &[])
}

/// One of the project's packaged FMUs (target/fmu/<name>.fmu, or $HARNESS_FMU_DIR/<name>.fmu);
/// fails with how to build it.
pub fn project_fmu(name: &str) -> PathBuf {
    let dir = match std::env::var_os("HARNESS_FMU_DIR") {
        Some(d) => PathBuf::from(d),
        None => std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target")).join("fmu"),
    };
    let p = dir.join(format!("{name}.fmu"));
    assert!(p.is_file(), "{} is missing: build the FMUs first with `cargo xtask fmu`", p.display());
    p
}

/// One entry of a hand-made archive: entries are written in the order given.
pub enum Entry<'a> {
    File(&'a str, &'a [u8]),
    Link(&'a str, &'a str),
    Dir(&'a str),
}

/// A zip archive (in the scratch directory) with `entries` in order, files compressed with
/// `method`; returns its path.
pub fn zip_entries(name: &str, entries: &[Entry], method: zip::CompressionMethod) -> PathBuf {
    let path = scratch().join(name);
    let mut z = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let opts = zip::write::SimpleFileOptions::default().compression_method(method).large_file(false);
    for e in entries {
        match e {
            Entry::File(n, content) => {
                z.start_file(*n, opts).unwrap();
                z.write_all(content).unwrap();
            }
            Entry::Link(n, target) => z.add_symlink(*n, *target, opts).unwrap(),
            Entry::Dir(n) => z.add_directory(*n, opts).unwrap(),
        }
    }
    z.finish().unwrap();
    path
}

/// A model description with `n` parameters p1..pn (value references 1..n), one per line, so
/// variable k is on line 4 + k; `last` replaces the last variable's line.
pub fn many_variables_xml(n: usize, last: Option<&str>) -> String {
    let mut s = String::with_capacity(120 * n + 300);
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"Many\" guid=\"{many}\">\n");
    s.push_str("  <CoSimulation modelIdentifier=\"Many\"/>\n  <ModelVariables>\n");
    for k in 1..=n {
        match last {
            Some(line) if k == n => s.push_str(line),
            _ => s.push_str(&format!(
                "    <ScalarVariable name=\"block{}.p{k}\" valueReference=\"{k}\" causality=\"parameter\" variability=\"fixed\"><Real start=\"{k}.5\" unit=\"m\"/></ScalarVariable>",
                k % 100
            )),
        }
        s.push('\n');
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure/>\n</fmiModelDescription>\n");
    s
}

/// The fault-injection FMU (tests/data/Fault.c): parameter `mode` picks Discard, Error, Fatal,
/// NaN, a hang, a crash, Discard + terminated, an undefined status or a failing GetReal, from
/// the first step that starts at t >= `at`; output y = time + u.
pub fn fault_fmu() -> PathBuf {
    let lib = c_library("Fault.c", &[], "Fault.so");
    c_fmu("Fault", &std::fs::read_to_string(data("Fault.xml")).unwrap(), &lib, "Fault")
}
