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


FEATURES = """
import json
{before}
import frictionlab.model
from numba.core.registry import cpu_target
import llvmlite.binding as llvm
host = llvm.get_host_cpu_features().flatten().split(",")
compiled = cpu_target.target_context.codegen().magic_tuple()[2].split(",")
print(json.dumps({{"avx2": "+avx2" in host, "extra": sorted(set(compiled) - set(host))}}))
"""


def features(tmp: Path, before: str = "") -> dict:
    out = python(FEATURES.format(before=before), tmp)
    assert out.returncode == 0, out.stderr
    assert "not a recognized feature" not in out.stderr  # LLVM knows the flag by that name
    return json.loads(out.stdout)


def test_kernels_compile_with_gathers_unless_the_target_was_chosen_before(tmp_path, monkeypatch):
    """frictionlab.model, imported before any @njit of the process, has numba compile for the
    host's CPU features plus LLVM's fast-gather (on a CPU with AVX2; frictionlab.base.cpu_target)
    and for exactly the host's otherwise: where the user set NUMBA_CPU_FEATURES, and where numba
    set up its target before frictionlab was imported (an @njit of the user's first)."""
    monkeypatch.delenv("NUMBA_CPU_FEATURES", raising=False)
    monkeypatch.delenv("NUMBA_CPU_NAME", raising=False)
    found = features(tmp_path)
    assert found["extra"] == (["+fast-gather"] if found["avx2"] else [])
    assert features(tmp_path, "from numba import njit\nnjit(lambda x: x)")["extra"] == []
    import llvmlite.binding as llvm

    monkeypatch.setenv("NUMBA_CPU_FEATURES", llvm.get_host_cpu_features().flatten())
    assert features(tmp_path)["extra"] == []


REFRESH = "numba.np.polynomial.polynomial_functions"  # what only numba's target refresh imports

# a second process: the run's kernel (and, with `lanes`, a batch's and the exp's self-test) loaded
# from the cache the first one filled; which of numba's refresh modules it imported
CACHED = """
import json, sys
import numpy as np
{block}
import frictionlab
from frictionlab.loop import batched
from frictionlab.loop.simulate import load_kernel
refreshed = lambda: {refresh!r} in sys.modules  # imported by numba's refresh, and only there
sc = frictionlab.load_scenario({scenario!r}, [{overrides}"simulation.duration=1"])
run = frictionlab.simulate(sc)
kernel = load_kernel(sc)
out = {{"refreshed": refreshed(), "scipy.linalg": "scipy.linalg" in sys.modules,
       "probe": "numba.np.arraymath" in sys.modules, "signatures": len(kernel.signatures),
       "hits": sum(kernel.stats.cache_hits.values()),
       "misses": sum(kernel.stats.cache_misses.values()),
       "status": run.status, "metrics": run.metrics}}
if {lanes}:
    lanes = batched.run_batch([sc, sc])
    out["lanes"] = [lane.metrics == run.metrics for lane in lanes]
    out["refreshed_after_lanes"] = refreshed()
from numba import njit  # and a compile after the loads: numba refreshes its target for it
out["compiled_after"] = float(njit(lambda a: np.sum(np.sort(a)))(np.arange(4.0)))
print(json.dumps(out))
"""


def cached_run(
    tmp: Path, block: str = "", overrides: str = "", lanes: bool = False, scenario=FULL_STATE
) -> list:
    """CACHED in two processes, one after the other: what each printed."""
    code = CACHED.format(
        block=block, scenario=str(scenario), overrides=overrides, lanes=lanes, refresh=REFRESH
    )
    runs = []
    for _ in range(2):
        out = python(code, tmp)
        assert out.returncode == 0, out.stderr
        runs.append(json.loads(out.stdout))
    return runs


def test_a_cached_kernel_is_loaded_without_numbas_refresh(tmp_path):
    """The second process loads the run's kernel, the batched kernel and the exp's self-test
    from numba's cache without numba's target refresh (frictionlab.loop.cache_load): none of
    its modules is imported, the kernel is one cache hit and no compile, and the results are
    the first process's to the bit (which compiled, and refreshed)."""
    first, second = cached_run(tmp_path, lanes=True)
    assert first["refreshed"] and first["misses"] == 1
    assert second["refreshed"] is False and second["refreshed_after_lanes"] is False
    assert second["scipy.linalg"] is False and second["probe"] is False
    assert (second["signatures"], second["hits"], second["misses"]) == (1, 1, 0)
    assert second["metrics"] == first["metrics"] and second["status"] == "ok"
    assert first["lanes"] == second["lanes"] == [True, True]
    assert second["compiled_after"] == 6.0


def test_a_cached_kernel_with_np_dot_runs_without_the_refresh(tmp_path):
    """A block's np.dot calls the BLAS through numba's C helpers, which find scipy's BLAS when
    the code runs: loaded without the refresh, its kernel still gives v̂ = v to the bit."""
    (tmp_path / "dot_true.py").write_text(DOT_BLOCK)
    first, second = cached_run(tmp_path, "import dot_true", '"estimator.kind=dot-true", ')
    assert second["refreshed"] is False and second["hits"] == 1
    assert first["metrics"]["rms_velocity_error"] == second["metrics"]["rms_velocity_error"] == 0


def test_a_cached_kernel_that_refers_to_numbas_array_functions_loads_no_scipy_linalg(tmp_path):
    """The breakaway preset's force profile is a table that numba's np.searchsorted reads: its
    cached code refers to the module that probes for a BLAS, which its load imports; the probe
    is deferred there too (frictionlab.loop.blas_probe), and the results are the first run's."""
    scenario = ROOT / "configs" / "lugre-1995" / "breakaway.yaml"
    first, second = cached_run(tmp_path, scenario=scenario)
    assert second["refreshed"] is False and second["scipy.linalg"] is False
    assert second["probe"]  # what this test is about
    assert (second["hits"], second["misses"]) == (1, 0)
    assert second["metrics"] == first["metrics"]


def test_a_scenario_imports_only_the_block_modules_it_names(tmp_path):
    """Validating the paper's scenario imports the modules of its reference, estimator,
    controller, friction model and integrator (and the helpers they import), none of the other
    blocks' (frictionlab.model.registry: `add_package`); `frictionlab list`'s registries, all."""
    out = python(
        f"""
        import json, sys
        import frictionlab
        from frictionlab.model.registry import ESTIMATORS
        frictionlab.load_scenario({str(ROOT / "configs" / "paper.yaml")!r})
        blocks = lambda: sorted(m for m in sys.modules
                                if m.startswith("frictionlab.model.") and m.count(".") == 3)
        named = blocks()
        sorted(ESTIMATORS)
        print(json.dumps({{"named": named, "listed": blocks()}}))
        """,
        tmp_path,
    )
    assert out.returncode == 0, out.stderr
    found = json.loads(out.stdout)
    assert found["named"] == [
        "frictionlab.model.controllers.adaptive_lugre",
        "frictionlab.model.controllers.nominal",  # a helper adaptive_lugre imports
        "frictionlab.model.estimators.adaptive",
        "frictionlab.model.estimators.adaptive_exact",  # a helper adaptive imports
        "frictionlab.model.friction.lugre",
        "frictionlab.model.integrators.rk4",
        "frictionlab.model.references.sine",
    ]
    estimators = {m for m in found["listed"] if m.startswith("frictionlab.model.estimators.")}
    on_disk = {p.stem for p in (ROOT / "frictionlab" / "model" / "estimators").glob("*.py")}
    assert {m.rsplit(".", 1)[1] for m in estimators} == on_disk - {"__init__"}
