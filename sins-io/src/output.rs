//! Writing outputs that are never left half-written, and standard output that a closed pipe

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::string::ToString;
use std::sync::Mutex;
use std::vec::Vec;

use crate::error::{Error, Result};

/// A file that appears at its destination only when complete (see the module docs).
///
/// Writing outputs that are never left half-written, and standard output that a closed pipe
/// ends quietly.
///
/// * [`AtomicFile`]: writes go to a temporary file beside the destination, which replaces the
///   destination only on [`AtomicFile::commit`] (a rename, atomic on one file system). An error,
///   a full disk, a panic, or (once [`remove_partial_files_on_signal`] is installed) SIGINT,
///   SIGTERM or SIGHUP before the commit leaves the destination as it was and removes the
///   temporary file. A destination that is a symbolic link is written **through** it: the
///   temporary file goes beside the link's target, which the commit replaces, so the link keeps
///   pointing at the new content. An existing destination that is not a regular file (a device,
///   a FIFO, a socket, a directory) is refused, never replaced.
/// * [`check_output_path`]: refuses, before a long run, an output whose directory does not exist
///   or is not writable, or that exists and is not a regular file.
/// * [`check_distinct`]: refuses outputs that are one of the run's inputs or each other (compared
///   by canonical path, and by device and inode where both exist), before anything is read.
/// * [`write_stdout`]: writes to standard output; when the reader has gone (`| head`) the program
///   exits quietly with status 0 instead of panicking with "failed printing to stdout".
///
/// ```
/// use std::io::Write;
/// use sins_io::AtomicFile;
/// let path = std::env::temp_dir().join(format!("sins-atomic-doc-{}.txt", std::process::id()));
/// let mut file = AtomicFile::create(&path)?;
/// writeln!(file, "hello").map_err(|e| sins_io::Error::Output { path: path.display().to_string(), source: e })?;
/// assert!(!path.exists()); // nothing at the destination until the commit
/// file.commit()?;
/// assert_eq!(std::fs::read_to_string(&path).unwrap(), "hello\n");
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), sins_io::Error>(())
/// ```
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

/// The temporary files not yet committed, removed on a signal (see the module docs).
static PARTIAL: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn register(path: &Path) {
    if let Ok(mut v) = PARTIAL.lock() {
        v.push(path.to_path_buf());
    }
}

fn unregister(path: &Path) {
    if let Ok(mut v) = PARTIAL.lock() {
        v.retain(|p| p != path);
    }
}

/// Installs, once per process, a handler of SIGINT, SIGTERM and SIGHUP (Ctrl-C and the console
/// events on Windows) that removes every [`AtomicFile`] not yet committed and exits with status
/// 130. Call it at the start of a program that writes outputs.
pub fn remove_partial_files_on_signal() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if let Ok(v) = PARTIAL.lock() {
                for p in v.iter() {
                    let _ = std::fs::remove_file(p);
                }
            }
            eprintln!("interrupted: partial outputs removed");
            std::process::exit(130);
        });
    });
}

/// The file a write to `path` lands in: `path` itself, or the target of the symbolic link(s) it
/// names (resolved through their chain).
fn write_target(path: &Path) -> PathBuf {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
        }
        _ => path.to_path_buf(),
    }
}

impl AtomicFile {
    /// Opens a temporary file beside `destination` (beside its target when it is a symbolic
    /// link).
    pub fn create(destination: impl AsRef<Path>) -> Result<Self> {
        let destination = write_target(destination.as_ref());
        check_output_path(&destination)?;
        let name = destination
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "output".into());
        let temporary =
            destination.with_file_name(format!(".{name}.partial-{}", std::process::id()));
        let file = File::create(&temporary).map_err(|e| io_error(&destination, e))?;
        register(&temporary);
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
        let renamed = std::fs::rename(&self.temporary, &self.destination)
            .map_err(|e| io_error(&self.destination, e));
        if renamed.is_err() {
            let _ = std::fs::remove_file(&self.temporary);
        }
        unregister(&self.temporary);
        renamed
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
            unregister(&self.temporary);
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

/// Refuses an output path whose directory does not exist or is not writable, or that exists
/// and is not a regular file (a directory, a device, a FIFO, a socket; a symbolic link is
/// judged by its target); call it before a long computation.
pub fn check_output_path(path: impl AsRef<Path>) -> Result<()> {
    let path = &write_target(path.as_ref());
    let refuse = |message: &str| {
        Err(io_error(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, message),
        ))
    };
    if path.is_dir() {
        return refuse("is a directory, not a file");
    }
    if let Ok(m) = std::fs::metadata(path)
        && !m.is_file()
    {
        return Err(Error::UnsafeOutput {
            path: path.display().to_string(),
            reason: "it exists and is not a regular file (a device, a FIFO or a socket): it is never replaced".into(),
        });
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

/// The identity of a path for [`check_distinct`]: its canonical form (of its directory when it
/// does not exist yet) and, where it exists, its device and inode.
fn identity(path: &Path) -> (PathBuf, Option<(u64, u64)>) {
    let target = write_target(path);
    let canonical = std::fs::canonicalize(&target).unwrap_or_else(|_| {
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
        dir.join(target.file_name().unwrap_or_default())
    });
    #[cfg(unix)]
    let inode = {
        use std::os::unix::fs::MetadataExt;
        std::fs::metadata(&target).ok().map(|m| (m.dev(), m.ino()))
    };
    #[cfg(not(unix))]
    let inode = None;
    (canonical, inode)
}

/// Refuses, before anything is read, an output that is one of the inputs, or two outputs that
/// are one file: names and paths compared canonically (symbolic links resolved), existing files
/// by device and inode too (hard links). Each path comes with the flag or role that names it,
/// for the message.
pub fn check_distinct(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<()> {
    let ids_in: Vec<_> = inputs.iter().map(|(n, p)| (*n, identity(p))).collect();
    let ids_out: Vec<_> = outputs.iter().map(|(n, p)| (*n, identity(p))).collect();
    let same = |a: &(PathBuf, Option<(u64, u64)>), b: &(PathBuf, Option<(u64, u64)>)| {
        a.0 == b.0 || (a.1.is_some() && a.1 == b.1)
    };
    for (k, (name, id)) in ids_out.iter().enumerate() {
        let path = outputs[k].1;
        if let Some((input, _)) = ids_in.iter().find(|(_, i)| same(id, i)) {
            return Err(Error::UnsafeOutput {
                path: path.display().to_string(),
                reason: format!(
                    "{name} names the same file as the input {input}: it would destroy it"
                ),
            });
        }
        if let Some((other, _)) = ids_out[..k].iter().find(|(_, o)| same(id, o)) {
            return Err(Error::UnsafeOutput {
                path: path.display().to_string(),
                reason: format!("{name} names the same file as {other}: the two outputs would mix"),
            });
        }
    }
    Ok(())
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
