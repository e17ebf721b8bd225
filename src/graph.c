/* graph.c: CSR graph + Dijkstra, and the GPMGM latent motion graph (see graph.h). */
#include "graph.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct gpm_graph {
    int n;
    size_t m;
    size_t *off; /* n + 1 */
    int *to;     /* m */
    double *w;   /* m */
};

static int cmp_edge(const void *pa, const void *pb)
{
    const gpm_edge_t *a = pa, *b = pb;
    if (a->from != b->from) return a->from < b->from ? -1 : 1;
    if (a->to != b->to) return a->to < b->to ? -1 : 1;
    if (a->w != b->w) return a->w < b->w ? -1 : 1;
    return 0;
}

int gpm_graph_init(gpm_graph_t **g, int n_nodes, const gpm_edge_t *edges, size_t n_edges)
{
    *g = NULL;
    if (n_nodes < 0) return gpm_error(GPM_EUSAGE, "graph: negative node count %d", n_nodes);
    for (size_t e = 0; e < n_edges; e++) {
        if (edges[e].from < 0 || edges[e].from >= n_nodes || edges[e].to < 0 ||
            edges[e].to >= n_nodes)
            return gpm_error(GPM_EUSAGE, "graph: edge %zu (%d -> %d) has a node outside [0, %d)", e,
                             edges[e].from, edges[e].to, n_nodes);
        if (!isfinite(edges[e].w) || edges[e].w < 0)
            return gpm_error(GPM_EUSAGE, "graph: edge %zu (%d -> %d) weight %g, expected finite >= 0",
                             e, edges[e].from, edges[e].to, edges[e].w);
    }
    gpm_graph_t *h = gpm_calloc(1, sizeof(*h));
    gpm_edge_t *tmp = NULL;
    if (!h) return GPM_ENOMEM;
    h->n = n_nodes;
    h->m = n_edges;
    h->off = gpm_calloc((size_t)n_nodes + 1, sizeof(size_t));
    h->to = gpm_malloc(n_edges ? n_edges : 1, sizeof(int));
    h->w = gpm_malloc(n_edges ? n_edges : 1, sizeof(double));
    tmp = gpm_malloc(n_edges ? n_edges : 1, sizeof(gpm_edge_t));
    if (!h->off || !h->to || !h->w || !tmp) goto fail;
    if (n_edges) memcpy(tmp, edges, n_edges * sizeof(gpm_edge_t));
    qsort(tmp, n_edges, sizeof(gpm_edge_t), cmp_edge);
    for (size_t e = 0; e < n_edges; e++) {
        h->off[tmp[e].from + 1]++;
        h->to[e] = tmp[e].to;
        h->w[e] = tmp[e].w;
    }
    for (int u = 0; u < n_nodes; u++) h->off[u + 1] += h->off[u];
    free(tmp);
    *g = h;
    return 0;
fail:
    free(tmp);
    gpm_graph_destroy(h);
    return GPM_ENOMEM;
}

void gpm_graph_destroy(gpm_graph_t *g)
{
    if (!g) return;
    free(g->off);
    free(g->to);
    free(g->w);
    free(g);
}

int gpm_graph_n_nodes(const gpm_graph_t *g) { return g->n; }
size_t gpm_graph_n_edges(const gpm_graph_t *g) { return g->m; }

/* Binary min-heap of (distance, node) with lazy deletion: a node may be pushed once per
 * improvement, stale entries are skipped when popped. Simpler than decrease-key and the bound
 * (one entry per edge) is fine here. */
typedef struct {
    double d;
    int v;
} heap_ent_t;

typedef struct {
    heap_ent_t *a;
    size_t n, cap;
} heap_t;

static int heap_less(const heap_ent_t *x, const heap_ent_t *y)
{
    return x->d < y->d || (x->d == y->d && x->v < y->v);
}

static int heap_push(heap_t *h, double d, int v)
{
    if (h->n == h->cap) {
        size_t cap = h->cap ? 2 * h->cap : 64;
        heap_ent_t *a = gpm_realloc(h->a, cap, sizeof(heap_ent_t));
        if (!a) return GPM_ENOMEM;
        h->a = a;
        h->cap = cap;
    }
    size_t i = h->n++;
    heap_ent_t e = {d, v};
    while (i > 0) {
        size_t p = (i - 1) / 2;
        if (!heap_less(&e, &h->a[p])) break;
        h->a[i] = h->a[p];
        i = p;
    }
    h->a[i] = e;
    return 0;
}

static heap_ent_t heap_pop(heap_t *h)
{
    heap_ent_t top = h->a[0], last = h->a[--h->n];
    size_t i = 0;
    for (;;) {
        size_t c = 2 * i + 1;
        if (c >= h->n) break;
        if (c + 1 < h->n && heap_less(&h->a[c + 1], &h->a[c])) c++;
        if (!heap_less(&h->a[c], &last)) break;
        h->a[i] = h->a[c];
        i = c;
    }
    if (h->n > 0) h->a[i] = last;
    return top;
}

int gpm_graph_dijkstra(const gpm_graph_t *g, int src, const int *targets, int n_targets,
                       double *dist, int *prev)
{
    if (src < 0 || src >= g->n)
        return gpm_error(GPM_EUSAGE, "dijkstra: source %d outside [0, %d)", src, g->n);
    if (targets && n_targets < 0)
        return gpm_error(GPM_EUSAGE, "dijkstra: negative target count %d", n_targets);
    for (int t = 0; targets && t < n_targets; t++)
        if (targets[t] < 0 || targets[t] >= g->n)
            return gpm_error(GPM_EUSAGE, "dijkstra: target %d outside [0, %d)", targets[t], g->n);
    /* state: 0 unsettled, 1 settled; bit 2 marks a target not yet settled */
    unsigned char *state = gpm_calloc(g->n ? (size_t)g->n : 1, 1);
    heap_t h = {NULL, 0, 0};
    int rc = 0, left = 0;
    if (!state) return GPM_ENOMEM;
    for (int v = 0; v < g->n; v++) {
        dist[v] = INFINITY;
        prev[v] = -1;
    }
    for (int t = 0; targets && t < n_targets; t++)
        if (!(state[targets[t]] & 2)) {
            state[targets[t]] |= 2;
            left++;
        }
    dist[src] = 0;
    if ((rc = heap_push(&h, 0, src)) < 0) goto done;
    while (h.n > 0) {
        heap_ent_t e = heap_pop(&h);
        int u = e.v;
        if ((state[u] & 1) || e.d > dist[u]) continue;
        state[u] |= 1;
        if (state[u] & 2) {
            state[u] &= (unsigned char)~2u;
            if (--left == 0 && targets) break;
        }
        for (size_t k = g->off[u]; k < g->off[u + 1]; k++) {
            int v = g->to[k];
            double nd = dist[u] + g->w[k];
            if (!(state[v] & 1) && nd < dist[v]) {
                dist[v] = nd;
                prev[v] = u;
                if ((rc = heap_push(&h, nd, v)) < 0) goto done;
            }
        }
    }
done:
    free(h.a);
    free(state);
    return rc;
}

/* Walk prev from dst back to src into a new array; returns the node count or GPM_ENOMEM. */
static int trace_path(const int *prev, int n_nodes, int src, int dst, int **out)
{
    int len = 1;
    for (int v = dst; v != src; v = prev[v]) {
        if (prev[v] < 0 || len > n_nodes) return gpm_error(GPM_ENUM, "path: broken predecessor chain");
        len++;
    }
    int *p = gpm_malloc((size_t)len, sizeof(int));
    if (!p) return GPM_ENOMEM;
    int k = len;
    for (int v = dst;; v = prev[v]) {
        p[--k] = v;
        if (v == src) break;
    }
    *out = p;
    return len;
}

int gpm_graph_shortest_paths(const gpm_graph_t *g, int src, const int *targets, int n_targets,
                             gpm_graph_path_t *paths)
{
    if (n_targets < 0) return gpm_error(GPM_EUSAGE, "shortest paths: negative target count");
    for (int t = 0; t < n_targets; t++) {
        paths[t].target = targets[t];
        paths[t].cost = INFINITY;
        paths[t].n_nodes = 0;
        paths[t].nodes = NULL;
    }
    double *dist = gpm_malloc(g->n ? (size_t)g->n : 1, sizeof(double));
    int *prev = gpm_malloc(g->n ? (size_t)g->n : 1, sizeof(int));
    int rc = GPM_ENOMEM;
    if (!dist || !prev) goto fail;
    if ((rc = gpm_graph_dijkstra(g, src, targets, n_targets, dist, prev)) < 0) goto fail;
    for (int t = 0; t < n_targets; t++) {
        if (!isfinite(dist[targets[t]])) continue;
        rc = trace_path(prev, g->n, src, targets[t], &paths[t].nodes);
        if (rc < 0) goto fail;
        paths[t].n_nodes = rc;
        paths[t].cost = dist[targets[t]];
    }
    free(dist);
    free(prev);
    return 0;
fail:
    gpm_graph_paths_free(paths, (size_t)(n_targets > 0 ? n_targets : 0));
    free(dist);
    free(prev);
    return rc;
}

void gpm_graph_paths_free(gpm_graph_path_t *paths, size_t n)
{
    if (!paths) return;
    for (size_t t = 0; t < n; t++) {
        free(paths[t].nodes);
        paths[t].nodes = NULL;
        paths[t].n_nodes = 0;
    }
}

/* ---------------------------------------------------------------------------------------------
 * Motion graph */

struct gpm_mgraph {
    int n_pts, q;
    double *x;       /* row-major n_pts x q */
    double *L;       /* 1 - exp(-sigma^2) per point */
    int n_seg;
    int *seg_from, *seg_to; /* sorted by (from, to) */
    int *seg_off;    /* n_pts + 1: segments out of p are [seg_off[p], seg_off[p+1]) */
    size_t n_junc;
    double mu_d, mu_a, mu_l;
    gpm_mgraph_opts_t opt;
    gpm_graph_t *g;  /* states: segments [0, n_seg), sources n_seg + p, sinks n_seg + n_pts + p */
    const int *group; /* borrowed during the build only: points of different groups >= 0 never link */
};

void gpm_mgraph_opts_init(gpm_mgraph_opts_t *opt)
{
    memset(opt, 0, sizeof(*opt));
    opt->k_nearest = 8;
    opt->radius = 0;
    opt->w_d = 1;
    opt->w_a = 3;
    opt->w_l = 1;
    opt->max_junctions = 50000000;
}

int gpm_mgraph_opts_check(const gpm_mgraph_opts_t *opt)
{
    if (opt->k_nearest < 0)
        return gpm_error(GPM_EUSAGE, "motion graph: k_nearest %d, expected >= 0", opt->k_nearest);
    if (opt->k_nearest == 0 && !(isfinite(opt->radius) && opt->radius > 0))
        return gpm_error(GPM_EUSAGE, "motion graph: radius %g, expected finite > 0 when k_nearest is 0",
                         opt->radius);
    if (!(isfinite(opt->w_d) && opt->w_d >= 0) || !(isfinite(opt->w_a) && opt->w_a >= 0) ||
        !(isfinite(opt->w_l) && opt->w_l >= 0))
        return gpm_error(GPM_EUSAGE, "motion graph: weights w_d=%g w_a=%g w_l=%g, expected finite >= 0",
                         opt->w_d, opt->w_a, opt->w_l);
    if (opt->w_d + opt->w_a + opt->w_l <= 0)
        return gpm_error(GPM_EUSAGE, "motion graph: all weights are zero");
    if (opt->max_junctions == 0)
        return gpm_error(GPM_EUSAGE, "motion graph: max_junctions is 0");
    return 0;
}

static double pt_dist(const gpm_mgraph_t *mg, int i, int j)
{
    const double *a = mg->x + (size_t)i * (size_t)mg->q, *b = mg->x + (size_t)j * (size_t)mg->q;
    double s = 0;
    for (int d = 0; d < mg->q; d++) s += (a[d] - b[d]) * (a[d] - b[d]);
    return sqrt(s);
}

/* Angle between directions (x_j - x_i) and (x_k - x_j) as 2 atan2(|u - w|, |u + w|) with unit
 * u, w: accurate near 0 and pi, where acos of a dot product is not. */
static double turn_angle(const gpm_mgraph_t *mg, int i, int j, int k, double d1, double d2)
{
    if (d1 <= 0 || d2 <= 0) return 0;
    const double *a = mg->x + (size_t)i * (size_t)mg->q, *b = mg->x + (size_t)j * (size_t)mg->q,
                 *c = mg->x + (size_t)k * (size_t)mg->q;
    double sm = 0, sp = 0;
    for (int d = 0; d < mg->q; d++) {
        double u = (b[d] - a[d]) / d1, w = (c[d] - b[d]) / d2;
        sm += (u - w) * (u - w);
        sp += (u + w) * (u + w);
    }
    return 2 * atan2(sqrt(sm), sqrt(sp));
}

static double scaled(double w, double mu, double v) { return mu > 0 ? (w / mu) * v : 0; }

static double junction(const gpm_mgraph_t *mg, int i, int j, int k)
{
    double d1 = pt_dist(mg, i, j), d2 = pt_dist(mg, j, k);
    double th = turn_angle(mg, i, j, k, d1, d2);
    return scaled(mg->opt.w_d, mg->mu_d, d1 + d2) + scaled(mg->opt.w_a, mg->mu_a, th) +
           scaled(mg->opt.w_l, mg->mu_l, mg->L[j]);
}

static double start_term(const gpm_mgraph_t *mg, int a, int j)
{
    return scaled(mg->opt.w_d, mg->mu_d, pt_dist(mg, a, j)) + scaled(mg->opt.w_l, mg->mu_l, mg->L[a]);
}

static double end_term(const gpm_mgraph_t *mg, int i, int b)
{
    return scaled(mg->opt.w_d, mg->mu_d, pt_dist(mg, i, b)) + scaled(mg->opt.w_l, mg->mu_l, mg->L[b]);
}

typedef struct {
    int from, to;
} pair_t;

static int cmp_pair(const void *pa, const void *pb)
{
    const pair_t *a = pa, *b = pb;
    if (a->from != b->from) return a->from < b->from ? -1 : 1;
    return (a->to > b->to) - (a->to < b->to);
}

/* Fill mg->seg_* with the sorted, de-duplicated directed segments: the neighbourhood's, plus
 * the n_extra guaranteed pairs in both directions. */
static int make_segments(gpm_mgraph_t *mg, const int *extra, size_t n_extra)
{
    int n = mg->n_pts, rc = GPM_ENOMEM;
    pair_t *pr = NULL;
    gpm_keyed_t *nb = NULL;
    size_t np = 0, cap = 0;
    if (n > 1) nb = gpm_malloc((size_t)n, sizeof(gpm_keyed_t));
    if (n > 1 && !nb) goto fail;
    for (int i = 0; i < n; i++) {
        int cnt = 0, k = mg->opt.k_nearest;
        for (int j = 0; j < n; j++) {
            if (j == i) continue;
            if (mg->group && (mg->group[i] == GPM_MGRAPH_EXTRA_ONLY || mg->group[j] == GPM_MGRAPH_EXTRA_ONLY ||
                              (mg->group[i] >= 0 && mg->group[j] >= 0 && mg->group[i] != mg->group[j])))
                continue;
            gpm_keyed_t c = {pt_dist(mg, i, j), j};
            if (k == 0) {
                if (c.key <= mg->opt.radius) nb[cnt++] = c;
                continue;
            }
            /* insertion into the sorted k best by (distance, index) */
            if (cnt == k && gpm_cmp_keyed(&c, &nb[k - 1]) >= 0) continue;
            int at = cnt < k ? cnt++ : k - 1;
            while (at > 0 && gpm_cmp_keyed(&c, &nb[at - 1]) < 0) {
                nb[at] = nb[at - 1];
                at--;
            }
            nb[at] = c;
        }
        /* both directions so a k-NN relation becomes symmetric; duplicates removed below */
        if (np + 2 * (size_t)cnt > cap) {
            size_t nc = cap ? cap : 256;
            while (nc < np + 2 * (size_t)cnt) nc *= 2;
            pair_t *t = gpm_realloc(pr, nc, sizeof(pair_t));
            if (!t) goto fail;
            pr = t;
            cap = nc;
        }
        for (int c = 0; c < cnt; c++) {
            pr[np++] = (pair_t){i, nb[c].idx};
            pr[np++] = (pair_t){nb[c].idx, i};
        }
    }
    if (n_extra) {
        if (n_extra > ((size_t)-1 / sizeof(pair_t) - np) / 2) {
            rc = gpm_error(GPM_ENOMEM, "motion graph: %zu extra segments", n_extra);
            goto fail;
        }
        pair_t *t = gpm_realloc(pr, np + 2 * n_extra, sizeof(pair_t));
        if (!t) goto fail;
        pr = t;
        for (size_t e = 0; e < n_extra; e++) {
            pr[np++] = (pair_t){extra[2 * e], extra[2 * e + 1]};
            if (!mg->opt.extra_directed) pr[np++] = (pair_t){extra[2 * e + 1], extra[2 * e]};
        }
    }
    if (np) qsort(pr, np, sizeof(pair_t), cmp_pair);
    size_t u = 0;
    for (size_t k = 0; k < np; k++)
        if (u == 0 || cmp_pair(&pr[k], &pr[u - 1]) != 0) pr[u++] = pr[k];
    if (u > (size_t)INT_MAX / 2 - (size_t)2 * (size_t)n) {
        rc = gpm_error(GPM_ENOMEM, "motion graph: %zu segments exceed the state cap", u);
        goto fail;
    }
    mg->n_seg = (int)u;
    mg->seg_from = gpm_malloc(u ? u : 1, sizeof(int));
    mg->seg_to = gpm_malloc(u ? u : 1, sizeof(int));
    mg->seg_off = gpm_calloc((size_t)n + 1, sizeof(int));
    if (!mg->seg_from || !mg->seg_to || !mg->seg_off) goto fail;
    for (size_t k = 0; k < u; k++) {
        mg->seg_from[k] = pr[k].from;
        mg->seg_to[k] = pr[k].to;
        mg->seg_off[pr[k].from + 1]++;
    }
    for (int p = 0; p < n; p++) mg->seg_off[p + 1] += mg->seg_off[p];
    rc = 0;
fail:
    free(pr);
    free(nb);
    return rc;
}

int gpm_mgraph_build(gpm_mgraph_t **out, const gpm_mat_t *X, const double *sigma2,
                     const gpm_mgraph_opts_t *opt)
{
    return gpm_mgraph_build_extra(out, X, sigma2, opt, NULL, 0, NULL);
}

int gpm_mgraph_build_extra(gpm_mgraph_t **out, const gpm_mat_t *X, const double *sigma2,
                           const gpm_mgraph_opts_t *opt, const int *extra, size_t n_extra,
                           const int *group)
{
    int rc;
    *out = NULL;
    if ((rc = gpm_mgraph_opts_check(opt)) < 0) return rc;
    if (X->rows < 0 || X->cols < 1)
        return gpm_error(GPM_EUSAGE, "motion graph: latent matrix %d x %d, expected >= 1 column",
                         X->rows, X->cols);
    if (!gpm_mat_all_finite(X)) return gpm_error(GPM_EDATA, "motion graph: latent points not finite");
    for (int p = 0; p < X->rows; p++)
        if (!isfinite(sigma2[p]) || sigma2[p] < 0)
            return gpm_error(GPM_EDATA, "motion graph: variance of point %d is %g, expected finite >= 0",
                             p, sigma2[p]);
    if (X->rows > INT_MAX / 4) return gpm_error(GPM_ENOMEM, "motion graph: %d points", X->rows);
    if (n_extra && !extra) return gpm_error(GPM_EUSAGE, "motion graph: %zu extra segments but no list", n_extra);
    for (size_t e = 0; e < n_extra; e++) {
        int a = extra[2 * e], b = extra[2 * e + 1];
        if (a < 0 || b < 0 || a >= X->rows || b >= X->rows || a == b)
            return gpm_error(GPM_EUSAGE, "motion graph: extra segment %zu (%d -> %d), expected two "
                             "distinct points in [0, %d)", e, a, b, X->rows);
    }

    gpm_mgraph_t *mg = gpm_calloc(1, sizeof(*mg));
    gpm_edge_t *ed = NULL;
    if (!mg) return GPM_ENOMEM;
    rc = GPM_ENOMEM;
    mg->n_pts = X->rows;
    mg->q = X->cols;
    mg->opt = *opt;
    mg->x = gpm_malloc((size_t)mg->n_pts * (size_t)mg->q + 1, sizeof(double));
    mg->L = gpm_malloc((size_t)mg->n_pts + 1, sizeof(double));
    if (!mg->x || !mg->L) goto fail;
    for (int p = 0; p < mg->n_pts; p++) {
        for (int d = 0; d < mg->q; d++) mg->x[(size_t)p * (size_t)mg->q + (size_t)d] = GPM_AT(X, p, d);
        mg->L[p] = -expm1(-sigma2[p]); /* 1 - exp(-s^2), accurate for small s^2 */
    }
    mg->group = group;
    rc = make_segments(mg, extra, n_extra);
    mg->group = NULL;
    if (rc < 0) goto fail;

    /* pass 1: count junctions and the means of the three terms */
    double sd = 0, sa = 0, sl = 0;
    size_t nj = 0;
    for (int s = 0; s < mg->n_seg; s++) {
        int i = mg->seg_from[s], j = mg->seg_to[s];
        double d1 = pt_dist(mg, i, j);
        for (int t = mg->seg_off[j]; t < mg->seg_off[j + 1]; t++) {
            int k = mg->seg_to[t];
            if (k == i) continue;
            double d2 = pt_dist(mg, j, k);
            sd += d1 + d2;
            sa += turn_angle(mg, i, j, k, d1, d2);
            sl += mg->L[j];
            nj++;
        }
        if (nj > opt->max_junctions) {
            rc = gpm_error(GPM_ENOMEM, "motion graph: more than %zu junctions (max_junctions); "
                           "lower k_nearest or radius", opt->max_junctions);
            goto fail;
        }
    }
    mg->n_junc = nj;
    mg->mu_d = nj ? sd / (double)nj : 0;
    mg->mu_a = nj ? sa / (double)nj : 0;
    mg->mu_l = nj ? sl / (double)nj : 0;

    /* pass 2: line-graph edges */
    size_t ne = nj + 2 * (size_t)mg->n_seg, e = 0;
    ed = gpm_malloc(ne ? ne : 1, sizeof(gpm_edge_t));
    if (!ed) {
        rc = GPM_ENOMEM;
        goto fail;
    }
    int src0 = mg->n_seg, snk0 = mg->n_seg + mg->n_pts;
    for (int s = 0; s < mg->n_seg; s++) {
        int i = mg->seg_from[s], j = mg->seg_to[s];
        for (int t = mg->seg_off[j]; t < mg->seg_off[j + 1]; t++) {
            int k = mg->seg_to[t];
            if (k == i) continue;
            ed[e++] = (gpm_edge_t){s, t, junction(mg, i, j, k)};
        }
        ed[e++] = (gpm_edge_t){src0 + i, s, start_term(mg, i, j)};
        ed[e++] = (gpm_edge_t){s, snk0 + j, end_term(mg, i, j)};
    }
    rc = gpm_graph_init(&mg->g, mg->n_seg + 2 * mg->n_pts, ed, e);
    if (rc < 0) goto fail;
    free(ed);
    *out = mg;
    return 0;
fail:
    free(ed);
    gpm_mgraph_destroy(mg);
    return rc;
}

void gpm_mgraph_destroy(gpm_mgraph_t *mg)
{
    if (!mg) return;
    gpm_graph_destroy(mg->g);
    free(mg->x);
    free(mg->L);
    free(mg->seg_from);
    free(mg->seg_to);
    free(mg->seg_off);
    free(mg);
}

int gpm_mgraph_n_segments(const gpm_mgraph_t *mg) { return mg->n_seg; }
size_t gpm_mgraph_n_junctions(const gpm_mgraph_t *mg) { return mg->n_junc; }

void gpm_mgraph_means(const gpm_mgraph_t *mg, double *mu_d, double *mu_a, double *mu_l)
{
    if (mu_d) *mu_d = mg->mu_d;
    if (mu_a) *mu_a = mg->mu_a;
    if (mu_l) *mu_l = mg->mu_l;
}

int gpm_mgraph_junction_cost(const gpm_mgraph_t *mg, int i, int j, int k, double *cost)
{
    if (i < 0 || j < 0 || k < 0 || i >= mg->n_pts || j >= mg->n_pts || k >= mg->n_pts)
        return gpm_error(GPM_EUSAGE, "junction %d -> %d -> %d: index outside [0, %d)", i, j, k,
                         mg->n_pts);
    if (k == i) return gpm_error(GPM_EUSAGE, "junction %d -> %d -> %d is a U-turn", i, j, k);
    *cost = junction(mg, i, j, k);
    return 0;
}

int gpm_mgraph_path_cost(const gpm_mgraph_t *mg, const int *nodes, int n, double *cost)
{
    if (n < 2) return gpm_error(GPM_EUSAGE, "path cost: %d points, expected >= 2", n);
    for (int t = 0; t < n; t++)
        if (nodes[t] < 0 || nodes[t] >= mg->n_pts)
            return gpm_error(GPM_EUSAGE, "path cost: point %d outside [0, %d)", nodes[t], mg->n_pts);
    for (int t = 2; t < n; t++)
        if (nodes[t] == nodes[t - 2])
            return gpm_error(GPM_EUSAGE, "path cost: U-turn at position %d", t - 1);
    /* same summation order as Dijkstra: start term, junctions, end term */
    double c = start_term(mg, nodes[0], nodes[1]);
    for (int t = 1; t + 1 < n; t++) c += junction(mg, nodes[t - 1], nodes[t], nodes[t + 1]);
    c += end_term(mg, nodes[n - 2], nodes[n - 1]);
    *cost = c;
    return 0;
}

static int cmp_int(const void *pa, const void *pb)
{
    int a = *(const int *)pa, b = *(const int *)pb;
    return (a > b) - (a < b);
}

/* Sorted unique copy of v[0..n-1], range-checked; returns the count or a negative code. */
static int uniq_points(const gpm_mgraph_t *mg, const int *v, int n, int **out, const char *what)
{
    *out = NULL;
    if (n < 0) return gpm_error(GPM_EUSAGE, "motion graph search: negative %s count", what);
    for (int t = 0; t < n; t++)
        if (v[t] < 0 || v[t] >= mg->n_pts)
            return gpm_error(GPM_EUSAGE, "motion graph search: %s point %d outside [0, %d)", what, v[t],
                             mg->n_pts);
    int *u = gpm_malloc(n ? (size_t)n : 1, sizeof(int));
    if (!u) return GPM_ENOMEM;
    if (n) memcpy(u, v, (size_t)n * sizeof(int));
    qsort(u, (size_t)n, sizeof(int), cmp_int);
    int m = 0;
    for (int t = 0; t < n; t++)
        if (m == 0 || u[t] != u[m - 1]) u[m++] = u[t];
    *out = u;
    return m;
}

int gpm_mgraph_search(const gpm_mgraph_t *mg, const int *starts, int n_starts, const int *ends,
                      int n_ends, gpm_mgraph_path_t **paths, size_t *n_paths)
{
    int *ua = NULL, *ub = NULL, *tg = NULL;
    gpm_graph_path_t *gp = NULL;
    gpm_mgraph_path_t *res = NULL;
    size_t nres = 0;
    int rc, na, nb;
    *paths = NULL;
    *n_paths = 0;
    if ((rc = na = uniq_points(mg, starts, n_starts, &ua, "start")) < 0) goto fail;
    if ((rc = nb = uniq_points(mg, ends, n_ends, &ub, "end")) < 0) goto fail;
    rc = GPM_ENOMEM;
    tg = gpm_malloc(nb ? (size_t)nb : 1, sizeof(int));
    gp = gpm_calloc(nb ? (size_t)nb : 1, sizeof(gpm_graph_path_t));
    res = gpm_calloc((size_t)na * (size_t)nb + 1, sizeof(gpm_mgraph_path_t));
    if (!tg || !gp || !res) goto fail;
    for (int b = 0; b < nb; b++) tg[b] = mg->n_seg + mg->n_pts + ub[b];
    for (int a = 0; a < na; a++) {
        if ((rc = gpm_graph_shortest_paths(mg->g, mg->n_seg + ua[a], tg, nb, gp)) < 0) goto fail;
        for (int b = 0; b < nb; b++) {
            /* state path: source, segments..., sink; a point path has one node per segment + 1.
             * start == end has no path (a sink is never a source), so it drops out here. */
            if (ub[b] == ua[a] || gp[b].n_nodes < 3) continue;
            gpm_mgraph_path_t *r = &res[nres];
            int nseg = gp[b].n_nodes - 2;
            r->nodes = gpm_malloc((size_t)nseg + 1, sizeof(int));
            if (!r->nodes) {
                rc = GPM_ENOMEM;
                gpm_graph_paths_free(gp, (size_t)nb);
                goto fail;
            }
            r->start = ua[a];
            r->end = ub[b];
            r->cost = gp[b].cost;
            r->n_nodes = nseg + 1;
            r->nodes[0] = ua[a];
            for (int s = 0; s < nseg; s++) r->nodes[s + 1] = mg->seg_to[gp[b].nodes[s + 1]];
            nres++;
        }
        gpm_graph_paths_free(gp, (size_t)nb);
    }
    free(ua);
    free(ub);
    free(tg);
    free(gp);
    *paths = res;
    *n_paths = nres;
    return 0;
fail:
    gpm_mgraph_paths_free(res, nres);
    free(ua);
    free(ub);
    free(tg);
    free(gp);
    return rc;
}

void gpm_mgraph_paths_free(gpm_mgraph_path_t *paths, size_t n)
{
    if (!paths) return;
    for (size_t t = 0; t < n; t++) free(paths[t].nodes);
    free(paths);
}
