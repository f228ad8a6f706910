# Notes and a description written as Markdown that rustdoc would act on, had
# derive!() copied them into its doc comments verbatim: a fenced and an
# indented code block (each a doctest `cargo test` would compile and run; both
# fail to compile), code blocks inside list items (helper-54: `-     code`), an
# HTML tag (`cargo doc -D warnings` refuses an unclosed one), a link in
# brackets, inline code, emphasis, a table row, a setext heading, an entity, a
# carriage return and a control character inside a web address. tests/src/lib.rs derives it, so the
# README's test command and CI's `cargo doc` check the escaping.
name: markdown_notes
description: "A carriage return\ralone.\nA pendulum-like head whose notes are Markdown.\n    fn indented() -> u8 { \"not a doctest\" }\n~~~\ncompile_error!(\"a tilde fence became a doctest\");\n~~~\n"
gravity: {magnitude: g}
parameters:
  g: 9.81
  m_H:
    value: 2.4
    note: |
      head mass [kg] from `scales`, see <b>Table 5.1
      ```
      compile_error!("a note became a doctest");
      ```
  z_H: {value: 0.1, note: "COM height \\ <i> ~~~ [link](https://example.invalid)"}
  I_H: {value: 0.01, note: "    indented: compile_error!(\"an indented note became a doctest\");"}
  m_G:
    value: 0.11
    note: |
      Measured:
      -     compile_error!("a list item's code block became a doctest");
  I_G:
    value: 0.0001
    note: |
      1.     compile_error!("an ordered item's code block became a doctest");
      *emph* _it https://example.invalid/a_ | a | b | &amp;
      Heading?
      ---
  m_W: {value: 0.055, note: "a carriage return\ralone and a control character in https://example.invalid/c\u0001d"}
  I_Wt: {value: 0.00002, note: "bidi \u202e x \u202c, a hard break  \nand Ⓐ_x_Ⓑ"}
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
