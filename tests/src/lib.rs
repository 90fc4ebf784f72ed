//! Support for driving built FMUs through their raw C API, independently of the harness: the
//! archive is unpacked, the library opened and every FMI 2.0 function resolved by name, and the
//! master's log messages captured per instance name.
//!
//! The FMUs are built by `cargo xtask fmu` into target/fmu (the README's test command does it
//! first); a missing FMU is a test failure that says how to build it, never a skip.

use fmi_sys::fmi2::*;
use std::collections::HashMap;
use std::ffi::{CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

/// Every FMU `cargo xtask fmu` packages.
pub const SHIPPED_FMUS: &[&str] = &["Seat", "Ride", "Terrain", "Compaction", "Signal"];

pub fn fmu_path(name: &str) -> PathBuf {
    let dir = std::env::var_os("FMU_DIR").map(PathBuf::from).unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"));
    let path = dir.join(format!("{name}.fmu"));
    assert!(path.exists(), "{} is missing: build the FMUs first with `cargo xtask fmu`", path.display());
    path
}

/// An unpacked FMU with its library loaded and the GUID from its modelDescription.xml.
pub struct RawFmu {
    _dir: tempfile::TempDir,
    pub library: libloading::Library,
    pub guid: CString,
    pub model_description: String,
}

impl RawFmu {
    pub fn open(name: &str) -> RawFmu {
        let dir = tempfile::tempdir().unwrap();
        let file = std::fs::File::open(fmu_path(name)).unwrap();
        zip::ZipArchive::new(file).unwrap().extract(dir.path()).unwrap();
        let model_description = std::fs::read_to_string(dir.path().join("modelDescription.xml")).unwrap();
        let guid = attribute(&model_description, "guid");
        let identifier = attribute(&model_description, "modelIdentifier");
        let so = dir.path().join(format!("binaries/linux64/{identifier}.so"));
        // SAFETY: loading our own FMU library; its initialisers have no preconditions.
        let library = unsafe { libloading::Library::new(&so) }.unwrap();
        RawFmu { _dir: dir, library, guid: CString::new(guid).unwrap(), model_description }
    }

    /// A function of the FMU by its FMI name, typed by the fmi-sys function type.
    pub fn function<T: Copy>(&self, name: &str) -> T {
        // SAFETY: the caller names the fmi-sys type of the FMI function `name`.
        unsafe { *self.library.get::<T>(name.as_bytes()).unwrap_or_else(|e| panic!("{name}: {e}")) }
    }

    /// The value reference of a variable by name (from modelDescription.xml).
    pub fn vr(&self, variable: &str) -> u32 {
        let key = format!("name=\"{variable}\" valueReference=\"");
        let at = self.model_description.find(&key).unwrap_or_else(|| panic!("no variable {variable}")) + key.len();
        self.model_description[at..].split('"').next().unwrap().parse().unwrap()
    }

    pub fn callbacks() -> fmi2CallbackFunctions {
        install_capture();
        fmi2CallbackFunctions { logger: Some(fmi_sys::fmi2::logger::callback_logger_handler), allocateMemory: None, freeMemory: None, stepFinished: None, componentEnvironment: std::ptr::null_mut() }
    }
}

fn attribute(xml: &str, name: &str) -> String {
    let key = format!(" {name}=\"");
    let at = xml.find(&key).unwrap_or_else(|| panic!("no {name} attribute")) + key.len();
    xml[at..].split('"').next().unwrap().to_string()
}

/// Captured log messages, keyed by instance name (fmi-sys's logger shim formats the message and
/// forwards it to the `log` crate with the instance name as target).
struct Capture(Mutex<HashMap<String, Vec<String>>>);

static CAPTURE: OnceLock<Capture> = OnceLock::new();

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        self.0.lock().unwrap().entry(record.target().to_string()).or_default().push(record.args().to_string());
    }
    fn flush(&self) {}
}

fn install_capture() {
    let capture = CAPTURE.get_or_init(|| Capture(Mutex::new(HashMap::new())));
    if log::set_logger(capture).is_ok() {
        log::set_max_level(log::LevelFilter::Trace);
    }
}

/// Takes the messages logged so far by the instance `name`.
pub fn take_messages(name: &str) -> Vec<String> {
    CAPTURE.get().and_then(|c| c.0.lock().unwrap().remove(name)).unwrap_or_default()
}

pub fn c(text: &str) -> CString {
    CString::new(text).unwrap()
}

pub fn c_str(p: *const std::os::raw::c_char) -> String {
    // SAFETY: FMI functions return static NUL-terminated strings.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

/// A tool of the project's Python venv (FMPy, pythonfmu ...), made by the README's commands
/// (scripts/setup.sh) in .venv, or by $VENV.
pub fn python_tool(tool: &str) -> PathBuf {
    let venv = std::env::var_os("VENV").map(PathBuf::from).unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv"));
    let path = venv.join("bin").join(tool);
    assert!(path.exists(), "{} is missing: run `bash scripts/setup.sh` (the README's commands do) to create the venv from requirements.txt", path.display());
    path
}

/// Runs `fmpy simulate` on a shipped FMU: start values by name, an optional input table
/// (column names, rows of time first), communication step `h` (FMPy's output interval) to `stop`.
/// Returns the result rows (time first, then `outputs`).
pub fn fmpy_simulate(fmu: &str, start_values: &[(&str, f64)], inputs: Option<(&[&str], &[Vec<f64>])>, h: f64, stop: f64, outputs: &[&str]) -> Vec<Vec<f64>> {
    let dir = tempfile::tempdir().unwrap();
    let output = dir.path().join("output.csv");
    let mut fmpy = std::process::Command::new(python_tool("fmpy"));
    fmpy.arg("simulate").arg(fmu_path(fmu)).args(["--output-interval", &format!("{h:?}"), "--stop-time", &format!("{stop:?}")]);
    if let Some((names, rows)) = inputs {
        let mut csv = format!("time,{}\n", names.join(","));
        for row in rows {
            csv.push_str(&row.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(","));
            csv.push('\n');
        }
        let input = dir.path().join("input.csv");
        std::fs::write(&input, csv).unwrap();
        fmpy.arg("--input-file").arg(&input);
    }
    if !start_values.is_empty() {
        fmpy.arg("--start-values");
        for (name, value) in start_values {
            // Whole numbers without a decimal point, so that Integer variables parse too.
            let text = if value.fract() == 0.0 && value.abs() < 1e15 { format!("{}", *value as i64) } else { format!("{value:?}") };
            fmpy.args([name.to_string(), text]);
        }
    }
    fmpy.arg("--output-variables").args(outputs).arg("--output-file").arg(&output);
    let run = fmpy.output().unwrap();
    assert!(run.status.success(), "fmpy simulate {fmu} failed: {}{}", String::from_utf8_lossy(&run.stdout), String::from_utf8_lossy(&run.stderr));
    let text = std::fs::read_to_string(&output).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(|h| h.trim_matches('"').to_string()).collect();
    // FMPy orders the columns as the model description does: put them in the order asked for.
    let columns: Vec<usize> = std::iter::once(0).chain(outputs.iter().map(|o| header.iter().position(|h| h == o).unwrap_or_else(|| panic!("FMPy result has no column {o}: {header:?}")))).collect();
    lines
        .map(|l| {
            let values: Vec<f64> = l.split(',').map(|v| if v == "True" { 1.0 } else if v == "False" { 0.0 } else { v.parse().unwrap() }).collect();
            columns.iter().map(|&c| values[c]).collect()
        })
        .collect()
}

/// The same experiment in-process through the model's own variable table: start values set by
/// name, then per step inputs at t_n, a step to t_n+1 and the outputs read there, as FMPy does.
pub fn in_process<M: fmi2_slave::Model>(start_values: &[(&str, f64)], inputs: impl Fn(f64) -> Vec<(&'static str, f64)>, h: f64, steps: usize, outputs: &[&str]) -> Vec<Vec<f64>> {
    use fmi2_slave::Access;
    let table = M::variables();
    let find = |name: &str| table.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("{} has no variable {name}", M::NAME));
    let mut model = M::default();
    let set = |model: &mut M, name: &str, value: f64| match find(name).access {
        Access::Real { set: Some(set), .. } => set(model, value),
        Access::Integer { set: Some(set), .. } => set(model, value as i32),
        Access::Boolean { set: Some(set), .. } => set(model, value != 0.0),
        _ => panic!("{name} is not settable"),
    };
    for (name, value) in start_values {
        set(&mut model, name, *value);
    }
    for (name, value) in inputs(0.0) {
        set(&mut model, name, value);
    }
    model.initialize(0.0).unwrap();
    let read = |model: &M| -> Vec<f64> { outputs.iter().map(|name| find(name).value_f64(model)).collect() };
    let mut rows = vec![[vec![0.0], read(&model)].concat()];
    for i in 0..steps {
        // Communication points n h, steps between them (not an accumulated time), as FMPy does.
        let (t, next) = (i as f64 * h, (i + 1) as f64 * h);
        for (name, value) in inputs(t) {
            set(&mut model, name, value);
        }
        model.do_step(t, next - t).unwrap();
        rows.push([vec![next], read(&model)].concat());
    }
    rows
}

/// Largest difference between two result tables relative to each column's peak magnitude.
pub fn worst_relative_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len(), "row counts differ");
    let columns = a[0].len();
    let mut worst: f64 = 0.0;
    for k in 0..columns {
        let peak = a.iter().map(|r| r[k].abs()).fold(0.0, f64::max).max(1e-300);
        for (ra, rb) in a.iter().zip(b) {
            worst = worst.max((ra[k] - rb[k]).abs() / peak);
        }
    }
    worst
}
