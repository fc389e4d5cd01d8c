"""ProMPs of any shape from Python: fit (both estimators), evaluation, conditioning, sampling with
the core's PRNG, blob export. Each reference is written from the formulas in numpy, not read
from the module."""

import numpy as np
import pytest

import reprise
from conftest import demos


def basis_matrix(p, t):
    """psi of `p` at phases t (n_steps, B), from the core's formula."""
    c = np.linspace(0.0, 1.0, p.n_weights_per_dim)
    g = np.exp(-((t[:, None] - c[None, :]) ** 2) / (2 * p.width**2))
    return g / g.sum(axis=1, keepdims=True)


@pytest.mark.parametrize("shape", [(1, 4), (3, 6), (7, 8), (8, 16), (2, 13)])
def test_every_shape_fits_and_evaluates(shape):
    j, b = shape
    T, Y = demos(n_demos=5, n_steps=40, n_dims=j)
    p = reprise.ProMP(j, b).imitate(T, Y)
    assert (p.n_dims, p.n_weights_per_dim, p.n_weights) == (j, b, j * b)
    assert p.weight_mean.shape == (j * b,)
    assert p.weight_cov.shape == (j * b, j * b)
    t = np.linspace(0, 1, 17)
    assert p.mean_trajectory(t).shape == (17, j)
    assert p.var_trajectory(t).shape == (17, j)
    assert p.mean_velocities(t).shape == (17, j)
    assert p.var_velocities(t).shape == (17, j)
    assert p.cov_positions(t).shape == (17, j, j)


@pytest.mark.parametrize("shape", [(0, 6), (9, 6), (3, 3), (3, 17)])
def test_unsupported_shapes_are_refused_by_name(shape):
    with pytest.raises(ValueError, match=r"n_dims = .*n_weights_per_dim = .*1 to 8 dims of 4 to 16"):
        reprise.ProMP(*shape)


def test_fit_is_ridge_regression_then_mean_and_maximum_likelihood_covariance():
    T, Y = demos(n_demos=7, n_steps=60, n_dims=2)
    p = reprise.ProMP(2, 6, width=0.15)
    psi = basis_matrix(p, T[0])
    lam = 1e-6
    W = []
    for y in Y:
        sol = np.linalg.solve(psi.T @ psi + lam * np.eye(6), psi.T @ y)  # (B, J)
        W.append(sol.T.ravel())
    W = np.array(W)
    p.imitate(T, Y, lmbda=lam, floor=1e-6)
    np.testing.assert_allclose(p.weight_mean, W.mean(axis=0), rtol=0, atol=1e-10)
    S = (W - W.mean(axis=0)).T @ (W - W.mean(axis=0))
    np.testing.assert_allclose(p.weight_cov, S / 7 + 1e-6 * np.eye(12), rtol=0, atol=1e-10)
    np.testing.assert_allclose(p.weights(T[0], Y[0], lmbda=lam), W[0], rtol=0, atol=1e-10)


def test_inverse_wishart_is_the_posterior_mean():
    T, Y = demos(n_demos=3, n_steps=30, n_dims=2)
    ml = reprise.ProMP(2, 5).imitate(T, Y, floor=0.0 + 1e-12)
    nu, s2 = 4.0, 0.02
    iw = reprise.ProMP(2, 5).imitate(
        T, Y, covariance="inverse_wishart", prior_weight=nu, prior_variance=s2
    )
    np.testing.assert_array_equal(iw.weight_mean, ml.weight_mean)
    S = (ml.weight_cov - 1e-12 * np.eye(10)) * 3
    expected = (nu * s2 * np.eye(10) + S) / (nu + 3)
    np.testing.assert_allclose(iw.weight_cov, expected, rtol=0, atol=1e-12)
    # a single demonstration: the prior's covariance shrunk by nu / (nu + 1)
    one = reprise.ProMP(2, 5).imitate(T[:1], Y[:1], covariance="inverse_wishart",
                                      prior_weight=nu, prior_variance=s2)
    np.testing.assert_allclose(one.weight_cov, nu / (nu + 1) * s2 * np.eye(10), rtol=1e-14)


def test_mean_variance_and_velocities_follow_the_basis():
    T, Y = demos(n_demos=6, n_steps=50, n_dims=3)
    p = reprise.ProMP(3, 7, duration=2.0, obs_var=1e-3).imitate(T, Y)
    t = np.linspace(0.0, 2.0, 23)
    psi, dpsi = p.basis(t)
    W = p.weight_mean.reshape(3, 7)
    np.testing.assert_allclose(p.mean_trajectory(t), psi @ W.T, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p.mean_velocities(t), dpsi @ W.T, rtol=0, atol=1e-12)
    C = p.weight_cov
    for j in range(3):
        blk = C[7 * j:7 * j + 7, 7 * j:7 * j + 7]
        var = np.einsum("nb,bc,nc->n", psi, blk, psi) + 1e-3
        np.testing.assert_allclose(p.var_trajectory(t)[:, j], var, rtol=1e-12, atol=1e-14)
        dvar = np.einsum("nb,bc,nc->n", dpsi, blk, dpsi)
        np.testing.assert_allclose(p.var_velocities(t)[:, j], dvar, rtol=1e-12, atol=1e-14)
    # the whole trajectory's covariance: Psi^T Sigma Psi + obs_var I, joint-major, its diagonal the
    # variance trajectory; Psi the block-diagonal (n_weights, n_dims * n_steps) basis matrix
    n = len(t)
    Psi = np.zeros((21, 3 * n))
    for j in range(3):
        Psi[7 * j:7 * j + 7, n * j:n * j + n] = psi.T
    full = p.cov_trajectory(t)
    assert full.shape == (3 * n, 3 * n)
    np.testing.assert_allclose(full, Psi.T @ C @ Psi + 1e-3 * np.eye(3 * n), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(np.diag(full).reshape(3, n).T, p.var_trajectory(t), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(full, full.T, rtol=1e-12, atol=1e-14)  # symmetric to rounding
    # velocities are per second: the finite difference of the mean over time
    fine = np.linspace(0.5, 0.5 + 1e-6, 2)
    y = p.mean_trajectory(fine)
    np.testing.assert_allclose((y[1] - y[0]) / 1e-6, p.mean_velocities(fine[:1])[0], rtol=1e-4)


def test_conditioning_passes_through_the_via_point_and_leaves_the_original():
    T, Y = demos(n_demos=8, n_steps=50, n_dims=2)
    p = reprise.ProMP(2, 8).imitate(T, Y)
    before = p.weight_mean.copy()
    y = np.array([0.7, -0.3])
    q = p.condition_position(y, y_cov=1e-8 * np.eye(2), t=0.4, floor=1e-9)
    np.testing.assert_allclose(q.mean_trajectory(np.array([0.4]))[0], y, atol=1e-5)
    assert q.var_trajectory(np.array([0.4]))[0].max() < 1e-5
    np.testing.assert_array_equal(p.weight_mean, before)
    # the Kalman form written out
    psi, _ = p.basis(np.array([0.4]))
    Phi = np.zeros((16, 2))
    Phi[:8, 0] = psi[0]
    Phi[8:, 1] = psi[0]
    S = p.weight_cov
    K = S @ Phi @ np.linalg.inv(1e-8 * np.eye(2) + Phi.T @ S @ Phi)
    np.testing.assert_allclose(q.weight_mean, before + K @ (y - Phi.T @ before), atol=1e-9)


def test_sampling_uses_the_core_prng_so_a_seed_repeats():
    A = np.random.RandomState(1).randn(10, 10)
    p = reprise.ProMP(2, 5).from_weight_distribution(np.linspace(-1, 1, 10), A @ A.T / 10 + np.eye(10))
    a = p.sample_weights(4, 3)
    b = p.sample_weights(4, reprise.Rng(3))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, p.sample_weights(4, 4))
    # a reprise.Rng is advanced: two draws of 2 are one draw of 4
    r = reprise.Rng(3)
    np.testing.assert_array_equal(np.vstack([p.sample_weights(2, r), p.sample_weights(2, r)]), a)
    # w = mu + L e with e the core's normals in index order
    e = reprise.Rng(3).normal(4 * 10).reshape(4, 10)
    L = np.linalg.cholesky(p.weight_cov)
    np.testing.assert_allclose(a, p.weight_mean + e @ L.T, rtol=0, atol=1e-12)
    t = np.linspace(0, 1, 9)
    traj = p.sample_trajectories(t, 4, 3)
    assert traj.shape == (4, 9, 2)
    np.testing.assert_allclose(traj[2], p.trajectory_from_weights(t, a[2]), atol=0)


def test_blob_export_checks_the_robot(root):
    robot = str(root / "host-sim" / "robots" / "planar-pusher.toml")
    # a gentle movement inside the pusher's limits, 5 s at its 4 ms tick
    p = reprise.ProMP(3, 6, duration=5.0)
    mean = np.concatenate([np.linspace(0.0, 0.3, 6), np.linspace(0.2, -0.2, 6), np.zeros(6)])
    p.from_weight_distribution(mean, np.eye(18) * 1e-3)
    blob = p.to_blob(robot)
    assert isinstance(blob, bytes) and blob[:4] == b"RPRS" and len(blob) == 128
    with pytest.raises(ValueError, match="basis functions per joint"):
        reprise.ProMP(3, 7, duration=5.0).to_blob(robot)
    far = reprise.ProMP(3, 6, duration=5.0).from_weight_distribution(mean + 5.0, np.eye(18))
    with pytest.raises(ValueError, match="exceeds the robot"):
        far.to_blob(robot)
    with pytest.raises(ValueError, match="whole number"):
        reprise.ProMP(3, 6, duration=5.001).from_weight_distribution(mean, np.eye(18)).to_blob(robot)


def test_the_module_carries_no_rapier():
    """A user who wants ProMPs and the learner imports no Rapier: none of its code is linked into
    the module (its panic locations would name rapier2d), and importing it imports no pusher."""
    import pathlib
    import subprocess
    import sys

    lib = next(pathlib.Path(reprise.__file__).parent.glob("reprise*.so"), None)
    if lib is None:
        pytest.skip("no shared library beside the module (not a Linux build)")
    assert b"rapier2d" not in lib.read_bytes()
    done = subprocess.run(
        [sys.executable, "-c", "import sys, reprise; print(sorted(m for m in sys.modules if 'pusher' in m))"],
        capture_output=True, text=True, check=True,
    )
    assert done.stdout.strip() == "[]"
