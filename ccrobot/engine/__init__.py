"""The compiled, fused closed-loop engine (plant + controller + metrics in generated C).

The engine traces the laws with CasADi SX over the symbolic robot terms,
generates and compiles C, and runs ticks or batches; it holds no law and knows
no scenario. Scenarios reach it through the front door
:func:`ccrobot.experiments.run` (``engine="compiled"``), which sets it up in
:mod:`ccrobot.experiments.compiled`. Submodules:
:mod:`~ccrobot.engine.plant` and :mod:`~ccrobot.engine.controller` (SX
expressions), :mod:`~ccrobot.engine.loop` (the tick function, compilation,
cache), :mod:`~ccrobot.engine.layout` (state and parameter vectors).
Benchmarks are in :mod:`ccrobot.bench`, MJCF export in :mod:`ccrobot.model.mjcf`.
"""
