"""The compiled, fused closed-loop engine (plant + controller + metrics in generated C).

Quick start::

    from ccrobot.engine import run_with_engine
    from ccrobot.experiments.config import load_scenario

    result = run_with_engine(load_scenario("nn_position"), "compiled")

:func:`run_with_engine` is the uniform front door over the two engines
(:data:`ENGINES`): ``"numpy"`` is the readable numpy/Pinocchio reference
(:func:`ccrobot.experiments.runner.run_scenario`), ``"compiled"`` the
generated-C engine (:func:`ccrobot.engine.run.run_scenario_compiled`), which
reproduces it to rounding. Submodules: :mod:`~ccrobot.engine.plant` and
:mod:`~ccrobot.engine.controller` (SX expressions),
:mod:`~ccrobot.engine.loop` (the tick function, compilation),
:mod:`~ccrobot.engine.run` (scenarios), :mod:`~ccrobot.engine.bench`
(``ccrobot bench``), :mod:`~ccrobot.engine.mjcf` (``ccrobot export-mjcf``).
"""

from __future__ import annotations

import sys
from typing import Any

from ccrobot.errors import CompilerUnavailable, ConfigError

#: Engine names accepted by :func:`run_with_engine`.
ENGINES = ("numpy", "compiled")


def compiler_available() -> tuple[bool, str]:
    """Whether a working C compiler exists (``(True, "")``), else ``(False, reason)``."""
    from ccrobot.symbolic.codegen import find_compiler

    try:
        find_compiler()
    except CompilerUnavailable as exc:
        return False, str(exc)
    return True, ""


def default_engine(*, notify: bool = True) -> str:
    """``"compiled"`` when a C compiler is available, else ``"numpy"`` (with a one-line notice)."""
    ok, why = compiler_available()
    if ok:
        return "compiled"
    if notify:
        print(f"notice: no C compiler ({why}); using the numpy engine", file=sys.stderr)
    return "numpy"


def run_with_engine(cfg: Any, engine: str, **kw: Any) -> Any:
    """Run the scenario ``cfg`` on ``engine`` (``"numpy"`` or ``"compiled"``).

    Keyword arguments go to the engine's runner (``progress``, ``check``, ``log``;
    ``batch`` for the compiled one).

    Raises:
        ConfigError: unknown engine (the message lists the valid names).
    """
    if engine == "numpy":
        from ccrobot.experiments.runner import run_scenario

        kw.pop("batch", None)
        return run_scenario(cfg, **kw)
    if engine == "compiled":
        from ccrobot.engine.run import run_scenario_compiled

        return run_scenario_compiled(cfg, **kw)
    raise ConfigError(f"engine {engine!r} is unknown; valid: {', '.join(ENGINES)}")


__all__ = ["ENGINES", "compiler_available", "default_engine", "run_with_engine"]
