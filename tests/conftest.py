"""Taichi is initialised once per test process, on the cpu arch in f64, 2 threads (reproducible).

pytest-xdist runs the suite in one worker process per core (pyproject.toml: ``-n auto --dist
loadfile``): most of the suite's time is Taichi compiling kernels, which takes one core, so two
workers halve the suite's wall time on two cores. Each worker initialises Taichi once; a test file
stays in one worker, so its module fixtures are built once.

The tests compile with Taichi's advanced IR optimisations off (TI_ADVANCED_OPTIMIZATION=0, also
inherited by the CLI subprocesses the tests start): every scene compiles its own kernels, and this
makes compiling 2-2.5x faster while the kernels run 15-30 % slower (docs/performance.md, "Compile
time, and why the tests compile differently"). The same program is compiled either way; runs
outside the tests keep the default.
"""

import os

import pytest

os.environ.setdefault("TI_ADVANCED_OPTIMIZATION", "0")

from taichi_driftwood import runtime  # noqa: E402


@pytest.fixture(scope="session", autouse=True)
def taichi_cpu():
    return runtime.init(arch="cpu", precision="f64", threads=2)
