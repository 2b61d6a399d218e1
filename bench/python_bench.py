#!/usr/bin/env python3
"""The Python package's overhead (docs/benchmarks.md "Python"): tlqr.solve against the C++
planner's Solve in the same process, and tlqr.Client.plan against the C++ client's
RequestPlan on the same server, for the paper scenario (examples/paper.json).

Two measures of the overhead. Paired: each Python call's time minus the time of the C++
call it made (the binding times its planner or client call), median over the calls; this
does not carry the noise of the solve. Unpaired: A (the C++ call in a C++ loop) and B (the
Python call) measured interleaved, A, B, A, B, ... per repetition, and the difference of
their medians, which carries that noise. The parts of the overhead are timed alone too (the
request's dict to JSON, the JSON to a Request).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py --server build/server/tlqr_server

Without --server only the in-process rows are measured. The server runs on a free domain of
the test pool (TLQR_TEST_DDS_DOMAINS, the flock protocol of tests/support/dds_domain.hpp),
with the built-in loopback configuration, and is stopped at the end.
"""
import argparse
import fcntl
import json
import os
import pathlib
import statistics
import subprocess
import time

import tlqr
from tlqr import _tlqr

ROOT = pathlib.Path(__file__).resolve().parents[1]


def take_domain():
    text = os.environ.get("TLQR_TEST_DDS_DOMAINS") or "160-170,176-199"
    pool = [d for item in text.split(",") for d in
            range(int(item.partition("-")[0]), int(item.partition("-")[2] or item.partition("-")[0]) + 1)]
    lock_dir = os.environ.get("TLQR_TEST_DDS_LOCK_DIR") or (os.environ.get("TMPDIR") or "/tmp") + "/tlqr-dds-domains"
    os.makedirs(lock_dir, exist_ok=True)
    for i in range(len(pool)):
        d = pool[(os.getpid() + i) % len(pool)]
        fd = os.open(f"{lock_dir}/{d}.lock", os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return d, fd
        except OSError:
            os.close(fd)
    raise SystemExit("python_bench: no free DDS domain in the test pool")


def per_call(fn, n, paired=None):
    """Seconds per call of fn; with `paired`, also each call minus its C++ part."""
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
        if paired is not None:
            paired.append(out[-1] - _tlqr._last_cpp_seconds())
    return out


def row(name, values_us, note=""):
    print(f"| {name} | {statistics.median(values_us):.1f} | {min(values_us):.1f} | {note} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--request", default=str(ROOT / "examples" / "paper.json"))
    ap.add_argument("--server", help="tlqr_server program: also measure Client.plan")
    ap.add_argument("--calls", type=int, default=200, help="calls per repetition and side")
    ap.add_argument("--reps", type=int, default=5, help="interleaved repetitions")
    a = ap.parse_args()
    text = pathlib.Path(a.request).read_text()
    request = json.loads(text)
    text = json.dumps(request)
    assert tlqr.solve(request).ok

    py_solve, cpp_solve, paired = [], [], []
    for _ in range(a.reps):
        cpp_solve += _tlqr._bench_solve(text, a.calls)
        py_solve += per_call(lambda: tlqr.solve(request), a.calls, paired)
    to_json = per_call(lambda: tlqr._request_json(request, {}), a.calls * a.reps)
    parse = _tlqr._bench_parse(text, a.calls * a.reps)

    us = lambda xs: [x * 1e6 for x in xs]
    print(f"request {pathlib.Path(a.request).name}, {a.reps} x {a.calls} calls per side, "
          f"load {os.getloadavg()[0]:.1f}, {time.strftime('%Y-%m-%d')}")
    print("| what | median us | min us | |")
    print("|---|---|---|---|")
    row("C++ Planner::Solve", us(cpp_solve))
    row("tlqr.solve(dict)", us(py_solve))
    d = statistics.median(us(py_solve)) - statistics.median(us(cpp_solve))
    row("overhead of tlqr.solve, paired", us(paired), "target < 20")
    print(f"| overhead of tlqr.solve, unpaired (difference of medians) | {d:.1f} | | |")
    # A dict of plain values goes to the C++ reader as it is; these two are the path of
    # dicts that hold numpy values and of keyword arguments (docs/python.md "Speed").
    row("  JSON path only: dict -> JSON (Python)", us(to_json))
    row("  JSON path only: JSON -> Request (C++ io)", us(parse))

    if a.server:
        domain, fd = take_domain()
        env = dict(os.environ)
        env.pop("CYCLONEDDS_URI", None)
        server = subprocess.Popen([a.server, "--domain", str(domain), "--workers", "1", "--log-level", "warn"],
                                  env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            c = tlqr.Client(domain=domain, discovery_timeout_ms=60000)
            c.plan(request, timeout_ms=60000)  # discovery and the server's first solve
            py_plan, cpp_plan, paired = [], [], []
            for _ in range(a.reps):
                cpp_plan += c._c._bench_plan(text, a.calls)
                py_plan += per_call(lambda: c.plan(request), a.calls, paired)
            row("C++ Client::RequestPlan", us(cpp_plan))
            row("tlqr.Client.plan(dict)", us(py_plan))
            d = statistics.median(us(py_plan)) - statistics.median(us(cpp_plan))
            row("overhead of Client.plan, paired", us(paired), "target < 50")
            print(f"| overhead of Client.plan, unpaired (difference of medians) | {d:.1f} | | |")
            c.close()
        finally:
            server.terminate()
            server.wait(timeout=30)
            os.close(fd)


if __name__ == "__main__":
    main()
