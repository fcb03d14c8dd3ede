"""Section 2's equations (12)-(21): printed and convention-consistent forms, as SX and as text."""

from __future__ import annotations

import casadi as ca

from ccrobot.errors import ConfigError
from ccrobot.symbolic.section2.symbols import SYMBOLS, Convention, Section2Symbols, sign_of

EQUATIONS: tuple[str, ...] = ("12", "14", "15", "17", "18", "20", "21")
"""The derived equations judged by :func:`verify_section2`."""


def equation_sides(
    equation: str, convention: Convention, *, printed: bool, symbols: Section2Symbols = SYMBOLS
) -> tuple[ca.SX, ca.SX]:
    """``(lhs, rhs)`` of ``equation`` as printed or in its corrected form.

    ``F`` and ``X_ddot`` are the symbols of the true contact force and task
    acceleration, so the pair is an identity exactly when the equation is
    right. (20) is stated as :math:`\\Delta = v_n - (F_d - F)`, i.e. it is
    judged through (17) as the paper defines nothing else with it. The
    corrected form under a convention whose sign the printed equation already
    matches is the printed equation itself.

    Raises:
        ConfigError: Unknown ``equation`` or ``convention``.
    """
    s = symbols
    sign = 1.0 if printed else sign_of(convention)
    if printed:
        sign_of(convention)  # validate the name even though the printed form ignores it
    A = s.A
    omega = s.omega(sign)
    v = s.v_printed()
    lhs_err = s.X_ddot + s.Kv @ s.e_dot + s.Kp @ s.e
    if equation == "12":
        bracket = (
            s.Jh @ ca.inv(s.M) @ (s.tau(v) - s.N) + s.B @ (s.Be @ s.delta_dot + s.Ke @ s.delta)
        ) + (s.Jh_dot_q_dot - s.Ji_dot_delta_dot)
        return s.F, omega @ bracket
    if equation == "14":
        return s.X_ddot, v + (-1.0 if printed else sign) * A @ s.F
    if equation == "15":
        return s.F, omega @ (v + s.c)
    if equation == "17":
        return s.Fd - s.F, s.vn - s.delta_of(omega)
    if equation == "20":
        return s.delta_of(omega), s.vn - (s.Fd - s.F)
    if equation == "18":
        return lhs_err, A @ (s.Fd + (-1.0 if printed else sign) * s.F - s.vn)
    if equation == "21":
        if printed:
            return lhs_err, -A @ s.vn
        # (18) corrected is A (Fd - vn + sigma F); eliminate F with (17): F = Fd - vn + Delta.
        return lhs_err, A @ ((1.0 + sign) * (s.Fd - s.vn) + sign * s.delta_of(omega))
    raise ConfigError(f"equation must be one of {', '.join(EQUATIONS)}; got {equation!r}")


_A_TXT = "Jh M⁻¹ Jhᵀ"
_A_TEX = r"J_h M^{-1} J_h^{\top}"
_BRACKET12_TXT = "Jh M⁻¹ (τ − N) + Ji Me⁻¹ (Be δ̇ + Ke δ) + J̇h q̇ − J̇i δ̇"
_BRACKET12_TEX = (
    r"J_h M^{-1}(\tau - N) + J_i M_e^{-1}(B_e\dot\delta + K_e\delta)"
    r" + \dot J_h \dot q - \dot J_i \dot\delta"
)
_BRACKET15_TXT = "v + Ji Me⁻¹ (Be δ̇ + Ke δ) − J̇i δ̇"
_BRACKET15_TEX = r"v + J_i M_e^{-1}(B_e\dot\delta + K_e\delta) - \dot J_i \dot\delta"


def omega_txt(sign: float) -> str:
    return f"(Ji Me⁻¹ {'−' if sign > 0 else '+'} {_A_TXT})⁻¹"


def omega_tex(sign: float) -> str:
    return rf"\left(J_i M_e^{{-1}} {'-' if sign > 0 else '+'} {_A_TEX}\right)^{{-1}}"


def delta_txt(sign: float) -> str:
    return (
        f"Δ = [Ω {_A_TXT} − I](Fd − vn) − Ω[Kv ė + Kp e] + Ω[Ji Me⁻¹ (Be δ̇ + Ke δ) − J̇i δ̇], "
        f"Ω = {omega_txt(sign)}"
    )


def delta_tex(sign: float) -> str:
    return (
        rf"\Delta = \left[\Omega {_A_TEX} - I\right](F_d - v_n)"
        r" - \Omega\left[K_v \dot e + K_p e\right]"
        r" + \Omega\left[J_i M_e^{-1}(B_e\dot\delta + K_e\delta) - \dot J_i\dot\delta\right],\ "
        rf"\Omega = {omega_tex(sign)}"
    )


def equation_text(equation: str, convention: Convention, *, printed: bool) -> tuple[str, str]:
    """``(unicode, LaTeX)`` statement of ``equation``, printed or corrected for ``convention``."""
    sign = 1.0 if printed else sign_of(convention)
    err = "Ẍ + Kv ė + Kp e"
    err_tex = r"\ddot X + K_v \dot e + K_p e"
    pm, pm_tex = ("−", "-") if (printed or sign < 0) else ("+", "+")
    if equation == "12":
        return (
            f"F = {omega_txt(sign)} [{_BRACKET12_TXT}]",
            rf"F = {omega_tex(sign)}\left[{_BRACKET12_TEX}\right]",
        )
    if equation == "14":
        return f"Ẍ = v {pm} {_A_TXT} F", rf"\ddot X = v {pm_tex} {_A_TEX} F"
    if equation == "15":
        return (
            f"F = {omega_txt(sign)} [{_BRACKET15_TXT}]",
            rf"F = {omega_tex(sign)}\left[{_BRACKET15_TEX}\right]",
        )
    if equation == "17":
        if printed:
            return "Fd − F = vn − Δ", r"F_d - F = v_n - \Delta"
        return (
            f"Fd − F = vn − Δ with Δ of (20) using Ω = {omega_txt(sign)}",
            rf"F_d - F = v_n - \Delta\ \text{{with (20) using}}\ \Omega = {omega_tex(sign)}",
        )
    if equation == "20":
        return delta_txt(sign), delta_tex(sign)
    if equation == "18":
        return (
            f"{err} = {_A_TXT} (Fd {pm} F − vn)",
            rf"{err_tex} = {_A_TEX}(F_d {pm_tex} F - v_n)",
        )
    if equation == "21":
        if printed:
            return f"{err} = −{_A_TXT} vn", rf"{err_tex} = -{_A_TEX} v_n"
        if sign < 0:
            return (
                f"{err} = −{_A_TXT} Δ (Δ of corrected (20); equals −{_A_TXT} vn only when vn = Δ)",
                rf"{err_tex} = -{_A_TEX} \Delta",
            )
        return (
            f"{err} = {_A_TXT} (2 (Fd − vn) + Δ)",
            rf"{err_tex} = {_A_TEX}\left(2(F_d - v_n) + \Delta\right)",
        )
    raise ConfigError(f"equation must be one of {', '.join(EQUATIONS)}; got {equation!r}")
