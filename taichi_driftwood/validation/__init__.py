"""Validation shared by the tests and the benchmarks: exact solutions of the shallow-water equations
(:mod:`.exact`, NumPy and SciPy only), the flow solver's convergence cases (:mod:`.cases`) and the
configurations of the speed/accuracy trade-off sweep on the paper's bend (:mod:`.tradeoff`)."""
