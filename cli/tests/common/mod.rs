//! Helpers shared by the `gyrodyn` binary's integration tests: run the binary
//! from the workspace root, read its output, make scratch files.

#![allow(dead_code)] // each test file uses its own subset

pub use gyrodyn_tests::scratch::Scratch;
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

/// A fresh, empty scratch directory `gyrodyn-<prefix>-<name>-XXXXXX` in the temp dir, removed
/// when the value is dropped (kept if the test fails): bind it for as long as its files are used.
pub fn tmpdir(prefix: &str, name: &str) -> Scratch {
    Scratch::new(&format!("{prefix}-{name}"))
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> String {
    p.display().to_string()
}

/// A CSV the binary wrote: its header and its rows as numbers.
pub struct Csv {
    /// The column names.
    pub head: Vec<String>,
    /// One row of numbers per line after the header.
    pub rows: Vec<Vec<f64>>,
}

impl Csv {
    /// Parses the text (every cell a number; an empty cell, nothing to report, reads as NaN).
    pub fn parse(text: &str) -> Csv {
        let mut lines = text.lines();
        let head = lines.next().expect("a header").split(',').map(str::to_string).collect();
        let cell = |x: &str| if x.is_empty() { f64::NAN } else { x.parse().expect("a number") };
        let rows = lines.map(|l| l.split(',').map(cell).collect()).collect();
        Csv { head, rows }
    }

    /// The index of column `name`.
    pub fn index(&self, name: &str) -> usize {
        self.head.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"))
    }

    /// Column `name`, every row.
    pub fn col(&self, name: &str) -> Vec<f64> {
        let j = self.index(name);
        self.rows.iter().map(|r| r[j]).collect()
    }

    /// Row `r`'s values of the columns `<name><suffix>` for each of `names` (`suffix` "",
    /// "_dot", "_ddot": a state's positions, rates, accelerations).
    pub fn pick(&self, r: usize, names: &[&str], suffix: &str) -> Vec<f64> {
        names.iter().map(|n| self.rows[r][self.index(&format!("{n}{suffix}"))]).collect()
    }
}

/// The head roll the passive-gimbal tests prescribe: `amplitude sin(pi t)` (0.5 Hz), its rate
/// and its acceleration.
pub fn head_roll(amplitude: f64, t: f64) -> (f64, f64, f64) {
    let w = std::f64::consts::PI;
    (amplitude * (w * t).sin(), amplitude * w * (w * t).cos(), -amplitude * w * w * (w * t).sin())
}

/// `head_roll` as a motion file's text: `rows` samples 2 ms apart, `time,phi,phi_dot,phi_ddot`,
/// and with `wheel_stopped` a wheel at rest (`gamma`, `gamma_dot`, `gamma_ddot` all zero).
pub fn head_roll_text(amplitude: f64, rows: usize, wheel_stopped: bool) -> String {
    let mut csv = String::from("time,phi,phi_dot,phi_ddot");
    csv += if wheel_stopped { ",gamma,gamma_dot,gamma_ddot\n" } else { "\n" };
    for i in 0..rows {
        let t = i as f64 * 0.002;
        let (p, pd, pdd) = head_roll(amplitude, t);
        csv += &format!("{t:.3},{p:.15e},{pd:.15e},{pdd:.15e}");
        csv += if wheel_stopped { ",0,0,0\n" } else { "\n" };
    }
    csv
}
