# defect: a prismatic coordinate in theta
gravity: {magnitude: g}
parameters: {g: 9.81, m: 2.4, l: 0.1, I: 0.01}
coordinates:
  - {name: phi, type: prismatic}
bodies:
  - name: head
    mass: m
    inertia: [I, I, I]
    dh:
      - {theta: phi, d: 0, a: l, alpha: 0}
