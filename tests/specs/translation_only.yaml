# A head that only translates: no angle enters the equations, so the emitted sine and cosine
# helpers go unused (`sin_cos` had drawn a dead-code warning, an error under -D warnings:
# helper-72). tests/tests/generated_code.rs compiles its emitted file with warnings denied.
name: translation_only
units: SI
gravity: {magnitude: g}
parameters:
  g: 9.81
  m_H: 2.0
  I: 0.01
  b_z: {value: 1, unit: N s/m}
head:
  dofs:
    - {coordinate: z, motion: z, damping: b_z}
  mass: m_H
  com: [0, 0, 0.1]
  inertia: [I, I, I]
gyroscopes: []
