"""Fixtures of the Python package's tests (docs/python.md): the programs to compare with,
a DDS domain from the test pool and a tlqr_server that is always stopped."""
import fcntl
import os
import pathlib
import subprocess
import sys

import pytest

SOURCE = pathlib.Path(os.environ.get("TLQR_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
EXAMPLES = sorted((SOURCE / "examples").glob("*.json"))

# A search_ms so long that the search stops by its convergence rule, never by time: two
# solves of one request then give the same plan whatever the load (docs/request.md "The
# search"). Tests that compare two solves of a request use it.
CONVERGE = {"search_ms": 60000}


def converging(request):
    """The request (a dict) with CONVERGE added."""
    return {**request, **CONVERGE}


def _exe(name):
    path = os.environ.get(name)
    if not path or not os.access(path, os.X_OK):
        pytest.fail(f"{name} is not set to a program (run the tests through ctest)")
    return path


@pytest.fixture(scope="session")
def client_exe():
    return _exe("TLQR_CLIENT_EXE")


@pytest.fixture(scope="session")
def server_exe():
    return _exe("TLQR_SERVER_EXE")


@pytest.fixture
def out_dir(tmp_path):
    return tmp_path


def _pool():
    """TLQR_TEST_DDS_DOMAINS ("160-170,176-199" unless set), as tests/support/dds_domain.hpp."""
    text = os.environ.get("TLQR_TEST_DDS_DOMAINS") or "160-170,176-199"
    ids = []
    for item in text.split(","):
        lo, _, hi = item.partition("-")
        ids.extend(range(int(lo), int(hi or lo) + 1))
    return ids


def _lock_dir():
    d = os.environ.get("TLQR_TEST_DDS_LOCK_DIR")
    if d:
        return d
    return (os.environ.get("TMPDIR") or "/tmp") + "/tlqr-dds-domains"


class DdsDomain:
    """A domain of the pool no other test holds: an exclusive flock on <lock dir>/<id>.lock,
    the protocol of tests/support/dds_domain.hpp (same directory, same file names)."""

    def __init__(self):
        pool = _pool()
        d = _lock_dir()
        os.makedirs(d, exist_ok=True)
        first = os.getpid() % len(pool)
        for i in range(len(pool)):
            domain = pool[(first + i) % len(pool)]
            fd = os.open(f"{d}/{domain}.lock", os.O_RDWR | os.O_CREAT, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                continue
            self.fd, self.id = fd, domain
            return
        raise RuntimeError("no free DDS test domain in TLQR_TEST_DDS_DOMAINS; run fewer tests at once")

    def close(self):
        os.close(self.fd)


@pytest.fixture
def dds_domain():
    d = DdsDomain()
    yield d.id
    d.close()


def loopback_env():
    """The environment of DDS processes: the programs' built-in loopback configuration
    (no CYCLONEDDS_URI)."""
    env = dict(os.environ)
    env.pop("CYCLONEDDS_URI", None)
    return env


@pytest.fixture
def server(server_exe, dds_domain, tmp_path):
    """A tlqr_server on the test's domain, stopped by pid when the test ends (also on failure)."""
    log = open(tmp_path / "server.log", "w")
    proc = subprocess.Popen([server_exe, "--domain", str(dds_domain), "--workers", "1"],
                            stdout=log, stderr=subprocess.STDOUT, env=loopback_env())
    try:
        yield {"domain": dds_domain, "process": proc, "log": tmp_path / "server.log"}
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()
        if proc.returncode not in (0, -15):
            sys.stderr.write((tmp_path / "server.log").read_text())
