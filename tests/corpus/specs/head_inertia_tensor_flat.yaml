# defect: an inertia tensor written as six values in a row, whose order is not certain
gravity: {magnitude: g}
parameters:
  g: 9.81
  m_H: 2.4
  z_H: 0.1
  I_H: 0.01
  m_G: 0.11
  I_G: 0.0001
  m_W: 0.055
  I_Wt: 0.00002
  I_Ws: 0.000014
  z_G: 0.18
head:
  dofs:
    - {coordinate: phi, motion: roll}
  mass: m_H
  com: [0, 0, z_H]
  inertia: [I_H, I_H, I_H, 0, 0.001, 0]
gyroscopes:
  - name: crown
    mount: {position: [0, 0, z_G]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: m_G, inertia: [I_G, I_G, I_G]}
    wheel: {mass: m_W, inertia: [I_Wt, I_Wt, I_Ws]}
