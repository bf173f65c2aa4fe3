"""The benchmark scripts run and print their rates (tiny sizes; the numbers themselves are the scripts' job)."""

import importlib.util
import re
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_generation_speed_prints_three_positive_rates_for_a_maze(capsys):
    _load("generation_speed").main(["--steps", "200", "--robots", "--mazes", "umaze"])
    row = [line for line in capsys.readouterr().out.splitlines() if line.startswith("maze2d umaze")]
    assert len(row) == 1, "one row per maze"
    rates = [float(value.replace(",", "")) for value in re.findall(r"\s([\d,]+)\s", row[0])[:3]]
    assert len(rates) == 3 and all(rate > 0 for rate in rates), row[0]
    assert rates[0] > rates[2], "the stream (env + planner) cannot outrun the physics alone"
