# The large library's summary table of docs/results.md ("Large library: summary"), from the
# summary.csv that `reprise sweep merge` writes and the settings.csv beside it (the test
# `docs_results` rebuilds both from the committed pack; the test `docs_scripts` checks this table
# against the page):
#   python3 docs/results/summary-table.py docs/results/paper/large/summary.csv
# Means ± stds over a setting's runs (10 targets x 5 repeats); `reached it` and `saved vs baseline`
# are shares of those runs, in whole percent.
import sys

from common import name, num, pm, print_table, read_summary

rows = read_summary(sys.argv[1])
assert all(r['library'] == 'large' and r['estimator'] is None for r in rows), \
    'the table names the large library\'s starts only'
print_table(
    ['dataset', 'setting', 'start', 'final (200)', 'it95 (per run)', 'it95 (mean curve)',
     'iterations to the baseline level', 'reached it', 'saved vs baseline'],
    [[
        row['dataset'],
        name(row['init'], row['k']),
        pm(row, 'start'),
        pm(row, 'final'),
        pm(row, 'it95', 1),
        row['curve_it95'],
        '%s ± %s' % (num(float(row['it_to_baseline_final']), 1),
                     num(float(row['it_to_baseline_std']), 1)),
        '%.0f %%' % (100 * float(row['reached_baseline'])),
        '%.0f %%' % (100 * float(row['samples_saved_vs_baseline'])),
    ] for row in rows])
