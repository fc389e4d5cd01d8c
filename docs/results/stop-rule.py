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
# its curve is r[0..t] and then r[t+1] to iteration 199, its final reward r[t+1] (t + 1 < 200:
# the rule does not act after the last iteration), so every figure of `reprise sweep merge` (it95,
# iterations to a level, 200 when never) reads it unchanged. Its cost: t + 1 iterations, not 200.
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
#
# After the choice: the chosen rule on the reported targets of the large library (checked equal to
# the same plan run by the sweep with the rule, docs/results/paper/large-stop), then on the small
# libraries (both repeats; the first checked equal to its plan run with the rule,
# docs/results/paper/small-stop) and the ablation (checked equal to its plan run with the rule,
# docs/results/paper/ablation-stop), which also ran the fixed 200 iterations. An analysis: nothing
# there is chosen by it.
import glob, gzip, random, statistics as st
from collections import namedtuple
from common import (check_summary, estimator_tag, find, it95, name, num, pack, print_table,
                    read_summary, start, to_level)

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
        ('A', 'Full', '2', '0.5', '0.5'): 'full k = 2',
        ('B', 'Full', '2', '0.5', '0.5'): 'full k = 2',
        ('A', 'Partial', '2', '0.005', '0.5'): 'partial k = 2',
        ('B', 'Partial', '2', '0.05', '0.5'): 'partial k = 2',
        ('A', 'Full', '9', '1', '0.5'): 'full k = 9',
        ('B', 'Full', '9', '1', '0.5'): 'full k = 9',
        ('A', 'Partial', '9', '0.5', '0.5'): 'partial k = 9',
        ('B', 'Partial', '9', '0.5', '0.5'): 'partial k = 9',
        ('A', 'Baseline', '10', '0.2', '0.5'): 'baseline',
        ('B', 'Baseline', '10', '0.5', '0.5'): 'baseline',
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

# The chosen rule on the reported targets: the large library (10 targets x 5 repeats per dataset),
# from its committed pack. Every figure is first recomputed without the rule, as `reprise sweep
# merge` does, and checked against summary.csv; the baseline's level of a target is the mean final
# reward of its (stopped) baseline runs, so the level the others must reach moves with the rule.
# A setting: its (init, k), as settings.csv types it (common.start), k None for the baseline.
BASELINE = ('baseline', None)
large = {}  # (dataset, setting) -> {target: [(curve, final)]}
PACK = pack('docs/results/paper/large/results.jsonl.gz')
for r, fp in PACK:
    large.setdefault((fp['dataset'], start(fp)), {}).setdefault(fp['target'], []).append(
        (r['reward_of_mean'], r['final_reward']))
LARGE = [BASELINE] + [(i, k) for k in (1, 2, 9) for i in ('full', 'partial')]
TARGETS = sorted(large[('A', BASELINE)])
# one run, held: its curve, final reward, iterations run, it95, iterations to its target's level
Run = namedtuple('Run', 'curve final ran it95 to_level')


def runs_of(d, rule):
    """(setting, target) -> [Run] of dataset d, with the rule (w, tol) or without it (None)."""
    held_runs = {(setting, t): [held(c, f, *rule) if rule else (c, f, len(c)) for c, f in rs]
                 for setting in LARGE for t, rs in large[(d, setting)].items()}
    level = {t: st.mean(f for _, f, _ in held_runs[(BASELINE, t)]) for t in TARGETS}
    return {(setting, t): [Run(c, f, n, it95(c, f), to_level(c, level[t])) for c, f, n in rs]
            for (setting, t), rs in held_runs.items()}


def figures(runs):
    """setting -> the summary's figures of one dataset's runs (`runs_of`)."""
    own = st.mean(x.to_level for t in TARGETS for x in runs[(BASELINE, t)])
    out = {}
    for setting in LARGE:
        rs = [x for t in TARGETS for x in runs[(setting, t)]]
        finals = [x.final for x in rs]
        curve = [st.fmean(x.curve[i] for x in rs) for i in range(BUDGET)]
        out[setting] = {
            'final': st.mean(finals),
            'it95': st.mean(x.it95 for x in rs),
            'curve_it95': it95(curve, st.fmean(finals)),
            'saved': 1 - st.mean(x.to_level for x in rs) / own,
            'runs_le_25': sum(x.it95 <= 25 for x in rs),
            'iterations': st.mean(x.ran for x in rs),
            'runs': len(rs),
        }
    return out


summary = read_summary('docs/results/paper/large/summary.csv')
print()
print('Large library (reported targets), without the rule → with w = %d, tol = %g:' % (W, TOL))
print()
rows, goals, ran, stopped = [], [], [], {}
for d in 'AB':
    stopped[d] = runs_of(d, (W, TOL))
    before, after = figures(runs_of(d, None)), figures(stopped[d])
    for setting in LARGE:
        b, a = before[setting], after[setting]
        s = find(summary, dataset=d, library='large', init=setting[0], k=setting[1])
        check_summary(b, s, (d, setting))
        rows.append([d, name(*setting), '%s → %s' % (num(b['final']), num(a['final'])),
                     '%.1f → %.1f' % (b['it95'], a['it95']),
                     '%d → %d' % (b['curve_it95'], a['curve_it95']),
                     '%d → %d of %d' % (b['runs_le_25'], a['runs_le_25'], a['runs']),
                     '' if setting == BASELINE else
                     '%.1f %% → %.1f %%' % (100 * b['saved'], 100 * a['saved']),
                     '%.1f' % a['iterations']])
    def goal(text, fig):
        goals.append([d, text, fig(before), fig(after)])
    for k in (2, 9):
        full, part = ('full', k), ('partial', k)
        goal('full k = %d final − partial k = %d final ≥ −0.02' % (k, k),
             lambda x: num(x[full]['final'] - x[part]['final']))
        goal('full k = %d it95 per run ≤ 25' % k, lambda x: '%.1f' % x[full]['it95'])
    for setting in LARGE[1:]:
        goal('%s saved ≥ 60 %%' % name(*setting),
             lambda x: '%.1f %%' % (100 * x[setting]['saved']))
    for k in (1, 2, 9):
        goal('partial k = %d final − baseline final > 0' % k,
             lambda x: num(x[('partial', k)]['final'] - x[BASELINE]['final']))
    ran.append(sum(after[x]['iterations'] * after[x]['runs'] for x in LARGE))
print_table(['dataset', 'setting', 'final', 'it95 per run', 'it95 of the mean curve',
             'runs with it95 ≤ 25', 'saved vs the baseline', 'iterations run (with)'], rows)
print()
print_table(['dataset', 'goal', 'without the rule', 'with it'], goals)
print()
print('Iterations run with the rule: %.1f %% of the 200-iteration runs\' (%d runs)' % (
    100 * sum(ran) / (BUDGET * len(PACK)), len(PACK)))

# The same plan run by the sweep with the rule (`reprise sweep --preset large --stop-window 20
# --stop-tol 0.002`, docs/results/paper/large-stop): every figure of the table above with the rule,
# as its summary.csv gives it, and the iterations its runs made, from its pack. The held runs of
# this script and the runs the sweep stopped must agree (same-prefix.py checks them cell by cell).
STOPPED = 'docs/results/paper/large-stop'
swept = read_summary(STOPPED + '/summary.csv')
made = {}
for r, fp in pack(STOPPED + '/results.jsonl.gz'):
    assert fp['stop'] == {'window': W, 'tol': TOL}, fp
    made.setdefault((fp['dataset'], start(fp)), []).append(len(r['reward_of_mean']))
for d in 'AB':
    after = figures(stopped[d])
    for setting in LARGE:
        a = after[setting]
        s = find(swept, dataset=d, library='large', init=setting[0], k=setting[1])
        check_summary(a, s, (d, setting), saved=setting != BASELINE)
        assert abs(a['iterations'] - st.fmean(made[(d, setting)])) < 1e-9, (d, setting)
print()
print('The sweep with the rule (%s, %d runs): final, it95 per run and of the mean curve, saved and'
      ' the iterations run of every setting as above' % (STOPPED, sum(map(len, made.values()))))

# How far the goals that move with the rule could move with other targets: the cluster bootstrap
# of "The goals with their uncertainty" (10 000 resamples of the 10 targets with replacement, each
# bringing its five repeats and its own baseline level; seeded), on the runs with the rule.
rng = random.Random(8)
draws = [[rng.choice(TARGETS) for _ in TARGETS] for _ in range(10_000)]
print()
print('With the rule, targets resampled (95 % interval, share of resamples meeting the goal):')
print()
rows = []
for d in 'AB':
    runs = stopped[d]
    goals = [('full k = 2 it95 per run ≤ 25', lambda ts: st.fmean(
                 x.it95 for t in ts for x in runs[(('full', 2), t)]), lambda x: x <= 25, '%.1f'),
             ('k=9 partial saved ≥ 60 %', lambda ts: 100 - 100 * st.fmean(
                 x.to_level for t in ts for x in runs[(('partial', 9), t)]) / st.fmean(
                 x.to_level for t in ts for x in runs[(BASELINE, t)]), lambda x: x >= 60,
              '%.1f %%')]
    for name, fig, ok, fmt in goals:
        xs = sorted(fig(ts) for ts in draws)
        lo, hi = xs[int(0.025 * len(xs))], xs[int(0.975 * len(xs)) - 1]  # percentiles
        rows.append([d, name, fmt % fig(TARGETS), '[%s, %s]' % (fmt % lo, fmt % hi),
                     '%.0f %%' % (100 * sum(map(ok, xs)) / len(xs))])
print_table(['dataset', 'goal', 'figure', '95 % interval', 'share meeting the goal'], rows)

# The chosen rule on the small libraries (both repeats, docs/results/paper/small-200-r2) and on the
# ablation (docs/results/paper/ablation), which were run, like the large library, for the paper's
# fixed 200 iterations: the same held runs, each figure first recomputed without the rule and
# checked against the folder's summary.csv. A small-library run is paired, as in small-pairs.py,
# with the baseline of its own source set, target and repeat.
def held_figures(runs, rule):
    """[Run] of [(curve, final)], with the rule or without (no level: `to_level` None)."""
    out = []
    for c, f in runs:
        c, f, n = held(c, f, *rule) if rule else (c, f, len(c))
        out.append(Run(c, f, n, it95(c, f), None))
    return out


small = {}  # (dataset, N, init) -> {(target, library, repeat): (curve, final)}
for p in sorted(glob.glob('docs/results/paper/small-200-r2/*/results.jsonl.gz')):
    for r, fp in pack(p):
        if len(fp['library']) > 2:
            continue  # all nine: the large library's protocol
        key = (fp['target'], tuple(fp['library']), r['cell'].rsplit('-r', 1)[1])
        small.setdefault((fp['dataset'], len(fp['library']), fp['init']), {})[key] = (
            r['reward_of_mean'], r['final_reward'])
small_summary = read_summary('docs/results/paper/small-200-r2/summary.csv')
print()
print('Small libraries (3 targets x every source set x 2 repeats), without the rule → with it:')
print()
rows, ran, n_small = [], 0, 0
for d in 'AB':
    for n in (1, 2):
        keys = sorted(small[(d, n, 'baseline')])
        figs = {(init, rule): held_figures([small[(d, n, init)][k] for k in keys], rule)
                for init in ('partial', 'full', 'baseline') for rule in (None, (W, TOL))}
        for init in ('partial', 'full', 'baseline'):
            s = find(small_summary, dataset=d, library='small', library_size=n, init=init)
            b, a = figs[(init, None)], figs[(init, (W, TOL))]
            assert len(b) == int(s['runs']), (d, n, init)
            assert abs(st.fmean(x.final for x in b) - float(s['final_mean'])) < 1e-6, (d, n, init)
            assert abs(st.fmean(x.it95 for x in b) - float(s['it95_mean'])) < 1e-3, (d, n, init)
            above = ['' if init == 'baseline' else '%d' % sum(
                x.final > y.final for x, y in zip(figs[(init, rule)], figs[('baseline', rule)]))
                for rule in (None, (W, TOL))]
            rows.append([d, 'N = %d' % n, init, '%d' % len(b),
                         '%s → %s' % (num(st.fmean(x.final for x in b)),
                                      num(st.fmean(x.final for x in a))),
                         '' if init == 'baseline' else '%s → %s of %d' % (*above, len(b)),
                         '%.1f → %.1f' % (st.fmean(x.it95 for x in b), st.fmean(x.it95 for x in a)),
                         '%.1f' % st.fmean(x.ran for x in a)])
            ran += sum(x.ran for x in a)
            n_small += len(a)
print_table(['dataset', 'library', 'setting', 'runs', 'final', 'above its baseline (runs)',
             'it95 per run', 'iterations run (with)'], rows)
print()
print('Iterations run with the rule: %.1f %% of the 200-iteration runs\' (%d runs)' % (
    100 * ran / (BUDGET * n_small), n_small))

# The small libraries' plan run by the sweep with the rule (`reprise sweep --preset small
# --iterations 200 --stop-window 20 --stop-tol 0.002`, docs/results/paper/small-stop: the first
# repeat in two shards; docs/results/paper/small-stop-r2: with `--repeats 2`, the first repeat's
# packs and the second's two shards): each setting's final reward and it95 per run as its
# summary.csv gives them, and the iterations its runs made, from its packs, equal to those of the
# same repeats' held runs.
for folder, repeats in [('docs/results/paper/small-stop', {'0'}),
                        ('docs/results/paper/small-stop-r2', {'0', '1'})]:
    swept = read_summary(folder + '/summary.csv')
    made = {}
    for p in sorted(glob.glob(folder + '/*/results.jsonl.gz')):
        for r, fp in pack(p):
            assert fp['stop'] == {'window': W, 'tol': TOL}, fp
            if len(fp['library']) <= 2:
                made.setdefault((fp['dataset'], len(fp['library']), fp['init']), []).append(
                    len(r['reward_of_mean']))
    for (d, n, init), runs in sorted(small.items()):
        these = held_figures([v for k, v in sorted(runs.items()) if k[2] in repeats], (W, TOL))
        s = find(swept, dataset=d, library='small', library_size=n, init=init)
        assert len(these) == int(s['runs']) == len(made[(d, n, init)]), (d, n, init)
        assert abs(st.fmean(x.final for x in these) - float(s['final_mean'])) < 1e-6, (d, n, init)
        assert abs(st.fmean(x.it95 for x in these) - float(s['it95_mean'])) < 1e-3, (d, n, init)
        assert st.fmean(x.ran for x in these) == st.fmean(made[(d, n, init)]), (d, n, init)
    print()
    print('The sweep with the rule on %s (%s, %d runs of one or two skills): final, it95 per run'
          ' and the iterations run of each setting as its held runs give them' % (
              'the first repeat' if repeats == {'0'} else 'both repeats', folder,
              sum(map(len, made.values()))))

def ablation_runs(folder, stop=None):
    """(dataset, (estimator, combine)) -> [(curve, final)] of an ablation folder's pack, each run
    made with the stop rule `stop` (a setup's `stop`; None: without one), and the folder's
    summary rows (full transfer from the large library's k = 2) by the same keys."""
    runs = {}
    for r, fp in pack(folder + '/results.jsonl.gz'):
        assert fp.get('stop') == stop, fp
        runs.setdefault((fp['dataset'], (estimator_tag(fp), fp['combine'])), []).append(
            (r['reward_of_mean'], r['final_reward']))
    rows = read_summary(folder + '/summary.csv')
    return runs, {key: find(rows, dataset=key[0], library='large', k=2, init='full',
                            estimator=key[1][0], combine=key[1][1]) for key in runs}


ablation, ablation_summary = ablation_runs('docs/results/paper/ablation')
# The ablation's plan run by the sweep with the rule (`reprise sweep --preset ablation --stop-window
# 20 --stop-tol 0.002`, docs/results/paper/ablation-stop): each row's figures with the rule as its
# summary.csv gives them, and the iterations its runs made, from its pack.
ABLATION_STOPPED = 'docs/results/paper/ablation-stop'
ablation_made, ablation_swept = ablation_runs(ABLATION_STOPPED, {'window': W, 'tol': TOL})
print()
print('Ablation (full k = 2, 10 targets x 2 repeats), without the rule → with it:')
print()
rows = []
for key in sorted(ablation):
    s = ablation_summary[key]
    b, a = (held_figures(ablation[key], rule) for rule in (None, (W, TOL)))
    assert len(b) == int(s['runs']), key
    assert abs(st.fmean(x.final for x in b) - float(s['final_mean'])) < 1e-6, key
    assert abs(st.fmean(x.it95 for x in b) - float(s['it95_mean'])) < 1e-3, key
    swept = ablation_swept[key]
    assert abs(st.fmean(x.final for x in a) - float(swept['final_mean'])) < 1e-6, key
    assert abs(st.fmean(x.it95 for x in a) - float(swept['it95_mean'])) < 1e-3, key
    assert st.fmean(x.ran for x in a) == st.fmean(len(c) for c, _ in ablation_made[key]), key
    rows.append([key[0], '%s, %s' % key[1], '%d' % len(b),
                 '%s → %s' % (num(st.fmean(x.final for x in b)), num(st.fmean(x.final for x in a))),
                 '%.1f → %.1f' % (st.fmean(x.it95 for x in b), st.fmean(x.it95 for x in a)),
                 '%d → %d' % (sum(x.it95 <= 25 for x in b), sum(x.it95 <= 25 for x in a)),
                 '%.1f' % st.fmean(x.ran for x in a)])
print_table(['dataset', 'library covariance, combine', 'runs', 'final', 'it95 per run',
             'runs with it95 ≤ 25', 'iterations run (with)'], rows)
print()
print('The sweep with the rule (%s, %d runs): final, it95 per run and the iterations run of every'
      ' row as above' % (ABLATION_STOPPED, sum(map(len, ablation_made.values()))))
