/* test_graph.c: Dijkstra on hand-made and random graphs (against Bellman-Ford), and the eq. (2)
 * latent motion graph on small constructed point sets. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "graph.h"

/* cmocka's float assertion works in single precision; this one prints both values on failure */
#define assert_near(a, b, eps) assert_near_at((a), (b), (eps), __FILE__, __LINE__)
static void assert_near_at(double a, double b, double eps, const char *file, int line)
{
    if (!(fabs(a - b) <= eps)) {
        print_error("%.17g != %.17g (eps %g)\n", a, b, eps);
        _fail(file, line);
    }
}

/* ---- generic graph ---- */

static void expect_path(const gpm_graph_path_t *p, const int *nodes, int n, double cost)
{
    assert_int_equal(p->n_nodes, n);
    for (int k = 0; k < n; k++) assert_int_equal(p->nodes[k], nodes[k]);
    assert_true(p->cost == cost);
}

static void test_dijkstra_hand(void **state)
{
    (void)state;
    /* the textbook six-node example, made directed */
    const gpm_edge_t e[] = {{0, 1, 7}, {0, 2, 9}, {0, 5, 14}, {1, 2, 10}, {1, 3, 15},
                            {2, 3, 11}, {2, 5, 2}, {3, 4, 6}, {5, 4, 9}};
    gpm_graph_t *g = NULL;
    assert_int_equal(gpm_graph_init(&g, 6, e, sizeof e / sizeof e[0]), 0);
    assert_int_equal(gpm_graph_n_nodes(g), 6);
    assert_int_equal((int)gpm_graph_n_edges(g), 9);
    const int tg[] = {4, 3, 5, 1, 0};
    gpm_graph_path_t p[5];
    assert_int_equal(gpm_graph_shortest_paths(g, 0, tg, 5, p), 0);
    expect_path(&p[0], (const int[]){0, 2, 5, 4}, 4, 20);
    expect_path(&p[1], (const int[]){0, 2, 3}, 3, 20);
    expect_path(&p[2], (const int[]){0, 2, 5}, 3, 11);
    expect_path(&p[3], (const int[]){0, 1}, 2, 7);
    expect_path(&p[4], (const int[]){0}, 1, 0);
    gpm_graph_paths_free(p, 5);

    /* from 3 only 4 is reachable */
    const int tg2[] = {4, 0};
    assert_int_equal(gpm_graph_shortest_paths(g, 3, tg2, 2, p), 0);
    expect_path(&p[0], (const int[]){3, 4}, 2, 6);
    assert_int_equal(p[1].n_nodes, 0);
    assert_null(p[1].nodes);
    assert_true(isinf(p[1].cost));
    gpm_graph_paths_free(p, 2);
    gpm_graph_destroy(g);
}

static void test_dijkstra_ties(void **state)
{
    (void)state;
    /* two equal-cost routes 0-1-3 and 0-2-3, given in two input orders: the lower index wins */
    const gpm_edge_t fwd[] = {{0, 1, 1}, {0, 2, 1}, {1, 3, 1}, {2, 3, 1}};
    const gpm_edge_t rev[] = {{2, 3, 1}, {1, 3, 1}, {0, 2, 1}, {0, 1, 1}};
    for (int pass = 0; pass < 2; pass++) {
        gpm_graph_t *g = NULL;
        assert_int_equal(gpm_graph_init(&g, 4, pass ? rev : fwd, 4), 0);
        int tg = 3;
        gpm_graph_path_t p;
        assert_int_equal(gpm_graph_shortest_paths(g, 0, &tg, 1, &p), 0);
        expect_path(&p, (const int[]){0, 1, 3}, 3, 2);
        gpm_graph_paths_free(&p, 1);
        gpm_graph_destroy(g);
    }
    /* zero weights and parallel edges: the cheaper parallel edge is used */
    const gpm_edge_t z[] = {{0, 1, 0}, {1, 2, 5}, {1, 2, 0.5}, {0, 2, 0.5}, {2, 2, 0}};
    gpm_graph_t *g = NULL;
    assert_int_equal(gpm_graph_init(&g, 3, z, 5), 0);
    int tg = 2;
    gpm_graph_path_t p;
    assert_int_equal(gpm_graph_shortest_paths(g, 0, &tg, 1, &p), 0);
    /* 0-2 (0.5) and 0-1-2 (0 + 0.5) tie: node 0 settles first and its relaxation is kept */
    expect_path(&p, (const int[]){0, 2}, 2, 0.5);
    gpm_graph_paths_free(&p, 1);
    gpm_graph_destroy(g);
}

static void test_graph_bad_input(void **state)
{
    (void)state;
    gpm_graph_t *g = NULL;
    const gpm_edge_t neg[] = {{0, 1, -1}};
    assert_int_equal(gpm_graph_init(&g, 2, neg, 1), GPM_EUSAGE);
    assert_null(g);
    const gpm_edge_t out[] = {{0, 2, 1}};
    assert_int_equal(gpm_graph_init(&g, 2, out, 1), GPM_EUSAGE);
    const gpm_edge_t nan[] = {{0, 1, NAN}};
    assert_int_equal(gpm_graph_init(&g, 2, nan, 1), GPM_EUSAGE);
    const gpm_edge_t ok[] = {{0, 1, 1}};
    assert_int_equal(gpm_graph_init(&g, 2, ok, 1), 0);
    double d[2];
    int pv[2];
    assert_int_equal(gpm_graph_dijkstra(g, 2, NULL, 0, d, pv), GPM_EUSAGE);
    int bad = 7;
    assert_int_equal(gpm_graph_dijkstra(g, 0, &bad, 1, d, pv), GPM_EUSAGE);
    assert_int_equal(gpm_graph_dijkstra(g, 0, NULL, 0, d, pv), 0);
    assert_true(d[1] == 1 && pv[1] == 0 && pv[0] == -1);
    gpm_graph_destroy(g);
    gpm_graph_destroy(NULL);
}

static uint64_t lcg(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return *s >> 33;
}

/* Dijkstra vs Bellman-Ford on small random graphs with integer weights (sums exact), including
 * zero weights, parallel edges and self-loops; every returned path is checked edge by edge. */
static void test_dijkstra_vs_bellman_ford(void **state)
{
    (void)state;
    uint64_t seed = 12345;
    int checked = 0;
    for (int trial = 0; trial < 500; trial++) {
        int n = 1 + (int)(lcg(&seed) % 12);
        size_t m = lcg(&seed) % (size_t)(3 * n + 1);
        gpm_edge_t *e = malloc((m ? m : 1) * sizeof(*e));
        for (size_t k = 0; k < m; k++) {
            e[k].from = (int)(lcg(&seed) % (uint64_t)n);
            e[k].to = (int)(lcg(&seed) % (uint64_t)n);
            e[k].w = (double)(lcg(&seed) % 10);
        }
        gpm_graph_t *g = NULL;
        assert_int_equal(gpm_graph_init(&g, n, e, m), 0);
        int src = (int)(lcg(&seed) % (uint64_t)n);
        double *bf = malloc((size_t)n * sizeof(double)), *dd = malloc((size_t)n * sizeof(double));
        int *pv = malloc((size_t)n * sizeof(int));
        for (int v = 0; v < n; v++) bf[v] = INFINITY;
        bf[src] = 0;
        for (int it = 0; it < n; it++)
            for (size_t k = 0; k < m; k++)
                if (bf[e[k].from] + e[k].w < bf[e[k].to]) bf[e[k].to] = bf[e[k].from] + e[k].w;
        /* with a target subset on odd trials: only those are compared */
        int tg[3], nt = 0;
        if (trial & 1)
            for (; nt < 3; nt++) tg[nt] = (int)(lcg(&seed) % (uint64_t)n);
        assert_int_equal(gpm_graph_dijkstra(g, src, nt ? tg : NULL, nt, dd, pv), 0);
        for (int v = 0; v < n; v++) {
            int want = 1;
            if (nt) want = (v == tg[0] || v == tg[1] || v == tg[2]);
            if (!want) continue;
            assert_true(dd[v] == bf[v]);
            if (isinf(bf[v])) continue;
            /* walk the path back and re-add the cheapest edge of each hop */
            double sum = 0;
            int hops = 0;
            for (int u = v; u != src; u = pv[u]) {
                assert_true(pv[u] >= 0);
                double best = INFINITY;
                for (size_t k = 0; k < m; k++)
                    if (e[k].from == pv[u] && e[k].to == u && e[k].w < best) best = e[k].w;
                assert_true(isfinite(best));
                sum += best;
                assert_true(++hops < n);
            }
            assert_true(sum == bf[v]);
            checked++;
        }
        free(e);
        free(bf);
        free(dd);
        free(pv);
        gpm_graph_destroy(g);
    }
    assert_true(checked > 1000);
}

/* ---- motion graph ---- */

static void make_points(gpm_mat_t *X, const double (*p)[2], int n)
{
    assert_int_equal(gpm_mat_init(X, n, 2), 0);
    for (int i = 0; i < n; i++) {
        GPM_AT(X, i, 0) = p[i][0];
        GPM_AT(X, i, 1) = p[i][1];
    }
}

static void test_mgraph_options(void **state)
{
    (void)state;
    gpm_mgraph_opts_t o;
    gpm_mgraph_opts_init(&o);
    assert_int_equal(o.k_nearest, 8);
    assert_true(o.w_d == 1 && o.w_a == 3 && o.w_l == 1);
    assert_int_equal(gpm_mgraph_opts_check(&o), 0);
    o.k_nearest = 0;
    assert_int_equal(gpm_mgraph_opts_check(&o), GPM_EUSAGE);
    o.radius = 1.5;
    assert_int_equal(gpm_mgraph_opts_check(&o), 0);
    o.w_a = -1;
    assert_int_equal(gpm_mgraph_opts_check(&o), GPM_EUSAGE);
    o.w_a = 0;
    o.w_d = 0;
    o.w_l = 0;
    assert_int_equal(gpm_mgraph_opts_check(&o), GPM_EUSAGE);

    /* bad data */
    const double pts[2][2] = {{0, 0}, {1, 0}};
    gpm_mat_t X = GPM_MAT_INIT;
    make_points(&X, pts, 2);
    double s2[2] = {0, -1};
    gpm_mgraph_t *mg = NULL;
    gpm_mgraph_opts_init(&o);
    assert_int_equal(gpm_mgraph_build(&mg, &X, s2, &o), GPM_EDATA);
    assert_null(mg);
    s2[1] = 0;
    GPM_AT(&X, 1, 1) = NAN;
    assert_int_equal(gpm_mgraph_build(&mg, &X, s2, &o), GPM_EDATA);
    gpm_mat_destroy(&X);
    gpm_mgraph_destroy(NULL);
}

/* Junction term by term: straight vs a right angle with the same d1 + d2 and the same L_j. */
static void test_mgraph_junction_prefers_straight(void **state)
{
    (void)state;
    const double pts[4][2] = {{-1, 0}, {0, 0}, {1, 0}, {0, 1}};
    gpm_mat_t X = GPM_MAT_INIT;
    make_points(&X, pts, 4);
    const double s2[4] = {0.1, 0.2, 0.3, 0.4};
    gpm_mgraph_opts_t o;
    gpm_mgraph_opts_init(&o);
    o.k_nearest = 0;
    o.radius = 1.5; /* every pair but (0, 2) */
    gpm_mgraph_t *mg = NULL;
    assert_int_equal(gpm_mgraph_build(&mg, &X, s2, &o), 0);
    double mu_d, mu_a, mu_l, straight, bent;
    gpm_mgraph_means(mg, &mu_d, &mu_a, &mu_l);
    assert_true(mu_d > 0 && mu_a > 0 && mu_l > 0);
    assert_int_equal(gpm_mgraph_junction_cost(mg, 0, 1, 2, &straight), 0);
    assert_int_equal(gpm_mgraph_junction_cost(mg, 0, 1, 3, &bent), 0);
    double L1 = 1 - exp(-0.2);
    assert_near(straight, 1.0 / mu_d * 2 + 1.0 / mu_l * L1, 1e-12);
    assert_near(bent, 1.0 / mu_d * 2 + 3.0 / mu_a * (acos(-1.0) / 2) + 1.0 / mu_l * L1, 1e-12);
    assert_true(straight < bent);
    /* a reversal is pi, the worst angle, and a U-turn is refused */
    double back;
    assert_int_equal(gpm_mgraph_junction_cost(mg, 3, 1, 0, &back), 0);
    assert_near(back, bent, 1e-12); /* (0,1)->(-1,0): also a right angle */
    assert_int_equal(gpm_mgraph_junction_cost(mg, 0, 1, 0, &back), GPM_EUSAGE);
    assert_int_equal(gpm_mgraph_junction_cost(mg, 0, 1, 4, &back), GPM_EUSAGE);
    gpm_mgraph_destroy(mg);
    gpm_mat_destroy(&X);
}

/* The normalisers equal the means recomputed here by brute force over all junctions. */
static void test_mgraph_means_brute_force(void **state)
{
    (void)state;
    const double pts[6][2] = {{0, 0}, {1, 0.2}, {2, -0.1}, {1.2, 1}, {0.1, 1.1}, {2.2, 0.9}};
    const double s2[6] = {0, 0.5, 1, 2, 0.25, 0.125};
    gpm_mat_t X = GPM_MAT_INIT;
    make_points(&X, pts, 6);
    gpm_mgraph_opts_t o;
    gpm_mgraph_opts_init(&o);
    o.k_nearest = 0;
    o.radius = 1.3;
    gpm_mgraph_t *mg = NULL;
    assert_int_equal(gpm_mgraph_build(&mg, &X, s2, &o), 0);
    int adj[6][6] = {{0}}, nseg = 0;
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
            if (i != j && hypot(pts[i][0] - pts[j][0], pts[i][1] - pts[j][1]) <= 1.3) {
                adj[i][j] = 1;
                nseg++;
            }
    double sd = 0, sa = 0, sl = 0;
    int nj = 0;
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
            for (int k = 0; k < 6; k++) {
                if (!adj[i][j] || !adj[j][k] || k == i) continue;
                double ux = pts[j][0] - pts[i][0], uy = pts[j][1] - pts[i][1];
                double wx = pts[k][0] - pts[j][0], wy = pts[k][1] - pts[j][1];
                double d1 = hypot(ux, uy), d2 = hypot(wx, wy);
                double c = (ux * wx + uy * wy) / (d1 * d2);
                sd += d1 + d2;
                sa += acos(c > 1 ? 1 : c < -1 ? -1 : c);
                sl += 1 - exp(-s2[j]);
                nj++;
            }
    assert_true(nj > 10);
    assert_int_equal(gpm_mgraph_n_segments(mg), nseg);
    assert_int_equal((int)gpm_mgraph_n_junctions(mg), nj);
    double mu_d, mu_a, mu_l;
    gpm_mgraph_means(mg, &mu_d, &mu_a, &mu_l);
    assert_near(mu_d, sd / nj, 1e-12);
    assert_near(mu_a, sa / nj, 1e-9);
    assert_near(mu_l, sl / nj, 1e-12);
    gpm_mgraph_destroy(mg);
    gpm_mat_destroy(&X);
}

/* A (0,0) to B (2,0) via P (1,1) or its mirror Q (1,-1): same lengths, same angles, so only the
 * variances differ. The path through the uncertain point costs exactly (w_l/mu_l)(L_P - L_Q) more,
 * and the search takes the certain one whichever index it has. */
static void test_mgraph_variance_penalty(void **state)
{
    (void)state;
    const double pts[4][2] = {{0, 0}, {2, 0}, {1, 1}, {1, -1}};
    gpm_mat_t X = GPM_MAT_INIT;
    make_points(&X, pts, 4);
    gpm_mgraph_opts_t o;
    gpm_mgraph_opts_init(&o);
    o.k_nearest = 0;
    o.radius = 1.5; /* no direct A-B segment, no P-Q segment */
    for (int swap = 0; swap < 2; swap++) {
        double s2[4] = {0.01, 0.01, 0.05, 0.05};
        int hi = swap ? 3 : 2, lo = swap ? 2 : 3;
        s2[hi] = 2.0;
        gpm_mgraph_t *mg = NULL;
        assert_int_equal(gpm_mgraph_build(&mg, &X, s2, &o), 0);
        assert_int_equal(gpm_mgraph_n_segments(mg), 8);
        double c_hi, c_lo, mu_l;
        int via_hi[3] = {0, hi, 1}, via_lo[3] = {0, lo, 1};
        assert_int_equal(gpm_mgraph_path_cost(mg, via_hi, 3, &c_hi), 0);
        assert_int_equal(gpm_mgraph_path_cost(mg, via_lo, 3, &c_lo), 0);
        gpm_mgraph_means(mg, NULL, NULL, &mu_l);
        assert_true(c_hi > c_lo);
        assert_near(c_hi - c_lo, (1.0 / mu_l) * (exp(-0.05) - exp(-2.0)), 1e-12);

        int a = 0, b = 1;
        gpm_mgraph_path_t *p = NULL;
        size_t np = 0;
        assert_int_equal(gpm_mgraph_search(mg, &a, 1, &b, 1, &p, &np), 0);
        assert_int_equal((int)np, 1);
        assert_int_equal(p[0].start, 0);
        assert_int_equal(p[0].end, 1);
        assert_int_equal(p[0].n_nodes, 3);
        assert_int_equal(p[0].nodes[0], 0);
        assert_int_equal(p[0].nodes[1], lo);
        assert_int_equal(p[0].nodes[2], 1);
        assert_near(p[0].cost, c_lo, 1e-12);
        gpm_mgraph_paths_free(p, np);
        gpm_mgraph_destroy(mg);
    }
    gpm_mat_destroy(&X);
}

/* With only the angle term weighted, a straight chain beats a zig-zag of the same points count. */
static void test_mgraph_search_prefers_straight(void **state)
{
    (void)state;
    /* straight: 0 (0,0) 1 (1,0) 2 (2,0) 3 (3,0); detour: 4 (1,0.9) 5 (2,-0.9) */
    const double pts[6][2] = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {1, 0.9}, {2, -0.9}};
    const double s2[6] = {0};
    gpm_mat_t X = GPM_MAT_INIT;
    make_points(&X, pts, 6);
    gpm_mgraph_opts_t o;
    gpm_mgraph_opts_init(&o);
    o.k_nearest = 0;
    o.radius = 2.1;
    o.w_d = 0;
    o.w_l = 0;
    o.w_a = 1;
    gpm_mgraph_t *mg = NULL;
    assert_int_equal(gpm_mgraph_build(&mg, &X, s2, &o), 0);
    int a = 0, b = 3;
    gpm_mgraph_path_t *p = NULL;
    size_t np = 0;
    assert_int_equal(gpm_mgraph_search(mg, &a, 1, &b, 1, &p, &np), 0);
    assert_int_equal((int)np, 1);
    /* every collinear route (0-1-3, 0-2-3, 0-1-2-3) costs 0, any route off the line turns */
    assert_true(p[0].cost == 0);
    for (int k = 0; k < p[0].n_nodes; k++) assert_true(p[0].nodes[k] < 4);
    double zig;
    int zz[4] = {0, 4, 5, 3};
    assert_int_equal(gpm_mgraph_path_cost(mg, zz, 4, &zig), 0);
    assert_true(zig > 0.5);
    gpm_mgraph_paths_free(p, np);
    gpm_mgraph_destroy(mg);
    gpm_mat_destroy(&X);
}

/* k-NN with k = 1 on points along a line: a chain; several starts and ends, duplicates ignored,
 * start == end left out, output ordered by (start, end); each cost equals gpm_mgraph_path_cost. */
static void test_mgraph_knn_chain(void **state)
{
    (void)state;
    const double pts[5][2] = {{0, 0}, {1, 0.1}, {2.2, 0}, {3.5, 0.2}, {5, 0}};
    const double s2[5] = {0.1, 0.2, 0.1, 0.3, 0.1};
    gpm_mat_t X = GPM_MAT_INIT;
    make_points(&X, pts, 5);
    gpm_mgraph_opts_t o;
    gpm_mgraph_opts_init(&o);
    o.k_nearest = 1;
    gpm_mgraph_t *mg = NULL;
    assert_int_equal(gpm_mgraph_build(&mg, &X, s2, &o), 0);
    assert_int_equal(gpm_mgraph_n_segments(mg), 8); /* 4 undirected neighbour pairs */
    const int starts[] = {4, 0, 0}, ends[] = {4, 0};
    gpm_mgraph_path_t *p = NULL;
    size_t np = 0;
    assert_int_equal(gpm_mgraph_search(mg, starts, 3, ends, 2, &p, &np), 0);
    assert_int_equal((int)np, 2);
    assert_int_equal(p[0].start, 0);
    assert_int_equal(p[0].end, 4);
    assert_int_equal(p[1].start, 4);
    assert_int_equal(p[1].end, 0);
    assert_int_equal(p[0].n_nodes, 5);
    for (int k = 0; k < 5; k++) {
        assert_int_equal(p[0].nodes[k], k);
        assert_int_equal(p[1].nodes[k], 4 - k);
    }
    for (size_t t = 0; t < np; t++) {
        double c;
        assert_int_equal(gpm_mgraph_path_cost(mg, p[t].nodes, p[t].n_nodes, &c), 0);
        assert_true(c == p[t].cost);
    }
    /* the closed form: (w_d/mu_d) 2 length + (w_a/mu_a) sum theta + (w_l/mu_l) sum L */
    double mu_d, mu_a, mu_l, len = 0, th = 0, L = 0;
    gpm_mgraph_means(mg, &mu_d, &mu_a, &mu_l);
    for (int k = 0; k < 5; k++) L += 1 - exp(-s2[k]);
    for (int k = 0; k + 1 < 5; k++) len += hypot(pts[k + 1][0] - pts[k][0], pts[k + 1][1] - pts[k][1]);
    for (int k = 1; k + 1 < 5; k++) {
        double a1 = atan2(pts[k][1] - pts[k - 1][1], pts[k][0] - pts[k - 1][0]);
        double a2 = atan2(pts[k + 1][1] - pts[k][1], pts[k + 1][0] - pts[k][0]);
        th += fabs(a2 - a1);
    }
    assert_near(p[0].cost, 2 * len / mu_d + 3 * th / mu_a + L / mu_l, 1e-12);
    gpm_mgraph_paths_free(p, np);
    int bad = 9;
    assert_int_equal(gpm_mgraph_search(mg, &bad, 1, ends, 1, &p, &np), GPM_EUSAGE);
    assert_null(p);
    gpm_mgraph_destroy(mg);
    gpm_mat_destroy(&X);
}

/* The symmetric k-NN neighbourhood against a brute-force count, on random points with k = 1..5. */
static void test_mgraph_knn_brute_force(void **state)
{
    (void)state;
    enum { M = 15 };
    uint64_t seed = 99;
    double pts[M][2], s2[M] = {0};
    for (int i = 0; i < M; i++)
        for (int d = 0; d < 2; d++) pts[i][d] = (double)(lcg(&seed) % 1000) / 100.0;
    gpm_mat_t X = GPM_MAT_INIT;
    make_points(&X, (const double(*)[2])pts, M);
    for (int k = 1; k <= 5; k++) {
        int adj[M][M] = {{0}}, nseg = 0;
        for (int i = 0; i < M; i++) {
            int used[M] = {0};
            for (int r = 0; r < k; r++) { /* r-th nearest by (distance, index) */
                int best = -1;
                double bd = INFINITY;
                for (int j = 0; j < M; j++) {
                    double d = hypot(pts[i][0] - pts[j][0], pts[i][1] - pts[j][1]);
                    if (j != i && !used[j] && d < bd) {
                        bd = d;
                        best = j;
                    }
                }
                used[best] = 1;
                adj[i][best] = adj[best][i] = 1;
            }
        }
        for (int i = 0; i < M; i++)
            for (int j = 0; j < M; j++) nseg += adj[i][j];
        gpm_mgraph_opts_t o;
        gpm_mgraph_opts_init(&o);
        o.k_nearest = k;
        gpm_mgraph_t *mg = NULL;
        assert_int_equal(gpm_mgraph_build(&mg, &X, s2, &o), 0);
        assert_int_equal(gpm_mgraph_n_segments(mg), nseg);
        gpm_mgraph_destroy(mg);
    }
    gpm_mat_destroy(&X);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dijkstra_hand),
        cmocka_unit_test(test_dijkstra_ties),
        cmocka_unit_test(test_graph_bad_input),
        cmocka_unit_test(test_dijkstra_vs_bellman_ford),
        cmocka_unit_test(test_mgraph_options),
        cmocka_unit_test(test_mgraph_junction_prefers_straight),
        cmocka_unit_test(test_mgraph_means_brute_force),
        cmocka_unit_test(test_mgraph_variance_penalty),
        cmocka_unit_test(test_mgraph_search_prefers_straight),
        cmocka_unit_test(test_mgraph_knn_chain),
        cmocka_unit_test(test_mgraph_knn_brute_force),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
