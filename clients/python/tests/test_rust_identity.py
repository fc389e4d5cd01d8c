"""The module equals the Rust program bit for bit: the learner's checkpoint for the same seed and
rewards (failed episodes included), ProMP weight samples and the PRNG stream. The reference is
the example `reference_run` of reprise-learn, built and run here with cargo (skipped without
cargo)."""

import json
import shutil

import numpy as np
import pytest

import reprise

D = 5


def reward(w):
    # the example's objective, with the same float operations in the same order
    s = 0.0
    for i, x in enumerate(w.tolist()):
        d = x - 0.1 * (i + 1)
        s += d * d
    return -s


@pytest.fixture(scope="module")
def reference(tmp_path_factory, root=None):
    from conftest import rust_example

    if shutil.which("cargo") is None:
        pytest.skip("cargo is not installed: the Rust reference cannot be built")
    out = tmp_path_factory.mktemp("rust")
    done = rust_example("reference_run", str(out))
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_the_learner_writes_the_rust_checkpoint_byte_for_byte(reference, tmp_path):
    path = tmp_path / "checkpoint.json"
    l = reprise.Learner(np.zeros(D), 0.5 * np.eye(D), iterations=12, samples=8, epsilon=0.5,
                        floor=1e-8, seed=11, fingerprint="python-reference", checkpoint=path,
                        progress=False)
    while not l.done:
        it = l.iteration
        X = l.ask()
        r = np.array([reward(x) for x in X])
        if it % 3 == 1 and len(r):
            r[it % 8] = np.nan
        l.tell(r, reward(l.mean))
    with open(reference["checkpoint"], "rb") as f:
        rust = f.read()
    assert path.read_bytes() == rust
    assert sum(rec["failed"] for rec in l.records) == 4


def test_promp_samples_and_the_prng_stream_equal_rust(reference):
    mean = 0.1 * np.arange(8)
    cov = np.full((8, 8), 0.01)
    np.fill_diagonal(cov, 0.06)
    p = reprise.ProMP(2, 4, duration=1.0).from_weight_distribution(mean, cov)
    np.testing.assert_array_equal(p.sample_weights(3, 5), np.array(reference["promp_samples"]))
    np.testing.assert_array_equal(reprise.Rng(7).normal(6), np.array(reference["gaussians"]))
    np.testing.assert_array_equal(reprise.Rng(7, 3).normal(4), np.array(reference["stream_gaussians"]))
