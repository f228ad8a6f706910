# A head on a moving trunk: the neck pivot translates along N's x, y and z
# (prismatic DOFs), then the head pitches and rolls, carrying one gyroscope
# on the back of the head whose gimbal axis is the head's x axis. Used by the
# oracle tests for prismatic coordinates.
name: trunk_translation
description: neck pivot translating in x, y, z; head pitch and roll; one gyroscope
units: SI
gravity: {magnitude: g, direction: -z}
parameters:
  g: 9.81
  m_H: 2.4
  x_H: 0.006
  y_H: 0.003
  z_H: 0.1
  I_Hxx: 0.0061
  I_Hyy: 0.0097
  I_Hzz: 0.0081
  b_x: {value: 1.5, unit: N s/m}
  b_z: {value: 2.5, unit: N s/m}
  x_G: -0.03
  y_G: 0.01
  z_G: 0.16
  m_G: 0.11
  I_Gxx: 0.00014
  I_Gyy: 0.00007
  I_Gzz: 0.00009
  m_W: 0.055
  I_Wxx: 0.0000196
  I_Wzz: 0.0000138
  e_W: 0.004
head:
  dofs:
    - {coordinate: x, motion: x, damping: b_x}
    - {coordinate: y, motion: y}
    - {coordinate: z, motion: z, damping: b_z}
    - {coordinate: theta, motion: pitch}
    - {coordinate: phi, motion: roll}
  mass: m_H
  com: [x_H, y_H, z_H]
  inertia: [I_Hxx, I_Hyy, I_Hzz]
gyroscopes:
  - name: back
    mount: {position: [x_G, y_G, z_G]}
    gimbal: {coordinate: alpha, axis: x}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, com: [e_W, 0, 0], inertia: [I_Wxx, I_Wxx, I_Wzz]}
