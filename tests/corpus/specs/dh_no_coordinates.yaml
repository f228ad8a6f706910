# defect: an empty list of coordinates (the row moves none)
gravity: {magnitude: g}
parameters: {g: 9.81, m: 2.4, l: 0.1, I: 0.01}
coordinates: []
bodies:
  - name: head
    mass: m
    inertia: [I, I, I]
    dh:
      - {theta: 0, d: 0, a: l, alpha: 0}
