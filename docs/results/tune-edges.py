# The `edges` grid (docs/results.md, "The scales shipped at the edge of their grid"):
#   python3 docs/results/tune-edges.py   (from the repository's root; standard library only)
#
# The scales whose shipped value was the edge of the grid that chose them, revisited at 200
# iterations on the eight validation tasks, seeds 1-2 (`tune -- edges 200 2 1`): partial transfer
# from one or two skills, full transfer from one skill, B's baseline. The rule, committed with the
# grid (f074986) before it ran: in each group the scale with the highest mean final reward over
# tasks x seeds (x k = 1 and 2 for partial transfer) replaces the shipped one if it beats it by at
# least 0.01; otherwise the shipped scale stays; a winner at the edge of the grid is said so.
#
# Before the tables, the runs this grid shares with earlier committed grids are checked equal:
# partial transfer from two skills at its shipped scale, seed 1, with tune-k2.csv, and B's
# baseline at its shipped scale, seeds 1-2, with tune-mu-r.csv (same code paths, same bits).
import csv, gzip, statistics as st
from common import it95, print_table

SHIPPED = {('A', 'Partial'): 0.005, ('B', 'Partial'): 0.05,
           ('A', 'Full'): 0.5, ('B', 'Full'): 0.5, ('B', 'Baseline'): 0.5}
# a group's runs per task: scales x k x seeds
RUNS_PER_TASK = {'Partial': 5 * 2 * 2, 'Full': 3 * 2, 'Baseline': 3 * 2}
GROUPS = [('Partial', 'partial transfer from one or two skills (k = 1, 2)'),
          ('Full', 'full transfer from one skill'),
          ('Baseline', 'the baseline')]


def rows(path):
    return list(csv.DictReader(open(path)))


grid = rows('docs/results/tune-edges.csv')
curves = {}
with gzip.open('docs/results/tune-edges-curves.csv.gz', 'rt') as f:
    for line in f:
        d, task, init, k, s, eps, seed, fin, curve, sigma = line.strip().split(',')
        curves[(d, task, init, k, float(s), seed)] = [float(x) for x in curve.split(';')]


def key(r):
    return (r['dataset'], r['task'], r['init'], r['k'], float(r['scale']), r['seed'])


# the shared runs, equal to the earlier grids' rows
checked = 0
mine = {key(r): r for r in grid}
for path, init, seeds in [('docs/results/tune-k2.csv', 'Partial', {'1'}),
                          ('docs/results/tune-mu-r.csv', 'Baseline', {'1', '2'})]:
    for r in rows(path):
        if r['init'] != init or r['seed'] not in seeds or r.get('random_std', '0.5') != '0.5':
            continue
        if float(r['scale']) != SHIPPED.get((r['dataset'], init)):
            continue
        m = mine.get(key(r))
        if m is None:
            continue  # a cut-off grid
        assert (m['start'], m['final'], m['it95']) == (r['start'], r['final'], r['it95']), \
            (path, key(r))
        checked += 1
print('runs shared with tune-k2.csv and tune-mu-r.csv, checked equal: %d' % checked)
print()

# per group and scale: mean final reward (per k for partial transfer), mean it95 per run
table, decisions = [], []
for d in 'AB':
    for init, name in GROUPS:
        if (d, init) not in SHIPPED:
            continue
        runs = [r for r in grid if r['dataset'] == d and r['init'] == init]
        scales = sorted({float(r['scale']) for r in runs})
        ks = sorted({r['k'] for r in runs})
        # only tasks whose every run of the group has finished (a cut-off grid)
        per_task = {}
        for r in runs:
            per_task.setdefault(r['task'], []).append(r)
        full = RUNS_PER_TASK[init]
        tasks = sorted(t for t, rs in per_task.items() if len(rs) == full)
        if not tasks:
            continue
        means = {}
        for s in scales:
            sel = [r for r in runs if float(r['scale']) == s and r['task'] in tasks]
            fin = [float(r['final']) for r in sel]
            means[s] = st.mean(fin)
            by_k = ['%.3f' % st.mean(float(r['final']) for r in sel if r['k'] == k) for k in ks]
            its = [it95(curves[key(r)], float(r['final'])) for r in sel]
            table.append([d, name, ('%g (shipped)' if s == SHIPPED[(d, init)] else '%g') % s,
                          '%d x %d' % (len(tasks), len(sel) // len(tasks)),
                          ' / '.join(by_k) if len(ks) > 1 else by_k[0], '%.3f' % means[s],
                          '%.1f' % st.mean(its), '%.3f' % st.mean(float(r['start']) for r in sel)])
        ship = SHIPPED[(d, init)]
        best = max(scales, key=lambda s: means[s])
        gain = means[best] - means[ship]
        verdict = ('change to %g' % best) if gain >= 0.01 else 'keep %g' % ship
        # full transfer from one skill and the baseline chose 0.5 over smaller scales before
        # (the coarse and `scales` grids): only this grid's upper edge is an edge for them
        edges = (scales[-1],) if init in ('Full', 'Baseline') else (scales[0], scales[-1])
        edge = ' (the edge of the grid)' if best in edges else ''
        decisions.append([d, name, '%g' % ship, '%.3f' % means[ship], '%g%s' % (best, edge),
                          '%.3f' % means[best], '%+.3f' % gain, verdict])

print_table(['dataset', 'setting', 's', 'tasks x runs', 'final (k = 1 / 2)', 'final (mean)',
             'it95 per run', 'start'], table)
print()
print_table(['dataset', 'setting', 'shipped s', 'its final', 'best s', 'its final',
             'best - shipped', 'the rule'], decisions)
