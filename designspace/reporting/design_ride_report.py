"""``docs/design_ride.md``: each design's own ride (``designspace design-ride-report``).

The paper's two designs with their actuators against the ideal actuator, under the full-state and
the reduced-state LQR at the paper's q; Design 1 before and after a calibration from the virtual
rig; and a study with the comfort objective, its front, and the designs the drive objectives rank
lower that ride better. Every figure is computed here.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from ..catalogs import Catalogs, load_catalogs
from ..design.evaluate import evaluate, resolve
from ..design.paper import DESIGN1, paper_designs
from ..design.schema import Requirements, design_from_dict, load_design
from ..files import read_yaml
from ..ride.actuator import DRIVETRAIN_DAMPING_RATIO
from ..ride.control import PAPER_Q, q_from_paper
from ..ride.own_ride import (
    comfort_setting,
    design_comfort,
    ideal_comfort,
    ideal_comfort_covariance,
)
from .format import markdown_table

RIDE_COLUMNS = (
    ("Wk RMS [m/s^2]", "wk_rms_m_s2", 1.0),
    ("peak stroke [mm]", "peak_stroke_m", 1e3),
    ("saturated [s]", "saturation_s", 1.0),
    ("saturated [%]", "saturation_fraction", 100.0),
    ("RMS torque [N m]", "torque_rms_Nm", 1.0),
    ("peak torque [N m]", "torque_peak_Nm", 1.0),
    ("peak speed [rpm]", "motor_speed_peak_rad_s", 60 / (2 * math.pi)),
    ("bump peak [m/s^2]", "bump_peak_seat_accel_m_s2", 1.0),
)


def _table(headers, rows) -> list[str]:
    """``rows`` (sequences in the order of ``headers``) as the lines of a Markdown table."""
    return markdown_table([dict(zip(headers, r)) for r in rows], list(headers)).splitlines()


def _ride_rows(name, c, extra=()):
    return [name, *[c.figures[k] * f for _, k, f in RIDE_COLUMNS], *extra]


def _rigid_radius(c) -> float:
    """The spectral radius of the same loop with the design's drivetrain rigid."""
    import dataclasses

    from ..ride.actuator import loop_spectral_radius
    from ..ride.model import RideParameters

    params = RideParameters().with_(speed_m_s=c.setting.speed_m_s)
    rigid = dataclasses.replace(c.actuator, stiffness_N_m=math.inf)
    return loop_spectral_radius(params, rigid, c.gain)


def paper_designs_section(catalogs: Catalogs, req: Requirements) -> list[str]:
    lines = []
    for ctrl in ("FAS", "FASr"):
        q = q_from_paper(PAPER_Q[ctrl], "per_g2")
        setting = comfort_setting(req, ctrl, q)
        ideal = ideal_comfort(setting)
        bound = ideal_comfort_covariance(setting)
        notes = []
        rows = [
            _ride_rows(
                "ideal actuator", ideal, ("-", "-", ideal.figures["loop_spectral_radius"], "-")
            )
        ]
        for mech, path in paper_designs().items():
            design = load_design(path)
            c = design_comfort(resolve(design, catalogs), setting)
            ev = evaluate(design, req, catalogs, duty=c.duty_cycle())
            failed = [ch.name for ch in ev.checks if ch.severity == "required" and not ch.passed]
            f = c.figures
            if f["loop_spectral_radius"] >= 1:
                notes.append(
                    f"{design.name}: the sampled loop is unstable (spectral radius "
                    f"{f['loop_spectral_radius']:.3f}; {_rigid_radius(c):.4f} with the drivetrain "
                    f"rigid): its drivetrain mode at "
                    f"{f['drivetrain_frequency_Hz']:.0f} Hz is within reach of the {ctrl} gains, "
                    f"and only the motor's limits bound the motion ({f['saturation_fraction']:.0%} "
                    "of the time saturated)."
                )
            rows.append(
                _ride_rows(
                    f"{design.name} ({mech})",
                    c,
                    (
                        c.figures["actuator_mass_kg"],
                        c.figures["drivetrain_frequency_Hz"],
                        c.figures["loop_spectral_radius"],
                        "; ".join(failed) or "none",
                    ),
                )
            )
        lines += [
            f"### {ctrl} at the paper's q ({PAPER_Q[ctrl]:g} read per g^2: {q:.4g} 1/s^4)",
            "",
            f"Ride: {setting.label}. The ideal actuator's Wk RMS by covariance on the stationary "
            f"road (continuous feedback, no sampling): {bound:.4g} m/s^2. A spectral radius of "
            "1 or more is an unstable sampled loop (without its limits): the limits then bound a "
            "limit cycle.",
            "",
            *_table(
                [
                    "seat",
                    *[h for h, _, _ in RIDE_COLUMNS],
                    "actuator mass [kg]",
                    "drivetrain mode [Hz]",
                    "linear loop's spectral radius",
                    "required checks failed (with its own duty cycle)",
                ],
                rows,
            ),
            "",
            *[f"- {n}" for n in notes],
            *([""] if notes else []),
            f"The ideal actuator uses {ideal.figures['peak_stroke_m'] * 1e3:.1f} mm of stroke "
            f"on the bump under {ctrl} at this q: a peak past the designs' 40 mm half stroke is "
            "the controller's and the road's, not a design's.",
            "",
        ]
    return lines


def calibration_section(catalogs: Catalogs, req: Requirements) -> list[str]:
    """Design 1 before and after a calibration from a virtual-rig log with Coulomb friction."""
    from ..identify.data.logs import read_log
    from ..identify.methods.loop import identify_logs
    from ..identify.model.effects import EFFECTS
    from ..identify.results.calibration import calibrated
    from ..identify.simulation.cases import standard_cases
    from ..identify.simulation.virtual_rig import PAPER_DESIGN1_RIG, write_experiment

    # the effect that calibrates the design's Coulomb friction, in its standard case
    name = next(n for n, e in EFFECTS.items() if "coulomb_friction_Nm" in e.calibrates and e.case)
    effects, exp, kw, _ = standard_cases()[name]
    (case_friction_Nm,) = effects[name].values()
    injected = PAPER_DESIGN1_RIG["coulomb_friction_Nm"] + case_friction_Nm
    with tempfile.TemporaryDirectory(prefix="designspace-ride-") as d:
        path = write_experiment(
            Path(d) / f"{name}.csv", PAPER_DESIGN1_RIG, effects, experiment=exp, **kw
        )
        diag = identify_logs([read_log(path)])
    data = calibrated(read_yaml(DESIGN1), diag, [path.name], str(DESIGN1))
    after = design_from_dict(data, "calibrated design 1")
    before = load_design(DESIGN1)
    p_after = resolve(after, catalogs)
    setting = comfort_setting(req)
    rows = [
        _ride_rows(
            "before calibration (no friction declared)",
            design_comfort(resolve(before, catalogs), setting),
            (0.0,),
        ),
        _ride_rows(
            "after calibration", design_comfort(p_after, setting), (p_after.coulomb_friction_Nm,)
        ),
    ]
    comp = comfort_setting(req, friction_compensation=1.0)
    rows.append(
        _ride_rows(
            "after, the identified friction fed forward",
            design_comfort(p_after, comp),
            (p_after.coulomb_friction_Nm,),
        )
    )
    return [
        "## Design 1 before and after calibration",
        "",
        f"A virtual-rig log of Design 1 ({exp}, {kw.get('duration_s', '-')} s) with Coulomb "
        f"friction {injected:.4g} N m at the motor in all (the rig's "
        f"{PAPER_DESIGN1_RIG['coulomb_friction_Nm']:g} N m and the case's "
        f"{case_friction_Nm:g} N m), identified by the measured-data loop "
        f"(effects taken: {', '.join(e.effect for e in diag.effects_added) or 'none'}) and "
        f"written into the design's calibration as `identify --update` does: "
        f"{p_after.coulomb_friction_Nm:.4g} N m. Ride: {setting.label}.",
        "",
        *_table(["Design 1", *[h for h, _, _ in RIDE_COLUMNS], "friction [N m]"], rows),
        "",
        "Uncompensated Coulomb friction holds the seat to the car's body whenever the controller "
        "asks for less than the friction: the seat then follows the body, and the Wk RMS rises "
        "toward the body's. Fed forward (the command plus the identified friction at the "
        "sampled motor speed), the friction cancels as long as the identification is right and "
        "the motor is not at its limit.",
        "",
    ]


def _dominates(a, b) -> bool:
    return bool(np.all(a <= b) and np.any(a < b))


def _comfort_study(catalogs: Catalogs, req: Requirements, trials: int, seed: int):
    """Run a comfort study in a temporary store: its summary, front, bound and each distinct
    feasible design with its comfort and its drive objectives (as minimisation vectors)."""
    from ..search import jobs
    from ..search.polish import design_key
    from ..search.problem import OBJECTIVE_SETS, Problem, to_minimization
    from ..search.space import DesignSpace, Point
    from .search_report import front_rows

    names = OBJECTIVE_SETS["comfort"]
    with tempfile.TemporaryDirectory(prefix="designspace-ride-study-") as d:
        url = f"sqlite:///{d}/study.db"
        summary = jobs.run(
            url,
            "comfort",
            trials,
            seed=seed,
            requirements=req,
            catalogs=catalogs,
            objectives=names,
        )
        study = jobs.load_study(jobs.open_storage(url), "comfort")
        front = front_rows(study, catalogs)
        feasible = {}
        for t in study.get_trials(deepcopy=False):
            if t.user_attrs.get("feasible"):
                feasible.setdefault(design_key(t.user_attrs["point"]), t)
    drive = Problem(DesignSpace(catalogs, req), jobs.duty_for(req), OBJECTIVE_SETS["drive"])
    records = []
    for t in feasible.values():
        out = drive.evaluate(Point(**t.user_attrs["point"]))
        records.append(
            (
                t,
                t.user_attrs["objectives"]["comfort_wk_m_s2"],
                to_minimization(out.objectives),
                out.objectives,
            )
        )
    return summary, front, study.user_attrs.get("comfort_bound_wk_m_s2", math.nan), records


def study_section(catalogs: Catalogs, req: Requirements, trials: int, seed: int) -> list[str]:
    """A study with the comfort objective, its front, and the designs the drive objectives rank
    lower that ride better."""
    from ..search.problem import OBJECTIVE_SETS

    names = OBJECTIVE_SETS["comfort"]
    summary, front, bound, records = _comfort_study(catalogs, req, trials, seed)
    better, largest = [], 0.0  # (gain, rides better, ranked above it); the largest gain at all
    for a in records:
        for b in records:
            if _dominates(a[2], b[2]) and b[1] < a[1]:
                largest = max(largest, 1 - b[1] / a[1])
                if b[1] < a[1] * (1 - 0.01):
                    better.append((1 - b[1] / a[1], b, a))
    better.sort(key=lambda x: -x[0])
    wk = [r[1] for r in records]
    spread = (
        f"Across the {len(records)} distinct feasible designs the Wk RMS ranges from "
        f"{min(wk):.4g} to {max(wk):.4g} m/s^2 (the ideal actuator: "
        f"{bound:.4g}); the largest gain "
        f"of a design over one that dominates it in the drive objectives is {largest:.3%}."
        if records
        else "No feasible design."
    )
    rows = [
        [
            r["trial"],
            r["mechanism"],
            r["point"]["motor"],
            r["point"]["ball_screw"],
            *[r["objectives"][k] for k in names],
        ]
        for r in sorted(front, key=lambda r: r["objectives"]["comfort_wk_m_s2"])
    ]
    lines = [
        "## A study with the comfort objective",
        "",
        f"`optimize --objectives comfort`: {summary['trials_complete']} trials (method nlp, seed "
        f"{seed}, the paper's Table 1 requirements, both mechanisms) and "
        f"{summary['polish_trials']} polish neighbours; {summary['feasible']} feasible trials, "
        f"{len(records)} distinct feasible designs, {len(front)} on the front in comfort, cost "
        f"and moving mass. Comfort is the Wk RMS of each design's own ride "
        f"({comfort_setting(req).label}).",
        "",
        *_table(
            [
                "trial",
                "mechanism",
                "motor",
                "ball screw",
                "Wk RMS [m/s^2]",
                "cost index",
                "moving mass [kg]",
            ],
            rows,
        ),
        "",
        spread,
        "",
        "### Does a design the drive objectives rank lower ride better?",
        "",
        "Every pair of the study's distinct feasible designs where one dominates the other in the "
        "drive objectives (moving mass, cost, acceleration margin) and the dominated one rides "
        "better by more than 1 % (Wk RMS):",
        "",
    ]
    if not better:
        lines += [
            "None does: wherever the drive objectives rank one design above another, it "
            "rides as well or better (within 1 %). Without friction and below its motor's limits, "
            "every design's controller, designed with its actuator's inertia, rides within the "
            "narrow range above: the friction (see the calibration) and, under the reduced-state "
            "controller, the drivetrain mode are what set designs apart.",
            "",
        ]
        return lines
    lines.append(f"{len(better)} such pairs. The five largest gains:")
    lines.append("")
    pair_rows = []
    for gain, b, a in better[:5]:
        pair_rows.append(
            [
                f"trial {b[0].number}: {b[0].user_attrs['point']['motor']} / "
                f"{b[0].user_attrs['point']['ball_screw']}",
                b[1],
                f"trial {a[0].number}: {a[0].user_attrs['point']['motor']} / "
                f"{a[0].user_attrs['point']['ball_screw']}",
                a[1],
                f"{gain:.1%}",
            ]
        )
    lines += _table(
        [
            "rides better",
            "its Wk RMS",
            "ranked above it (dominates it in the drive objectives)",
            "its Wk RMS",
            "comfort gain",
        ],
        pair_rows,
    )
    lines.append("")
    return lines


def design_ride_markdown(
    catalogs: Catalogs | None = None, study_trials: int = 200, seed: int = 0
) -> str:
    """The whole document (``docs/design_ride.md``)."""
    catalogs = catalogs or load_catalogs()
    req = Requirements()
    lines = [
        "# Each design's own ride",
        "",
        "Generated by `designspace design-ride-report --write-doc docs/design_ride.md`; every "
        "figure below is computed by the model (`designspace.ride.own_ride`, "
        "`designspace.ride.actuator`).",
        "",
        "The half-car + seat of the ride model with the design's actuator between seat and body: "
        "its reflected inertia (at the static seat position) on the stroke, its drivetrain's first "
        "mode (the drivetrain stiffness referred to the seat there, damping ratio "
        f"{DRIVETRAIN_DAMPING_RATIO:g}, estimated), the motor's torque-speed limit through the "
        "mechanism's transfer at the present stroke, no torque past the maximum speed in the "
        "direction of motion, and the Coulomb friction at the motor (the design's calibration, "
        "none without one). The controller is designed on the rigid model with the actuator's "
        "inertia and runs sampled at 1 kHz. No end stops are modelled: a peak stroke past the "
        "design's half stroke (40 mm) is reported by the duty-cycle stroke check. Saturated is "
        "the time the command exceeded the limit. The own-duty checks use the design's simulated "
        "stroke, speed, acceleration and force (bump, then road) in place of Table 1's corners. "
        "The ideal actuator is the reference, not a strict lower bound: a reflected inertia on "
        "the stroke is an inerter, and an LQR designed with it can ride slightly better.",
        "",
        "## The paper's designs",
        "",
        *paper_designs_section(catalogs, req),
        *calibration_section(catalogs, req),
        *study_section(catalogs, req, study_trials, seed),
    ]
    return "\n".join(lines) + "\n"
