# Do two runs of the same cells agree, bit for bit, for as long as both ran?
#   python3 docs/results/same-prefix.py PACK_OR_FOLDER PACK_OR_FOLDER
# (from the repository's root; no packages). Each argument is a pack (results.jsonl.gz) or a folder
# holding one, or one per subfolder (shard-*/, or r0-shard-*/ and r1-shard-*/ of a plan run one
# repeat at a time). Every cell id in both must have the same fingerprint
# but for its number of iterations and its stop rule (else the two are different cells under one
# id, and the script stops): a run that a stop rule ended is the prefix of the run without it.
# Over the first n iterations (n the shorter run's length) the reward of the mean, the mean sample
# reward and the count of failed rollouts are compared, and the shorter run's final reward with the
# longer run's reward of the mean after n updates (a cell's seed is its identity, not its length,
# so a longer run repeats a shorter one and goes on). Prints the count that agree and, for each
# cell that does not, the first iteration that differs.
import glob, gzip, json, os, sys


def load(arg):
    packs = [arg] if arg.endswith('.gz') else sorted(
        glob.glob(os.path.join(arg, 'results.jsonl.gz'))
        + glob.glob(os.path.join(arg, '*', 'results.jsonl.gz')))
    assert packs, 'no pack in ' + arg
    cells = {}
    for r in (json.loads(l) for p in packs for l in gzip.open(p, 'rt')):
        assert r['cell'] not in cells, 'cell %s twice in %s' % (r['cell'], arg)
        cells[r['cell']] = r
    return cells


def identity(r):
    fp, version = r['fingerprint'].split(' v', 1)
    fp = json.loads(fp)
    del fp['iterations']
    fp.pop('stop', None)
    return fp, version


a, b = load(sys.argv[1]), load(sys.argv[2])
common = sorted(a.keys() & b.keys())
differ = []
for cell in common:
    assert identity(a[cell]) == identity(b[cell]), 'cell %s: two different fingerprints' % cell
    n = min(len(a[cell]['reward_of_mean']), len(b[cell]['reward_of_mean']))
    first = next((i for i in range(n) if any(a[cell][f][i] != b[cell][f][i]
                                             for f in ('reward_of_mean', 'mean_reward', 'failed'))),
                 None)
    # each run's reward of the mean after n updates: its final reward if it ran n iterations
    at = [r['final_reward'] if len(r['reward_of_mean']) == n else r['reward_of_mean'][n]
          for r in (a[cell], b[cell])]
    if first is not None or at[0] != at[1]:
        differ.append((cell, n if first is None else first, n, at))
print('%d cells in both (%d and %d in each); %d agree bit for bit, %d differ'
      % (len(common), len(a), len(b), len(common) - len(differ), len(differ)))
for cell, first, n, (x, y) in differ:
    print('  %s: first differs at iteration %d (from 0); after %d updates %.6f (first argument)'
          ' against %.6f' % (cell, first, n, x, y))
