//! The output folder of a run: one process at a time (an advisory lock), a manifest of every file
//! dustsim wrote there (so that `--force` removes those and nothing else), and copies of the
//! run's input files (meshes, sphere lists) with their content hashes, so that the folder is
//! self-contained and a resume notices edited inputs.
//!
//! Files of the folder that belong to dustsim itself: [`MANIFEST`] (one relative path per line,
//! each recorded before its file is first written) and [`LOCK`] (held with an exclusive
//! advisory lock for the life of the process that runs in the folder; it holds that process's
//! id).

use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Component, Path, PathBuf};

/// The manifest: every path (relative to the folder) that dustsim wrote there.
pub const MANIFEST: &str = ".dustsim-manifest";

/// The lock file, locked exclusively while a process runs in the folder.
pub const LOCK: &str = ".dustsim-lock";

/// The folder of the copied input files.
pub const INPUTS: &str = "inputs";

/// Files that dustsim wrote in run folders before the manifest existed; `--force` removes
/// these (and the `.vtu` and `.pvd` files in `vtk/`) from a folder with a checkpoint but no
/// manifest.
const LEGACY_FILES: [&str; 6] = [
    "scenario.toml",
    "scenario.resolved.toml",
    crate::checkpoint::CHECKPOINT,
    crate::checkpoint::TEMPORARY_CHECKPOINT,
    "timeseries.csv",
    "run.log",
];

/// Why a run folder cannot be used. Every variant says what to do.
#[derive(Debug, thiserror::Error)]
pub enum RunFolderError {
    /// Another process runs in the folder.
    #[error(
        "{} is in use by another dustsim process{}; wait for it to finish, or stop it (Ctrl-C, or kill -INT PID) and then resume",
        dir.display(),
        holder.map(|p| format!(" (pid {p})")).unwrap_or_default()
    )]
    Locked {
        /// The folder.
        dir: PathBuf,
        /// The process id written by the holder, when it could be read.
        holder: Option<u32>,
    },
    /// The folder holds the output of a run and `--force` was not given.
    #[error(
        "{} already holds a run; resume it with `dustsim resume {}`, choose another --out, or pass --force to replace dustsim's files there (other files are kept)",
        dir.display(),
        dir.display()
    )]
    HoldsRun {
        /// The folder.
        dir: PathBuf,
    },
    /// The folder holds files that dustsim did not write, and `--force` was not given.
    #[error(
        "{} is not empty ({} is not dustsim's); choose an empty or new --out, or pass --force to run beside those files (dustsim never removes files it did not write)",
        dir.display(),
        example.display()
    )]
    NotEmpty {
        /// The folder.
        dir: PathBuf,
        /// One of the files found there.
        example: PathBuf,
    },
    /// `--force` on the folder that holds the scenario file being run.
    #[error(
        "refusing --force: {} holds the scenario being run ({}); choose another --out",
        dir.display(),
        scenario.display()
    )]
    HoldsScenario {
        /// The folder.
        dir: PathBuf,
        /// The scenario file.
        scenario: PathBuf,
    },
    /// `--force` on the current directory or a folder above it.
    #[error(
        "refusing --force: {} holds the current directory; choose a folder of its own for --out, e.g. --out runs/NAME",
        dir.display()
    )]
    HoldsCurrentDirectory {
        /// The folder.
        dir: PathBuf,
    },
    /// A file dustsim is about to write exists and is not dustsim's.
    #[error(
        "{} exists and was not written by dustsim; move it away or choose another --out",
        path.display()
    )]
    Foreign {
        /// The file.
        path: PathBuf,
    },
    /// The folder is not a run folder (no checkpoint).
    #[error(
        "{} holds no run to resume (no {}); start one with `dustsim run FILE --out {}`",
        dir.display(),
        crate::checkpoint::CHECKPOINT,
        dir.display()
    )]
    NoRun {
        /// The folder.
        dir: PathBuf,
    },
    /// The manifest names a path outside the folder (a damaged or edited manifest).
    #[error(
        "{}: line {line} names {entry:?}, which is not a path inside the folder; fix or delete the line",
        manifest.display()
    )]
    BadManifest {
        /// The manifest file.
        manifest: PathBuf,
        /// Its line number (1-based).
        line: usize,
        /// The entry.
        entry: String,
    },
    /// The operating system refused an operation.
    #[error("{}: could not {action}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done.
        action: &'static str,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
}

fn io_error(path: &Path, action: &'static str) -> impl FnOnce(io::Error) -> RunFolderError {
    let path = path.to_path_buf();
    move |source| RunFolderError::Io {
        path,
        action,
        source,
    }
}

/// A locked run folder and its manifest. The lock is released when this is dropped (or the
/// process ends, however it ends).
#[derive(Debug)]
pub struct RunFolder {
    dir: PathBuf,
    /// Held locked; closing it releases the lock.
    _lock: File,
    manifest: File,
    recorded: BTreeSet<PathBuf>,
}

impl RunFolder {
    /// Opens `dir` for a new run: creates it if needed and locks it. A folder holding anything
    /// but dustsim's own lock is refused unless `force`; with `force`, the files dustsim wrote
    /// there earlier (those in the manifest) are removed and every other file is kept. `force`
    /// is refused on a folder that holds `scenario_file` or the current directory.
    pub fn create(
        dir: &Path,
        force: bool,
        scenario_file: Option<&Path>,
    ) -> Result<Self, RunFolderError> {
        if force {
            refuse_holders(dir, scenario_file)?;
        }
        fs::create_dir_all(dir).map_err(io_error(dir, "create the folder"))?;
        let lock = lock(dir)?;
        let recorded = read_manifest(dir)?;
        let has_run = !recorded.is_empty() || dir.join(crate::checkpoint::CHECKPOINT).exists();
        let foreign = first_foreign_entry(dir, &recorded)?;
        if !force {
            if has_run {
                return Err(RunFolderError::HoldsRun {
                    dir: dir.to_path_buf(),
                });
            }
            if let Some(example) = foreign {
                return Err(RunFolderError::NotEmpty {
                    dir: dir.to_path_buf(),
                    example,
                });
            }
        }
        let removable = if recorded.is_empty() && has_run {
            legacy_files(dir)?
        } else {
            recorded
        };
        remove_recorded(dir, &removable)?;
        let manifest_path = dir.join(MANIFEST);
        let manifest = File::create(&manifest_path).map_err(io_error(&manifest_path, "create"))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            _lock: lock,
            manifest,
            recorded: BTreeSet::new(),
        })
    }

    /// Opens the folder of an existing run to continue it: locks it and reads its manifest.
    pub fn open(dir: &Path) -> Result<Self, RunFolderError> {
        if !dir.join(crate::checkpoint::CHECKPOINT).exists()
            && !dir.join(crate::checkpoint::PREVIOUS_CHECKPOINT).exists()
        {
            return Err(RunFolderError::NoRun {
                dir: dir.to_path_buf(),
            });
        }
        let lock = lock(dir)?;
        let recorded = read_manifest(dir)?;
        let manifest_path = dir.join(MANIFEST);
        let manifest = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&manifest_path)
            .map_err(io_error(&manifest_path, "open"))?;
        let legacy = recorded.is_empty();
        let mut folder = Self {
            dir: dir.to_path_buf(),
            _lock: lock,
            manifest,
            recorded,
        };
        if legacy {
            // A folder from before the manifest: what dustsim wrote there is known by name.
            for path in legacy_files(dir)? {
                folder.record(&path)?;
            }
        }
        Ok(folder)
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The path of `relative` in the folder, recorded in the manifest (before anything is
    /// written there, so that a process killed mid-write leaves nothing unlisted). A file that
    /// exists but is not dustsim's is refused.
    pub fn claim(&mut self, relative: impl AsRef<Path>) -> Result<PathBuf, RunFolderError> {
        let relative = relative.as_ref();
        let path = self.dir.join(relative);
        if self.recorded.contains(relative) {
            return Ok(path);
        }
        if path.exists() {
            return Err(RunFolderError::Foreign { path });
        }
        self.record(relative)?;
        Ok(path)
    }

    /// Adds `relative` to the manifest (once).
    fn record(&mut self, relative: &Path) -> Result<(), RunFolderError> {
        if self.recorded.contains(relative) {
            return Ok(());
        }
        let manifest_path = self.dir.join(MANIFEST);
        writeln!(self.manifest, "{}", relative.display())
            .map_err(io_error(&manifest_path, "write"))?;
        self.recorded.insert(relative.to_path_buf());
        Ok(())
    }

    /// Claims `relative` and writes `bytes` to it.
    pub fn write(
        &mut self,
        relative: impl AsRef<Path>,
        bytes: impl AsRef<[u8]>,
    ) -> Result<PathBuf, RunFolderError> {
        let path = self.claim(relative)?;
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(io_error(parent, "create the folder"))?;
        }
        fs::write(&path, bytes).map_err(io_error(&path, "write"))?;
        Ok(path)
    }

    /// Claims `relative` as a folder and creates it.
    pub fn create_dir(&mut self, relative: impl AsRef<Path>) -> Result<PathBuf, RunFolderError> {
        let relative = relative.as_ref();
        let path = self.dir.join(relative);
        self.record(relative)?;
        fs::create_dir_all(&path).map_err(io_error(&path, "create the folder"))?;
        Ok(path)
    }

    /// Copies the input file `original` into the folder's `inputs/` (under its own file name,
    /// made unique) and returns the copy's record.
    pub fn copy_input(&mut self, original: &Path) -> Result<InputFile, RunFolderError> {
        let bytes = fs::read(original).map_err(io_error(original, "read"))?;
        self.create_dir(INPUTS)?;
        let name = original
            .file_name()
            .map_or_else(|| "input".to_string(), |n| n.to_string_lossy().to_string());
        let mut copy = Path::new(INPUTS).join(&name);
        let mut k = 2;
        while self.recorded.contains(&copy) {
            copy = Path::new(INPUTS).join(format!("{k}-{name}"));
            k += 1;
        }
        self.write(&copy, &bytes)?;
        Ok(InputFile {
            copy,
            original: fs::canonicalize(original).unwrap_or_else(|_| original.to_path_buf()),
            hash: ContentHash::of(&bytes),
        })
    }
}

/// A file a run read (a mesh, a sphere list, the scenario), copied into the run folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputFile {
    /// The copy, relative to the run folder (the run reads this one).
    pub copy: PathBuf,
    /// Where the file was read from when the run started (empty for a built-in scenario).
    pub original: PathBuf,
    /// Its content when the run started.
    pub hash: ContentHash,
}

/// What became of an input file since its run started.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum InputChange {
    /// The copy in the run folder was edited or removed (a resume would not continue the same
    /// run).
    CopyChanged(PathBuf),
    /// The original was edited or removed (the run continues with its copy).
    OriginalChanged(PathBuf),
}

impl InputFile {
    /// Compares the copy in `dir` and the original with the recorded content.
    pub fn changes(&self, dir: &Path) -> Vec<InputChange> {
        let mut changes = Vec::new();
        let copy = dir.join(&self.copy);
        if ContentHash::of_file(&copy).as_ref() != Some(&self.hash) {
            changes.push(InputChange::CopyChanged(copy));
        }
        if !self.original.as_os_str().is_empty()
            && ContentHash::of_file(&self.original).as_ref() != Some(&self.hash)
        {
            changes.push(InputChange::OriginalChanged(self.original.clone()));
        }
        changes
    }
}

/// A file's length and CRC-32: enough to notice an edit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ContentHash {
    /// Length, bytes.
    pub len: u64,
    /// CRC-32 (IEEE) of the content.
    pub crc32: u32,
}

impl ContentHash {
    /// The hash of `bytes`.
    pub fn of(bytes: &[u8]) -> Self {
        Self {
            len: bytes.len() as u64,
            crc32: crc32fast::hash(bytes),
        }
    }

    /// The hash of the file at `path`, or `None` when it cannot be read.
    pub fn of_file(path: &Path) -> Option<Self> {
        fs::read(path).ok().map(|b| Self::of(&b))
    }
}

/// Refuses `--force` on a folder that holds the scenario file or the current directory.
fn refuse_holders(dir: &Path, scenario_file: Option<&Path>) -> Result<(), RunFolderError> {
    let Ok(dir_abs) = fs::canonicalize(dir) else {
        return Ok(()); // not there yet: it holds nothing
    };
    if let Ok(cwd) = std::env::current_dir().and_then(fs::canonicalize)
        && cwd.starts_with(&dir_abs)
    {
        return Err(RunFolderError::HoldsCurrentDirectory {
            dir: dir.to_path_buf(),
        });
    }
    if let Some(scenario) = scenario_file
        && let Ok(scenario_abs) = fs::canonicalize(scenario)
        && scenario_abs.starts_with(&dir_abs)
    {
        return Err(RunFolderError::HoldsScenario {
            dir: dir.to_path_buf(),
            scenario: scenario.to_path_buf(),
        });
    }
    Ok(())
}

/// Locks the folder's [`LOCK`] file exclusively and writes this process's id into it.
fn lock(dir: &Path) -> Result<File, RunFolderError> {
    let path = dir.join(LOCK);
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(io_error(&path, "open the lock file"))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(fs::TryLockError::WouldBlock) => {
            let mut text = String::new();
            let _ = file.read_to_string(&mut text);
            return Err(RunFolderError::Locked {
                dir: dir.to_path_buf(),
                holder: text.trim().parse().ok(),
            });
        }
        Err(fs::TryLockError::Error(e)) => return Err(io_error(&path, "lock")(e)),
    }
    file.set_len(0).map_err(io_error(&path, "write"))?;
    write!(file, "{}", std::process::id()).map_err(io_error(&path, "write"))?;
    Ok(file)
}

/// The paths the manifest lists (empty when there is none); refuses any that leaves the folder.
fn read_manifest(dir: &Path) -> Result<BTreeSet<PathBuf>, RunFolderError> {
    let path = dir.join(MANIFEST);
    let text = match fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(BTreeSet::new()),
        Err(e) => return Err(io_error(&path, "read")(e)),
    };
    let mut paths = BTreeSet::new();
    for (k, line) in text.lines().enumerate() {
        if line.is_empty() {
            continue;
        }
        let entry = Path::new(line);
        if !entry
            .components()
            .all(|c| matches!(c, Component::Normal(_)))
        {
            return Err(RunFolderError::BadManifest {
                manifest: path,
                line: k + 1,
                entry: line.to_string(),
            });
        }
        paths.insert(entry.to_path_buf());
    }
    Ok(paths)
}

/// The first entry of `dir` that is neither dustsim's bookkeeping nor in `recorded`.
fn first_foreign_entry(
    dir: &Path,
    recorded: &BTreeSet<PathBuf>,
) -> Result<Option<PathBuf>, RunFolderError> {
    let mut names: Vec<PathBuf> = fs::read_dir(dir)
        .map_err(io_error(dir, "list"))?
        .filter_map(|e| e.ok().map(|e| PathBuf::from(e.file_name())))
        .filter(|n| n != Path::new(LOCK) && n != Path::new(MANIFEST) && !recorded.contains(n))
        .collect();
    names.sort();
    Ok(names.into_iter().next().map(|n| dir.join(n)))
}

/// What dustsim wrote in a run folder made before the manifest existed, by name.
fn legacy_files(dir: &Path) -> Result<BTreeSet<PathBuf>, RunFolderError> {
    let mut paths: BTreeSet<PathBuf> = LEGACY_FILES
        .iter()
        .map(PathBuf::from)
        .filter(|p| dir.join(p).exists())
        .collect();
    for entry in fs::read_dir(dir).map_err(io_error(dir, "list"))?.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        if name.starts_with("run-resumed-at-") && name.ends_with(".log") {
            paths.insert(PathBuf::from(name));
        }
    }
    let vtk = dir.join("vtk");
    if let Ok(entries) = fs::read_dir(&vtk) {
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().to_string();
            if name.ends_with(".vtu") || name.ends_with(".pvd") {
                paths.insert(Path::new("vtk").join(name));
            }
        }
        paths.insert(PathBuf::from("vtk"));
    }
    Ok(paths)
}

/// Removes the recorded files, then the recorded folders that are empty after that (a folder
/// that still holds other files is kept), then the manifest.
fn remove_recorded(dir: &Path, recorded: &BTreeSet<PathBuf>) -> Result<(), RunFolderError> {
    let mut folders = Vec::new();
    for relative in recorded {
        let path = dir.join(relative);
        match fs::symlink_metadata(&path) {
            Ok(m) if m.is_dir() => folders.push(path),
            Ok(_) => fs::remove_file(&path).map_err(io_error(&path, "remove"))?,
            Err(_) => {}
        }
    }
    // Deepest first, so that nested recorded folders empty their parents.
    folders.sort_by_key(|p| std::cmp::Reverse(p.components().count()));
    for folder in folders {
        let _ = fs::remove_dir(&folder); // fails, and is kept, when it holds the user's files
    }
    let manifest = dir.join(MANIFEST);
    match fs::remove_file(&manifest) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => Err(io_error(&manifest, "remove")(e)),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("dustsim-folder-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn force_removes_only_recorded_files() {
        let dir = scratch("force");
        {
            let mut run = RunFolder::create(&dir, false, None).unwrap();
            run.write("timeseries.csv", "t\n").unwrap();
            run.create_dir("vtk").unwrap();
            run.write("vtk/particles.pvd", "x").unwrap();
        }
        fs::write(dir.join("notes.txt"), "mine").unwrap();
        fs::create_dir_all(dir.join("analysis")).unwrap();
        fs::write(dir.join("analysis/plot.py"), "mine").unwrap();
        fs::write(dir.join("vtk/my-view.pvsm"), "mine").unwrap();
        let refused = RunFolder::create(&dir, false, None).unwrap_err();
        assert!(
            matches!(refused, RunFolderError::HoldsRun { .. }),
            "{refused}"
        );
        let _again = RunFolder::create(&dir, true, None).unwrap();
        assert!(!dir.join("timeseries.csv").exists());
        assert!(!dir.join("vtk/particles.pvd").exists());
        for kept in ["notes.txt", "analysis/plot.py", "vtk/my-view.pvsm"] {
            assert_eq!(
                fs::read_to_string(dir.join(kept)).unwrap(),
                "mine",
                "{kept}"
            );
        }
    }

    #[test]
    fn a_second_process_is_refused_while_the_first_holds_the_lock() {
        let dir = scratch("lock");
        let first = RunFolder::create(&dir, false, None).unwrap();
        fs::write(dir.join(crate::checkpoint::CHECKPOINT), "x").unwrap();
        let second = RunFolder::open(&dir).unwrap_err();
        match second {
            RunFolderError::Locked { holder, .. } => {
                assert_eq!(holder, Some(std::process::id()));
            }
            other => panic!("expected a lock refusal, got {other}"),
        }
        drop(first);
        assert!(RunFolder::open(&dir).is_ok());
    }

    #[test]
    fn a_manifest_entry_outside_the_folder_is_refused() {
        let dir = scratch("manifest");
        fs::create_dir_all(&dir).unwrap();
        fs::write(dir.join(MANIFEST), "vtk\n../../etc/passwd\n").unwrap();
        let e = RunFolder::create(&dir, true, None).unwrap_err();
        assert!(
            matches!(e, RunFolderError::BadManifest { line: 2, .. }),
            "{e}"
        );
    }

    #[test]
    fn claiming_a_file_that_is_not_dustsims_is_refused() {
        let dir = scratch("foreign");
        fs::create_dir_all(&dir).unwrap();
        fs::write(dir.join("scenario.toml"), "mine").unwrap();
        let mut run = RunFolder::create(&dir, true, None).unwrap();
        let e = run.write("scenario.toml", "ours").unwrap_err();
        assert!(matches!(e, RunFolderError::Foreign { .. }), "{e}");
        assert_eq!(
            fs::read_to_string(dir.join("scenario.toml")).unwrap(),
            "mine"
        );
    }
}
