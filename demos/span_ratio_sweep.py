"""The paper's Fig. 3: accumulation ratio against span ratio (log length / pier span).

What you should see: almost no logs caught while the logs are shorter than the 10 m span (span ratio
< 1) and a sharp rise above it: a log longer than the gap between two piers lodges across them.

    python demos/span_ratio_sweep.py --out out/sweep                  # local process pool
    python demos/span_ratio_sweep.py --scheduler tcp://HOST:8786       # a Dask cluster

Each member runs the bend scene with every log of one length and one release seed; the figure
shows the mean over seeds and their range. The logs enter as the scene's cluster, or with
``--interval T`` one after another, T seconds apart (a dispersed supply); ``--turbulence k_epsilon``
runs them with that closure (the shipped scenes run none); ``--pier-width W`` widens the piers to
W m across, their centres left 10 m apart (a narrower clear gap at the same span). The table gives each
length against the piers' centre spacing (the span ratio) and against the clear gap between two
piers (the span less a pier's width). Copy this file and edit LENGTHS, SEEDS, COUNT.
"""

import argparse
import sys
from pathlib import Path

from taichi_driftwood.demo.driftwood import scene_raw
from taichi_driftwood.sweep import members, run_all, span_ratio_figure, span_ratio_table, write_results

LENGTHS = (6.0, 8.0, 9.0, 10.0, 11.0, 12.0, 14.0)  # [m]; span 10 m: span ratios 0.6 .. 1.4
SEEDS = (1, 2, 3)
COUNT = 40  # logs per member


def span_and_gap(raw: dict) -> tuple[float, float]:
    """The bend scene's pier centre spacing and the clear gap between neighbouring piers [m]."""
    piers = sorted(raw["pier"], key=lambda p: p["eta"])
    span = (piers[1]["eta"] - piers[0]["eta"]) * raw["grid"]["width"]
    width = piers[0]["width"] if piers[0]["shape"] == "rectangle" else piers[0]["diameter"]
    return span, span - width


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="out/sweep")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--scheduler", help="Dask scheduler address (optional extra 'dask')")
    p.add_argument("--duration", type=float, default=240.0, help="simulated seconds per member")
    p.add_argument("--lengths", type=float, nargs="+", default=LENGTHS)
    p.add_argument("--seeds", type=int, nargs="+", default=SEEDS)
    p.add_argument("--count", type=int, default=COUNT)
    p.add_argument("--interval", type=float, help="seconds between logs entering (default: all at once)")
    p.add_argument("--turbulence", choices=("none", "zero_equation", "k_epsilon"), help="flow.turbulence (default: none)")
    p.add_argument("--pier-width", type=float, help="the piers' width across the flow [m] (default: the scene's 1 m)")
    args = p.parse_args(argv)
    raw, _ = scene_raw("bend")
    if args.pier_width is not None:
        raw = {**raw, "pier": [{**pier, "width": args.pier_width} for pier in raw["pier"]]}
    span, gap = span_and_gap(raw)
    items = members(raw, args.lengths, args.seeds, count=args.count, duration=args.duration, interval=args.interval,
                    turbulence=args.turbulence)
    results = run_all(items, workers=args.workers, scheduler=args.scheduler)
    table = span_ratio_table(results, span, gap)
    out = Path(args.out)
    write_results(out, results, table)
    span_ratio_figure(out / "span_ratio.png", table)
    print(f"span {span:g} m, clear gap {gap:g} m")
    print("length  span ratio  gap ratio  mean   min    max   (accumulation ratio over seeds)")
    for length, row in table.items():
        print(f"{length:6g}  {row['span_ratio']:10.2f}  {row['gap_ratio']:9.2f}  {row['mean']:.2f}  {row['min']:.2f}  "
              f"{row['max']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
