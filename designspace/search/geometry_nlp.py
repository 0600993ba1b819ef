"""The continuous geometry for given parts: a CasADi/IPOPT NLP on the same model functions.

For one mechanism the NLP is built once, with the part values as parameters: the variables are the
lever length and the lowest seat height (the highest follows from the stroke), the constraints are
every required check of :func:`designspace.design.checks.check_specs` at every point of the stroke
and of the duty cycle (the functions the evaluator uses, called with CasADi symbols, so the
gradients are exact), and the objective is a weighted sum of the moving mass and the acceleration
margin (epigraph form, so both stay smooth): ``theta`` in [0, 1] walks along the geometric part of
the front. The lever length is written as ``L = m y_high (1 + rho)``, ``m`` the mechanism's lever
margin (1.02 for both), so that it always exceeds the seat height.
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


def motor_family(space: DesignSpace) -> dict:
    """A continuous servomotor family fitted to the catalogue: ``log J = a + b log M_max`` (least
    squares, with the brake inertia where the template has a brake), and the median ratio of max to
    rated torque and median rated and max speeds."""
    cats = space.catalogs
    brake = next(iter(space.templates.values())).parts.motor_brake
    rows = [cats["servomotors"][k] for k in space.motors]
    m_max = np.array([r["max_torque_Nm"] for r in rows])
    j = np.array(
        [
            (r.get("rotor_inertia_brake_kg_m2") if brake else None) or r["rotor_inertia_kg_m2"]
            for r in rows
        ]
    )
    b, a = np.polyfit(np.log(m_max), np.log(j), 1)
    return {
        "log_inertia_a": float(a),
        "log_inertia_b": float(b),
        "max_over_rated": float(
            np.median([r["max_torque_Nm"] / r["rated_torque_Nm"] for r in rows])
        ),
        "rated_speed_rad_s": float(np.median([r["rated_speed_rad_s"] for r in rows])),
        "max_speed_rad_s": float(np.median([r["max_speed_rad_s"] for r in rows])),
    }


class GeometryNLP:
    """The geometry NLP of one mechanism; :meth:`solve` takes a point's parts and a weight."""

    def __init__(self, space: DesignSpace, mechanism: str, duty: DutyCycle, relax: bool = False):
        """``relax``: the motor and the lead become continuous too (the catalogue-gap relaxation):
        the motor's max torque is a variable and its other ratings follow the catalogue's family
        fit (:func:`motor_family`); the lead is a variable within the catalogue's range."""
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
        self.relax = relax
        # rho, y_low, t (accel margin), u (moving mass) [, log max torque, lead when relaxed]
        x = ca.SX.sym("x", 6 if relax else 4)
        P = ca.SX.sym(
            "P", len(self.numeric) + 4
        )  # part values, inertia per length, journals, nut, theta
        p = dict(base)
        for i, name in enumerate(self.numeric):
            p[name] = P[i]
        j_per_len, journals, nut_len, theta = (P[len(self.numeric) + k] for k in range(4))
        rho, y_lo, t, u = x[0], x[1], x[2], x[3]
        if relax:
            fam = motor_family(space)
            self.family = fam
            m_max = ca.exp(x[4])
            p.update(
                max_torque_Nm=m_max,
                rated_torque_Nm=m_max / fam["max_over_rated"],
                rated_speed_rad_s=fam["rated_speed_rad_s"],
                motor_max_speed_rad_s=fam["max_speed_rad_s"],
                motor_inertia_kg_m2=ca.exp(fam["log_inertia_a"] + fam["log_inertia_b"] * x[4]),
                coupling_rated_torque_Nm=m_max,
                lead_m=x[5],
            )
        y_hi = y_lo + req.stroke_m
        mech_obj = get_mechanism(mechanism)
        L = mech_obj.lever_length_min_m(y_hi) * (1 + rho)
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
        g_list, g_parts = [], []
        for s in specs:
            for g in normalized(s):
                g = ca.SX(g)
                # checks that the geometry cannot change are decided by the parts alone
                (g_list if ca.depends_on(g, x) else g_parts).append(ca.reshape(g, -1, 1))
        self.parts_check = ca.Function(
            "parts", [P], [ca.vertcat(*g_parts) if g_parts else ca.SX(-1.0)]
        )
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
            "ipopt.max_iter": 100,
            "ipopt.tol": 1e-7,
            "ipopt.constr_viol_tol": 1e-7,
        }
        self.solver = ca.nlpsol(
            f"geometry_{mechanism}", "ipopt", {"x": x, "p": P, "f": f, "g": g}, opts
        )
        self.y_bounds = space.seat_height_low_bounds_m()
        l_min = get_mechanism(mechanism).lever_length_min_m(self.y_bounds[0] + req.stroke_m)
        self.rho_max = max(l_hi / l_min - 1, 0.05)
        self.L_of = ca.Function("L", [x], [L])
        self.mass_of = ca.Function("mass", [x, P], [ca.mmax(env["reflected_mass_kg"])])
        self.n_solves = 0
        # constraint evaluations inside IPOPT (each one a design, with gradients)
        self.n_evaluations = 0

    def solve_relaxed(self, pt: Point) -> dict:
        """Lowest moving mass with continuous motor size and lead (``relax=True``): the optimum
        that the catalogue's discrete parts are measured against."""
        if not self.relax:
            raise ValueError("solve_relaxed needs GeometryNLP(..., relax=True)")
        cats = self.space.catalogs
        mm = [cats["servomotors"][k]["max_torque_Nm"] for k in self.space.motors]
        leads = [cats["ball_screws"][k]["lead_m"] for k in self.space.screws]
        par = self._params(pt, 1.0)
        best = None
        for z0 in np.linspace(np.log(min(mm)), np.log(max(mm)), 4):
            sol = self.solver(
                x0=[0.5 * self.rho_max, 0.5 * sum(self.y_bounds), 1.0, 50.0, z0, np.median(leads)],
                p=par,
                lbx=[0.0, self.y_bounds[0], -10.0, 0.0, np.log(min(mm)), min(leads)],
                ubx=[self.rho_max, self.y_bounds[1], 10.0, 1e4, np.log(max(mm)), max(leads)],
                lbg=-np.inf,
                ubg=-1e-6,
            )
            g = np.asarray(sol["g"]).ravel()
            if not np.all(np.isfinite(g)) or g.max() > 0:
                continue
            x = np.asarray(sol["x"]).ravel()
            res = {
                "moving_mass_kg": float(self.mass_of(x, par)),
                "max_torque_Nm": float(np.exp(x[4])),
                "lead_m": float(x[5]),
                "lever_length_m": float(self.L_of(x)),
                "seat_height_low_m": float(x[1]),
            }
            if best is None or res["moving_mass_kg"] < best["moving_mass_kg"]:
                best = res
        return best or {"moving_mass_kg": math.inf}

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
        self.n_evaluations += 1
        g_parts = np.asarray(self.parts_check(par)).ravel()
        if np.nanmax(g_parts) > 0:  # the parts fail a check no geometry can change: no NLP
            t = self.space.templates[self.mechanism].geometry
            return GeometryResult(
                t.lever_length_m, t.seat_height_low_m, False, math.inf, float(np.nanmax(g_parts))
            )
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
            if cand.success or cand.max_violation > 0.05:
                break  # solved, or far from feasible: other starts are not worth their evaluations
        if best is None:
            t = self.space.templates[self.mechanism].geometry
            return GeometryResult(t.lever_length_m, t.seat_height_low_m, False, math.inf, math.inf)
        return best[1]
