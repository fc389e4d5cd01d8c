# Every claim of the paper's evaluation and discussion that the committed data can test, each with
# the figure Reprise measures for it, a 95 % interval and a verdict; then "samples saved" in three
# readings; then the verdicts that rest on the baseline at its sigma_r = 0.25, 0.5, 1 and 2 rad and
# the three readings at sigma_r = 1 (a sensitivity study); then the metrics of Figure 5's claim
# (docs/results/shape-metrics.md) per setting.
#   python3 docs/results/claims.py   (from the repository's root; numpy)
#
# Data: the protocol fixed before the results, 200 iterations and the baseline's sigma_r = 0.5 rad:
# docs/results/paper/large (Figure 2: 10 targets x 5 repeats per setting) and
# docs/results/paper/small-200-r2 (Figures 3 and 4: targets 2, 4, 9, every source set of N = 1 and
# N = 2 skills, 2 repeats, each with its own baseline). The sensitivity study takes the 100 baseline
# cells of each docs/results/sensitivity/sigma-S beside paper/large's 600 transfer cells.
#
# Intervals: 95 % percentile intervals of a cluster bootstrap over targets (as goals-ci.py): 10 000
# resamples of the targets with replacement, each drawn target bringing all its runs (repeats, and
# on the small libraries all its source sets); every figure of one resample is computed on the same
# draw, so a difference of two settings is resampled jointly. Seeded: the same output on every run.
# A resample is a vector of counts per target, so every mean over runs is a weighted sum of
# per-target sums (the same figures as regrouping the runs, and fast).
import glob
import gzip
import json

import numpy as np
from common import name, num, pack, print_table, records, start

RESAMPLES = 10_000
SEED = 65799662
ITERATIONS = 200        # the protocol's budget
TOL = 0.02              # "the same reward": a difference inside +-0.02 (issue 8's tolerance)
WITHIN = 25             # "within latest 25 iterations"
ABOUT_60 = (40, 80)     # "about 60 iterations": 60 +- 20 (the paper plots 80 iterations)
ALMOST_PERFECT = 0.95   # "almost perfect initialisation": the start covers 95 % of the way to the best final
LARGE_KS = (1, 2, 9)
INITS = ('partial', 'full')
# A setting of the large library: its (init, k), as settings.csv types it (common.start), k None
# for the baseline.
BASELINE = ('baseline', None)


# ---------------------------------------------------------------------------------------------
# Runs, grouped by target
# ---------------------------------------------------------------------------------------------

class Group:
    """The runs of one setting, by target (in the order `targets`): per-target sums of everything a
    figure averages over runs. `level` maps a target to its baseline level (the mean final reward of
    that target's baseline runs) for the iterations-to-level figures."""

    def __init__(self, by_target, targets, level=None):
        self.targets = targets
        self.n = np.array([len(by_target[t]) for t in targets], float)
        curves = [np.array([c for c, _ in by_target[t]]) for t in targets]
        finals = [np.array([f for _, f in by_target[t]]) for t in targets]
        self.curve = np.array([c.sum(0) for c in curves])            # (T, 200)
        self.final = np.array([f.sum() for f in finals])
        self.final2 = np.array([(f * f).sum() for f in finals])
        self.start = np.array([c[:, 0].sum() for c in curves])
        self.it95 = np.array([sum(it95_run(c, f) for c, f in by_target[t]) for t in targets])
        if level is not None:
            # Iterations to the target's baseline level per run: an event at the first iteration
            # whose reward of the mean is at or above it, censored at 200 when never.
            self.events = np.zeros((len(targets), ITERATIONS))
            self.censored = np.zeros(len(targets))
            self.below = np.array([sum(f < level[t] for _, f in by_target[t]) for t in targets],
                                  float)
            for i, t in enumerate(targets):
                for c, _ in by_target[t]:
                    hit = np.nonzero(c >= level[t])[0]
                    if hit.size:
                        self.events[i, hit[0]] += 1
                    else:
                        self.censored[i] += 1

    def mean_final(self, w):
        return w @ self.final / (w @ self.n)

    def std_final(self, w):
        """Population std of the final reward over the runs (as summary.csv)."""
        m = self.mean_final(w)
        return np.sqrt(np.maximum(w @ self.final2 / (w @ self.n) - m * m, 0))

    def mean_start(self, w):
        return w @ self.start / (w @ self.n)

    def mean_it95(self, w):
        return w @ self.it95 / (w @ self.n)

    def mean_curve(self, w):
        return (w @ self.curve) / (w @ self.n)[:, None]

    def curve_it95(self, w):
        """it95 of the mean curve (summary.csv's curve_it95): the first iteration at which the mean
        curve closes 95 % of its improvement from its start to the mean final reward."""
        c, f = self.mean_curve(w), self.mean_final(w)
        i = first_at(c, c[:, 0] + 0.95 * (f - c[:, 0]))
        return np.where(f <= c[:, 0], 0, i)

    def below_share(self, w):
        """Share of the runs whose final reward ends below their target's baseline level."""
        return w @ self.below / (w @ self.n)

    def reach_share(self, w):
        """Share of the runs reaching their target's baseline level within the budget."""
        return 1 - w @ self.censored / (w @ self.n)

    def km_median(self, w):
        """Kaplan-Meier median of the iterations to the target's baseline level, a run that never
        reaches it censored at the budget: the first iteration t at which the estimated share of
        runs not yet at the level, prod_{s<=t} (1 - events_s / at_risk_s), falls to 0.5 or below;
        inf when it never does within the budget (fewer than half reach the level)."""
        e = w @ self.events                                           # (R, 200)
        # at risk at t: runs neither at the level before t nor censored before t (every censoring
        # here is at the end of the budget, after every event)
        at_risk = (w @ self.n)[:, None] - np.cumsum(e, 1) + e
        surv = np.cumprod(1 - np.divide(e, at_risk, out=np.zeros_like(e), where=at_risk > 0), 1)
        med = first_at(surv <= 0.5, 0.5).astype(float)
        med[med >= ITERATIONS] = np.inf
        return med


def it95_run(curve, final):
    """A run's it95 (summary.csv's it95): the first iteration closing 95 % of its improvement, 0 when
    the run got worse, the budget when never."""
    if final <= curve[0]:
        return 0
    hit = np.nonzero(curve >= curve[0] + 0.95 * (final - curve[0]))[0]
    return int(hit[0]) if hit.size else len(curve)


def first_at(curves, level):
    """Per row, the first index at which `curves` is at or above `level`, the row's length when
    never (a boolean array reads as 0/1 against level 0.5)."""
    level = np.broadcast_to(np.asarray(level, float), curves.shape[:1])
    hit = curves >= level[:, None]
    return np.where(hit.any(1), hit.argmax(1), curves.shape[1])


def by_target(recs, keep, key):
    """{key(setup): {target: [(curve, final), ...]}} of the records `keep` accepts."""
    out = {}
    for r, fp in recs:
        if keep(fp):
            out.setdefault(key(fp), {}).setdefault(fp['target'], []).append(
                (np.array(r['reward_of_mean']), r['final_reward']))
    return out


def levels(base):
    """{target: the mean final reward of its baseline runs}."""
    return {t: np.mean([f for _, f in rs]) for t, rs in base.items()}


def large_groups(recs, base_recs=None, targets=None):
    """{(dataset, setting): Group} of the large library, a setting (init, k). The baseline from
    `base_recs` when given (the sensitivity study)."""
    raw = by_target(recs, lambda fp: fp['init'] != 'baseline',
                    lambda fp: (fp['dataset'], start(fp)))
    raw.update(by_target(base_recs or recs, lambda fp: fp['init'] == 'baseline',
                         lambda fp: (fp['dataset'], start(fp))))
    groups = {}
    for d in 'AB':
        ts = targets or sorted(raw[(d, BASELINE)])
        lv = levels(raw[(d, BASELINE)])
        for (dd, setting), bt in raw.items():
            if dd == d:
                groups[(d, setting)] = Group(bt, ts, lv)
    return groups


def small_groups():
    """{(dataset, N, init): Group} of the small libraries (N = k = 1, 2; every source set of that
    size and both repeats nested in the target), init 'partial', 'full' or 'baseline' (each source
    set's own baseline)."""
    lines = (l for p in sorted(glob.glob('docs/results/paper/small-200-r2/*/results.jsonl.gz'))
             for l in gzip.open(p, 'rt'))
    recs = [(r, fp) for r, fp in records(lines) if len(fp['library']) <= 2]
    assert {fp['iterations'] for _, fp in recs} == {ITERATIONS}
    raw = by_target(recs, lambda fp: True,
                    lambda fp: (fp['dataset'], len(fp['library']), fp['init']))
    return {key: Group(bt, sorted(bt)) for key, bt in raw.items()}


# ---------------------------------------------------------------------------------------------
# The bootstrap
# ---------------------------------------------------------------------------------------------

def weights(n_targets, rng):
    """Row 0: every target once (the point estimate); rows 1..: the resamples' counts per target."""
    draws = rng.integers(0, n_targets, size=(RESAMPLES, n_targets))
    counts = np.stack([np.bincount(d, minlength=n_targets) for d in draws]).astype(float)
    return np.vstack([np.ones(n_targets), counts])


def est(x):
    """(point, lo, hi) of a figure computed on all weight rows: row 0 and the 2.5/97.5 percentiles
    of the rest."""
    x = np.asarray(x, float)
    lo, hi = np.percentile(x[1:], [2.5, 97.5])
    return x[0], lo, hi


def fmt(e, digits=3, pct=False, signed=False):
    """`point [lo, hi]`."""
    def one(x):
        if np.isinf(x):
            return '> %d' % ITERATIONS if x > 0 else '< −%d' % ITERATIONS
        if pct:
            return num(100 * x, 1) + ' %'
        s = num(x, digits)
        return ('+' + s) if signed and x >= 0 else s
    return '%s [%s, %s]' % tuple(one(x) for x in e)


def undecided_verdict(n_hold, n_point, n):
    """For a claim none of whose parts the intervals contradict: holds when every part holds with
    its interval, does not hold when not even a point estimate agrees, mixed otherwise."""
    return 'holds' if n_hold == n else 'does not hold' if n_point == 0 else 'mixed'


def above(e, thr):
    return e[1] > thr


def below(e, thr):
    return e[2] < thr


def inside(e, lo, hi):
    return e[1] >= lo and e[2] <= hi


def verdict(n_hold, n_fail, n):
    """holds: every part holds with its interval; does not hold: none does (or the claim's
    predicted pattern is contradicted); mixed otherwise."""
    if n_hold == n:
        return 'holds'
    if n_hold == 0:
        return 'does not hold'
    return 'mixed'


# ---------------------------------------------------------------------------------------------
# Data
# ---------------------------------------------------------------------------------------------

rng = np.random.default_rng(SEED)
large_recs = pack('docs/results/paper/large/results.jsonl.gz')
assert {fp['iterations'] for _, fp in large_recs} == {ITERATIONS}
L = large_groups(large_recs)
TARGETS = L[('A', BASELINE)].targets
W = weights(len(TARGETS), rng)
small = small_groups()
SMALL_TARGETS = small[('A', 1, 'partial')].targets
W3 = weights(len(SMALL_TARGETS), rng)
# The large library on the small preset's targets (for "as with the large library").
L3 = large_groups(large_recs, targets=SMALL_TARGETS)
sigma1_recs = pack('docs/results/sensitivity/sigma-1/results.jsonl.gz')
assert all(fp['init'] == 'baseline' and fp.get('baseline_spread') == 1.0 for _, fp in sigma1_recs)
S1 = large_groups(large_recs, base_recs=sigma1_recs)
# The sensitivity study: {sigma_r: groups}, the protocol's 0.5 being paper/large's own baseline.
SIGMA_R = {0.5: L, 1.0: S1}
for _sigma in (0.25, 2.0):
    _recs = pack('docs/results/sensitivity/sigma-%g/results.jsonl.gz' % _sigma)
    assert all(fp['init'] == 'baseline' and fp.get('baseline_spread') == _sigma for _, fp in _recs)
    SIGMA_R[_sigma] = large_groups(large_recs, base_recs=_recs)

TRANSFERS = [(i, k) for k in LARGE_KS for i in INITS]


# ---------------------------------------------------------------------------------------------
# The figures of the claims, one function each
# ---------------------------------------------------------------------------------------------

def final_minus(g, d, a, b, w=W):
    """Mean final reward of setting a minus that of setting b (dataset d)."""
    return est(g[(d, a)].mean_final(w) - g[(d, b)].mean_final(w))


def start_minus(g, d, a, b, w=W):
    """Mean start reward (reward of the initial mean) of a minus that of b."""
    return est(g[(d, a)].mean_start(w) - g[(d, b)].mean_start(w))


def claim_asymptote():
    """Both transfers reach a higher asymptote than the baseline except full k=1 on B: final(setting)
    - final(baseline) > 0 with its interval for the 11 other settings; full k=1 on B not above."""
    parts, bad = [], []
    for d in 'AB':
        for s in TRANSFERS:
            e = final_minus(L, d, s, BASELINE)
            exempt = (d, s) == ('B', ('full', 1))
            parts.append((exempt, above(e, 0), e))
            if not exempt and not above(e, 0):
                bad.append('%s %s %s' % (d, name(*s), fmt(e, signed=True)))
    ex = [e for x, _, e in parts if x][0]
    n_ok = sum(ok for x, ok, _ in parts if not x)
    fig = ('final − baseline final above 0 in %d of 11 settings; the exception, full k=1 on B: %s'
           % (n_ok, fmt(ex, signed=True)))
    # "almost all" holds when the 11 settings the paper does not except are above; the named
    # exception is reported, not required
    why = ('all 11 above%s' % ('; the named exception does not occur: full k=1 on B is above too'
                               if above(ex, 0) else ', and full k=1 on B not')
           if n_ok == 11 else 'not above: ' + '; '.join(bad))
    return fig, ('holds' if n_ok == 11 else 'mixed' if n_ok >= 9 else 'does not hold'), why


def claim_full_within_25():
    """ALL full transfers (k = 1, 2, 9) reach their maximum within 25 iterations: the mean curve's
    it95 and the mean per-run it95, each <= 25 with its interval."""
    cells, n_ok, fails = [], 0, []
    for d in 'AB':
        for k in LARGE_KS:
            g = L[(d, ('full', k))]
            c, r = est(g.curve_it95(W)), est(g.mean_it95(W))
            ok = c[2] <= WITHIN and r[2] <= WITHIN
            n_ok += ok
            cells.append('%s k=%d: %s / %s' % (d, k, fmt(c, 0), fmt(r, 1)))
            if not ok:
                fails.append('%s k=%d' % (d, k))
    return ('it95 of the mean curve / mean per-run it95: ' + '; '.join(cells),
            verdict(n_ok, 0, 6), '%d of 6 within 25 (both readings, upper bound); not: %s'
            % (n_ok, ', '.join(fails) or 'none'))


def claim_full_fastest():
    """Full transfers converge fastest (highest slope): at each k, full's mean-curve it95 below
    partial's and the baseline's (differences with their intervals)."""
    cells, n_ok = [], 0
    for d in 'AB':
        for k in LARGE_KS:
            f = L[(d, ('full', k))].curve_it95(W)
            dp = est(f - L[(d, ('partial', k))].curve_it95(W))
            db = est(f - L[(d, BASELINE)].curve_it95(W))
            n_ok += below(dp, 0) and below(db, 0)
            cells.append('%s k=%d: %s / %s' % (d, k, fmt(dp, 0, signed=True),
                                                fmt(db, 0, signed=True)))
    return ('full − partial / full − baseline, it95 of the mean curve: ' + '; '.join(cells),
            verdict(n_ok, 0, 6), '%d of 6 settings faster than both (interval below 0)' % n_ok)


def claim_partial_beats_full_k1():
    """Partial outperforms full at k = 1: final(partial k=1) - final(full k=1) > 0."""
    es = {d: final_minus(L, d, ('partial', 1), ('full', 1)) for d in 'AB'}
    n = sum(above(e, 0) for e in es.values())
    return ('partial − full final: A %s; B %s' % (fmt(es['A'], signed=True), fmt(es['B'], signed=True)),
            verdict(n, 0, 2), 'above 0 on %d of 2 datasets' % n)


def claim_convergence_60():
    """Partial transfer converges in about 60 iterations, about as the baseline: the mean-curve
    it95 of partial (each k) and of the baseline inside 40-80."""
    cells, n_ok, n_p, n_b = [], 0, 0, 0
    for d in 'AB':
        b = est(L[(d, BASELINE)].curve_it95(W))
        ok_b = inside(b, *ABOUT_60)
        n_b += ok_b
        ps = []
        for k in LARGE_KS:
            p = est(L[(d, ('partial', k))].curve_it95(W))
            n_p += inside(p, *ABOUT_60)
            n_ok += inside(p, *ABOUT_60) and ok_b
            ps.append('k=%d %s' % (k, fmt(p, 0)))
        cells.append('%s baseline %s, partial %s' % (d, fmt(b, 0), ', '.join(ps)))
    return ('it95 of the mean curve: ' + '; '.join(cells), verdict(n_ok, 0, 6),
            'partial in 40-80 in %d of 6, the baseline in %d of 2 (its mean curve is at 95 %% of '
            'its improvement by iteration %s)' % (n_p, n_b, ' and '.join(
                str(L[(d, BASELINE)].curve_it95(W[:1])[0]) for d in 'AB')))


def claim_all_converge_60():
    """All settings converge latest around iteration 60: the largest mean-curve it95 over the seven
    settings of a dataset <= 80."""
    cells, n_ok = [], 0
    for d in 'AB':
        its = {s: L[(d, s)].curve_it95(W) for s in [BASELINE] + TRANSFERS}
        worst = max(its, key=lambda s: its[s][0])
        e = est(np.max(np.stack(list(its.values())), 0))
        n_ok += e[2] <= ABOUT_60[1]
        cells.append('%s %s (%s)' % (d, fmt(e, 0), name(*worst)))
    return ('largest it95 of the mean curve (its setting): ' + '; '.join(cells),
            verdict(n_ok, 0, 2), '%d of 2 datasets with every setting converged by 80' % n_ok)


def claim_same_start():
    """Both transfers yield the same initial reward (the reward of the mean only): start(partial k)
    - start(full k) inside +-0.02 for every k."""
    cells, n_ok = [], 0
    for d in 'AB':
        for k in LARGE_KS:
            e = start_minus(L, d, ('partial', k), ('full', k))
            n_ok += inside(e, -TOL, TOL)
            cells.append('%s k=%d %s' % (d, k, num(e[0], 4)))
    return ('partial − full start: ' + '; '.join(cells), verdict(n_ok, 0, 6),
            'identical in %d of 6 (one mean, one deterministic rollout)' % n_ok
            if n_ok == 6 else '%d of 6 within ±0.02' % n_ok)


def claim_baseline_lowest_start():
    """The random initialisation starts lowest: the baseline's start below every transfer's start
    (the closest transfer's start minus the baseline's, > 0)."""
    cells, n_ok, n_pt = [], 0, 0
    for d in 'AB':
        starts = {s: L[(d, s)].mean_start(W) for s in TRANSFERS}
        low = min(starts, key=lambda s: starts[s][0])
        gap = np.min(np.stack(list(starts.values())), 0) - L[(d, BASELINE)].mean_start(W)
        e = est(gap)
        n_ok += above(e, 0)
        n_pt += e[0] > 0
        cells.append('%s %s (%s)' % (d, fmt(e, signed=True), name(*low)))
    return ('lowest transfer start − baseline start (that transfer): ' + '; '.join(cells),
            undecided_verdict(n_ok, n_pt, 2),
            'the baseline lowest, with its interval, on %d of 2 datasets, by the point estimate '
            'on %d' % (n_ok, n_pt))


def claim_baseline_most_varied():
    """The random initialisation has the highest variation of the learned results: the std over runs
    of the final reward of the baseline above every transfer's (the baseline's std minus the
    largest transfer std, > 0)."""
    cells, n_ok, n_pt = [], 0, 0
    for d in 'AB':
        stds = {s: L[(d, s)].std_final(W) for s in TRANSFERS}
        top = max(stds, key=lambda s: stds[s][0])
        e = est(L[(d, BASELINE)].std_final(W) - np.max(np.stack(list(stds.values())), 0))
        n_ok += above(e, 0)
        n_pt += e[0] > 0
        cells.append('%s baseline %s, largest transfer %s (%s), difference %s' % (
            d, num(L[(d, BASELINE)].std_final(W)[0]), num(stds[top][0]), name(*top),
            fmt(e, signed=True)))
    return ('std of the final reward over runs: ' + '; '.join(cells),
            undecided_verdict(n_ok, n_pt, 2),
            'the baseline most varied, with its interval, on %d of 2 datasets, by the point '
            'estimate on %d' % (n_ok, n_pt))


def claim_full_equals_partial():
    """For k > 1, full reaches the same final reward as partial: final(full) - final(partial)
    inside +-0.02 (and, the weaker reading, not below -0.02)."""
    cells, same, not_worse = [], 0, 0
    for d in 'AB':
        for k in (2, 9):
            e = final_minus(L, d, ('full', k), ('partial', k))
            same += inside(e, -TOL, TOL)
            not_worse += e[1] >= -TOL
            cells.append('%s k=%d %s' % (d, k, fmt(e, signed=True)))
    v = 'holds' if same == 4 else 'mixed' if not_worse >= 2 else 'does not hold'
    return ('full − partial final: ' + '; '.join(cells), v,
            'the same (±0.02) in %d of 4; full not worse by more than 0.02 in %d of 4'
            % (same, not_worse))


def claim_partial_beats_baseline():
    """Partial outperforms the baseline in final reward and start for ALL k: both differences > 0."""
    cells, n_ok, n_f, n_s = [], 0, 0, 0
    for d in 'AB':
        for k in LARGE_KS:
            f = final_minus(L, d, ('partial', k), BASELINE)
            s = start_minus(L, d, ('partial', k), BASELINE)
            n_ok += above(f, 0) and above(s, 0)
            n_f += above(f, 0)
            n_s += above(s, 0)
            cells.append('%s k=%d %s / %s' % (d, k, fmt(f, signed=True), fmt(s, 2, signed=True)))
    return ('partial − baseline, final / start: ' + '; '.join(cells), verdict(n_ok, 0, 6),
            '%d of 6 above in both: final above in %d of 6, start in %d of 6 (k=9\'s mean of all '
            'nine skills starts about as low as the baseline)' % (n_ok, n_f, n_s))


def claim_k2_almost_perfect():
    """It happens that k = 2 gives an almost perfect initialisation: the targets on which k=2's start
    (the reward of its initial mean, one per target) already covers at least 95 % of the way from
    the baseline's start to the best mean final reward any of the seven settings reaches on that
    target; beside it the same count for k=1 and k=9, and k=2's share of the way over all targets
    with its interval. Holds when it happens on at least one target of each dataset."""
    cells, n_ok = [], 0
    for d in 'AB':
        best = np.max(np.stack([L[(d, s)].final / L[(d, s)].n for s in [BASELINE] + TRANSFERS]), 0)
        base = L[(d, BASELINE)]
        b0 = base.start / base.n
        way = {k: (L[(d, ('partial', k))].start / L[(d, ('partial', k))].n - b0)
               / (best - b0) for k in LARGE_KS}
        hits = {k: int((way[k] >= ALMOST_PERFECT).sum()) for k in LARGE_KS}
        # the share of the way over a resample's targets: pooled over its (weighted) targets
        start2 = L[(d, ('partial', 2))].start / L[(d, ('partial', 2))].n
        pooled = est((W @ (start2 - b0)) / (W @ (best - b0)))
        n_ok += hits[2] >= 1
        cells.append('%s k=2 on %d of %d targets (k=1 %d, k=9 %d), share of the way %s' % (
            d, hits[2], len(TARGETS), hits[1], hits[9], fmt(pooled, pct=True)))
    return ('targets whose start covers ≥ 95 % of the way from the baseline\'s start to the best '
            'final: ' + '; '.join(cells), verdict(n_ok, 0, 2),
            'it happens for k=2 on %d of 2 datasets (k=1, the closest skill, is nearer)' % n_ok)


def claim_k9_beats_k2():
    """Often k = n yields a better final reward than k = 2: the share of targets on which k=9's mean
    final is above k=2's (per transfer), with the mean difference; 'often' read as at least 3 of 10
    targets."""
    cells, n_ok = [], 0
    for d in 'AB':
        for i in INITS:
            a, b = L[(d, (i, 9))], L[(d, (i, 2))]
            per = a.final / a.n > b.final / b.n
            diff = final_minus(L, d, (i, 9), (i, 2))
            n_ok += per.sum() >= 3
            cells.append('%s %s %d of %d, %s' % (d, i, per.sum(), len(per), fmt(diff, signed=True)))
    return ('targets with k=9 final above k=2, and k=9 − k=2 final: ' + '; '.join(cells),
            verdict(n_ok, 0, 4), 'k=9 better on at least 3 targets in %d of 4' % n_ok)


def claim_full_k1_fails_b():
    """Full transfer with k = 1 does not always transfer well, especially on B (Discussion): the
    share of full k=1 runs ending below their target's baseline level, on B above A's."""
    below_share = {d: L[(d, ('full', 1))].below_share(W) for d in 'AB'}
    e = est(below_share['B'] - below_share['A'])
    ok = e[1] > 0
    return ('share of full k=1 runs ending below their target\'s baseline level: A %s, B %s; B − A %s'
            % (fmt(est(below_share['A']), pct=True), fmt(est(below_share['B']), pct=True),
               fmt(e, pct=True)),
            'holds' if ok else 'does not hold',
            'B\'s share above A\'s' if ok else 'B\'s share not above A\'s')


def small_final_minus(d, n, a, b):
    return est(small[(d, n, a)].mean_final(W3) - small[(d, n, b)].mean_final(W3))


def claim_small_partial_highest():
    """Small library: partial yields the highest asymptote in almost all settings: partial's final
    minus the better of full's and the own baseline's, > 0 (4 settings: A, B x N = 1, 2)."""
    cells, n_ok = [], 0
    for d in 'AB':
        for n in (1, 2):
            p = small[(d, n, 'partial')].mean_final(W3)
            other = np.maximum(small[(d, n, 'full')].mean_final(W3),
                               small[(d, n, 'baseline')].mean_final(W3))
            e = est(p - other)
            n_ok += above(e, 0)
            cells.append('%s N=%d %s' % (d, n, fmt(e, signed=True)))
    return ('partial − best other final: ' + '; '.join(cells),
            'holds' if n_ok >= 3 else 'mixed' if n_ok else 'does not hold',
            'partial highest in %d of 4' % n_ok)


def claim_small_partial_beats_baseline():
    """Small library: partial always clearly outperforms the baseline: partial - own baseline final
    > 0 in all 4 settings."""
    cells, n_ok, n_bad = [], 0, 0
    for d in 'AB':
        for n in (1, 2):
            e = small_final_minus(d, n, 'partial', 'baseline')
            n_ok += above(e, 0)
            n_bad += below(e, 0)
            cells.append('%s N=%d %s' % (d, n, fmt(e, signed=True)))
    return ('partial − own baseline final: ' + '; '.join(cells), verdict(n_ok, n_bad, 4),
            'above in %d of 4, below in %d' % (n_ok, n_bad))


def claim_small_full_only_a2():
    """Small library: full excels only on A with k = 2; elsewhere even the baseline is higher: full -
    own baseline final > 0 on A N=2, and not above 0 in the other three."""
    cells, pattern = [], 0
    for d in 'AB':
        for n in (1, 2):
            e = small_final_minus(d, n, 'full', 'baseline')
            want = (d, n) == ('A', 2)
            pattern += above(e, 0) if want else not above(e, 0)
            cells.append('%s N=%d %s' % (d, n, fmt(e, signed=True)))
    return ('full − own baseline final: ' + '; '.join(cells), verdict(pattern, 0, 4),
            '%d of 4 settings as predicted' % pattern)


def claim_small_full_fastest():
    """Small library: full still has the shortest slope: full's mean-curve it95 below partial's and
    the own baseline's (4 settings)."""
    cells, n_ok = [], 0
    for d in 'AB':
        for n in (1, 2):
            f = small[(d, n, 'full')].curve_it95(W3)
            dp = est(f - small[(d, n, 'partial')].curve_it95(W3))
            db = est(f - small[(d, n, 'baseline')].curve_it95(W3))
            n_ok += below(dp, 0) and below(db, 0)
            cells.append('%s N=%d %s / %s' % (d, n, fmt(dp, 0, signed=True), fmt(db, 0, signed=True)))
    return ('full − partial / full − baseline, it95 of the mean curve: ' + '; '.join(cells),
            verdict(n_ok, 0, 4), 'faster than both in %d of 4' % n_ok)


def claim_small_partial_as_large():
    """Partial is as good with a small library as with the large one (Fig. 3 caption; 'invariant
    regarding the amount of library skills', Fig. 4): small N=k partial final minus the large
    library's partial k final on the same targets (2, 4, 9), not below -0.02."""
    cells, n_ok = [], 0
    for d in 'AB':
        for n in (1, 2):
            e = est(small[(d, n, 'partial')].mean_final(W3)
                    - L3[(d, ('partial', n))].mean_final(W3))
            n_ok += e[1] >= -TOL
            cells.append('%s k=%d %s' % (d, n, fmt(e, signed=True)))
    return ('small − large partial final: ' + '; '.join(cells), verdict(n_ok, 0, 4),
            'not worse by more than 0.02 in %d of 4' % n_ok)


def claim_full_needs_large():
    """Full transfer needs (benefits from) a large library: the large library's full k final minus
    the small N=k full final on the same targets, > 0."""
    cells, n_ok = [], 0
    for d in 'AB':
        for n in (1, 2):
            e = est(L3[(d, ('full', n))].mean_final(W3)
                    - small[(d, n, 'full')].mean_final(W3))
            n_ok += above(e, 0)
            cells.append('%s k=%d %s' % (d, n, fmt(e, signed=True)))
    return ('large − small full final: ' + '; '.join(cells), verdict(n_ok, 0, 4),
            'above 0 in %d of 4' % n_ok)


def claim_fig4_full_only_k9():
    """Fig. 4 (every source set): full reaches partial's asymptote reliably only with k = 9:
    full - partial final not below -0.02 at k = 9 and below -0.02 at k = 1, 2 (k = 1, 2: every
    small source set; k = 9: the large library), on targets 2, 4, 9."""
    cells, pattern = [], 0
    for d in 'AB':
        for k in LARGE_KS:
            if k == 9:
                e = est(L3[(d, ('full', 9))].mean_final(W3) - L3[(d, ('partial', 9))].mean_final(W3))
                pattern += e[1] >= -TOL
            else:
                e = small_final_minus(d, k, 'full', 'partial')
                pattern += below(e, -TOL)
            cells.append('%s k=%d %s' % (d, k, fmt(e, signed=True)))
    return ('full − partial final: ' + '; '.join(cells), verdict(pattern, 0, 6),
            '%d of 6 as predicted: full reaches partial\'s final at k=9, but also at k=1 and 2, '
            'where it is partial that falls short' % pattern)


# ---------------------------------------------------------------------------------------------
# Samples saved: three readings
# ---------------------------------------------------------------------------------------------

def saved_paper(g, d, s, w):
    """(a) the paper's reading, a ratio of convergence times: 1 - it95 of the setting's mean curve /
    it95 of the baseline's mean curve ('within 25 iterations' against 'about 60')."""
    return 1 - g[(d, s)].curve_it95(w) / g[(d, BASELINE)].curve_it95(w)


def saved_mean_curve(g, d, s, w):
    """(b) the mean-curve reading: the first iteration at which the setting's mean curve reaches the
    baseline's mean final reward (over the resample's baseline runs), against the same for the
    baseline's own mean curve (the budget, 200, when never): 1 - setting / baseline."""
    lvl = g[(d, BASELINE)].mean_final(w)
    at = first_at(g[(d, s)].mean_curve(w), lvl)
    own = first_at(g[(d, BASELINE)].mean_curve(w), lvl)
    return 1 - at / own, at, own


def saved_km(g, d, s, w):
    """(c) per run, censoring as censoring: the Kaplan-Meier median iterations to the target's
    baseline level (the mean final reward of that target's baseline runs), a run never reaching it
    censored at 200; saved = 1 - the setting's median / the baseline runs' own median. A median
    beyond the budget (fewer than half reach) counts as 200 in the ratio: a bound, and printed as
    such."""
    m, b = g[(d, s)].km_median(w), g[(d, BASELINE)].km_median(w)
    return 1 - np.minimum(m, ITERATIONS) / np.minimum(b, ITERATIONS), m, b


def saved_table(g, w, headline_only=False):
    rows = []
    for d in 'AB':
        for s in TRANSFERS:
            a = est(saved_paper(g, d, s, w))
            b, at, own = saved_mean_curve(g, d, s, w)
            c, m, bm = saved_km(g, d, s, w)
            share = est(g[(d, s)].reach_share(w))
            row = [d, name(*s)]
            if not headline_only:
                row += ['%s (%d vs %d)' % (fmt(a, pct=True), g[(d, s)].curve_it95(w)[0],
                                           g[(d, BASELINE)].curve_it95(w)[0]),
                        '%s (%d vs %d)' % (fmt(est(b), pct=True), at[0], own[0])]
            row += [fmt(est(c), pct=True), '%s vs %s' % (fmt(est(m), 1), num(bm[0], 1)),
                    fmt(share, pct=True)]
            rows.append(row)
    return rows


# ---------------------------------------------------------------------------------------------
# Output
# ---------------------------------------------------------------------------------------------

CLAIMS = [
    ('Fig. 2', 'Both transfers reach a higher asymptote than the baseline on almost all settings '
     '(except full k=1 on B)', claim_asymptote),
    ('Fig. 2', 'ALL full transfers reach their maximum within 25 iterations', claim_full_within_25),
    ('Fig. 2', 'Full transfers converge fastest (highest slope)', claim_full_fastest),
    ('Fig. 2', 'Partial outperforms full at k=1', claim_partial_beats_full_k1),
    ('Fig. 2', 'Convergence (partial) takes about 60 iterations, about as the baseline',
     claim_convergence_60),
    ('Sec. IV-B', 'All settings converge latest around iteration 60', claim_all_converge_60),
    ('Fig. 2', 'Both transfers yield the same initial reward (mean only)', claim_same_start),
    ('Fig. 2', 'The random initialisation starts lowest', claim_baseline_lowest_start),
    ('Fig. 2', 'The random initialisation has the highest variation of the learned results',
     claim_baseline_most_varied),
    ('Fig. 2', 'For k>1 full reaches the same final reward as partial', claim_full_equals_partial),
    ('Fig. 2', 'Partial outperforms the baseline in final reward and higher start for ALL k',
     claim_partial_beats_baseline),
    ('Discussion', 'k=2 (large library) gives an almost perfect initialisation',
     claim_k2_almost_perfect),
    ('Discussion', 'Often k=n yields a better final reward than k=2', claim_k9_beats_k2),
    ('Discussion', 'Full k=1 does not always transfer well, especially on B',
     claim_full_k1_fails_b),
    ('Fig. 3', 'Small library: partial yields the highest asymptote in almost all settings',
     claim_small_partial_highest),
    ('Fig. 3', 'Small library: partial always clearly outperforms the baseline',
     claim_small_partial_beats_baseline),
    ('Fig. 3', 'Small library: full excels only on A with k=2; elsewhere even the baseline is higher',
     claim_small_full_only_a2),
    ('Fig. 3', 'Small library: full still has the shortest slope', claim_small_full_fastest),
    ('Figs. 3, 4', 'Partial is as good as with the large library (invariant to library size)',
     claim_small_partial_as_large),
    ('Fig. 3', 'Full transfer benefits from (needs) a large library', claim_full_needs_large),
    ('Fig. 4', 'Overall, full reaches partial\'s asymptote reliably only with k=9',
     claim_fig4_full_only_k9),
]


def claim_full_fewest_samples():
    """Full transfers learn with the least amount of required samples: at each k, the Kaplan-Meier
    median iterations to the baseline level of full minus partial (reading (c) below), below 0."""
    cells, n_ok, n_bad = [], 0, 0
    for d in 'AB':
        for k in LARGE_KS:
            f = L[(d, ('full', k))].km_median(W)
            p = L[(d, ('partial', k))].km_median(W)
            e = est(np.minimum(f, ITERATIONS) - np.minimum(p, ITERATIONS))
            n_ok += below(e, 0)
            n_bad += above(e, 0)
            cells.append('%s k=%d %s' % (d, k, fmt(e, 1, signed=True)))
    return ('full − partial, KM median iterations to the baseline level: ' + '; '.join(cells),
            verdict(n_ok, n_bad, 6), 'fewer in %d of 6, more in %d' % (n_ok, n_bad))


def claim_saved():
    """A well initialised full transfer saves about 60 % of samples: the headline reading (c) for
    full k = 2 and 9 (the well initialised ones), its interval above 50 % or covering 60 %; beside
    it the paper's own reading (a)."""
    cells, n_ok = [], 0
    for d in 'AB':
        for k in (2, 9):
            e = est(saved_km(L, d, ('full', k), W)[0])
            a = saved_paper(L, d, ('full', k), W[:1])[0]
            # about 60 % or more: the interval above 50 %, or covering 60 %
            n_ok += e[1] >= 0.5 or e[1] <= 0.6 <= e[2]
            cells.append('%s k=%d %s ((a): %s)' % (d, k, fmt(e, pct=True), num(100 * a, 1) + ' %'))
    return ('reading (c), Kaplan-Meier medians: ' + '; '.join(cells), verdict(n_ok, 0, 4),
            'about 60 %% or more (interval above 50 %% or covering 60 %%) in %d of 4; the paper\'s own reading (a) '
            'finds little or no saving, the baseline\'s mean curve being at 95 %% of its '
            'improvement by iteration %s' % (n_ok, ' and '.join(
                str(L[(d, BASELINE)].curve_it95(W[:1])[0]) for d in 'AB')))


def claim_more_than_60():
    """Required iterations reduced by more than 60 % when past experience is used (abstract): the
    best transfer setting of each dataset by reading (c), the interval's lower end above 60 %."""
    cells, n_ok = [], 0
    for d in 'AB':
        es = {s: est(saved_km(L, d, s, W)[0]) for s in TRANSFERS}
        top = max(es, key=lambda s: (es[s][1], es[s][0]))
        n_ok += es[top][1] > 0.6
        above_60 = sum(e[1] > 0.6 for e in es.values())
        cells.append('%s best %s %s; %d of 6 settings with the interval above 60 %%' % (
            d, name(*top), fmt(es[top], pct=True), above_60))
    return ('reading (c): ' + '; '.join(cells), verdict(n_ok, 0, 2),
            'more than 60 %% for some transfer on %d of 2 datasets' % n_ok)


# Figure 5's claim: the metrics of docs/results/shape-metrics.md, fixed before they were computed.

PHASES = 1250
BASIS = 6
JOINTS = 3


def basis_matrix():
    """(1250, 6): the host's normalised Gaussian basis at the phases the controller commands,
    z = (k + 1) / 1250 (centres b / 5, width 0.2, as reprise_core::basis)."""
    z = (np.arange(PHASES) + 1) / PHASES
    c = np.arange(BASIS) / (BASIS - 1)
    g = np.exp(-(z[:, None] - c[None, :]) ** 2 / (2 * 0.2 ** 2))
    return g / g.sum(1, keepdims=True)


PHI = basis_matrix()


def trajectory(w):
    """(1250, 3): the mean trajectory of weights w (joint-major)."""
    return PHI @ np.asarray(w, float).reshape(JOINTS, BASIS).T


def rms(a, b):
    return float(np.sqrt(np.mean((trajectory(a) - trajectory(b)) ** 2)))


SHAPE_METRICS = ('shape_moved', 'shape_known', 'failed_share', 'init_spread')


def shape_groups():
    """{(dataset, setting): {metric: per-target sums (T,)}, 'n': per-target counts} of the large
    library's runs, in TARGETS order."""
    nearest = {}
    for r, fp in large_recs:
        if fp['init'] != 'baseline' and fp['k'] == 1:
            nearest[(fp['dataset'], fp['target'])] = r['init_mean']
    out = {}
    for r, fp in large_recs:
        key = (fp['dataset'], start(fp))
        g = out.setdefault(key, {m: np.zeros(len(TARGETS)) for m in SHAPE_METRICS + ('n',)})
        t = TARGETS.index(fp['target'])
        g['n'][t] += 1
        g['shape_moved'][t] += rms(r['final_mean'], r['init_mean'])
        g['shape_known'][t] += rms(r['final_mean'], nearest[(fp['dataset'], fp['target'])])
        g['failed_share'][t] += sum(r['failed']) / (ITERATIONS * (fp['samples'] + 1))
        g['init_spread'][t] += float(np.sqrt(np.sum(np.square(r['init_std']))))
    return out


SHAPE = shape_groups()


def shape_mean(d, s, m, w=W):
    g = SHAPE[(d, s)]
    return w @ g[m] / (w @ g['n'])


def shape_table():
    """Per dataset and setting, each metric's mean over the runs with its interval."""
    rows = []
    for d in 'AB':
        for s in [BASELINE] + TRANSFERS:
            rows.append([d, name(*s)] + [
                fmt(est(shape_mean(d, s, m)), 3 if m != 'failed_share' else 4)
                for m in SHAPE_METRICS])
    return rows


def favours_full(m):
    """Per dataset and k: (full - partial, full - baseline) of metric m with intervals, and
    whether both are below 0."""
    out = []
    for d in 'AB':
        for k in LARGE_KS:
            f = shape_mean(d, ('full', k), m)
            dp = est(f - shape_mean(d, ('partial', k), m))
            db = est(f - shape_mean(d, BASELINE, m))
            out.append((d, k, dp, db, below(dp, 0) and below(db, 0)))
    return out


def claim_fig5_shape():
    """Full transfer keeps the shape of the known movements and explores more safely (Figure 5,
    section V): docs/results/shape-metrics.md's metrics and rule. Keeps the shape: shape_moved and
    shape_known favour full transfer (full - partial and full - baseline below 0 with the interval)
    per dataset and k; safer: failed_share does."""
    moved, known, failed = (favours_full(m) for m in ('shape_moved', 'shape_known', 'failed_share'))
    n_shape = sum(a[4] and b[4] for a, b in zip(moved, known))
    n_safe = sum(x[4] for x in failed)
    part = lambda n: 'holds' if n == 6 else 'does not hold' if n == 0 else 'mixed'
    v = ('holds' if n_shape == 6 and n_safe == 6 else
         'does not hold' if n_shape == 0 and n_safe == 0 else 'mixed')
    cells = ['%s k=%d %s / %s' % (d, k, fmt(dp, signed=True), fmt(db, signed=True))
             for d, k, dp, db, _ in known]
    n_moved, n_known = sum(x[4] for x in moved), sum(x[4] for x in known)
    no_failure = all(SHAPE[key]['failed_share'].sum() == 0 for key in SHAPE)
    return ('full − partial / full − baseline, RMS distance (rad) of the learned mean trajectory '
            'from the nearest known skill: ' + '; '.join(cells) + ' (every metric: the table below)',
            v, 'keeps the shape (moved from its start and from the known skill both lower) in %d of '
            '6 dataset-k pairs (%s): nearer the known skill in %d of 6, moved less from its start in '
            '%d of 6 (its search is wider than partial transfer\'s); fewer failed explored rollouts '
            'in %d of 6 (%s)%s; "chaotic" end-effector paths are not measured'
            % (n_shape, part(n_shape), n_known, n_moved, n_safe, part(n_safe),
               ': no explored rollout of any setting fails' if no_failure else ''))


CLAIMS.append(('Fig. 2', 'Full transfers learn with the least amount of required samples',
               claim_full_fewest_samples))
CLAIMS.append(('Conclusion', 'A well initialised full transfer saves about 60 % of samples',
               claim_saved))
CLAIMS.append(('Abstract', 'Required iterations reduced by more than 60 % when past experience '
               'is used', claim_more_than_60))
CLAIMS.append(('Fig. 5, Conclusion', 'Full transfer keeps the shape of the known movements and '
               'explores more safely; random and partial initialisations end in chaotic, hitting or '
               'throwing movements', claim_fig5_shape))
print('## The paper\'s claims against the committed runs')
print()
print('Protocol: 200 iterations, the baseline\'s sigma_r = 0.5 rad; large library: '
      'docs/results/paper/large (%d targets x 5 repeats); small libraries: '
      'docs/results/paper/small-200-r2 (targets %s, every source set of N = k = 1, 2, 2 repeats). '
      '95 %% intervals: cluster bootstrap over targets, %d resamples, seed %d.'
      % (len(TARGETS), ', '.join(map(str, SMALL_TARGETS)), RESAMPLES, SEED))
print()
rows, counts = [], {}
for i, (where, text, fn) in enumerate(CLAIMS, 1):
    fig, v, why = fn()
    counts[v] = counts.get(v, 0) + 1
    rows.append([str(i), where, text, fig, '**%s**: %s' % (v, why)])
print_table(['#', 'where', 'the paper', 'Reprise\'s figure [95 % interval]', 'verdict'], rows)
print()
print('Verdicts: ' + ', '.join('%s %d' % (v, counts.get(v, 0))
                               for v in ('holds', 'mixed', 'does not hold', 'not measured'))
      + '.')
print()
print('How each figure is computed:')
print()
for line in [
    'final reward: the reward of the final mean (after the 200th update), mean over the runs; '
    'start: the reward of the initial mean (the paper\'s "higher start"); "asymptote" = final.',
    'a difference of two settings is computed on the same resample of targets; "above 0" means '
    'the whole interval is above 0; "the same" means the interval lies inside ±%.2f.' % TOL,
    'mean curve: the mean over the runs of the reward of the mean per iteration (the figures\' '
    'line). it95 of the mean curve ("reaches its maximum"): the first iteration at which the mean '
    'curve closes 95 % of its improvement from its start to the mean final reward (summary.csv\'s '
    'curve_it95). Per-run it95: the same on each run\'s own curve and final, 0 for a run that got '
    'worse, 200 when never; mean over the runs (summary.csv\'s it95_mean).',
    '"within 25 iterations": the upper end of both intervals (mean curve\'s it95 and mean per-run '
    'it95) at most 25, for every k including k=1. "About 60 iterations": the interval inside '
    '40-80. "Converge latest around 60": the largest it95 of the mean curve over the seven '
    'settings at most 80.',
    'variation: the population std over the 50 runs of the final reward.',
    '"almost perfect initialisation": on a target, (start − the baseline\'s start) / (the best mean '
    'final of the seven settings − the baseline\'s start) at least %.2f.' % ALMOST_PERFECT,
    '"often k=n better than k=2": k=9\'s mean final above k=2\'s on at least 3 of the 10 targets '
    '(per transfer, per-target means of the 5 repeats).',
    'a target\'s baseline level: the mean final reward of its baseline runs (summary.csv\'s '
    'it_to_baseline_final); a run reaches it at the first iteration whose reward of the mean is at '
    'or above it.',
    'small libraries: every source set of N = k skills, the run paired with its own source set\'s '
    'baseline (the same target, repeat and skills); the resample draws the 3 targets, each with all '
    'its source sets and repeats (3 targets allow only 10 distinct resamples: coarse intervals). '
    '"As with the large library": against paper/large\'s runs of the same 3 targets. Fig. 4\'s '
    'k = 9 is the large library\'s (the only source set of 9).',
    '"saves about 60 %": reading (c) of the table below for the well initialised full transfers '
    '(k = 2, 9), the interval above 50 % or covering 60 %. "More than 60 %": the best transfer of '
    'a dataset by reading (c), its interval above 60 %. "Least samples": reading (c)\'s KM medians.',
    '"starts lowest" / "most varied": the baseline\'s figure against the nearest transfer\'s, the '
    'interval of the difference on the predicted side of 0.',
    'verdict: holds when every part holds with its interval, does not hold when none does, mixed '
    'otherwise; "starts lowest" and "most varied", whose intervals contradict no part, are mixed '
    'when a point estimate agrees; claims with a predicted exception or "almost all" say their '
    'rule in the row.',
]:
    print('- ' + line)

print()
print('## Samples saved, three readings (large library)')
print()
print_table(['dataset', 'setting', '(a) paper: 1 − it95 ratio of the mean curves (setting vs '
             'baseline)', '(b) mean curves to the baseline\'s final mean (setting vs baseline, '
             'iterations)', '(c) per run, Kaplan-Meier: saved', '(c) KM median iterations '
             '(setting vs baseline)', '(c) runs reaching the level within 200'],
            saved_table(L, W))
print()
print('- (a) 1 − (it95 of the setting\'s mean curve) / (it95 of the baseline\'s mean curve): the '
      'paper\'s "within 25 iterations against about 60" (1 − 25/60 = 58 %), a ratio of times to '
      'each curve\'s own plateau (not to a common level).')
print('- (b) the first iteration at which the setting\'s mean curve reaches the baseline\'s mean '
      'final reward, against the baseline\'s own mean curve (200 when a curve never does within '
      'the 200 points: the baseline\'s own curve reaches its final mean only at the budget, so '
      'this reading is 1 − iterations / 200 and scales with the budget).')
print('- (c) per run, the iterations to its target\'s baseline level; a run that never reaches it '
      'is censored at 200, not counted as 200; the Kaplan-Meier median of the setting against that '
      'of the baseline\'s own runs; saved = 1 − the ratio. "> 200": fewer than half reach it '
      '(counted as 200 in the ratio, a bound).')
print()
print('Headline: reading (c), because it compares every setting at one common level (the '
      'baseline\'s result) per run, keeps runs that never get there as censored instead of '
      'inventing a time for them, and reports the share that get there; (a) compares each curve '
      'with its own plateau, and (b) depends on the budget.')
print()
print('## Sensitivity study: the baseline at sigma_r = 1 rad (not the protocol)')
print()
print('docs/results/sensitivity/sigma-1\'s 100 baseline cells with paper/large\'s 600 transfer '
      'cells; the level is each target\'s sigma_r = 1 baseline runs\' mean final reward. Baseline '
      'final: A %s, B %s (against %s and %s at 0.5).' % (
          num(S1[('A', BASELINE)].mean_final(W[:1])[0]),
          num(S1[('B', BASELINE)].mean_final(W[:1])[0]),
          num(L[('A', BASELINE)].mean_final(W[:1])[0]),
          num(L[('B', BASELINE)].mean_final(W[:1])[0])))
print()
print_table(['dataset', 'setting', '(a) paper: 1 − it95 ratio of the mean curves (setting vs '
             'baseline)', '(b) mean curves to the baseline\'s final mean (setting vs baseline, '
             'iterations)', '(c) per run, Kaplan-Meier: saved (headline)',
             '(c) KM median iterations (setting vs baseline)',
             '(c) runs reaching the level within 200'], saved_table(S1, W))


def sensitivity_rows():
    """Per dataset and sigma_r, the figures of the claims that compare against the baseline."""
    rows = []
    for d in 'AB':
        for sigma in sorted(SIGMA_R):
            g = SIGMA_R[sigma]
            base = g[(d, BASELINE)]
            n_above = sum(above(final_minus(g, d, s, BASELINE), 0) for s in TRANSFERS)
            low = est(np.min(np.stack([g[(d, s)].mean_start(W) for s in TRANSFERS]), 0)
                      - base.mean_start(W))
            var = est(base.std_final(W)
                      - np.max(np.stack([g[(d, s)].std_final(W) for s in TRANSFERS]), 0))
            p_final = sum(above(final_minus(g, d, ('partial', k), BASELINE), 0)
                          for k in LARGE_KS)
            p_start = sum(above(start_minus(g, d, ('partial', k), BASELINE), 0)
                          for k in LARGE_KS)
            saved = [fmt(est(saved_km(g, d, s, W)[0]), pct=True)
                     for s in (('full', 2), ('full', 9), ('partial', 9))]
            rows.append([d, ('**%g** (protocol)' if sigma == 0.5 else '%g') % sigma,
                         num(base.mean_start(W[:1])[0]), fmt(est(base.mean_final(W))),
                         '%d of 6' % n_above, fmt(low, signed=True), fmt(var, signed=True),
                         '%d / %d of 3' % (p_final, p_start)] + saved)
    return rows


print()
print('## Sensitivity study: the verdicts against the baseline at sigma_r = 0.25, 0.5, 1, 2 rad')
print()
print('The baseline\'s random draw mu_r ~ N(mu_N, sigma_r^2 I); the protocol\'s sigma_r = 0.5 rad '
      'was fixed before the results, and the verdicts above are on it. Each other value: the 100 '
      'baseline cells of docs/results/sensitivity/sigma-S beside paper/large\'s 600 transfer cells '
      '(which do not depend on sigma_r); the same targets and resamples as above.')
print()
print_table(['dataset', 'sigma_r (rad)', 'baseline start', 'baseline final [95 %]',
             'claim 1: transfers above the baseline', 'claim 8: lowest transfer start − baseline '
             'start', 'claim 9: baseline std − largest transfer std', 'claim 11: partial above '
             'the baseline, final / start', '(c) saved, full k=2', '(c) saved, full k=9',
             '(c) saved, partial k=9'], sensitivity_rows())

print()
print('## Figure 5\'s claim: shape and exploration of the large library\'s runs')
print()
print('The metrics of docs/results/shape-metrics.md (fixed before they were computed), mean over '
      'the 50 runs of each setting with its 95 % interval (targets resampled as above): '
      'shape_moved, the RMS (rad) over the movement and the joints of the learned mean trajectory '
      'minus the initial one; shape_known, the same against the mean of the target\'s nearest '
      'library skill; failed_share, the failed rollouts (cylinder off the table, non-finite state) '
      'over every rollout of the 200 iterations; init_spread, sqrt of the sum over the 18 weights of '
      'the initial search variance (rad).')
print()
print_table(['dataset', 'setting'] + list(SHAPE_METRICS), shape_table())
