"""examples/python/paper.py runs (non-interactive backend) and draws its picture."""
import os
import subprocess
import sys

import matplotlib.image

from conftest import SOURCE


def test_paper_example(tmp_path):
    out = tmp_path / "paper.png"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    r = subprocess.run([sys.executable, str(SOURCE / "examples" / "python" / "paper.py"), "--out", str(out)],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert "100 runs at eps 0.1" in r.stdout, r.stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    image = matplotlib.image.imread(out)
    assert image.shape[0] > 300 and image.shape[1] > 600
    # Not blank: the runs and the plan are drawn in colours other than the background.
    assert (image[..., :3].std(axis=(0, 1)) > 0.02).all()
    # The closed loop stays closer to the plan than the open loop (the paper's point).
    line = next(l for l in r.stdout.splitlines() if "NMSE closed loop" in l)
    closed = float(line.split("closed loop ")[1].split(" %")[0])
    opened = float(line.split("open loop ")[1].split(" %")[0])
    assert closed < opened, line
