/* The IT2 PD-like fuzzy controller of fuzzy.IT2Controller, one call, written by hand in C.
 *
 * The limit the compiled CasADi graph is measured against (benchmarks/bench_c_reference.py):
 * the same inputs (the normalised error and error rate, the membership function parameters),
 * the same algorithm and, bit for bit, the same result (tests/test_c_reference.py):
 *
 *   saturation to [-1, 1] (NaN kept); triangular grades max(0, min((x - a) r, (c - x) f));
 *   rule firing as the min of the antecedent grades, the strength of each output label as
 *   the max over its rules (the rule table grouped by consequent); aggregation on the K
 *   output points as max over labels of min(strength, grade); exact Karnik-Mendel over
 *   every switch point by the division-free scan of fuzzy/type_reduction.py
 *   (km_closed_form), with its summation order; u = the midpoint; NaN in, NaN out.
 *   The scan keeps each switch point's running sums beside the best ones and tests
 *   against the running sums (four independent chains per end, which a C loop runs
 *   fastest); the graph tests against the best sums (two chains, fewer operations). The
 *   improving steps form a prefix, so both take the same decisions and the same sums.
 *
 * Written for a vectoriser: the loops over the sets, the rules' firing and the K points run
 * over contiguous arrays with no branch in their bodies (MIN/MAX are the compare-and-select
 * forms that map to minpd/maxpd). Each output set's aggregation runs over its support only
 * (constants of the controller, like the CasADi graph's skipped zero grades); only the
 * strengths gather their rules' firings. The Karnik-Mendel scans are sequential sums,
 * branch-free (the improving steps selected by a 0/1 factor). No allocation, no static
 * state (reentrant).
 */
#include <math.h>

#ifndef IT2_SETS
#define IT2_SETS 7 /* sets per partition (error, error rate, output) */
#endif
#ifndef IT2_K
#define IT2_K 101 /* output points */
#endif

/* Exact for ordered operands; a < b ? a : b is minsd/minpd's own rule. */
#define MIN(a, b) ((a) < (b) ? (a) : (b))
#define MAX(a, b) ((a) > (b) ? (a) : (b))

enum { LEFT, RIGHT, RISE, FALL };

typedef struct {
    /* Input sets [input: 0 error, 1 rate][side: 0 upper, 1 lower][LEFT..FALL][set]:
     * feet and the two slopes height / (peak - left), height / (right - peak). */
    double sets[2][2][4][IT2_SETS];
    /* Output grades at the K points [side][label][point] (constants of the controller). */
    double grade[2][IT2_SETS][IT2_K];
    /* The output grid, increasing and antisymmetric. */
    double y[IT2_K];
    /* The rule table grouped by consequent: label l concludes the n_rules[l] rules
     * rule[l][0..n_rules[l]-1], each numbered r * IT2_SETS + c (rate set r, error set c). */
    int rule[IT2_SETS][IT2_SETS * IT2_SETS];
    int n_rules[IT2_SETS];
    /* Where output set l of each side is non-zero: points support[side][l][0] to
     * support[side][l][1] - 1 (elsewhere its grade is 0 and min(f, 0) leaves the max alone). */
    int support[2][IT2_SETS][2];
} it2_params;

int it2_sets(void) { return IT2_SETS; }
int it2_points(void) { return IT2_K; }
long it2_params_size(void) { return (long)sizeof(it2_params); }

static double saturate(double x) { return x > 1.0 ? 1.0 : (x < -1.0 ? -1.0 : x); }

/* fuzzy.type_reduction._mirror_sum: pair items[k] with items[K-1-k], then a balanced tree
 * (fuzzy.sx_primitives._tree: neighbours paired level by level, an odd last one carried up),
 * here in place with doubling strides, so the totals round exactly as the graph's. */
static inline double mirror_sum(const double *items) {
    enum { N = IT2_K / 2 + IT2_K % 2 };
    double t[N];
    for (int k = 0; k < IT2_K / 2; ++k) t[k] = items[k] + items[IT2_K - 1 - k];
    if (IT2_K % 2) t[N - 1] = items[IT2_K / 2];
    for (int step = 1; step < N; step *= 2)
        for (int i = 0; i + step < N; i += 2 * step) t[i] += t[i + step];
    return t[0];
}

/* One call: out[0] = u, out[1] = y_l, out[2] = y_r (normalised). */
void it2_flc(double e, double de, const it2_params *p, double *out) {
    const double x[2] = {saturate(e), saturate(de)};
    double mu[2][2][IT2_SETS]; /* [input][side][set] */
    for (int i = 0; i < 2; ++i)
        for (int s = 0; s < 2; ++s) {
            const double (*t)[IT2_SETS] = p->sets[i][s];
            for (int j = 0; j < IT2_SETS; ++j) {
                const double g = MIN((x[i] - t[LEFT][j]) * t[RISE][j],
                                     (t[RIGHT][j] - x[i]) * t[FALL][j]);
                mu[i][s][j] = MAX(g, 0.0);
            }
        }

    double agg[2][IT2_K]; /* [side][point]: upper, lower */
    for (int s = 0; s < 2; ++s) {
        double w[IT2_SETS * IT2_SETS]; /* firing of rule r * IT2_SETS + c */
        for (int r = 0; r < IT2_SETS; ++r)
            for (int c = 0; c < IT2_SETS; ++c)
                w[r * IT2_SETS + c] = MIN(mu[1][s][r], mu[0][s][c]);
        double f[IT2_SETS]; /* each label's strength: max over its rules */
        for (int l = 0; l < IT2_SETS; ++l) {
            f[l] = 0.0;
            for (int j = 0; j < p->n_rules[l]; ++j) f[l] = MAX(f[l], w[p->rule[l][j]]);
        }
        /* Label 0 over every point starts the max (min(f, g) >= 0 = the empty max). */
        double *a = agg[s];
        for (int k = 0; k < IT2_K; ++k) a[k] = MIN(f[0], p->grade[s][0][k]);
        for (int l = 1; l < IT2_SETS; ++l) {
            const double *g = p->grade[s][l];
            for (int k = p->support[s][l][0]; k < p->support[s][l][1]; ++k)
                a[k] = MAX(a[k], MIN(f[l], g[k]));
        }
    }

    /* Karnik-Mendel: d = U - L; candidate k improves on k - 1 exactly when y_k lies on the
     * improving side of it (y_k D < N, no division); the improving steps form a prefix.
     * y_l scans from the left end, y_r from the right, in one loop (independent chains). */
    const double *y = p->y, *upper = agg[0], *lower = agg[1];
    double d[IT2_K], yd[IT2_K], yl[IT2_K];
    for (int k = 0; k < IT2_K; ++k) {
        d[k] = upper[k] - lower[k];
        yd[k] = y[k] * d[k];
        yl[k] = y[k] * lower[k];
    }
    const double total_yl = mirror_sum(yl), total_l = mirror_sum(lower);

    double num_l = total_yl + yd[0], den_l = total_l + d[0];
    double num_r = total_yl + yd[IT2_K - 1], den_r = total_l + d[IT2_K - 1];
    double best_num_l = num_l, best_den_l = den_l, best_num_r = num_r, best_den_r = den_r;
    for (int k = 1; k < IT2_K - 1; ++k) {
        const int q = IT2_K - 1 - k;
        /* 1 x = x and 0 x = 0 exactly (finite x), as the graph's better * yd[k]. */
        const double better_l = y[k] * den_l < num_l;
        const double better_r = num_r < y[q] * den_r;
        best_num_l += better_l * yd[k];
        best_den_l += better_l * d[k];
        best_num_r += better_r * yd[q];
        best_den_r += better_r * d[q];
        num_l += yd[k];
        den_l += d[k];
        num_r += yd[q];
        den_r += d[q];
    }
    const double y_l = best_num_l / best_den_l, y_r = best_num_r / best_den_r;

    const double u = (y_l + y_r) / 2.0;
    /* fuzzy.inference.nan_guard: a NaN input gives NaN (MIN/MAX would drop it). */
    const int ok = fabs(x[0]) + fabs(x[1]) <= 2.0;
    const double nan = x[0] + x[1];
    out[0] = ok ? u : nan;
    out[1] = ok ? y_l : nan;
    out[2] = ok ? y_r : nan;
}

/* The PD-like law of one joint, as IT2Controller.pd_function: k_o FLC(k_p e, k_d de). */
double it2_flc_pd(double e, double de, double k_p, double k_d, double k_o,
                  const it2_params *p) {
    double out[3];
    it2_flc(k_p * e, k_d * de, p, out);
    return k_o * out[0];
}

/* n calls, for timing without the Python call overhead: u, y_l, y_r each of length n. */
void it2_flc_batch(long n, const double *e, const double *de, const it2_params *p,
                   double *u, double *y_l, double *y_r) {
    for (long i = 0; i < n; ++i) {
        double out[3];
        it2_flc(e[i], de[i], p, out);
        u[i] = out[0];
        y_l[i] = out[1];
        y_r[i] = out[2];
    }
}
