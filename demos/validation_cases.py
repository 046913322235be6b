"""The flow solver's validation cases, one resolution each, against their exact solutions.

What you should see: for each case the L1 error of the depth (or the relative error of the bend's
superelevation) at first and second order, the second order smaller; the lake at rest stays at rest
to round-off. The full study with three resolutions, measured orders and plots is
``python benchmarks/convergence.py`` (tables in docs/validation.md).

    python demos/validation_cases.py
"""

import sys

CASES = (("lake_at_rest", 50), ("stoker", 100), ("ritter", 100), ("bump_subcritical", 50),
         ("bump_transcritical_jump", 50), ("manning_uniform", 25), ("thacker", 40), ("bend_superelevation", 8))


def main(argv=None) -> int:
    from taichi_driftwood import runtime
    runtime.init("cpu", "f64")
    from taichi_driftwood.validation import cases
    print(f"{'case':26s} {'n':>4s} {'order 1':>10s} {'order 2':>10s}")
    for name, n in CASES:
        case = getattr(cases, name)
        e1, e2 = (case(n, order).error for order in (1, 2))
        print(f"{name:26s} {n:4d} {e1:10.3e} {e2:10.3e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
