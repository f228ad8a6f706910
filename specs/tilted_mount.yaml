# A gyroscope whose gimbal axis is not aligned with any head axis: the
# single_gyro.yaml crown unit with its mount tilted by `tilt` (20 degrees)
# about the head's x axis and then turned by `turn` (30 degrees) about the
# tilted z axis, on a head with pitch and roll. Both angles are parameters,
# so their sines and cosines appear exactly in the equations
# (sin(tilt), cos(tilt), ...) and can be swept when sizing a prototype.
#
# (Below: the header of single_gyro.yaml.)
# The thesis's Section 4.2 system: one lateral-flexion DOF of the head and one
# single-gimbal gyroscope on the crown (Devos 2024, Fig. 4.1b, Eq. 4.146).
#
# Frames: N at the neck pivot (x forward... the lateral-flexion axis, z up);
# the head frame H coincides with N at phi = 0. The cage precesses by alpha
# about the head's y axis; the wheel spins by gamma about the cage's z axis.
# As in the thesis, the cage and wheel COMs sit on the precession axis at the
# same point (x_G, y_G, z_G) — see single_gyro_offset.yaml for the measured
# 17.6 mm separation. Numbers are the prototype's (Chapter 5), in mm-g-s.
name: tilted_mount
description: 2-DOF head (pitch, roll) with one gyroscope on a mount tilted 20 deg and turned 30 deg
units: {length: mm, mass: g, angle: deg}

gravity: {magnitude: g, direction: -z}

parameters:
  # Head: 3D-printed skull, mass and inertia from the thesis (Chapter 5).
  m_H: {value: 2384.53, note: "head (skull model) mass"}
  x_H: {value: 0, estimate: true, note: "head COM from the neck pivot along N x; thesis Sec. 3.1.3 assumes 0"}
  y_H: {value: 0, estimate: true, note: "head COM along N y; midsagittal symmetry gives 0"}
  z_H: {value: 100, estimate: true, note: "head COM height above the pivot: NOT PUBLISHED, estimate (eq. 3.20 order of magnitude)"}
  I_Hxx: {value: 6146383.34, unit: g mm^2}
  I_Hyy: {value: 9719428.66, unit: g mm^2}
  I_Hzz: {value: 8123580.47, unit: g mm^2}
  # Cage (gimbal) and wheel (rotor).
  m_G: {value: 113.60, note: "cage mass incl. motor stator and sensor arms"}
  x_G: {value: 0, estimate: true, note: "gimbal pivot from the neck pivot along N x: NOT PUBLISHED, estimate"}
  y_G: {value: 0, estimate: true, note: "gimbal pivot along N y: NOT PUBLISHED, estimate"}
  z_G: {value: 180, estimate: true, note: "gimbal pivot height above the neck pivot: NOT PUBLISHED, estimate (crown mount)"}
  I_Gxx: {value: 142392.58, unit: g mm^2}
  I_Gyy: {value: 68809.34, unit: g mm^2}
  I_Gzz: {value: 87013.14, unit: g mm^2}
  m_W: {value: 55.47, note: "wheel (rotor) mass"}
  I_Wxx: {value: 19582.42, unit: g mm^2, note: "transverse moment (I_Wyy = I_Wxx, symmetric rotor)"}
  I_Wzz: {value: 13835.29, unit: g mm^2, note: "polar moment about the spin axis"}
  g: {value: 9.81, unit: m/s^2}
  # Damping was not measured; zero keeps the thesis's R = 0.
  tilt: {value: 20, note: "mount tilt about the head x axis"}
  turn: {value: 30, note: "mount turn about the tilted z axis"}
  b_theta: {value: 0, unit: N m s/rad, estimate: true}
  b_phi: {value: 0, unit: N m s/rad, estimate: true}
  b_alpha: {value: 0, unit: N m s/rad, estimate: true}
  b_gamma: {value: 0, unit: N m s/rad, estimate: true}

head:
  dofs:
    - {coordinate: theta, motion: pitch, damping: b_theta, limits: [-70, 90]}
    - {coordinate: phi, motion: roll, damping: b_phi, limits: [-45, 45]}
  mass: m_H
  com: [x_H, y_H, z_H]
  inertia: [I_Hxx, I_Hyy, I_Hzz]

gyroscopes:
  - name: crown
    mount:
      position: [x_G, y_G, z_G]
      rotation: [{axis: x, angle: tilt}, {axis: z, angle: turn}]
    gimbal: {coordinate: alpha, axis: y, damping: b_alpha, limits: [-30, 30]}
    spin: {coordinate: gamma, axis: z, damping: b_gamma, speed: {value: 11400, unit: rpm}}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
