//! Packaging: the .fmu archive (modelDescription.xml, the shared library under
//! binaries/<platform>/<modelIdentifier>.so, documentation/index.html) from a built cdylib.

use crate::description::{model_description, real_text};
use crate::model::Model;
use crate::structure::derive;
use crate::variable::Causality;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The FMI 2.0 platform folder of the host this was compiled for.
pub fn platform() -> &'static str {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => "linux64",
        ("linux", "x86") => "linux32",
        ("macos", _) => "darwin64",
        ("windows", "x86_64") => "win64",
        _ => "unknown",
    }
}

/// documentation/index.html: the model's equations (Markdown) and the generated variable table.
pub fn documentation<M: Model>() -> Result<String, String> {
    let mut html = String::new();
    let parser = pulldown_cmark::Parser::new_ext(M::DOCUMENTATION, pulldown_cmark::Options::all());
    pulldown_cmark::html::push_html(&mut html, parser);
    let start = M::default();
    let variables = M::variables();
    let structure = derive(&variables)?;
    let mut rows = String::new();
    for (vr, v) in variables.iter().enumerate() {
        let start_text = if v.has_start() { real_text(v.value_f64(&start)) } else { String::new() };
        let range = if v.min.is_some() || v.max.is_some() { v.range_text() } else { String::new() };
        let deps = match (v.causality, structure.direct[vr].as_slice()) {
            (Causality::Output, []) => "none".to_string(),
            (Causality::Output, inputs) => inputs.iter().map(|&j| variables[j].name).collect::<Vec<_>>().join(", "),
            _ => String::new(),
        };
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{vr}</td><td>{:?}</td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{start_text}</td><td>{range}</td><td>{deps}</td><td>{}</td></tr>\n",
            v.name,
            v.scalar_type(),
            v.causality,
            v.variability,
            v.unit.unwrap_or(""),
            escape(v.description)
        ));
    }
    Ok(format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{name}</title>\
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;font-size:90%}}</style></head><body>\n\
<h1>{name}</h1>\n<p>{desc}</p>\n{html}\n<h2>Variables</h2>\n\
<table><tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>range</th><th>direct dependencies</th><th>description</th></tr>\n{rows}</table>\n</body></html>\n",
        name = M::NAME,
        desc = escape(M::DESCRIPTION),
    ))
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Writes `<out_dir>/<NAME>.fmu` around the built shared library `library`.
pub fn write_fmu<M: Model>(library: &Path, out_dir: &Path) -> Result<PathBuf, String> {
    let xml = model_description::<M>()?;
    let binary = std::fs::read(library).map_err(|e| format!("cannot read the built library {}: {e}", library.display()))?;
    std::fs::create_dir_all(out_dir).map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
    let path = out_dir.join(format!("{}.fmu", M::NAME));
    let file = std::fs::File::create(&path).map_err(|e| format!("cannot create {}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let entries: [(String, Vec<u8>); 3] = [
        ("modelDescription.xml".into(), xml.into_bytes()),
        (format!("binaries/{}/{}.so", platform(), M::NAME), binary),
        ("documentation/index.html".into(), documentation::<M>()?.into_bytes()),
    ];
    for (name, data) in entries {
        zip.start_file(name.as_str(), options).map_err(|e| format!("{}: {e}", path.display()))?;
        zip.write_all(&data).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    zip.finish().map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}
