# The `wide` grid's iterations to the validation baseline's level, and the table docs/results.md
# copies ("Full transfer from nine skills: a wider search"):
#   python3 docs/results/tune-wide.py   (from the repository's root)
# Each curve is the reward of the mean per iteration (0 = the start); a run's level is its task's
# baseline final reward; 200 = never reached. Columns: dataset, task, init, k, s, epsilon, seed,
# final reward, the curve (';'-separated).
import gzip, statistics as st
from common import num, print_table, to_level
rows = [l.strip().split(',') for l in gzip.open('docs/results/tune-wide-curves.csv.gz', 'rt')]
runs = {}
for d, task, init, k, s, epsilon, seed, fin, curve in rows:
    c = [float(x) for x in curve.split(';')]
    runs[(d, int(task), init, float(s))] = (float(fin), c)
means = {}  # (dataset, init, s) -> (mean final, mean iterations to the level), for the table
for d in 'AB':
    tasks = sorted({t for (dd, t, i, s) in runs if dd == d and i == 'Baseline'})
    base = {t: runs[(d, t, 'Baseline', s)] for (dd, t, i, s) in runs if dd == d and i == 'Baseline'}
    print(d, 'tasks', tasks, 'baseline final %.3f' % st.mean(base[t][0] for t in tasks))
    for init in ['Partial', 'Full']:
        for s in [0.5, 1.0, 2.0]:
            have = [t for t in tasks if (d, t, init, s) in runs]
            if not have: continue
            its = [to_level(runs[(d, t, init, s)][1], base[t][0]) for t in have]
            fins = [runs[(d, t, init, s)][0] for t in have]
            means[(d, init, s)] = (st.mean(fins), st.mean(its))
            print('  %-7s s=%.1f final %.3f  iterations to the level %s  mean %.1f'
                  % (init, s, st.mean(fins), its, st.mean(its)))
# The table of docs/results.md ("Full transfer from nine skills: a wider search"), from the same
# means.
print()
table = []
for init, label, note in [('Partial', 'partial k = 9', 'shipped'),
                          ('Full', 'full k = 9', 'before')]:
    for s in [0.5, 1.0, 2.0]:
        row = [label, '%g' % s + (' (%s)' % note if s == 0.5 else '')]
        for d in 'AB':
            fin, its = means[(d, init, s)]
            row += [num(fin), '%.1f' % its]
        table.append(row)
print_table(['init', 's', 'A: mean final over 8 tasks', "A: iterations to the baseline's level",
             'B: mean final over 8 tasks', "B: iterations to the baseline's level"], table)
