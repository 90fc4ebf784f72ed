//! FMU import: unpack the archive, parse and check modelDescription.xml, load the binary and
//! instantiate. Nothing here knows which exporter wrote the FMU.

pub mod archive;
pub mod cache;
pub mod description;
pub mod instance;
pub mod library;
pub mod locate;
pub mod logger;
pub mod proxy;
pub mod python;

pub use description::{Causality, ModelDescription, ScalarVariable, VarType, Variability};
pub use instance::{Instance, StepOutcome};
pub use proxy::Slave;
pub use cache::{KeepLoaded, keep_loaded};
pub use library::preload;

use crate::error::{Error, Result};
use library::Fmi2Api;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What instances share: the library, the unpacked files (resources) and what was read from them.
pub(crate) struct Loaded {
    pub(crate) api: Fmi2Api,
    description: ModelDescription,
    binary_version: String,
    types_platform: String,
    // After `api`: the library is closed before its files are deleted.
    dir: tempfile::TempDir,
}

/// A loaded FMU, ready to instantiate.
pub struct Fmu {
    pub path: PathBuf,
    pub description: ModelDescription,
    /// fmi2GetVersion / fmi2GetTypesPlatform as reported by the binary.
    pub binary_version: String,
    pub types_platform: String,
    loaded: Arc<Loaded>,
}

/// Unpacks and parses only the model description (no code is loaded).
pub fn read_description(path: &Path) -> Result<(ModelDescription, tempfile::TempDir)> {
    let dir = archive::unpack(path)?;
    let md = parse_unpacked(path, dir.path())?;
    Ok((md, dir))
}

fn parse_unpacked(fmu: &Path, dir: &Path) -> Result<ModelDescription> {
    let file = dir.join("modelDescription.xml");
    let label = format!("{}/modelDescription.xml", fmu.display());
    let bytes =
        std::fs::read(&file).map_err(|_| Error::Description { file: label.clone(), problem: "the FMU has no modelDescription.xml at its root".into() })?;
    let text = String::from_utf8(bytes).map_err(|_| Error::Description { file: label.clone(), problem: "not UTF-8 text".into() })?;
    ModelDescription::parse(&text, &label)
}

impl Fmu {
    /// Unpacks `path` into a private temporary directory, checks the model description and
    /// loads `binaries/linux64/<modelIdentifier>.so` with every required function resolved.
    ///
    /// Within a process an FMU already loaded from the same unchanged file is reused (one
    /// unpacked directory and one library for all its instances, see [`cache`]), unless it
    /// declares `canBeInstantiatedOnlyOncePerProcess`: then every load unpacks its own copy, so
    /// the dynamic loader maps a separate image of the binary (a distinct file) with its own
    /// static data, and [`Fmu::instantiate`] allows one live instance per load. (That isolates
    /// the FMU's own binary, not libraries it links; the standard's strict reading is one
    /// instance per process.)
    pub fn load(path: &Path) -> Result<Fmu> {
        let key = cache::Key::of(path);
        let loaded = match key.as_ref().and_then(cache::get) {
            Some(l) => l,
            None => {
                let l = Arc::new(Self::load_uncached(path)?);
                if let Some(k) = key
                    && !l.description.co_simulation.can_be_instantiated_only_once_per_process
                {
                    cache::insert(k, &l);
                }
                l
            }
        };
        Ok(Fmu {
            path: path.to_path_buf(),
            description: loaded.description.clone(),
            binary_version: loaded.binary_version.clone(),
            types_platform: loaded.types_platform.clone(),
            loaded,
        })
    }

    fn load_uncached(path: &Path) -> Result<Loaded> {
        let dir = archive::unpack(path)?;
        let description = parse_unpacked(path, dir.path())?;
        let cs = &description.co_simulation;
        let lib = library::binary_path(dir.path(), &cs.model_identifier);
        let api = Fmi2Api::load(&lib, cs.can_interpolate_inputs, cs.max_output_derivative_order > 0).map_err(|e| match e {
            Error::Library { problem, .. } => Error::Library { library: path.join(lib.strip_prefix(dir.path()).unwrap_or(&lib)), problem },
            other => other,
        })?;
        let (binary_version, types_platform) = api.version_and_platform();
        if binary_version != "2.0" {
            return Err(Error::Library { library: path.to_path_buf(), problem: format!("fmi2GetVersion returned \"{binary_version}\", not \"2.0\"") });
        }
        if types_platform != "default" {
            return Err(Error::Library {
                library: path.to_path_buf(),
                problem: format!("fmi2GetTypesPlatform returned \"{types_platform}\", not \"default\""),
            });
        }
        // The resource location must exist for FMUs that open files relative to it.
        let _ = std::fs::create_dir_all(dir.path().join("resources"));
        Ok(Loaded { api, description, binary_version, types_platform, dir })
    }

    /// The unpacked directory (alive as long as this FMU or one of its instances is).
    pub fn unpacked_dir(&self) -> &Path {
        self.loaded.dir.path()
    }

    /// `file:///abs/path/resources` (RFC 3986 percent-encoded), as fmi2Instantiate expects.
    pub fn resource_uri(&self) -> String {
        file_uri(&self.loaded.dir.path().join("resources"))
    }

    /// fmi2Instantiate as co-simulation, not visible, logging as `log` says (a bool is
    /// `verbose`: false prints warnings and worse, true everything with the FMU's debug logging
    /// on). Categories the FMU does not declare are refused with the ones it has.
    pub fn instantiate(&self, name: &str, log: impl Into<logger::Logging>) -> Result<Instance> {
        let log = log.into();
        let declared = &self.description.log_categories;
        if let Some(unknown) = log.categories.iter().find(|c| !declared.contains(c)) {
            return Err(Error::Other(format!(
                "{}: log category '{unknown}' is not one of the FMU's LogCategories ({})",
                self.path.display(),
                if declared.is_empty() { "it declares none".to_string() } else { declared.join(", ") }
            )));
        }
        // Only-once FMUs are never in the cache, so another holder of `loaded` is an instance.
        if self.description.co_simulation.can_be_instantiated_only_once_per_process && Arc::strong_count(&self.loaded) > 1 {
            return Err(Error::Other(format!(
                "{}: declares canBeInstantiatedOnlyOncePerProcess and this load of it already has an instance; load the FMU again for another instance (each load is a separate copy of its binary)",
                self.path.display()
            )));
        }
        let mut instance = Instance::new(self.loaded.clone(), name, &self.description.guid, &self.resource_uri(), log.level)?;
        if log.level == logger::LogLevel::Debug {
            let categories: Vec<&str> = log.categories.iter().map(String::as_str).collect();
            instance.set_debug_logging(true, &categories)?;
        }
        Ok(instance)
    }
}

/// A `file:///` URI for an absolute path.
pub fn file_uri(path: &Path) -> String {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = String::from("file://");
    for b in abs.to_string_lossy().bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' => out.push(b as char),
            other => out.push_str(&format!("%{other:02X}")),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uri_is_absolute_and_percent_encoded() {
        assert_eq!(file_uri(Path::new("/tmp/a b/res")), "file:///tmp/a%20b/res");
        assert_eq!(file_uri(Path::new("/tmp/ü")), "file:///tmp/%C3%BC");
    }
}
