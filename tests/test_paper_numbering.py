"""The typeset equation numbers of the errata, recounted from the paper's LaTeX.

Two computations: pdflatex's own resolution of every equation label
(tests/data/paper_labels_pdflatex.txt) checks this file's counter
(tests/helpers/latex_numbering.py), and the counter, run on the LaTeX at each entry's
place in the source, checks the package's table (wip_pin.paper.numbering).
"""

import os
import re
from pathlib import Path

import pytest
from helpers import latex_numbering

from wip_pin.paper import REGISTRY
from wip_pin.paper.numbering import EQUATION_NUMBERS

DATA = Path(__file__).resolve().parent / "data"
PAPER_DIR = Path(os.environ.get("WIP_PIN_PAPER_LATEX", "/work/shared/paper"))

#: Where each entry is in the source: a snippet of the LaTeX (whitespace ignored) that occurs once, or
#: (snippet, occurrences) for a snippet that occurs more than once (the entry's occurrences, from 0).
LOCATORS = {
    "wheel_constraint.contact_points": r"\label{wheel_constraint}",
    "wheel_constraint.left": r"\label{wheel_constraint}",
    "wheel_constraint.right": r"\label{wheel_constraint}",
    "wheel_constraint.lateral": r"\label{wheel_constraint}",
    "constraint_eqn1": r"\label{constraint_eqn1}",
    "constraint_eqn2": r"\label{constraint_eqn2}",
    "constraint_eqn3": r"\label{constraint_eqn3}",
    "constraint_matrix.x": r"=\begin{bmatrix}0&-r\cos\theta&-r\cos\theta\\0&-r\sin\theta&",
    "constraint_matrix.y": r"=\begin{bmatrix}0&-r\cos\theta&-r\cos\theta\\0&-r\sin\theta&",
    "constraint_matrix.theta": r"=\begin{bmatrix}0&-r\cos\theta&-r\cos\theta\\0&-r\sin\theta&",
    "ehresmann_connection.x": r"\label{ehresmann_connection}",
    "ehresmann_connection.y": r"\label{ehresmann_connection}",
    "ehresmann_connection.theta": r"\label{ehresmann_connection}",
    "lagrangian": r"\label{lagrangian}",
    "I_theta": (r"I_{\theta}(\alpha) = 2 I_{Wzz} + I_{Bz}", (0, 1)),
    "L_c.definition": "L_{c}(\\alpha,\\dot{\\alpha},\\dot{\\phi}_{1},\\dot{\\phi}_{2})=L(\\",
    "L_c": r"\frac{1}{2}a_{1}\dot{\phi}_{1}^{2}+\frac{1}{2}a_{1}\dot{\phi",
    "L_c.a1": r"a_{1}=\left(\frac{1}{4}(m_{b}+2m_{W})r^{2}+\frac{r^{2}}{4d^{",
    "L_c.a2": r"a_{2}=\left((m_{b}+2m_{W})r^{2}+m_{b}b\cos\alpha\right)",
    "L_c.a3": r"a_{3}=\left(\frac{1}{4}(m_{b}+2m_{W})r^{2}-\frac{r^{2}}{4d^{",
    "L_c.c": "c=(m_{b}b^{2}+I_{Byy})",
    "eq:2:1": r"\label{eq:2:1}",
    "eq:2:2": r"\label{eq:2:2}",
    "eq:2:3": r"\label{eq:2:3}",
    "curvature.formula": r"frac{\partialA_{\beta}^{b}}{\partialr^{\gamma}}-\frac{\parti",
    "curvature.zero": r"B_{\alpha\alpha}^{b}=B_{\alpha\phi_{1}}^{b}=B_{\alpha\phi_{2",
    "curvature.phi1phi2": r"B_{\phi_{1}\phi_{2}}^{b}=A_{\phi_{1}}^{\theta}\frac{\partial",
    "curvature.phi2phi1": r"B_{\phi_{2}\phi_{1}}^{b}=A_{\phi_{2}}^{\theta}\frac{\partial",
    "euler_lagrange.alpha": r"\label{euler_lagrange}",
    "euler_lagrange.phi1": r"\label{euler_lagrange}",
    "euler_lagrange.phi2": r"\label{euler_lagrange}",
    "case1.invariance": "(x,y,\\theta,\\alpha,\\phi_{1},\\phi_{2})\\longmapsto(x\\cos\\bar{\\",
    "case2.invariance": r"\Phi:(x,y,\theta,\alpha,\phi)\longmapsto(x\cos\bar{\theta}-y",
    "case2.tangent_lift": r"ot{x}\cos\bar{\theta}-\dot{y}\sin\bar{\theta},\dot{x}\sin\ba",
    "X1.case1": r"partial}{\partialy}+\frac{1}{r}\frac{\partial}{\partial\phi_",
    "X2.case1": "& X_{2} = \\frac{\\partial}{\\partial \\alpha}, \\\\",
    "X3.case1": r"X_{3}=\frac{\partial}{\partial\theta}+\frac{d}{r}\frac{\part",
    "D_q.case1": r"\mathcal{D}_{q}=\mbox{span}\lbraceX_{1},X_{2},X_{3}\rbrace",
    "S_q.case1": "thcal{S}_{q}=\\mathcal{D}_{q}\\capT_{q}\\mbox{Orb}(q)=\\lbrace0\\",
    "reconstruction.case1": (r"\dot{s} = - A(s,r)\dot{r}", (1,)),
    "case2.phi_sum": r"q=(x,y,\theta,\alpha,\phi=\phi",
    "case2.phi_mean": r"\dot{\phi}=\left(\frac{\dot{\phi}_{1}+\dot{\phi}_{2}}{2}\rig",
    "case2.yaw_difference": r"\alpha=\phi_{1}-\phi",
    "new_constraint.x": r"\label{new_constraint}",
    "new_constraint.y": r"\label{new_constraint}",
    "X1.case2": r"+ \frac{1}{r} \frac{\partial}{\partial \phi};",
    "X2.case2": r"+ \frac{1}{r} \frac{\partial}{\partial \phi};",
    "X3.case2": r"+ \frac{1}{r} \frac{\partial}{\partial \phi};",
    "S_q.case2": r"thcal{S}_{q}=\mathcal{D}_{q}\capT_{q}\mbox{Orb}(q)=\lbrace\c",
    "generators.case2": r"(0,0,1,0)_{Q}=-y\frac{\partial}{\partialx}+x\frac{\partial}{",
    "xi_Q.case2": r"(\xi^{q}_{1})_{Q}=r\cos\theta\frac{\partial}{\partialx}+r\si",
    "xi.case2": r"\xi^{q}_{1}=\left(r\cos\theta,r\sin\theta,0,1\right)\mbox{an",
    "body_velocity": r"}\\\xi_{2}\\\xi_{3}\\\xi_{4}\end{bmatrix}=\begin{bmatrix}\co",
    "body_velocity.constraint": r"\xi_{1}=r\xi_{4};\quad\quad\quad\xi_{2}=0",
    "lagrangian2": r"\label{lagrangian2}",
    "L_c.case2": r"(m_{b}+2m_{W})r^{2}\dot{\phi}^{2}+rm_{b}b\cos\alpha\dot{\phi",
    "momentum_1.covector": r"\label{momentum_1}",
    "momentum_1": r"\label{momentum_1}",
    "momentum_2": r"\label{momentum_2}",
    "h": r"h=\left((m_{b}+2m_{w})r^{2}+2I_{W_{yy}}\right)",
    "f_alpha": r"f(\alpha)=\left(I_{\theta}(\alpha)+\frac{d^{2}}{2r^{2}}I_{W_",
    "p1_rate.expression": r"-\left((m_{b}+2m_{W})\dot{x}-m_{b}b\sin\alpha\dot{\theta}\si",
    "p1_rate": r"\frac{d}{dt}p_{1}(\xi^{q}_{1})",
    "p2_rate.expression": r"+m_{b}b\cos\alpha\dot{\alpha}\cos\theta\right)\dot{y}-\left(",
    "p2_rate": r"\frac{d}{dt}p_{2}(\xi^{q}_{2})",
    "momentum_dyn1": r"\label{momentum_dyn1}",
    "momentum_dyn2": r"\label{momentum_dyn2}",
    "theorem2.l_c": r"ot{\alpha},\xi)=\frac{1}{2}\left((m_{b}+2m_{w})r^{2}+2I_{Wyy",
    "theorem2.l": r"\frac{1}{2}(m_{b}+2m_{w})\xi^{2}_{1}-m_{b}b\sin\alpha\dot{\t",
    "theorem2.momenta": r"p_{1}=\frac{\partiall_{c}}{\partial\dot{\phi}}\quad\quad\mbo",
    "claim1.momentum": "& p_{1} = h \\dot{\\phi} + m_{b}b r \\cos \\alpha \\dot{\\alpha}, \\\\",
    "claim1.A": r"\mathcal{A}(\alpha)=r\left(\frac{m_{b}b}{h}\cos\alpha\right)",
    "claim1.Gamma": (r"\Gamma(\alpha) =  \frac{r}{h} e_{1}", (0,)),
    "nonholo_connection": r"\label{nonholo_connection}",
    "eqn:5": r"\label{eqn:5}",
    "theorem1.p1": r"\dot{p}_{1}=p_{2}\rho_{pp}(\al",
    "theorem1.sigma": r"\dot{p}_{1}=\sigma_{\dot{\alpha}p}(\alpha)\dot{\alpha}p_{2}+",
    "shape_dynamics_eqn": r"\label{shape_dynamics_eqn}",
    "eqn:8": r"\label{eqn:8}",
    "theorem1.l_Omega": r"alpha,\dot{\alpha},\Omega)=\frac{1}{2}(m_{b}+2m_{W})[\Omega_",
    "theorem1.constraint_space": r"\mathfrak{b}^{\mathfrak{S}}=\{\Omega_{1}=r\Omega_{4}\quad\mb",
    "theorem1.l_c_Omega": r"=\frac{1}{2}h\Omega_{4}^{2}+\frac{1}{2}f(\alpha)\Omega^{2}_{",
    "theorem1.l_c_p": r"\frac{1}{2}\left(\frac{p_{1}^{2}}{h}+\frac{p_{2}^{2}}{f(\alp",
    "eqn:3.ad_star": r"\mbox{ad}^{\ast}_{\xi}\frac{\partial l}{\partial \xi} = \begin{bmatrix}",
    "eqn:3.dl_dxi": (r"\frac{\partial l}{\partial \xi} = \begin{bmatrix}", (1,)),
    "eqn:3.dA": r"\mbox{d}A(\dot{\alpha}, \cdot) = \frac{\partial A}{\partial \alpha}\dot{\alpha}",
    "eqn:3": r"\label{eqn:3}",
    "eqn:6": r"\label{eqn:6}",
    "eqn:7": r"\label{eqn:7}",
    "u1": r"u_{1}=\frac{r(\tau_{1}+\tau_{2})}{2}",
    "u2": r"u_{2}=\frac{r(\tau_{2}-\tau_{1})}{d}",
    "momentum_formula1": r"\label{momentum_formula1}",
    "general_moment": r"\label{general_moment}",
    "shape_dynamics": r"\label{shape_dynamics}",
    "appendix.action": r"hi(g,\Phi(h,q))=(gh,",
}


def _paper_source() -> str:
    sources = sorted(PAPER_DIR.glob("*.txt")) + sorted(PAPER_DIR.glob("*.tex"))
    if not sources:
        pytest.skip(f"the paper's LaTeX is not in {PAPER_DIR} (set WIP_PIN_PAPER_LATEX)")
    return sources[0].read_text()


def _positions(text: str, snippet: str) -> list[int]:
    """Positions in ``text`` where ``snippet`` starts, whitespace ignored."""
    kept = [i for i, ch in enumerate(text) if not ch.isspace()]
    squeezed = "".join(text[i] for i in kept)
    target = re.sub(r"\s+", "", snippet)
    out, k = [], squeezed.find(target)
    while k >= 0:
        out.append(kept[k])
        k = squeezed.find(target, k + 1)
    return out


def test_the_counter_agrees_with_pdflatex():
    text = _paper_source()
    pdflatex = dict(line.split() for line in (DATA / "paper_labels_pdflatex.txt").read_text().splitlines())
    counted = latex_numbering.label_numbers(text)
    assert len(pdflatex) > 25
    assert {name: str(number) for name, number in counted.items()} == pdflatex


def test_every_entry_has_a_locator_and_a_number():
    ids = [e.id for e in REGISTRY.entries]
    assert sorted(LOCATORS) == sorted(ids) == sorted(EQUATION_NUMBERS)


@pytest.mark.parametrize("entry_id", sorted(LOCATORS))
def test_equation_number_as_typeset(entry_id):
    text = _paper_source()
    locator = LOCATORS[entry_id]
    snippet, occurrences = locator if isinstance(locator, tuple) else (locator, (0,))
    positions = _positions(text, snippet)
    if not isinstance(locator, tuple):
        assert len(positions) == 1, f"{entry_id}: the locator occurs {len(positions)} times"
    places = [latex_numbering.location(text, positions[k]) for k in occurrences]
    expected = ("; again as ".join(number for number, _ in places), places[0][1])
    assert EQUATION_NUMBERS[entry_id] == expected


def test_labelled_entries_carry_their_labels_number():
    """An entry with an equation label is in that equation (its label is a secondary key)."""
    pdflatex = dict(line.split() for line in (DATA / "paper_labels_pdflatex.txt").read_text().splitlines())
    checked = 0
    for e in REGISTRY.entries:
        if e.label in pdflatex and e.id not in ("eqn:3.ad_star", "eqn:3.dl_dxi", "eqn:3.dA"):
            assert EQUATION_NUMBERS[e.id][0] == f"({pdflatex[e.label]})", e.id
            checked += 1
    assert checked > 30
