# five_gyro.yaml plus trunk motion: the neck pivot translates along N's x, y
# and z (prismatic DOFs, thesis Section 4.1), so the equations also give the
# forces felt in the neck when the wearer's body moves (16 coordinates).
#
# (Below: the header of five_gyro.yaml.)
# Five gyroscopes on a 3-DOF head (yaw, pitch, roll), for balanced resistance
# to every head rotation (thesis Fig. 4.1a and Section 7.2).
#
# Why these axes. A single-gimbal gyroscope with spin axis s and gimbal axis g
# responds to head rotation about u = g x s: such rotation drives the gimbal
# (torque ~ I_W gamma_dot omega_u cos(alpha) on the gimbal), and the resulting
# precession rate alpha_dot returns a torque ~ I_W gamma_dot alpha_dot about u
# on the head. The derived equations show exactly this: tau_<head axis> gains
# an I_Wzz*cos(alpha_j)*alpha_j_dot*gamma_j_dot term for each gyroscope whose
# g x s lies along that axis at zero head angles. So:
#   crown     (top):          g = y, s = z  -> u = x: resists roll (lateral flexion)
#   forehead  (front, +x):    g = x, s = z  -> u = -y: resists pitch (flexion/extension)
#   back      (rear, -x):     g = x, s = -z -> u = +y: resists pitch; opposite spin
#                                               cancels the forehead's cross-coupling
#   left      (+y side):      g = x, s = y  -> u = z: resists yaw (axial rotation)
#   right     (-y side):      g = x, s = -y -> u = -z: resists yaw; opposite spin
# The five units are identical (same masses and inertias); their positions are
# estimates for an adult head (mm, from the neck pivot).
name: five_gyro_6dof
description: five_gyro on a translating trunk - x, y, z neck-pivot translations plus yaw, pitch, roll (16 DOF)
units: {length: mm, mass: g, angle: deg}
gravity: {magnitude: g, direction: -z}
parameters:
  g: {value: 9.81, unit: m/s^2}
  m_H: 2384.53
  x_H: {value: 8, estimate: true}
  z_H: {value: 95, estimate: true}
  I_Hxx: {value: 6146383.34, unit: g mm^2}
  I_Hyy: {value: 9719428.66, unit: g mm^2}
  I_Hzz: {value: 8123580.47, unit: g mm^2}
  b_x: {value: 0, unit: N s/m, estimate: true}
  b_y: {value: 0, unit: N s/m, estimate: true}
  b_z: {value: 0, unit: N s/m, estimate: true}
  b_psi: {value: 0, unit: N m s/rad, estimate: true}
  b_theta: {value: 0, unit: N m s/rad, estimate: true}
  b_phi: {value: 0, unit: N m s/rad, estimate: true}
  # one gyroscope unit (the prototype's, thesis Chapter 5)
  m_G: 113.60
  I_Gxx: {value: 142392.58, unit: g mm^2}
  I_Gyy: {value: 68809.34, unit: g mm^2}
  I_Gzz: {value: 87013.14, unit: g mm^2}
  m_W: 55.47
  I_Wxx: {value: 19582.42, unit: g mm^2}
  I_Wzz: {value: 13835.29, unit: g mm^2}
  # mount positions (estimates)
  z_C: {value: 180, estimate: true, note: crown height}
  x_F: {value: 105, estimate: true, note: forehead distance ahead of the pivot}
  x_B: {value: 110, estimate: true, note: back-of-head distance behind the pivot}
  z_FB: {value: 110, estimate: true, note: height of the forehead and back units}
  y_S: {value: 85, estimate: true, note: half-width to the side units}
  z_S: {value: 100, estimate: true, note: height of the side units}
head:
  dofs:
    - {coordinate: x, motion: x, damping: b_x, limits: [-100, 100]}
    - {coordinate: y, motion: y, damping: b_y, limits: [-100, 100]}
    - {coordinate: z, motion: z, damping: b_z, limits: [-50, 50]}
    - {coordinate: psi, motion: yaw, damping: b_psi, limits: [-90, 90]}
    - {coordinate: theta, motion: pitch, damping: b_theta, limits: [-70, 90]}
    - {coordinate: phi, motion: roll, damping: b_phi, limits: [-45, 45]}
  mass: m_H
  com: [x_H, 0, z_H]
  inertia: [I_Hxx, I_Hyy, I_Hzz]
gyroscopes:
  - name: crown
    mount: {position: [0, 0, z_C]}
    gimbal: {coordinate: alpha_C, axis: y, limits: [-30, 30]}
    spin: {coordinate: gamma_C, axis: z, speed: {value: 11400, unit: rpm}}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: forehead
    mount: {position: [x_F, 0, z_FB]}
    gimbal: {coordinate: alpha_F, axis: x, limits: [-30, 30]}
    spin: {coordinate: gamma_F, axis: z, speed: {value: 11400, unit: rpm}}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: back
    mount: {position: [-x_B, 0, z_FB]}
    gimbal: {coordinate: alpha_B, axis: x, limits: [-30, 30]}
    spin: {coordinate: gamma_B, axis: -z, speed: {value: 11400, unit: rpm}}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: left
    mount: {position: [0, y_S, z_S]}
    gimbal: {coordinate: alpha_L, axis: x, limits: [-30, 30]}
    spin: {coordinate: gamma_L, axis: y, speed: {value: 11400, unit: rpm}}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wzz, I_Wxx]}
  - name: right
    mount: {position: [0, -y_S, z_S]}
    gimbal: {coordinate: alpha_R, axis: x, limits: [-30, 30]}
    spin: {coordinate: gamma_R, axis: -y, speed: {value: 11400, unit: rpm}}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wzz, I_Wxx]}
