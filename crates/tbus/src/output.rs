//! Output files: checked before the run, locked for its duration, published whole.
//!
//! * [`check_out`] (before any computation) refuses an `--out` that is an input file
//!   of the run, a directory where a file is wanted (or the reverse), a symbolic link,
//!   a device node, pipe or socket, `.`, `..` or `/`, or a path whose directory's
//!   parent is missing: tbus creates at most the last missing directory (`--out
//!   new/x.csv` creates `new` when its parent exists; never a chain like `mkdir -p`).
//! * [`lock_out`] takes an exclusive lock for the output path (a lock file in the
//!   system's temporary directory, named by the SHA-256 of the absolute path, held
//!   with `File::try_lock`, released by the operating system when the process ends,
//!   however it ends). A second run into the same path is refused with a one-line
//!   error naming the first run's process id; it never mixes its output with the
//!   first's.
//! * [`write_atomic`] writes one file under a temporary name in its directory
//!   (`.NAME.tbus-PID.tmp`), syncs it and renames it into place.
//! * [`write_all`] publishes a multi-file result (`study`) as one directory: every
//!   file is written into a fresh sibling directory `.DIR.tbus-PID.new`, which then
//!   replaces `DIR` in one step (Linux: `renameat2(RENAME_EXCHANGE)`, the old set is
//!   then removed; elsewhere, or on a file system without it, two renames). A kill, an
//!   interrupt, a full disk or a failed rename leaves either the old complete set or
//!   the new complete set in `DIR`, never a mix. Because the whole directory is
//!   replaced, an existing `DIR` that holds files the run does not write is refused.
//!
//! Every temporary is registered with [`crate::interrupt`], which removes it on
//! SIGINT, SIGTERM or SIGHUP; on an error it is removed before the error is returned.

use std::fs::File;
use std::io::Write;
use std::path::{Component, Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::error::{CliError, Result};
use crate::interrupt::Temp;

/// What an `--out` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutKind {
    /// One file.
    File,
    /// A directory published as a whole ([`write_all`]).
    Dir,
}

fn refuse(path: &Path, reason: impl Into<String>) -> CliError {
    CliError::Out {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// The directory `path` lives in (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Whether two existing paths are the same file (same device and inode on Unix,
/// same canonical path elsewhere).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (a.canonicalize(), b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// Checks that the directory `dir` exists, or that only it is missing (its parent
/// exists), so that it can be created as the last component.
fn check_dir_creatable(out: &Path, dir: &Path) -> Result<()> {
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => Err(refuse(out, format!("{} is not a directory", dir.display()))),
        Err(_) => {
            let up = parent_of(dir);
            if std::fs::metadata(up).is_ok_and(|m| m.is_dir()) {
                Ok(())
            } else {
                Err(refuse(
                    out,
                    format!(
                        "the directory {} does not exist (tbus creates only the last \
                         missing directory of an output path)",
                        up.display()
                    ),
                ))
            }
        }
    }
}

/// Checks an output path before the run; `inputs` are the files the run reads.
pub fn check_out(path: &Path, kind: OutKind, inputs: &[PathBuf]) -> Result<()> {
    if !matches!(path.components().next_back(), Some(Component::Normal(_))) {
        return Err(refuse(
            path,
            "name a file or directory of its own (not `.`, `..` or `/`)",
        ));
    }
    if let Ok(m) = std::fs::symlink_metadata(path) {
        let t = m.file_type();
        if t.is_symlink() {
            return Err(refuse(
                path,
                "is a symbolic link; name the file or directory itself",
            ));
        }
        match kind {
            OutKind::File if t.is_dir() => {
                return Err(refuse(path, "is a directory; this command writes a file"));
            }
            OutKind::Dir if t.is_file() => {
                return Err(refuse(path, "is a file; this command writes a directory"));
            }
            _ if !t.is_file() && !t.is_dir() => {
                return Err(refuse(
                    path,
                    "is not a regular file (a device, pipe or socket)",
                ));
            }
            _ => {}
        }
        for i in inputs {
            if same_file(path, i) {
                return Err(refuse(
                    path,
                    format!("is the input file {} of this run", i.display()),
                ));
            }
            if kind == OutKind::Dir && same_file(parent_of(i), path) {
                return Err(refuse(
                    path,
                    format!(
                        "holds the input file {}, and the whole directory is replaced",
                        i.display()
                    ),
                ));
            }
        }
    }
    match kind {
        OutKind::File => check_dir_creatable(path, parent_of(path)),
        OutKind::Dir => check_dir_creatable(path, path),
    }
}

/// The absolute form of `path` with every existing ancestor canonical (symbolic
/// links and `..` resolved), for naming its lock.
fn absolute(path: &Path) -> PathBuf {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut rest = Vec::new();
    let mut cur = abs.as_path();
    loop {
        if let Ok(c) = cur.canonicalize() {
            let mut p = c;
            for r in rest.iter().rev() {
                p.push(r);
            }
            return p;
        }
        match (cur.parent(), cur.file_name()) {
            (Some(up), Some(name)) => {
                rest.push(name.to_os_string());
                cur = up;
            }
            _ => return abs,
        }
    }
}

/// An exclusive lock on an output path, held until dropped (or the process ends).
#[derive(Debug)]
pub struct OutLock {
    _file: File,
}

/// Locks `path` for this run, or refuses when another run holds it.
pub fn lock_out(path: &Path) -> Result<OutLock> {
    let key = absolute(path);
    let hash = Sha256::digest(key.as_os_str().as_encoded_bytes());
    let hex: String = hash[..12].iter().map(|b| format!("{b:02x}")).collect();
    let lock_path = std::env::temp_dir().join(format!("tbus-lock-{hex}"));
    let err = |source| CliError::Write {
        path: lock_path.clone(),
        source,
    };
    let mut f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&lock_path)
        .map_err(err)?;
    match f.try_lock() {
        Ok(()) => {
            f.set_len(0).map_err(err)?;
            write!(f, "{}\n{}\n", std::process::id(), key.display()).map_err(err)?;
            Ok(OutLock { _file: f })
        }
        Err(std::fs::TryLockError::WouldBlock) => {
            let holder = std::fs::read_to_string(&lock_path)
                .ok()
                .and_then(|s| s.lines().next().map(str::to_string))
                .filter(|s| !s.is_empty())
                .map_or(String::new(), |pid| format!(" (pid {pid})"));
            Err(refuse(
                path,
                format!(
                    "another tbus run{holder} is writing it; wait for it to finish or \
                     choose another path"
                ),
            ))
        }
        Err(std::fs::TryLockError::Error(e)) => Err(err(e)),
    }
}

fn temp_name(path: &Path, suffix: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    path.with_file_name(format!(".{name}.tbus-{}.{suffix}", std::process::id()))
}

/// Creates the directory of `path` if only it is missing; returns it if created.
fn ensure_parent(path: &Path) -> Result<Option<Temp>> {
    let dir = parent_of(path);
    if dir.is_dir() {
        return Ok(None);
    }
    check_dir_creatable(path, dir)?;
    let guard = Temp::new(dir.to_path_buf());
    std::fs::create_dir(dir).map_err(|source| CliError::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    crate::note(&format!(
        "tbus: created the directory {} for {} (it is removed again if the run fails)",
        dir.display(),
        path.display()
    ));
    Ok(Some(guard))
}

/// Creates the directory of `path` if only it is missing (and leaves it: for a file
/// that outlives the run, such as a sweep's kept rows).
pub fn create_parent(path: &Path) -> Result<()> {
    if let Some(t) = ensure_parent(path)? {
        drop(t);
    }
    Ok(())
}

/// Writes and syncs a new file (never following a link or reusing a file there).
fn write_new(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

/// As [`write_new`], the content given to `writer` (buffered).
fn write_new_with(path: &Path, writer: Writer<'_>) -> std::io::Result<()> {
    let f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)?;
    let mut w = std::io::BufWriter::with_capacity(1 << 16, f);
    writer(&mut w)?;
    let f = w.into_inner().map_err(|e| e.into_error())?;
    f.sync_all()
}

/// Writes the new file `out`: `head`, then the whole of the file `body`, synced.
fn head_then_body(head: &str, body: &Path, out: &Path) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(out)?;
    f.write_all(head.as_bytes())?;
    std::io::copy(&mut File::open(body)?, &mut f)?;
    f.sync_all()
}

/// Syncs a directory so that a rename in it is durable (best effort: not every
/// platform can open a directory).
fn sync_dir(dir: &Path) {
    if let Ok(f) = File::open(dir) {
        let _ = f.sync_all();
    }
}

/// Writes `bytes` to `path` atomically (temporary file in the same directory, then
/// rename). A missing last directory is created (and removed again on failure).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::interrupt::critical(|| write_atomic_now(path, bytes))
}

fn write_atomic_now(path: &Path, bytes: &[u8]) -> Result<()> {
    let err = |source| CliError::Write {
        path: path.to_path_buf(),
        source,
    };
    if let Ok(m) = std::fs::symlink_metadata(path)
        && !m.is_file()
    {
        return Err(refuse(path, "is not a regular file"));
    }
    let created = ensure_parent(path)?;
    let tmp = Temp::new(temp_name(path, "tmp"));
    let result = write_new(tmp.path(), bytes).and_then(|_| std::fs::rename(tmp.path(), path));
    match result {
        Ok(()) => {
            drop(tmp);
            drop(created);
            sync_dir(parent_of(path));
            Ok(())
        }
        Err(e) => {
            tmp.remove();
            if let Some(d) = created {
                d.remove();
            }
            Err(err(e))
        }
    }
}

/// A file written as it is computed and published only when complete: the bytes
/// go to a temporary file beside `path` (buffered), and [`StreamFile::finish`]
/// syncs it and renames it into place, so memory does not grow with the file and
/// a failed or interrupted run leaves the old file (or none) as
/// [`write_atomic`] does. Dropped unfinished, the temporary is removed (an
/// interrupt removes it too).
pub struct StreamFile {
    path: PathBuf,
    tmp: Option<Temp>,
    created: Option<Temp>,
    w: Option<std::io::BufWriter<File>>,
}

impl StreamFile {
    /// Starts the file for `path` (refused if `path` exists and is not a regular
    /// file; a missing last directory is created, and removed again on failure).
    pub fn create(path: &Path) -> Result<Self> {
        if let Ok(m) = std::fs::symlink_metadata(path)
            && !m.is_file()
        {
            return Err(refuse(path, "is not a regular file"));
        }
        let created = ensure_parent(path)?;
        let tmp = Temp::new(temp_name(path, "tmp"));
        let f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(tmp.path())
            .map_err(|source| CliError::Write {
                path: path.to_path_buf(),
                source,
            })?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp: Some(tmp),
            created,
            w: Some(std::io::BufWriter::with_capacity(1 << 16, f)),
        })
    }

    /// Appends `bytes`.
    pub fn append(&mut self, bytes: &[u8]) -> Result<()> {
        let path = &self.path;
        match self.w.as_mut() {
            Some(w) => w.write_all(bytes).map_err(|source| CliError::Write {
                path: path.clone(),
                source,
            }),
            None => Ok(()),
        }
    }

    /// Publishes `head` followed by everything written so far: for a first line
    /// known only at the end of the run (the provenance comment with the
    /// integrator's statistics). The body is copied once behind the head, so the
    /// file's size on disk is needed twice for a moment, memory not at all.
    pub fn finish_with_head(mut self, head: &str) -> Result<()> {
        if head.is_empty() {
            return self.finish();
        }
        let err = |path: &Path| {
            let path = path.to_path_buf();
            move |source| CliError::Write { path, source }
        };
        let Some(w) = self.w.take() else {
            return Ok(());
        };
        let body = w
            .into_inner()
            .map_err(|e| err(&self.path)(e.into_error()))?;
        drop(body);
        let Some(body_tmp) = self.tmp.take() else {
            return Ok(());
        };
        let whole = Temp::new(temp_name(&self.path, "tmp2"));
        let copied = head_then_body(head, body_tmp.path(), whole.path());
        body_tmp.remove();
        if let Err(e) = copied {
            whole.remove();
            return Err(err(&self.path)(e));
        }
        self.tmp = Some(whole);
        self.w = None;
        self.rename_into_place()
    }

    /// Flushes, syncs and renames the file into place.
    pub fn finish(mut self) -> Result<()> {
        let err = |source| CliError::Write {
            path: self.path.clone(),
            source,
        };
        let Some(w) = self.w.take() else {
            return Ok(());
        };
        let f = w.into_inner().map_err(|e| err(e.into_error()))?;
        f.sync_all().map_err(err)?;
        drop(f);
        self.rename_into_place()
    }

    fn rename_into_place(mut self) -> Result<()> {
        let err = |source| CliError::Write {
            path: self.path.clone(),
            source,
        };
        let tmp = self.tmp.take();
        let result = crate::interrupt::critical(|| match &tmp {
            Some(t) => std::fs::rename(t.path(), &self.path),
            None => Ok(()),
        });
        match result {
            Ok(()) => {
                drop(tmp);
                drop(self.created.take());
                sync_dir(parent_of(&self.path));
                Ok(())
            }
            Err(e) => {
                if let Some(t) = tmp {
                    t.remove();
                }
                Err(err(e))
            }
        }
    }
}

impl Write for StreamFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self.w.as_mut() {
            Some(w) => w.write(buf),
            None => Ok(buf.len()),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self.w.as_mut() {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for StreamFile {
    fn drop(&mut self) {
        self.w.take();
        if let Some(t) = self.tmp.take() {
            t.remove();
        }
        if let Some(d) = self.created.take() {
            d.remove();
        }
    }
}

/// Replaces the directory `dir` by `staging` in one step; afterwards `staging`
/// holds the old directory (if there was one). Returns whether an old one existed.
fn swap_in(staging: &Path, dir: &Path) -> std::io::Result<bool> {
    if std::fs::symlink_metadata(dir).is_err() {
        std::fs::rename(staging, dir)?;
        return Ok(false);
    }
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        match renameat_with(CWD, staging, CWD, dir, RenameFlags::EXCHANGE) {
            Ok(()) => return Ok(true),
            // Not supported by this kernel or file system: fall through.
            Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => {}
            Err(e) => return Err(e.into()),
        }
    }
    // Two renames: the old set is moved aside first. Should the second fail, it is
    // moved back; a kill between the two leaves it whole in `.DIR.tbus-PID.old`.
    let old = temp_name(dir, "old");
    std::fs::rename(dir, &old)?;
    if let Err(e) = std::fs::rename(staging, dir) {
        let _ = std::fs::rename(&old, dir);
        return Err(e);
    }
    std::fs::rename(&old, staging)?;
    Ok(true)
}

/// Publishes a multi-file result as one directory: `files` must all lie directly in
/// one directory `DIR`; they are written into a fresh sibling directory, which then
/// replaces `DIR` whole (see the module documentation). An existing `DIR` may hold
/// only files of the same names (an earlier run's result).
pub fn write_all(files: &[(PathBuf, Vec<u8>)]) -> Result<()> {
    write_all_with(files, Vec::new())
}

/// Writes one file of a directory result: its content, given to a writer
/// (buffered, on the new file) so that it need not be built in memory first.
pub type Writer<'a> = Box<dyn FnOnce(&mut dyn Write) -> std::io::Result<()> + 'a>;

/// [`write_all`] with some of the files written by [`Writer`]s (large CSVs,
/// straight from the histories), published in the same directory swap.
pub fn write_all_with(
    files: &[(PathBuf, Vec<u8>)],
    streams: Vec<(PathBuf, Writer<'_>)>,
) -> Result<()> {
    crate::interrupt::critical(|| publish_dir(files, streams))
}

fn publish_dir(files: &[(PathBuf, Vec<u8>)], streams: Vec<(PathBuf, Writer<'_>)>) -> Result<()> {
    let paths: Vec<&PathBuf> = files
        .iter()
        .map(|f| &f.0)
        .chain(streams.iter().map(|s| &s.0))
        .collect();
    let Some(first) = paths.first() else {
        return Ok(());
    };
    let dir = parent_of(first).to_path_buf();
    let mut names = Vec::with_capacity(paths.len());
    for p in &paths {
        match p.file_name() {
            Some(n) if parent_of(p) == dir => names.push(n.to_string_lossy().into_owned()),
            _ => {
                return Err(refuse(
                    p,
                    format!("is not a file directly in {}", dir.display()),
                ));
            }
        }
    }
    let stage = DirStage::begin(&dir, &names)?;
    for ((_, bytes), n) in files.iter().zip(&names) {
        stage.write(n, bytes)?;
    }
    for ((_, writer), n) in streams.into_iter().zip(&names[files.len()..]) {
        stage.write_with(n, writer)?;
    }
    stage.publish()
}

/// A directory result being written: its files go into a fresh sibling
/// directory `.DIR.tbus-PID.new` (removed on drop, on an error and on an
/// interrupt), which [`DirStage::publish`] swaps in for `DIR` whole (module
/// docs). A study streams its CSVs here as the models compute them.
///
/// Whatever creates or removes entries of the staging directory ([`Self::begin`],
/// [`Self::body`], [`Self::write`], [`Self::finish_with_head`], [`Self::publish`])
/// must run inside [`crate::interrupt::critical`], so that an interrupt's removal
/// of the directory never races with it; appending to a body already created need
/// not (the removal unlinks it whole).
pub struct DirStage {
    dir: PathBuf,
    /// The staging directory (taken by [`DirStage::publish`]).
    staging: Option<Temp>,
    /// Its path.
    path: PathBuf,
    names: Vec<String>,
}

impl Drop for DirStage {
    fn drop(&mut self) {
        // Not published (an error or an early return): nothing of it stays.
        if let Some(t) = self.staging.take() {
            t.remove();
        }
    }
}

impl DirStage {
    /// Starts the result `dir` of the files `names` (checked as [`write_all`]
    /// does: `dir` may exist holding only files of these names).
    pub fn begin(dir: &Path, names: &[String]) -> Result<Self> {
        check_out(dir, OutKind::Dir, &[])?;
        if let Ok(entries) = std::fs::read_dir(dir) {
            let foreign: Vec<String> = entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| !names.contains(n))
                .collect();
            if !foreign.is_empty() {
                let shown = foreign
                    .iter()
                    .take(3)
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ");
                let more = if foreign.len() > 3 { ", …" } else { "" };
                return Err(refuse(
                    dir,
                    format!(
                        "holds {} file(s) this run does not write ({shown}{more}); the whole \
                         directory is replaced, so give a new directory or one holding only \
                         an earlier result",
                        foreign.len()
                    ),
                ));
            }
        }
        let staging = Temp::new(temp_name(dir, "new"));
        // A leftover of an earlier process with our id (after a kill -9) goes first.
        let _ = std::fs::remove_dir_all(staging.path());
        std::fs::create_dir(staging.path()).map_err(|source| CliError::Write {
            path: staging.path().to_path_buf(),
            source,
        })?;
        Ok(Self {
            dir: dir.to_path_buf(),
            path: staging.path().to_path_buf(),
            staging: Some(staging),
            names: names.to_vec(),
        })
    }

    /// Where the file `name` of the result is being written.
    pub fn path(&self, name: &str) -> PathBuf {
        self.path.join(name)
    }

    fn err(&self, name: &str) -> impl FnOnce(std::io::Error) -> CliError {
        let path = self.dir.join(name);
        move |source| CliError::Write { path, source }
    }

    fn check_name(&self, name: &str) -> Result<()> {
        if self.names.iter().any(|n| n == name) {
            Ok(())
        } else {
            Err(refuse(
                &self.dir.join(name),
                "is not one of the files this result was started with",
            ))
        }
    }

    /// Writes the file `name` (one of those given to [`DirStage::begin`]).
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        self.check_name(name)?;
        write_new(&self.path(name), bytes).map_err(self.err(name))
    }

    /// Writes the file `name` through `writer` (buffered).
    pub fn write_with(&self, name: &str, writer: Writer<'_>) -> Result<()> {
        self.check_name(name)?;
        write_new_with(&self.path(name), writer).map_err(self.err(name))
    }

    /// A buffered writer of the file `name`'s body, for rows as they come;
    /// [`DirStage::finish_with_head`] puts a first line known only at the end
    /// in front of it.
    pub fn body(&self, name: &str) -> Result<std::io::BufWriter<File>> {
        self.check_name(name)?;
        let f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(self.path(&format!("{name}.body")))
            .map_err(self.err(name))?;
        Ok(std::io::BufWriter::with_capacity(1 << 16, f))
    }

    /// The file `name`: `head`, then the body written through [`DirStage::body`]
    /// (copied once: the file's size is needed twice on disk for a moment, in
    /// memory not at all).
    pub fn finish_with_head(
        &self,
        name: &str,
        body: std::io::BufWriter<File>,
        head: &str,
    ) -> Result<()> {
        let body_path = self.path(&format!("{name}.body"));
        let copied = (|| {
            drop(body.into_inner().map_err(|e| e.into_error())?);
            head_then_body(head, &body_path, &self.path(name))?;
            std::fs::remove_file(&body_path)
        })();
        copied.map_err(self.err(name))
    }

    /// Swaps the result in for `DIR` in one step (module docs); the old set, if
    /// any, is removed.
    pub fn publish(mut self) -> Result<()> {
        let werr = |path: &Path| {
            let path = path.to_path_buf();
            move |source| CliError::Write { path, source }
        };
        let Some(staging) = self.staging.take() else {
            return Ok(());
        };
        let dir = self.dir.clone();
        sync_dir(staging.path());
        let swapped = swap_in(staging.path(), &dir).map_err(werr(&dir));
        // `staging` now holds the old set, if any (or, on an error, the new one):
        // removed either way.
        staging.remove();
        swapped?;
        sync_dir(parent_of(&dir));
        Ok(())
    }
}

/// Reads a text file, naming it in the error.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| CliError::Read {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("tbus-out-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn atomic_write_leaves_no_temporary() {
        let dir = temp("atomic");
        let p = dir.join("a.txt");
        write_atomic(&p, b"hello").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "hello");
        assert_eq!(names(&dir), vec!["a.txt"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_directory_is_created_only_as_the_last_component() {
        let dir = temp("mkdir");
        write_atomic(&dir.join("new/a.txt"), b"x").unwrap();
        assert!(dir.join("new/a.txt").is_file());
        let e = write_atomic(&dir.join("no/such/a.txt"), b"x").unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        assert!(!dir.join("no").exists(), "no chain of directories");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn set(dir: &Path, tag: &str, names: &[&str]) -> Vec<(PathBuf, Vec<u8>)> {
        names
            .iter()
            .map(|n| (dir.join(n), format!("{tag} {n}").into_bytes()))
            .collect()
    }

    /// Every file of `dir` holds `tag` (one complete set, never a mix).
    fn one_set(dir: &Path, names_: &[&str]) -> String {
        assert_eq!(names(dir), names_, "exactly the set's files");
        let tags: Vec<String> = names_
            .iter()
            .map(|n| {
                let s = std::fs::read_to_string(dir.join(n)).unwrap();
                s.split(' ').next().unwrap().to_string()
            })
            .collect();
        assert!(tags.iter().all(|t| *t == tags[0]), "mixed set: {tags:?}");
        tags[0].clone()
    }

    #[test]
    fn a_failing_file_leaves_the_old_set_whole_and_no_temporaries() {
        let root = temp("fail");
        let out = root.join("out");
        let n = ["a.csv", "b.csv", "c.json", "d.md"];
        write_all(&set(&out, "old", &n)).unwrap();
        // The new set's third file cannot be written (its name is too long for any
        // file system): nothing of the new set may appear.
        let mut new = set(&out, "new", &n);
        new[2].0 = out.join("x".repeat(300));
        assert!(write_all(&new).is_err());
        assert_eq!(one_set(&out, &n), "old");
        assert_eq!(names(&root), vec!["out"], "no staging directory left");
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_file_that_cannot_be_renamed_over_does_not_mix_the_sets() {
        // Renaming file by file, `c.json` would fail here (a non-empty directory of
        // that name is in the way) after `a.csv` and `b.csv` were replaced: a mix.
        let root = temp("mix");
        let out = root.join("out");
        let n = ["a.csv", "b.csv", "c.json", "d.md"];
        write_all(&set(&out, "old", &n)).unwrap();
        std::fs::remove_file(out.join("c.json")).unwrap();
        std::fs::create_dir(out.join("c.json")).unwrap();
        std::fs::write(out.join("c.json/inner"), "old c").unwrap();
        match write_all(&set(&out, "new", &n)) {
            Ok(()) => assert_eq!(one_set(&out, &n), "new"),
            Err(_) => {
                for f in ["a.csv", "b.csv", "d.md"] {
                    let s = std::fs::read_to_string(out.join(f)).unwrap();
                    assert!(s.starts_with("old"), "{f}: {s}");
                }
            }
        }
        assert_eq!(names(&root), vec!["out"], "no staging directory left");
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_directory_with_foreign_files_is_refused_untouched() {
        let root = temp("foreign");
        let out = root.join("out");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("thesis.tex"), "mine").unwrap();
        let e = write_all(&set(&out, "new", &["a.csv"])).unwrap_err();
        assert!(e.to_string().contains("thesis.tex"), "{e}");
        assert_eq!(names(&out), vec!["thesis.tex"]);
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn out_paths_that_are_inputs_links_or_devices_are_refused() {
        let root = temp("check");
        let input = root.join("v.toml");
        std::fs::write(&input, "x").unwrap();
        let inputs = [input.clone()];
        let e = check_out(&input, OutKind::File, &inputs).unwrap_err();
        assert!(e.to_string().contains("input file"), "{e}");
        let e = check_out(&root, OutKind::Dir, &inputs).unwrap_err();
        assert!(e.to_string().contains("holds the input file"), "{e}");
        #[cfg(unix)]
        {
            let e = check_out(Path::new("/dev/null"), OutKind::File, &[]).unwrap_err();
            assert!(e.to_string().contains("not a regular file"), "{e}");
            std::os::unix::fs::symlink(&input, root.join("link")).unwrap();
            let e = check_out(&root.join("link"), OutKind::File, &[]).unwrap_err();
            assert!(e.to_string().contains("symbolic link"), "{e}");
        }
        assert!(check_out(Path::new("."), OutKind::Dir, &[]).is_err());
        assert!(check_out(&root.join("a/b/c.csv"), OutKind::File, &[]).is_err());
        assert!(check_out(&root.join("a/c.csv"), OutKind::File, &[]).is_ok());
        assert!(check_out(&root.join("a/b"), OutKind::Dir, &[]).is_err());
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_second_lock_on_one_path_is_refused_until_the_first_is_dropped() {
        let root = temp("lock");
        let p = root.join("x.csv");
        let first = lock_out(&p).unwrap();
        // The same path spelt differently is the same lock.
        let e = lock_out(&root.join(".").join("x.csv")).unwrap_err();
        assert!(e.to_string().contains("another tbus run"), "{e}");
        drop(first);
        lock_out(&p).unwrap();
        std::fs::remove_dir_all(&root).unwrap();
    }
}
