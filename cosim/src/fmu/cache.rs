//! Reuse of an unpacked, loaded FMU within the process: a sweep's jobs load the same FMU again
//! and again, and unpacking plus dlopen is most of a short job (0.07-0.16 s of 0.2-0.3 s).
//!
//! - Keyed by the canonical path and the file's identity (device, inode, size, modification and
//!   change times, and every entry's name, size and CRC-32 from the zip's central directory), so
//!   an FMU rewritten in place, even within the file system's timestamp granularity, is loaded
//!   anew. Reading the central directory costs microseconds.
//! - Live entries are weak: an FMU is shared while some [`super::Fmu`] or instance holds it, and
//!   its library is closed and its directory deleted when the last one drops. A [`KeepLoaded`]
//!   scope (held by a sweep) also keeps the FMUs loaded meanwhile alive, so jobs that run one
//!   after another find them; they are released when the last scope ends.
//! - FMUs that declare `canBeInstantiatedOnlyOncePerProcess` are never shared (see
//!   [`super::Fmu::load`]).
//!
//! The table is behind one mutex, taken only to look up and insert (never while unpacking or
//! loading: two threads missing at once each load a copy, which is harmless).

use super::Loaded;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError, Weak};

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(super) struct Key {
    path: PathBuf,
    dev: u64,
    ino: u64,
    len: u64,
    mtime: (i64, i64),
    ctime: (i64, i64),
    entries: Vec<(String, u64, u32)>,
}

impl Key {
    /// None when the file cannot be identified: the caller loads it uncached (and reports why
    /// it cannot be read, if it cannot).
    pub(super) fn of(path: &Path) -> Option<Key> {
        use std::os::unix::fs::MetadataExt;
        let path = std::fs::canonicalize(path).ok()?;
        let file = std::fs::File::open(&path).ok()?;
        let m = file.metadata().ok()?;
        let mut zip = zip::ZipArchive::new(file).ok()?;
        let mut entries = Vec::with_capacity(zip.len());
        for i in 0..zip.len() {
            let e = zip.by_index_raw(i).ok()?;
            entries.push((e.name().to_string(), e.size(), e.crc32()));
        }
        Some(Key { path, dev: m.dev(), ino: m.ino(), len: m.len(), mtime: (m.mtime(), m.mtime_nsec()), ctime: (m.ctime(), m.ctime_nsec()), entries })
    }
}

#[derive(Default)]
struct Table {
    live: HashMap<Key, Weak<Loaded>>,
    kept: Vec<Arc<Loaded>>,
    scopes: usize,
}

static TABLE: Mutex<Option<Table>> = Mutex::new(None);

fn table() -> MutexGuard<'static, Option<Table>> {
    // The table holds no invariant a panic elsewhere could break.
    TABLE.lock().unwrap_or_else(PoisonError::into_inner)
}

pub(super) fn get(key: &Key) -> Option<Arc<Loaded>> {
    let mut t = table();
    let t = t.get_or_insert_with(Table::default);
    let hit = t.live.get(key).and_then(Weak::upgrade);
    match &hit {
        None => {
            t.live.remove(key);
        }
        // It may have been loaded before the current scopes began.
        Some(l) if t.scopes > 0 && !t.kept.iter().any(|k| Arc::ptr_eq(k, l)) => t.kept.push(l.clone()),
        Some(_) => {}
    }
    hit
}

pub(super) fn insert(key: Key, loaded: &Arc<Loaded>) {
    let mut t = table();
    let t = t.get_or_insert_with(Table::default);
    t.live.retain(|_, w| w.strong_count() > 0);
    t.live.insert(key, Arc::downgrade(loaded));
    if t.scopes > 0 {
        t.kept.push(loaded.clone());
    }
}

/// While one of these lives, every FMU loaded (or found) through the cache stays loaded, so a
/// sweep's jobs that run one after another unpack and dlopen each FMU once. Dropping the last
/// scope releases them (directories are deleted when their last instance is freed).
pub struct KeepLoaded(());

/// Starts a [`KeepLoaded`] scope.
pub fn keep_loaded() -> KeepLoaded {
    let mut t = table();
    t.get_or_insert_with(Table::default).scopes += 1;
    KeepLoaded(())
}

impl Drop for KeepLoaded {
    fn drop(&mut self) {
        let released = {
            let mut t = table();
            let t = t.get_or_insert_with(Table::default);
            t.scopes -= 1;
            if t.scopes == 0 { std::mem::take(&mut t.kept) } else { Vec::new() }
        };
        // Outside the lock: closing a library runs its finalisers.
        drop(released);
    }
}
