import json

import numpy as np
import pytest

from dtp_course import evaluate, load_dataset
from dtp_course.cli import main
from dtp_course.demonstrators import cartpole_expert
from dtp_course.errors import InvalidInputError


class ScriptedCartPole:
    """The CartPole expert behind the batch policy protocol evaluate uses."""

    def reset(self, target_return=None):
        return self

    def act(self, observations):
        return np.array([cartpole_expert(o) for o in observations])

    def observe(self, rewards):
        pass


class AlwaysLeft(ScriptedCartPole):
    def act(self, observations):
        return np.zeros(len(observations), dtype=np.int64)


def test_evaluate_scores_the_expert_at_one_hundred():
    dataset = load_dataset("dtp/cartpole/medium-v0", progress=False)
    result = evaluate(ScriptedCartPole(), dataset, episodes=4, progress=False)
    np.testing.assert_array_equal(result.returns, [500.0] * 4)
    np.testing.assert_array_equal(result.lengths, [500] * 4)
    np.testing.assert_allclose(result.normalized_scores, 100.0)  # ref_max_score is this expert's 500


def test_evaluate_counts_each_episode_once_until_it_ends():
    result = evaluate(AlwaysLeft(), "CartPole-v1", episodes=3, seed=0, progress=False)
    # pushing left always topples the pole within a few dozen steps
    assert (result.lengths < 50).all()
    np.testing.assert_array_equal(result.returns, result.lengths)  # +1 per step
    assert np.isnan(result.normalized_scores).all()  # an env id alone has no reference scores


def test_evaluate_is_seeded():
    first = evaluate(AlwaysLeft(), "CartPole-v1", episodes=3, seed=7, progress=False)
    second = evaluate(AlwaysLeft(), "CartPole-v1", episodes=3, seed=7, progress=False)
    np.testing.assert_array_equal(first.returns, second.returns)


def test_evaluate_refuses_zero_episodes():
    with pytest.raises(InvalidInputError, match="episodes must be a positive integer"):
        evaluate(AlwaysLeft(), "CartPole-v1", episodes=0)


def test_cli_train_then_evaluate(tmp_path, capsys):
    out = tmp_path / "cartpole.json"
    assert main(["train", "rwdtp", "dtp/cartpole/medium-v0", "--out", str(out), "--n-estimators", "30"]) == 0
    assert json.loads(capsys.readouterr().out)["train/fit_seconds"] > 0
    assert main(["evaluate", str(out), "--episodes", "3"]) == 0
    metrics = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert metrics["eval/episodes"] == 3 and metrics["eval/return_mean"] >= 475


def test_cli_lists_datasets(capsys):
    assert main(["datasets", "list"]) == 0
    assert "dtp/pendulum/medium-v0" in capsys.readouterr().out


def test_cli_reports_errors_without_a_traceback(capsys):
    assert main(["datasets", "make", "nobody/nothing-v0"]) == 2
    assert "dtp-course: error: dtp-course cannot make 'nobody/nothing-v0'" in capsys.readouterr().err


def test_standard_errors_are_sample_std_over_root_n():
    from dtp_course.evaluation import EvaluationResult

    result = EvaluationResult("X-v0", np.array([1.0, 2.0, 3.0, 6.0]), np.array([10.0, 20.0, 30.0, 60.0]),
                              np.ones(4))
    assert result.return_sem == pytest.approx(np.std([1, 2, 3, 6], ddof=1) / 2)
    assert result.score_sem == pytest.approx(10 * result.return_sem)
    assert result.to_dict()["eval/normalized_score_sem"] == pytest.approx(result.score_sem)
    assert "se 1.1" in repr(result)
    one = EvaluationResult("X-v0", np.array([5.0]), np.array([50.0]), np.ones(1))
    assert one.return_sem == 0.0 and one.score_sem == 0.0
