"""tlqr.solve on every request of examples/ gives the plan `tlqr_client solve` writes:
arrays equal to 1e-12, every other field equal (but the solve time), and the binding's
JSON writer is the CLI's byte for byte (docs/python.md)."""
import json
import re
import subprocess

import numpy as np
import pytest

import tlqr
from conftest import EXAMPLES, converging

assert EXAMPLES, "examples/ has no request"


def converging_file(path, out_dir):
    """A copy of the request file whose search stops by convergence (conftest.CONVERGE)."""
    copy = out_dir / path.name
    copy.write_text(json.dumps(converging(json.loads(path.read_text()))))
    return copy


def cli_solve(client_exe, path, out_dir):
    out = out_dir / (path.stem + ".plan.json")
    r = subprocess.run([client_exe, "solve", str(path), "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, f"tlqr_client solve {path.name}: exit {r.returncode}: {r.stderr}"
    return out.read_text()


def close(a, b, what):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, f"{what}: shape {a.shape} != {b.shape}"
    assert np.allclose(a, b, rtol=0, atol=1e-12), f"{what}: differs by {np.max(np.abs(a - b))}"


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_solve_equals_cli(client_exe, out_dir, path):
    path = converging_file(path, out_dir)
    cli_text = cli_solve(client_exe, path, out_dir)
    cli = json.loads(cli_text)
    plan = tlqr.solve(json.loads(path.read_text()))  # the request as a dict
    assert plan.status == cli["status"] == "ok", plan.message
    K, nx, nu = cli["horizon"], cli["nx"], cli["nu"]
    assert plan.states.shape == (K + 1, nx)
    assert plan.controls.shape == (K, nu)
    assert plan.gains.shape == (K, nu, nx)
    close(plan.states, cli["states"], "states")
    close(plan.controls, cli["controls"], "controls")
    close(plan.gains, cli["gains"], "gains")
    if "covariance" in cli:
        assert plan.covariance.shape == (K + 1, nx, nx)
        # The JSON's rows are nx*nx numbers, each matrix row-major (docs/plan.md).
        close(plan.covariance, np.reshape(cli["covariance"], (K + 1, nx, nx)), "covariance")
    else:
        assert plan.covariance is None
    assert abs(plan.cost - cli["cost"]) <= 1e-12 * max(1.0, abs(cli["cost"]))
    assert plan.solver == cli["solver"] and plan.iterations == cli["iterations"]
    # Every field of the plan JSON, the wall times apart (the solve's and the search's).
    mine = plan.to_dict()
    for d in (mine, cli):
        d.pop("solve_time_ms")
        d["details"].pop("search_ms")
        assert d["details"]["stop_reason"] != "budget"
    assert mine.keys() == cli.keys()
    for k in cli:
        if isinstance(cli[k], float):
            assert abs(mine[k] - cli[k]) <= 1e-12 * max(1.0, abs(cli[k])), k
        elif k not in ("states", "controls", "gains", "covariance"):
            assert mine[k] == cli[k], k


@pytest.mark.parametrize("path", EXAMPLES[:3], ids=lambda p: p.name)
def test_json_is_the_cli_writer(client_exe, out_dir, path):
    """The CLI's file read back and written by the binding is the same bytes; so is the
    binding's own plan but for the solve and search times."""
    path = converging_file(path, out_dir)
    cli_text = cli_solve(client_exe, path, out_dir)
    assert tlqr.Plan.from_json(cli_text).to_json() + "\n" == cli_text
    mine = tlqr.solve(path.read_text()).to_json() + "\n"  # the request as JSON text
    time = re.compile(r'"(solve_time_ms|search_ms)": [^,\n]+')
    assert time.sub("T", mine) == time.sub("T", cli_text)


def test_keywords_and_numpy():
    """Keyword fields and numpy arrays make the same request as the JSON."""
    a = tlqr.solve(model="car", start=np.array([-1.5, 0.5, 0.0]), goal=(-0.5, 1.0, 0.0),
                   horizon=np.int64(20), dt=np.float64(0.7), search_ms=np.float64(60000))
    b = tlqr.solve(converging({"model": "car", "start": [-1.5, 0.5, 0.0], "goal": [-0.5, 1.0, 0.0],
                               "horizon": 20, "dt": 0.7}))
    assert a.ok and b.ok
    assert np.array_equal(a.states, b.states)
    # A full weight matrix as a 2-D array is the JSON's row-major n*n numbers.
    q = np.diag([1.0, 2.0, 3.0])
    c = tlqr.solve(model="car", start=[0, 0, 0], goal=[1, 0, 0], horizon=10, weights={"Q": q},
                   search_ms=60000)
    d = tlqr.solve(model="car", start=[0, 0, 0], goal=[1, 0, 0], horizon=10,
                   weights={"Q": q.reshape(-1).tolist()}, search_ms=60000)
    assert c.request["weights"]["Q"] == d.request["weights"]["Q"]
    assert np.array_equal(c.states, d.states)


def test_a_plain_dict_is_the_same_request_as_its_json_text():
    """A dict of plain values goes to the C++ reader without JSON text (docs/python.md
    "Speed"); its plan and its request are those of the same dict as JSON text, whatever
    kind of value it holds."""
    base = converging({"model": "car", "start": [-1.5, 0.5, 0.0], "goal": [-0.5, 1.0, 0.0],
                       "horizon": 20, "dt": 0.7})
    for request in [base, {**base, "horizon": 20.0}, {**base, "dt": None},
                    {**base, "goal": (-0.5, 1.0, 0.0)}, {**base, "starts": 3, "solver": "riccati"},
                    {**base, "obstacles": [{"center": [-1, 0.75], "radius": 0.1}]},
                    {**base, "weights": {"Q": [1, 2.5, 3]}, "terminal_equality": False}]:
        assert tlqr._tlqr.solve_plain(request) is not None, "a plain dict takes the C++ reader"
        a, b = tlqr.solve(request), tlqr.solve(json.dumps(request))
        assert a.ok and b.ok, (a.message, b.message)
        assert a.request == b.request
        assert a.cost == b.cost
        for key in ("states", "controls", "gains"):
            assert np.array_equal(getattr(a, key), getattr(b, key)), key
    # numpy values and NaN are not plain: the JSON path converts them and names the field.
    assert tlqr._tlqr.solve_plain({**base, "start": np.array([-1.5, 0.5, 0.0])}) is None
    assert tlqr._tlqr.solve_plain({**base, "dt": float("nan")}) is None


def test_arrays_are_read_only_views():
    plan = tlqr.solve(model="car", start=[0, 0, 0], goal=[1, 0.5, 0], horizon=10)
    s = plan.states
    with pytest.raises(ValueError):
        s[0, 0] = 1.0
    del plan  # the array keeps the plan alive
    assert s.shape == (11, 3) and np.isfinite(s).all()


def test_models():
    """tlqr.models() against docs/models.md's facts and a plan's dimensions."""
    models = tlqr.models()
    assert {"car", "unicycle", "double_integrator_2d"} <= models.keys()
    car = models["car"]
    assert (car["nx"], car["nu"]) == (3, 2)
    assert len(car["state_names"]) == 3 and len(car["control_names"]) == 2
    assert len(car["u_min"]) == 2 and all(lo < hi for lo, hi in zip(car["u_min"], car["u_max"]))
    assert "wheelbase" in car["params"]
    p = car["params"]["wheelbase"]
    assert p["min"] <= p["default"] <= p["max"]
    di = models["double_integrator_2d"]
    plan = tlqr.solve(json.loads((EXAMPLES[0].parent / "double_integrator.json").read_text()))
    assert (plan.nx, plan.nu) == (di["nx"], di["nu"])
