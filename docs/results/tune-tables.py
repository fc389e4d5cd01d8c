# The tables of the validation grids in docs/results.md, from their committed CSVs (all but the
# first grid's original runs, which were not committed: its rerun is the last table):
#   python3 docs/results/tune-tables.py   (from the repository's root; its output: tune-tables.md)
# Every grid ran on the validation tasks (ids 11-18), never on the reported targets. A CSV row is
# one run: dataset, task, init, k, estimator, nu, prior_var, combine, scale (s), epsilon, seed,
# start, final (the reward of the mean after the last update), mean_curve, it95 (iterations to 95 %
# of the run's improvement, as `reprise sweep` counts them) and, in the newer files, random_std.
# Means are plain means over the runs of a cell; "± std" is the population std (n) except in the
# lambda tables, which use the sample std (n - 1), as the page says; it95 is the mean per run, one
# decimal; "k of n" counts the runs with it95 <= 25. The page bolds the chosen rows; bold aside, its
# tables are these lines (the test `docs_scripts` checks it).
import csv
import statistics as st

from common import num, print_table


def load(*names):
    out = []
    for name in names:
        with open('docs/results/%s.csv' % name) as f:
            out += list(csv.DictReader(f))
    return out


def cell(rows, **want):
    """The runs whose columns equal `want` (values as written in the CSV)."""
    got = [r for r in rows if all(r[c] == v for c, v in want.items())]
    if not got:
        raise SystemExit('no runs with %s' % want)
    return got


def finals(runs):
    return [float(r['final']) for r in runs]


def mean_final(runs):
    return st.mean(finals(runs))


def mean_it95(runs):
    return st.mean(int(r['it95']) for r in runs)


def fast(runs):
    return sum(int(r['it95']) <= 25 for r in runs)


def table(title, header, rows):
    print('### ' + title)
    print()
    print_table(header, rows)
    print()


# --- scales: partial transfer from nine skills and the baseline, 8 tasks, seed 1 -----------------
runs = load('tune-scales')
rows = []
for init, label in [('Partial', 'partial k = 9'), ('Baseline', 'baseline')]:
    for s in sorted({r['scale'] for r in runs if r['init'] == init}, key=float):
        row = [label, s]
        for d in 'AB':
            f = finals(cell(runs, dataset=d, init=init, scale=s))
            row += [num(st.mean(f)), '%s to %s' % (num(min(f)), num(max(f)))]
        rows.append(row)
table('scales (tune-scales.csv)',
      ['init', 's', 'A: mean final over 8 tasks', 'A: range', 'B: mean final over 8 tasks',
       'B: range'], rows)


# --- combine: the shipped settings of the time, 4 tasks, seed 1 ----------------------------------
runs = load('tune-combine')
rows = []
for d in 'AB':
    for k in '29':
        row = ['%s, k = %s' % (d, k)]
        for want in [dict(init='Partial'), dict(init='Full', combine='Mixture'),
                     dict(init='Full', combine='Average')]:
            c = cell(runs, dataset=d, k=k, **want)
            row.append('%s ± %.3f (%.1f)' % (num(mean_final(c)), st.pstdev(finals(c)),
                                              mean_it95(c)))
        rows.append(row)
table('combine (tune-combine.csv)',
      ['dataset', 'partial (the `s` of k = 2, shipped then)',
       'full, mixture, `s = 0.5` (shipped then)', 'full, average'], rows)

# --- blend: a share lambda of the between-skill scatter, 4 tasks, seed 1 -------------------------
SHARES = ['Average', 'Blend0.1', 'Blend0.3', 'Mixture']
SHARE_HEADER = ['average (`lambda` 0)', '`lambda` 0.1', '`lambda` 0.3', 'mixture (`lambda` 1)']


def blend_means(runs, d, k):
    return [mean_final(cell(runs, dataset=d, k=k, init='Full', combine=c)) for c in SHARES]


runs = load('tune-combine', 'tune-blend')
rows = []
for d in 'AB':
    for k in '29':
        row = ['%s, k = %s' % (d, k)]
        for c in SHARES:
            r = cell(runs, dataset=d, k=k, init='Full', combine=c)
            row.append('%s (%.1f; %d)' % (num(mean_final(r)), mean_it95(r), fast(r)))
        rows.append(row)
four = [st.mean(m) for m in zip(*(blend_means(runs, d, k) for d in 'AB' for k in '29'))]
rows.append(['mean of the four'] + [num(m) for m in four])
table('blend (tune-combine.csv and tune-blend.csv)', [''] + SHARE_HEADER, rows)

# --- combine and blend rerun with the current code, at today's k = 9 scales ----------------------
runs = load('tune-combine-rerun', 'tune-blend-rerun')
rows = []
for d in 'AB':
    row = ['%s, k = 9, full `s = 1`' % d]
    for c in SHARES:
        r = cell(runs, dataset=d, k='9', init='Full', combine=c, scale='1')
        row.append('%s (%.1f)' % (num(mean_final(r)), mean_it95(r)))
    r = cell(runs, dataset=d, k='9', init='Partial')
    rows.append(row + ['%s (%.1f)' % (num(mean_final(r)), mean_it95(r))])
both = [st.mean(m) for m in zip(*(blend_means(runs, 'B', k) for k in '29'))]
rows.append(['B, mean of k = 2 and 9'] + [num(m) for m in both] + [''])
table('combine and blend rerun (tune-combine-rerun.csv and tune-blend-rerun.csv)',
      [''] + SHARE_HEADER + ['partial'], rows)

# --- lambda: the check on all 8 tasks, seeds 2 and 3 (B) and seed 2 (A) --------------------------
LAMBDAS = ['Blend0', 'Blend0.1', 'Blend0.3', 'Blend1']


def lam(runs, of_n=False, **want):
    """Mean ± sample std (mean it95; runs with it95 <= 25, and `of n` with `of_n`)."""
    r = cell(runs, **want)
    f = finals(r)
    count = '%d of %d' % (fast(r), len(r)) if of_n else '%d' % fast(r)
    return '%s ± %.3f (%.1f; %s)' % (num(st.mean(f)), st.stdev(f), mean_it95(r), count)


def lambda_b_means(runs):
    per_k = [[mean_final(cell(runs, dataset='B', k=k, init='Full', combine=c)) for c in LAMBDAS]
             for k in '29']
    return [num(st.mean(m)) for m in zip(*per_k)]


runs = load('tune-lambda')
rows = []
for k in '29':
    rows.append(['k = %s' % k, lam(runs, dataset='B', k=k, init='Partial')]
                + [lam(runs, dataset='B', k=k, init='Full', combine=c) for c in LAMBDAS])
rows.append(['mean of k = 2 and 9', ''] + lambda_b_means(runs))
table('lambda, dataset B (tune-lambda.csv)',
      ['dataset B', 'partial', 'average (`lambda` 0)', '`lambda` 0.1 (shipped)', '`lambda` 0.3',
       'mixture (`lambda` 1)'], rows)
rows = [['k = %s' % k, '', '', lam(runs, True, dataset='A', k=k, combine='Blend0.1'), '',
         lam(runs, True, dataset='A', k=k, combine='Blend1')] for k in '29']
table('lambda, dataset A (tune-lambda.csv)',
      ['dataset A (8 tasks x seed 2)', '', '', '`lambda` 0.1', '', 'mixture (shipped)'], rows)

runs = load('tune-lambda-rerun')
rows = [['B (8 tasks x seeds 2, 3)', lam(runs, dataset='B', k='9', init='Partial')]
        + [lam(runs, dataset='B', k='9', init='Full', combine=c, scale='1') for c in LAMBDAS],
        ['B, mean of k = 2 and 9', ''] + lambda_b_means(runs),
        ['A (8 tasks x seed 2)', '', '',
         lam(runs, True, dataset='A', k='9', combine='Blend0.1', scale='1'), '',
         lam(runs, True, dataset='A', k='9', combine='Blend1', scale='1')]]
table('lambda rerun (tune-lambda-rerun.csv)',
      ['k = 9, today\'s scales', 'partial', 'average (`lambda` 0)', '`lambda` 0.1', '`lambda` 0.3',
       'mixture (`lambda` 1)'], rows)

# --- k2: full transfer from the two nearest skills, s x epsilon, 8 tasks -------------------------
K2 = [('0.5', '0.5', 's = 0.5, epsilon = 0.5 (shipped)'), ('0.2', '0.5', 's = 0.2, epsilon = 0.5'),
      ('1', '0.5', 's = 1, epsilon = 0.5'), ('0.2', '1', 's = 0.2, epsilon = 1'),
      ('0.5', '1', 's = 0.5, epsilon = 1'), ('1', '1', 's = 1, epsilon = 1')]


def k2_row(runs, label, **want):
    row = [label]
    for d in 'AB':
        r = cell(runs, dataset=d, **want)
        row.append('%s / %.1f' % (num(mean_final(r)), mean_it95(r)))
    return row


runs = load('tune-k2')
rows = [k2_row(runs, label, init='Full', scale=s, epsilon=e) for s, e, label in K2]
rows.append(k2_row(runs, 'partial k = 2 (shipped), for reference', init='Partial'))
table('k2, seed 1 (tune-k2.csv)', ['full k = 2', 'A', 'B'], rows)

runs = load('tune-k2', 'tune-k2-seed2', 'tune-k2-seeds34')
rows = [k2_row(runs, label, init='Full', scale=s, epsilon=e) for s, e, label in K2
        if (s, e) in [('0.5', '0.5'), ('1', '0.5'), ('1', '1')]]
table('k2, seeds 1-4 (tune-k2.csv, tune-k2-seed2.csv and tune-k2-seeds34.csv)',
      ['full k = 2, seeds 1-4', 'A', 'B'], rows)

# --- coarse: the first grid (k = 2, 60 iterations, tasks 11-14, seed 1), rerun with today's code -
def setting(r):
    """A coarse run's row of the table: init, library covariance, combine, s (the library and the
    rule matter to full transfer only)."""
    if r['init'] != 'Full':
        return (r['init'].lower(), '—', '—', r['scale'])
    cov = 'ML' if r['estimator'] == 'ml' else 'NIW ν = %s, σ0² = %s' % (r['nu'], r['prior_var'])
    return ('full', cov, r['combine'].lower(), r['scale'])


by_setting = {}  # row -> dataset -> runs, in the CSV's order of first appearance
for r in load('tune-coarse-rerun'):
    by_setting.setdefault(setting(r), {}).setdefault(r['dataset'], []).append(r)
rows = []
for init in ['baseline', 'partial', 'full']:
    for row, by_dataset in by_setting.items():
        if row[0] != init:
            continue
        if [len(by_dataset.get(d, [])) for d in 'AB'] != [4, 4]:
            raise SystemExit('%s: not 4 runs on each dataset' % (row,))
        means = [mean_final(by_dataset[d]) for d in 'AB']
        rows.append(list(row) + [num(m) for m in means] + [num(st.mean(means))])
table('coarse, rerun (tune-coarse-rerun.csv)',
      ['init', 'library covariance', 'combine', 's', 'A: 4 tasks', 'B: 4 tasks', 'mean of A and B'],
      rows)
