# The large library's summary table of docs/results.md ("Large library: summary"), from the
# summary.csv that `reprise sweep merge` writes (the test `docs_results` rebuilds that file from the
# committed pack; the test `docs_scripts` checks this table against the page):
#   python3 docs/results/summary-table.py docs/results/paper/large/summary.csv
# Means ± stds over a setting's runs (10 targets x 5 repeats); `reached it` and `saved vs baseline`
# are shares of those runs, in whole percent.
import csv
import sys

from common import num, pm, print_table


with open(sys.argv[1]) as f:
    print_table(
        ['dataset', 'setting', 'start', 'final (200)', 'it95 (per run)', 'it95 (mean curve)',
         'iterations to the baseline level', 'reached it', 'saved vs baseline'],
        [[
            row['dataset'],
            row['setting'].removeprefix('large '),
            pm(row, 'start'),
            pm(row, 'final'),
            pm(row, 'it95', 1),
            row['curve_it95'],
            '%s ± %s' % (num(float(row['it_to_baseline_final']), 1),
                         num(float(row['it_to_baseline_std']), 1)),
            '%.0f %%' % (100 * float(row['reached_baseline'])),
            '%.0f %%' % (100 * float(row['samples_saved_vs_baseline'])),
        ] for row in csv.DictReader(f)])
