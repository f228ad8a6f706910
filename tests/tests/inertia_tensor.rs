//! Inertia tensors with products of inertia, checked against principal moments in rotated axes.
//!
//! A body whose principal moments `I_k` lie along the columns of a rotation `R` (its `axes`) has,
//! in its frame's axes, the tensor `R diag(I) R^T`. Writing that tensor out (its entries are
//! linear in the `I_k`, exactly, for a rational `R`) must give the same equations, term for term,
//! as the principal moments with `axes: R`: this checks the tensor's reading (which entry is
//! which, the rows' symmetry, the mapping's keys) and its kinetic energy independently of the
//! oracle, which reads the same model as the engine. The oracle comparison of
//! `specs/cad_tensor.yaml` (oracle_agreement.rs) checks the dynamics numerically.

use gyrodyn_deriver::rational::Q;
use gyrodyn_deriver::{Limits, Output, derive_str};

/// A rotation with rational entries and no zero entry: every product of inertia appears.
const R: [[i64; 3]; 3] = [[2, -1, 2], [2, 2, -1], [-1, 2, 2]];
/// The denominator of [`R`].
const R_DEN: i64 = 3;

/// `(R diag(A, B, C) R^T)[i][j]` as an expression in `A`, `B`, `C` with exact fractions, named
/// with `prefix` (`A_H`, ...).
fn tensor_entry(i: usize, j: usize, prefix: &str) -> String {
    let terms: Vec<String> = ["A", "B", "C"]
        .iter()
        .enumerate()
        .filter_map(|(k, name)| {
            let c = Q::new(R[i][k] * R[j][k], R_DEN * R_DEN)?;
            (!c.is_zero()).then(|| format!("({c})*{name}_{prefix}"))
        })
        .collect();
    terms.join(" + ")
}

/// The rows of [`R`] as a spec's rotation matrix.
fn rotation_rows() -> String {
    let rows: Vec<String> = R
        .iter()
        .map(|r| format!("[{}]", r.iter().map(|x| format!("{x}/{R_DEN}")).collect::<Vec<_>>().join(", ")))
        .collect();
    format!("[{}]", rows.join(", "))
}

/// A 3-DOF head with one gyroscope; `head` and `cage` are their `inertia:` (and `axes:`) text.
fn spec(head: &str, cage: &str) -> String {
    format!(
        "
name: tensor_check
gravity: {{magnitude: g}}
parameters:
  g: 9.81
  m_H: 4.5
  z_H: 0.1
  A_H: 0.02
  B_H: 0.025
  C_H: 0.018
  m_G: 0.11
  A_G: 1.4e-4
  B_G: 0.7e-4
  C_G: 0.9e-4
  I_Wxx: 2e-5
  I_Wzz: 1.4e-5
head:
  dofs:
    - {{coordinate: psi, motion: yaw}}
    - {{coordinate: theta, motion: pitch}}
    - {{coordinate: phi, motion: roll}}
  mass: m_H
  com: [0.01, 0, z_H]
  {head}
gyroscopes:
  - name: crown
    mount: {{position: [0, 0, 0.17]}}
    gimbal: {{coordinate: alpha, axis: y}}
    spin: {{coordinate: gamma, axis: z}}
    cage: {{mass: m_G, com: [0, 0.002, -0.009], {cage}}}
    wheel: {{mass: 0.055, inertia: [I_Wxx, I_Wxx, I_Wzz]}}
"
    )
}

fn derive(src: &str) -> Output {
    derive_str(src, "tensor_check.yaml", &Limits::default()).unwrap_or_else(|e| panic!("{e}\n{src}"))
}

/// The torques, exact polynomials in the parameters and the state.
fn equations(out: &Output) -> Vec<gyrodyn_deriver::poly::Poly> {
    out.derivation.tau.clone()
}

#[test]
fn a_tensor_gives_the_equations_of_its_principal_moments_in_rotated_axes() {
    let axes = rotation_rows();
    let principal =
        spec(&format!("inertia: [A_H, B_H, C_H]\n  axes: {axes}"), &format!("inertia: [A_G, B_G, C_G], axes: {axes}"));
    let row = |i: usize, p: &str| format!("[{}]", (0..3).map(|j| tensor_entry(i, j, p)).collect::<Vec<_>>().join(", "));
    let rows = |p: &str| format!("[{}, {}, {}]", row(0, p), row(1, p), row(2, p));
    let keys = [("xx", 0, 0), ("yy", 1, 1), ("zz", 2, 2), ("xy", 0, 1), ("xz", 0, 2), ("yz", 1, 2)];
    let mapping = |p: &str| {
        let e: Vec<String> = keys.iter().map(|(k, i, j)| format!("{k}: {}", tensor_entry(*i, *j, p))).collect();
        format!("{{{}}}", e.join(", "))
    };
    let expected = equations(&derive(&principal));
    assert!(expected.iter().all(|t| !t.is_zero()));
    for (what, head, cage) in [
        ("rows", rows("H"), rows("G")),
        ("a mapping", mapping("H"), mapping("G")),
        ("rows and a mapping", rows("H"), mapping("G")),
    ] {
        let tensor = spec(&format!("inertia: {head}"), &format!("inertia: {cage}"));
        let out = derive(&tensor);
        assert!(
            out.derivation.model.bodies.iter().any(|b| b.products.iter().any(|p| !p.is_zero())),
            "{what}: the tensor has products"
        );
        assert_eq!(equations(&out), expected, "the tensor as {what} against principal moments in axes R");
    }
}

/// A product's sign matters: the tensor with one product negated is a different body, and
/// its equations differ (a check that the comparison above can fail).
#[test]
fn a_product_with_the_other_sign_changes_the_equations() {
    let a = spec("inertia: {xx: A_H, yy: B_H, zz: C_H, xz: 0.001}", "inertia: [A_G, B_G, C_G]");
    let b = a.replace("xz: 0.001", "xz: -0.001");
    assert_ne!(equations(&derive(&a)), equations(&derive(&b)));
}

/// The same in the DH form: a body's tensor is in its `to_body` axes (`omega_body = to_body *
/// omega_n`), so `to_body: A` with the tensor `R diag(I) R^T` is the body of `to_body: R^T A`
/// with principal moments `I`. Checked on the cage and the head of `specs/single_gyro_dh.yaml`.
#[test]
fn a_dh_body_takes_its_tensor_in_its_to_body_axes() {
    let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/single_gyro_dh.yaml")).unwrap();
    // (body's moments, its to_body A as integers, the moments' names)
    let bodies = [
        ("[I_Hxx, I_Hyy, I_Hzz]", [[0, 0, 1], [1, 0, 0], [0, 1, 0]], ["I_Hxx", "I_Hyy", "I_Hzz"]),
        ("[I_Gxx, I_Gyy, I_Gzz]", [[0, 1, 0], [0, 0, 1], [1, 0, 0]], ["I_Gxx", "I_Gyy", "I_Gzz"]),
    ];
    let matrix = |m: &dyn Fn(usize, usize) -> String| {
        let rows: Vec<String> =
            (0..3).map(|i| format!("[{}]", (0..3).map(|j| m(i, j)).collect::<Vec<_>>().join(", "))).collect();
        format!("[{}]", rows.join(", "))
    };
    let (mut principal, mut tensor) = (src.clone(), src.clone());
    for (moments, a, names) in bodies {
        let a_text = matrix(&|i, j| a[i][j].to_string());
        let old = format!("inertia: {moments}");
        assert!(src.contains(&old) && src.contains(&format!("to_body: {a_text}")));
        // R^T A, exact thirds.
        let ar = matrix(&|i, j| format!("{}/{R_DEN}", (0..3).map(|k| R[k][i] * a[k][j]).sum::<i64>()));
        principal = principal.replace(&format!("to_body: {a_text}"), &format!("to_body: {ar}"));
        let entry = |i: usize, j: usize| {
            let terms: Vec<String> = (0..3)
                .filter_map(|k| {
                    let c = Q::new(R[i][k] * R[j][k], R_DEN * R_DEN)?;
                    (!c.is_zero()).then(|| format!("({c})*{}", names[k]))
                })
                .collect();
            terms.join(" + ")
        };
        tensor = tensor.replace(&old, &format!("inertia: {}", matrix(&entry)));
    }
    assert_ne!(principal, src);
    assert_ne!(tensor, src);
    let p = derive(&principal);
    let t = derive(&tensor);
    assert!(t.derivation.model.bodies.iter().filter(|b| b.products.iter().any(|p| !p.is_zero())).count() == 2);
    assert_eq!(
        equations(&t),
        equations(&p),
        "DH bodies: the tensor in to_body axes against principal moments with to_body R^T A"
    );
}
