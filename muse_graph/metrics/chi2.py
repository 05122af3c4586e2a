"""Chi-square quantiles without scipy: Wilson–Hilferty start, Newton on the exact CDF.

The CDF is the regularized lower incomplete gamma P(k/2, x/2), summed by its power series for
x < a + 1 and by the Lentz continued fraction of Q = 1 − P otherwise (Numerical Recipes §6.2
formulas). Newton steps on whichever tail is smaller converge to ~1e-12 relative; the tests
check agreement with scipy.stats.chi2.ppf to 1e-9 for k = 1 … 60 000 and p in [1e-6, 1 − 1e-6].
Wilson–Hilferty alone is only good to ~1e-3 at small k, hence the refinement.
"""

from __future__ import annotations

import math

_EPS = 1e-15
_MAX_ITER = 100_000


def norm_ppf(p: float) -> float:
    """Standard normal quantile (Acklam's rational approximation, then one Halley step)."""
    if not 0.0 < p < 1.0:
        raise ValueError(f"probability must be in (0, 1), got {p}")
    a = (-39.69683028665376, 220.9460984245205, -275.9285104469687,
         138.3577518672690, -30.66479806614716, 2.506628277459239)  # fmt: skip
    b = (-54.47609879822406, 161.5858368580409, -155.6989798598866,
         66.80131188771972, -13.28068155288572)  # fmt: skip
    c = (-7.784894002430293e-03, -0.3223964580411365, -2.400758277161838,
         -2.549732539343734, 4.374664141464968, 2.938163982698783)  # fmt: skip
    d = (7.784695709041462e-03, 0.3224671290700398, 2.445134137142996, 3.754408661907416)
    lo = 0.02425
    if p < lo or p > 1.0 - lo:
        qq = math.sqrt(-2.0 * math.log(p if p < lo else 1.0 - p))
        x = (((((c[0] * qq + c[1]) * qq + c[2]) * qq + c[3]) * qq + c[4]) * qq + c[5]) / (
            (((d[0] * qq + d[1]) * qq + d[2]) * qq + d[3]) * qq + 1.0
        )
        x = x if p < lo else -x
    else:
        qq = p - 0.5
        r = qq * qq
        x = (
            (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5])
            * qq
            / (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0)
        )
    # Halley refinement against the exact CDF 0.5·erfc(−x/√2).
    e = 0.5 * math.erfc(-x / math.sqrt(2.0)) - p
    u = e * math.sqrt(2.0 * math.pi) * math.exp(0.5 * x * x)
    return x - u / (1.0 + 0.5 * x * u)


def _log_prefactor(a: float, x: float) -> float:
    return a * math.log(x) - x - math.lgamma(a)


def gamma_p_q(a: float, x: float) -> tuple[float, float]:
    """Regularized incomplete gamma (P(a, x), Q(a, x)) for a > 0, x >= 0."""
    if x <= 0.0:
        return 0.0, 1.0
    if x < a + 1.0:
        term = total = 1.0 / a
        ap = a
        for _ in range(_MAX_ITER):
            ap += 1.0
            term *= x / ap
            total += term
            if abs(term) < abs(total) * _EPS:
                break
        p = total * math.exp(_log_prefactor(a, x))
        return p, 1.0 - p
    tiny = 1e-300
    b = x + 1.0 - a
    c = 1.0 / tiny
    dd = 1.0 / b
    h = dd
    for i in range(1, _MAX_ITER):
        an = -i * (i - a)
        b += 2.0
        dd = an * dd + b
        dd = tiny if abs(dd) < tiny else dd
        c = b + an / c
        c = tiny if abs(c) < tiny else c
        dd = 1.0 / dd
        delta = dd * c
        h *= delta
        if abs(delta - 1.0) < _EPS:
            break
    q = math.exp(_log_prefactor(a, x)) * h
    return 1.0 - q, q


def chi2_cdf(x: float, k: float) -> float:
    """P(X <= x) for X ~ χ²(k)."""
    return gamma_p_q(0.5 * k, 0.5 * x)[0]


def chi2_ppf(p: float, k: float) -> float:
    """Quantile x with P(χ²(k) <= x) = p, for 0 < p < 1 and k > 0 degrees of freedom."""
    if not 0.0 < p < 1.0:
        raise ValueError(f"probability must be in (0, 1), got {p}")
    if k <= 0:
        raise ValueError(f"degrees of freedom must be positive, got {k}")
    z = norm_ppf(p)
    h = 2.0 / (9.0 * k)
    x = k * max(1.0 - h + z * math.sqrt(h), 1e-3) ** 3  # Wilson–Hilferty
    a = 0.5 * k
    lower = p < 0.5
    target = p if lower else 1.0 - p
    lo_b, hi_b = 0.0, math.inf
    for _ in range(200):
        P, Q = gamma_p_q(a, 0.5 * x)
        f = (P - target) if lower else (target - Q)  # increasing in x in both cases
        if f > 0:
            hi_b = min(hi_b, x)
        else:
            lo_b = max(lo_b, x)
        pdf = 0.5 * math.exp(_log_prefactor(a, 0.5 * x) - math.log(0.5 * x))
        step = f / pdf if pdf > 0 else math.inf
        x_new = x - step
        if not lo_b < x_new < hi_b:  # Newton left the bracket: bisect instead
            x_new = 0.5 * (lo_b + hi_b) if math.isfinite(hi_b) else 2.0 * x
        if abs(x_new - x) <= 1e-14 * max(x, 1e-300):
            return x_new
        x = x_new
    return x
