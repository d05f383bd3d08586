"""The names a user may give the symbols of a derivation, and what they must not collide with.

A symbol's name becomes a SymPy symbol, a generator of the derivation's polynomial ring, a
keyword argument of the generated NumPy functions and a local variable of the generated C
functions. So it is refused when it is:

* not an ASCII identifier starting with a letter (the derivation's own generators, ``_c1``,
  ``_s1``, ``_qd1``, start with ``_``, so a user's name can never merge with them), or longer
  than 63 characters (C99's significant length);
* a joint variable (``q``, ``q1``, ``qd1``, ``qdd1``), or a unit (``deg``, ``rad``);
* a Python keyword or builtin, a C99 keyword or type, or a name of ``<math.h>`` (functions
  and macros such as ``M_PI``, which would break the C code even as a local);
* an identifier of the generated code itself: ``numpy``, the arguments ``q``/``qd``/``qdd``,
  ``p`` and ``out``, the locals ``batch`` and ``k``, the helper ``pm_sgn``, the functions'
  names (the quantities: ``T``, ``J``, ``J_A``, ``B``, ``C``, ``g``, ``tau``, ``Y``).
"""

from __future__ import annotations

import builtins
import keyword
import re

__all__ = ["TEMPORARY_PREFIX", "symbol_name_problem"]

TEMPORARY_PREFIX = "_x"
"""Prefix of the generated code's common subexpressions (``_x0``, ``_x1``): no user name
starts with ``_``."""

_IDENTIFIER = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,62}$")
_JOINT = re.compile(r"^(q|qd|qdd)\d*$")

C_KEYWORDS = frozenset(
    """auto break case char const continue default do double else enum extern float for goto
    if inline int long register restrict return short signed sizeof static struct switch
    typedef union unsigned void volatile while bool true false NULL alignas alignof
    static_assert thread_local noreturn complex imaginary asm typeof""".split()  # noqa: SIM905 - a list of words
)
"""C99 keywords, with C11/C23's spelled-out ones and the common macros of <stdbool.h> and
<stddef.h>."""

MATH_H = frozenset(
    """acos acosf acosl acosh acoshf acoshl asin asinf asinl asinh asinhf asinhl atan atanf
    atanl atan2 atan2f atan2l atanh atanhf atanhl cbrt cbrtf cbrtl ceil ceilf ceill copysign
    copysignf copysignl cos cosf cosl cosh coshf coshl erf erff erfl erfc erfcf erfcl exp expf
    expl exp2 exp2f exp2l expm1 expm1f expm1l fabs fabsf fabsl fdim fdimf fdiml floor floorf
    floorl fma fmaf fmal fmax fmaxf fmaxl fmin fminf fminl fmod fmodf fmodl frexp frexpf
    frexpl hypot hypotf hypotl ilogb ilogbf ilogbl ldexp ldexpf ldexpl lgamma lgammaf lgammal
    llrint llrintf llrintl llround llroundf llroundl log logf logl log10 log10f log10l log1p
    log1pf log1pl log2 log2f log2l logb logbf logbl lrint lrintf lrintl lround lroundf lroundl
    modf modff modfl nan nanf nanl nearbyint nearbyintf nearbyintl nextafter nextafterf
    nextafterl nexttoward nexttowardf nexttowardl pow powf powl remainder remainderf
    remainderl remquo remquof remquol rint rintf rintl round roundf roundl scalbln scalblnf
    scalblnl scalbn scalbnf scalbnl sin sinf sinl sinh sinhf sinhl sqrt sqrtf sqrtl tan tanf
    tanl tanh tanhf tanhl tgamma tgammaf tgammal trunc truncf truncl j0 j1 jn y0 y1 yn
    gamma signgam drem finite significand isnan isinf isfinite isnormal signbit fpclassify
    isgreater isgreaterequal isless islessequal islessgreater isunordered errno math_errhandling
    float_t double_t HUGE_VAL HUGE_VALF HUGE_VALL INFINITY NAN FP_INFINITE FP_NAN FP_NORMAL
    FP_SUBNORMAL FP_ZERO FP_FAST_FMA FP_FAST_FMAF FP_FAST_FMAL FP_ILOGB0 FP_ILOGBNAN
    MATH_ERRNO MATH_ERREXCEPT M_E M_LOG2E M_LOG10E M_LN2 M_LN10 M_PI M_PI_2 M_PI_4 M_1_PI
    M_2_PI M_2_SQRTPI M_SQRT2 M_SQRT1_2 DOMAIN SING OVERFLOW UNDERFLOW TLOSS PLOSS HUGE
    X_TLOSS""".split()  # noqa: SIM905
)
"""The identifiers of glibc's <math.h> (C99 and the POSIX/GNU extras it declares by default)."""

GENERATED = frozenset(
    {"numpy", "q", "qd", "qdd", "p", "out", "batch", "k", "pm_sgn", "pi"}
    | {"T", "J", "J_A", "B", "C", "g", "tau", "Y", "N"}
)
"""Identifiers the generated NumPy and C code uses itself (arguments, locals, helpers, the
functions' names)."""

_PYTHON = frozenset(keyword.kwlist) | frozenset(dir(builtins))


def symbol_name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a symbol of a derivation, or None when it can."""
    if not isinstance(name, str) or not _IDENTIFIER.match(name):
        return (
            "a symbol name is a letter followed by up to 62 letters, digits or '_' (ASCII; a "
            "leading '_' is kept for the derivation's own generators)"
        )
    if name in ("deg", "rad"):
        return "it is a unit of the expression grammar (30 deg, 1.2 rad)"
    if _JOINT.match(name):
        return "it is the name of a joint variable (q, qd, qdd and q1, qd1, qdd1, ...)"
    if name in GENERATED:
        return (
            "the generated code uses it (numpy, q, qd, qdd, p, out, batch, k, pm_sgn, pi, "
            "and the functions T, J, J_A, B, C, g, tau, Y, N)"
        )
    if name in _PYTHON:
        return "it is a Python keyword or builtin name, which the generated NumPy code would shadow"
    if name in C_KEYWORDS:
        return "it is a C keyword or type name"
    if name in MATH_H:
        return "it is a name of C's <math.h>, which the generated C code includes"
    return None
