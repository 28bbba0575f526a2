"""A small safe arithmetic language for derived design quantities.

``"gap_area / pole_length"`` or ``"0.4 * air_gap"``: numbers, names (the design
variables), ``+ - * / **``, parentheses, unary minus and the functions ``sqrt``,
``sin``, ``cos``, ``tan``, ``min``, ``max``, ``abs`` and the constant ``pi``.  Parsed with
Python's ``ast`` and evaluated by walking the tree: nothing else can run.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Mapping

__all__ = ["MAX_LENGTH", "ExpressionError", "check", "evaluate", "names_in"]

#: the longest expression, characters (a 100 000-term one ended in a RecursionError)
MAX_LENGTH = 2000

_BIN = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_FUN = {
    "sqrt": math.sqrt,
    "sin": math.sin,
    "cos": math.cos,
    "tan": math.tan,
    "min": min,
    "max": max,
    "abs": abs,
}
_CONST = {"pi": math.pi}


class ExpressionError(ValueError):
    """An expression that is not valid in the derived-quantity language."""


def _parse(text: str) -> ast.Expression:
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"at most {MAX_LENGTH} characters (got {len(text)})")
    try:
        return ast.parse(text, mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"cannot parse {text!r}: {exc.msg}") from None
    except (RecursionError, MemoryError):
        raise ExpressionError(f"too deeply nested to parse ({len(text)} characters)") from None


def check(text: str) -> None:
    """Refuse, without values, any construct the language does not have: attributes
    (``x.real``), subscripts, lists, lambdas, comparisons, keyword arguments, calls of
    anything but the listed functions, non-numeric constants.

    Raises
    ------
    ExpressionError
        Naming the construct.
    """
    for node in ast.walk(_parse(text)):
        if isinstance(node, ast.Expression | ast.Load | ast.Name | ast.operator | ast.unaryop):
            if isinstance(node, ast.operator) and type(node) not in _BIN:
                raise ExpressionError(f"operator {type(node).__name__} not allowed in {text!r}")
            if isinstance(node, ast.unaryop) and not isinstance(node, ast.USub | ast.UAdd):
                raise ExpressionError(f"operator {type(node).__name__} not allowed in {text!r}")
            continue
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, int | float):
                raise ExpressionError(f"only numbers, not {node.value!r}, in {text!r}")
            continue
        if isinstance(node, ast.BinOp | ast.UnaryOp):
            continue
        if isinstance(node, ast.Call):
            if not (isinstance(node.func, ast.Name) and node.func.id in _FUN) or node.keywords:
                raise ExpressionError(f"only calls of {', '.join(sorted(_FUN))} are allowed "
                                      f"in {text!r}")  # fmt: skip
            continue
        raise ExpressionError(f"{type(node).__name__} is not part of the language, in {text!r}")


def names_in(text: str) -> set[str]:
    """The variable names an expression uses."""
    return {
        n.id
        for n in ast.walk(_parse(text))
        if isinstance(n, ast.Name) and n.id not in _FUN and n.id not in _CONST
    }


def evaluate(text: str, values: Mapping[str, float]) -> float:
    """Value of an expression with the given variable values."""

    def ev(node: ast.AST) -> float:
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
            return float(node.value)
        if isinstance(node, ast.Name):
            if node.id in _CONST:
                return _CONST[node.id]
            if node.id in values:
                return float(values[node.id])
            raise ExpressionError(f"unknown name {node.id!r} in {text!r}")
        if isinstance(node, ast.BinOp) and type(node.op) in _BIN:
            return _BIN[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            v = ev(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in _FUN
            and not node.keywords
        ):
            return float(_FUN[node.func.id](*(ev(a) for a in node.args)))
        raise ExpressionError(f"not allowed in {text!r}: {ast.dump(node)[:60]}")

    return ev(_parse(text))
