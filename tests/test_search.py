"""The design-space search: Pareto tools against brute force, the spring bound against the exact
solution, NLP gradients against finite differences, the batch path against the scalar evaluation,
and the headless jobs (local store): feasible fronts, export round trip, infeasible requirements
and bad input."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from designspace.catalogs import load_catalogs
from designspace.design.checks import check_specs, normalized
from designspace.design.evaluate import envelope, resolve
from designspace.design.schema import Requirements
from designspace.search import springs
from designspace.search.exhaustive import enumerate_designs
from designspace.search.pareto import hypervolume, nondominated_mask
from designspace.search.problem import Problem
from designspace.search.space import DesignSpace

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def problem():
    return Problem(DesignSpace(load_catalogs(), Requirements()))


def run(*args, cwd, timeout=600):
    return subprocess.run(
        [sys.executable, "-m", "designspace.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


# ----------------------------------------------------------------------------- Pareto tools
def test_nondominated_mask_against_brute_force():
    rng = np.random.default_rng(3)
    F = rng.random((300, 3))
    brute = np.array([not any(np.all(g <= f) and np.any(g < f) for g in F) for f in F])
    np.testing.assert_array_equal(nondominated_mask(F), brute)


@pytest.mark.parametrize("m", [2, 3])
def test_hypervolume_against_monte_carlo(m):
    rng = np.random.default_rng(m)
    F, ref = rng.random((25, m)), np.full(m, 1.2)
    S = rng.random((400_000, m)) * 1.2
    dominated = np.zeros(len(S), bool)
    for f in F:
        dominated |= np.all(S >= f, axis=1)
    mc = dominated.mean() * 1.2**m
    assert hypervolume(F, ref) == pytest.approx(mc, rel=0.01)  # MC standard error ~0.1 %


def test_hypervolume_of_one_point_is_its_box():
    assert hypervolume(np.array([[1.0, 2.0, 3.0]]), np.array([2.0, 4.0, 7.0])) == pytest.approx(
        1 * 2 * 4
    )


# ----------------------------------------------------------------------------- springs
@pytest.mark.parametrize("count", [2, 4, 8])
def test_geometric_program_bounds_the_exact_spring_mass(problem, count):
    space = problem.space
    mat = space.catalogs["materials"]["en10270_1_sm"]
    wires = [space.wire_diameter_m(w) for w in space.wires]
    gp = springs.spring_relaxation(
        space.requirements,
        count,
        mat["youngs_modulus_Pa"],
        mat["yield_strength_Pa"],
        mat["density_kg_m3"],
        (min(wires), max(wires)),
    )
    exact = [springs.exact_spring(space, w, count) for w in space.wires]
    best = min(s.wire_mass_kg for s in exact if s.feasible)
    assert gp.feasible and gp.wire_mass_kg <= best * (1 + 1e-6)
    assert best / gp.wire_mass_kg < 1.5  # the relaxation (q = 1, continuous wire) is tight-ish


def test_exact_spring_meets_the_evaluators_checks(problem):
    s = springs.exact_spring(problem.space, "en10270_1_sm_10", 4)
    assert s.feasible
    pt = problem.space.paper_point(problem.space.mechanisms[0]).with_(
        spring_wire=s.wire,
        spring_count=4,
        active_coils=s.active_coils,
        coil_diameter_m=s.coil_diameter_m,
        arm_length_m=s.arm_length_m,
    )
    out = problem.evaluate(pt)
    assert out.constraints["spring total stiffness"] <= 0
    assert out.constraints["spring stress at largest deflection (Eq. 11 with q)"] <= 0


# ----------------------------------------------------------------------------- one model, three
# paths
def test_casadi_constraint_gradients_match_finite_differences(problem):
    """The NLP's exact gradients (CasADi on the check functions) against central differences."""
    import casadi as ca

    space = problem.space
    mech = space.mechanisms[0]
    p0 = resolve(space.design(space.paper_point(mech)), space.catalogs).as_dict()
    x = ca.SX.sym("x", 2)
    p = dict(p0, lever_length_m=x[0], seat_height_low_m=x[1], seat_height_high_m=x[1] + 0.08)
    specs = [
        s
        for s in check_specs(p, envelope(p), problem.requirements, problem.duty)
        if s.severity == "required"
    ]
    g = ca.vertcat(*[ca.reshape(ca.SX(v), -1, 1) for s in specs for v in normalized(s)])
    f = ca.Function("g", [x], [g, ca.jacobian(g, x)])
    x0 = np.array([0.26, 0.08])
    _, J = f(x0)
    J = np.asarray(J)
    h = 1e-7
    for i in range(2):
        e = np.zeros(2)
        e[i] = h
        fd = (np.asarray(f(x0 + e)[0]) - np.asarray(f(x0 - e)[0])).ravel() / (2 * h)
        ok = np.isfinite(fd)
        np.testing.assert_allclose(J[ok, i], fd[ok], rtol=1e-4, atol=1e-6)


def test_batch_enumeration_matches_the_scalar_evaluation(problem):
    res = enumerate_designs(problem, n_lever=6, n_height=4)
    assert res.n_feasible > 0
    rng = np.random.default_rng(0)
    for i in rng.choice(res.n_feasible, size=5, replace=False):
        out = problem.evaluate(res.points[i])
        assert out.feasible
        np.testing.assert_allclose(
            [out.objectives[k] for k in ("moving_mass_kg", "cost_index", "accel_margin")],
            res.F[i],
            rtol=1e-10,
        )


def test_the_paper_designs_miss_what_the_paper_says(problem):
    sr, kempe = (problem.evaluate(problem.space.paper_point(m)) for m in problem.space.mechanisms)
    assert (
        not sr.feasible
        and sr.constraints["seat acceleration at max torque, lowest over stroke (Eq. 9)"] > 0
    )
    assert (
        not kempe.feasible and kempe.constraints["spindle speed against its permissible speed"] > 0
    )


# ----------------------------------------------------------------------------- headless jobs
@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("study")
    # with the vendors' 10:1 inertia ratio no Scott-Russell design exists in the bundled
    # catalogues (its low lever angles reflect the seat mass heavily, and a motor with the rotor
    # inertia to match loads the joints past the largest bearing's rating): the study allows the
    # 40:1 the paper's built Design 1 runs at, so that both mechanisms have fronts
    (d / "r.yaml").write_text("inertia_ratio_max: 40\n")
    res = run(
        "optimize",
        "--requirements",
        "r.yaml",
        "--trials",
        "60",
        "--seed",
        "2",
        "--workers",
        "2",
        "--study",
        "s",
        "--json",
        cwd=d,
    )
    assert res.returncode == 0, res.stderr
    return d, json.loads(res.stdout)


def test_search_finds_feasible_designs_of_both_mechanisms(study_dir):
    d, out = study_dir
    assert out["summary"]["trials_complete"] == 60
    assert out["summary"]["feasible"] > 0 and out["summary"]["hypervolume"] > 0
    mechs = {r["mechanism"] for r in out["front"]}
    for m in ("scott_russell", "kempe"):
        if m not in mechs:  # not on the joint front: it must still have feasible designs of its own
            res = run(
                "optimize",
                "--requirements",
                "r.yaml",
                "--trials",
                "40",
                "--seed",
                "3",
                "--mechanism",
                m,
                "--study",
                m,
                "--json",
                cwd=d,
            )
            assert res.returncode == 0, res.stderr
            assert json.loads(res.stdout)["summary"]["feasible"] > 0


def test_pareto_json_and_export_round_trip(study_dir):
    d, _ = study_dir
    res = run("pareto", "--study", "s", "--json", cwd=d)
    assert res.returncode == 0, res.stderr
    front = json.loads(res.stdout)
    assert front and set(front[0]) >= {"trial", "mechanism", "objectives", "feasible", "design"}
    k = front[0]["trial"]
    res = run("export", "--study", "s", "--trial", str(k), "-o", "best.yaml", cwd=d)
    assert res.returncode == 0, res.stderr
    data = yaml.safe_load((d / "best.yaml").read_text())
    prov = data["provenance"]
    assert (
        prov["study"] == "s" and prov["trial"] == k and prov["seed"] == 2 and prov["catalog_sha256"]
    )
    res = run("evaluate", "best.yaml", "--json", cwd=d)
    assert res.returncode == 0, res.stderr
    ev = json.loads(res.stdout)
    assert ev["passed"]
    for c in ev["checks"]:
        assert c["value"] == pytest.approx(prov["evaluation"][c["name"]]["value"], rel=1e-12)
    mass = max(ev["envelope"]["reflected_mass_kg"])
    assert mass == pytest.approx(front[0]["objectives"]["moving_mass_kg"], rel=1e-12)
    # the search's objectives, recomputed from the file by the functions the search uses
    for k, v in front[0]["objectives"].items():
        assert ev["objectives"][k] == pytest.approx(v, rel=1e-12), k
    data["spring"]["count"] = "four"
    (d / "edited.yaml").write_text(yaml.safe_dump(data))
    res = run("evaluate", "edited.yaml", cwd=d)
    assert (
        res.returncode == 2
        and "spring.count" in res.stderr
        and len(res.stderr.strip().splitlines()) == 1
    )


def test_a_design_found_under_other_requirements_passes_evaluate_strict(tmp_path):
    """An export records its study's requirements; evaluate checks against them unless told."""
    (tmp_path / "r.yaml").write_text("seat_force_N: 400\nseat_accel_m_s2: 4.0\n")
    (tmp_path / "t1.yaml").write_text("{}\n")  # every field at its default: Table 1
    args = ("optimize", "--trials", "30", "--mechanism", "kempe", "--requirements", "r.yaml")
    res = run(*args, "--study", "soft", "--json", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    failing_table1 = None
    for row in json.loads(res.stdout)["front"]:  # a front design that Table 1 fails
        out = tmp_path / f"t{row['trial']}.yaml"
        run("export", "--study", "soft", "--trial", str(row["trial"]), "-o", out.name, cwd=tmp_path)
        res = run("evaluate", out.name, "--strict", "--requirements", "t1.yaml", cwd=tmp_path)
        if res.returncode == 1:
            failing_table1 = out
            break
    assert failing_table1 is not None
    res = run("evaluate", failing_table1.name, "--strict", cwd=tmp_path)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "recorded in the design file" in res.stdout
    ev = json.loads(run("evaluate", failing_table1.name, "--json", cwd=tmp_path).stdout)
    assert ev["requirements"]["seat_force_N"] == 400 and ev["passed"]


def test_requirements_no_design_meets_give_a_report_and_exit_1(tmp_path):
    (tmp_path / "r.yaml").write_text("seat_accel_m_s2: 49.05\n")  # 5 g
    res = run(
        "optimize",
        "--trials",
        "25",
        "--requirements",
        "r.yaml",
        "--study",
        "g5",
        "--json",
        cwd=tmp_path,
    )
    assert res.returncode == 1, res.stderr
    out = json.loads(res.stdout)
    assert out["feasible"] is False and out["least_violation"]
    assert (
        "seat acceleration at max torque, lowest over stroke (Eq. 9)" in out["binding_constraints"]
    )
    res = run(
        "optimize", "--trials", "25", "--requirements", "r.yaml", "--study", "g5", cwd=tmp_path
    )
    assert res.returncode == 1 and "no feasible design" in res.stdout


@pytest.mark.parametrize(
    "args,expect",
    [
        (["optimize", "--trials", "5", "--mechanism", "scissor"], "--mechanism"),
        (["optimize", "--trials", "0"], "--trials"),
        (["optimize", "--trials", "-3"], "--trials"),
        (
            ["optimize", "--trials", "5", "--storage", "postgresql://nobody@127.0.0.1:9/none"],
            "--storage",
        ),
        (["optimize", "--trials", "5", "--storage", "redis://x"], "--storage"),
        (["pareto", "--study", "no-such-study"], "no such database"),
        (
            ["export", "--study", "no-such-study", "--trial", "0", "-o", "x.yaml"],
            "no such database",
        ),
    ],
)
def test_bad_search_input_one_line_exit_2(tmp_path, args, expect):
    res = run(*args, cwd=tmp_path, timeout=120)
    assert res.returncode == 2, (res.returncode, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and expect in lines[0], res.stderr
    assert not (tmp_path / "x.yaml").exists()


def test_a_ride_duty_cycle_sizes_the_drive_over_time(tmp_path):
    """Requirements from the ride carry their duty cycle: evaluate adds RMS torque and L10 life."""
    res = run("requirements", "--from-ride", "--duration-s", "5", "-o", "r.yaml", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    design = str(ROOT / "designs" / "design1_scott_russell.yaml")
    res = run("evaluate", design, "--requirements", "r.yaml", "--json", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    checks = {c["name"]: c for c in json.loads(res.stdout)["checks"]}
    rms = checks["duty cycle: RMS motor torque against the rated torque (thermal)"]
    life = checks["spindle L10 life over the duty cycle"]
    assert 0 < rms["value"] < 7.1 and life["value"] > 0
    # the RMS torque against a hand computation from the same duty cycle (not via check_specs)
    from designspace.design.evaluate import resolve
    from designspace.design.schema import load_design, load_requirements
    from designspace.ride.scenarios import duty_cycle

    d = duty_cycle(load_requirements(tmp_path / "r.yaml").duty_cycle)
    p = resolve(load_design(ROOT / "designs" / "design1_scott_russell.yaml"))
    y = np.clip(0.12 + d.seat_position_m, 0.08, 0.16)
    x = np.sqrt(p.lever_length_m**2 - y**2)
    r = y / x
    # nut acceleration d(r v)/dt = r a + (dr/dy) v^2 with r = y / x, x = sqrt(L^2 - y^2)
    s_ddot = r * d.seat_accel_m_s2 + (1 / x + y**2 / x**3) * d.seat_speed_m_s**2
    j = p.motor_inertia_kg_m2 + p.coupling_inertia_kg_m2 + p.screw_inertia_kg_m2
    i = 2 * np.pi / p.lead_m
    torque = (d.seat_force_N / r + (p.carrier_mass_kg + j * i**2) * s_ddot) / (i * p.efficiency)
    assert rms["value"] == pytest.approx(
        np.sqrt(np.average(torque**2, weights=d.weight_s)), rel=1e-6
    )


@pytest.mark.slow
def test_search_report_is_current():
    from designspace.reporting.search_doc import search_report_markdown

    assert (ROOT / "docs" / "search.md").read_text() == search_report_markdown(), (
        "regenerate with: designspace search-report --write-doc docs/search.md"
    )


def _front_points(rows):
    return [(r["point"], r["objectives"]) for r in rows]


def test_no_front_design_is_dominated_by_a_one_part_swap(study_dir):
    """Checked apart from the polish: every one-catalogue-part swap of every design on the joint
    front and on each mechanism's front, evaluated by the study's problem."""
    from designspace.search import jobs
    from designspace.search.problem import to_minimization
    from designspace.search.space import Point

    d, out = study_dir
    study = jobs.load_study(jobs.open_storage(f"sqlite:///{d}/.designspace/studies.db"), "s")
    problem = jobs.problem_for(study)
    sp = problem.space
    options = {
        "motor": sp.motors,
        "ball_screw": sp.screws,
        "coupling": sp.couplings,
        "spring_wire": sp.wires,
        "spring_count": sp.spring_counts,
    }
    rows = _front_points(out["front"])
    for mech_rows in out["fronts"].values():
        rows += _front_points(mech_rows)
    assert rows
    for point, objectives in rows:
        f = to_minimization(objectives)
        for field, choices in options.items():
            for c in choices:
                if c == point[field]:
                    continue
                swap = problem.evaluate(Point(**{**point, field: c}))
                if not swap.feasible:
                    continue
                g = to_minimization(swap.objectives)
                assert not (np.all(g <= f) and np.any(g < f)), (point, field, c)


def test_the_polish_evaluates_each_exact_neighbour_not_a_trial_within_round_off_of_it():
    """Two motors alike but for their price (the estimated Siemens 1FT2104 row and the Rexroth
    MSM041B it was estimated from): a recorded Siemens trial whose lever is 1e-11 longer (the same
    design to 9 digits, as NLP solves from two starts land) is a hair heavier than the Rexroth
    design and does not dominate it; the Siemens motor at the Rexroth design's exact geometry
    does. The polish must evaluate that exact neighbour (it once took the recorded trial for it,
    which a two-worker study in CI met)."""
    from designspace.search.optuna_search import TrialObjective
    from designspace.search.polish import design_key, front_of, polish
    from designspace.search.problem import to_minimization

    problem = Problem(DesignSpace(load_catalogs(), Requirements(inertia_ratio_max=40), ("kempe",)))
    tpl = problem.space.templates["kempe"].geometry
    cheap, dear = "siemens_1ft2104_5af10", "rexroth_msm041b_0300"
    pt = TrialObjective(problem, "nlp").with_subproblems(
        "kempe", dear, "hiwin_r16_16k2_fsc", tpl.lever_length_m, tpl.seat_height_low_m
    )
    design = problem.evaluate(pt)
    near = problem.evaluate(pt.with_(motor=cheap, lever_length_m=pt.lever_length_m * (1 + 1e-11)))
    exact = problem.evaluate(pt.with_(motor=cheap))
    assert design.feasible and near.feasible and exact.feasible
    assert design_key(near.point.as_dict()) == design_key(exact.point.as_dict())
    f, g, h = (to_minimization(o.objectives) for o in (design, near, exact))
    assert not np.all(g <= f) and np.all(h <= f) and np.any(h < f)  # the premise

    added = polish(problem, [design, near])
    front = front_of([design, near, *added])
    assert pt not in [o.point for o in front]
    assert pt.with_(motor=cheap) in [o.point for o in front]


def test_pareto_shows_each_mechanisms_own_front(study_dir):
    d, out = study_dir
    for mech in ("scott_russell", "kempe"):
        res = run("pareto", "--study", "s", "--mechanism", mech, "--json", cwd=d)
        assert res.returncode == 0, res.stderr
        rows = json.loads(res.stdout)
        assert rows and all(r["mechanism"] == mech and r["feasible"] for r in rows)
        assert [r["trial"] for r in rows] == [r["trial"] for r in out["fronts"][mech]]
        # each design once, with every trial that found it
        keys = [json.dumps(r["point"], sort_keys=True) for r in rows]
        assert len(set(keys)) == len(keys) and all(r["trial"] in r["trials"] for r in rows)
    res = run("pareto", "--study", "s", "--mechanism", "scissor", cwd=d)
    assert res.returncode == 2 and "searched" in res.stderr


@pytest.mark.parametrize("method", ["tpe", "nsga2"])
def test_population_methods_get_the_subproblems(method):
    """TPE and NSGA-II (as the benchmark runs them): a trial samples the mechanism, motor, screw,
    lever length and seat height only; its coupling follows from the motor and its springs are
    the cheapest feasible set, so a short Kempe study finds feasible designs."""
    import optuna

    from designspace.search.optuna_search import TrialObjective, directions, make_sampler

    problem = Problem(DesignSpace(load_catalogs(), Requirements(), ("kempe",)))
    obj = TrialObjective(problem, method)
    sampler = make_sampler(method, 0)
    assert isinstance(
        sampler,
        optuna.samplers.TPESampler if method == "tpe" else optuna.samplers.NSGAIISampler,
    )
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(directions=directions(), sampler=sampler)
    study.optimize(obj, n_trials=60)
    spring = obj.cheapest_spring()
    for t in study.trials:
        assert set(t.params) == {
            "mechanism",
            "motor",
            "ball_screw",
            "kempe.lever_length_m",
            "seat_height_low_m",
        }
        pt = t.user_attrs["point"]
        assert pt["coupling"] == obj.coupling_for(pt["motor"])
        assert (pt["spring_wire"], pt["spring_count"]) == (spring.wire, spring.count)
    assert sum(t.user_attrs["feasible"] for t in study.trials) > 0
    assert obj.n_model_evaluations == 60  # one model evaluation a trial
    # each trial's constraint is what the samplers read (Trial.set_constraint): the worst check
    for t in study.trials:
        assert t.constraints == {"worst_check": t.user_attrs["constraints"][0]}
        assert (t.constraints["worst_check"] <= 0) == t.user_attrs["feasible"]


def test_every_method_has_its_label():
    from designspace.search.optuna_search import DEFAULT_METHOD, METHOD_LABELS, METHODS

    assert list(METHOD_LABELS) == list(METHODS) and DEFAULT_METHOD in METHODS
    assert all(label.startswith(f"{m}: ") for m, label in METHOD_LABELS.items())
