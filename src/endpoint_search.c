/* endpoint_search.c: local minima of the eq. (1) transition cost, thinned per action pair. */
#include "endpoint_search.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void gpm_endpoints_opts_init(gpm_endpoints_opts_t *opt)
{
    memset(opt, 0, sizeof(*opt));
    opt->min_separation = 10;
    opt->max_per_pair = 10;
    opt->max_cells = 100000000;
}

int gpm_endpoints_opts_check(const gpm_endpoints_opts_t *opt)
{
    if (opt->min_separation < 0)
        return gpm_error(GPM_EUSAGE, "endpoints: min_separation %d, expected >= 0", opt->min_separation);
    if (opt->max_per_pair < 0)
        return gpm_error(GPM_EUSAGE, "endpoints: max_per_pair %d, expected >= 0 (0 = no cap)",
                         opt->max_per_pair);
    if (opt->max_cells == 0) return gpm_error(GPM_EUSAGE, "endpoints: max_cells is 0");
    if (opt->loop_gap < 0) return gpm_error(GPM_EUSAGE, "endpoints: loop_gap %d, expected >= 0", opt->loop_gap);
    if (opt->support_ends != 0 && opt->support_ends != 1)
        return gpm_error(GPM_EUSAGE, "endpoints: support_ends %d, expected 0 or 1", opt->support_ends);
    return 0;
}

static double row_norm(const gpm_mat_t *m, int r)
{
    double s = 0;
    for (int d = 0; d < m->cols; d++) s += GPM_AT(m, r, d) * GPM_AT(m, r, d);
    return sqrt(s);
}

int gpm_endpoints_means(const gpm_mat_t *X, const gpm_mat_t *V, double *mu_x, double *mu_v)
{
    if (X->rows != V->rows || X->cols != V->cols)
        return gpm_error(GPM_EUSAGE, "endpoints: X is %d x %d but V is %d x %d", X->rows, X->cols,
                         V->rows, V->cols);
    double sx = 0, sv = 0;
    for (int r = 0; r < X->rows; r++) {
        sx += row_norm(X, r);
        sv += row_norm(V, r);
    }
    if (mu_x) *mu_x = X->rows ? sx / X->rows : 0;
    if (mu_v) *mu_v = X->rows ? sv / X->rows : 0;
    return 0;
}

typedef struct {
    gpm_endpoint_t e;
    int sa, sb; /* sequences of frame_i and frame_j */
} cand_t;

static int cmp_cand(const void *pa, const void *pb)
{
    const gpm_endpoint_t *a = &((const cand_t *)pa)->e, *b = &((const cand_t *)pb)->e;
    if (a->action_a != b->action_a) return a->action_a < b->action_a ? -1 : 1;
    if (a->action_b != b->action_b) return a->action_b < b->action_b ? -1 : 1;
    /* loops are thinned and capped per sequence: each clip gets its own */
    const cand_t *ca = pa, *cb = pb;
    if (a->action_a == a->action_b && ca->sa != cb->sa) return ca->sa < cb->sa ? -1 : 1;
    if (a->cost != b->cost) return a->cost < b->cost ? -1 : 1;
    if (a->frame_i != b->frame_i) return a->frame_i < b->frame_i ? -1 : 1;
    return (a->frame_j > b->frame_j) - (a->frame_j < b->frame_j);
}

static int push_cand(cand_t **c, size_t *n, size_t *cap, cand_t v)
{
    if (*n == *cap) {
        size_t nc = *cap ? 2 * *cap : 256;
        cand_t *t = gpm_realloc(*c, nc, sizeof(cand_t));
        if (!t) return GPM_ENOMEM;
        *c = t;
        *cap = nc;
    }
    (*c)[(*n)++] = v;
    return 0;
}

/* Row-major copy so the inner distance loops walk contiguous memory. */
static double *row_major(const gpm_mat_t *m)
{
    double *r = gpm_malloc((size_t)m->rows * (size_t)m->cols + 1, sizeof(double));
    if (!r) return NULL;
    for (int i = 0; i < m->rows; i++)
        for (int d = 0; d < m->cols; d++) r[(size_t)i * (size_t)m->cols + (size_t)d] = GPM_AT(m, i, d);
    return r;
}

static double dist_rows(const double *a, const double *b, int q)
{
    double s = 0;
    for (int d = 0; d < q; d++) s += (a[d] - b[d]) * (a[d] - b[d]);
    return sqrt(s);
}

static int check_input(const gpm_mat_t *X, const gpm_mat_t *V, const int *action,
                       const int *seq_begin, int n_seq)
{
    if (X->rows != V->rows || X->cols != V->cols)
        return gpm_error(GPM_EUSAGE, "endpoints: X is %d x %d but V is %d x %d", X->rows, X->cols,
                         V->rows, V->cols);
    if (X->cols < 1) return gpm_error(GPM_EUSAGE, "endpoints: latent dimension is 0");
    if (n_seq < 0) return gpm_error(GPM_EUSAGE, "endpoints: negative sequence count %d", n_seq);
    if (seq_begin[0] != 0 || seq_begin[n_seq] != X->rows)
        return gpm_error(GPM_EUSAGE, "endpoints: sequence bounds run %d..%d, expected 0..%d",
                         seq_begin[0], seq_begin[n_seq], X->rows);
    for (int s = 0; s < n_seq; s++) {
        if (seq_begin[s + 1] <= seq_begin[s])
            return gpm_error(GPM_EUSAGE, "endpoints: sequence %d is empty or reversed (%d..%d)", s,
                             seq_begin[s], seq_begin[s + 1]);
        for (int r = seq_begin[s] + 1; r < seq_begin[s + 1]; r++)
            if (action[r] != action[seq_begin[s]])
                return gpm_error(GPM_EDATA, "endpoints: sequence %d mixes actions %d (row %d) and %d (row %d)",
                                 s, action[seq_begin[s]], seq_begin[s], action[r], r);
    }
    if (!gpm_mat_all_finite(X) || !gpm_mat_all_finite(V))
        return gpm_error(GPM_EDATA, "endpoints: latent points or velocities not finite");
    return 0;
}

int gpm_endpoints_find(const gpm_mat_t *X, const gpm_mat_t *V, const int *action,
                       const int *seq_begin, int n_seq, const gpm_endpoints_opts_t *opt,
                       gpm_endpoint_t **out, size_t *n_out)
{
    return gpm_endpoints_find_in(X, V, action, seq_begin, n_seq, NULL, opt, out, n_out);
}

int gpm_endpoints_find_in(const gpm_mat_t *X, const gpm_mat_t *V, const int *action, const int *seq_begin,
                          int n_seq, const unsigned char *allowed, const gpm_endpoints_opts_t *opt,
                          gpm_endpoint_t **out, size_t *n_out)
{
    int rc;
    double mu_x, mu_v;
    *out = NULL;
    *n_out = 0;
    if ((rc = gpm_endpoints_opts_check(opt)) < 0) return rc;
    if ((rc = check_input(X, V, action, seq_begin, n_seq)) < 0) return rc;
    if ((rc = gpm_endpoints_means(X, V, &mu_x, &mu_v)) < 0) return rc;
    if (!(mu_x > 0) || !(mu_v > 0))
        return gpm_error(GPM_EDATA, "endpoints: mean norm of %s is zero, the cost is undefined",
                         mu_x > 0 ? "velocities" : "latent points");

    const int q = X->cols;
    double *x = row_major(X), *v = row_major(V), *grid = NULL;
    cand_t *c = NULL;
    size_t nc = 0, cap = 0, grid_cap = 0;
    gpm_endpoint_t *res = NULL;
    rc = GPM_ENOMEM;
    if (!x || !v) goto fail;

    for (int s = 0; s < n_seq; s++)
        for (int t = opt->loop_gap > 0 ? s : s + 1; t < n_seq; t++) {
            int r0 = seq_begin[s], c0 = seq_begin[t];
            int nr = seq_begin[s + 1] - r0, ncol = seq_begin[t + 1] - c0;
            const int loop = s == t; /* a sequence with itself: loops only */
            if (action[r0] == action[c0] && !loop) continue;
            size_t cells = (size_t)nr * (size_t)ncol;
            if (cells > opt->max_cells) {
                rc = gpm_error(GPM_ENOMEM, "endpoints: sequences %d and %d make a %d x %d grid, over "
                               "max_cells %zu", s, t, nr, ncol, opt->max_cells);
                goto fail;
            }
            if (cells > grid_cap) {
                free(grid);
                grid_cap = cells;
                if (!(grid = gpm_malloc(cells, sizeof(double)))) {
                    rc = GPM_ENOMEM;
                    goto fail;
                }
            }
            for (int i = 0; i < nr; i++)
                for (int j = 0; j < ncol; j++) {
                    size_t a = (size_t)(r0 + i) * (size_t)q, b = (size_t)(c0 + j) * (size_t)q;
                    grid[(size_t)i * (size_t)ncol + (size_t)j] =
                        (allowed && !(allowed[r0 + i] && allowed[c0 + j])) ||
                                (loop && (i - j < opt->loop_gap || 3 * i < 2 * nr || 3 * j >= nr))
                            ? INFINITY
                            : dist_rows(x + a, x + b, q) / mu_x + dist_rows(v + a, v + b, q) / mu_v;
                }
            size_t nc0 = nc;
            int bi = -1, bj = -1;
            for (int i = 0; i < nr; i++)
                for (int j = 0; j < ncol; j++) {
                    double g = grid[(size_t)i * (size_t)ncol + (size_t)j];
                    if (loop && isfinite(g) && (bi < 0 || g < grid[(size_t)bi * (size_t)ncol + (size_t)bj])) bi = i, bj = j;
                    int is_min = isfinite(g);
                    for (int di = -1; di <= 1 && is_min; di++)
                        for (int dj = -1; dj <= 1; dj++) {
                            int ii = i + di, jj = j + dj;
                            if ((di == 0 && dj == 0) || ii < 0 || jj < 0 || ii >= nr || jj >= ncol)
                                continue;
                            double h = grid[(size_t)ii * (size_t)ncol + (size_t)jj];
                            if (h < g || (loop && !isfinite(h))) {
                                is_min = 0;
                                break;
                            }
                        }
                    if (!is_min) continue;
                    cand_t fw = {{action[r0], r0 + i, action[c0], c0 + j, g}, s, t};
                    cand_t bw = {{action[c0], c0 + j, action[r0], r0 + i, g}, t, s};
                    if ((rc = push_cand(&c, &nc, &cap, fw)) < 0) goto fail;
                    if (!loop && (rc = push_cand(&c, &nc, &cap, bw)) < 0) goto fail;
                }
            /* a short clip's loop region may hold no minimum inside it: its cheapest cell then, so
             * every clip with room for a loop has one (compose judges whether it plays) */
            if (loop && nc == nc0 && bi >= 0) {
                cand_t fw = {{action[r0], r0 + bi, action[c0], c0 + bj, grid[(size_t)bi * (size_t)ncol + (size_t)bj]},
                             s, t};
                if ((rc = push_cand(&c, &nc, &cap, fw)) < 0) goto fail;
            }
        }
    if (nc) qsort(c, nc, sizeof(cand_t), cmp_cand);

    /* greedy suppression inside each ordered action pair; kept entries are compacted to the front
     * of c as we go, so the kept set of the current group is c[g0 .. nk) */
    size_t nk = 0;
    for (size_t k = 0; k < nc;) {
        size_t g0 = nk, end = k;
        while (end < nc && c[end].e.action_a == c[k].e.action_a && c[end].e.action_b == c[k].e.action_b &&
               (c[k].e.action_a != c[k].e.action_b || c[end].sa == c[k].sa))
            end++;
        for (; k < end; k++) {
            if (opt->max_per_pair > 0 && nk - g0 >= (size_t)opt->max_per_pair) continue;
            int keep = 1;
            for (size_t m = g0; m < nk && keep; m++)
                if (c[m].sa == c[k].sa && c[m].sb == c[k].sb &&
                    abs(c[m].e.frame_i - c[k].e.frame_i) < opt->min_separation &&
                    abs(c[m].e.frame_j - c[k].e.frame_j) < opt->min_separation)
                    keep = 0;
            if (keep) c[nk++] = c[k];
        }
    }
    res = gpm_malloc(nk ? nk : 1, sizeof(gpm_endpoint_t));
    if (!res) {
        rc = GPM_ENOMEM;
        goto fail;
    }
    for (size_t k = 0; k < nk; k++) res[k] = c[k].e;
    free(x);
    free(v);
    free(grid);
    free(c);
    *out = res;
    *n_out = nk;
    return 0;
fail:
    free(x);
    free(v);
    free(grid);
    free(c);
    return rc;
}
