//! The thesis's published numbers: `reference/thesis-tables.toml` (provenance in
//! reference/README.md), embedded in the binary so the reproduction runs anywhere. Nothing here
//! holds a number: every value the report compares with comes from that file.

use std::path::PathBuf;

/// The parsed reference file.
#[derive(Clone)]
pub struct Thesis {
    pub path: PathBuf,
    root: toml::Table,
}

impl Thesis {
    /// The reference file's text as committed (reference/thesis-tables.toml).
    pub const TEXT: &'static str = include_str!("../../reference/thesis-tables.toml");

    /// The committed reference values.
    pub fn embedded() -> Result<Self, String> {
        Self::parse(Self::TEXT, PathBuf::from("reference/thesis-tables.toml"))
    }

    pub fn parse(text: &str, path: PathBuf) -> Result<Self, String> {
        let root: toml::Table = toml::from_str(text).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Thesis { path, root })
    }

    /// The value at a key path, e.g. `["frequencies", "4cyl", "model_7dof"]`.
    pub fn get(&self, keys: &[&str]) -> Result<&toml::Value, String> {
        let mut t = &self.root;
        for (i, k) in keys.iter().enumerate() {
            let v = t.get(*k).ok_or_else(|| format!("{}: missing key `{}`", self.path.display(), keys[..=i].join(".")))?;
            if i + 1 == keys.len() {
                return Ok(v);
            }
            t = v.as_table().ok_or_else(|| format!("{}: `{}` is not a table", self.path.display(), keys[..=i].join(".")))?;
        }
        Err("empty key path".into())
    }

    pub fn table(&self, keys: &[&str]) -> Result<&toml::Table, String> {
        self.get(keys)?.as_table().ok_or_else(|| format!("{}: `{}` is not a table", self.path.display(), keys.join(".")))
    }

    pub fn f64(&self, keys: &[&str]) -> Result<f64, String> {
        as_f64(self.get(keys)?).ok_or_else(|| format!("{}: `{}` is not a number", self.path.display(), keys.join(".")))
    }

    pub fn floats(&self, keys: &[&str]) -> Result<Vec<f64>, String> {
        let v = self.get(keys)?;
        floats_of(v).ok_or_else(|| format!("{}: `{}` is not an array of numbers", self.path.display(), keys.join(".")))
    }

    pub fn strings(&self, keys: &[&str]) -> Result<Vec<String>, String> {
        let v = self.get(keys)?;
        v.as_array()
            .and_then(|a| a.iter().map(|x| x.as_str().map(str::to_string)).collect::<Option<Vec<_>>>())
            .ok_or_else(|| format!("{}: `{}` is not an array of strings", self.path.display(), keys.join(".")))
    }

    pub fn text(&self, keys: &[&str]) -> Result<String, String> {
        self.get(keys)?.as_str().map(str::to_string).ok_or_else(|| format!("{}: `{}` is not a string", self.path.display(), keys.join(".")))
    }

    /// An `{ a = [...], a_w = [...] }` entry (axes fore-aft, vertical, pitch; or one number).
    pub fn a_aw(&self, keys: &[&str]) -> Result<(Vec<f64>, Vec<f64>), String> {
        let t = self.table(keys)?;
        let one = |k: &str| -> Result<Vec<f64>, String> {
            let v = t.get(k).ok_or_else(|| format!("{}: `{}.{k}` missing", self.path.display(), keys.join(".")))?;
            as_f64(v).map(|x| vec![x]).or_else(|| floats_of(v)).ok_or_else(|| format!("{}: `{}.{k}` is not numeric", self.path.display(), keys.join(".")))
        };
        Ok((one("a")?, one("a_w")?))
    }
}

fn as_f64(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

fn floats_of(v: &toml::Value) -> Option<Vec<f64>> {
    v.as_array()?.iter().map(as_f64).collect()
}

/// The first decimal number in a label such as "0.75 X_a", "k_a = 2.0 k_t" or "f=1.5 Hz".
pub fn first_number(label: &str) -> Option<f64> {
    numbers(label).into_iter().next()
}

/// Every decimal number in a label, in order ("f=1.5 Hz, zeta=0.3" gives [1.5, 0.3]).
pub fn numbers(label: &str) -> Vec<f64> {
    let mut out = Vec::new();
    let mut cur = String::new();
    for ch in label.chars().chain(std::iter::once(' ')) {
        if ch.is_ascii_digit() || (ch == '.' && !cur.is_empty()) {
            cur.push(ch);
        } else if !cur.is_empty() {
            if let Ok(x) = cur.trim_end_matches('.').parse() {
                out.push(x);
            }
            cur.clear();
        }
    }
    out
}
