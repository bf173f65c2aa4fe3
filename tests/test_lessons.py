"""The notebooks speak to learners: no words of our process, and every lesson in one shape.

These tests read the stored notebooks; they do not run them (nbval does).
"""

import json
import re
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("[0-9][0-9]_*.ipynb"))

# Words that belong to how the course was made, not to what it teaches.
PROCESS_WORDS = re.compile(
    r"\bissues?\b|\bissue's\b|\bbars? (?:is |are |was |were )?met\b|\bquality bar\b"
    r"|\bremade on\b|\bsession\b|\bTODO\b|\bFIXME\b|\btuning diary\b|\bour first .* run\b",
    re.IGNORECASE,
)
# Dates of work in prose (a table's "measured at" column is data, not prose).
WORK_DATE = re.compile(r"\b20\d\d-\d\d-\d\d\b")

# Every lesson, in the lesson shape (objectives, prerequisites, run time, next, exercises with checks, questions).
LESSONS = ("00_start_here", "01_cartpole_pendulum", "02_mujoco_locomotion", "03_adroit", "04_franka_kitchen", "06_racecar", "07_drone", "10_speed", "11_explainability",
           "08_delayed_rewards", "09_return_power_p", "12_return_conditioning", "13_iql_guided", "14_when_trees_work",
           "05_maze2d")


def _cells(path):
    return json.loads(path.read_text())["cells"]


def _prose(cell):
    """A cell's prose: markdown source, or the markdown a code cell rendered."""
    if cell["cell_type"] == "markdown":
        return "".join(cell["source"])
    return "\n".join("".join(o.get("data", {}).get("text/markdown", "")) for o in cell.get("outputs", []))


def _text(cell):
    """A cell's words as a learner reads them: markdown source, or a code cell's printed and rendered output."""
    if cell["cell_type"] == "markdown":
        return "".join(cell["source"])
    parts = []
    for output in cell.get("outputs", []):
        parts.append("".join(output.get("text", "")))
        data = output.get("data", {})
        parts.append("".join(data.get("text/markdown", "")))
        parts.append("".join(data.get("text/plain", "")))
    return "\n".join(parts)


def test_process_words_are_caught():
    for line in ("the issue's bars are met", "Quality bar: met", "remade on the new data", "see issue 16"):
        assert PROCESS_WORDS.search(line), line
    assert WORK_DATE.search("measured on 2026-12-13") and not WORK_DATE.search("2026 steps")
    for line in ("the bar chart", "a tissue", "met the expert", "a barrier", "2026 steps"):
        assert not PROCESS_WORDS.search(line), line


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_has_no_process_words(path):
    hits = []
    for i, cell in enumerate(_cells(path)):
        for pattern, text in ((PROCESS_WORDS, _text(cell)), (WORK_DATE, _prose(cell))):
            for match in pattern.finditer(text):
                hits.append(f"cell {i}: ...{text[max(0, match.start() - 40):match.end() + 40]!r}")
    assert not hits, "words of our process, not the course's:\n" + "\n".join(hits)


def test_every_lesson_listed_exists():
    stems = {path.stem for path in NOTEBOOKS}
    assert set(LESSONS) <= stems


@pytest.mark.parametrize("stem", LESSONS)
def test_lesson_shape(stem):
    cells = _cells(next(path for path in NOTEBOOKS if path.stem == stem))
    head = "".join(cells[0]["source"])
    for field in ("**You need:**", "**Run time:**", "**Next:**", "**What you will learn**", "glossary.md"):
        assert field in head, f"{stem}: the first cell lacks {field}"
    markdown = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
    assert "$" in markdown, f"{stem}: no LaTeX equation"
    assert "## Questions" in markdown, f"{stem}: no questionnaire"
    assert "Think first" in markdown, f"{stem}: no think-first question"
    stubs = [c for c in cells if c["cell_type"] == "code" and "NBVAL_RAISES_EXCEPTION" in "".join(c["source"])]
    assert stubs, f"{stem}: no exercise stub"
    sources = ["".join(c["source"]) for c in cells]
    for stub in stubs:
        assert "raises-exception" in stub["metadata"].get("tags", []), f"{stem}: a stub without the raises-exception tag"
    # Each stub is followed by a solution that runs a check (an assert or a check_* call) without error.
    for i, cell in enumerate(cells):
        if cell in stubs:
            later = [s for s, c in zip(sources[i + 1:], cells[i + 1:]) if c["cell_type"] == "code"]
            assert later and ("check" in later[0] or "assert" in later[0]), f"{stem}: stub in cell {i} has no checked solution"
            solution = cells[i + 1 + sources[i + 1:].index(later[0])]
            assert not any(o.get("output_type") == "error" for o in solution.get("outputs", [])), \
                f"{stem}: the solution after cell {i} failed in the stored run"
            folded = solution["metadata"].get("jupyter", {})
            assert folded.get("source_hidden") and folded.get("outputs_hidden"), \
                f"{stem}: the solution after cell {i} is not folded away (its code and its output)"


def _run_time_text(head):
    """What a lesson's first cell says after "**Run time:**", on one line."""
    return " ".join(head.split("**Run time:**", 1)[-1].split())


def _stated_minutes(head):
    """The full-mode run time a lesson's first cell states: "under a minute" (1), "about half a minute", "about a
    minute", "about 2½ minutes"; None if it states none of these."""
    text = _run_time_text(head)
    if text.startswith("under a minute"):
        return 1.0
    match = re.match(r"about (half a|a|\d+(?:\.\d+)?)(½?) minutes?", text)
    if not match:
        return None
    whole = {"half a": 0.5, "a": 1.0}.get(match.group(1))
    return (whole if whole is not None else float(match.group(1))) + (0.5 if match.group(2) else 0.0)


def test_stated_minutes_are_read():
    assert _stated_minutes("**Run time:** about 2½ minutes in full mode") == 2.5
    assert _stated_minutes("**Run time:** about half a\nminute in full mode") == 0.5
    assert _stated_minutes("**Run time:** about a minute") == 1.0
    assert _stated_minutes("**Run time:** under a minute, full or quick") == 1.0
    assert _stated_minutes("**Run time:** quick") is None


@pytest.mark.parametrize("stem", LESSONS)
def test_stated_run_time_agrees_with_the_stored_run(stem):
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    from notebook_times import notebook_time

    path = next(path for path in NOTEBOOKS if path.stem == stem)
    head = "".join(_cells(path)[0]["source"])
    stated = _stated_minutes(head)
    assert stated is not None, f"{stem}: the first cell's run time reads neither 'under a minute' nor 'about N minutes'"
    minutes = notebook_time(path)[0]
    assert minutes is not None, f"{stem}: the stored run has no cell timestamps"
    if _run_time_text(head).startswith("under a minute"):
        low, high = 0.0, 1.0
    else:                       # "about": within a third either way, plus a little for a loaded machine
        low, high = stated / 1.35 - 0.2, 1.35 * stated + 0.2
    assert low <= minutes <= high, f"{stem}: the first cell says about {stated} min, the stored run took {minutes:.1f}"
