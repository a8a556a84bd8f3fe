//! Output files that are either complete or absent, and that never replace what they should
//! not.
//!
//! **Owns:** the one writer of every result file (CSV, SVG, JSON, component and model YAML):
//! [`write_atomically`]; what it does with each kind of target; the cleanup of its temporary
//! files on every exit path; the checks the command line makes on an output before the work
//! ([`prepare_file`], [`prepare_study_folder`]).
//! **Must not:** know what is written.
//!
//! # What happens to the target
//! As `cp` and `sort -o` do:
//! - **a regular file, or none yet:** the writer fills a hidden temporary file beside it
//!   (`.NAME.PID.N.tmp`), which is renamed over the target only when the writer succeeded and
//!   removed otherwise: a reader never sees half a file, a failure leaves no debris. A file
//!   that is replaced keeps its permission bits.
//! - **a symbolic link:** followed; the file it points to is written as above (the link
//!   stays a link). A dangling link writes the file it names.
//! - **a special file** (`/dev/null`, `/dev/full`, a FIFO, a terminal): written through in
//!   place, never replaced. A write error there (`/dev/full`: no space left on device) is an
//!   error like any other.
//! - **a read-only file** (no write permission bit, or one this user may not open for
//!   writing) is refused, and so is a folder.
//!
//! # Cleanup
//! Each temporary file is registered while it exists. It is removed when the writer fails,
//! when the writer panics (a drop guard), and, once [`install_signal_cleanup`] has run (the
//! binary does it first thing), when the process is stopped by SIGINT, SIGTERM or SIGHUP:
//! a signal thread removes what is registered, then ends the process by the same signal.
//! Renaming and the signal's removal exclude each other (one lock), so a finished file is
//! never removed and a temporary never outlives the process. Only `kill -9` can leave one.
//!
//! # Folders
//! [`write_atomically`] creates a missing folder of the target (the library's callers name
//! folders of their own). The command line decides before the work whether it may:
//! [`prepare_file`] refuses a missing folder unless asked to create it (`--mkdir`, or the
//! command's documented behaviour, and then says so on stderr), and
//! [`prepare_study_folder`] refuses a folder that already holds an earlier study's files
//! unless `--force` is given.

use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

/// The temporary files that exist now.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static COUNTER: AtomicU64 = AtomicU64::new(0);

fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|p| p.into_inner())
}

/// The temporary files now registered (for tests).
pub fn live_temporaries() -> Vec<PathBuf> {
    live().clone()
}

/// What an output path is, with symbolic links followed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// A regular file that this process may write (the path with links followed).
    Regular(PathBuf),
    /// Nothing yet (the path with links followed).
    Missing(PathBuf),
    /// A device, FIFO or socket: written through in place.
    Special(PathBuf),
}

impl Target {
    pub fn path(&self) -> &Path {
        match self {
            Target::Regular(p) | Target::Missing(p) | Target::Special(p) => p,
        }
    }
}

/// `path` with its symbolic links followed (at most 40, as the kernel does).
fn follow_links(path: &Path) -> io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let t = std::fs::read_link(&p)?;
                p = if t.is_absolute() { t } else { p.parent().unwrap_or(Path::new("")).join(t) };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

/// What writing `path` would do, or why it is refused (a folder, a read-only file).
pub fn target(path: &Path) -> io::Result<Target> {
    let real = follow_links(path)?;
    match std::fs::metadata(&real) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(Target::Missing(real)),
        Err(e) => Err(e),
        Ok(m) if m.is_dir() => {
            Err(io::Error::new(io::ErrorKind::InvalidInput, "it is a folder; name a file inside it"))
        }
        Ok(m) if m.is_file() => {
            let shown =
                if real == path { String::new() } else { format!(" (`{}`, where the link points)", real.display()) };
            if m.permissions().readonly() {
                return Err(io::Error::new(io::ErrorKind::PermissionDenied, format!("the file is read-only{shown}; hydronet does not replace it: make it writable (`chmod u+w`) or choose another output")));
            }
            // may this user write it? (opening for writing without truncating changes nothing)
            if let Err(e) = std::fs::OpenOptions::new().write(true).open(&real) {
                return Err(io::Error::new(e.kind(), format!("the file cannot be opened for writing{shown}: {e}")));
            }
            Ok(Target::Regular(real))
        }
        Ok(_) => Ok(Target::Special(real)),
    }
}

/// A registered temporary file, removed on drop unless it was renamed into place.
struct Temporary {
    path: PathBuf,
    kept: bool,
}

impl Temporary {
    /// Create a new temporary file beside `target` (never one that exists).
    fn create(target: &Path) -> io::Result<Temporary> {
        let dir = target.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let name = target.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| "output".into());
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let path = dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
            let mut reg = live();
            reg.push(path.clone());
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(_) => return Ok(Temporary { path, kept: false }),
                Err(e) => {
                    reg.retain(|p| p != &path);
                    if e.kind() != io::ErrorKind::AlreadyExists {
                        return Err(e);
                    }
                }
            }
        }
    }

    /// Rename over `target`, under the lock the signal cleanup takes.
    fn persist(mut self, target: &Path) -> io::Result<()> {
        let mut reg = live();
        let r = std::fs::rename(&self.path, target);
        if r.is_ok() {
            self.kept = true;
            reg.retain(|p| p != &self.path);
        }
        r
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if !self.kept {
            let mut reg = live();
            let _ = std::fs::remove_file(&self.path);
            reg.retain(|p| p != &self.path);
        }
    }
}

/// Let `write` fill the output `path` (see the module doc for what happens to each kind of
/// target): a regular file through a temporary renamed over it when `write` succeeded, a
/// special file in place; refused for folders and read-only files. `write` gets the path to
/// fill; it must return every write error (flush a buffered writer before returning).
/// Creates a missing folder of `path`.
pub fn write_atomically(path: &Path, write: impl FnOnce(&Path) -> io::Result<()>) -> io::Result<()> {
    let t = target(path)?;
    let real = match t {
        Target::Special(p) => return write(&p),
        Target::Regular(p) | Target::Missing(p) => p,
    };
    let dir = real.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let keep_mode = std::fs::metadata(&real).ok().map(|m| m.permissions());
    let tmp = Temporary::create(&real)?;
    write(&tmp.path)?;
    if let Some(perm) = keep_mode {
        std::fs::set_permissions(&tmp.path, perm)?;
    }
    tmp.persist(&real)
}

/// A plotting (or other) error as an I/O error, for writers passed to [`write_atomically`].
pub fn other(e: impl std::fmt::Display) -> io::Error {
    io::Error::other(e.to_string())
}

/// Remove the registered temporary files when SIGINT, SIGTERM or SIGHUP arrives, then end
/// the process by that signal (so the shell sees 130 for Ctrl-C). Call once, first thing in
/// a binary; later calls do nothing.
#[cfg(unix)]
pub fn install_signal_cleanup() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else { return };
        let _ = std::thread::Builder::new().name("output-cleanup".into()).spawn(move || {
            if let Some(sig) = signals.forever().next() {
                // held until the process is gone: no rename can complete after the removal
                let reg = live();
                for p in reg.iter() {
                    let _ = std::fs::remove_file(p);
                }
                let _ = signal_hook::low_level::emulate_default_handler(sig);
                std::process::exit(128 + sig);
            }
        });
    });
}

#[cfg(not(unix))]
pub fn install_signal_cleanup() {}

/// Check an output file before the work: refused when it is a folder or read-only; a missing
/// folder is an error unless `create_folder` (then it is created, and said on stderr).
/// `flag` names the option in messages (`-o`).
pub fn prepare_file(path: &Path, flag: &str, create_folder: bool) -> Result<(), String> {
    let t = target(path).map_err(|e| format!("{flag} `{}`: {e}", path.display()))?;
    if let Target::Missing(real) = &t {
        let dir = real.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        match std::fs::metadata(dir) {
            Ok(m) if m.is_dir() => {}
            Ok(_) => return Err(format!("{flag} `{}`: `{}` is not a folder", path.display(), dir.display())),
            Err(_) if create_folder => {
                std::fs::create_dir_all(dir).map_err(|e| format!("{flag} `{}`: cannot create the folder `{}`: {e}", path.display(), dir.display()))?;
                eprintln!("note: created the folder `{}` for {flag}", crate::spec::report::escape(&dir.display().to_string()));
            }
            Err(_) => return Err(format!("{flag} `{}`: the folder `{}` does not exist; create it first, or give --mkdir to let hydronet create it", path.display(), dir.display())),
        }
    }
    Ok(())
}

/// Check a study's output folder before the work: created when missing (said on stderr);
/// refused when it already holds any of `own` (the files the study writes; empty: any file
/// at all) unless `force`.
pub fn prepare_study_folder(dir: &Path, flag: &str, own: &[&str], force: bool) -> Result<(), String> {
    match std::fs::metadata(dir) {
        Err(_) => {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("{flag} `{}`: cannot create the folder: {e}", dir.display()))?;
            eprintln!(
                "note: created the folder `{}` for {flag}",
                crate::spec::report::escape(&dir.display().to_string())
            );
            Ok(())
        }
        Ok(m) if !m.is_dir() => Err(format!("{flag} `{}` is not a folder", dir.display())),
        Ok(_) => {
            let mut found: Vec<String> = std::fs::read_dir(dir)
                .map_err(|e| format!("{flag} `{}`: {e}", dir.display()))?
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| if own.is_empty() { !n.starts_with('.') } else { own.contains(&n.as_str()) })
                .collect();
            found.sort();
            if found.is_empty() || force {
                return Ok(());
            }
            let shown: Vec<String> =
                found.iter().take(4).map(|n| crate::spec::report::escape(n).into_owned()).collect();
            Err(format!(
                "{flag} `{}` already holds an earlier study ({}{}); give --force to overwrite it, or choose another folder",
                dir.display(),
                shown.join(", "),
                if found.len() > 4 { format!(" and {} more", found.len() - 4) } else { String::new() }
            ))
        }
    }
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
