//! # motordiag-output: outputs that never destroy anything
//!
//! Every file motordiag writes goes through here, whatever it holds (an MCAP log, a CSV, a
//! model, a report page, a figure):
//!
//! - [`AtomicFile`]: a regular file appears whole or not at all (a temporary file beside the
//!   target, synced and renamed onto it); `-`, FIFOs and devices are written directly;
//!   symbolic links are followed to the file they name.
//! - [`write_atomic`]: a whole output from bytes in memory, through an [`AtomicFile`].
//! - [`check_distinct`]: refuses an output that is one of the inputs, or two outputs that are
//!   one file, by identity (device and inode), not by spelling.
//! - [`check_input_file`]: refuses an input that is not a regular file (a FIFO, a device, a
//!   folder), which a reader that reads twice or seeks cannot take.
//! - [`TempFolder`]: a working folder of the process's own, removed with what is in it when
//!   dropped and on a signal.
//! - [`install_cleanup_on_signal`]: SIGINT and SIGTERM remove the temporary files of outputs
//!   not yet complete (and every [`TempFolder`]) and exit 130 or 143; the next run removes
//!   those a `kill -9` left.
//!
//! None of this is about MCAP: `motordiag-log` writes its logs through it, as report,
//! experiment and the binary write theirs. Every error names the path as it was given
//! (see [`OutputError`]). The design and its reasons: `docs/design.md` §8, "Outputs".
//!
//! ```
//! let dir = tempfile::tempdir()?;
//! let model = dir.path().join("model.json");
//! motordiag_output::write_atomic(&model, b"{}")?;
//! assert_eq!(std::fs::read(&model)?, b"{}");
//! // Nothing but the output is left in the folder: the temporary file was renamed onto it.
//! assert_eq!(std::fs::read_dir(dir.path())?.count(), 1);
//! // An output that is the input is refused before anything is written.
//! let err = motordiag_output::check_distinct(&[&model], &[&model]).unwrap_err();
//! assert!(matches!(err, motordiag_output::OutputError::OutputIsInput { .. }));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod error;

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

pub use error::OutputError;

/// The path that means standard output (or standard input, for an input).
const STDIO: &str = "-";

/// Symbolic links followed before giving up (as Linux's `MAXSYMLINKS`).
const MAX_LINK_HOPS: usize = 40;

/// Refuses outputs that would overwrite an input or each other.
///
/// Paths are compared by identity, not by spelling: `(device, inode)` after following
/// symbolic links (on Unix; elsewhere the canonical path). An output that does not exist yet
/// cannot be an input, but two outputs that name the same new file (`out.csv` and
/// `./out.csv`) are refused as well. `-` (standard input or output) and inputs that do not
/// exist are skipped: opening them reports that. The error names both paths as given.
///
/// Call it before creating any output (every command that reads and writes files should).
pub fn check_distinct(inputs: &[&Path], outputs: &[&Path]) -> Result<(), OutputError> {
    let ins: Vec<(&Path, Identity)> = inputs
        .iter()
        .filter_map(|p| identity(p).map(|id| (*p, id)))
        .collect();
    let mut outs: Vec<(&Path, Identity)> = Vec::new();
    for out in outputs {
        let Some(id) = identity(out) else { continue };
        if let Some((input, _)) = ins.iter().find(|(_, i)| *i == id) {
            return Err(OutputError::OutputIsInput {
                input: input.to_path_buf(),
                output: out.to_path_buf(),
            });
        }
        if let Some((first, _)) = outs.iter().find(|(_, o)| *o == id) {
            return Err(OutputError::SameOutputTwice {
                first: first.to_path_buf(),
                second: out.to_path_buf(),
            });
        }
        outs.push((out, id));
    }
    Ok(())
}

/// What makes two paths the same file.
#[derive(Debug, PartialEq, Eq)]
enum Identity {
    /// An existing file.
    #[cfg(unix)]
    Inode(u64, u64),
    /// An existing file (where there are no inodes).
    #[cfg(not(unix))]
    Canonical(PathBuf),
    /// A file that does not exist yet: its canonical folder and its name.
    New(PathBuf),
}

/// `None` for `-` and for paths whose identity cannot be known (a missing folder).
fn identity(path: &Path) -> Option<Identity> {
    if path.as_os_str() == STDIO {
        return None;
    }
    match std::fs::metadata(path) {
        #[cfg(unix)]
        Ok(m) => {
            use std::os::unix::fs::MetadataExt;
            Some(Identity::Inode(m.dev(), m.ino()))
        }
        #[cfg(not(unix))]
        Ok(_) => std::fs::canonicalize(path).ok().map(Identity::Canonical),
        Err(_) => {
            // A dangling link names the file it would create.
            let dest = resolve_links(path).ok()?;
            let name = dest.file_name()?;
            let dir = std::fs::canonicalize(folder_of(&dest)).ok()?;
            Some(Identity::New(dir.join(name)))
        }
    }
}

/// The folder a file is created in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Follows symbolic links from `path` to the file they end at (which may not exist).
fn resolve_links(path: &Path) -> Result<PathBuf, OutputError> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINK_HOPS {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p)
                    .map_err(|e| OutputError::io("reading the symbolic link", &p, e))?;
                p = if link.is_absolute() {
                    link
                } else {
                    folder_of(&p).join(link)
                };
            }
            _ => return Ok(p),
        }
    }
    Err(OutputError::LinkLoop {
        path: path.to_path_buf(),
    })
}

/// An output file that appears only when complete, or a stream written as it goes.
///
/// * A regular file, or a new one: data go to a temporary file `.<name>.<pid>.<random>.tmp`
///   in the target's folder (same file system, so the final rename is atomic).
///   [`commit`](Self::commit) syncs it to disk and renames it over the target, which keeps
///   its permissions; dropping it uncommitted (an error, a panic) deletes it, and so does
///   SIGINT/SIGTERM once [`install_cleanup_on_signal`] ran. Creating an output also removes
///   the temporary files of the same target left by processes that no longer run (a
///   `kill -9`, a power cut), on Linux where that can be known.
/// * A symbolic link: its final target is replaced as above (the temporary file lies in the
///   target's folder); the link itself stays.
/// * `-` (standard output), a FIFO, a character or block device: written directly, since
///   they cannot be renamed onto; [`is_direct`](Self::is_direct) says so, and a failed
///   run may have written part of its output there.
/// * A folder, or a target whose folder does not exist: an error naming it.
#[derive(Debug)]
pub struct AtomicFile {
    kind: Kind,
    target: PathBuf,
}

#[derive(Debug)]
enum Kind {
    Temp {
        // Dropped before `live` (declaration order): the file goes, then its registration.
        temp: tempfile::NamedTempFile,
        dest: PathBuf,
        live: LiveTemp,
    },
    Direct {
        file: File,
    },
}

impl AtomicFile {
    /// Opens `target` for writing, as the type's documentation describes.
    pub fn create(target: &Path) -> Result<Self, OutputError> {
        if target.as_os_str() == STDIO {
            return Ok(Self {
                kind: Kind::Direct { file: stdout()? },
                target: target.to_path_buf(),
            });
        }
        // A FIFO, a device or a socket, asked of the kernel first: it follows /proc's magic
        // links (`/dev/stdout` → `/proc/self/fd/1` → `pipe:[…]`), whose text names no path.
        if let Ok(m) = std::fs::metadata(target) {
            if is_special(&m) {
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(target)
                    .map_err(|e| OutputError::io("opening for writing", target, e))?;
                return Ok(Self {
                    kind: Kind::Direct { file },
                    target: target.to_path_buf(),
                });
            }
        }
        let dest = resolve_links(target)?;
        let existing = std::fs::metadata(&dest).ok();
        if let Some(m) = &existing {
            if m.is_dir() {
                return Err(OutputError::OutputIsFolder {
                    path: target.to_path_buf(),
                });
            }
        }
        let dir = folder_of(&dest);
        match std::fs::metadata(dir) {
            Ok(m) if m.is_dir() => {}
            Ok(_) => {
                return Err(OutputError::OutputFolderMissing {
                    folder: dir.to_path_buf(),
                    reason: "is not a folder",
                })
            }
            Err(_) => {
                return Err(OutputError::OutputFolderMissing {
                    folder: dir.to_path_buf(),
                    reason: "does not exist",
                })
            }
        }
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        remove_stale_temps(dir, &name);
        let prefix = format!(".{name}.{}.", std::process::id());
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp").rand_bytes(6);
        // A temporary file is private (0600) by default; a new output is an ordinary file, so
        // ask for 0666 and let the umask decide, as `File::create` would. A replaced file
        // keeps its own permissions.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let temp = builder
            .tempfile_in(dir)
            .map_err(|e| OutputError::io("creating a temporary file beside", &dest, e))?;
        let live = LiveTemp::register(temp.path());
        if let Some(m) = existing {
            // Best effort: a file owned by another user may refuse it.
            let _ = temp.as_file().set_permissions(m.permissions());
        }
        Ok(Self {
            kind: Kind::Temp { temp, dest, live },
            target: target.to_path_buf(),
        })
    }

    /// The open file, for writing: the temporary file, or the stream itself.
    pub fn file(&mut self) -> &mut File {
        match &mut self.kind {
            Kind::Temp { temp, .. } => temp.as_file_mut(),
            Kind::Direct { file } => file,
        }
    }

    /// Path of the temporary file (for messages and tests); the target itself when the
    /// output is [direct](Self::is_direct).
    pub fn temp_path(&self) -> &Path {
        match &self.kind {
            Kind::Temp { temp, .. } => temp.path(),
            Kind::Direct { .. } => &self.target,
        }
    }

    /// The target as given to [`create`](Self::create).
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Whether data go straight to the target (stdout, a FIFO, a device): nothing can be
    /// read back from it, and nothing is renamed.
    pub fn is_direct(&self) -> bool {
        matches!(self.kind, Kind::Direct { .. })
    }

    /// Syncs the data to disk and renames the file onto the target (replacing it); for a
    /// direct output, only flushes.
    pub fn commit(self) -> Result<(), OutputError> {
        let target = self.target;
        match self.kind {
            Kind::Direct { mut file } => {
                use std::io::Write;
                file.flush()
                    .map_err(|e| OutputError::io("writing", &target, e))?;
            }
            Kind::Temp { temp, dest, live } => {
                temp.as_file()
                    .sync_all()
                    .map_err(|e| OutputError::io("syncing to disk", &target, e))?;
                temp.persist(&dest).map_err(|e| {
                    OutputError::io("renaming the temporary file onto", &target, e.error)
                })?;
                drop(live);
                // The rename itself is durable once the folder is synced (best effort:
                // not every file system allows opening a folder).
                #[cfg(unix)]
                if let Ok(d) = File::open(folder_of(&dest)) {
                    let _ = d.sync_all();
                }
            }
        }
        Ok(())
    }
}

/// Writes `bytes` to `path` through an [`AtomicFile`]: a regular file appears only when
/// complete, and on error no output is left (`-`, a FIFO or a device is written directly).
///
/// # Errors
/// Those of [`AtomicFile::create`] and [`AtomicFile::commit`], and a failed write; each names
/// `path` as given.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    use std::io::Write;
    let mut file = AtomicFile::create(path)?;
    file.file()
        .write_all(bytes)
        .map_err(|e| OutputError::io("writing", path, e))?;
    file.commit()
}

/// A FIFO, a device or a socket: something that cannot be replaced by a rename.
fn is_special(m: &std::fs::Metadata) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = m.file_type();
        t.is_fifo() || t.is_char_device() || t.is_block_device() || t.is_socket()
    }
    #[cfg(not(unix))]
    {
        !m.is_file()
    }
}

/// A handle on standard output that writes unbuffered, like a file.
fn stdout() -> Result<File, OutputError> {
    #[cfg(unix)]
    let owned = {
        use std::os::fd::AsFd;
        std::io::stdout().as_fd().try_clone_to_owned()
    };
    #[cfg(windows)]
    let owned = {
        use std::os::windows::io::AsHandle;
        std::io::stdout().as_handle().try_clone_to_owned()
    };
    owned
        .map(File::from)
        .map_err(|source| OutputError::Stdout { source })
}

/// Temporary files of this process that a signal must remove.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A temporary file's entry in [`LIVE`], removed on drop.
#[derive(Debug)]
struct LiveTemp(PathBuf);

impl LiveTemp {
    fn register(path: &Path) -> Self {
        let abs = absolute(path);
        live().push(abs.clone());
        Self(abs)
    }
}

impl Drop for LiveTemp {
    fn drop(&mut self) {
        let mut l = live();
        if let Some(i) = l.iter().position(|p| *p == self.0) {
            l.swap_remove(i);
        }
    }
}

fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// The temporary files of this process that are still open (not committed, not dropped).
pub fn live_temp_files() -> Vec<PathBuf> {
    live().clone()
}

/// Temporary folders of this process that a signal must remove, with everything in them.
static LIVE_FOLDERS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live_folders() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE_FOLDERS
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A working folder of this process's own (a demo's logs and model): created new, removed
/// with everything in it by [`TempFolder::remove`], when dropped, and on SIGINT/SIGTERM once
/// [`install_cleanup_on_signal`] ran, so that an interrupted run leaves nothing behind.
///
/// Only a folder this process created is ever removed: [`TempFolder::create`] refuses a path
/// that exists.
#[derive(Debug)]
pub struct TempFolder {
    path: PathBuf,
    registered: PathBuf,
}

impl TempFolder {
    /// Creates the folder `path` (its parent must exist) and registers it for removal.
    ///
    /// # Errors
    /// [`OutputError::TempFolderExists`] when something is at `path` already, or the I/O
    /// error of creating it.
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        // Created and registered under the lock: a signal waits until both are done, so it
        // cannot miss the folder.
        let registered = absolute(path);
        let mut folders = live_folders();
        match std::fs::create_dir(path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                return Err(OutputError::TempFolderExists {
                    path: path.to_path_buf(),
                })
            }
            Err(e) => return Err(OutputError::io("creating the temporary folder", path, e)),
        }
        folders.push(registered.clone());
        Ok(Self {
            path: path.to_path_buf(),
            registered,
        })
    }

    /// The folder, as given to [`create`](Self::create).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Removes the folder and everything in it.
    ///
    /// # Errors
    /// The I/O error of the removal (the folder then stays registered until dropped).
    pub fn remove(self) -> Result<(), OutputError> {
        let result = remove_folder(&self.path);
        // Drop runs next: it deregisters, and finds nothing left to remove.
        result.map_err(|e| OutputError::io("removing the temporary folder", &self.path, e))
    }
}

impl Drop for TempFolder {
    fn drop(&mut self) {
        let _ = remove_folder(&self.path);
        let mut l = live_folders();
        if let Some(i) = l.iter().position(|p| *p == self.registered) {
            l.swap_remove(i);
        }
    }
}

/// Removes `path` and everything in it; a folder already gone is removed. Other threads may
/// still be writing into it (a signal arrives mid-run): a file created during the walk makes
/// the last step fail with "not empty", so the walk is repeated a few times.
fn remove_folder(path: &Path) -> std::io::Result<()> {
    let mut last = Ok(());
    for _ in 0..5 {
        match std::fs::remove_dir_all(path) {
            Ok(()) => return Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => last = Err(e),
        }
    }
    last
}

/// The temporary folders of this process that are still registered (not removed, not
/// dropped).
pub fn live_temp_folders() -> Vec<PathBuf> {
    live_folders().clone()
}

/// Removes, on SIGINT or SIGTERM, every temporary file of an uncommitted [`AtomicFile`] and
/// every [`TempFolder`] still registered (with what is in it), then exits with status 128 + the signal (130, 143), as a shell reports a killed command.
/// It also catches SIGXFSZ (a write past `ulimit -f`), which would otherwise kill the
/// process with its temporary files in place: the write fails with `EFBIG` instead ("File
/// too large"), and the output is dropped and its temporary file removed, as on a full
/// disk.
///
/// A thread waits for the signals, so that the removal runs outside a signal handler. Call
/// it once at the start of a program (later calls do nothing); without it, a signal kills
/// the process with its temporary files in place, and the next run writing the same
/// output removes them. On platforms without Unix signals it does nothing.
pub fn install_cleanup_on_signal() -> Result<(), OutputError> {
    #[cfg(unix)]
    {
        static INSTALLED: Mutex<bool> = Mutex::new(false);
        let mut done = INSTALLED
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if *done {
            return Ok(());
        }
        use signal_hook::consts::{SIGINT, SIGTERM, SIGXFSZ};
        // A handler that only sets a flag no one reads: with SIGXFSZ caught, not left at
        // its default (terminate), the kernel fails the write with EFBIG.
        signal_hook::flag::register(
            SIGXFSZ,
            std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false)),
        )
        .map_err(|source| OutputError::Signals { source })?;
        let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])
            .map_err(|source| OutputError::Signals { source })?;
        std::thread::Builder::new()
            .name("motordiag-output-signals".into())
            .spawn(move || {
                if let Some(signal) = signals.forever().next() {
                    // Held until exit, so that no new temporary file appears meanwhile.
                    let files = live();
                    for f in files.iter() {
                        let _ = std::fs::remove_file(f);
                    }
                    // The folders too: no new one is registered meanwhile (the lock is held).
                    let folders = live_folders();
                    for d in folders.iter() {
                        let _ = remove_folder(d);
                    }
                    std::process::exit(128 + signal);
                }
            })
            .map_err(|source| OutputError::Signals { source })?;
        *done = true;
    }
    Ok(())
}

/// Removes `.<name>.<pid>.<random>.tmp` files in `dir` whose process no longer runs.
fn remove_stale_temps(dir: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".{name}.");
    let me = std::process::id();
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(f) = file_name.to_str() else {
            continue;
        };
        let Some(rest) = f
            .strip_prefix(prefix.as_str())
            .and_then(|r| r.strip_suffix(".tmp"))
        else {
            continue;
        };
        let Some((pid, random)) = rest.split_once('.') else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        let ours = random.len() == 6 && random.bytes().all(|b| b.is_ascii_alphanumeric());
        if ours && pid != me && !process_alive(pid) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Whether process `pid` runs; `true` where that cannot be known (nothing is removed then).
fn process_alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Refuses an input that is not a regular file (after following links): a FIFO (opening it
/// waits for a writer, and it can be read only once), a device (`/dev/zero` never ends), a
/// folder or a socket, with [`OutputError::InputNotFile`]. A path that does not exist passes:
/// opening it reports that.
pub fn check_input_file(path: &Path) -> Result<(), OutputError> {
    let Ok(m) = std::fs::metadata(path) else {
        return Ok(());
    };
    if m.is_file() {
        return Ok(());
    }
    let kind = if m.is_dir() {
        "a folder"
    } else {
        special_kind(&m)
    };
    Err(OutputError::InputNotFile {
        path: path.to_path_buf(),
        kind,
    })
}

/// What a non-regular, non-folder file is.
fn special_kind(m: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = m.file_type();
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    let _ = m;
    "a special file"
}
