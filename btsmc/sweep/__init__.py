"""Monte Carlo sweeps: a base scenario, grids and seeded random draws, run in parallel.

The package, by job: `spec` (the sweep file and its distributions), `cases` (every case as a
validated scenario), `worker` (running one case: its table row), `engines` (how cases run: the
process pool of `pool`, Dask, and any registered engine), `batch_engine` (the engine `batch`,
the compiled batches of btsmc/batch, which knows nothing of sweeps), `results` (each finished
case written at once; `--resume`), `run` (`run_sweep`), `table` (columns, CSV, plot).

The table is sorted by case id and nothing in it depends on the machine (no wall times), so the
same file gives the same table on any engine, on one core or many, resumed or not.
"""

from btsmc.scenario import parse_path, set_path
from btsmc.sweep.cases import (
    CaseKeyError,
    CaseTask,
    Sweep,
    build_case,
    case_values,
    load_sweep,
    scale_disturbances,
    scenario_with,
)
from btsmc.sweep.engines import ENGINES, Engine, engine_names, get_engine, register_engine
from btsmc.sweep.results import Results, ResumeError, read_results
from btsmc.sweep.run import run_sweep
from btsmc.sweep.spec import DISTRIBUTIONS, MAX_CASES, SweepSpec
from btsmc.sweep.table import (
    RESOLVED_COLUMNS,
    SweepResult,
    default_out_dir,
    plot_rmse,
    plot_rmse_against,
    read_table,
    table_columns,
    write_table,
)
from btsmc.sweep.worker import error_row, run_case

__all__ = [
    "DISTRIBUTIONS",
    "ENGINES",
    "MAX_CASES",
    "RESOLVED_COLUMNS",
    "CaseKeyError",
    "CaseTask",
    "Engine",
    "Results",
    "ResumeError",
    "Sweep",
    "SweepResult",
    "SweepSpec",
    "build_case",
    "case_values",
    "default_out_dir",
    "engine_names",
    "error_row",
    "get_engine",
    "load_sweep",
    "parse_path",
    "plot_rmse",
    "plot_rmse_against",
    "read_results",
    "read_table",
    "register_engine",
    "run_case",
    "run_sweep",
    "scale_disturbances",
    "scenario_with",
    "set_path",
    "table_columns",
    "write_table",
]
