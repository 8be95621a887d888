//! An output directory that ends as exactly one run's files, or untouched.
//!
//! Everything is written into a fresh staging directory with an unpredictable name next to
//! the target (`.NAME.partial-XXXXXX`, created exclusively, so two runs never share one and a
//! left-over one is never adopted). [`OutputDir::commit`] then replaces the target in one
//! rename: an existing target is first renamed aside and removed after the new one is in
//! place. A staging directory that is dropped without a commit (an error, a signal) is
//! removed.
//!
//! A target that exists must be empty or carry the marker file of an earlier stepflex run
//! ([`MARKER`]); anything else is refused unless forced, so a user's own files are never
//! deleted. The checks run in [`OutputDir::create`], before any simulation: a target that
//! is a file, a mount point (which cannot be renamed) or on a read-only parent fails at once.

use std::path::{Path, PathBuf};

use crate::Error;

/// File that marks a directory as a stepflex output (written into every output directory).
pub const MARKER: &str = ".stepflex-output";

/// A staging directory for a target output directory.
#[derive(Debug)]
pub struct OutputDir {
    staging: tempfile::TempDir,
    target: PathBuf,
}

impl OutputDir {
    /// Check that `target` can be replaced and create its staging directory. `force` allows
    /// replacing a non-empty directory that no stepflex run wrote.
    pub fn create(target: &Path, force: bool) -> Result<OutputDir, Error> {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .ok_or_else(|| {
                Error::invalid(
                    "--out",
                    format!("{} does not name a directory", target.display()),
                )
            })?;
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|e| Error::io("cannot create", &parent, e))?;
        check_target(target, &parent, force)?;
        let staging = tempfile::Builder::new()
            .prefix(&format!(".{name}.partial-"))
            .tempdir_in(&parent)
            .map_err(|e| Error::io("cannot create a staging directory in", &parent, e))?;
        let marker = staging.path().join(MARKER);
        std::fs::write(
            &marker,
            "This directory was written by stepflex; a later run may replace it.\n",
        )
        .map_err(|e| Error::io("cannot write", &marker, e))?;
        Ok(OutputDir {
            staging,
            target: target.to_path_buf(),
        })
    }

    /// Where to write the files.
    pub fn path(&self) -> &Path {
        self.staging.path()
    }

    /// The directory the files will end in.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Put the staged files in place of the target.
    pub fn commit(self) -> Result<PathBuf, Error> {
        let staging = self.staging.keep();
        let target = self.target;
        let result = replace(&staging, &target);
        if result.is_err() {
            let _ = std::fs::remove_dir_all(&staging);
        }
        result.map(|()| target)
    }
}

fn check_target(target: &Path, parent: &Path, force: bool) -> Result<(), Error> {
    let meta = match std::fs::symlink_metadata(target) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(Error::io("cannot use output directory", target, e)),
    };
    if !meta.is_dir() {
        return Err(Error::invalid(
            "--out",
            format!("{} exists and is not a directory", target.display()),
        ));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let Ok(p) = std::fs::metadata(parent) {
            if p.dev() != meta.dev() {
                return Err(Error::invalid(
                    "--out",
                    format!(
                        "{} is a mount point and cannot be replaced; give a directory inside it",
                        target.display()
                    ),
                ));
            }
        }
    }
    #[cfg(not(unix))]
    let _ = parent;
    let mut entries = std::fs::read_dir(target).map_err(|e| Error::io("cannot read", target, e))?;
    let empty = entries.next().is_none();
    if !empty && !force && !target.join(MARKER).exists() {
        return Err(Error::invalid(
            "--out",
            format!(
                "{} exists and was not written by stepflex (no {MARKER}); choose another \
                 directory or pass --force to replace it",
                target.display()
            ),
        ));
    }
    Ok(())
}

/// Rename `staging` to `target`, moving an existing `target` aside first.
fn replace(staging: &Path, target: &Path) -> Result<(), Error> {
    if std::fs::symlink_metadata(target).is_err() {
        return std::fs::rename(staging, target)
            .map_err(|e| Error::io("cannot move the output into", target, e));
    }
    let parent = staging.parent().unwrap_or(Path::new("."));
    let aside = tempfile::Builder::new()
        .prefix(".stepflex-replaced-")
        .tempdir_in(parent)
        .map_err(|e| Error::io("cannot create a directory in", parent, e))?
        .keep();
    let old = aside.join("old");
    std::fs::rename(target, &old).map_err(|e| Error::io("cannot move aside", target, e))?;
    if let Err(e) = std::fs::rename(staging, target) {
        // Put the old output back: the target is never left missing.
        let _ = std::fs::rename(&old, target);
        let _ = std::fs::remove_dir_all(&aside);
        return Err(Error::io("cannot move the output into", target, e));
    }
    let _ = std::fs::remove_dir_all(&aside);
    Ok(())
}

/// Write one file atomically: into a temporary file beside `path`, then renamed over it.
/// `-` is not handled here.
pub fn write_file_atomic(path: &Path, contents: &[u8]) -> Result<(), Error> {
    let mut file = AtomicFile::create(path)?;
    std::io::Write::write_all(&mut file, contents)
        .map_err(|e| Error::io("cannot write", path, e))?;
    file.commit()
}

/// A file written beside its target and renamed over it on [`AtomicFile::commit`]; dropped
/// without a commit, it is removed and the target is untouched.
#[derive(Debug)]
pub struct AtomicFile {
    temp: tempfile::NamedTempFile,
    target: PathBuf,
}

impl AtomicFile {
    pub fn create(target: &Path) -> Result<AtomicFile, Error> {
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let temp = tempfile::Builder::new()
            .prefix(&format!(".{name}.partial-"))
            .tempfile_in(&parent)
            .map_err(|e| Error::io("cannot create a file in", &parent, e))?;
        Ok(AtomicFile {
            temp,
            target: target.to_path_buf(),
        })
    }

    pub fn commit(self) -> Result<(), Error> {
        let target = self.target;
        self.temp
            .as_file()
            .sync_all()
            .map_err(|e| Error::io("cannot write", &target, e))?;
        self.temp
            .persist(&target)
            .map_err(|e| Error::io("cannot write", &target, e.error))?;
        Ok(())
    }
}

impl std::io::Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.temp.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.temp.flush()
    }
}
