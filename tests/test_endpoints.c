/* test_endpoints.c: eq. (1) transition end points on constructed trajectories whose minima are
 * known by construction. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "endpoint_search.h"
#include "pipeline.h"
#include "synth.h"

#define assert_near(a, b, eps) assert_near_at((a), (b), (eps), __FILE__, __LINE__)
static void assert_near_at(double a, double b, double eps, const char *file, int line)
{
    if (!(fabs(a - b) <= eps)) {
        print_error("%.17g != %.17g (eps %g)\n", a, b, eps);
        _fail(file, line);
    }
}

enum { T = 60 };

/* Sequence A (action 0, rows 0..59): x_i = (0.1 i, 0). Sequence B (action 1, rows 60..119):
 * x_j = (0.1 j, h_j), so |x_i - x_j| = sqrt(0.01 (i-j)^2 + h_j^2): in every column the cost grows
 * with |i - j|, and the grid minima are exactly the diagonal cells where h has a local minimum.
 * h has three dips: frame 20 (depth 0.01), frame 24 (0), frame 45 (0.02). Dips 20 and 24 are
 * 4 frames apart: with min_separation 10 they collapse onto the deeper one, 24.
 * V is given: vel_b(j) is B's velocity at frame j; A's is (0.1, 0). */
static double h_of(int j)
{
    double a = 0.05 * abs(j - 20) + 0.01, b = 0.05 * abs(j - 24), c = 0.05 * abs(j - 45) + 0.02;
    double m = a < b ? a : b;
    return m < c ? m : c;
}

static void build(gpm_mat_t *X, gpm_mat_t *V, int *action, int *seq, double (*h)(int),
                  double vb_y_before30)
{
    assert_int_equal(gpm_mat_init(X, 2 * T, 2), 0);
    assert_int_equal(gpm_mat_init(V, 2 * T, 2), 0);
    for (int i = 0; i < T; i++) {
        GPM_AT(X, i, 0) = 0.1 * i;
        GPM_AT(X, i, 1) = 0;
        GPM_AT(V, i, 0) = 0.1;
        GPM_AT(V, i, 1) = 0;
        action[i] = 0;
        GPM_AT(X, T + i, 0) = 0.1 * i;
        GPM_AT(X, T + i, 1) = h(i);
        GPM_AT(V, T + i, 0) = 0.1;
        GPM_AT(V, T + i, 1) = i < 30 ? vb_y_before30 : 0;
        action[T + i] = 1;
    }
    seq[0] = 0;
    seq[1] = T;
    seq[2] = 2 * T;
}

static void test_endpoints_known_minima(void **state)
{
    (void)state;
    gpm_mat_t X = GPM_MAT_INIT, V = GPM_MAT_INIT;
    int action[2 * T], seq[3];
    build(&X, &V, action, seq, h_of, 0);
    double mu_x, mu_v;
    assert_int_equal(gpm_endpoints_means(&X, &V, &mu_x, &mu_v), 0);
    /* mean of the row norms, recomputed */
    double sx = 0;
    for (int r = 0; r < 2 * T; r++) sx += hypot(GPM_AT(&X, r, 0), GPM_AT(&X, r, 1));
    assert_near(mu_x, sx / (2 * T), 1e-12);
    assert_near(mu_v, 0.1, 1e-15);

    gpm_endpoints_opts_t o;
    gpm_endpoints_opts_init(&o);
    assert_int_equal(o.min_separation, 10);
    gpm_endpoint_t *e = NULL;
    size_t n = 0;
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), 0);
    assert_int_equal((int)n, 4);
    /* 0 -> 1: (24, 84) cost 0 first, (45, 105) next; (20, 80) collapsed into (24, 84) */
    assert_int_equal(e[0].action_a, 0);
    assert_int_equal(e[0].action_b, 1);
    assert_int_equal(e[0].frame_i, 24);
    assert_int_equal(e[0].frame_j, T + 24);
    assert_near(e[0].cost, 0, 1e-15);
    assert_int_equal(e[1].action_a, 0);
    assert_int_equal(e[1].frame_i, 45);
    assert_int_equal(e[1].frame_j, T + 45);
    assert_near(e[1].cost, 0.02 / mu_x, 1e-12);
    /* 1 -> 0: the mirror (leave B at 84, enter A at 24) */
    assert_int_equal(e[2].action_a, 1);
    assert_int_equal(e[2].action_b, 0);
    assert_int_equal(e[2].frame_i, T + 24);
    assert_int_equal(e[2].frame_j, 24);
    assert_int_equal(e[3].frame_i, T + 45);
    assert_int_equal(e[3].frame_j, 45);
    assert_true(e[2].cost == e[0].cost && e[3].cost == e[1].cost);
    free(e);

    /* separation 3 < 4: the shallow dip at 20 survives, sorted between the other two */
    o.min_separation = 3;
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), 0);
    assert_int_equal((int)n, 6);
    assert_int_equal(e[0].frame_i, 24);
    assert_int_equal(e[1].frame_i, 20);
    assert_int_equal(e[1].frame_j, T + 20);
    assert_near(e[1].cost, 0.01 / mu_x, 1e-12);
    assert_int_equal(e[2].frame_i, 45);
    free(e);

    /* the cap K keeps the cheapest per ordered pair */
    o.min_separation = 10;
    o.max_per_pair = 1;
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), 0);
    assert_int_equal((int)n, 2);
    assert_int_equal(e[0].frame_i, 24);
    assert_int_equal(e[1].frame_i, T + 24);
    free(e);
    gpm_mat_destroy(&X);
    gpm_mat_destroy(&V);
}

/* Velocities matter: B drifts upward (v_y = 0.005) before frame 30, so the dip at 24 pays
 * |v_a - v_b| / mu_v and the dip at 45 (matching velocity) becomes the cheapest. (The velocity
 * step also makes (30, 90) a local minimum, cost 0.3 / mu_x; it lies 6 frames from (24, 84) and is
 * suppressed by it.) */
static void test_endpoints_velocity_term(void **state)
{
    (void)state;
    gpm_mat_t X = GPM_MAT_INIT, V = GPM_MAT_INIT;
    int action[2 * T], seq[3];
    build(&X, &V, action, seq, h_of, 0.005);
    double mu_x, mu_v;
    assert_int_equal(gpm_endpoints_means(&X, &V, &mu_x, &mu_v), 0);
    gpm_endpoints_opts_t o;
    gpm_endpoints_opts_init(&o);
    gpm_endpoint_t *e = NULL;
    size_t n = 0;
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), 0);
    assert_int_equal((int)n, 4);
    assert_int_equal(e[0].frame_i, 45);
    assert_near(e[0].cost, 0.02 / mu_x, 1e-12);
    assert_int_equal(e[1].frame_i, 24);
    assert_near(e[1].cost, 0.005 / mu_v, 1e-12);
    assert_int_equal(e[2].frame_i, T + 45);
    assert_int_equal(e[3].frame_i, T + 24);
    free(e);
    /* without suppression the step minimum shows up, after the (penalised) dips 24 and 20 */
    o.min_separation = 0;
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), 0);
    assert_int_equal((int)n, 8);
    assert_int_equal(e[0].frame_i, 45);
    assert_int_equal(e[1].frame_i, 24);
    assert_int_equal(e[2].frame_i, 20);
    assert_near(e[2].cost, 0.01 / mu_x + 0.005 / mu_v, 1e-12);
    assert_int_equal(e[3].frame_i, 30);
    assert_int_equal(e[3].frame_j, T + 30);
    assert_near(e[3].cost, 0.3 / mu_x, 1e-12);
    free(e);
    gpm_mat_destroy(&X);
    gpm_mat_destroy(&V);
}

/* Two crossing straight lines: A along x, C along y, crossing at A frame 20 and C frame 15 with
 * constant different velocities: one minimum, at the crossing. A second sequence of action 0 and
 * a sequence of action 2 show that same-action sequences are never paired and that each action
 * pair gets its own list. */
static void test_endpoints_crossing_and_pairs(void **state)
{
    (void)state;
    enum { NA = 40, NC = 30, NA2 = 12, ND = 10, N = NA + NC + NA2 + ND };
    gpm_mat_t X = GPM_MAT_INIT, V = GPM_MAT_INIT;
    assert_int_equal(gpm_mat_init(&X, N, 2), 0);
    assert_int_equal(gpm_mat_init(&V, N, 2), 0);
    int action[N], seq[5] = {0, NA, NA + NC, NA + NC + NA2, N};
    for (int r = 0; r < N; r++) {
        double x = 0, y = 0, vx = 0, vy = 0;
        if (r < NA) { /* action 0: crosses the origin at frame 20 */
            x = 0.1 * (r - 20);
            vx = 0.1;
            action[r] = 0;
        } else if (r < NA + NC) { /* action 1: crosses the origin at its frame 15 */
            y = 0.1 * (r - NA - 15);
            vy = 0.1;
            action[r] = 1;
        } else if (r < NA + NC + NA2) { /* action 0 again, far away */
            x = 10 + 0.1 * (r - NA - NC);
            y = 10;
            vx = 0.1;
            action[r] = 0;
        } else { /* action 2, far away on the other side */
            x = -10;
            y = -10 + 0.1 * (r - NA - NC - NA2);
            vy = 0.1;
            action[r] = 2;
        }
        GPM_AT(&X, r, 0) = x;
        GPM_AT(&X, r, 1) = y;
        GPM_AT(&V, r, 0) = vx;
        GPM_AT(&V, r, 1) = vy;
    }
    gpm_endpoints_opts_t o;
    gpm_endpoints_opts_init(&o);
    o.max_per_pair = 0; /* no cap: every surviving minimum shows */
    gpm_endpoint_t *e = NULL;
    size_t n = 0;
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 4, &o, &e, &n), 0);
    assert_true(n >= 2);
    int seen01 = 0;
    for (size_t k = 0; k < n; k++) {
        assert_true(e[k].action_a != e[k].action_b);
        assert_true(action[e[k].frame_i] == e[k].action_a && action[e[k].frame_j] == e[k].action_b);
        if (k) { /* ordered by pair, then cost */
            int pa = e[k - 1].action_a * 10 + e[k - 1].action_b, pb = e[k].action_a * 10 + e[k].action_b;
            assert_true(pa < pb || (pa == pb && e[k - 1].cost <= e[k].cost));
        }
        if (e[k].action_a == 0 && e[k].action_b == 1 && e[k].frame_i < NA) {
            /* the crossing sequence pair has exactly one minimum, the crossing */
            assert_int_equal(e[k].frame_i, 20);
            assert_int_equal(e[k].frame_j, NA + 15);
            seen01++;
        }
    }
    assert_int_equal(seen01, 1);
    assert_true(e[0].action_a == 0 && e[0].action_b == 1 && e[0].frame_i == 20);
    free(e);
    gpm_mat_destroy(&X);
    gpm_mat_destroy(&V);
}

/* A goes out and back along x (frames 0..50, at x = 1 on frames 10 and 40); B1 (rows 51..80) and
 * B2 (rows 81..110), both action 1, run up the line x = 1 and cross A's path at B1's last frame
 * and B2's first. Velocities are all equal, so only positions count. Minima 30 frames apart in i
 * with the same j must both survive, and so must minima of different sequence pairs one row apart. */
static void test_endpoints_separation_rules(void **state)
{
    (void)state;
    enum { NA = 51, NB = 30, N = NA + 2 * NB };
    gpm_mat_t X = GPM_MAT_INIT, V = GPM_MAT_INIT;
    assert_int_equal(gpm_mat_init(&X, N, 2), 0);
    assert_int_equal(gpm_mat_init(&V, N, 2), 0);
    int action[N], seq[4] = {0, NA, NA + NB, N};
    for (int r = 0; r < N; r++) {
        if (r < NA) {
            GPM_AT(&X, r, 0) = r <= 25 ? 0.1 * r : 0.1 * (50 - r);
            action[r] = 0;
        } else if (r < NA + NB) {
            GPM_AT(&X, r, 0) = 1.0;
            GPM_AT(&X, r, 1) = 0.1 * (r - NA - (NB - 1));
            action[r] = 1;
        } else {
            GPM_AT(&X, r, 0) = 1.0;
            GPM_AT(&X, r, 1) = 0.1 * (r - NA - NB);
            action[r] = 1;
        }
        GPM_AT(&V, r, 0) = 0.1;
    }
    gpm_endpoints_opts_t o;
    gpm_endpoints_opts_init(&o);
    gpm_endpoint_t *e = NULL;
    size_t n = 0;
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 3, &o, &e, &n), 0);
    assert_int_equal((int)n, 8);
    const int want[4][2] = {{10, NA + NB - 1}, {10, NA + NB}, {40, NA + NB - 1}, {40, NA + NB}};
    for (int k = 0; k < 4; k++) {
        assert_int_equal(e[k].action_a, 0);
        assert_int_equal(e[k].frame_i, want[k][0]);
        assert_int_equal(e[k].frame_j, want[k][1]);
        assert_true(e[k].cost == 0);
        /* 1 -> 0 sorted on its own (i, j): B rows first */
        assert_int_equal(e[4 + k].action_a, 1);
    }
    assert_int_equal(e[4].frame_i, NA + NB - 1);
    assert_int_equal(e[4].frame_j, 10);
    assert_int_equal(e[5].frame_i, NA + NB - 1);
    assert_int_equal(e[5].frame_j, 40);
    assert_int_equal(e[6].frame_i, NA + NB);
    assert_int_equal(e[6].frame_j, 10);
    free(e);
    gpm_mat_destroy(&X);
    gpm_mat_destroy(&V);
}

/* A pauses at the origin on frames 5..9, B passes through it at its frame 7: a flat valley of
 * cost 0. Every valley cell is "no greater than its neighbours", and the valley collapses to its
 * first cell by the (cost, i, j) order. */
static void test_endpoints_plateau(void **state)
{
    (void)state;
    enum { NA = 20, NB = 15, N = NA + NB };
    gpm_mat_t X = GPM_MAT_INIT, V = GPM_MAT_INIT;
    assert_int_equal(gpm_mat_init(&X, N, 2), 0);
    assert_int_equal(gpm_mat_init(&V, N, 2), 0);
    int action[N], seq[3] = {0, NA, N};
    for (int r = 0; r < N; r++) {
        if (r < NA) {
            GPM_AT(&X, r, 0) = r < 5 ? 0.1 * (r - 5) : r < 10 ? 0 : 0.1 * (r - 9);
            action[r] = 0;
        } else {
            GPM_AT(&X, r, 1) = 0.1 * (r - NA - 7);
            action[r] = 1;
        }
        GPM_AT(&V, r, 0) = 0.1;
    }
    gpm_endpoints_opts_t o;
    gpm_endpoints_opts_init(&o);
    gpm_endpoint_t *e = NULL;
    size_t n = 0;
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), 0);
    assert_int_equal((int)n, 2);
    assert_int_equal(e[0].frame_i, 5);
    assert_int_equal(e[0].frame_j, NA + 7);
    assert_true(e[0].cost == 0);
    assert_int_equal(e[1].frame_i, NA + 7);
    assert_int_equal(e[1].frame_j, 5);
    free(e);
    o.min_separation = 0; /* no suppression: the whole valley */
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), 0);
    assert_int_equal((int)n, 10);
    for (int k = 0; k < 5; k++) {
        assert_int_equal(e[k].frame_i, 5 + k);
        assert_int_equal(e[k].frame_j, NA + 7);
    }
    free(e);
    gpm_mat_destroy(&X);
    gpm_mat_destroy(&V);
}

/* Loops: one sequence going round a circle every 25 frames, so c(i, j) = 0 exactly when
 * i - j is a multiple of 25 (101 frames, so that the grid's corner, i - j = 100, is one too).
 * Loops leave in the last third (i >= 68) and enter in the first (j <= 33). With loop_gap 30 the loops are the minima 50 and 75 frames back
 * (25 is inside the cut-off band); none without loop_gap, and never forwards. */
static void test_endpoints_loops(void **state)
{
    (void)state;
    enum { N = 101, P = 25 };
    gpm_mat_t X = GPM_MAT_INIT, V = GPM_MAT_INIT;
    assert_int_equal(gpm_mat_init(&X, N, 2), 0);
    assert_int_equal(gpm_mat_init(&V, N, 2), 0);
    int action[N], seq[2] = {0, N};
    for (int r = 0; r < N; r++) {
        double a = 2 * M_PI * r / P;
        GPM_AT(&X, r, 0) = cos(a);
        GPM_AT(&X, r, 1) = sin(a);
        GPM_AT(&V, r, 0) = -sin(a);
        GPM_AT(&V, r, 1) = cos(a);
        action[r] = 0;
    }
    gpm_endpoints_opts_t o;
    gpm_endpoints_opts_init(&o);
    o.max_per_pair = 0;
    gpm_endpoint_t *e = NULL;
    size_t n = 0;
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 1, &o, &e, &n), 0);
    assert_int_equal((int)n, 0);
    free(e);
    o.loop_gap = 30;
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 1, &o, &e, &n), 0);
    assert_true(n >= 2);
    int back50 = 0, back75 = 0;
    for (size_t k = 0; k < n; k++) {
        int d = e[k].frame_i - e[k].frame_j;
        assert_int_equal(e[k].action_a, 0);
        assert_int_equal(e[k].action_b, 0);
        assert_true(d >= 30);
        assert_true(3 * e[k].frame_i >= 2 * N && 3 * e[k].frame_j < N);
        assert_int_equal(d % P, 0);
        assert_true(e[k].cost < 1e-9);
        back50 += d == 50;
        back75 += d == 75;
    }
    assert_true(back50 > 0 && back75 > 0);
    free(e);
    o.loop_gap = -1;
    assert_int_equal(gpm_endpoints_opts_check(&o), GPM_EUSAGE);
    gpm_mat_destroy(&X);
    gpm_mat_destroy(&V);
}

static void test_endpoints_bad_input(void **state)
{
    (void)state;
    gpm_mat_t X = GPM_MAT_INIT, V = GPM_MAT_INIT;
    int action[2 * T], seq[3];
    build(&X, &V, action, seq, h_of, 0);
    gpm_endpoints_opts_t o;
    gpm_endpoints_opts_init(&o);
    gpm_endpoint_t *e = NULL;
    size_t n = 0;
    action[5] = 1; /* action changes inside sequence 0 */
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), GPM_EDATA);
    assert_null(e);
    action[5] = 0;
    seq[2] = 2 * T - 1; /* bounds do not cover X */
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), GPM_EUSAGE);
    seq[2] = 2 * T;
    o.min_separation = -1;
    assert_int_equal(gpm_endpoints_opts_check(&o), GPM_EUSAGE);
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), GPM_EUSAGE);
    gpm_endpoints_opts_init(&o);
    o.max_cells = 100; /* 60 x 60 grid is over the cap */
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), GPM_ENOMEM);
    gpm_endpoints_opts_init(&o);
    GPM_AT(&V, 3, 1) = NAN;
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), GPM_EDATA);
    gpm_mat_destroy(&V);
    assert_int_equal(gpm_mat_init(&V, 2 * T, 2), 0); /* all-zero velocities: mu_v = 0 */
    assert_int_equal(gpm_endpoints_find(&X, &V, action, seq, 2, &o, &e, &n), GPM_EDATA);
    gpm_mat_destroy(&X);
    gpm_mat_destroy(&V);
}

/* Raise clip c's root by lift_m metres from frame lo on (ramped in over 5 frames before lo), so
 * that from lo on both feet are off the floor: an airborne stretch whose frames are known. */
static void lift_from(gpm_clip_t *c, int lo, double lift_m)
{
    const gpm_joint_t *R = &c->skel->joints[0];
    int col = -1;
    for (int k = 0; k < R->nchan; k++)
        if (R->chan[k] == (gpm_chan_t)(GPM_CH_XPOS + c->skel->up)) col = R->chan0 + k;
    assert_true(col >= 0);
    const double u = c->skel->unit_m > 0 ? c->skel->unit_m : 0.01; /* synth clips are in cm */
    for (int t = lo - 5; t < c->nframes; t++)
        if (t >= 0) c->data[(size_t)t * (size_t)c->skel->nchan + (size_t)col] += lift_m / u * (t >= lo ? 1 : (t - lo + 5) / 5.0);
}

static int nwarn;
static void count_warn(int level, const char *msg, void *ctx)
{
    (void)ctx;
    nwarn += level == GPM_LOG_WARN && strstr(msg, "no frame with a foot down") != NULL;
}

/* --support-ends on a fitted walk + jog whose jog is lifted 15 cm off the floor from frame 35 on:
 * by default some end point leaves or enters the jog in the air; with the flag every jog end point
 * is at a frame before the lift, where a foot can be down. A jog lifted whole has no frame with a
 * foot down: the flag then leaves its end points as they are and says so. */
static void test_endpoints_support_ends(void **state)
{
    (void)state;
    enum { LO = 35 };
    for (int whole = 0; whole <= 1; whole++) {
        gpm_clip_t *clips[2];
        gpm_synth_opts_t so;
        gpm_synth_opts_init(&so);
        so.seconds = 4;
        assert_int_equal(gpm_synth_clip(&so, &clips[0]), 0);
        so.action = GPM_SYNTH_JOG;
        so.seed = 2;
        assert_int_equal(gpm_synth_clip(&so, &clips[1]), 0);
        lift_from(clips[1], whole ? 0 : LO, 0.15);
        const char *actions[2] = {"walk", "jog"};
        gpm_pipeline_opts_t o;
        gpm_pipeline_opts_init(&o);
        o.iters = 30;
        gpm_model_t *m = NULL;
        int lvl = gpm_log_get_level();
        gpm_log_set_level(GPM_LOG_WARN);
        assert_int_equal(gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, 2, &o, &m), 0);
        assert_int_equal(gpm_stage_endpoints(m, &o), 0);
        const int n0 = m->nendpoints;
        gpm_model_endpoint_t *e0 = m->endpoints;
        m->endpoints = NULL;
        m->nendpoints = 0;
        m->stage = GPM_STAGE_FIT;
        o.endpoints.support_ends = 1;
        nwarn = 0;
        gpm_log_set_sink(count_warn, NULL);
        assert_int_equal(gpm_stage_endpoints(m, &o), 0);
        gpm_log_set_sink(NULL, NULL);
        gpm_log_set_level(lvl);
        assert_int_equal(nwarn, whole);
        int air0 = 0, air1 = 0;
        for (int k = 0; k < n0; k++)
            air0 += (e0[k].a == 1 && e0[k].i >= LO - 5) || (e0[k].b == 1 && e0[k].j >= LO - 5);
        for (int k = 0; k < m->nendpoints; k++) {
            const gpm_model_endpoint_t *e = &m->endpoints[k];
            air1 += (e->a == 1 && e->i >= LO - 5) || (e->b == 1 && e->j >= LO - 5);
        }
        assert_true(n0 > 0);
        assert_true(m->nendpoints > 0);
        if (!whole) {
            assert_true(air0 > 0); /* the default does leave or enter in the air */
            assert_int_equal(air1, 0);
        } else {
            assert_int_equal(m->nendpoints, n0);
            for (int k = 0; k < n0; k++) assert_memory_equal(&m->endpoints[k], &e0[k], sizeof e0[k]);
        }
        free(e0);
        if (whole) { /* a model without a skeleton (a matrix fit) has no feet: a clear error */
            gpm_skeleton_t *sk = m->skel;
            m->skel = NULL;
            m->stage = GPM_STAGE_FIT;
            gpm_log_set_level(GPM_LOG_ERROR);
            assert_int_equal(gpm_stage_endpoints(m, &o), GPM_EUSAGE);
            gpm_log_set_level(lvl);
            m->skel = sk;
        }
        gpm_model_destroy(&m);
        gpm_clip_destroy(clips[0]);
        gpm_clip_destroy(clips[1]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_endpoints_known_minima),
        cmocka_unit_test(test_endpoints_velocity_term),
        cmocka_unit_test(test_endpoints_crossing_and_pairs),
        cmocka_unit_test(test_endpoints_separation_rules),
        cmocka_unit_test(test_endpoints_plateau),
        cmocka_unit_test(test_endpoints_loops),
        cmocka_unit_test(test_endpoints_bad_input),
        cmocka_unit_test(test_endpoints_support_ends),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
