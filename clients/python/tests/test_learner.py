"""The learner in-process: ask/tell on numpy arrays, failed episodes as NaN, the stop rule,
state, checkpoint and resume, progress that can be turned off."""

import json

import numpy as np
import pytest

import reprise

TARGET = np.array([0.5, -1.0, 2.0, 0.25])


def reward(w):
    return -float(np.sum((w - TARGET) ** 2))


def run(learner, f=reward):
    while not learner.done:
        X = learner.ask()
        learner.tell(np.array([f(x) for x in X]), f(learner.mean))
    return learner


def make(**kw):
    args = dict(iterations=40, samples=16, seed=3, progress=False)
    args.update(kw)
    return reprise.Learner(np.zeros(4), np.eye(4), **args)


def test_it_learns_and_finishes_with_a_final_evaluation():
    l = make()
    first = None
    while not l.done:
        X = l.ask()
        if l.is_final:
            assert X.shape == (0, 4)
            l.tell(np.empty(0), reward(l.mean))
            break
        assert X.shape == (16, 4)
        r = np.array([reward(x) for x in X])
        first = first if first is not None else reward(l.mean)
        l.tell(r, reward(l.mean))
    assert l.done and l.iteration == 40
    assert l.final_reward > 0.1 * first  # -12.3 at the start
    assert len(l.records) == 40 and set(l.records[0]) >= {"reward_of_mean", "eta", "kl", "failed"}
    with pytest.raises(ValueError, match="finished"):
        l.ask()


def test_asking_twice_gives_the_same_samples_and_a_seed_repeats():
    a, b = make(), make()
    np.testing.assert_array_equal(a.ask(), a.ask())
    np.testing.assert_array_equal(a.ask(), b.ask())
    assert not np.array_equal(a.ask(), make(seed=4).ask())


def test_a_nan_is_a_failed_episode_told_as_the_worst_reward_of_its_tell():
    a, b = make(), make()
    X = a.ask()
    r = np.array([reward(x) for x in X])
    m = reward(a.mean)
    with_nan = r.copy()
    with_nan[5] = np.nan
    a.tell(with_nan, m)
    filled = r.copy()
    filled[5] = min(np.delete(r, 5).min(), m)
    b.ask()
    b.tell(filled, m)
    np.testing.assert_array_equal(a.mean, b.mean)
    np.testing.assert_array_equal(a.cov, b.cov)
    assert a.records[0]["failed"] == 1 and b.records[0]["failed"] == 0
    # with failed_reward the NaN becomes that value; a failed mean counts too
    c = make(failed_reward=-100.0)
    c.ask()
    c.tell(with_nan, np.nan)
    assert c.records[0]["failed"] == 2 and c.records[0]["reward_of_mean"] == -100.0


def test_a_tell_of_nothing_but_failures_needs_failed_reward():
    l = make()
    l.ask()
    with pytest.raises(ValueError, match="failed_reward"):
        l.tell(np.full(16, np.nan), np.nan)
    assert l.iteration == 0  # nothing changed
    with pytest.raises(ValueError, match=r"rewards\[3\] is inf"):
        l.tell(np.where(np.arange(16) == 3, np.inf, 0.0), 0.0)


def test_the_stop_rule_ends_the_run_early():
    l = run(make(iterations=200, stop=(10, 1e-2)))
    assert l.stopped_early and l.iteration < 200 and l.final_reward is not None


def test_state_and_checkpoint_resume_bit_identically(tmp_path):
    full = run(make())
    half = make()
    for _ in range(17):
        X = half.ask()
        half.tell(np.array([reward(x) for x in X]), reward(half.mean))
    resumed = run(reprise.Learner.from_state(half.state(), iterations=40, samples=16, seed=3, progress=False))
    assert resumed.state() == full.state()
    # through a checkpoint file, as the Rust learner resumes one
    path = tmp_path / "checkpoint.json"
    part = make(checkpoint=path)
    for _ in range(9):
        X = part.ask()
        part.tell(np.array([reward(x) for x in X]), reward(part.mean))
    assert json.loads(path.read_text())["checksum"].startswith("fnv1a64:")
    again = run(make(checkpoint=path))
    assert again.state() == full.state()
    # a checkpoint of another run is refused
    with pytest.raises(ValueError, match="other arguments"):
        make(checkpoint=path, fingerprint="another run")


def test_progress_goes_to_stderr_and_can_be_turned_off(capfd):
    run(make(iterations=5, progress=True))
    err = capfd.readouterr().err
    assert "reprise: [" in err and "5/5" in err
    run(make(iterations=5, progress=False))
    assert capfd.readouterr().err == ""


def test_cma_es_is_selectable_and_learns():
    l = run(make(learner="cma-es", iterations=60))
    assert l.config["learner"] == "cma-es" and l.final_reward > -0.05
    with pytest.raises(ValueError, match=r'learner = "cmaes"; expected one of "reps", "cma-es"'):
        make(learner="cmaes")
