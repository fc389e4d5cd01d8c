"""A toy objective for ``reprise serve``: a two-joint ProMP (4 basis functions per joint, 8
weights) learns to pass a joint-space via-point, evaluated in pure Python.

    python3 clients/python/toy_via_point.py --reprise target/release/reprise --out toy-run

The return of weights w is ``-(|q(0.5) - via|^2 + |q(0) - start|^2 + |q(1) - end|^2)`` with
``q(z)`` the ProMP's joint positions at phase z (the normalised Gaussian basis of Reprise's
core). The learned skill's descriptor is the hand path of a planar two-link arm. Prints the
return of the initial and of the learned mean; ``--stop-after N`` goes away after N tells
(run it again to resume).
"""

from __future__ import annotations

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reprise_client import learn  # noqa: E402

JOINTS = 2
BASIS = 4
START = [0.0, 0.0]
VIA = [0.8, -0.5]
END = [0.3, 0.4]


def psi(z: float) -> list:
    """The normalised Gaussian basis at phase z: centres b / (B - 1), width 1 / (B - 1)."""
    h = 1.0 / (BASIS - 1)
    g = [math.exp(-((z - b / (BASIS - 1)) ** 2) / (2 * h * h)) for b in range(BASIS)]
    s = sum(g)
    return [x / s for x in g]


def position(w: list, z: float) -> list:
    p = psi(z)
    return [sum(p[b] * w[j * BASIS + b] for b in range(BASIS)) for j in range(JOINTS)]


def objective(w: list) -> float:
    cost = 0.0
    for z, target in ((0.0, START), (0.5, VIA), (1.0, END)):
        q = position(w, z)
        cost += sum((a - b) ** 2 for a, b in zip(q, target))
    return -cost


def hand_path(w: list, points: int = 5) -> list:
    path = []
    for i in range(points):
        q = position(w, i / (points - 1))
        path.append([0.3 * math.cos(q[0]) + 0.25 * math.cos(q[0] + q[1]),
                     0.3 * math.sin(q[0]) + 0.25 * math.sin(q[0] + q[1])])
    return path


def init(scale: float = 0.25) -> dict:
    d = JOINTS * BASIS
    return {
        "mean": [0.0] * d,
        "cov": [[scale if r == c else 0.0 for c in range(d)] for r in range(d)],
        "joints": JOINTS,
        "basis_per_joint": BASIS,
        "duration_s": 1.0,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reprise", default=os.environ.get("REPRISE", "reprise"),
                    help="the reprise program (default: $REPRISE or reprise on PATH)")
    ap.add_argument("--out", required=True, help="the run's folder")
    ap.add_argument("--iterations", type=int, default=40)
    ap.add_argument("--samples", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--encoding", default="numbers", choices=["numbers", "base64"])
    ap.add_argument("--stop-after", type=int, default=None,
                    help="go away after this many tells (run again to resume)")
    a = ap.parse_args()
    command = [a.reprise, "serve", "--out", a.out, "--client-init",
               "--iterations", str(a.iterations), "--samples", str(a.samples),
               "--seed", str(a.seed), "--encoding", a.encoding]
    done = learn(command, objective, init=init(), descriptor=hand_path, max_tells=a.stop_after)
    if done is None:
        print(f"stopped after {a.stop_after} tells; run again to resume")
        return 0
    print(f"return of the initial mean {done['start_return']:.6f}, "
          f"of the learned mean {done['final_return']:.6f}; skill in {done['skill']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
