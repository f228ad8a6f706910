//! A user crate: derive the single-gyroscope equations at compile time and
//! evaluate them. Run with `cargo run -p gyrodyn-example-user`.

/// The thesis's prototype. The path is relative to this crate's Cargo.toml;
/// cargo rebuilds this crate whenever the YAML changes.
mod prototype {
    gyrodyn_codegen::derive!("../../specs/single_gyro.yaml");
}

fn main() {
    use prototype::{COORDINATES, DOF, Model, Params};

    // The spec's values, with the head's COM height changed to 8 cm.
    let model = Model::new(Params { z_H: 0.08, ..Params::default() });

    // Head tilted 10 degrees, flexing at 0.5 rad/s; gimbal at 5 degrees,
    // precessing at 1 rad/s; wheel at 11,400 rpm; no accelerations.
    let q = [10f64.to_radians(), 5f64.to_radians(), 0.0];
    let qd = [0.5, 1.0, 11_400.0 * std::f64::consts::TAU / 60.0];
    let qdd = [0.0; DOF];

    let tau = model.inverse_dynamics(&q, &qd, &qdd);
    for (name, t) in COORDINATES.iter().zip(tau) {
        println!("tau_{name:<6} = {t:+.6} N m");
    }
    // The same split by physics: M(q) qdd + h(q, qd).
    let h = model.bias_forces(&q, &qd);
    println!("neck torque from gyroscopic and gravity terms: {:+.6} N m", h[0]);
    // And back: the accelerations these torques produce.
    let back = model.forward_dynamics(&q, &qd, &tau);
    println!("forward_dynamics recovers qdd = {back:?}");
}
