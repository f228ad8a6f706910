# defect: a mm-g-s file (angles in rad) with degree limits, a 20 degree tilt typed as 20 and a speed in rpm typed as rad/s warn; the negative damping is the error
units: mm-g-s
gravity: {magnitude: g}
parameters:
  g: 9810
  m_H: 2400
  z_H: 100
  I_H: 10000000
  m_G: 110
  I_G: 100000
  m_W: 55
  I_Wt: 20000
  I_Ws: 14000
  tilt: 20
  z_G: 180
head:
  dofs:
    - {coordinate: phi, motion: roll, limits: [-40, 40]}
  mass: m_H
  com: [0, 0, z_H]
  inertia: [I_H, I_H, I_H]
gyroscopes:
  - name: crown
    mount: {position: [0, 0, z_G], rotation: [{axis: y, angle: tilt}]}
    gimbal: {coordinate: alpha, axis: y, damping: -0.01}
    spin: {coordinate: gamma, axis: z, speed: 11400}
    cage: {mass: m_G, inertia: [I_G, I_G, I_G]}
    wheel: {mass: m_W, inertia: [I_Wt, I_Wt, I_Ws]}
