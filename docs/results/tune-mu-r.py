# The `mu-r` grid (docs/results.md, "The baseline's random parameters"):
#   python3 docs/results/tune-mu-r.py   (from the repository's root)
#
# The baseline with its random parameters mu_r drawn sigma_r = 0.5 (shipped), 1 or 2 rad around
# mu_N, and partial transfer from nine skills (the mean of the nine nearest of the ten skills, near
# the baseline's mu_N of all ten, without a random part), on the eight validation tasks, 200
# iterations, seeds 1-3. Per sigma_r, computed like the large library's summary
# (host-sim/src/eval/sweep/summary.rs) with the seeds as repeats: a task's baseline level is the
# mean final reward of its baseline runs; iterations to it count until the reward of the mean first
# reaches it, 200 when never; saved = 1 - partial's mean / the baseline's own mean. Curve columns:
# dataset, task, init, k, s, epsilon, seed, final reward, the curve (';'-separated), sigma_r.
import gzip, statistics as st
from common import to_level

runs = {}
for line in gzip.open('docs/results/tune-mu-r-curves.csv.gz', 'rt'):
    d, task, init, k, s, eps, seed, fin, curve, sigma = line.strip().split(',')
    key = (d, init, float(sigma) if init == 'Baseline' else None)
    runs.setdefault(key, {}).setdefault(int(task), []).append(
        (float(fin), [float(x) for x in curve.split(';')]))


print('| dataset | baseline sigma_r (rad) | tasks x seeds | baseline start | partial k = 9 start '
      '| baseline final | baseline: iterations to its level | partial k = 9 final '
      '| partial k = 9: iterations to it | partial k = 9 reached it | saved |')
print('|---|---|---|---|---|---|---|---|---|---|---|')
for d in 'AB':
    partial = runs.get((d, 'Partial', None), {})
    for sigma in sorted(s for (dd, i, s) in runs if dd == d and i == 'Baseline'):
        base = runs[(d, 'Baseline', sigma)]
        # only tasks whose every run of both settings has finished (a cut-off grid)
        tasks = [t for t in sorted(base) if len(base[t]) == 3 and len(partial.get(t, [])) == 3]
        if not tasks:
            continue
        level = {t: st.mean(f for f, _ in base[t]) for t in tasks}
        own = [to_level(c, level[t]) for t in tasks for _, c in base[t]]
        its = [to_level(c, level[t]) for t in tasks for _, c in partial[t]]
        row = ('| %s | %.1f | %d x 3 | %.3f | %.3f | %.3f | %.1f | %.3f | %.1f | %d of %d '
               '| %.0f %% |')
        print(row % (d, sigma, len(tasks), st.mean(c[0] for t in tasks for _, c in base[t]),
                     st.mean(c[0] for t in tasks for _, c in partial[t]), st.mean(level.values()),
                     st.mean(own), st.mean(f for t in tasks for f, _ in partial[t]),
                     st.mean(its), sum(i < 200 for i in its), len(its),
                     100 * (1 - st.mean(its) / st.mean(own))))
