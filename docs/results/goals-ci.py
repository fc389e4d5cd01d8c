# Issue 8's goals on the large library with their uncertainty (docs/results.md, "The goals with
# their uncertainty"):
#   python3 docs/results/goals-ci.py   (from the repository's root; numpy)
#
# Reads the committed compact results (docs/results/paper/large/results.jsonl.gz), recomputes each
# goal's figure as `reprise sweep merge` does (host-sim/src/eval/sweep/summary.rs: it95, the
# baseline level of a target = the mean final reward of its baseline runs, iterations to it = the
# run's length when never reached, saved = 1 - mean iterations / the baseline's own mean) and
# checks it against the committed summary.csv, then gives a 95 % percentile interval from a
# *cluster* bootstrap over targets: 10 000 resamples of the 10 targets with replacement, each
# drawn target bringing all its repeats and its own baseline level (the repeats of one target are
# not independent: they share the target, the source skills and the start). Seeded: the same
# output on every run.
import numpy as np
from common import check_summary, find, name, pack, read_summary, start

RESAMPLES = 10_000
SEED = 8

# A setting: its (init, k), as settings.csv types it (common.start), k None for the baseline.
BASELINE = ('baseline', None)
runs = {}  # (dataset, setting) -> {target: [(curve, final), ...]}
for r, fp in pack('docs/results/paper/large/results.jsonl.gz'):
    runs.setdefault((fp['dataset'], start(fp)), {}).setdefault(fp['target'], []).append(
        (np.array(r['reward_of_mean']), r['final_reward']))


def first(curve, level):
    hit = np.nonzero(curve >= level)[0]
    return int(hit[0]) if hit.size else None


def it95(curve, fin):
    if fin <= curve[0]:
        return 0
    i = first(curve, curve[0] + 0.95 * (fin - curve[0]))
    return len(curve) if i is None else i


def to_level(curve, level):
    i = first(curve, level)
    return len(curve) if i is None else i


# Each target's baseline level (the mean final reward of its baseline runs) and the baseline runs'
# own iterations to it: the same for every resample, so computed once.
level = {(d, t): np.mean([f for _, f in base]) for (d, s), by in runs.items() if s == BASELINE
         for t, base in by.items()}
own_its = {(d, t): [to_level(c, level[(d, t)]) for c, _ in runs[(d, BASELINE)][t]]
           for (d, t) in level}


# Per (dataset, setting, target): its runs' curves, finals, it95s and iterations to the target's
# baseline level, each computed once (a resample only regroups them: the same figures, faster).
per_target = {(d, s, t): (np.array([c for c, _ in rs]), [f for _, f in rs],
                          [it95(c, f) for c, f in rs],
                          [to_level(c, level[(d, t)]) for c, _ in rs])
              for (d, s), by in runs.items() for t, rs in by.items()}


def figures(d, setting, targets):
    """The goal figures of one setting over a multiset of targets (the bootstrap's resample)."""
    own = np.mean([i for t in targets for i in own_its[(d, t)]])
    parts = [per_target[(d, setting, t)] for t in targets]
    finals = [f for p in parts for f in p[1]]
    curve = np.mean(np.concatenate([p[0] for p in parts]), axis=0)
    return {
        'final': np.mean(finals),
        'it95': np.mean([i for p in parts for i in p[2]]),
        'curve_it95': it95(curve, np.mean(finals)),
        'saved': 1 - np.mean([i for p in parts for i in p[3]]) / own if own > 0 else np.nan,
    }


summary = read_summary('docs/results/paper/large/summary.csv')
targets = sorted(runs[('A', BASELINE)])
settings = [BASELINE] + [(i, k) for k in (1, 2, 9) for i in ('full', 'partial')]
rng = np.random.default_rng(SEED)
draws = [rng.choice(targets, size=len(targets), replace=True) for _ in range(RESAMPLES)]

point, boot = {}, {}
for d in 'AB':
    for setting in settings:
        p = figures(d, setting, targets)
        s = find(summary, dataset=d, library='large', init=setting[0], k=setting[1])
        check_summary(p, s, (d, setting), saved=setting != BASELINE)
        point[(d, setting)] = p
        boot[(d, setting)] = [figures(d, setting, t) for t in draws]


def ci(xs):
    lo, hi = np.percentile(xs, [2.5, 97.5])
    return '[%s, %s]' % (fmt(lo), fmt(hi))


def fmt(x):
    return '%.3f' % x if abs(x) < 5 else '%.1f' % x


def share(xs, ok):
    return '%.0f %%' % (100 * np.mean([ok(x) for x in xs]))


print('| dataset | goal | figure | 95 % interval (targets resampled) '
      '| share of resamples meeting the goal |')
print('|---|---|---|---|---|')
for d in 'AB':
    for k in (2, 9):
        f, p = point[(d, ('full', k))], point[(d, ('partial', k))]
        bf, bp = boot[(d, ('full', k))], boot[(d, ('partial', k))]
        diff = [a['final'] - b['final'] for a, b in zip(bf, bp)]
        print('| %s | full k = %d final − partial k = %d final ≥ −0.02 | %s | %s | %s |' % (
            d, k, k, fmt(f['final'] - p['final']), ci(diff), share(diff, lambda x: x >= -0.02)))
    for k in (2, 9):
        b = boot[(d, ('full', k))]
        xs = [x['it95'] for x in b]
        print('| %s | full k = %d it95 per run ≤ 25 | %s | %s | %s |' % (
            d, k, fmt(point[(d, ('full', k))]['it95']), ci(xs), share(xs, lambda x: x <= 25)))
        xs = [x['curve_it95'] for x in b]
        print('| %s | full k = %d it95 of the mean curve ≤ 25 | %d | %s | %s |' % (
            d, k, point[(d, ('full', k))]['curve_it95'], ci(xs), share(xs, lambda x: x <= 25)))
    for setting in settings[1:]:
        xs = [x['saved'] for x in boot[(d, setting)]]
        print('| %s | %s saved ≥ 60 %% | %.1f %% | [%.1f %%, %.1f %%] | %s |' % (
            d, name(*setting), 100 * point[(d, setting)]['saved'],
            *np.percentile(100 * np.array(xs), [2.5, 97.5]), share(xs, lambda x: x >= 0.6)))
    for k in (1, 2, 9):
        partial = ('partial', k)
        diff = [a['final'] - b['final'] for a, b in zip(boot[(d, partial)], boot[(d, BASELINE)])]
        print('| %s | partial k = %d final − baseline final > 0 | %s | %s | %s |' % (
            d, k, fmt(point[(d, partial)]['final'] - point[(d, BASELINE)]['final']), ci(diff),
            share(diff, lambda x: x > 0)))

# What keeps a run's it95 past 25 iterations: per setting, the median per-run it95, the runs past
# 25, and for those the reward they still gained after iteration 25 (median and largest) and its
# share of their whole improvement (median).
print()
print('| dataset | setting | it95 per run: mean / median | runs past 25 '
      '| their gain after iteration 25: median (largest) '
      '| its share of their improvement (median) |')
print('|---|---|---|---|---|---|')
for d in 'AB':
    for setting in (('full', 2), ('partial', 2), ('full', 9), ('partial', 9)):
        rs = [(c, f) for t in targets for c, f in runs[(d, setting)][t]]
        its = np.array([it95(c, f) for c, f in rs])
        late = np.array([f - c[25] for (c, f), i in zip(rs, its) if i > 25])
        whole = np.array([f - c[0] for (c, f), i in zip(rs, its) if i > 25])
        gain = '%.3f (%.3f)' % (np.median(late), late.max()) if late.size else '—'
        part = '%.1f %%' % (100 * np.median(late / whole)) if late.size else '—'
        print('| %s | %s | %.1f / %.1f | %d of %d | %s | %s |' % (
            d, name(*setting), its.mean(), np.median(its), (its > 25).sum(), its.size, gain, part))

# "Saved" read off the mean curves, as the paper reads its figures (and as `curve_it95` reads it95):
# the level is the mean final reward of all 50 baseline runs, and each setting's mean curve over its
# 50 runs is read for the first iteration at that level (200 when never), against the baseline's own
# mean curve. Not a goal's figure: the reason the per-run reading is the verdict of record.
print()
print('| dataset | baseline level (mean of its 50 finals) | baseline mean curve reaches it at '
      '| setting | its mean curve reaches it at | saved on the mean curves |')
print('|---|---|---|---|---|---|')
for d in 'AB':
    base = [(c, f) for t in targets for c, f in runs[(d, BASELINE)][t]]
    pooled = np.mean([f for _, f in base])
    own = to_level(np.mean([c for c, _ in base], axis=0), pooled)
    for setting in settings[1:]:
        at = to_level(np.mean([c for t in targets for c, _ in runs[(d, setting)][t]], axis=0),
                      pooled)
        print('| %s | %.3f | %d | %s | %d | %.1f %% |' % (
            d, pooled, own, name(*setting), at, 100 * (1 - at / own)))

# How much of "saved" is the budget that a run never reaching its target's level counts as. A
# target's level is the mean final reward of its own baseline runs, so about a third of those runs
# end below it and never reach it: each counts as 200 (the plan's iterations), in the baseline's
# own figure too. The same figure with such a run counted as 400 (twice the budget), and the ratio
# of the medians, which does not depend on that count while fewer than half of the runs never
# reach the level. Not a goal's figure: how far the reported "saved" rests on the count of 200.
print()
print('| dataset | setting | runs reaching the level | mean iterations (of it from runs never '
      'reaching, at 200) | saved (never = 200, reported) | saved (never = 400) '
      '| median iterations | saved (medians) |')
print('|---|---|---|---|---|---|---|---|')
for d in 'AB':
    base = [i for t in targets for i in own_its[(d, t)]]
    for setting in settings:
        its = np.array([i for t in targets for i in per_target[(d, setting, t)][3]])
        never = its >= 200
        row = [d, name(*setting), '%d of %d' % ((~never).sum(), its.size),
               '%.1f (%.1f)' % (its.mean(), 200 * never.mean())]
        if setting == BASELINE:
            print('| ' + ' | '.join(row + ['—', '—', '%.1f' % np.median(its), '—']) + ' |')
            continue
        b = np.array(base)
        twice = 1 - np.where(never, 400, its).mean() / np.where(b >= 200, 400, b).mean()
        print('| ' + ' | '.join(row + [
            '%.1f %%' % (100 * (1 - its.mean() / b.mean())), '%.1f %%' % (100 * twice),
            '%.1f' % np.median(its), '%.1f %%' % (100 * (1 - np.median(its) / np.median(b)))])
            + ' |')
