"""The pusher from Python: rewards and descriptors bit-identical to the Rust program's for the
same weights and target (the example `pusher_reference` of reprise-sim, built and run here with
cargo; skipped without cargo), for any thread count; bad input is a ValueError naming the
argument; no panic reaches Python."""

import json
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import reprise_pusher as rp

ROOT = pathlib.Path(__file__).resolve().parents[4]


def bits(xs):
    return np.array(xs, dtype=np.uint64).view(np.float64)


@pytest.fixture(scope="module")
def reference():
    if shutil.which("cargo") is None:
        pytest.skip("cargo is not installed: the Rust reference cannot be built")
    # Built with the features of the whole workspace, as `cargo test --workspace` builds it, so
    # that after that build nothing compiles again (with `-p reprise-sim` alone the features
    # differ and about two minutes of compiling follow).
    build = subprocess.run(
        ["cargo", "build", "-q", "--workspace", "--example", "pusher_reference",
         "--message-format=json"],
        cwd=ROOT, capture_output=True, text=True, check=False,
    )
    assert build.returncode == 0, build.stderr
    exes = [m["executable"] for m in map(json.loads, build.stdout.splitlines())
            if m.get("reason") == "compiler-artifact"
            and m["target"]["name"] == "pusher_reference" and m.get("executable")]
    assert len(exes) == 1, exes
    done = subprocess.run(exes, cwd=ROOT, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.parametrize("dataset", ["A", "B"])
def test_rewards_and_descriptors_equal_the_rust_program_bit_for_bit(reference, dataset):
    ref = reference[dataset]
    W = bits(ref["weights_bits"]).reshape(-1, rp.WEIGHTS)
    means, _, _ = rp.library(dataset)
    np.testing.assert_array_equal(W[:10], means)  # the batch starts with the library's means
    rewards, descriptors, failed = rp.rollouts(W, dataset, task=ref["task"])
    assert rewards.shape == (len(W),) and descriptors.shape == (len(W), rp.DESCRIPTOR_POINTS, 2)
    assert rewards.view(np.uint64).tolist() == ref["rewards_bits"]
    assert descriptors.ravel().view(np.uint64).tolist() == ref["descriptors_bits"]
    assert failed.tolist() == ref["failed"]
    assert failed[-1] and rewards[-1] == rp.failed_reward(dataset)  # the refused weights
    assert not failed[:-1].any()


def test_the_results_do_not_depend_on_the_thread_count():
    means, _, _ = rp.library("A")
    W = np.vstack([means, means[::-1] + 0.03])
    one = rp.rollouts(W, "A", task=5, threads=1)
    two = rp.rollouts(W, "A", task=5, threads=2)
    pool = rp.rollouts(W, "A", task=5)
    for a, b, c in zip(one, two, pool):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, c)
    # and in input order: a single rollout equals its row of the batch
    r, d, f = rp.rollouts(W[7:8], "A", task=5, threads=1)
    assert r[0] == one[0][7] and (d[0] == one[1][7]).all() and f[0] == one[2][7]


def test_a_tasks_target_is_its_library_skills_descriptor_and_the_reward_is_the_papers():
    means, covs, descriptors = rp.library("B")
    assert means.shape == (10, 18) and covs.shape == (10, 18, 18) and descriptors.shape == (10, 125, 2)
    np.testing.assert_array_equal(covs, covs.transpose(0, 2, 1))
    a, b = rp.reward_weights("B")
    r_task, d_task, _ = rp.rollouts(means, "B", task=4)
    r_path, d_path, _ = rp.rollouts(means, "B", target=descriptors[3])
    np.testing.assert_array_equal(r_task, r_path)
    # each skill's mean executes its own descriptor
    np.testing.assert_array_equal(d_task, descriptors)
    # -(a ||T* - o|| + b ||e - o||): the task term is zero for the target's own skill, so its
    # reward is the best of the batch
    assert np.argmax(r_task) == 3
    assert r_task[3] <= 0 and r_task[3] > rp.failed_reward("B")
    target = descriptors[3]
    task_term = np.sqrt(((target - d_task) ** 2).sum(axis=(1, 2)))
    assert (-a * task_term >= r_task).all()  # the pushing term only lowers the reward


def test_an_empty_batch_and_list_input():
    r, d, f = rp.rollouts(np.zeros((0, 18)), "A", task=1)
    assert r.shape == (0,) and d.shape == (0, 125, 2) and f.shape == (0,)
    means, _, _ = rp.library("A")
    r1, _, _ = rp.rollouts(means[:2].tolist(), "a", task=2)
    r2, _, _ = rp.rollouts(means[:2], "A", task=2)
    np.testing.assert_array_equal(r1, r2)


def test_bad_input_names_the_argument_and_both_shapes():
    W = np.zeros((2, 18))
    with pytest.raises(ValueError, match=r"^weights has shape \(2, 17\); expected \(n, n_weights\) = \(\*, 18\)$"):
        rp.rollouts(np.zeros((2, 17)), "A", task=1)
    with pytest.raises(ValueError, match=r"^weights has shape \(18,\); expected \(n, n_weights\) = \(\*, 18\)$"):
        rp.rollouts(np.zeros(18), "A", task=1)
    with pytest.raises(ValueError, match=r"^weights has dtype complex128 and shape \(2, 18\)"):
        rp.rollouts(np.zeros((2, 18), dtype=complex), "A", task=1)
    with pytest.raises(ValueError, match=r"^weights\[1, 4\] is NaN; weights \(shape \(2, 18\)\) must hold finite numbers$"):
        bad = W.copy()
        bad[1, 4] = np.nan
        rp.rollouts(bad, "A", task=1)
    with pytest.raises(ValueError, match=r"^dataset is \"C\"; expected \"A\" or \"B\""):
        rp.rollouts(W, "C", task=1)
    with pytest.raises(ValueError, match=r"^task is 11; dataset A has tasks 1 to 10$"):
        rp.rollouts(W, "A", task=11)
    with pytest.raises(ValueError, match=r"^task is -1; expected an integer from 1"):
        rp.rollouts(W, "A", task=-1)
    with pytest.raises(ValueError, match=r"^task is 0; expected an integer from 1"):
        rp.rollouts(W, "A", task=0)
    with pytest.raises(ValueError, match=r"^task is beyond 2\*\*64 - 1"):
        rp.rollouts(W, "A", task=2**70)
    with pytest.raises(ValueError, match=r"^target has shape \(124, 2\); expected \(n_points, 2\) = \(125, 2\)$"):
        rp.rollouts(W, "A", target=np.zeros((124, 2)))
    with pytest.raises(ValueError, match=r"^target\[3, 1\] is inf"):
        t = np.zeros((125, 2))
        t[3, 1] = np.inf
        rp.rollouts(W, "A", target=t)
    with pytest.raises(ValueError, match="give one of them"):
        rp.rollouts(W, "A", task=1, target=np.zeros((125, 2)))
    with pytest.raises(ValueError, match="no target"):
        rp.rollouts(W, "A")
    with pytest.raises(ValueError, match=r"^threads is 0; expected an integer from 1"):
        rp.rollouts(W, "A", task=1, threads=0)
    with pytest.raises(ValueError, match=r"^threads is -2; expected an integer from 1"):
        rp.rollouts(W, "A", task=1, threads=-2)
    with pytest.raises(ValueError, match=r"^threads is 100000; expected 1 to 1024$"):
        rp.rollouts(W, "A", task=1, threads=100000)
    with pytest.raises(ValueError, match="dataset"):
        rp.library("a-b")
    with pytest.raises(ValueError, match="dataset"):
        rp.failed_reward("")


def test_weights_the_controller_refuses_are_a_failed_rollout_not_an_error():
    means, _, _ = rp.library("A")
    W = np.vstack([means[0], means[0] + 1e300, np.full(18, -5e6)])
    r, d, f = rp.rollouts(W, "A", task=1)
    assert f.tolist() == [False, True, True]
    assert r[1] == r[2] == rp.failed_reward("A") and np.isfinite(r).all()
    assert np.isfinite(d).all()


BAD = [np.nan, np.inf, -np.inf, 1e308, -1e308, 0.0, -1.0, 1e-320, 1e7]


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


def test_the_module_carries_rapier():
    """The counterpart of the `reprise` module's test that it carries none."""
    lib = next(pathlib.Path(rp.__file__).parent.glob("reprise_pusher*.so"), None)
    if lib is None:
        pytest.skip("no shared library beside the module (not a Linux build)")
    assert b"rapier2d" in lib.read_bytes()


def test_no_panic_reaches_python_on_any_of_many_bad_inputs():
    """Every call either succeeds or raises an ordinary Exception: a PanicException derives from
    BaseException only, so `except Exception` would let it through and fail the test."""
    calls = []
    for a in arrays((2, 18)):
        calls.append(lambda a=a: rp.rollouts(a, "A", task=1))
    for a in arrays((125, 2)):
        calls.append(lambda a=a: rp.rollouts(np.zeros((1, 18)), "B", target=a))
    for t in [None, 0, 1, 10, 11, -1, 2**64, -(2**64), 1.5, "3", True]:
        calls.append(lambda t=t: rp.rollouts(np.zeros((1, 18)), "A", task=t))
        calls.append(lambda t=t: rp.rollouts(np.zeros((1, 18)), "A", task=1, threads=t))
    for d in ["A", "b", "C", "", "AB", None, 1]:
        calls.append(lambda d=d: rp.rollouts(np.zeros((1, 18)), d, task=1))
        calls.append(lambda d=d: rp.library(d))
        calls.append(lambda d=d: rp.reward_weights(d))
    outcomes = {"ok": 0, "error": 0}
    for call in calls:
        try:
            call()
            outcomes["ok"] += 1
        except Exception:  # noqa: BLE001 - every ordinary error is fine; a panic is not one
            outcomes["error"] += 1
    assert outcomes["error"] > 30 and outcomes["ok"] > 10, outcomes
