/* embed.c: Isomap with zero-length constraint edges (see embed.h). */
#include "embed.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>
#include <lapacke.h>

#include "graph.h"

/* Squared Euclidean distances between the rows of Y into S (N x N, full), from the Gram matrix. */
static void row_sqdist(const gpm_mat_t *Y, double *S)
{
    size_t N = (size_t)Y->rows;
    cblas_dsyrk(CblasColMajor, CblasLower, CblasNoTrans, (int)N, Y->cols, 1.0, Y->data, Y->ld, 0.0, S, (int)N);
    for (size_t j = 0; j < N; j++)
        for (size_t i = j + 1; i < N; i++) {
            double d = S[i + i * N] + S[j + j * N] - 2.0 * S[i + j * N];
            S[i + j * N] = d > 0.0 ? d : 0.0;
        }
    for (size_t j = 0; j < N; j++) {
        S[j + j * N] = 0.0;
        for (size_t i = 0; i < j; i++) S[i + j * N] = S[j + i * N];
    }
}

static int find_root(int *parent, int i)
{
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
}

/* The symmetric k-nearest-neighbour graph (ties to the lower row), the pairs at length 0, and,
 * when that leaves several components (clips no pair and no near pose links, e.g. a second jump
 * clip), the shortest pose-space edge from the component of row 0 to the rest, repeated until
 * one component remains: each unlinked clip then hangs off its nearest pose rather than failing. */
static int neighbour_graph(const double *S, int N, int k, int npairs, const int (*pairs)[2], gpm_graph_t **g)
{
    size_t ne = 0, cap = (size_t)2 * (size_t)N * (size_t)k + 2 * (size_t)npairs + 2 * (size_t)N;
    gpm_edge_t *e = gpm_malloc(cap, sizeof *e);
    int *best = gpm_malloc((size_t)k, sizeof *best), *parent = gpm_malloc((size_t)N, sizeof *parent);
    if (!e || !best || !parent) {
        free(e);
        free(best);
        free(parent);
        return GPM_ENOMEM;
    }
    for (int i = 0; i < N; i++) {
        const double *si = S + (size_t)i * (size_t)N;
        int nb = 0;
        for (int j = 0; j < N; j++) {
            if (j == i) continue;
            /* insertion into the sorted k best; a later equal distance never displaces */
            int p = nb < k ? nb : k;
            if (p == k && !(si[j] < si[best[k - 1]])) continue;
            while (p > 0 && si[j] < si[best[p - 1]]) {
                if (p < k) best[p] = best[p - 1];
                p--;
            }
            if (p < k) best[p] = j;
            if (nb < k) nb++;
        }
        for (int t = 0; t < nb; t++) {
            double w = sqrt(si[best[t]]);
            e[ne++] = (gpm_edge_t){i, best[t], w};
            e[ne++] = (gpm_edge_t){best[t], i, w};
        }
    }
    for (int p = 0; p < npairs; p++) {
        e[ne++] = (gpm_edge_t){pairs[p][0], pairs[p][1], 0.0};
        e[ne++] = (gpm_edge_t){pairs[p][1], pairs[p][0], 0.0};
    }
    for (int i = 0; i < N; i++) parent[i] = i;
    for (size_t t = 0; t < ne; t++) parent[find_root(parent, e[t].from)] = find_root(parent, e[t].to);
    for (;;) {
        int r0 = find_root(parent, 0), bi = -1, bj = -1;
        double bd = INFINITY;
        for (int i = 0; i < N; i++) {
            if (find_root(parent, i) != r0) continue;
            for (int j = 0; j < N; j++)
                if (find_root(parent, j) != r0 && S[(size_t)i * (size_t)N + (size_t)j] < bd) {
                    bd = S[(size_t)i * (size_t)N + (size_t)j];
                    bi = i;
                    bj = j;
                }
        }
        if (bi < 0) break;
        e[ne++] = (gpm_edge_t){bi, bj, sqrt(bd)};
        e[ne++] = (gpm_edge_t){bj, bi, sqrt(bd)};
        parent[find_root(parent, bj)] = r0;
    }
    int rc = gpm_graph_init(g, N, e, ne);
    free(e);
    free(best);
    free(parent);
    return rc;
}

int gpm_embed_isomap(const gpm_mat_t *Y, int k, int npairs, const int (*pairs)[2], gpm_mat_t *X)
{
    int N = Y->rows, q = X->cols, rc = 0;
    if (X->rows != N || q < 1 || q >= N)
        return gpm_error(GPM_EUSAGE, "Isomap: %d rows into %d x %d coordinates", N, X->rows, q);
    if (k < 1 || k >= N) return gpm_error(GPM_EUSAGE, "Isomap: %d neighbours of %d rows", k, N);
    if (npairs < 0 || (npairs > 0 && !pairs)) return gpm_error(GPM_EUSAGE, "Isomap: bad pair list");
    for (int p = 0; p < npairs; p++)
        if (pairs[p][0] < 0 || pairs[p][0] >= N || pairs[p][1] < 0 || pairs[p][1] >= N)
            return gpm_error(GPM_EUSAGE, "Isomap: pair %d (%d, %d) outside [0, %d)", p + 1, pairs[p][0], pairs[p][1], N);
    size_t NN = (size_t)N * (size_t)N;
    double *S = gpm_malloc(NN, sizeof *S), *G = gpm_malloc(NN, sizeof *G);
    double *mean = gpm_malloc((size_t)N, sizeof *mean), *ev = gpm_malloc((size_t)N, sizeof *ev);
    int *prev = gpm_malloc((size_t)N, sizeof *prev);
    lapack_int *isuppz = gpm_malloc((size_t)2 * (size_t)q, sizeof *isuppz);
    gpm_graph_t *g = NULL;
    if (!S || !G || !mean || !ev || !prev || !isuppz) {
        rc = GPM_ENOMEM;
        goto done;
    }
    row_sqdist(Y, S);
    if ((rc = neighbour_graph(S, N, k, npairs, pairs, &g)) < 0) goto done;
    for (int i = 0; i < N; i++) {
        double *gi = G + (size_t)i * (size_t)N;
        if ((rc = gpm_graph_dijkstra(g, i, NULL, 0, gi, prev)) < 0) goto done;
        for (int j = 0; j < N; j++)
            if (!isfinite(gi[j])) {
                rc = gpm_error(GPM_ENUM, "Isomap: row %d cannot reach row %d (a non-finite pose distance?)", i, j);
                goto done;
            }
    }
    /* B = -1/2 J (G o G) J with G symmetrised (the two directions of a path sum in different
     * orders), in S's lower triangle. */
    double tot = 0.0;
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++) {
            double v = 0.5 * (G[(size_t)j * N + i] + G[(size_t)i * N + j]);
            S[(size_t)j * N + i] = v * v;
        }
    for (int i = 0; i < N; i++) {
        double s = 0.0;
        for (int j = 0; j < N; j++) s += S[(size_t)j * N + i];
        mean[i] = s / N;
        tot += s;
    }
    tot /= (double)N * (double)N;
    for (int j = 0; j < N; j++)
        for (int i = j; i < N; i++) S[(size_t)j * N + i] = -0.5 * (S[(size_t)j * N + i] - mean[i] - mean[j] + tot);
    lapack_int nfound = 0;
    lapack_int info = LAPACKE_dsyevr(LAPACK_COL_MAJOR, 'V', 'I', 'L', N, S, N, 0.0, 0.0, N - q + 1, N, 0.0, &nfound, ev,
                                     G, N, isuppz);
    if (info != 0 || nfound != q) {
        rc = gpm_error(GPM_ENUM, "Isomap: eigen solver failed (dsyevr info=%d, %d of %d found)", (int)info, (int)nfound, q);
        goto done;
    }
    double var = 0.0;
    for (int c = 0; c < q; c++) {
        int src = q - 1 - c; /* eigenvalues ascend */
        if (!(ev[src] > 0.0)) {
            rc = gpm_error(GPM_ENUM, "Isomap: eigenvalue %d is %g; the geodesic distances span fewer than %d dimensions",
                           c + 1, ev[src], q);
            goto done;
        }
        const double *u = G + (size_t)src * (size_t)N;
        int imax = 0;
        for (int i = 1; i < N; i++)
            if (fabs(u[i]) > fabs(u[imax])) imax = i;
        double sc = (u[imax] < 0.0 ? -1.0 : 1.0) * sqrt(ev[src]);
        for (int i = 0; i < N; i++) GPM_AT(X, i, c) = sc * u[i];
        var += ev[src];
    }
    /* the eigenvectors are orthogonal to the constant, so X is centred; variance q in total */
    double sc = sqrt(q * (N - 1.0) / var);
    for (int c = 0; c < q; c++)
        for (int i = 0; i < N; i++) GPM_AT(X, i, c) *= sc;
done:
    gpm_graph_destroy(g);
    free(S);
    free(G);
    free(mean);
    free(ev);
    free(prev);
    free(isuppz);
    return rc;
}
