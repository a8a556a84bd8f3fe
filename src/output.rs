//! Output files that are either complete or absent.
//!
//! **Owns:** writing a result file (CSV, SVG, component YAML) through a temporary file in
//! the target's folder, renamed over the target only when the writer succeeded, and removed
//! when it failed; creating the folder the user named.
//! **Must not:** know what is written.

use std::io;
use std::path::{Path, PathBuf};

/// The hidden temporary file next to `path` that [`write_atomically`] writes first.
fn temporary(path: &Path) -> (PathBuf, PathBuf) {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf();
    let name = path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| "output".into());
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    (dir, tmp)
}

/// Create `path`'s folder, let `write` fill a temporary file beside it, and rename that over
/// `path` if `write` succeeded; otherwise remove it. A reader never sees half a file, and a
/// failure leaves no debris.
pub fn write_atomically(path: &Path, write: impl FnOnce(&Path) -> io::Result<()>) -> io::Result<()> {
    let (dir, tmp) = temporary(path);
    std::fs::create_dir_all(&dir)?;
    match write(&tmp).and_then(|()| std::fs::rename(&tmp, path)) {
        Ok(()) => Ok(()),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// A plotting (or other) error as an I/O error, for writers passed to [`write_atomically`].
pub fn other(e: impl std::fmt::Display) -> io::Error {
    io::Error::other(e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_writer_leaves_neither_target_nor_temporary() {
        let dir = std::env::temp_dir().join(format!("hydronet-output-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let target = dir.join("sub").join("x.csv");
        let err = write_atomically(&target, |tmp| {
            std::fs::write(tmp, "half")?;
            Err(other("plot failed"))
        });
        assert!(err.is_err());
        assert!(!target.exists());
        assert_eq!(std::fs::read_dir(target.parent().unwrap()).unwrap().count(), 0);
        write_atomically(&target, |tmp| std::fs::write(tmp, "whole")).unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "whole");
        assert_eq!(std::fs::read_dir(target.parent().unwrap()).unwrap().count(), 1);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
