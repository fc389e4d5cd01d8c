# What the table scripts of docs/results share (`import common`: python3 puts a script's own folder
# first on its path). Standard library only.
import csv
import gzip
import json
import os


def num(x, digits=3):
    """A figure as the page prints it: fixed digits, and a true minus sign (U+2212)."""
    return ('%.*f' % (digits, x)).replace('-', '\u2212')


def print_table(header, rows):
    """A markdown table: the header, its rule, then the rows; an empty cell prints as `| |`."""
    for row in [header, ['---'] * len(header)] + rows:
        print('|' + ''.join(' %s |' % c if c else ' |' for c in row).replace(' --- |', '---|'))


def pm(row, name, digits=3):
    """`mean ± std` of a summary.csv row's `NAME_mean` and `NAME_std`, as the page prints them."""
    return '%s ± %s' % (num(float(row[name + '_mean']), digits),
                        num(float(row[name + '_std']), digits))


def to_level(curve, level):
    """The first iteration whose reward of the mean is at or above `level`, the curve's length
    when none is: as `reprise sweep merge` counts the iterations to a level, which counts the
    plan's iterations (host-sim/src/eval/sweep/summary.rs). So `curve` must span the whole budget:
    a stopped run's curve held at its last mean (`stop-rule.py`'s `held`), never a raw one."""
    return next((i for i, x in enumerate(curve) if x >= level), len(curve))


def it95(curve, final):
    """The first iteration whose reward of the mean closes 95 % of the run's improvement from its
    start to `final`, 0 when the run got worse, the curve's length when never: as `reprise sweep
    merge` counts it (host-sim/src/eval/sweep/summary.rs)."""
    if final <= curve[0]:
        return 0
    return to_level(curve, curve[0] + 0.95 * (final - curve[0]))


def records(lines):
    """(record, its fingerprint's setup) of each line of a sweep pack (results.jsonl)."""
    for line in lines:
        r = json.loads(line)
        yield r, json.loads(r['fingerprint'].split(' v')[0])


def pack(path):
    """[(record, setup)] of a committed pack, `results.jsonl.gz`."""
    with gzip.open(path, 'rt') as f:
        return list(records(f))


def start(setup):
    """The setting of a run's setup as `settings.csv` types it: (init, k), k None for a baseline
    (a baseline's label names no k; its runs have as many sources as their library)."""
    return setup['init'], None if setup['init'] == 'baseline' else setup['k']


def name(init, k):
    """How the tables name a start: `baseline`, `k=2 full`. A page's text only: rows are found by
    their columns (`find`), never by a name."""
    return 'baseline' if init == 'baseline' else 'k=%d %s' % (k, init)


# The typed columns of a setting in settings.csv (`reprise sweep merge` writes them beside
# summary.csv, from host-sim/src/eval/sweep/label.rs, the one place that prints and parses a
# label), and how each reads: a number, a name, or None where the label names none (the size of
# the large library and of `all`, a baseline's k, the estimator and rule of a label without the
# ablation's variant).
SETTING_COLUMNS = {'library': str, 'library_size': int, 'k': int, 'init': str, 'estimator': str,
                   'combine': str}


def read_settings(path):
    """{setting label: its typed columns} of a `settings.csv`."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    assert rows and list(rows[0]) == ['setting', *SETTING_COLUMNS], path
    return {r['setting']: {c: t(r[c]) if r[c] else None for c, t in SETTING_COLUMNS.items()}
            for r in rows}


def read_summary(path, settings=None):
    """The rows of a sweep's `summary.csv` (each a dict of its columns, as text), each with its
    setting's typed columns (`SETTING_COLUMNS`) from the `settings.csv` beside it, or from the
    file `settings` (another summary's, for an old summary that has none beside it). Every label
    of the summary must be there."""
    typed = read_settings(settings or os.path.join(os.path.dirname(path), 'settings.csv'))
    with open(path) as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        assert not set(SETTING_COLUMNS) & set(r), path
        assert r['setting'] in typed, '%s: %r is not in its settings' % (path, r['setting'])
        r.update(typed[r['setting']])
    return rows


def find(rows, **want):
    """The one row of `rows` (`read_summary`'s) whose columns equal `want`, e.g.
    `find(summary, dataset='A', library='large', init='full', k=2)`; none or several fail."""
    found = [r for r in rows if all(r[c] == v for c, v in want.items())]
    assert len(found) == 1, '%d rows with %s' % (len(found), want)
    return found[0]


def check_summary(p, s, where, saved=True):
    """Assert that the figures `p` recomputed from a sweep's runs (`final`, `it95`, `curve_it95`
    and, with `saved`, `saved`) equal its summary row `s`, naming `where` on a difference."""
    assert abs(p['final'] - float(s['final_mean'])) < 1e-6, where
    assert abs(p['it95'] - float(s['it95_mean'])) < 1e-3, where
    assert p['curve_it95'] == int(s['curve_it95']), where
    if saved:
        assert abs(p['saved'] - float(s['samples_saved_vs_baseline'])) < 1e-4, where


def estimator_tag(setup):
    """The short name of a run's library estimator, as runs.csv and settings.csv give it: `ml`,
    `iw`."""
    return {'maximum-likelihood': 'ml', 'inverse-wishart': 'iw'}[setup['estimator']['kind']]
