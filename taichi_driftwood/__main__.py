"""Command line: ``python -m taichi_driftwood COMMAND ...`` (``taichi-driftwood`` once installed).

  run SCENE --out DIR   validate, build and run a scene headless; writes DIR/<name>.h5 and .xdmf
  check SCENE           validate a scene only (every key, before anything is compiled)

SCENE is a TOML file or the name of a scene shipped in taichi_driftwood/scenes/. Exit codes: 0 done;
2 bad input (the one-line message names the key, the value and what is allowed); 3 the run was stopped
by a guard (output written before is kept); 130 interrupted (Ctrl-C).

A command is a pair (add its arguments, run it) in COMMANDS: new ones (sweep, bench) plug in there.
"""

from __future__ import annotations

import argparse
import sys
import time

EXIT_OK, EXIT_BAD_INPUT, EXIT_ABORTED, EXIT_INTERRUPTED = 0, 2, 3, 130


class UserError(Exception):
    """Bad input: printed as one line, exit code 2."""


def _load_scene(args):
    from .config import Scene, SceneError, find_scene
    overrides = {}
    if getattr(args, "duration", None) is not None:
        overrides["run"] = {"duration": args.duration}
    runtime = {k: getattr(args, k) for k in ("arch", "precision", "threads") if getattr(args, k, None) is not None}
    if runtime:
        overrides["runtime"] = runtime
    try:
        return Scene.from_toml(find_scene(args.scene), overrides=overrides)
    except SceneError as err:
        raise UserError(str(err)) from None


def _add_scene_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="scene TOML file, or the name of a shipped scene (e.g. straight_uniform)")


def _add_run_arguments(p: argparse.ArgumentParser) -> None:
    _add_scene_arguments(p)
    p.add_argument("--out", required=True, help="output folder (created if absent)")
    p.add_argument("--arch", choices=("cpu", "cuda", "vulkan", "gpu"), help="Taichi backend (default: [runtime] arch)")
    p.add_argument("--precision", choices=("f64", "f32"), help="float type (default: [runtime] precision)")
    p.add_argument("--threads", type=int, help="CPU threads (default: [runtime] threads, or all cores)")
    p.add_argument("--duration", type=float, help="simulated seconds to run (default: [run] duration)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing result")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def cmd_check(args) -> int:
    scene = _load_scene(args)
    from .config import make_geometry
    grid = make_geometry(scene).grid
    logs = f", {scene.logs.count} logs" if scene.has_logs else ", no logs"
    print(f"{scene.name}: valid ({grid.ni} x {grid.nj} cells, {len(scene.pier)} piers, "
          f"{len(scene.forest)} forest patches{logs}, {scene.run.duration:g} s)")
    return EXIT_OK


def cmd_run(args) -> int:
    scene = _load_scene(args)
    from .output.hdf5 import ResultExists, check_writable, result_path
    path = result_path(args.out, scene.name)
    try:
        check_writable(path, args.overwrite)
    except ResultExists as err:
        raise UserError(str(err)) from None

    from . import runtime
    runtime.init(scene.runtime.arch, scene.runtime.precision, scene.runtime.threads)
    from .build import add_output, build_simulation
    from .simulation import IterationInterval, ProgressBar, SimulationAborted
    sim = build_simulation(scene)
    result = add_output(sim, args.out, overwrite=args.overwrite)
    if not args.quiet:
        sim.add_callback("progress", ProgressBar(), IterationInterval(1))
    status = "finished"
    start = time.perf_counter()
    try:
        sim.run(until=scene.run.duration)
    except SimulationAborted as err:
        status = "aborted"
        print(f"error: {err}", file=sys.stderr)
    except KeyboardInterrupt:
        status = "interrupted"
        print(f"interrupted at t = {sim.clock.time:.6g} s; the output written so far is kept", file=sys.stderr)
    finally:
        count = result.snapshot_count if result.file is not None else 0
        result.close(status)
    wall = time.perf_counter() - start
    print(f"{scene.name}: {status} at t = {sim.clock.time:.6g} s after {sim.clock.iteration} steps in {wall:.1f} s "
          f"wall time; {count} snapshots in {path}" + (f" (and {result.xdmf_path.name})" if result.xdmf_path else ""))
    return {"finished": EXIT_OK, "aborted": EXIT_ABORTED, "interrupted": EXIT_INTERRUPTED}[status]


COMMANDS = {
    "run": (_add_run_arguments, cmd_run, "validate, build and run a scene headless, writing OUT/<name>.h5"),
    "check": (_add_scene_arguments, cmd_check, "validate a scene without running it"),
}


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m taichi_driftwood",
                                description="Driftwood in rivers: DEM logs coupled with depth-averaged flow.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (add_arguments, _, help_text) in COMMANDS.items():
        add_arguments(sub.add_parser(name, help=help_text, description=help_text))
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return COMMANDS[args.command][1](args)
    except UserError as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
