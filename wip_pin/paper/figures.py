r"""Figures of a robot that the errata quote: the printed pitch equation near upright.

The printed shape equation (``shape_dynamics_eqn``, ``eqn:8``) has the reduced
pitch inertia m_b b² + I_Byy − m_b² b² cos² α / h, whose last term lacks r²: it
adds kg to kg m². Its value, and with it the sign of the linearised equation
α̈ = λ α at upright (zero torque and yaw), therefore depends on the unit
system. These functions evaluate it in SI and in cgs, beside the true value
(the corrected inertia m_b b² + I_Byy − r² m_b² b² / h, which the tests check
against Pinocchio's forward dynamics).
"""

from __future__ import annotations

from dataclasses import dataclass

from wip_pin.paper.truth.sample import rescale_parameters
from wip_pin.robot.parameters import WipParameters

#: SI to cgs: grams per kilogram and centimetres per metre.
CGS_MASS, CGS_LENGTH = 1e3, 1e2


@dataclass(frozen=True)
class UprightPitchFigures:
    """The printed and the true pitch equation at upright, linearised: J α̈ = k α.

    Attributes:
        printed_inertia_si: The printed reduced pitch inertia at α = 0 in SI [kg m² and kg mixed].
        printed_inertia_cgs: The same in cgs [g cm² and g mixed].
        true_inertia: The true reduced pitch inertia at α = 0 [kg m²].
        printed_rate_si: λ = α̈/α of the printed equation in SI [s⁻²] (> 0: unstable).
        printed_rate_cgs: The same in cgs [s⁻²].
        true_rate: λ of the true equation [s⁻²].
    """

    printed_inertia_si: float
    printed_inertia_cgs: float
    true_inertia: float
    printed_rate_si: float
    printed_rate_cgs: float
    true_rate: float


def _printed(params: WipParameters) -> tuple[float, float]:
    """(printed inertia, printed λ) in the units of ``params``: (c − m_b² b²/h) α̈ = −m_b g b α."""
    mb, b, r = params.body_mass, params.com_distance, params.wheel_radius
    h = (mb + 2.0 * params.wheel_mass) * r**2 + 2.0 * params.wheel_inertia_axial
    inertia = mb * b**2 + params.body_inertia[1] - mb**2 * b**2 / h
    return inertia, -mb * params.gravity * b / inertia


def compute_upright_pitch_figures(params: WipParameters) -> UprightPitchFigures:
    """The printed pitch equation at upright in SI and in cgs, and the true one."""
    mb, b, r = params.body_mass, params.com_distance, params.wheel_radius
    h = (mb + 2.0 * params.wheel_mass) * r**2 + 2.0 * params.wheel_inertia_axial
    true_inertia = mb * b**2 + params.body_inertia[1] - r**2 * mb**2 * b**2 / h
    inertia_si, rate_si = _printed(params)
    inertia_cgs, rate_cgs = _printed(rescale_parameters(params, CGS_MASS, CGS_LENGTH, 1.0))
    return UprightPitchFigures(
        printed_inertia_si=inertia_si,
        printed_inertia_cgs=inertia_cgs,
        true_inertia=true_inertia,
        printed_rate_si=rate_si,
        printed_rate_cgs=rate_cgs,
        true_rate=mb * params.gravity * b / true_inertia,
    )


def _stability(rate: float) -> str:
    return "unstable" if rate > 0 else "stable"


def upright_pitch_text(params: WipParameters) -> str:
    """One paragraph of figures for the errata (this robot)."""
    f = compute_upright_pitch_figures(params)
    return (
        f"at α = 0 the printed reduced pitch inertia is {f.printed_inertia_si:.4g} in SI (the true value is "
        f"{f.true_inertia:.4g} kg m²) and {f.printed_inertia_cgs:.4g} in cgs; with zero torque and no yaw the printed "
        f"equation gives α̈/α = {f.printed_rate_si:+.3g} s⁻² in SI ({_stability(f.printed_rate_si)}) and "
        f"{f.printed_rate_cgs:+.3g} s⁻² in cgs ({_stability(f.printed_rate_cgs)}); the true equation gives "
        f"{f.true_rate:+.3g} s⁻² ({_stability(f.true_rate)})"
    )


#: The figures the errata quote beside an entry's diagnosis, by entry id.
ENTRY_FIGURES = {"shape_dynamics_eqn": upright_pitch_text, "eqn:8": upright_pitch_text}
