# The ablation's table of docs/results.md ("Ablation: the estimator and the combination rule"):
#   python3 docs/results/ablation-table.py   (from the repository's root)
# The four estimator x combine rows are the ablation's summary.csv (`reprise sweep merge` of
# docs/results/paper/ablation; the test `docs_results` rebuilds it from the pack). B's shipped rule,
# blend10, is not in the ablation's plan: its row, and partial transfer with k = 2 for comparison,
# are the large library's cells of the same 10 targets and repeats 1-2 (r0, r1), read from its pack
# (docs/results/paper/large/results.jsonl.gz), with it95 as `reprise sweep merge` counts it
# (host-sim/src/eval/sweep/summary.rs). Mean ± population std over the 20 runs; it95: the mean
# per run, one decimal. The test `docs_scripts` checks the output against the page.
import statistics as st

from common import find, it95, num, pack, print_table, read_summary

ablation = read_summary('docs/results/paper/ablation/summary.csv')

large = {}  # (dataset, init, rule) -> [(final, it95)] over repeats 1-2
for r, fp in pack('docs/results/paper/large/results.jsonl.gz'):
    repeat = r['cell'][-3:]
    if fp['init'] == 'baseline' or len(fp['library']) != 2 or repeat not in ('-r0', '-r1'):
        continue
    rule = 'blend10' if r['cell'].endswith('-blend10' + repeat) else fp['combine']
    large.setdefault((fp['dataset'], fp['init'], rule), []).append(
        (r['final_reward'], it95(r['reward_of_mean'], r['final_reward'])))


def from_large(d, init, rule):
    runs = large[(d, init, rule)]
    assert len(runs) == 20, (d, init, rule, len(runs))
    fins = [f for f, _ in runs]
    return '%s ± %.3f' % (num(st.mean(fins)), st.pstdev(fins)), st.mean(i for _, i in runs)


rows = []
for est, label, comb, clabel in [('ml', 'maximum likelihood', 'mixture', 'mixture'),
                                 ('ml', 'maximum likelihood', 'average', 'average'),
                                 ('iw', 'inverse-Wishart (shipped)', 'mixture',
                                  'mixture (shipped on A)'),
                                 ('iw', 'inverse-Wishart', 'average', 'average')]:
    both = [find(ablation, dataset=d, library='large', k=2, init='full', estimator=est,
                 combine=comb) for d in 'AB']
    finals = ['%s ± %.3f' % (num(float(r['final_mean'])), float(r['final_std'])) for r in both]
    its = ' / '.join('%.1f' % float(r['it95_mean']) for r in both)
    rows.append([label, clabel, finals[0], finals[1], its])
fin, its = from_large('B', 'full', 'blend10')
rows.append(['inverse-Wishart (shipped)', 'average + 10 % of the spread, `blend10` (shipped on B)',
             '—', fin, '— / %.1f' % its])
print_table(['library covariance', 'combine', 'A', 'B', 'it95 A / B'], rows)
print()
print('Partial transfer with k = 2 (the large library, same 10 targets x 2 repeats): A %s, B %s.'
      % (from_large('A', 'partial', 'mixture')[0], from_large('B', 'partial', 'mixture')[0]))
# On A the ablation's inverse-Wishart/mixture cells are the large library's full k = 2 cells (the
# same identity, so the same result): check it.
a = find(ablation, dataset='A', library='large', k=2, init='full', estimator='iw',
         combine='mixture')
fin, its = from_large('A', 'full', 'mixture')
assert fin == '%s ± %.3f' % (num(float(a['final_mean'])), float(a['final_std'])), fin
assert abs(its - float(a['it95_mean'])) < 1e-9, its
