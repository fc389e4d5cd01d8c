# What the table scripts of docs/results share (`import common`: python3 puts a script's own folder
# first on its path). Standard library only.
import csv
import gzip
import json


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


def setting(setup):
    """The setting of a run's setup as summary.csv names it (without the preset): `baseline`,
    `k=2 full`, …."""
    return 'baseline' if setup['init'] == 'baseline' else 'k=%d %s' % (setup['k'], setup['init'])


def read_summary(path, prefix=''):
    """{(dataset, setting): row} of a sweep's `summary.csv`, each setting label without `prefix`."""
    with open(path) as f:
        return {(r['dataset'], r['setting'].removeprefix(prefix)): r for r in csv.DictReader(f)}


def small_label(n, init):
    """The summary label of a small-library setting: `small N=2 k=2 full`, `small N=1 baseline`."""
    return 'small N=%d ' % n + ('baseline' if init == 'baseline' else 'k=%d %s' % (n, init))


def estimator_tag(setup):
    """The short name of a run's library estimator, as the ablation's labels give it: `ml`, `iw`."""
    return {'maximum-likelihood': 'ml', 'inverse-wishart': 'iw'}[setup['estimator']['kind']]
