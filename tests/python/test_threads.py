"""Four Python threads solving at once give the plans of serial solves (the GIL is released
and each thread has its own planner), and other Python code runs while a solve runs."""
import json
import sys
import threading

import numpy as np

import tlqr
from conftest import EXAMPLES, converging

# Stopped by convergence, not by time (conftest.CONVERGE): four threads on a loaded machine
# would otherwise cut some searches short and get other plans than the serial solves.
REQUESTS = [converging(json.loads(p.read_text())) for p in EXAMPLES if p.stem != "long_horizon"]


def same(a, b):
    assert a.status == b.status and a.message == b.message
    assert np.array_equal(a.states, b.states)
    assert np.array_equal(a.controls, b.controls)
    assert np.array_equal(a.gains, b.gains)
    assert a.cost == b.cost and a.solver == b.solver and a.iterations == b.iterations


def test_four_threads_equal_serial():
    serial = [tlqr.solve(r) for r in REQUESTS]
    results = {}
    errors = []
    barrier = threading.Barrier(4)

    def work(k):
        try:
            barrier.wait()
            order = REQUESTS[k:] + REQUESTS[:k]  # each thread another order
            for rep in range(2):
                for i, r in enumerate(order):
                    results[(k, rep, (i + k) % len(REQUESTS))] = tlqr.solve(r)
        except Exception as e:  # reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert len(results) == 4 * 2 * len(REQUESTS)
    for (k, rep, i), plan in results.items():
        same(plan, serial[i])


def test_python_runs_while_solving():
    """While a thread is inside the C++ solve, the main thread keeps running Python: the
    counter advances between the solver thread's last bytecode before the call and its
    first after it. With a switch interval of 1 s, a call that held the GIL (and lasted
    under 1 s) would leave the counter where it was: the main thread could not run during
    it, nor take the GIL before the solver thread read the counter."""
    request = json.loads((EXAMPLES[0].parent / "long_horizon.json").read_text())
    marks = {}
    count = [0]
    done = threading.Event()

    def solve():
        marks["before"] = count[0]
        plan = tlqr.solve(request)
        marks["after"] = count[0]
        marks["ok"] = plan.ok
        done.set()

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1.0)
    try:
        t = threading.Thread(target=solve)
        t.start()
        while not done.is_set():
            count[0] += 1
        t.join()
    finally:
        sys.setswitchinterval(interval)
    assert marks["ok"]
    assert marks["after"] > marks["before"], marks
