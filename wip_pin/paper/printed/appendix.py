r"""Entries of the Appendix: the general momentum and shape equations and the action."""

from __future__ import annotations

import numpy as np

from wip_pin.paper.printed.entry import entry, true
from wip_pin.paper.printed.reduced_dynamics import shape_equation_terms
from wip_pin.paper.printed.symmetry import printed_action

AP = "Appendix"


@entry(
    "momentum_formula1",
    depends_on=("wheel_angles",),
    section=AP,
    label="momentum_formula1",
    title="momentum in the body representation",
    printed=r"\langle J^{nhc}(g,r,\dot{g},\dot{r}), e_{i}(g,r) \rangle = \langle \frac{\partial l}{\partial \xi}, "
    r"e_{i}(r) \rangle := p_{i}",
    dims={"p1": "kg m^2 s^-1", "p2": "kg m^2 s^-1"},
    diagnosis="holds with e_i(r) = Ad_{g^-1} xi_i^q",
    explicit=False,
    notes="dl/dxi from Pinocchio; e_i(r) = Ad_{g^-1} xi_i^q (SE(2) adjoint, checked against Pinocchio's SE3); p_i ="
    " <dL/dq_dot, (xi_i)_Q> from Pinocchio.",
)
def _momentum_formula1(c, corrected):
    basis = c.true_body_basis
    mu = c.true_dl_dxi
    return {f"p{k + 1}": [true(np.einsum("ni,ni->n", mu, basis[:, k, :])), true(-c.true_p[:, k])] for k in range(2)}


@entry(
    "general_moment",
    depends_on=("wheel_angles", "torque"),
    section=AP,
    label="general_moment",
    title="generalized momentum equation, body representation",
    printed=r"\frac{d}{dt} p_{i} = \langle \frac{\partial l}{\partial \xi}, [\xi, e_{i}(r)] + \frac{\partial e_{i}}"
    r"{\partial r} \dot{r} \rangle",
    extended=r"\frac{d}{dt} p_{i} = \langle \frac{\partial l}{\partial \xi}, [\xi, e_{i}(r)] + \frac{\partial e_{i}}"
    r"{\partial r} \dot{r} \rangle + \langle Q, (\xi_i)_Q \rangle",
    dims={"p1": "kg m^2 s^-2", "p2": "kg m^2 s^-2"},
    diagnosis="holds with zero torque (the general form has no input term)",
    explicit=False,
    notes="[xi, eta] from Pinocchio's motion cross product; e_i(r) constant, so de_i/dr = 0.",
)
def _general_moment(c, corrected):
    pairings = c.true_moment_pairings
    out = {}
    for k in range(2):
        terms = [true(c.true_pdot[:, k]), true(-pairings[:, k])]
        if corrected:
            terms.append(true(-c.true_generator_forces[k]))
        out[f"p{k + 1}"] = terms
    return out


@entry(
    "shape_dynamics",
    depends_on=("wheel_angles", "torque"),
    section=AP,
    label="shape_dynamics",
    title="reduced nonholonomic shape equation, general form",
    printed=r"\frac{d}{dt} \frac{\partial l_{c}}{\partial \dot{r}} - \frac{\partial l_{c}}{\partial r} = N,\ N ="
    r" \langle"
    r"\mbox{ad}^{\ast}_{\xi} \frac{\partial l}{\partial \xi}, \mathcal{A}(\cdot) \rangle + \langle \frac{\partial l}"
    r"{\partial \xi}, \left( \mbox{d}A(\dot{r}, \cdot) \frac{\partial \Gamma(r)p}{\partial r} \right) \rangle",
    corrected=r"\frac{d}{dt} \frac{\partial l_{c}}{\partial \dot{r}} - \frac{\partial l_{c}}{\partial r} = \langle"
    r"\mbox{ad}^{\ast}_{\xi} \frac{\partial l}{\partial \xi}, \mathcal{A}(\cdot) \rangle - \langle \frac{\partial l}"
    r"{\partial \xi}, \frac{\partial \Gamma(r)p}{\partial r} \rangle + \tilde{Q}_r",
    dims="kg m^2 s^-2",
    corrected_inputs=True,
    diagnosis="the + between dA and d(Gamma p)/dr is missing (read literally the product vanishes, as dA = 0), and "
    "with it the d(Gamma p)/dr term has the wrong sign (see eqn:3)",
    explicit=False,
    notes="Read literally: <dl/dxi, dA(r_dot, .) d(Gamma p)/dr> with dA = 0 is zero. Also dA is printed with "
    "alpha_dot for r_dot. Ingredients as in eqn:3.",
)
def _shape_general(c, corrected):
    return shape_equation_terms(c, corrected, literal_product=True)


@entry(
    "appendix.action",
    depends_on=(),
    section=AP,
    title="the SE(2) action is a left action",
    printed=r"\Phi(e,q)= q,\ \Phi(g,\Phi(h,q))=(gh,q)",
    corrected=r"\Phi(e,q)= q,\ \Phi(g,\Phi(h,q))=\Phi(gh,q)",
    dims={"x": "m", "y": "m", "theta": "1"},
    diagnosis="typo: (gh, q) for Phi(gh, q); with it the SE(2) action of section 3 is a left action",
    explicit=False,
    notes="Read literally, (gh, q) is a point of G x Q whose configuration is q itself, and Phi(g, Phi(h, q)) = q "
    "fails; the corrected form composes gh in SE(2) (checked against Pinocchio's SE3) and acts with the action "
    "as printed in section 3. The identity part holds trivially.",
)
def _action(c, corrected):
    g, h, gh = c.group_pair  # gh: their product in SE(2)

    def act(element, x, y, theta):
        full = np.column_stack([element, np.zeros(len(element))])
        ax, ay, at, _, _ = printed_action(x, y, theta, 0.0 * x, 0.0 * x, full, False)
        return ax, ay, at

    inner = act(h, c.x, c.y, c.theta)
    left = act(g, *inner)
    right = act(gh, c.x, c.y, c.theta) if corrected else (c.x, c.y, c.theta)
    wrap = np.angle(np.exp(1j * (left[2] - right[2])))
    return {"x": [left[0], -right[0]], "y": [left[1], -right[1]], "theta": [true(wrap)]}
