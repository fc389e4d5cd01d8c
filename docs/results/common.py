# What the table scripts of docs/results share (`import common`: python3 puts a script's own folder
# first on its path). Standard library only.


def num(x, digits=3):
    """A figure as the page prints it: fixed digits, and a true minus sign (U+2212)."""
    return ('%.*f' % (digits, x)).replace('-', '\u2212')


def print_table(header, rows):
    """A markdown table: the header, its rule, then the rows; an empty cell prints as `| |`."""
    for row in [header, ['---'] * len(header)] + rows:
        print('|' + ''.join(' %s |' % c if c else ' |' for c in row).replace(' --- |', '---|'))


def it95(curve, final):
    """The first iteration whose reward of the mean closes 95 % of the run's improvement from its
    start to `final`, 0 when the run got worse, the curve's length when never: as `reprise sweep
    merge` counts it (host-sim/src/eval/sweep/summary.rs)."""
    if final <= curve[0]:
        return 0
    level = curve[0] + 0.95 * (final - curve[0])
    return next((i for i, x in enumerate(curve) if x >= level), len(curve))
