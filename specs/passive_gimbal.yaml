# A passive gimbal on a compliant neck: the single_gyro.yaml crown unit whose
# cage is held by a torsional return spring and a damper (no gimbal motor), on
# a head whose lateral flexion is resisted by the neck's passive stiffness.
# The neck's spring is at rest with the head upright; the cage's at alpha_0
# (upright, 0, as given: a preloaded cage is a sweep of alpha_0 away). Each
# adds k*(q - rest) to tau_q. This is the layout to size with
# `gyrodyn replay specs/passive_gimbal.yaml --motion head.csv --free alpha`:
# the head's motion prescribed, the cage's swing integrated from the springs,
# the damper and the gyroscopic torque.
#
# Spring and damper (estimates, not measured): the gyroscopic torque on the
# cage is I_Wzz*cos(alpha)*phi_dot*gamma_dot, about 0.017 N m per rad/s of head
# rate at 11,400 rpm; k_alpha = 0.03 N m/rad lets a 1 rad/s head swing
# deflect the cage by about 30 degrees (the limit). With the cage's moment
# a5 = I_Gyy + I_Wxx = 8.8e-5 kg m^2 the spring gives an 18 rad/s (2.9 Hz)
# natural frequency, and b_alpha = 0.002 N m s/rad damps it at 0.6 of
# critical. The head's COM sits above the pivot, so gravity pulls it over with
# a3 = 2.6 N m/rad (the equations' a3*sin(phi)): the neck's stiffness k_phi
# must exceed that for the upright head to be stable.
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
name: passive_gimbal
description: One-DOF head on a compliant neck with one crown gyroscope on a spring-centred, damped (passive) gimbal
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
  # Neck and gimbal compliance (estimates; see the header).
  k_phi: {value: 5, unit: N m/rad, estimate: true, note: "neck's passive lateral-flexion stiffness, above a3 = 2.6 N m/rad"}
  b_phi: {value: 0.1, unit: N m s/rad, estimate: true, note: "neck's passive damping"}
  k_alpha: {value: 0.03, unit: N m/rad, estimate: true, note: "cage return spring"}
  b_alpha: {value: 0.002, unit: N m s/rad, estimate: true, note: "cage damper, 0.6 of critical"}
  alpha_0: {value: 0, unit: deg, note: "cage spring's rest angle (upright)"}
  b_gamma: {value: 0, unit: N m s/rad, estimate: true}

head:
  dofs:
    - {coordinate: phi, motion: roll, damping: b_phi, stiffness: k_phi, limits: [-45, 45]}
  mass: m_H
  com: [x_H, y_H, z_H]
  inertia: [I_Hxx, I_Hyy, I_Hzz]

gyroscopes:
  - name: crown
    mount:
      position: [x_G, y_G, z_G]
    gimbal: {coordinate: alpha, axis: y, damping: b_alpha, stiffness: k_alpha, rest: alpha_0, limits: [-30, 30]}
    spin: {coordinate: gamma, axis: z, damping: b_gamma, speed: {value: 11400, unit: rpm}}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
