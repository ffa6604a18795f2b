"""Portable floating-point math: the same bits on every x86-64 CPU.

Why this module exists
----------------------
The simulator's logs must be bit-identical on every machine (docs/reproducibility.md).
Additions, multiplications, divisions and square roots are exactly rounded by IEEE 754
on every CPU, but the transcendental functions are not, and the libraries that provide
them choose their code by CPU at run time:

- numpy's ``arctan2``, ``arctan``, ``arcsin``, ``exp``, ``log``, ``power``, ``tanh``, ...
  use Intel's SVML (or numpy's own vector code) on AVX-512 machines and glibc's libm
  elsewhere; the two differ in the last bit on a few percent of inputs;
- glibc's libm itself (``sin``, ``cos``, ``atan2``, ``exp``, ``log``, ``pow``, ... --
  what numba's ``math.sin`` and numpy's ``sin`` call) selects an FMA, an AVX or an SSE2
  build of each function when the program starts, and these also differ in the last
  bit on some inputs (measured: ``benchmarks/portability.py``);
- numpy's ``Generator.standard_normal`` calls libm's ``log1p`` and ``exp`` in the
  tails of its ziggurat.

A one-bit difference in a heading grows, tick by tick, into a different trajectory. So
every transcendental function on the simulation's path goes through this module: each
is written here with ``+ - * /`` and ``sqrt`` only (in a fixed order, compiled without
``fastmath``, so no fused multiply-add and no reassociation), which gives the same bits
on any IEEE 754 machine, whatever numpy, numba, glibc or the CPU choose.

The algorithms are those of Sun's fdlibm (the freely distributable libm that Java's
``StrictMath`` specifies for exactly this purpose), written anew for numba: Cody--Waite
argument reduction and minimax polynomials for ``sin`` / ``cos``, the
table-and-polynomial ``atan``, the ``log`` of ``e_log.c``, the ``exp`` of ``e_exp.c``;
their polynomial coefficients are fdlibm's (``Copyright (C) 1993 by Sun Microsystems,
Inc. Permission to use, copy, modify, and distribute this software is freely granted,
provided that this notice is preserved.``). No library on PyPI offers such functions
callable from numba kernels: a correctly rounded libm (CRlibm's 2016 bindings) is
neither maintained nor callable from compiled code.

Accuracy (tests/test_fpmath.py, against mpmath at 200 bits): ``sin``, ``cos``, ``log``
and ``exp`` below 1 ulp, ``hypot`` and ``atan2`` below 2 ulp (measured: 0.70, 0.70,
0.69, 0.84, 1.06 and 1.18 ulp at most). ``sin`` and ``cos`` are defined for
``|x| <= 2**20 pi/2`` (about
1.6e6 rad) and return NaN beyond, where a Cody--Waite reduction runs out of exact bits
of pi (a Payne--Hanek reduction would be needed; the simulator never goes there:
headings are wrapped to [-pi, pi) and scenario angles are bounded).

Two forms of each function:

- scalar functions compiled with numba (``sin``, ``cos``, ``atan2``, ``hypot``, ``log``,
  ``exp``, ``asin``, ``acos``), to call from other numba kernels;
- numpy ufuncs built from the same code (``np_sin``, ``np_cos``, ``np_arctan2``,
  ``np_hypot``, ``np_log``, ``np_exp``, ``np_arcsin``, ``np_arccos``), which broadcast
  like numpy's, for the numpy reference implementations and the baselines. Both give the
  same bits.

:func:`standard_normal` draws Gaussian variates from a ``numpy.random.Generator``'s
uniform doubles (exact integer arithmetic) by the Box--Muller transform with these
functions, for sensor and encoder noise.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, vectorize
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "acos",
    "asin",
    "atan2",
    "box_muller",
    "cos",
    "exp",
    "hypot",
    "log",
    "np_arccos",
    "np_arcsin",
    "np_arctan2",
    "np_cos",
    "np_exp",
    "np_hypot",
    "np_log",
    "np_sin",
    "sin",
    "sincos",
    "standard_normal",
]

FloatArray = NDArray[np.float64]

#: Options of every function here: cached; IEEE division; no fastmath, so LLVM neither
#: fuses a*b+c into an FMA nor reorders operations.
_JIT: dict[str, Any] = {"cache": True, "error_model": "numpy", "fastmath": False}

_PI = 3.14159265358979311600e00  # float(pi)
_PI_LO = 1.22464679914735317720e-16  # pi - _PI
_PIO2 = 1.57079632679489655800e00
_PIO4 = 7.85398163397448278999e-01
_TWO_PI = 6.28318530717958623200e00
#: round-to-nearest of t by (t + _ROUND) - _ROUND, exact for |t| < 2**51
_ROUND = 6755399441055744.0  # 1.5 * 2**52

# -- argument reduction: x = n pi/2 + (y0 + y1) -------------------------------------------

_INVPIO2 = 6.36619772367581382433e-01  # 2/pi
_PIO2_1 = 1.57079632673412561417e00  # first 33 bits of pi/2
_PIO2_1T = 6.07710050650619224932e-11  # pi/2 - _PIO2_1
_PIO2_2 = 6.07710050630396597660e-11  # second 33 bits of pi/2
_PIO2_2T = 2.02226624879595063154e-21  # pi/2 - (_PIO2_1 + _PIO2_2)
_PIO2_3 = 2.02226624871116645580e-21  # third 33 bits of pi/2
_PIO2_3T = 8.47842766036889956997e-32  # pi/2 - (_PIO2_1 + _PIO2_2 + _PIO2_3)
#: The domain of sin and cos [rad]: 2**20 pi/2, where n pi/2 stops being exact in parts.
_REDUCE_MAX = 1647099.3291652855


@njit(**_JIT)
def _rem_pio2(x: float) -> tuple[int, float, float]:  # pragma: no cover - compiled
    """``x = n pi/2 + y0 + y1`` with ``|y0 + y1| <~ pi/4`` (fdlibm's medium case).

    Cody--Waite: ``n * _PIO2_k`` is exact while ``|n| < 2**20`` (33-bit parts of pi/2),
    and a second and a third part of pi/2 are brought in when the first subtraction
    cancels more than 16 (then 49) bits (``|y0| < 2**-16 |x|``), so ``y0 + y1`` is good to
    some 118 (151) bits.
    Valid for ``|x| <= _REDUCE_MAX``. Returns ``n mod 4`` as ``n``.
    """
    fn = (x * _INVPIO2 + _ROUND) - _ROUND  # nearest integer (exact for |x| < 2**51)
    r = x - fn * _PIO2_1  # exact
    w = fn * _PIO2_1T
    y0 = r - w
    ax = abs(x)
    if abs(y0) < ax * 1.52587890625e-05:  # 2**-16: more than 16 bits cancelled
        t = r
        w = fn * _PIO2_2
        r = t - w
        w = fn * _PIO2_2T - ((t - r) - w)
        y0 = r - w
        if abs(y0) < ax * 1.7763568394002505e-15:  # 2**-49: more than 49 bits
            t = r
            w = fn * _PIO2_3
            r = t - w
            w = fn * _PIO2_3T - ((t - r) - w)
            y0 = r - w
    y1 = (r - y0) - w
    return int(fn) & 3, y0, y1


# -- kernels on [-pi/4, pi/4] (fdlibm k_sin.c, k_cos.c) -------------------------------------

_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10

_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11


@njit(**_JIT)
def _k_sin(x: float, y: float) -> float:  # pragma: no cover - compiled
    """sin(x + y) for |x + y| <= ~pi/4, y the tail of x."""
    z = x * x
    w = z * z
    r = _S2 + z * (_S3 + z * _S4) + z * w * (_S5 + z * _S6)
    v = z * x
    return x - ((z * (0.5 * y - v * r) - y) - v * _S1)


@njit(**_JIT)
def _k_cos(x: float, y: float) -> float:  # pragma: no cover - compiled
    """cos(x + y) for |x + y| <= ~pi/4, y the tail of x."""
    z = x * x
    w = z * z
    r = z * (_C1 + z * (_C2 + z * _C3)) + w * w * (_C4 + z * (_C5 + z * _C6))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * r - x * y))


@njit(**_JIT)
def sin(x: float) -> float:  # pragma: no cover - compiled
    """Sine of ``x`` [rad], ``|x| <= 2**20 pi/2`` (NaN beyond); the same bits everywhere."""
    if not -_REDUCE_MAX <= x <= _REDUCE_MAX:  # also NaN and inf
        return math.nan
    if -_PIO4 <= x <= _PIO4:
        return _k_sin(x, 0.0)
    n, y0, y1 = _rem_pio2(x)
    q = n
    if q == 0:
        return _k_sin(y0, y1)
    if q == 1:
        return _k_cos(y0, y1)
    if q == 2:
        return -_k_sin(y0, y1)
    return -_k_cos(y0, y1)


@njit(**_JIT)
def cos(x: float) -> float:  # pragma: no cover - compiled
    """Cosine of ``x`` [rad], ``|x| <= 2**20 pi/2`` (NaN beyond); the same bits everywhere."""
    if not -_REDUCE_MAX <= x <= _REDUCE_MAX:  # also NaN and inf
        return math.nan
    if -_PIO4 <= x <= _PIO4:
        return _k_cos(x, 0.0)
    n, y0, y1 = _rem_pio2(x)
    q = n
    if q == 0:
        return _k_cos(y0, y1)
    if q == 1:
        return -_k_sin(y0, y1)
    if q == 2:
        return -_k_cos(y0, y1)
    return _k_sin(y0, y1)


@njit(**_JIT)
def sincos(x: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """``(sin(x), cos(x))`` with one argument reduction; the bits of :func:`sin`, :func:`cos`."""
    if not -_REDUCE_MAX <= x <= _REDUCE_MAX:
        return math.nan, math.nan
    if -_PIO4 <= x <= _PIO4:
        return _k_sin(x, 0.0), _k_cos(x, 0.0)
    n, y0, y1 = _rem_pio2(x)
    s = _k_sin(y0, y1)
    c = _k_cos(y0, y1)
    if n == 0:
        return s, c
    if n == 1:
        return c, -s
    if n == 2:
        return -s, -c
    return -c, s


# -- atan, atan2 (fdlibm s_atan.c, e_atan2.c) ------------------------------------------------

_ATANHI = (
    4.63647609000806093515e-01,  # atan(0.5) hi
    7.85398163397448278999e-01,  # atan(1.0) hi
    9.82793723247329054082e-01,  # atan(1.5) hi
    1.57079632679489655800e00,  # atan(inf) hi
)
_ATANLO = (
    2.26987774529616870924e-17,
    3.06161699786838301793e-17,
    1.39033110312309984516e-17,
    6.12323399573676603587e-17,
)
_AT0 = 3.33333333333329318027e-01
_AT1 = -1.99999999998764832476e-01
_AT2 = 1.42857142725034663711e-01
_AT3 = -1.11111104054623557880e-01
_AT4 = 9.09088713343650656196e-02
_AT5 = -7.69187620504482999495e-02
_AT6 = 6.66107313738753120669e-02
_AT7 = -5.83357013379057348645e-02
_AT8 = 4.97687799461593236017e-02
_AT9 = -3.65315727442169155270e-02
_AT10 = 1.62858201153657823623e-02


@njit(**_JIT)
def _atan_pos(x: float) -> float:  # pragma: no cover - compiled
    """atan(x) for finite ``x >= 0`` (NaN and inf are handled by the callers)."""
    if x >= 7.378697629483821e19:  # 2**66: atan(x) rounds to pi/2
        return _ATANHI[3] + _ATANLO[3]
    if x < 0.4375:
        if x < 7.450580596923828e-09:  # 2**-27: atan(x) rounds to x
            return x
        k = -1
        a = x
    elif x < 1.1875:
        if x < 0.6875:  # 7/16 <= x < 11/16
            k = 0
            a = (2.0 * x - 1.0) / (2.0 + x)
        else:  # 11/16 <= x < 19/16
            k = 1
            a = (x - 1.0) / (x + 1.0)
    elif x < 2.4375:  # 19/16 <= x < 39/16
        k = 2
        a = (x - 1.5) / (1.0 + 1.5 * x)
    else:  # 39/16 <= x < 2**66
        k = 3
        a = -1.0 / x
    z = a * a
    w = z * z
    s1 = z * (_AT0 + w * (_AT2 + w * (_AT4 + w * (_AT6 + w * (_AT8 + w * _AT10)))))
    s2 = w * (_AT1 + w * (_AT3 + w * (_AT5 + w * (_AT7 + w * _AT9))))
    if k < 0:
        return a - a * (s1 + s2)
    return _ATANHI[k] - ((a * (s1 + s2) - _ATANLO[k]) - a)


@njit(**_JIT)
def atan2(y: float, x: float) -> float:  # pragma: no cover - compiled
    """The angle of the point ``(x, y)`` [rad, in [-pi, pi]], C99 special values included.

    The same bits on every machine. Signed zeros and infinities give the values of C99
    Annex F (``atan2(+0, -0) = pi``, ``atan2(-0, -0) = -pi``, ``atan2(inf, inf) = pi/4``,
    ...); NaN in either argument gives NaN.
    """
    if x != x or y != y:
        return x + y
    neg_y = y < 0.0 or (y == 0.0 and math.copysign(1.0, y) < 0.0)
    neg_x = x < 0.0 or (x == 0.0 and math.copysign(1.0, x) < 0.0)
    if y == 0.0:
        if not neg_x:
            return y  # +-0
        return -_PI if neg_y else _PI
    if x == 0.0:
        return -_PIO2 if neg_y else _PIO2
    ax = abs(x)
    ay = abs(y)
    if ax == math.inf:
        if ay == math.inf:
            z = _PIO4 if not neg_x else 3.0 * _PIO4
        else:
            z = 0.0 if not neg_x else _PI
        return -z if neg_y else z
    if ay == math.inf:
        return -_PIO2 if neg_y else _PIO2
    if ay > 1.152921504606847e18 * ax:  # |y/x| > 2**60: pi/2 to within rounding
        z = _PIO2 + 0.5 * _PI_LO
        return -z if neg_y else z
    if neg_x and 1.152921504606847e18 * ay < ax:  # |y/x| < 2**-60 with x < 0
        z = 0.0
    else:
        z = _atan_pos(ay / ax)
    if not neg_x:
        return -z if neg_y else z
    r = _PI - (z - _PI_LO)
    return -r if neg_y else r


@njit(**_JIT)
def asin(x: float) -> float:  # pragma: no cover - compiled
    """Arcsine of ``x`` in [-1, 1] [rad]; NaN outside. ``atan2(x, sqrt((1 - x)(1 + x)))``."""
    if not -1.0 <= x <= 1.0:
        return math.nan
    return atan2(x, math.sqrt((1.0 - x) * (1.0 + x)))


@njit(**_JIT)
def acos(x: float) -> float:  # pragma: no cover - compiled
    """Arccosine of ``x`` in [-1, 1] [rad]; NaN outside. ``atan2(sqrt((1 - x)(1 + x)), x)``."""
    if not -1.0 <= x <= 1.0:
        return math.nan
    return atan2(math.sqrt((1.0 - x) * (1.0 + x)), x)


# -- hypot, log ---------------------------------------------------------------------------

_HUGE = 4.149515568880993e180  # 2**600
_TINY = 2.409919865102884e-181  # 2**-600


@njit(**_JIT)
def hypot(x: float, y: float) -> float:  # pragma: no cover - compiled
    """``sqrt(x**2 + y**2)`` without overflow or underflow (below 1 ulp); inf beats NaN."""
    ax = abs(x)
    ay = abs(y)
    if ax == math.inf or ay == math.inf:
        return math.inf
    if ax != ax or ay != ay:
        return math.nan
    a = max(ax, ay)
    b = min(ax, ay)
    if b == 0.0:
        return a
    # exact scaling by powers of two keeps a*a and b*b in range
    if a > 1e150:
        a *= _TINY
        b *= _TINY
        return math.sqrt(a * a + b * b) * _HUGE
    if a < 1e-150:  # (then b is as small; a b below that with a larger a is negligible)
        a *= _HUGE
        b *= _HUGE
        return math.sqrt(a * a + b * b) * _TINY
    return math.sqrt(a * a + b * b)


_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
_LG1 = 6.666666666666735130e-01
_LG2 = 3.999999999940941908e-01
_LG3 = 2.857142874366239149e-01
_LG4 = 2.222219843214978396e-01
_LG5 = 1.818357216161805012e-01
_LG6 = 1.531383769920937332e-01
_LG7 = 1.479819860511658591e-01
_SQRT_HALF = 0.7071067811865476


@njit(**_JIT)
def log(x: float) -> float:  # pragma: no cover - compiled
    """Natural logarithm of ``x`` (fdlibm's e_log.c); -inf at 0, NaN below, below 1 ulp."""
    if x != x or x < 0.0:
        return math.nan
    if x == 0.0:
        return -math.inf
    if x == math.inf:
        return x
    m, e = math.frexp(x)  # x = m 2**e, 0.5 <= m < 1 (exact)
    if m < _SQRT_HALF:
        m *= 2.0
        e -= 1
    f = m - 1.0  # exact: m in [sqrt(1/2), sqrt(2))
    k = float(e)
    s = f / (2.0 + f)
    z = s * s
    w = z * z
    t1 = w * (_LG2 + w * (_LG4 + w * _LG6))
    t2 = z * (_LG1 + w * (_LG3 + w * (_LG5 + w * _LG7)))
    r = t2 + t1
    hfsq = 0.5 * f * f
    return k * _LN2_HI - ((hfsq - (s * (hfsq + r) + k * _LN2_LO)) - f)


_EXP_MAX = 7.09782712893383973096e02  # above: overflow
_EXP_MIN = -7.45133219101941108420e02  # below: underflow to 0
_INVLN2 = 1.44269504088896338700e00
_EP1 = 1.66666666666666019037e-01
_EP2 = -2.77777777770155933842e-03
_EP3 = 6.61375632143793436117e-05
_EP4 = -1.65339022054652515390e-06
_EP5 = 4.13813679705723846039e-08
_TWOM1000 = 9.33263618503218878990e-302  # 2**-1000


@njit(**_JIT)
def exp(x: float) -> float:  # pragma: no cover - compiled
    """``e**x`` (fdlibm's e_exp.c): below 1 ulp; inf above 709.78, 0 below -745.13."""
    if x != x:
        return x
    if x > _EXP_MAX:
        return math.inf
    if x < _EXP_MIN:
        return 0.0
    ax = abs(x)
    k = 0
    hi = 0.0
    lo = 0.0
    if ax > 0.5 * _LN2_HI:  # reduce: x = k ln2 + r, |r| <= ln2 / 2
        if ax < 1.5 * _LN2_HI:
            if x > 0.0:
                hi, lo, k = x - _LN2_HI, _LN2_LO, 1
            else:
                hi, lo, k = x + _LN2_HI, -_LN2_LO, -1
        else:
            k = int(_INVLN2 * x + (0.5 if x > 0.0 else -0.5))
            t = float(k)
            hi = x - t * _LN2_HI  # exact: t * _LN2_HI has 32 bits
            lo = t * _LN2_LO
        x = hi - lo
    elif ax < 3.7252902984e-09:  # |x| < 2**-28: e**x = 1 + x to the last bit
        return 1.0 + x
    t = x * x
    c = x - t * (_EP1 + t * (_EP2 + t * (_EP3 + t * (_EP4 + t * _EP5))))
    if k == 0:
        return 1.0 - ((x * c) / (c - 2.0) - x)
    y = 1.0 - ((lo - (x * c) / (2.0 - c)) - hi)
    if k >= -1021:
        return math.ldexp(y, k)  # exact
    return math.ldexp(y, k + 1000) * _TWOM1000  # a subnormal result: round once


# -- numpy ufuncs of the same code ---------------------------------------------------------

_UFUNC: dict[str, Any] = {"cache": True}


@vectorize(["float64(float64)"], **_UFUNC)
def _np_sin(x):  # pragma: no cover - compiled
    """Ufunc of :func:`sin`."""
    return sin(x)


@vectorize(["float64(float64)"], **_UFUNC)
def _np_cos(x):  # pragma: no cover - compiled
    """Ufunc of :func:`cos`."""
    return cos(x)


@vectorize(["float64(float64, float64)"], **_UFUNC)
def _np_arctan2(y, x):  # pragma: no cover - compiled
    """Ufunc of :func:`atan2` (argument order of ``numpy.arctan2``)."""
    return atan2(y, x)


@vectorize(["float64(float64, float64)"], **_UFUNC)
def _np_hypot(x, y):  # pragma: no cover - compiled
    """Ufunc of :func:`hypot`."""
    return hypot(x, y)


@vectorize(["float64(float64)"], **_UFUNC)
def _np_log(x):  # pragma: no cover - compiled
    """Ufunc of :func:`log`."""
    return log(x)


@vectorize(["float64(float64)"], **_UFUNC)
def _np_exp(x):  # pragma: no cover - compiled
    """Ufunc of :func:`exp`."""
    return exp(x)


@vectorize(["float64(float64)"], **_UFUNC)
def _np_arcsin(x):  # pragma: no cover - compiled
    """Ufunc of :func:`asin`."""
    return asin(x)


@vectorize(["float64(float64)"], **_UFUNC)
def _np_arccos(x):  # pragma: no cover - compiled
    """Ufunc of :func:`acos`."""
    return acos(x)


#: The numba ufunc objects own the compiled loops; the names below are their plain numpy
#: ufuncs, which skip numba's Python-level ``__call__`` (some 2 µs a call).
_OWNERS = (
    _np_sin, _np_cos, _np_arctan2, _np_hypot, _np_log, _np_exp, _np_arcsin, _np_arccos
)  # fmt: skip
np_sin: np.ufunc = _np_sin.ufunc
np_cos: np.ufunc = _np_cos.ufunc
np_arctan2: np.ufunc = _np_arctan2.ufunc
np_hypot: np.ufunc = _np_hypot.ufunc
np_log: np.ufunc = _np_log.ufunc
np_exp: np.ufunc = _np_exp.ufunc
np_arcsin: np.ufunc = _np_arcsin.ufunc
np_arccos: np.ufunc = _np_arccos.ufunc


# -- Gaussian variates ----------------------------------------------------------------------


@njit(**_JIT)
def _box_muller(u: FloatArray, out: FloatArray) -> None:  # pragma: no cover - compiled
    """Standard normals ``out (n,)`` from uniforms ``u (n + n % 2,)`` in [0, 1), pairwise."""
    n = out.shape[0]
    for i in range(0, n, 2):
        r = math.sqrt(-2.0 * log(1.0 - u[i]))  # 1 - u in (0, 1]: log is finite
        a = _TWO_PI * u[i + 1]
        out[i] = r * cos(a)
        if i + 1 < n:
            out[i + 1] = r * sin(a)


def box_muller(u: ArrayLike) -> FloatArray:
    """Standard normals from uniforms in [0, 1), the same bits on every machine.

    Parameters
    ----------
    u : (..., 2k) uniforms, e.g. ``rng.random((n, 16))``: each consecutive pair along the
        last axis, ``(u1, u2)``, gives ``sqrt(-2 log(1 - u1)) (cos, sin)(2 pi u2)``

    Returns
    -------
    ndarray of the shape of ``u``
    """
    a = np.ascontiguousarray(u, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] % 2:
        raise ValueError(f"the last axis of u must have an even length, got {a.shape}")
    out = np.empty(a.size)
    _box_muller(a.reshape(-1), out)
    return out.reshape(a.shape)


def standard_normal(rng: np.random.Generator, size: int | tuple[int, ...]) -> FloatArray:
    """Standard normal variates, the same bits on every machine.

    Draws ``2 * ceil(n / 2)`` uniforms with ``rng.random`` (exact integer arithmetic on
    the generator's bits) and transforms them pairwise by Box--Muller with this module's
    ``log``, ``sin`` and ``cos``. Unlike ``rng.standard_normal`` (a ziggurat that calls
    libm's ``log1p`` and ``exp`` in its tails), the result does not depend on the CPU
    or the C library, and the number of uniforms drawn does not depend on their values.

    Parameters
    ----------
    rng : the generator to draw from
    size : number or shape of the variates

    Returns
    -------
    ndarray of the given shape, float64
    """
    shape = (size,) if isinstance(size, int | np.integer) else tuple(size)
    n = int(np.prod(shape, dtype=np.int64))
    u = rng.random(n + (n & 1))
    out = np.empty(n)
    _box_muller(u, out)
    return out.reshape(shape)


def sinc(x: ArrayLike) -> FloatArray:
    """``numpy.sinc`` (``sin(pi x) / (pi x)``, 1 at 0) with this module's ``sin``.

    Written as numpy writes it -- ``y = pi * where(x == 0, 1e-20, x)`` -- so that the
    compiled kernels can repeat it (kinematics).
    """
    a = np.asarray(x, dtype=np.float64)
    y = np.pi * np.where(a == 0, 1.0e-20, a)
    return np_sin(y) / y
