"""Invalid requests raise tlqr.InvalidRequest with the CLI's message (the expected text comes
from `tlqr_client solve` on the same request, and for some from docs/request.md); numpy
arrays of the wrong shape or dtype are refused with a message, never a crash."""
import json
import subprocess

import numpy as np
import pytest

import tlqr
from conftest import SOURCE

BASE = {"model": "car", "start": [0.0, 0.0, 0.0], "goal": [1.0, 0.5, 0.0], "horizon": 10}


def req(**change):
    r = json.loads(json.dumps(BASE))
    for k, v in change.items():
        if v is None:
            r.pop(k)
        else:
            r[k] = v
    return r


SAMPLES = {
    "start_size": req(start=[0.0, 0.0]),
    "horizon_zero": req(horizon=0),
    "horizon_type": req(horizon="ten"),
    "unknown_model": req(model="boat"),
    "unknown_field": {**BASE, "horizn": 10},
    "missing_goal": req(goal=None),
    "solver_name": req(solver="fast"),
    "bounds_order": req(bounds={"u_min": [1.0, 1.0], "u_max": [-1.0, -1.0]}),
    "start_in_obstacle": req(obstacles=[{"center": [0.0, 0.0], "radius": 0.5}]),
    "model_param": req(model_params={"wheelbas": 0.5}),
    "dt_negative": req(dt=-0.1),
    "start_limit": req(start=[1e300, 0.0, 0.0]),
    # Plain values reach the C++ reader without JSON text (docs/python.md "Speed"): each
    # kind of value once, and values that take the JSON path (an int past 64 bits).
    "horizon_bool": req(horizon=True),
    "horizon_huge": req(horizon=2**70),
    "starts_negative": req(starts=-3),
    "dt_text": req(dt="0.5"),
    "goal_tuple": req(goal=(1.0, 0.5)),
    "bounds_unknown": req(bounds={"u_mn": [1.0, 1.0]}),
    "model_unicode": req(model="b\u043eat"),
    "obstacles_not_list": req(obstacles={"center": [0.0, 0.0]}),
}


def cli_message(client_exe, tmp_path, request):
    path = tmp_path / "request.json"
    path.write_text(json.dumps(request))
    out = tmp_path / "plan.json"
    r = subprocess.run([client_exe, "solve", str(path), "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 2, f"tlqr_client solve: exit {r.returncode} (expected 2): {r.stderr}"
    plan = json.loads(out.read_text())
    assert plan["status"] == "invalid_request"
    assert r.stderr.strip() == f"tlqr_client: invalid_request: {plan['message']}"
    return plan["message"]


@pytest.mark.parametrize("name", SAMPLES)
def test_message_is_the_cli_s(client_exe, tmp_path, name):
    expected = cli_message(client_exe, tmp_path, SAMPLES[name])
    with pytest.raises(tlqr.InvalidRequest) as e:
        tlqr.solve(SAMPLES[name])
    assert str(e.value) == expected
    assert isinstance(e.value, ValueError)
    with pytest.raises(tlqr.InvalidRequest) as v:
        tlqr.validate(SAMPLES[name])
    assert str(v.value) == expected


def test_messages_of_the_docs():
    """docs/request.md's own examples of messages."""
    docs = (SOURCE / "docs" / "request.md").read_text()
    for request, text in [
        (req(start=[0.0, 0.0]), "start: has 2 numbers, expected 3; give exactly 3 numbers"),
        (req(start=[0.0, float("nan"), 0.0]), "start[1]: must be a finite number, got nan; give a finite number"),
        (req(start=np.array([0.0, np.nan, 0.0])), "start[1]: must be a finite number, got nan; give a finite number"),
        (req(start=[1e300, 0.0, 0.0]),
         "start[0]: is 1e+300, beyond the limit 1e+06; give a number from -1e+06 to 1e+06"),
    ]:
        assert f"`{text}`" in docs, text
        with pytest.raises(tlqr.InvalidRequest) as e:
            tlqr.solve(request)
        assert str(e.value) == text


@pytest.mark.parametrize("value, words", [
    (np.zeros((3, 1)), "start: is a numpy array of shape (3, 1); give a 1-D array"),
    (np.zeros((1, 3)), "start: is a numpy array of shape (1, 3); give a 1-D array"),
    (np.array(["a", "b", "c"]), "start: is a numpy array of dtype <U1; give real numbers"),
    (np.array([1 + 2j, 0, 0]), "start: is a numpy array of dtype complex128; give real numbers"),
    (np.array([None, 1, 2], dtype=object), "start: is a numpy array of dtype object; give real numbers"),
    (np.zeros(2), "start: has 2 numbers, expected 3; give exactly 3 numbers"),
    (np.array([0.0, np.inf, 0.0]), "start[1]: must be a finite number, got inf; give a finite number"),
    (object(), "start: is a object; give numbers"),
])
def test_bad_arrays(value, words):
    with pytest.raises(tlqr.InvalidRequest) as e:
        tlqr.solve(req(start=value))
    assert str(e.value).startswith(words), str(e.value)


def test_bad_arrays_elsewhere():
    with pytest.raises(tlqr.InvalidRequest, match=r"warm_start.states: is a numpy array of shape \(33,\); give a 2-D"):
        tlqr.solve(req(warm_start={"states": np.zeros(33), "controls": np.zeros((10, 2))}))
    with pytest.raises(tlqr.InvalidRequest, match=r"weights.Q: is a numpy array of shape \(3, 2\)"):
        tlqr.solve(req(weights={"Q": np.zeros((3, 2))}))
    with pytest.raises(tlqr.InvalidRequest, match=r"bounds.x_min\[0\]: must be a finite number, got -inf; .*1e6"):
        tlqr.solve(req(bounds={"x_min": np.array([-np.inf, -1, -1])}))
    # A well-shaped warm start of the wrong size reaches the C++ check and its message.
    with pytest.raises(tlqr.InvalidRequest, match=r"^warm_start"):
        tlqr.solve(req(warm_start={"states": np.zeros((5, 3)), "controls": np.zeros((10, 2))}))
    with pytest.raises(tlqr.InvalidRequest, match="request: is a list"):
        tlqr.solve([1, 2])
    with pytest.raises(tlqr.InvalidRequest, match="request: is not JSON"):
        tlqr.solve("{", horizon=3)


def test_other_misuse_is_an_error_not_a_crash():
    plan = tlqr.solve(BASE)
    with pytest.raises(ValueError, match="eps"):
        tlqr.simulate(plan, -1.0, 1)
    with pytest.raises(ValueError, match="seed"):
        tlqr.simulate(plan, 0.1, -3)
    with pytest.raises(TypeError, match="plan"):
        tlqr.simulate({"states": []}, 0.1, 1)
    bare = tlqr.Plan.from_json(plan.to_json())
    with pytest.raises(ValueError, match="carries no request"):
        tlqr.simulate(bare, 0.1, 1)
    assert tlqr.simulate(bare, 0.1, 1, request=BASE).states.shape == (11, 3)
    with pytest.raises(ValueError):
        tlqr.Plan.from_json('{"status": "ok"')
    failed = tlqr.solve(req(horizon=10, max_iterations=1, solver="ipopt"))
    if not failed.ok:
        with pytest.raises(ValueError, match="simulate an ok plan"):
            tlqr.simulate(failed, 0.1, 1)


def test_report_with_a_wrong_state(dds_domain):
    """Client.report refuses a state of the wrong shape or dtype before sending anything."""
    plan = tlqr.solve(BASE)
    with tlqr.Client(domain=dds_domain) as c:
        for state, words in [(np.zeros(2), r"state: has shape \(2,\), expected \(3,\)"),
                             (np.zeros((3, 1)), r"state: has shape \(3, 1\)"),
                             (np.array(["a", "b", "c"]), "state: has dtype <U1"),
                             ("xyz", "state: ")]:
            with pytest.raises(ValueError, match=words):
                c.report(plan, 2, state)
        with pytest.raises(ValueError, match="step: is 99"):
            c.report(plan, 99, plan.states[0])
    with pytest.raises(ValueError, match="domain: is 999"):
        tlqr.Client(domain=999)
