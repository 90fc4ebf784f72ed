//! The FMU's shared library: loaded with dlopen and every function the harness may call
//! resolved up front, so a missing one is reported at load time naming the function.

use crate::error::{Error, Result};
use fmi_sys::fmi2 as f;
use std::path::{Path, PathBuf};

/// The function type inside bindgen's `Option<unsafe extern "C" fn ..>` aliases.
pub trait FnType {
    type F: Copy;
}
impl<T: Copy> FnType for Option<T> {
    type F = T;
}
type Req<T> = <T as FnType>::F;

/// The FMI 2.0 co-simulation API of one loaded library.
pub struct Fmi2Api {
    pub get_types_platform: Req<f::fmi2GetTypesPlatformTYPE>,
    pub get_version: Req<f::fmi2GetVersionTYPE>,
    pub set_debug_logging: Req<f::fmi2SetDebugLoggingTYPE>,
    pub instantiate: Req<f::fmi2InstantiateTYPE>,
    pub free_instance: Req<f::fmi2FreeInstanceTYPE>,
    pub setup_experiment: Req<f::fmi2SetupExperimentTYPE>,
    pub enter_initialization_mode: Req<f::fmi2EnterInitializationModeTYPE>,
    pub exit_initialization_mode: Req<f::fmi2ExitInitializationModeTYPE>,
    pub terminate: Req<f::fmi2TerminateTYPE>,
    pub reset: Req<f::fmi2ResetTYPE>,
    pub get_real: Req<f::fmi2GetRealTYPE>,
    pub get_integer: Req<f::fmi2GetIntegerTYPE>,
    pub get_boolean: Req<f::fmi2GetBooleanTYPE>,
    pub get_string: Req<f::fmi2GetStringTYPE>,
    pub set_real: Req<f::fmi2SetRealTYPE>,
    pub set_integer: Req<f::fmi2SetIntegerTYPE>,
    pub set_boolean: Req<f::fmi2SetBooleanTYPE>,
    pub set_string: Req<f::fmi2SetStringTYPE>,
    pub do_step: Req<f::fmi2DoStepTYPE>,
    /// Required when the FMU declares canInterpolateInputs.
    pub set_real_input_derivatives: Option<Req<f::fmi2SetRealInputDerivativesTYPE>>,
    /// Required when maxOutputDerivativeOrder > 0.
    pub get_real_output_derivatives: Option<Req<f::fmi2GetRealOutputDerivativesTYPE>>,
    pub get_status: Option<Req<f::fmi2GetStatusTYPE>>,
    pub get_real_status: Option<Req<f::fmi2GetRealStatusTYPE>>,
    /// Asked after fmi2Discard: fmi2Terminated says the FMU wants the run to end there.
    pub get_boolean_status: Option<Req<f::fmi2GetBooleanStatusTYPE>>,
    // Declared last: fields drop in order, and the functions above must not outlive it.
    _library: libloading::os::unix::Library,
}

/// Loads a library process-wide (RTLD_GLOBAL) and keeps it loaded, for FMUs whose binary
/// expects symbols from the importing tool (e.g. pythonfmu FMUs need libpython).
pub fn preload(path: &Path) -> Result<()> {
    use libloading::os::unix::{Library, RTLD_GLOBAL, RTLD_NOW};
    // SAFETY: loading runs the library's initialisers; the user asked for exactly this library.
    let lib = unsafe { Library::open(Some(path), RTLD_NOW | RTLD_GLOBAL) }
        .map_err(|e| Error::Library { library: path.to_path_buf(), problem: format!("cannot preload: {e}") })?;
    std::mem::forget(lib);
    Ok(())
}

impl Fmi2Api {
    /// `needs`: the optional functions the model description makes required.
    pub fn load(path: &Path, needs_input_derivatives: bool, needs_output_derivatives: bool) -> Result<Self> {
        use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
        let lib_err = |problem: String| Error::Library { library: path.to_path_buf(), problem };
        if !path.is_file() {
            return Err(lib_err("the FMU has no binary for this platform (binaries/linux64/<modelIdentifier>.so is missing)".into()));
        }
        // SAFETY: loading an FMU binary runs its initialisers: that is what importing an FMU means.
        let open = || unsafe { Library::open(Some(path), RTLD_NOW | RTLD_LOCAL) };
        let needs_python = |text: &str| text.contains("undefined symbol: Py") || text.contains("undefined symbol: _Py");
        let library = match open() {
            Ok(l) => l,
            // The Python runtime is missing from the process (pythonfmu): find it, load it, retry.
            Err(e) if needs_python(&e.to_string()) => {
                let text = e.to_string();
                let (lib, exe, _) = super::python::find_libpython()
                    .map_err(|tried| lib_err(format!("cannot load the library: {text}; this FMU needs the Python runtime and none was found ({tried}): run with --preload <path to libpython3.X.so>")))?;
                preload(&lib)?;
                eprintln!("note: {} needs the Python runtime: loaded {} (of {exe}; --preload overrides)", path.display(), lib.display());
                // SAFETY: as above.
                unsafe { Library::open(Some(path), RTLD_NOW | RTLD_LOCAL) }
                    .map_err(|e| lib_err(format!("cannot load the library even with {} loaded: {e}; run with --preload <path to the libpython3.X.so it was built for>", lib.display())))?
            }
            Err(e) => return Err(lib_err(format!("cannot load the library: {e}"))),
        };
        fn sym<T: Copy>(lib: &libloading::os::unix::Library, name: &str) -> Option<T> {
            let mut cname = name.as_bytes().to_vec();
            cname.push(0);
            // SAFETY: T is the FMI 2.0 function type of `name` (fmi2FunctionTypes.h).
            unsafe { lib.get::<T>(&cname) }.ok().map(|s| *s)
        }
        let missing = |name: &str| lib_err(format!("the library does not export the required function {name}"));
        macro_rules! req {
            ($name:literal, $ty:ty) => {
                sym::<Req<$ty>>(&library, $name).ok_or_else(|| missing($name))?
            };
        }
        macro_rules! opt {
            ($name:literal, $ty:ty, $needed:expr) => {{
                let s = sym::<Req<$ty>>(&library, $name);
                if $needed && s.is_none() {
                    return Err(lib_err(format!("the model description needs {} but the library does not export it", $name)));
                }
                s
            }};
        }
        Ok(Fmi2Api {
            get_types_platform: req!("fmi2GetTypesPlatform", f::fmi2GetTypesPlatformTYPE),
            get_version: req!("fmi2GetVersion", f::fmi2GetVersionTYPE),
            set_debug_logging: req!("fmi2SetDebugLogging", f::fmi2SetDebugLoggingTYPE),
            instantiate: req!("fmi2Instantiate", f::fmi2InstantiateTYPE),
            free_instance: req!("fmi2FreeInstance", f::fmi2FreeInstanceTYPE),
            setup_experiment: req!("fmi2SetupExperiment", f::fmi2SetupExperimentTYPE),
            enter_initialization_mode: req!("fmi2EnterInitializationMode", f::fmi2EnterInitializationModeTYPE),
            exit_initialization_mode: req!("fmi2ExitInitializationMode", f::fmi2ExitInitializationModeTYPE),
            terminate: req!("fmi2Terminate", f::fmi2TerminateTYPE),
            reset: req!("fmi2Reset", f::fmi2ResetTYPE),
            get_real: req!("fmi2GetReal", f::fmi2GetRealTYPE),
            get_integer: req!("fmi2GetInteger", f::fmi2GetIntegerTYPE),
            get_boolean: req!("fmi2GetBoolean", f::fmi2GetBooleanTYPE),
            get_string: req!("fmi2GetString", f::fmi2GetStringTYPE),
            set_real: req!("fmi2SetReal", f::fmi2SetRealTYPE),
            set_integer: req!("fmi2SetInteger", f::fmi2SetIntegerTYPE),
            set_boolean: req!("fmi2SetBoolean", f::fmi2SetBooleanTYPE),
            set_string: req!("fmi2SetString", f::fmi2SetStringTYPE),
            do_step: req!("fmi2DoStep", f::fmi2DoStepTYPE),
            set_real_input_derivatives: opt!("fmi2SetRealInputDerivatives", f::fmi2SetRealInputDerivativesTYPE, needs_input_derivatives),
            get_real_output_derivatives: opt!("fmi2GetRealOutputDerivatives", f::fmi2GetRealOutputDerivativesTYPE, needs_output_derivatives),
            get_status: opt!("fmi2GetStatus", f::fmi2GetStatusTYPE, false),
            get_real_status: opt!("fmi2GetRealStatus", f::fmi2GetRealStatusTYPE, false),
            get_boolean_status: opt!("fmi2GetBooleanStatus", f::fmi2GetBooleanStatusTYPE, false),
            _library: library,
        })
    }

    /// fmi2GetVersion and fmi2GetTypesPlatform as strings.
    pub fn version_and_platform(&self) -> (String, String) {
        // SAFETY: both return static NUL-terminated strings per the standard (null checked).
        let s = |p: *const std::ffi::c_char| {
            if p.is_null() { String::from("(null)") } else { unsafe { std::ffi::CStr::from_ptr(p) }.to_string_lossy().into_owned() }
        };
        unsafe { (s((self.get_version)()), s((self.get_types_platform)())) }
    }
}

/// binaries/linux64/<modelIdentifier>.so inside an unpacked FMU.
pub fn binary_path(root: &Path, model_identifier: &str) -> PathBuf {
    root.join("binaries").join(platform_dir()).join(format!("{model_identifier}.so"))
}

pub fn platform_dir() -> &'static str {
    if cfg!(target_pointer_width = "64") { "linux64" } else { "linux32" }
}
