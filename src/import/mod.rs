//! Importers of other tools' network files into hydronet circuit files.
//!
//! **Owns:** reading a foreign format (EPANET's `.inp`: [`epanet`]) and writing the
//! equivalent hydronet YAML text, with located errors (file:line) for what it cannot carry.
//! **Must not:** build or solve circuits itself (the YAML goes through the normal loader, so
//! an imported network is checked like any other file).

pub mod epanet;

use std::path::Path;

/// `hydronet import FORMAT FILE -o OUT`: read `file` in `format`, write the circuit file
/// `out`; returns the line to print.
pub fn import_file(format: &str, file: &Path, out: &Path) -> Result<String, String> {
    if format != "epanet" {
        return Err(format!("unknown import format `{format}`; the one importer is `epanet` (an EPANET .inp file)"));
    }
    let text = crate::limits::read_text(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let net = epanet::parse(&text).map_err(|e| format!("{}:{}: {}", file.display(), e.line, e.message))?;
    let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "imported".into());
    let yaml = net.to_yaml(&stem);
    crate::output::write_atomically(out, |tmp| std::fs::write(tmp, &yaml))
        .map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(format!(
        "wrote {} ({} junctions, {} fixed heads, {} pipes)",
        out.display(),
        net.junctions.len(),
        net.fixed.len(),
        net.pipes.len()
    ))
}
