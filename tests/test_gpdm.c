/* test_gpdm.c: the GPDM objective, gradient, PCA start, fit and rollout, against the reference
 * run in PEERS_DIR/gpdm (Wang's GPDM code under Octave) and against finite differences. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "gpdm.h"
#include "matrix_text.h"

void openblas_set_num_threads(int num_threads);

#define F_INIT_REF 4839.203377930797

static const char *peers_dir(void)
{
    const char *e = getenv("PEERS_DIR");
    return e && *e ? e : "../shared/peers";
}

static int have_peers(void)
{
    char p[4096];
    struct stat st;
    snprintf(p, sizeof p, "%s/gpdm/Y_train_centered.txt", peers_dir());
    return stat(p, &st) == 0;
}

#define NEED_PEERS()                                                                              \
    do {                                                                                          \
        if (!have_peers()) {                                                                      \
            printf("SKIPPED: PEERS_DIR not found (%s/gpdm); reference GPDM checks not run\n",     \
                   peers_dir());                                                                  \
            skip();                                                                               \
        }                                                                                         \
    } while (0)

static void load(const char *name, gpm_mat_t *m)
{
    char p[4096];
    snprintf(p, sizeof p, "%s/gpdm/%s", peers_dir(), name);
    int rc = gpm_matrix_text_read(p, m);
    if (rc < 0) fprintf(stderr, "%s\n", gpm_last_error());
    assert_int_equal(rc, 0);
}

static void copy_X(gpm_gpdm_t *m, const gpm_mat_t *X)
{
    assert_int_equal(X->rows, m->N);
    assert_int_equal(X->cols, m->q);
    for (int c = 0; c < m->q; c++)
        for (int i = 0; i < m->N; i++) GPM_AT(&m->X, i, c) = GPM_AT(X, i, c);
}

/* The reference problem at X_init_pca, theta0, thetad0 (nseq sequences split evenly). */
static void setup_ref(gpm_gpdm_t *m, int nseq)
{
    gpm_mat_t Y, X;
    load("Y_train_centered.txt", &Y);
    load("X_init_pca.txt", &X);
    int starts[8];
    for (int s = 0; s < nseq; s++) starts[s] = s * (Y.rows / nseq);
    assert_int_equal(gpm_gpdm_init(m, &Y, nseq, starts, 3), 0);
    copy_X(m, &X);
    gpm_mat_destroy(&Y);
    gpm_mat_destroy(&X);
}

static double vec_relerr(const double *a, const double *b, int n)
{
    double e = 0.0, s = 0.0;
    for (int i = 0; i < n; i++) {
        e += (a[i] - b[i]) * (a[i] - b[i]);
        s += b[i] * b[i];
    }
    return sqrt(e / s);
}

/* ||g_fd - g|| / ||g|| with central differences of step h on every parameter but ln theta2. */
static double fd_relerr(gpm_gpdm_t *m, double h)
{
    int np = gpm_gpdm_nparams(m), nq = m->N * m->q;
    double *p = malloc((size_t)np * sizeof *p), *g = malloc((size_t)np * sizeof *g);
    double *gn = malloc((size_t)np * sizeof *gn), f, fp, fm;
    assert_non_null(p);
    assert_non_null(g);
    assert_non_null(gn);
    assert_int_equal(gpm_gpdm_objective(m, &f, g), 0);
    gpm_gpdm_get_params(m, p);
    for (int i = 0; i < np; i++) {
        if (i >= nq && ((m->hold | GPM_GPDM_HOLD_THETA2) & (1u << (i - nq)))) { /* held: gradient 0 */
            gn[i] = 0.0;
            continue;
        }
        double p0 = p[i];
        p[i] = p0 + h;
        assert_int_equal(gpm_gpdm_set_params(m, p), 0);
        assert_int_equal(gpm_gpdm_objective(m, &fp, NULL), 0);
        p[i] = p0 - h;
        assert_int_equal(gpm_gpdm_set_params(m, p), 0);
        assert_int_equal(gpm_gpdm_objective(m, &fm, NULL), 0);
        p[i] = p0;
        gn[i] = (fp - fm) / (2.0 * h);
    }
    assert_int_equal(gpm_gpdm_set_params(m, p), 0);
    double e = vec_relerr(gn, g, np);
    free(p);
    free(g);
    free(gn);
    return e;
}

static void test_objective_reference(void **state)
{
    (void)state;
    NEED_PEERS();
    gpm_gpdm_t m;
    gpm_mat_t G, W;
    setup_ref(&m, 1);
    load("grad_init.txt", &G);
    load("w_init_closedform.txt", &W);
    int np = gpm_gpdm_nparams(&m);
    assert_int_equal(np, 397);
    assert_int_equal(G.rows * G.cols, np);
    double f, *g = malloc((size_t)np * sizeof *g), *gref = malloc((size_t)np * sizeof *gref);
    assert_non_null(g);
    assert_non_null(gref);
    for (int i = 0; i < np; i++) gref[i] = G.data[i]; /* 1 x 397: ld = 1 */
    assert_int_equal(gpm_gpdm_objective(&m, &f, g), 0);
    double rel = fabs(f - F_INIT_REF) / F_INIT_REF;
    double grel = vec_relerr(g, gref, np);
    double wrel = vec_relerr(m.W, W.data, m.D);
    printf("objective %.16g (reference %.16g, rel. error %.3g); gradient rel. error %.3g; W rel. error %.3g\n",
           f, F_INIT_REF, rel, grel, wrel);
    assert_true(rel < 1e-9);
    assert_true(grel < 1e-8);
    assert_true(wrel < 1e-10);
    assert_true(g[np - 7 + 1] == 0.0);
    /* the objective alone (no gradient: dpotrs path) agrees with the gradient path */
    double f2;
    assert_int_equal(gpm_gpdm_objective(&m, &f2, NULL), 0);
    assert_true(fabs(f2 - f) < 1e-9 * fabs(f));
    free(g);
    free(gref);
    gpm_mat_destroy(&G);
    gpm_mat_destroy(&W);
    gpm_gpdm_destroy(&m);
}

static void test_fd_plain(void **state)
{
    (void)state;
    NEED_PEERS();
    gpm_gpdm_t m;
    setup_ref(&m, 1);
    double e = fd_relerr(&m, 1e-5);
    printf("plain GPDM: finite-difference gradient rel. error %.3g\n", e);
    assert_true(e < 1e-6);
    gpm_gpdm_destroy(&m);
}

static void test_fd_balanced(void **state)
{
    (void)state;
    NEED_PEERS();
    gpm_gpdm_t m;
    setup_ref(&m, 1);
    gpm_gpdm_opts_t o;
    gpm_gpdm_opts_init(&o);
    o.balanced = 1;
    m.lambda = gpm_gpdm_opts_lambda(&o, m.D);
    assert_true(fabs(m.lambda - 50.0 / 3.0) < 1e-15);
    double f1, f0;
    assert_int_equal(gpm_gpdm_objective(&m, &f1, NULL), 0);
    m.lambda = 1.0;
    assert_int_equal(gpm_gpdm_objective(&m, &f0, NULL), 0);
    assert_true(f1 != f0);
    m.lambda = 50.0 / 3.0;
    double e = fd_relerr(&m, 1e-5);
    printf("balanced GPDM (lambda = D/q): finite-difference gradient rel. error %.3g\n", e);
    assert_true(e < 1e-6);
    gpm_gpdm_destroy(&m);
}

static void test_fd_two_sequences(void **state)
{
    (void)state;
    NEED_PEERS();
    gpm_gpdm_t m, m1;
    setup_ref(&m, 2);
    setup_ref(&m1, 1);
    assert_int_equal(m.seq_start[1], 65);
    double f2, f1;
    assert_int_equal(gpm_gpdm_objective(&m, &f2, NULL), 0);
    assert_int_equal(gpm_gpdm_objective(&m1, &f1, NULL), 0);
    assert_true(f2 != f1); /* the pair (64, 65) is gone and x_65 has the N(0, I) prior */
    double e = fd_relerr(&m, 1e-5);
    printf("two sequences (rows 0-64, 65-129): finite-difference gradient rel. error %.3g\n", e);
    assert_true(e < 1e-6);
    gpm_gpdm_destroy(&m);
    gpm_gpdm_destroy(&m1);
}

/* Synthetic: runs without the reference data. Three sequences, a smooth curve in 4-D. */
static void synth(gpm_gpdm_t *m, int N, int D, int q, int nseq)
{
    gpm_mat_t Y;
    assert_int_equal(gpm_mat_init(&Y, N, D), 0);
    for (int i = 0; i < N; i++)
        for (int d = 0; d < D; d++) GPM_AT(&Y, i, d) = sin(0.21 * i * (1 + d % 3) + 0.7 * d) + 0.05 * d;
    int starts[16];
    for (int s = 0; s < nseq; s++) starts[s] = s * (N / nseq);
    assert_int_equal(gpm_gpdm_init(m, &Y, nseq, starts, q), 0);
    assert_int_equal(gpm_gpdm_init_pca(m), 0);
    gpm_mat_destroy(&Y);
}

static void test_fd_synthetic(void **state)
{
    (void)state;
    gpm_gpdm_t m;
    synth(&m, 30, 6, 2, 3);
    m.theta[0] = 0.7;
    m.theta[2] = 40.0;
    m.thetad[0] = 0.3;
    m.thetad[1] = 2.0;
    m.thetad[2] = 0.5;
    m.thetad[3] = 20.0;
    m.lambda = 1.0;
    double e1 = fd_relerr(&m, 1e-6);
    m.lambda = 3.0;
    double e2 = fd_relerr(&m, 1e-6);
    printf("synthetic 30 x 6, q = 2, 3 sequences: FD rel. error %.3g (lambda 1), %.3g (lambda 3)\n", e1, e2);
    assert_true(e1 < 1e-6);
    assert_true(e2 < 1e-6);
    /* mean was removed */
    for (int d = 0; d < m.D; d++) {
        double s = 0.0;
        for (int i = 0; i < m.N; i++) s += GPM_AT(&m.Y, i, d);
        assert_true(fabs(s) < 1e-12);
    }
    gpm_gpdm_destroy(&m);
}

static void test_fd_topological(void **state)
{
    (void)state;
    gpm_gpdm_t m;
    synth(&m, 40, 6, 2, 2);
    const int pairs[2][2] = {{19, 20}, {0, 39}};
    gpm_gpdm_llr_t l;
    assert_int_equal(gpm_gpdm_llr_build(&m.Y, 4, 1e-3, 2, pairs, &l), 0);
    /* rows sum to one, no self neighbour, constraint partners included */
    int found = 0;
    for (int i = 0; i < l.N; i++) {
        double sw = 0.0;
        for (int p = l.off[i]; p < l.off[i + 1]; p++) {
            sw += l.w[p];
            assert_true(l.idx[p] != i);
            found += (i == 19 && l.idx[p] == 20) + (i == 20 && l.idx[p] == 19) + (i == 0 && l.idx[p] == 39) +
                     (i == 39 && l.idx[p] == 0);
        }
        assert_true(fabs(sw - 1.0) < 1e-12);
    }
    assert_int_equal(found, 4);
    double f0, f1;
    assert_int_equal(gpm_gpdm_objective(&m, &f0, NULL), 0);
    m.topo = &l;
    m.topo_gamma = 10.0;
    assert_int_equal(gpm_gpdm_objective(&m, &f1, NULL), 0);
    /* the prior's value by its definition */
    double s = 0.0;
    for (int c = 0; c < m.q; c++)
        for (int i = 0; i < m.N; i++) {
            double r = GPM_AT(&m.X, i, c);
            for (int p = l.off[i]; p < l.off[i + 1]; p++) r -= l.w[p] * GPM_AT(&m.X, l.idx[p], c);
            s += r * r;
        }
    assert_true(fabs((f1 - f0) - 5.0 * s) < 1e-9 * fabs(f1));
    double e = fd_relerr(&m, 1e-6);
    printf("topological prior (k = 4, pairs (19,20) (0,39), gamma 10): FD gradient rel. error %.3g\n", e);
    assert_true(e < 1e-6);
    /* plus the pair term the constrain stage uses: its value by definition, and its gradient */
    double f2;
    m.npairs = 2;
    m.pairs = pairs;
    m.pair_gamma = 50.0;
    assert_int_equal(gpm_gpdm_objective(&m, &f2, NULL), 0);
    double sp = 0.0, s2 = 0.0;
    for (int k = 0; k < 2; k++)
        for (int c = 0; c < m.q; c++) {
            double d = GPM_AT(&m.X, pairs[k][0], c) - GPM_AT(&m.X, pairs[k][1], c);
            sp += d * d;
        }
    for (int c = 0; c < m.q; c++) {
        double mu = 0.0;
        for (int i = 0; i < m.N; i++) mu += GPM_AT(&m.X, i, c) / m.N;
        for (int i = 0; i < m.N; i++) s2 += (GPM_AT(&m.X, i, c) - mu) * (GPM_AT(&m.X, i, c) - mu) / m.N;
    }
    assert_true(fabs((f2 - f1) - 25.0 * sp / s2) < 1e-9 * fabs(f2));
    e = fd_relerr(&m, 1e-6);
    printf("topological + pair prior (gamma_p 50): FD gradient rel. error %.3g\n", e);
    assert_true(e < 1e-6);
    m.npairs = 0;
    gpm_gpdm_llr_t bad;
    const int self[1][2] = {{3, 3}};
    assert_int_equal(gpm_gpdm_llr_build(&m.Y, 4, 1e-3, 1, self, &bad), GPM_EUSAGE);
    assert_int_equal(gpm_gpdm_llr_build(&m.Y, 40, 1e-3, 0, NULL, &bad), GPM_EUSAGE);
    m.topo = NULL;
    gpm_gpdm_llr_destroy(&l);
    gpm_gpdm_llr_destroy(NULL);
    gpm_gpdm_destroy(&m);
}

static void test_pca_reference(void **state)
{
    (void)state;
    NEED_PEERS();
    gpm_mat_t Y, X;
    load("Y_train_centered.txt", &Y);
    load("X_init_pca.txt", &X);
    gpm_gpdm_t m;
    assert_int_equal(gpm_gpdm_init(&m, &Y, 1, NULL, 3), 0);
    assert_int_equal(gpm_gpdm_init_pca(&m), 0);
    double worst = 0.0;
    for (int c = 0; c < 3; c++) {
        double sp = 0.0, sm = 0.0; /* eigenvector signs are arbitrary: compare up to sign */
        for (int i = 0; i < m.N; i++) {
            sp = fmax(sp, fabs(GPM_AT(&m.X, i, c) - GPM_AT(&X, i, c)));
            sm = fmax(sm, fabs(GPM_AT(&m.X, i, c) + GPM_AT(&X, i, c)));
        }
        worst = fmax(worst, fmin(sp, sm));
    }
    printf("whitened PCA vs X_init_pca.txt: max abs difference %.3g (up to column signs)\n", worst);
    assert_true(worst < 1e-8);
    /* whitened: unit variance with the 1/(N-1) convention */
    for (int c = 0; c < 3; c++) {
        double s = 0.0;
        for (int i = 0; i < m.N; i++) s += GPM_AT(&m.X, i, c) * GPM_AT(&m.X, i, c);
        assert_true(fabs(s / (m.N - 1) - 1.0) < 1e-10);
    }
    gpm_gpdm_destroy(&m);
    gpm_mat_destroy(&Y);
    gpm_mat_destroy(&X);
}

static void test_rollout_reference(void **state)
{
    (void)state;
    NEED_PEERS();
    gpm_gpdm_t m;
    gpm_mat_t Xf, Td, P, R;
    setup_ref(&m, 1);
    load("X_final.txt", &Xf);
    load("thetad_final.txt", &Td);
    load("X_pred_mean_256.txt", &P);
    copy_X(&m, &Xf);
    assert_int_equal(Td.rows * Td.cols, 4);
    for (int i = 0; i < 4; i++) m.thetad[i] = Td.data[i];
    double x0[3];
    for (int c = 0; c < 3; c++) x0[c] = GPM_AT(&Xf, m.N - 1, c);
    assert_int_equal(gpm_gpdm_rollout(&m, x0, P.rows, &R), 0);
    assert_int_equal(R.rows, 256);
    assert_int_equal(R.cols, 3);
    double worst = 0.0;
    for (int c = 0; c < 3; c++)
        for (int t = 0; t < R.rows; t++) worst = fmax(worst, fabs(GPM_AT(&R, t, c) - GPM_AT(&P, t, c)));
    printf("256-step mean rollout vs X_pred_mean_256.txt: max abs difference %.3g\n", worst);
    assert_true(worst < 1e-6);
    gpm_mat_destroy(&R);
    assert_int_equal(gpm_gpdm_rollout(&m, x0, 0, &R), GPM_EUSAGE);
    assert_null(R.data);
    gpm_mat_destroy(&Xf);
    gpm_mat_destroy(&Td);
    gpm_mat_destroy(&P);
    gpm_gpdm_destroy(&m);
}

static void test_fit_zero_iterations(void **state)
{
    (void)state;
    gpm_gpdm_t m;
    synth(&m, 40, 5, 2, 1);
    gpm_gpdm_opts_t o;
    gpm_gpdm_opts_init(&o);
    o.q = 2;
    o.iters = 0;
    o.verbosity = 0;
    o.objective = GPM_GPDM_OBJ_REFERENCE; /* the fixed objective would reset theta first */
    double f;
    assert_int_equal(gpm_gpdm_objective(&m, &f, NULL), 0);
    gpm_gpdm_fit_t r;
    assert_int_equal(gpm_gpdm_fit(&m, &o, &r), 0);
    assert_int_equal(r.iterations, 0);
    assert_true(r.f_start == r.f_end);
    assert_true(fabs(r.f_start - f) < 1e-12 * fabs(f));
    /* a short fit decreases the objective and leaves the state at f_end */
    o.iters = 30;
    assert_int_equal(gpm_gpdm_fit(&m, &o, &r), 0);
    assert_true(r.iterations > 0 && r.iterations <= 30);
    assert_true(r.f_end < r.f_start);
    assert_int_equal(gpm_gpdm_objective(&m, &f, NULL), 0);
    assert_true(fabs(f - r.f_end) < 1e-9 * fabs(f));
    /* a loose relative-decrease tolerance stops early, and says so */
    o.iters = 500;
    o.tol = 1e-2;
    assert_int_equal(gpm_gpdm_fit(&m, &o, &r), 0);
    assert_true(r.iterations < 500);
    assert_string_equal(r.stop, "objective tolerance reached");
    o.tol = 1e-10;
    /* balanced settings reach the problem */
    o.balanced = 1;
    o.iters = 5;
    assert_int_equal(gpm_gpdm_fit(&m, &o, &r), 0);
    assert_true(fabs(m.lambda - 2.5) < 1e-15);
    /* validator */
    o.iters = -1;
    assert_int_equal(gpm_gpdm_fit(&m, &o, &r), GPM_EUSAGE);
    o.iters = 5;
    o.q = 3;
    assert_int_equal(gpm_gpdm_fit(&m, &o, &r), GPM_EUSAGE);
    gpm_gpdm_destroy(&m);
}

/* The fixed objective holds every hyperparameter where the options put them (their gradient
 * entries are 0), fits X alone, and a fixed objective's fit is the reference objective's fit of X
 * with those hyperparameters held. */
static void test_fit_fixed(void **state)
{
    (void)state;
    gpm_gpdm_t m;
    synth(&m, 40, 5, 2, 2);
    gpm_gpdm_opts_t o;
    gpm_gpdm_opts_init(&o);
    assert_int_equal(o.objective, GPM_GPDM_OBJ_FIXED); /* the default */
    o.q = 2;
    o.iters = 40;
    o.verbosity = 0;
    o.theta_fixed[0] = 0.8;
    o.thetad_fixed[3] = 5e3;
    gpm_gpdm_fit_t r;
    assert_int_equal(gpm_gpdm_fit(&m, &o, &r), 0);
    assert_true(r.iterations > 0 && r.f_end < r.f_start);
    const double want[7] = {0.8, 1.0, 100.0, 0.001, 0.2, 0.009, 5e3}; /* exactly: never through exp(ln v) */
    for (int i = 0; i < 7; i++) assert_true((i < 3 ? m.theta[i] : m.thetad[i - 3]) == want[i]);
    int np = gpm_gpdm_nparams(&m), nq = m.N * m.q;
    double *g = malloc((size_t)np * sizeof *g), f;
    assert_non_null(g);
    assert_int_equal(gpm_gpdm_objective(&m, &f, g), 0);
    for (int i = 0; i < 7; i++) assert_true(g[nq + i] == 0.0);
    double gx = 0;
    for (int i = 0; i < nq; i++) gx += fabs(g[i]);
    assert_true(gx > 0); /* X is still free */
    /* the X gradient is the plain one: finite differences agree with the hold in place */
    double e = fd_relerr(&m, 1e-6);
    printf("fixed objective: 40 iterations f %.6g -> %.6g, finite-difference gradient rel. error %.3g\n", r.f_start,
           r.f_end, e);
    assert_true(e < 1e-5);
    /* unknown objective and a bad held value are refused */
    o.objective = (gpm_gpdm_objective_t)7;
    assert_int_equal(gpm_gpdm_opts_check(&o), GPM_EUSAGE);
    o.objective = GPM_GPDM_OBJ_FIXED;
    o.thetad_fixed[1] = 0;
    assert_int_equal(gpm_gpdm_opts_check(&o), GPM_EUSAGE);
    free(g);
    gpm_gpdm_destroy(&m);
}

/* Stopping on held-out frames: the fit keeps the best-scoring of its checks (every fit capped at a
 * check's iteration ends at a point that scores no better), stops `patience` checks after it, and a
 * larger cap then gives the same model bit for bit. */
static void test_fit_holdout(void **state)
{
    (void)state;
    gpm_gpdm_t m;
    gpm_gpdm_opts_t o;
    gpm_gpdm_opts_init(&o);
    o.q = 2;
    o.verbosity = 0;
    o.iters = 400;
    o.holdout_every = 5;
    o.holdout_patience = 2;
    synth(&m, 40, 5, 2, 2);
    gpm_gpdm_fit_t r;
    assert_int_equal(gpm_gpdm_fit(&m, &o, &r), 0);
    double sc;
    assert_int_equal(gpm_gpdm_holdout_score(&m, &sc), 0);
    printf("held-out stop: %d iterations (%s), kept iteration %d, score %.6g\n", r.iterations, r.stop,
           r.holdout_iteration, r.holdout_score);
    assert_true(r.holdout_iteration >= 0 && r.holdout_iteration < r.iterations);
    assert_true(fabs(sc - r.holdout_score) <= 1e-12 * fabs(sc));
    assert_string_equal(r.stop, "held-out errors stopped improving");
    assert_int_equal(r.iterations, r.holdout_iteration + o.holdout_every * o.holdout_patience);
    gpm_mat_t X;
    assert_int_equal(gpm_mat_dup(&X, &m.X), 0);
    gpm_gpdm_destroy(&m);
    for (int k = 0; k <= r.iterations; k += o.holdout_every) {
        gpm_gpdm_opts_t p = o;
        p.iters = k;
        p.holdout_every = 0;
        synth(&m, 40, 5, 2, 2);
        gpm_gpdm_fit_t rk;
        assert_int_equal(gpm_gpdm_fit(&m, &p, &rk), 0);
        assert_int_equal(gpm_gpdm_holdout_score(&m, &sc), 0);
        if (k == r.holdout_iteration) assert_true(fabs(sc - r.holdout_score) <= 1e-9 * fabs(sc));
        else assert_true(sc >= r.holdout_score);
        gpm_gpdm_destroy(&m);
    }
    o.iters = 3000;
    synth(&m, 40, 5, 2, 2);
    gpm_gpdm_fit_t r2;
    assert_int_equal(gpm_gpdm_fit(&m, &o, &r2), 0);
    assert_int_equal(r2.iterations, r.iterations);
    for (int c = 0; c < 2; c++)
        for (int i = 0; i < 40; i++) assert_true(GPM_AT(&m.X, i, c) == GPM_AT(&X, i, c));
    gpm_gpdm_destroy(&m);
    gpm_mat_destroy(&X);
    o.holdout_every = -1;
    assert_int_equal(gpm_gpdm_opts_check(&o), GPM_EUSAGE);
    o.holdout_every = 5;
    o.holdout_patience = 0;
    assert_int_equal(gpm_gpdm_opts_check(&o), GPM_EUSAGE);
}

static void test_fit_reference(void **state)
{
    (void)state;
    NEED_PEERS();
    gpm_gpdm_t m;
    setup_ref(&m, 1);
    gpm_gpdm_opts_t o;
    gpm_gpdm_opts_init(&o);
    o.verbosity = 0;
    o.iters = 1000;
    o.f_stop = -3616.30;
    o.objective = GPM_GPDM_OBJ_REFERENCE;
    gpm_gpdm_fit_t r;
    assert_int_equal(gpm_gpdm_fit(&m, &o, &r), 0);
    printf("fit from the reference start: f %.10g -> %.10g in %d iterations, %d evaluations, %.3f s "
           "(1 BLAS thread; reference -3616.304 in 30.6 s: %.0fx), stop: %s\n",
           r.f_start, r.f_end, r.iterations, r.evaluations, r.wall_s, 30.6 / r.wall_s, r.stop);
    assert_true(fabs(r.f_start - F_INIT_REF) < 1e-9 * F_INIT_REF);
    assert_true(r.f_end <= -3616.30);
    assert_true(gpm_mat_all_finite(&m.X));
    gpm_gpdm_destroy(&m);
}

static void test_errors(void **state)
{
    (void)state;
    gpm_mat_t Y;
    gpm_gpdm_t m;
    assert_int_equal(gpm_mat_init(&Y, 10, 3), 0);
    for (int i = 0; i < 10; i++)
        for (int d = 0; d < 3; d++) GPM_AT(&Y, i, d) = cos(i + 2.0 * d);
    int bad_first[2] = {1, 5}, short_seq[2] = {0, 9}, ok[2] = {0, 5};
    assert_int_equal(gpm_gpdm_init(&m, &Y, 2, bad_first, 2), GPM_EUSAGE);
    gpm_gpdm_destroy(&m);
    assert_int_equal(gpm_gpdm_init(&m, &Y, 2, short_seq, 2), GPM_EUSAGE);
    assert_non_null(strstr(gpm_last_error(), "at least 2 rows"));
    gpm_gpdm_destroy(&m);
    assert_int_equal(gpm_gpdm_init(&m, &Y, 1, NULL, 4), 0);
    assert_int_equal(gpm_gpdm_init_pca(&m), GPM_EUSAGE); /* q > D */
    gpm_gpdm_destroy(&m);
    assert_int_equal(gpm_gpdm_init(&m, &Y, 2, ok, 2), 0);
    assert_int_equal(gpm_gpdm_init_pca(&m), 0);
    double f = 123.0;
    m.theta[2] = -1.0;
    assert_int_equal(gpm_gpdm_objective(&m, &f, NULL), GPM_EUSAGE);
    assert_true(f == 123.0);
    m.theta[2] = exp(1.0);
    /* overflowing latent points: the linear dynamics kernel is not finite: an error, not a NaN */
    GPM_AT(&m.X, 3, 0) = 1e200;
    assert_int_equal(gpm_gpdm_objective(&m, &f, NULL), GPM_ENUM);
    assert_non_null(strstr(gpm_last_error(), "not finite"));
    GPM_AT(&m.X, 3, 0) = NAN;
    assert_int_equal(gpm_gpdm_objective(&m, &f, NULL), GPM_ENUM);
    assert_true(f == 123.0);
    /* all latent points equal with almost no noise: jitter rescues the factorisation */
    for (int i = 0; i < m.N; i++)
        for (int c = 0; c < m.q; c++) GPM_AT(&m.X, i, c) = 0.25;
    m.theta[2] = 1e30;
    m.thetad[3] = 1e30;
    assert_int_equal(gpm_gpdm_objective(&m, &f, NULL), 0);
    assert_true(isfinite(f));
    gpm_gpdm_destroy(&m);
    gpm_gpdm_destroy(NULL);
    gpm_mat_destroy(&Y);
}

int main(void)
{
    openblas_set_num_threads(1); /* reproducible sums; the fit timing is quoted for one thread */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_objective_reference),
        cmocka_unit_test(test_fd_plain),
        cmocka_unit_test(test_fd_balanced),
        cmocka_unit_test(test_fd_two_sequences),
        cmocka_unit_test(test_fd_synthetic),
        cmocka_unit_test(test_fd_topological),
        cmocka_unit_test(test_pca_reference),
        cmocka_unit_test(test_rollout_reference),
        cmocka_unit_test(test_fit_zero_iterations),
        cmocka_unit_test(test_fit_fixed),
        cmocka_unit_test(test_fit_holdout),
        cmocka_unit_test(test_fit_reference),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
