"""Bad input raises ValueError naming the argument, its shape and the expected one; no Rust panic
ever reaches Python (a panic would surface as pyo3's PanicException, a BaseException)."""

import numpy as np
import pytest

import reprise


@pytest.fixture
def p():
    return reprise.ProMP(3, 6).from_weight_distribution(np.zeros(18), np.eye(18))


def test_wrong_shapes_name_the_argument_and_both_shapes(p):
    with pytest.raises(ValueError, match=r"^y_mean has shape \(2,\); expected \(n_dims,\) = \(3,\)$"):
        p.condition_position(np.zeros(2))
    with pytest.raises(ValueError, match=r"^weights has shape \(18, 1\); expected \(n_weights,\) = \(18,\)$"):
        p.trajectory_from_weights(np.linspace(0, 1, 5), np.zeros((18, 1)))
    with pytest.raises(ValueError, match=r"^Ys\[1\] has shape \(10, 2\); expected \(n_steps, n_dims\) = \(\*, 3\)$"):
        p.imitate(None, [np.zeros((10, 3)), np.zeros((10, 2))])
    with pytest.raises(ValueError, match=r"^T has shape \(5, 2\); expected \(n_steps,\)$"):
        p.mean_trajectory(np.zeros((5, 2)))
    with pytest.raises(ValueError, match=r"^cov has shape \(4, 3\); expected \(n_weights, n_weights\) = \(4, 4\)$"):
        reprise.Learner(np.zeros(4), np.zeros((4, 3)))


def test_wrong_dtypes_and_values_are_refused(p):
    with pytest.raises(ValueError, match=r"^T has dtype complex128 and shape \(3,\); expected float64"):
        p.mean_trajectory(np.zeros(3, dtype=complex))
    with pytest.raises(ValueError, match=r"^T has dtype <U1"):
        p.mean_trajectory(np.array(["a", "b"]))
    with pytest.raises(ValueError, match=r"^T is not an array of numbers"):
        p.mean_trajectory([[0.0, 1.0], [0.5]])
    with pytest.raises(ValueError, match=r"^T\[2\] is NaN; T \(shape \(4,\)\) must hold finite numbers$"):
        p.mean_trajectory(np.array([0.0, 0.1, np.nan, 0.3]))
    with pytest.raises(ValueError, match=r"^cov\[1, 0\] is inf"):
        reprise.Learner(np.zeros(2), np.array([[1.0, 0.0], [np.inf, 1.0]]))
    # integer arrays and lists are numbers
    np.testing.assert_array_equal(p.mean_trajectory([0, 1]), np.zeros((2, 3)))


def test_bad_settings_are_value_errors(p):
    with pytest.raises(ValueError, match="width"):
        reprise.ProMP(3, 6, width=0.0)
    with pytest.raises(ValueError, match="duration"):
        reprise.ProMP(3, 6, duration=float("nan"))
    with pytest.raises(ValueError, match="covariance ="):
        p.imitate(None, [np.zeros((5, 3))], covariance="em")
    with pytest.raises(ValueError, match="samples must be at least 2"):
        reprise.Learner(np.zeros(2), np.eye(2), samples=1)
    with pytest.raises(ValueError, match="129 weights"):
        reprise.Learner(np.zeros(129), np.eye(129))
    with pytest.raises(ValueError, match="positive definite"):
        reprise.Learner(np.zeros(2), np.array([[1.0, 2.0], [2.0, 1.0]]))
    with pytest.raises(ValueError, match="positive definite"):
        p.from_weight_distribution(np.zeros(18), -np.eye(18))
    with pytest.raises(ValueError, match="random_state"):
        p.sample_weights(2, "seed")
    with pytest.raises(ValueError, match="at least 2 steps"):
        p.imitate(None, [np.zeros((1, 3))])
    with pytest.raises(ValueError, match="even steps"):
        p.imitate([np.array([0.0, 0.1, 0.5, 1.0])], [np.zeros((4, 3))])
    with pytest.raises(ValueError, match="state is not a learner state"):
        reprise.Learner.from_state("{}")


def test_negative_and_huge_sizes_counts_and_seeds_are_value_errors_naming_the_argument(p):
    """Not OverflowError: every size, count or seed is refused by name, with the range expected."""
    D = np.random.RandomState(0).randn(3, 5, 2)
    cases = [
        (lambda: reprise.ProMP(-1, 6), r"^n_dims is -1; expected an integer from 0 to \d+$"),
        (lambda: reprise.ProMP(3, -6), r"^n_weights_per_dim is -6; expected an integer from 0"),
        (lambda: reprise.ProMP(2**70), r"^n_dims is beyond 2\*\*64 - 1; expected an integer from 0"),
        (lambda: reprise.ProMP(-(2**70)), r"^n_dims is below -2\*\*63; expected"),
        (lambda: p.sample_weights(-1, 0), r"^n_samples is -1; expected"),
        (lambda: p.sample_trajectories([0.0, 0.5], -2, 0), r"^n_samples is -2; expected"),
        (lambda: reprise.Rng(-1), r"^seed is -1; expected a seed, an integer from 0 to 2\*\*64 - 1$"),
        (lambda: reprise.Rng(2**64), r"^seed is beyond 2\*\*64 - 1; expected a seed"),
        (lambda: reprise.Rng(1, -3), r"^stream is -3; expected a seed"),
        (lambda: reprise.Rng(0).normal(-1), r"^n is -1; expected"),
        (lambda: reprise.Rng(0).uniform(-4), r"^n is -4; expected"),
        (lambda: reprise.Learner(np.zeros(2), np.eye(2), iterations=-1), r"^iterations is -1; expected"),
        (lambda: reprise.Learner(np.zeros(2), np.eye(2), samples=-20), r"^samples is -20; expected"),
        (lambda: reprise.Learner(np.zeros(2), np.eye(2), seed=-7), r"^seed is -7; expected a seed"),
        (lambda: reprise.Learner(np.zeros(2), np.eye(2), stop=(-3, 0.1)), r"^stop's window is -3; expected"),
        (lambda: reprise.Learner.from_state(reprise.Learner(np.zeros(2), np.eye(2), progress=False).state(),
                                            iterations=-2), r"^iterations is -2; expected"),
        (lambda: reprise.knn(D, D[0], -1), r"^k is -1; expected"),
    ]
    for call, message in cases:
        with pytest.raises(ValueError, match=message):
            call()
    # ints of every kind still work, floats are still a TypeError
    assert reprise.ProMP(np.int64(3), np.uint8(6)).n_weights == 18
    assert reprise.Rng(2**64 - 1, 2**63).normal(2).shape == (2,)
    with pytest.raises(TypeError):
        reprise.ProMP(3.0, 6)


BAD = [np.nan, np.inf, -np.inf, 1e308, -1e308, 0.0, -1.0, 1e-320]


def arrays(shape):
    yield np.zeros(shape)
    for v in BAD:
        yield np.full(shape, v)
    yield np.zeros(tuple(s + 1 for s in shape))
    yield np.zeros(shape + (1,))
    yield np.zeros(shape, dtype=np.float32)
    yield np.zeros(shape, dtype=np.int64)
    yield np.zeros(shape, dtype=bool)
    yield np.zeros(shape, dtype=object)
    yield "not an array"
    yield None


def test_no_panic_reaches_python_on_any_of_many_bad_inputs(p):
    """Every call either succeeds or raises an ordinary Exception: a PanicException derives from
    BaseException only, so `except Exception` would let it through and fail the test."""
    calls = []
    for a in arrays((18,)):
        calls.append(lambda a=a: p.trajectory_from_weights([0.0, 0.5], a))
        calls.append(lambda a=a: p.from_weight_distribution(a, np.eye(18)))
    for a in arrays((18, 18)):
        calls.append(lambda a=a: reprise.ProMP(3, 6).from_weight_distribution(np.zeros(18), a))
        calls.append(lambda a=a: reprise.Learner(np.zeros(18), a, progress=False))
    for a in arrays((3,)):
        calls.append(lambda a=a: p.condition_position(a, t=0.5))
        calls.append(lambda a=a: p.condition_position(np.zeros(3), y_cov=np.diag(a) if isinstance(a, np.ndarray) and a.ndim == 1 else a))
    for a in arrays((7,)):
        calls.append(lambda a=a: p.mean_trajectory(a))
        calls.append(lambda a=a: p.var_velocities(a))
        calls.append(lambda a=a: p.sample_trajectories(a, 2, 0))
    for a in arrays((10, 3)):
        calls.append(lambda a=a: p.imitate(None, [a, np.zeros((10, 3))]))
        calls.append(lambda a=a: p.imitate(None, [a], covariance="inverse_wishart"))
    for v in BAD:
        calls.append(lambda v=v: p.condition_position(np.zeros(3), t=v))
        calls.append(lambda v=v: p.condition_position(np.zeros(3), t=0.5, t_max=v))
        calls.append(lambda v=v: p.condition_position(np.zeros(3), floor=v))
        calls.append(lambda v=v: p.imitate(None, [np.ones((5, 3))], lmbda=v))
        calls.append(lambda v=v: reprise.ProMP(2, 4, width=v))
        calls.append(lambda v=v: reprise.ProMP(2, 4, duration=v))
        calls.append(lambda v=v: reprise.ProMP(2, 4, obs_var=v))
        calls.append(lambda v=v: reprise.Learner(np.zeros(2), np.eye(2), epsilon=v, progress=False))
        calls.append(lambda v=v: reprise.Learner(np.zeros(2), np.eye(2), floor=v, progress=False))
        calls.append(lambda v=v: reprise.Learner(np.zeros(2), np.eye(2), stop=(3, v), progress=False))
        calls.append(lambda v=v: reprise.Learner(np.full(2, v), np.eye(2) * 1e300, progress=False))
    l = reprise.Learner(np.zeros(3), np.eye(3), iterations=3, samples=4, progress=False)
    for a in arrays((4,)):
        calls.append(lambda a=a: l.tell(a, 0.0))
    for v in BAD:
        calls.append(lambda v=v: l.tell(np.zeros(4), v))
    for n in [0, 1, 1000]:
        calls.append(lambda n=n: p.sample_weights(n, 1))
    outcomes = {"ok": 0, "error": 0}
    for call in calls:
        try:
            call()
            outcomes["ok"] += 1
        except Exception:  # noqa: BLE001 - every ordinary error is fine; a panic is not one
            outcomes["error"] += 1
    assert outcomes["error"] > 100 and outcomes["ok"] > 10, outcomes
