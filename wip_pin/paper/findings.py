r"""The errata's findings: what to fix in the paper before using it, most consequential first.

Each finding groups the entries one error explains. The report renders them
at the top of the errata, with each entry's typeset equation number; a test
keeps them complete (every entry whose printed form fails is in a finding)
and consistent (a finding lists an entry only if the check agrees with what
the finding says about it).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Finding:
    """One error of the paper and the entries it explains.

    Attributes:
        title: The error in a few words.
        fix: What to change, in the paper's notation.
        entries: Ids of the entries whose printed form fails because of it.
        holds_only_with_absolute_angles: For a finding about a convention
            rather than a formula: entries that hold with absolute wheel
            angles but not with relative ones (the check confirms each).
    """

    title: str
    fix: str
    entries: tuple[str, ...] = ()
    holds_only_with_absolute_angles: tuple[str, ...] = ()


FINDINGS: tuple[Finding, ...] = (
    Finding(
        "The pitch (shape) equation, the one a controller is built on, is wrong",
        "In (43) and (50) the gravity term has the wrong sign, in every unit system; r² is missing in the "
        "reduced pitch inertia m_b b² + I_B − r² m_b² b² cos² α / h and in the α̇² term (which also lacks an "
        "m_b b), the p₂² term has the wrong sign and r for r², and the motor torque term "
        "−(1 + r m_b b cos α / h)(τ₁ + τ₂) is missing. Because the printed inertia adds kg to kg m², its value "
        "and its sign depend on the units, and so does whether the printed equation makes upright stable. The "
        "same inertia lacks r² (or has r for r²) in the constrained reduced Lagrangians of Theorem 1.",
        ("shape_dynamics_eqn", "eqn:8", "theorem1.l_c_Omega", "theorem1.l_c_p"),
    ),
    Finding(
        "The inputs u₁, u₂ are wrong",
        "u₁ = τ₁ + τ₂ (the printed r(τ₁ + τ₂)/2 has units N m²) and u₂ = d(τ₂ − τ₁)/(2r) (the printed "
        "r(τ₂ − τ₁)/d is inverted); the momentum equations (48), (49) with inputs inherit them.",
        ("u1", "u2", "eqn:6", "eqn:7"),
    ),
    Finding(
        "The yaw inertia I_θ, and with it f(α), reads d as half the track",
        "Each wheel's mass sits at d/2 from the yaw axis: I_θ has ½ m_W d², not 2 m_W d², with d the track "
        "width (the d²/(2r²) I_Wyy of f(α) already reads d as the track). Every equation written with I_θ or "
        "f(α) fails through it, even where its form is right.",
        (
            "I_theta",
            "lagrangian",
            "lagrangian2",
            "f_alpha",
            "momentum_1.covector",
            "momentum_2",
            "momentum_dyn1",
            "theorem2.l_c",
            "theorem2.momenta",
            "claim1.momentum",
            "claim1.Gamma",
            "theorem1.p1",
            "theorem1.l_Omega",
        ),
    ),
    Finding(
        "The yaw-momentum equation and its coefficients are wrong",
        "Eliminating φ̇ = (p₁ − r m_b b cos α α̇)/h, the α̇ term of (29) and (49) has the wrong sign and lacks r; "
        "in Theorem 1 the left side of the second equation is ṗ₂ (printed ṗ₁), σ_α̇p lacks an r and σ_pp = "
        "−m_b b r sin α /(f h) (wrong sign, spurious ½); the reduced Lagrangian of Theorem 2's proof has the "
        "wrong sign on m_b b sin α θ̇ ξ₂.",
        ("momentum_dyn2", "eqn:7", "theorem1.sigma", "theorem2.l"),
    ),
    Finding(
        "The nonholonomic connection misses a factor r",
        "𝒜(α) = (r m_b b cos α / h)(r e₁ + e₄) dα: both components of the printed 𝒜 lack an r, in (36), (39) and (47).",
        ("claim1.A", "nonholo_connection", "eqn:5"),
    ),
    Finding(
        "The reduced shape equation of the appendix and its ingredients have sign and unit errors",
        "In (46) the ⟨∂l/∂ξ, ∂(Γp)/∂α⟩ term has the wrong sign; in (59) the + between dA and ∂(Γp)/∂r is "
        "missing; the third component of ad*_ξ ∂l/∂ξ is ξ₁ ∂l/∂ξ₂ − ξ₂ ∂l/∂ξ₁; ∂l/∂ξ has the three m_b b "
        "couplings with the wrong sign and 2 I_Wyy/r² for 2 I_Wyy.",
        ("eqn:3", "shape_dynamics", "eqn:3.ad_star", "eqn:3.dl_dxi"),
    ),
    Finding(
        "The Case I model (13) is wrong",
        "In L_c, a₂ = m_b b r cos α (the printed (m_b + 2m_W) r² does not belong), and a₁, a₃ have r²/d² with d "
        "the track (and the corrected I_θ). The printed right-hand sides of (13) are exactly minus what the "
        "paper's own (9)–(10) give with its A and B, and twice too large through A; the α equation lacks the "
        "motors' reaction −(τ₁ + τ₂).",
        (
            "L_c",
            "L_c.a1",
            "L_c.a2",
            "L_c.a3",
            "euler_lagrange.alpha",
            "euler_lagrange.phi1",
            "euler_lagrange.phi2",
        ),
    ),
    Finding(
        "The rolling constraints miss a factor ½, and A is stated with the wrong sign",
        "The axle midpoint moves at the mean wheel speed: ẋ = (r/2) cos θ (φ̇₁ + φ̇₂), ẏ = (r/2) sin θ (φ̇₁ + "
        "φ̇₂) in (2), (3), and A^x, A^y of (12) carry r/2. The matrix A after (4) is right once its rows carry "
        "the ½ and the text says ṡ + Aṙ = 0, the convention of (12). The curvature and the reconstruction "
        "inherit the ½.",
        (
            "constraint_eqn1",
            "constraint_eqn2",
            "constraint_matrix.x",
            "constraint_matrix.y",
            "constraint_matrix.theta",
            "ehresmann_connection.x",
            "ehresmann_connection.y",
            "curvature.phi1phi2",
            "curvature.phi2phi1",
            "reconstruction.case1",
            "L_c.definition",
        ),
    ),
    Finding(
        "The wheel angles must be absolute, although the text defines them relative to the body",
        "The text measures φ₁, φ₂ from the body (as the robot's joints do), but the equations hold only for "
        "angles measured about the axle from the heading frame, φ_abs = α + φ_rel: with relative angles pitching "
        "would roll the wheels. Read every φ as absolute.",
        holds_only_with_absolute_angles=(
            "wheel_constraint.left",
            "wheel_constraint.right",
            "L_c.c",
            "curvature.zero",
            "X2.case1",
            "case2.phi_mean",
            "new_constraint.x",
            "new_constraint.y",
            "X2.case2",
            "body_velocity.constraint",
            "momentum_1",
            "p2_rate",
        ),
    ),
    Finding(
        "The Case I and Case II vector fields have sign errors",
        "X₁ = cos θ ∂/∂x + sin θ ∂/∂y + … (the printed − sin θ), and X₃ turns the wheels by ∓ d/(2r), not "
        "± d/r; D_q of (15) is therefore not spanned by the printed fields.",
        ("X1.case1", "X3.case1", "D_q.case1", "X1.case2"),
    ),
    Finding(
        "Definitions and typos in Case II and the appendix",
        "φ is defined as φ₁ + φ₂ and two lines later as (φ₁ + φ₂)/2 (the mean is meant); the yaw is "
        "(r/d)(φ₂ − φ₁), not α = φ₁ − φ₂; the tangent lift has cos θ for cos θ̄; L_c of Case II misses a ½, has "
        "α̇ for α̇² and no potential; the action property reads (gh, q) for Φ(gh, q).",
        ("case2.phi_sum", "case2.yaw_difference", "case2.tangent_lift", "L_c.case2", "appendix.action"),
    ),
)
