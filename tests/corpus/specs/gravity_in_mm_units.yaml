# defect: a mm-g-s file with gravity typed in m/s^2 (9.81 mm/s^2) and a wheel mass typed in kg (0.055 g) warn; the negative damping is the error
units: mm-g-s
gravity: {magnitude: g}
parameters:
  g: 9.81
  m_H: 2400
  z_H: 100
  I_H: 10000000
  m_G: 110
  I_G: 100000
  m_W: 0.055
  I_Wt: 20000
  I_Ws: 14000
  z_G: 180
head:
  dofs:
    - {coordinate: phi, motion: roll}
  mass: m_H
  com: [0, 0, z_H]
  inertia: [I_H, I_H, I_H]
gyroscopes:
  - name: crown
    mount: {position: [0, 0, z_G]}
    gimbal: {coordinate: alpha, axis: y, damping: -0.01}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: m_G, inertia: [I_G, I_G, I_G]}
    wheel: {mass: m_W, inertia: [I_Wt, I_Wt, I_Ws]}
