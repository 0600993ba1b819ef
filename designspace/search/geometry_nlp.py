"""The continuous geometry for given parts: a CasADi/IPOPT NLP on the same model functions.

For one mechanism the NLP is built once, with the part values as parameters: the variables are the
lever length and the lowest seat height (the highest follows from the stroke), the constraints are
every required check of :func:`designspace.design.checks.check_specs` at every point of the stroke
and of the duty cycle (the functions the evaluator uses, called with CasADi symbols, so the
gradients are exact), and the objective is a weighted sum of the moving mass and the acceleration
margin (epigraph form, so both stay smooth): ``theta`` in [0, 1] walks along the geometric part of
the front. The lever length is written as ``L = 1.02 y_high (1 + rho)`` so that it always exceeds
the seat height.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from ..design.checks import check_specs, normalized
from ..design.duty import DutyCycle
from ..design.evaluate import DesignParameters, envelope, resolve
from ..models.mechanisms import get_mechanism
from .space import THREAD_STEP_M, DesignSpace, Point

GEOMETRY_FIELDS = (
    "lever_length_m",
    "seat_height_low_m",
    "seat_height_high_m",
    "screw_threaded_length_m",
    "screw_length_m",
    "screw_inertia_kg_m2",
)
MASS_SCALE_KG = 50.0


@dataclass
class GeometryResult:
    lever_length_m: float
    seat_height_low_m: float
    success: bool
    objective: float
    max_violation: float


class GeometryNLP:
    """The geometry NLP of one mechanism; :meth:`solve` takes a point's parts and a weight."""

    def __init__(self, space: DesignSpace, mechanism: str, duty: DutyCycle):
        import casadi as ca

        self.space, self.mechanism = space, mechanism
        req = space.requirements
        tpl_pt = space.paper_point(mechanism)
        base = resolve(space.design(tpl_pt), space.catalogs).as_dict()
        self.numeric = [
            f.name
            for f in fields(DesignParameters)
            if isinstance(base[f.name], (int, float))
            and not isinstance(base[f.name], bool)
            and f.name not in GEOMETRY_FIELDS
        ]
        self.base = base
        x = ca.SX.sym("x", 4)  # rho, y_low, t (accel margin), u (moving mass)
        P = ca.SX.sym(
            "P", len(self.numeric) + 4
        )  # part values, inertia per length, journals, nut, theta
        p = dict(base)
        for i, name in enumerate(self.numeric):
            p[name] = P[i]
        j_per_len, journals, nut_len, theta = (P[len(self.numeric) + k] for k in range(4))
        rho, y_lo, t, u = x[0], x[1], x[2], x[3]
        y_hi = y_lo + req.stroke_m
        L = 1.02 * y_hi * (1 + rho)
        mech_obj = get_mechanism(mechanism)
        travel = ca.fabs(mech_obj.nut_position(y_hi, L) - mech_obj.nut_position(y_lo, L))
        # the design rounds the threaded length up to the next step: take the longest (heaviest)
        # case
        threaded = travel + nut_len + 2 * base["thread_runout_m"] + THREAD_STEP_M
        p.update(
            lever_length_m=L,
            seat_height_low_m=y_lo,
            seat_height_high_m=y_hi,
            screw_threaded_length_m=threaded,
            screw_length_m=threaded + journals,
            screw_inertia_kg_m2=j_per_len * (threaded + journals),
        )
        env = envelope(p, req)
        specs = [s for s in check_specs(p, env, req, duty) if s.severity == "required"]
        g_list = []
        for s in specs:
            for g in normalized(s):
                g = ca.SX(g)
                if ca.depends_on(g, x):
                    g_list.append(ca.reshape(g, -1, 1))
        l_lo, l_hi = space.lever_bounds_m(mechanism)
        g_list.append(L / l_hi - 1)
        g_list.append(1 - L / l_lo)
        g_list.append(t - env["accel_max_m_s2"] / req.seat_accel_m_s2)  # t <= margin at every point
        g_list.append(env["reflected_mass_kg"] / MASS_SCALE_KG - u / MASS_SCALE_KG)  # u >= mass
        g = ca.vertcat(*g_list)
        f = theta * u / MASS_SCALE_KG - (1 - theta) * t
        self.n_constraints = int(g.shape[0])
        opts = {
            "ipopt.print_level": 0,
            "print_time": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": 300,
            "ipopt.tol": 1e-7,
            "ipopt.constr_viol_tol": 1e-7,
        }
        self.solver = ca.nlpsol(
            f"geometry_{mechanism}", "ipopt", {"x": x, "p": P, "f": f, "g": g}, opts
        )
        self.y_bounds = space.seat_height_low_bounds_m()
        self.rho_max = max(l_hi / (1.02 * (self.y_bounds[0] + req.stroke_m)) - 1, 0.05)
        self.L_of = ca.Function("L", [x], [L])
        self.n_solves = 0
        self.n_evaluations = (
            0  # constraint evaluations inside IPOPT (each one a design, with gradients)
        )

    def _params(self, pt: Point, theta: float):
        pt0 = pt.with_(
            lever_length_m=self.space.templates[self.mechanism].geometry.lever_length_m,
            seat_height_low_m=self.space.templates[self.mechanism].geometry.seat_height_low_m,
        )
        base = resolve(self.space.design(pt0), self.space.catalogs).as_dict()
        screw = self.space.catalogs["ball_screws"][pt.ball_screw]
        tpl = self.space.templates[self.mechanism]
        journals = tpl.geometry.screw_length_m - tpl.geometry.screw_threaded_length_m
        vals = [float(base[n]) for n in self.numeric]
        return vals + [
            screw["inertia_per_length_kg_m2_per_m"],
            journals,
            screw["nut_length_m"],
            theta,
        ]

    def solve(self, pt: Point, theta: float) -> GeometryResult:
        """Best lever length and lowest seat height for the point's parts, at weight ``theta``."""
        par = self._params(pt, theta)
        best = None
        for rho0, y0 in (
            (0.5, 0.5 * sum(self.y_bounds)),
            (0.15, self.y_bounds[1]),
            (1.0, self.y_bounds[0]),
        ):
            self.n_solves += 1
            sol = self.solver(
                x0=[rho0 * self.rho_max, y0, 0.5, 40.0],
                p=par,
                lbx=[0.0, self.y_bounds[0], -10.0, 0.0],
                ubx=[self.rho_max, self.y_bounds[1], 10.0, 1e4],
                lbg=-np.inf,
                ubg=-1e-6,  # a margin inside the limits for the solver tolerance
            )
            self.n_evaluations += int(self.solver.stats().get("n_call_nlp_g", 0))
            g = np.asarray(sol["g"]).ravel()
            viol = float(np.max(g)) if g.size else 0.0
            if not np.isfinite(viol):
                continue
            f = float(sol["f"])
            x = np.asarray(sol["x"]).ravel()
            cand = GeometryResult(float(self.L_of(x)), float(x[1]), viol <= 0.0, f, viol)
            key = (not cand.success, cand.max_violation if not cand.success else cand.objective)
            if best is None or key < best[0]:
                best = (key, cand)
            if cand.success and rho0 == 0.5:
                break
        if best is None:
            t = self.space.templates[self.mechanism].geometry
            return GeometryResult(t.lever_length_m, t.seat_height_low_m, False, math.inf, math.inf)
        return best[1]
