"""Benchmarks (``ccrobot bench``): the compiled engine against numpy/Pinocchio and MuJoCo, side by side.

One run on the same machine measures (all on the 4RRR at the 1 kHz tick):

* **plant** — CPU µs per simulated ms: the compiled plant (one call per ms
  from Python: stage, RK4, projection), the numpy/Pinocchio plant
  (:func:`ccrobot.bench.plant.bench_plant`), Pinocchio ``constraintDynamics``
  alone (µs per call; an RK4 ms needs four) and MuJoCo ``mj_step`` on the MJCF
  exported by :mod:`ccrobot.model.mjcf` (skipped with a notice without the
  ``bench`` extra). Paper environment attached and friction on for the
  ccrobot plants; MuJoCo has the robot only (its tree is the same);
* **model** — ``RobotModel.inverse_kinematics`` (warm start) and
  ``task_dynamics`` (issue 2's goals 50 µs, 100 µs);
* **flpd** — :func:`ccrobot.bench.flpd.bench_flpd`;
* **controller tick** — the numpy NN impedance controller (``nn_position``,
  all terms) vs the compiled controller function (measurement, filter, NN,
  tracker, redundancy resolution);
* **closed loop** — realtime factor of ``nn_position``: numpy runner,
  compiled with one call per tick from Python, compiled batched
  (:data:`ccrobot.experiments.compiled.FOLD_BATCH` ticks per call, metrics only);
* **sweep** — 10 s metrics-only episodes per hour on all cores (local
  worker processes, parameters varied at runtime, no recompilation);
* **accuracy** — every plant on the same open-loop torque sequence in free
  space without friction (MuJoCo has no tanh friction law): largest loop
  residual and largest task deviation from a tight reference (numpy plant
  with a 0.1 ms step).

CPU time is ``time.process_time`` (the machine may be shared), the best of a
few repeats. Speed goals live here, never in tests.

Modules: :mod:`~ccrobot.bench.plant`, :mod:`~ccrobot.bench.model`,
:mod:`~ccrobot.bench.flpd`, :mod:`~ccrobot.bench.controller`,
:mod:`~ccrobot.bench.closed_loop`, :mod:`~ccrobot.bench.sweep`,
:mod:`~ccrobot.bench.accuracy`; :mod:`~ccrobot.bench.suite` runs them all
(:func:`run_bench`) and formats the report (:func:`format_report`).

Quick start::

    from ccrobot.bench import format_report, run_bench

    print(format_report(run_bench(quick=True)))
"""

from ccrobot.bench.suite import TARGETS, format_report, run_bench

__all__ = ["TARGETS", "format_report", "run_bench"]
