//! Unpacks a .fmu (a zip archive) into a private temporary directory, refusing entries that
//! would land outside it: absolute paths, `..` components and symbolic links that leave it.

use crate::error::{Error, Result};
use std::fs;
use std::io::Read;
use std::path::{Component, Path, PathBuf};

/// Entries larger than this are refused: a modelDescription or binary of this size is not an FMU
/// but a zip bomb.
const MAX_ENTRY_BYTES: u64 = 2 << 30;

/// Unpacks `fmu` into a fresh temporary directory (removed when the returned value drops).
pub fn unpack(fmu: &Path) -> Result<tempfile::TempDir> {
    let err = |problem: String| Error::Archive { fmu: fmu.to_path_buf(), problem };
    if !fmu.exists() {
        return Err(Error::Other(super::locate::not_found(fmu)));
    }
    let file = fs::File::open(fmu).map_err(|e| err(format!("cannot open the FMU: {e}")))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| err(format!("not a valid FMU (zip) archive: {e}")))?;
    let dir = tempfile::Builder::new().prefix("harness-fmu-").tempdir().map_err(|e| err(format!("cannot create a temporary directory: {e}")))?;
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(|e| err(format!("entry {i}: {e}")))?;
        let name = entry.name().to_string();
        let rel = safe_relative(&name).map_err(|why| err(format!("refusing entry '{name}': {why}")))?;
        if rel.as_os_str().is_empty() {
            continue;
        }
        let target = dir.path().join(&rel);
        if entry.is_dir() {
            fs::create_dir_all(&target).map_err(|e| err(format!("entry '{name}': {e}")))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent).map_err(|e| err(format!("entry '{name}': {e}")))?;
        }
        if entry.size() > MAX_ENTRY_BYTES {
            return Err(err(format!("refusing entry '{name}': {} bytes is more than the {MAX_ENTRY_BYTES} allowed", entry.size())));
        }
        if entry.is_symlink() {
            let mut link = String::new();
            entry.read_to_string(&mut link).map_err(|e| err(format!("entry '{name}': unreadable link target: {e}")))?;
            // The link is resolved relative to the directory that holds it.
            let parent_rel = rel.parent().unwrap_or(Path::new(""));
            if Path::new(&link).is_absolute() || !stays_inside(&parent_rel.join(&link)) {
                return Err(err(format!("refusing entry '{name}': it is a link to '{link}', which leaves the FMU directory")));
            }
            std::os::unix::fs::symlink(&link, &target).map_err(|e| err(format!("entry '{name}': {e}")))?;
            continue;
        }
        let mut out = fs::File::create(&target).map_err(|e| err(format!("entry '{name}': {e}")))?;
        let copied = std::io::copy(&mut (&mut entry).take(MAX_ENTRY_BYTES + 1), &mut out).map_err(|e| err(format!("entry '{name}': {e}")))?;
        if copied > MAX_ENTRY_BYTES {
            return Err(err(format!("refusing entry '{name}': it inflates to more than {MAX_ENTRY_BYTES} bytes")));
        }
        #[cfg(unix)]
        if let Some(mode) = entry.unix_mode() {
            use std::os::unix::fs::PermissionsExt;
            // Keep the permission bits only (no setuid/setgid/sticky), and keep files readable.
            let _ = fs::set_permissions(&target, fs::Permissions::from_mode((mode & 0o777) | 0o400));
        }
    }
    Ok(dir)
}

/// The entry name as a relative path that stays inside the unpack directory, or why not.
pub fn safe_relative(name: &str) -> std::result::Result<PathBuf, &'static str> {
    if name.contains('\0') {
        return Err("the name contains a NUL character");
    }
    // Zip names use '/', but some Windows tools write '\': treat both as separators.
    let normalised = name.replace('\\', "/");
    if normalised.starts_with('/') {
        return Err("it is an absolute path");
    }
    if normalised.len() >= 2 && normalised.as_bytes()[1] == b':' {
        return Err("it is an absolute path with a drive letter");
    }
    let mut out = PathBuf::new();
    for part in normalised.split('/') {
        match part {
            "" | "." => {}
            ".." => return Err("it contains a '..' component"),
            p => out.push(p),
        }
    }
    Ok(out)
}

/// Whether a relative path, with `..` resolved lexically, stays inside its root.
fn stays_inside(path: &Path) -> bool {
    let mut depth: i64 = 0;
    for c in path.components() {
        match c {
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
            Component::ParentDir => {
                depth -= 1;
                if depth < 0 {
                    return false;
                }
            }
            Component::RootDir | Component::Prefix(_) => return false,
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_that_leave_the_directory_are_refused() {
        assert_eq!(safe_relative("/etc/passwd"), Err("it is an absolute path"));
        assert_eq!(safe_relative("C:/x.dll"), Err("it is an absolute path with a drive letter"));
        assert_eq!(safe_relative("binaries/../../x"), Err("it contains a '..' component"));
        assert_eq!(safe_relative("..\\x"), Err("it contains a '..' component"));
        assert_eq!(safe_relative("binaries/linux64/a.so").unwrap(), PathBuf::from("binaries/linux64/a.so"));
        assert_eq!(safe_relative("./resources/").unwrap(), PathBuf::from("resources"));
    }

    #[test]
    fn link_targets_are_resolved_lexically() {
        assert!(stays_inside(Path::new("resources/../binaries/x")));
        assert!(!stays_inside(Path::new("resources/../../x")));
        assert!(!stays_inside(Path::new("../x")));
    }
}
