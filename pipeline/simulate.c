#include "simulate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "prior.h"

void gpm_simulate_opts_init(gpm_simulate_opts_t *o)
{
    memset(o, 0, sizeof *o);
    o->steps = 120;
    o->seconds = -1;
}

int gpm_simulate_start_row(const gpm_model_t *m, const gpm_simulate_opts_t *o, int *row)
{
    *row = 0;
    if (o->seq < 0 || o->seq >= m->nseq) return gpm_error(GPM_EUSAGE, "sequence %d out of range [1, %d]", o->seq + 1, m->nseq);
    const gpm_model_seq_t *S = &m->seq[o->seq];
    int f0 = S->first >= 1 ? S->first : 1, f1 = S->first >= 1 ? S->last : S->nframes, f = o->frame;
    if (o->seconds >= 0) {
        /* the file's frame period: recorded, else what the rows spread over the range imply */
        double ft = m->layout.frame_time, sft = S->source_frame_time;
        if (!(sft > 0)) sft = S->first >= 1 && S->last > S->first && S->nframes >= 2 ? (S->nframes - 1) * ft / (S->last - S->first) : ft;
        if (!(sft > 0)) return gpm_error(GPM_EUSAGE, "a start in seconds needs the model's frame rate, which it does not record");
        f = 1 + (int)lround(o->seconds / sft);
    } else if (f == 0) {
        f = f0;
    }
    int r = gpm_model_seq_row(S, m->layout.frame_time, f);
    if (r < 0)
        return gpm_error(GPM_EUSAGE, "frame %d is outside sequence %d (%s, %s): it holds its frames %d-%d", f, o->seq + 1,
                         S->action, S->source ? S->source : "no file", f0, f1);
    *row = r;
    return 0;
}

int gpm_simulate_run(const gpm_model_t *m, const gpm_simulate_opts_t *o, gpm_mat_t *latent, gpm_mat_t *poses,
                     gpm_clip_t **clip)
{
    int q = m->X.cols, D = m->Y.cols, rc;
    gpm_prior_t *p = NULL;
    gpm_prior_ws_t *ws = NULL;
    gpm_mat_t Xs = GPM_MAT_INIT, Ys = GPM_MAT_INIT;
    double x[8], x1[8];
    if (clip) *clip = NULL;
    if (o->steps < 1 || o->steps > 10000000) return gpm_error(GPM_EUSAGE, "--steps must be in [1, 1e7], found %d", o->steps);
    if (q > 8) return gpm_error(GPM_EUSAGE, "simulate supports up to 8 latent dims, the model has %d", q);
    int row = 0;
    if ((rc = gpm_simulate_start_row(m, o, &row)) < 0) return rc;
    if (clip && !m->skel) return gpm_error(GPM_EUSAGE, "the model has no skeleton (a matrix fit): nothing to decode");
    if ((rc = gpm_prior_init(m, GPM_PRIOR_AUTO, &p)) < 0) return rc;
    if ((rc = gpm_prior_ws_init(p, 1, &ws)) < 0) goto done;
    if ((rc = gpm_mat_init(&Xs, o->steps, q)) < 0 || (rc = gpm_mat_init(&Ys, o->steps, D)) < 0) goto done;
    for (int k = 0; k < q; k++) x[k] = o->use_latent ? o->x0[k] : GPM_AT(&m->X, m->seq[o->seq].start + row, k);
    double *y = gpm_malloc((size_t)D, sizeof(double));
    if (!y) { rc = GPM_ENOMEM; goto done; }
    for (int t = 0; t < o->steps; t++) {
        for (int k = 0; k < q; k++) GPM_AT(&Xs, t, k) = x[k];
        if ((rc = gpm_prior_observe(p, ws, x, y, NULL)) < 0) break;
        for (int d = 0; d < D; d++) GPM_AT(&Ys, t, d) = y[d];
        if ((rc = gpm_prior_step(p, ws, x, x1, NULL)) < 0) break;
        memcpy(x, x1, sizeof x);
    }
    free(y);
    if (rc < 0) goto done;
    if (!gpm_mat_all_finite(&Ys)) { rc = gpm_error(GPM_ENUM, "simulate: the rollout left the finite range"); goto done; }
    if (clip) rc = gpm_feature_decode(&m->layout, m->skel, &Ys, 0, Ys.rows, &m->seq[o->seq].origin, clip);
done:
    if (rc == 0 && latent) { *latent = Xs; Xs = (gpm_mat_t)GPM_MAT_INIT; }
    if (rc == 0 && poses) { *poses = Ys; Ys = (gpm_mat_t)GPM_MAT_INIT; }
    gpm_mat_destroy(&Xs);
    gpm_mat_destroy(&Ys);
    gpm_prior_ws_destroy(ws);
    gpm_prior_destroy(p);
    return rc;
}
