"""frictionlab: friction compensation when only the position is measured.

A lab around Mitsunaga & Matsuo 2008 (adaptive LuGre compensation with an adaptive differential
filter): scenarios in YAML, a compiled sampled-data loop, results in HDF5.

    >>> import frictionlab
    >>> scenario = frictionlab.load_scenario("configs/paper.yaml", ["estimator.gamma=1000"])
    >>> run = frictionlab.simulate(scenario)
    >>> run.metrics["rms_error"], run.status
"""

__version__ = "0.1.0"

from frictionlab.cache import configure_numba

configure_numba()  # before any compiled block is imported (see frictionlab.cache)

from frictionlab.config import load_scenario  # noqa: E402
from frictionlab.results import load_run, save_run  # noqa: E402
from frictionlab.run import Run  # noqa: E402
from frictionlab.scenario import Scenario  # noqa: E402
from frictionlab.simulate import simulate  # noqa: E402

__all__ = ["Run", "Scenario", "__version__", "load_run", "load_scenario", "save_run", "simulate"]
