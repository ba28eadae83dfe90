"""Interval evaluation of CasADi SX functions with codac: the natural interval extension of
the very expressions the index path compiles (no second model).

``IntervalFunction(f)`` reads the instruction tape of an SX ``casadi.Function`` once and
evaluates it over ``codac.Interval`` values (outward-rounded arithmetic): every output is
an interval that contains the function's value at every point of the input boxes. The
pessimism of the natural extension (each occurrence of a variable widens independently)
shrinks with the boxes, which the paving of ``pardesign.analysis.certify`` bisects.

Comparisons give tri-state intervals (``[0, 0]`` false, ``[1, 1]`` true, ``[0, 1]``
either); ``fmax``/``fmin``, ``sign`` and ``atan2`` are the interval hulls of their ranges.
An operation outside the supported set is refused when the tape is read, naming it.

``codac`` is the optional extra ``[certify]``; ``require_codac`` says how to install it.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import math
from contextlib import contextmanager
from typing import Any, Callable, Iterator, Sequence

import casadi as ca

from pardesign.errors import IndexSetupError

INSTALL_HINT = "certification needs codac, the optional extra: pip install 'pardesign[certify]' (or pip install codac)"


def _libm() -> Any:
    name = ctypes.util.find_library("m") or "libm.so.6"
    try:
        lib = ctypes.CDLL(name)
        lib.fegetround, lib.fesetround  # noqa: B018 - both must exist
    except (OSError, AttributeError):
        return None
    return lib


_LIBM = _libm()


def _upward_mode() -> int | None:
    """The C library's ``FE_UPWARD`` (0x800 on x86-64, 0x400000 on AArch64), found by
    trying: the mode in which 1/3 rounds above its nearest double."""
    import numpy as np

    if _LIBM is None:
        return None
    saved = _LIBM.fegetround()
    try:
        for mode in (0x800, 0x400000, 0x2, 0x1):
            if _LIBM.fesetround(mode) == 0 and np.float64(1.0) / np.float64(3.0) > 0.3333333333333333:
                return mode
    finally:
        _LIBM.fesetround(saved)
    return None


_UPWARD = _upward_mode()


@contextmanager
def rounding_for_codac() -> Iterator[None]:
    """Run codac's interval arithmetic in the rounding mode it needs and put the caller's
    back after it. codac (2.1) sets upward rounding once, when it is imported, and its
    bounds are outward only in that mode (in round-to-nearest, ``[1, 1] / [3, 3]`` comes
    out as the single double nearest 1/3, which does not contain 1/3); left there, the
    mode would silently change every floating-point result computed after it in this
    process (1/3 rounds up). Without a C library to set it, interval evaluation is
    refused."""
    if _LIBM is None or _UPWARD is None:
        raise IndexSetupError("interval evaluation needs fegetround/fesetround of the C maths library (to run codac in "
                              "upward rounding and restore the mode after it); none was found")
    mode = _LIBM.fegetround()
    _LIBM.fesetround(_UPWARD)
    try:
        yield
    finally:
        _LIBM.fesetround(mode)


def require_codac() -> Any:
    """The ``codac`` module, or ``IndexSetupError`` saying how to install it."""
    try:
        with rounding_for_codac():
            import codac
    except ImportError:
        raise IndexSetupError(INSTALL_HINT) from None
    return codac


def _tri(lower_true: bool, upper_true: bool, I: Any) -> Any:
    """The interval of a comparison that holds at every point (``lower_true``), at none
    (not ``upper_true``), or at some."""
    return I(1.0) if lower_true else (I(0.0) if not upper_true else I(0.0, 1.0))


def _operations(codac: Any) -> dict[int, Callable[..., Any]]:
    I = codac.Interval

    def sign(a: Any) -> Any:
        return I(1.0) if a.lb() > 0 else (I(-1.0) if a.ub() < 0 else I(-1.0, 1.0) if a.lb() < 0 < a.ub() else
                                         (I(0.0, 1.0) if a.lb() == 0 else I(-1.0, 0.0)))

    def fmax(a: Any, b: Any) -> Any:
        return I(max(a.lb(), b.lb()), max(a.ub(), b.ub()))

    def fmin(a: Any, b: Any) -> Any:
        return I(min(a.lb(), b.lb()), min(a.ub(), b.ub()))

    def acos(a: Any) -> Any:  # acos = pi/2 - asin, on [-1, 1] (a domain the reach conditions check)
        return I.half_pi() - codac.asin(a)

    def atan2(y: Any, x: Any) -> Any:
        # codac 2.1 gives an empty interval for atan2([0, inf], [-inf, inf]): unbounded
        # arguments get the hull of the angle's range from the sign of y instead
        if y.is_unbounded() or x.is_unbounded():
            return I(0.0, math.pi) if y.lb() >= 0 else (I(-math.pi, 0.0) if y.ub() <= 0 else I(-math.pi, math.pi)) + I(-1e-15, 1e-15)
        return codac.atan2(y, x)

    def constpow(a: Any, b: Any) -> Any:
        if not b.is_degenerated():
            raise IndexSetupError("an interval power with a varying exponent is not supported")
        e = b.lb()
        return codac.sqr(a) if e == 2 else (codac.pow(a, int(e)) if float(e).is_integer() else codac.pow(a, e))

    return {
        ca.OP_ADD: lambda a, b: a + b,
        ca.OP_SUB: lambda a, b: a - b,
        ca.OP_MUL: lambda a, b: a * b,
        ca.OP_DIV: lambda a, b: a / b,
        ca.OP_NEG: lambda a: -a,
        ca.OP_TWICE: lambda a: a + a,
        ca.OP_SQ: codac.sqr,
        ca.OP_SQRT: codac.sqrt,
        ca.OP_SIN: codac.sin,
        ca.OP_COS: codac.cos,
        ca.OP_TAN: codac.tan,
        ca.OP_ASIN: codac.asin,
        ca.OP_ACOS: acos,
        ca.OP_ATAN: codac.atan,
        ca.OP_ATAN2: atan2,
        ca.OP_EXP: codac.exp,
        ca.OP_LOG: codac.log,
        ca.OP_FABS: codac.abs,
        ca.OP_SIGN: sign,
        ca.OP_FMAX: fmax,
        ca.OP_FMIN: fmin,
        ca.OP_CONSTPOW: constpow,
        ca.OP_INV: lambda a: I(1.0) / a,
        ca.OP_LT: lambda a, b: _tri(a.ub() < b.lb(), a.lb() < b.ub(), I),
        ca.OP_LE: lambda a, b: _tri(a.ub() <= b.lb(), a.lb() <= b.ub(), I),
        ca.OP_IF_ELSE_ZERO: lambda c, x: (x if c.lb() > 0 else (I(0.0) if c.ub() <= 0 and c.lb() >= 0 else x | I(0.0))),
        ca.OP_ASSIGN: lambda a: a,
    }


_NAMES = {getattr(ca, n): n[3:].lower() for n in dir(ca) if n.startswith("OP_")}


class IntervalFunction:
    """An SX ``casadi.Function`` evaluated over intervals (the module docstring)."""

    def __init__(self, f: ca.Function):
        self.codac = require_codac()
        if not f.is_a("SXFunction"):
            raise IndexSetupError(f"interval evaluation reads SX functions; {f.name()} is a {f.class_name()}")
        ops = _operations(self.codac)
        self.f = f
        self.n_in, self.n_out = f.n_in(), f.n_out()
        self.sizes_in = [f.nnz_in(k) for k in range(self.n_in)]
        self.sizes_out = [f.nnz_out(k) for k in range(self.n_out)]
        self.work = f.sz_w()
        tape: list[tuple[Any, ...]] = []
        for k in range(f.n_instructions()):
            op = f.instruction_id(k)
            out = f.instruction_output(k)
            args = f.instruction_input(k)
            if op == ca.OP_INPUT:
                tape.append(("in", out[0], args[0], args[1]))
            elif op == ca.OP_OUTPUT:
                tape.append(("out", args[0], out[0], out[1]))
            elif op == ca.OP_CONST:
                tape.append(("const", out[0], float(f.instruction_constant(k))))
            elif op in ops:
                tape.append(("op", out[0], ops[op], tuple(a for a in args if a >= 0)))
            else:
                raise IndexSetupError(f"interval evaluation: operation {_NAMES.get(op, op)!r} of {f.name()} is not supported")
        self.tape = tape

    def __call__(self, *inputs: Sequence[Any]) -> list[list[Any]]:
        """Outputs (lists of intervals, one per nonzero) at inputs given as sequences of
        intervals or numbers, one per nonzero of each input."""
        if len(inputs) != self.n_in:
            raise IndexSetupError(f"{self.f.name()} takes {self.n_in} inputs, not {len(inputs)}")
        with rounding_for_codac():
            return self._evaluate(inputs)

    def _evaluate(self, inputs: Sequence[Sequence[Any]]) -> list[list[Any]]:
        I = self.codac.Interval
        values = [[v if isinstance(v, I) else I(float(v)) for v in arg] for arg in inputs]
        w: list[Any] = [None] * self.work
        outs = [[I(0.0)] * n for n in self.sizes_out]
        entire = I(-math.inf, math.inf)
        for item in self.tape:
            kind = item[0]
            if kind == "op":
                _, o, fn, args = item
                ins = [w[a] for a in args]
                w[o] = fn(*ins)
                if w[o].is_empty() and not any(i.is_empty() for i in ins):
                    w[o] = entire  # outside the operation's domain somewhere in the box: any value (sound)
            elif kind == "const":
                w[item[1]] = I(item[2]) if math.isfinite(item[2]) else I(-math.inf, math.inf)
            elif kind == "in":
                w[item[1]] = values[item[2]][item[3]]
            else:
                outs[item[2]][item[3]] = w[item[1]]
        return outs
