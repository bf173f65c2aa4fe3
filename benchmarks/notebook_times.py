"""Run time of every notebook's stored run, read from its cell timestamps.

nbconvert (``--ExecutePreprocessor.record_timing=True``, its default) and JupyterLab store, per code cell,
when it started (``iopub.execute_input``) and when it replied (``shell.execute_reply``). A notebook's run time
is the span from its first cell's start to its last cell's reply; cells without timestamps are skipped.

    python benchmarks/notebook_times.py              # every notebook, and the total
    python benchmarks/notebook_times.py --markdown   # a table for the README

It reads the stored runs; it runs nothing. The slowest cells say where the time went.
"""

import argparse
import json
from datetime import datetime
from pathlib import Path

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def _time(stamp):
    return datetime.fromisoformat(stamp.replace("Z", "+00:00"))


def notebook_time(path):
    """(minutes, slowest cell index, its seconds, cells timed) of one stored run; minutes is None if untimed."""
    spans = []
    for index, cell in enumerate(json.loads(Path(path).read_text())["cells"]):
        stamps = cell.get("metadata", {}).get("execution", {})
        if "iopub.execute_input" in stamps and "shell.execute_reply" in stamps:
            spans.append((index, _time(stamps["iopub.execute_input"]), _time(stamps["shell.execute_reply"])))
    if not spans:
        return None, None, None, 0
    start, end = min(s for _, s, _ in spans), max(e for _, _, e in spans)
    slowest = max(spans, key=lambda span: span[2] - span[1])
    return (end - start).total_seconds() / 60, slowest[0], (slowest[2] - slowest[1]).total_seconds(), len(spans)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--markdown", action="store_true", help="print a markdown table")
    args = parser.parse_args(argv)
    rows = [(path.name, *notebook_time(path)) for path in sorted(NOTEBOOKS.glob("[0-9][0-9]_*.ipynb"))]
    total = sum(minutes for _, minutes, *_ in rows if minutes is not None)
    if args.markdown:
        print("| notebook | stored run (min) | slowest cell |")
        print("|---|---|---|")
        for name, minutes, cell, seconds, _ in rows:
            print(f"| `{name}` | {'untimed' if minutes is None else f'{minutes:.1f}'} | "
                  f"{'' if cell is None else f'cell {cell}, {seconds:.0f} s'} |")
        print(f"| all | {total:.1f} | |")
        return
    for name, minutes, cell, seconds, timed in rows:
        text = "no timestamps" if minutes is None else f"{minutes:6.1f} min  (slowest: cell {cell}, {seconds:.0f} s; {timed} cells timed)"
        print(f"{name:34s} {text}")
    print(f"{'all notebooks':34s} {total:6.1f} min")


if __name__ == "__main__":
    main()
