/* fit.c: stage 1, a GPDM on all actions together (the engine is src/gpdm.c).
 *
 * Clips are read, resampled to the target rate, checked to share one skeleton, encoded in one
 * feature layout (feature.h) and stacked; each clip is one sequence of the GPDM, labelled with its
 * action, so the dynamics never pair frames across clips. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "checkpoint.h"
#include "gpdm.h"
#include "pipeline.h"
#include "resample.h"

/* Offsets may differ a little between captures of one performer (re-calibration). */
#define SKELETON_OFFSET_TOL_REL 0.05
#define CONST_TOL 1e-6

static int save_checkpoint(const gpm_gpdm_state_t *st, void *ctx)
{
    int rc = gpm_checkpoint_save((const char *)ctx, st);
    if (rc == 0) gpm_log(GPM_LOG_INFO, "[gpmgm fit] checkpoint after iteration %d: %s", st->iterations, (const char *)ctx);
    return rc;
}

static int set_str(char **dst, const char *src)
{
    free(*dst);
    *dst = NULL;
    if (!src) return 0;
    *dst = gpm_strdup(src);
    return *dst ? 0 : GPM_ENOMEM;
}

int gpm_stage_fit_clips(const gpm_clip_t *const *clips, const char *const *actions, int nclips,
                        const gpm_pipeline_opts_t *o, gpm_model_t **out)
{
    gpm_layout_t L = {0};
    gpm_mat_t Y = GPM_MAT_INIT;
    gpm_gpdm_t g;
    gpm_gpdm_state_t resume = {0};
    int gpdm_ready = 0, *starts = NULL, rc;
    gpm_seq_start_t *origin = NULL;
    gpm_model_t *m = NULL;
    char msg[512];

    *out = NULL;
    memset(&g, 0, sizeof g);
    if (nclips < 1) return gpm_error(GPM_EUSAGE, "no clips to fit");
    if ((rc = gpm_pipeline_opts_check(o)) < 0) return rc;
    double tol = SKELETON_OFFSET_TOL_REL * gpm_skeleton_height(clips[0]->skel);
    for (int c = 1; c < nclips; c++)
        if (gpm_skeleton_compare(clips[0]->skel, clips[c]->skel, tol, msg, sizeof msg))
            return gpm_error(GPM_EDATA, "%s: skeleton differs from %s's: %s (all clips of one model must share a skeleton)",
                             clips[c]->source ? clips[c]->source : "clip", clips[0]->source ? clips[0]->source : "the first clip", msg);
    for (int c = 0; c < nclips; c++)
        if (clips[c]->nframes < 2)
            return gpm_error(GPM_EDATA, "%s: %d frame(s); a sequence needs at least 2 for the dynamics",
                             clips[c]->source ? clips[c]->source : "clip", clips[c]->nframes);
    if ((rc = gpm_layout_build(clips, nclips, CONST_TOL, &L)) < 0) return rc;

    int N = 0;
    for (int c = 0; c < nclips; c++) N += clips[c]->nframes;
    starts = gpm_malloc((size_t)nclips, sizeof(int));
    origin = gpm_calloc((size_t)nclips, sizeof *origin);
    if (!starts || !origin) { rc = GPM_ENOMEM; goto fail; }
    if ((rc = gpm_mat_init(&Y, N, L.ndims)) < 0) goto fail;
    for (int c = 0, row = 0; c < nclips; c++) {
        gpm_mat_t R = GPM_MAT_INIT;
        if ((rc = gpm_feature_encode(&L, clips[c], &R, &origin[c])) < 0) goto fail;
        for (int d = 0; d < L.ndims; d++)
            for (int i = 0; i < R.rows; i++) GPM_AT(&Y, row + i, d) = GPM_AT(&R, i, d);
        starts[c] = row;
        row += R.rows;
        gpm_mat_destroy(&R);
    }
    if (!gpm_mat_all_finite(&Y)) { rc = gpm_error(GPM_EDATA, "features are not finite"); goto fail; }

    gpm_gpdm_opts_t go;
    gpm_gpdm_opts_init(&go);
    go.iters = o->iters;
    go.balanced = o->balanced;
    go.objective = o->objective;
    go.seed = o->seed;
    go.holdout_every = o->holdout_every;
    go.holdout_patience = o->holdout_patience;
    go.verbosity = gpm_log_get_level() >= GPM_LOG_INFO ? 1 : 0;
    int approx = gpm_pipeline_approx(o, N), nind = o->inducing < N ? o->inducing : N;
    if ((rc = gpm_gpdm_init_approx(&g, &Y, nclips, starts, go.q, approx, approx ? nind : 0)) < 0) goto fail;
    gpdm_ready = 1;
    if ((rc = gpm_gpdm_init_start(&g, &go)) < 0 || (rc = gpm_gpdm_init_inducing(&g)) < 0) goto fail;
    gpm_log(GPM_LOG_INFO, "[gpmgm fit] %d clips, %d frames at %.6g fps, %d feature dims (%d before dropping constants), "
            "q=%d, %s GPs%s", nclips, N, clips[0]->frame_time > 0 ? 1 / clips[0]->frame_time : 0, L.ndims, L.nfull, go.q,
            gpm_approx_name(approx), approx ? "" : " (exact)");
    if (approx) gpm_log(GPM_LOG_INFO, "[gpmgm fit] %d inducing points for f_O, %d for f_D", g.nind, g.nindd);
    gpm_gpdm_fit_t res;
    go.restart_every = o->checkpoint_every;
    if (o->holdout_every > 0 && o->checkpoint_every > 0)
        gpm_log(GPM_LOG_INFO, "[gpmgm fit] no held-out stop (--checkpoint-every keeps no state for it): the fit runs to --iters");
    if (o->checkpoint) {
        go.checkpoint = save_checkpoint;
        go.checkpoint_ctx = (void *)o->checkpoint;
    }
    if (o->resume && (rc = gpm_checkpoint_load(o->resume, &resume)) < 0) goto fail;
    go.resume = o->resume ? &resume : NULL;
    if ((rc = gpm_gpdm_fit(&g, &go, &res)) < 0) {
        if (o->resume) gpm_error_wrap(rc, "%s", o->resume);
        goto fail;
    }
    gpm_gpdm_state_destroy(&resume);
    gpm_log(GPM_LOG_INFO, "[gpmgm fit] objective start=%.16g end=%.16g after %d iterations (%s), %.2f s",
            res.f_start, res.f_end, res.iterations, res.stop ? res.stop : "", res.wall_s);
    if (res.holdout_iteration >= 0)
        gpm_log(GPM_LOG_INFO, "[gpmgm fit] kept the point of iteration %d (held-out score %.6g)", res.holdout_iteration,
                res.holdout_score);

    if (!(m = gpm_model_init())) { rc = GPM_ENOMEM; goto fail; }
    m->stage = GPM_STAGE_FIT;
    m->fit.objective_start = res.f_start;
    m->fit.objective_end = res.f_end;
    m->fit.iterations = res.iterations;
    m->fit.seed = o->seed;
    if (!(m->skel = gpm_skeleton_dup(clips[0]->skel))) { rc = GPM_ENOMEM; goto fail; }
    m->layout = L;
    memset(&L, 0, sizeof L);
    m->nseq = nclips;
    if (!(m->seq = gpm_calloc((size_t)nclips, sizeof *m->seq))) { rc = GPM_ENOMEM; goto fail; }
    for (int c = 0; c < nclips; c++) {
        gpm_model_seq_t *s = &m->seq[c];
        if ((rc = set_str(&s->action, actions[c])) < 0 || (rc = set_str(&s->source, clips[c]->source)) < 0) goto fail;
        s->first = 1;
        s->last = clips[c]->nframes;
        s->start = starts[c];
        s->nframes = clips[c]->nframes;
        s->source_frame_time = clips[c]->frame_time; /* gpm_stage_fit: the rate before resampling */
        s->origin = origin[c];
    }
    m->Y = Y;
    Y = (gpm_mat_t)GPM_MAT_INIT;
    if ((rc = gpm_mat_dup(&m->X, &g.X)) < 0) goto fail;
    m->D = g.D;
    if (!(m->W = gpm_malloc((size_t)g.D, sizeof(double)))) { rc = GPM_ENOMEM; goto fail; }
    memcpy(m->W, g.W, (size_t)g.D * sizeof(double));
    memcpy(m->theta, g.theta, sizeof m->theta);
    memcpy(m->thetad, g.thetad, sizeof m->thetad);
    m->lambda = g.lambda;
    m->approx = g.approx;
    if (g.approx && ((rc = gpm_mat_dup(&m->U, &g.U)) < 0 || (rc = gpm_mat_dup(&m->Ud, &g.Ud)) < 0)) goto fail;
    gpm_gpdm_destroy(&g);
    free(starts);
    free(origin);
    *out = m;
    return 0;

fail:
    gpm_gpdm_state_destroy(&resume);
    if (gpdm_ready) gpm_gpdm_destroy(&g);
    gpm_model_destroy(&m);
    gpm_layout_destroy(&L);
    gpm_mat_destroy(&Y);
    free(starts);
    free(origin);
    return rc;
}

int gpm_stage_fit(const gpm_fit_clip_t *specs, int nclips, const gpm_mocap_opts_t *mo,
                  const gpm_pipeline_opts_t *o, gpm_model_t **out)
{
    gpm_clip_t **clips = NULL;
    const char **actions = NULL;
    long *first = NULL, *last = NULL;
    double *src_ft = NULL;
    int rc = 0;

    *out = NULL;
    if (nclips < 1) return gpm_error(GPM_EUSAGE, "no clips to fit (give --action LABEL CLIP...)");
    clips = gpm_calloc((size_t)nclips, sizeof *clips);
    actions = gpm_calloc((size_t)nclips, sizeof *actions);
    first = gpm_calloc((size_t)nclips, sizeof *first);
    last = gpm_calloc((size_t)nclips, sizeof *last);
    src_ft = gpm_calloc((size_t)nclips, sizeof *src_ft);
    if (!clips || !actions || !first || !last || !src_ft) { rc = GPM_ENOMEM; goto done; }
    for (int c = 0; c < nclips; c++) {
        char path[4096];
        long f, l;
        if ((rc = gpm_clipspec_parse(specs[c].spec, path, sizeof path, &f, &l)) < 0) goto done;
        first[c] = f;
        if ((rc = gpm_mocap_read(specs[c].spec, mo, &clips[c])) < 0) goto done;
        actions[c] = specs[c].action;
        last[c] = f + clips[c]->nframes - 1;
        src_ft[c] = clips[c]->frame_time;
        if (o->fps > 0 && fabs(1.0 / clips[c]->frame_time - o->fps) > 1e-6 * o->fps) {
            gpm_clip_t *r = NULL;
            if ((rc = gpm_clip_resample(clips[c], o->fps, &r)) < 0) {
                gpm_error_wrap(rc, "%s", specs[c].spec);
                goto done;
            }
            gpm_clip_destroy(clips[c]);
            clips[c] = r;
        }
        if ((rc = set_str(&clips[c]->source, path)) < 0) goto done;
    }
    if ((rc = gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, nclips, o, out)) < 0) goto done;
    /* Record the source frame range as the user gave it and the file's own rate (before
     * resampling), so every frame a person reads can be the file's own. */
    for (int c = 0; c < nclips; c++) {
        gpm_model_seq_t *s = &(*out)->seq[c];
        s->first = (int)first[c];
        s->last = (int)last[c];
        s->source_frame_time = src_ft[c];
    }
done:
    for (int c = 0; clips && c < nclips; c++) gpm_clip_destroy(clips[c]);
    free(clips);
    free(last);
    free(src_ft);
    free(actions);
    free(first);
    return rc;
}
