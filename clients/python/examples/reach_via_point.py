"""A learned skill in Python: a 3-link planar arm reaches a goal through a via-point.

    pip install ./clients/python
    python3 clients/python/examples/reach_via_point.py

A ProMP of 3 joints x 6 basis functions is fitted to five rough demonstrations (straight joint
interpolations towards the goal), conditioned on the via-point's inverse kinematics, and its
weights are then learned with REPS by ask/tell against a forward-kinematics objective in numpy:
the hand's distance to the via-point at mid-movement and to the goal at the end. One episode in
ten is declared failed (NaN), as a real robot's would be. Prints the reward before and after.
"""

import numpy as np

import reprise

LINKS = np.array([0.5, 0.4, 0.3])
VIA, GOAL = np.array([0.3, 0.7]), np.array([-0.4, 0.6])
T = np.linspace(0.0, 2.0, 101)  # a 2 s movement


def hand(q):
    """Hand positions (n, 2) of joint angles q (n, 3)."""
    a = np.cumsum(q, axis=1)
    return np.stack([(LINKS * np.cos(a)).sum(axis=1), (LINKS * np.sin(a)).sum(axis=1)], axis=1)


def reward(promp, w):
    q = promp.trajectory_from_weights(T, w)
    x = hand(q)
    return -(np.sum((x[50] - VIA) ** 2) + np.sum((x[-1] - GOAL) ** 2)) - 1e-3 * np.sum(np.diff(q, axis=0) ** 2)


def main():
    rs = np.random.RandomState(0)
    start = np.array([0.3, 0.8, 0.6])
    ends = [np.array([1.2, 0.9, 0.8]) + 0.1 * rs.randn(3) for _ in range(5)]
    Y = np.array([start + np.outer(T / 2.0, e - start) for e in ends])  # (5, 101, 3)
    promp = reprise.ProMP(3, 6, duration=2.0).imitate(np.tile(T, (5, 1)), Y)
    promp = promp.condition_position(np.array([0.5, 1.0, 0.7]), y_cov=0.05 * np.eye(3), t=1.0)

    learner = reprise.Learner(promp.weight_mean, 0.05 * np.eye(18), iterations=60, samples=30,
                              seed=1, progress=True)
    first = reward(promp, learner.mean)
    episode = 0
    while not learner.done:
        X = learner.ask()
        r = np.array([reward(promp, x) for x in X])
        episode += len(r)
        r[rs.rand(len(r)) < 0.1] = np.nan  # failed episodes
        learner.tell(r, reward(promp, learner.mean))
    print(f"reward of the mean: {first:.4f} at the start, {learner.final_reward:.4f} learned "
          f"({learner.iteration} iterations, {episode} episodes, "
          f"{sum(r['failed'] for r in learner.records)} failed)")


if __name__ == "__main__":
    main()
