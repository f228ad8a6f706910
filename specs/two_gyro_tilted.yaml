# Two gyroscopes on a 2-DOF head (pitch and roll), one of them on a tilted
# mount: the right-side gyroscope's mount is rotated by the angle parameter
# `tilt_R` about the head's x axis and then by 90 degrees about z, so its
# gimbal axis is oblique to every head axis. Used by the oracle tests.
name: two_gyro_tilted
description: 2-DOF head (pitch, roll) with a crown gyroscope and a tilted right-side gyroscope
units: SI
gravity: {magnitude: g, direction: -z}
parameters:
  g: 9.81
  m_H: 2.4
  x_H: 0.01
  y_H: -0.004
  z_H: 0.09
  I_Hxx: 0.0061
  I_Hyy: 0.0097
  I_Hzz: 0.0081
  b_theta: 0.02
  b_phi: 0.015
  # crown gyroscope
  x_C: 0.005
  y_C: 0.002
  z_C: 0.17
  m_GC: 0.11
  I_GCxx: 0.00014
  I_GCyy: 0.00007
  I_GCzz: 0.00009
  m_WC: 0.055
  I_WCxx: 0.0000196
  I_WCzz: 0.0000138
  d_WC: 0.012
  b_aC: 0.001
  # right gyroscope
  x_R: 0.01
  y_R: -0.08
  z_R: 0.11
  tilt_R: {value: 25, unit: deg, note: "mount tilt about the head x axis"}
  m_GR: 0.09
  I_GRxx: 0.00011
  I_GRyy: 0.00006
  I_GRzz: 0.00008
  c_GR: 0.006
  m_WR: 0.05
  I_WRxx: 0.000017
  I_WRzz: 0.000012
head:
  dofs:
    - {coordinate: theta, motion: pitch, damping: b_theta}
    - {coordinate: phi, motion: roll, damping: b_phi}
  mass: m_H
  com: [x_H, y_H, z_H]
  inertia: [I_Hxx, I_Hyy, I_Hzz]
gyroscopes:
  - name: crown
    mount: {position: [x_C, y_C, z_C]}
    gimbal: {coordinate: alpha_C, axis: y, damping: b_aC}
    spin: {coordinate: gamma_C, axis: z}
    cage: {mass: m_GC, com: [0, 0, 0], inertia: [I_GCxx, I_GCyy, I_GCzz]}
    wheel: {mass: m_WC, com: [0, 0, d_WC], inertia: [I_WCxx, I_WCxx, I_WCzz]}
  - name: right
    mount:
      position: [x_R, y_R, z_R]
      rotation: [{axis: x, angle: tilt_R}, {axis: z, angle: 90deg}]
    gimbal: {coordinate: alpha_R, axis: y}
    spin: {coordinate: gamma_R, axis: z}
    cage: {mass: m_GR, com: [0, 0, -c_GR], inertia: [I_GRxx, I_GRyy, I_GRzz]}
    wheel: {mass: m_WR, inertia: [I_WRxx, I_WRxx, I_WRzz]}
