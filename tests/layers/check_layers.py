#!/usr/bin/env python3
"""Checks that every #include of the project's libraries and programs respects the layers.

Each folder below may include its own headers and those of the layers listed for it, as
"tlqr/<layer>/<file>", and nothing else of the project: no include of a layer above or
beside it, no relative path that climbs out of the folder ("../"). The build enforces the
same rule for the libraries (each target sees only the include roots of what it links);
this check also covers the spelling of includes and the folders with no target of their own.
The layers are described in docs/development.md.

Usage: check_layers.py REPO_ROOT   (exit 0: clean; 1: the violations, one a line)
"""
import pathlib
import re
import sys

# folder -> layers it may include (besides its own). Lowest first.
ALLOWED = {
    "core/types": set(),
    "core/models": set(),
    "core/expr": {"types", "models"},
    "core/problem": {"types", "models", "expr"},
    "core/optimizer": {"problem", "types", "models"},
    "core/lqr": {"problem", "types", "models"},
    "core/sim": {"problem", "types", "models"},
    "core/replan": {"lqr", "problem", "types", "models"},
    "core/planner": {"expr", "optimizer", "lqr", "sim", "problem", "types", "models"},
    "core/eval": {"planner", "replan", "sim", "lqr", "problem", "types", "models"},
    "io": {"types"},
    "runtime": set(),
    "transport/protocol": {"types"},
    "transport/dds": {"protocol", "types"},
    "transport/ros2": {"dds", "protocol", "types"},
    "server": {"dds", "ros2", "protocol", "planner", "replan", "runtime", "types"},
    "client": {"dds", "protocol", "planner", "replan", "sim", "lqr", "problem", "models",
               "types", "runtime", "io", "eval"},
    # What tests and benches share (ordinary libraries, not installed).
    "testkit/scenarios": {"types"},
    "testkit/process": set(),
    "testkit/harness": {"process", "scenarios", "client", "dds", "protocol", "planner", "optimizer", "replan",
                        "sim", "lqr", "problem", "models", "types", "runtime", "io", "eval"},
    "testkit": {"harness", "process", "scenarios", "client", "dds", "protocol", "planner", "optimizer",
                "replan", "sim", "lqr", "problem", "models", "types", "runtime", "io", "eval"},
    "bench": {"harness", "process", "scenarios", "client", "dds", "protocol", "planner", "optimizer",
              "replan", "sim", "lqr", "problem", "models", "types", "runtime", "io", "eval"},
    # The Python package's bindings (docs/python.md): the client and what it stands on.
    "python/src": {"client", "dds", "protocol", "planner", "replan", "sim", "lqr", "problem",
                   "models", "types", "io", "eval"},
}
# Trees that may not use each other's files (an #include, or a path in CMake or a script):
# the benches and the test kit use libraries, never a test source; the tests never a bench's.
SEPARATE = {"bench": "tests", "testkit": "tests", "tests": "bench"}
SOURCE_DIR = re.compile(r"\$\{(?:PROJECT_SOURCE_DIR|CMAKE_SOURCE_DIR|tlqr_SOURCE_DIR)\}/([A-Za-z_]+)")
# The layer name under tlqr/ of each folder.
LAYER = {folder: folder.split("/")[-1] for folder in ALLOWED}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def violations(root: pathlib.Path):
    known = set(LAYER.values())
    for folder, allowed in ALLOWED.items():
        own = LAYER[folder]
        for path in sorted((root / folder).glob("*")):
            if path.suffix not in (".hpp", ".cpp", ".inc", ".h", ".c"):
                continue
            for n, line in enumerate(path.read_text().splitlines(), 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                inc = m.group(1)
                where = f"{path.relative_to(root)}:{n}: #include \"{inc}\""
                if ".." in pathlib.PurePosixPath(inc).parts:
                    yield f"{where}: a relative path out of {folder}/ (include tlqr/<layer>/...)"
                    continue
                parts = inc.split("/")
                if parts[0] == "tlqr" and len(parts) == 3:
                    layer = parts[1]
                    if layer == own or layer in allowed:
                        continue
                    if layer in known:
                        yield f"{where}: {folder}/ may not include the '{layer}' layer " \
                              f"(allowed: {', '.join(sorted(allowed)) or 'none'})"
                    else:
                        yield f"{where}: no layer '{layer}'"
                elif len(parts) == 1:
                    if not (path.parent / inc).exists() and not (folder == "transport/dds" and inc == "tlqr.h") \
                            and not (folder == "transport/ros2" and inc == "ros2.h"):
                        yield f"{where}: no such header in {folder}/"
                else:
                    yield f"{where}: project headers are included as tlqr/<layer>/<file>"


def crossings(root: pathlib.Path):
    """Files of one tree that use another's (SEPARATE)."""
    for tree, other in SEPARATE.items():
        for path in sorted((root / tree).rglob("*")):
            if not path.is_file() or path.relative_to(root).parts[:2] == ("tests", "layers"):
                continue
            kind = path.suffix if path.name != "CMakeLists.txt" else ".cmake"
            if kind not in (".hpp", ".cpp", ".inc", ".h", ".c", ".cmake", ".sh"):
                continue
            for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                used = None
                m = INCLUDE.match(line)
                if m:
                    inc = pathlib.PurePosixPath(m.group(1))
                    target = (path.parent / inc).resolve() if ".." in inc.parts else None
                    if inc.parts[0] == other or (target and (root / other) in target.parents):
                        used = m.group(1)
                elif kind in (".cmake", ".sh"):
                    for d in SOURCE_DIR.findall(line):
                        if d == other:
                            used = line.strip()
                if used:
                    yield f"{path.relative_to(root)}:{n}: {tree}/ may not use files of {other}/ " \
                          f"({used}); move what both need into a library (testkit/)"


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    missing = [f for f in ALLOWED if not (root / f).is_dir()]
    if missing:
        print("check_layers: missing folders: " + ", ".join(missing))
        return 1
    found = list(violations(root)) + list(crossings(root))
    for v in found:
        print(v)
    print(f"check_layers: {len(found)} violation(s) in {len(ALLOWED)} folders")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
