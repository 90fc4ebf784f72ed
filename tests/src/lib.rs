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
pub const SHIPPED_FMUS: &[&str] = &["Seat", "Terrain", "Compaction"];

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
