"""Property-based tests: random shapes, dtypes and non-finite values thrown at the public API.

Each call either works or raises a :class:`~dtp_course.errors.DTPError`
(subclass), never another exception, and never takes the process down (a
damaged model file is loaded in a subprocess to prove that).

The examples are bounded so that the whole file runs in about a minute.
"""

import base64
import hashlib
import json
import os
import subprocess
import sys
import textwrap

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from dtp_course import OfflineDataset, RCDTP, RWDTP, evaluate, load_policy
from dtp_course.config import REPO_ROOT
from dtp_course.errors import CorruptFileError, DTPError

FAST = settings(max_examples=40, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow,
                                                                      HealthCheck.function_scoped_fixture,
                                                                      HealthCheck.data_too_large])
SLOW = settings(FAST, max_examples=12)


def works_or_dtp_error(call, *args, **kwargs):
    """``call(*args, **kwargs)``; a DTPError is an answer too, any other exception fails the test."""
    try:
        return call(*args, **kwargs)
    except DTPError:
        return None


# ----------------------------------------------------------------------------- strategies

NUMERIC_DTYPES = [np.float32, np.float64, np.float16, np.int64, np.int32, np.int8, np.uint8, np.uint64, np.bool_]
ODD_DTYPES = [np.complex128, "U3", "S2", "datetime64[s]", object]


def _elements(dtype):
    dtype = np.dtype(dtype)
    if dtype.kind == "f":
        return st.floats(width=min(dtype.itemsize * 8, 64), allow_nan=True, allow_infinity=True)
    if dtype == object:
        return st.one_of(st.none(), st.text(max_size=3), st.integers(), st.floats())
    return None  # hypothesis's default for the dtype


@st.composite
def arrays(draw, n=None, max_dims=3):
    """An array of any dtype (mostly numbers) and any shape; with ``n``, often ``n`` rows."""
    dtype = draw(st.sampled_from(NUMERIC_DTYPES * 3 + ODD_DTYPES))
    if n is not None and draw(st.booleans()):
        shape = (n,) + draw(hnp.array_shapes(min_dims=0, max_dims=max_dims - 1, min_side=0, max_side=4))
    else:
        shape = draw(hnp.array_shapes(min_dims=0, max_dims=max_dims, min_side=0, max_side=6))
    return draw(hnp.arrays(dtype, shape, elements=_elements(dtype)))


JUNK = st.one_of(st.none(), st.text(max_size=5), st.integers(), st.floats(), st.booleans(),
                 st.lists(st.one_of(st.floats(), st.text(max_size=2)), max_size=4),
                 st.dictionaries(st.text(max_size=2), st.integers(), max_size=2))


def anything(n=None):
    return st.one_of(arrays(n), arrays(n), arrays(n), JUNK)


ACTION_SPACES = st.one_of(
    st.builds(lambda d, b: spaces.Box(-b, b, (d,), np.float32), st.integers(1, 3), st.floats(0.5, 10)),
    st.builds(lambda k, s: spaces.Discrete(k, start=s), st.integers(1, 4), st.integers(-2, 2)),
    st.just(spaces.MultiBinary(2)),
    st.none(),
)


@st.composite
def plausible_arrays(draw):
    """Inputs for ``from_arrays`` that are often valid, with a chance of each kind of damage."""
    n = draw(st.integers(1, 30))
    obs_dim = draw(st.integers(1, 3))
    space = draw(st.sampled_from([spaces.Box(-1.0, 1.0, (1,), np.float32), spaces.Discrete(3)]))
    finite = st.floats(-1e6, 1e6, allow_nan=False)
    observations = draw(hnp.arrays(np.float64, (n, obs_dim), elements=finite))
    if isinstance(space, spaces.Discrete):
        actions = draw(hnp.arrays(np.int64, (n,), elements=st.integers(0, 2)))
    else:
        actions = draw(hnp.arrays(np.float32, (n, 1), elements=st.floats(-1, 1, width=32)))
    rewards = draw(hnp.arrays(np.float64, (n,), elements=st.floats(-1e3, 1e3)))
    starts = draw(hnp.arrays(np.bool_, (n,)))
    starts[0] = draw(st.booleans()) or draw(st.booleans())  # mostly True
    values = {"observations": observations, "actions": actions, "rewards": rewards, "episode_starts": starts}
    damaged = draw(st.sampled_from([None, None, None, *values]))
    if damaged is not None:
        values[damaged] = draw(anything(n))
    if draw(st.integers(0, 9)) == 0:  # rewards far beyond any real task: returns overflow
        values["rewards"] = np.full(n, draw(st.sampled_from([1e300, -1e300, 3e38])))
    return values, space


# ----------------------------------------------------------------------------- OfflineDataset

@FAST
@given(observations=anything(), actions=anything(), rewards=anything(), starts=anything(),
       space=ACTION_SPACES, terminations=st.one_of(st.none(), anything()),
       names=st.one_of(st.none(), JUNK, st.lists(st.text(max_size=3), max_size=4)),
       refs=st.one_of(st.none(), st.tuples(JUNK, JUNK), st.tuples(st.floats(), st.floats())))
def test_from_arrays_builds_a_checked_dataset_or_raises_a_dtp_error(observations, actions, rewards, starts,
                                                                    space, terminations, names, refs):
    ref_min, ref_max = refs if refs is not None else (None, None)
    dataset = works_or_dtp_error(OfflineDataset.from_arrays, observations, actions, rewards, starts, space,
                                 terminations=terminations, observation_names=names,
                                 ref_min_score=ref_min, ref_max_score=ref_max)
    if dataset is not None:
        _check_invariants(dataset)


@FAST
@given(inputs=plausible_arrays())
def test_from_arrays_on_mostly_valid_inputs(inputs):
    values, space = inputs
    dataset = works_or_dtp_error(OfflineDataset.from_arrays, action_space=space, **values)
    if dataset is not None:
        _check_invariants(dataset)


@FAST
@given(data=st.data())
def test_dataset_constructor_checks_every_field(data, line_dataset):
    field = data.draw(st.sampled_from(["observations", "actions", "rewards", "next_observations", "terminations",
                                       "truncations", "episode_starts", "timesteps"]))
    n = len(line_dataset)
    fields = {name: getattr(line_dataset, name) for name in line_dataset.__dataclass_fields__}
    fields[field] = data.draw(anything(n))
    dataset = works_or_dtp_error(OfflineDataset, **fields)
    if dataset is not None:
        _check_invariants(dataset)


def _check_invariants(dataset):
    n = len(dataset)
    assert n >= 1 and dataset.observations.shape[0] == n and dataset.observations.ndim == 2
    assert dataset.actions.shape[0] == n
    for name in ("observations", "next_observations", "actions", "rewards"):
        assert np.isfinite(getattr(dataset, name)).all()
        assert not getattr(dataset, name).flags.writeable
    assert dataset.episode_starts[0]
    assert len(dataset.observation_names) == dataset.observations.shape[1]


# ----------------------------------------------------------------------------- fit

HYPERPARAMETERS = st.fixed_dictionaries({}, optional={
    "gamma": st.one_of(st.floats(), JUNK), "p": st.one_of(st.floats(), JUNK),
    "seed": st.one_of(st.integers(-3, 2 ** 70), JUNK),
})


@SLOW
@given(inputs=plausible_arrays(), algorithm=st.sampled_from([RWDTP, RCDTP]), params=HYPERPARAMETERS)
def test_fit_works_or_raises_a_dtp_error(inputs, algorithm, params):
    values, space = inputs
    dataset = works_or_dtp_error(OfflineDataset.from_arrays, action_space=space, **values)
    assume(dataset is not None)
    if algorithm is RCDTP:
        params = {k: v for k, v in params.items() if k == "seed"}
    policy = works_or_dtp_error(algorithm(n_estimators=2, max_depth=2, verbose=False, **params).fit, dataset)
    if policy is not None:  # a fitted policy acts on the data it was fitted on
        actions = policy.predict(dataset.observations) if algorithm is RWDTP else \
            policy.predict(dataset.observations, 0.0, dataset.timesteps)
        assert len(actions) == len(dataset)


# ----------------------------------------------------------------------------- act, predict, reset, observe

def _fitted(algorithm, env_id, space, obs_dim, seed=0):
    rng = np.random.default_rng(seed)
    n = 200
    observations = rng.normal(size=(n, obs_dim))
    if isinstance(space, spaces.Discrete):
        actions = rng.integers(0, space.n, n)
    else:
        actions = rng.uniform(space.low, space.high, (n, space.shape[0]))
    starts = np.zeros(n, bool)
    starts[::20] = True
    dataset = OfflineDataset.from_arrays(observations, actions, rng.normal(size=n), starts, space, env_id=env_id,
                                         dataset_id=f"test/{env_id.lower()}-v0")
    return algorithm(n_estimators=2, max_depth=2, verbose=False).fit(dataset)


@pytest.fixture(scope="module")
def policies():
    """Tiny RWDTP and RCDTP for CartPole (discrete) and Pendulum (continuous), fitted on random steps."""
    cartpole, pendulum = gym.make("CartPole-v1"), gym.make("Pendulum-v1")
    return {(algorithm.__name__, env.spec.id): _fitted(algorithm, env.spec.id, env.action_space,
                                                       env.observation_space.shape[0])
            for algorithm in (RWDTP, RCDTP) for env in (cartpole, pendulum)}


POLICY_KEYS = st.sampled_from([(a, e) for a in ("RWDTP", "RCDTP") for e in ("CartPole-v1", "Pendulum-v1")])


def observations_for(obs_dim):
    """Observations of the right shape (one or a batch) with any dtype and values, or anything at all."""
    dtype = st.sampled_from([np.float32, np.float64, np.int64, np.bool_, np.float16, object, "U2"])
    shape = st.one_of(st.just((obs_dim,)), st.tuples(st.integers(0, 3), st.just(obs_dim)))
    right_shape = st.builds(lambda a: a, dtype.flatmap(lambda d: hnp.arrays(d, shape, elements=_elements(d))))
    return st.one_of(right_shape, right_shape, anything())


@FAST
@given(key=POLICY_KEYS, data=st.data(), start=st.one_of(st.none(), anything(), st.floats()))
def test_act_and_reset_work_or_raise_dtp_errors(policies, key, data, start):
    policy = policies[key]
    observation = data.draw(observations_for(policy.observation_dim_))
    if works_or_dtp_error(policy.reset, start) is None:
        policy.reset()
    actions = works_or_dtp_error(policy.act, observation)
    if actions is not None:
        space = policy.action_space_
        batch = np.asarray(actions).reshape(-1, *([] if isinstance(space, spaces.Discrete) else [space.shape[0]]))
        assert all(space.contains(np.asarray(a, dtype=space.dtype)) for a in batch)


@FAST
@given(key=POLICY_KEYS, n=st.integers(0, 4), data=st.data())
def test_observe_works_or_raises_a_dtp_error(policies, key, n, data):
    policy = policies[key]
    targets = data.draw(hnp.arrays(np.float64, (n,), elements=st.floats(-1e3, 1e3)))
    reward = data.draw(st.one_of(st.floats(), hnp.arrays(np.float64, (n,)), anything()))
    works_or_dtp_error(policy.reset, targets)
    works_or_dtp_error(policy.observe, reward)
    if isinstance(policy, RCDTP) and hasattr(policy, "target_return"):
        assert np.isfinite(policy.target_return).all()
        assert policy.target_return.shape == policy.timestep.shape


@FAST
@given(key=POLICY_KEYS, data=st.data())
def test_predict_works_or_raises_a_dtp_error(policies, key, data):
    policy = policies[key]
    observations = data.draw(observations_for(policy.observation_dim_))
    column = st.one_of(st.floats(), st.integers(-3, 10 ** 20), hnp.arrays(np.float64, st.integers(0, 3)), anything())
    if isinstance(policy, RCDTP):
        works_or_dtp_error(policy.predict, observations, data.draw(column), data.draw(column))
    else:
        works_or_dtp_error(policy.predict, observations)


# ----------------------------------------------------------------------------- evaluate

EVALUATE_JUNK = {
    "episodes": st.one_of(st.integers(-2, 0), st.booleans(), st.floats(), st.text(max_size=2), st.none()),
    "seed": st.one_of(st.integers(-5, -1), st.booleans(), st.floats(), st.text(max_size=2), st.none()),
    "target_return": st.one_of(st.floats(), st.integers(-10 ** 400, 10 ** 400), st.booleans(), st.text(max_size=2),
                               anything()),
    "progress": st.one_of(st.integers(0, 1), st.none(), st.text(max_size=1)),
    "env": st.sampled_from(["CartPole-v1", "Pendulum-v1", "MountainCar-v0", "NoSuchEnv-v0", "", "a/b/c"]),
}


@SLOW
@given(key=POLICY_KEYS, seed=st.integers(0, 2 ** 64), target=st.one_of(st.none(), st.floats(-1e3, 1e3)),
       damaged=st.sampled_from([None, None, *EVALUATE_JUNK]), data=st.data())
def test_evaluate_works_or_raises_a_dtp_error(policies, key, seed, target, damaged, data):
    policy = policies[key]
    arguments = {"episodes": 1, "seed": seed, "target_return": target, "progress": False, "env": policy.env_id_}
    if damaged is not None:
        arguments[damaged] = data.draw(EVALUATE_JUNK[damaged])
    env = arguments.pop("env")
    result = works_or_dtp_error(evaluate, policy, env, **arguments)
    if result is not None:
        assert np.isfinite(result.returns).all() and (result.lengths >= 1).all()
    if damaged is None:
        assert result is not None  # valid arguments: it ran


# ----------------------------------------------------------------------------- damaged policy files

@pytest.fixture(scope="module")
def policy_file(tmp_path_factory, policies):
    return policies[("RWDTP", "CartPole-v1")].save(tmp_path_factory.mktemp("policy") / "p.json")


@SLOW
@given(data=st.data())
def test_damaged_policy_text_is_refused_or_loads(policy_file, data):
    """Random edits of a policy file: it loads, or it is a CorruptFileError (its model checksum guards XGBoost)."""
    text = policy_file.read_text()
    start = data.draw(st.integers(0, len(text) - 1))
    stop = data.draw(st.integers(start, min(len(text), start + 40)))
    edited = text[:start] + data.draw(st.text(max_size=20)) + text[stop:]
    path = policy_file.with_name("edited.json")
    path.write_bytes(edited.encode("utf-8", errors="replace"))
    try:
        policy = load_policy(path)
    except CorruptFileError:
        return
    policy.act(np.zeros(4))  # a policy that loads also acts


def _damaged(document, raw, keep_checksum):
    document = dict(document, model=base64.b64encode(raw).decode())
    if keep_checksum:
        return document  # the checksum of the intact model, as bit rot leaves it
    document.pop("model_sha256")
    document["format_version"] = 1  # files written before the checksum existed
    return document


def test_damaged_model_bytes_never_abort_the_process(policy_file, tmp_path):
    """Empty, truncated, random and bit-flipped model bytes, with and without the checksum: loading each one
    in a child process ends in a CorruptFileError, and the child exits normally (XGBoost alone segfaults on
    some of them)."""
    document = json.loads(policy_file.read_text())
    raw = base64.b64decode(document["model"])
    rng = np.random.default_rng(0)
    flipped = bytearray(raw)
    for i in rng.integers(1, len(raw) - 1, 20):
        flipped[i] ^= 0xFF
    variants = {"empty": b"", "truncated": raw[: len(raw) // 2], "truncated with brace": raw[: len(raw) // 2] + b"}",
                "random": rng.bytes(len(raw)), "random with braces": b"{" + rng.bytes(500) + b"}",
                "bit flips": bytes(flipped)}
    paths = []
    for name, damaged in variants.items():
        for keep in (True, False):
            path = tmp_path / f"{name.replace(' ', '_')}-{'v2' if keep else 'v1'}.json"
            path.write_text(json.dumps(_damaged(document, damaged, keep)))
            paths.append(str(path))
    script = textwrap.dedent("""
        import sys
        from dtp_course import load_policy
        from dtp_course.errors import CorruptFileError
        for path in sys.argv[1:]:
            try:
                load_policy(path)
                print(path, "loaded")
            except CorruptFileError as error:
                print(path, "CorruptFileError", str(error).splitlines()[0])
    """)
    result = subprocess.run([sys.executable, "-c", script, *paths], capture_output=True, text=True, timeout=600,
                            env={**os.environ, "PYTHONPATH": str(REPO_ROOT)})
    assert result.returncode == 0, f"the process died ({result.returncode}):\n{result.stderr[-2000:]}"
    lines = result.stdout.splitlines()
    assert len(lines) == len(paths)
    for line in lines:
        assert " CorruptFileError " in line, line
