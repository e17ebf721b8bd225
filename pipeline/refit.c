/* refit.c: stage 8, the final mappings: f_O and f_D conditioned on the training rows plus the kept
 * paths' points (sample X fixed, hyperparameters as fitted; GP regression, no new optimisation).
 *
 * refit.X = [X; each kept path's candidate points in path order, each once], refit.Y the matching
 * poses; paths[].nodes are renumbered to rows of refit.X, and the dynamics map of a refit model
 * (prior.c) adds each path's consecutive nodes as directed pairs, so f_D follows the transitions.
 *
 * Two things make those pairs carry a particle from one action into the other (README "The model
 *    as a motion prior"):
 *  - A candidate blends S frames either side of its end points, so a path's first and last nodes
 *    are near-copies of its source's and target's own frames: a second, slightly offset track
 *    along each action that adds no transition, slows the action's flow where its steps are
 *    shorter, and on CMU 16 put the jump -> walk arrival on top of the walk -> jump departure.
 *    f_D therefore chains only the span of each path that has left its source (gpm_refit_path_span);
 *    the path itself, its poses and what export makes of it, stay whole.
 *  - The fit's dynamics kernel is smooth on purpose (inverse width 0.2: a length scale of about
 *    eight spacings), and at that width the regression all but ignores a path of a few dozen
 *    pairs among the actions' hundreds: along the CMU 16 paths E[f_D] missed the path's next node
 *    by 0.3-3 spacings and the mean flow from the path's own nodes went back to the source. The
 *    refit's f_D takes the inverse width, from the fit's times GPM_REFIT_WIDTH_LADDER, with the
 *    smallest held-out (leave-one-out, R&W eq. 5.12) one-step error: ln of the actions' pooled
 *    relative error plus ln of the paths', so the few path pairs weigh as much as the many action
 *    pairs. The fit's own width is the first rung (kept when nothing beats it). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline.h"

#include "gpdm.h"
#include "model_lookup.h"
#include "prior.h"

#define GPM_REFIT_WIDTH_LADDER {1.0, 2.5, 5.0, 10.0, 15.0, 25.0}
/* a sparse model's pairs are too many for the N x N held-out inverses: it keeps the fit's width */

/* The frame of sequence s nearest row n of refit.X into *row, the distance into *d. */
static void nearest_in_seq(const gpm_model_t *m, int s, int n, int *row, double *d)
{
    double b2 = INFINITY;
    *row = -1;
    for (int i = m->seq[s].start; i < m->seq[s].start + m->seq[s].nframes; i++) {
        double e = 0;
        for (int c = 0; c < m->X.cols; c++) {
            double v = GPM_AT(&m->X, i, c) - GPM_AT(&m->refit.X, n, c);
            e += v * v;
        }
        if (e < b2) {
            b2 = e;
            *row = i;
        }
    }
    *d = sqrt(b2);
}

int gpm_refit_path_span(const gpm_model_t *m, int k, double eps, int *h, int *t, int *ra, int *rb)
{
    const gpm_model_path_t *P = &m->paths[k];
    int n = P->nnodes, row;
    double d;
    *h = 0;
    *t = n - 1;
    *ra = n ? P->nodes[0] : -1;
    *rb = n ? P->nodes[n - 1] : -1;
    if (n < 3 || !(eps > 0) || P->from < 0 || P->from >= m->nseq || P->to < 0 || P->to >= m->nseq) return 0;
    for (int i = 0; i < n; i++)
        if (P->nodes[i] < 0 || P->nodes[i] >= m->refit.X.rows)
            return gpm_error(GPM_EDATA, "path %d: node %d outside the refit set of %d rows", k + 1, P->nodes[i], m->refit.X.rows);
    int hh = 0, tt = n - 1;
    for (; hh + 1 < n; hh++) {
        nearest_in_seq(m, P->from, P->nodes[hh + 1], &row, &d);
        if (d > eps) break;
    }
    for (; tt - 1 > hh; tt--) {
        nearest_in_seq(m, P->to, P->nodes[tt - 1], &row, &d);
        if (d > eps) break;
    }
    if (tt - hh < 2) return 0; /* never leaves: the whole path */
    *h = hh;
    *t = tt;
    nearest_in_seq(m, P->from, P->nodes[hh], ra, &d);
    nearest_in_seq(m, P->to, P->nodes[tt], rb, &d);
    return 0;
}

int gpm_refit_choose_width(gpm_model_t *m)
{
    int *pin = NULL, *pout = NULL, np = 0, ns = 0, q = m->refit.X.cols, rc;
    gpm_mat_t Xi = GPM_MAT_INIT, Xo = GPM_MAT_INIT;
    double *loo = NULL, *step = NULL;
    const double ladder[] = GPM_REFIT_WIDTH_LADDER, w0 = m->refit.thetad[1];
    double best = INFINITY, bw = w0;
    if ((rc = gpm_model_refit_dynamics_pairs(m, &pin, &pout, &np, &ns)) < 0) return rc;
    if (np == ns) goto done; /* no path pairs: nothing to weigh against */
    if ((rc = gpm_mat_init(&Xi, np, q)) < 0 || (rc = gpm_mat_init(&Xo, np, q)) < 0) goto done;
    loo = gpm_malloc((size_t)np, sizeof *loo);
    step = gpm_malloc((size_t)np, sizeof *step);
    if (!loo || !step) { rc = GPM_ENOMEM; goto done; }
    for (int i = 0; i < np; i++) {
        step[i] = 0;
        for (int c = 0; c < q; c++) {
            GPM_AT(&Xi, i, c) = GPM_AT(&m->refit.X, pin[i], c);
            GPM_AT(&Xo, i, c) = GPM_AT(&m->refit.X, pout[i], c);
            step[i] += (GPM_AT(&Xo, i, c) - GPM_AT(&Xi, i, c)) * (GPM_AT(&Xo, i, c) - GPM_AT(&Xi, i, c));
        }
    }
    for (size_t l = 0; l < sizeof ladder / sizeof ladder[0]; l++) {
        const double *td = m->refit.thetad;
        gpm_kernel_t kd = {GPM_KERNEL_LIN_RBF, {td[0], w0 * ladder[l], td[2], td[3]}};
        if ((rc = gpm_gp_residuals_sq(&kd, td[3], &Xi, &Xo, NULL, loo)) < 0) goto done;
        double e[2] = {0, 0}, v[2] = {0, 0};
        for (int i = 0; i < np; i++) {
            e[i >= ns] += loo[i];
            v[i >= ns] += step[i];
        }
        if (!(e[0] > 0 && e[1] > 0 && v[0] > 0 && v[1] > 0)) continue;
        double score = log(e[0] / v[0]) + log(e[1] / v[1]);
        gpm_log(GPM_LOG_DEBUG, "[gpmgm refit] f_D inverse width %g: held-out one-step %.4g (actions), %.4g (paths)", w0 * ladder[l],
                e[0] / v[0], e[1] / v[1]);
        if (score < best) {
            best = score;
            bw = w0 * ladder[l];
        }
    }
    m->refit.thetad[1] = bw;
done:
    free(pin);
    free(pout);
    free(loo);
    free(step);
    gpm_mat_destroy(&Xi);
    gpm_mat_destroy(&Xo);
    return rc;
}

int gpm_stage_refit(gpm_model_t *m, const gpm_pipeline_opts_t *o)
{
    (void)o;
    if (m->stage != GPM_STAGE_PRUNED)
        return gpm_error(GPM_EUSAGE, "refit needs a model at stage prune, found %s", gpm_model_stage_name(m->stage));
    int N = m->X.rows, q = m->X.cols, D = m->Y.cols, total = 0;
    for (int c = 0; c < m->ncandidates; c++) total += m->candidates[c].latent.rows;
    int *map = gpm_malloc((size_t)total + 1, sizeof(int)), M = N, rc = 0;
    if (!map) return GPM_ENOMEM;
    for (int i = 0; i < total; i++) map[i] = -1;
    for (int p = 0; p < m->npaths; p++)
        for (int k = 0; k < m->paths[p].nnodes; k++) {
            int n = m->paths[p].nodes[k], c = 0, r = 0;
            if (n < 0) { free(map); return gpm_error(GPM_EDATA, "path %d: negative node id", p); }
            if (n < N) continue;
            if ((rc = gpm_model_node_candidate(m, n, &c, &r)) < 0) { free(map); return rc; }
            if (map[n - N] < 0) map[n - N] = M++;
        }
    gpm_model_refit_t R;
    memset(&R, 0, sizeof R);
    R.nbase = N;
    if ((rc = gpm_mat_init(&R.X, M, q)) < 0 || (rc = gpm_mat_init(&R.Y, M, D)) < 0) goto fail;
    for (int j = 0; j < q; j++)
        for (int i = 0; i < N; i++) GPM_AT(&R.X, i, j) = GPM_AT(&m->X, i, j);
    for (int j = 0; j < D; j++)
        for (int i = 0; i < N; i++) GPM_AT(&R.Y, i, j) = GPM_AT(&m->Y, i, j);
    for (int i = 0; i < total; i++) {
        if (map[i] < 0) continue;
        int c = 0, r = 0;
        if ((rc = gpm_model_node_candidate(m, N + i, &c, &r)) < 0) goto fail;
        const gpm_model_candidate_t *cd = &m->candidates[c];
        for (int j = 0; j < q; j++) GPM_AT(&R.X, map[i], j) = GPM_AT(&cd->latent, r, j);
        for (int j = 0; j < D; j++) GPM_AT(&R.Y, map[i], j) = GPM_AT(&cd->poses, r, j);
    }
    if (!(R.W = gpm_malloc((size_t)D, sizeof(double)))) { rc = GPM_ENOMEM; goto fail; }
    memcpy(R.W, m->W, (size_t)D * sizeof(double));
    memcpy(R.theta, m->theta, sizeof R.theta);
    memcpy(R.thetad, m->thetad, sizeof R.thetad);
    R.lambda = m->lambda;
    for (int p = 0; p < m->npaths; p++)
        for (int k = 0; k < m->paths[p].nnodes; k++) {
            int n = m->paths[p].nodes[k];
            if (n >= N) m->paths[p].nodes[k] = map[n - N];
        }
    gpm_mat_destroy(&m->refit.X);
    gpm_mat_destroy(&m->refit.Y);
    free(m->refit.W);
    m->refit = R;
    m->stage = GPM_STAGE_REFIT;
    if (!m->approx && (rc = gpm_refit_choose_width(m)) < 0) {
        free(map);
        return rc;
    }
    gpm_log(GPM_LOG_INFO, "[gpmgm refit] %d paths add %d latent points to the %d training rows; f_D inverse width %g (the fit's %g)",
            m->npaths, M - N, N, m->refit.thetad[1], m->thetad[1]);
    free(map);
    return 0;
fail:
    gpm_mat_destroy(&R.X);
    gpm_mat_destroy(&R.Y);
    free(R.W);
    free(map);
    return rc;
}
