#include "pipeline.h"

#include <math.h>

int gpm_pipeline_approx(const gpm_pipeline_opts_t *o, int N)
{
    if (o->approx != GPM_APPROX_AUTO) return o->approx;
    return N <= GPM_APPROX_AUTO_MAX_DENSE ? GPM_APPROX_DENSE : GPM_APPROX_FITC;
}

void gpm_pipeline_opts_init(gpm_pipeline_opts_t *o)
{
    o->method = GPM_METHOD_GPMGM;
    o->fps = 30;
    o->iters = 300;
    o->balanced = 0;
    o->checkpoint_every = 0;
    o->holdout_every = 10;
    o->holdout_patience = 3;
    o->checkpoint = NULL;
    o->resume = NULL;
    o->objective = GPM_GPDM_OBJ_FIXED;
    o->approx = GPM_APPROX_AUTO;
    o->inducing = 256;
    gpm_endpoints_opts_init(&o->endpoints);
    o->endpoints.max_per_pair = 3; /* the few best per pair, as the paper keeps; bounds the graph */
    o->loops = 0;
    o->constrain_iters = 200;
    o->constrain_weight = 0; /* 0: the constrain stage picks its documented default */
    o->constrain_start = GPM_CSTART_FIT;
    o->S = 30;
    o->interp = GPM_INTERP_SLERP;
    o->max_candidates = 300;
    gpm_mgraph_opts_init(&o->graph);
    gpm_prune_opts_init(&o->prune);
    o->lead_in = 30;
    o->lead_out = 30;
    o->lead_in_s = o->lead_out_s = -1;
    o->w_accel = 10;
    o->graph_free = 0;
    o->decode_fo = 0;
    o->min_action_s = 0.5;
    o->min_action_frames = -1;
    o->foot_fix = 1;
    o->feet = NULL;
    o->out_unit_m = 0;
    o->seed = 1;
}

int gpm_pipeline_opts_check(const gpm_pipeline_opts_t *o)
{
    int rc;
    if (o->method < GPM_METHOD_GPDM || o->method > GPM_METHOD_GPMGM)
        return gpm_error(GPM_EUSAGE, "unknown method %d", (int)o->method);
    if (o->fps < 0 || o->fps > 1000) return gpm_error(GPM_EUSAGE, "--fps must be in [0, 1000], found %g", o->fps);
    if (o->iters < 0) return gpm_error(GPM_EUSAGE, "--iters must be >= 0, found %d", o->iters);
    if (o->holdout_every < 0) return gpm_error(GPM_EUSAGE, "--holdout-every must be >= 0, found %d", o->holdout_every);
    if (o->holdout_patience < 1) return gpm_error(GPM_EUSAGE, "--holdout-patience must be >= 1, found %d", o->holdout_patience);
    if (o->checkpoint_every < 0) return gpm_error(GPM_EUSAGE, "--checkpoint-every must be >= 0, found %d", o->checkpoint_every);
    if (o->approx < GPM_APPROX_DENSE || o->approx > GPM_APPROX_AUTO) return gpm_error(GPM_EUSAGE, "unknown approximation %d", o->approx);
    if (o->inducing < 1) return gpm_error(GPM_EUSAGE, "--inducing must be >= 1, found %d", o->inducing);
    if ((o->checkpoint || o->resume) && o->checkpoint_every < 1)
        return gpm_error(GPM_EUSAGE, "--checkpoint and --resume need --checkpoint-every K (K >= 1)");
    if (o->constrain_iters < 0) return gpm_error(GPM_EUSAGE, "--constrain-iters must be >= 0");
    if (o->constrain_weight < 0 && o->constrain_weight != GPM_CONSTRAIN_WEIGHT_AUTO)
        return gpm_error(GPM_EUSAGE, "--constrain-weight must be >= 0 or auto");
    if (o->objective != GPM_GPDM_OBJ_REFERENCE && o->objective != GPM_GPDM_OBJ_FIXED)
        return gpm_error(GPM_EUSAGE, "unknown GPDM objective %d", (int)o->objective);
    if (o->constrain_start != GPM_CSTART_FIT && o->constrain_start != GPM_CSTART_ISOMAP)
        return gpm_error(GPM_EUSAGE, "unknown constrain start %d", (int)o->constrain_start);
    if (o->S < 1 || o->S > 10000) return gpm_error(GPM_EUSAGE, "-S must be in [1, 10000], found %d", o->S);
    if (o->interp != GPM_INTERP_SLERP && o->interp != GPM_INTERP_EXPMAP)
        return gpm_error(GPM_EUSAGE, "unknown interpolation %d", (int)o->interp);
    if (o->max_candidates < 1) return gpm_error(GPM_EUSAGE, "--max-candidates must be >= 1, found %d", o->max_candidates);
    if (o->lead_in < 0 || o->lead_out < 0) return gpm_error(GPM_EUSAGE, "lead-in/out must be >= 0");
    if (!(o->w_accel >= 0) || !isfinite(o->w_accel)) return gpm_error(GPM_EUSAGE, "--w-accel must be >= 0");
    if (!(o->min_action_s >= 0 && o->min_action_s < 3600))
        return gpm_error(GPM_EUSAGE, "--min-action must be in [0, 3600) s, found %g", o->min_action_s);
    if (!(o->out_unit_m >= 0)) return gpm_error(GPM_EUSAGE, "--out-unit must be a positive number of metres");
    if ((rc = gpm_endpoints_opts_check(&o->endpoints)) < 0) return rc;
    if ((rc = gpm_mgraph_opts_check(&o->graph)) < 0) return rc;
    if ((rc = gpm_prune_opts_check(&o->prune)) < 0) return rc;
    return 0;
}

int gpm_pipeline_min_action(const gpm_model_t *m, const gpm_pipeline_opts_t *o, int q)
{
    return gpm_min_action_frames(m, o->min_action_s, o->min_action_frames, q);
}

int gpm_min_action_frames(const gpm_model_t *m, double seconds, int frames, int q)
{
    if (!m || q < 0 || q >= m->nseq) return 0;
    int n = m->seq[q].nframes;
    double ft = m->layout.frame_time > 0 ? m->layout.frame_time : 1.0 / 30;
    int want = frames >= 0 ? frames : (int)ceil(seconds / ft - 1e-9);
    int third = (n + 2) / 3;
    /* a third of a short clip: it keeps a transition point in its middle third */
    if (n < 3 * want) want = third;
    if (2 * want > n - 1) want = (n - 1) / 2;
    return want > 0 ? want : 0;
}
