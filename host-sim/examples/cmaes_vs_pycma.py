"""Evaluations to reach f <= 1e-8: the core's CMA-ES against pycma on the same functions.

    cargo run --release -p reprise-sim --example reps_stall -- OUT 20
    python3 host-sim/examples/cmaes_vs_pycma.py OUT/cmaes-evals.csv

pycma runs `cma.CMAEvolutionStrategy(x0, 0.5, {'seed': s, 'ftarget': 1e-8, 'maxfevals': 2e5,
'verbose': -9, 'tolfun': 0, 'tolfunhist': 0, 'tolflatfitness': inf, 'tolx': 0, 'tolstagnation': inf})`
with its default population (4 + 3 ln n, as the core's), from the same start as the Rust runs (x0 = 1,
Rosenbrock 0; standard deviation 0.5), seeds 1..20, and counts evaluations in whole iterations until
an iteration's best reaches the target, as the Rust side does. Prints a Markdown table: medians over
the seeds (a run that never reaches the target counts as infinitely long), and their ratio.
"""
import csv
import math
import statistics
import sys
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import cma  # noqa: E402


def toy(w):
    b = 4
    def psi(z):
        h = 1.0 / (b - 1)
        g = [math.exp(-((z - k / (b - 1)) ** 2) / (2 * h * h)) for k in range(b)]
        s = sum(g)
        return [x / s for x in g]
    cost = 0.0
    for z, target in [(0.0, (0.0, 0.0)), (0.5, (0.8, -0.5)), (1.0, (0.3, 0.4))]:
        p = psi(z)
        for j, t in enumerate(target):
            q = sum(p[k] * w[j * b + k] for k in range(b))
            cost += (q - t) ** 2
    return cost


def sphere(x):
    return float(np.sum(np.square(x)))


def ellipsoid(x):
    n = len(x)
    return float(sum(1e4 ** (i / (n - 1)) * v * v for i, v in enumerate(x)))


def rosenbrock(x):
    return float(sum(100 * (x[i + 1] - x[i] ** 2) ** 2 + (1 - x[i]) ** 2 for i in range(len(x) - 1)))


FUNCTIONS = {"toy": (toy, 0.0), "sphere": (sphere, 1.0), "ellipsoid": (ellipsoid, 1.0),
             "rosenbrock": (rosenbrock, 0.0)}


def pycma_evals(name, n, seed):
    f, start = FUNCTIONS[name]
    opts = {"seed": seed, "ftarget": 1e-8, "maxfevals": 2e5, "verbose": -9, "tolfun": 0,
            "tolfunhist": 0, "tolflatfitness": math.inf, "tolx": 0, "tolstagnation": math.inf,
            "tolconditioncov": math.inf}
    es = cma.CMAEvolutionStrategy(n * [start], 0.5, opts)
    while not es.stop():
        xs = es.ask()
        fs = [f(x) for x in xs]
        es.tell(xs, fs)
        if min(fs) <= 1e-8:
            return es.countevals
    return math.inf


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    groups = {}
    for r in rows:
        e = math.inf if r["evaluations_to_1e-8"] == "none" else int(r["evaluations_to_1e-8"])
        groups.setdefault((r["task"], int(r["dim"])), []).append((int(r["seed"]), e))
    print(f"pycma {cma.__version__}")
    print("| task | dim | core CMA-ES, median evaluations | pycma, median evaluations | ratio | core reached / pycma reached |")
    print("|---|---|---|---|---|---|")
    for (task, n), runs in groups.items():
        ours = [e for _, e in runs]
        theirs = [pycma_evals(task, n, s) for s, _ in runs]
        a, b = statistics.median(ours), statistics.median(theirs)
        ratio = a / b if math.isfinite(a) and math.isfinite(b) else float("nan")
        reached = f"{sum(math.isfinite(x) for x in ours)} / {sum(math.isfinite(x) for x in theirs)}"
        print(f"| {task} | {n} | {a:.0f} | {b:.0f} | {ratio:.2f} | {reached} |")


main()
