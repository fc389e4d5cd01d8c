"""Reference CMA-ES updates from pycma, for core/tests/cmaes_pycma.rs.

    python3 core/tests/data/pycma_step.py > core/tests/data/pycma_step.txt

Each case starts pycma 4.6.0 (`cma.CMAEvolutionStrategy(m0, sigma0, {'popsize': lam, 'seed': 1,
'verbose': -9})`, every other option at its default) from a full covariance `C0` (written into
`es.sm.C` and decomposed), draws `lam` samples of N(m0, sigma0^2 C0) with numpy, scores them with
f(x) = |A (x - x*)|^2 (pycma minimises; the Rust side gets the returns -f) and calls `es.tell` once
or twice (after an `es.ask()` whose samples are not used). It writes pycma's strategy parameters as they are used in `tell` (c_s, d_s, c_c, c_1,
c_mu, the final weights, E|N(0,I)|), the inputs and pycma's state after each tell (mean, sigma, p_s,
p_c, C). The Rust test feeds the same samples and returns with those parameters and compares.
"""
import sys
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import cma  # noqa: E402
from cma.utilities.math import Mh  # noqa: E402


def vec(name, v):
    print(name, " ".join(repr(float(x)) for x in np.ravel(v)))


def case(name, n, lam, tells, rng):
    g = rng.standard_normal((n, n))
    c0 = g @ g.T / n + 0.1 * np.eye(n)
    c0 = (c0 + c0.T) / 2
    m0 = rng.standard_normal(n)
    sigma0 = 0.3 + rng.random()
    es = cma.CMAEvolutionStrategy(m0, sigma0, {"popsize": lam, "seed": 1, "verbose": -9})
    es.sm.C = c0.copy()
    es.sm._decompose_C()
    es._updateBDfromSM(es.sm)
    a = rng.standard_normal((n, n)) + 2 * np.eye(n)
    xstar = rng.standard_normal(n)
    print("case", name, n, lam, tells)
    vec("m0", m0)
    vec("sigma0", [sigma0])
    vec("c0", c0)
    for t in range(tells):
        es.ask()  # pycma's own bookkeeping of the iteration; its samples are not used
        root = np.linalg.cholesky(es.sigma**2 * es.sm.C)
        xs = es.mean + rng.standard_normal((lam, n)) @ root.T
        f = np.array([float(np.sum((a @ (x - xstar)) ** 2)) for x in xs])
        es.tell(list(xs), list(f))
        if t == 0:
            sm = es.sm.parameters(mueff=es.sp.weights.mueff, lam=es.sp.weights.lambda_)
            vec("params", [es.adapt_sigma.cs, es.adapt_sigma.damps, es.sp.cc, sm["c1"],
                           sm["cmu"], es.sp.weights.mueff, Mh.chiN(n)])
            vec("weights", list(es.sp.weights))
        vec("samples", xs)
        vec("returns", -f)
        vec("mean", es.mean)
        vec("sigma", [es.sigma])
        vec("ps", es.adapt_sigma.ps)
        vec("pc", es.pc)
        vec("c", es.sm.C)


def main():
    print("# pycma", cma.__version__, "numpy", np.__version__)
    rng = np.random.default_rng(20261224)
    case("n3-lam8", 3, 8, 1, rng)
    case("n8-lam20", 8, 20, 1, rng)
    case("n18-lam25", 18, 25, 1, rng)
    case("n18-lam25-two", 18, 25, 2, rng)
    case("n30-lam12", 30, 12, 1, rng)
    sys.stdout.flush()


main()
