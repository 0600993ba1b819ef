"""CLI: ``designspace comfort`` (the comfort-stroke trade-off), ``requirements --from-ride`` and
``ride-report``."""

from __future__ import annotations

import json
import sys

import numpy as np

from ..files import write_json
from .terminal import progress


def _params(args):
    from ..ride.model import ride_parameters

    kw = {"speed_m_s": args.speed_m_s}
    for name in ("seat_mass_kg", "body_mass_kg", "seat_stiffness_N_m", "seat_distance_m"):
        v = getattr(args, name, None)
        if v is not None:
            kw[name] = v
    return ride_parameters(**kw)


def cmd_comfort(args) -> int:
    from ..errors import ParameterError
    from ..files import atomic_write_text
    from ..reporting.figures import tradeoff_figure
    from ..ride.tradeoff import comfort_tradeoff, default_q_grid, tradeoff_summary

    params = _params(args)
    if args.q is not None:
        q = np.asarray(args.q, dtype=float)
        if np.any(~(q > 0)):
            raise ParameterError(f"--q values must be positive (got {args.q})")
    else:
        q = default_q_grid(args.n_q)
    damping = None
    if args.passive_damping is not None:
        damping = np.asarray(args.passive_damping, dtype=float)
        if np.any(~(damping > 0)):
            raise ParameterError("--passive-damping values must be positive")
    with progress("covariance sweep") as update:
        df = comfort_tradeoff(
            params, args.road_class, q, damping, args.correlation, progress=update
        )
    summary = tradeoff_summary(df, params, args.road_class)
    if args.plot:
        atomic_write_text(
            args.plot, tradeoff_figure(df, args.measure).to_html(include_plotlyjs=True)
        )
    if args.json:
        rec = json.loads(df.to_json(orient="records"))
        write_json({"tradeoff": rec, "summary": summary, "parameters": params.model_dump()})
    else:
        cols = [
            "controller",
            "q",
            "seat_damping_N_s_m",
            "rms_stroke_m",
            "rms_seat_accel_m_s2",
            "rms_seat_accel_wk_m_s2",
            "rms_seat_accel_wf_m_s2",
            "msdv_1h_m_s15",
            "rms_actuator_force_N",
        ]
        print(df[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        print(json.dumps(summary, indent=1))
    return 0


def cmd_requirements(args) -> int:
    from ..errors import ParameterError
    from ..files import atomic_write_text, dump_yaml
    from ..ride.control import controller_gain, q_from_paper
    from ..ride.scenarios import (
        REQUIREMENT_RESERVE,
        bump_scenario,
        requirements_from_simulations,
        simulate,
        stochastic_scenario,
    )

    if not args.from_ride:
        raise ParameterError(
            "only --from-ride is implemented: derive requirements from ride simulations"
        )
    params = _params(args)
    q = q_from_paper(args.q, args.q_scaling)
    if not q > 0:
        raise ParameterError(f"--q must be positive (got {args.q})")
    K = controller_gain(params, args.controller, q)
    sims = {}
    for f in args.bump_frequencies:
        t, fr, rr = bump_scenario(params, args.bump_height_m, frequency_Hz=f)
        sims[f"bump {f:g} Hz"] = simulate(params, K, t, fr, rr)
    try:
        t, fr, rr = stochastic_scenario(params, args.road_class, args.duration_s, seed=args.seed)
    except ParameterError as exc:
        raise ParameterError(f"--duration-s: {exc}") from None
    sims[f"ISO 8608 class {args.road_class}"] = simulate(params, K, t, fr, rr)
    req, peaks = requirements_from_simulations(
        sims,
        REQUIREMENT_RESERVE if args.reserve is None else args.reserve,
        source=f"ride: {args.controller} q={args.q:g} ({args.q_scaling}), v={params.speed_m_s:g} "
        "m/s, "
        f"class {args.road_class}, bumps {args.bump_height_m:g} m at "
        f"{', '.join(map(str, args.bump_frequencies))} Hz",
    )
    from ..design.schema import DutyCycleSpec

    spec = DutyCycleSpec(
        controller=args.controller,
        q=args.q,
        q_scaling=args.q_scaling,
        road_class=args.road_class,
        speed_m_s=params.speed_m_s,
        duration_s=args.duration_s,
        seed=args.seed,
        bump_height_m=args.bump_height_m,
        bump_frequencies_Hz=tuple(args.bump_frequencies),
    )
    req = req.model_copy(update={"duty_cycle": spec})
    data = {**req.model_dump(mode="json"), "derivation": {k: float(v) for k, v in peaks.items()}}
    text = dump_yaml({k: v for k, v in data.items() if k != "derivation"})
    text += "# derivation (peaks before the reserve):\n" + "".join(
        f"#   {k}: {v:.6g}\n" for k, v in peaks.items()
    )
    if args.output:
        atomic_write_text(args.output, text)
    if args.json:
        write_json(data)
    elif not args.output:
        sys.stdout.write(text)
    return 0


def register(sub) -> None:
    def common(p):
        p.add_argument("--road-class", default="C", help="ISO 8608 class A-H (default C)")
        p.add_argument("--speed-m-s", type=float, default=15.0)
        p.add_argument("--seat-mass-kg", type=float, default=None)
        p.add_argument("--body-mass-kg", type=float, default=None)
        p.add_argument("--seat-stiffness-N-m", dest="seat_stiffness_N_m", type=float, default=None)
        p.add_argument("--seat-distance-m", type=float, default=None)
        p.add_argument("--json", action="store_true")

    p = sub.add_parser(
        "comfort", help="comfort-stroke trade-off by covariance analysis (PAS, FAS, FASr)"
    )
    common(p)
    p.add_argument(
        "--q", type=float, nargs="+", default=None, help="q values (default: 60 from 1e5 to 1e-2)"
    )
    p.add_argument("--n-q", type=int, default=60)
    p.add_argument(
        "--passive-damping",
        type=float,
        nargs="+",
        default=None,
        help="PAS seat damping values [N s/m]",
    )
    p.add_argument(
        "--correlation",
        choices=["delay", "none", "same"],
        default="delay",
        help="rear input: delayed copy (exact), uncorrelated, or the same (delay ignored)",
    )
    p.add_argument(
        "--measure",
        default="rms_seat_accel_m_s2",
        choices=[
            "rms_seat_accel_m_s2",
            "rms_seat_accel_wk_m_s2",
            "rms_seat_accel_wf_m_s2",
            "msdv_1h_m_s15",
        ],
    )
    p.add_argument("--plot", default=None, metavar="HTML", help="write the plotly trade-off figure")
    p.set_defaults(func=cmd_comfort)

    p = sub.add_parser("requirements", help="derive a requirements file from ride simulations")
    common(p)
    p.add_argument("--from-ride", action="store_true")
    p.add_argument("--controller", choices=["PAS", "FAS", "FASr"], default="FAS")
    p.add_argument("--q", type=float, default=1e4, help="the paper's q (default 1e4)")
    p.add_argument("--q-scaling", choices=["si", "per_g2"], default="per_g2")
    p.add_argument(
        "--reserve",
        type=float,
        default=None,
        help="factor on the simulated peaks (default: designspace.ride.scenarios."
        "REQUIREMENT_RESERVE)",
    )
    p.add_argument("--bump-height-m", type=float, default=0.10)
    p.add_argument(
        "--bump-frequencies",
        type=float,
        nargs="+",
        default=[10.0],
        help="cosine bumps (paper §2.2: 10 Hz)",
    )
    p.add_argument("--duration-s", type=float, default=20.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("-o", "--output", default=None)
    p.set_defaults(func=cmd_requirements)
    register_report(sub)
    register_ride(sub)


def cmd_ride(args) -> int:
    """A design's own ride: its comfort with its actuator against the ideal actuator's."""
    from ..catalogs import load_catalogs
    from ..design.evaluate import evaluate, resolve
    from ..design.schema import load_design
    from ..reporting.ride_figures import OWN_RIDE_ROWS
    from ..ride.own_ride import (
        comfort_setting,
        design_comfort,
        ideal_comfort,
        ideal_comfort_covariance,
    )
    from .common import _print_table, _requirements_for

    catalogs = load_catalogs(args.catalogs)
    design = load_design(args.design)
    req, req_from = _requirements_for(args, design)
    setting = comfort_setting(req, args.controller, args.q, args.friction_compensation)
    with progress("ride simulations") as bar:
        update = bar or (lambda done, total: None)
        update(0, 3)
        own = design_comfort(resolve(design, catalogs), setting, args.friction_torque_Nm)
        update(1, 3)
        ideal = ideal_comfort(setting)
        update(2, 3)
        bound = ideal_comfort_covariance(setting)
        update(3, 3)
    ev = evaluate(design, req, catalogs, duty=own.duty_cycle())
    failed = [c.name for c in ev.checks if c.severity == "required" and not c.passed]
    friction_from = (
        "--friction-torque-Nm"
        if args.friction_torque_Nm is not None
        else ("the design's calibration" if design.calibration else "none declared (0 N m)")
    )
    if args.json:
        write_json(
            {
                "design": design.name,
                "mechanism": design.mechanism,
                "requirements_from": req_from,
                "setting": setting.__dict__,
                "friction_from": friction_from,
                "design_figures": own.figures,
                "ideal_figures": ideal.figures,
                "ideal_covariance_wk_rms_m_s2": bound,
                "checks_with_own_duty": [c.as_dict() for c in ev.checks],
                "required_checks_failed": failed,
            }
        )
        return 0
    print(f"requirements: {req_from}")
    print(f"ride: {setting.label}; friction: {friction_from}")
    rows = [
        [label, own.figures[k] * f, ideal.figures[k] * f, unit]
        for k, label, unit, f in OWN_RIDE_ROWS
    ]
    _print_table(
        ["figure", design.name, "ideal actuator", "unit"],
        rows,
        title=f"{design.name}: its own ride against the ideal actuator's",
    )
    print(f"ideal actuator by covariance (stationary road, no sampling): {bound:.4g} m/s^2")
    print(
        f"drive checks with the design's own duty cycle: {len(ev.checks)} checks, "
        f"{len(failed)} required failed" + (f" ({', '.join(failed)})" if failed else "")
    )
    return 0


def register_ride(sub) -> None:
    p = sub.add_parser(
        "ride",
        help="a design's own ride: its comfort with its actuator against the ideal actuator's",
    )
    p.add_argument("design")
    p.add_argument(
        "--requirements",
        default=None,
        help="requirements (their duty_cycle block sets the road and controller)",
    )
    p.add_argument("--catalogs", default=None)
    p.add_argument("--controller", choices=["PAS", "FAS", "FASr"], default=None)
    p.add_argument("--q", type=float, default=None, help="q in SI [1/s^4] (default: the ride's)")
    p.add_argument(
        "--friction-torque-Nm",
        dest="friction_torque_Nm",
        type=float,
        default=None,
        help="Coulomb friction at the motor [N m] (default: the design's calibration, else 0)",
    )
    p.add_argument(
        "--friction-compensation",
        type=float,
        default=0.0,
        help="fraction of the friction the controller feeds forward (0-1, default 0)",
    )
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_ride)


def cmd_ride_report(args) -> int:
    from ..files import write_doc_or_print
    from ..reporting.ride_report import ride_report_markdown

    write_doc_or_print(ride_report_markdown(), args.write_doc)
    return 0


def cmd_design_ride_report(args) -> int:
    from ..files import write_doc_or_print
    from ..reporting.design_ride_report import design_ride_markdown

    write_doc_or_print(
        design_ride_markdown(study_trials=args.trials, seed=args.seed), args.write_doc
    )
    return 0


def register_report(sub) -> None:
    p = sub.add_parser(
        "design-ride-report",
        help="each design's own ride, its calibration and a comfort study (docs/design_ride.md)",
    )
    p.add_argument("--write-doc", default=None, metavar="PATH")
    p.add_argument("--trials", type=int, default=200, help="trials of the comfort study")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=cmd_design_ride_report)
    p = sub.add_parser(
        "ride-report", help="the paper's ride claims in this model's numbers (docs/ride.md)"
    )
    p.add_argument("--write-doc", default=None, metavar="PATH")
    p.set_defaults(func=cmd_ride_report)
