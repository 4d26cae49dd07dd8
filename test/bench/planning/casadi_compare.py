#!/usr/bin/env python3
"""floe against CasADi + IPOPT on the same planning-problem files, alternately in one run.

Run by hand through casadi_compare.sh (it makes its own virtual environment
with CasADi 3.8 from PyPI; nothing in scripts/setup or CI needs it):

    test/bench/planning/casadi_compare.sh [--rounds R] [--load K] [--floe build/bin/floe] FILE.json ...

Each round solves every file once with floe (`floe plan FILE`, an STP with
--no-certify; its solve_time_s: the solve alone) and once with CasADi (the same NLP written
from shared/spec/planning-problem.md: states and inputs as variables, the
RK4 steps as equality constraints, IPOPT with MUMPS, exact Hessian, tol 1e-6,
max_iter 500, from the spec's default guess; IPOPT's own wall time of the
solve, after one untimed solve that builds the derivatives). --load K keeps K busy processes
spinning beside both for the whole run. Prints the median of each and the
ratio.
"""
import argparse
import json
import math
import multiprocessing
import statistics
import subprocess
import sys
import time

import casadi as ca
import numpy as np


def spin():
    while True:
        pass


def rk4(eta, nu, dt):
    def f(s):
        x, y, z, th, psi = s[0], s[1], s[2], s[3], s[4]
        u, q, r = nu[0], nu[1], nu[2]
        return ca.vertcat(u * ca.cos(psi) * ca.cos(th), u * ca.sin(psi) * ca.cos(th), -u * ca.sin(th), q,
                          r / ca.cos(th))

    k1 = f(eta)
    k2 = f(eta + 0.5 * dt * k1)
    k3 = f(eta + 0.5 * dt * k2)
    k4 = f(eta + dt * k3)
    return eta + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def rk4_numeric(eta, nu, dt):
    def f(s):
        x, y, z, th, psi = s
        u, q, r = nu
        return np.array([u * math.cos(psi) * math.cos(th), u * math.sin(psi) * math.cos(th), -u * math.sin(th), q,
                         r / math.cos(th)])

    k1 = f(eta)
    k2 = f(eta + 0.5 * dt * k1)
    k3 = f(eta + 0.5 * dt * k2)
    k4 = f(eta + dt * k3)
    return eta + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def gp_terms(gp):
    """Posterior mean and latent variance at a symbolic 3-vector p (SE-ARD kernel)."""
    X = np.asarray(gp["X"], dtype=float).reshape(-1, 3)
    y = np.asarray(gp["y"], dtype=float)
    s2 = gp["signal_std"] ** 2
    inv_l2 = 1.0 / np.asarray(gp["lengthscales"], dtype=float) ** 2
    prior = gp["prior_mean"]

    def m0_num(P):
        if prior["type"] == "constant":
            return np.full(len(P), prior["value"])
        c = np.asarray(prior["center"]), 1.0 / np.asarray(prior["lengthscales"], dtype=float) ** 2
        return prior["amplitude"] * np.exp(-(((P - c[0]) ** 2) * c[1]).sum(axis=1))

    def m0(p):
        if prior["type"] == "constant":
            return prior["value"]
        c, il = np.asarray(prior["center"]), 1.0 / np.asarray(prior["lengthscales"], dtype=float) ** 2
        return prior["amplitude"] * ca.exp(-sum(((p[i] - c[i]) ** 2) * il[i] for i in range(3)))

    n = len(y)
    if n == 0:
        return lambda p: (m0(p), s2)
    d = X[:, None, :] - X[None, :, :]
    K = s2 * np.exp(-0.5 * (d ** 2 * inv_l2).sum(axis=2)) + gp["noise_std"] ** 2 * np.eye(n)
    Kinv = np.linalg.inv(K)
    alpha = Kinv @ (y - m0_num(X))
    Xd, Kd, ad = ca.DM(X), ca.DM(Kinv), ca.DM(alpha)

    def terms(p):
        diff = Xd - ca.repmat(ca.transpose(p), n, 1)
        k = s2 * ca.exp(-0.5 * ca.mtimes(diff ** 2, ca.DM(inv_l2)))
        return m0(p) + ca.dot(k, ad), s2 - ca.dot(k, ca.mtimes(Kd, k))

    return terms


def build(problem):
    N, dt = problem["horizon"]["steps"], problem["horizon"]["dt"]
    b = problem["bounds"]
    opti = ca.Opti()
    U = opti.variable(3, N)
    E = opti.variable(5, N)  # eta_1 .. eta_N
    eta0 = ca.DM(problem["state"])
    prev = eta0
    for k in range(N):
        opti.subject_to(E[:, k] == rk4(prev, U[:, k], dt))
        prev = E[:, k]
    for i, key in enumerate(("u", "q", "r")):
        opti.subject_to(opti.bounded(b[key][0], U[i, :], b[key][1]))
    for i, key in enumerate(("x", "y", "z", "theta")):
        opti.subject_to(opti.bounded(b[key][0], E[i, :], b[key][1]))
    ice = problem.get("ice")
    if ice:
        opti.subject_to(E[2, :] >= ice["draft"] + ice["min_clearance"])
    for ridge in problem.get("ridges", []):
        c, a = ridge["center"], ridge["semi_axes"]
        for k in range(N):
            opti.subject_to(sum(((E[i, k] - c[i]) / a[i]) ** 2 for i in range(3)) >= 1)
    if problem["kind"] == "ltp":
        w = problem["weights"]
        terms = gp_terms(problem["gp"])
        f = 0
        for k in range(N):
            m, v = terms(E[0:3, k])
            f -= w["variance"] * v ** 2 + w["mean"] * m ** 2
            f += sum(w["input"][i] * U[i, k] ** 2 for i in range(3))
        nu_ref = np.zeros((N, 3))
    else:
        ref, wt = problem["reference"], problem["weights"]["tracking"]
        nu_ref = np.array([ref["inputs"][min(int(math.floor((ref["offset"] + j * dt) / ref["dt"])), len(ref["inputs"]) - 1)]
                           for j in range(N)])
        f = sum(wt[i] * (U[i, k] - nu_ref[k, i]) ** 2 for k in range(N) for i in range(3))
    opti.minimize(f)
    # The spec's default guess: [u_min, 0, 0] rolled out, states clipped to their bounds.
    u0 = np.array([b["u"][0], 0.0, 0.0])
    s = np.asarray(problem["state"], dtype=float)
    states = []
    for k in range(N):
        s = rk4_numeric(s, u0, dt)
        states.append(s.copy())
    S = np.array(states).T
    for i, key in enumerate(("x", "y", "z", "theta")):
        S[i] = np.clip(S[i], b[key][0], b[key][1])
    if ice:
        S[2] = np.maximum(S[2], ice["draft"] + ice["min_clearance"])
    opti.set_initial(U, np.tile(u0[:, None], (1, N)))
    opti.set_initial(E, S)
    opti.solver("ipopt", {"print_time": False},
                {"print_level": 0, "tol": 1e-6, "max_iter": 500, "linear_solver": "mumps", "sb": "yes"})
    return opti


def solve_casadi(opti):
    t0 = time.perf_counter()
    try:
        sol = opti.solve()
        obj, ok = float(sol.value(opti.f)), True
    except RuntimeError:
        obj, ok = float(opti.debug.value(opti.f)), False
    stats = opti.stats()
    # IPOPT's own wall time inside the solver (as floe's solve_time_s), else the call's.
    t = float(stats.get("t_wall_total", time.perf_counter() - t0))
    return t, obj, int(stats.get("iter_count", -1)), ok


def solve_floe(floe, path, kind):
    # An STP with Ipopt from the default guess, as CasADi solves it (not the
    # certified reference floe plan answers a feasible reference with).
    extra = ["--no-certify"] if kind == "stp" else []
    out = subprocess.run([floe, "plan", path] + extra, check=True, capture_output=True, text=True).stdout
    a = json.loads(out)
    return a["solve_time_s"], a["objective"], a["iterations"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--load", type=int, default=0)
    ap.add_argument("--floe", default="build/bin/floe")
    args = ap.parse_args()
    if args.rounds < 1 or not 0 <= args.load <= 64:
        ap.error("--rounds >= 1 and --load in 0..64")
    problems = []
    for path in args.files:
        with open(path) as fh:
            problems.append((path, json.load(fh)))
    busy = [multiprocessing.Process(target=spin, daemon=True) for _ in range(args.load)]
    for p in busy:
        p.start()
    try:
        built = [(path, pr, build(pr)) for path, pr in problems]
        for _, _, opti in built:
            solve_casadi(opti)  # the first solve also builds the derivatives: not timed
        times = {path: {"floe": [], "casadi": []} for path, _ in problems}
        info = {}
        for r in range(args.rounds):
            for path, pr, opti in built:
                order = ("floe", "casadi") if r % 2 == 0 else ("casadi", "floe")
                for who in order:
                    if who == "floe":
                        t, obj, it = solve_floe(args.floe, path, pr["kind"])
                        info[(path, who)] = (obj, it)
                    else:
                        t, obj, it, ok = solve_casadi(opti)
                        info[(path, who)] = (obj, it if ok else f"{it} (not solved)")
                    times[path][who].append(t)
            print(f"casadi_compare: round {r + 1}/{args.rounds} done", file=sys.stderr)
    finally:
        for p in busy:
            p.terminate()
        for p in busy:
            p.join()
    print(f"median solve time over {args.rounds} rounds (ms) beside {args.load} busy processes; CasADi {ca.__version__}")
    print(f"{'file':<16} {'floe':>9} {'casadi':>10} {'ratio':>7}  objective floe / casadi (iterations)")
    for path, _ in problems:
        f, c = statistics.median(times[path]["floe"]), statistics.median(times[path]["casadi"])
        name = path.rsplit("/", 1)[-1].removesuffix(".json")
        (fo, fi), (co, ci) = info[(path, "floe")], info[(path, "casadi")]
        print(f"{name:<16} {1e3 * f:9.2f} {1e3 * c:10.2f} {c / f:7.1f}x  {fo:.6g} ({fi}) / {co:.6g} ({ci})")


if __name__ == "__main__":
    main()
