"""The flow without logs behind the dam-up: the same scene run flow-only to the same time.

It does not depend on the logs, so the demo starts it in a second process (:class:`ReferenceRun`)
beside the coupled run, whose DEM keeps one core busy. On the paper's 20-minute bend this takes
the flow-only run (~50 s on a 2-core cpu) off the demo's wall time. The second process runs the
same code with the same arch and precision, so its z_s is the one :func:`reference_surface` gives
in-process, bit for bit (tests/demo/test_demo.py).
"""

from __future__ import annotations

import multiprocessing
import os
import signal

import numpy as np


def reference_surface(scene, site, until: float) -> np.ndarray:
    """z_s at time ``until`` of the same run without logs (the baseline of the dam-up)."""
    from ..build import build_simulation
    sim = build_simulation(scene, site=site, with_logs=False)
    sim.run(until=until)
    return sim.flow.get_state()["z_s"]


def cores_available() -> int:
    """CPU cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def _reference_worker(scene_text: str, until: float, arch: str, precision: str, pipe) -> None:
    """In the second process: z_s of the flow-only run, or the error's one-line message. Ctrl-C
    is the parent's to handle (it stops this process if the coupled run is interrupted)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        from .. import hide_taichi_banner
        hide_taichi_banner()  # the parent says what runs: nothing of Taichi's on stdout from here
        from .. import runtime
        from ..build import validate
        from ..config import Scene
        runtime.init(arch, precision, 1, quiet=True)
        scene = Scene.from_text(scene_text)
        pipe.send(("ok", reference_surface(scene, validate(scene), until)))
    except Exception as err:  # reported by the parent, which then runs the reference itself
        pipe.send(("error", f"{type(err).__name__}: {err}"))
    finally:
        pipe.close()


class ReferenceRun:
    """The flow-only run to ``until`` in a second process (spawned: a fresh Taichi runtime)."""

    def __init__(self, scene, until: float, arch: str, precision: str):
        context = multiprocessing.get_context("spawn")
        self._receiver, sender = context.Pipe(duplex=False)
        self._process = context.Process(target=_reference_worker, name="reference-flow", daemon=True,
                                        args=(scene.to_toml_text(), float(until), arch, precision, sender))
        self._process.start()
        sender.close()  # the child holds the only sending end: its death ends the pipe

    def result(self) -> np.ndarray:
        """z_s at ``until`` (waits for the second process). Raises RuntimeError if it failed."""
        try:
            status, value = self._receiver.recv()
        except EOFError:
            status, value = "error", f"the process ended with exit code {self._process.exitcode}"
        finally:
            self._process.join()
            self._receiver.close()
        if status != "ok":
            raise RuntimeError(f"reference run without logs: {value}")
        return value

    @property
    def alive(self) -> bool:
        """Whether the second process is still running."""
        return self._process.is_alive()

    def cancel(self) -> None:
        """Stop the second process (the coupled run ended early: its reference time changed)."""
        if self._process.is_alive():
            self._process.terminate()
        self._process.join()
        self._receiver.close()
