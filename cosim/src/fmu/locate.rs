//! Where an FMU named in a system file (or needed by a command) is found, so that a system file,
//! a copied binary or an installed `harness` work outside the checkout they came from.
//!
//! Search order, first hit wins:
//! 1. the path as written, relative to the system file (or the current directory);
//! 2. each directory given with `--fmu-path DIR` (repeatable), in order;
//! 3. each directory of the environment variable `HARNESS_FMU_PATH` (`:`-separated);
//! 4. `<directory of the harness binary>/../fmu` (the build tree's `target/fmu` for
//!    `target/release/harness`; `<prefix>/fmu` for an install into `<prefix>/bin`);
//! 5. the data directory `$XDG_DATA_HOME/harness/fmu` (default `~/.local/share/harness/fmu`),
//!    where `cargo xtask fmu --install` puts this project's FMUs.
//!
//! Steps 2-5 look for the file name alone.

use std::path::{Path, PathBuf};
use std::sync::RwLock;

/// Directories given on the command line (`--fmu-path`), searched before the environment.
/// Process-wide by design: it is the CLI's configuration, set once before any system is read.
static EXTRA: RwLock<Vec<PathBuf>> = RwLock::new(Vec::new());

/// Sets the `--fmu-path` directories (step 2).
pub fn set_search_dirs(dirs: Vec<PathBuf>) {
    *EXTRA.write().unwrap_or_else(|e| e.into_inner()) = dirs;
}

/// Steps 2-5 of the search order, as directories.
pub fn search_dirs() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = EXTRA.read().unwrap_or_else(|e| e.into_inner()).clone();
    if let Some(v) = std::env::var_os("HARNESS_FMU_PATH") {
        dirs.extend(std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()));
    }
    if let Some(bin_dir) = std::env::current_exe().ok().and_then(|e| e.parent().map(Path::to_path_buf)) {
        dirs.push(bin_dir.join("..").join("fmu"));
    }
    if let Some(d) = data_dir() {
        dirs.push(d);
    }
    dirs
}

/// `$XDG_DATA_HOME/harness/fmu`, default `~/.local/share/harness/fmu`.
pub fn data_dir() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_DATA_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local").join("share")))?;
    Some(base.join("harness").join("fmu"))
}

/// `written` if it exists, else the first FMU of that file name along the search order.
pub fn resolve(written: &Path) -> Option<PathBuf> {
    if written.is_file() {
        return Some(written.to_path_buf());
    }
    let name = written.file_name()?;
    search_dirs().into_iter().map(|d| d.join(name)).find(|p| p.is_file())
}

/// Like [`resolve`], or an error message naming every place looked at and how to get the file.
pub fn find(written: &Path) -> Result<PathBuf, String> {
    resolve(written).ok_or_else(|| not_found(written))
}

/// The message for an FMU found nowhere.
pub fn not_found(written: &Path) -> String {
    let dirs = search_dirs().iter().map(|d| format!("\n  {}", d.display())).collect::<String>();
    format!(
        "FMU {} not found; also looked for {} in:{dirs}\n(give its folder with --fmu-path DIR or HARNESS_FMU_PATH; this project's FMUs are built by `cargo xtask fmu` into target/fmu, and `cargo xtask fmu --install` copies them to the data directory)",
        written.display(),
        written.file_name().map_or_else(|| "it".into(), |n| n.to_string_lossy().into_owned())
    )
}
