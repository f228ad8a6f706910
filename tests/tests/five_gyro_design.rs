//! The five-gyroscope layout's design claim, checked on the derived
//! equations: at zero head and gimbal angles, the gyroscopic coupling of
//! gyroscope j into the head, d^2 tau_head / d alpha_j_dot d gamma_j_dot, is
//! about roll for the crown, pitch for the forehead and back units and yaw
//! for the side units — so together they resist every head rotation.

use gyrodyn_deriver::poly::{Var, VarKind};
use gyrodyn_deriver::{Limits, derive_file};
use std::path::Path;

#[test]
fn each_gyroscope_resists_the_head_rotation_it_was_placed_for() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/five_gyro.yaml");
    let out = derive_file(&spec, &Limits::default()).unwrap();
    let m = &out.derivation.model;
    let params = m.param_values();
    // Zero angles: sin = 0, cos = 1.
    let at_zero = |v: Var| match v.kind() {
        VarKind::Param => params[v.index()],
        VarKind::Sin | VarKind::SinConst => 0.0,
        _ => 1.0,
    };
    let head = ["psi", "theta", "phi"];
    // (gyroscope, head coordinate it resists, sign of g x s along that axis): docs/layouts.md's
    // table; the paired units' opposite signs are what cancels their net cross-coupling.
    let expect = [("C", "phi", 1.0), ("F", "theta", -1.0), ("B", "theta", 1.0), ("L", "psi", 1.0), ("R", "psi", -1.0)];
    let i_wzz = params[m.param_index("I_Wzz").unwrap()];
    println!("coupling (N m s^2) at zero angles, rows: gyroscope, columns: yaw, pitch, roll");
    for (g, axis, sign) in expect {
        let a = m.coord_index(&format!("alpha_{g}")).unwrap();
        let s = m.coord_index(&format!("gamma_{g}")).unwrap();
        let row: Vec<f64> = head
            .iter()
            .map(|h| {
                out.derivation.tau[m.coord_index(h).unwrap()].partial(Var::vel(a)).partial(Var::vel(s)).eval(&at_zero)
            })
            .collect();
        println!("  {g}: {:?}", row.iter().map(|c| format!("{c:+.3e}")).collect::<Vec<_>>());
        for (h, c) in head.iter().zip(&row) {
            if *h == axis {
                assert!((c - sign * i_wzz).abs() < 1e-12 * i_wzz, "gyroscope {g} into {h}: {c}, expected {sign} I_Wzz");
            } else {
                assert!(c.abs() < 1e-15, "gyroscope {g} must not couple into {h}: {c}");
            }
        }
    }
}
