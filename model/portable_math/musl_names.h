/* Force-included (-include musl_names.h) before every vendored musl source, not part of musl.
 *
 * glibc's own headers come first, so that the renames below reach only musl's code: every
 * function musl defines here, and every internal name it shares between files, gets the
 * it2rrr_ prefix, so neither glibc's libm nor another library can interpose on it; all are
 * compiled -fvisibility=hidden besides. musl's <features.h> gives `hidden`; glibc's does not.
 */
#ifndef IT2RRR_MUSL_NAMES_H
#define IT2RRR_MUSL_NAMES_H

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <features.h>

#define hidden __attribute__((__visibility__("hidden")))

/* No fused multiply-add, whatever the target: the same bits on every x86-64 CPU. */
#undef __FP_FAST_FMA

/* Correctly rounded by IEEE 754 on every CPU: the instruction, not a libm call. */
#define sqrt __builtin_sqrt
#define fabs __builtin_fabs

#define sin it2rrr_sin
#define cos it2rrr_cos
#define tan it2rrr_tan
#define asin it2rrr_asin
#define acos it2rrr_acos
#define atan it2rrr_atan
#define atan2 it2rrr_atan2
#define exp it2rrr_exp
#define expm1 it2rrr_expm1
#define log it2rrr_log
#define log1p it2rrr_log1p
#define pow it2rrr_pow
#define sinh it2rrr_sinh
#define cosh it2rrr_cosh
#define tanh it2rrr_tanh
#define floor it2rrr_floor
#define scalbn it2rrr_scalbn

#define __sin it2rrr__sin
#define __cos it2rrr__cos
#define __tan it2rrr__tan
#define __rem_pio2 it2rrr__rem_pio2
#define __rem_pio2_large it2rrr__rem_pio2_large
#define __expo2 it2rrr__expo2
#define __math_oflow it2rrr__math_oflow
#define __math_uflow it2rrr__math_uflow
#define __math_xflow it2rrr__math_xflow
#define __math_invalid it2rrr__math_invalid
#define __math_divzero it2rrr__math_divzero
#define __exp_data it2rrr__exp_data
#define __log_data it2rrr__log_data
#define __pow_log_data it2rrr__pow_log_data

/* The declarations musl's own <math.h> would give, under the new names. */
hidden double it2rrr_sin(double), it2rrr_cos(double), it2rrr_tan(double);
hidden double it2rrr_asin(double), it2rrr_acos(double), it2rrr_atan(double);
hidden double it2rrr_atan2(double, double), it2rrr_pow(double, double);
hidden double it2rrr_exp(double), it2rrr_expm1(double), it2rrr_log(double);
hidden double it2rrr_log1p(double), it2rrr_sinh(double), it2rrr_cosh(double);
hidden double it2rrr_tanh(double), it2rrr_floor(double), it2rrr_scalbn(double, int);

#endif
