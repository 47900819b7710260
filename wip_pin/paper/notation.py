r"""The diagnoses in the paper's notation: α̇ for ``alpha_dot``, r² for ``r^2``, (2) for ``constraint_eqn1``.

The entries write their diagnoses and notes in ASCII (they live in Python
source, next to the code they describe); every report shows them through
:func:`to_math`, which rewrites the ASCII spelling of the symbols in the
notation of the typeset equations and each reference to another entry as its
typeset equation number.
"""

from __future__ import annotations

import re
from collections.abc import Callable

_SUBSCRIPTS = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")
_SUPERSCRIPTS = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")

_GREEK = {
    "alpha": "α",
    "theta": "θ",
    "phi": "φ",
    "xi": "ξ",
    "tau": "τ",
    "nu": "ν",
    "sigma": "σ",
    "rho": "ρ",
    "lambda": "λ",
    "Gamma": "Γ",
    "Omega": "Ω",
    "Phi": "Φ",
    "Acal": "𝒜",
}
_DOT, _DDOT, _BAR = "\u0307", "\u0308", "\u0304"

#: (pattern, replacement) in order; each pattern matches whole words only.
_RULES: list[tuple[re.Pattern[str], Callable[[re.Match[str]], str] | str]] = []


def _rule(pattern: str, replacement: Callable[[re.Match[str]], str] | str) -> None:
    _RULES.append((re.compile(pattern), replacement))


def _symbol(name: str, index: str | None) -> str:
    base = _GREEK.get(name, name)
    return base + (index.translate(_SUBSCRIPTS) if index else "")


def _rate(match: re.Match[str]) -> str:
    name, index, dots = match["name"], match["index"], match["dots"]
    base = _GREEK.get(name, name)
    mark = _DDOT if dots == "ddot" else _DOT
    return base + mark + (index.translate(_SUBSCRIPTS) if index else "") + (",rel" if match["rel"] else "")


_NAMES = r"alpha|theta|phi|xi|tau|nu|sigma|rho|lambda|Gamma|Omega|Phi|Acal|[a-zA-Z]"
# rates: alpha_dot, phi1_dot, phi1_dot_rel, p2_dot, x_L_dot, s_dot, alpha_ddot
_rule(
    rf"\b(?P<name>{_NAMES})_?(?P<index>[0-9]|_[LRik])?_(?P<dots>d?dot)(?P<rel>_rel)?\b",
    lambda m: _rate(m) if not (m["index"] or "").startswith("_") else _rate_side(m),
)


def _rate_side(match: re.Match[str]) -> str:
    side = (match["index"] or "")[1:]
    return _GREEK.get(match["name"], match["name"]) + _DOT + "_" + side


_rule(r"\btheta_bar\b", "θ" + _BAR)
_rule(r"\bphi_bar\b", "φ" + _BAR)
_rule(r"\bI_theta\b", "I_θ")
_rule(r"\bsigma_alphadot_p\b", "σ_α̇p")
_rule(r"\bf\(alpha\)", "f(α)")
_rule(r"\bf_alpha\b", "f(α)")
# greek letters with an index: phi1, tau2, Omega4, xi_1, xi3
_rule(
    rf"\b(?P<name>{'|'.join(k for k in _GREEK)})_?(?P<index>[0-9])\b",
    lambda m: _symbol(m["name"], m["index"]),
)
_rule(rf"\b(?P<name>{'|'.join(k for k in _GREEK)})_(?P<index>[a-z])\b", lambda m: _GREEK[m["name"]] + "_" + m["index"])
_rule(rf"\b(?P<name>{'|'.join(k for k in _GREEK)})\b", lambda m: _GREEK[m["name"]])
_rule(r"\bsum_k\b", "Σ_k")
_rule(r"\^T\b", "ᵀ")
# p1, p2, e1, e4, u_1, a_2, A1, X3: an index on a latin letter
_rule(r"\b(?P<name>[peuaAX])_?(?P<index>[1-4])\b", lambda m: m["name"] + m["index"].translate(_SUBSCRIPTS))
# powers: r^2, d^2, alpha_dot^2 (after the rates), K_gg^-1
_rule(r"\^(?P<power>-?[0-9]+)", lambda m: m["power"].translate(_SUPERSCRIPTS))
_rule(r"\bd(?P<top>l_c|[lLMT]?)/d(?P<of>[A-Za-z][\w^]*)", lambda m: f"∂{m['top']}/∂" + _symbols(m["of"]))
_rule(r"\bd\((?P<inner>[^()]*)\)/d(?P<of>[A-Za-z]\w*)", lambda m: f"∂({m['inner']})/∂" + _symbols(m["of"]))
_rule(r"<(?P<inner>[^<>]*)>", lambda m: f"⟨{m['inner']}⟩")
_rule(r"\bP\^-T\b", "P⁻ᵀ")
_rule(r"\bsigma_pp\b", "σ_pp")
_rule(r"\bomega\(", "ω(")
_rule(r"(?<![\w])1/2(?![\w/])", "½")
_rule(r"\+-", "±")
_rule(r"-\+", "∓")
_rule(r"\bsqrt\(", "√(")


#: Entry ids that are also the names of symbols (I_theta, L_c, h, f_alpha, u1, u2): never read as references.
SYMBOL_IDS = frozenset({"I_theta", "L_c", "h", "f_alpha", "u1", "u2"})

#: How the report names an unnumbered equation it refers to.
UNNUMBERED_NAMES = {
    "L_c.a1": "a₁",
    "L_c.a2": "a₂",
    "L_c.a3": "a₃",
    "X1.case1": "X₁ of Case I",
    "X3.case1": "X₃ of Case I",
    "theorem2.l": "l in the proof of Theorem 2",
    "eqn:3.ad_star": "ad*",
}


def _reference_pattern(ids: list[str]) -> re.Pattern[str]:
    alternatives = "|".join(re.escape(i) for i in sorted(ids, key=len, reverse=True))
    return re.compile(rf"(?<![\w.:])(?P<id>{alternatives})(?P<range>-(?P<last>[0-9]+))?(?![\w:])")


def _number_of(entry_id: str, numbers: dict[str, str]) -> str:
    number = numbers[entry_id].split(";")[0]
    if number.startswith("("):
        return number
    where = number.replace("unnumbered, ", "")
    return f"{UNNUMBERED_NAMES.get(entry_id, 'the equation')} ({where})"


def to_math(text: str, numbers: dict[str, str] | None = None) -> str:
    """``text`` in the paper's notation, references to entries (and labels) as typeset equation numbers.

    Args:
        text: A diagnosis or a note, in ASCII.
        numbers: Entry id or LaTeX label -> typeset number ("(2)", "unnumbered, after (7)"); None: the
            paper's (:mod:`wip_pin.paper.numbering`).

    Returns:
        The text with ``alpha_dot`` as α̇, ``r^2`` as r², ``constraint_eqn1`` as (2), ``eq:2:1-3`` as (8)–(10).
    """
    if numbers is None:
        numbers = reference_numbers()
    # "as in f_alpha": a reference to the entry that defines a symbol, not the symbol itself
    text = re.sub(
        r"\bas in (?P<id>f_alpha|I_theta)\b",
        lambda m: (
            f"as in the definition of {_symbols(m['id'])} ({_number_of(m['id'], numbers).split('(', 1)[-1]}"
            if m["id"] in numbers
            else m.group()
        ),
        text,
    )
    pattern = _reference_pattern([name for name in numbers if name not in SYMBOL_IDS])
    pieces: list[str] = []
    position = 0
    for match in pattern.finditer(text):
        pieces.append(_symbols(text[position : match.start()]))
        entry_id = match["id"]
        if match["range"]:
            last = re.sub(r"[0-9]+$", match["last"], entry_id)
            if last in numbers and numbers[last].startswith("(") and numbers[entry_id].startswith("("):
                pieces.append(f"{numbers[entry_id]}–{numbers[last]}")
            else:
                pieces.append(_number_of(entry_id, numbers) + match["range"])
        else:
            pieces.append(_number_of(entry_id, numbers))
        position = match.end()
    pieces.append(_symbols(text[position:]))
    return "".join(pieces)


def _symbols(text: str) -> str:
    for pattern, replacement in _RULES:
        text = pattern.sub(replacement, text)
    return text


def reference_numbers() -> dict[str, str]:
    """Entry ids and equation labels of the paper -> typeset equation numbers."""
    from wip_pin.paper.numbering import EQUATION_NUMBERS
    from wip_pin.paper.printed.entry import REGISTRY

    numbers = {entry_id: number for entry_id, (number, _) in EQUATION_NUMBERS.items()}
    for e in REGISTRY.entries:
        if e.label and e.label not in numbers and EQUATION_NUMBERS[e.id][0].startswith("("):
            numbers.setdefault(e.label, EQUATION_NUMBERS[e.id][0])
    return numbers
