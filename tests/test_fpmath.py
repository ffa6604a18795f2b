"""The portable math of fuzzynav.fpmath: accuracy against mpmath, special values, the two
forms (numba scalar and ufunc) bit-identical, and the Gaussian variates' distribution."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from fuzzynav import fpmath as fm

mpmath.mp.prec = 200


def _ulps(got: float, exact: mpmath.mpf) -> float:
    """|got - exact| in units of the last place of the exact value rounded to a double."""
    ref = float(exact)
    if ref == 0.0:
        return 0.0 if got == 0.0 else math.inf
    return float(abs(mpmath.mpf(got) - exact) / math.ulp(ref))


_RNG = np.random.default_rng(20261217)
_ANGLES = np.concatenate(
    [
        _RNG.uniform(-7.0, 7.0, 1500),
        _RNG.uniform(-1.6e6, 1.6e6, 300),
        _RNG.normal(0.0, 1e-6, 200),
        np.pi / 2 * np.arange(-40, 41),  # near multiples of pi/2: the reduction's hard cases
    ]
)
_Y = _RNG.uniform(-100.0, 100.0, 1500)
_X = _RNG.uniform(-100.0, 100.0, 1500)


@pytest.mark.parametrize(
    ("f", "exact", "bound"),
    [(fm.sin, mpmath.sin, 1.0), (fm.cos, mpmath.cos, 1.0)],
    ids=["sin", "cos"],
)
def test_sin_cos_are_below_one_ulp(f, exact, bound):
    worst = max(_ulps(f(float(x)), exact(mpmath.mpf(float(x)))) for x in _ANGLES)
    assert worst < bound


def test_atan2_hypot_log_are_accurate():
    worst_atan2 = max(
        _ulps(fm.atan2(y, x), mpmath.atan2(mpmath.mpf(y), mpmath.mpf(x)))
        for y, x in zip(_Y.tolist(), _X.tolist(), strict=True)
    )
    worst_hypot = max(
        _ulps(fm.hypot(x, y), mpmath.hypot(mpmath.mpf(x), mpmath.mpf(y)))
        for y, x in zip(_Y.tolist(), _X.tolist(), strict=True)
    )
    positive = np.concatenate([np.abs(_Y), 10.0 ** _RNG.uniform(-300, 300, 500)])
    worst_log = max(_ulps(fm.log(float(v)), mpmath.log(mpmath.mpf(float(v)))) for v in positive)
    assert worst_atan2 < 2.0
    assert worst_hypot < 2.0
    assert worst_log < 1.0


@given(st.floats(-1.0, 1.0))
def test_asin_acos_are_accurate(x):
    assert _ulps(fm.asin(x), mpmath.asin(mpmath.mpf(x))) < 4.0
    if x < 0.999:  # acos near 1 is ill-conditioned in x; the bound is absolute there
        assert _ulps(fm.acos(x), mpmath.acos(mpmath.mpf(x))) < 4.0
    assert abs(fm.acos(x) - float(mpmath.acos(mpmath.mpf(x)))) < 1e-15


_SPECIAL = [0.0, -0.0, 1.0, -1.0, 2.5, -2.5, math.inf, -math.inf, 1e-310, -1e-310, 1e300]


@pytest.mark.parametrize("y", [*_SPECIAL, math.nan])
@pytest.mark.parametrize("x", [*_SPECIAL, math.nan])
def test_atan2_special_values_follow_c99(y, x):
    """Signed zeros, infinities and NaN as C99 Annex F (and glibc) give them."""
    got = fm.atan2(y, x)
    want = math.atan2(y, x)
    if math.isnan(want):
        assert math.isnan(got)
    else:
        assert got == want or abs(got - want) <= math.ulp(want)
        assert math.copysign(1.0, got) == math.copysign(1.0, want)


def test_exp_is_below_one_ulp():
    xs = np.concatenate(
        [
            _RNG.uniform(-745.0, 709.7, 1500),  # the whole range, subnormal results too
            _RNG.uniform(-2.0, 2.0, 1500),  # the reduction's branches (0.5 and 1.5 ln 2)
            _RNG.normal(0.0, 1e-9, 100),  # below 2**-28: 1 + x
            np.log(2.0) * np.arange(-20, 21) / 2.0,
        ]
    )
    worst = max(_ulps(fm.exp(float(x)), mpmath.exp(mpmath.mpf(float(x)))) for x in xs)
    assert worst < 1.0


def test_exp_special_values():
    assert fm.exp(0.0) == 1.0 and fm.exp(-0.0) == 1.0
    assert fm.exp(math.inf) == math.inf and fm.exp(-math.inf) == 0.0
    assert math.isnan(fm.exp(math.nan))
    assert fm.exp(710.0) == math.inf and fm.exp(-746.0) == 0.0
    assert 0.0 < fm.exp(-744.0) < 1e-320  # subnormal, not flushed
    assert fm.exp(709.7) == pytest.approx(math.exp(709.7), rel=2e-16)


def test_special_values_of_the_others():
    assert math.isnan(fm.sin(math.inf)) and math.isnan(fm.cos(-math.inf))
    assert math.isnan(fm.sin(math.nan)) and math.isnan(fm.cos(math.nan))
    assert math.copysign(1.0, fm.sin(-0.0)) == -1.0 and fm.cos(-0.0) == 1.0
    assert fm.sin(5e-324) == 5e-324
    # the documented domain of sin and cos: NaN beyond 2**20 pi/2
    assert not math.isnan(fm.sin(1.6e6)) and math.isnan(fm.sin(1.7e6))
    assert fm.hypot(math.inf, math.nan) == math.inf and math.isnan(fm.hypot(1.0, math.nan))
    assert fm.hypot(-3.0, 4.0) == 5.0 and fm.hypot(0.0, -0.0) == 0.0
    assert fm.hypot(1e300, 1e300) == pytest.approx(math.sqrt(2) * 1e300, rel=1e-15)
    assert fm.hypot(3e-320, 4e-320) == pytest.approx(5e-320, rel=1e-3)  # subnormals
    assert fm.hypot(1e140, 1e-160) == 1e140  # no overflow in the scaling
    assert fm.log(1.0) == 0.0 and fm.log(0.0) == -math.inf and math.isnan(fm.log(-1.0))
    assert fm.log(math.inf) == math.inf and math.isnan(fm.asin(1.5))


def test_ufuncs_give_the_scalar_functions_bits():
    pairs = [
        (fm.np_sin, fm.sin, (_ANGLES,)),
        (fm.np_cos, fm.cos, (_ANGLES,)),
        (fm.np_arctan2, fm.atan2, (_Y, _X)),
        (fm.np_hypot, fm.hypot, (_X, _Y)),
        (fm.np_log, fm.log, (np.abs(_Y),)),
        (fm.np_exp, fm.exp, (_Y,)),
        (fm.np_arcsin, fm.asin, (_Y / 100.0,)),
        (fm.np_arccos, fm.acos, (_X / 100.0,)),
    ]
    for ufunc, scalar, args in pairs:
        got = ufunc(*args)
        want = np.array([scalar(*a) for a in zip(*(a.tolist() for a in args), strict=True)])
        assert got.tobytes() == want.tobytes(), ufunc.__name__
    # broadcasting and out=, as numpy's
    out = np.empty((3, 4))
    fm.np_arctan2(np.ones((3, 1)), np.arange(4.0), out=out)
    assert out.tobytes() == np.array([[fm.atan2(1.0, float(x)) for x in range(4)]] * 3).tobytes()


def test_sinc_is_numpys_formula():
    x = np.concatenate([[0.0], _RNG.uniform(-2, 2, 100)])
    want = np.array([1.0] + [fm.sin(math.pi * v) / (math.pi * v) for v in x[1:]])
    assert fm.sinc(x).tobytes() == want.tobytes()
    np.testing.assert_allclose(fm.sinc(x), np.sinc(x), rtol=1e-15, atol=0)


def test_standard_normal_is_normal_and_draws_a_fixed_number_of_uniforms():
    z = fm.standard_normal(np.random.default_rng(7), 200_000)
    assert stats.kstest(z, "norm").pvalue > 1e-3
    assert abs(z.mean()) < 0.01 and abs(z.std() - 1.0) < 0.01
    # the stream advances by exactly 2 * ceil(n / 2) uniforms, whatever their values
    for n in (1, 2, 16, 17):
        a = np.random.default_rng(11)
        fm.standard_normal(a, n)
        b = np.random.default_rng(11)
        b.random(n + n % 2)
        assert a.random() == b.random()
    # the same variates as the formula, from the same uniforms
    u = np.random.default_rng(3).random(4)
    r0 = math.sqrt(-2.0 * fm.log(1.0 - u[0]))
    want = [r0 * fm.cos(2 * math.pi * u[1]), r0 * fm.sin(2 * math.pi * u[1])]
    assert fm.standard_normal(np.random.default_rng(3), 2).tolist() == want
    assert fm.standard_normal(np.random.default_rng(3), (2, 2)).shape == (2, 2)


def test_box_muller_is_standard_normal_applied_pairwise():
    u = np.random.default_rng(5).random((3, 16))
    z = fm.box_muller(u)
    assert z.shape == (3, 16)
    flat = np.empty(48)
    for i in range(0, 48, 2):
        r = math.sqrt(-2.0 * fm.log(1.0 - u.flat[i]))
        flat[i] = r * fm.cos(2 * math.pi * u.flat[i + 1])
        flat[i + 1] = r * fm.sin(2 * math.pi * u.flat[i + 1])
    assert z.reshape(-1).tobytes() == flat.tobytes()
    with pytest.raises(ValueError, match="even length"):
        fm.box_muller(np.zeros((2, 3)))


def test_sincos_gives_the_bits_of_sin_and_cos():
    for x in [*_ANGLES.tolist(), 0.0, -0.0, math.inf, math.nan, 2e6]:
        s, c = fm.sincos(x)
        assert np.array([s, c]).tobytes() == np.array([fm.sin(x), fm.cos(x)]).tobytes()
