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
from typing import Any, Callable, Iterator, Mapping, Sequence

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
        **_smooth_operations(codac),
        ca.OP_ACOS: acos,
        ca.OP_ATAN2: atan2,
        ca.OP_SIGN: sign,
        ca.OP_FMAX: fmax,
        ca.OP_FMIN: fmin,
        ca.OP_CONSTPOW: constpow,
        ca.OP_INV: lambda a: I(1.0) / a,
        ca.OP_LT: lambda a, b: _tri(a.ub() < b.lb(), a.lb() < b.ub(), I),
        ca.OP_LE: lambda a, b: _tri(a.ub() <= b.lb(), a.lb() <= b.ub(), I),
        ca.OP_IF_ELSE_ZERO: lambda c, x: (x if c.lb() > 0 else (I(0.0) if c.ub() <= 0 and c.lb() >= 0 else x | I(0.0))),
    }


def _smooth_operations(codac: Any) -> dict[int, Callable[..., Any]]:
    """The operations written alike on codac intervals and on codac expressions."""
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
        ca.OP_ATAN: codac.atan,
        ca.OP_EXP: codac.exp,
        ca.OP_LOG: codac.log,
        ca.OP_FABS: codac.abs,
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


VEC_LIMIT = 10
"""Entries of codac's ``vec`` (and columns of its ``mat``) at most."""


def _expression_operations(codac: Any) -> dict[int, Callable[..., Any]]:
    return {
        **_smooth_operations(codac),
        ca.OP_ACOS: codac.acos,
        ca.OP_ATAN2: codac.atan2,
        ca.OP_INV: lambda a: 1.0 / a,
    }


class CodacFunction:
    """An SX ``casadi.Function`` translated into one codac ``AnalyticFunction`` of a
    single vector variable (the inputs not held fixed, concatenated in order), its
    outputs concatenated into one vector: evaluated and differentiated in codac's own
    code, where an evaluation is the intersection of the natural extension and the
    centred (mean-value) form, sharper than ``IntervalFunction`` on wide boxes. Smooth
    operations only (no comparison or branch: the closure equations have none)."""

    def __init__(self, f: ca.Function, fixed: Mapping[int, Sequence[float]]):
        self.codac = codac = require_codac()
        if not f.is_a("SXFunction"):
            raise IndexSetupError(f"interval evaluation reads SX functions; {f.name()} is a {f.class_name()}")
        ops = _expression_operations(codac)
        free = [k for k in range(f.n_in()) if k not in fixed]
        offsets, size = {}, 0
        for k in free:
            offsets[k] = size
            size += f.nnz_in(k)
        self.size = size
        self.sizes_out = [f.nnz_out(k) for k in range(f.n_out())]
        with rounding_for_codac():
            v = codac.VectorVar(size)
            w: list[Any] = [None] * f.sz_w()
            outs: list[list[Any]] = [[0.0] * n for n in self.sizes_out]
            for k in range(f.n_instructions()):
                op = f.instruction_id(k)
                o = f.instruction_output(k)
                args = f.instruction_input(k)
                if op == ca.OP_INPUT:
                    w[o[0]] = float(fixed[args[0]][args[1]]) if args[0] in fixed else v[offsets[args[0]] + args[1]]
                elif op == ca.OP_OUTPUT:
                    outs[o[0]][o[1]] = w[args[0]]
                elif op == ca.OP_CONST:
                    w[o[0]] = float(f.instruction_constant(k))
                elif op == ca.OP_CONSTPOW and isinstance(w[args[1]], float) and float(w[args[1]]).is_integer():
                    w[o[0]] = codac.pow(w[args[0]], int(w[args[1]])) if not isinstance(w[args[0]], float) else w[args[0]] ** w[args[1]]
                elif op in ops:
                    ins = [w[a] for a in args if a >= 0]
                    if all(isinstance(a, float) for a in ins):  # a constant of the fixed inputs: kept as an interval
                        ins[0] = codac.ScalarExpr(codac.Interval(ins[0]))
                    w[o[0]] = ops[op](*ins)
                else:
                    raise IndexSetupError(f"interval expressions: operation {_NAMES.get(op, op)!r} of {f.name()} is not supported")
            flat = [e if not isinstance(e, float) else codac.ScalarExpr(codac.Interval(e)) for out in outs for e in out]
            self.total = len(flat)
            self.shape = (f.size1_out(0), f.size2_out(0)) if f.n_out() == 1 else None
            self.as_matrix = None  # one output of at most 10 x 10 entries, dense: read as a matrix
            if (self.shape is not None and self.total == self.shape[0] * self.shape[1]
                    and max(self.shape) <= VEC_LIMIT):
                r, cols = self.shape
                self.as_matrix = codac.AnalyticFunction([v], codac.mat(*[codac.vec(*flat[j * r:(j + 1) * r]) for j in range(cols)]))
            # codac's vec takes at most 10 entries and mat at most 10 such columns: a
            # vector function where it fits (it can be differentiated), else matrices of
            # up to 100 entries, read column by column
            if len(flat) <= VEC_LIMIT:
                self.vector = codac.AnalyticFunction([v], codac.vec(*flat))
                self.chunks: list[Any] = []
            else:
                self.vector = None
                zero = codac.ScalarExpr(codac.Interval(0.0))
                self.chunks = []
                for start in range(0, len(flat), VEC_LIMIT * VEC_LIMIT):
                    part = flat[start:start + VEC_LIMIT * VEC_LIMIT]
                    part = part + [zero] * (-len(part) % VEC_LIMIT)
                    columns = [codac.vec(*part[c:c + VEC_LIMIT]) for c in range(0, len(part), VEC_LIMIT)]
                    self.chunks.append(codac.AnalyticFunction([v], codac.mat(*columns)))

    def _values(self, box: Any, mode: Any) -> list[Any]:
        if self.vector is not None:
            r = self.vector.eval(mode, box)
            return [r[i] for i in range(self.total)]
        values: list[Any] = []
        for f in self.chunks:
            M = f.eval(mode, box)
            values += [M(i, j) for j in range(M.cols()) for i in range(M.rows())]
        return values[:self.total]

    def _mode(self, centred: bool) -> Any:
        return self.codac.EvalMode.DEFAULT if centred else self.codac.EvalMode.NATURAL

    def matrix(self, box: Any, centred: bool = False) -> Any:
        """The one output over ``box`` as a codac IntervalMatrix (a dense output of at most
        10 x 10 entries); ``centred``: intersected with the mean-value form (sharper on
        wide boxes, about three times the cost)."""
        if self.as_matrix is None:
            raise IndexSetupError(f"a matrix output needs one dense output of at most {VEC_LIMIT} x {VEC_LIMIT} entries")
        with rounding_for_codac():
            return self.as_matrix.eval(self._mode(centred), box)

    def __call__(self, box: Any, centred: bool = False) -> list[list[Any]]:
        """The outputs over ``box`` (a codac IntervalVector of the free inputs); ``centred``
        as in ``matrix``."""
        with rounding_for_codac():
            values = self._values(box, self._mode(centred))
        out, start = [], 0
        for n in self.sizes_out:
            out.append(values[start:start + n])
            start += n
        return out

    def jacobian(self, box: Any) -> Any:
        """An enclosure of the Jacobian of all outputs (concatenated; at most ``VEC_LIMIT``)
        over ``box`` (a codac IntervalMatrix: outputs x free inputs)."""
        if self.vector is None:
            raise IndexSetupError(f"an interval Jacobian needs at most {VEC_LIMIT} outputs; this function has {self.total}")
        with rounding_for_codac():
            return self.vector.diff(box)


class TapeBoxFunction:
    """``CodacFunction``'s interface over ``IntervalFunction`` (the natural extension,
    evaluated instruction by instruction in Python): for tapes too large for codac's
    expressions, which copy shared subexpressions (a tape of 1,400 instructions exhausts
    24 GB there)."""

    def __init__(self, f: ca.Function, fixed: Mapping[int, Sequence[float]]):
        self.tape = IntervalFunction(f)
        self.codac = self.tape.codac
        self.fixed = fixed
        self.free = [(k, f.nnz_in(k)) for k in range(f.n_in()) if k not in fixed]
        self.shape = (f.size1_out(0), f.size2_out(0)) if f.n_out() == 1 else None
        self.total = sum(f.nnz_out(k) for k in range(f.n_out()))
        dense = self.shape is not None and self.total == self.shape[0] * self.shape[1]
        self.as_matrix = True if dense else None

    def __call__(self, box: Any, centred: bool = False) -> list[list[Any]]:
        values, start, args = list(box), 0, []
        for k in range(len(self.free) + len(self.fixed)):
            if k in self.fixed:
                args.append(list(self.fixed[k]))
            else:
                n = dict(self.free)[k]
                args.append(values[start:start + n])
                start += n
        return self.tape(*args)

    def matrix(self, box: Any, centred: bool = False) -> Any:
        assert self.shape is not None
        r, c = self.shape
        values = self(box)[0]
        with rounding_for_codac():
            return self.codac.IntervalMatrix([[values[i + r * j] for j in range(c)] for i in range(r)])


CODAC_EXPRESSION_LIMIT = 600
"""Largest tape [instructions] translated into codac expressions; larger ones are evaluated
by ``TapeBoxFunction``."""


def box_function(f: ca.Function, fixed: Mapping[int, Sequence[float]]) -> CodacFunction | TapeBoxFunction:
    """An interval function of the inputs not in ``fixed`` (one box), in codac's
    expressions where the tape is small enough, else instruction by instruction."""
    if f.n_instructions() <= CODAC_EXPRESSION_LIMIT:
        return CodacFunction(f, fixed)
    return TapeBoxFunction(f, fixed)
