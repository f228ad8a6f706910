# The thesis's single-gyroscope system written with the thesis's OWN DH
# tables (Tables 4.2, 4.3, 4.4; eqs. 4.11-4.13, 4.29-4.31, 4.47-4.51), its
# base rotation R_0^N (eq. 4.19) and its alignment rotations R_t^H (eq. 4.26)
# and R_2^G (eq. 4.44). This is the expert "DH form" of a spec: every body
# carries its own chain. Deriving it must give exactly the equations of
# single_gyro.yaml, which the engine builds its DH tables for by itself.
name: single_gyro_dh
description: Thesis Section 4.2 with the thesis's own DH tables (expert DH form)
units: {length: mm, mass: g, angle: deg}
gravity: {magnitude: g, direction: -z}
parameters:
  m_H: 2384.53
  x_H: {value: 0, estimate: true}
  y_H: {value: 0, estimate: true}
  z_H: {value: 100, estimate: true}
  I_Hxx: {value: 6146383.34, unit: g mm^2}
  I_Hyy: {value: 9719428.66, unit: g mm^2}
  I_Hzz: {value: 8123580.47, unit: g mm^2}
  m_G: 113.60
  x_G: {value: 0, estimate: true}
  y_G: {value: 0, estimate: true}
  z_G: {value: 180, estimate: true}
  I_Gxx: {value: 142392.58, unit: g mm^2}
  I_Gyy: {value: 68809.34, unit: g mm^2}
  I_Gzz: {value: 87013.14, unit: g mm^2}
  m_W: 55.47
  I_Wxx: {value: 19582.42, unit: g mm^2}
  I_Wzz: {value: 13835.29, unit: g mm^2}
  g: {value: 9.81, unit: m/s^2}
  b_phi: {value: 0, unit: N m s/rad}
  b_alpha: {value: 0, unit: N m s/rad}
  b_gamma: {value: 0, unit: N m s/rad}
coordinates:
  - {name: phi, type: revolute, damping: b_phi}
  - {name: alpha, type: revolute, damping: b_alpha}
  - {name: gamma, type: revolute, damping: b_gamma}
bodies:
  - name: head                       # Table 4.2, eq. 4.13
    mass: m_H
    inertia: [I_Hxx, I_Hyy, I_Hzz]
    base: {rotation: [[0, 0, 1], [0, -1, 0], [1, 0, 0]]}          # R_0^N, eq. 4.19
    dh:
      - {theta: phi, d: x_H, a: z_H, alpha: 0}
      - {theta: -90, d: 0, a: y_H, alpha: 0}                      # tool frame t
    to_body: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]                    # R_t^H, eq. 4.26
  - name: cage                       # Table 4.3, eqs. 4.29-4.31
    mass: m_G
    inertia: [I_Gxx, I_Gyy, I_Gzz]
    base: {rotation: [[0, 0, 1], [0, -1, 0], [1, 0, 0]]}
    dh:
      - {theta: phi, d: x_G, a: z_G, alpha: 90}
      - {theta: alpha, d: y_G, a: 0, alpha: 0}
    to_body: [[0, 1, 0], [0, 0, 1], [1, 0, 0]]                    # R_2^G, eq. 4.44
  - name: wheel                      # Table 4.4, eqs. 4.47-4.51
    mass: m_W
    inertia: [I_Wxx, I_Wxx, I_Wzz]
    base: {rotation: [[0, 0, 1], [0, -1, 0], [1, 0, 0]]}
    dh:
      - {theta: phi, d: x_G, a: z_G, alpha: 90}
      - {theta: alpha + 90, d: y_G, a: 0, alpha: 90}              # theta_2 = alpha + pi/2
      - {theta: gamma, d: 0, a: 0, alpha: 0}
    to_body: []                                                   # frame 3 = W (Fig. 4.9)
