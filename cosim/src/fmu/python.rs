//! FMUs that run Python inside the importing process (pythonfmu): their binary calls the Python C
//! API without linking libpython, so the library must be in the process first. The harness finds
//! it itself (`--preload` stays the override) and, when such an FMU's `fmi2Instantiate` returns
//! NULL (typically the embedded interpreter cannot import the FMU's packages), says which
//! interpreter it used and the `PYTHONPATH` that interpreter would give.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The interpreters asked, in order: $HARNESS_PYTHON, the active venv's, `python3` on PATH.
fn interpreters() -> Vec<PathBuf> {
    let mut v = Vec::new();
    if let Some(p) = std::env::var_os("HARNESS_PYTHON") {
        v.push(PathBuf::from(p));
    }
    if let Some(venv) = std::env::var_os("VIRTUAL_ENV") {
        v.push(Path::new(&venv).join("bin/python"));
    }
    v.push(PathBuf::from("python3"));
    v
}

const QUERY: &str = "import sysconfig, os, sys, site\n\
print(os.path.join(sysconfig.get_config_var('LIBDIR') or '', sysconfig.get_config_var('LDLIBRARY') or ''))\n\
print(sys.executable)\n\
print(os.pathsep.join(site.getsitepackages()))";

/// (libpython, interpreter, its site-packages) of the first interpreter whose shared library
/// exists; else the first libpython3 `ldconfig -p` lists. Err: what was tried.
pub fn find_libpython() -> Result<(PathBuf, String, String), String> {
    let mut tried = Vec::new();
    for py in interpreters() {
        match Command::new(&py).args(["-c", QUERY]).output() {
            Ok(o) if o.status.success() => {
                let text = String::from_utf8_lossy(&o.stdout).into_owned();
                let mut lines = text.lines();
                let (lib, exe, site) = (lines.next().unwrap_or(""), lines.next().unwrap_or(""), lines.next().unwrap_or(""));
                if Path::new(lib).is_file() {
                    return Ok((PathBuf::from(lib), exe.to_string(), site.to_string()));
                }
                tried.push(format!("{}: no shared library ({lib})", py.display()));
            }
            Ok(o) => tried.push(format!("{}: {}", py.display(), String::from_utf8_lossy(&o.stderr).trim())),
            Err(e) => tried.push(format!("{}: {e}", py.display())),
        }
    }
    if let Ok(o) = Command::new("ldconfig").arg("-p").output() {
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        if let Some(lib) = text.lines().filter(|l| l.contains("libpython3")).filter_map(|l| l.split("=>").nth(1)).map(str::trim).next() {
            return Ok((PathBuf::from(lib), "(none found; from ldconfig -p)".into(), String::new()));
        }
        tried.push("ldconfig -p: no libpython3".into());
    }
    Err(tried.join("; "))
}

/// Whether the unpacked resources are pythonfmu's (it writes `resources/slavemodule.txt`).
pub fn is_pythonfmu(resource_uri: &str) -> bool {
    let dir = resource_uri.strip_prefix("file://").unwrap_or(resource_uri);
    Path::new(dir).join("slavemodule.txt").is_file()
}

/// What to tell the user when a pythonfmu FMU's instantiation failed.
pub fn instantiate_hint() -> String {
    match find_libpython() {
        Ok((lib, exe, site)) => format!(
            "this is a pythonfmu FMU: its Python code runs in the harness's process on {} (interpreter {exe}); if it cannot import its packages, run with PYTHONPATH={site} (that interpreter's site-packages), or --preload the libpython of the Python that has them",
            lib.display()
        ),
        Err(tried) => format!("this is a pythonfmu FMU, and no Python runtime was found ({tried}): --preload <path to libpython3.X.so>"),
    }
}
