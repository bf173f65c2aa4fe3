"""Per-action inference time of RWDTP (K=100, D=11) and RCDTP (K=1000, D=6), one observation, CPU.

    python benchmarks/inference.py                       # fits on dtp/hopper/expert-v0
    python benchmarks/inference.py --max-steps 100000    # fit on the first 100k steps (faster; same tree sizes)

Prints microseconds per call for: the fitted XGBRegressor's ``predict`` on one row, the booster's
``inplace_predict`` (one thread), and ``policy.act`` (the numba-compiled flat-tree walk), and checks that
``act`` returns the same actions as ``predict`` on 1000 dataset rows.
"""

import argparse
import dataclasses

import numpy as np

from dtp_course.store import load_dataset
from dtp_course.policies import RCDTP, RWDTP, rcdtp_features
from dtp_course.speed import per_call_seconds


def per_call_us(function, repeats):
    return 1e6 * per_call_seconds(function, repeats=repeats)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="dtp/hopper/expert-v0")
    parser.add_argument("--max-steps", type=int, help="fit on the first N steps only")
    parser.add_argument("--repeats", type=int, default=2000)
    args = parser.parse_args()
    data = load_dataset(args.dataset)
    if args.max_steps:
        data = dataclasses.replace(data, **{f.name: getattr(data, f.name)[: args.max_steps]
                                            for f in dataclasses.fields(data)
                                            if isinstance(getattr(data, f.name), np.ndarray)})
    observation = data.observations[0].astype(np.float32)
    print(f"{data}\n{'policy':6s} {'XGBRegressor.predict':>22s} {'inplace_predict 1 thr':>22s} {'act (flat trees)':>18s}"
          f" {'speed-up':>9s} {'same actions':>13s}")
    for policy in (RWDTP(gamma=1.0, p=4.0, n_estimators=100, max_depth=11, max_bin=64, verbose=False),
                   RCDTP(n_estimators=1000, max_depth=6, max_bin=64, verbose=False)):
        policy.fit(data)
        if isinstance(policy, RCDTP):
            policy.reset(target_return=policy.max_return_)
            row = rcdtp_features(observation[None], [policy.max_return_], [0])
            rows = rcdtp_features(data.observations[:1000], np.full(1000, policy.max_return_), data.timesteps[:1000])
        else:
            row, rows = observation[None], data.observations[:1000].astype(np.float32)
        booster = policy.model_.get_booster()
        booster.set_param({"nthread": 1})
        predict = per_call_us(lambda: policy.model_.predict(row), args.repeats // 10)
        inplace = per_call_us(lambda: booster.inplace_predict(row), args.repeats // 10)
        act = per_call_us(lambda: policy.act(observation), args.repeats)
        reference = np.clip(policy.model_.predict(rows), policy.action_space_.low, policy.action_space_.high)
        fast = policy.flat_trees_.predict(rows).clip(policy.action_space_.low, policy.action_space_.high)
        same = np.allclose(fast, reference, atol=1e-5)
        print(f"{type(policy).__name__:6s} {predict:19.0f} us {inplace:19.0f} us {act:15.1f} us {predict / act:8.0f}x"
              f" {str(same):>13s}", flush=True)


if __name__ == "__main__":
    main()
