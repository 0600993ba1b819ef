"""CLI: ``designspace comfort`` (the comfort-stroke trade-off) and ``designspace requirements --from-ride``."""
from __future__ import annotations

import json
import sys

import numpy as np

from .terminal import progress


def _params(args):
    from .ride import ride_parameters

    kw = {"speed_m_s": args.speed_m_s}
    for name in ("seat_mass_kg", "body_mass_kg", "seat_stiffness_N_m", "seat_distance_m"):
        v = getattr(args, name, None)
        if v is not None:
            kw[name] = v
    return ride_parameters(**kw)


def cmd_comfort(args) -> int:
    from .errors import ParameterError
    from .io import atomic_write_text
    from .ride import comfort_tradeoff, default_q_grid, tradeoff_figure, tradeoff_summary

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
        df = comfort_tradeoff(params, args.road_class, q, damping, args.correlation, progress=update)
    summary = tradeoff_summary(df, params, args.road_class)
    if args.plot:
        atomic_write_text(args.plot, tradeoff_figure(df, args.measure).to_html(include_plotlyjs="cdn"))
    if args.json:
        rec = json.loads(df.to_json(orient="records"))
        json.dump({"tradeoff": rec, "summary": summary, "parameters": params.model_dump()}, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        cols = ["controller", "q", "seat_damping_N_s_m", "rms_stroke_m", "rms_seat_accel_m_s2", "rms_seat_accel_wk_m_s2",
                "rms_seat_accel_wf_m_s2", "msdv_1h_m_s15", "rms_actuator_force_N"]
        print(df[cols].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        print(json.dumps(summary, indent=1))
    return 0


def cmd_requirements(args) -> int:
    from .errors import ParameterError
    from .io import atomic_write_text, dump_yaml
    from .ride import bump_scenario, controller_gain, q_from_paper, requirements_from_simulations, simulate, stochastic_scenario

    if not args.from_ride:
        raise ParameterError("only --from-ride is implemented: derive requirements from ride simulations")
    params = _params(args)
    q = q_from_paper(args.q, args.q_scaling)
    if not q > 0:
        raise ParameterError(f"--q must be positive (got {args.q})")
    K = controller_gain(params, args.controller, q)
    sims = {}
    for f in args.bump_frequencies:
        t, fr, rr = bump_scenario(params, args.bump_height_m, frequency_Hz=f)
        sims[f"bump {f:g} Hz"] = simulate(params, K, t, fr, rr)
    t, fr, rr = stochastic_scenario(params, args.road_class, args.duration_s, seed=args.seed)
    sims[f"ISO 8608 class {args.road_class}"] = simulate(params, K, t, fr, rr)
    req, peaks = requirements_from_simulations(
        sims, args.reserve, source=f"ride: {args.controller} q={args.q:g} ({args.q_scaling}), v={params.speed_m_s:g} m/s, "
                                   f"class {args.road_class}, bumps {args.bump_height_m:g} m at {', '.join(map(str, args.bump_frequencies))} Hz")
    data = {**req.model_dump(), "derivation": {k: float(v) for k, v in peaks.items()}}
    text = dump_yaml({k: v for k, v in data.items() if k != "derivation"})
    text += "# derivation (peaks before the reserve):\n" + "".join(f"#   {k}: {v:.6g}\n" for k, v in peaks.items())
    if args.output:
        atomic_write_text(args.output, text)
    if args.json:
        json.dump(data, sys.stdout, indent=1)
        sys.stdout.write("\n")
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

    p = sub.add_parser("comfort", help="comfort-stroke trade-off by covariance analysis (PAS, FAS, FASr)")
    common(p)
    p.add_argument("--q", type=float, nargs="+", default=None, help="q values (default: 60 from 1e5 to 1e-2)")
    p.add_argument("--n-q", type=int, default=60)
    p.add_argument("--passive-damping", type=float, nargs="+", default=None, help="PAS seat damping values [N s/m]")
    p.add_argument("--correlation", choices=["delay", "none", "same"], default="delay",
                   help="rear input: delayed copy (exact), uncorrelated, or the same (delay ignored)")
    p.add_argument("--measure", default="rms_seat_accel_m_s2",
                   choices=["rms_seat_accel_m_s2", "rms_seat_accel_wk_m_s2", "rms_seat_accel_wf_m_s2", "msdv_1h_m_s15"])
    p.add_argument("--plot", default=None, metavar="HTML", help="write the plotly trade-off figure")
    p.set_defaults(func=cmd_comfort)

    p = sub.add_parser("requirements", help="derive a requirements file from ride simulations")
    common(p)
    p.add_argument("--from-ride", action="store_true")
    p.add_argument("--controller", choices=["PAS", "FAS", "FASr"], default="FAS")
    p.add_argument("--q", type=float, default=1e4, help="the paper's q (default 1e4)")
    p.add_argument("--q-scaling", choices=["si", "per_g2"], default="per_g2")
    p.add_argument("--reserve", type=float, default=1.25)
    p.add_argument("--bump-height-m", type=float, default=0.10)
    p.add_argument("--bump-frequencies", type=float, nargs="+", default=[10.0], help="cosine bumps (paper §2.2: 10 Hz)")
    p.add_argument("--duration-s", type=float, default=20.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("-o", "--output", default=None)
    p.set_defaults(func=cmd_requirements)


def ride_report_markdown() -> str:
    """The paper's ride claims in this model's numbers (``designspace ride-report``)."""
    from .ride import (bump_scenario, comfort_tradeoff, controller_gain, q_from_paper, requirements_from_simulations,
                       ride_parameters, simulate, stochastic_scenario, tradeoff_summary)

    p = ride_parameters()
    df = comfort_tradeoff(p, "C")
    s = tradeoff_summary(df, p, "C")
    bp = s["best_passive"]
    L = ["# Ride model: the paper's claims in this model's numbers", "",
         "Generated by `designspace ride-report --write-doc docs/ride.md`; do not edit by hand.", "",
         "Half-car + seat, Appendix A parameters (M_s 500 kg, J_p 1237.5 kg m^2, m_us 40 kg, m_sd 200 kg, k_t 160 kN/m, "
         "k_s 16 kN/m, b_s 980 N s/m, k_ss 10 kN/m, l_f 1.25 m, l_r = l_s = 1.5 m, seat behind the CG), 15 m/s. "
         "Road: ISO 8608 class C (G_d(n0) = 256e-6 m^3), white road velocity, rear input a copy of the front delayed "
         f"by {p.delay_s:.4f} s, integrated exactly in the frequency domain. FAS: discrete LQR (Ts = 1 ms) with the cross "
         "term; FASr: two static gains on z_ss and seat velocity minimising the continuous expected cost (Lyapunov, "
         "analytic gradient), bounded so that the gains stay stable when sampled at 1 ms.", "",
         "## Covariance analysis (class C, 15 m/s)", "",
         f"- Best passive seat over the damping sweep (100 to 1e5 N s/m): b_ss = {bp['seat_damping_N_s_m']:.0f} N s/m, "
         f"RMS seat acceleration {bp['rms_seat_accel_m_s2']:.3f} m/s^2, RMS stroke {bp['rms_stroke_m'] * 1e3:.1f} mm.",
         f"- The paper's passive damper, both readings: 1e3 N s/m gives {s['passive_b_1e+03']['rms_seat_accel_m_s2']:.3f} m/s^2 "
         f"and {s['passive_b_1e+03']['rms_stroke_m'] * 1e3:.1f} mm; 1e5 N s/m (as printed) gives "
         f"{s['passive_b_1e+05']['rms_seat_accel_m_s2']:.3f} m/s^2 and {s['passive_b_1e+05']['rms_stroke_m'] * 1e3:.2f} mm "
         "(a nearly rigid seat). The time simulations and the PAS reference use 1e3; the covariance sweep spans both.", ""]
    L += ["| FAS at RMS stroke | reduction of RMS seat acceleration vs the best passive seat |", "|---:|---:|"]
    for r in s["fas_reduction_vs_best_passive"]:
        L.append(f"| {r['rms_stroke_m'] * 1e3:.1f} mm | {r['reduction']:.0%} |")
    fr = s["fasr_over_fas_at_equal_stroke"]
    s90 = s.get("fas_rms_stroke_for_90pct_reduction_m")
    L += ["", (f"FAS reaches 90 % lower RMS seat acceleration than the best passive seat at {s90 * 1e3:.1f} mm RMS stroke "
               f"({s90 / bp['rms_stroke_m']:.1f} times the passive stroke; about ±{3 * s90 * 1e2:.1f} cm as a 3-sigma peak). "
               if s90 else "FAS does not reach 90 % lower RMS seat acceleration within the sweep. ") +
          f"FASr over FAS (RMS seat acceleration) at equal RMS stroke: median {fr['median']:.2f}, worst {fr['max']:.2f} "
          f"at {fr['max_at_rms_stroke_m'] * 1e3:.2f} mm RMS stroke.", "",
          "## Which q the paper means", "",
          "| reading | FAS q = 1e4: RMS stroke | FAS RMS seat accel | FASr q = 5e4: RMS stroke | FASr RMS seat accel |",
          "|---|---:|---:|---:|---:|"]
    for k, lab in (("si", "as printed, SI (m/s^2, m)"), ("per_g2", "q / g^2")):
        r = s["paper_q_readings"][k]
        L.append(f"| {lab} | {r['FAS_q1e4_rms_stroke_m'] * 1e3:.1f} mm | {r['FAS_q1e4_rms_seat_accel_m_s2']:.3f} | "
                 f"{r['FASr_q5e4_rms_stroke_m'] * 1e3:.1f} mm | {r['FASr_q5e4_rms_seat_accel_m_s2']:.3f} |")
    L += ["", "Read in SI, q = 1e4 makes the seat stiffer than the passive one (effective stiffness about m_sd sqrt(q) = "
          "20 kN/m), with no comfort gain; read as q / g^2, both controllers give RMS strokes of the same order (1-1.5 cm on "
          "this class C road) and a large comfort gain, which is the paper's trend. The paper's 'about 3 cm' is on its own "
          "road (an OEM proving ground), which the text does not specify.", "",
          "## Time simulations and the requirements they give", "",
          "| q reading | controller | scenario | peak stroke | peak stroke velocity | peak relative accel | peak actuator force |",
          "|---|---|---|---:|---:|---:|---:|"]
    derived = {}
    for scal in ("per_g2", "si"):
        for ctrl, qp in (("FAS", 1e4), ("FASr", 5e4)):
            K = controller_gain(p, ctrl, q_from_paper(qp, scal))
            sims = {}
            t, f_, r_ = bump_scenario(p)
            sims["bump 10 cm, 10 Hz"] = simulate(p, K, t, f_, r_)
            t, f_, r_ = stochastic_scenario(p, "C", 20.0)
            sims["class C + bump + pothole"] = simulate(p, K, t, f_, r_)
            for name, d in sims.items():
                L.append(f"| {scal} | {ctrl} | {name} | {d['stroke_m'].abs().max() * 1e3:.1f} mm | "
                         f"{d['stroke_velocity_m_s'].abs().max():.2f} m/s | {d['stroke_accel_m_s2'].abs().max() / 9.81:.2f} g | "
                         f"{d['actuator_force_N'].abs().max():.0f} N |")
            derived[(scal, ctrl)] = requirements_from_simulations(sims, 1.25)[0]
    req = derived[("per_g2", "FAS")]
    L += ["", "Requirements derived with `designspace requirements --from-ride` defaults (FAS, q = 1e4 read as q / g^2, "
          "the two scenarios above, reserve 1.25), against Table 1:", "",
          "| requirement | derived | Table 1 |", "|---|---:|---:|",
          f"| stroke | ±{req.stroke_m / 2 * 1e3:.0f} mm | ±40 mm |",
          f"| seat (stroke) speed | {req.seat_speed_m_s:.2f} m/s | 0.5 m/s |",
          f"| relative acceleration | {req.seat_accel_m_s2 / 9.81:.2f} g | 1 g |",
          f"| actuator force | {req.seat_force_N:.0f} N | 1000 N |",
          f"| RMS actuator force | {req.seat_force_rms_N:.0f} N | (not given) |", "",
          f"Ratios to Table 1: stroke {req.stroke_m / 0.08:.2f}, speed {req.seat_speed_m_s / 0.5:.2f}, acceleration "
          f"{req.seat_accel_m_s2 / 9.81:.2f}, force {req.seat_force_N / 1000:.2f}. "
          "Where they differ: the relative acceleration is set by the 10 Hz bump, "
          "where the body itself accelerates at about 2 g under the seat (on the stochastic road it is about 1 g, as the "
          "paper reports); the force is lower than Table 1 with the soft (q / g^2) controller and near 1000 N with the SI "
          "reading (see the table), so the paper's ~1000 N is consistent with the stiffer reading of q while its stroke is "
          "consistent with the softer one. The paper took 'a certain reserve' without saying how much; 1.25 is ours.", ""]
    return "\n".join(L)


def cmd_ride_report(args) -> int:
    from .io import write_doc_or_print

    write_doc_or_print(ride_report_markdown(), args.write_doc)
    return 0


_register_core = register


def register(sub) -> None:  # noqa: F811 - extends the registration above
    _register_core(sub)
    p = sub.add_parser("ride-report", help="the paper's ride claims in this model's numbers (docs/ride.md)")
    p.add_argument("--write-doc", default=None, metavar="PATH")
    p.set_defaults(func=cmd_ride_report)
