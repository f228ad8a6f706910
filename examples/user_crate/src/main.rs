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

    // Head tilted 10 degrees, flexing at 0.5 rad/s and slowing at 2 rad/s^2;
    // gimbal at 5 degrees, precessing at 1 rad/s; wheel at a steady 11,400 rpm.
    let q = [10f64.to_radians(), 5f64.to_radians(), 0.0];
    let qd = [0.5, 1.0, 11_400.0 * std::f64::consts::TAU / 60.0];
    let qdd: [f64; DOF] = [-2.0, 0.0, 0.0];

    let tau = model.inverse_dynamics(&q, &qd, &qdd);
    for (name, t) in COORDINATES.iter().zip(tau) {
        println!("tau_{name:<6} = {t:+.6} N m");
    }
    // The same split by physics: M(q) qdd + h(q, qd).
    let h = model.bias_forces(&q, &qd);
    println!("neck torque from gyroscopic and gravity terms: {:+.6} N m", h[0]);
    println!("and from the head's deceleration, M(q) qdd: {:+.6} N m", tau[0] - h[0]);
    // And back: the accelerations these torques produce.
    let back = model.forward_dynamics(&q, &qd, &tau);
    let off = back.iter().zip(&qdd).map(|(b, a)| (b - a).abs()).fold(0.0, f64::max);
    println!("forward_dynamics recovers qdd = {qdd:?} to {off:.1e} rad/s^2");
}
