"""tlqr.Client against a tlqr_server the test starts (on a domain of the test pool, the
built-in loopback configuration; stopped by pid at the end): plan, a tracking report over the
threshold yields a revised plan on the Python side, a refused request and no server."""
import json
import sys
import threading
import time

import numpy as np
import pytest

import tlqr
from conftest import SOURCE, converging

# Stopped by convergence (conftest.CONVERGE): the server's plan and the local one compare.
PAPER = converging(json.loads((SOURCE / "examples" / "paper.json").read_text()))
WAIT_MS = 60000  # a loaded machine discovers slowly; nothing waits this long when all is well


def test_plan_report_and_revision(server):
    with tlqr.Client(domain=server["domain"], discovery_timeout_ms=WAIT_MS) as c:
        plan = c.plan(PAPER, timeout_ms=WAIT_MS)
        assert plan.ok, plan.message
        assert plan.server_id and plan.plan_id and plan.revision == 0
        local = tlqr.solve(PAPER)
        assert plan.states.shape == local.states.shape
        assert np.allclose(plan.states, local.states, atol=1e-6)
        assert np.allclose(plan.gains, local.gains, atol=1e-6)
        assert plan.request["horizon"] == PAPER["horizon"]
        assert plan.replan_threshold > 0

        # A report within the threshold: no replan.
        c.report(plan, 0, plan.states[0])
        # Pushed off the track at step 5 by twice the threshold: the monitor replans.
        step = 5
        pushed = plan.states[step] + np.array([2 * plan.replan_threshold, 0.0, 0.0])
        c.report(plan, step, pushed)
        revised = c.wait_replan(plan, step, timeout_ms=WAIT_MS)
        assert revised is not None, c.events()
        assert revised.plan_id == plan.plan_id and revised.revision == 1
        assert revised.start_step == step
        assert np.allclose(revised.states[0], pushed, atol=1e-9)
        assert revised.trigger_error == pytest.approx(2 * plan.replan_threshold, rel=1e-9)
        # The monitor's events travel on their own topic: wait for its "published".
        kinds = []
        deadline = time.monotonic() + WAIT_MS / 1000
        while "published" not in kinds and time.monotonic() < deadline:
            kinds += [e["kind"] for e in c.events()]
            time.sleep(0.01)
        assert "triggered" in kinds and "published" in kinds, kinds

        # The iterator and the callback see the same revision.
        seen = list(c.revisions(plan, timeout_ms=100))
        assert [r.revision for r in seen] == [1]
        got = []
        t = c.on_revision(plan, got.append, timeout_ms=100)
        t.join()
        assert [r.revision for r in got] == [1]
        # The revision runs like any plan.
        run = tlqr.simulate(revised, 0.0, 1)
        assert np.allclose(run.states, revised.states, atol=1e-6)


def test_refused_request_has_the_cli_message(server):
    bad = {**PAPER, "start": [0.0, 0.0]}
    with pytest.raises(tlqr.InvalidRequest) as local:
        tlqr.solve(bad)
    with tlqr.Client(domain=server["domain"], discovery_timeout_ms=WAIT_MS) as c:
        with pytest.raises(tlqr.InvalidRequest) as remote:
            c.plan(bad, timeout_ms=WAIT_MS)
    assert str(remote.value) == str(local.value) == "start: has 2 numbers, expected 3; give exactly 3 numbers"


def test_no_server_is_a_timeout(dds_domain):
    """A domain of the pool that no server uses (this test holds it), with the repository's
    loopback configuration file."""
    config = SOURCE / "tools" / "cyclonedds-loopback.xml"
    with tlqr.Client(domain=dds_domain, dds_config=str(config), discovery_timeout_ms=300) as c:
        assert c.config_source == f"file:{config}"
        with pytest.raises(tlqr.Timeout) as e:
            c.plan(PAPER, timeout_ms=2000)
    assert str(e.value).startswith("no tlqr_server found"), str(e.value)
    assert e.value.plan.status == "timeout"
    # A plan without a trajectory: empty arrays, no crash.
    assert e.value.plan.states.size == 0 and e.value.plan.gains.size == 0
    assert e.value.plan.covariance is None and e.value.plan.to_dict()["status"] == "timeout"


def test_bad_config_is_an_error(dds_domain, tmp_path):
    with pytest.raises(RuntimeError):
        tlqr.Client(domain=dds_domain, dds_config=str(tmp_path / "missing.xml"))


def test_plan_runs_without_the_gil(dds_domain):
    """Another Python thread runs while Client.plan waits (for a server that is not there);
    the switch interval of 1 s as in test_threads.py."""
    count = [0]
    marks = {}
    done = threading.Event()

    def ask():
        with tlqr.Client(domain=dds_domain, discovery_timeout_ms=500) as c:
            marks["before"] = count[0]
            try:
                c.plan(PAPER, timeout_ms=1000)
            except tlqr.Timeout:
                pass
            marks["after"] = count[0]
        done.set()

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1.0)
    try:
        t = threading.Thread(target=ask)
        t.start()
        while not done.is_set():
            count[0] += 1
        t.join()
    finally:
        sys.setswitchinterval(interval)
    assert marks["after"] > marks["before"], marks
