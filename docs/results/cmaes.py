# The paper's question with CMA-ES as the learner: the large library, both datasets, 10 targets,
# 2 repeats, partial / full / baseline starts for k = 1, 2, 9 (docs/results/cmaes/large), beside the
# committed REPS runs of the protocol (docs/results/paper/large: the same cells, 5 repeats; repeats
# 0 and 1 are the same cell ids and seeds, so the same starts and the same first samples).
#   python3 docs/results/cmaes.py            (from the repository's root; numpy)
#   python3 docs/results/cmaes.py --svg OUT  (also the figure, OUT/cmaes-curves-{A,B}.svg)
#
# Intervals: 95 % percentile intervals of a cluster bootstrap over targets (10 000 resamples, each
# drawn target bringing all its runs of every setting and of both learners, so differences are
# resampled jointly), seeded as claims.py's.
import sys

import numpy as np
from common import name, num, pack, print_table, start

RESAMPLES = 10_000
SEED = 65799662
ITERATIONS = 200
REPEATS = (0, 1)
# A setting: its (init, k), as settings.csv types it (common.start), k None for the baseline.
BASELINE = ('baseline', None)
SETTINGS = [BASELINE] + [(i, k) for k in (1, 2, 9) for i in ('partial', 'full')]
WITHIN = 25


def runs(path, repeats):
    """{(dataset, setting, target): [(curve, final)]} of a pack, repeats in `repeats` only."""
    out = {}
    for r, s in pack(path):
        rep = int(r['cell'].rsplit('-r', 1)[1])
        if rep not in repeats:
            continue
        key = (s['dataset'], start(s), s['target'])
        out.setdefault(key, []).append((np.array(r['reward_of_mean'], float), r['final_reward']))
    return out


def draws(targets):
    rng = np.random.default_rng(SEED)
    return rng.integers(0, len(targets), size=(RESAMPLES, len(targets)))


class Setting:
    """Per-target sums of one setting's runs: mean curves and final rewards over any resample."""

    def __init__(self, data, dataset, setting, targets):
        by_t = [data[(dataset, setting, t)] for t in targets]
        self.n = np.array([len(x) for x in by_t], float)
        self.curve = np.array([sum(c for c, _ in x) for x in by_t])
        self.final = np.array([sum(f for _, f in x) for x in by_t])

    def mean_final(self, w):
        return (w @ self.final) / (w @ self.n)

    def mean_curve(self, w):
        return (w @ self.curve) / (w @ self.n)[..., None]


def first_at(curves, level):
    """First iteration at which each mean curve reaches `level` (ITERATIONS when never)."""
    hit = curves >= level[..., None]
    return np.where(hit.any(-1), hit.argmax(-1), ITERATIONS)


def it95(curves, finals):
    start = curves[..., 0]
    level = start + 0.95 * (finals - start)
    return np.where(finals <= start, 0, first_at(curves, level))


def pct(x, q):
    """Percentiles over the resamples (entry 0 is the data itself)."""
    return np.percentile(x[1:], q)


def ci(x):
    """The figure on the data and its 95 % interval."""
    lo, hi = pct(x, [2.5, 97.5])
    return '%s [%s, %s]' % (num(x[0]), num(lo), num(hi))


def main():
    cma = runs('docs/results/cmaes/large/results.jsonl.gz', REPEATS)
    reps2 = runs('docs/results/paper/large/results.jsonl.gz', REPEATS)
    reps5 = runs('docs/results/paper/large/results.jsonl.gz', range(5))
    targets = sorted({t for (_, _, t) in cma})
    datasets = sorted({d for (d, _, _) in cma})
    idx = draws(targets)
    # resample 0 is the data itself: weights all 1
    weights = np.zeros((RESAMPLES + 1, len(targets)))
    weights[0] = 1
    for i, row in enumerate(idx):
        weights[i + 1] = np.bincount(row, minlength=len(targets))
    svg_dir = sys.argv[2] if len(sys.argv) > 2 and sys.argv[1] == '--svg' else None
    goal_rows, table_rows, claim_rows = [], [], []
    for ds in datasets:
        s = {(lrn, st): Setting(d, ds, st, targets)
             for lrn, d in (('cma', cma), ('reps', reps2), ('reps5', reps5)) for st in SETTINGS}
        fin = {k: v.mean_final(weights) for k, v in s.items()}
        cur = {k: v.mean_curve(weights) for k, v in s.items()}
        for st in SETTINGS:
            d = fin[('cma', st)] - fin[('reps', st)]
            table_rows.append([ds, name(*st), ci(fin[('reps5', st)]), ci(fin[('reps', st)]),
                               ci(fin[('cma', st)]), ci(d),
                               '%d' % it95(cur[('reps', st)][0], fin[('reps', st)][0]),
                               '%d' % it95(cur[('cma', st)][0], fin[('cma', st)][0])])
        # goals: full + CMA-ES reaches REPS full's final mean reward in <= 40 % of its rollouts
        # (iterations, at the same samples per iteration), and ends at least as high; the baseline
        # with CMA-ES ends above REPS's
        for k in (1, 2, 9):
            st = ('full', k)
            at = first_at(cur[('cma', st)], fin[('reps', st)])
            share = at / ITERATIONS
            d = fin[('cma', st)] - fin[('reps', st)]
            goal_rows.append([ds, name(*st) + ': CMA-ES reaches REPS\'s final reward', '%d of 200 (%.0f %%) [%.0f, %.0f] %%'
                              % (at[0], 100 * share[0], *pct(100 * share, [2.5, 97.5])),
                              'holds' if pct(share, 97.5) <= 0.4 else
                              ('holds on the data, not over the interval' if share[0] <= 0.4 else 'does not hold')])
            goal_rows.append([ds, name(*st) + ': CMA-ES ends at least as high', ci(d),
                              'holds' if pct(d, 2.5) >= 0 else
                              ('holds on the data, not over the interval' if d[0] >= 0 else 'does not hold')])
        d = fin[('cma', BASELINE)] - fin[('reps', BASELINE)]
        goal_rows.append([ds, 'baseline: CMA-ES ends above REPS', ci(d),
                          'holds' if pct(d, 2.5) > 0 else
                          ('holds on the data, not over the interval' if d[0] > 0 else 'does not hold')])
        # the paper's claims, read with CMA-ES
        base = fin[('cma', BASELINE)]
        for k in (1, 2, 9):
            for init in ('partial', 'full'):
                d = fin[('cma', (init, k))] - base
                claim_rows.append([ds, '%s ends above the baseline' % name(init, k), ci(d),
                                   'holds' if pct(d, 2.5) > 0 else
                                   ('does not hold' if pct(d, 97.5) < 0 else 'mixed')])
        for k in (1, 2, 9):
            st = ('full', k)
            t = it95(cur[('cma', st)], fin[('cma', st)])
            claim_rows.append([ds, '%s reaches its maximum within %d iterations (it95, mean curve)'
                               % (name(*st), WITHIN), '%d [%.0f, %.0f]' % (t[0], *pct(t, [2.5, 97.5])),
                               'holds' if pct(t, 97.5) <= WITHIN else
                               ('does not hold' if pct(t, 2.5) > WITHIN else 'mixed')])
        for k in (1, 2, 9):
            d = fin[('cma', ('full', k))] - fin[('cma', ('partial', k))]
            claim_rows.append([ds, 'k=%d: full ends above partial' % k, ci(d),
                               'holds' if pct(d, 2.5) > 0 else
                               ('does not hold' if pct(d, 97.5) < 0 else 'mixed')])
        # samples saved, mean-curve reading: iterations for a setting's mean curve to reach the
        # baseline's final mean reward, against the baseline's own it95
        for k in (2, 9):
            for init in ('partial', 'full'):
                at = first_at(cur[('cma', (init, k))], base)
                b = it95(cur[('cma', BASELINE)], base)
                saved = 1 - at / np.maximum(b, 1)
                claim_rows.append([ds, '%s: iterations to the baseline\'s final reward, '
                                   'against the baseline\'s it95 (saved)' % name(init, k),
                                   '%d vs %d: %s [%s, %s]' % (at[0], b[0], num(saved[0], 2),
                                                              num(pct(saved, 2.5), 2),
                                                              num(pct(saved, 97.5), 2)),
                                   'reported'])
        if svg_dir:
            write_svg('%s/cmaes-curves-%s.svg' % (svg_dir, ds), ds,
                      [(lrn, st, cur[(lrn, st)][0]) for lrn in ('reps', 'cma')
                       for st in (BASELINE, ('partial', 2), ('full', 2), ('full', 9))])
    print('Final reward (mean over targets and repeats) [95 % interval], REPS (the protocol\'s, 5 '
          'and the same 2 repeats) and CMA-ES (2 repeats); it95 on the mean curve:\n')
    print_table(['dataset', 'setting', 'REPS, 5 repeats', 'REPS, repeats 0-1', 'CMA-ES',
                 'CMA-ES − REPS (paired)', 'it95 REPS', 'it95 CMA-ES'], table_rows)
    print('\nThe goals of the CMA-ES learner on the pusher:\n')
    print_table(['dataset', 'goal', 'figure [95 % interval]', 'verdict'], goal_rows)
    print('\nThe paper\'s claims, read with CMA-ES as the learner:\n')
    print_table(['dataset', 'claim', 'figure [95 % interval]', 'verdict'], claim_rows)


COLORS = {BASELINE: '#555555', ('partial', 2): '#1f77b4', ('full', 2): '#d62728',
          ('full', 9): '#2ca02c'}


def write_svg(path, ds, series):
    """Mean curves (reward of the mean per iteration): REPS dashed, CMA-ES solid."""
    w, h, left, right, top, bottom = 900, 520, 70, 230, 40, 50
    ys = np.concatenate([c for _, _, c in series])
    lo, hi = float(pct(ys, 2)), float(ys.max())
    lo, hi = lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)
    x = lambda i: left + (w - left - right) * i / (ITERATIONS - 1)
    y = lambda v: top + (h - top - bottom) * (hi - min(max(v, lo), hi)) / (hi - lo)
    out = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" '
           'font-size="13">' % (w, h), '<rect width="100%" height="100%" fill="white"/>',
           '<text x="%d" y="24" font-size="15">Dataset %s: mean reward of the search mean over 10 '
           'targets x 2 repeats (REPS dashed, CMA-ES solid)</text>' % (left, ds)]
    for t in np.linspace(lo, hi, 6):
        out.append('<line x1="%d" x2="%d" y1="%.2f" y2="%.2f" stroke="#ddd"/>' % (left, w - right, y(t), y(t)))
        out.append('<text x="%d" y="%.2f" text-anchor="end">%.2f</text>' % (left - 6, y(t) + 4, t))
    for i in range(0, ITERATIONS + 1, 25):
        xi = x(min(i, ITERATIONS - 1))
        out.append('<text x="%.2f" y="%d" text-anchor="middle">%d</text>' % (xi, h - bottom + 18, i))
    out.append('<text x="%d" y="%d" text-anchor="middle">iteration</text>' % ((left + w - right) / 2, h - 10))
    for n, (lrn, st, c) in enumerate(series):
        pts = ' '.join('%.3f,%.3f' % (x(i), y(v)) for i, v in enumerate(c))
        dash = ' stroke-dasharray="6,4"' if lrn == 'reps' else ''
        out.append('<polyline fill="none" stroke="%s" stroke-width="1.8"%s points="%s"/>'
                   % (COLORS[st], dash, pts))
        ly = top + 20 + 22 * n
        out.append('<line x1="%d" x2="%d" y1="%d" y2="%d" stroke="%s" stroke-width="2"%s/>'
                   % (w - right + 12, w - right + 42, ly, ly, COLORS[st], dash))
        out.append('<text x="%d" y="%d">%s, %s</text>' % (w - right + 48, ly + 4,
                                                           'REPS' if lrn == 'reps' else 'CMA-ES',
                                                           name(*st)))
    out.append('</svg>')
    with open(path, 'w') as f:
        f.write('\n'.join(out) + '\n')


main()
