//! Shared by the rig tests of `gyrodyn-replay` and of the CLI (included with `#[path]`): the
//! file headers of the NDI Aurora and ATI exports, the inverse of the readers' angle and time
//! conventions for writing synthetic recordings, and the published recordings' location.

use nalgebra::{Matrix3, Vector3};
use std::path::{Path, PathBuf};

/// Header of an Aurora export.
pub const AURORA_HEADER: &str = "Time,s1Rz,s1Ry,s1Rx,s1Tx,s1Ty,s1Tz,s2Rz,s2Ry,s2Rx,s2Tx,s2Ty,s2Tz";
/// Header of an ATI export.
pub const ATI_HEADER: &str = "Time,Fx,Fy,Fz,Mx,My,Mz";

/// A rotation matrix whose third column is `u`.
pub fn frame_with_axis(u: &Vector3<f64>) -> Matrix3<f64> {
    let z = u.normalize();
    let a = if z.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let x = (a - z * z.dot(&a)).normalize();
    let y = z.cross(&x);
    Matrix3::from_columns(&[x, y, z])
}

/// ZYX Euler angles (deg) of `r = Rz Ry Rx`.
pub fn euler_of(r: &Matrix3<f64>) -> (f64, f64, f64) {
    let b = (-r[(2, 0)]).asin();
    let c = r[(2, 1)].atan2(r[(2, 2)]);
    let a = r[(1, 0)].atan2(r[(0, 0)]);
    (a.to_degrees(), b.to_degrees(), c.to_degrees())
}

/// `t` seconds as `hh:mm:ss.f...` with `decimals` decimals.
pub fn hms(t: f64, decimals: usize) -> String {
    let h = (t / 3600.0).floor();
    let m = ((t - h * 3600.0) / 60.0).floor();
    let sec = t - h * 3600.0 - m * 60.0;
    format!("{:02}:{:02}:{:0w$.p$}", h as u32, m as u32, sec, w = decimals + 3, p = decimals)
}

/// The environment variable naming the published thesis recordings' directory.
pub const THESIS_DATA_VAR: &str = "GYRODYN_THESIS_DATA";

/// The published thesis recordings: the directory in `GYRODYN_THESIS_DATA` (unless empty; it must hold them:
/// a wrong path fails the test instead of skipping it), else `../shared/thesis-data` next to the
/// workspace at `workspace_root`, else `None` with a message (tests that need them then skip).
pub fn thesis_data(workspace_root: &Path) -> Option<PathBuf> {
    let has_data = |d: &Path| d.join("aurora-exp1-1-raw-a.csv").is_file();
    if let Some(d) = std::env::var_os(THESIS_DATA_VAR).filter(|v| !v.is_empty()).map(PathBuf::from) {
        assert!(has_data(&d), "{THESIS_DATA_VAR}={} holds no aurora-exp1-1-raw-a.csv", d.display());
        return Some(d);
    }
    let d = workspace_root.join("../shared/thesis-data");
    if has_data(&d) {
        Some(d)
    } else {
        eprintln!("skipping: thesis data not found at {} (set {THESIS_DATA_VAR} to its directory)", d.display());
        None
    }
}
