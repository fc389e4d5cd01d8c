"""Speed of the `reprise` module against movement_primitives (0.9.1), and the learner's ask/tell
cost per sample, measured side by side in one run (a benchmark, not a test).

    pip install ./clients/python && pip install --no-deps movement-primitives scipy
    python3 clients/python/bench_python.py

- fit: 20 demonstrations of 7 joints x 200 steps on 10 basis functions per joint (70 weights).
  reprise's `imitate` (ridge per demonstration, then mean and covariance) against the same
  operation in movement_primitives (its `weights` per demonstration, then numpy's mean and
  covariance) and against its `imitate` (EM, what its users call).
- evaluation: the mean trajectory and its variance at 1000 times.
- ask/tell: the pusher's shape (18 weights, 60 samples per iteration), an objective that returns
  at once; the whole loop per sample (sampling and REPS update included) against a 1 ms rollout,
  and the binding's part alone (a repeated `ask`, which returns the pending samples).
Prints one line per measure and a JSON summary as the last line.
"""

import json
import sys
import time

import numpy as np

import reprise

try:
    from movement_primitives.promp import ProMP as MpProMP
except ImportError:  # the ratios need it; the learner's numbers do not
    MpProMP = None


def best(f, repeat=5, number=1):
    """The fastest of `repeat` runs of `number` calls, per call (s)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            f()
        times.append((time.perf_counter() - t0) / number)
    return min(times)


def main():
    out = {}
    n_dims, n_w, n_demos, n_steps = 7, 10, 20, 200
    rs = np.random.RandomState(0)
    t = np.linspace(0.0, 1.0, n_steps)
    T = np.tile(t, (n_demos, 1))
    Y = np.cumsum(rs.randn(n_demos, n_steps, n_dims), axis=1) * 0.01
    h = -1.0 / (8.0 * n_w**2 * np.log(0.7))
    ours = reprise.ProMP(n_dims, n_w, width=np.sqrt(h))
    fit = best(lambda: ours.imitate(T, Y), number=5)
    out["reprise_fit_s"] = fit
    print(f"fit      reprise imitate:                     {fit * 1e3:9.3f} ms")
    t_eval = np.linspace(0.0, 1.0, 1000)
    ev = best(lambda: ours.mean_trajectory(t_eval), number=20)
    var = best(lambda: ours.var_trajectory(t_eval), number=20)
    out.update(reprise_mean_trajectory_s=ev, reprise_var_trajectory_s=var)
    print(f"eval     reprise mean_trajectory (1000):      {ev * 1e3:9.3f} ms")
    print(f"eval     reprise var_trajectory (1000):       {var * 1e3:9.3f} ms")
    if MpProMP is not None:
        theirs = MpProMP(n_dims, n_w)

        def same_fit():
            W = np.array([theirs.weights(T[i].copy(), Y[i], lmbda=1e-6) for i in range(n_demos)])
            return W.mean(axis=0), np.cov(W.T, bias=True)

        mp_fit = best(same_fit)
        mp_em = best(lambda: MpProMP(n_dims, n_w).imitate(T.copy(), Y), repeat=1)
        theirs.from_weight_distribution(ours.weight_mean, ours.weight_cov)
        mp_ev = best(lambda: theirs.mean_trajectory(t_eval.copy()), number=5)
        mp_var = best(lambda: theirs.var_trajectory(t_eval.copy()), repeat=2)
        out.update(mp_fit_s=mp_fit, mp_imitate_em_s=mp_em, mp_mean_trajectory_s=mp_ev,
                   mp_var_trajectory_s=mp_var, fit_speedup=mp_fit / fit,
                   fit_speedup_vs_em=mp_em / fit, mean_trajectory_speedup=mp_ev / ev,
                   var_trajectory_speedup=mp_var / var)
        print(f"fit      mp weights + mean/cov:               {mp_fit * 1e3:9.3f} ms   x{mp_fit / fit:.1f}")
        print(f"fit      mp imitate (EM):                     {mp_em * 1e3:9.3f} ms   x{mp_em / fit:.1f}")
        print(f"eval     mp mean_trajectory (1000):           {mp_ev * 1e3:9.3f} ms   x{mp_ev / ev:.1f}")
        print(f"eval     mp var_trajectory (1000):            {mp_var * 1e3:9.3f} ms   x{mp_var / var:.1f}")
    else:
        print("movement_primitives is not installed: no ratios", file=sys.stderr)

    d, s, iters = 18, 60, 200

    def loop():
        l = reprise.Learner(np.zeros(d), 0.25 * np.eye(d), iterations=iters, samples=s,
                            seed=1, progress=False)
        while not l.done:
            X = l.ask()
            l.tell(-X[:, 0] ** 2, -float(l.mean[0]) ** 2)

    per_sample = best(loop, repeat=3) / (iters * s + iters + 1)
    l = reprise.Learner(np.zeros(d), 0.25 * np.eye(d), iterations=iters, samples=s, progress=False)
    l.ask()
    ask_again = best(lambda: l.ask(), number=2000) / s
    out.update(asktell_per_sample_s=per_sample, asktell_share_of_1ms=per_sample / 1e-3,
               binding_ask_per_sample_s=ask_again)
    print(f"learner  ask/tell loop per sample (18 x 60):  {per_sample * 1e6:9.3f} us   "
          f"{100 * per_sample / 1e-3:.3f} % of a 1 ms evaluation (sampling and REPS included)")
    print(f"learner  the binding's ask per sample:        {ask_again * 1e6:9.3f} us")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
