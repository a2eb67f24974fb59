"""frictionlab: friction compensation when only the position is measured.

A lab around Mitsunaga & Matsuo 2008 (adaptive LuGre compensation with an adaptive differential
filter): scenarios in YAML, a compiled sampled-data loop, results in HDF5.

    >>> import frictionlab
    >>> scenario = frictionlab.load_scenario("configs/paper.yaml", ["estimator.gamma=1000"])
    >>> run = frictionlab.simulate(scenario)
    >>> run.metrics["rms_error"], run.status
    >>> sweep = frictionlab.run_sweep(scenario, ["estimator.k=1,10,100"], out="runs/k.h5")
    >>> frictionlab.load_sweep("runs/k.h5").table
"""

__version__ = "0.1.0"

from typing import TYPE_CHECKING, Any

from frictionlab.cache import configure_numba

configure_numba()  # before any compiled block is imported (see frictionlab.cache)

from frictionlab.config import load_scenario  # noqa: E402
from frictionlab.results import load_run, save_run  # noqa: E402
from frictionlab.run import Run  # noqa: E402
from frictionlab.scenario import Scenario  # noqa: E402
from frictionlab.simulate import simulate  # noqa: E402

if TYPE_CHECKING:
    from frictionlab.sweep import Sweep, load_sweep, run_sweep


def __getattr__(name: str) -> Any:
    """The sweep API (`run_sweep`, `load_sweep`, `Sweep`), imported on first use: a plain
    `import frictionlab` does not pay for the worker pools."""
    if name in ("Sweep", "load_sweep", "run_sweep"):
        import frictionlab.sweep

        return getattr(frictionlab.sweep, name)
    raise AttributeError(f"module 'frictionlab' has no attribute {name!r}")


__all__ = [
    "Run",
    "Scenario",
    "Sweep",
    "__version__",
    "load_run",
    "load_scenario",
    "load_sweep",
    "run_sweep",
    "save_run",
    "simulate",
]
