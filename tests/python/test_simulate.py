"""tlqr.simulate and tlqr.evaluate: against the plan itself and against `tlqr_client
evaluate` on the same request (fig3.csv)."""
import csv
import json
import subprocess

import numpy as np
import pytest

import tlqr
from conftest import SOURCE

PAPER = json.loads((SOURCE / "examples" / "paper.json").read_text())


def test_simulate_without_noise_follows_the_plan():
    plan = tlqr.solve(PAPER)
    run = tlqr.simulate(plan, eps=0.0, seed=1)
    assert run.states.shape == plan.states.shape and run.controls.shape == plan.controls.shape
    assert np.allclose(run.states, plan.states, atol=1e-6)
    assert np.allclose(run.controls, plan.controls, atol=1e-9)
    assert run.sigma == 0 and abs(run.cost - plan.cost) <= 1e-6 * max(1, abs(plan.cost))


def test_simulate_is_seeded_and_feedback_helps():
    plan = tlqr.solve(PAPER)
    a = tlqr.simulate(plan, 0.1, 7)
    b = tlqr.simulate(plan, 0.1, 7)
    c = tlqr.simulate(plan, 0.1, 8)
    assert np.array_equal(a.states, b.states) and not np.array_equal(a.states, c.states)
    assert np.array_equal(a.states[0], plan.states[0])
    # sigma = eps * max_t ||u^o_t|| (docs/problem.md)
    assert a.sigma == pytest.approx(0.1 * np.linalg.norm(plan.controls, axis=1).max(), rel=1e-12)
    closed = np.mean([tlqr.simulate(plan, 0.1, s).nmse for s in range(40)])
    opened = np.mean([tlqr.simulate(plan, 0.1, s, closed_loop=False).nmse for s in range(40)])
    assert closed < opened


def test_evaluate_equals_cli(client_exe, tmp_path):
    args = dict(eps_min=0.02, eps_max=0.06, eps_step=0.02, runs=6, seed=3, threads=2)
    sweep = tlqr.evaluate(PAPER, dataframe=False, **args)
    assert isinstance(sweep, tlqr.Sweep) and len(sweep) == 3
    out = tmp_path / "evaluation"
    path = tmp_path / "paper.json"
    path.write_text(json.dumps(PAPER))
    r = subprocess.run([client_exe, "evaluate", str(path), "--out", str(out), "--no-plots", "--quiet",
                        "--eps-min", "0.02", "--eps-max", "0.06", "--eps-step", "0.02", "--runs", "6",
                        "--seed", "3", "--threads", "2", "--tube-runs", "2"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(out / "fig3.csv")))
    assert len(rows) == 3
    for name in rows[0]:
        cli = np.array([float(row[name]) for row in rows])
        # The CSV writes %.9g, eps %.3f and replans_per_run %.4f.
        atol = {"eps": 5e-4, "replans_per_run": 5e-5}.get(name, 1e-12)
        assert np.allclose(sweep[name], cli, rtol=1e-8, atol=atol), name
    assert sweep.plan.ok and sweep.info["rollouts"] > 0


def test_evaluate_dataframe_when_pandas():
    pandas = pytest.importorskip("pandas")
    frame = tlqr.evaluate(PAPER, eps_min=0.05, eps_max=0.05, runs=3, replanning=False)
    assert isinstance(frame, pandas.DataFrame) and len(frame) == 1


def test_evaluate_refuses():
    with pytest.raises(tlqr.InvalidRequest, match="^horizon"):
        tlqr.evaluate({**PAPER, "horizon": 0}, runs=2)
    with pytest.raises(ValueError, match="runs"):
        tlqr.evaluate(PAPER, runs=0)
