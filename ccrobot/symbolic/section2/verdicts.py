"""Verdicts of the Section 2 check: one per equation and convention, the PD law, the report."""

from __future__ import annotations

from dataclasses import dataclass, field

from ccrobot.errors import ConfigError, ModelProblem
from ccrobot.symbolic.section2.equations import EQUATIONS, delta_txt, omega_txt
from ccrobot.symbolic.section2.symbols import CONVENTIONS

HOLD_TOLERANCE = 1e-8
"""An equation holds as printed when its relative residual is at most this on every instance."""

CORRECTED_TOLERANCE = 1e-9
"""Every corrected (convention-consistent) form must meet this relative residual."""


@dataclass(frozen=True)
class EquationVerdict:
    """How one equation fares under one convention.

    Attributes:
        equation: Paper equation number, e.g. ``"14"``.
        convention: ``"paper"`` or ``"reaction"``.
        holds_as_printed: Max relative residual of the printed form <= :data:`HOLD_TOLERANCE`.
        max_residual: Max relative residual of the printed form over all instances.
        corrected: Corrected form (unicode), ``None`` when it holds as printed.
        corrected_latex: LaTeX of ``corrected`` (``None`` likewise).
        corrected_max_residual: Max relative residual of the convention-consistent
            form (the printed one when it holds); always <= :data:`CORRECTED_TOLERANCE`.
        printed: The printed form (unicode).
        printed_latex: The printed form (LaTeX).
    """

    equation: str
    convention: str
    holds_as_printed: bool
    max_residual: float
    corrected: str | None
    corrected_latex: str | None
    corrected_max_residual: float
    printed: str
    printed_latex: str

    def __post_init__(self) -> None:
        if not self.corrected_max_residual <= CORRECTED_TOLERANCE:
            raise ModelProblem(
                f"corrected form of ({self.equation}) under {self.convention!r} has residual "
                f"{self.corrected_max_residual:.3g} > {CORRECTED_TOLERANCE:g}; the derivation is wrong"
            )
        if self.holds_as_printed != (self.max_residual <= HOLD_TOLERANCE):
            raise ModelProblem(f"inconsistent verdict for ({self.equation}) {self.convention!r}")

    def to_json_dict(self) -> dict[str, object]:
        """``{"equation", "holds_as_printed", "max_residual", "corrected"}``."""
        return {
            "equation": self.equation,
            "holds_as_printed": self.holds_as_printed,
            "max_residual": self.max_residual,
            "corrected": self.corrected,
        }


@dataclass(frozen=True)
class PdLawVerdict:
    """Stability of the PD law (16) in free motion.

    Attributes:
        stable_as_printed: Every closed loop of the printed law is Hurwitz.
        stable_form: The stabilising law (unicode).
        stable_form_latex: The stabilising law (LaTeX).
        max_real_eig_printed: Largest real part of a closed-loop eigenvalue,
            printed law, over all instances (positive gains) [1/s].
        max_real_eig_stable: The same for ``stable_form`` (negative) [1/s].
    """

    stable_as_printed: bool
    stable_form: str
    stable_form_latex: str
    max_real_eig_printed: float
    max_real_eig_stable: float

    def to_json_dict(self) -> dict[str, object]:
        """``{"stable_as_printed", "stable_form"}``."""
        return {"stable_as_printed": self.stable_as_printed, "stable_form": self.stable_form}


STABLE_FORM = (
    "v = Ẍd + Kv ė + Kp e + Jh M⁻¹ Jhᵀ (Fd − vn)  "
    "(free motion, F = 0: ë + Kv ė + Kp e = −Jh M⁻¹ Jhᵀ (Fd − vn), Hurwitz for SPD Kp, Kv)"
)
STABLE_FORM_LATEX = (
    r"v = \ddot X_d + K_v \dot e + K_p e + J_h M^{-1} J_h^{\top}(F_d - v_n)"
    r"\ \Rightarrow\ \ddot e + K_v \dot e + K_p e = -J_h M^{-1} J_h^{\top}(F_d - v_n)\ (F = 0)"
)

_OMEGA_NOTES = (
    "Me⁻¹ is undefined when Me is singular (e.g. Me = 0, a massless environment).",
    "Paper convention: Ω = (Ji Me⁻¹ − Jh M⁻¹ Jhᵀ)⁻¹ is undefined when the difference is singular; "
    "with Jh = Ji = I it equals M (M − Me)⁻¹ Me, singular whenever M − Me is, e.g. when M⁻¹ and "
    "Me⁻¹ share an eigenpair (M = Me in particular).",
    "Reaction convention: Ω = (Ji Me⁻¹ + Jh M⁻¹ Jhᵀ)⁻¹; with Ji = I it is symmetric positive "
    "definite for SPD M, Me (in reduced task coordinates (Me⁻¹ + M̄⁻¹)⁻¹ = M̄ (M̄ + Me)⁻¹ Me); "
    "for a general Ji it can still be singular.",
)


@dataclass(frozen=True)
class Section2Report:
    """Verdicts on (12)-(21) for both conventions and on the PD law (16).

    Attributes:
        n_instances: Random instances per convention.
        seed: Seed of :func:`random_instances`.
        verdicts: One :class:`EquationVerdict` per (convention, equation).
        pd_law_16: Stability verdict of (16).
        robot: The robot whose ``J_h`` and ``M`` the instances use (``None``: random).
    """

    n_instances: int
    seed: int
    verdicts: tuple[EquationVerdict, ...]
    pd_law_16: PdLawVerdict
    omega_notes: tuple[str, ...] = field(default=_OMEGA_NOTES)
    robot: str | None = None

    def verdict(self, equation: str, convention: str) -> EquationVerdict:
        """The verdict on ``equation`` under ``convention``."""
        for v in self.verdicts:
            if v.equation == equation and v.convention == convention:
                return v
        raise ConfigError(
            f"no verdict for equation {equation!r} under {convention!r}; equations are "
            f"{', '.join(EQUATIONS)} and conventions {', '.join(CONVENTIONS)}"
        )

    def to_json_dict(self) -> dict[str, object]:
        """The machine-readable report (schema in the module docs)."""
        return {
            "conventions": {
                conv: [self.verdict(eq, conv).to_json_dict() for eq in EQUATIONS]
                for conv in CONVENTIONS
            },
            "pd_law_16": self.pd_law_16.to_json_dict(),
            "robot": self.robot,
        }

    def to_text(self) -> str:
        """Human-readable table of verdicts, with Ω and Δ spelled out."""
        lines = [
            f"Paper Section 2, eqs. (12)-(21): {self.n_instances} random instances (seed {self.seed})"
            + (
                f" with J_h and M of robot {self.robot!r} at random closed configurations,"
                if self.robot
                else ","
            ),
            f"relative residual ||lhs - rhs|| / max(||lhs||, ||rhs||); holds if <= {HOLD_TOLERANCE:g}.",
            "",
        ]
        for conv in CONVENTIONS:
            tf = "τf = +Jhᵀ F (as printed)" if conv == "paper" else "τf = −Jhᵀ F (F acts on env.)"
            lines.append(f"Convention {conv!r}: {tf}")
            lines.append(
                f"  {'eq':<5}{'as printed':<12}{'max resid':<12}{'corr. resid':<13}corrected"
            )
            for eq in EQUATIONS:
                v = self.verdict(eq, conv)
                lines.append(
                    f"  ({eq}) {'holds' if v.holds_as_printed else 'FAILS':<12}"
                    f"{v.max_residual:<12.2e}{v.corrected_max_residual:<13.2e}"
                    f"{v.corrected if v.corrected is not None else '-'}"
                )
            lines.append("")
        lines += [
            "Printed:",
            f"  (19) Ω = {omega_txt(1.0)}",
            f"  (20) {delta_txt(1.0)}",
            "Corrected for the reaction convention:",
            f"  Ω = {omega_txt(-1.0)}",
            f"  {delta_txt(-1.0)}",
            "Where Ω is singular or undefined:",
            *(f"  - {note}" for note in self.omega_notes),
            "",
            "PD law (16), e = Xd − X, free motion (F = 0), SPD gains:",
            f"  stable as printed: {self.pd_law_16.stable_as_printed} "
            f"(max Re λ = {self.pd_law_16.max_real_eig_printed:.3g}; closed loop ë = Kv ė + Kp e + …)",
            f"  stable form: {self.pd_law_16.stable_form}",
            f"  (max Re λ = {self.pd_law_16.max_real_eig_stable:.3g})",
        ]
        return "\n".join(lines) + "\n"
