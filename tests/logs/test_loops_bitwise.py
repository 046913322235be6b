"""The two DEM loops behind LogSystem.advance compute the same thing, bit for bit.

``loop = "serial"`` (small systems on the cpu: half lists, each pair once with its reaction
scattered, partial relists, lone logs moved from their log state) and ``loop = "parallel"``
(gathered lists, every element in its loop) are one interface with two algorithms. Under Taichi's
fast math the compiler may contract the two kernels differently (round-off apart: test_neighbours,
test_alone); with fast math off they must agree exactly. Taichi is initialised once per process,
so the comparison runs in a child process with TI_FAST_MATH=0.
"""

import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent

CHILD = """
import sys
import numpy as np
sys.path[:0] = [{here!r}, {tests!r}]
from taichi_driftwood import runtime
runtime.init(arch="cpu", precision="f64", threads=2, quiet=True)
import taichi as ti
assert not ti.lang.impl.current_cfg().fast_math
from test_neighbours import jam
from test_alone import drifting
serial, parallel = jam("serial"), jam("parallel")
assert serial.contact_count() > 10, serial.contact_count()
assert serial.relist_counts()["partial"] > 0
for read in ("element_positions", "element_velocities"):
    assert np.array_equal(getattr(serial, read)(), getattr(parallel, read)()), read
meeting = ([[0.0, 0.0], [2.0, 0.1], [-6.0, 5.0]], [[2.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
serial, parallel = drifting("serial", *meeting), drifting("parallel", *meeting)
touched = 0
for _ in range(60):
    serial.advance(25)
    parallel.advance(25)
    touched = max(touched, serial.contact_count())
assert touched > 0 and serial.alone.to_numpy()[2] == 1
for key, value in serial.log_state().items():
    assert np.array_equal(value, parallel.log_state()[key]), key
print("bitwise")
"""


def test_serial_and_parallel_loops_are_bitwise_equal_without_fast_math():
    code = CHILD.format(here=str(HERE), tests=str(HERE.parent))
    env = {**os.environ, "TI_FAST_MATH": "0"}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.strip().endswith("bitwise")
