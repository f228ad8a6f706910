# A head mass written as two terms 10^400 apart (1e200*m_a + 1e-200*m_b = 2 kg): every torque's
# coefficient is a double, but the parameter group the regressor names (10^400*m_a + m_b) is
# none, so the emitter writes the constants that would use it out (they had been
# `f64::NAN * p.m_a + p.m_b`, NaN at every state: helper-72). tests/tests/generated_code.rs
# checks its derive!() against the symbolic equations.
name: wide_group
units: SI
gravity: {magnitude: g}
parameters: {g: 9.81, m_a: 1e-200, m_b: 1e200, I: 0.01, z_H: 0.1}
head:
  dofs:
    - {coordinate: z, motion: z}
    - {coordinate: phi, motion: roll}
  mass: "1e200*m_a + 1e-200*m_b"
  com: [0, 0, z_H]
  inertia: [I, I, I]
gyroscopes: []
