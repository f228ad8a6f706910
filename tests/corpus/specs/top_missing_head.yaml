# defect: neither head nor bodies
gravity: {magnitude: 9.81}
parameters: {g: 9.81}
