#!/usr/bin/env python3
"""Writes the bad-input corpus: every file is a small layout (or CSV) with
exactly one defect, described on its first line. Run from anywhere:
    python3 tests/corpus/make_corpus.py
The expected messages are insta snapshots (cli/tests/corpus.rs)."""
import os

HERE = os.path.dirname(os.path.abspath(__file__))
BASE = """gravity: {magnitude: g}
parameters:
  g: 9.81
  m_H: 2.4
  z_H: 0.1
  I_H: 0.01
  m_G: 0.11
  I_G: 0.0001
  m_W: 0.055
  I_Wt: 0.00002
  I_Ws: 0.000014
  z_G: 0.18
head:
  dofs:
    - {coordinate: phi, motion: roll}
  mass: m_H
  com: [0, 0, z_H]
  inertia: [I_H, I_H, I_H]
gyroscopes:
  - name: crown
    mount: {position: [0, 0, z_G]}
    gimbal: {coordinate: alpha, axis: y}
    spin: {coordinate: gamma, axis: z}
    cage: {mass: m_G, inertia: [I_G, I_G, I_G]}
    wheel: {mass: m_W, inertia: [I_Wt, I_Wt, I_Ws]}
"""

DH_BASE = """gravity: {magnitude: g}
parameters: {g: 9.81, m: 2.4, l: 0.1, I: 0.01}
coordinates:
  - {name: phi, type: revolute}
bodies:
  - name: head
    mass: m
    inertia: [I, I, I]
    dh:
      - {theta: phi, d: 0, a: l, alpha: 0}
"""


def sub(old, new, base=BASE):
    assert old in base, old
    return base.replace(old, new, 1)


# BASE's parameter entries (`  g: 9.81` ...), and the same entries as a YAML
# list of one-entry mappings (`  - g: 9.81` ...): valid YAML whose
# `parameters` is a sequence, not a mapping.
PARAMS = BASE.split("parameters:\n", 1)[1].split("head:\n", 1)[0]
PARAMS_AS_LIST = "".join(f"  - {line.strip()}\n" for line in PARAMS.splitlines())


SPECS = {
    # YAML level
    "yaml_empty": ("the file is empty", ""),
    "yaml_whitespace_only": ("only whitespace", "   \n\n  \n"),
    "yaml_list_document": ("the document is a list, not a mapping", "- a\n- b\n"),
    "yaml_scalar_document": ("the document is a number", "42\n"),
    "yaml_unclosed_flow": ("an unclosed [", sub("com: [0, 0, z_H]", "com: [0, 0, z_H")),
    "yaml_bad_indent": ("inconsistent indentation", sub("  mass: m_H", "     mass: m_H")),
    "yaml_duplicate_key": ("a key given twice", sub("  mass: m_H", "  mass: m_H\n  mass: m_G")),
    "yaml_tab_indent": ("tabs in indentation", sub("  mass: m_H", "\tmass: m_H")),
    "yaml_two_documents": ("two YAML documents", BASE + "---\nname: second\n"),
    "yaml_alias_bomb": ("billion laughs", "a: &a [x,x,x,x,x,x,x,x,x,x]\n" + "".join(
        f"{c}: &{c} [{','.join(['*' + p] * 10)}]\n" for p, c in zip("abcdefghi", "bcdefghij"))),
    "yaml_deep_nesting": ("nested 200 deep", "a: " + "[" * 200 + "1" + "]" * 200 + "\n"),
    "yaml_deeper_nesting": ("nested 300 deep, past the YAML scanner's own ceiling: the same limit",
                            "a: " + "[" * 300 + "1" + "]" * 300 + "\n"),
    "yaml_key_not_text": ("a mapping as a key", "? [a, b]\n: 1\n" + BASE),
    # top level
    "top_unknown_key": ("`gyroscope` for `gyroscopes`", sub("gyroscopes:", "gyroscope:")),
    "top_missing_gravity": ("no gravity", sub("gravity: {magnitude: g}\n", "")),
    "top_missing_head": ("neither head nor bodies", "gravity: {magnitude: 9.81}\nparameters: {g: 9.81}\n"),
    "top_both_forms": ("head and DH bodies together", BASE + "bodies: []\n"),
    "top_name_not_text": ("name is a list", "name: [a, b]\n" + BASE),
    "units_unknown_length": ("length unit inch", "units: {length: inch}\n" + BASE),
    "units_unknown_system": ("unit system imperial", "units: imperial\n" + BASE),
    "units_time_minutes": ("time unit min", "units: {time: min}\n" + BASE),
    "units_unknown_key": ("units.lenght", "units: {lenght: mm}\n" + BASE),
    "units_product_wrong_dimension": ("an inertia written m*r (a power missing)",
                                      sub("  z_G: 0.18\n", "  z_G: 0.18\n  r_H: 0.08\n",
                                          sub("inertia: [I_H, I_H, I_H]", "inertia: [m_H*r_H, m_H*r_H^2, I_H + m_H*r_H^2]"))),
    "units_number_in_product": ("a plain number added inside a product in a mm file",
                                "units: {length: mm, mass: g}\ngravity: {magnitude: g}\nparameters:\n"
                                "  g: {value: 9.81, unit: m/s^2}\n  m_H: 2400\n  z_H: 100\n  k_H: {value: 0.9, unit: 1}\n"
                                "  I_H: {value: 0.01, unit: kg m^2}\nhead:\n  dofs:\n    - {coordinate: phi, motion: roll}\n"
                                "  mass: m_H\n  com: [0, 0, k_H*(z_H + 10)]\n  inertia: [I_H, I_H, I_H]\n"),
    "gravity_negative": ("negative gravity", sub("gravity: {magnitude: g}", "gravity: {magnitude: -9.81}")),
    "gravity_bad_direction": ("direction is a word", sub("gravity: {magnitude: g}", "gravity: {magnitude: g, direction: down}")),
    "gravity_unknown_key": ("gravity.size", sub("gravity: {magnitude: g}", "gravity: {size: g}")),
    # parameters
    "param_not_identifier": ("name starts with a digit", sub("  g: 9.81", "  g: 9.81\n  2x: 1")),
    "param_non_ascii": ("a Greek letter as a name (one error, not a second one where it is used)",
                        sub("  I_Ws: 0.000014", "  ζ: 0.000014").replace("I_Wt, I_Ws]", "I_Wt, ζ]")),
    "param_underflow": ("1e-400 (0 as a 64-bit float)", sub("  I_G: 0.0001", "  I_G: 1e-400")),
    "param_reserved_used": ("a reserved name (g0) used for gravity: one error, not a second one where it is used",
                            sub("  g: 9.81", "  g0: 9.81").replace("gravity: {magnitude: g}", "gravity: {magnitude: g0}")),
    "param_underflow_huge_exponent": ("a mass of 4e-5000: too small for a 64-bit float, not a mass of 0",
                                      sub("  m_H: 2.4", "  m_H: 4e-5000")),
    "expr_underflow": ("an expression holding 1e-400", sub("com: [0, 0, z_H]", 'com: [0, 0, "1e-400*z_H"]')),
    "param_reserved": ("pi as a name", sub("  g: 9.81", "  g: 9.81\n  pi: 3.14")),
    "param_keyword": ("a Rust/Python keyword", sub("  g: 9.81", "  g: 9.81\n  type: 1")),
    "param_too_many_digits": ("a value of 403 significant digits, more than the 100 a number may have (read exactly, 200,000 had taken seconds)",
                              sub("  m_H: 2.4", "  m_H: {value: 2.4" + "3" * 401 + ", unit: kg}")),
    "param_too_large_literal": ("an integer of 401 digits, beyond the largest 64-bit float (shown in part, with its key)",
                                sub("  m_H: 2.4", "  m_H: {value: 1" + "0" * 400 + "}")),
    "param_nan": ("NaN value", sub("  m_H: 2.4", "  m_H: .nan")),
    "param_inf": ("infinite value", sub("  z_H: 0.1", "  z_H: .inf")),
    "param_value_with_unit": ("a unit inside the value (2400 g) instead of the mapping form", sub("  m_H: 2.4", "  m_H: 2400 g")),
    "param_text_value": ("text for a number", sub("  m_H: 2.4", "  m_H: heavy")),
    "param_unit_unknown": ("unit furlong", sub("  z_H: 0.1", "  z_H: {value: 0.1, unit: furlong}")),
    "param_unit_trailing_operator": ("unit kg/ (had been read as kg)", sub("  m_H: 2.4", "  m_H: {value: 2.4, unit: 'kg/'}")),
    "param_unit_wrong_kind": ("a mass given in mm", sub("  m_H: 2.4", "  m_H: {value: 2400, unit: mm}")),
    "param_two_dimensions": ("one parameter as mass and length", sub("com: [0, 0, z_H]", "com: [0, 0, m_G]")),
    "param_missing_value": ("no value", sub("  m_H: 2.4", "  m_H: {unit: kg}")),
    "param_unknown_field": ("units for unit", sub("  m_H: 2.4", "  m_H: {value: 2.4, units: kg}")),
    "param_angle_and_length": ("one parameter as angle and length", sub(
        "    mount: {position: [0, 0, z_G]}", "    mount: {position: [0, 0, z_G], rotation: [{axis: x, angle: z_G}]}")),
    "param_estimate_not_bool": ("estimate is a number", sub("  m_H: 2.4", "  m_H: {value: 2.4, estimate: 1}")),
    "param_list": ("parameters is a list", sub(PARAMS, PARAMS_AS_LIST)),
    "param_named_like_a_rate": ("a parameter named like a coordinate's rate (it would print like phi_dot)",
                                sub("  z_H: 0.1", "  z_H: 0.1\n  phi_dot: 0.2")),
    "param_underscore": ("a parameter named `_` (no identifier in the generated Rust)",
                         sub("  z_G: 0.18", "  _: 0.18").replace("position: [0, 0, z_G]", "position: [0, 0, _]")),
    # head
    "head_no_dofs": ("empty dofs", sub("    - {coordinate: phi, motion: roll}", "    []").replace("  dofs:\n    []", "  dofs: []")),
    "head_seven_dofs": ("seven dofs", sub("    - {coordinate: phi, motion: roll}", "\n".join(
        f"    - {{coordinate: q{i}, motion: roll}}" for i in range(7)))),
    "head_motion_typo": ("motion rol", sub("motion: roll", "motion: rol")),
    "head_motion_order": ("roll before yaw", sub("    - {coordinate: phi, motion: roll}",
                                                 "    - {coordinate: phi, motion: roll}\n    - {coordinate: psi, motion: yaw}")),
    "head_motion_twice": ("roll twice", sub("    - {coordinate: phi, motion: roll}",
                                           "    - {coordinate: phi, motion: roll}\n    - {coordinate: phi2, motion: roll}")),
    "head_missing_mass": ("no head mass", sub("  mass: m_H\n", "")),
    "head_mass_negative": ("negative mass", sub("  m_H: 2.4", "  m_H: -2.4")),
    "head_mass_zero": ("zero mass", sub("  mass: m_H", "  mass: 0")),
    "head_mass_undefined": ("undefined name", sub("  mass: m_H", "  mass: m_HH")),
    "head_mass_list": ("mass is a list", sub("  mass: m_H", "  mass: [m_H]")),
    "head_com_two_values": ("COM with 2 values", sub("com: [0, 0, z_H]", "com: [0, z_H]")),
    "head_com_text": ("COM is text", sub("com: [0, 0, z_H]", "com: top")),
    "head_inertia_triangle": ("moments violate the triangle inequality", sub("inertia: [I_H, I_H, I_H]", "inertia: [I_H, I_H, 0.05]")),
    "head_inertia_negative": ("negative moment", sub("inertia: [I_H, I_H, I_H]", "inertia: [I_H, -0.01, I_H]")),
    "head_axes_not_orthonormal": ("axes matrix not orthonormal", sub("  inertia: [I_H, I_H, I_H]",
                                                                  "  inertia: [I_H, I_H, I_H]\n  axes: [[1, 0, 0], [0, 0.7071, -0.7071], [0, 0.7071, 0.7071]]")),
    "head_axes_reflection": ("axes matrix is a reflection", sub("  inertia: [I_H, I_H, I_H]",
                                                              "  inertia: [I_H, I_H, I_H]\n  axes: [[1, 0, 0], [0, 1, 0], [0, 0, -1]]")),
    "coordinate_dot_suffix": ("coordinate named phi_dot", sub("coordinate: phi,", "coordinate: phi_dot,")),
    "coordinate_duplicate": ("two coordinates named alpha", sub("coordinate: gamma", "coordinate: alpha")),
    "coordinate_param_clash": ("coordinate named like a parameter", sub("coordinate: phi,", "coordinate: g,")),
    "damping_negative": ("negative damping", sub("motion: roll}", "motion: roll, damping: -0.1}")),
    "damping_wrong_unit": ("damping with a unit of length", sub("  g: 9.81", "  g: 9.81\n  b: {value: 1, unit: m}").replace(
        "motion: roll}", "motion: roll, damping: b}")),
    "limits_reversed": ("limits lower above upper", sub("motion: roll}", "motion: roll, limits: [0.5, -0.5]}")),
    "limits_three_values": ("limits with 3 values", sub("motion: roll}", "motion: roll, limits: [-30, 0, 30]}")),
    "expr_syntax": ("x + * 2", sub("com: [0, 0, z_H]", "com: [0, 0, 'z_H + * 2']")),
    "expr_too_many_digits": ("a number of 301 significant digits in an expression",
                             sub("com: [0, 0, z_H]", "com: [0, 0, '0.1" + "3" * 300 + "*z_H']")),
    "expr_huge_exponent": ("1e999999999 in an expression", sub("com: [0, 0, z_H]", "com: [0, 0, '1e999999999*z_H']")),
    "derive_coefficient_too_large": ("a COM of 1e200 m: its square in the kinetic energy is beyond a 64-bit float",
                                     sub("com: [0, 0, z_H]", "com: [0, 0, 1e200]")),
    "derive_energy_too_large": ("a spring's rest position of 1e200 m: its k*rest^2/2 in the potential energy is beyond a 64-bit float, its torque's k*rest is not",
                                sub("  z_H: 0.1\n", "  z_H: 0.1\n  k_x: 1\n",
                                    sub("    - {coordinate: phi, motion: roll}\n", "    - {coordinate: x, motion: x, stiffness: k_x, rest: 1e200}\n    - {coordinate: phi, motion: roll}\n"))),
    "expr_unclosed_paren": ("unclosed parenthesis", sub("com: [0, 0, z_H]", "com: [0, 0, '(z_H + 0.01']")),
    "expr_pi_in_length": ("pi in a length", sub("com: [0, 0, z_H]", "com: [0, 0, pi*z_H]")),
    "expr_divide_by_name": ("division by a parameter", sub("com: [0, 0, z_H]", "com: [0, 0, z_H/z_G]")),
    "expr_power_too_high": ("a power of 20", sub("com: [0, 0, z_H]", "com: [0, 0, 'z_H^20']")),
    "expr_too_many_terms": ("expands to 165^3 terms", sub("com: [0, 0, z_H]",
                                                       "com: [0, 0, '(z_H+z_G+I_H+I_G)^8*(m_H+m_G+m_W+g)^8*(I_Wt+I_Ws+z_H+z_G)^8']")),
    # gyroscopes
    "gyro_missing_spin": ("no spin joint", sub("    spin: {coordinate: gamma, axis: z}\n", "")),
    "gyro_duplicate_name": ("two gyroscopes named crown", BASE.replace("gyroscopes:\n", "gyroscopes:\n  - name: crown\n    mount: {position: [0, 0, z_G]}\n    gimbal: {coordinate: alpha2, axis: y}\n    spin: {coordinate: gamma2, axis: z}\n    cage: {mass: m_G, inertia: [I_G, I_G, I_G]}\n    wheel: {mass: m_W, inertia: [I_Wt, I_Wt, I_Ws]}\n")),
    "gyro_axis_zero": ("zero axis vector", sub("axis: y}", "axis: [0, 0, 0]}")),
    "gyro_axis_irrational": ("axis [1, 1, 0]", sub("axis: y}", "axis: [1, 1, 0]}")),
    "gyro_axis_bad_name": ("axis w", sub("axis: y}", "axis: w}")),
    "gyro_axis_four_values": ("axis with 4 values", sub("axis: y}", "axis: [0, 1, 0, 0]}")),
    "gyro_rest_without_spring": ("a gimbal rest angle with no spring",
                                 sub("gimbal: {coordinate: alpha, axis: y}", "gimbal: {coordinate: alpha, axis: y, rest: 0.1}")),
    "gyro_rest_in_degrees": ("a spring's rest angle as a plain number of degrees",
                             "units: {angle: deg}\n" + sub("  z_G: 0.18\n", "  z_G: 0.18\n  k_G: 0.03\n",
                                 sub("gimbal: {coordinate: alpha, axis: y}", "gimbal: {coordinate: alpha, axis: y, stiffness: k_G, rest: 10}"))),
    "gyro_spin_parallel": ("spin axis along the gimbal axis", sub("spin: {coordinate: gamma, axis: z}", "spin: {coordinate: gamma, axis: -y}")),
    "gyro_angle_inexact": ("a 30 degree mount angle", sub("    mount: {position: [0, 0, z_G]}",
                                                       "    mount: {position: [0, 0, z_G], rotation: [{axis: x, angle: 30deg}]}")),
    "gyro_angle_rad_inexact": ("1.5708 rad", sub("    mount: {position: [0, 0, z_G]}",
                                               "    mount: {position: [0, 0, z_G], rotation: [{axis: x, angle: 1.5708}]}")),
    "gyro_angle_unknown_name": ("an undeclared angle name (the help declares it with a unit)", sub("    mount: {position: [0, 0, z_G]}",
                                                                                                "    mount: {position: [0, 0, z_G], rotation: [{axis: x, angle: tilt}]}")),
    "gyro_rotation_step_missing_angle": ("rotation step without angle", sub("    mount: {position: [0, 0, z_G]}",
                                                                         "    mount: {position: [0, 0, z_G], rotation: [{axis: x}]}")),
    "gyro_rotation_not_list": ("rotation is text", sub("    mount: {position: [0, 0, z_G]}",
                                                    "    mount: {position: [0, 0, z_G], rotation: tilted}")),
    "gyro_speed_wrong_unit": ("speed in kg", sub("axis: z}", "axis: z, speed: {value: 11400, unit: kg}}")),
    "gyro_wheel_mass_negative": ("negative wheel mass", sub("wheel: {mass: m_W", "wheel: {mass: -0.05")),
    "gyro_cage_unknown_key": ("cage.intertia", sub("cage: {mass: m_G, inertia:", "cage: {mass: m_G, intertia:")),
    "gyro_missing_mount": ("no mount", sub("    mount: {position: [0, 0, z_G]}\n", "")),
    "gyroscopes_not_list": ("gyroscopes is a mapping", sub("gyroscopes:\n  - name: crown", "gyroscopes:\n  crown:\n    name: crown")),
    "gyro_too_many": ("65 gyroscopes", BASE.replace("gyroscopes:\n  - name: crown", "gyroscopes:\n  - &g\n    name: crown").split("gyroscopes:")[0]
                      + "gyroscopes:\n" + "  - {mount: {position: [0, 0, z_G]}}\n" * 65),
    "gyro_implausible_units": ("a 180 m mount (mm numbers in an SI file) warns; the negative damping is the error",
                               sub("  z_G: 0.18", "  z_G: 180").replace("axis: y}", "axis: y, damping: -0.01}")),
    "gyro_spin_oblique": ("an oblique spin axis with the wheel's moments along the cage axes warns (not symmetric about the spin axis); the negative damping is the error",
                          sub("spin: {coordinate: gamma, axis: z}", "spin: {coordinate: gamma, axis: [0.6, 0, 0.8]}").replace("axis: y}", "axis: y, damping: -0.01}")),
    "angles_in_degrees_in_rad_file": ("a mm-g-s file (angles in rad) with degree limits, a 20 degree tilt typed as 20 and a speed in rpm typed as rad/s warn; the negative damping is the error",
                                      "units: mm-g-s\n" + sub("  m_H: 2.4", "  m_H: 2400").replace("  z_H: 0.1", "  z_H: 100").replace("  I_H: 0.01", "  I_H: 10000000")
                                      .replace("  m_G: 0.11", "  m_G: 110").replace("  I_G: 0.0001", "  I_G: 100000").replace("  I_Wt: 0.00002", "  I_Wt: 20000")
                                      .replace("  m_W: 0.055", "  m_W: 55").replace("  I_Ws: 0.000014", "  I_Ws: 14000\n  tilt: 20").replace("  z_G: 0.18", "  z_G: 180")
                                      .replace("  g: 9.81", "  g: 9810").replace("motion: roll}", "motion: roll, limits: [-40, 40]}")
                                      .replace("position: [0, 0, z_G]}", "position: [0, 0, z_G], rotation: [{axis: y, angle: tilt}]}")
                                      .replace("axis: z}", "axis: z, speed: 11400}").replace("axis: y}", "axis: y, damping: -0.01}")),
    "gravity_in_mm_units": ("a mm-g-s file with gravity typed in m/s^2 (9.81 mm/s^2) and a wheel mass typed in kg (0.055 g) warn; the negative damping is the error",
                            "units: mm-g-s\n" + sub("  m_H: 2.4", "  m_H: 2400").replace("  z_H: 0.1", "  z_H: 100").replace("  I_H: 0.01", "  I_H: 10000000")
                            .replace("  m_G: 0.11", "  m_G: 110").replace("  I_G: 0.0001", "  I_G: 100000").replace("  I_Wt: 0.00002", "  I_Wt: 20000")
                            .replace("  I_Ws: 0.000014", "  I_Ws: 14000").replace("  z_G: 0.18", "  z_G: 180").replace("axis: y}", "axis: y, damping: -0.01}")),
    # DH form
    "dh_no_coordinates": ("an empty list of coordinates (the row moves none)",
                          sub("theta: phi,", "theta: 0,", sub("coordinates:\n  - {name: phi, type: revolute}\n", "coordinates: []\n", DH_BASE))),
    "dh_coordinate_unused": ("a coordinate in no row", sub("  - {name: phi, type: revolute}", "  - {name: phi, type: revolute}\n  - {name: beta}", DH_BASE)),
    "dh_param_named_like_a_rate": ("a parameter phi_dot next to the coordinate phi (one error, no cascade in theta)",
                                   sub("parameters: {g: 9.81,", "parameters: {phi_dot: 1, g: 9.81,", DH_BASE)),
    "dh_two_joints_one_row": ("phi + beta in one theta", sub("  - {name: phi, type: revolute}", "  - {name: phi, type: revolute}\n  - {name: beta}", DH_BASE).replace("theta: phi,", "theta: phi + beta,")),
    "dh_double_angle": ("theta = 2 phi", sub("theta: phi,", "theta: 2*phi,", DH_BASE)),
    "dh_prismatic_in_theta": ("a prismatic coordinate in theta", sub("type: revolute", "type: prismatic", DH_BASE)),
    "dh_revolute_in_d": ("a revolute coordinate in d", sub("{theta: phi, d: 0,", "{theta: 0, d: phi,", DH_BASE)),
    "dh_unknown_row_key": ("thet for theta", sub("theta: phi,", "thet: phi,", DH_BASE)),
    "dh_bad_joint_type": ("type spherical", sub("type: revolute", "type: spherical", DH_BASE)),
    "dh_rows_not_list": ("dh is a mapping", sub("    dh:\n      - {theta: phi, d: 0, a: l, alpha: 0}", "    dh: {theta: phi}", DH_BASE)),
}

CSV_HEADER = "phi,phi_dot,phi_ddot,alpha,alpha_dot,alpha_ddot,gamma,gamma_dot,gamma_ddot"
ROW = "0.1,0.2,0.3,0.05,0.5,0.0,0.0,1193.8,0.0"
CSVS = {
    "empty": ("the file is empty", ""),
    "missing_column": ("no gamma_ddot column", CSV_HEADER.replace(",gamma_ddot", "") + "\n" + ",".join(ROW.split(",")[:8]) + "\n"),
    "typo_column": ("phi_dott for phi_dot", CSV_HEADER.replace("phi_dot,", "phi_dott,") + "\n" + ROW + "\n"),
    "wrong_header": ("header of another layout", "theta,theta_dot,theta_ddot\n1,2,3\n"),
    "non_numeric": ("a word in row 2", CSV_HEADER + "\n" + ROW + "\n" + ROW.replace("0.5", "fast") + "\n"),
    "nan_cell": ("NaN in row 1", CSV_HEADER + "\n" + ROW.replace("0.3", "NaN") + "\n"),
    "inf_cell": ("inf in row 3", CSV_HEADER + "\n" + ROW + "\n" + ROW + "\n" + ROW.replace("1193.8", "inf") + "\n"),
    "overflow_cell": ("1e400 (beyond a double) in row 2", CSV_HEADER + "\n" + ROW + "\n" + ROW.replace("0.3", "1e400") + "\n"),
    "underflow_cell": ("1e-400 (not zero, below a double) in row 2", CSV_HEADER + "\n" + ROW + "\n" + ROW.replace("0.05", "1e-400") + "\n"),
    "ragged_short": ("a row with 4 fields", CSV_HEADER + "\n" + ROW + "\n1,2,3,4\n"),
    "ragged_long": ("a row with 10 fields", CSV_HEADER + "\n" + ROW + ",9\n"),
    "duplicate_column": ("alpha twice", CSV_HEADER + ",alpha\n" + ROW + ",0\n"),
    "empty_column_name": ("an empty column name", CSV_HEADER + ",\n" + ROW + ",0\n"),
    "blank_cell": ("an empty cell", CSV_HEADER + "\n" + ROW.replace("0.2", "") + "\n"),
    "semicolons": ("semicolon-separated", CSV_HEADER.replace(",", ";") + "\n" + ROW.replace(",", ";") + "\n"),
}

for name, (why, text) in SPECS.items():
    body = text if name in ("yaml_empty",) else f"# defect: {why}\n{text}"
    with open(os.path.join(HERE, "specs", name + ".yaml"), "w", encoding="utf-8") as f:
        f.write(body)
for name, (why, text) in CSVS.items():
    with open(os.path.join(HERE, "csv", name + ".csv"), "w") as f:
        f.write(text)
with open(os.path.join(HERE, "csv", "README.md"), "w") as f:
    f.write("# CSV corpus\n\nEach file is evaluated with `gyrodyn eval specs/single_gyro.yaml --input FILE`; its defect:\n\n")
    for name, (why, _) in CSVS.items():
        f.write(f"- `{name}.csv`: {why}\n")
# invalid UTF-8 (written as bytes)
with open(os.path.join(HERE, "specs", "yaml_not_utf8.yaml"), "wb") as f:
    f.write(b"# defect: invalid UTF-8\nname: \xff\xfe\xfd\n")
with open(os.path.join(HERE, "csv", "not_utf8.csv"), "wb") as f:
    f.write(CSV_HEADER.encode() + b"\n\xff\xfe,1,2\n")
print(len(SPECS) + 1, "specs,", len(CSVS) + 1, "CSVs")
