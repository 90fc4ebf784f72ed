//! Unpacks a .fmu (a zip archive) into a private temporary directory. The archive is untrusted:
//! every entry is checked before anything is written (names, types, collisions, declared sizes),
//! and the bytes are counted while they are written, so a lying header cannot write past the
//! limits either.
//!
//! Refused: absolute names, `..` components, symbolic links (an FMU needs none, and a chain of
//! links each harmless on its own can point outside), device files, FIFOs and sockets, two
//! entries that land on the same path (also when they differ only in letter case or in `\`
//! against `/`, which case-insensitive file systems and Windows tools merge), and archives beyond
//! [`Limits`]. Files are created new, never through a link, in directories this code created.

use crate::error::{Error, Result};
use std::collections::{HashMap, HashSet};
use std::fs;
use std::io::{Read, Seek, SeekFrom, Write};
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};

/// The environment variable that overrides [`Limits`], e.g. `total=8GiB,entries=500000,ratio=5000`.
pub const LIMITS_VAR: &str = "HARNESS_ARCHIVE_LIMITS";

/// An entry's compression ratio is only checked above this size: small files of one repeated
/// byte (an empty table, padding) compress far more than 1000:1 and are harmless.
pub const RATIO_FROM_BYTES: u64 = 1 << 20;

/// Bounds on what one archive may unpack to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Bytes written for all entries together.
    pub total_bytes: u64,
    /// Entries in the central directory (files and directories).
    pub entries: usize,
    /// Uncompressed / compressed size of one entry larger than [`RATIO_FROM_BYTES`].
    pub ratio: u64,
}

impl Default for Limits {
    /// 2 GiB: the largest FMUs in use (embedded solvers, runtimes, lookup tables) unpack to a few
    /// hundred MB. 100 000 entries: an FMU with a bundled runtime has some thousand files.
    /// 1000:1: binaries compress about 3:1 and XML or tables 10-50:1; deflate's ceiling is about
    /// 1030:1, reached only by runs of one byte, which is what a zip bomb is made of.
    fn default() -> Self {
        Limits { total_bytes: 2 << 30, entries: 100_000, ratio: 1000 }
    }
}

impl Limits {
    /// The defaults, overridden by $HARNESS_ARCHIVE_LIMITS if it is set.
    pub fn from_env() -> std::result::Result<Limits, String> {
        match std::env::var(LIMITS_VAR) {
            Ok(s) => Limits::parse(&s).map_err(|e| format!("{LIMITS_VAR}=\"{s}\": {e}")),
            Err(std::env::VarError::NotPresent) => Ok(Limits::default()),
            Err(e) => Err(format!("{LIMITS_VAR}: {e}")),
        }
    }

    /// `total=<bytes>,entries=<n>,ratio=<r>`, any subset, the rest default; bytes take the
    /// suffixes K, M, G, T (powers of 1024, optionally written KiB, MiB, ...).
    pub fn parse(text: &str) -> std::result::Result<Limits, String> {
        let mut l = Limits::default();
        for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (key, value) = item.split_once('=').ok_or_else(|| format!("'{item}' is not key=value (keys: total, entries, ratio)"))?;
            let value = value.trim();
            let count = || value.parse::<u64>().ok().filter(|&n| n > 0).ok_or_else(|| format!("{key}={value}: expected a positive integer"));
            match key.trim() {
                "total" => l.total_bytes = parse_bytes(value).ok_or_else(|| format!("total={value}: expected bytes such as 4GiB or 500M"))?,
                "entries" => l.entries = count()? as usize,
                "ratio" => l.ratio = count()?,
                other => return Err(format!("unknown key '{other}' (keys: total, entries, ratio)")),
            }
        }
        Ok(l)
    }
}

fn parse_bytes(s: &str) -> Option<u64> {
    let digits = s.find(|c: char| !c.is_ascii_digit()).unwrap_or(s.len());
    let n: u64 = s[..digits].parse().ok()?;
    let shift = match s[digits..].trim().trim_end_matches("iB").trim_end_matches('B') {
        "" => 0,
        "K" | "k" => 10,
        "M" => 20,
        "G" => 30,
        "T" => 40,
        _ => return None,
    };
    n.checked_mul(1 << shift).filter(|&b| b > 0)
}

/// `2147483648 bytes (2 GiB)`, for messages.
fn bytes(n: u64) -> String {
    match n {
        n if n >= 1 << 30 => format!("{n} bytes ({:.3} GiB)", n as f64 / (1u64 << 30) as f64),
        n if n >= 1 << 20 => format!("{n} bytes ({:.3} MiB)", n as f64 / (1u64 << 20) as f64),
        n => format!("{n} bytes"),
    }
}

/// Unpacks `fmu` into a fresh temporary directory (removed when the returned value drops), within
/// [`Limits::from_env`].
pub fn unpack(fmu: &Path) -> Result<tempfile::TempDir> {
    let limits = Limits::from_env().map_err(Error::Other)?;
    unpack_with(fmu, &limits)
}

/// [`unpack`] with explicit limits.
pub fn unpack_with(fmu: &Path, limits: &Limits) -> Result<tempfile::TempDir> {
    if !fmu.exists() {
        return Err(Error::Other(super::locate::not_found(fmu)));
    }
    let dir = tempfile::Builder::new()
        .prefix("harness-fmu-")
        .tempdir()
        .map_err(|e| Error::Archive { fmu: fmu.to_path_buf(), problem: format!("cannot create a temporary directory: {e}") })?;
    unpack_into(fmu, dir.path(), limits)?;
    Ok(dir)
}

/// What the first pass learnt about one entry.
struct Plan {
    index: usize,
    rel: PathBuf,
    is_dir: bool,
    compressed: u64,
    mode: Option<u32>,
}

/// Unpacks `fmu` into the existing empty directory `root`. On an error, what was written so far
/// stays in `root` (within the limits); the caller removes it.
pub fn unpack_into(fmu: &Path, root: &Path, limits: &Limits) -> Result<()> {
    let err = |problem: String| Error::Archive { fmu: fmu.to_path_buf(), problem };
    let refuse = |name: &str, why: String| err(format!("refusing entry '{name}': {why}"));
    let over = |what: String| err(format!("{what}; an FMU this large is refused as a zip bomb (raise the limit with {LIMITS_VAR}, see harness/README.md)"));
    let file = fs::File::open(fmu).map_err(|e| err(format!("cannot open the FMU: {e}")))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| err(format!("not a valid FMU (zip) archive: {e}")))?;
    let raw_names = fs::File::open(fmu)
        .and_then(|f| central_directory_names(f, zip.central_directory_start(), limits.entries))
        .map_err(|e| err(format!("cannot read the FMU's central directory: {e}")))?;
    if raw_names.len() > limits.entries {
        return Err(over(format!("the archive has more than {} entries", limits.entries)));
    }
    let mut seen = HashSet::new();
    if let Some(dup) = raw_names.iter().find(|n| !seen.insert(n.as_slice())) {
        return Err(refuse(&String::from_utf8_lossy(dup), "the archive holds more than one entry of this name".into()));
    }

    // First pass, nothing written: names, types, collisions, declared sizes.
    let mut plans = Vec::with_capacity(zip.len());
    // Case-folded path -> (entry name, is a directory); directory -> an entry inside it.
    let mut taken: HashMap<String, (String, bool)> = HashMap::new();
    let mut inside: HashMap<String, String> = HashMap::new();
    let mut declared_total: u64 = 0;
    for i in 0..zip.len() {
        let entry = zip.by_index_raw(i).map_err(|e| err(format!("entry {i}: {e}")))?;
        let name = entry.name().to_string();
        let rel = safe_relative(&name).map_err(|why| refuse(&name, why.into()))?;
        let mode = entry.unix_mode();
        match mode.map(|m| m & 0o170000) {
            None | Some(0) | Some(0o100000) | Some(0o040000) => {}
            Some(0o120000) => return Err(refuse(&name, "it is a symbolic link; an FMU needs none, and links are not unpacked".into())),
            Some(t) => return Err(refuse(&name, format!("it is a {} (file type {t:o}); an FMU holds regular files and directories only", file_kind(t)))),
        }
        let is_dir = entry.is_dir() || mode.is_some_and(|m| m & 0o170000 == 0o040000);
        if rel.as_os_str().is_empty() {
            continue;
        }
        // No path may be used twice, and every ancestor must be (or become) a directory.
        let key = rel.to_string_lossy().to_lowercase();
        for ancestor in key.match_indices('/').map(|(at, _)| &key[..at]) {
            if let Some((other, false)) = taken.get(ancestor) {
                return Err(refuse(&name, format!("it would be inside '{other}', which is a file")));
            }
            inside.entry(ancestor.to_string()).or_insert_with(|| name.clone());
        }
        if let Some((other, other_dir)) = taken.get(&key)
            && !(is_dir && *other_dir)
        {
            return Err(refuse(&name, format!("it lands on the same path as the entry '{other}' (names are compared ignoring case, and '\\' as '/')")));
        }
        if let Some(other) = inside.get(&key)
            && !is_dir
        {
            return Err(refuse(&name, format!("it is a file, but the entry '{other}' is inside a directory of this name")));
        }
        taken.insert(key, (name.clone(), is_dir));
        let (size, compressed) = (entry.size(), entry.compressed_size());
        if !is_dir {
            declared_total = declared_total.saturating_add(size);
            if declared_total > limits.total_bytes {
                return Err(over(format!("the entries declare {} unpacked, more than the {} allowed", bytes(declared_total), bytes(limits.total_bytes))));
            }
            if size > RATIO_FROM_BYTES && size > limits.ratio.saturating_mul(compressed) {
                return Err(over(format!("entry '{name}' declares {} from {} compressed, a ratio above the {}:1 allowed", bytes(size), bytes(compressed), limits.ratio)));
            }
        }
        plans.push(Plan { index: i, rel, is_dir, compressed, mode });
    }
    // Second pass: write, counting the bytes actually inflated (the sizes in the headers are the
    // archive's word only).
    let mut written_total: u64 = 0;
    let mut buf = vec![0u8; 1 << 16];
    for plan in &plans {
        let mut entry = zip.by_index(plan.index).map_err(|e| err(format!("entry {}: {e}", plan.index)))?;
        let name = entry.name().to_string();
        let e_io = |e: std::io::Error| err(format!("entry '{name}': {e}"));
        let parent = if plan.is_dir { Some(plan.rel.as_path()) } else { plan.rel.parent() };
        make_dirs(root, parent.unwrap_or(Path::new(""))).map_err(|why| refuse(&name, why))?;
        if plan.is_dir {
            continue;
        }
        let target = root.join(&plan.rel);
        // create_new: O_CREAT|O_EXCL, which does not follow a link at the last component either.
        let mut out = fs::OpenOptions::new().write(true).create_new(true).custom_flags(libc::O_NOFOLLOW).open(&target).map_err(e_io)?;
        let mut written: u64 = 0;
        loop {
            let n = entry.read(&mut buf).map_err(e_io)?;
            if n == 0 {
                break;
            }
            let (entry_after, total_after) = (written + n as u64, written_total + n as u64);
            if total_after > limits.total_bytes {
                return Err(over(format!("entry '{name}' inflates past the {} allowed for the whole archive", bytes(limits.total_bytes))));
            }
            if entry_after > RATIO_FROM_BYTES && entry_after > limits.ratio.saturating_mul(plan.compressed) {
                return Err(over(format!(
                    "entry '{name}' inflates to more than {} from {} compressed, a ratio above the {}:1 allowed",
                    bytes(entry_after),
                    bytes(plan.compressed),
                    limits.ratio
                )));
            }
            out.write_all(&buf[..n]).map_err(e_io)?;
            (written, written_total) = (entry_after, total_after);
        }
        if let Some(mode) = plan.mode {
            use std::os::unix::fs::PermissionsExt;
            // Keep the permission bits only (no setuid/setgid/sticky), and keep files readable; set
            // on the open file, not by path.
            let _ = out.set_permissions(fs::Permissions::from_mode((mode & 0o777) | 0o400));
        }
    }
    Ok(())
}

fn file_kind(t: u32) -> &'static str {
    match t {
        0o020000 => "character device",
        0o060000 => "block device",
        0o010000 => "FIFO",
        0o140000 => "socket",
        _ => "special file",
    }
}

/// Creates `rel`'s directories under `root` one component at a time; each one that exists must
/// be a real directory (not a link), so nothing is ever written through a link.
fn make_dirs(root: &Path, rel: &Path) -> std::result::Result<(), String> {
    let mut at = root.to_path_buf();
    for c in rel.components() {
        at.push(c);
        match fs::create_dir(&at) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                let m = fs::symlink_metadata(&at).map_err(|e| format!("{}: {e}", at.display()))?;
                if !m.file_type().is_dir() {
                    return Err(format!("'{}' exists and is not a directory", at.strip_prefix(root).unwrap_or(&at).display()));
                }
            }
            Err(e) => return Err(format!("cannot create '{}': {e}", at.display())),
        }
    }
    Ok(())
}

/// Every name in the central directory (which starts at `start`), raw, in order, at most
/// `max + 1`: the zip reader keeps one entry per name, so without this a duplicate would be
/// skipped silently.
fn central_directory_names(file: fs::File, start: u64, max: usize) -> std::io::Result<Vec<Vec<u8>>> {
    let mut r = std::io::BufReader::new(file);
    r.seek(SeekFrom::Start(start))?;
    let mut names = Vec::new();
    let mut header = [0u8; 46];
    while names.len() <= max {
        match r.read_exact(&mut header) {
            Ok(()) if header[..4] == *b"PK\x01\x02" => {}
            Ok(()) => break,
            Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => break,
            Err(e) => return Err(e),
        }
        let le = |at: usize| u16::from_le_bytes([header[at], header[at + 1]]) as usize;
        let mut name = vec![0u8; le(28)];
        r.read_exact(&mut name)?;
        // The extra field and the comment.
        r.seek_relative((le(30) + le(32)) as i64)?;
        names.push(name);
    }
    Ok(names)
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
    fn limits_parse_with_defaults_for_what_is_not_given() {
        assert_eq!(Limits::default(), Limits { total_bytes: 2147483648, entries: 100_000, ratio: 1000 });
        assert_eq!(Limits::parse("total=8GiB").unwrap(), Limits { total_bytes: 8 << 30, ..Limits::default() });
        assert_eq!(Limits::parse("entries=5, ratio=20,total=500M").unwrap(), Limits { total_bytes: 500 << 20, entries: 5, ratio: 20 });
        assert_eq!(Limits::parse("total=4096").unwrap().total_bytes, 4096);
        assert!(Limits::parse("total=lots").unwrap_err().contains("total=lots"));
        assert!(Limits::parse("ratio=0").unwrap_err().contains("positive integer"));
        assert!(Limits::parse("size=1").unwrap_err().contains("unknown key 'size'"));
    }
}
