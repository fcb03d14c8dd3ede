"""Symbolic (CasADi) models: closed-chain dynamics, the FL-PD law, code generation.

Submodules are imported on first attribute access so that importing
``ccrobot.symbolic`` stays cheap and independent of optional pieces:

* :mod:`ccrobot.symbolic.dynamics`: :class:`SymbolicRobot`, SX kinematics,
  ``M``, ``h``, loop constraints and the reduction to task coordinates.
* :mod:`ccrobot.symbolic.flpd`: the feedback-linearised PD baseline as one
  ``casadi.Function`` (:func:`flpd_function`, :func:`flpd_compiled`) and its
  numpy reference :func:`flpd_numeric`.
* :mod:`ccrobot.symbolic.codegen`: cached C compilation
  (:func:`compile_function`) and the low-overhead caller :class:`FastCall`.

The FL-PD benchmark is :func:`ccrobot.bench.flpd.bench_flpd`.
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "SymbolicRobot": "ccrobot.symbolic.dynamics",
    "flpd_function": "ccrobot.symbolic.flpd",
    "flpd_compiled": "ccrobot.symbolic.flpd",
    "flpd_numeric": "ccrobot.symbolic.flpd",
    "FLPD_INPUTS": "ccrobot.symbolic.flpd",
    "FLPD_OUTPUTS": "ccrobot.symbolic.flpd",
    "compile_function": "ccrobot.symbolic.codegen",
    "compile_function_info": "ccrobot.symbolic.codegen",
    "CompileResult": "ccrobot.symbolic.codegen",
    "FastCall": "ccrobot.symbolic.codegen",
    "cache_dir": "ccrobot.symbolic.codegen",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'ccrobot.symbolic' has no attribute {name!r}")
    return getattr(importlib.import_module(mod), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
