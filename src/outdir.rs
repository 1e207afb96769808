//! An output folder: checked before any work starts, every file written under a unique
//! temporary name beside its final one and renamed into place only when all are complete,
//! and files of an earlier run into the same folder that this run does not write again are
//! removed, so the folder never mixes two runs or shows a half-written file under its name.
//!
//! The files of a run are listed in `run.json`'s `files` array; that list is what the next
//! run into the folder removes (only plain names of this folder, never anything else).

use crate::error::{Error, InputError, Result};
use std::path::{Path, PathBuf};
use tempfile::TempPath;

/// The manifest every run writes last.
pub const MANIFEST: &str = "run.json";

/// A prepared output folder and the files staged in it.
pub struct OutDir {
    dir: PathBuf,
    staged: Vec<(String, TempPath)>,
    /// Entries this run made by other means (the `frames/` folder).
    kept: Vec<String>,
}

/// A name that is a plain file name in the folder (no separators, not `.`/`..`).
pub fn is_plain_name(name: &str) -> bool {
    !name.is_empty()
        && name != "."
        && name != ".."
        && !name.contains(['/', '\\', '\0'])
        && Path::new(name).components().count() == 1
}

impl OutDir {
    /// Check that `dir` is (or can be made) a writable folder; `flag` names the argument.
    pub fn prepare(dir: &Path, flag: &str) -> std::result::Result<OutDir, InputError> {
        let place = format!("{flag} {}", dir.display());
        if dir.exists() && !dir.is_dir() {
            return Err(InputError::new(place, "exists and is not a folder"));
        }
        std::fs::create_dir_all(dir)
            .map_err(|e| InputError::new(&place, format!("cannot create the folder: {e}")))?;
        tempfile::Builder::new()
            .prefix(".washout-probe-")
            .tempfile_in(dir)
            .map_err(|e| InputError::new(&place, format!("the folder is not writable: {e}")))?;
        Ok(OutDir {
            dir: dir.to_path_buf(),
            staged: Vec::new(),
            kept: Vec::new(),
        })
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
        if self.staged.iter().any(|(n, _)| n == name) {
            return Err(Error::internal(format!("`{name}` is written twice")));
        }
        let file = tempfile::Builder::new()
            .prefix(".washout-")
            .suffix(&format!("-{name}"))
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

    /// Count `name` (already in the folder, written by this run) as one of this run's files.
    pub fn keep(&mut self, name: &str) {
        self.kept.push(name.to_string());
    }

    /// This run's files so far: the staged ones in order, then the kept ones.
    pub fn names(&self) -> Vec<String> {
        let staged = self.staged.iter().map(|(n, _)| n.clone());
        staged.chain(self.kept.iter().cloned()).collect()
    }

    /// Remove what an earlier run's manifest listed and this run does not write, then rename
    /// every staged file into place (the manifest, if staged, last). Returns the final paths.
    pub fn commit(self) -> Result<Vec<PathBuf>> {
        let names = self.names();
        for old in previous_files(&self.dir) {
            if !names.contains(&old) {
                let path = self.dir.join(&old);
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
        let mut staged = self.staged;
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

/// The plain names an earlier run's manifest in `dir` lists (none when there is none).
fn previous_files(dir: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(dir.join(MANIFEST)) else {
        return Vec::new();
    };
    let Ok(json) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Vec::new();
    };
    let listed = json.get("files").and_then(|f| f.as_array());
    let mut names: Vec<String> = listed
        .into_iter()
        .flatten()
        .filter_map(|v| v.as_str())
        .filter(|n| is_plain_name(n) && *n != MANIFEST)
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
                .filter(|n| is_plain_name(n))
                .map(String::from),
        );
    }
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staged_files_appear_only_on_commit_and_stale_ones_go() {
        let dir = tempfile::tempdir().unwrap();
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        out.write("a.csv", b"1").unwrap();
        out.write("run.json", br#"{"files": ["a.csv", "b.csv"]}"#)
            .unwrap();
        assert!(!dir.path().join("a.csv").exists());
        out.write("b.csv", b"2").unwrap();
        out.commit().unwrap();
        assert!(dir.path().join("b.csv").exists());
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        out.write("a.csv", b"3").unwrap();
        out.write("run.json", br#"{"files": ["a.csv"]}"#).unwrap();
        out.commit().unwrap();
        assert!(!dir.path().join("b.csv").exists());
        assert_eq!(std::fs::read(dir.path().join("a.csv")).unwrap(), b"3");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().flatten().collect();
        assert_eq!(left.len(), 2, "{left:?}");
    }

    #[test]
    fn an_abandoned_stage_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let mut out = OutDir::prepare(dir.path(), "--out").unwrap();
        out.write("a.csv", b"1").unwrap();
        drop(out);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_file_is_not_a_folder() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("f");
        std::fs::write(&file, "x").unwrap();
        let e = OutDir::prepare(&file, "--out").err().unwrap();
        assert!(e.to_string().contains("not a folder"), "{e}");
        assert!(!is_plain_name("../x") && !is_plain_name("..") && is_plain_name("x.csv"));
    }
}
