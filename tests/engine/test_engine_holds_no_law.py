"""``ccrobot/engine`` traces the laws and holds none (checked on the source by AST).

Every physics or control formula lives once in ``ccrobot/laws``; the engine
only builds symbols, calls the laws, composes CasADi functions, generates
and compiles code, and drives ticks. A call to one of the math or
linear-algebra primitives below anywhere in ``engine/`` would be a law
restated there.
"""

from __future__ import annotations

import ast
from pathlib import Path

import ccrobot

ENGINE = Path(ccrobot.__file__).resolve().parent / "engine"

#: Calls that only a law makes (elementwise math, products, solves, norms).
FORBIDDEN = {
    "tanh", "exp", "expm1", "log", "sin", "cos", "tan", "asin", "acos", "atan", "atan2",
    "sqrt", "power", "mtimes", "dot", "cross", "norm_2", "norm_fro", "det", "inv", "pinv",
    "solve", "block_solve", "ldl_factor", "ldl_solve", "ldl_solve_factored", "cholesky",
    "lstsq", "expm", "eig", "eigvals", "svd", "sumsqr",
}  # fmt: skip


def _called_names(tree: ast.AST) -> list[tuple[str, int]]:
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            out.append((name, node.lineno))
    return out


def test_engine_calls_no_math_primitive():
    found = []
    for path in sorted(ENGINE.glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        found += [f"{path.name}:{ln} {n}()" for n, ln in _called_names(tree) if n in FORBIDDEN]
    assert not found, "law arithmetic in ccrobot/engine: " + ", ".join(found)


def test_the_check_can_fail(tmp_path):
    bad = "import casadi as ca\n\ndef f(x):\n    return ca.tanh(x) + ca.mtimes(x, x)\n"
    names = {n for n, _ in _called_names(ast.parse(bad))}
    assert {"tanh", "mtimes"} <= names & FORBIDDEN


def test_engine_imports_laws():
    text = "".join(p.read_text(encoding="utf-8") for p in ENGINE.glob("*.py"))
    for law in ("plant", "tracker", "metrics", "nn", "flpd", "impedance", "estimator"):
        assert f"ccrobot.laws.{law}" in text or f"ccrobot.laws import {law}" in text, law
