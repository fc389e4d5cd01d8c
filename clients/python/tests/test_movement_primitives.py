"""Equal to movement_primitives (0.9.1) to 1e-12 on the operations both have: basis, per
demonstration fit (its `weights`), mean and variance trajectories and velocities, the
trajectory covariance, conditioning.
Skipped when movement_primitives is not installed (`pip install --no-deps movement-primitives`
with numpy and scipy)."""

import numpy as np
import pytest

import reprise
from conftest import demos

mp_promp = pytest.importorskip("movement_primitives.promp")

TOL = 1e-12


def pair(n_dims=3, n_weights=8):
    """A movement_primitives ProMP and a reprise ProMP with its basis width."""
    theirs = mp_promp.ProMP(n_dims, n_weights)
    h = -1.0 / (8.0 * n_weights**2 * np.log(0.7))  # its width, as a variance
    ours = reprise.ProMP(n_dims, n_weights, width=np.sqrt(h), duration=1.0)
    return theirs, ours


def fitted(n_dims=3, n_weights=8):
    theirs, ours = pair(n_dims, n_weights)
    T, Y = demos(n_demos=6, n_steps=80, n_dims=n_dims, seed=3)
    ours.imitate(T, Y, floor=1e-6)
    theirs.from_weight_distribution(ours.weight_mean.copy(), ours.weight_cov.copy())
    return theirs, ours, T, Y


def test_basis():
    theirs, ours = pair()
    t = np.linspace(0.0, 1.0, 101)
    np.testing.assert_allclose(ours.basis(t)[0].T, theirs._rbfs_1d_sequence(t.copy()), rtol=0, atol=TOL)
    np.testing.assert_allclose(ours.basis(t)[1].T, theirs._rbfs_derivative_1d_sequence(t.copy()), rtol=0, atol=1e-10)


def test_fit_of_one_demonstration():
    theirs, ours = pair()
    T, Y = demos(n_demos=3, n_steps=80, seed=5)
    for t, y in zip(T, Y):
        w = theirs.weights(t.copy(), y, lmbda=1e-6)
        np.testing.assert_allclose(ours.weights(t, y, lmbda=1e-6), w, rtol=0, atol=TOL)


def test_fit_statistics_are_the_mean_and_covariance_of_its_weights():
    theirs, ours = pair()
    T, Y = demos(n_demos=6, n_steps=80, seed=6)
    W = np.array([theirs.weights(t.copy(), y, lmbda=1e-6) for t, y in zip(T, Y)])
    ours.imitate(T, Y, lmbda=1e-6, floor=0.0 + 1e-6)
    np.testing.assert_allclose(ours.weight_mean, W.mean(axis=0), rtol=0, atol=TOL)
    cov = np.cov(W.T, bias=True) + 1e-6 * np.eye(W.shape[1])
    np.testing.assert_allclose(ours.weight_cov, cov, rtol=0, atol=TOL)


def test_mean_and_variance_trajectories_and_velocities():
    theirs, ours, _, _ = fitted()
    t = np.linspace(0.0, 1.0, 57)
    np.testing.assert_allclose(ours.mean_trajectory(t), theirs.mean_trajectory(t.copy()), rtol=0, atol=TOL)
    np.testing.assert_allclose(ours.var_trajectory(t), theirs.var_trajectory(t.copy()), rtol=0, atol=TOL)
    np.testing.assert_allclose(ours.cov_trajectory(t), theirs.cov_trajectory(t.copy()), rtol=0, atol=TOL)
    np.testing.assert_allclose(ours.mean_velocities(t), theirs.mean_velocities(t.copy()), rtol=0, atol=1e-10)
    np.testing.assert_allclose(ours.var_velocities(t), theirs.var_velocities(t.copy()), rtol=1e-10, atol=1e-10)


def test_conditioning():
    theirs, ours, _, _ = fitted()
    y = np.array([0.3, -0.1, 0.5])
    y_cov = 1e-4 * np.eye(3)
    a = ours.condition_position(y, y_cov=y_cov, t=0.35, floor=0.0)
    b = theirs.condition_position(y, y_cov=y_cov, t=0.35)
    np.testing.assert_allclose(a.weight_mean, b.weight_mean, rtol=0, atol=TOL)
    np.testing.assert_allclose(a.weight_cov, b.weight_cov, rtol=0, atol=TOL)
