"""The machine a benchmark ran on, in one line (printed first by every benchmark script)."""

from __future__ import annotations

import os
import platform
import shutil
import subprocess


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def gpu_name() -> str | None:
    if shutil.which("nvidia-smi") is None:
        return None
    try:
        out = subprocess.run(["nvidia-smi", "--query-gpu=name,memory.total", "--format=csv,noheader"],
                             capture_output=True, text=True, timeout=20).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return out.splitlines()[0] if out else None


def describe(arch: str = "cpu", precision: str = "f64", threads: int | None = None) -> dict:
    import taichi as ti
    version = ti.__version__
    version = ".".join(map(str, version)) if isinstance(version, tuple) else str(version)
    info = {"cpu": cpu_model(), "cores": os.cpu_count(), "taichi": version, "arch": arch,
            "precision": precision, "threads": threads if threads is not None else "all",
            "python": platform.python_version()}
    try:
        info["load_average_1min"] = round(os.getloadavg()[0], 2)
    except OSError:
        pass
    if arch != "cpu":
        info["gpu"] = gpu_name() or "unknown"
    return info


def machine_line(arch: str = "cpu", precision: str = "f64", threads: int | None = None) -> str:
    info = describe(arch, precision, threads)
    return "machine: " + ", ".join(f"{k} {v}" for k, v in info.items())
