# The three before → after tables of the large library (docs/results.md, after "Large library (the
# paper's Figure 2): summary"): the rescaled starts (before: the pack of commit 6710a62), the
# wider search of full k = 9 (before: the pack of commit d5c4f10) and A's wider search of full
# k = 1 (before: the pack of commit 802ccf2), against today's pack.
#   python3 docs/results/before-after.py           (from the repository's root; standard library)
#   python3 docs/results/before-after.py extract   (once: writes the "before" extracts from git)
#
# The "before" packs live in git history only (2.7 MB each), so `extract` keeps of each what the
# tables need: its summary.csv as it was committed, and one row per run (dataset, init, k (none
# for a baseline), target, repeat, s, final reward), in docs/results/before-after/. The "after"
# figures are read from the committed pack and summary.csv. An old summary's settings are today's
# large library's, typed by docs/results/paper/large/settings.csv. "Below the baseline" and "within
# 0.02 of partial" pair each run with the run of the same target and repeat, as the claims table
# counts them.
import csv, gzip, os, subprocess, sys
from common import find, name, num, pack, pm, print_table, read_summary, records, start

BEFORE = {'scales': '6710a62', 'k9': 'd5c4f10', 'k1': '802ccf2'}
PACK = 'docs/results/paper/large/results.jsonl.gz'
SUMMARY = 'docs/results/paper/large/summary.csv'
SETTINGS = 'docs/results/paper/large/settings.csv'
OUT = 'docs/results/before-after'
# A setting: its (init, k), as settings.csv types it (common.start), k None for the baseline.
BASELINE = ('baseline', None)


def per_run(runs):
    """(dataset, setting, target, repeat) -> (s, final) of a pack's (record, setup) pairs."""
    return {(fp['dataset'], start(fp), fp['target'], int(r['cell'].rsplit('-r', 1)[1])):
            (fp['scale'], r['final_reward']) for r, fp in runs}


def extract():
    os.makedirs(OUT, exist_ok=True)
    for commit in BEFORE.values():
        old = subprocess.run(['git', 'show', '%s:%s' % (commit, PACK)], check=True,
                             capture_output=True).stdout
        runs = per_run(records(gzip.decompress(old).decode().splitlines()))
        with open('%s/large-%s-finals.csv' % (OUT, commit), 'w', newline='') as f:
            w = csv.writer(f, lineterminator='\n')
            w.writerow(['dataset', 'init', 'k', 'target', 'repeat', 'scale', 'final_reward'])
            for key in sorted(runs):
                (d, (init, k), t, rep) = key
                w.writerow([d, init, k, t, rep, repr(runs[key][0]), repr(runs[key][1])])
        summary = subprocess.run(['git', 'show', '%s:%s' % (commit, SUMMARY)], check=True,
                                 capture_output=True).stdout
        with open('%s/large-%s-summary.csv' % (OUT, commit), 'wb') as f:
            f.write(summary)


def read_finals(commit):
    with open('%s/large-%s-finals.csv' % (OUT, commit)) as f:
        return {(r['dataset'], (r['init'], int(r['k']) if r['k'] else None), int(r['target']),
                 int(r['repeat'])): (float(r['scale']), float(r['final_reward']))
                for r in csv.DictReader(f)}


def summary(path):
    """A large-library summary.csv, typed by today's settings of the large library."""
    return read_summary(path, SETTINGS)


def row(summary, d, setting):
    """The summary row of dataset d's setting (init, k)."""
    return find(summary, dataset=d, library='large', init=setting[0], k=setting[1])


def scale_of(runs, d, setting):
    """The one `s` of a setting's runs."""
    (s,) = {s for (dd, ss, _, _), (s, _) in runs.items() if (dd, ss) == (d, setting)}
    return s


def it95_of_row(r):
    """A summary row's it95 per run, mean ± std (its mean curve's in brackets)."""
    return '%.1f ± %.1f (%d)' % (float(r['it95_mean']), float(r['it95_std']), int(r['curve_it95']))


def below(runs, d, setting, other, margin=0.0):
    """Runs of `setting` below the paired run of `other` minus `margin`, and how many there are."""
    keys = [k for k in runs if k[0] == d and k[1] == setting]
    return sum(runs[k][1] < runs[(d, other, k[2], k[3])][1] - margin for k in keys), len(keys)


if sys.argv[1:] == ['extract']:
    extract()
    sys.exit()

now = per_run(pack(PACK))
after = read_summary(SUMMARY)
# The rescaled starts: baseline and partial k = 9, before at 6710a62.
old = read_finals(BEFORE['scales'])
was = summary('%s/large-%s-summary.csv' % (OUT, BEFORE['scales']))
rows = []
for d in 'AB':
    for setting, shown in [(BASELINE, 'baseline'), (('partial', 9), 'partial k = 9')]:
        s0, s1 = scale_of(old, d, setting), scale_of(now, d, setting)
        b0, b1 = row(was, d, setting), row(after, d, setting)
        runs_below = '—'
        if setting != BASELINE:
            (n0, of0), (n1, of1) = [below(r, d, setting, BASELINE) for r in (old, now)]
            runs_below = '%d of %d → %d of %d' % (n0, of0, n1, of1)
        rows.append([d, shown, '%g → %g' % (s0, s1),
                     '%s → %s' % (pm(b0, 'final'), pm(b1, 'final')), runs_below])
print_table(['dataset', 'setting', '`s` before → after', 'final (200) before → after',
             'below the baseline (runs), before → after'], rows)
# The rescale's own "after" is d5c4f10 (full k = 9 was widened after it): its baseline and
# partial k = 9 runs are today's, and its "saved" figures are the rescale's effect.
mid = read_finals(BEFORE['k9'])
assert all(mid[k][1] == now[k][1] for k in now if k[1] in (BASELINE, ('partial', 9)))
rescaled = summary('%s/large-%s-summary.csv' % (OUT, BEFORE['k9']))
print()
print('"Saved" against the baseline, before (6710a62) → after the rescale (d5c4f10):')
for d in 'AB':
    for s in [(i, k) for k in (1, 2, 9) for i in ('full', 'partial')]:
        print('  %s %s: %.1f %% → %.1f %%' % (
            d, name(*s), 100 * float(row(was, d, s)['samples_saved_vs_baseline']),
            100 * float(row(rescaled, d, s)['samples_saved_vs_baseline'])))
print()

# The wider search of full k = 9, before at d5c4f10.
old = read_finals(BEFORE['k9'])
was = summary('%s/large-%s-summary.csv' % (OUT, BEFORE['k9']))
rows = []
for d in 'AB':
    b0, b1 = row(was, d, ('full', 9)), row(after, d, ('full', 9))
    to = lambda r: '%.1f ± %.1f' % (float(r['it_to_baseline_final']),
                                    float(r['it_to_baseline_std']))
    reached = lambda r: round(float(r['reached_baseline']) * int(r['runs']))
    rows.append([d, '%s → %s' % (pm(b0, 'final'), pm(b1, 'final')),
                 '%s → %s' % (it95_of_row(b0), it95_of_row(b1)), '%s → %s' % (to(b0), to(b1)),
                 '%d → %d of %d' % (reached(b0), reached(b1), int(b1['runs'])),
                 '%.1f %% → %.1f %%' % (100 * float(b0['samples_saved_vs_baseline']),
                                        100 * float(b1['samples_saved_vs_baseline']))])
print_table(['dataset', 'final (200) before → after', 'it95 per run (mean curve)',
             'iterations to the baseline level', 'reached it', 'saved vs baseline'], rows)
print()
print('Full k = 9 within 0.02 of partial k = 9 or above (runs), before (d5c4f10) → after:')
for d in 'AB':
    (n0, of0), (n1, of1) = [below(r, d, ('full', 9), ('partial', 9), 0.02) for r in (old, now)]
    print('  %s: %d of %d → %d of %d' % (d, of0 - n0, of0, of1 - n1, of1))
print()

# A's wider search of full k = 1 (the `edges` grid), before at 802ccf2; B's did not change.
old = read_finals(BEFORE['k1'])
was = summary('%s/large-%s-summary.csv' % (OUT, BEFORE['k1']))
assert all(old[k] == now[k] for k in now if k[:2] != ('A', ('full', 1))), \
    'more than A full k = 1 moved'
b0, b1 = row(was, 'A', ('full', 1)), row(after, 'A', ('full', 1))
(n0, of0), (n1, of1) = [below(r, 'A', ('full', 1), ('partial', 1), 0.02) for r in (old, now)]
rows = [['A', '%g → %g' % (scale_of(old, 'A', ('full', 1)), scale_of(now, 'A', ('full', 1))),
         '%s → %s' % (pm(b0, 'final'), pm(b1, 'final')),
         '%s → %s' % (it95_of_row(b0), it95_of_row(b1)),
         '%d of %d → %d of %d' % (of0 - n0, of0, of1 - n1, of1),
         '%.1f %% → %.1f %%' % (100 * float(b0['samples_saved_vs_baseline']),
                                100 * float(b1['samples_saved_vs_baseline']))]]
print_table(['dataset', '`s` before → after', 'final (200) before → after',
             'it95 per run (mean curve)', 'within 0.02 of partial k = 1 or above (runs)',
             'saved vs baseline'], rows)
print()
print('partial k = 1 (unchanged): final %s, it95 per run (mean curve) %s' % (
    pm(row(after, 'A', ('partial', 1)), 'final'), it95_of_row(row(after, 'A', ('partial', 1)))))
