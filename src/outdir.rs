//! An output folder: checked before any work starts, every file written under a unique
//! temporary name beside its final one and renamed into place only when all are complete,
//! and files of an earlier run into the same folder that this run does not write again are
//! removed, so the folder never mixes two runs or shows a half-written file under its name.
//!
//! The files of a run are listed in `run.json`'s `files` array; that list is what the next
//! run into the folder removes (only plain names of this folder, never anything else).

use crate::error::{Error, InputError, Result};
use std::path::{Component, Path, PathBuf};
use tempfile::{TempDir, TempPath};

/// The manifest every run writes last.
pub const MANIFEST: &str = "run.json";

/// A prepared output folder and the files staged in it.
pub struct OutDir {
    dir: PathBuf,
    staged: Vec<(String, TempPath)>,
    /// Folders staged whole (the `frames/` folder).
    staged_dirs: Vec<(String, TempDir)>,
    /// The folders [`OutDir::prepare`] created, deepest first: removed again where they are
    /// still empty when the run ends without [`OutDir::commit`] (a failed trim left an empty
    /// `--out`).
    created: Vec<PathBuf>,
}

/// A name that is a plain file name in the folder: one normal path component, no separator,
/// no drive prefix, not `.`/`..`.
pub fn is_plain_name(name: &str) -> bool {
    let mut parts = Path::new(name).components();
    matches!(parts.next(), Some(Component::Normal(_)))
        && parts.next().is_none()
        && !name.contains(['/', '\\', '\0', ':'])
}

/// Modes washout writes into a manifest: only a manifest of one of these is trusted.
const MODES: &[&str] = &["run", "cue", "compare", "live"];

/// A name an earlier run of washout may have written and a rerun may remove: lane CSVs,
/// plots and strips, `report.md`, and the `frames` folder.
fn is_output_name(name: &str) -> bool {
    is_plain_name(name)
        && (name == "frames"
            || [".csv", ".png", ".md"]
                .iter()
                .any(|ext| name.len() > ext.len() && name.ends_with(ext)))
}

/// Unix mode of the files the run creates (`File::create`'s; the umask applies).
const FILE_MODE: u32 = 0o666;

/// Unix mode of the folders the run creates (`create_dir`'s; the umask applies): a folder
/// needs its execute bits to be entered, so the files' mode would lock even its owner out.
const FOLDER_MODE: u32 = 0o777;

/// Files and folders the run creates: readable by everyone, as `File::create` and
/// `create_dir` make them (the umask applies), with `mode` ([`FILE_MODE`] or
/// [`FOLDER_MODE`]); the temporary-file default would be owner-only.
fn builder<'a>(prefix: &'a str, suffix: &'a str, mode: u32) -> tempfile::Builder<'a, 'a> {
    let mut b = tempfile::Builder::new();
    b.prefix(prefix).suffix(suffix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(mode));
    }
    #[cfg(not(unix))]
    let _ = mode;
    b
}

impl OutDir {
    /// Check that `dir` is (or can be made) a writable folder; `flag` names the argument.
    pub fn prepare(dir: &Path, flag: &str) -> std::result::Result<OutDir, InputError> {
        let place = format!("{flag} {}", dir.display());
        if dir.exists() && !dir.is_dir() {
            return Err(InputError::new(place, "exists and is not a folder"));
        }
        let mut out = OutDir {
            dir: dir.to_path_buf(),
            staged: Vec::new(),
            staged_dirs: Vec::new(),
            created: Vec::new(),
        };
        // One level at a time, from the top: a folder counts as created by this run only
        // where `create_dir` made it (not where it existed, or another process made it
        // first), so the cleanup never removes a folder that was there before.
        let mut levels: Vec<&Path> = dir
            .ancestors()
            .take_while(|a| !a.as_os_str().is_empty())
            .collect();
        levels.reverse();
        for level in levels {
            match std::fs::create_dir(level) {
                Ok(()) => out.created.insert(0, level.to_path_buf()),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                // A level that exists but answers otherwise (a read-only mount above).
                Err(_) if level.is_dir() => {}
                Err(e) => {
                    return Err(InputError::new(
                        &place,
                        format!("cannot create the folder {}: {e}", level.display()),
                    ));
                }
            }
        }
        if !dir.is_dir() {
            return Err(InputError::new(&place, "cannot create the folder"));
        }
        tempfile::Builder::new()
            .prefix(".washout-probe-")
            .tempfile_in(dir)
            .map_err(|e| InputError::new(&place, format!("the folder is not writable: {e}")))?;
        Ok(out)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// A unique temporary path for the final file `name` (its extension kept, so writers
    /// that choose a format by extension work); it is removed unless [`OutDir::commit`]
    /// renames it into place.
    pub fn stage(&mut self, name: &str) -> Result<PathBuf> {
        if !is_plain_name(name) {
            return Err(Error::internal(format!(
                "`{name}` is not a plain file name"
            )));
        }
        if self.names().iter().any(|n| n == name) {
            return Err(Error::internal(format!("`{name}` is written twice")));
        }
        // A folder where the file goes would fail its rename after all the work.
        if self.dir.join(name).is_dir() {
            return Err(InputError::new(
                format!("--out {}", self.dir.display()),
                format!("`{name}` there is a folder: washout writes a file of that name"),
            )
            .into());
        }
        let suffix = format!("-{name}");
        let file = builder(".washout-", &suffix, FILE_MODE)
            .tempfile_in(&self.dir)
            .map_err(|e| Error::internal(format!("{}: {e}", self.dir.display())))?;
        let path = file.into_temp_path();
        let buf = path.to_path_buf();
        self.staged.push((name.to_string(), path));
        Ok(buf)
    }

    /// Stage `name` with these bytes.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        let path = self.stage(name)?;
        std::fs::write(&path, bytes).map_err(|e| Error::internal(format!("{name}: {e}")))
    }

    /// A unique temporary folder for the final folder `name`, renamed into place (replacing
    /// an earlier one) by [`OutDir::commit`], removed otherwise.
    pub fn stage_dir(&mut self, name: &str) -> Result<PathBuf> {
        if !is_plain_name(name) || self.names().iter().any(|n| n == name) {
            return Err(Error::internal(format!("`{name}` cannot be staged")));
        }
        // The folder replaces an earlier one of that name at commit: refused up front where
        // that is not a folder, or holds anything washout does not write (it was deleted
        // with the rest without a word).
        let existing = self.dir.join(name);
        if existing.exists() {
            let place = format!("--out {}", self.dir.display());
            if !existing.is_dir() {
                return Err(InputError::new(
                    place,
                    format!("`{name}` there is not a folder: washout writes its `{name}/` there"),
                )
                .into());
            }
            if let Some(foreign) = foreign_entry(&existing, &[]) {
                return Err(InputError::new(
                    place,
                    format!(
                        "`{name}/` there holds {} that washout did not write; the rerun \
                         replaces the whole folder: move it or choose another --out",
                        foreign.display()
                    ),
                )
                .into());
            }
        }
        let dir = builder(".washout-", &format!("-{name}"), FOLDER_MODE)
            .tempdir_in(&self.dir)
            .map_err(|e| Error::internal(format!("{}: {e}", self.dir.display())))?;
        let path = dir.path().to_path_buf();
        self.staged_dirs.push((name.to_string(), dir));
        Ok(path)
    }

    /// Drop a staged file or folder (e.g. frames whose rendering failed): it is removed and
    /// not committed.
    pub fn discard(&mut self, name: &str) {
        self.staged.retain(|(n, _)| n != name);
        self.staged_dirs.retain(|(n, _)| n != name);
    }

    /// This run's files so far: the staged files in order, then the staged folders.
    pub fn names(&self) -> Vec<String> {
        let files = self.staged.iter().map(|(n, _)| n.clone());
        files
            .chain(self.staged_dirs.iter().map(|(n, _)| n.clone()))
            .collect()
    }

    /// Remove what an earlier run's manifest listed and this run does not write, then rename
    /// every staged folder and file into place (the manifest, if staged, last). Returns the
    /// final paths.
    pub fn commit(mut self) -> Result<Vec<PathBuf>> {
        self.created.clear();
        let names = self.names();
        for (name, temp) in std::mem::take(&mut self.staged_dirs) {
            let path = self.dir.join(&name);
            if path.is_dir() {
                std::fs::remove_dir_all(&path)
                    .map_err(|e| Error::internal(format!("{}: {e}", path.display())))?;
            }
            std::fs::rename(temp.keep(), &path)
                .map_err(|e| Error::internal(format!("{}: {e}", path.display())))?;
        }
        for old in previous_files(&self.dir) {
            if !names.contains(&old) {
                let path = self.dir.join(&old);
                // An earlier run's folder goes only while it holds nothing but washout's
                // files; one the user has put something in stays as it is.
                if path.is_dir() && foreign_entry(&path, &[]).is_some() {
                    continue;
                }
                let removed = if path.is_dir() {
                    std::fs::remove_dir_all(&path)
                } else {
                    std::fs::remove_file(&path)
                };
                if let Err(e) = removed
                    && e.kind() != std::io::ErrorKind::NotFound
                {
                    return Err(Error::internal(format!("{}: {e}", path.display())));
                }
            }
        }
        let mut staged = std::mem::take(&mut self.staged);
        if let Some(k) = staged.iter().position(|(n, _)| n == MANIFEST) {
            let manifest = staged.remove(k);
            staged.push(manifest);
        }
        let mut written = Vec::with_capacity(staged.len());
        for (name, temp) in staged {
            let path = self.dir.join(&name);
            temp.persist(&path)
                .map_err(|e| Error::internal(format!("{}: {}", path.display(), e.error)))?;
            written.push(path);
        }
        Ok(written)
    }
}

impl Drop for OutDir {
    /// A run that ends without committing (an error after the folder was prepared) removes
    /// its staged files and folders, then the folders it created where they are empty.
    fn drop(&mut self) {
        self.staged.clear();
        self.staged_dirs.clear();
        for dir in &self.created {
            if std::fs::remove_dir(dir).is_err() {
                break;
            }
        }
    }
}

/// `prefix`, then at least one digit and only digits, then `suffix` (`frame_00012.png`).
fn numbered(name: &str, prefix: &str, suffix: &str) -> bool {
    name.strip_prefix(prefix)
        .and_then(|rest| rest.strip_suffix(suffix))
        .is_some_and(|digits| !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()))
}

/// A seed figure's picture: `seedNNN-figNN-words.png` (`seed001-fig07-throttle-fx.png`).
fn is_figure_name(name: &str) -> bool {
    let Some(rest) = name
        .strip_prefix("seed")
        .and_then(|r| r.strip_suffix(".png"))
    else {
        return false;
    };
    let b = rest.as_bytes();
    b.len() > 9
        && b[..3].iter().all(u8::is_ascii_digit)
        && &b[3..7] == b"-fig"
        && b[7..9].iter().all(u8::is_ascii_digit)
        && rest[9..]
            .bytes()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == b'-')
}

/// Whether a file at `parts` (its path inside a staged folder, folder names first) is one
/// washout writes there, by its exact naming: `frames/` holds `frames.csv`, `adapter.txt`
/// (the GPU adapter that rendered them), `side_by_side_NNNNN.png` and, in one folder per
/// lane, `frame_NNNNN.png`; `seed-figures/` holds the figures ([`is_figure_name`]). A file
/// that is only *like* them (any `.png`) is the user's: a rerun that replaced the folder had
/// deleted a user's picture left there without a word.
fn written_by_washout(parts: &[String]) -> bool {
    match parts {
        [name] => {
            name == "frames.csv"
                || name == "adapter.txt"
                || numbered(name, "side_by_side_", ".png")
                || is_figure_name(name)
                || name.starts_with(".washout-")
        }
        [lane, name] => is_plain_name(lane) && numbered(name, "frame_", ".png"),
        _ => false,
    }
}

/// The first entry under the staged folder `dir` that washout does not write there
/// ([`written_by_washout`]; folders: one level of lane folders), `parts` being the path
/// of `dir` inside it so far.
fn foreign_entry(dir: &Path, parts: &[String]) -> Option<PathBuf> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(_) => return Some(dir.to_path_buf()),
    };
    for entry in entries {
        let Ok(entry) = entry else {
            return Some(dir.to_path_buf());
        };
        let path = entry.path();
        let mut here = parts.to_vec();
        here.push(entry.file_name().to_string_lossy().to_string());
        match entry.file_type() {
            Ok(k) if k.is_dir() && here.len() == 1 && is_plain_name(&here[0]) => {
                if let Some(f) = foreign_entry(&path, &here) {
                    return Some(f);
                }
            }
            Ok(k) if k.is_file() && written_by_washout(&here) => {}
            _ => return Some(path),
        }
    }
    None
}

/// Write `bytes` to the file `path` through a temporary file beside it, renamed into place
/// when complete (readable by everyone as the umask allows).
pub fn write_file_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write as _;
    let io = |e: std::io::Error| Error::internal(format!("{}: {e}", path.display()));
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut file = builder(".washout-", "", FILE_MODE)
        .tempfile_in(parent)
        .map_err(io)?;
    file.write_all(bytes).map_err(io)?;
    file.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// The output names an earlier washout manifest in `dir` lists (none when there is none, or
/// when the `run.json` there is not washout's: its `mode` and `columns` must be ours).
fn previous_files(dir: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(dir.join(MANIFEST)) else {
        return Vec::new();
    };
    let Ok(json) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Vec::new();
    };
    let ours = json
        .get("mode")
        .and_then(|m| m.as_str())
        .is_some_and(|m| MODES.contains(&m))
        && json.get("columns") == Some(&serde_json::json!(crate::scenario::recorder::COLUMNS));
    if !ours {
        return Vec::new();
    }
    let listed = json.get("files").and_then(|f| f.as_array());
    let mut names: Vec<String> = listed
        .into_iter()
        .flatten()
        .filter_map(|v| v.as_str())
        .filter(|n| is_output_name(n))
        .map(String::from)
        .collect();
    // Manifests written before `files` existed list their lane CSVs per algorithm.
    if listed.is_none()
        && let Some(algorithms) = json.get("algorithms").and_then(|a| a.as_array())
    {
        names.extend(
            algorithms
                .iter()
                .filter_map(|a| a.get("csv").and_then(|c| c.as_str()))
                .filter(|n| is_output_name(n))
                .map(String::from),
        );
    }
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    fn manifest(files: &[&str]) -> Vec<u8> {
        serde_json::to_vec(&serde_json::json!({
            "mode": "run",
            "columns": crate::scenario::recorder::COLUMNS,
            "files": files,
        }))
        .unwrap()
    }

    #[test]
    fn staged_files_appear_only_on_commit_and_stale_ones_go() {
        let dir = tempfile::tempdir().unwrap();
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        out.write("a.csv", b"1").unwrap();
        out.write("run.json", &manifest(&["a.csv", "b.csv", "frames"]))
            .unwrap();
        assert!(!dir.path().join("a.csv").exists());
        out.write("b.csv", b"2").unwrap();
        let frames = out.stage_dir("frames").unwrap();
        std::fs::write(frames.join("side_by_side_00000.png"), b"png").unwrap();
        assert!(!dir.path().join("frames").exists());
        out.commit().unwrap();
        assert!(dir.path().join("b.csv").exists());
        assert!(dir.path().join("frames/side_by_side_00000.png").exists());
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        out.write("a.csv", b"3").unwrap();
        out.write("run.json", &manifest(&["a.csv"])).unwrap();
        out.commit().unwrap();
        assert!(!dir.path().join("b.csv").exists());
        assert!(!dir.path().join("frames").exists());
        assert_eq!(std::fs::read(dir.path().join("a.csv")).unwrap(), b"3");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().flatten().collect();
        assert_eq!(left.len(), 2, "{left:?}");
    }

    #[test]
    fn a_foreign_manifest_or_a_foreign_name_is_never_removed() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["notes.txt", "data.csv", "src"] {
            std::fs::create_dir_all(dir.path().join("src")).unwrap();
            if name != "src" {
                std::fs::write(dir.path().join(name), "mine").unwrap();
            }
        }
        // Another tool's run.json listing the user's files.
        std::fs::write(
            dir.path().join("run.json"),
            r#"{"files": ["notes.txt", "data.csv", "src"]}"#,
        )
        .unwrap();
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        out.write("run.json", &manifest(&["x.csv", "notes.txt", "src"]))
            .unwrap();
        out.commit().unwrap();
        assert!(dir.path().join("notes.txt").exists() && dir.path().join("data.csv").exists());
        // Even washout's own manifest only removes names washout writes.
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        out.write("run.json", &manifest(&[])).unwrap();
        out.commit().unwrap();
        assert!(dir.path().join("notes.txt").exists() && dir.path().join("src").is_dir());
    }

    #[cfg(unix)]
    #[test]
    fn outputs_are_readable_by_everyone_as_the_umask_allows() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        out.write("a.csv", b"1").unwrap();
        out.commit().unwrap();
        let mode = std::fs::metadata(dir.path().join("a.csv"))
            .unwrap()
            .permissions()
            .mode();
        assert_ne!(mode & 0o044, 0, "mode {mode:o}");
    }

    /// A staged folder must be enterable (its execute bits) by its owner (and, as the umask
    /// allows, by everyone): with the files' mode 0o666 it came out `drw-r--r--`, and every
    /// non-root user's `figures` and `run --render` failed with "Permission denied".
    #[cfg(unix)]
    #[test]
    fn staged_folders_can_be_entered_by_everyone_as_the_umask_allows() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        let frames = out.stage_dir("frames").unwrap();
        std::fs::write(frames.join("a.png"), b"1").unwrap();
        out.commit().unwrap();
        let mode = std::fs::metadata(dir.path().join("frames"))
            .unwrap()
            .permissions()
            .mode();
        // The owner's bits (the umask may take everyone else's).
        assert_eq!(mode & 0o700, 0o700, "mode {mode:o}");
    }

    /// A staged folder replaces an earlier one of its name only when that holds nothing but
    /// what washout writes; a note left in it, or a file of that name, is refused up front
    /// (the note was deleted with the folder).
    #[test]
    fn a_staged_folder_does_not_replace_files_washout_did_not_write() {
        let dir = tempfile::tempdir().unwrap();
        let figures = dir.path().join("seed-figures");
        std::fs::create_dir_all(figures.join("classical")).unwrap();
        std::fs::write(figures.join("classical").join("frame_00001.png"), b"1").unwrap();
        std::fs::write(figures.join("seed001-fig07-throttle-fx.png"), b"1").unwrap();
        std::fs::write(figures.join("adapter.txt"), b"lavapipe").unwrap();
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        out.stage_dir("seed-figures").unwrap();
        out.commit().unwrap();
        // A note, or a picture only named like washout's, is the user's.
        for (mine, shown) in [
            ("notes.txt", "notes.txt"),
            ("holiday.png", "holiday.png"),
            ("sub/deeper/frame_00001.png", "deeper"),
            ("classical/frame_1x.png", "frame_1x.png"),
            ("seed001-fiéxyz.png", "seed001-fiéxyz.png"),
        ] {
            let path = figures.join(mine);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, b"mine").unwrap();
            let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
            let e = out.stage_dir("seed-figures").unwrap_err().to_string();
            assert!(e.contains(shown), "{mine}: {e}");
            assert!(path.exists());
            std::fs::remove_file(&path).unwrap();
        }
        // An earlier run's folder that this run does not write goes only while it holds
        // nothing but washout's files.
        let frames = dir.path().join("frames");
        std::fs::create_dir_all(&frames).unwrap();
        std::fs::write(frames.join("holiday.png"), b"mine").unwrap();
        std::fs::write(dir.path().join("run.json"), manifest(&["frames"])).unwrap();
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        out.write("run.json", &manifest(&[])).unwrap();
        out.commit().unwrap();
        assert!(frames.join("holiday.png").exists());
        std::fs::remove_dir_all(&frames).unwrap();
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        std::fs::write(dir.path().join("frames"), b"a file").unwrap();
        let e = out.stage_dir("frames").unwrap_err().to_string();
        assert!(e.contains("not a folder"), "{e}");
    }

    #[test]
    fn an_abandoned_stage_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        out.write("a.csv", b"1").unwrap();
        out.stage_dir("frames").unwrap();
        drop(out);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn an_abandoned_run_removes_only_the_empty_folders_it_created() {
        let root = tempfile::tempdir().unwrap();
        let deep = root.path().join("a/b/c");
        let mut out = OutDir::prepare(&deep, "--out").unwrap();
        out.write("a.csv", b"1").unwrap();
        drop(out);
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 0);
        // A folder that existed before stays, even named through one that did not.
        std::fs::create_dir(root.path().join("old")).unwrap();
        let twisted = root.path().join("new/../old");
        drop(OutDir::prepare(&twisted, "--out").unwrap());
        assert!(root.path().join("old").is_dir());
        assert!(!root.path().join("new").exists());
        std::fs::remove_dir(root.path().join("old")).unwrap();
        // A folder that held something, or existed before, stays.
        std::fs::create_dir_all(root.path().join("a")).unwrap();
        let out = OutDir::prepare(&deep, "--out").unwrap();
        std::fs::write(root.path().join("a/b/note"), "x").unwrap();
        drop(out);
        assert!(!deep.exists());
        assert!(root.path().join("a/b/note").exists());
        // A committed run keeps its folders.
        let mut out = OutDir::prepare(&deep, "--out").unwrap();
        out.write("a.csv", b"1").unwrap();
        out.commit().unwrap();
        assert!(deep.join("a.csv").exists());
    }

    #[test]
    fn a_file_is_not_a_folder() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("f");
        std::fs::write(&file, "x").unwrap();
        let e = OutDir::prepare(&file, "--out").err().unwrap();
        assert!(e.to_string().contains("not a folder"), "{e}");
        for bad in ["../x", "..", ".", "", "a/b", "C:", "c:x"] {
            assert!(!is_plain_name(bad), "{bad}");
        }
        assert!(is_plain_name("x.csv"));
    }
}
