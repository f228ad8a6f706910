# A 3-DOF head and one crown gyroscope whose head and cage inertias are
# given as full tensors about their COMs, as a CAD tool exports them,
# instead of principal moments with rotated axes. The head's tensor has the
# x-z product of a head whose principal axes tilt in the sagittal plane; the
# cage's tensor is given as rows, its products as the tensor's own entries
# (I_xy = -integral of x y dm). Used by the oracle tests and as the
# example of docs/spec.md's Inertia section.
name: cad_tensor
description: 3-DOF head and a crown gyroscope with CAD inertia tensors (products of inertia)
units: {length: mm, mass: g, angle: deg}
gravity: {magnitude: g, direction: -z}
parameters:
  g: {value: 9.81, unit: m/s^2}
  m_H: 2384.53
  x_H: 8
  z_H: 95
  I_Hxx: {value: 6146383.34, unit: g mm^2}
  I_Hyy: {value: 9719428.66, unit: g mm^2}
  I_Hzz: {value: 8123580.47, unit: g mm^2}
  I_Hxz: {value: -512034.9, unit: g mm^2}
  z_G: 175
  c_G: 9.5
  m_G: 113.60
  I_Gxx: {value: 142392.58, unit: g mm^2}
  I_Gyy: {value: 68809.34, unit: g mm^2}
  I_Gzz: {value: 87013.14, unit: g mm^2}
  I_Gxy: {value: 2105.77, unit: g mm^2}
  I_Gyz: {value: -4310.02, unit: g mm^2}
  c_W: 8.08
  m_W: 55.47
  I_Wxx: {value: 19582.42, unit: g mm^2}
  I_Wzz: {value: 13835.29, unit: g mm^2}
  b_alpha: {value: 0.001, unit: N m s/rad}
head:
  dofs:
    - {coordinate: psi, motion: yaw}
    - {coordinate: theta, motion: pitch}
    - {coordinate: phi, motion: roll}
  mass: m_H
  com: [x_H, 0, z_H]
  inertia: {xx: I_Hxx, yy: I_Hyy, zz: I_Hzz, xz: I_Hxz}
gyroscopes:
  - name: crown
    mount: {position: [0, 0, z_G]}
    gimbal: {coordinate: alpha, axis: y, damping: b_alpha, limits: [-30, 30]}
    spin: {coordinate: gamma, axis: z, speed: {value: 11400, unit: rpm}}
    cage:
      mass: m_G
      com: [0, 0, -c_G]
      inertia:
        - [I_Gxx, I_Gxy, 0]
        - [I_Gxy, I_Gyy, I_Gyz]
        - [0, I_Gyz, I_Gzz]
    wheel: {mass: m_W, com: [0, 0, c_W], inertia: [I_Wxx, I_Wxx, I_Wzz]}
