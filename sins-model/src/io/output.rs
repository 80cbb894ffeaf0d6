//! Writing outputs that are never left half-written, and standard output that a closed pipe
//! ends quietly.
//!
//! * [`AtomicFile`]: writes go to a temporary file beside the destination, which replaces the
//!   destination only on [`AtomicFile::commit`] (a rename, atomic on one file system). An error,
//!   a full disk or a panic before the commit leaves the destination as it was and removes the
//!   temporary file.
//! * [`check_output_path`]: refuses, before a long run, an output whose directory does not exist
//!   or is not writable.
//! * [`write_stdout`]: writes to standard output; when the reader has gone (`| head`) the program
//!   exits quietly with status 0 instead of panicking with "failed printing to stdout".
//!
//! ```
//! use std::io::Write;
//! use sins_model::io::output::AtomicFile;
//! let path = std::env::temp_dir().join(format!("sins-atomic-doc-{}.txt", std::process::id()));
//! let mut file = AtomicFile::create(&path)?;
//! writeln!(file, "hello").map_err(|e| sins_model::Error::Io { path: path.display().to_string(), source: e })?;
//! assert!(!path.exists()); // nothing at the destination until the commit
//! file.commit()?;
//! assert_eq!(std::fs::read_to_string(&path).unwrap(), "hello\n");
//! # std::fs::remove_file(&path).unwrap();
//! # Ok::<(), sins_model::Error>(())
//! ```

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::string::ToString;

use crate::error::{Error, Result};

/// A file that appears at its destination only when complete (see the module docs).
#[derive(Debug)]
pub struct AtomicFile {
    destination: PathBuf,
    temporary: PathBuf,
    writer: Option<BufWriter<File>>,
}

fn io_error(path: &Path, source: std::io::Error) -> Error {
    Error::Output {
        path: path.display().to_string(),
        source,
    }
}

impl AtomicFile {
    /// Opens a temporary file beside `destination`.
    pub fn create(destination: impl AsRef<Path>) -> Result<Self> {
        let destination = destination.as_ref().to_path_buf();
        check_output_path(&destination)?;
        let name = destination
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".into());
        let temporary =
            destination.with_file_name(format!(".{name}.partial-{}", std::process::id()));
        let file = File::create(&temporary).map_err(|e| io_error(&destination, e))?;
        Ok(Self {
            destination,
            temporary,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// The destination path.
    pub fn destination(&self) -> &Path {
        &self.destination
    }

    /// Flushes, syncs and renames the temporary file onto the destination.
    pub fn commit(mut self) -> Result<()> {
        let Some(writer) = self.writer.take() else {
            return Ok(());
        };
        let file = writer
            .into_inner()
            .map_err(|e| io_error(&self.destination, e.into_error()))?;
        file.sync_all()
            .map_err(|e| io_error(&self.destination, e))?;
        drop(file);
        std::fs::rename(&self.temporary, &self.destination)
            .map_err(|e| io_error(&self.destination, e))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.writer {
            Some(w) => w.write(buf),
            None => Err(std::io::Error::other("file already committed")),
        }
    }
    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        match &mut self.writer {
            Some(w) => w.write_all(buf),
            None => Err(std::io::Error::other("file already committed")),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.writer {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            // Not committed: the destination keeps its old content (or stays absent).
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

/// Writes a whole file atomically: `fill` writes into an [`AtomicFile`], which is committed only
/// when `fill` succeeds.
pub fn write_atomically(
    destination: impl AsRef<Path>,
    fill: impl FnOnce(&mut AtomicFile) -> std::io::Result<()>,
) -> Result<()> {
    let mut file = AtomicFile::create(destination.as_ref())?;
    fill(&mut file).map_err(|e| io_error(destination.as_ref(), e))?;
    file.commit()
}

/// Refuses an output path whose directory does not exist or is not writable, or that names a
/// directory; call it before a long computation.
pub fn check_output_path(path: impl AsRef<Path>) -> Result<()> {
    let path = path.as_ref();
    let refuse = |message: &str| {
        Err(io_error(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, message),
        ))
    };
    if path.is_dir() {
        return refuse("is a directory, not a file");
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {}
        _ => return refuse("its directory does not exist"),
    }
    // Writable: create and remove a probe file.
    let probe = dir.join(format!(".sins-probe-{}", std::process::id()));
    match File::create(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(io_error(path, e)),
    }
}

/// Writes `bytes` to standard output. A closed pipe (`| head`) ends the program quietly with
/// status 0; any other error is returned.
pub fn write_stdout(bytes: &[u8]) -> std::io::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        other => other,
    }
}
