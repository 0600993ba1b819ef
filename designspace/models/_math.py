"""Elementary functions that work on floats, numpy arrays and CasADi symbols alike.

Model functions use only these (and + - * / **), so the evaluator (numpy), the optimiser
(CasADi SX/MX) and the identification share one implementation of each equation.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

_CA_TYPES = (ca.SX, ca.MX, ca.DM)


def is_symbolic(*xs) -> bool:
    return any(isinstance(x, _CA_TYPES) for x in xs)


def _unary(np_fn, ca_fn):
    def f(x):
        return ca_fn(x) if isinstance(x, _CA_TYPES) else np_fn(x)

    f.__name__ = np_fn.__name__
    return f


sqrt = _unary(np.sqrt, ca.sqrt)
sin = _unary(np.sin, ca.sin)
cos = _unary(np.cos, ca.cos)
tan = _unary(np.tan, ca.tan)
asin = _unary(np.arcsin, ca.asin)
acos = _unary(np.arccos, ca.acos)
atan = _unary(np.arctan, ca.atan)
exp = _unary(np.exp, ca.exp)
log = _unary(np.log, ca.log)
tanh = _unary(np.tanh, ca.tanh)
fabs = _unary(np.abs, ca.fabs)
sign = _unary(np.sign, ca.sign)


def fmax(a, b):
    return ca.fmax(a, b) if is_symbolic(a, b) else np.maximum(a, b)


def fmin(a, b):
    return ca.fmin(a, b) if is_symbolic(a, b) else np.minimum(a, b)


def if_else(cond, a, b):
    return ca.if_else(cond, a, b) if is_symbolic(cond, a, b) else np.where(cond, a, b)
