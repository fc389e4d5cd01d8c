# A stopping rule for REPS, chosen on the validation tasks (docs/results.md, "A stopping rule
# (an analysis)"):
#   python3 docs/results/stop-rule.py   (from the repository's root; standard library only)
#
# The rule (after Hansen's TolFun, "The CMA Evolution Strategy: A Tutorial", 2016, appendix B.3,
# on the reward of the search mean instead of the best sample): after iteration t's update, stop
# when the rewards of the mean of the last `w` iterations, r[t-w+1..t], span less than `tol`. The
# run then ends with the mean mu_(t+1) that update gave, whose reward is r[t+1] of the full run (the
# simulation is deterministic and iteration i's samples depend on (seed, i) only: a stopped run is
# the prefix of the full one). A stopped run *holds* its learned mean for the rest of the budget:
# its curve is r[0..t] and then r[t+1] to iteration 199, its final reward r[t+1] (the full run's
# final reward when t = 199), so every figure of `reprise sweep merge` (it95, iterations to a
# level, 200 when never) reads it unchanged. Its cost: t + 1 iterations instead of 200.
#
# The choice, written down before any rule was applied to a curve: the grid w in {10, 20, 30} (20
# is about Hansen's window 10 + ceil(30 n / lambda) = 19 for n = 18 weights and lambda = 60
# samples) x tol in {0.001, 0.002, 0.005, 0.01}; a rule is admissible when in every validation
# setting (dataset x shipped initialisation) the mean final reward drops by at most 0.01 against
# the 200-iteration runs; of those the one with the fewest iterations on average over all the
# validation runs (ties: the larger w, then the smaller tol). The validation runs: the shipped
# settings on the eight validation tasks (ids 11-18), from the committed curves of the k2 grids
# (full and partial k = 2, seeds 1-4) and the wide grid (full k = 9 at s = 1, partial k = 9 at
# s = 0.5 and the baseline, seed 1).
import gzip, statistics as st
from common import it95, num, print_table

WINDOWS = [10, 20, 30]
TOLS = [0.001, 0.002, 0.005, 0.01]
BUDGET = 200


def stop_at(curve, w, tol):
    """The iteration after whose update the rule stops, or None when it never does."""
    for t in range(w - 1, len(curve) - 1):
        part = curve[t - w + 1:t + 1]
        if max(part) - min(part) < tol:
            return t
    return None


def held(curve, final, w, tol):
    """(the held curve, its final reward, the iterations run) of the stopped run."""
    t = stop_at(curve, w, tol)
    if t is None:
        return curve, final, len(curve)
    end = curve[t + 1]
    return curve[:t + 1] + [end] * (len(curve) - t - 1), end, t + 1


def validation():
    """(dataset, setting) -> [(curve, final)] of the shipped settings on the validation tasks."""
    shipped = {
        ('A', 'Full', '2', '0.5', '0.5'): 'full k = 2', ('B', 'Full', '2', '0.5', '0.5'): 'full k = 2',
        ('A', 'Partial', '2', '0.005', '0.5'): 'partial k = 2',
        ('B', 'Partial', '2', '0.05', '0.5'): 'partial k = 2',
        ('A', 'Full', '9', '1', '0.5'): 'full k = 9', ('B', 'Full', '9', '1', '0.5'): 'full k = 9',
        ('A', 'Partial', '9', '0.5', '0.5'): 'partial k = 9',
        ('B', 'Partial', '9', '0.5', '0.5'): 'partial k = 9',
        ('A', 'Baseline', '10', '0.2', '0.5'): 'baseline', ('B', 'Baseline', '10', '0.5', '0.5'): 'baseline',
    }
    runs = {}
    for name in ['tune-k2', 'tune-k2-seed2', 'tune-k2-seeds34', 'tune-wide']:
        for line in gzip.open('docs/results/%s-curves.csv.gz' % name, 'rt'):
            d, task, init, k, s, eps, seed, fin, curve = line.strip().split(',')
            label = shipped.get((d, init, k, '%g' % float(s), '%g' % float(eps)))
            if label:
                runs.setdefault((d, label), []).append(([float(x) for x in curve.split(';')],
                                                        float(fin)))
    return runs


runs = validation()
settings = sorted(runs)
print('Validation runs per setting:', ', '.join('%s %s %d' % (d, l, len(runs[(d, l)]))
                                                for d, l in settings))
print()
rows, scored = [], []
for w in WINDOWS:
    for tol in TOLS:
        losses, iters = [], []
        for key in settings:
            stopped = [held(c, f, w, tol) for c, f in runs[key]]
            losses.append(st.mean(f for _, f in runs[key]) - st.mean(f for _, f, _ in stopped))
            iters += [n for _, _, n in stopped]
        ok = max(losses) <= 0.01
        scored.append((not ok, st.mean(iters), -w, tol))
        rows.append(['%d' % w, '%g' % tol, num(max(losses)), '%.1f' % st.mean(iters),
                     'yes' if ok else 'no'])
print_table(['w', 'tol', 'largest loss of a setting\'s mean final', 'mean iterations run',
             'admissible'], rows)
best = min(scored)
assert not best[0], 'no admissible rule'
W, TOL = -best[2], best[3]
print()
print('Chosen: w = %d, tol = %g' % (W, TOL))
print()
rows = []
for d, label in settings:
    full = runs[(d, label)]
    stopped = [held(c, f, W, TOL) for c, f in full]
    rows.append([d, label, '%d' % len(full), num(st.mean(f for _, f in full)),
                 num(st.mean(f for _, f, _ in stopped)), '%.1f' % st.mean(n for _, _, n in stopped),
                 '%.1f' % st.mean(it95(c, f) for c, f in full),
                 '%.1f' % st.mean(it95(c, f) for c, f, _ in stopped)])
print_table(['dataset', 'setting', 'runs', 'final (200)', 'final (stopped)', 'iterations run',
             'it95 per run (200)', 'it95 per run (stopped)'], rows)
