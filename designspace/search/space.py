"""The design space: which choices a search makes and how a choice becomes a design file.

Discrete choices: mechanism, servomotor, ball screw (diameter and lead), coupling, spring wire
(catalogue sizes) and spring count. Continuous choices: lever length, lowest seat height (the
highest follows from the required stroke), active coils, mean coil diameter and spring arm.
Everything else comes from the mechanism's template (the paper's design of that mechanism):
masses, efficiencies, stiffness assumptions, joints and materials. The spindle's threaded length
follows from the nut travel (rounded up to 5 mm), its total length adds the template's journals.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..catalogs import DEFAULT_DIR, Catalogs
from ..design.duty import DutyCycle
from ..design.evaluate import envelope, resolve
from ..design.levers import (
    design_members,
    joint_dynamic_need_N,
    joint_load_N,
    lever_mass_kg,
    sized_levers,
)
from ..design.schema import Design, Requirements, design_from_dict, load_design
from ..errors import DesignError, ParameterError
from ..files import read_yaml
from ..models.mechanisms import get_mechanism, search_mechanisms
from ..models.spring import wire_length_m

LEVER_KEYS = ("name", "material", "width_m", "thickness_m")  # a design file's lever fields
SPRING_COUNTS = (2, 4, 6, 8)
SPRING_INDEX_RANGE = (4.0, 16.0)  # D/d, EN 13906-3 usual range
COILS_RANGE = (3.0, 40.0)
ARM_RANGE_M = (0.05, 0.25)
SEAT_HEIGHT_MIN_M = 0.02
THREAD_STEP_M = 0.005


@dataclass(frozen=True)
class Point:
    """One point of the design space (SI); ``mechanism`` names a registered mechanism."""

    mechanism: str
    motor: str
    ball_screw: str
    coupling: str
    spring_wire: str
    spring_count: int
    lever_length_m: float
    seat_height_low_m: float
    active_coils: float
    coil_diameter_m: float
    arm_length_m: float

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    def with_(self, **kw) -> Point:
        return replace(self, **kw)


def load_cost_index(directory: Path | None = None) -> dict[str, Any]:
    """The cost-index coefficients (``catalogs/cost_index.yaml``, every value estimated)."""
    path = Path(directory or DEFAULT_DIR) / "cost_index.yaml"
    data = read_yaml(path)
    if not isinstance(data, dict) or "motor" not in data:
        raise DesignError(
            f"{path}: not a cost-index file (needs motor, screw, coupling, spring, mechanism)"
        )
    return data


class DesignSpace:
    """Choices and bounds of a search over the catalogues, for one or more mechanisms."""

    def __init__(
        self,
        catalogs: Catalogs,
        requirements: Requirements,
        mechanisms: Sequence[str] | None = None,
        templates: Mapping[str, Design] | None = None,
    ):
        self.catalogs = catalogs
        self.requirements = requirements
        names = tuple(mechanisms or [m.name for m in search_mechanisms()])
        for n in names:
            get_mechanism(n)
        self.mechanisms = names
        self.templates = dict(templates or {})
        for n in names:
            if n not in self.templates:
                path = get_mechanism(n).template_path()
                if path is None:
                    raise ParameterError(f"mechanism {n!r} has no template design; pass one")
                self.templates[n] = load_design(path)
        self.motors = tuple(catalogs["servomotors"].parts)
        self.screws = tuple(catalogs["ball_screws"].parts)
        self.couplings = tuple(catalogs["couplings"].parts)
        self.wires = tuple(catalogs["spring_wire"].parts)
        self.spring_counts = SPRING_COUNTS
        self.cost = load_cost_index(catalogs.directory)

    # ------------------------------------------------------------------ bounds
    def seat_height_low_bounds_m(self) -> tuple[float, float]:
        r = self.requirements
        hi = r.installation_height_m - r.joint_allowance_m - r.stroke_m
        return SEAT_HEIGHT_MIN_M, max(hi, SEAT_HEIGHT_MIN_M)

    def lever_bounds_m(self, mechanism: str) -> tuple[float, float]:
        """The lever-length bounds [m]: the mechanism's range, above its shortest valid lever at
        the lowest seat position the space allows."""
        mech = get_mechanism(mechanism)
        lo, hi = mech.lever_range_m
        y_hi_min = SEAT_HEIGHT_MIN_M + self.requirements.stroke_m
        return max(lo, mech.lever_length_min_m(y_hi_min)), hi

    def wire_diameter_m(self, wire: str) -> float:
        return self.catalogs["spring_wire"][wire]["diameter_m"]

    def spring_material(self, wire: str, template: Design) -> str:
        """The material of a catalogue wire (``EN 10270-1`` grade ``SM`` -> ``en10270_1_sm``)."""
        w = self.catalogs["spring_wire"][wire]
        mid = f"{w['standard']}_{w['grade']}".lower().replace(" ", "").replace("-", "_")
        return mid if mid in self.catalogs["materials"].parts else template.parts.spring_material

    # ------------------------------------------------------------------ geometry that follows
    def screw_lengths_m(self, mechanism: str, lever_length_m, seat_height_low_m, ball_screw: str):
        """Threaded length (nut travel + nut + run-outs, rounded up to 5 mm) and total length
        [m]."""
        mech = get_mechanism(mechanism)
        tpl = self.templates[mechanism]
        y_hi = seat_height_low_m + self.requirements.stroke_m
        travel = np.abs(
            mech.nut_position(y_hi, lever_length_m)
            - mech.nut_position(seat_height_low_m, lever_length_m)
        )
        nut = self.catalogs["ball_screws"][ball_screw]["nut_length_m"]
        need = travel + nut + 2 * tpl.stiffness.thread_runout_m
        threaded = np.ceil(need / THREAD_STEP_M - 1e-9) * THREAD_STEP_M
        if np.ndim(threaded) == 0:
            threaded = float(threaded)
        journals = tpl.geometry.screw_length_m - tpl.geometry.screw_threaded_length_m
        return threaded, threaded + journals

    # ------------------------------------------------------------------ point -> design
    def design_dict(
        self, pt: Point, name: str | None = None, duty: DutyCycle | None = None
    ) -> dict[str, Any]:
        """The design file (as a mapping) that a point stands for."""
        tpl = self.templates[pt.mechanism]
        data = tpl.model_dump(mode="json")
        threaded, total = self.screw_lengths_m(
            pt.mechanism, pt.lever_length_m, pt.seat_height_low_m, pt.ball_screw
        )
        data.update(
            name=name or f"search_{pt.mechanism}",
            description=f"search result from the template {tpl.name}",
            mechanism=pt.mechanism,
            calibration={},
            provenance={},
        )
        data["parts"].update(
            motor=pt.motor,
            ball_screw=pt.ball_screw,
            coupling=pt.coupling,
            spring_material=self.spring_material(pt.spring_wire, tpl),
        )
        data["geometry"].update(
            lever_length_m=float(pt.lever_length_m),
            seat_height_low_m=float(pt.seat_height_low_m),
            seat_height_high_m=float(pt.seat_height_low_m + self.requirements.stroke_m),
            screw_threaded_length_m=float(threaded),
            screw_length_m=float(total),
        )
        data["spring"].update(
            wire_diameter_m=self.wire_diameter_m(pt.spring_wire),
            coil_diameter_m=float(pt.coil_diameter_m),
            active_coils=float(pt.active_coils),
            arm_length_m=float(pt.arm_length_m),
            count=int(pt.spring_count),
        )
        data["provenance"] = {"search_point": {**pt.as_dict(), "spring_wire": pt.spring_wire}}
        if tpl.levers:  # the lightest sections of the template's lever shapes for this point
            p = resolve(design_from_dict(data, "search point"), self.catalogs).as_dict()
            p = self.sized_levers(pt.mechanism, p, envelope(p, self.requirements), duty)
            data["levers"] = [
                {k: (float(v) if k.endswith("_m") else v) for k, v in lv.items() if k in LEVER_KEYS}
                for lv in p["levers"]
            ]
            data["masses"].update(
                seat_mass_kg=float(p["seat_mass_kg"]), carrier_mass_kg=float(p["carrier_mass_kg"])
            )
        if tpl.levers and "_joint_load_N" in p:  # the joint bearings for the joint load
            idx = self.joint_choice(
                pt.mechanism, float(p["_joint_load_N"]), float(p["_joint_dynamic_need_N"])
            )[2]
            data["joints"] = [
                {"bearing": opts[0][int(i)], "count": j.count}
                for j, opts, i in zip(tpl.joints, self.joint_options(pt.mechanism), idx)
            ]
        return data

    def joint_options(self, mechanism: str) -> list[tuple]:
        """Per template joint: the bearings of its type (ids, static ratings [N], radial
        clearances [m], dynamic ratings [N]), lightest first; cached."""
        cache = self.__dict__.setdefault("_joint_options", {})
        if mechanism not in cache:
            fam = self.catalogs["bearings"]
            out = []
            for j in self.templates[mechanism].joints:
                kind = fam[j.bearing]["type"]
                same = sorted(
                    (b for b in fam if b["type"] == kind),
                    key=lambda b: (b.get("mass_kg") or 0.0, b["static_load_N"]),
                )
                out.append(
                    (
                        [b.id for b in same],
                        np.array([b["static_load_N"] for b in same]),
                        np.array([b["clearance_max_m"] for b in same]),
                        np.array([b["dynamic_load_N"] for b in same]),
                    )
                )
            cache[mechanism] = out
        return cache[mechanism]

    def joint_choice(self, mechanism: str, load_N, dynamic_need_N=0.0):
        """The joint bearings for a joint load (number or batch column): per template joint the
        lightest bearing of its type whose static rating carries the load with the requirements'
        s0 and whose dynamic rating reaches ``dynamic_need_N`` (the C that gives the required
        life over the duty cycle), the strongest of the type where none does (its check then
        fails). Returns the weakest chosen static rating [N], the joints' clearance sum [m]
        (backlash), the chosen indices into :meth:`joint_options` and the weakest chosen dynamic
        rating [N]."""
        need = self.requirements.joint_static_safety_min * np.asarray(load_N, float)
        c_need = np.asarray(dynamic_need_N, float)
        c0_min, c_min, backlash, chosen = np.inf, np.inf, 0.0, []
        for j, (_, c0, clr, c) in zip(
            self.templates[mechanism].joints, self.joint_options(mechanism)
        ):
            ok = (c0 >= need[..., None]) & (c >= c_need[..., None])
            idx = np.where(ok.any(axis=-1), np.argmax(ok, axis=-1), int(np.argmax(c0)))
            c0_min, c_min = np.minimum(c0_min, c0[idx]), np.minimum(c_min, c[idx])
            backlash = backlash + clr[idx] * j.count
            chosen.append(idx)
        return c0_min, backlash, chosen, c_min

    def design(self, pt: Point, name: str | None = None, duty: DutyCycle | None = None) -> Design:
        """The design of a point; ``duty``: the duty cycle its joint bearings' life is sized
        for (none: the static rating alone)."""
        return design_from_dict(self.design_dict(pt, name, duty), "search point")

    # ------------------------------------------------------------------ levers that follow
    def template_levers(self, mechanism: str) -> tuple[tuple, float, float, float]:
        """The template's resolved levers, their mass at the template's geometry [kg] and its
        seat and carrier masses [kg] (what a sized design's masses start from); cached."""
        cache = self.__dict__.setdefault("_template_levers", {})
        if mechanism not in cache:
            tpl = self.templates[mechanism]
            p = resolve(tpl, self.catalogs).as_dict()
            env = envelope(p, self.requirements)
            mass = lever_mass_kg(p["levers"], design_members(p, env))
            cache[mechanism] = (p["levers"], mass, p["seat_mass_kg"], p["carrier_mass_kg"])
        return cache[mechanism]

    def sized_levers(
        self,
        mechanism: str,
        p: dict[str, Any],
        env: Mapping[str, Any],
        duty: DutyCycle | None = None,
    ):
        """The lightest sections of the template's lever shapes for the loads of ``p`` and the
        masses they give (half the change to the seat, half to the carrier); numbers or batch
        columns. ``p`` is updated in place: its levers and masses."""
        levers0, mass0, seat0, carrier0 = self.template_levers(mechanism)
        if not levers0:
            return p
        p.update(levers=levers0, seat_mass_kg=seat0, carrier_mass_kg=carrier0)
        members = design_members(p, env)  # the loads: of the geometry and the drive alone
        sized = sized_levers(p, env, self.requirements, members)
        dm = lever_mass_kg(sized, members) - mass0
        p.update(
            levers=tuple(sized), seat_mass_kg=seat0 + dm / 2, carrier_mass_kg=carrier0 + dm / 2
        )
        if self.templates[mechanism].joints and members:  # the joint bearings for its load
            load = joint_load_N(members)
            c_need = joint_dynamic_need_N(p, duty, self.requirements) if duty is not None else 0.0
            c0, backlash, _, c = self.joint_choice(mechanism, load, c_need)
            p.update(
                joint_static_load_N=c0,
                joint_dynamic_load_N=c,
                backlash_m=backlash,
                _joint_load_N=load,
                _joint_dynamic_need_N=c_need,
            )
        return p

    # ------------------------------------------------------------------ cost index
    def cost_index(self, pt: Point, screw_length_m: float | None = None) -> float:
        """The documented cost proxy of a point (``catalogs/cost_index.yaml``; estimated) [1].

        ``screw_length_m`` may be an array (a geometry grid of the same parts): costs then too.
        """
        c = self.cost
        tpl = self.templates[pt.mechanism]
        motor = self.catalogs["servomotors"][pt.motor]
        screw = self.catalogs["ball_screws"][pt.ball_screw]
        coup = self.catalogs["couplings"][pt.coupling]
        mat = self.catalogs["materials"][self.spring_material(pt.spring_wire, tpl)]
        if screw_length_m is None:
            screw_length_m = self.screw_lengths_m(
                pt.mechanism, pt.lever_length_m, pt.seat_height_low_m, pt.ball_screw
            )[1]
        d = self.wire_diameter_m(pt.spring_wire)
        wire_kg = (
            mat["density_kg_m3"]
            * math.pi
            * d**2
            / 4
            * wire_length_m(pt.active_coils, pt.coil_diameter_m)
            * pt.spring_count
        )
        joints = sum(j.count for j in tpl.joints)
        return (
            c["motor"]["per_rated_power_W"] * motor["rated_power_W"]
            + (c["motor"]["brake"] if tpl.parts.motor_brake else 0.0)
            + c["screw"]["base"]
            + c["screw"]["per_diameter2_length_m3"]
            * screw["nominal_diameter_m"] ** 2
            * screw_length_m
            + c["coupling"]["base"]
            + c["coupling"]["per_rated_torque_Nm"] * coup["rated_torque_Nm"]
            + c["spring"]["per_spring"] * pt.spring_count
            + c["spring"]["per_wire_kg"] * wire_kg
            + c["mechanism"]["per_joint_bearing"] * joints
            + (c["mechanism"]["linear_guide"] if tpl.parts.linear_guide else 0.0)
        )

    def paper_point(self, mechanism: str) -> Point:
        """The template (paper) design of a mechanism as a point (its wire: the nearest catalogue
        size)."""
        tpl = self.templates[mechanism]
        d = tpl.spring.wire_diameter_m
        wire = min(self.wires, key=lambda w: abs(self.wire_diameter_m(w) - d))
        return Point(
            mechanism,
            tpl.parts.motor,
            tpl.parts.ball_screw,
            tpl.parts.coupling,
            wire,
            tpl.spring.count,
            tpl.geometry.lever_length_m,
            tpl.geometry.seat_height_low_m,
            tpl.spring.active_coils,
            tpl.spring.coil_diameter_m,
            tpl.spring.arm_length_m,
        )
