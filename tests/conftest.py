"""Taichi is initialised once per test session, on the cpu arch in f64, 2 threads (reproducible)."""

import pytest

from taichi_driftwood import runtime


@pytest.fixture(scope="session", autouse=True)
def taichi_cpu():
    return runtime.init(arch="cpu", precision="f64", threads=2)
