"""Every time-stepping law of ccrobot, written once for numpy and CasADi ``SX``.

Each module holds one law (or a few tightly coupled ones) as pure
functions ``law(xp, params, ...)`` over the array namespace ``xp``
(:mod:`ccrobot.laws.xp`) and one frozen parameter structure whose fields
are structural or runtime (:mod:`ccrobot.laws.params`). ``sim`` and
``control`` wrap them in stateful numpy objects; ``engine`` traces the
same functions with ``SX`` and compiles them. This package imports only
``ccrobot.errors`` and ``ccrobot.types``.
"""

from ccrobot.laws.xp import NUMPY, casadi_namespace

__all__ = ["NUMPY", "casadi_namespace"]
