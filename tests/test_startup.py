"""Start-up: a run loads what it needs and no more (frictionlab.loop.blas_probe); a block that does
use numpy's linear algebra still gets it, or one line saying why not.

Each test is a fresh process (what is imported is the question), with its own kernel cache."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FULL_STATE = ROOT / "configs" / "full-state.yaml"

pytestmark = pytest.mark.slow  # every test here starts processes

# libraries a `frictionlab run` must not load: other commands' costs (plots, tables, the viewer,
# Dask, the tuner) and scipy.linalg, which numba's BLAS probe would import
NOT_FOR_A_RUN = ("scipy.linalg", "matplotlib", "pandas", "xarray", "rerun", "distributed", "optuna")

# an estimator whose estimate is the true velocity through np.dot: v̂ = [1, 0]·[v, y_m] = v
DOT_BLOCK = """
from typing import Literal

import numpy as np
from numba import njit

from frictionlab.model.component import Estimator
from frictionlab.model.registry import ESTIMATORS


@ESTIMATORS.register
class DotTrue(Estimator):
    summary = "the true velocity through np.dot (test block)"
    kind: Literal["dot-true"] = "dot-true"

    def parameters(self, scenario):
        return np.array([1.0, 0.0])


@njit(cache=True)
def init(p, s, ym0):
    pass


@njit(cache=True)
def update(p, s, ym, v, ts, out):
    return np.dot(p, np.array([v, ym]))
"""


def python(code: str, tmp: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["FRICTIONLAB_CACHE_DIR"] = str(tmp / "cache")
    env["NUMBA_CACHE_DIR"] = str(tmp / "cache" / "numba")
    env["PYTHONPATH"] = os.pathsep.join([str(tmp), str(ROOT)])
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        env=env,
        cwd=tmp,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_a_run_loads_no_scipy_linalg_and_no_other_commands_library(tmp_path):
    """The whole command, kernel compiled and run, results file written: none of the libraries
    of NOT_FOR_A_RUN is in the process at its end."""
    out = python(
        f"""
        import atexit, sys
        atexit.register(lambda: print(sorted(m for m in {NOT_FOR_A_RUN!r} if m in sys.modules)))
        sys.argv = ["frictionlab", "run", {str(FULL_STATE)!r}, "--set", "simulation.duration=1",
                    "--out", "run.h5", "-q"]
        from frictionlab.entry import main
        main()
        """,
        tmp_path,
    )
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "run.h5").is_file()
    assert out.stdout.strip().splitlines()[-1] == "[]"


def test_a_block_with_np_dot_compiles_and_gives_its_answer(tmp_path):
    """v̂ = [1, 0]·[v, y_m] is v to the bit, so the velocity error is exactly 0; scipy.linalg is
    imported for that block's compile, and only then."""
    (tmp_path / "dot_true.py").write_text(DOT_BLOCK)
    out = python(
        f"""
        import json, sys
        import dot_true
        import frictionlab
        sc = frictionlab.load_scenario({str(FULL_STATE)!r},
                                       ["estimator.kind=dot-true", "simulation.duration=1"])
        before = "scipy.linalg" in sys.modules
        run = frictionlab.simulate(sc)
        print(json.dumps({{"before": before, "after": "scipy.linalg" in sys.modules,
                           "status": run.status, "dv": run.metrics["rms_velocity_error"]}}))
        """,
        tmp_path,
    )
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result == {"before": False, "after": True, "status": "ok", "dv": 0.0}


def test_a_block_with_np_dot_without_scipy_linalg_is_one_line(tmp_path):
    """Where scipy.linalg cannot be imported, the compile of that kernel is refused in one line
    that names the blocks and the cause (numba's own message)."""
    (tmp_path / "dot_true.py").write_text(DOT_BLOCK)
    out = python(
        f"""
        import sys
        sys.modules["scipy.linalg.cython_blas"] = None  # Python's way to make an import fail
        import dot_true
        import frictionlab
        from frictionlab.base.errors import UserError
        sc = frictionlab.load_scenario({str(FULL_STATE)!r},
                                       ["estimator.kind=dot-true", "simulation.duration=1"])
        try:
            frictionlab.simulate(sc)
        except UserError as err:
            print(err)
        """,
        tmp_path,
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert len(lines) == 1, lines
    assert "estimator dot-true" in lines[0] and "np.dot" in lines[0]
    assert "scipy 0.16+ is required for linear algebra" in lines[0]
