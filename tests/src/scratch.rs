//! Scratch directories for tests that write files.
//!
//! A [`Scratch`] is a fresh, empty directory `gyrodyn-<label>-XXXXXX` in the system's temp
//! directory (the suffix random, so tests running in parallel, or two runs of the suite at once,
//! never share one). It is removed with everything in it when the value is dropped, at the end
//! of the test that made it: a run of the suite leaves nothing behind (it had left about 150
//! directories, some with copies of the thesis recordings, in the temp directory per run). When
//! the test fails, it is kept instead and its path printed, to look at what the test wrote.
//!
//! It dereferences to its [`Path`], so `dir.join(name)` and `&dir` where a `&Path` is wanted
//! work as they do on a path. Keep it alive for as long as its files are used: bind it with
//! `let`, and hold it in any struct that hands out paths inside it.

use std::ops::Deref;
use std::path::{Path, PathBuf};

/// A scratch directory, removed when dropped unless the test is failing (see the module docs).
#[derive(Debug)]
pub struct Scratch {
    dir: tempfile::TempDir,
}

impl Scratch {
    /// A fresh, empty directory `gyrodyn-<label>-XXXXXX` in the temp directory.
    ///
    /// # Panics
    /// If the directory cannot be created (a test has nowhere to write).
    pub fn new(label: &str) -> Scratch {
        let dir = tempfile::Builder::new()
            .prefix(&format!("gyrodyn-{label}-"))
            .tempdir()
            .unwrap_or_else(|e| panic!("cannot create a scratch directory for {label}: {e}"));
        Scratch { dir }
    }

    /// The directory's path.
    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Writes `contents` to the file `name` in the directory and returns its path.
    ///
    /// # Panics
    /// If the file cannot be written.
    pub fn file(&self, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
        let p = self.path().join(name);
        std::fs::write(&p, contents).unwrap_or_else(|e| panic!("cannot write {}: {e}", p.display()));
        p
    }
}

impl Deref for Scratch {
    type Target = Path;

    fn deref(&self) -> &Path {
        self.path()
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        self.path()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.dir.disable_cleanup(true);
            eprintln!("the failing test's scratch directory is kept: {}", self.path().display());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Scratch;

    #[test]
    fn a_scratch_directory_is_removed_when_dropped_and_kept_when_its_test_fails() {
        let (a, b) = (Scratch::new("scratch-self-test"), Scratch::new("scratch-self-test"));
        assert_ne!(a.path(), b.path(), "two scratch directories of one label are distinct");
        let file = a.file("x.txt", "hello");
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "hello");
        assert!(
            file.starts_with(&*a) && a.file_name().unwrap().to_string_lossy().starts_with("gyrodyn-scratch-self-test-")
        );
        let kept_path = a.to_path_buf();
        drop(a);
        assert!(!kept_path.exists(), "dropped: removed with its file");
        // Dropped while its thread panics (a failing test): kept.
        let failing = std::thread::spawn(|| {
            let d = Scratch::new("scratch-self-test-failing");
            d.file("evidence.txt", "kept");
            std::panic::panic_any(d.to_path_buf());
        });
        let path = *failing.join().unwrap_err().downcast::<std::path::PathBuf>().unwrap();
        assert!(path.join("evidence.txt").exists(), "kept for inspection: {}", path.display());
        std::fs::remove_dir_all(&path).unwrap();
        drop(b);
    }
}
