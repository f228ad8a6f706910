#!/usr/bin/env python3
"""Writes the large layouts of tests/tests/large_layouts.rs, each the thesis's
single-gyroscope spec (specs/single_gyro.yaml) made large in one way. Run from
anywhere:
    python3 tests/specs/make_large.py
Both once made rustc overflow its stack on the derive!() expansion."""
import os

HERE = os.path.dirname(os.path.abspath(__file__))
BASE = open(os.path.join(HERE, "..", "..", "specs", "single_gyro.yaml")).read()
Z_H = BASE.splitlines()[20]
assert Z_H.startswith("  z_H:"), Z_H


def write(name, what, text):
    with open(os.path.join(HERE, name), "w") as f:
        f.write(f"# Written by make_large.py: {what}\n" + text)


# The head's COM height as a sum of 120 parameters: the inertia and gravity
# constants of Model::new become sums of 7,000+ products.
zs = [f"z{i}" for i in range(120)]
text = BASE.replace(Z_H + "\n", "".join(f"  {z}: {{value: 0.8, unit: mm}}\n" for z in zs))
text = text.replace("  com: [x_H, y_H, z_H]", f"  com: [x_H, y_H, '{'+'.join(zs)}']")
assert text.count("'z0+z1+") == 1
write("long_sum.yaml", "the head's COM height is the sum of 120 parameters", text.replace("name: single_gyro", "name: long_sum"))

# 6,000 parameters more than the layout uses: one field each in Params.
extra = "".join(f"  u{i}: {i + 1}\n" for i in range(6000))
text = BASE.replace("parameters:\n", "parameters:\n" + extra, 1)
write("many_parameters.yaml", "6,000 unused parameters", text.replace("name: single_gyro", "name: many_parameters"))

# Forty gyroscopes along the head's y axis: the torques' sums of products of
# rates reach past MAX_EXPRESSION_DEPTH and are bound to `let`s.
gyros = "".join(
    f"""  - name: gy{i}
    mount: {{position: [x_G, {10 * i}, z_G]}}
    gimbal: {{coordinate: a{i}, axis: y}}
    spin: {{coordinate: w{i}, axis: z}}
    cage: {{mass: m_G, inertia: [I_Gxx, I_Gyy, I_Gzz]}}
    wheel: {{mass: m_W, inertia: [I_Wxx, I_Wxx, I_Wzz]}}
"""
    for i in range(40)
)
head, _, _ = BASE.partition("gyroscopes:\n")
text = head + "gyroscopes:\n" + gyros
write("forty_gyros.yaml", "forty gyroscopes on the head", text.replace("name: single_gyro", "name: forty_gyros"))
