/* The array entry points of model.portable_math (the project's own code, not musl's):
 * out[i] = f(x[i]) (or f(y[i], x[i])) for i < n, through the vendored libm linked into the
 * same library. */
#include <stddef.h>

#include "portable_math.h"

#define IT2RRR_EXPORT __attribute__((__visibility__("default")))

#define UNARY(f)                                                                    \
	IT2RRR_EXPORT void it2rrr_##f##_array(const double *x, double *out, size_t n) \
	{                                                                           \
		for (size_t i = 0; i < n; i++)                                      \
			out[i] = f(x[i]);                                           \
	}

#define BINARY(f)                                                             \
	IT2RRR_EXPORT void it2rrr_##f##_array(const double *a, const double *b, \
					      double *out, size_t n)            \
	{                                                                     \
		for (size_t i = 0; i < n; i++)                                \
			out[i] = f(a[i], b[i]);                               \
	}

UNARY(sin)
UNARY(cos)
UNARY(tan)
UNARY(asin)
UNARY(acos)
UNARY(atan)
UNARY(exp)
UNARY(expm1)
UNARY(log)
UNARY(log1p)
UNARY(sinh)
UNARY(cosh)
UNARY(tanh)
BINARY(atan2)
BINARY(pow)
