#!/usr/bin/env python3
"""Minimum-time trajectory of one UAV of a `shipland plan` problem, by direct collocation.

The planner (components/planner) searches a 3-parameter family of trajectories
(quintic paths in the virtual arc tau, a quartic airspeed V(tau)) for the least
time of flight. This script poses the *same* single-UAV problem as an optimal
control problem -- the same point-mass model, the same wind in the ship's frame,
the same limits (without the planner's search margin) and, by default, the same
boundary conditions at both ends -- and solves it by Hermite-Simpson direct
collocation with a free final time, with IPOPT (through CasADi). It is solved
twice, once from the planner's own plan (interpolated) and once from a
straight-line guess; the better is kept. The gap (t_planner - t_coll) / t_coll
then measures how near-optimal the planner's plan is.

Model (components/planner/src/dynamics.rs, problem.rs, constraints.rs), {U} East-
North-Up in the ship's frame, mu counter-clockwise from East, phi > 0 right wing
down, W the constant wind (air velocity relative to the ship):

    x' = V cos(gam) cos(mu) + W_x,  y' = V cos(gam) sin(mu) + W_y,  z' = V sin(gam) + W_z
    V'   = (T - D)/m - g sin(gam)
    gam' = g (n_z cos(phi) - cos(gam)) / V
    mu'  = -g n_z sin(phi) / (V cos(gam))
    nu'  = (dT - nu) / t_delta          (shaft-speed fraction, engine lag)
    T = T_max nu^2,  q = rho(z) V^2 / 2,  C_L = n_z m g / (q S),  D = q S (C_D0 + k C_L^2)
    rho(z): the ISA troposphere (shipland_aircraft::aero::isa_density)

states x, y, z, V, gam, mu, nu, dT, n_z, phi; controls d(dT)/dt, d(n_z)/dt,
d(phi)/dt (so that the rate limits are bounds on the controls).

Run with --help for the options.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import time

import numpy as np

G = 9.80665
RHO0 = 1.225
ISA_T0 = 288.15
ISA_L = 0.0065
ISA_R = 287.05287
ISA_N = G / (ISA_R * ISA_L) - 1.0


# --------------------------------------------------------------------------- RON


class RonError(ValueError):
    pass


_TOKEN = re.compile(
    r"""
    (?P<ws>\s+)
  | (?P<line_comment>//[^\n]*)
  | (?P<block_comment>/\*.*?\*/)
  | (?P<string>"(?:[^"\\]|\\.)*")
  | (?P<number>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)
  | (?P<ident>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<punct>[()\[\]{},:])
    """,
    re.VERBOSE | re.DOTALL,
)


def _tokenize(text: str):
    pos = 0
    out = []
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            line = text.count("\n", 0, pos) + 1
            raise RonError(f"RON: cannot read {text[pos:pos + 20]!r} at line {line}")
        kind = m.lastgroup
        if kind not in ("ws", "line_comment", "block_comment"):
            out.append((kind, m.group()))
        pos = m.end()
    return out


def parse_ron(text: str):
    """The subset of RON the problem files use: structs (named or not), tuples,
    lists, maps, enum variants with or without fields, numbers, strings, bools.
    A struct is a dict; a named struct or variant with fields gets '__variant__';
    a bare variant (e.g. `NelderMead`) is the string."""
    toks = _tokenize(text)
    i = 0

    def peek(k=0):
        return toks[i + k] if i + k < len(toks) else (None, None)

    def expect(v):
        nonlocal i
        if peek()[1] != v:
            raise RonError(f"RON: expected {v!r}, found {peek()[1]!r}")
        i += 1

    def value():
        nonlocal i
        kind, tok = peek()
        if kind == "number":
            i += 1
            return float(tok)
        if kind == "string":
            i += 1
            return json.loads(tok)
        if kind == "ident":
            i += 1
            if tok in ("true", "false"):
                return tok == "true"
            if tok == "None":
                return None
            if peek()[1] == "(":
                inner = group("(", ")")
                if tok == "Some":
                    return inner[0] if isinstance(inner, list) else inner
                if isinstance(inner, dict):
                    inner["__variant__"] = tok
                    return inner
                return {"__variant__": tok, "__args__": inner}
            return tok
        if tok == "(":
            return group("(", ")")
        if tok == "[":
            return group("[", "]")
        if tok == "{":
            return mapping()
        raise RonError(f"RON: unexpected {tok!r}")

    def group(open_, close):
        nonlocal i
        expect(open_)
        is_struct = peek()[0] == "ident" and peek(1)[1] == ":"
        items = {} if is_struct else []
        while peek()[1] != close:
            if is_struct:
                key = peek()[1]
                i += 1
                expect(":")
                items[key] = value()
            else:
                items.append(value())
            if peek()[1] == ",":
                i += 1
            elif peek()[1] != close:
                raise RonError(f"RON: expected ',' or {close!r}, found {peek()[1]!r}")
        expect(close)
        return items

    def mapping():
        nonlocal i
        expect("{")
        out = {}
        while peek()[1] != "}":
            k = value()
            expect(":")
            out[k] = value()
            if peek()[1] == ",":
                i += 1
        expect("}")
        return out

    v = value()
    if i != len(toks):
        raise RonError(f"RON: trailing input at {peek()[1]!r}")
    return v


# ------------------------------------------------------------------ the problem


def isa_density(h):
    """ISA troposphere density (aero.rs: clamped to [-1000, 11000] m)."""
    import casadi as ca

    if isinstance(h, (float, int, np.floating, np.ndarray)):
        hh = np.clip(h, -1000.0, 11000.0)
        return RHO0 * (1.0 - ISA_L * hh / ISA_T0) ** ISA_N
    return RHO0 * (1.0 - ISA_L * ca.fmin(ca.fmax(h, -1000.0), 11000.0) / ISA_T0) ** ISA_N


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def direction_unit(course_deg, gamma_deg):
    c, g = math.radians(course_deg), math.radians(gamma_deg)
    return np.array([math.cos(g) * math.cos(c), math.cos(g) * math.sin(c), math.sin(g)])


class Setup:
    """The single-UAV problem, read from the problem file as the planner reads it."""

    def __init__(self, ron: dict, uav_name: str | None):
        v = ron["vehicle"]
        self.m = v["mass_kg"]
        self.S = v["wing_area_m2"]
        self.cd0 = v["cd0"]
        self.k = v["k_induced"]
        self.cl_max = v["cl_max"]
        self.T_max = v["thrust_max_n"]
        self.t_delta = v["t_delta_s"]
        self.nz_min, self.nz_max = v["n_z_min"], v["n_z_max"]
        self.nz_rate = v["n_z_rate_max_per_s"]
        self.phi_max = math.radians(v["phi_max_deg"])
        self.roll_rate = math.radians(v["roll_rate_max_deg_s"])
        self.dT_min, self.dT_max = v["delta_t_min"], v["delta_t_max"]
        self.dT_rate = v["delta_t_rate_max_per_s"]
        self.V_min, self.V_max = v["airspeed_min_mps"], v["airspeed_max_mps"]
        self.acc_max = v["acceleration_max_mps2"]
        self.climb_max = v["climb_rate_max_mps"]
        self.sink_max = v["sink_rate_max_mps"]
        self.wind = np.array(ron.get("wind_mps", [0.0, 0.0, 0.0]), dtype=float)
        self.floor = ron["altitude_floor_m"]
        self.ceiling = ron["altitude_ceiling_m"]
        self.margin = ron.get("margin", 0.03)
        law = ron.get("speed_law", "Polynomial")
        self.law = law if isinstance(law, str) else law["__variant__"]
        uavs = ron["uavs"]
        if uav_name is None:
            if len(uavs) != 1:
                names = [u["name"] for u in uavs]
                raise SystemExit(f"the problem has {len(uavs)} UAVs {names}; choose one with --uav")
            u = uavs[0]
        else:
            found = [u for u in uavs if u["name"] == uav_name]
            if not found:
                raise SystemExit(f"no UAV named {uav_name!r} in the problem")
            u = found[0]
        self.name = u["name"]
        self.p0 = np.array(u["position_m"], dtype=float)
        self.V0 = u["airspeed_mps"]
        self.gam0 = math.radians(u.get("gamma_deg", 0.0))
        self.mu0 = math.radians(u["mu_deg"])
        arr = ron["arrival"]
        kind = arr["__variant__"]
        if kind == "Glideslope":
            self.pf = np.array(arr["top_m"], dtype=float)
            d = arr["direction"]
        elif kind == "Coordinated":
            self.pf = np.array(arr["point_m"], dtype=float)
            d = arr["directions"][self.name]
        else:
            raise SystemExit(f"unknown arrival {kind}")
        self.tf_dir = unit(direction_unit(d["course_deg"], d["gamma_deg"]))
        self.Vf = arr["airspeed_mps"]
        # The start: air velocity from (V0, gam0, mu0); ground tangent t0 = unit(va + W),
        # its horizontal left normal (planner.rs).
        va0 = self.V0 * np.array([
            math.cos(self.gam0) * math.cos(self.mu0),
            math.cos(self.gam0) * math.sin(self.mu0),
            math.sin(self.gam0),
        ])
        vg0 = va0 + self.wind
        h = math.hypot(vg0[0], vg0[1])
        self.t0 = unit(vg0)
        self.left0 = np.array([-vg0[1] / h, vg0[0] / h, 0.0])
        # Normal of the plane the planner's start acceleration lies in:
        # a(0) = lam lam' t0 + lam^2 kappa0 left0.
        self.n0 = unit(np.cross(self.t0, self.left0))
        # Two unit vectors normal to the arrival direction.
        e1 = np.cross(self.tf_dir, [0.0, 0.0, 1.0])
        if np.linalg.norm(e1) < 1e-9:
            e1 = np.cross(self.tf_dir, [1.0, 0.0, 0.0])
        self.e1 = unit(e1)
        self.e2 = unit(np.cross(self.tf_dir, self.e1))
        # Ground speed along tf_dir giving airspeed Vf (dynamics.rs ground_speed).
        c = float(self.tf_dir @ self.wind)
        self.Vg_f = c + math.sqrt(self.Vf ** 2 - float(self.wind @ self.wind) + c * c)
        # The planner's arrival airspeed rate (dynamics.rs Model::arrival_rate with the
        # throttle floor delta_t_min + 2 margin span, planner.rs): dV/dt at tf.
        floor_dt = self.dT_min + 2.0 * self.margin * (self.dT_max - self.dT_min)
        v_air = self.Vg_f * self.tf_dir - self.wind
        sg = v_air[2] / self.Vf
        cg = math.sqrt(max(0.0, 1.0 - sg * sg))
        qs = 0.5 * isa_density(self.pf[2]) * self.Vf ** 2 * self.S
        cl = cg * self.m * G / qs
        drag = qs * (self.cd0 + self.k * cl * cl)
        vdot = (self.T_max * floor_dt ** 2 - drag) / self.m - G * sg
        self.Vdot_f = max(vdot, 0.0)
        self.gam_f_air = math.asin(sg)
        self.mu_f_air = math.atan2(v_air[1], v_air[0])
        # Level-trim shaft speed at the start (planner.rs nu0; the throttle law's start).
        qs0 = 0.5 * isa_density(self.p0[2]) * self.V0 ** 2 * self.S
        cl0 = self.m * G / qs0
        self.nu_trim0 = math.sqrt(min(max(qs0 * (self.cd0 + self.k * cl0 ** 2) / self.T_max, 0.0), 1.0))
        self.final_airspeed_tol = ron.get("final_airspeed_tolerance_mps", 0.5)


# --------------------------------------------------------------------- dynamics

NX, NU = 10, 3
IX, IY, IZ, IV, IGAM, IMU, INU, IDT, INZ, IPHI = range(NX)


def rhs(s: Setup, X, U, lib):
    """State derivative; `lib` is casadi or numpy (X, U of either)."""
    x, y, z, V, gam, mu, nu, dT, nz, phi = (X[i] for i in range(NX))
    qS = 0.5 * isa_density(z) * V ** 2 * s.S
    CL = nz * s.m * G / qS
    D = qS * (s.cd0 + s.k * CL ** 2)
    T = s.T_max * nu ** 2
    cg, sg = lib.cos(gam), lib.sin(gam)
    Vdot = (T - D) / s.m - G * sg
    gdot = G * (nz * lib.cos(phi) - cg) / V
    mdot = -G * nz * lib.sin(phi) / (V * cg)
    return [
        V * cg * lib.cos(mu) + s.wind[0],
        V * cg * lib.sin(mu) + s.wind[1],
        V * sg + s.wind[2],
        Vdot,
        gdot,
        mdot,
        (dT - nu) / s.t_delta,
        U[0],
        U[1],
        U[2],
    ], CL


def accel(X, F, lib):
    """Ground (= air-velocity, W constant) acceleration from the state and its rate."""
    V, gam, mu = X[IV], X[IGAM], X[IMU]
    cg, sg, cm, sm = lib.cos(gam), lib.sin(gam), lib.cos(mu), lib.sin(mu)
    eV = [cg * cm, cg * sm, sg]
    eg = [-sg * cm, -sg * sm, cg]
    em = [-sm, cm, 0.0]
    return [F[IV] * eV[i] + V * F[IGAM] * eg[i] + V * cg * F[IMU] * em[i] for i in range(3)]


def ground_velocity(s, X, lib):
    V, gam, mu = X[IV], X[IGAM], X[IMU]
    return [
        V * lib.cos(gam) * lib.cos(mu) + s.wind[0],
        V * lib.cos(gam) * lib.sin(mu) + s.wind[1],
        V * lib.sin(gam) + s.wind[2],
    ]


# -------------------------------------------------------------------- collocation


def state_scale(s: Setup):
    L = max(float(np.linalg.norm(s.pf - s.p0)), 100.0)
    return np.array([L, L, 100.0, 10.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])


U_SCALE = None  # set per setup: the rate limits


def control_scale(s: Setup):
    return np.array([s.dT_rate, s.nz_rate, s.roll_rate])


def solve(s: Setup, N: int, guess: dict, bc: str, verbose: bool, max_iter: int, reg: float):
    """Hermite-Simpson (separated) collocation, N intervals, free tf. `guess` holds
    X (N+1, NX), Xm (N, NX), U (N+1, NU), Um (N, NU), tf."""
    import casadi as ca

    sx, su = state_scale(s), control_scale(s)
    opti = ca.Opti()
    Xs = opti.variable(NX, N + 1)
    Xms = opti.variable(NX, N)
    Us = opti.variable(NU, N + 1)
    Ums = opti.variable(NU, N)
    tfs = opti.variable()
    TF_SCALE = 100.0
    tf = TF_SCALE * tfs
    h = tf / N
    SX, SU = ca.DM(sx), ca.DM(su)

    # One symbolic function for f and the path-constraint expressions.
    xs = ca.MX.sym("x", NX)
    us = ca.MX.sym("u", NU)
    F, CL = rhs(s, xs, us, ca)
    Fv = ca.vertcat(*F)
    fun = ca.Function("f", [xs, us], [Fv, CL])

    def X_(k):
        return Xs[:, k] * SX

    def Xm_(k):
        return Xms[:, k] * SX

    def U_(k):
        return Us[:, k] * SU

    def Um_(k):
        return Ums[:, k] * SU

    fk = [fun(X_(k), U_(k)) for k in range(N + 1)]
    fm = [fun(Xm_(k), Um_(k)) for k in range(N)]

    for k in range(N):
        xk, xk1, xm = X_(k), X_(k + 1), Xm_(k)
        f0, f1, fmid = fk[k][0], fk[k + 1][0], fm[k][0]
        opti.subject_to((xm - 0.5 * (xk + xk1) - h / 8 * (f0 - f1)) / SX == 0)
        opti.subject_to((xk1 - xk - h / 6 * (f0 + 4 * fmid + f1)) / SX == 0)

    # Path constraints, the true limits, at every node and midpoint.
    samples = [(X_(k), fk[k]) for k in range(N + 1)] + [(Xm_(k), fm[k]) for k in range(N)]
    for X, (Fx, cl) in samples:
        opti.subject_to(opti.bounded(s.V_min, X[IV], s.V_max))
        opti.subject_to(opti.bounded(s.floor, X[IZ], s.ceiling))
        opti.subject_to(opti.bounded(s.nz_min, X[INZ], s.nz_max))
        opti.subject_to(opti.bounded(-s.phi_max, X[IPHI], s.phi_max))
        opti.subject_to(opti.bounded(s.dT_min, X[IDT], s.dT_max))
        opti.subject_to(opti.bounded(0.0, X[INU], 1.0))
        opti.subject_to(opti.bounded(-1.2, X[IGAM], 1.2))
        opti.subject_to(opti.bounded(-1.0, Fx[IV] / s.acc_max, 1.0))
        opti.subject_to(cl / s.cl_max <= 1.0)
        opti.subject_to(opti.bounded(-s.sink_max, Fx[IZ], s.climb_max))
    for k in range(N + 1):
        opti.subject_to(opti.bounded(-1.0, Us[:, k], 1.0))
    for k in range(N):
        opti.subject_to(opti.bounded(-1.0, Ums[:, k], 1.0))
    opti.subject_to(opti.bounded(0.01, tfs, 100.0))

    # Start: position, airspeed, flight-path angle, heading.
    X0, F0 = X_(0), fk[0][0]
    for i, val in ((IX, s.p0[0]), (IY, s.p0[1]), (IZ, s.p0[2])):
        opti.subject_to((X0[i] - val) / sx[i] == 0)
    opti.subject_to(X0[IV] == s.V0)
    opti.subject_to(X0[IGAM] == s.gam0)
    opti.subject_to(X0[IMU] == s.mu0)
    # End: position, airspeed, ground velocity along the arrival direction.
    XN, FN = X_(N), fk[N][0]
    for i, val in ((IX, s.pf[0]), (IY, s.pf[1]), (IZ, s.pf[2])):
        opti.subject_to((XN[i] - val) / sx[i] == 0)
    vgN = ca.vertcat(*ground_velocity(s, XN, ca))
    opti.subject_to(ca.dot(vgN, ca.DM(s.e1)) == 0)
    opti.subject_to(ca.dot(vgN, ca.DM(s.e2)) == 0)
    opti.subject_to(ca.dot(vgN, ca.DM(s.tf_dir)) >= 1.0)
    if s.law == "Throttle" and bc == "planner":
        opti.subject_to(opti.bounded(-s.final_airspeed_tol, XN[IV] - s.Vf, s.final_airspeed_tol))
    else:
        opti.subject_to(XN[IV] == s.Vf)
    if bc == "planner":
        # The planner's path: x''(0) = kappa0 left0 (any kappa0), x''(tf) = 0.
        a0 = ca.vertcat(*accel(X0, F0, ca))
        opti.subject_to(ca.dot(a0, ca.DM(s.n0)) == 0)
        aN = ca.vertcat(*accel(XN, FN, ca))
        opti.subject_to(ca.dot(aN, ca.DM(s.e1)) == 0)
        opti.subject_to(ca.dot(aN, ca.DM(s.e2)) == 0)
        if s.law == "Throttle":
            # The throttle law starts from the level trim's shaft speed.
            opti.subject_to(X0[INU] == s.nu_trim0)
        else:
            # The speed polynomial: V'(0) = 0 and V'(tauf) = the arrival rate.
            opti.subject_to(F0[IV] == 0)
            opti.subject_to(FN[IV] == s.Vdot_f)
    elif bc == "trim":
        # The physical start: steady, straight and level-trimmed flight
        # (n_z cos(phi) = cos(gam), phi = 0, shaft speed and throttle at the trim).
        opti.subject_to(X0[IPHI] == 0)
        opti.subject_to(F0[IGAM] == 0)
        opti.subject_to(F0[IV] == 0)
        opti.subject_to(X0[IDT] == X0[INU])
    # bc == "minimal": nothing more.

    # Minimum time, plus a small regularisation of the (scaled, |u| <= 1) control
    # rates, which picks the least-effort control on the singular arcs (without it
    # the rates chatter between their bounds at no cost). At the optimum
    # tf/100 + reg mean(u^2) <= tf*/100 + reg, so it lengthens tf by at most
    # 100 reg seconds (0.01 s for the default 1e-4).
    reg_term = (ca.sumsqr(Us) + ca.sumsqr(Ums)) / (NU * (2 * N + 1))
    opti.minimize(tfs + reg * reg_term)

    opti.set_initial(Xs, (guess["X"] / sx).T)
    opti.set_initial(Xms, (guess["Xm"] / sx).T)
    opti.set_initial(Us, (np.clip(guess["U"] / su, -1, 1)).T)
    opti.set_initial(Ums, (np.clip(guess["Um"] / su, -1, 1)).T)
    opti.set_initial(tfs, guess["tf"] / TF_SCALE)

    opts = {"ipopt.max_iter": max_iter, "ipopt.tol": 1e-9, "ipopt.constr_viol_tol": 1e-9,
            "ipopt.acceptable_tol": 1e-6, "ipopt.mu_strategy": "adaptive",
            "ipopt.print_level": 5 if verbose else 0, "print_time": False,
            "ipopt.sb": "yes"}
    opti.solver("ipopt", opts)
    t_start = time.time()
    try:
        sol = opti.solve()
        val = sol.value
    except RuntimeError:
        val = opti.debug.value
    wall = time.time() - t_start
    stats = opti.stats()
    out = {
        "X": np.array(val(Xs)).T * sx,
        "Xm": np.array(val(Xms)).T * sx,
        "U": np.array(val(Us)).T.reshape(N + 1, NU) * su,
        "Um": np.array(val(Ums)).T.reshape(N, NU) * su,
        "tf": float(val(tf)),
        "status": stats.get("return_status", "?"),
        "success": bool(stats.get("success", False)),
        "iterations": int(stats.get("iter_count", -1)),
        "solve_s": wall,
        "N": N,
        "regularization": reg,
        "regularization_term": float(val(reg_term)),
    }
    # IPOPT's own (scaled) constraint violation.
    g = np.array(val(opti.g)).ravel()
    lbg = np.array(val(opti.lbg)).ravel()
    ubg = np.array(val(opti.ubg)).ravel()
    out["ipopt_max_violation_scaled"] = float(np.max(np.maximum(0.0, np.maximum(lbg - g, g - ubg))))
    return out


# ----------------------------------------------------------------------- guesses


def grid(N):
    """Normalised times of the nodes and of the midpoints."""
    tn = np.linspace(0.0, 1.0, N + 1)
    return tn, 0.5 * (tn[:-1] + tn[1:])


def rates(values, times):
    return np.gradient(values, times, edge_order=1)


def guess_from_plan(s: Setup, plan_uav: dict, N: int):
    nodes = plan_uav["nodes"]
    t = np.array([n["time_s"] for n in nodes])
    tf = float(t[-1])
    P = np.array([n["position_m"] for n in nodes])
    V = np.array([n["airspeed_mps"] for n in nodes])
    gam = np.array([n["gamma_rad"] for n in nodes])
    mu = np.unwrap(np.array([n["mu_rad"] for n in nodes]))
    mu += 2 * math.pi * round((s.mu0 - mu[0]) / (2 * math.pi))
    phi = np.array([n["phi_rad"] for n in nodes])
    nz = np.array([n["n_z"] for n in nodes])
    dT = np.clip(np.array([n["delta_t"] for n in nodes]), s.dT_min, s.dT_max)
    nu = np.sqrt(np.clip(np.array([n["thrust_n"] for n in nodes]) / s.T_max, 0.0, 1.0))
    cols = [P[:, 0], P[:, 1], P[:, 2], V, gam, mu, nu, dT, nz, phi]
    tn, tm = grid(N)

    def interp(tt):
        return np.stack([np.interp(tt * tf, t, c) for c in cols], axis=1)

    X, Xm = interp(tn), interp(tm)
    tt = tn * tf
    U = np.stack([rates(X[:, IDT], tt), rates(X[:, INZ], tt), rates(X[:, IPHI], tt)], axis=1)
    Um = 0.5 * (U[:-1] + U[1:])
    return {"X": X, "Xm": Xm, "U": U, "Um": Um, "tf": tf}


def guess_straight(s: Setup, N: int):
    """A straight line from the start to the arrival point at the mean airspeed,
    level attitude, trim throttle, heading blended from the start's to the arrival's."""
    d = s.pf - s.p0
    L = float(np.linalg.norm(d))
    Vm = 0.5 * (s.V0 + s.Vf)
    # Ground speed along the line at the mean airspeed.
    t_hat = d / L
    c = float(t_hat @ s.wind)
    Vg = c + math.sqrt(max(Vm ** 2 - float(s.wind @ s.wind) + c * c, (0.3 * Vm) ** 2))
    tf = L / Vg
    mu_f = s.mu_f_air + 2 * math.pi * round((s.mu0 - s.mu_f_air) / (2 * math.pi))
    tn, tm = grid(N)

    def at(r):
        X = np.zeros((len(r), NX))
        X[:, IX:IZ + 1] = s.p0 + np.outer(r, d)
        X[:, IV] = s.V0 + (s.Vf - s.V0) * r
        X[:, IGAM] = s.gam0 + (s.gam_f_air - s.gam0) * r
        X[:, IMU] = s.mu0 + (mu_f - s.mu0) * r
        X[:, INU] = s.nu_trim0
        X[:, IDT] = s.nu_trim0
        X[:, INZ] = 1.0
        X[:, IPHI] = 0.0
        return X

    return {"X": at(tn), "Xm": at(tm), "U": np.zeros((N + 1, NU)), "Um": np.zeros((N, NU)), "tf": tf}


# ----------------------------------------------------------------------- checks


def check(s: Setup, r: dict, bc: str, substeps: int = 40):
    """The solution against the true limits, in physical units: (1) at the
    collocation points, (2) densely along each interval re-integrated by RK4 from
    its start node with the Hermite-Simpson control (quadratic through the node,
    midpoint and next node), which also gives the local integration error."""
    N = r["N"]
    h = r["tf"] / N
    X, Xm, U, Um = r["X"], r["Xm"], r["U"], r["Um"]

    def f(x, u):
        F, cl = rhs(s, x, u, np)
        return np.array(F, dtype=float), float(cl)

    def excesses(x, u, F, cl):
        e = {
            "airspeed_mps": max(s.V_min - x[IV], x[IV] - s.V_max, 0.0),
            "altitude_m": max(s.floor - x[IZ], x[IZ] - s.ceiling, 0.0),
            "n_z": max(s.nz_min - x[INZ], x[INZ] - s.nz_max, 0.0),
            "bank_deg": math.degrees(max(abs(x[IPHI]) - s.phi_max, 0.0)),
            "throttle": max(s.dT_min - x[IDT], x[IDT] - s.dT_max, 0.0),
            "acceleration_mps2": max(abs(F[IV]) - s.acc_max, 0.0),
            "lift_coefficient": max(cl - s.cl_max, 0.0),
            "climb_rate_mps": max(-s.sink_max - F[IZ], F[IZ] - s.climb_max, 0.0),
            "throttle_rate_per_s": max(abs(u[0]) - s.dT_rate, 0.0),
            "n_z_rate_per_s": max(abs(u[1]) - s.nz_rate, 0.0),
            "roll_rate_deg_s": math.degrees(max(abs(u[2]) - s.roll_rate, 0.0)),
        }
        return e

    worst_nodes: dict = {}
    worst_dense: dict = {}

    def merge(w, e):
        for k, v in e.items():
            w[k] = max(w.get(k, 0.0), v)

    for k in range(N + 1):
        F, cl = f(X[k], U[k])
        merge(worst_nodes, excesses(X[k], U[k], F, cl))
    for k in range(N):
        F, cl = f(Xm[k], Um[k])
        merge(worst_nodes, excesses(Xm[k], Um[k], F, cl))

    # Defects in physical units.
    defect = np.zeros(NX)
    for k in range(N):
        f0, _ = f(X[k], U[k])
        f1, _ = f(X[k + 1], U[k + 1])
        fm, _ = f(Xm[k], Um[k])
        d1 = X[k + 1] - X[k] - h / 6 * (f0 + 4 * fm + f1)
        d2 = Xm[k] - 0.5 * (X[k] + X[k + 1]) - h / 8 * (f0 - f1)
        defect = np.maximum(defect, np.maximum(np.abs(d1), np.abs(d2)))

    # Dense re-integration, interval by interval.
    ulim = control_scale(s)
    local = np.zeros(NX)
    for k in range(N):
        u0, um, u1 = U[k], Um[k], U[k + 1]

        def uq(sig):  # quadratic through (0, u0), (1/2, um), (1, u1), held within the bounds
            q = u0 * (2 * sig - 1) * (sig - 1) + um * 4 * sig * (1 - sig) + u1 * sig * (2 * sig - 1)
            return np.clip(q, -ulim, ulim)

        x = X[k].copy()
        dt = h / substeps
        for j in range(substeps):
            sig = j / substeps
            k1, _ = f(x, uq(sig))
            k2, _ = f(x + 0.5 * dt * k1, uq(sig + 0.5 / substeps))
            k3, _ = f(x + 0.5 * dt * k2, uq(sig + 0.5 / substeps))
            k4, _ = f(x + dt * k3, uq(sig + 1.0 / substeps))
            x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            u = uq(sig + 1.0 / substeps)
            F, cl = f(x, u)
            merge(worst_dense, excesses(x, u, F, cl))
        local = np.maximum(local, np.abs(x - X[k + 1]))

    names = ["x_m", "y_m", "z_m", "V_mps", "gamma_rad", "mu_rad", "nu", "delta_t", "n_z", "phi_rad"]
    # Boundary conditions.
    x0, xN = X[0], X[N]
    F0, _ = f(x0, U[0])
    FN, _ = f(xN, U[N])
    vgN = np.array(ground_velocity(s, xN, np))
    bcs = {
        "start_position_m": float(np.linalg.norm(x0[:3] - s.p0)),
        "start_airspeed_mps": float(abs(x0[IV] - s.V0)),
        "start_gamma_rad": float(abs(x0[IGAM] - s.gam0)),
        "start_mu_rad": float(abs(x0[IMU] - s.mu0)),
        "end_position_m": float(np.linalg.norm(xN[:3] - s.pf)),
        "end_airspeed_mps": float(abs(xN[IV] - s.Vf)),
        "end_direction_deg": float(math.degrees(math.acos(min(1.0, vgN @ s.tf_dir / np.linalg.norm(vgN))))),
    }
    if bc == "planner":
        a0 = np.array(accel(x0, F0, np))
        aN = np.array(accel(xN, FN, np))
        bcs["start_accel_off_plane_mps2"] = float(abs(a0 @ s.n0))
        bcs["end_accel_normal_mps2"] = float(math.hypot(aN @ s.e1, aN @ s.e2))
        if s.law != "Throttle":
            bcs["start_Vdot_mps2"] = float(abs(F0[IV]))
            bcs["end_Vdot_error_mps2"] = float(abs(FN[IV] - s.Vdot_f))
    return {
        "path_excess_at_collocation_points": worst_nodes,
        "path_excess_dense": worst_dense,
        "max_defect": dict(zip(names, map(float, defect))),
        "max_local_integration_error": dict(zip(names, map(float, local))),
        "boundary_errors": bcs,
        "max_path_excess_at_collocation_points": max(worst_nodes.values()),
        "max_path_excess_dense": max(worst_dense.values()),
    }


def refine_guess(r: dict, N2: int):
    """The solution r re-sampled on N2 intervals (linear in time), as a guess."""
    N = r["N"]
    t = np.concatenate([np.linspace(0, 1, N + 1), 0.5 * (np.linspace(0, 1, N + 1)[:-1] + np.linspace(0, 1, N + 1)[1:])])
    order = np.argsort(t)
    t = t[order]
    X = np.vstack([r["X"], r["Xm"]])[order]
    U = np.vstack([r["U"], r["Um"]])[order]
    tn, tm = grid(N2)

    def ip(A, tt):
        return np.stack([np.interp(tt, t, A[:, i]) for i in range(A.shape[1])], axis=1)

    return {"X": ip(X, tn), "Xm": ip(X, tm), "U": ip(U, tn), "Um": ip(U, tm), "tf": r["tf"]}


# -------------------------------------------------------------------------- main


def main(argv=None):
    ap = argparse.ArgumentParser(
        description=(
            "Minimum-time trajectory of one UAV of a `shipland plan` problem by "
            "Hermite-Simpson direct collocation (CasADi + IPOPT), compared with the "
            "planner's plan of the same problem."
        ),
        epilog=(
            "Example: shipland plan models/planning/whole_approach_problem.ron --out /tmp/wa.json && "
            "python scripts/collocation/min_time.py models/planning/whole_approach_problem.ron /tmp/wa.json"
        ),
    )
    ap.add_argument("problem", help="the problem file (.ron), as given to `shipland plan`")
    ap.add_argument("plan", help="the plan JSON `shipland plan PROBLEM --out PLAN.json` wrote for it")
    ap.add_argument("--also-guess", action="append", default=[], metavar="PLAN2.json",
                    help="another plan of the same problem (e.g. the other search's) to start a "
                         "further solve from; repeatable")
    ap.add_argument("--uav", help="the UAV to solve for (default: the only one)")
    ap.add_argument("--intervals", "-N", type=int, default=100, help="collocation intervals (default 100)")
    ap.add_argument(
        "--bc",
        choices=["planner", "trim", "minimal"],
        default="planner",
        help=(
            "boundary conditions: 'planner' (default) those of the planner's reference "
            "functions (start: position, V0, gamma0, mu0, dV/dt = 0, the path's curvature "
            "horizontal and normal (bank free); end: position, airspeed, ground velocity "
            "along the arrival direction, zero curvature, dV/dt = the planner's arrival "
            "rate); 'trim' the start in steady level trim (phi = 0, gamma' = 0, V' = 0, "
            "throttle = shaft speed) and the end as the problem file says only (position, "
            "direction, airspeed); 'minimal' only what the problem file says"
        ),
    )
    ap.add_argument("--regularization", type=float, default=1e-4,
                    help="weight of the mean squared scaled control rate added to tf/100 (default 1e-4: "
                         "lengthens tf by at most 100 x this, 0.01 s)")
    ap.add_argument("--no-straight", action="store_true", help="skip the solve from the straight-line guess")
    ap.add_argument("--refine", action="store_true",
                    help="re-solve the best on twice the intervals (discretisation check)")
    ap.add_argument("--max-iter", type=int, default=3000, help="IPOPT iteration limit (default 3000)")
    ap.add_argument("--verbose", action="store_true", help="IPOPT's own output")
    ap.add_argument("--out", help="the JSON summary (default: next to the plan, <plan>_collocation.json)")
    ap.add_argument("--trajectory", action="store_true", help="include the collocation trajectory in the JSON")
    a = ap.parse_args(argv)

    import casadi as ca

    with open(a.problem) as fh:
        ron = parse_ron(fh.read())
    with open(a.plan) as fh:
        plan = json.load(fh)
    s = Setup(ron, a.uav)
    puav = [u for u in plan["uavs"] if u["name"] == s.name]
    if not puav:
        raise SystemExit(f"the plan has no UAV {s.name!r}")
    puav = puav[0]
    t_plan = float(puav["time_of_flight_s"])
    method = plan.get("solver", {}).get("method", "?")
    N = a.intervals

    runs = []
    r = solve(s, N, guess_from_plan(s, puav, N), a.bc, a.verbose, a.max_iter, a.regularization)
    r["guess"] = "plan"
    runs.append(r)
    for extra in a.also_guess:
        with open(extra) as fh:
            other = [u for u in json.load(fh)["uavs"] if u["name"] == s.name][0]
        r = solve(s, N, guess_from_plan(s, other, N), a.bc, a.verbose, a.max_iter, a.regularization)
        r["guess"] = os.path.basename(extra)
        runs.append(r)
    if not a.no_straight:
        r = solve(s, N, guess_straight(s, N), a.bc, a.verbose, a.max_iter, a.regularization)
        r["guess"] = "straight line"
        runs.append(r)
    for r in runs:
        r["check"] = check(s, r, a.bc)
    ok = [r for r in runs if r["success"]]
    best = min(ok or runs, key=lambda r: r["tf"])
    refined = None
    if a.refine:
        refined = solve(s, 2 * N, refine_guess(best, 2 * N), a.bc, a.verbose, a.max_iter, a.regularization)
        refined["guess"] = f"best on {N}, re-sampled"
        refined["check"] = check(s, refined, a.bc)

    gap = (t_plan - best["tf"]) / best["tf"]
    print(f"problem {a.problem}, UAV {s.name}, plan {a.plan} ({method}), bc = {a.bc}, N = {N}, casadi {ca.__version__}")
    print(f"  planner time of flight    {t_plan:10.3f} s")
    for r in runs:
        c = r["check"]
        print(
            f"  collocation from {r['guess']:<14.30} {r['tf']:10.3f} s  IPOPT {r['status']} "
            f"({r['iterations']} it, {r['solve_s']:.1f} s)  max path excess {c['max_path_excess_at_collocation_points']:.2e} "
            f"(dense {c['max_path_excess_dense']:.2e}), max defect {max(c['max_defect'].values()):.2e}"
        )
    if refined is not None:
        c = refined["check"]
        print(
            f"  refined, N = {2 * N:<4}               {refined['tf']:10.3f} s  IPOPT {refined['status']} "
            f"({refined['iterations']} it)  max path excess {c['max_path_excess_at_collocation_points']:.2e} "
            f"(dense {c['max_path_excess_dense']:.2e})"
        )
    print(f"  best collocation          {best['tf']:10.3f} s  (from the {best['guess']} guess)")
    print(f"  gap (t_planner - t_coll) / t_coll = {100 * gap:+.2f} %")
    c = best["check"]
    print(f"  IPOPT status {best['status']}, IPOPT max constraint violation (scaled) {best['ipopt_max_violation_scaled']:.2e}")
    print(f"  worst path-limit excess at the collocation points: {c['max_path_excess_at_collocation_points']:.2e}, "
          f"dense (RK4 re-integration, 40 sub-steps per interval): {c['max_path_excess_dense']:.2e}")
    worst_dense = max(c["path_excess_dense"].items(), key=lambda kv: kv[1])
    print(f"    (dense worst: {worst_dense[0]} {worst_dense[1]:.3e})")
    le = c["max_local_integration_error"]
    print(f"  local integration error per interval: position {max(le['x_m'], le['y_m'], le['z_m']):.3f} m, "
          f"V {le['V_mps']:.4f} m/s, boundary errors max {max(c['boundary_errors'].values()):.2e}")

    def public(r, traj):
        d = {k: r[k] for k in ("guess", "tf", "status", "success", "iterations", "solve_s", "N",
                               "regularization", "regularization_term", "ipopt_max_violation_scaled", "check")}
        if traj:
            tn, tm = grid(r["N"])
            names = ["x_m", "y_m", "z_m", "V_mps", "gamma_rad", "mu_rad", "nu", "delta_t", "n_z", "phi_rad"]
            d["trajectory"] = {
                "time_s": (tn * r["tf"]).tolist(),
                **{n: r["X"][:, i].tolist() for i, n in enumerate(names)},
                "delta_t_rate_per_s": r["U"][:, 0].tolist(),
                "n_z_rate_per_s": r["U"][:, 1].tolist(),
                "roll_rate_rad_s": r["U"][:, 2].tolist(),
            }
        return d

    summary = {
        "problem": a.problem,
        "plan": a.plan,
        "uav": s.name,
        "planner_method": method,
        "planner_time_of_flight_s": t_plan,
        "planner_feasible": plan.get("feasible"),
        "boundary_conditions": a.bc,
        "intervals": N,
        "collocation_time_of_flight_s": best["tf"],
        "gap_percent": 100 * gap,
        "best_guess": best["guess"],
        "ipopt_status": best["status"],
        "casadi_version": ca.__version__,
        "planner_arrival_airspeed_rate_mps2": s.Vdot_f,
        "runs": [public(r, a.trajectory and r is best) for r in runs],
    }
    if refined is not None:
        summary["refined"] = public(refined, False)
    out = a.out or os.path.splitext(a.plan)[0] + "_collocation.json"
    with open(out, "w") as fh:
        json.dump(summary, fh, indent=1)
    print(f"  summary: {out}")
    return 0 if best["success"] else 1


if __name__ == "__main__":
    sys.exit(main())
