/* constrain.c: stage 3, refit the GPDM with the end-point pairs pulled together.
 *
 * The prior added to the GPDM objective (src/gpdm.c) is
 *     L_c = (gamma/2) |(I - W) X|_F^2 + (gamma_p/2) sum_(a,b) |x_a - x_b|^2
 * The first term is the locally-linear-reconstruction (LLR) prior of gpdm.h (Urtasun et al.'s
 * topological prior in its LLE form) over the k = LLR_K nearest poses plus the constraint pairs:
 * it keeps latent neighbourhoods as they are in pose space. On its own it barely moves a pair
 * (the partner is one neighbour among k), so the second term pulls each pair directly.
 * gamma = LLR_GAMMA, gamma_p = --constrain-weight (GPM_CONSTRAIN_WEIGHT_DEFAULT, or `auto`: the
 * smallest weight of GPM_CONSTRAIN_LADDER that meets gpm_constrain_criterion). The fit starts from the
 * stage-FIT latent points and refits X and the hyperparameters together.
 * We tried bending each sequence towards the pair's midpoint for the start point (Gaussian
 * falloff over S frames, as one would to "respect the constraints" in the initialisation): it
 * inflated the latent space and raised every action's held-out error, so the start is the
 * unconstrained fit. gpm_constrain_figures gives the figures of the criterion. */
#include "constrain.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>
#include <lapacke.h>

#include "embed.h"
#include "particles.h"
#include "gpdm.h"
#include "kernel.h"
#include "model_lookup.h"
#include "pipeline.h"
#include "prior.h"

#define LLR_K 8
#define LLR_REG 1e-3
#define LLR_GAMMA 1.0
/* neighbours of the LLR prior and of the Isomap start: LLR_K, fewer for a tiny model */
#define LLR_K_FOR(m) (LLR_K < (m)->X.rows - 1 ? LLR_K : (m)->X.rows - 1)

static int cmp_pair(const void *a, const void *b)
{
    const int *x = a, *y = b;
    if (x[0] != y[0]) return x[0] < y[0] ? -1 : 1;
    return (x[1] > y[1]) - (x[1] < y[1]);
}

int gpm_constrain_pairs(const gpm_model_t *m, int (**pairs)[2], int *npairs)
{
    int n = 0;
    int (*p)[2] = gpm_malloc((size_t)m->nendpoints + 1, sizeof *p);
    if (!p) return GPM_ENOMEM;
    for (int e = 0; e < m->nendpoints; e++) {
        const gpm_model_endpoint_t *ep = &m->endpoints[e];
        if (ep->a == ep->b) continue; /* a loop (--loops) joins a clip to itself: no pull */
        int r0 = m->seq[ep->a].start + ep->i, r1 = m->seq[ep->b].start + ep->j;
        p[n][0] = r0 < r1 ? r0 : r1;
        p[n][1] = r0 < r1 ? r1 : r0;
        n++;
    }
    qsort(p, (size_t)n, sizeof *p, cmp_pair);
    int k = 0;
    for (int i = 0; i < n; i++)
        if (k == 0 || cmp_pair(p[k - 1], p[i]) != 0) { p[k][0] = p[i][0]; p[k][1] = p[i][1]; k++; }
    *pairs = p;
    *npairs = k;
    return 0;
}

int gpm_constrain_figures(const gpm_model_t *m, int npairs, const int (*pairs)[2], gpm_constrain_figures_t *out)
{
    int q = m->X.cols, D = m->Y.cols, N = m->X.rows, rc = 0, np = 0;
    gpm_mat_t Yc = GPM_MAT_INIT, Xin = GPM_MAT_INIT, Xout = GPM_MAT_INIT;
    double *mean = gpm_malloc((size_t)D, sizeof(double));
    double *ro = gpm_malloc((size_t)N, sizeof(double)), *rd = gpm_malloc((size_t)N, sizeof(double));
    double *fo = gpm_malloc((size_t)N, sizeof(double)), *fd = gpm_malloc((size_t)N, sizeof(double));
    int *pin = NULL, *pout = NULL, *sact = NULL, *act = gpm_malloc((size_t)N, sizeof(int));
    double num_r[16] = {0}, num_s[16] = {0}, den_r[16] = {0}, den_s[16] = {0}, fit_r[16] = {0}, fit_s[16] = {0};
    int nlabels = 0;
    memset(out, 0, sizeof *out);
    if (!mean || !ro || !rd || !fo || !fd || !act) { rc = GPM_ENOMEM; goto done; }
    gpm_model_pose_mean(&m->Y, mean);
    if ((rc = gpm_mat_dup(&Yc, &m->Y)) < 0) goto done;
    for (int c = 0; c < D; c++)
        for (int i = 0; i < N; i++) GPM_AT(&Yc, i, c) -= mean[c];
    gpm_kernel_t ko = {GPM_KERNEL_RBF, {m->theta[0], m->theta[1], m->theta[2], 0}};
    if ((rc = gpm_gp_residuals_sq_approx(&ko, m->approx, m->theta[2], &m->X, &m->U, m->U.rows, &Yc, fo, ro)) < 0) goto done;
    if ((rc = gpm_model_dynamics_pairs(m, &pin, &pout, &np)) < 0) goto done;
    if ((rc = gpm_mat_init(&Xin, np, q)) < 0 || (rc = gpm_mat_init(&Xout, np, q)) < 0) goto done;
    for (int c = 0; c < q; c++)
        for (int i = 0; i < np; i++) {
            GPM_AT(&Xin, i, c) = GPM_AT(&m->X, pin[i], c);
            GPM_AT(&Xout, i, c) = GPM_AT(&m->X, pout[i], c);
        }
    gpm_kernel_t kd = {GPM_KERNEL_LIN_RBF, {m->thetad[0], m->thetad[1], m->thetad[2], m->thetad[3]}};
    if ((rc = gpm_gp_residuals_sq_approx(&kd, m->approx, m->thetad[3], &Xin, &m->Ud, m->Ud.rows, &Xout, fd, rd)) < 0) goto done;
    /* the figures hold 16 actions: any beyond share the last slot */
    if (!(sact = gpm_malloc((size_t)m->nseq + 1, sizeof(int)))) { rc = GPM_ENOMEM; goto done; }
    if ((rc = gpm_model_seq_actions(m, sact)) < 0) goto done;
    nlabels = rc < 16 ? rc : 16;
    rc = 0;
    for (int s = m->nseq - 1; s >= 0; s--)
        if (sact[s] < 16) snprintf(out->labels[sact[s]], sizeof out->labels[0], "%s", m->seq[s].action);
    for (int s = 0; s < m->nseq; s++)
        for (int t = 0; t < m->seq[s].nframes; t++) act[m->seq[s].start + t] = sact[s] < 16 ? sact[s] : 15;
    out->nactions = nlabels;
    for (int i = 0; i < N; i++) {
        double v = 0;
        for (int c = 0; c < D; c++) v += GPM_AT(&Yc, i, c) * GPM_AT(&Yc, i, c);
        num_r[act[i]] += ro[i];
        fit_r[act[i]] += fo[i];
        den_r[act[i]] += v;
    }
    for (int i = 0; i < np; i++) {
        double v = 0;
        for (int c = 0; c < q; c++) {
            double st = GPM_AT(&Xout, i, c) - GPM_AT(&Xin, i, c);
            v += st * st;
        }
        num_s[act[pin[i]]] += rd[i];
        fit_s[act[pin[i]]] += fd[i];
        den_s[act[pin[i]]] += v;
    }
    /* Both are relative: pose error over pose variance, step error over mean squared step, so
     * they do not change when the fit rescales the latent space. */
    for (int a = 0; a < nlabels; a++) {
        out->recon[a] = den_r[a] > 0 ? fit_r[a] / den_r[a] : 0;
        out->onestep[a] = den_s[a] > 0 ? fit_s[a] / den_s[a] : 0;
        out->recon_loo[a] = den_r[a] > 0 ? num_r[a] / den_r[a] : 0;
        out->onestep_loo[a] = den_s[a] > 0 ? num_s[a] / den_s[a] : 0;
    }
    if ((rc = gpm_median_nn_distance(&m->X, &out->nn_median)) < 0) goto done;
    for (int k = 0; k < npairs; k++) {
        double d2 = 0;
        for (int c = 0; c < q; c++) {
            double d = GPM_AT(&m->X, pairs[k][0], c) - GPM_AT(&m->X, pairs[k][1], c);
            d2 += d * d;
        }
        double d = sqrt(d2);
        out->pair_mean += d / npairs;
        if (d > out->pair_max) out->pair_max = d;
    }
done:
    gpm_mat_destroy(&Yc);
    gpm_mat_destroy(&Xin);
    gpm_mat_destroy(&Xout);
    free(mean);
    free(ro);
    free(rd);
    free(fo);
    free(fd);
    free(pin);
    free(pout);
    free(sact);
    free(act);
    return rc;
}

/* Same-sized matrices: the inducing inputs go into the refit and come back. */
static void copy_mat(gpm_mat_t *dst, const gpm_mat_t *src)
{
    for (int c = 0; c < src->cols; c++)
        for (int i = 0; i < src->rows; i++) GPM_AT(dst, i, c) = GPM_AT(src, i, c);
}

static double row_dist(const gpm_mat_t *A, int i, int j)
{
    double s = 0;
    for (int c = 0; c < A->cols; c++) {
        double d = GPM_AT(A, i, c) - GPM_AT(A, j, c);
        s += d * d;
    }
    return sqrt(s);
}

/* after / before, with 0 / 0 = 1 (no error either way) */
static double growth(double before, double after)
{
    return before > 0 ? after / before : (after > 0 ? INFINITY : 1.0);
}

int gpm_constrain_criterion(const gpm_model_t *m, int npairs, const int (*pairs)[2], const gpm_constrain_figures_t *before,
                            const gpm_constrain_figures_t *after, gpm_constrain_criterion_t *out)
{
    int rc;
    double pose_nn, lat_nn;
    memset(out, 0, sizeof *out);
    if (before->nactions != after->nactions)
        return gpm_error(GPM_EUSAGE, "criterion: figures of %d and %d actions", before->nactions, after->nactions);
    if ((rc = gpm_median_nn_distance(&m->Y, &pose_nn)) < 0 || (rc = gpm_median_nn_distance(&m->X, &lat_nn)) < 0) return rc;
    for (int k = 0; k < npairs; k++) {
        double lat = row_dist(&m->X, pairs[k][0], pairs[k][1]), pose = row_dist(&m->Y, pairs[k][0], pairs[k][1]);
        /* a pair of identical poses must end at one latent point */
        double r = pose > 0 && lat_nn > 0 ? (lat / lat_nn) / (pose / pose_nn) : (lat > 0 ? INFINITY : 0);
        if (r > out->pair_ratio_max) out->pair_ratio_max = r;
    }
    for (int a = 0; a < after->nactions; a++) {
        double g[4] = {growth(before->recon[a], after->recon[a]), growth(before->onestep[a], after->onestep[a]),
                       growth(before->recon_loo[a], after->recon_loo[a]), growth(before->onestep_loo[a], after->onestep_loo[a])};
        double *o4[4] = {&out->recon_growth_max, &out->onestep_growth_max, &out->recon_loo_growth_max, &out->onestep_loo_growth_max};
        for (int k = 0; k < 4; k++)
            if (a == 0 || g[k] > *o4[k]) *o4[k] = g[k];
    }
    out->met = out->pair_ratio_max <= GPM_CONSTRAIN_PAIR_RATIO && out->recon_growth_max <= GPM_CONSTRAIN_GROWTH &&
               out->onestep_growth_max <= GPM_CONSTRAIN_GROWTH;
    return 0;
}

int gpm_constrain_reach(const gpm_model_t *m, int npairs, const int (*pairs)[2], const gpm_particles_result_t *before,
                        const gpm_particles_result_t *after, gpm_constrain_reach_t *out)
{
    int sa[4096], joined[GPM_PARTICLES_MAX_ACTIONS][GPM_PARTICLES_MAX_ACTIONS] = {{0}};
    char labels[GPM_PARTICLES_MAX_ACTIONS][64];
    memset(out, 0, sizeof *out);
    if (m->nseq > 4096) return gpm_error(GPM_EDATA, "the model has more than 4096 sequences");
    int A = gpm_model_actions(m, labels, sa);
    if (A < 0) return A;
    if (before->nactions != A || after->nactions != A)
        return gpm_error(GPM_EUSAGE, "reach: particle results of %d and %d actions, the model has %d", before->nactions,
                         after->nactions, A);
    for (int k = 0; k < npairs; k++) {
        int act[2];
        for (int e = 0; e < 2; e++) {
            int s = gpm_model_row_seq(m, pairs[k][e], NULL);
            if (s < 0) return gpm_error(GPM_EUSAGE, "reach: pair row %d is in no sequence", pairs[k][e] + 1);
            act[e] = sa[s];
        }
        if (act[0] != act[1]) joined[act[0] < act[1] ? act[0] : act[1]][act[0] < act[1] ? act[1] : act[0]] = 1;
    }
    out->margin = INFINITY;
    for (int a = 0; a < A; a++)
        for (int b = a + 1; b < A; b++) {
            if (!joined[a][b]) continue;
            int k = out->napairs++;
            out->a[k] = a;
            out->b[k] = b;
            out->before_ab[k] = before->reached[a][b];
            out->before_ba[k] = before->reached[b][a];
            out->after_ab[k] = after->reached[a][b];
            out->after_ba[k] = after->reached[b][a];
            double d = 0.5 * (out->after_ab[k] + out->after_ba[k]) - 0.5 * (out->before_ab[k] + out->before_ba[k]);
            if (d < out->margin) out->margin = d;
        }
    /* no pair of actions joined: nothing to reach, so nothing is higher */
    out->met = out->napairs > 0 && out->margin > 0;
    return 0;
}

/* The state a refit changes, to try several weights from the same start. */
typedef struct {
    gpm_mat_t X;
    double *W, theta[3], thetad[4];
} state_t;

static int state_save(const gpm_model_t *m, state_t *s)
{
    memcpy(s->theta, m->theta, sizeof s->theta);
    memcpy(s->thetad, m->thetad, sizeof s->thetad);
    if (!(s->W = gpm_malloc((size_t)m->D, sizeof(double)))) return GPM_ENOMEM;
    memcpy(s->W, m->W, (size_t)m->D * sizeof(double));
    return gpm_mat_dup(&s->X, &m->X);
}

static void state_load(gpm_model_t *m, const state_t *s)
{
    memcpy(m->X.data, s->X.data, sizeof(double) * (size_t)m->X.rows * (size_t)m->X.cols);
    memcpy(m->W, s->W, (size_t)m->D * sizeof(double));
    memcpy(m->theta, s->theta, sizeof m->theta);
    memcpy(m->thetad, s->thetad, sizeof m->thetad);
}

static void state_free(state_t *s)
{
    gpm_mat_destroy(&s->X);
    free(s->W);
}

/* Refit m's GPDM from its current state with the npairs pairs pulled at weight (npairs 0: the
 * unconstrained refit, which the criterion compares against), and write the result into m. */
static int refit_once(gpm_model_t *m, const gpm_pipeline_opts_t *o, const int *starts, const gpm_gpdm_llr_t *llr, int npairs,
                      const int (*pairs)[2], double weight)
{
    gpm_gpdm_t g;
    int rc;
    if ((rc = gpm_gpdm_init_approx(&g, &m->Y, m->nseq, starts, m->X.cols, m->approx, m->U.rows)) < 0) goto done;
    memcpy(g.X.data, m->X.data, sizeof(double) * (size_t)m->X.rows * (size_t)m->X.cols);
    if (m->approx) {
        if (g.nindd != m->Ud.rows) { rc = gpm_error(GPM_EDATA, "constrain: %d dynamics inducing inputs, expected %d", m->Ud.rows, g.nindd); goto done; }
        copy_mat(&g.U, &m->U);
        copy_mat(&g.Ud, &m->Ud);
    }
    memcpy(g.theta, m->theta, sizeof g.theta);
    memcpy(g.thetad, m->thetad, sizeof g.thetad);
    if (npairs > 0) {
        g.topo = llr;
        g.topo_gamma = LLR_GAMMA;
        g.npairs = npairs;
        g.pairs = pairs;
        g.pair_gamma = weight;
        if (o->constrain_start == GPM_CSTART_ISOMAP && (rc = gpm_embed_isomap(&m->Y, LLR_K_FOR(m), npairs, pairs, &g.X)) < 0)
            goto done;
    }
    gpm_gpdm_opts_t go;
    gpm_gpdm_opts_init(&go);
    go.iters = o->constrain_iters;
    go.balanced = o->balanced;
    go.lambda = m->lambda;
    /* the fixed objective holds the hyperparameters where the fit left them */
    go.objective = o->objective;
    memcpy(go.theta_fixed, m->theta, sizeof go.theta_fixed);
    memcpy(go.thetad_fixed, m->thetad, sizeof go.thetad_fixed);
    go.seed = o->seed;
    go.verbosity = gpm_log_get_level() >= GPM_LOG_DEBUG ? 1 : 0;
    gpm_gpdm_fit_t res;
    if ((rc = gpm_gpdm_fit(&g, &go, &res)) < 0) goto done;
    gpm_log(GPM_LOG_INFO, "[gpmgm constrain] %d pairs, weight %g: objective %.10g -> %.10g in %d iterations", npairs, weight,
            res.f_start, res.f_end, res.iterations);
    memcpy(m->X.data, g.X.data, sizeof(double) * (size_t)m->X.rows * (size_t)m->X.cols);
    memcpy(m->W, g.W, sizeof(double) * (size_t)m->D);
    memcpy(m->theta, g.theta, sizeof m->theta);
    memcpy(m->thetad, g.thetad, sizeof m->thetad);
    if (m->approx) {
        copy_mat(&m->U, &g.U);
        copy_mat(&m->Ud, &g.Ud);
    }
done:
    gpm_gpdm_destroy(&g);
    return rc;
}

/* snprintf at buf + *len, *len kept below n (a truncated message stays a message) */
static void GPM_FORMAT(4, 5) append(char *buf, size_t n, size_t *len, const char *fmt, ...)
{
    va_list ap;
    if (*len + 1 >= n) return;
    va_start(ap, fmt);
    int w = vsnprintf(buf + *len, n - *len, fmt, ap);
    va_end(ap);
    if (w > 0) *len = *len + (size_t)w < n ? *len + (size_t)w : n - 1;
}

/* Append one weight's figures to buf (size n, used *len): the per-weight line of -v and of the
 * summary the search ends with. */
static void put_try(char *buf, size_t n, size_t *len, const gpm_constrain_try_t *t, char (*labels)[64])
{
    const gpm_constrain_criterion_t *c = &t->crit;
    const gpm_constrain_reach_t *r = &t->reach;
    append(buf, n, len, "weight %g: (a) %.3g, (b) x%.3f / x%.3f (held out x%.3f / x%.3f): (a) and (b) %s", t->weight,
           c->pair_ratio_max, c->recon_growth_max, c->onestep_growth_max, c->recon_loo_growth_max, c->onestep_loo_growth_max,
           c->met ? "met" : "not met");
    for (int k = 0; t->reach_measured && k < r->napairs; k++) {
        const char *a = labels[r->a[k]], *b = labels[r->b[k]];
        append(buf, n, len, "; (c) %s -> %s %.1f%%, %s -> %s %.1f%%, between them %.1f%% against the fit's %.1f%%", a, b,
               100 * r->after_ab[k], b, a, 100 * r->after_ba[k], 50 * (r->after_ab[k] + r->after_ba[k]),
               50 * (r->before_ab[k] + r->before_ba[k]));
    }
    if (t->reach_measured) append(buf, n, len, ": (c) %s", r->met ? "met" : "not met");
}

/* The search of --constrain-weight auto: the fit's reachability and the unconstrained refit's
 * figures to compare with, then each weight from the same start until one meets (a), (b), (c). */
static int search(gpm_model_t *m, const gpm_pipeline_opts_t *o, const int *starts, const gpm_gpdm_llr_t *llr, int npairs,
                  const int (*cp)[2], const double *ladder, int nl, const gpm_particles_opts_t *po, gpm_constrain_search_t *out,
                  gpm_constrain_figures_t *kept, int *have_kept)
{
    state_t start = {GPM_MAT_INIT, NULL, {0}, {0}}, best = {GPM_MAT_INIT, NULL, {0}, {0}};
    gpm_constrain_figures_t before, after, best_fig;
    gpm_constrain_criterion_t c;
    gpm_constrain_reach_t fit_reach;
    gpm_particles_result_t *pr = gpm_malloc(2, sizeof *pr); /* the fit's, a weight's: 2 KB each */
    char labels[GPM_PARTICLES_MAX_ACTIONS][64];
    int rc, have_best = 0;
    memset(out, 0, sizeof *out);
    out->chosen = -1;
    *have_kept = 0;
    if (!pr) return GPM_ENOMEM;
    if (nl > GPM_CONSTRAIN_LADDER_MAX) { rc = gpm_error(GPM_EUSAGE, "constrain: %d weights, at most %d", nl, GPM_CONSTRAIN_LADDER_MAX); goto done; }
    if ((rc = gpm_model_actions(m, labels, NULL)) < 0) goto done;
    if ((rc = state_save(m, &start)) < 0) goto done;
    if ((rc = gpm_particles_run(m, po, &pr[0])) < 0) goto done;
    /* the fit against itself: its reachability in the report's layout */
    if ((rc = gpm_constrain_reach(m, npairs, cp, &pr[0], &pr[0], &fit_reach)) < 0) goto done;
    for (int k = 0; k < fit_reach.napairs; k++)
        gpm_log(GPM_LOG_INFO, "[gpmgm constrain] the fit: %s -> %s %.1f%%, %s -> %s %.1f%% of %d particles in %d steps (seed %lu)",
                labels[fit_reach.a[k]], labels[fit_reach.b[k]], 100 * fit_reach.before_ab[k], labels[fit_reach.b[k]],
                labels[fit_reach.a[k]], 100 * fit_reach.before_ba[k], pr[0].n, pr[0].steps, po->seed);
    if ((rc = refit_once(m, o, starts, llr, 0, cp, 0)) < 0 || (rc = gpm_constrain_figures(m, npairs, cp, &before)) < 0) goto done;
    if ((rc = gpm_constrain_criterion(m, npairs, cp, &before, &before, &c)) < 0) goto done;
    double ratio0 = c.pair_ratio_max;
    gpm_log(GPM_LOG_INFO, "[gpmgm constrain] unconstrained refit: pair latent/pose distance ratio %.3g", ratio0);
    for (int k = 0; k < nl && out->chosen < 0; k++) {
        gpm_constrain_try_t *t = &out->tries[out->ntries++];
        t->weight = ladder[k];
        state_load(m, &start);
        if ((rc = refit_once(m, o, starts, llr, npairs, cp, ladder[k])) < 0) goto done;
        if ((rc = gpm_constrain_figures(m, npairs, cp, &after)) < 0 || (rc = gpm_constrain_criterion(m, npairs, cp, &before, &after, &t->crit)) < 0)
            goto done;
        if (t->crit.met) {
            if ((rc = gpm_particles_run(m, po, &pr[1])) < 0 || (rc = gpm_constrain_reach(m, npairs, cp, &pr[0], &pr[1], &t->reach)) < 0)
                goto done;
            t->reach_measured = 1;
        }
        t->met = t->crit.met && t->reach.met;
        {
            char line[1024];
            size_t len = 0;
            put_try(line, sizeof line, &len, t, labels);
            gpm_log(GPM_LOG_INFO, "[gpmgm constrain] %s", line);
        }
        if (t->met) {
            out->chosen = k;
            *kept = after;
            *have_kept = 1;
        } else if (ladder[k] == GPM_CONSTRAIN_WEIGHT_DEFAULT) {
            if ((rc = state_save(m, &best)) < 0) goto done;
            have_best = 1;
            best_fig = after;
        }
    }
    /* One message at the level the default verbosity shows (the user asked for the choice, and it
     * is made on these figures); one line per weight, as -v prints them as they come. */
    {
        char sum[2000];
        size_t len = 0;
        out->weight = out->chosen >= 0 ? ladder[out->chosen] : GPM_CONSTRAIN_WEIGHT_DEFAULT;
        if (out->chosen >= 0) append(sum, sizeof sum, &len, "--constrain-weight auto chose %g, the smallest weight that meets "
                                                      "the criterion", out->weight);
        else append(sum, sizeof sum, &len, "--constrain-weight auto: criterion not met by any weight from %g to %g; kept the "
                                     "default %g", ladder[0], ladder[out->ntries - 1], out->weight);
        append(sum, sizeof sum, &len, " ((a) pair ratio <= %.3g, (b) in-sample reconstruction / one-step growth "
                                "<= x%.2f, (c) reachability between the paired actions, the mean of both directions, above the "
                                "fit's; %d particles, %d steps, seed %lu)", GPM_CONSTRAIN_PAIR_RATIO, GPM_CONSTRAIN_GROWTH, pr[0].n,
                                pr[0].steps, po->seed);
        for (int k = 0; k < fit_reach.napairs; k++)
            append(sum, sizeof sum, &len, "\n  the fit: %s -> %s %.1f%%, %s -> %s %.1f%%", labels[fit_reach.a[k]],
                                    labels[fit_reach.b[k]], 100 * fit_reach.before_ab[k], labels[fit_reach.b[k]],
                                    labels[fit_reach.a[k]], 100 * fit_reach.before_ba[k]);
        append(sum, sizeof sum, &len, "\n  the unconstrained refit: (a) %.3g", ratio0);
        for (int k = 0; k < out->ntries; k++) {
            append(sum, sizeof sum, &len, "\n  ");
            put_try(sum, sizeof sum, &len, &out->tries[k], labels);
        }
        gpm_log(GPM_LOG_WARN, "%s", sum);
    }
    if (out->chosen < 0) {
        if (have_best) {
            state_load(m, &best);
            /* the state holds no inducing inputs: a sparse model's figures are taken anew */
            if (!m->approx) {
                *kept = best_fig;
                *have_kept = 1;
            }
        } else {
            /* the default is not on this ladder: refit with it */
            state_load(m, &start);
            rc = refit_once(m, o, starts, llr, npairs, cp, out->weight);
        }
    }
    /* the stage's one line at the default verbosity is the last progress line: the choice, not
     * the last weight tried */
    if (rc >= 0)
        gpm_log(GPM_LOG_INFO, "[gpmgm constrain] kept weight %g (%s)", out->weight,
                out->chosen >= 0 ? "the smallest that meets the criterion" : "the default: no weight met the criterion");
done:
    state_free(&start);
    state_free(&best);
    free(pr);
    return rc;
}

/* The stage; ladder non-NULL: search it (auto). */
static int stage(gpm_model_t *m, const gpm_pipeline_opts_t *o, const double *ladder, int nl, const gpm_particles_opts_t *po,
                 gpm_constrain_search_t *out)
{
    int (*pairs)[2] = NULL, npairs = 0, rc, *starts = NULL, have_llr = 0, have_fig = 0;
    gpm_constrain_figures_t f;
    gpm_gpdm_llr_t llr;
    memset(&llr, 0, sizeof llr);
    if (m->stage != GPM_STAGE_ENDPOINTS)
        return gpm_error(GPM_EUSAGE, "constrain needs a model at stage endpoints, found %s", gpm_model_stage_name(m->stage));
    if ((rc = gpm_constrain_pairs(m, &pairs, &npairs)) < 0) return rc;
    if (!(starts = gpm_malloc((size_t)m->nseq, sizeof(int)))) { rc = GPM_ENOMEM; goto done; }
    for (int s = 0; s < m->nseq; s++) starts[s] = m->seq[s].start;
    if (npairs > 0) {
        if ((rc = gpm_gpdm_llr_build(&m->Y, LLR_K_FOR(m), LLR_REG, npairs, (const int (*)[2])pairs, &llr)) < 0) goto done;
        have_llr = 1;
    }
    const int (*cp)[2] = (const int (*)[2])pairs;
    double weight = o->constrain_weight > 0 ? o->constrain_weight : GPM_CONSTRAIN_WEIGHT_DEFAULT;
    if (ladder && npairs > 0) {
        if ((rc = search(m, o, starts, &llr, npairs, cp, ladder, nl, po, out, &f, &have_fig)) < 0) goto done;
        weight = out->weight;
    } else {
        if (ladder) weight = GPM_CONSTRAIN_WEIGHT_DEFAULT; /* auto without pairs: nothing to choose */
        if ((rc = refit_once(m, o, starts, &llr, npairs, cp, weight)) < 0) goto done;
        if (out) {
            memset(out, 0, sizeof *out);
            out->chosen = -1;
            out->weight = weight;
        }
    }

    free(m->constraints);
    m->constraints = gpm_malloc((size_t)npairs + 1, sizeof *m->constraints);
    if (!m->constraints) { rc = GPM_ENOMEM; goto done; }
    for (int k = 0; k < npairs; k++) {
        m->constraints[k].r0 = pairs[k][0];
        m->constraints[k].r1 = pairs[k][1];
        m->constraints[k].weight = weight;
    }
    m->nconstraints = npairs;
    m->stage = GPM_STAGE_CONSTRAINED;
    /* the figures cost held-out GP solves: only when asked for (-v), and not again for the state
     * the auto search measured and kept; a sparse model's are its own approximation's, O(N M^2) */
    if (npairs > 0 && gpm_log_get_level() >= GPM_LOG_DEBUG) {
        if (!have_fig && (rc = gpm_constrain_figures(m, npairs, cp, &f)) < 0) goto done;
        gpm_log(GPM_LOG_DEBUG, "[gpmgm constrain] pairs at most %.4g apart (mean %.4g), median nearest-neighbour spacing %.4g",
                f.pair_max, f.pair_mean, f.nn_median);
        for (int a = 0; a < f.nactions; a++)
            gpm_log(GPM_LOG_DEBUG, "[gpmgm constrain] %s: reconstruction %.4g (held out %.4g), one-step %.4g (held out %.4g)",
                    f.labels[a], f.recon[a], f.recon_loo[a], f.onestep[a], f.onestep_loo[a]);
    }
done:
    if (have_llr) gpm_gpdm_llr_destroy(&llr);
    free(pairs);
    free(starts);
    return rc;
}

int gpm_stage_constrain_auto(gpm_model_t *m, const gpm_pipeline_opts_t *o, const double *ladder, int nl,
                             const gpm_particles_opts_t *po, gpm_constrain_search_t *out)
{
    const double def[] = GPM_CONSTRAIN_LADDER;
    gpm_particles_opts_t pd;
    gpm_constrain_search_t local;
    gpm_particles_opts_init(&pd);
    if (!ladder) {
        ladder = def;
        nl = (int)(sizeof def / sizeof def[0]);
    }
    if (nl < 1) return gpm_error(GPM_EUSAGE, "constrain: an empty ladder of weights");
    return stage(m, o, ladder, nl, po ? po : &pd, out ? out : &local);
}

int gpm_stage_constrain(gpm_model_t *m, const gpm_pipeline_opts_t *o)
{
    if (o->constrain_weight == GPM_CONSTRAIN_WEIGHT_AUTO) return gpm_stage_constrain_auto(m, o, NULL, 0, NULL, NULL);
    return stage(m, o, NULL, 0, NULL, NULL);
}
