# The small-library table of docs/results.md ("Small libraries"): per dataset and library size
# N = k, the final reward of the mean (mean +- std over targets x source sets), and in how many runs
# partial and full transfer end above *their own* source set's baseline (the same target, the same
# N skills: the pairing summary.csv does not make).
#   python3 docs/results/small-pairs.py docs/results/paper/small       (60 iterations)
#   python3 docs/results/small-pairs.py docs/results/paper/small-200 60   (200 iterations, and the
#       same runs after 60: the reward of the mean after the 60th update)
#   python3 docs/results/small-pairs.py docs/results/paper/small-200-r2   (2 repeats: the table over
#       both, then one per repeat; a run is paired with the baseline of its own repeat)
# (from the repository's root; numpy). The folder holds a pack (results.jsonl.gz, or one in each
# shard subfolder) and the merge's summary.csv and settings.csv; every mean and std of the final
# rewards (population std, as summary.csv) is checked against summary.csv's small-library rows
# first. Whether those
# runs after 60 iterations equal an earlier 60-iteration run bit for bit:
# docs/results/same-prefix.py. Its last table: how soon each setting converges (the paper's
# "shortest slope" of full transfer).
import glob, gzip, json, sys
import numpy as np
from common import find, it95, read_summary

folder = sys.argv[1]


def load(folder):
    """(dataset, N, target, library, init, repeat) -> (final reward, reward-of-the-mean curve);
    iterations."""
    cells, iterations = {}, set()
    packs = sorted(glob.glob(folder + '/results.jsonl.gz')
                   + glob.glob(folder + '/*/results.jsonl.gz'))
    assert packs, 'no pack in ' + folder
    for line in (l for p in packs for l in gzip.open(p, 'rt')):
        r = json.loads(line)
        fp = json.loads(r['fingerprint'].split(' v')[0])
        lib = tuple(fp['library'])
        if len(lib) > 2:
            continue  # all nine: the large library's protocol, not a small library
        repeat = int(r['cell'].rsplit('-r', 1)[1])
        key = (fp['dataset'], len(lib), fp['target'], lib, fp['init'], repeat)
        assert key not in cells, 'two runs of %s' % (key,)
        cells[key] = (
            r['final_reward'], r['reward_of_mean'])
        iterations.add(fp['iterations'])
    assert len(iterations) == 1, iterations
    return cells, iterations.pop()


runs, iterations = load(folder)  # (final, curve) per run
at = int(sys.argv[2]) if len(sys.argv) > 2 else None
assert at is None or 0 < at < iterations, at
checked = {key: curve[at] for key, (_, curve) in runs.items()} if at else None
cells = {key: fin for key, (fin, _) in runs.items()}
summary = read_summary(folder + '/summary.csv')


def table(cells, check):
    """Print the table; with `check`, each mean and std against summary.csv first."""
    print('| dataset | library (N = k) | partial | full | the source set\'s baseline '
          '| partial above its baseline | full above its baseline |')
    print('|---|---|---|---|---|---|---|')
    for d in 'AB':
        for n in (1, 2):
            keys = sorted({(t, lib, r) for (dd, nn, t, lib, _, r) in cells if (dd, nn) == (d, n)})
            col, above = {}, {}
            for init in ('partial', 'full', 'baseline'):
                v = np.array([cells[(d, n, t, lib, init, r)] for t, lib, r in keys])
                if check:
                    s = find(summary, dataset=d, library='small', library_size=n, init=init)
                    assert int(s['runs']) == len(v), (d, n, init)
                    assert abs(float(s['final_mean']) - v.mean()) < 1e-6, (d, n, init)
                    assert abs(float(s['final_std']) - v.std()) < 1e-6, (d, n, init)
                col[init] = ('%.3f ± %.3f' % (v.mean(), v.std())).replace('-', '−')
            for init in ('partial', 'full'):
                above[init] = sum(
                    cells[(d, n, t, lib, init, r)] > cells[(d, n, t, lib, 'baseline', r)]
                    for t, lib, r in keys)
            print('| %s | N = %d (%d runs) | %s | %s | %s | %d of %d | %d of %d |' % (
                d, n, len(keys), col['partial'], col['full'], col['baseline'],
                above['partial'], len(keys), above['full'], len(keys)))


print('after %d iterations (the final reward):' % iterations)
table(cells, True)
repeats = sorted({key[-1] for key in cells})
if len(repeats) > 1:
    for rep in repeats:
        print()
        print('repeat %d alone (cells ending in -r%d):' % (rep + 1, rep))
        table({key: v for key, v in cells.items() if key[-1] == rep}, False)
if checked:
    print()
    print('the same runs after %d iterations:' % at)
    table(checked, False)


# The paper's third claim for the small libraries: "The full transfer approach still has the
# shortest slope and thus the least amount of required samples". The slope is read as for the
# large library (docs/results.md, claim 2): it95 per run (mean, checked with its std against
# summary.csv) and, in brackets, of the mean curve (summary.csv's curve_it95: over the runs, the
# mean reward of the mean at each iteration, the final reward last).
def slope_table():
    print('| dataset | library (N = k) | partial | full | the source sets\' baselines |')
    print('|---|---|---|---|---|')
    for d in 'AB':
        for n in (1, 2):
            keys = sorted({(t, lib, r) for (dd, nn, t, lib, _, r) in runs if (dd, nn) == (d, n)})
            col = []
            for init in ('partial', 'full', 'baseline'):
                s = find(summary, dataset=d, library='small', library_size=n, init=init)
                its = np.array([it95(c, f) for f, c in (runs[(d, n, t, lib, init, r)]
                                                        for t, lib, r in keys)])
                assert abs(float(s['it95_mean']) - its.mean()) < 1e-3, (d, n, init)
                assert abs(float(s['it95_std']) - its.std()) < 1e-3, (d, n, init)
                col.append('%.1f (%s)' % (its.mean(), s['curve_it95']))
            print('| %s | N = %d (%d runs) | %s | %s | %s |' % (d, n, len(keys), *col))


print()
print('it95 per run (of the mean curve), %d iterations:' % iterations)
slope_table()
