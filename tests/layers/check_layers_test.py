#!/usr/bin/env python3
"""check_layers.py must report what it is meant to catch: a copy of the project's folders with
one planted violation of each kind is checked, and each must be reported (and the clean
copy must pass)."""
import pathlib
import shutil
import subprocess
import sys
import tempfile

checker, repo = sys.argv[1], pathlib.Path(sys.argv[2])
folders = ["core", "io", "runtime", "transport", "server", "client", "python", "testkit", "bench", "tests"]


def run(root):
    p = subprocess.run([sys.executable, checker, str(root)], capture_output=True, text=True)
    return p.returncode, p.stdout


with tempfile.TemporaryDirectory() as tmp:
    root = pathlib.Path(tmp)
    for f in folders:
        shutil.copytree(repo / f, root / f)
    rc, out = run(root)
    assert rc == 0, "the clean copy fails:\n" + out
    plants = {
        "core/planner/planted.cpp": ('#include "tlqr/dds/participant.hpp"\n', "may not include the 'dds' layer"),
        "transport/dds/planted.cpp": ('#include "tlqr/planner/planner.hpp"\n', "may not include the 'planner' layer"),
        "core/types/planted.hpp": ('#include "../models/model.hpp"\n', "a relative path"),
        "io/planted.cpp": ('#include "optimizer/problem.hpp"\n', "included as tlqr/<layer>/<file>"),
        "core/lqr/planted.cpp": ('#include "tlqr/nosuchlayer/x.hpp"\n', "no layer 'nosuchlayer'"),
        "bench/planted.cpp": ('#include "tests/support/scenarios.hpp"\n', "bench/ may not use files of tests/"),
        "bench/planted.cmake": ('target_include_directories(b PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)\n',
                                "bench/ may not use files of tests/"),
        "testkit/harness/planted.cpp": ('#include "../../tests/support/rng.hpp"\n',
                                        "testkit/ may not use files of tests/"),
        "tests/reliability/planted.cmake": ('add_executable(g ${PROJECT_SOURCE_DIR}/bench/load_gen.cpp)\n',
                                            "tests/ may not use files of bench/"),
    }
    for path, (line, expected) in plants.items():
        (root / path).write_text(line)
        rc, out = run(root)
        (root / path).unlink()
        assert rc == 1 and expected in out and path in out, f"{path} not reported as '{expected}':\n{out}"
        print(f"ok: {path}: {expected}")
print("check_layers_test: all planted violations reported")
