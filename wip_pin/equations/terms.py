"""The additive terms of an expression: what the residual, the units and the diagnosis are made of."""

from __future__ import annotations

from wip_pin.equations.expr import Add, Const, Expr, Mul, Pow, is_constant, mul

#: Largest number of monomials one product is expanded into (beyond it the product stays one term).
MAX_EXPANDED_TERMS = 64


def additive_terms(expr: Expr) -> list[Expr]:
    """The additive terms of ``expr``: its sums expanded through products and small integer powers.

    ``((2 m + M) R^2 + 2 J) theta_ddot`` gives ``2 m R^2 theta_ddot``,
    ``M R^2 theta_ddot``, ``2 J theta_ddot``. Arguments of functions, named
    combinations and denominators stay whole; a product that would expand
    into more than :data:`MAX_EXPANDED_TERMS` terms stays one term.
    """
    if isinstance(expr, Add):
        return [t for a in expr.args for t in additive_terms(a)]
    if isinstance(expr, Mul):
        products: list[Expr] = [Const(1.0)]
        for factor in expr.args:
            parts = additive_terms(factor)
            if len(products) * len(parts) > MAX_EXPANDED_TERMS:
                return [expr]
            products = [mul(p, q) for p in products for q in parts]
        return [p for p in products if not is_constant(p, 0.0)]
    if (
        isinstance(expr, Pow)
        and isinstance(expr.exponent, Const)
        and expr.exponent.value in (2.0, 3.0)
        and isinstance(expr.base, Add)
    ):
        return additive_terms(Mul((expr.base,) * int(expr.exponent.value)))
    return [expr]
