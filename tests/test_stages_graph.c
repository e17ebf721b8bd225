/* test_stages_graph.c: the endpoints, graph (GPMGM and the TGPDM-MG baseline) and prune stages,
 * each alone on a small constructed model, then a small run of the whole pipeline on synth clips. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eval.h"
#include "export.h"
#include "graph_stage.h"
#include "model_lookup.h"
#include "project.h"
#include "prior.h"
#include "strbuf.h"
#include "synth.h"

/* The other stages of the small run are written by other helpers: a stage whose source file is
 * absent is referenced weakly, so the run skips (with a message) instead of failing to link. */
#if __has_include("../pipeline/fit.c")
#define HAVE_FIT 1
#else
#pragma weak gpm_stage_fit_clips
#define HAVE_FIT (gpm_stage_fit_clips != NULL)
#endif
#if __has_include("../pipeline/constrain.c")
#define HAVE_CONSTRAIN 1
#else
#pragma weak gpm_stage_constrain
#define HAVE_CONSTRAIN (gpm_stage_constrain != NULL)
#endif
#if __has_include("../pipeline/interpolate.c")
#define HAVE_INTERPOLATE 1
#else
#pragma weak gpm_stage_interpolate
#define HAVE_INTERPOLATE (gpm_stage_interpolate != NULL)
#endif
#if __has_include("../pipeline/project.c")
#define HAVE_PROJECT 1
#else
#pragma weak gpm_stage_project
#define HAVE_PROJECT (gpm_stage_project != NULL)
#endif

#define assert_near(a, b, eps) assert_near_at((a), (b), (eps), __FILE__, __LINE__)
static void assert_near_at(double a, double b, double eps, const char *file, int line)
{
    if (!(fabs(a - b) <= eps)) {
        print_error("%.17g != %.17g (eps %g)\n", a, b, eps);
        _fail(file, line);
    }
}

/* ---- hand-built models ---- */

typedef struct {
    const char *action;
    int n;
    const double *x; /* n x 2, row-major */
} seqdef_t;

/* A stage-FIT model with q = 2 latent dims and D = 3 pose dims y = (x0, x1, x0 x1 + 0.3 x0^2),
 * observation kernel theta = (1, 1, 1e4) and dynamics thetad = (1, 1, 1, 1e4). */
static gpm_model_t *make_model(const seqdef_t *sd, int nseq)
{
    gpm_model_t *m = gpm_model_init();
    assert_non_null(m);
    int N = 0;
    for (int s = 0; s < nseq; s++) N += sd[s].n;
    assert_int_equal(gpm_mat_init(&m->X, N, 2), 0);
    assert_int_equal(gpm_mat_init(&m->Y, N, 3), 0);
    m->D = 3;
    m->W = calloc(3, sizeof(double));
    m->seq = calloc((size_t)nseq, sizeof *m->seq);
    assert_non_null(m->W);
    assert_non_null(m->seq);
    for (int d = 0; d < 3; d++) m->W[d] = 1;
    m->nseq = nseq;
    for (int s = 0, r = 0; s < nseq; s++) {
        m->seq[s].action = gpm_strdup(sd[s].action);
        m->seq[s].start = r;
        m->seq[s].nframes = sd[s].n;
        for (int t = 0; t < sd[s].n; t++, r++) {
            double x0 = sd[s].x[2 * t], x1 = sd[s].x[2 * t + 1];
            GPM_AT(&m->X, r, 0) = x0;
            GPM_AT(&m->X, r, 1) = x1;
            GPM_AT(&m->Y, r, 0) = x0;
            GPM_AT(&m->Y, r, 1) = x1;
            GPM_AT(&m->Y, r, 2) = x0 * x1 + 0.3 * x0 * x0;
        }
    }
    m->theta[0] = 1, m->theta[1] = 1, m->theta[2] = 1e4;
    m->thetad[0] = 1, m->thetad[1] = 1, m->thetad[2] = 1, m->thetad[3] = 1e4;
    m->lambda = 1;
    assert_int_equal(gpm_model_check(m), 0);
    return m;
}

static void add_endpoint(gpm_model_t *m, int a, int i, int b, int j)
{
    gpm_model_endpoint_t *e = realloc(m->endpoints, (size_t)(m->nendpoints + 1) * sizeof *e);
    assert_non_null(e);
    m->endpoints = e;
    e[m->nendpoints++] = (gpm_model_endpoint_t){a, i, b, j, 0};
}

/* A candidate of end point e with the given latent rows (n x 2, row-major); poses from the same
 * map as make_model. */
static void add_candidate(gpm_model_t *m, int e, int from_off, int to_off, int n, const double *x)
{
    gpm_model_candidate_t *c = realloc(m->candidates, (size_t)(m->ncandidates + 1) * sizeof *c);
    assert_non_null(c);
    m->candidates = c;
    gpm_model_candidate_t *C = &c[m->ncandidates++];
    memset(C, 0, sizeof *C);
    C->endpoint = e;
    C->from_offset = from_off;
    C->to_offset = to_off;
    C->length = n;
    C->method = gpm_strdup("slerp");
    assert_int_equal(gpm_mat_init(&C->poses, n, 3), 0);
    assert_int_equal(gpm_mat_init(&C->latent, n, 2), 0);
    for (int t = 0; t < n; t++) {
        double x0 = x[2 * t], x1 = x[2 * t + 1];
        GPM_AT(&C->latent, t, 0) = x0;
        GPM_AT(&C->latent, t, 1) = x1;
        GPM_AT(&C->poses, t, 0) = x0;
        GPM_AT(&C->poses, t, 1) = x1;
        GPM_AT(&C->poses, t, 2) = x0 * x1 + 0.3 * x0 * x0;
    }
}

static void expect_nodes(const gpm_model_path_t *p, const int *nodes, int n)
{
    assert_int_equal(p->nnodes, n);
    for (int k = 0; k < n; k++) assert_int_equal(p->nodes[k], nodes[k]);
}

/* write + parse + write: the stage's output is a valid, stable model file */
static void expect_roundtrip(const gpm_model_t *m)
{
    gpm_str_t a = GPM_STR_INIT, b = GPM_STR_INIT;
    gpm_model_t *m2 = NULL;
    assert_int_equal(gpm_model_check(m), 0);
    assert_int_equal(gpm_model_write(m, &a), 0);
    assert_int_equal(gpm_model_parse("stage.xml", a.s, a.l, &m2), 0);
    assert_int_equal(gpm_model_write(m2, &b), 0);
    assert_int_equal(a.l, b.l);
    assert_memory_equal(a.s, b.s, a.l);
    assert_int_equal(gpm_model_diff(m, m2, 0, NULL, 0), 0);
    gpm_str_free(&a);
    gpm_str_free(&b);
    gpm_model_destroy(&m2);
}

/* ---- endpoints stage ---- */

/* A (walk) runs along the x axis and B (jog) along a line at 30 degrees, both through the origin
 * at their frame 10, with equal steps; C (walk) is A moved 5 up. Dynamics are near-translations,
 * so the cost |dx|/mu_x + |dv|/mu_v has its A-B minimum where the trajectories cross. */
static void test_endpoints_stage_crossing(void **state)
{
    (void)state;
    enum { n = 21 };
    double xa[2 * n], xb[2 * n], xc[2 * n];
    const double c30 = cos(M_PI / 6), s30 = sin(M_PI / 6);
    for (int t = 0; t < n; t++) {
        double u = -1 + 0.1 * t;
        xa[2 * t] = u, xa[2 * t + 1] = 0;
        xb[2 * t] = u * c30, xb[2 * t + 1] = u * s30;
        xc[2 * t] = u, xc[2 * t + 1] = 5;
    }
    seqdef_t sd[3] = {{"walk", n, xa}, {"jog", n, xb}, {"walk", n, xc}};
    gpm_model_t *m = make_model(sd, 3);
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.min_action_s = 0; /* tiny sequences: these tests are about the graph, not the margins */

    /* brute force from the single-point API: V = f_D(x) - x, the means over all rows, the grid */
    gpm_prior_t *p = NULL;
    gpm_prior_ws_t *ws = NULL;
    assert_int_equal(gpm_prior_init(m, GPM_PRIOR_FIT, &p), 0);
    assert_int_equal(gpm_prior_ws_init(p, 1, &ws), 0);
    const int N = 3 * n;
    double V[3 * n][2], sx = 0, sv = 0;
    for (int r = 0; r < N; r++) {
        double x[2] = {GPM_AT(&m->X, r, 0), GPM_AT(&m->X, r, 1)}, x1[2];
        assert_int_equal(gpm_prior_step(p, ws, x, x1, NULL), 0);
        V[r][0] = x1[0] - x[0];
        V[r][1] = x1[1] - x[1];
        sx += hypot(x[0], x[1]);
        sv += hypot(V[r][0], V[r][1]);
    }
    gpm_prior_ws_destroy(ws);
    gpm_prior_destroy(p);
    double mux = sx / N, muv = sv / N, best = INFINITY;
    int bi = -1, bj = -1;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            int ra = i, rb = n + j;
            double c = hypot(GPM_AT(&m->X, ra, 0) - GPM_AT(&m->X, rb, 0), GPM_AT(&m->X, ra, 1) - GPM_AT(&m->X, rb, 1)) / mux +
                       hypot(V[ra][0] - V[rb][0], V[ra][1] - V[rb][1]) / muv;
            if (c < best) best = c, bi = i, bj = j;
        }
    /* the construction puts the global minimum at the crossing */
    assert_int_equal(bi, 10);
    assert_int_equal(bj, 10);

    o.endpoints.max_per_pair = 10; /* the pipeline keeps 3 by default; this test wants them all */
    assert_int_equal(gpm_stage_endpoints(m, &o), 0);
    assert_int_equal(m->stage, GPM_STAGE_ENDPOINTS);
    assert_true(m->nendpoints >= 2);
    assert_int_equal(gpm_model_check(m), 0);
    int seen_ab = 0, seen_ba = 0;
    for (int e = 0; e < m->nendpoints; e++) {
        const gpm_model_endpoint_t *E = &m->endpoints[e];
        /* never between sequences of one action (A and C are both walk) */
        assert_true(strcmp(m->seq[E->a].action, m->seq[E->b].action) != 0);
        assert_true(E->i >= 0 && E->i < n && E->j >= 0 && E->j < n);
        assert_true(isfinite(E->cost));
        /* c is symmetric: each end point has its mirror with the same cost */
        int mirror = 0;
        for (int f = 0; f < m->nendpoints; f++) {
            const gpm_model_endpoint_t *F = &m->endpoints[f];
            if (F->a == E->b && F->i == E->j && F->b == E->a && F->j == E->i && F->cost == E->cost) mirror = 1;
        }
        assert_true(mirror);
        if (E->a == 0 && E->b == 1 && E->i == 10 && E->j == 10) {
            seen_ab = 1;
            assert_near(E->cost, best, 1e-9 * (1 + best));
        }
        if (E->a == 1 && E->b == 0 && E->i == 10 && E->j == 10) {
            seen_ba = 1;
            assert_near(E->cost, best, 1e-9 * (1 + best));
        }
    }
    assert_true(seen_ab);
    assert_true(seen_ba);
    /* the cheapest walk -> jog end point is the crossing (ordered by action pair, then cost) */
    double cheapest_ab = INFINITY;
    for (int e = 0; e < m->nendpoints; e++)
        if (m->seq[m->endpoints[e].a].action[0] == 'w') cheapest_ab = fmin(cheapest_ab, m->endpoints[e].cost);
    assert_near(cheapest_ab, best, 1e-9 * (1 + best));
    /* C (rows 42..62) is reported in its own frames */
    int seen_c = 0;
    for (int e = 0; e < m->nendpoints; e++) seen_c |= m->endpoints[e].a == 2 || m->endpoints[e].b == 2;
    assert_true(seen_c);
    expect_roundtrip(m);

    /* a second run needs a model at stage fit */
    assert_int_equal(gpm_stage_endpoints(m, &o), GPM_EUSAGE);
    gpm_model_destroy(&m);
}

static void test_seq_actions(void **state)
{
    (void)state;
    double x[4] = {0, 0, 1, 1};
    seqdef_t sd[4] = {{"jog", 2, x}, {"walk", 2, x}, {"jog", 2, x}, {"run", 2, x}};
    gpm_model_t *m = make_model(sd, 4);
    int act[4];
    assert_int_equal(gpm_model_seq_actions(m, act), 3);
    assert_int_equal(act[0], 0);
    assert_int_equal(act[1], 1);
    assert_int_equal(act[2], 0);
    assert_int_equal(act[3], 2);
    gpm_model_destroy(&m);
}

/* ---- graph stage (GPMGM) ---- */

static const double XA[] = {-3, 0, -2, 0, -1, 0};
static const double XB[] = {1, 0, 2, 0, 3, 0};

/* A (rows 0..2) on the negative x axis, B (rows 3..5) on the positive; end point A frame 2 ->
 * B frame 0; S = 1. A radius of 0.5 links no two points, so the graph is the candidate's
 * guaranteed segments alone: A frame 1 (row 1, the frame before the candidate's first pose) ->
 * its three points (rows 6..8) -> B frame 1 (row 4). A second, long and far candidate (rows 9..14)
 * joins the same rows and must lose. */
static void test_graph_known_path(void **state)
{
    (void)state;
    seqdef_t sd[2] = {{"walk", 3, XA}, {"jog", 3, XB}};
    gpm_model_t *m = make_model(sd, 2);
    add_endpoint(m, 0, 2, 1, 0);
    const double c0[] = {-0.5, 0.5, 0, 0.7, 0.5, 0.5};
    add_candidate(m, 0, 0, 0, 3, c0);
    m->stage = GPM_STAGE_PROJECTED;
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.min_action_s = 0; /* tiny sequences: these tests are about the graph, not the margins */
    o.S = 1;
    o.graph.k_nearest = 0;
    o.graph.radius = 0.5;
    o.w_accel = 0; /* eq. (2)'s terms alone, per step */

    /* the variance over S: S is rows 1, 2 (A) and 3, 4 (B) */
    gpm_mat_t P = GPM_MAT_INIT;
    int *rows = NULL, nrows = 0;
    assert_int_equal(gpm_model_sample_rows(m, o.S, &rows, &nrows), 0);
    assert_int_equal(nrows, 4);
    assert_int_equal(rows[0], 1);
    assert_int_equal(rows[3], 4);
    free(rows);
    assert_int_equal(gpm_model_augmented_points(m, &P), 0);
    assert_int_equal(P.rows, 9);
    assert_near(GPM_AT(&P, 7, 1), 0.7, 0);
    double s2[9];
    assert_int_equal(gpm_stage_graph_variance(m, o.S, &P, s2), 0);
    /* near-interpolation at the samples (noise 1e-4), the prior variance far away (row 0 is 1
     * unit from row 1: between) */
    assert_true(s2[1] < 2e-4 && s2[4] < 2e-4);
    assert_true(s2[0] > s2[1] && s2[0] < 1);
    assert_true(s2[7] > s2[6]);

    assert_int_equal(gpm_stage_graph(m, &o), 0);
    assert_int_equal(m->stage, GPM_STAGE_GRAPH);
    assert_int_equal(m->npaths, 1);
    const int want[] = {1, 6, 7, 8, 4};
    expect_nodes(&m->paths[0], want, 5);
    assert_int_equal(m->paths[0].from, 0);
    assert_int_equal(m->paths[0].to, 1);
    assert_int_equal(m->paths[0].rank, 0);
    assert_int_equal(m->paths[0].points.rows, 5);
    assert_near(GPM_AT(&m->paths[0].points, 2, 1), 0.7, 0);

    /* eq. (2) by hand on this chain: the junctions are the three interior points of the chain,
     * each met from both directions, so mu_d = mean(d1+d2), mu_a = mean(theta), mu_l = mean(L);
     * cost = (w_d/mu_d) 2 length + (w_a/mu_a) sum theta + (w_l/mu_l) sum L over all 5 points */
    {
        double pt[5][2], L[5], seg[4], th[3], len = 0, sd12 = 0, sth = 0, sl = 0, sL = 0;
        for (int k = 0; k < 5; k++) {
            pt[k][0] = GPM_AT(&P, want[k], 0);
            pt[k][1] = GPM_AT(&P, want[k], 1);
            L[k] = 1 - exp(-s2[want[k]]);
            sL += L[k];
        }
        for (int k = 0; k < 4; k++) {
            seg[k] = hypot(pt[k + 1][0] - pt[k][0], pt[k + 1][1] - pt[k][1]);
            len += seg[k];
        }
        for (int k = 0; k < 3; k++) {
            double a1 = atan2(pt[k + 1][1] - pt[k][1], pt[k + 1][0] - pt[k][0]);
            double a2 = atan2(pt[k + 2][1] - pt[k + 1][1], pt[k + 2][0] - pt[k + 1][0]);
            th[k] = fabs(remainder(a2 - a1, 2 * M_PI));
            sd12 += seg[k] + seg[k + 1];
            sth += th[k];
            sl += L[k + 1];
        }
        double cost = (1 / (sd12 / 3)) * 2 * len + (3 / (sth / 3)) * sth + (1 / (sl / 3)) * sL;
        cost /= 4; /* ranked per step (4 steps); w_accel is 0 here */
        assert_near(m->paths[0].cost, cost, 1e-9 * cost);
    }
    expect_roundtrip(m);
    gpm_mat_destroy(&P);
    gpm_model_destroy(&m);

    /* the same with a long detour far from S as a second candidate: the first route wins */
    m = make_model(sd, 2);
    add_endpoint(m, 0, 2, 1, 0);
    add_candidate(m, 0, 0, 0, 3, c0);
    const double c1[] = {-2, 2, -1.6, 2.4, -1.2, 2.8, 1.2, 2.8, 1.6, 2.4, 2, 2};
    add_candidate(m, 0, 0, 0, 6, c1);
    m->stage = GPM_STAGE_PROJECTED;
    assert_int_equal(gpm_stage_graph(m, &o), 0);
    assert_int_equal(m->npaths, 1);
    expect_nodes(&m->paths[0], want, 5);
    gpm_model_destroy(&m);
}

/* Two mirror-image candidates (above and below the axis) join A frame 1 and B frame 1. Their
 * geometry is identical, so only sigma^2 can decide: a third sequence C (walk) whose samples are
 * in S (its own end point C -> B) sits on one side and lowers the GP variance there. The search
 * must take the candidate on C's side, and the other route must cost more. */
static void run_mirror(double side)
{
    const double xc[] = {0, 2.2 * side, 0, 3.4 * side};
    seqdef_t sd[3] = {{"walk", 3, XA}, {"jog", 3, XB}, {"walk", 2, xc}};
    gpm_model_t *m = make_model(sd, 3);
    add_endpoint(m, 0, 2, 1, 0);
    add_endpoint(m, 2, 0, 1, 2);
    const double up[] = {-0.5, 0.8, 0.5, 0.8}, dn[] = {-0.5, -0.8, 0.5, -0.8};
    add_candidate(m, 0, 0, 0, 2, up); /* rows 8, 9 */
    add_candidate(m, 0, 0, 0, 2, dn); /* rows 10, 11 */
    m->stage = GPM_STAGE_PROJECTED;
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.min_action_s = 0; /* tiny sequences: these tests are about the graph, not the margins */
    o.S = 1;
    o.graph.k_nearest = 0;
    o.graph.radius = 1.3;
    o.w_accel = 0; /* the eq. (2) terms alone, per step */

    gpm_mat_t P = GPM_MAT_INIT;
    double s2[12];
    assert_int_equal(gpm_model_augmented_points(m, &P), 0);
    assert_int_equal(P.rows, 12);
    assert_int_equal(gpm_stage_graph_variance(m, o.S, &P, s2), 0);
    int near0 = side > 0 ? 8 : 10, far0 = side > 0 ? 10 : 8;
    assert_true(s2[near0] < s2[far0] - 0.01);
    assert_true(s2[near0 + 1] < s2[far0 + 1] - 0.01);

    assert_int_equal(gpm_stage_graph(m, &o), 0);
    int found = 0;
    for (int k = 0; k < m->npaths; k++) {
        const gpm_model_path_t *p = &m->paths[k];
        assert_int_equal(p->from == 0 || p->from == 2, 1);
        /* samples reach a candidate only through its guaranteed end segments (rows 1 and 4) */
        if (p->from != 0 || p->nodes[0] != 1 || p->nodes[p->nnodes - 1] != 4) continue;
        const int want[] = {1, near0, near0 + 1, 4};
        expect_nodes(p, want, 4);
        found = 1;
        /* the mirrored route through the high-variance points, priced on the same graph */
        gpm_mgraph_t *mg = NULL;
        const int ex[] = {1, 8, 8, 9, 9, 4, 1, 10, 10, 11, 11, 4};
        const int X_ = GPM_MGRAPH_EXTRA_ONLY, group[12] = {0, 0, 0, 1, 1, 1, 0, 0, X_, X_, X_, X_}; /* as the stage */
        gpm_mgraph_opts_t go = o.graph;
        go.extra_directed = 1;
        assert_int_equal(gpm_mgraph_build_extra(&mg, &P, s2, &go, ex, 6, group), 0);
        const int other[] = {1, far0, far0 + 1, 4};
        double c_near, c_far;
        assert_int_equal(gpm_mgraph_path_cost(mg, want, 4, &c_near), 0);
        assert_int_equal(gpm_mgraph_path_cost(mg, other, 4, &c_far), 0);
        assert_near(p->cost, c_near / 3, 1e-12 * c_near); /* per step: 3 steps */
        assert_true(c_far > c_near + 1e-3);
        print_message("mirror %+g: cost via low-variance side %.6f, via high-variance side %.6f\n", side,
                      c_near, c_far);
        gpm_mgraph_destroy(mg);
    }
    assert_true(found);
    /* ranks count from 0 within each (from, to) in cost order */
    for (int k = 1; k < m->npaths; k++)
        if (m->paths[k].from == m->paths[k - 1].from && m->paths[k].to == m->paths[k - 1].to) {
            assert_int_equal(m->paths[k].rank, m->paths[k - 1].rank + 1);
            assert_true(m->paths[k].cost >= m->paths[k - 1].cost);
        } else {
            assert_int_equal(m->paths[k].rank, 0);
        }
    expect_roundtrip(m);
    gpm_mat_destroy(&P);
    gpm_model_destroy(&m);
}

static void test_graph_variance_decides(void **state)
{
    (void)state;
    run_mirror(+1);
    run_mirror(-1);
}

static void test_graph_rejects(void **state)
{
    (void)state;
    seqdef_t sd[2] = {{"walk", 3, XA}, {"jog", 3, XB}};
    gpm_model_t *m = make_model(sd, 2);
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.min_action_s = 0; /* tiny sequences: these tests are about the graph, not the margins */
    assert_int_equal(gpm_stage_graph(m, &o), GPM_EUSAGE); /* stage fit */
    m->stage = GPM_STAGE_PROJECTED;
    o.method = GPM_METHOD_GPDM;
    assert_int_equal(gpm_stage_graph(m, &o), GPM_EUSAGE);
    o.method = GPM_METHOD_GPMGM;
    /* no end points: a valid, empty graph stage */
    assert_int_equal(gpm_stage_graph(m, &o), 0);
    assert_int_equal(m->npaths, 0);
    assert_int_equal(m->stage, GPM_STAGE_GRAPH);
    gpm_model_destroy(&m);
}

static void test_extra_segments(void **state)
{
    (void)state;
    gpm_mat_t X = GPM_MAT_INIT;
    assert_int_equal(gpm_mat_init(&X, 4, 1), 0);
    for (int i = 0; i < 4; i++) GPM_AT(&X, i, 0) = 10.0 * i;
    double s2[4] = {0, 0, 0, 0};
    gpm_mgraph_opts_t opt;
    gpm_mgraph_opts_init(&opt);
    opt.k_nearest = 0;
    opt.radius = 1;
    gpm_mgraph_t *mg = NULL;
    assert_int_equal(gpm_mgraph_build_extra(&mg, &X, s2, &opt, NULL, 0, NULL), 0);
    assert_int_equal(gpm_mgraph_n_segments(mg), 0);
    gpm_mgraph_destroy(mg);
    const int ex[] = {0, 1, 1, 2, 2, 3, 1, 0};
    assert_int_equal(gpm_mgraph_build_extra(&mg, &X, s2, &opt, ex, 4, NULL), 0);
    assert_int_equal(gpm_mgraph_n_segments(mg), 6); /* 3 pairs, both ways, duplicate dropped */
    gpm_mgraph_destroy(mg);
    /* groups: with radius 15 the chain links 0-1-2-3; groups {0,0,1,1} cut 1-2, group -1 links all */
    opt.radius = 15;
    const int g2[4] = {0, 0, 1, 1}, gfree[4] = {0, -1, 1, 1};
    assert_int_equal(gpm_mgraph_build_extra(&mg, &X, s2, &opt, NULL, 0, NULL), 0);
    assert_int_equal(gpm_mgraph_n_segments(mg), 6);
    gpm_mgraph_destroy(mg);
    assert_int_equal(gpm_mgraph_build_extra(&mg, &X, s2, &opt, NULL, 0, g2), 0);
    assert_int_equal(gpm_mgraph_n_segments(mg), 4);
    gpm_mgraph_destroy(mg);
    assert_int_equal(gpm_mgraph_build_extra(&mg, &X, s2, &opt, NULL, 0, gfree), 0);
    assert_int_equal(gpm_mgraph_n_segments(mg), 6);
    gpm_mgraph_destroy(mg);
    opt.radius = 1;
    /* directed extra segments: one way only (the duplicate 1-0 of 0-1 stays a segment of its own) */
    opt.extra_directed = 1;
    assert_int_equal(gpm_mgraph_build_extra(&mg, &X, s2, &opt, ex, 4, NULL), 0);
    assert_int_equal(gpm_mgraph_n_segments(mg), 4);
    gpm_mgraph_destroy(mg);
    const int g_only[4] = {GPM_MGRAPH_EXTRA_ONLY, 0, 0, 0};
    opt.radius = 15;
    assert_int_equal(gpm_mgraph_build_extra(&mg, &X, s2, &opt, NULL, 0, g_only), 0);
    assert_int_equal(gpm_mgraph_n_segments(mg), 4); /* 1-2, 2-3 both ways; 0 has no neighbours */
    gpm_mgraph_destroy(mg);
    opt.radius = 1;
    opt.extra_directed = 0;
    assert_int_equal(gpm_mgraph_build_extra(&mg, &X, s2, &opt, ex, 4, NULL), 0);
    gpm_mgraph_path_t *p = NULL;
    size_t np = 0;
    const int st = 0, en = 3;
    assert_int_equal(gpm_mgraph_search(mg, &st, 1, &en, 1, &p, &np), 0);
    assert_int_equal(np, 1);
    assert_int_equal(p[0].n_nodes, 4);
    gpm_mgraph_paths_free(p, np);
    gpm_mgraph_destroy(mg);
    const int bad[] = {2, 2};
    assert_int_equal(gpm_mgraph_build_extra(&mg, &X, s2, &opt, bad, 1, NULL), GPM_EUSAGE);
    const int out[] = {0, 4};
    assert_int_equal(gpm_mgraph_build_extra(&mg, &X, s2, &opt, out, 1, NULL), GPM_EUSAGE);
    assert_null(mg);
    gpm_mat_destroy(&X);
}

/* ---- the TGPDM-MG baseline ---- */

static void rot_up(int up, double a, const double *in, double *out)
{
    int f = (up + 1) % 3, l = (up + 2) % 3;
    out[up] = in[up];
    out[f] = cos(a) * in[f] - sin(a) * in[l];
    out[l] = sin(a) * in[f] + cos(a) * in[l];
}

static void test_pointcloud_distance(void **state)
{
    (void)state;
    enum { n = 7 };
    double p[3 * n], q[3 * n], d;
    unsigned s = 12345;
    for (int k = 0; k < 3 * n; k++) {
        s = s * 1103515245u + 12345u;
        p[k] = (double)(s >> 8) / (double)(1u << 24) * 4 - 2;
    }
    for (int up = 0; up < 3; up++) {
        /* a rigid motion about the up axis plus a planar shift is free */
        for (int k = 0; k < n; k++) {
            rot_up(up, 0.7, p + 3 * k, q + 3 * k);
            q[3 * k + (up + 1) % 3] += 3;
            q[3 * k + (up + 2) % 3] -= 1;
        }
        assert_int_equal(gpm_pointcloud_distance(p, q, n, up, &d), 0);
        assert_near(d, 0, 1e-12);
        /* a height shift is not */
        for (int k = 0; k < n; k++) q[3 * k + up] += 0.5;
        assert_int_equal(gpm_pointcloud_distance(p, q, n, up, &d), 0);
        assert_near(d, 0.25, 1e-12);
        /* a non-rigid change: brute force over the angle (the translation is the centroid gap) */
        for (int k = 0; k < n; k++) q[3 * k] += 0.3 * k * k / n, q[3 * k + 2] -= 0.2 * k;
        assert_int_equal(gpm_pointcloud_distance(p, q, n, up, &d), 0);
        double best = INFINITY;
        int f = (up + 1) % 3, l = (up + 2) % 3;
        for (int it = 0; it < 200000; it++) {
            double a = 2 * M_PI * it / 200000, r[3 * n], cp[2] = {0, 0}, cr[2] = {0, 0}, sum = 0;
            for (int k = 0; k < n; k++) rot_up(up, a, q + 3 * k, r + 3 * k);
            for (int k = 0; k < n; k++) {
                cp[0] += p[3 * k + f] / n, cp[1] += p[3 * k + l] / n;
                cr[0] += r[3 * k + f] / n, cr[1] += r[3 * k + l] / n;
            }
            for (int k = 0; k < n; k++) {
                double df = p[3 * k + f] - cp[0] - (r[3 * k + f] - cr[0]);
                double dl = p[3 * k + l] - cp[1] - (r[3 * k + l] - cr[1]);
                double du = p[3 * k + up] - r[3 * k + up];
                sum += df * df + dl * dl + du * du;
            }
            best = fmin(best, sum / n);
        }
        assert_true(d <= best + 1e-12);
        assert_near(d, best, 1e-6 * (1 + best));
    }
    assert_int_equal(gpm_pointcloud_distance(p, q, 0, 1, &d), 0);
    assert_near(d, 0, 0);
    assert_int_equal(gpm_pointcloud_distance(p, q, n, 3, &d), GPM_EUSAGE);
}

/* The fair baseline on a constructed pair with a known offset: a synth walk encoded in its
 * layout; A = frames 0..39 (walk), B = frames 20..59 (labelled jog), so B frame t is A frame
 * t + 20. End point A 20 -> B 7. Both candidates' poses are A's own frames (a blend that has not
 * started): the old seam cost compared those with A and gave 0 to both. The Kovar distance
 * compares the source frames an 8-frame blend mixes with the target frames: 0 for the candidate
 * whose target window is the same motion (fa = 28, fb = 15: B 8..15 = A 28..35), clearly more for
 * one 4 frames off (fb = 19); and lifting B by a known height h0 makes the aligned cost h0^2
 * exactly (the rigid planar alignment cannot remove height). */
static void test_tgpdm_picks_smallest_seam(void **state)
{
    (void)state;
    gpm_synth_opts_t so;
    gpm_synth_opts_init(&so);
    so.seconds = 2;
    gpm_clip_t *clip = NULL;
    assert_int_equal(gpm_synth_clip(&so, &clip), 0);
    assert_true(clip->nframes >= 60);
    gpm_layout_t L = {0};
    gpm_mat_t R = GPM_MAT_INIT;
    assert_int_equal(gpm_layout_build((const gpm_clip_t *const *)&clip, 1, 1e-6, &L), 0);
    assert_int_equal(gpm_feature_encode(&L, clip, &R, NULL), 0);
    const int D = R.cols;

    gpm_model_t *m = gpm_model_init();
    assert_non_null(m);
    m->skel = gpm_skeleton_dup(clip->skel);
    assert_int_equal(gpm_layout_dup(&m->layout, &L), 0);
    const int N = 80;
    assert_int_equal(gpm_mat_init(&m->Y, N, D), 0);
    assert_int_equal(gpm_mat_init(&m->X, N, 2), 0);
    for (int r = 0; r < N; r++) {
        int src = r < 40 ? r : r - 20;
        for (int d = 0; d < D; d++) GPM_AT(&m->Y, r, d) = GPM_AT(&R, src, d);
        GPM_AT(&m->X, r, 0) = cos(0.2 * src);
        GPM_AT(&m->X, r, 1) = sin(0.2 * src);
    }
    m->D = D;
    m->W = calloc((size_t)D, sizeof(double));
    for (int d = 0; d < D; d++) m->W[d] = 1;
    m->theta[0] = m->theta[1] = 1, m->theta[2] = 1e4;
    m->thetad[0] = m->thetad[1] = m->thetad[2] = 1, m->thetad[3] = 1e4;
    m->nseq = 2;
    m->seq = calloc(2, sizeof *m->seq);
    m->seq[0] = (gpm_model_seq_t){gpm_strdup("walk"), NULL, 0, 0, 0, 40, {{0, 0, 0}, 0}, 0};
    m->seq[1] = (gpm_model_seq_t){gpm_strdup("jog"), NULL, 0, 0, 40, 40, {{0, 0, 0}, 0}, 0};
    add_endpoint(m, 0, 20, 1, 7);
    const int to_off[2] = {12, 8}; /* bad (fb = 19), good (fb = 15), the bad one stored first */
    for (int c = 0; c < 2; c++) {
        double lat[16];
        for (int t = 0; t < 8; t++) lat[2 * t] = 0.1 * t, lat[2 * t + 1] = c;
        add_candidate(m, 0, 8, to_off[c], 8, lat);
        gpm_mat_t *Pz = &m->candidates[c].poses;
        gpm_mat_destroy(Pz);
        assert_int_equal(gpm_mat_init(Pz, 8, D), 0);
        for (int t = 0; t < 8; t++)
            for (int d = 0; d < D; d++) GPM_AT(Pz, t, d) = GPM_AT(&R, 28 + t, d);
    }
    m->stage = GPM_STAGE_PROJECTED;
    assert_int_equal(gpm_model_check(m), 0);

    double good, bad, h = gpm_skeleton_height(m->skel);
    assert_int_equal(gpm_stage_kovar_cost(m, 0, 28, 1, 15, 8, &good), 0);
    assert_int_equal(gpm_stage_kovar_cost(m, 0, 28, 1, 19, 8, &bad), 0);
    print_message("kovar A 28.. vs B ..15 (aligned) %.3g, vs B ..19 (4 frames off) %.3g (height %.1f)\n", good, bad, h);
    assert_true(good < 1e-10 * h * h);
    assert_true(bad > 1e-3 * h * h);

    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.min_action_s = 0;
    o.method = GPM_METHOD_TGPDM_MG;
    o.S = 10;
    assert_int_equal(gpm_stage_graph(m, &o), 0);
    assert_int_equal(m->npaths, 2);
    /* rank 0 is the aligned candidate (rows 80 + 8 ..): A 27, its 8 points, B 16 */
    int want[10] = {27};
    for (int t = 0; t < 8; t++) want[1 + t] = N + 8 + t;
    want[9] = 40 + 16;
    expect_nodes(&m->paths[0], want, 10);
    assert_true(m->paths[0].cost < 1e-10 * h * h);
    assert_near(m->paths[1].cost, bad, 1e-9 * bad);
    expect_roundtrip(m);

    /* a known offset: B lifted by h0 */
    const double h0 = 3.0;
    for (int r = 40; r < N; r++) GPM_AT(&m->Y, r, 0) += h0;
    assert_int_equal(gpm_stage_kovar_cost(m, 0, 28, 1, 15, 8, &good), 0);
    assert_near(good, h0 * h0, 1e-9 * h0 * h0);
    gpm_model_destroy(&m);
    gpm_layout_destroy(&L);
    gpm_mat_destroy(&R);
    gpm_clip_destroy(clip);
}

/* A matrix model (no skeleton): the mean squared pose distance of the pairs the blend mixes. B
 * frame t is A frame t + 3 (x0 = 0.1 (t + 3)); end point A 5 -> B 4, 3-frame candidates. The
 * aligned one (fb = 4: B 2..4 = A 5..7) costs 0; one 2 frames off (fb = 6) costs the mean over
 * t of 0.2^2 + (0.3 (xb^2 - xa^2))^2 with xa = 0.1 (5 + t), xb = xa + 0.2 (y = x0, x1,
 * x0 x1 + 0.3 x0^2, x1 = 0). */
static void test_tgpdm_matrix_model(void **state)
{
    (void)state;
    double xa[2 * 10], xb[2 * 10];
    for (int t = 0; t < 10; t++) {
        xa[2 * t] = 0.1 * t, xa[2 * t + 1] = 0;
        xb[2 * t] = 0.1 * (t + 3), xb[2 * t + 1] = 0;
    }
    seqdef_t sd[2] = {{"walk", 10, xa}, {"jog", 10, xb}};
    gpm_model_t *m = make_model(sd, 2);
    add_endpoint(m, 0, 5, 1, 4);
    double lat[6] = {0.5, 0, 0.6, 0, 0.7, 0};
    add_candidate(m, 0, 0, 2, 3, lat); /* off */
    add_candidate(m, 0, 0, 0, 3, lat); /* aligned */
    m->stage = GPM_STAGE_PROJECTED;
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.min_action_s = 0;
    o.method = GPM_METHOD_TGPDM_MG;
    o.S = 3;
    assert_int_equal(gpm_stage_graph(m, &o), 0);
    assert_int_equal(m->npaths, 2);
    assert_int_equal(m->paths[0].nodes[1], 20 + 3); /* the aligned candidate's first point */
    assert_int_equal(m->paths[0].nodes[0], 4);      /* A frame 4 */
    assert_int_equal(m->paths[0].nodes[4], 10 + 5); /* B frame 5 */
    assert_near(m->paths[0].cost, 0, 1e-24);
    double want = 0;
    for (int t = 0; t < 3; t++) {
        double a = 0.1 * (5 + t), b = a + 0.2, d2 = 0.3 * (b * b - a * a);
        want += (0.2 * 0.2 + d2 * d2) / 3;
    }
    assert_near(m->paths[1].cost, want, 1e-12);
    gpm_model_destroy(&m);
}

/* ---- prune stage ---- */

/* A path start -> augmented node mid -> end; its points hold the cost in the middle row. */
static void add_path(gpm_model_t *m, int from, int to, double cost, int start, int mid, int end)
{
    gpm_model_path_t *p = realloc(m->paths, (size_t)(m->npaths + 1) * sizeof *p);
    assert_non_null(p);
    m->paths = p;
    gpm_model_path_t *P = &p[m->npaths++];
    memset(P, 0, sizeof *P);
    P->from = from, P->to = to, P->cost = cost, P->rank = 0;
    P->nnodes = 3;
    P->nodes = malloc(3 * sizeof(int));
    P->nodes[0] = start, P->nodes[1] = mid, P->nodes[2] = end;
    assert_int_equal(gpm_mat_init(&P->points, 3, 2), 0);
    GPM_AT(&P->points, 1, 0) = cost;
}

/* Four two-frame sequences (N = 8) and eight paths at stage GRAPH, each through one candidate
 * frame. Ten candidates: one-frame ones at latent (10 + k, -k), k = 0..7 in order, except that an
 * empty candidate sits at index 3 and a two-frame one (latent (20, 0), (21, 0)) at index 6. So the
 * augmented ids are c0 8, c1 9, c2 10, c3 -, c4 11, c5 12, c6 13 14, c7 15, c8 16, c9 17 (18
 * points); path k (in added order) runs through id prune_mid[k]: c9 and the empty c3 are on no
 * path, and path 6 uses the second frame of c6. */
static const int prune_mid[8] = {8, 9, 10, 11, 12, 15, 14, 16};

static gpm_model_t *prune_model(void)
{
    double x[4] = {0, 0, 1, 1};
    seqdef_t sd[4] = {{"walk", 2, x}, {"jog", 2, x}, {"walk", 2, x}, {"jog", 2, x}};
    gpm_model_t *m = make_model(sd, 4);
    add_endpoint(m, 0, 0, 1, 0);
    for (int k = 0, c = 0; c < 10; c++) {
        if (c == 3) {
            add_candidate(m, 0, 0, 0, 0, NULL);
            continue;
        }
        if (c == 6) {
            const double two[4] = {20, 0, 21, 0};
            add_candidate(m, 0, 1, 1, 2, two);
            continue;
        }
        const double one[2] = {10 + k, -k};
        add_candidate(m, 0, k, k, 1, one);
        k++;
    }
    m->stage = GPM_STAGE_GRAPH;
    add_path(m, 0, 1, 3.0, 0, prune_mid[0], 2);
    add_path(m, 0, 1, 1.0, 1, prune_mid[1], 3);
    add_path(m, 2, 1, 2.0, 4, prune_mid[2], 2);
    add_path(m, 2, 3, 0.5, 5, prune_mid[3], 6);
    add_path(m, 1, 0, 4.0, 2, prune_mid[4], 0);
    add_path(m, 1, 2, 5.0, 3, prune_mid[5], 4);
    add_path(m, 3, 0, 1.5, 7, prune_mid[6], 1);
    add_path(m, 0, 1, 0.8, 0, prune_mid[7], 3);
    assert_int_equal(gpm_model_check(m), 0);
    return m;
}

static void test_prune_stage(void **state)
{
    (void)state;
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.min_action_s = 0; /* tiny sequences: these tests are about the graph, not the margins */
    gpm_model_t *m = prune_model();
    /* N^p = 1 (default): the cheapest walk -> jog (2 -> 3, 0.5) and jog -> walk (3 -> 0, 1.5) */
    assert_int_equal(gpm_stage_prune(m, &o), 0);
    assert_int_equal(m->stage, GPM_STAGE_PRUNED);
    assert_int_equal(m->npaths, 2);
    assert_int_equal(m->paths[0].from, 2);
    assert_int_equal(m->paths[0].to, 3);
    assert_true(m->paths[0].cost == 0.5);
    assert_int_equal(m->paths[1].from, 3);
    assert_int_equal(m->paths[1].to, 0);
    assert_true(m->paths[1].cost == 1.5);
    assert_int_equal(m->paths[0].rank, 0);
    assert_int_equal(m->paths[1].rank, 0);
    /* the payload travels with the path */
    assert_int_equal(m->paths[0].nodes[0], 5);
    assert_int_equal(m->paths[0].nodes[2], 6);
    assert_true(GPM_AT(&m->paths[0].points, 1, 0) == 0.5);
    /* only the candidates of the kept paths remain, in their order: c4 at (13, -3) (path 3, id 11)
     * and c6, whose second frame path 6 uses (id 14): renumbered to ids 8 and 9 + 1 */
    assert_int_equal(m->ncandidates, 2);
    assert_int_equal(m->candidates[0].length, 1);
    assert_int_equal(m->candidates[0].from_offset, 3);
    assert_int_equal(m->candidates[1].length, 2);
    assert_int_equal(m->paths[0].nodes[1], 8);
    assert_int_equal(m->paths[1].nodes[1], 10);
    double lat[2], pose[3];
    int seg, row;
    assert_int_equal(gpm_eval_node(m, m->paths[0].nodes[1], pose, lat, &seg, &row), 0);
    assert_true(lat[0] == 13 && lat[1] == -3 && pose[0] == 13 && pose[1] == -3);
    assert_int_equal(seg, m->nseq + 0);
    assert_int_equal(gpm_eval_node(m, m->paths[1].nodes[1], pose, lat, &seg, &row), 0);
    assert_true(lat[0] == 21 && lat[1] == 0);
    assert_int_equal(seg, m->nseq + 1);
    assert_int_equal(row, 1);
    expect_roundtrip(m);
    assert_int_equal(gpm_stage_prune(m, &o), GPM_EUSAGE); /* already pruned */
    gpm_model_destroy(&m);

    /* N^p = 3: walk -> jog keeps 0.5 (2->3), 0.8 and 1.0 (both 0->1);
     * jog -> walk keeps 1.5 (3->0), 4 (1->0), 5 (1->2); ordered by (from, to, cost), ranked by
     * cost within each action pair (so no two get one clip name) */
    m = prune_model();
    o.prune.per_pair = 3;
    assert_int_equal(gpm_stage_prune(m, &o), 0);
    assert_int_equal(m->npaths, 6);
    const int from[6] = {0, 0, 1, 1, 2, 3}, to[6] = {1, 1, 0, 2, 3, 0}, rank[6] = {1, 2, 1, 2, 0, 0};
    const double cost[6] = {0.8, 1.0, 4.0, 5.0, 0.5, 1.5};
    for (int k = 0; k < 6; k++) {
        assert_int_equal(m->paths[k].from, from[k]);
        assert_int_equal(m->paths[k].to, to[k]);
        assert_int_equal(m->paths[k].rank, rank[k]);
        assert_true(m->paths[k].cost == cost[k]);
    }
    expect_roundtrip(m);
    gpm_model_destroy(&m);

    /* N^p larger than any group keeps everything, re-ranked */
    m = prune_model();
    o.prune.per_pair = 10;
    assert_int_equal(gpm_stage_prune(m, &o), 0);
    assert_int_equal(m->npaths, 8);
    assert_int_equal(m->paths[2].rank, 4); /* walk -> jog: 0.5, 0.8, 1.0, 2.0 (2 -> 1), then 3.0 */
    assert_true(m->paths[2].cost == 3.0);
    assert_int_equal(m->ncandidates, 8); /* all but c3 (empty) and c9 (on no path) */
    expect_roundtrip(m);
    gpm_model_destroy(&m);
}

/* The candidates of m that no path runs through (asserting that every path node is inside the
 * augmented set). */
static int unused_candidates(const gpm_model_t *m)
{
    int N = m->X.rows, total = N, unused = 0;
    for (int c = 0; c < m->ncandidates; c++) total += m->candidates[c].latent.rows;
    unsigned char *used = calloc((size_t)m->ncandidates + 1, 1);
    assert_non_null(used);
    for (int p = 0; p < m->npaths; p++)
        for (int k = 0; k < m->paths[p].nnodes; k++) {
            int n = m->paths[p].nodes[k], seg = -1;
            assert_true(n >= 0 && n < total);
            assert_int_equal(gpm_eval_node(m, n, NULL, NULL, &seg, NULL), 0);
            if (seg >= m->nseq) used[seg - m->nseq] = 1;
        }
    for (int c = 0; c < m->ncandidates; c++) unused += !used[c];
    free(used);
    return unused;
}

/* keep_candidates keeps the file as it was; a node outside the augmented set is refused; a model
 * whose paths run through no candidate keeps none. */
static void test_prune_candidates(void **state)
{
    (void)state;
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.min_action_s = 0; /* tiny sequences: these tests are about the graph, not the margins */
    assert_int_equal(o.prune.keep_candidates, 0);
    gpm_model_t *m = prune_model();
    o.prune.keep_candidates = 1;
    assert_int_equal(gpm_stage_prune(m, &o), 0);
    assert_int_equal(m->ncandidates, 10);
    assert_int_equal(m->paths[0].nodes[1], prune_mid[3]);
    assert_int_equal(m->paths[1].nodes[1], prune_mid[6]);
    assert_int_equal(unused_candidates(m), 8); /* the check sees what keep_candidates keeps */
    gpm_model_destroy(&m);

    o.prune.keep_candidates = 0;
    m = prune_model();
    assert_int_equal(unused_candidates(m), 2);
    assert_int_equal(gpm_stage_prune(m, &o), 0);
    assert_int_equal(unused_candidates(m), 0);
    gpm_model_destroy(&m);

    m = prune_model();
    m->paths[3].nodes[1] = 18; /* one past the augmented set (8 samples + 10 candidate rows) */
    assert_int_equal(gpm_stage_prune(m, &o), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "node 18 is outside the augmented latent set of 18 points"));
    assert_int_equal(m->stage, GPM_STAGE_GRAPH); /* refused before anything changed */
    assert_int_equal(m->npaths, 8);
    assert_int_equal(m->ncandidates, 10);
    gpm_model_destroy(&m);

    m = prune_model();
    for (int p = 0; p < m->npaths; p++) m->paths[p].nodes[1] = m->paths[p].nodes[0];
    assert_int_equal(gpm_stage_prune(m, &o), 0);
    assert_int_equal(m->ncandidates, 0);
    assert_null(m->candidates);
    expect_roundtrip(m);
    gpm_model_destroy(&m);
}

/* ---- a small run of the whole pipeline ---- */

/* The eval report of m (stage GRAPH or later) as text, caller frees. */
static char *eval_text(const gpm_model_t *m)
{
    gpm_eval_opts_t eo;
    gpm_eval_t *e = NULL;
    gpm_str_t s = GPM_STR_INIT;
    gpm_eval_opts_init(&eo);
    assert_int_equal(gpm_eval_run(m, &eo, &e), 0);
    assert_int_equal(gpm_eval_report(e, m, &s), 0);
    gpm_eval_destroy(e);
    return s.s;
}

/* a (pruned, unused candidates dropped) and b (the same graph model pruned with keep_candidates)
 * hold the same paths; each node of a is the same latent point and pose, of the same candidate
 * (end point, offsets, method) and frame, as b's; eval agrees; after refit both have the same
 * refit set and paths, export the same clips, and eval as before the refit. */
static void expect_same_paths(gpm_model_t *a, gpm_model_t *b, const gpm_pipeline_opts_t *o)
{
    const int q = a->X.cols, D = a->D;
    assert_int_equal(a->npaths, b->npaths);
    assert_true(a->ncandidates < b->ncandidates);
    for (int p = 0; p < a->npaths; p++) {
        const gpm_model_path_t *A = &a->paths[p], *B = &b->paths[p];
        assert_int_equal(A->from, B->from);
        assert_int_equal(A->to, B->to);
        assert_int_equal(A->rank, B->rank);
        assert_true(A->cost == B->cost);
        assert_int_equal(A->nnodes, B->nnodes);
        assert_int_equal(A->points.rows, B->points.rows);
        assert_memory_equal(A->points.data, B->points.data, (size_t)A->points.rows * (size_t)q * sizeof(double));
        for (int k = 0; k < A->nnodes; k++) {
            double la[64], lb[64], pa[256], pb[256];
            int sa, ra, sb, rb;
            assert_true(q <= 64 && D <= 256);
            assert_int_equal(gpm_eval_node(a, A->nodes[k], pa, la, &sa, &ra), 0);
            assert_int_equal(gpm_eval_node(b, B->nodes[k], pb, lb, &sb, &rb), 0);
            assert_memory_equal(la, lb, (size_t)q * sizeof(double));
            assert_memory_equal(pa, pb, (size_t)D * sizeof(double));
            for (int d = 0; d < q; d++) assert_true(la[d] == GPM_AT(&A->points, k, d));
            assert_int_equal(ra, rb);
            if (sb < b->nseq) {
                assert_int_equal(sa, sb);
                assert_int_equal(A->nodes[k], B->nodes[k]);
                continue;
            }
            assert_true(sa >= a->nseq && sa < a->nseq + a->ncandidates);
            const gpm_model_candidate_t *CA = &a->candidates[sa - a->nseq], *CB = &b->candidates[sb - b->nseq];
            assert_int_equal(CA->endpoint, CB->endpoint);
            assert_int_equal(CA->from_offset, CB->from_offset);
            assert_int_equal(CA->to_offset, CB->to_offset);
            assert_int_equal(CA->length, CB->length);
            assert_string_equal(CA->method, CB->method);
        }
    }
    char *ea = eval_text(a), *eb = eval_text(b);
    assert_string_equal(ea, eb);
    free(eb);
    assert_int_equal(gpm_stage_refit(a, o), 0);
    assert_int_equal(gpm_stage_refit(b, o), 0);
    expect_roundtrip(a);
    /* eval finds each refit row's candidate with or without the unused ones: the same figures
     * as on the pruned model, whose node ids name the candidates */
    char *ra = eval_text(a), *rb = eval_text(b);
    assert_string_equal(ra, ea);
    assert_string_equal(rb, ea);
    free(ra);
    free(rb);
    free(ea);
    const gpm_model_refit_t *RA = &a->refit, *RB = &b->refit;
    assert_int_equal(RA->X.rows, RB->X.rows);
    assert_int_equal(RA->Y.rows, RB->Y.rows);
    assert_true(RA->X.rows > a->X.rows); /* the paths do add candidate points */
    assert_memory_equal(RA->X.data, RB->X.data, (size_t)RA->X.rows * (size_t)q * sizeof(double));
    assert_memory_equal(RA->Y.data, RB->Y.data, (size_t)RA->Y.rows * (size_t)D * sizeof(double));
    for (int p = 0; p < a->npaths; p++) {
        assert_memory_equal(a->paths[p].nodes, b->paths[p].nodes, (size_t)a->paths[p].nnodes * sizeof(int));
        gpm_clip_t *ca = NULL, *cb = NULL;
        assert_int_equal(gpm_export_path_clip(a, p, 10, 10, &ca, NULL), 0);
        assert_int_equal(gpm_export_path_clip(b, p, 10, 10, &cb, NULL), 0);
        assert_int_equal(ca->nframes, cb->nframes);
        assert_int_equal(ca->skel->nchan, cb->skel->nchan);
        assert_memory_equal(ca->data, cb->data, (size_t)ca->nframes * (size_t)ca->skel->nchan * sizeof(double));
        gpm_clip_destroy(ca);
        gpm_clip_destroy(cb);
    }
}

static gpm_clip_t *synth(gpm_synth_action_t a, double seconds, unsigned long seed)
{
    gpm_synth_opts_t so;
    gpm_clip_t *c = NULL;
    gpm_synth_opts_init(&so);
    so.action = a;
    so.seconds = seconds;
    so.seed = seed;
    assert_int_equal(gpm_synth_clip(&so, &c), 0);
    return c;
}

static gpm_model_t *dup_model(const gpm_model_t *m)
{
    gpm_str_t s = GPM_STR_INIT;
    gpm_model_t *d = NULL;
    assert_int_equal(gpm_model_write(m, &s), 0);
    assert_int_equal(gpm_model_parse("dup.xml", s.s, s.l, &d), 0);
    gpm_str_free(&s);
    return d;
}

static void check_paths(const gpm_model_t *m, int S)
{
    int act[16];
    assert_true(m->nseq <= 16);
    assert_int_equal(gpm_model_seq_actions(m, act), 2);
    int per[2][2] = {{0, 0}, {0, 0}};
    for (int k = 0; k < m->npaths; k++) {
        const gpm_model_path_t *p = &m->paths[k];
        assert_true(isfinite(p->cost) && p->cost >= 0);
        assert_true(p->nnodes >= 2);
        assert_int_equal(p->points.rows, p->nnodes);
        int s0 = p->nodes[0], s1 = p->nodes[p->nnodes - 1];
        const gpm_model_seq_t *A = &m->seq[p->from], *B = &m->seq[p->to];
        assert_true(s0 >= A->start && s0 < A->start + A->nframes);
        assert_true(s1 >= B->start && s1 < B->start + B->nframes);
        /* within S of one of the pair's end points */
        int ok = 0;
        for (int e = 0; e < m->nendpoints; e++) {
            const gpm_model_endpoint_t *E = &m->endpoints[e];
            if (E->a == p->from && E->b == p->to && abs(s0 - A->start - E->i) <= S && abs(s1 - B->start - E->j) <= S)
                ok = 1;
        }
        assert_true(ok);
        per[act[p->from]][act[p->to]]++;
    }
    assert_int_equal(per[0][0], 0);
    assert_int_equal(per[1][1], 0);
    assert_true(per[0][1] >= 1 && per[1][0] >= 1);
}

static void test_small_run(void **state)
{
    (void)state;
    if (!HAVE_FIT || !HAVE_CONSTRAIN || !HAVE_INTERPOLATE || !HAVE_PROJECT) {
        print_message("SKIPPED: fit/constrain/interpolate/project stages not linked yet\n");
        skip();
    }
    gpm_clip_t *clips[2] = {synth(GPM_SYNTH_WALK, 3, 1), synth(GPM_SYNTH_JOG, 3, 2)};
    const char *actions[2] = {"walk", "jog"};
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.min_action_s = 0; /* tiny sequences: these tests are about the graph, not the margins */
    o.iters = 30;
    o.constrain_iters = 20;
    o.S = 8;
    o.endpoints.max_per_pair = 2;
    gpm_model_t *m = NULL;
    double t0 = gpm_wall_seconds();
    assert_int_equal(gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, 2, &o, &m), 0);
    assert_int_equal(gpm_stage_endpoints(m, &o), 0);
    assert_true(m->nendpoints >= 2);
    int ab = 0, ba = 0;
    for (int e = 0; e < m->nendpoints; e++) {
        ab += m->endpoints[e].a == 0 && m->endpoints[e].b == 1;
        ba += m->endpoints[e].a == 1 && m->endpoints[e].b == 0;
    }
    assert_true(ab >= 1 && ab <= 2 && ba >= 1 && ba <= 2);
    double t1 = gpm_wall_seconds();
    assert_int_equal(gpm_stage_constrain(m, &o), 0);
    assert_int_equal(gpm_stage_interpolate(m, &o), 0);
    assert_int_equal(gpm_stage_project(m, &o), 0);
    assert_int_equal(m->stage, GPM_STAGE_PROJECTED);
    gpm_model_t *mb = dup_model(m);
    double t2 = gpm_wall_seconds();
    assert_int_equal(gpm_stage_graph(m, &o), 0);
    double t3 = gpm_wall_seconds();
    assert_int_equal(m->stage, GPM_STAGE_GRAPH);
    check_paths(m, o.S);
    int ngraph = m->npaths;
    assert_true(ngraph <= GPM_GRAPH_KEEP_PER_ENDPOINT * m->nendpoints);
    expect_roundtrip(m);
    gpm_model_t *mk = dup_model(m);
    assert_int_equal(gpm_stage_prune(m, &o), 0);
    assert_int_equal(m->stage, GPM_STAGE_PRUNED);
    assert_int_equal(m->npaths, 2); /* N^p = 1 per ordered action pair, two actions */
    check_paths(m, o.S);
    expect_roundtrip(m);
    assert_int_equal(unused_candidates(m), 0);
    o.prune.keep_candidates = 1;
    assert_int_equal(gpm_stage_prune(mk, &o), 0);
    o.prune.keep_candidates = 0;
    assert_true(unused_candidates(mk) > 0);
    gpm_model_t *mr = dup_model(m);
    expect_same_paths(mr, mk, &o);
    gpm_model_destroy(&mr);
    gpm_model_destroy(&mk);
    int cand = 0;
    for (int k = 0; k < m->npaths; k++)
        for (int t = 0; t < m->paths[k].nnodes; t++) cand += m->paths[k].nodes[t] >= m->X.rows;
    print_message("run: %d rows, %d end points, %d candidates; fit+endpoints %.2fs, constrain..project %.2fs, "
                  "graph %.2fs -> %d paths, pruned to %d (costs %.4g, %.4g; %d candidate points used)\n",
                  m->X.rows, m->nendpoints, m->ncandidates, t1 - t0, t2 - t1, t3 - t2, ngraph, m->npaths,
                  m->paths[0].cost, m->paths[1].cost, cand);

    /* the baseline on the same projected model */
    o.method = GPM_METHOD_TGPDM_MG;
    assert_int_equal(gpm_stage_graph(mb, &o), 0);
    check_paths(mb, o.S);
    for (int k = 0; k < mb->npaths; k++) {
        const gpm_model_path_t *p = &mb->paths[k];
        /* source sample, one candidate's rows in order, target sample */
        assert_true(p->nnodes >= 4);
        assert_true(p->nodes[1] >= mb->X.rows);
        for (int t = 2; t + 1 < p->nnodes; t++) assert_int_equal(p->nodes[t], p->nodes[t - 1] + 1);
    }
    gpm_model_t *mbk = dup_model(mb);
    assert_int_equal(gpm_stage_prune(mb, &o), 0);
    assert_int_equal(mb->npaths, 2);
    expect_roundtrip(mb);
    assert_int_equal(unused_candidates(mb), 0);
    o.prune.keep_candidates = 1;
    assert_int_equal(gpm_stage_prune(mbk, &o), 0);
    o.prune.keep_candidates = 0;
    gpm_model_t *mbr = dup_model(mb);
    expect_same_paths(mbr, mbk, &o);
    gpm_model_destroy(&mbr);
    gpm_model_destroy(&mbk);
    print_message("baseline: pruned costs %.4g, %.4g\n", mb->paths[0].cost, mb->paths[1].cost);
    gpm_model_destroy(&mb);
    gpm_model_destroy(&m);
    gpm_clip_destroy(clips[0]);
    gpm_clip_destroy(clips[1]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_seq_actions),
        cmocka_unit_test(test_endpoints_stage_crossing),
        cmocka_unit_test(test_extra_segments),
        cmocka_unit_test(test_graph_known_path),
        cmocka_unit_test(test_graph_variance_decides),
        cmocka_unit_test(test_graph_rejects),
        cmocka_unit_test(test_pointcloud_distance),
        cmocka_unit_test(test_tgpdm_picks_smallest_seam),
        cmocka_unit_test(test_tgpdm_matrix_model),
        cmocka_unit_test(test_prune_stage),
        cmocka_unit_test(test_prune_candidates),
        cmocka_unit_test(test_small_run),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
