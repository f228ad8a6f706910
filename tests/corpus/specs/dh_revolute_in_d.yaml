# defect: a revolute coordinate in d
gravity: {magnitude: g}
parameters: {g: 9.81, m: 2.4, l: 0.1, I: 0.01}
coordinates:
  - {name: phi, type: revolute}
bodies:
  - name: head
    mass: m
    inertia: [I, I, I]
    dh:
      - {theta: 0, d: phi, a: l, alpha: 0}
