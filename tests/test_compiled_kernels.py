"""The compiled (numba) kernels: their on-disk cache must never go stale."""

import importlib
import json
import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core.registry import CPUDispatcher

import drake_a1
import drake_a1._kernels as kernels_module

ROOT = Path(__file__).resolve().parents[1]


def kernels():
    for info in pkgutil.walk_packages(drake_a1.__path__, "drake_a1."):
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            if isinstance(value, CPUDispatcher) and value.py_func.__module__ == module.__name__:
                yield module.__name__, name, value


def test_there_are_kernels():
    assert {name for _, name, _ in kernels()} >= {"leg_torques", "raibert_footholds", "_condensed_cost"}


def test_no_kernel_calls_a_kernel_of_another_module():
    # numba's cache (cache=True) is keyed on the source file of the compiled function alone: a kernel
    # that called into another module would keep running the old code after that module changed.
    offenders = []
    for module, name, kernel in kernels():
        for used in kernel.py_func.__code__.co_names:
            target = kernel.py_func.__globals__.get(used)
            if isinstance(target, CPUDispatcher) and target.py_func.__module__ != module:
                offenders.append(f"{module}.{name} -> {target.py_func.__module__}.{used}")
    assert offenders == []


# In a fresh process with an empty numba cache: `compile_kernels` (with its helper process), then a
# short run of every controller, counting the package's kernels numba still compiles (or loads).
_COLD_RUNS = r'''
import json, sys
from numba.core import event
import drake_a1._kernels as kernels
if sys.argv[1] == "failing-helper":  # the helper (a fork) fails at once: everything compiles here
    def fail(groups, claims):
        raise RuntimeError("a failing helper")
    kernels._helper_work = fail
if sys.argv[1] == "failing-interpreter":  # the same, with the helper a fresh interpreter
    kernels._can_fork = lambda: False
    kernels.sys.executable = "/bin/false"
kernels.compile_kernels()
late = []

class Late(event.Listener):
    def on_start(self, compile_event):
        f = getattr(compile_event.data.get("dispatcher"), "py_func", None)
        if f is not None and f.__module__.startswith("drake_a1."):
            late.append(f.__module__ + "." + f.__qualname__)

    def on_end(self, compile_event):
        pass

compiled = all(k.signature() in k.dispatcher().overloads for k in kernels.KERNELS)
if sys.argv[1] == "runs":
    event.register("numba:compile", Late())
    from drake_a1.config import CONTROLLERS, load_scenario
    from drake_a1.diagrams.simulation import run_scenario
    for controller in CONTROLLERS:
        scenario = load_scenario("examples/scenarios/periodic.yaml", "{duration: 2.0, controller: %s}" % controller)
        run_scenario(scenario, progress_interval=0)
print(json.dumps({"late": sorted(set(late)), "compiled": compiled}))
'''


def _cold(mode: str, cache_dir) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    output = subprocess.run([sys.executable, "-c", _COLD_RUNS, mode], capture_output=True, text=True, env=env,
                            cwd=ROOT, timeout=600)
    assert output.returncode == 0, output.stderr
    return json.loads(output.stdout.strip().splitlines()[-1]), output.stderr


@pytest.mark.slow
def test_the_kernels_compiled_ahead_are_all_a_run_compiles(tmp_path):
    result, stderr = _cold("runs", tmp_path)
    assert result["compiled"]
    assert result["late"] == []  # a kernel or argument type missing from KERNELS would compile here
    assert "compiling the numba kernels on 2 processes" in stderr
    assert len(list(tmp_path.rglob("*.nbi"))) >= len(kernels_module.KERNELS)  # the cache holds them now


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["failing-helper", "failing-interpreter"])
def test_a_failing_helper_only_costs_time(tmp_path, mode):
    result, _ = _cold(mode, tmp_path)
    assert result["compiled"]


def test_the_work_is_shared_out_by_whole_groups_the_longest_first():
    groups = kernels_module._groups(list(kernels_module.KERNELS))
    assert sorted(k.name for g in groups for k in g) == sorted(k.name for k in kernels_module.KERNELS)
    for group in groups:
        assert len({k.group or k.name for k in group}) == 1
    loads = [sum(k.seconds for k in g) for g in groups]
    assert loads == sorted(loads, reverse=True)


class _Counted:
    def __init__(self, name):
        self.name, self.compiled = name, 0

    def compile(self):
        self.compiled += 1


def test_a_group_is_compiled_by_the_process_that_claims_it_first(tmp_path):
    groups = [[_Counted("a"), _Counted("b")], [_Counted("c")], [_Counted("d")]]
    (tmp_path / "1").touch()  # the other process has taken the second group
    kernels_module._compile_claimed(groups, str(tmp_path))
    assert [[k.compiled for k in g] for g in groups] == [[1, 1], [0], [1]]
    kernels_module._compile_claimed(groups, str(tmp_path))  # all claimed now: nothing more
    assert [[k.compiled for k in g] for g in groups] == [[1, 1], [0], [1]]


def test_the_kernels_compile_without_the_vectorizers_and_leave_numbas_settings_as_they_were():
    from numba.core import config

    before = config.LOOP_VECTORIZE, config.SLP_VECTORIZE
    with kernels_module._without_vectorizers():
        assert (config.LOOP_VECTORIZE, config.SLP_VECTORIZE) == (False, False)
    assert (config.LOOP_VECTORIZE, config.SLP_VECTORIZE) == before
    with pytest.raises(RuntimeError), kernels_module._without_vectorizers():
        raise RuntimeError("a failed compilation")
    assert (config.LOOP_VECTORIZE, config.SLP_VECTORIZE) == before


def test_a_nested_kernel_is_not_callable_from_python_but_runs_inside_its_callers():
    import numpy as np

    from drake_a1 import srb_model

    with pytest.raises(TypeError):
        srb_model._rotate_inertia(np.eye(3), np.eye(3), np.empty((3, 3)))
    prediction = srb_model.condensed_prediction(np.zeros(2), np.zeros((2, 4, 3)), np.zeros((2, 6)),
                                                np.ones((2, 4), dtype=bool), 0.03, 12.0, np.eye(3))
    assert np.all(np.isfinite(prediction.S_u))
