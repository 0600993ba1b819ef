"""CLI: ``designspace identify LOG.csv [more logs] [--json] [--report DIR] [--update DESIGN.yaml]``."""
from __future__ import annotations

import json
import math
import sys
from datetime import datetime, timezone
from pathlib import Path

from .terminal import fmt as _fmt
from .terminal import progress


def residual_figure(diag):
    """Plotly figure of each channel's residual before and after the added effects (decimated)."""
    import numpy as np
    from plotly.subplots import make_subplots

    channels = list(diag.residuals_after)
    fig = make_subplots(rows=max(1, len(channels)), cols=1, subplot_titles=[f"{ch} residual" for ch in channels])
    for i, ch in enumerate(channels, start=1):
        prob, after = diag.residuals_after[ch]
        t = np.concatenate([c.t for c in prob.ctxs])
        step = max(1, len(t) // 20000)
        m = prob.mask
        fig.add_scatter(x=t[m][::step], y=prob.y[m][::step], name=f"{ch} before", mode="lines", row=i, col=1)
        fig.add_scatter(x=t[m][::step], y=after[m][::step], name=f"{ch} after", mode="lines", row=i, col=1)
        fig.update_yaxes(title_text="N m" if ch == "torque" else "m", row=i, col=1)
    fig.update_layout(height=380 * max(1, len(channels)), title="Residual (measured - model) before and after the added effects")
    return fig


def write_report(diag, out_dir: Path) -> None:
    """Residual plots before and after (plotly HTML), candidates table and identified parameters."""
    import pandas as pd

    from .identify import contract_json
    from .io import atomic_write_text

    out_dir.mkdir(parents=True, exist_ok=True)
    js = contract_json(diag)
    fig = residual_figure(diag)
    atomic_write_text(out_dir / "residuals.html", fig.to_html(include_plotlyjs="cdn"))
    atomic_write_text(out_dir / "candidates.csv", pd.DataFrame(js["candidates"]).to_csv(index=False))
    rows = []
    for e in js["effects_added"]:
        for k, v in e["params"].items():
            rows.append({"effect": e["effect"], "parameter": k, "value": v, "uncertainty": e["uncertainty"].get(k)})
    atomic_write_text(out_dir / "parameters.csv", pd.DataFrame(rows, columns=["effect", "parameter", "value", "uncertainty"]).to_csv(index=False))
    atomic_write_text(out_dir / "identification.json", json.dumps(js, indent=1) + "\n")
    md = ["# Identification report", "", f"Logs: {js['log']}", "",
          f"Before: {js['before']}  ", f"After: {js['after']}", "", "| effect | parameter | value | uncertainty (jackknife) |", "|---|---|---:|---:|"]
    md += [f"| {r['effect']} | {r['parameter']} | {_fmt(r['value'])} | {_fmt(r['uncertainty'])} |" for r in rows]
    md += ["", "| candidate | channel | held-out score | accepted |", "|---|---|---:|---|"]
    md += [f"| {c['effect']} | {c['channel']} | {c['score']:.3f} | {c['accepted']} |" for c in js["candidates"]]
    md += ["", f"Unexplained residual: {js['unexplained_residual']}. {js['residual_note']}", "", "Plots: residuals.html"]
    atomic_write_text(out_dir / "report.md", "\n".join(md) + "\n")


def update_design(design_path: Path, diag, log_names) -> None:
    """Write the identified effects into the design's calibration section (atomically, validated)."""
    from .design import design_from_dict
    from .io import atomic_write_text, dump_yaml, read_yaml

    data = read_yaml(design_path)
    cal = dict(data.get("calibration") or {})
    for e in diag.effects_added:
        cal[e.effect] = {k: (float(v) if isinstance(v, (int, float)) else v) for k, v in e.params.items()}
    cal["provenance"] = {"source": "designspace identify", "logs": list(log_names),
                         "date": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")}
    data["calibration"] = cal
    design_from_dict(data, str(design_path))       # still a valid design
    atomic_write_text(design_path, dump_yaml(data))


def cmd_identify(args) -> int:
    from .identify import contract_json, identify_logs
    from .riglog import read_log

    logs = [read_log(p) for p in args.logs]
    diag = identify_logs(logs)
    js = contract_json(diag)
    if args.report:
        write_report(diag, Path(args.report))
    if args.update:
        update_design(Path(args.update), diag, [str(p) for p in args.logs])
    if args.json:
        json.dump(js, sys.stdout, indent=1, default=lambda o: None if isinstance(o, float) and not math.isfinite(o) else o)
        sys.stdout.write("\n")
    else:
        print(f"logs: {js['log']}  experiment: {js['experiment']}  channels: {', '.join(js['channels'])}")
        print(f"RMS error before: {js['before']}")
        print(f"RMS error after:  {js['after']}")
        if not js["effects_added"]:
            print("no effect added: the declared model explains the log")
        for e in js["effects_added"]:
            ps = ", ".join(f"{k} = {_fmt(v)}" + (f" ± {_fmt(e['uncertainty'][k])}" if k in e["uncertainty"] else "") for k, v in e["params"].items())
            print(f"+ {e['effect']}: {ps} (error drop {e['error_drop']:.0%})\n    {e['evidence']}")
        print("candidates: " + ", ".join(f"{c['effect']} {c['score']:.2f}{'*' if c['accepted'] else ''}" for c in js["candidates"]))
        if js["unexplained_residual"]:
            print(f"unexplained residual: {js['residual_note']}")
    return 0


def identification_markdown(progress=None) -> str:
    """docs/identification.md: the method and a virtual-rig table for every effect; ``progress(i, n)`` per log."""
    import tempfile

    from .identify import contract_json, identify_logs
    from .riglog import read_log
    from .virtual_rig import PAPER_DESIGN1_RIG, STANDARD_CASES, write_experiment

    rows = []
    with tempfile.TemporaryDirectory() as d:
        for i_case, (name, (effects, exp, kw, checks)) in enumerate(STANDARD_CASES.items(), start=1):
            if progress:
                progress(i_case, len(STANDARD_CASES))
            path = write_experiment(Path(d) / f"{name}.csv", PAPER_DESIGN1_RIG, effects, experiment=exp, seed=1, **kw)
            js = contract_json(identify_logs([read_log(path)]))
            added = {e["effect"]: e for e in js["effects_added"]}
            ch = "position_rms_m" if exp == "locked" or name == "lever_length" else "torque_rms_Nm"
            for eff, key, injected, _tol in checks:
                got = added.get(eff, {}).get("params", {}).get(key)
                unc = added.get(eff, {}).get("uncertainty", {}).get(key)
                rows.append((name, exp, f"{eff}.{key}", injected, got, unc, js["before"][ch], js["after"][ch], ch,
                             ", ".join(added) or "none"))
    L = ["# Identification: method and virtual-rig results", "",
         "Generated by `designspace identify-report --write-doc docs/identification.md`; do not edit by hand.", "",
         "## Method", "",
         "1. **Read** the log (CSV + YAML sidecar, `../shared/rig-log-format.md`), validating every row and field.",
         "2. **Predict** each channel from the measured motion with the declared model: the torque reference by inverse "
         "dynamics (exact Scott-Russell kinematics, Eq. 21-23, with the velocity terms; position-dependent reflected "
         "inertia; gravity; declared springs and Coulomb friction; torque constant), the seat position from the motor "
         "angle. Speed and acceleration are central differences of the encoder angle; the logged reference is aligned "
         "with its zero-order hold.",
         "3. **Filter consistently**: the prediction, the measurement and every effect column pass one identical "
         "Savitzky-Golay smoothing (41 samples, cubic), so linear terms match whatever the filter does.",
         "4. **Mask** what no inverse-dynamics model can explain: filter edges, the first second, and on the torque channel "
         "the slow zone around reversals where friction flips below the encoder's resolution (kept in presliding tests).",
         "5. **Diagnose**: every effect of the contract is a set of columns linear in its parameters, with one nonlinear "
         "parameter found by search on training data only (Stribeck speed, Dahl sigma0, cogging order, delay, backlash "
         "force scale, lever length). Effects are added greedily by the share of the held-out squared error they remove "
         "(ten time blocks: fit on the even ones and test on the odd ones, and the reverse). An effect is refused when it "
         "removes less than 5 %, when its fitted parameters are unphysical, when its nonlinear optimum sits on the edge "
         "of the search range, when its signature lies mostly beyond the measurement bandwidth, or when the residual is "
         "already within twice the floor set by the sensors' resolution.",
         "6. **Report** the parameters with jackknife uncertainties over the ten blocks, the error before and after, "
         "the candidates' scores, and any narrow spectral line left in the residual (`unexplained_residual`).", "",
         "## Virtual rig: one log per effect, at the paper's sizes where it gives them", "",
         "Each log is written by `designspace.virtual_rig` (its own forward simulation: Lagrange equation with numerically "
         "differentiated kinematics, Dahl friction state, dead-time buffer, position and speed controllers, encoder "
         "quantisation and noisy speed) for Design 1 on the rig (no seat, no springs), seed 1.", "",
         "| log | experiment | parameter | injected | identified | ± (jackknife) | error | RMS before | RMS after | channel | effects added |",
         "|---|---|---|---:|---:|---:|---:|---:|---:|---|---|"]
    for name, exp, key, inj, got, unc, b, a, ch, added in rows:
        err = "-" if got is None else f"{(got - inj) / inj:+.1%}"
        L.append(f"| {name} | {exp} | {key} | {inj:.4g} | {'-' if got is None else f'{got:.4g}'} | "
                 f"{'-' if unc is None else f'{unc:.2g}'} | {err} | {b:.3g} | {a:.3g} | {ch.split('_')[0]} | {added} |")
    L += ["", "The delay is resolved to about half the 0.5 ms sample period (the jackknife spread is statistical only and does not include that systematic resolution). A clean log gets no effect; a log with a "
          "50 Hz pickup on the torque signal gets `unexplained_residual: true` and no effect (see the tests).", ""]
    return "\n".join(L)


def cmd_identify_report(args) -> int:
    from .io import write_doc_or_print

    with progress("virtual-rig logs") as update:
        text = identification_markdown(update)
    write_doc_or_print(text, args.write_doc)
    return 0


def cmd_rig(args) -> int:
    from .io import read_yaml
    from .virtual_rig import PAPER_DESIGN1_RIG, write_experiment

    effects = read_yaml(args.effects) if args.effects else {}
    kw = {k: v for k, v in (("frequency_Hz", args.frequency_Hz), ("duration_s", args.duration_s)) if v is not None}
    path = write_experiment(args.output, PAPER_DESIGN1_RIG, effects or {}, experiment=args.experiment, seed=args.seed, **kw)
    print(path)
    return 0


def register(sub) -> None:
    p = sub.add_parser("identify", help="identify missing effects from rig logs (CSV + YAML sidecar)")
    p.add_argument("logs", nargs="+", metavar="LOG.csv")
    p.add_argument("--json", action="store_true")
    p.add_argument("--report", default=None, metavar="DIR", help="write plots, tables and parameters to DIR")
    p.add_argument("--update", default=None, metavar="DESIGN.yaml", help="write the identified effects into the design's calibration")
    p.set_defaults(func=cmd_identify)
    p = sub.add_parser("identify-report", help="virtual-rig table for every effect (docs/identification.md)")
    p.add_argument("--write-doc", default=None, metavar="PATH")
    p.set_defaults(func=cmd_identify_report)
    p = sub.add_parser("rig", help="write a virtual-rig log of one experiment")
    p.add_argument("output", metavar="LOG.csv")
    p.add_argument("--experiment", default="slow_sine", choices=["slow_sine", "presliding", "spring", "locked", "speed_step", "free"])
    p.add_argument("--effects", default=None, metavar="EFFECTS.yaml", help="mapping effect -> parameters")
    p.add_argument("--frequency-Hz", type=float, default=None)
    p.add_argument("--duration-s", type=float, default=None)
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=cmd_rig)
