/* test_particles: the mean rollout figures and the reachability experiment on constructed models
 * whose answer is known: a "lead" path that runs into a "loop" cycle, and a far cycle that
 * nothing leads to. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "particles.h"
#include "pipeline.h"
#include "prior.h"

#define LEAD 12   /* frames of the lead-in path */
#define LOOP 21   /* frames of the loop: one turn of 20 steps, closed (the last frame is the first) */
#define FAR 21    /* frames of the far cycle, the same */

static void put(gpm_model_t *m, int row, double x, double y, double z)
{
    GPM_AT(&m->X, row, 0) = x;
    GPM_AT(&m->X, row, 1) = y;
    GPM_AT(&m->X, row, 2) = z;
}

static void add_seq(gpm_model_t *m, int s, const char *action, int start, int n)
{
    m->seq[s].action = strdup(action);
    m->seq[s].start = start;
    m->seq[s].nframes = n;
    m->seq[s].first = 1;
    m->seq[s].last = n;
}

/* lead: a straight path rising from (1, -3.8) towards the loop's point (1, 0); loop: the unit
 * circle anticlockwise from (1, 0), 20 steps a turn; far: a circle of radius 1 about (8, 0)
 * (with_far = 0: only lead and loop). dyn_linear and dyn_precision set f_D's linear weight and
 * noise precision. */
static gpm_model_t *cycle_model(int with_far, double dyn_linear, double dyn_precision)
{
    gpm_model_t *m = gpm_model_init();
    assert_non_null(m);
    int N = LEAD + LOOP + (with_far ? FAR : 0), D = 4;
    m->stage = GPM_STAGE_FIT;
    m->nseq = with_far ? 3 : 2;
    m->seq = calloc((size_t)m->nseq, sizeof *m->seq);
    assert_non_null(m->seq);
    assert_int_equal(gpm_mat_init(&m->X, N, 3), 0);
    assert_int_equal(gpm_mat_init(&m->Y, N, D), 0);
    const double step = 2 * M_PI / 20;
    for (int t = 0; t < LEAD; t++) put(m, t, 1.0, -step * (LEAD - t), 0.02 * t);
    for (int t = 0; t < LOOP; t++) put(m, LEAD + t, cos(step * t), sin(step * t), 0.0);
    if (with_far)
        for (int t = 0; t < FAR; t++) put(m, LEAD + LOOP + t, 8.0 + cos(step * t), sin(step * t), 0.3);
    add_seq(m, 0, "lead", 0, LEAD);
    add_seq(m, 1, "loop", LEAD, LOOP);
    if (with_far) add_seq(m, 2, "far", LEAD + LOOP, FAR);
    for (int i = 0; i < N; i++) {
        double x = GPM_AT(&m->X, i, 0), y = GPM_AT(&m->X, i, 1), z = GPM_AT(&m->X, i, 2);
        GPM_AT(&m->Y, i, 0) = x;
        GPM_AT(&m->Y, i, 1) = y;
        GPM_AT(&m->Y, i, 2) = z;
        GPM_AT(&m->Y, i, 3) = x * y;
    }
    m->D = D;
    m->W = malloc((size_t)D * sizeof *m->W);
    assert_non_null(m->W);
    for (int d = 0; d < D; d++) m->W[d] = 1.0;
    m->theta[0] = 1.0;
    m->theta[1] = 1.0;
    m->theta[2] = 100.0;
    /* an RBF about two steps wide; the linear part carries the cycles' rotation */
    m->thetad[0] = dyn_linear;
    m->thetad[1] = 4.0;
    m->thetad[2] = 1.0;
    m->thetad[3] = dyn_precision;
    m->lambda = 1.0;
    return m;
}

static int action(const gpm_particles_result_t *r, const char *name)
{
    for (int a = 0; a < r->nactions; a++)
        if (strcmp(r->labels[a], name) == 0) return a;
    fail_msg("no action %s", name);
    return -1;
}

static void test_rollout_figures(void **state)
{
    (void)state;
    gpm_model_t *m = cycle_model(1, 1.0, 1e3);
    gpm_rollout_figures_t r;
    assert_int_equal(gpm_rollout_figures(m, 3.0, &r), 0);
    assert_int_equal(r.nactions, 3);
    for (int a = 0; a < r.nactions; a++) {
        printf("    %s: %d frames, moving %.2f (data %.2f), near %.2f, one-step %.3fx, step %.3f\n", r.labels[a], r.steps[a],
               r.moving[a], r.moving_data[a], r.near[a], r.onestep[a], r.step[a]);
        assert_true(r.moving_data[a] == 1.0); /* every constructed step has the same length */
    }
    /* the cycles carry their own motion: every step moves, every point stays on the cycle */
    int loop = 1, far = 2;
    assert_true(fabs(r.step[loop] - 2 * sin(M_PI / 20)) < 1e-12);
    assert_true(r.moving[loop] >= 0.95 && r.near[loop] >= 0.95 && r.onestep[loop] < 0.1);
    assert_true(r.moving[far] >= 0.95 && r.near[far] >= 0.95);
    gpm_model_destroy(&m);

    /* no linear part and a dynamics noise five times the RBF variance: the mean flow shrinks
     * towards zero and stalls, which the figures must show */
    m = cycle_model(1, 0.001, 0.2);
    gpm_rollout_figures_t s;
    assert_int_equal(gpm_rollout_figures(m, 3.0, &s), 0);
    printf("    noisy dynamics: loop moving %.2f near %.2f one-step %.2fx\n", s.moving[loop], s.near[loop], s.onestep[loop]);
    assert_true(s.moving[loop] < 0.5);
    assert_true(s.onestep[loop] > r.onestep[loop]);
    assert_int_equal(gpm_rollout_figures(m, 0.0, &s), GPM_EUSAGE);
    gpm_model_destroy(&m);
}

static void test_reachability(void **state)
{
    (void)state;
    gpm_model_t *m = cycle_model(1, 1.0, 1e3);
    gpm_particles_opts_t o;
    gpm_particles_opts_init(&o);
    o.n = 64;
    gpm_particles_result_t r, r2;
    /* the mean flow, and a tenth of the predictive noise (all of it scatters the particles of
     * this toy model: its f_D knows nothing off the three curves) */
    for (int noise = 0; noise <= 1; noise++) {
        o.noise = 0.1 * noise;
        assert_int_equal(gpm_particles_run(m, &o, &r), 0);
        assert_int_equal(r.steps, 2 * LOOP); /* the default: twice the longest sequence */
        int lead = action(&r, "lead"), loop = action(&r, "loop"), far = action(&r, "far");
        printf("    noise %d: lead->loop %.2f (median step %.1f), loop->lead %.2f, loop->far %.2f, far->loop %.2f, "
               "loop stays %.2f, far stays %.2f\n", noise, r.reached[lead][loop], r.median_steps[lead][loop],
               r.reached[loop][lead], r.reached[loop][far], r.reached[far][loop], r.reached[loop][loop], r.reached[far][far]);
        /* the lead runs into the loop, after about its own length */
        assert_true(r.reached[lead][loop] >= 0.9);
        assert_true(r.median_steps[lead][loop] >= 1 && r.median_steps[lead][loop] <= LEAD + 2);
        /* nothing leads out of a cycle: never back to the lead, never to the far cycle */
        assert_true(r.reached[loop][lead] == 0 && r.reached[loop][far] == 0);
        assert_true(r.reached[far][loop] == 0 && r.reached[far][lead] == 0);
        assert_true(isnan(r.median_steps[loop][far]));
        assert_true(r.reached[loop][loop] >= 0.9 && r.reached[far][far] >= 0.9);
        /* seeded: the same seed gives the same figures */
        assert_int_equal(gpm_particles_run(m, &o, &r2), 0);
        assert_memory_equal(r.reached, r2.reached, sizeof r.reached);
    }
    /* where the sequences end: the lead's last point (1, -step, 0.22) lies nearest the loop's
     * point at angle -step, the far cycle's last (9, 0, 0.3) nearest the loop's (1, 0, 0) */
    {
        const double step = 2 * M_PI / 20;
        int lead = action(&r, "lead"), far = action(&r, "far");
        double lead_end = sqrt((1 - cos(step)) * (1 - cos(step)) + (step - sin(step)) * (step - sin(step)) + 0.22 * 0.22);
        printf("    ends: lead %.3f, far %.3f spacings from another action\n", r.end_other[lead], r.end_other[far]);
        assert_true(fabs(r.end_other[lead] - lead_end / r.spacing) < 1e-9);
        assert_true(fabs(r.end_other[far] - sqrt(64 + 0.09) / r.spacing) < 1e-9);
    }
    /* hold longer than the run: nobody can reach anything */
    o.hold = 3 * LOOP;
    o.steps = 2 * LOOP;
    assert_int_equal(gpm_particles_run(m, &o, &r), 0);
    assert_true(r.reached[0][1] == 0.0);
    o.hold = 0;
    assert_int_equal(gpm_particles_run(m, &o, &r), GPM_EUSAGE);
    gpm_model_destroy(&m);
}

/* A refit model whose kept path joins the lead's end to the far cycle: its points belong to no
 * action, its edges carry the flow, so the far cycle becomes reachable from the lead, which
 * without the path runs into the loop (test_reachability). */
static void test_reachability_refit_path(void **state)
{
    (void)state;
    gpm_model_t *m = cycle_model(1, 1.0, 1e3);
    int N = m->X.rows, K = 14; /* path points from the lead's end to the far cycle's (7, 0, 0.3) */
    m->stage = GPM_STAGE_REFIT;
    m->refit.nbase = N;
    assert_int_equal(gpm_mat_init(&m->refit.X, N + K, 3), 0);
    assert_int_equal(gpm_mat_init(&m->refit.Y, N + K, m->D), 0);
    for (int c = 0; c < 3; c++)
        for (int i = 0; i < N; i++) GPM_AT(&m->refit.X, i, c) = GPM_AT(&m->X, i, c);
    for (int c = 0; c < m->D; c++)
        for (int i = 0; i < N; i++) GPM_AT(&m->refit.Y, i, c) = GPM_AT(&m->Y, i, c);
    for (int k = 0; k < K; k++) {
        double u = (k + 1.0) / (K + 1), x0 = GPM_AT(&m->X, LEAD - 1, 0), y0 = GPM_AT(&m->X, LEAD - 1, 1);
        double z0 = GPM_AT(&m->X, LEAD - 1, 2), x = x0 + u * (7.0 - x0), y = (1 - u) * y0, z = z0 + u * (0.3 - z0);
        GPM_AT(&m->refit.X, N + k, 0) = GPM_AT(&m->refit.Y, N + k, 0) = x;
        GPM_AT(&m->refit.X, N + k, 1) = GPM_AT(&m->refit.Y, N + k, 1) = y;
        GPM_AT(&m->refit.X, N + k, 2) = GPM_AT(&m->refit.Y, N + k, 2) = z;
        GPM_AT(&m->refit.Y, N + k, 3) = x * y;
    }
    m->refit.W = malloc((size_t)m->D * sizeof(double));
    assert_non_null(m->refit.W);
    for (int d = 0; d < m->D; d++) m->refit.W[d] = 1.0;
    memcpy(m->refit.theta, m->theta, sizeof m->theta);
    memcpy(m->refit.thetad, m->thetad, sizeof m->thetad);
    /* the path leaves the lead's last frame and enters the far cycle at (7, 0, 0.3) (row
     * LEAD + LOOP + 10) */
    m->npaths = 1;
    m->paths = calloc(1, sizeof *m->paths);
    assert_non_null(m->paths);
    m->paths[0].from = 0;
    m->paths[0].to = 2;
    m->paths[0].nnodes = K + 2;
    m->paths[0].nodes = malloc((size_t)(K + 2) * sizeof(int));
    assert_non_null(m->paths[0].nodes);
    m->paths[0].nodes[0] = LEAD - 1;
    for (int k = 0; k < K; k++) m->paths[0].nodes[k + 1] = N + k;
    m->paths[0].nodes[K + 1] = LEAD + LOOP + 10;
    gpm_particles_opts_t o;
    gpm_particles_opts_init(&o);
    o.n = 64;
    o.noise = 0;
    gpm_particles_result_t r;
    assert_int_equal(gpm_particles_run(m, &o, &r), 0);
    printf("    with a refit path lead -> far: lead->far %.2f (median step %.1f), lead->loop %.2f, far->lead %.2f\n",
           r.reached[0][2], r.median_steps[0][2], r.reached[0][1], r.reached[2][0]);
    /* most particles take the path: the lead's last frame has no step of its own, only the path's;
     * the path's own points never count as an action, and nothing comes back */
    assert_true(r.reached[0][2] >= 0.5);
    assert_true(r.median_steps[0][2] > LEAD);
    assert_true(r.reached[2][0] == 0.0 && r.reached[2][1] == 0.0);
    gpm_model_destroy(&m);
}

/* A refit model of cycle_model(1, ...) with one path from the lead into the far cycle: nodes
 * start (a lead frame), nhead points just beside the lead frames after it, K points of a straight
 * line from the lead's end to the far cycle's (7, 0, 0.3), ntail points just beside the far
 * frames 10.. and the far frame after them. */
static gpm_model_t *refit_path_model(int nhead, int ntail, int K)
{
    gpm_model_t *m = cycle_model(1, 1.0, 1e3);
    int N = m->X.rows, P = nhead + K + ntail, n = 0;
    m->stage = GPM_STAGE_REFIT;
    m->refit.nbase = N;
    assert_int_equal(gpm_mat_init(&m->refit.X, N + P, 3), 0);
    assert_int_equal(gpm_mat_init(&m->refit.Y, N + P, m->D), 0);
    for (int c = 0; c < 3; c++)
        for (int i = 0; i < N; i++) GPM_AT(&m->refit.X, i, c) = GPM_AT(&m->X, i, c);
    double pts[64][3];
    for (int k = 0; k < nhead; k++)
        for (int c = 0; c < 3; c++) pts[n + k][c] = GPM_AT(&m->X, LEAD - nhead + k, c) + (c == 0 ? 0.01 : 0);
    n += nhead;
    double x0 = GPM_AT(&m->X, LEAD - 1, 0), y0 = GPM_AT(&m->X, LEAD - 1, 1), z0 = GPM_AT(&m->X, LEAD - 1, 2);
    for (int k = 0; k < K; k++, n++) {
        double u = (k + 1.0) / (K + 1);
        pts[n][0] = x0 + u * (7.0 - x0);
        pts[n][1] = (1 - u) * y0;
        pts[n][2] = z0 + u * (0.3 - z0);
    }
    for (int k = 0; k < ntail; k++, n++)
        for (int c = 0; c < 3; c++) pts[n][c] = GPM_AT(&m->X, LEAD + LOOP + 10 + k, c) + (c == 0 ? 0.01 : 0);
    for (int k = 0; k < P; k++)
        for (int c = 0; c < 3; c++) GPM_AT(&m->refit.X, N + k, c) = pts[k][c];
    m->npaths = 1;
    m->paths = calloc(1, sizeof *m->paths);
    assert_non_null(m->paths);
    m->paths[0].from = 0;
    m->paths[0].to = 2;
    m->paths[0].nnodes = P + 2;
    m->paths[0].nodes = malloc((size_t)(P + 2) * sizeof(int));
    assert_non_null(m->paths[0].nodes);
    m->paths[0].nodes[0] = LEAD - 1 - nhead;
    for (int k = 0; k < P; k++) m->paths[0].nodes[k + 1] = N + k;
    m->paths[0].nodes[P + 1] = LEAD + LOOP + 10 + ntail;
    return m;
}

/* f_D chains only the span of a path that has left its source and not yet reached its target:
 * the nodes beside the lead's frames and beside the far cycle's are left out, the span entered
 * from the lead frame nearest its last such node and left into the far frame nearest the first;
 * a path that leaves at once, and any path with eps 0, is chained whole. */
static void test_refit_path_span(void **state)
{
    (void)state;
    int K = 14, h, t, ra, rb;
    for (int v = 0; v < 2; v++) {
        int nh = v ? 3 : 0, nt = v ? 2 : 0;
        gpm_model_t *m = refit_path_model(nh, nt, K);
        double eps;
        assert_int_equal(gpm_median_nn_distance(&m->X, &eps), 0);
        int n = m->paths[0].nnodes;
        assert_int_equal(gpm_refit_path_span(m, 0, eps, &h, &t, &ra, &rb), 0);
        printf("    path of %d nodes (%d beside the lead, %d beside the far cycle): span %d..%d, from row %d into row %d\n", n, nh,
               nt, h + 1, t + 1, ra + 1, rb + 1);
        if (!v) {
            assert_true(h == 0 && t == n - 1 && ra == m->paths[0].nodes[0] && rb == m->paths[0].nodes[n - 1]);
        } else {
            assert_int_equal(h, nh);
            assert_int_equal(t, nh + K + 1);
            assert_int_equal(ra, LEAD - 1);
            assert_int_equal(rb, LEAD + LOOP + 10);
        }
        /* f_D's pairs: the sequences' and the span's */
        int *in = NULL, *out = NULL, np = 0, ns = 0;
        assert_int_equal(gpm_model_refit_dynamics_pairs(m, &in, &out, &np, &ns), 0);
        assert_int_equal(np - ns, t - h);
        assert_int_equal(in[ns], ra);
        assert_int_equal(out[np - 1], rb);
        free(in);
        free(out);
        assert_int_equal(gpm_refit_path_span(m, 0, 0.0, &h, &t, &ra, &rb), 0);
        assert_true(h == 0 && t == n - 1);
        m->paths[0].nodes[1] = m->refit.X.rows;
        assert_int_equal(gpm_refit_path_span(m, 0, eps, &h, &t, &ra, &rb), GPM_EDATA);
        gpm_model_destroy(&m);
    }
}

/* The refit's f_D width: with a dynamics kernel far wider than the path's turn (inverse width
 * 0.05: a length scale of 14 loop steps), the mean flow from the lead does not follow the path
 * into the far cycle; the width the refit chooses by the held-out one-step errors does. */
static void test_refit_width(void **state)
{
    (void)state;
    gpm_model_t *m = refit_path_model(0, 0, 14);
    for (int i = 0; i < m->X.rows; i++)
        for (int c = 0; c < m->D; c++) GPM_AT(&m->refit.Y, i, c) = GPM_AT(&m->Y, i, c);
    for (int i = m->X.rows; i < m->refit.X.rows; i++)
        for (int c = 0; c < m->D; c++) GPM_AT(&m->refit.Y, i, c) = c < 3 ? GPM_AT(&m->refit.X, i, c) : GPM_AT(&m->refit.X, i, 0) * GPM_AT(&m->refit.X, i, 1);
    m->refit.W = malloc((size_t)m->D * sizeof(double));
    assert_non_null(m->refit.W);
    for (int d = 0; d < m->D; d++) m->refit.W[d] = 1.0;
    m->thetad[1] = 0.05;
    memcpy(m->refit.theta, m->theta, sizeof m->theta);
    memcpy(m->refit.thetad, m->thetad, sizeof m->thetad);
    gpm_particles_opts_t o;
    gpm_particles_opts_init(&o);
    o.n = 64;
    o.noise = 0;
    gpm_particles_result_t r0, r1;
    assert_int_equal(gpm_particles_run(m, &o, &r0), 0);
    assert_int_equal(gpm_refit_choose_width(m), 0);
    assert_int_equal(gpm_particles_run(m, &o, &r1), 0);
    printf("    inverse width %g: lead->far %.2f; chosen %g: lead->far %.2f\n", m->thetad[1], r0.reached[0][2], m->refit.thetad[1],
           r1.reached[0][2]);
    assert_true(m->refit.thetad[1] > m->thetad[1]);
    assert_true(r1.reached[0][2] > r0.reached[0][2] + 0.3);
    gpm_model_destroy(&m);
}

/* One step: the mean flow moves a loop point to the next one; a noisy step scatters about it with
 * the predictive spread, and needs its buffers. */
static void test_step(void **state)
{
    (void)state;
    gpm_model_t *m = cycle_model(0, 1.0, 1e3);
    gpm_prior_t *p = NULL;
    assert_int_equal(gpm_prior_init(m, GPM_PRIOR_FIT, &p), 0);
    const gpm_gp_t *fd = gpm_prior_gp_step(p);
    gpm_mat_t P;
    assert_int_equal(gpm_mat_init(&P, 200, 3), 0);
    for (int i = 0; i < 200; i++)
        for (int c = 0; c < 3; c++) GPM_AT(&P, i, c) = GPM_AT(&m->X, LEAD + 3, c);
    assert_int_equal(gpm_particles_step(fd, m->thetad[3], 0, &P, NULL, NULL), 0);
    for (int c = 0; c < 3; c++) assert_true(fabs(GPM_AT(&P, 0, c) - GPM_AT(&m->X, LEAD + 4, c)) < 0.02);
    for (int i = 0; i < 200; i++)
        for (int c = 0; c < 3; c++) GPM_AT(&P, i, c) = GPM_AT(&m->X, LEAD + 3, c);
    double var[200], sd2 = 0;
    gpm_rng_t rng;
    gpm_rng_seed(&rng, 5);
    assert_int_equal(gpm_particles_step(fd, m->thetad[3], 1.0, &P, var, &rng), 0);
    for (int i = 0; i < 200; i++) {
        double d = GPM_AT(&P, i, 0) - GPM_AT(&m->X, LEAD + 4, 0);
        sd2 += d * d / 200;
    }
    double want = var[0] + 1.0 / m->thetad[3];
    printf("    noisy step: spread %.3g, predictive variance %.3g\n", sd2, want);
    assert_true(sd2 > 0.5 * want && sd2 < 2 * want);
    assert_int_equal(gpm_particles_step(fd, m->thetad[3], 1.0, &P, NULL, &rng), GPM_EUSAGE);
    gpm_mat_destroy(&P);
    gpm_prior_destroy(p);
    gpm_model_destroy(&m);
}

static void test_actions_and_spacing(void **state)
{
    (void)state;
    gpm_model_t *m = cycle_model(0, 1.0, 1e3);
    char labels[GPM_PARTICLES_MAX_ACTIONS][64];
    int sa[2];
    assert_int_equal(gpm_model_actions(m, labels, sa), 2);
    assert_string_equal(labels[1], "loop");
    assert_int_equal(sa[1], 1);
    /* every point of the constructed model is one step from its neighbour */
    double s;
    assert_int_equal(gpm_median_nn_distance(&m->X, &s), 0);
    assert_true(fabs(s - 2 * sin(M_PI / 20)) < 1e-9);
    gpm_model_destroy(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_actions_and_spacing),
        cmocka_unit_test(test_step),
        cmocka_unit_test(test_rollout_figures),
        cmocka_unit_test(test_reachability),
        cmocka_unit_test(test_reachability_refit_path),
        cmocka_unit_test(test_refit_path_span),
        cmocka_unit_test(test_refit_width),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
