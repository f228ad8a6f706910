# defect: a plain number added inside a product in a mm file
units: {length: mm, mass: g}
gravity: {magnitude: g}
parameters:
  g: {value: 9.81, unit: m/s^2}
  m_H: 2400
  z_H: 100
  k_H: {value: 0.9, unit: 1}
  I_H: {value: 0.01, unit: kg m^2}
head:
  dofs:
    - {coordinate: phi, motion: roll}
  mass: m_H
  com: [0, 0, k_H*(z_H + 10)]
  inertia: [I_H, I_H, I_H]
