"""tlqr from Python: T-LQR plans in-process or from a tlqr_server over DDS (docs/python.md).

    import tlqr
    plan = tlqr.solve(model="car", start=[0, 0, 0], goal=[5, 3, 0], horizon=40)
    plan.states      # numpy (K+1, nx)
    plan.gains       # numpy (K, nu, nx)

Requests are dicts in the shape of the JSON request (docs/request.md), or keyword
arguments; numpy arrays are welcome wherever the request has numbers. The planning, the
JSON and the DDS client are the C++ libraries' (the compiled module tlqr._tlqr): a plan's
to_json() is what `tlqr_client solve` writes.
"""

from __future__ import annotations

import dataclasses
import json as _json
import math
import threading
from typing import Any, Callable, Dict, Iterator, Optional

import numpy as np

from . import _tlqr

__all__ = [
    "InvalidRequest", "Timeout", "PlanError", "Plan", "Run", "Sweep", "Client",
    "solve", "validate", "simulate", "evaluate", "models",
]


class InvalidRequest(ValueError):
    """The request breaks a rule of docs/request.md; the message is the CLI's: the field,
    what is wrong, what to change."""

    def __init__(self, message: str, plan: Optional["Plan"] = None):
        super().__init__(message)
        self.plan = plan


class Timeout(TimeoutError):
    """No reply within the timeout (no server found, or none answered in time)."""

    def __init__(self, message: str, plan: Optional["Plan"] = None):
        super().__init__(message)
        self.plan = plan


class PlanError(RuntimeError):
    """evaluate(): the request planned with a status other than ok (e.g. infeasible)."""

    def __init__(self, message: str, plan: Optional["Plan"] = None):
        super().__init__(message)
        self.plan = plan


_tlqr._set_invalid_request(InvalidRequest)

#: The plan type (compiled): read-only numpy views of the plan's own memory.
Plan = _tlqr.Plan


def _plan_to_dict(self) -> Dict[str, Any]:
    """The plan JSON (docs/plan.md) as Python values."""
    return _json.loads(self.to_json(-1))


def _plan_request(self) -> Optional[Dict[str, Any]]:
    text = self.request_json()
    return None if text is None else _json.loads(text)


def _plan_repr(self) -> str:
    return (f"<tlqr.Plan {self.status} model={self.model!r} K={self.horizon} cost={self.cost:.6g} "
            f"solver={self.solver!r} revision={self.revision}>")


def _plan_from_json(text: str, request: Any = None) -> "Plan":
    """A plan from its JSON text (docs/plan.md); `request` (dict or JSON) lets simulate() run it."""
    return _tlqr.plan_from_json(text, None if request is None else _request_json(request, {}))


Plan.to_dict = _plan_to_dict
Plan.request = property(_plan_request, doc="The request this plan answers (a dict), or None.")
Plan.__repr__ = _plan_repr
Plan.from_json = staticmethod(_plan_from_json)


# ---- requests ---------------------------------------------------------------------------

class _Walk(Exception):
    """The fast path met a value json cannot write as it is (numpy array, NaN, ...)."""


def _no_default(value):
    raise _Walk()


# Fields whose arrays are one number per state or control, and those that are rows.
_VECTORS = {"start", "goal", "u_min", "u_max", "x_min", "x_max", "center"}
_WEIGHTS = {"Q", "R", "Qf", "Wx", "Wu"}
_ROWS = {"states", "controls", "multipliers"}


def _finite(x: float, path: str) -> float:
    """Validate's message for a NaN or an infinity (docs/request.md): a request is JSON, which
    has neither; an unbounded state takes a bound of +-1e6 or none."""
    if not math.isfinite(x):
        hint = "give a finite number"
        if math.isinf(x) and (".x_min" in path or ".x_max" in path):
            hint += " (JSON has no infinity: give -1e6 or 1e6 for no bound, or leave the bound out)"
        raise InvalidRequest(f"{path}: must be a finite number, got {x}; {hint}")
    return x


def _array(a: np.ndarray, path: str):
    field = path.rsplit(".", 1)[-1].split("[", 1)[0]
    if a.dtype.kind not in "iuf":
        raise InvalidRequest(f"{path}: is a numpy array of dtype {a.dtype}; give real numbers "
                             "(float64)")
    if field in _VECTORS and a.ndim != 1:
        raise InvalidRequest(f"{path}: is a numpy array of shape {a.shape}; give a 1-D array "
                             "(one number per entry)")
    if field in _WEIGHTS:
        if a.ndim == 2 and a.shape[0] == a.shape[1]:
            a = a.reshape(-1)  # n x n, row-major: the JSON's full matrix
        elif a.ndim != 1:
            raise InvalidRequest(f"{path}: is a numpy array of shape {a.shape}; give n numbers "
                                 "(a diagonal) or an n x n matrix")
    if field in _ROWS and a.ndim != 2:
        raise InvalidRequest(f"{path}: is a numpy array of shape {a.shape}; give a 2-D array, "
                             "one row per step")
    values = a.astype(np.float64, copy=False) if a.dtype.kind == "f" else a
    if a.dtype.kind == "f" and not np.all(np.isfinite(values)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(values))[0])
        index = "".join(f"[{i}]" for i in bad)
        _finite(float(values[bad]), path + index)
    return values.tolist()


def _plain(value, path: str):
    """`value` as JSON values; names the field of anything that is not one."""
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise InvalidRequest(f"{path or 'request'}: has the key {k!r}; keys are field "
                                     "names (strings)")
            out[k] = _plain(v, f"{path}.{k}" if path else k)
        return out
    if isinstance(value, np.ndarray):
        return _array(value, path)
    if isinstance(value, np.generic):
        return _plain(value.item(), path)
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{path}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, float):
        return _finite(value, path)
    if value is None or isinstance(value, (bool, int, str)):
        return value
    raise InvalidRequest(f"{path or 'request'}: is a {type(value).__name__}; give numbers, "
                         "strings, lists, dicts or numpy arrays")


def _request_json(request, fields: Dict[str, Any]) -> str:
    """The JSON text of a request given as a dict, a JSON string, or keyword fields."""
    if request is None:
        request = {}
    elif isinstance(request, (str, bytes)):
        if not fields:
            return request.decode() if isinstance(request, bytes) else request
        try:
            request = _json.loads(request)
        except ValueError as e:
            raise InvalidRequest(f"request: is not JSON ({e})") from None
    elif not isinstance(request, dict):
        raise InvalidRequest(f"request: is a {type(request).__name__}; give a dict in the shape "
                             "of the JSON request (docs/request.md), a JSON string or keywords")
    if fields:
        request = {**request, **fields}
    try:
        return _json.dumps(request, allow_nan=False, default=_no_default)
    except (_Walk, ValueError, TypeError):
        return _json.dumps(_plain(request, ""))


def _checked(plan: "Plan") -> "Plan":
    if plan.status == "invalid_request":
        raise InvalidRequest(plan.message, plan)
    return plan


def solve(request=None, /, **fields) -> "Plan":
    """Plans in-process (docs/request.md in, docs/plan.md out), like `tlqr_client solve`.

    Returns the plan whatever its status (ok, infeasible, max_iterations, timeout, ...),
    except an invalid request, which raises InvalidRequest with the CLI's message. Runs
    without the GIL: Python threads solve in parallel (one planner per thread)."""
    if type(request) is dict and not fields:
        # Plain values go to the C++ reader as they are, without JSON text in between;
        # anything else (numpy, NaN, ...) takes the path below, which names the field.
        plan = _tlqr.solve_plain(request)
        if plan is not None:
            return _checked(plan)
    return _checked(_tlqr.solve_json(_request_json(request, fields)))


def validate(request=None, /, **fields) -> None:
    """Checks a request without solving; raises InvalidRequest like solve()."""
    status, message = _tlqr.validate_json(_request_json(request, fields))
    if status != "ok":
        raise InvalidRequest(message)


def models() -> Dict[str, Dict[str, Any]]:
    """Every registered model (docs/models.md): nx, nu, dt, state and control names, default
    control bounds, angle states and each parameter's default and range."""
    return {m["name"]: m for m in _tlqr.models()}


# ---- simulation and evaluation ----------------------------------------------------------

@dataclasses.dataclass
class Run:
    """One execution of a plan's policy on the noisy model (docs/problem.md)."""
    states: np.ndarray    #: (K+1, nx), x_0 = the start
    controls: np.ndarray  #: (K, nu), the controls applied (saturated)
    cost: float           #: J of the executed run
    nmse: float           #: per cent, against the plan's states
    first_order_cost_error: float
    sigma: float          #: the noise's standard deviation, eps * max_t ||u^o_t||
    eps: float
    seed: int
    closed_loop: bool


def simulate(plan: "Plan", eps: float, seed: int, closed_loop: bool = True,
             request=None) -> Run:
    """Executes the plan's gain schedule u_t = sat(u^o_t - L_t (x_t - x^o_t)) (or, with
    closed_loop=False, the nominal controls alone) on x_{t+1} = f(x_t, u_t) + sigma w_t,
    sigma = eps * max_t ||u^o_t||, w_t drawn from `seed` (the draws of `tlqr_client run
    --seed`). `request` is needed only for a plan read from JSON."""
    if not isinstance(plan, Plan):
        raise TypeError(f"plan: is a {type(plan).__name__}; give a tlqr.Plan")
    if request is not None:
        plan = plan._with_request(_request_json(request, {}))
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: is {seed!r}; give an integer >= 0")
    return Run(**plan._simulate(float(eps), int(seed), bool(closed_loop)))


class Sweep:
    """The evaluation's sweep when pandas is not installed: numpy columns by name (those of
    fig3.csv of `tlqr_client evaluate`, plus the Theorem 1 statistics)."""

    def __init__(self, columns: Dict[str, np.ndarray], plan: "Plan", info: Dict[str, Any]):
        self.columns = columns
        self.plan = plan
        self.info = info

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __len__(self) -> int:
        return len(self.columns["eps"])

    def keys(self):
        return self.columns.keys()

    def __repr__(self) -> str:
        return f"<tlqr.Sweep {len(self)} noise levels, columns {list(self.columns)}>"


def evaluate(request=None, /, *, eps_min: float = 0.001, eps_max: float = 0.150,
             eps_step: float = 0.001, runs: int = 100, seed: int = 1, threads: int = 0,
             replanning: bool = True, replan_solver: str = "auto", replan_cooldown: int = 2,
             starts: int = 0, tube_eps: float = 0.05, dataframe: Optional[bool] = None,
             **fields):
    """The paper's Monte Carlo sweep of `tlqr_client evaluate` (docs/problem.md): closed
    loop, open loop and replanning at each noise level, on all cores without the GIL.

    Returns a pandas DataFrame (one row per noise level; .attrs["plan"], .attrs["info"])
    when pandas is importable and `dataframe` is not False, else a Sweep of numpy columns."""
    if runs < 1:
        raise ValueError(f"runs: is {runs}; give at least 1")
    plan, columns, info = _tlqr.evaluate_json(
        _request_json(request, fields), float(eps_min), float(eps_max), float(eps_step),
        int(runs), int(threads), int(seed), bool(replanning), str(replan_solver),
        int(replan_cooldown), int(starts), float(tube_eps))
    _checked(plan)
    if not plan.ok:
        raise PlanError(f"{plan.status}: {plan.message}", plan)
    if dataframe is not False:
        try:
            import pandas
        except ImportError:
            if dataframe:
                raise
        else:
            frame = pandas.DataFrame(columns)
            frame.attrs["plan"] = plan
            frame.attrs["info"] = info
            return frame
    return Sweep(columns, plan, info)


# ---- the service ------------------------------------------------------------------------

class Client:
    """A client of the tlqr planning service (docs/protocol.md) on one DDS domain.

    dds_config: a Cyclone DDS XML file; None: the CYCLONEDDS_URI variable, else the programs'
    built-in loopback configuration. Every wait releases the GIL."""

    def __init__(self, domain: int = 0, dds_config: Optional[str] = None, client_id: str = "",
                 discovery_timeout_ms: int = 5000):
        self._c = _tlqr.Client(int(domain), dds_config or "", client_id, int(discovery_timeout_ms))

    @property
    def id(self) -> str:
        return self._c.id

    @property
    def domain(self) -> int:
        return self._c.domain

    @property
    def config_source(self) -> str:
        """Where the DDS configuration came from: "file:<path>", "env:CYCLONEDDS_URI" or
        "builtin" (the loopback-only default)."""
        return self._c.config_source

    def close(self) -> None:
        """Leaves the domain (also when the Client is garbage collected)."""
        self._c = None

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def wait_for_server(self, timeout_ms: int = 5000) -> bool:
        """True once a server is matched (and its status heard) within the timeout."""
        return self._c.wait_for_server(int(timeout_ms))

    def plan(self, request=None, /, *, timeout_ms: int = 15000, retries: int = 2,
             request_id: str = "", **fields) -> "Plan":
        """Asks a server, like `tlqr_client plan`. Raises Timeout when no server answered,
        InvalidRequest for a refused request; any other status is returned in the plan."""
        plan = self._c.plan(_request_json(request, fields), int(timeout_ms), int(retries),
                            request_id)
        if plan.status == "timeout" and not plan.server_id:
            raise Timeout(plan.message, plan)
        return _checked(plan)

    def report(self, plan: "Plan", step: int, state, error: Optional[float] = None) -> None:
        """Reports the measured state at `step` (time base of revision 0) while following
        `plan`; `error` defaults to ||state - x^o|| of that revision at that step. An error
        above plan.replan_threshold makes the server's monitor replan."""
        local = int(step) - plan.start_step
        if not 0 <= local <= plan.horizon:
            raise ValueError(f"step: is {step}, outside revision {plan.revision} (steps "
                             f"{plan.start_step} to {plan.start_step + plan.horizon})")
        if error is None:
            x = np.asarray(state)
            # A state of another shape or dtype: the C++ check below refuses it by name.
            if x.shape == (plan.nx,) and x.dtype.kind in "iuf":
                error = float(np.linalg.norm(x - plan.states[local]))
        self._c.report(plan.plan_id, plan.revision, int(step), state, plan.nx,
                       float("nan") if error is None else float(error))

    def wait_revision(self, plan: "Plan", timeout_ms: int = 0) -> Optional["Plan"]:
        """The newest revision of `plan` above its own, waiting up to timeout_ms; or None."""
        return self._c.wait_revision(plan.plan_id, plan.revision, int(timeout_ms))

    def wait_replan(self, plan: "Plan", step: int, timeout_ms: int = 3000) -> Optional["Plan"]:
        """After a report above the threshold at `step`: the revision it caused, or None when
        the monitor declined (see events()) or the timeout passed."""
        return self._c.wait_replan(plan.plan_id, plan.revision, int(step), int(timeout_ms))

    def revisions(self, plan: "Plan", timeout_ms: int = 3000) -> Iterator["Plan"]:
        """Yields the revisions of `plan` as they come; stops after timeout_ms without one."""
        while True:
            nxt = self.wait_revision(plan, timeout_ms)
            if nxt is None:
                return
            yield nxt
            plan = nxt

    def on_revision(self, plan: "Plan", callback: Callable[["Plan"], Any],
                    timeout_ms: int = 3000) -> threading.Thread:
        """Calls callback(revision) on a background thread for each revision (revisions());
        returns the thread (daemon), which ends after timeout_ms without a revision."""
        def follow():
            for r in self.revisions(plan, timeout_ms):
                callback(r)
        t = threading.Thread(target=follow, name=f"tlqr-revisions-{plan.plan_id}", daemon=True)
        t.start()
        return t

    def events(self) -> list:
        """The monitor's replan events (dicts: kind triggered/published/failed/skipped, step,
        trigger_error, reason, ...) received since the last call."""
        return self._c.take_events()
