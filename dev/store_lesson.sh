#!/usr/bin/env bash
# Store one lesson from its builder: write the cells, run the notebook in full mode in place, print the run times.
#   dev/store_lesson.sh 09          # notebooks/09_*.ipynb from dev/lesson_builders/nb09.py
# Afterwards: put the printed minutes in the README's table (and its total), and the stem in LESSONS
# (tests/test_lessons.py) if it is not there yet.
set -euo pipefail
cd "$(dirname "$0")/.."
nn=${1:?usage: dev/store_lesson.sh NN}
python "dev/lesson_builders/nb${nn}.py"       # writes notebooks/NN_*.ipynb (a new lesson's too)
notebook=$(ls notebooks/${nn}_*.ipynb)
(cd notebooks && PYTHONPATH="$PWD/.." MUJOCO_GL=egl jupyter nbconvert --to notebook --execute --inplace \
    --ExecutePreprocessor.timeout=3600 "$(basename "$notebook")")
python benchmarks/notebook_times.py
