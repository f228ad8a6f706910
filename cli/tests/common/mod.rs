//! Helpers shared by the `gyrodyn` binary's integration tests: run the binary
//! from the workspace root, read its output, make scratch files.

#![allow(dead_code)] // each test file uses its own subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root (the binary runs from here, as the README does).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Runs `gyrodyn ARGS` from the workspace root and waits for it.
pub fn gyrodyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gyrodyn")).args(args).current_dir(root()).output().expect("runs gyrodyn")
}

/// The process's standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The process's standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh, empty scratch directory `gyrodyn-<prefix>-<name>-<pid>` in the temp dir.
pub fn tmpdir(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gyrodyn-{prefix}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> String {
    p.display().to_string()
}
