# Written by make_large.py: the head's COM height is the sum of 120 parameters
# The thesis's Section 4.2 system: one lateral-flexion DOF of the head and one
# single-gimbal gyroscope on the crown (Devos 2024, Fig. 4.1b, Eq. 4.146).
#
# Frames: N at the neck pivot (x forward... the lateral-flexion axis, z up);
# the head frame H coincides with N at phi = 0. The cage precesses by alpha
# about the head's y axis; the wheel spins by gamma about the cage's z axis.
# As in the thesis, the cage and wheel COMs sit on the precession axis at the
# same point (x_G, y_G, z_G) — see single_gyro_offset.yaml for the measured
# 17.6 mm separation. Numbers are the prototype's (Chapter 5), in mm-g-s.
name: long_sum
description: Thesis Section 4.2 - one-DOF head (lateral flexion) with one crown gyroscope
units: {length: mm, mass: g, angle: deg}

gravity: {magnitude: g, direction: -z}

parameters:
  # Head: 3D-printed skull, mass and inertia from the thesis (Chapter 5).
  m_H: {value: 2384.53, note: "head (skull model) mass"}
  x_H: {value: 0, estimate: true, note: "head COM from the neck pivot along N x; thesis Sec. 3.1.3 assumes 0"}
  y_H: {value: 0, estimate: true, note: "head COM along N y; midsagittal symmetry gives 0"}
  z0: {value: 0.8, unit: mm}
  z1: {value: 0.8, unit: mm}
  z2: {value: 0.8, unit: mm}
  z3: {value: 0.8, unit: mm}
  z4: {value: 0.8, unit: mm}
  z5: {value: 0.8, unit: mm}
  z6: {value: 0.8, unit: mm}
  z7: {value: 0.8, unit: mm}
  z8: {value: 0.8, unit: mm}
  z9: {value: 0.8, unit: mm}
  z10: {value: 0.8, unit: mm}
  z11: {value: 0.8, unit: mm}
  z12: {value: 0.8, unit: mm}
  z13: {value: 0.8, unit: mm}
  z14: {value: 0.8, unit: mm}
  z15: {value: 0.8, unit: mm}
  z16: {value: 0.8, unit: mm}
  z17: {value: 0.8, unit: mm}
  z18: {value: 0.8, unit: mm}
  z19: {value: 0.8, unit: mm}
  z20: {value: 0.8, unit: mm}
  z21: {value: 0.8, unit: mm}
  z22: {value: 0.8, unit: mm}
  z23: {value: 0.8, unit: mm}
  z24: {value: 0.8, unit: mm}
  z25: {value: 0.8, unit: mm}
  z26: {value: 0.8, unit: mm}
  z27: {value: 0.8, unit: mm}
  z28: {value: 0.8, unit: mm}
  z29: {value: 0.8, unit: mm}
  z30: {value: 0.8, unit: mm}
  z31: {value: 0.8, unit: mm}
  z32: {value: 0.8, unit: mm}
  z33: {value: 0.8, unit: mm}
  z34: {value: 0.8, unit: mm}
  z35: {value: 0.8, unit: mm}
  z36: {value: 0.8, unit: mm}
  z37: {value: 0.8, unit: mm}
  z38: {value: 0.8, unit: mm}
  z39: {value: 0.8, unit: mm}
  z40: {value: 0.8, unit: mm}
  z41: {value: 0.8, unit: mm}
  z42: {value: 0.8, unit: mm}
  z43: {value: 0.8, unit: mm}
  z44: {value: 0.8, unit: mm}
  z45: {value: 0.8, unit: mm}
  z46: {value: 0.8, unit: mm}
  z47: {value: 0.8, unit: mm}
  z48: {value: 0.8, unit: mm}
  z49: {value: 0.8, unit: mm}
  z50: {value: 0.8, unit: mm}
  z51: {value: 0.8, unit: mm}
  z52: {value: 0.8, unit: mm}
  z53: {value: 0.8, unit: mm}
  z54: {value: 0.8, unit: mm}
  z55: {value: 0.8, unit: mm}
  z56: {value: 0.8, unit: mm}
  z57: {value: 0.8, unit: mm}
  z58: {value: 0.8, unit: mm}
  z59: {value: 0.8, unit: mm}
  z60: {value: 0.8, unit: mm}
  z61: {value: 0.8, unit: mm}
  z62: {value: 0.8, unit: mm}
  z63: {value: 0.8, unit: mm}
  z64: {value: 0.8, unit: mm}
  z65: {value: 0.8, unit: mm}
  z66: {value: 0.8, unit: mm}
  z67: {value: 0.8, unit: mm}
  z68: {value: 0.8, unit: mm}
  z69: {value: 0.8, unit: mm}
  z70: {value: 0.8, unit: mm}
  z71: {value: 0.8, unit: mm}
  z72: {value: 0.8, unit: mm}
  z73: {value: 0.8, unit: mm}
  z74: {value: 0.8, unit: mm}
  z75: {value: 0.8, unit: mm}
  z76: {value: 0.8, unit: mm}
  z77: {value: 0.8, unit: mm}
  z78: {value: 0.8, unit: mm}
  z79: {value: 0.8, unit: mm}
  z80: {value: 0.8, unit: mm}
  z81: {value: 0.8, unit: mm}
  z82: {value: 0.8, unit: mm}
  z83: {value: 0.8, unit: mm}
  z84: {value: 0.8, unit: mm}
  z85: {value: 0.8, unit: mm}
  z86: {value: 0.8, unit: mm}
  z87: {value: 0.8, unit: mm}
  z88: {value: 0.8, unit: mm}
  z89: {value: 0.8, unit: mm}
  z90: {value: 0.8, unit: mm}
  z91: {value: 0.8, unit: mm}
  z92: {value: 0.8, unit: mm}
  z93: {value: 0.8, unit: mm}
  z94: {value: 0.8, unit: mm}
  z95: {value: 0.8, unit: mm}
  z96: {value: 0.8, unit: mm}
  z97: {value: 0.8, unit: mm}
  z98: {value: 0.8, unit: mm}
  z99: {value: 0.8, unit: mm}
  z100: {value: 0.8, unit: mm}
  z101: {value: 0.8, unit: mm}
  z102: {value: 0.8, unit: mm}
  z103: {value: 0.8, unit: mm}
  z104: {value: 0.8, unit: mm}
  z105: {value: 0.8, unit: mm}
  z106: {value: 0.8, unit: mm}
  z107: {value: 0.8, unit: mm}
  z108: {value: 0.8, unit: mm}
  z109: {value: 0.8, unit: mm}
  z110: {value: 0.8, unit: mm}
  z111: {value: 0.8, unit: mm}
  z112: {value: 0.8, unit: mm}
  z113: {value: 0.8, unit: mm}
  z114: {value: 0.8, unit: mm}
  z115: {value: 0.8, unit: mm}
  z116: {value: 0.8, unit: mm}
  z117: {value: 0.8, unit: mm}
  z118: {value: 0.8, unit: mm}
  z119: {value: 0.8, unit: mm}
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
  b_phi: {value: 0, unit: N m s/rad, estimate: true}
  b_alpha: {value: 0, unit: N m s/rad, estimate: true}
  b_gamma: {value: 0, unit: N m s/rad, estimate: true}

head:
  dofs:
    - {coordinate: phi, motion: roll, damping: b_phi, limits: [-45, 45]}
  mass: m_H
  com: [x_H, y_H, 'z0+z1+z2+z3+z4+z5+z6+z7+z8+z9+z10+z11+z12+z13+z14+z15+z16+z17+z18+z19+z20+z21+z22+z23+z24+z25+z26+z27+z28+z29+z30+z31+z32+z33+z34+z35+z36+z37+z38+z39+z40+z41+z42+z43+z44+z45+z46+z47+z48+z49+z50+z51+z52+z53+z54+z55+z56+z57+z58+z59+z60+z61+z62+z63+z64+z65+z66+z67+z68+z69+z70+z71+z72+z73+z74+z75+z76+z77+z78+z79+z80+z81+z82+z83+z84+z85+z86+z87+z88+z89+z90+z91+z92+z93+z94+z95+z96+z97+z98+z99+z100+z101+z102+z103+z104+z105+z106+z107+z108+z109+z110+z111+z112+z113+z114+z115+z116+z117+z118+z119']
  inertia: [I_Hxx, I_Hyy, I_Hzz]

gyroscopes:
  - name: crown
    mount:
      position: [x_G, y_G, z_G]
    gimbal: {coordinate: alpha, axis: y, damping: b_alpha, limits: [-30, 30]}
    spin: {coordinate: gamma, axis: z, damping: b_gamma, speed: {value: 11400, unit: rpm}}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
