"""The paper's experiments as resumable grids: settings, cells, the runner, and report tables.

| module | what it holds |
|---|---|
| :mod:`.settings` | one :class:`~.settings.DomainSettings` per domain (``LOCOMOTION``, ``MAZE2D``, ``ADROIT``, ``KITCHEN``), baseline budgets |
| :mod:`.paper` | the paper's published numbers and D4RL's reference returns (for comparison only) |
| :mod:`.grids` | the cells of each grid (``table1_cells``, ...) and ``GRIDS`` |
| :mod:`.grid` | ``run_grid`` / ``run_cell``: fit, evaluate, one CSV row per cell, resumable |
| :mod:`.protocol` | the held-out protocol: validation candidates, the choice, the test fits |
| :mod:`.tables` | ``summarize`` and the ``*_with_paper`` report tables |

    from dtp_course.experiments import run_grid, table1_cells
    run_grid(table1_cells(seeds=[0]), "results/table1.csv")
"""

from . import distributed, paper, protocol, settings
from .grid import capped_target, cell_settings, results_dir, run_cell, run_grid, start_target
from .grids import GRIDS, adroit_cells, adroit_rwdtp_settings, delayed_cells, iql_cells, kitchen_cells, \
    maze2d_cells, p_sweep_cells, table1_cells, trees_sweep_cells
from . import tables
from .tables import adroit_with_paper, describe_datasets, kitchen_with_paper, maze2d_with_paper, summarize, table1_with_paper, \
    with_paper

__all__ = ["paper", "protocol", "settings", "run_grid", "run_cell", "cell_settings", "capped_target", "start_target",
           "results_dir", "GRIDS", "table1_cells", "delayed_cells", "p_sweep_cells", "trees_sweep_cells",
           "iql_cells", "maze2d_cells", "adroit_cells", "adroit_rwdtp_settings", "kitchen_cells", "summarize",
           "with_paper", "table1_with_paper", "maze2d_with_paper", "kitchen_with_paper", "adroit_with_paper",
           "describe_datasets"]
