# defect: a parameter phi_dot next to the coordinate phi (one error, no cascade in theta)
gravity: {magnitude: g}
parameters: {phi_dot: 1, g: 9.81, m: 2.4, l: 0.1, I: 0.01}
coordinates:
  - {name: phi, type: revolute}
bodies:
  - name: head
    mass: m
    inertia: [I, I, I]
    dh:
      - {theta: phi, d: 0, a: l, alpha: 0}
