/* Force-included (-include portable_math.h) before CasADi's generated C, not part of musl.
 *
 * <math.h> first, then every libm function whose result is not exactly rounded is sent to
 * the vendored musl copy (it2rrr_*, linked into the same library, hidden): the same bits on
 * every x86-64 CPU, where glibc's libm picks FMA/AVX2 variants at load time that differ by
 * an ulp. Function-like macros, so that only calls are renamed. sqrt, fabs, floor, fmin,
 * fmax, fmod and copysign are exact everywhere and stay glibc's (or the instruction).
 */
#ifndef IT2RRR_PORTABLE_MATH_H
#define IT2RRR_PORTABLE_MATH_H

#include <math.h>

#define IT2RRR_PM_HIDDEN __attribute__((__visibility__("hidden")))

IT2RRR_PM_HIDDEN double it2rrr_sin(double);
IT2RRR_PM_HIDDEN double it2rrr_cos(double);
IT2RRR_PM_HIDDEN double it2rrr_tan(double);
IT2RRR_PM_HIDDEN double it2rrr_asin(double);
IT2RRR_PM_HIDDEN double it2rrr_acos(double);
IT2RRR_PM_HIDDEN double it2rrr_atan(double);
IT2RRR_PM_HIDDEN double it2rrr_atan2(double, double);
IT2RRR_PM_HIDDEN double it2rrr_exp(double);
IT2RRR_PM_HIDDEN double it2rrr_expm1(double);
IT2RRR_PM_HIDDEN double it2rrr_log(double);
IT2RRR_PM_HIDDEN double it2rrr_log1p(double);
IT2RRR_PM_HIDDEN double it2rrr_pow(double, double);
IT2RRR_PM_HIDDEN double it2rrr_sinh(double);
IT2RRR_PM_HIDDEN double it2rrr_cosh(double);
IT2RRR_PM_HIDDEN double it2rrr_tanh(double);

#define sin(x) it2rrr_sin(x)
#define cos(x) it2rrr_cos(x)
#define tan(x) it2rrr_tan(x)
#define asin(x) it2rrr_asin(x)
#define acos(x) it2rrr_acos(x)
#define atan(x) it2rrr_atan(x)
#define atan2(y, x) it2rrr_atan2(y, x)
#define exp(x) it2rrr_exp(x)
#define expm1(x) it2rrr_expm1(x)
#define log(x) it2rrr_log(x)
#define log1p(x) it2rrr_log1p(x)
#define pow(x, y) it2rrr_pow(x, y)
#define sinh(x) it2rrr_sinh(x)
#define cosh(x) it2rrr_cosh(x)
#define tanh(x) it2rrr_tanh(x)

#endif
