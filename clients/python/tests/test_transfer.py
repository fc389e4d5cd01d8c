"""Transfer from a library: k-NN on descriptors, partial, full and baseline starts, each checked
against the formulas of section III.C written in numpy."""

import numpy as np
import pytest

import reprise
from conftest import demos


def library(n=5, j=2, b=5):
    skills = []
    for i in range(n):
        T, Y = demos(n_demos=4, n_steps=30, n_dims=j, seed=10 + i)
        skills.append(reprise.ProMP(j, b).imitate(T, Y + 0.2 * i))
    return skills


def test_knn_is_nearest_first_with_ties_to_the_lower_index():
    rs = np.random.RandomState(2)
    desc = rs.randn(6, 40, 2)
    desc[4] = desc[1]  # a tie: 1 before 4
    query = desc[1] + 0.01 * rs.randn(40, 2)
    d = np.sqrt(((desc - query) ** 2).sum(axis=(1, 2)))
    expected = np.argsort(d, kind="stable")[:4]
    got = reprise.knn(desc, query, 4)
    np.testing.assert_array_equal(got, expected)
    assert got.dtype == np.int64 and list(got[:2]) == [1, 4]
    with pytest.raises(ValueError, match="k = 7"):
        reprise.knn(desc, query, 7)
    with pytest.raises(ValueError, match=r"query has shape \(39, 2\); expected \(n_points, 2\) = \(40, 2\)"):
        reprise.knn(desc, query[:39], 2)


def test_partial_transfer_is_the_mean_with_an_isotropic_covariance():
    skills = library()
    mean, cov = reprise.partial_transfer(skills, [0, 3], 0.25)
    np.testing.assert_allclose(mean, (skills[0].weight_mean + skills[3].weight_mean) / 2, atol=1e-15)
    np.testing.assert_array_equal(cov, 0.25 * np.eye(10))


@pytest.mark.parametrize("combine", [None, "average", 50])
def test_full_transfer_scales_the_combined_covariance(combine):
    skills = library()
    sel = [1, 2, 4]
    mean, cov = reprise.full_transfer(skills, sel, 0.5, combine)
    mus = np.array([skills[i].weight_mean for i in sel])
    mu = mus.mean(axis=0)
    share = {None: 1.0, "average": 0.0, 50: 0.5}[combine]
    sig = sum(skills[i].weight_cov + share * np.outer(m - mu, m - mu) for i, m in zip(sel, mus)) / 3
    np.testing.assert_allclose(mean, mu, atol=1e-14)
    np.testing.assert_allclose(cov, 0.5 / sig.max() * sig, rtol=1e-12, atol=1e-15)


def test_baseline_blends_the_library_mean_and_random_parameters_by_the_basis_at_zero():
    skills = library()
    mu_r = np.random.RandomState(4).randn(10)
    mean, cov = reprise.baseline_start(skills, mu_r, 0.3)
    psi0, _ = skills[0].basis(np.array([0.0]))
    lam = np.tile(psi0[0] / psi0[0].max(), 2)
    mu_n = np.mean([s.weight_mean for s in skills], axis=0)
    np.testing.assert_allclose(mean, lam * mu_n + (1 - lam) * mu_r, atol=1e-14)
    np.testing.assert_array_equal(cov, 0.3 * np.eye(10))


def test_a_transferred_start_feeds_the_learner():
    skills = library()
    mean, cov = reprise.full_transfer(skills, reprise.knn(np.random.RandomState(0).randn(5, 3, 2), np.zeros((3, 2)), 2), 0.1)
    l = reprise.Learner(mean, cov, iterations=3, samples=4, progress=False)
    assert l.ask().shape == (4, 10)


def test_bad_libraries_are_value_errors():
    skills = library(n=2)
    with pytest.raises(ValueError, match="skills is empty"):
        reprise.partial_transfer([], [0], 0.1)
    with pytest.raises(ValueError, match=r"skills\[1\] has 3 dims x 5 weights"):
        reprise.partial_transfer([skills[0], reprise.ProMP(3, 5)], [0], 0.1)
    with pytest.raises(ValueError, match=r"skills\[1\] is not a reprise.ProMP"):
        reprise.partial_transfer([skills[0], "x"], [0], 0.1)
    with pytest.raises(ValueError, match="skill index 5"):
        reprise.full_transfer(skills, [5], 0.1)
    with pytest.raises(ValueError, match="scale"):
        reprise.partial_transfer(skills, [0], 0.0)
    with pytest.raises(ValueError, match="a blend is 0 to 100"):
        reprise.full_transfer(skills, [0], 0.1, 101)
    with pytest.raises(ValueError, match="at most 16"):
        reprise.partial_transfer([skills[0]] * 17, [0], 0.1)
