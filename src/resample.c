#include "resample.h"

#include <math.h>
#include <string.h>

#include "rotation.h"

int gpm_clip_decimation(const gpm_clip_t *clip, double fps)
{
    double ratio = 1.0 / (clip->frame_time * fps);
    double k = nearbyint(ratio);
    if (k >= 1 && fabs(ratio - k) <= 1e-6 * k) return (int)k;
    /* Source rates are often written rounded (0.0083333 for 1/120): accept 1e-4 for those. */
    if (k >= 1 && fabs(ratio - k) <= 1e-4 * k) return (int)k;
    return 0;
}

static int is_rot(gpm_chan_t c) { return c >= GPM_CH_XROT && c <= GPM_CH_ZROT; }

int gpm_clip_resample(const gpm_clip_t *clip, double fps, gpm_clip_t **out)
{
    const gpm_skeleton_t *s = clip->skel;
    double src_fps = 1.0 / clip->frame_time;
    *out = NULL;
    if (!(fps > 0) || fps > 10 * src_fps)
        return gpm_error(GPM_EUSAGE, "target frame rate %g must be positive and at most 10x the source's %g", fps, src_fps);
    gpm_skeleton_t *copy = gpm_skeleton_dup(s);
    if (!copy) return GPM_ENOMEM;
    int k = gpm_clip_decimation(clip, fps);
    size_t nc = (size_t)s->nchan;
    if (k > 0) {
        int n = (clip->nframes + k - 1) / k;
        gpm_clip_t *c = gpm_clip_init(copy, n, clip->frame_time * k);
        if (!c) return GPM_ENOMEM;
        for (int f = 0; f < n; f++) memcpy(c->data + (size_t)f * nc, clip->data + (size_t)f * (size_t)k * nc, nc * sizeof(double));
        if (clip->source) c->source = gpm_strdup(clip->source);
        *out = c;
        return 0;
    }
    double span = (clip->nframes - 1) * clip->frame_time;
    int n = (int)floor(span * fps + 1e-9) + 1;
    gpm_clip_t *c = gpm_clip_init(copy, n, 1.0 / fps);
    if (!c) return GPM_ENOMEM;
    for (int f = 0; f < n; f++) {
        double t = f / fps / clip->frame_time;
        int i = (int)floor(t);
        if (i >= clip->nframes - 1) i = clip->nframes - 2 >= 0 ? clip->nframes - 2 : 0;
        double u = t - i;
        const double *a = clip->data + (size_t)i * nc;
        const double *b = clip->nframes > 1 ? a + nc : a;
        double *o = c->data + (size_t)f * nc;
        const double *prev = f > 0 ? o - nc : NULL;
        for (size_t ch = 0; ch < nc; ch++) o[ch] = a[ch] + u * (b[ch] - a[ch]);
        for (int j = 0; j < s->njoints; j++) {
            const gpm_joint_t *jt = &s->joints[j];
            int nrot = 0;
            for (int q = 0; q < jt->nchan; q++) nrot += is_rot(jt->chan[q]);
            if (nrot == 0) continue;
            double La[9], Lb[9], qa[4], qb[4], qo[4], Lo[9];
            gpm_joint_local_rotation(jt, a, La);
            gpm_joint_local_rotation(jt, b, Lb);
            gpm_mat_to_quat(La, qa);
            gpm_mat_to_quat(Lb, qb);
            gpm_quat_slerp(qa, qb, u, qo);
            gpm_quat_to_mat(qo, Lo);
            gpm_joint_set_local_rotation(jt, Lo, prev ? prev : a, o);
        }
    }
    if (clip->source) c->source = gpm_strdup(clip->source);
    *out = c;
    return 0;
}
