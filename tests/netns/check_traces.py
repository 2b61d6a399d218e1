#!/usr/bin/env python3
"""Checks the JSON traces of `tlqr_client run` (client/run.cpp TraceToJson) from one scenario.

    check_traces.py [--min-replans N] TRACE.json...

Every trace: status "ok", a revision-0 plan with a horizon K, K+1 executed steps numbered
0..K with finite states (the run went on to the end, through whatever the scenario did to the
server or the network), revisions followed never going back, and every replan starting at or
before the step it was received at. All traces together: at least N replans (default 1).
Prints one line per trace and exits 1 on the first failed rule.
"""
import argparse
import json
import math
import sys


def check(path):
    with open(path) as f:
        t = json.load(f)
    name = path.rsplit("/", 1)[-1]

    def need(cond, what):
        if not cond:
            raise SystemExit(f"check_traces: {name}: {what}")

    need(t.get("status") == "ok", f"status {t.get('status')!r} ({t.get('message', '')})")
    revs = t.get("revisions", [])
    need(revs and revs[0]["revision"] == 0, "no revision-0 plan")
    horizon = revs[0]["horizon"]
    steps = t.get("steps", [])
    need(len(steps) == horizon + 1, f"{len(steps)} steps for horizon {horizon} (want {horizon + 1})")
    need([s["step"] for s in steps] == list(range(horizon + 1)), "steps not numbered 0..K")
    for s in steps:
        need(all(math.isfinite(v) for v in s["executed"]), f"non-finite state at step {s['step']}")
    followed = [s["revision"] for s in steps]
    need(followed == sorted(followed), "the revision followed went back")
    for r in revs[1:]:
        need(r["start_step"] <= r["received_at_step"],
             f"revision {r['revision']} starts at {r['start_step']}, after step {r['received_at_step']}")
    replans = len(revs) - 1
    need(t["summary"]["replans"] == replans, "summary.replans disagrees with the revisions")
    print(f"check_traces: {name}: ok, K={horizon}, {replans} replan(s), "
          f"revisions followed {sorted(set(followed))}, "
          f"NMSE {t['summary']['nmse_percent']:.3f} %")
    return replans


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--min-replans", type=int, default=1)
    ap.add_argument("traces", nargs="+")
    a = ap.parse_args()
    total = sum(check(p) for p in a.traces)
    if total < a.min_replans:
        print(f"check_traces: {total} replan(s) in all, want at least {a.min_replans}", file=sys.stderr)
        return 1
    print(f"check_traces: {len(a.traces)} trace(s), {total} replan(s) in all")
    return 0


if __name__ == "__main__":
    sys.exit(main())
