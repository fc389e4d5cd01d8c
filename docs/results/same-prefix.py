# Do two runs of the same cells agree, bit for bit, for as long as both ran?
#   python3 docs/results/same-prefix.py PACK_OR_FOLDER PACK_OR_FOLDER
# (from the repository's root; no packages). Each argument is a pack (results.jsonl.gz) or a folder
# holding one, or one per shard-*/ folder. For every cell id in both, over the first n iterations
# (n the shorter run's length) the reward of the mean and the mean sample reward are compared, and
# the shorter run's final reward against the longer run's reward of the mean after n updates (a
# cell's seed is its identity, not its length, so a longer run repeats a shorter one and goes on).
# Prints the count that agree and, for each cell that does not, the first iteration that differs.
import glob, gzip, json, os, sys


def load(arg):
    packs = [arg] if arg.endswith('.gz') else sorted(
        glob.glob(os.path.join(arg, 'results.jsonl.gz'))
        + glob.glob(os.path.join(arg, 'shard-*', 'results.jsonl.gz')))
    assert packs, 'no pack in ' + arg
    return {r['cell']: r for p in packs for r in map(json.loads, gzip.open(p, 'rt'))}


a, b = load(sys.argv[1]), load(sys.argv[2])
common = sorted(a.keys() & b.keys())
differ = []
for cell in common:
    short, long = sorted((a[cell], b[cell]), key=lambda r: len(r['reward_of_mean']))
    n = len(short['reward_of_mean'])
    first = next((i for i in range(n)
                  if short['reward_of_mean'][i] != long['reward_of_mean'][i]
                  or short['mean_reward'][i] != long['mean_reward'][i]), None)
    ends = long['final_reward'] if len(long['reward_of_mean']) == n else long['reward_of_mean'][n]
    if first is not None or short['final_reward'] != ends:
        differ.append((cell, n if first is None else first, short['final_reward'], ends))
print('%d cells in both (%d and %d in each); %d agree bit for bit, %d differ'
      % (len(common), len(a), len(b), len(common) - len(differ), len(differ)))
for cell, first, x, y in differ:
    print('  %s: first differs at iteration %d; final %.6f against %.6f' % (cell, first, x, y))
