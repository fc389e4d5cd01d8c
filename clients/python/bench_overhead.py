"""The overhead of driving Reprise from outside, per sample, against the cost of a rollout.

    python3 clients/python/bench_overhead.py --reprise target/release/reprise

Runs ``reprise serve --client-init`` on the pusher's shape (18 weights, 60 samples per iteration),
with either encoding of the samples, and a client that returns at once (the return ``-w_0^2``),
and reads from the server's ``done`` message where its time went: sampling and REPS updates
(``learner``), the checkpoint written and flushed after every tell (``files``), and everything
else (``protocol``: reading, parsing and writing the messages, the pipe, and the Python client
decoding the samples and encoding the returns). The first two are the learner's own costs, which
``reprise learn`` pays as well (``reprise bench learner`` measures them in process); the
protocol's overhead is the third. The rollout it is compared with is ``reprise bench rollout``'s
single-thread median on dataset A.
Prints one line per measure and a JSON summary as the last line.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reprise_client import Server, vectors  # noqa: E402


def served(reprise: str, iterations: int, samples: int, encoding: str) -> dict:
    with tempfile.TemporaryDirectory() as out:
        command = [reprise, "serve", "--out", out, "--client-init", "--encoding", encoding,
                   "--iterations", str(iterations), "--samples", str(samples)]
        d = 18
        init = {"mean": [0.0] * d,
                "cov": [[0.25 if r == c else 0.0 for c in range(d)] for r in range(d)],
                "joints": 3, "basis_per_joint": 6, "duration_s": 5.0}
        t0 = time.perf_counter()
        with Server(command, stderr=subprocess.DEVNULL) as server:
            msg = server.init(init)
            binary = encoding == "base64"
            while msg["type"] == "ask":
                xs, mean = vectors(msg)
                returns = [-x[0] * x[0] for x in xs]
                msg = server.tell(msg["iteration"], returns, -mean[0] * mean[0], binary=binary)
        wall = time.perf_counter() - t0
        t = msg["timing"]
        n = t["evaluations"]
        return {
            "evaluations": n,
            "wall_us_per_sample": 1e6 * wall / n,
            "protocol_us_per_sample": 1e6 * t["protocol_s"] / n,
            "learner_us_per_sample": 1e6 * t["learner_s"] / n,
            "files_us_per_sample": 1e6 * t["files_s"] / n,
        }


def rollout_ms(reprise: str) -> float:
    cmd = [reprise, "bench", "rollout", "--dataset", "A", "--threads", "1", "--json"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])["ms_per_rollout"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reprise", default=os.environ.get("REPRISE", "reprise"))
    ap.add_argument("--iterations", type=int, default=100)
    ap.add_argument("--samples", type=int, default=60)
    ap.add_argument("--rounds", type=int, default=3, help="best of this many runs")
    a = ap.parse_args()
    ms = rollout_ms(a.reprise)
    summary = {"rollout_us": 1e3 * ms, "load_average_1m": os.getloadavg()[0]}
    for encoding in ("numbers", "base64"):
        runs = [served(a.reprise, a.iterations, a.samples, encoding) for _ in range(a.rounds)]
        best = min(runs, key=lambda r: r["protocol_us_per_sample"])
        share = best["protocol_us_per_sample"] / (1e3 * ms)
        print(f"--encoding {encoding}: {best['evaluations']} evaluations ({a.iterations} "
              f"iterations of {a.samples} samples and the mean), best of {a.rounds}:")
        us = {k: best[f"{k}_us_per_sample"] for k in ("protocol", "learner", "files", "wall")}
        print(f"  protocol (messages, pipe, Python client): {us['protocol']:8.2f} us per sample"
              f" = {100 * share:.2f} % of a rollout")
        print(f"  learner (sampling, REPS update):          {us['learner']:8.2f} us per sample")
        print(f"  checkpoint after every tell:              {us['files']:8.2f} us per sample")
        print(f"  wall time seen by the client:             {us['wall']:8.2f} us per sample")
        summary[encoding] = {**best, "protocol_share_of_rollout": share}
    print(f"a rollout (dataset A, one thread, reprise bench rollout): {1e3 * ms:.1f} us; "
          "goal: protocol <= 1 %")
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
