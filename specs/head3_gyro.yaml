# One crown gyroscope on a 3-DOF head: yaw, pitch, roll in the z-y'-x''
# order. The cage and wheel COMs are offset from the gimbal pivot, so the
# precession angle enters the potential energy. Used by the oracle tests.
name: head3_gyro
description: 3-DOF head (yaw, pitch, roll) with one crown gyroscope, offset COMs
units: {length: mm, mass: g, angle: deg}
gravity: {magnitude: g, direction: -z}
parameters:
  g: {value: 9.81, unit: m/s^2}
  m_H: 2384.53
  x_H: 8
  y_H: 0
  z_H: 95
  I_Hxx: {value: 6146383.34, unit: g mm^2}
  I_Hyy: {value: 9719428.66, unit: g mm^2}
  I_Hzz: {value: 8123580.47, unit: g mm^2}
  x_G: 0
  y_G: 0
  z_G: 175
  c_G: 9.5
  m_G: 113.60
  I_Gxx: {value: 142392.58, unit: g mm^2}
  I_Gyy: {value: 68809.34, unit: g mm^2}
  I_Gzz: {value: 87013.14, unit: g mm^2}
  c_W: 8.08
  m_W: 55.47
  I_Wxx: {value: 19582.42, unit: g mm^2}
  I_Wzz: {value: 13835.29, unit: g mm^2}
  b_psi: {value: 0.01, unit: N m s/rad}
  b_theta: {value: 0.02, unit: N m s/rad}
  b_phi: {value: 0.03, unit: N m s/rad}
  b_alpha: {value: 0.001, unit: N m s/rad}
head:
  dofs:
    - {coordinate: psi, motion: yaw, damping: b_psi}
    - {coordinate: theta, motion: pitch, damping: b_theta}
    - {coordinate: phi, motion: roll, damping: b_phi}
  mass: m_H
  com: [x_H, y_H, z_H]
  inertia: [I_Hxx, I_Hyy, I_Hzz]
gyroscopes:
  - name: crown
    mount: {position: [x_G, y_G, z_G]}
    gimbal: {coordinate: alpha, axis: y, damping: b_alpha, limits: [-30, 30]}
    spin: {coordinate: gamma, axis: z, speed: {value: 11400, unit: rpm}}
    cage: {mass: m_G, com: [0, 0, -c_G], inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, com: [0, 0, c_W], inertia: [I_Wxx, I_Wxx, I_Wzz]}
