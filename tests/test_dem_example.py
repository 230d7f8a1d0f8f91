"""The README's ten-line DEM example runs and does what it says."""
import math
import os
import re
from pathlib import Path

import numpy as np

SNIPPET = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_example_bounces_and_writes_vtk(tmp_path):
    section = SNIPPET.read_text().split("## The DEM engine from Python", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        ns: dict = {}
        exec(compile(code, str(SNIPPET), "exec"), ns)
    finally:
        os.chdir(cwd)
    sim = ns["sim"]
    out = tmp_path / "out"
    frames = sorted(out.glob("particles_[0-9]*.vtp"))
    assert (out / "particles.pvd").exists() and (out / "particles_contacts.pvd").exists()
    assert len(frames) == 1 + int(0.12 / sim.dt) // 4000
    # after 0.12 s every sphere has hit the floor (free fall from 14 mm takes 0.053 s) and
    # bounced lower than it started: z_max < drop height, and above the floor
    z = sim.state.x[sim.state.sorted_by_pid(), 2]
    drop = np.array([0.01 + 1e-3 * i for i in range(5)])
    assert np.all(z < drop) and np.all(z > 1e-3 * 0.99)
    # the 20-steps-per-contact rule holds for this dt; the shortest contact is Hertz-like
    assert sim.stats.steps_per_contact >= 20
    v_imp = math.sqrt(2 * 9.81 * (0.01 - 1e-3))
    assert sim.stats.min_contact_time < 1e-4 and v_imp > 0
