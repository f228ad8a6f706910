#!/usr/bin/env python3
"""Side-by-side: SymPy's sympy.physics.mechanics (LagrangesMethod, KanesMethod)
versus gyrodyn, on the same mechanical systems, in one run.

Usage (from anywhere; paths are relative to the repository root):

    python3 benches/sympy_compare.py                       # the five default cases
    python3 benches/sympy_compare.py --cases single_gyro head3_gyro five_gyro
    python3 benches/sympy_compare.py --limit 120 --states 200 --markdown

Options:
    --cases NAME|PATH ...  specs to compare (a name `five_gyro` means
                           specs/five_gyro.yaml); default: single_gyro head3_gyro
                           five_gyro five_gyro_6dof tilted_mount
    --limit SECONDS        wall-time limit of each SymPy phase of each method
                           (derivation; cse; numeric evaluation; raw op count),
                           default 600; a phase over it is killed and reported
                           as "> limit"
    --states N             random states of the numeric cross-check (default 200)
    --runs N               runs of each gyrodyn timing per batch (median;
                           default 20); a batch is timed before every SymPy
                           derivation
    --repeats N            runs of each SymPy derivation, each in a fresh
                           process (median, min-max reported; default 3)
    --seed N               seed of the random states (default 1)
    --methods M ...        lagrange and/or kane (default both)
    --markdown             print the summary as Markdown tables
    --no-build             skip `cargo build --release -p gyrodyn` and use the
                           existing TARGET/release/gyrodyn

TARGET is cargo's target directory, as `cargo metadata --format-version 1
--no-deps` reports it (`target_directory`: CARGO_TARGET_DIR or
build.target-dir when set, else target/ in the repository), so the binary run
is the one `cargo build` just built. The script creates TARGET/sympy-venv
(python3 -m venv), installs the pinned sympy and numpy from PyPI into it,
re-executes itself there, and builds gyrodyn with `cargo build --release -p
gyrodyn` (and runs a copy of TARGET/release/gyrodyn,
TARGET/sympy-compare/gyrodyn, so that a concurrent build cannot swap the
binary mid-run). Intermediate files (model JSON, states, SymPy torques, worker
logs) go to TARGET/sympy-compare/<case>/.

What is compared
----------------
The SymPy system is built from gyrodyn's OWN resolved model
(`gyrodyn derive SPEC --format json`, key `model`): the same frames, joints,
bodies, masses, inertias and gravity, as ReferenceFrames (orient_axis for
joints, orient_explicit for constant rotations), Points (v2pt_theory /
v1pt_theory) and RigidBodies, with dynamicsymbols for the coordinates and
Symbols for the parameters. Before timing, the construction is checked
numerically against poses composed directly from the JSON with numpy
(positions, rotation matrices, angular and COM velocities by central
differences) at random configurations.

Each SymPy method runs in its own child process (fresh SymPy cache), one at a
time, and is killed at the limit; its derivation is repeated --repeats times,
each in a fresh process (the first also does cse, the numeric check and the
op counts; the others stop after the derivation). Before each of those
processes a batch of --runs gyrodyn timings is taken, so that each SymPy
derivation has a gyrodyn measurement from the same minute, and each ratio
below is formed per repeat, on the same clock on both sides.

  SymPy time   CPU time (time.process_time) and wall time (perf_counter) of
               the derivation calls only, unsimplified (no simplify/trigsimp):
               Lagrange = setting each body's potential energy -m g.r,
                 Lagrangian(N, *bodies), LagrangesMethod(L, q, frame=N),
                 form_lagranges_equations(), mass_matrix, forcing;
               Kane = gravity loads, KanesMethod(N, q, u, kd_eqs=[q' - u]),
                 kanes_equations(bodies, loads), mass_matrix, forcing.
               The kinematics set-up (frames, points, point velocities) is
               not included; it is printed separately as "setup". Median of
               the repeats, with their min-max.
  gyrodyn time "process": CPU time (user + system) of the whole `gyrodyn
               derive SPEC` process (read, parse, validate, derive, group,
               print, and the exec and loading of the binary), from
               resource.getrusage(RUSAGE_CHILDREN) deltas around
               subprocess.run; its wall time is printed as well. "derive":
               in-process derive + group (model -> grouped equations), wall
               time, from `gyrodyn derive --timings`. Medians (and
               quartiles) of all the batches' runs.
  time ratios  "process": SymPy CPU s / gyrodyn process CPU s; "derive":
               SymPy wall s / gyrodyn in-process derive+group wall s. Each is
               formed per repeat (the SymPy derivation against the median of
               the gyrodyn batch timed just before it); the median over the
               repeats is reported, with the min-max over the repeats.
  SymPy ops    sympy.cse applied to [M[i,j] for i <= j] (the upper triangle
               of the symmetric mass matrix, diagonal included) + [forcing[i]]
               after replacing q(t), q'(t) (and u(t) for Kane) by plain
               symbols; the count is sum(count_ops(rhs)) over cse's
               replacements plus sum(count_ops(e)) over its reduced
               expressions. count_ops counts each binary ADD/SUB/MUL/DIV,
               each NEG, each POW (x**3 is one op) and each sin/cos call.
               Parameter-only arithmetic is included. Assembling
               tau = M qdd - forcing additionally costs 2 n^2 operations
               (n^2 MUL, n^2 ADD/SUB), shown as "+asm". Two variants are
               printed for interpretation only: "full-M" (all n^2 entries of
               M) and "num-par" (parameters replaced by generic nonzero
               numbers before cse, so that parameter-only arithmetic folds
               into constants as in gyrodyn's generated code).
  gyrodyn ops  `gyrodyn emit SPEC --flops`, row inverse_dynamics: operations
               per call of the generated Rust code (add + mul + div + trig,
               after CSE and Horner; parameter-only constants are
               precomputed once in Model::new and not counted). Also
               count_ops of the printed equations: grouped `rhs` of every
               equation + the `groups` definitions, and the `expanded` forms;
               and (same metric as the SymPy column) the cse'd count of
               grouped rhs + groups definitions.
  ops ratio    gyrodyn inverse_dynamics ops / min(SymPy Lagrange cse ops,
               SymPy Kane cse ops) over the methods that finished.
  rel diff     at --states random states (revolute q in [-pi, pi], prismatic
               in [-0.3, 0.3] m, rates in [-3, 3] except spin coordinates in
               [-1500, 1500] rad/s, accelerations in [-20, 20]): tau from SymPy
               (lambdified M and forcing, JSON parameter values, tau =
               M qdd - forcing + b qd) against `gyrodyn eval`:
               max over states and coordinates of |a - b| / max(|b|, 1e-6 *
               max over states |b_i|), b = gyrodyn, i = the coordinate.
"""

import argparse
import json
import os
import queue
import re
import resource
import statistics
import subprocess
import sys
import threading
import time
import traceback

SYMPY_VERSION = "1.14.0"
NUMPY_VERSION = "2.4.6"
DEFAULT_CASES = ["single_gyro", "head3_gyro", "five_gyro", "five_gyro_6dof", "tilted_mount"]

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
# Set by set_paths() from cargo's target directory (not needed by --help or
# by a worker).
TARGET = VENV = WORK = GYRODYN = None
TARGET_ENV = "GYRODYN_SYMPY_COMPARE_TARGET_DIR"  # handed to the re-executed script


def set_paths():
    """TARGET, VENV, WORK and GYRODYN from cargo's target directory, the one
    `cargo build` (run by main) writes the binary to."""
    global TARGET, VENV, WORK, GYRODYN
    TARGET = os.environ.get(TARGET_ENV)
    if not TARGET:
        r = subprocess.run(["cargo", "metadata", "--format-version", "1", "--no-deps"], cwd=ROOT,
                           capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"cargo metadata failed (exit {r.returncode}): {r.stderr.strip()}")
        TARGET = json.loads(r.stdout)["target_directory"]
        os.environ[TARGET_ENV] = TARGET
    VENV = os.path.join(TARGET, "sympy-venv")
    WORK = os.path.join(TARGET, "sympy-compare")
    GYRODYN = os.path.join(TARGET, "release", "gyrodyn")


# ---------------------------------------------------------------------------
# virtual environment
# ---------------------------------------------------------------------------

def in_venv():
    return os.path.realpath(sys.prefix) == os.path.realpath(VENV)


def ensure_venv_and_reexec():
    if in_venv():
        return
    py = os.path.join(VENV, "bin", "python")
    marker = os.path.join(VENV, "sympy-compare-installed")
    want = f"sympy=={SYMPY_VERSION} numpy=={NUMPY_VERSION}"
    have = open(marker).read().strip() if os.path.exists(marker) else None
    if not os.path.exists(py):
        print(f"creating {VENV} ...", file=sys.stderr)
        subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
    if have != want:
        print(f"installing {want} ...", file=sys.stderr)
        subprocess.run([py, "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                        f"sympy=={SYMPY_VERSION}", f"numpy=={NUMPY_VERSION}"], check=True)
        with open(marker, "w") as fh:
            fh.write(want + "\n")
    os.execv(py, [py, os.path.abspath(__file__)] + sys.argv[1:])


# ---------------------------------------------------------------------------
# shared: parsing gyrodyn's JSON
# ---------------------------------------------------------------------------

def param_symbols(d):
    import sympy as sp
    return {name: sp.Symbol(name) for name in d["parameters"]}


def parse(s, loc):
    import sympy as sp
    return sp.sympify(s, locals=loc)


def spin_flags(d):
    return [(c.get("role") or "").startswith("spin:") for c in d["coordinate_info"]]


def kinds(d):
    return [c["kind"] for c in d["coordinate_info"]]


def damping_values(d):
    import sympy as sp
    ps = param_symbols(d)
    vals = {ps[k]: sp.Float(v, 17) for k, v in d["parameters"].items()}
    out = []
    for c in d["coordinate_info"]:
        b = c.get("damping")
        out.append(0.0 if b in (None, "", "0") else float(parse(b, dict(ps)).xreplace(vals)))
    return out


# ---------------------------------------------------------------------------
# numpy poses straight from the JSON (the construction check)
# ---------------------------------------------------------------------------

def numpy_poses(d, qvals):
    """(origin, R) of every frame and (r_com, R_axes) of every body, in N,
    composed from the JSON steps with numpy; qvals: dict coord -> float."""
    import numpy as np
    import sympy as sp
    ps = param_symbols(d)
    vals = {ps[k]: sp.Float(v, 17) for k, v in d["parameters"].items()}

    def num(s):
        return float(parse(s, dict(ps)).xreplace(vals).evalf(17))

    def rot(axis, a):
        k = np.array(axis, float)
        k = k / np.linalg.norm(k)
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K

    frames = []
    for f in d["model"]["frames"]:
        if f["parent"] is None:
            o, R = np.zeros(3), np.eye(3)
        else:
            o, R = frames[f["parent"]]
            o, R = o.copy(), R.copy()
        for st in f["steps"]:
            if "translate" in st:
                o = o + R @ np.array([num(s) for s in st["translate"]])
            elif "rotate" in st:
                R = R @ np.array([[num(s) for s in row] for row in st["rotate"]])
            elif "joint" in st:
                axis = [num(s) for s in st["axis"]]
                qv = qvals[st["joint"]]
                if st["kind"] == "revolute":
                    R = R @ rot(axis, qv)
                else:
                    o = o + R @ (qv * np.array(axis))
            else:
                raise ValueError(f"unknown step {st}")
        frames.append((o, R))
    bodies = []
    for b in d["model"]["bodies"]:
        o, R = frames[b["frame"]]
        com = np.array([num(s) for s in b["com"]])
        A = np.array([[num(s) for s in row] for row in b["axes"]])
        bodies.append((o + R @ com, R @ A))
    return frames, bodies


# ---------------------------------------------------------------------------
# the SymPy system (worker side)
# ---------------------------------------------------------------------------

class System:
    pass


def build_sympy_system(d):
    import sympy as sp
    from sympy.physics.mechanics import (Point, ReferenceFrame, RigidBody,
                                         dynamicsymbols, outer)
    sysm = System()
    coords = d["coordinates"]
    ps = param_symbols(d)
    loc = dict(ps)
    q = [dynamicsymbols(c) for c in coords]
    qmap = dict(zip(coords, q))
    t = dynamicsymbols._t
    N = ReferenceFrame("N")
    O = Point("O")
    O.set_vel(N, 0)

    def vec(F, comps):
        return sum((parse(s, loc) * e for s, e in zip(comps, (F.x, F.y, F.z))), sp.S.Zero * F.x)

    def clean(name):
        return re.sub(r"[^A-Za-z0-9_]", "_", name)

    frames = []
    for fi, f in enumerate(d["model"]["frames"]):
        if f["parent"] is None:
            F, P = N, O
        else:
            F, P = frames[f["parent"]]
        base = clean(f["name"])
        for si, st in enumerate(f["steps"]):
            tag = f"{base}_{si}"
            if "translate" in st:
                v = vec(F, st["translate"])
                if v != 0:
                    P2 = Point(f"P_{tag}")
                    P2.set_pos(P, v)
                    P2.v2pt_theory(P, N, F)  # v is fixed in F
                    P = P2
            elif "rotate" in st:
                M = sp.Matrix([[parse(s, loc) for s in row] for row in st["rotate"]])
                if M != sp.eye(3):
                    F2 = ReferenceFrame(f"F_{tag}")
                    # orient_explicit(parent, X) makes parent.dcm(child) == X,
                    # i.e. the columns of X are the child's axes in the parent
                    # (checked numerically in check_construction).
                    F2.orient_explicit(F, M)
                    F = F2  # the origin P stays (it is fixed in F2 as well)
            elif "joint" in st:
                qj = qmap[st["joint"]]
                ax = vec(F, st["axis"])
                if st["kind"] == "revolute":
                    F2 = ReferenceFrame(f"F_{tag}")
                    F2.orient_axis(F, ax, qj)  # F2 = F rotated by +qj about ax
                    F = F2  # the origin P stays (it is on the joint axis)
                else:
                    P2 = Point(f"P_{tag}")
                    P2.set_pos(P, qj * ax)
                    # v1pt_theory: v_P2/N = v_P2/F + v_P/N + w_F/N x r; with
                    # v_P2/F set to d/dt_F (P->P2) = q' ax this is exact even
                    # if P moves in F (it does when F is N after a translation)
                    P2.set_vel(F, qj.diff(t) * ax)
                    P2.v1pt_theory(P, N, F)
                    P = P2
            else:
                raise ValueError(f"unknown step {st}")
        frames.append((F, P))

    bodies, coms, masses = [], [], []
    for b in d["model"]["bodies"]:
        F, P = frames[b["frame"]]
        name = clean(b["name"])
        c = vec(F, b["com"])
        if c != 0:
            C = Point(f"C_{name}")
            C.set_pos(P, c)
            C.v2pt_theory(P, N, F)
        else:
            C = P
        A = sp.Matrix([[parse(s, loc) for s in row] for row in b["axes"]])
        basis = (F.x, F.y, F.z)
        axes = [sum((A[j, k] * basis[j] for j in range(3)), sp.S.Zero * F.x) for k in range(3)]
        T = tensor(b, lambda s: parse(s, loc))
        I = sum((T[i][j] * outer(axes[i], axes[j]) for i in range(3) for j in range(3)), outer(F.x, F.x) * 0)
        m = parse(b["mass"], loc)
        bodies.append(RigidBody(name, C, F, m, (I, C)))
        coms.append(C)
        masses.append(m)

    g = [parse(s, loc) for s in d["gravity"]]
    sysm.gvec = g[0] * N.x + g[1] * N.y + g[2] * N.z
    sysm.N, sysm.O, sysm.q, sysm.t = N, O, q, t
    sysm.frames, sysm.bodies, sysm.coms, sysm.masses = frames, bodies, coms, masses
    sysm.ps = ps
    return sysm


def tensor(b, value):
    """A body's inertia tensor in its axes, 3x3 rows, from the JSON's diagonal `inertia` and
    `products` [Ixy, Ixz, Iyz] (the tensor's own entries), each read by `value`."""
    xx, yy, zz = (value(s) for s in b["inertia"])
    xy, xz, yz = (value(s) for s in b.get("products", ["0", "0", "0"]))
    return [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]


def check_construction(d, sysm, rng, trials=3):
    """Compare SymPy's frames/points with numpy poses composed from the JSON."""
    import numpy as np
    import sympy as sp
    from sympy.physics.mechanics import msubs
    coords = d["coordinates"]
    N, O, t = sysm.N, sysm.O, sysm.t
    pvals = {sysm.ps[k]: sp.Float(v, 17) for k, v in d["parameters"].items()}
    ks = kinds(d)
    worst = {"pos": 0.0, "dcm": 0.0, "omega": 0.0, "vel": 0.0}
    h = 1e-6
    for _ in range(trials):
        qv = {c: (rng.uniform(-np.pi, np.pi) if k == "revolute" else rng.uniform(-0.3, 0.3))
              for c, k in zip(coords, ks)}
        qdv = {c: rng.uniform(-3, 3) for c in coords}
        sub = {}
        for qs, c in zip(sysm.q, coords):
            sub[qs.diff(t)] = sp.Float(qdv[c], 17)
            sub[qs] = sp.Float(qv[c], 17)
        sub.update(pvals)

        def ev(expr):
            return float(sp.sympify(expr).xreplace(sub).evalf(17))

        fr_np, bo_np = numpy_poses(d, qv)
        fr_p, _ = numpy_poses(d, {c: qv[c] + h * qdv[c] for c in coords})
        fr_m, _ = numpy_poses(d, {c: qv[c] - h * qdv[c] for c in coords})
        _, bo_p = numpy_poses(d, {c: qv[c] + h * qdv[c] for c in coords})
        _, bo_m = numpy_poses(d, {c: qv[c] - h * qdv[c] for c in coords})
        for fi, (F, P) in enumerate(sysm.frames):
            o, R = fr_np[fi]
            pos = np.array([ev(x) for x in P.pos_from(O).to_matrix(N)])
            dcm = np.array([[ev(x) for x in row] for row in N.dcm(F).tolist()])
            worst["pos"] = max(worst["pos"], np.abs(pos - o).max())
            worst["dcm"] = max(worst["dcm"], np.abs(dcm - R).max())
            Rdot = (fr_p[fi][1] - fr_m[fi][1]) / (2 * h)
            W = Rdot @ R.T
            w_fd = np.array([W[2, 1], W[0, 2], W[1, 0]])
            w = np.array([ev(x) for x in F.ang_vel_in(N).to_matrix(N)])
            worst["omega"] = max(worst["omega"], np.abs(w - w_fd).max())
            v_fd = (fr_p[fi][0] - fr_m[fi][0]) / (2 * h)
            v = np.array([ev(x) for x in P.vel(N).to_matrix(N)])
            worst["vel"] = max(worst["vel"], np.abs(v - v_fd).max())
        for bi, (body, C) in enumerate(zip(sysm.bodies, sysm.coms)):
            r = np.array([ev(x) for x in C.pos_from(O).to_matrix(N)])
            worst["pos"] = max(worst["pos"], np.abs(r - bo_np[bi][0]).max())
            v_fd = (bo_p[bi][0] - bo_m[bi][0]) / (2 * h)
            v = np.array([ev(x) for x in C.vel(N).to_matrix(N)])
            worst["vel"] = max(worst["vel"], np.abs(v - v_fd).max())
            # body axes: the inertia dyadic in N must equal R A T A^T R^T, T the tensor in the axes
            Rb = bo_np[bi][1]
            T = np.array(tensor(d["model"]["bodies"][bi], lambda s: ev(parse(s, dict(sysm.ps)))))
            I_np = Rb @ T @ Rb.T
            I_sp = np.array([[ev(x) for x in row] for row in body.central_inertia.to_matrix(N).tolist()])
            worst["dcm"] = max(worst["dcm"], np.abs(I_sp - I_np).max() / max(1e-300, np.abs(I_np).max()))
    worst = {k: float(v) for k, v in worst.items()}
    ok = worst["pos"] < 1e-12 and worst["dcm"] < 1e-12 and worst["omega"] < 1e-6 and worst["vel"] < 1e-6
    return bool(ok), worst


def plain_symbol_map(d, sysm, us=None):
    """dynamicsymbols -> plain Symbols (q, q_dot, q_ddot; u -> q_dot)."""
    import sympy as sp
    t = sysm.t
    qs = [sp.Symbol(c) for c in d["coordinates"]]
    qds = [sp.Symbol(c + "_dot") for c in d["coordinates"]]
    qdds = [sp.Symbol(c + "_ddot") for c in d["coordinates"]]
    rep = {}
    for i, qf in enumerate(sysm.q):
        rep[qf.diff(t, 2)] = qdds[i]
        rep[qf.diff(t)] = qds[i]
        rep[qf] = qs[i]
        if us is not None:
            rep[us[i].diff(t)] = qdds[i]
            rep[us[i]] = qds[i]
    return rep, qs, qds, qdds


def cse_ops(exprs):
    """count_ops after sympy.cse: replacements' right-hand sides + reduced."""
    import sympy as sp
    repl, red = sp.cse(exprs)
    return int(sum(sp.count_ops(r) for _, r in repl) + sum(sp.count_ops(e) for e in red))


def emit(msg):
    sys.stdout.write(json.dumps(msg) + "\n")
    sys.stdout.flush()


def worker(args):
    import numpy as np
    import sympy as sp
    from sympy.core.function import AppliedUndef
    from sympy.physics.mechanics import (KanesMethod, LagrangesMethod,
                                         Lagrangian, dynamicsymbols)
    d = json.load(open(args.json))
    n = len(d["coordinates"])
    rng = np.random.default_rng(12345)

    c0 = time.process_time()
    sysm = build_sympy_system(d)
    setup_cpu = time.process_time() - c0
    ok, worst = check_construction(d, sysm, rng)
    emit({"phase": "setup", "cpu": setup_cpu, "check_ok": ok, "check": worst})
    if not ok:
        emit({"phase": "error", "error": f"construction check failed: {worst}"})
        return 2

    N, q, t = sysm.N, sysm.q, sysm.t
    us = None
    if args.method == "lagrange":
        w0, c0 = time.perf_counter(), time.process_time()
        for body, C, m in zip(sysm.bodies, sysm.coms, sysm.masses):
            body.potential_energy = -m * sysm.gvec.dot(C.pos_from(sysm.O))
        L = Lagrangian(N, *sysm.bodies)
        LM = LagrangesMethod(L, q, frame=N)
        LM.form_lagranges_equations()
        M = LM.mass_matrix
        f = LM.forcing
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    else:
        us = [dynamicsymbols(f"u_{i}") for i in range(n)]
        w0, c0 = time.perf_counter(), time.process_time()
        loads = [(C, m * sysm.gvec) for C, m in zip(sysm.coms, sysm.masses)]
        kd = [qi.diff(t) - ui for qi, ui in zip(q, us)]
        KM = KanesMethod(N, q_ind=q, u_ind=us, kd_eqs=kd)
        KM.kanes_equations(sysm.bodies, loads)
        M = KM.mass_matrix
        f = KM.forcing
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    emit({"phase": "derive", "cpu": cpu, "wall": wall})
    if args.derive_only:
        emit({"phase": "done"})
        return 0

    rep, qs, qds, qdds = plain_symbol_map(d, sysm, us)
    exprs = [M[i, j].xreplace(rep) for i in range(n) for j in range(i, n)]
    exprs += [f[i].xreplace(rep) for i in range(n)]
    left = set()
    for e in exprs:
        left |= e.atoms(AppliedUndef, sp.Derivative)
    if left:
        emit({"phase": "error", "error": f"unreplaced time functions: {sorted(map(str, left))[:5]}"})
        return 2
    if any(e.has(*qdds) for e in exprs):
        emit({"phase": "error", "error": "accelerations left in M or forcing"})
        return 2

    w0, c0 = time.perf_counter(), time.process_time()
    repl, red = sp.cse(exprs)
    cse_cpu, cse_wall = time.process_time() - c0, time.perf_counter() - w0
    ops_repl = sum(sp.count_ops(r) for _, r in repl)
    ops_red = sum(sp.count_ops(e) for e in red)
    msg = {"phase": "cse", "cpu": cse_cpu, "wall": cse_wall, "ops": int(ops_repl + ops_red),
           "ops_replacements": int(ops_repl), "ops_reduced": int(ops_red),
           "n_replacements": len(repl), "n_exprs": len(exprs)}
    emit(msg)
    # two variants, for interpretation only (not timed, not used in ratios):
    # the full n x n mass matrix instead of its upper triangle, and the upper
    # triangle with the parameters replaced by numbers (so that parameter-only
    # arithmetic folds into constants, as gyrodyn's generated code precomputes
    # it). The numbers are generic (random in [0.5, 2]), not the spec's values,
    # so that parameters that happen to be 0 do not delete terms, which
    # gyrodyn's code (parameters stay runtime inputs) cannot do either.
    full = [M[i, j].xreplace(rep) for i in range(n) for j in range(n)] + exprs[-n:]
    prng = np.random.default_rng(7)
    pnum = {sysm.ps[k]: sp.Float(prng.uniform(0.5, 2.0), 17) for k in d["parameters"]}
    emit({"phase": "variants", "ops_full_M": cse_ops(full),
          "ops_numeric_params": cse_ops([e.xreplace(pnum) for e in exprs])})

    # numeric: tau = M qdd - forcing + b qd, with M from its upper triangle
    states = np.load(args.states_file)  # (S, 3n): q, qd, qdd
    pnames = list(d["parameters"])
    psyms = [sysm.ps[k] for k in pnames]
    pvals = [float(d["parameters"][k]) for k in pnames]
    c0 = time.process_time()
    fn = sp.lambdify([qs, qds, psyms], exprs, modules="math", dummify=True,
                     cse=lambda e: (repl, list(red)))
    b = np.array(damping_values(d))
    iu = [(i, j) for i in range(n) for j in range(i, n)]
    taus = np.empty((states.shape[0], n))
    for s, row in enumerate(states):
        qv, qdv, qddv = row[:n], row[n:2 * n], row[2 * n:]
        vals = fn(list(qv), list(qdv), pvals)
        Mn = np.zeros((n, n))
        for k, (i, j) in enumerate(iu):
            Mn[i, j] = Mn[j, i] = vals[k]
        fv = np.array(vals[len(iu):], float)
        taus[s] = Mn @ qddv - fv + b * qdv
    np.save(args.out, taus)
    emit({"phase": "numeric", "cpu": time.process_time() - c0})

    c0 = time.process_time()
    raw = sum(sp.count_ops(e) for e in exprs)
    emit({"phase": "raw", "cpu": time.process_time() - c0, "ops": int(raw)})
    emit({"phase": "done"})
    return 0


# ---------------------------------------------------------------------------
# parent side
# ---------------------------------------------------------------------------

PHASES = ["setup", "derive", "cse", "variants", "numeric", "raw"]


def run_worker(method, json_path, states_path, out_path, limit, log_path, derive_only=False):
    """Run one SymPy method in a child process; every phase gets `limit`
    seconds of wall time. Returns dict phase -> message (or 'timeout').
    derive_only: stop after the derivation (a repeat, for its time only)."""
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", "--method", method,
           "--json", json_path, "--states-file", states_path, "--out", out_path]
    if derive_only:
        cmd.append("--derive-only")
    log = open(log_path, "w")
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=log, text=True)
    q = queue.Queue()

    def reader():
        for line in proc.stdout:
            line = line.strip()
            if line.startswith("{"):
                try:
                    q.put(json.loads(line))
                except json.JSONDecodeError:
                    pass
        q.put(None)

    th = threading.Thread(target=reader, daemon=True)
    th.start()
    res = {}
    pending = list(PHASES[:2] if derive_only else PHASES)
    while pending:
        try:
            msg = q.get(timeout=limit)
        except queue.Empty:
            res[pending[0]] = "timeout"
            proc.kill()
            break
        if msg is None:
            break
        ph = msg.get("phase")
        if ph == "error":
            res["error"] = msg["error"]
            break
        if ph == "done":
            break
        res[ph] = msg
        if ph in pending:
            pending.remove(ph)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    log.close()
    if proc.returncode not in (0, None) and "error" not in res and pending and \
            res.get(pending[0]) != "timeout":
        tail = open(log_path).read().strip().splitlines()[-5:]
        res["error"] = f"worker exited {proc.returncode}: " + " | ".join(tail)
    return res


def spec_path(case):
    if os.path.exists(case):
        return os.path.abspath(case)
    p = os.path.join(ROOT, "specs", case if case.endswith(".yaml") else case + ".yaml")
    if not os.path.exists(p):
        sys.exit(f"no such spec: {case}")
    return p


def gyrodyn(*args, **kw):
    return subprocess.run([GYRODYN, *args], capture_output=True, text=True, **kw)


def gyrodyn_times(spec, runs):
    """One batch of gyrodyn timings: `runs` whole `gyrodyn derive SPEC`
    processes (CPU time from RUSAGE_CHILDREN deltas, and wall time), then
    `runs` of `gyrodyn derive SPEC --timings` (in-process phases, ms)."""
    cpus, walls = [], []
    for _ in range(runs):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        r = subprocess.run([GYRODYN, "derive", spec], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
        walls.append(time.perf_counter() - t0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append((r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime))
        if r.returncode != 0:
            raise RuntimeError(f"gyrodyn derive {spec} failed ({r.returncode})")
    rx1 = re.compile(r"read \+ parse \+ validate ([\d.]+) ms; derive ([\d.]+) ms; group ([\d.]+) ms")
    rx2 = re.compile(r"print ([\d.]+) ms; total in process ([\d.]+) ms")
    rows = []
    for _ in range(runs):
        r = gyrodyn("derive", spec, "--timings")
        m1, m2 = rx1.search(r.stderr), rx2.search(r.stderr)
        if not (m1 and m2):
            raise RuntimeError(f"cannot parse --timings output: {r.stderr!r}")
        rows.append([float(x) for x in m1.groups() + m2.groups()])
    return {"cpu": cpus, "wall": walls, "phases": rows}


def quartiles(v):
    """(q1, median, q3) of v (statistics' inclusive method)."""
    if len(v) == 1:
        return v[0], v[0], v[0]
    q1, q2, q3 = statistics.quantiles(v, n=4, method="inclusive")
    return q1, q2, q3


def gyrodyn_summary(batches):
    """Medians and quartiles over all the batches' runs."""
    cpus = [x for b in batches for x in b["cpu"]]
    walls = [x for b in batches for x in b["wall"]]
    rows = [r for b in batches for r in b["phases"]]
    out = {"process_cpu": quartiles(cpus), "process_wall": quartiles(walls), "runs": len(cpus)}
    med = [statistics.median(col) for col in zip(*rows)]
    out["read_ms"], out["derive_ms"], out["group_ms"], out["print_ms"], out["total_ms"] = med
    out["derive_group"] = quartiles([(r[1] + r[2]) / 1e3 for r in rows])
    return out


def gyrodyn_flops(spec):
    r = gyrodyn("emit", spec, "--flops")
    for line in r.stdout.splitlines():
        if line.startswith("inverse_dynamics,"):
            a, m, dv, tr, tot = (int(x) for x in line.split(",")[1:])
            return {"add": a, "mul": m, "div": dv, "trig": tr, "total": tot}
    raise RuntimeError(f"no inverse_dynamics row in emit --flops: {r.stdout!r}")


def repeat_ratios(reps):
    """Per repeat: SymPy CPU / the batch's median gyrodyn process CPU, and
    SymPy wall / the batch's median in-process derive+group wall."""
    out = {"process": [], "derive": []}
    for rp in reps:
        b = rp["g"]
        out["process"].append(rp["cpu"] / statistics.median(b["cpu"]))
        out["derive"].append(rp["wall"] / statistics.median([(r[1] + r[2]) / 1e3 for r in b["phases"]]))
    return out


def printed_ops(d):
    import sympy as sp
    loc = param_symbols(d)
    for c in d["coordinates"]:
        for sfx in ("", "_dot", "_ddot"):
            loc[c + sfx] = sp.Symbol(c + sfx)
    for gname in d["groups"]:
        loc[gname] = sp.Symbol(gname)
    grouped = [parse(e["rhs"], loc) for e in d["equations"]]
    gdefs = [parse(v, loc) for v in d["groups"].values()]
    expanded = [parse(e["expanded"], loc) for e in d["equations"]]
    res = {
        "grouped": int(sum(sp.count_ops(e) for e in grouped + gdefs)),
        "expanded": int(sum(sp.count_ops(e) for e in expanded)),
    }
    res["grouped_cse"] = cse_ops(grouped + gdefs)
    # consistency of the two printed forms: grouped (groups substituted) == expanded
    gsub = {sp.Symbol(k): v for k, v in zip(d["groups"], gdefs)}
    res["grouped_eq_expanded"] = all(sp.expand(g.xreplace(gsub) - x) == 0
                                     for g, x in zip(grouped, expanded))
    return res


def make_states(d, count, rng):
    import numpy as np
    n = len(d["coordinates"])
    ks, spins = kinds(d), spin_flags(d)
    q = np.empty((count, n))
    qd = np.empty((count, n))
    for i in range(n):
        lim = np.pi if ks[i] == "revolute" else 0.3
        q[:, i] = rng.uniform(-lim, lim, count)
        vl = 1500.0 if spins[i] else 3.0
        qd[:, i] = rng.uniform(-vl, vl, count)
    qdd = rng.uniform(-20, 20, (count, n))
    return np.hstack([q, qd, qdd])


def write_csv(path, d, states):
    n = len(d["coordinates"])
    cols, idx = [], []
    for i, c in enumerate(d["coordinates"]):
        cols += [c, c + "_dot", c + "_ddot"]
        idx += [i, n + i, 2 * n + i]
    with open(path, "w") as fh:
        fh.write(",".join(cols) + "\n")
        for row in states:
            fh.write(",".join(repr(float(row[k])) for k in idx) + "\n")


def read_tau(text, d):
    import numpy as np
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    header = lines[0].split(",")
    data = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    order = [header.index("tau_" + c) for c in d["coordinates"]]
    return data[:, order]


def rel_diff(a, b):
    import numpy as np
    floor = 1e-6 * np.abs(b).max(axis=0)
    floor = np.where(floor > 0, floor, 1e-300)
    den = np.maximum(np.abs(b), floor)
    r = np.abs(a - b) / den
    k = np.unravel_index(np.argmax(r), r.shape)
    return float(r.max()), int(k[1])


def fmt_s(x):
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if x >= 100:
        return f"{x:.0f} s"
    if x >= 1:
        return f"{x:.2f} s"
    if x >= 1e-3:
        return f"{x * 1e3:.3g} ms"
    return f"{x * 1e6:.3g} us"


def fmt_ratio(x):
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if x >= 100:
        return f"{x:,.0f}x"
    if x >= 10:
        return f"{x:.0f}x"
    return f"{x:.2g}x"


def fmt_int(x):
    return "-" if x is None else (x if isinstance(x, str) else f"{x:,}")


def fmt_e(x):
    return "-" if x is None else (x if isinstance(x, str) else f"{x:.1e}")


def table(headers, rows, markdown):
    if markdown:
        out = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
        out += ["| " + " | ".join(r) + " |" for r in rows]
        return "\n".join(out)
    w = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(headers)]
    line = lambda cells: "  ".join(c.rjust(w[i]) if i else c.ljust(w[i]) for i, c in enumerate(cells))
    return "\n".join([line(headers), line(["-" * x for x in w])] + [line(r) for r in rows])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", nargs="+", default=DEFAULT_CASES)
    ap.add_argument("--limit", type=float, default=600.0)
    ap.add_argument("--states", type=int, default=200)
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--methods", nargs="+", default=["lagrange", "kane"], choices=["lagrange", "kane"])
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--no-build", action="store_true",
                    help="skip cargo build and use the existing TARGET/release/gyrodyn")
    # worker mode (internal)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--method", help=argparse.SUPPRESS)
    ap.add_argument("--json", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    ap.add_argument("--states-file", help=argparse.SUPPRESS)
    ap.add_argument("--derive-only", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.repeats < 1 or args.runs < 1:
        ap.error("--repeats and --runs must be at least 1")
    if args.worker:
        try:
            return worker(args)
        except Exception:
            emit({"phase": "error", "error": traceback.format_exc().strip().splitlines()[-1]})
            traceback.print_exc()
            return 1

    global GYRODYN
    import numpy as np
    import sympy as sp
    if not args.no_build:
        print("building gyrodyn (cargo build --release -p gyrodyn) ...", file=sys.stderr)
        r = subprocess.run(["cargo", "build", "--release", "-p", "gyrodyn"], cwd=ROOT,
                           stdout=subprocess.DEVNULL)
        if r.returncode != 0:
            sys.exit(f"cargo build --release -p gyrodyn failed (exit {r.returncode}); "
                     f"fix the build, or pass --no-build to use the existing {GYRODYN}")
    if not os.path.exists(GYRODYN):
        sys.exit(f"{GYRODYN} does not exist; build it with cargo build --release -p gyrodyn "
                 f"(cargo's target directory here is {TARGET})")
    os.makedirs(WORK, exist_ok=True)
    # use a private copy, so that a concurrent `cargo build` cannot swap the
    # binary in the middle of the run
    import shutil
    copy = os.path.join(WORK, "gyrodyn")
    shutil.copy2(GYRODYN, copy)
    GYRODYN = copy
    rev = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT,
                         capture_output=True, text=True).stdout.strip() or "unknown"
    print(f"sympy {sp.__version__}, numpy {np.__version__}, python {sys.version.split()[0]}; "
          f"{gyrodyn('--version').stdout.strip()} at commit {rev}; limit {args.limit:g} s per phase; "
          f"{args.states} states (seed {args.seed}); SymPy derivations: {args.repeats} repeats; "
          f"gyrodyn timings: batches of {args.runs} runs, one before each SymPy derivation; "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")

    results = []
    for case in args.cases:
        spec = spec_path(case)
        rel = os.path.relpath(spec, ROOT)
        r = gyrodyn("derive", spec, "--format", "json")
        if r.returncode != 0:
            print(f"\n== {rel}: gyrodyn derive failed ({r.returncode}): {r.stderr.strip()}")
            continue
        d = json.loads(r.stdout)
        n = len(d["coordinates"])
        name = d.get("name") or os.path.splitext(os.path.basename(spec))[0]
        cdir = os.path.join(WORK, name)
        os.makedirs(cdir, exist_ok=True)
        jpath = os.path.join(cdir, "model.json")
        with open(jpath, "w") as fh:
            fh.write(r.stdout)
        print(f"\n== {rel}: {name}, {n} DOF ({', '.join(d['coordinates'])}), "
              f"{len(d['model']['bodies'])} bodies")
        sys.stdout.flush()

        row = {"case": name, "dof": n}
        batches = []
        fl = row["flops"] = gyrodyn_flops(spec)
        po = printed_ops(d)
        row["po"] = po
        print(f"  gyrodyn ops: inverse_dynamics {fl['total']} (add {fl['add']}, mul {fl['mul']}, "
              f"div {fl['div']}, trig {fl['trig']}); printed count_ops: grouped+groups {po['grouped']}, "
              f"expanded {po['expanded']}, grouped+groups after cse {po['grouped_cse']}; "
              f"grouped == expanded: {po['grouped_eq_expanded']}")

        rng = np.random.default_rng(args.seed)
        states = make_states(d, args.states, rng)
        spath = os.path.join(cdir, "states.npy")
        np.save(spath, states)
        cpath = os.path.join(cdir, "states.csv")
        write_csv(cpath, d, states)
        ev = gyrodyn("eval", spec, "--input", cpath)
        if ev.returncode != 0:
            print(f"  gyrodyn eval failed ({ev.returncode}): {ev.stderr.strip()}")
            tau_g = None
        else:
            tau_g = read_tau(ev.stdout, d)

        taus = {}
        for method in args.methods:
            out = os.path.join(cdir, f"tau_{method}.npy")
            if os.path.exists(out):
                os.remove(out)
            reps = []
            for k in range(args.repeats):
                gb = gyrodyn_times(spec, args.runs)
                batches.append(gb)
                rk = run_worker(method, jpath, spath, out, args.limit,
                                os.path.join(cdir, f"{method}{'' if k == 0 else k + 1}.log"), derive_only=k > 0)
                if k == 0:
                    res = rk
                dv = rk.get("derive")
                if not isinstance(dv, dict):
                    if k > 0:
                        why = "timed out" if dv == "timeout" else rk.get("error", "failed")
                        print(f"  SymPy {method} repeat {k + 1}: derivation {why}; {k} repeats kept")
                    break
                reps.append({"cpu": dv["cpu"], "wall": dv["wall"], "g": gb})
            res["repeats"] = reps
            row[method] = res
            label = "Lagrange" if method == "lagrange" else "Kane"
            parts = []
            st = res.get("setup")
            if isinstance(st, dict):
                c = st["check"]
                parts.append(f"setup {fmt_s(st['cpu'])} (construction check: pos {c['pos']:.1e} m, "
                             f"dcm/inertia {c['dcm']:.1e}, omega {c['omega']:.1e}, vel {c['vel']:.1e})")
            for ph in PHASES[1:]:
                v = res.get(ph)
                if v == "timeout":
                    parts.append(f"{ph} > {args.limit:g} s (killed)")
                elif isinstance(v, dict):
                    if ph == "derive":
                        cpus = [rp["cpu"] for rp in reps]
                        walls = [rp["wall"] for rp in reps]
                        parts.append(f"derive {fmt_s(statistics.median(cpus))} CPU "
                                     f"(min-max of {len(cpus)}: {fmt_s(min(cpus))}-{fmt_s(max(cpus))}), "
                                     f"wall {fmt_s(statistics.median(walls))} "
                                     f"({fmt_s(min(walls))}-{fmt_s(max(walls))})")
                    elif ph == "cse":
                        parts.append(f"cse {fmt_s(v['cpu'])}: {v['ops']:,} ops ({v['n_replacements']} "
                                     f"replacements {v['ops_replacements']:,} + reduced {v['ops_reduced']:,})")
                    elif ph == "variants":
                        parts.append(f"cse ops with the full M {v['ops_full_M']:,}, with generic "
                                     f"numeric parameters {v['ops_numeric_params']:,}")
                    elif ph == "numeric":
                        parts.append(f"lambdify+eval {fmt_s(v['cpu'])}")
                    elif ph == "raw":
                        parts.append(f"count_ops without cse {v['ops']:,}")
            if "error" in res:
                parts.append(f"ERROR: {res['error']}")
            if isinstance(res.get("numeric"), dict) and os.path.exists(out):
                taus[method] = np.load(out)
                if tau_g is not None:
                    rd, col = rel_diff(taus[method], tau_g)
                    res["rel"] = rd
                    parts.append(f"max rel diff vs gyrodyn {rd:.2e} (worst: tau_{d['coordinates'][col]})")
            print(f"  SymPy {label}: " + "; ".join(parts))
            sys.stdout.flush()
        if "lagrange" in taus and "kane" in taus:
            rd, col = rel_diff(taus["lagrange"], taus["kane"])
            row["lk_rel"] = rd
            print(f"  SymPy Lagrange vs Kane: max rel diff {rd:.2e} (worst: tau_{d['coordinates'][col]})")
        if tau_g is not None:
            print(f"  |tau| scale (gyrodyn, max over states): " + ", ".join(
                f"{c} {v:.3g}" for c, v in zip(d["coordinates"], np.abs(tau_g).max(axis=0))))
        if not batches:
            batches.append(gyrodyn_times(spec, args.runs))
        g = row["g"] = gyrodyn_summary(batches)
        pc, pw, dg = g["process_cpu"], g["process_wall"], g["derive_group"]
        print(f"  gyrodyn ({g['runs']} runs in {len(batches)} batches; median, quartiles): process CPU "
              f"{fmt_s(pc[1])} ({fmt_s(pc[0])}-{fmt_s(pc[2])}), wall {fmt_s(pw[1])} "
              f"({fmt_s(pw[0])}-{fmt_s(pw[2])}); in process (wall): derive+group {fmt_s(dg[1])} "
              f"({fmt_s(dg[0])}-{fmt_s(dg[2])}); read+parse+validate {g['read_ms']:.3f} ms, derive "
              f"{g['derive_ms']:.3f} ms, group {g['group_ms']:.3f} ms, print {g['print_ms']:.3f} ms, "
              f"total {g['total_ms']:.3f} ms")
        for method in args.methods:
            reps = row[method]["repeats"]
            if reps:
                rr = repeat_ratios(reps)
                print(f"  SymPy {method} / gyrodyn per repeat: process (CPU/CPU) "
                      + ", ".join(fmt_ratio(x) for x in rr["process"]) + "; derive (wall/wall) "
                      + ", ".join(fmt_ratio(x) for x in rr["derive"]))
        sys.stdout.flush()
        results.append(row)

    print_summary(results, args)
    return 0


def print_summary(results, args):
    lim = f"> {args.limit:g} s"

    def phase(row, m, ph):
        res = row.get(m)
        if not res:
            return None
        v = res.get(ph)
        if v == "timeout" or any(res.get(p) == "timeout" for p in PHASES[:PHASES.index(ph)]):
            return lim
        return v if isinstance(v, dict) else None

    def spread(v, f):
        """median (min-max) of v, each formatted by f"""
        if len(v) == 1:
            return f(v[0])
        return f"{f(statistics.median(v))} ({f(min(v))}-{f(max(v))})"

    def iqr(q, f):
        return f"{f(q[1])} ({f(q[0])}-{f(q[2])})"

    trows, orows, arows = [], [], []
    for row in results:
        g, n = row["g"], row["dof"]
        cells = [row["case"], str(n), iqr(g["process_cpu"], fmt_s), fmt_s(g["process_wall"][1]),
                 iqr(g["derive_group"], fmt_s)]
        for m in ("lagrange", "kane"):
            v = phase(row, m, "derive")
            reps = (row.get(m) or {}).get("repeats") or []
            if isinstance(v, dict) and reps:
                rr = repeat_ratios(reps)
                cells += [spread([rp["cpu"] for rp in reps], fmt_s), spread(rr["process"], fmt_ratio),
                          spread(rr["derive"], fmt_ratio)]
            elif v == lim:
                cells += [lim, "> " + fmt_ratio(args.limit / g["process_cpu"][1]),
                          "> " + fmt_ratio(args.limit / g["derive_group"][1])]
            else:
                cells += ["-", "-", "-"]
        trows.append(cells)

        gops = row["flops"]["total"]
        sy = {}
        cells = [row["case"], str(n), fmt_int(gops), fmt_int(row["po"]["grouped"]),
                 fmt_int(row["po"]["expanded"]), fmt_int(row["po"]["grouped_cse"])]
        for m in ("lagrange", "kane"):
            v = phase(row, m, "cse")
            if isinstance(v, dict):
                sy[m] = v["ops"]
                cells.append(fmt_int(v["ops"]))
            else:
                cells.append(v or "-")
            v = phase(row, m, "variants")
            if isinstance(v, dict):
                cells += [fmt_int(v["ops_full_M"]), fmt_int(v["ops_numeric_params"])]
            else:
                cells += [v or "-", v or "-"]
        cells.append(f"{2 * n * n:,}")
        cells.append(f"{gops / min(sy.values()):.2f}" if sy else "-")
        orows.append(cells)

        cells = [row["case"], str(n)]
        for m in ("lagrange", "kane"):
            res = row.get(m) or {}
            v = res.get("rel")
            if v is None and phase(row, m, "numeric") == lim:
                v = lim
            elif v is None and res.get("error"):
                v = "error"
            cells.append(fmt_e(v))
        cells.append(fmt_e(row.get("lk_rel")))
        cells.append(str(args.states))
        arows.append(cells)

    md = args.markdown
    print("\n## Derivation time\n")
    print(table(["case", "DOF", "gyrodyn process CPU", "process wall", "gyrodyn derive",
                 "SymPy Lagrange CPU", "L / process", "L / derive", "SymPy Kane CPU", "K / process",
                 "K / derive"], trows, md))
    print("\n## Operation counts\n")
    print(table(["case", "DOF", "gyrodyn inv_dyn", "printed grouped", "printed expanded",
                 "printed grouped cse", "L cse", "L full-M", "L num-par", "K cse", "K full-M",
                 "K num-par", "+asm 2n^2", "gyrodyn / min(L,K cse)"], orows, md))
    print("\n## Numeric cross-check (max relative difference of tau)\n")
    print(table(["case", "DOF", "Lagrange vs gyrodyn", "Kane vs gyrodyn", "Lagrange vs Kane", "states"],
                arows, md))
    print(f"""
Time: gyrodyn process CPU = user + system CPU time of the whole `gyrodyn derive SPEC`
process (resource.getrusage(RUSAGE_CHILDREN) deltas around subprocess.run), median
(quartiles) of {args.runs} runs before each SymPy derivation, all pooled; process wall =
the same runs' median wall time; gyrodyn derive = in-process derive + group, wall
time, from `gyrodyn derive --timings`, median (quartiles). SymPy Lagrange / Kane CPU
= CPU time (process_time) of the derivation calls only, unsimplified, each in a fresh
process, median (min-max) of {args.repeats} repeats: Lagrange = potential energies,
Lagrangian(N, *bodies), LagrangesMethod(L, q, frame=N), form_lagranges_equations(),
mass_matrix, forcing; Kane = loads, KanesMethod(N, q, u, kd_eqs=[q' - u]),
kanes_equations(bodies, loads), mass_matrix, forcing. The shared kinematics set-up
(frames, points, velocities) is excluded. Ratios use one clock on both sides and are
formed per repeat against the gyrodyn batch timed just before it, median (min-max)
over the repeats: "L / process" = SymPy CPU s / gyrodyn process CPU s; "L / derive"
= SymPy wall s / gyrodyn in-process wall s.

Ops: gyrodyn inv_dyn = `gyrodyn emit SPEC --flops` inverse_dynamics total (add +
mul + div + trig per call of the generated code after CSE/Horner; parameter-only
constants are precomputed once and not counted). printed * = sympy.count_ops of
gyrodyn's printed equations (grouped rhs + group definitions; expanded rhs; grouped
rhs + group definitions after sympy.cse). L / K cse = SymPy Lagrange / Kane:
count_ops (each binary ADD/SUB/MUL/DIV, NEG, POW, sin, cos = 1) of sympy.cse's
replacements + reduced expressions for the upper triangle of the mass matrix + the
forcing vector ("full-M": all n^2 entries; "num-par": parameters replaced by generic
nonzero numbers first, so that parameter-only arithmetic folds as in gyrodyn's
precomputed constants). Computing tau = M qdd - forcing needs "+asm" more.
Ratio = gyrodyn inv_dyn / min(L cse, K cse).

Cross-check: max over states and coordinates i of |a - b| / max(|b|, 1e-6 * max over
states |b_i|); b = gyrodyn eval (for "Lagrange vs Kane", b = Kane); SymPy tau =
M qdd - forcing + b_i qd_i with M symmetric from its upper triangle.""")


if __name__ == "__main__":
    # --help needs no SymPy: print it without creating the venv.
    if "--worker" not in sys.argv and not {"-h", "--help"} & set(sys.argv[1:]):
        set_paths()
        ensure_venv_and_reexec()
    sys.exit(main())
