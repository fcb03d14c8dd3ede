"""The front door over the two engines: ``run(cfg, engine="numpy" | "compiled")``.

Quick start::

    from ccrobot.experiments import load_scenario, run

    result = run(load_scenario("nn_position"), engine="compiled")

:data:`ENGINES` names the back ends: ``"numpy"`` is the readable
numpy/Pinocchio reference (:func:`ccrobot.experiments.runner.run_scenario`),
``"compiled"`` the generated-C engine
(:func:`ccrobot.experiments.compiled.run_scenario_compiled`, built by
:mod:`ccrobot.engine`), which reproduces it to rounding. Both return the same
:class:`~ccrobot.experiments.runner.RunResult`.
"""

from __future__ import annotations

import sys
from typing import Any

from ccrobot.errors import CompilerUnavailable, ConfigError

#: Engine names accepted by :func:`run`.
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


def run(cfg: Any, engine: str | None = None, **kw: Any) -> Any:
    """Run the scenario ``cfg`` on ``engine`` (``"numpy"`` or ``"compiled"``).

    Args:
        cfg: The scenario (:class:`~ccrobot.experiments.config.ScenarioConfig`).
        engine: One of :data:`ENGINES`; ``None`` is :func:`default_engine`
            (compiled when a C compiler exists, as on the command line).
        **kw: Passed to the engine's runner (``progress``, ``check``, ``log``;
            ``batch`` for the compiled one, ignored by numpy).

    Returns:
        The :class:`~ccrobot.experiments.runner.RunResult`.

    Raises:
        ConfigError: unknown engine (the message lists the valid names).
    """
    if engine is None:
        engine = default_engine()
    if engine == "numpy":
        from ccrobot.experiments.runner import run_scenario

        kw.pop("batch", None)
        return run_scenario(cfg, **kw)
    if engine == "compiled":
        from ccrobot.experiments.compiled import run_scenario_compiled

        return run_scenario_compiled(cfg, **kw)
    raise ConfigError(f"engine {engine!r} is unknown; valid: {', '.join(ENGINES)}")


__all__ = ["ENGINES", "compiler_available", "default_engine", "run"]
