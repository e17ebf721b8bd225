#include "particle.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

double gpm_median(double *v, int n)
{
    if (n <= 0) return NAN;
    qsort(v, (size_t)n, sizeof *v, gpm_cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int gpm_nearest_init(gpm_nearest_t *s, const double *X, int n, int q)
{
    memset(s, 0, sizeof *s);
    if (n < 1 || q < 1) return gpm_error(GPM_EUSAGE, "nearest: %d points of %d dims", n, q);
    for (size_t i = 0; i < (size_t)n * (size_t)q; i++)
        if (!isfinite(X[i])) return gpm_error(GPM_EUSAGE, "nearest: point %zu is not finite", i / (size_t)q + 1);
    gpm_keyed_t *k = gpm_malloc((size_t)n, sizeof *k);
    s->order = gpm_malloc((size_t)n, sizeof *s->order);
    s->Xs = gpm_malloc((size_t)n * (size_t)q, sizeof *s->Xs);
    if (!k || !s->order || !s->Xs) {
        free(k);
        gpm_nearest_destroy(s);
        return GPM_ENOMEM;
    }
    /* sort along the coordinate of the widest spread: its slab around a query holds the fewest rows */
    double wide = -1;
    for (int c = 0; c < q; c++) {
        double m = 0, v = 0;
        for (int i = 0; i < n; i++) m += X[(size_t)i * (size_t)q + (size_t)c] / n;
        for (int i = 0; i < n; i++) v += (X[(size_t)i * (size_t)q + (size_t)c] - m) * (X[(size_t)i * (size_t)q + (size_t)c] - m);
        if (v > wide) wide = v, s->axis = c;
    }
    for (int i = 0; i < n; i++) k[i] = (gpm_keyed_t){X[(size_t)i * (size_t)q + (size_t)s->axis], i};
    qsort(k, (size_t)n, sizeof *k, gpm_cmp_keyed);
    for (int j = 0; j < n; j++) {
        s->order[j] = k[j].idx;
        memcpy(s->Xs + (size_t)j * (size_t)q, X + (size_t)k[j].idx * (size_t)q, (size_t)q * sizeof *X);
    }
    free(k);
    s->n = n;
    s->q = q;
    return 0;
}

void gpm_nearest_destroy(gpm_nearest_t *s)
{
    free(s->order);
    free(s->Xs);
    memset(s, 0, sizeof *s);
}

static inline void nearest_try(const double *xi, int q, const double *x, int i, double *bd, int *best)
{
    double d2 = 0;
    for (int k = 0; k < q; k++) {
        double d = xi[k] - x[k];
        d2 += d * d;
    }
    if (d2 < *bd || (d2 == *bd && i < *best)) {
        *bd = d2;
        *best = i;
    }
}

int gpm_nearest_row(const gpm_nearest_t *s, const double *x)
{
    const int n = s->n, q = s->q;
    const double *Xs = s->Xs;
    const int a = s->axis;
    int best = 0, lo = 0, hi = n;
    double bd = INFINITY;
    while (lo < hi) { /* the first sorted place whose coordinate is not below the query's */
        int mid = lo + (hi - lo) / 2;
        if (Xs[(size_t)mid * (size_t)q + (size_t)a] < x[a]) lo = mid + 1;
        else hi = mid;
    }
    /* the sort coordinate's square alone is a lower bound of the summed squares (the sum only
     * adds non-negative terms): each side's scan stops at its first row beyond the best so far
     * (which side goes first only changes how soon; tight loops, no alternating branch) */
    for (int j = lo; j < n; j++) {
        double d0 = Xs[(size_t)j * (size_t)q + (size_t)a] - x[a];
        if (d0 * d0 > bd) break;
        nearest_try(Xs + (size_t)j * (size_t)q, q, x, s->order[j], &bd, &best);
    }
    for (int j = lo - 1; j >= 0; j--) {
        double d0 = x[a] - Xs[(size_t)j * (size_t)q + (size_t)a];
        if (d0 * d0 > bd) break;
        nearest_try(Xs + (size_t)j * (size_t)q, q, x, s->order[j], &bd, &best);
    }
    return best;
}

int gpm_median_nn_distance(const gpm_mat_t *X, double *out)
{
    int n = X->rows, d = X->cols, m = 0;
    *out = 0.0;
    if (n < 2) return 0;
    double *nn = gpm_malloc((size_t)n, sizeof *nn), ms = 0;
    if (!nn) return GPM_ENOMEM;
    for (int i = 0; i < n; i++)
        for (int c = 0; c < d; c++) ms += GPM_AT(X, i, c) * GPM_AT(X, i, c) / n;
    double tiny = 1e-20 * (ms > 0 ? ms : 1);
    for (int i = 0; i < n; i++) {
        double best = INFINITY;
        for (int j = 0; j < n; j++) {
            if (j == i) continue;
            double s = 0;
            for (int c = 0; c < d; c++) {
                double e = GPM_AT(X, i, c) - GPM_AT(X, j, c);
                s += e * e;
            }
            if (s > tiny && s < best) best = s;
        }
        if (isfinite(best)) nn[m++] = sqrt(best);
    }
    *out = m ? gpm_median(nn, m) : 0.0;
    free(nn);
    return 0;
}

int gpm_particle_normalise(double *w, int n, double *ess)
{
    if (n < 1) return gpm_error(GPM_EUSAGE, "particles: need at least one, found %d", n);
    double mx = -INFINITY;
    for (int i = 0; i < n; i++) {
        if (isnan(w[i]) || w[i] == INFINITY) return gpm_error(GPM_ENUM, "particles: log weight %d is %g", i + 1, w[i]);
        if (w[i] > mx) mx = w[i];
    }
    if (mx == -INFINITY) return gpm_error(GPM_ENUM, "particles: every weight is zero");
    double s = 0.0;
    for (int i = 0; i < n; i++) s += (w[i] = exp(w[i] - mx));
    double s2 = 0.0;
    for (int i = 0; i < n; i++) {
        w[i] /= s;
        s2 += w[i] * w[i];
    }
    if (ess) *ess = 1.0 / s2;
    return 0;
}

double gpm_particle_log_mean_exp(const double *lw, int n)
{
    double mx = -INFINITY, s = 0.0;
    for (int i = 0; i < n; i++)
        if (lw[i] > mx) mx = lw[i];
    if (!isfinite(mx)) return mx;
    for (int i = 0; i < n; i++) s += exp(lw[i] - mx);
    return mx + log(s / n);
}

void gpm_particle_systematic(const double *w, int n, int m, double u, int *idx)
{
    double c = w[0];
    int i = 0;
    for (int k = 0; k < m; k++) {
        double t = (k + u) / m;
        /* intervals are half-open, [c_{i-1}, c_i), so a weight of exactly j/m gets j draws; the
         * last particle takes the rounding slack of the cumulative sum */
        while (t >= c && i < n - 1) c += w[++i];
        int j = i;
        while (j > 0 && w[j] == 0.0) j--; /* that slack never lands on a weight of zero */
        idx[k] = j;
    }
}

void gpm_particle_mean(const double *X, int n, int q, const double *w, double *mean)
{
    for (int c = 0; c < q; c++) mean[c] = 0.0;
    for (int i = 0; i < n; i++)
        for (int c = 0; c < q; c++) mean[c] += w[i] * X[(size_t)i * (size_t)q + (size_t)c];
}

int gpm_particle_pick(const double *alpha, int L, double u)
{
    double c = 0.0;
    for (int l = 0; l < L - 1; l++)
        if (u < (c += alpha[l])) return l;
    return L - 1;
}

int gpm_particle_mixture_update(int n, int q, const double *w, const double *d2, const double *base, int L,
                                const double *lev, double min_share, double *alpha)
{
    if (n < 1 || q < 1 || L < 1 || L > GPM_PARTICLE_MAXLEV || !(min_share >= 0) || min_share * L >= 1)
        return gpm_error(GPM_EUSAGE, "particles: mixture of %d levels over %d particles in %d dims, floor %g", L, n, q, min_share);
    double acc[GPM_PARTICLE_MAXLEV] = {0}, lp[GPM_PARTICLE_MAXLEV];
    for (int i = 0; i < n; i++) {
        if (w[i] == 0.0) continue;
        /* the posterior of each level given the particle's move, by log-sum-exp: a move of many
         * spacings is one the narrow levels give a density that underflows */
        double mx = -INFINITY;
        for (int l = 0; l < L; l++) {
            double s2 = base[i] + lev[l];
            if (!(s2 > 0) || !(alpha[l] > 0)) {
                lp[l] = -INFINITY;
                continue;
            }
            lp[l] = log(alpha[l]) - 0.5 * q * log(s2) - 0.5 * d2[i] / s2;
            if (lp[l] > mx) mx = lp[l];
        }
        if (!isfinite(mx)) return gpm_error(GPM_ENUM, "particles: particle %d has no level that could have moved it", i + 1);
        double s = 0.0;
        for (int l = 0; l < L; l++) s += (lp[l] = exp(lp[l] - mx));
        for (int l = 0; l < L; l++) acc[l] += w[i] * lp[l] / s;
    }
    double tot = 0.0;
    for (int l = 0; l < L; l++) tot += acc[l];
    if (!(tot > 0)) return gpm_error(GPM_ENUM, "particles: the weights sum to %g", tot);
    for (int l = 0; l < L; l++) alpha[l] = min_share + (1.0 - L * min_share) * acc[l] / tot;
    return 0;
}
