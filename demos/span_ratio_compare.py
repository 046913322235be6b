"""Fig. 3 sweeps side by side: the accumulation ratio of several span_ratio_sweep.py runs against the
span ratio and against the clear-gap ratio, with the standard error of each mean over the seeds.

    python demos/span_ratio_compare.py --out docs/figures/span_ratio_compare.png \
        "dispersed, 1 m piers=out/dispersed/sweep.json" "cluster, 1 m piers=out/cluster/sweep.json" \
        "dispersed, 3 m piers=out/pier3m/sweep.json"

What you should see: if the clear gap between the piers decides the catch, the curves of different
pier widths fall on one another against the clear-gap ratio and not against the span ratio. Prints,
per sweep and length, the mean, its standard error (std / sqrt(seeds)) and the range over the seeds.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np


def read(path: str) -> dict[float, dict]:
    """{length: {"span_ratio", "gap_ratio", "ratios"}} of a sweep.json."""
    data = json.loads(Path(path).read_text())
    out = {}
    for length, row in data["table"].items():
        ratios = [m["ratio"] for m in data["members"] if m["length"] == float(length)]
        out[float(length)] = {"span_ratio": row["span_ratio"], "gap_ratio": row["gap_ratio"], "ratios": ratios}
    return out


def summary(ratios: list[float]) -> tuple[float, float, float, float]:
    """(mean, standard error, min, max)."""
    x = np.asarray(ratios)
    error = float(x.std(ddof=1) / np.sqrt(len(x))) if len(x) > 1 else float("nan")
    return float(x.mean()), error, float(x.min()), float(x.max())


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sweeps", nargs="+", help="LABEL=PATH of a sweep.json")
    p.add_argument("--out", default="out/span_ratio_compare.png")
    args = p.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    print("sweep | length [m] | span ratio | gap ratio | seeds | mean +- standard error | min-max")
    for item in args.sweeps:
        label, path = item.split("=", 1)
        rows = read(path)
        stats = [summary(r["ratios"]) for r in rows.values()]
        for (length, r), (mean, error, lo, hi) in zip(rows.items(), stats):
            print(f"{label} | {length:g} | {r['span_ratio']:.2f} | {r['gap_ratio']:.2f} | {len(r['ratios'])} | "
                  f"{mean:.2f} +- {error:.2f} | {lo:.2f}-{hi:.2f}")
        mean, error = np.array([s[0] for s in stats]), np.array([s[1] for s in stats])
        for ax, key in zip(axes, ("span_ratio", "gap_ratio")):
            x = np.array([r[key] for r in rows.values()])
            ax.errorbar(x, mean, yerr=error, marker="o", capsize=3, label=label)
    for ax, name in zip(axes, ("span ratio (log length / pier centre spacing)",
                               "clear-gap ratio (log length / gap between pier faces)")):
        ax.axvline(1.0, color="r", ls=":", lw=1)
        ax.set_xlabel(name)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("accumulation ratio: mean +- standard error over seeds")
    axes[0].set_ylim(0, 1)
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
