"""Shared helpers of the tests of the `reprise` module (run: `pytest clients/python/tests`)."""

import json
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def rust_example(name, *args):
    """Build the workspace's example `name` and run it with `args`: its completed process.

    Built with `--workspace`, the features of the whole workspace, as `cargo test --workspace`
    builds it: after that build nothing compiles again (with `-p` alone, the package's own
    features differ and about two minutes of compiling follow)."""
    build = subprocess.run(
        ["cargo", "build", "-q", "--workspace", "--example", name, "--message-format=json"],
        cwd=ROOT, capture_output=True, text=True, check=False,
    )
    assert build.returncode == 0, build.stderr
    exes = [m["executable"] for m in map(json.loads, build.stdout.splitlines())
            if m.get("reason") == "compiler-artifact" and m["target"]["name"] == name
            and m.get("executable")]
    assert len(exes) == 1, f"cargo built no single executable of the example {name}: {exes}"
    return subprocess.run([exes[0], *args], cwd=ROOT, capture_output=True, text=True, check=False)


@pytest.fixture
def root():
    """The repository's root."""
    return ROOT


def demos(n_demos=6, n_steps=51, n_dims=3, seed=0):
    """Smooth demonstrations: (T, Y) of shapes (n_demos, n_steps) and (n_demos, n_steps, n_dims)."""
    rs = np.random.RandomState(seed)
    t = np.linspace(0.0, 1.0, n_steps)
    T = np.tile(t, (n_demos, 1))
    Y = np.empty((n_demos, n_steps, n_dims))
    for i in range(n_demos):
        for j in range(n_dims):
            a, b, c = rs.randn(3)
            Y[i, :, j] = a * np.sin(2 * np.pi * t + b) + c * t * t + 0.1 * j
    return T, Y
