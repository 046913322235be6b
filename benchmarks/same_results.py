"""Do two revisions of the code give bitwise the same results? The default demo and a run continued
from a checkpoint, run by each revision (cpu, f64, the same thread count), compared dataset by
dataset and attribute by attribute.

    python benchmarks/same_results.py BEFORE [AFTER] [--threads 1] [--out out/same_results]

BEFORE and AFTER are git revisions (AFTER: HEAD); each is exported with ``git archive`` and run from
its own tree. Per revision:

- ``python -m taichi_driftwood.demo bend`` (the paper's bend, 300 s, 100 logs): its result file, its
  GIF and the summary it prints (less its wall times);
- ``python -m taichi_driftwood run bend --duration 90`` (a checkpoint every 10 s, the logs released
  at 60 s), then ``--restart`` from that run's last checkpoint to 120 s: the continued result file.

Attributes that record when and with what a file was written (creation time, package version,
wall times) are listed apart and do not count. Exit code 0 when everything else is equal.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tarfile
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
VOLATILE_ATTRS = re.compile(r"created|version|wall|date|time_written|host")  # when and with what, not what
RESTART_FIRST, RESTART_THEN = 90.0, 120.0  # [s] the first run's duration, the continued run's


def export(revision: str, into: Path) -> Path:
    """The tree of ``revision`` under ``into`` (git archive)."""
    tree = into / revision.replace("/", "_")
    tree.mkdir(parents=True)
    archive = into / f"{tree.name}.tar"
    subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", "-o", str(archive), revision], check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(tree, filter="data")
    return tree


def run(tree: Path, out: Path, threads: int) -> dict:
    """The demo and the restart, from ``tree``; returns what to compare."""
    env = {**os.environ, "PYTHONPATH": str(tree)}

    def python(*args: str) -> subprocess.CompletedProcess:
        done = subprocess.run([sys.executable, *args], cwd=tree, env=env, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"{tree.name}: {' '.join(args)} failed:\n{done.stderr[-2000:]}")
        return done

    where = python("-c", "import taichi_driftwood; print(taichi_driftwood.__file__)").stdout.strip()
    if not Path(where).resolve().is_relative_to(tree.resolve()):
        raise RuntimeError(f"{tree.name}: imports taichi_driftwood from {where}, not from its own tree")
    demo = python("-m", "taichi_driftwood.demo", "bend", "--quiet", "--threads", str(threads), "--out", str(out / "demo"))
    summary = [line for line in demo.stdout.splitlines() if "run time" not in line and "wall" not in line]
    restart = out / "restart"
    common = ("--out", str(restart), "--threads", str(threads), "--quiet")
    python("-m", "taichi_driftwood", "run", "bend", "--duration", str(RESTART_FIRST), *common)
    python("-m", "taichi_driftwood", "run", "bend", "--duration", str(RESTART_THEN), *common,
           "--restart", str(restart / "bend.checkpoint.h5"))
    return {"demo": out / "demo" / "bend.h5", "gif": out / "demo" / "bend.gif", "summary": summary,
            "restart": restart / "bend.h5"}


def contents(path: Path) -> tuple[dict, dict]:
    """({dataset: array}, {object/attribute: value}) of an HDF5 file."""
    datasets, attrs = {}, {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            datasets[name] = obj[()]
        for key, value in obj.attrs.items():
            attrs[f"{name}/@{key}"] = value

    with h5py.File(path, "r") as f:
        for key, value in f.attrs.items():
            attrs[f"/@{key}"] = value
        f.visititems(visit)
    return datasets, attrs


def _equal(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
        return False
    return bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))


def compare(before: Path, after: Path) -> tuple[list[str], list[str]]:
    """(differences that count, volatile attributes that differ) between two result files."""
    (d0, a0), (d1, a1) = contents(before), contents(after)
    differ = [f"dataset {k}: only in one" for k in sorted(set(d0) ^ set(d1))]
    differ += [f"dataset {k}" for k in sorted(set(d0) & set(d1)) if not _equal(d0[k], d1[k])]
    volatile = []
    for k in sorted(set(a0) | set(a1)):
        if k in a0 and k in a1 and _equal(a0[k], a1[k]):
            continue
        (volatile if VOLATILE_ATTRS.search(k.rsplit("@", 1)[-1]) else differ).append(f"attribute {k}")
    return differ, volatile


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("before")
    p.add_argument("after", nargs="?", default="HEAD")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out", default="out/same_results")
    args = p.parse_args(argv)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as scratch:
        trees = [export(rev, Path(scratch)) for rev in (args.before, args.after)]
        with ThreadPoolExecutor(2) as pool:  # the two revisions side by side, each with its own threads
            results = list(pool.map(lambda t: run(t[1], out / f"{t[0]}_{t[1].name}", args.threads),
                                    enumerate(trees)))
    counted = 0
    for name in ("demo", "restart"):
        differ, volatile = compare(results[0][name], results[1][name])
        counted += len(differ)
        print(f"{name}: {'bitwise equal' if not differ else f'{len(differ)} differences'}"
              + (f" (volatile attributes that differ: {', '.join(volatile)})" if volatile else ""))
        for line in differ[:20]:
            print(f"  {line}")
    gif_equal = results[0]["gif"].read_bytes() == results[1]["gif"].read_bytes()
    summary_equal = results[0]["summary"] == results[1]["summary"]
    counted += (not gif_equal) + (not summary_equal)
    print(f"demo GIF: {'bytes equal' if gif_equal else 'differs'}; demo summary: "
          f"{'equal' if summary_equal else 'differs'}")
    print("\n".join(results[1]["summary"]))
    return 0 if counted == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
