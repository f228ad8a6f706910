# The single-gyroscope system of single_gyro.yaml with the cage and wheel COMs
# where the prototype's CAD puts them (thesis Sec. 5.3.1, eqs. 5.12 and 5.23):
# measured from the cage's sensor landmark, the cage COM is at
# (-0.08, -164.00, -46.54) mm and the wheel COM at (-0.08, -164.00, -28.96) mm,
# so the wheel sits d_GW = 17.58 mm above the cage COM along the cage's z axis.
# Where the precession axis passes was not published: c_G (the cage COM's
# distance below the axis) is an estimate. With any COM off the axis, the
# precession angle alpha enters the potential energy — gravity acts on the
# gimbal — which the thesis's co-located model leaves out.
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
name: single_gyro_offset
description: single_gyro with the prototype's separate cage and wheel COMs (17.58 mm apart)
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
  c_G: {value: 5, estimate: true, note: "cage COM below the precession axis: NOT PUBLISHED, estimate"}
  d_GW: {value: 17.58, note: "wheel COM above the cage COM (CAD: -28.96 - (-46.54) mm)"}
  m_W: {value: 55.47, note: "wheel (rotor) mass"}
  I_Wxx: {value: 19582.42, unit: g mm^2, note: "transverse moment (I_Wyy = I_Wxx, symmetric rotor)"}
  I_Wzz: {value: 13835.29, unit: g mm^2, note: "polar moment about the spin axis"}
  g: {value: 9.81, unit: m/s^2}
  # Damping was not measured; zero keeps the thesis's R = 0.
  b_phi: {value: 0, unit: N m s/rad, estimate: true}
  b_alpha: {value: 0, unit: N m s/rad, estimate: true}
  b_gamma: {value: 0, unit: N m s/rad, estimate: true}

head:
  dofs:
    - {coordinate: phi, motion: roll, damping: b_phi, limits: [-45, 45]}
  mass: m_H
  com: [x_H, y_H, z_H]
  inertia: [I_Hxx, I_Hyy, I_Hzz]

gyroscopes:
  - name: crown
    mount:
      position: [x_G, y_G, z_G]
    gimbal: {coordinate: alpha, axis: y, damping: b_alpha, limits: [-30, 30]}
    spin: {coordinate: gamma, axis: z, damping: b_gamma, speed: {value: 11400, unit: rpm}}
    cage: {mass: m_G, com: [0, 0, -c_G], inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, com: [0, 0, d_GW - c_G], inertia: [I_Wxx, I_Wxx, I_Wzz]}
