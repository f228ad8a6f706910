# Written by make_large.py: forty gyroscopes on the head
# The thesis's Section 4.2 system: one lateral-flexion DOF of the head and one
# single-gimbal gyroscope on the crown (Devos 2024, Fig. 4.1b, Eq. 4.146).
#
# Frames: N at the neck pivot (x forward... the lateral-flexion axis, z up);
# the head frame H coincides with N at phi = 0. The cage precesses by alpha
# about the head's y axis; the wheel spins by gamma about the cage's z axis.
# As in the thesis, the cage and wheel COMs sit on the precession axis at the
# same point (x_G, y_G, z_G) — see single_gyro_offset.yaml for the measured
# 17.6 mm separation. Numbers are the prototype's (Chapter 5), in mm-g-s.
name: forty_gyros
description: Thesis Section 4.2 - one-DOF head (lateral flexion) with one crown gyroscope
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
  - name: gy0
    mount: {position: [x_G, 0, z_G]}
    gimbal: {coordinate: a0, axis: y}
    spin: {coordinate: w0, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy1
    mount: {position: [x_G, 10, z_G]}
    gimbal: {coordinate: a1, axis: y}
    spin: {coordinate: w1, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy2
    mount: {position: [x_G, 20, z_G]}
    gimbal: {coordinate: a2, axis: y}
    spin: {coordinate: w2, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy3
    mount: {position: [x_G, 30, z_G]}
    gimbal: {coordinate: a3, axis: y}
    spin: {coordinate: w3, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy4
    mount: {position: [x_G, 40, z_G]}
    gimbal: {coordinate: a4, axis: y}
    spin: {coordinate: w4, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy5
    mount: {position: [x_G, 50, z_G]}
    gimbal: {coordinate: a5, axis: y}
    spin: {coordinate: w5, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy6
    mount: {position: [x_G, 60, z_G]}
    gimbal: {coordinate: a6, axis: y}
    spin: {coordinate: w6, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy7
    mount: {position: [x_G, 70, z_G]}
    gimbal: {coordinate: a7, axis: y}
    spin: {coordinate: w7, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy8
    mount: {position: [x_G, 80, z_G]}
    gimbal: {coordinate: a8, axis: y}
    spin: {coordinate: w8, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy9
    mount: {position: [x_G, 90, z_G]}
    gimbal: {coordinate: a9, axis: y}
    spin: {coordinate: w9, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy10
    mount: {position: [x_G, 100, z_G]}
    gimbal: {coordinate: a10, axis: y}
    spin: {coordinate: w10, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy11
    mount: {position: [x_G, 110, z_G]}
    gimbal: {coordinate: a11, axis: y}
    spin: {coordinate: w11, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy12
    mount: {position: [x_G, 120, z_G]}
    gimbal: {coordinate: a12, axis: y}
    spin: {coordinate: w12, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy13
    mount: {position: [x_G, 130, z_G]}
    gimbal: {coordinate: a13, axis: y}
    spin: {coordinate: w13, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy14
    mount: {position: [x_G, 140, z_G]}
    gimbal: {coordinate: a14, axis: y}
    spin: {coordinate: w14, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy15
    mount: {position: [x_G, 150, z_G]}
    gimbal: {coordinate: a15, axis: y}
    spin: {coordinate: w15, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy16
    mount: {position: [x_G, 160, z_G]}
    gimbal: {coordinate: a16, axis: y}
    spin: {coordinate: w16, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy17
    mount: {position: [x_G, 170, z_G]}
    gimbal: {coordinate: a17, axis: y}
    spin: {coordinate: w17, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy18
    mount: {position: [x_G, 180, z_G]}
    gimbal: {coordinate: a18, axis: y}
    spin: {coordinate: w18, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy19
    mount: {position: [x_G, 190, z_G]}
    gimbal: {coordinate: a19, axis: y}
    spin: {coordinate: w19, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy20
    mount: {position: [x_G, 200, z_G]}
    gimbal: {coordinate: a20, axis: y}
    spin: {coordinate: w20, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy21
    mount: {position: [x_G, 210, z_G]}
    gimbal: {coordinate: a21, axis: y}
    spin: {coordinate: w21, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy22
    mount: {position: [x_G, 220, z_G]}
    gimbal: {coordinate: a22, axis: y}
    spin: {coordinate: w22, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy23
    mount: {position: [x_G, 230, z_G]}
    gimbal: {coordinate: a23, axis: y}
    spin: {coordinate: w23, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy24
    mount: {position: [x_G, 240, z_G]}
    gimbal: {coordinate: a24, axis: y}
    spin: {coordinate: w24, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy25
    mount: {position: [x_G, 250, z_G]}
    gimbal: {coordinate: a25, axis: y}
    spin: {coordinate: w25, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy26
    mount: {position: [x_G, 260, z_G]}
    gimbal: {coordinate: a26, axis: y}
    spin: {coordinate: w26, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy27
    mount: {position: [x_G, 270, z_G]}
    gimbal: {coordinate: a27, axis: y}
    spin: {coordinate: w27, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy28
    mount: {position: [x_G, 280, z_G]}
    gimbal: {coordinate: a28, axis: y}
    spin: {coordinate: w28, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy29
    mount: {position: [x_G, 290, z_G]}
    gimbal: {coordinate: a29, axis: y}
    spin: {coordinate: w29, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy30
    mount: {position: [x_G, 300, z_G]}
    gimbal: {coordinate: a30, axis: y}
    spin: {coordinate: w30, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy31
    mount: {position: [x_G, 310, z_G]}
    gimbal: {coordinate: a31, axis: y}
    spin: {coordinate: w31, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy32
    mount: {position: [x_G, 320, z_G]}
    gimbal: {coordinate: a32, axis: y}
    spin: {coordinate: w32, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy33
    mount: {position: [x_G, 330, z_G]}
    gimbal: {coordinate: a33, axis: y}
    spin: {coordinate: w33, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy34
    mount: {position: [x_G, 340, z_G]}
    gimbal: {coordinate: a34, axis: y}
    spin: {coordinate: w34, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy35
    mount: {position: [x_G, 350, z_G]}
    gimbal: {coordinate: a35, axis: y}
    spin: {coordinate: w35, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy36
    mount: {position: [x_G, 360, z_G]}
    gimbal: {coordinate: a36, axis: y}
    spin: {coordinate: w36, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy37
    mount: {position: [x_G, 370, z_G]}
    gimbal: {coordinate: a37, axis: y}
    spin: {coordinate: w37, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy38
    mount: {position: [x_G, 380, z_G]}
    gimbal: {coordinate: a38, axis: y}
    spin: {coordinate: w38, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
  - name: gy39
    mount: {position: [x_G, 390, z_G]}
    gimbal: {coordinate: a39, axis: y}
    spin: {coordinate: w39, axis: z}
    cage: {mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}
    wheel: {mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}
