/* track.c: the latent-space particle filter of Sec. 7.1 and the observations it is scored on. */
#include "track.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "feature.h"
#include "gp.h"
#include "particle.h"
#include "prior.h"
#include "resample.h"
#include "rotation.h"

uint64_t gpm_track_seed(unsigned long seed, const char *name)
{
    uint64_t h = 1469598103934665603ULL;
    for (const char *p = name ? name : ""; *p; p++) h = (h ^ (unsigned char)*p) * 1099511628211ULL;
    return (uint64_t)seed * 0x2545F4914F6CDD1DULL ^ h;
}

void gpm_track_opts_init(gpm_track_opts_t *o)
{
    memset(o, 0, sizeof *o);
    o->particles = 256;
    o->features = GPM_TRACK_3D;
    o->likelihood = GPM_TRACK_DIRECT;
    o->noise_mm = 20.0;
    o->missing = 0.1;
    o->pixel_noise = 2.0;
    o->cam_distance = 4.0;
    o->cam_azimuth = 30.0;
    o->cam_height = 1.0;
    o->focal = 1000.0;
    o->v = 1.0;
    o->lik_spacings = 2.0;
    o->diffusion = 4.0;
    o->diffusion_auto = 0;
    o->diffusion_lo = 1.0;
    o->diffusion_hi = 4.0;
    o->lik_sigma = 20.0;
    o->window = 0.5;
    o->diagnose = 1;
    o->estimate = GPM_TRACK_EST_AUTO;
}

int gpm_track_opts_check(const gpm_track_opts_t *o)
{
    if (o->particles < 1 || o->particles > 1000000)
        return gpm_error(GPM_EUSAGE, "particles: expected 1..1000000, found %d", o->particles);
    if (o->features != GPM_TRACK_3D && o->features != GPM_TRACK_2D)
        return gpm_error(GPM_EUSAGE, "features: expected 3d or 2d");
    if (o->likelihood != GPM_TRACK_REGRESS && o->likelihood != GPM_TRACK_DIRECT)
        return gpm_error(GPM_EUSAGE, "likelihood: expected regress or direct");
    if (!(o->noise_mm >= 0) || !(o->pixel_noise >= 0) || !isfinite(o->noise_mm) || !isfinite(o->pixel_noise))
        return gpm_error(GPM_EUSAGE, "noise: expected a finite value >= 0");
    if (!(o->missing >= 0 && o->missing < 1)) return gpm_error(GPM_EUSAGE, "missing: expected a probability in [0, 1), found %g", o->missing);
    if (!(o->cam_distance > 0) || !(o->focal > 0) || !isfinite(o->cam_distance) || !isfinite(o->focal) ||
        !isfinite(o->cam_azimuth) || !isfinite(o->cam_height))
        return gpm_error(GPM_EUSAGE, "camera: distance and focal length must be positive and finite");
    if (!(o->v > 0) || !(o->lik_spacings > 0) || !(o->lik_sigma > 0) || !isfinite(o->v) ||
        !isfinite(o->lik_spacings) || !isfinite(o->lik_sigma))
        return gpm_error(GPM_EUSAGE, "likelihood: v, its latent scale and its sigma must be positive and finite");
    if (!(o->diffusion >= 0) || !isfinite(o->diffusion))
        return gpm_error(GPM_EUSAGE, "diffusion: expected spacings >= 0, found %g", o->diffusion);
    if (o->diffusion_auto && !(o->diffusion_lo > 0 && o->diffusion_hi >= o->diffusion_lo && isfinite(o->diffusion_hi) &&
                               o->diffusion_hi <= o->diffusion_lo * 128))
        return gpm_error(GPM_EUSAGE, "diffusion range: expected 0 < LO <= HI <= 128 LO, found %g,%g", o->diffusion_lo,
                         o->diffusion_hi);
    if (!(o->window >= 0) || !isfinite(o->window)) return gpm_error(GPM_EUSAGE, "window: expected seconds >= 0, found %g", o->window);
    if (o->estimate != GPM_TRACK_EST_LATENT && o->estimate != GPM_TRACK_EST_POSE && o->estimate != GPM_TRACK_EST_AUTO)
        return gpm_error(GPM_EUSAGE, "estimate: expected auto, latent or pose");
    return 0;
}

struct gpm_tracker {
    gpm_track_opts_t o;
    gpm_prior_t *prior;
    int q, D;
    int P, pdim, F;      /* observed points, coordinates of one, P * pdim */
    int tdim;            /* coordinates of a true point: 3, or 1 for a matrix model */
    gpm_skeleton_t *skel; /* NULL for a matrix model */
    gpm_layout_t layout;
    gpm_feature_ws_t fws;
    double unit_mm;
    double noise_d;      /* 1 / beta_D, plus the fixed diffusion's variance */
    int nlev;            /* levels of the proposal's extra noise: 1 fixed, more adaptive */
    double lev[GPM_PARTICLE_MAXLEV], lev_k[GPM_PARTICLE_MAXLEV]; /* their variances; in spacings */
    gpm_mat_t Xtr;       /* training latent points (the prior's set) */
    double *Xr;          /* the same, row-major */
    gpm_nearest_t nn;    /* nearest-row queries on Xr (the particles' actions) */
    int *row_act;        /* action per Xtr row, -1 a refit transition point */
    int nact;
    char **act;
    gpm_mat_t Ftr;       /* observation features of the training poses (N x F) */
    gpm_gp_t *ffo;       /* f_FO^-1: features -> latent (regress only) */
    double spacing;      /* median NN distance of Xtr */
    double cam_c[3], cam_R[9]; /* camera centre (units) and rows x, y, z of its axes */
    gpm_prior_ws_t *ws; /* the public API's workspace: no prediction allocates */
    /* per-frame buffers, sized once; particles row-major, as the batch calls take them */
    double *X, *Xn, *Y;  /* particles, propagated copy (n x q), their poses (n x D, direct) */
    double *w, *var, *d2, *feat, *fbuf, *pos, *pose, *gpwork;
    unsigned char *mk;
    int *idx;
};

/* ---- the model's maps, through the public batch calls and one workspace (pipeline/gpmgm.h) --- */

/* f_D means X1 and variances var (n values) of the n particles X. */
static int maps_step(gpm_tracker_t *t, int n, const double *X, double *X1, double *var)
{
    return gpm_prior_step_batch(t->prior, t->ws, n, X, X1, var);
}

/* f_O means (uncentred poses, n x D) of the n points X. */
static int maps_observe(gpm_tracker_t *t, int n, const double *X, double *Y)
{
    return gpm_prior_observe_batch(t->prior, t->ws, n, X, Y, NULL);
}

/* -------------------------------------------------------------------------------------------- */

void gpm_tracker_destroy(gpm_tracker_t *t)
{
    if (!t) return;
    gpm_prior_ws_destroy(t->ws);
    gpm_prior_destroy(t->prior);
    gpm_skeleton_destroy(t->skel);
    gpm_layout_destroy(&t->layout);
    gpm_feature_ws_destroy(&t->fws);
    gpm_mat_destroy(&t->Xtr);
    gpm_nearest_destroy(&t->nn);
    free(t->Xr);
    gpm_mat_destroy(&t->Ftr);
    free(t->row_act);
    for (int a = 0; a < t->nact; a++) free(t->act[a]);
    free(t->act);
    gpm_gp_destroy(t->ffo);
    free(t->X);
    free(t->Xn);
    free(t->Y);
    free(t->w);
    free(t->var);
    free(t->d2);
    free(t->feat);
    free(t->fbuf);
    free(t->gpwork);
    free(t->mk);
    free(t->pos);
    free(t->pose);
    free(t->idx);
    free(t);
}

int gpm_tracker_points(const gpm_tracker_t *t) { return t->P; }
int gpm_tracker_obs_dim(const gpm_tracker_t *t) { return t->pdim; }
int gpm_tracker_nactions(const gpm_tracker_t *t) { return t->nact; }
const char *gpm_tracker_action(const gpm_tracker_t *t, int a) { return a >= 0 && a < t->nact ? t->act[a] : "path"; }
double gpm_tracker_unit_mm(const gpm_tracker_t *t) { return t->unit_mm; }

int gpm_tracker_phase_action(const gpm_tracker_t *t, const char *phase)
{
    for (int a = 0; a < t->nact; a++)
        if (strcmp(t->act[a], phase) == 0) return a;
    size_t n = strcspn(phase, "_");
    for (int a = 0; a < t->nact; a++)
        if (strlen(t->act[a]) == n && strncmp(t->act[a], phase, n) == 0) return a;
    return -1;
}

/* The true points of one pose row (kept dims, or full layout when full) into out (P * tdim). */
static void truth_of_row(gpm_tracker_t *t, const double *row, int full, double *out)
{
    if (t->skel) gpm_feature_pose_positions(&t->layout, t->skel, row, full, &t->fws, out);
    else memcpy(out, row, (size_t)t->D * sizeof *out);
}

/* Observation features of true points p (P * tdim) into f (F), noise-free. */
static void features_of_points(const gpm_tracker_t *t, const double *p, double *f)
{
    if (t->o.features == GPM_TRACK_3D) {
        memcpy(f, p, (size_t)t->F * sizeof *f);
        return;
    }
    for (int j = 0; j < t->P; j++) {
        double d[3], c[3];
        for (int k = 0; k < 3; k++) d[k] = p[3 * j + k] - t->cam_c[k];
        gpm_mat3_apply(t->cam_R, d, c);
        double z = c[2] > 1e-9 ? c[2] : 1e-9; /* a joint behind the camera cannot happen at metres */
        f[2 * j] = t->o.focal * c[0] / z;
        f[2 * j + 1] = t->o.focal * c[1] / z;
    }
}

/* Squared distance between features a and b over observed points, per point, in mm^2. */
static double feature_residual(const gpm_tracker_t *t, const double *a, const double *b, const unsigned char *mask)
{
    double s = 0.0;
    int n = 0;
    for (int j = 0; j < t->P; j++) {
        if (mask && !mask[j]) continue;
        for (int k = 0; k < t->pdim; k++) {
            double d = a[j * t->pdim + k] - b[j * t->pdim + k];
            s += d * d;
        }
        n++;
    }
    if (!n) return 0.0;
    double scale = t->o.features == GPM_TRACK_2D ? t->o.cam_distance * 1000.0 / t->o.focal : t->unit_mm;
    return s / n * scale * scale;
}

static void setup_camera(gpm_tracker_t *t)
{
    int u = t->skel->up >= 0 && t->skel->up <= 2 ? t->skel->up : 1, f = (u + 1) % 3, l = (u + 2) % 3;
    double a = t->o.cam_azimuth * M_PI / 180.0, um = t->skel->unit_m;
    double dir[3] = {0, 0, 0}, up[3] = {0, 0, 0};
    dir[f] = cos(a);
    dir[l] = sin(a);
    up[u] = 1.0;
    for (int k = 0; k < 3; k++) t->cam_c[k] = dir[k] * t->o.cam_distance / um + up[k] * t->o.cam_height / um;
    /* z looks at the figure, y points down the image, x = y cross z completes a right-handed frame */
    double z[3] = {-dir[0], -dir[1], -dir[2]}, y[3] = {-up[0], -up[1], -up[2]};
    double x[3] = {y[1] * z[2] - y[2] * z[1], y[2] * z[0] - y[0] * z[2], y[0] * z[1] - y[1] * z[0]};
    for (int k = 0; k < 3; k++) {
        t->cam_R[k] = x[k];
        t->cam_R[3 + k] = y[k];
        t->cam_R[6 + k] = z[k];
    }
}

static int collect_actions(gpm_tracker_t *t, const gpm_model_t *m, int nbase)
{
    t->act = gpm_calloc((size_t)m->nseq + 1, sizeof *t->act);
    t->row_act = gpm_malloc((size_t)t->Xtr.rows + 1, sizeof *t->row_act);
    if (!t->act || !t->row_act) return GPM_ENOMEM;
    for (int i = 0; i < t->Xtr.rows; i++) t->row_act[i] = -1;
    for (int s = 0; s < m->nseq; s++) {
        int a = 0;
        while (a < t->nact && strcmp(t->act[a], m->seq[s].action) != 0) a++;
        if (a == t->nact && !(t->act[t->nact++] = gpm_strdup(m->seq[s].action))) return GPM_ENOMEM;
        for (int r = m->seq[s].start; r < m->seq[s].start + m->seq[s].nframes && r < nbase; r++) t->row_act[r] = a;
    }
    return 0;
}

int gpm_tracker_init(const gpm_model_t *m, const gpm_track_opts_t *o, gpm_tracker_t **out)
{
    *out = NULL;
    int rc = gpm_track_opts_check(o);
    if (rc < 0) return rc;
    if (o->features == GPM_TRACK_2D && (!m->skel || !(m->skel->unit_m > 0)))
        return gpm_error(GPM_EUSAGE, "2d features need a model with a skeleton and a known length unit");
    if (m->skel && !(m->skel->unit_m > 0))
        return gpm_error(GPM_EUSAGE, "the model's skeleton has no length unit, so errors cannot be given in mm");
    gpm_tracker_t *t = gpm_calloc(1, sizeof *t);
    if (!t) return GPM_ENOMEM;
    t->o = *o;
    if (t->o.estimate == GPM_TRACK_EST_AUTO)
        t->o.estimate = t->o.likelihood == GPM_TRACK_DIRECT ? GPM_TRACK_EST_POSE : GPM_TRACK_EST_LATENT;
    const char *step = "maps";
    if ((rc = gpm_prior_init(m, GPM_PRIOR_AUTO, &t->prior)) < 0) goto fail;
    if ((rc = gpm_prior_ws_init(t->prior, o->particles, &t->ws)) < 0) goto fail;
    int refit = m->stage >= GPM_STAGE_REFIT;
    const gpm_mat_t *X = refit ? &m->refit.X : &m->X, *Yt = refit ? &m->refit.Y : &m->Y;
    t->q = X->cols;
    t->D = Yt->cols;
    t->noise_d = 1.0 / (refit ? m->refit.thetad[3] : m->thetad[3]);
    if ((rc = gpm_mat_dup(&t->Xtr, X)) < 0) goto fail;
    if (!(t->Xr = gpm_malloc((size_t)X->rows * (size_t)t->q + 1, sizeof *t->Xr))) goto nomem;
    for (int i = 0; i < X->rows; i++)
        for (int k = 0; k < t->q; k++) t->Xr[(size_t)i * (size_t)t->q + (size_t)k] = GPM_AT(X, i, k);
    if ((rc = gpm_nearest_init(&t->nn, t->Xr, X->rows, t->q)) < 0) goto fail;
    if ((rc = collect_actions(t, m, refit ? m->refit.nbase : X->rows)) < 0) goto fail;
    if (m->skel) {
        step = "skeleton";
        if (!(t->skel = gpm_skeleton_dup(m->skel))) goto nomem;
        if ((rc = gpm_layout_dup(&t->layout, &m->layout)) < 0) goto fail;
        if ((rc = gpm_feature_ws_init(&t->fws, &t->layout, t->skel)) < 0) goto fail;
        t->P = t->skel->njoints;
        t->tdim = 3;
        t->pdim = o->features == GPM_TRACK_2D ? 2 : 3;
        t->unit_mm = t->skel->unit_m * 1000.0;
        if (o->features == GPM_TRACK_2D) setup_camera(t);
    } else {
        t->P = t->D;
        t->tdim = t->pdim = 1;
        t->unit_mm = 1.0;
    }
    t->F = t->P * t->pdim;
    int n = o->particles, N = t->Xtr.rows;
    step = "buffers";
    if ((rc = gpm_mat_init(&t->Ftr, N, t->F)) < 0) goto fail;
    t->X = gpm_malloc((size_t)n * (size_t)t->q, sizeof *t->X);
    t->Xn = gpm_malloc((size_t)n * (size_t)t->q, sizeof *t->Xn);
    t->Y = gpm_malloc((size_t)n * (size_t)t->D, sizeof *t->Y);
    if (!t->X || !t->Xn || !t->Y) goto nomem;
    int nw = n > N ? n : N;
    t->w = gpm_malloc((size_t)nw, sizeof *t->w);
    t->var = gpm_malloc((size_t)n, sizeof *t->var);
    t->d2 = gpm_malloc((size_t)n, sizeof *t->d2);
    t->idx = gpm_malloc((size_t)n, sizeof *t->idx);
    t->feat = gpm_malloc((size_t)t->F, sizeof *t->feat);
    t->fbuf = gpm_malloc((size_t)t->F, sizeof *t->fbuf);
    t->mk = gpm_malloc((size_t)t->P, 1);
    t->gpwork = gpm_malloc((size_t)N, sizeof *t->gpwork);
    t->pos = gpm_malloc((size_t)t->P * (size_t)t->tdim, sizeof *t->pos);
    t->pose = gpm_malloc((size_t)t->D, sizeof *t->pose);
    if (!t->w || !t->var || !t->d2 || !t->idx || !t->feat || !t->fbuf || !t->mk || !t->gpwork || !t->pos || !t->pose)
        goto nomem;
    step = "training features";
    for (int i = 0; i < N; i++) {
        for (int d = 0; d < t->D; d++) t->pose[d] = GPM_AT(Yt, i, d);
        truth_of_row(t, t->pose, 0, t->pos);
        features_of_points(t, t->pos, t->feat);
        for (int k = 0; k < t->F; k++) GPM_AT(&t->Ftr, i, k) = t->feat[k];
    }
    /* the latent scale of the filter (1 for a model without two distinct points) */
    if (gpm_median_nn_distance(&t->Xtr, &t->spacing) < 0) goto nomem;
    if (!(t->spacing > 0)) t->spacing = 1.0;
    t->nlev = 1;
    if (!o->diffusion_auto) {
        t->noise_d += o->diffusion * o->diffusion * t->spacing * t->spacing;
        t->lev_k[0] = o->diffusion;
    } else {
        /* a geometric ladder, steps of at most a factor 2: a move the data ask for lies within a
         * factor sqrt(2) of a level */
        double r = o->diffusion_hi / o->diffusion_lo;
        t->nlev = 1 + (int)ceil(log2(r) - 1e-9);
        if (t->nlev > GPM_PARTICLE_MAXLEV) t->nlev = GPM_PARTICLE_MAXLEV;
        for (int l = 0; l < t->nlev; l++) {
            double k = t->nlev > 1 ? o->diffusion_lo * pow(r, (double)l / (t->nlev - 1)) : o->diffusion_lo;
            t->lev_k[l] = k;
            t->lev[l] = k * k * t->spacing * t->spacing;
        }
        /* LO = HI is a single level: the fixed filter at it (the frame loop adds lev[] only for
         * a mixture of levels) */
        if (t->nlev == 1) t->noise_d += t->lev[0];
    }
    if (o->likelihood == GPM_TRACK_REGRESS) {
        step = "feature regression f_FO^-1";
        if ((rc = gpm_gp_init_inverse(&t->ffo, &t->Ftr, &t->Xtr, 0)) < 0) goto fail;
    }
    *out = t;
    return 0;
nomem:
    rc = GPM_ENOMEM;
fail:
    gpm_error_wrap(rc, "tracker: %s", step);
    gpm_tracker_destroy(t);
    return rc;
}

int gpm_track_truth_rows(const gpm_tracker_t *tc, const gpm_mat_t *rows, gpm_mat_t *truth)
{
    gpm_tracker_t *t = (gpm_tracker_t *)tc; /* only its scratch buffers are written */
    int rc;
    if (rows->cols != t->D) return gpm_error(GPM_EUSAGE, "track: poses have %d dims, the model %d", rows->cols, t->D);
    if ((rc = gpm_mat_init(truth, rows->rows, t->P * t->tdim)) < 0) return rc;
    for (int i = 0; i < rows->rows; i++) {
        for (int d = 0; d < t->D; d++) t->pose[d] = GPM_AT(rows, i, d);
        truth_of_row(t, t->pose, 0, t->pos);
        for (int k = 0; k < truth->cols; k++) GPM_AT(truth, i, k) = t->pos[k];
    }
    return 0;
}

int gpm_track_truth_clip(const gpm_tracker_t *tc, const gpm_clip_t *clip, gpm_mat_t *truth)
{
    gpm_tracker_t *t = (gpm_tracker_t *)tc;
    gpm_clip_t *rs = NULL;
    gpm_mat_t full = GPM_MAT_INIT;
    int rc;
    truth->rows = truth->cols = truth->ld = 0;
    truth->data = NULL;
    if (!t->skel) return gpm_error(GPM_EUSAGE, "track: the model has no skeleton, so a clip cannot be compared with it");
    char msg[256];
    if (gpm_skeleton_compare(t->skel, clip->skel, 1e-3 * gpm_skeleton_height(t->skel), msg, sizeof msg))
        return gpm_error(GPM_EUSAGE, "track: the clip's skeleton is not the model's: %s", msg);
    double fps = 1.0 / t->layout.frame_time;
    const gpm_clip_t *c = clip;
    if (fabs(clip->frame_time - t->layout.frame_time) > 1e-6 * t->layout.frame_time) {
        if ((rc = gpm_clip_resample(clip, fps, &rs)) < 0) return rc;
        c = rs;
    }
    /* the full layout, so dims constant in training but moving in the test clip count too */
    if ((rc = gpm_feature_encode_full(&t->layout, c, &full, NULL)) < 0) goto done;
    if ((rc = gpm_mat_init(truth, full.rows, t->P * 3)) < 0) goto done;
    double *row = gpm_malloc((size_t)full.cols, sizeof *row);
    if (!row) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (int i = 0; i < full.rows; i++) {
        for (int d = 0; d < full.cols; d++) row[d] = GPM_AT(&full, i, d);
        truth_of_row(t, row, 1, t->pos);
        for (int k = 0; k < truth->cols; k++) GPM_AT(truth, i, k) = t->pos[k];
    }
    free(row);
done:
    if (rc < 0) gpm_mat_destroy(truth);
    gpm_mat_destroy(&full);
    gpm_clip_destroy(rs);
    return rc;
}

int gpm_track_observe(const gpm_tracker_t *tc, const gpm_mat_t *truth, gpm_rng_t *rng, gpm_mat_t *obs,
                      unsigned char **mask)
{
    gpm_tracker_t *t = (gpm_tracker_t *)tc;
    int T = truth->rows, rc;
    *mask = NULL;
    if (truth->cols != t->P * t->tdim)
        return gpm_error(GPM_EUSAGE, "track: truth has %d columns, the tracker wants %d", truth->cols, t->P * t->tdim);
    if ((rc = gpm_mat_init(obs, T, t->F)) < 0) return rc;
    *mask = gpm_malloc((size_t)T * (size_t)t->P + 1, 1);
    if (!*mask) {
        gpm_mat_destroy(obs);
        return GPM_ENOMEM;
    }
    int d3 = t->o.features == GPM_TRACK_3D;
    double sd = d3 ? t->o.noise_mm / t->unit_mm : t->o.pixel_noise;
    for (int i = 0; i < T; i++) {
        for (int k = 0; k < truth->cols; k++) t->pos[k] = GPM_AT(truth, i, k);
        features_of_points(t, t->pos, t->feat);
        unsigned char *mk = *mask + (size_t)i * (size_t)t->P;
        /* the draws per point are the same whatever is missing, so the noise does not depend on it */
        for (int j = 0; j < t->P; j++) {
            double u = gpm_rng_uniform(rng);
            mk[j] = !(d3 && u < t->o.missing);
            for (int k = 0; k < t->pdim; k++) {
                double e = gpm_rng_normal(rng);
                GPM_AT(obs, i, j * t->pdim + k) = t->feat[j * t->pdim + k] + sd * e;
            }
        }
        int seen = 0;
        for (int j = 0; j < t->P; j++) seen += mk[j];
        if (!seen) mk[0] = 1; /* a frame with nothing seen would weight nothing; keep one joint */
    }
    return 0;
}

void gpm_track_result_destroy(gpm_track_result_t *r)
{
    if (!r) return;
    gpm_mat_destroy(&r->pose);
    gpm_mat_destroy(&r->xmean);
    gpm_mat_destroy(&r->joints);
    free(r->err);
    free(r->ess);
    free(r->diff);
    free(r->loglik);
    free(r->act);
    free(r->share);
    memset(r, 0, sizeof *r);
}

/* Index of the training point nearest x (q values). */
static int nearest_row(const gpm_tracker_t *t, const double *x) { return gpm_nearest_row(&t->nn, x); }

/* Fill observation obs's missing points with the predicted features pred, into t->feat. */
static void fill_missing(gpm_tracker_t *t, const double *obs, const unsigned char *mask, const double *pred)
{
    for (int j = 0; j < t->P; j++)
        for (int k = 0; k < t->pdim; k++)
            t->feat[j * t->pdim + k] = mask[j] ? obs[j * t->pdim + k] : pred[j * t->pdim + k];
}

/* Log weights -v l of the n latent points X (n x q, row-major) into lw against the frame's
 * observation. pred_x: the predicted mean (q values), for the missing joints of the regress
 * likelihood. */
static int log_weights(gpm_tracker_t *t, int n, const double *X, const double *obs, const unsigned char *mask,
                       const double *pred_x, double *lw)
{
    int rc;
    if (t->o.likelihood == GPM_TRACK_REGRESS) {
        double xh[16];
        int any_missing = 0;
        for (int j = 0; j < t->P; j++) any_missing |= !mask[j];
        if (any_missing) {
            if ((rc = maps_observe(t, 1, pred_x, t->pose)) < 0) return rc;
            truth_of_row(t, t->pose, 0, t->pos);
            features_of_points(t, t->pos, t->fbuf);
            fill_missing(t, obs, mask, t->fbuf);
        } else {
            memcpy(t->feat, obs, (size_t)t->F * sizeof *t->feat);
        }
        if ((rc = gpm_gp_predict1(t->ffo, t->feat, 1, xh, NULL, t->gpwork)) < 0) return rc;
        double s2 = t->o.lik_spacings * t->spacing;
        s2 *= s2;
        for (int i = 0; i < n; i++) {
            double d2 = 0;
            for (int k = 0; k < t->q; k++) {
                double d = X[(size_t)i * (size_t)t->q + (size_t)k] - xh[k];
                d2 += d * d;
            }
            lw[i] = -t->o.v * d2 / s2;
        }
        return 0;
    }
    /* direct: every particle's pose through the skeleton and the camera */
    if ((rc = maps_observe(t, n, X, t->Y)) < 0) return rc;
    double s2 = t->o.lik_sigma * t->o.lik_sigma;
    for (int i = 0; i < n; i++) {
        truth_of_row(t, t->Y + (size_t)i * (size_t)t->D, 0, t->pos);
        features_of_points(t, t->pos, t->fbuf);
        lw[i] = -t->o.v * feature_residual(t, t->fbuf, obs, mask) / s2;
    }
    return 0;
}

/* The first frame: the training points weighted by the likelihood, n of them drawn. */
static int init_particles(gpm_tracker_t *t, const double *obs, const unsigned char *mask, gpm_rng_t *rng,
                          double *loglik)
{
    int N = t->Xtr.rows, n = t->o.particles, rc;
    double *lw = t->w;
    if (t->o.likelihood == GPM_TRACK_REGRESS) {
        /* no prediction yet for the missing joints: the mean of the training points stands in */
        double xm[16];
        for (int k = 0; k < t->q; k++) {
            double s = 0;
            for (int i = 0; i < N; i++) s += GPM_AT(&t->Xtr, i, k);
            xm[k] = s / N;
        }
        if ((rc = log_weights(t, N, t->Xr, obs, mask, xm, lw)) < 0) return rc;
    } else {
        double s2 = t->o.lik_sigma * t->o.lik_sigma;
        for (int i = 0; i < N; i++) {
            for (int k = 0; k < t->F; k++) t->feat[k] = GPM_AT(&t->Ftr, i, k);
            lw[i] = -t->o.v * feature_residual(t, t->feat, obs, mask) / s2;
        }
    }
    *loglik = gpm_particle_log_mean_exp(lw, N);
    if ((rc = gpm_particle_normalise(lw, N, NULL)) < 0) return rc;
    gpm_particle_systematic(lw, N, n, gpm_rng_uniform(rng), t->idx);
    for (int k = 0; k < n; k++)
        for (int d = 0; d < t->q; d++)
            t->X[(size_t)k * (size_t)t->q + (size_t)d] = GPM_AT(&t->Xtr, t->idx[k], d) + 0.5 * t->spacing * gpm_rng_normal(rng);
    return 0;
}

int gpm_track_run(gpm_tracker_t *t, const gpm_mat_t *obs, const unsigned char *mask, const gpm_mat_t *truth,
                  gpm_rng_t *rng, gpm_track_result_t *res)
{
    int T = obs->rows, n = t->o.particles, q = t->q, rc;
    memset(res, 0, sizeof *res);
    if (obs->cols != t->F || truth->rows != T || truth->cols != t->P * t->tdim)
        return gpm_error(GPM_EUSAGE, "track: %d x %d observations and %d x %d truth, the tracker wants %d and %d columns",
                         obs->rows, obs->cols, truth->rows, truth->cols, t->F, t->P * t->tdim);
    if (q > 16) return gpm_error(GPM_EUSAGE, "track: at most 16 latent dims, the model has %d", q);
    res->nframes = T;
    res->nactions = t->nact;
    if ((rc = gpm_mat_init(&res->pose, T, t->D)) < 0 || (rc = gpm_mat_init(&res->xmean, T, q)) < 0 ||
        (rc = gpm_mat_init(&res->joints, T, t->P * t->tdim)) < 0)
        return rc;
    res->err = gpm_calloc((size_t)T + 1, sizeof *res->err);
    res->ess = gpm_calloc((size_t)T + 1, sizeof *res->ess);
    res->diff = gpm_calloc((size_t)T + 1, sizeof *res->diff);
    res->loglik = gpm_calloc((size_t)T + 1, sizeof *res->loglik);
    res->act = gpm_calloc((size_t)T + 1, sizeof *res->act);
    res->share = gpm_calloc((size_t)T * (size_t)(t->nact + 1) + 1, sizeof *res->share);
    if (!res->err || !res->ess || !res->diff || !res->loglik || !res->act || !res->share) return GPM_ENOMEM;
    double *ob = gpm_malloc((size_t)t->F, sizeof *ob);
    if (!ob) return GPM_ENOMEM;
    int L = t->nlev;
    double alpha[GPM_PARTICLE_MAXLEV];
    for (int l = 0; l < L; l++) alpha[l] = 1.0 / L;
    for (int f = 0; f < T; f++) {
        for (int k = 0; k < t->F; k++) ob[k] = GPM_AT(obs, f, k);
        for (int j = 0; j < t->P; j++) t->mk[j] = mask ? mask[(size_t)f * (size_t)t->P + (size_t)j] : 1;
        double xm[16];
        if (f == 0) {
            /* drawn from the training points by the likelihood already: equal weights */
            if ((rc = init_particles(t, ob, t->mk, rng, &res->loglik[f])) < 0) goto done;
            for (int i = 0; i < n; i++) t->w[i] = 1.0 / n;
            res->ess[f] = n;
        } else {
            /* predict: f_D mean plus its predictive noise, and the extra noise of the particle's
             * level (a fixed filter draws no level: its stream is the same as before levels) */
            if ((rc = maps_step(t, n, t->X, t->Xn, t->var)) < 0) goto done;
            for (int i = 0; i < n; i++) {
                int l = L > 1 ? gpm_particle_pick(alpha, L, gpm_rng_uniform(rng)) : 0;
                t->var[i] += t->noise_d;
                double sd = sqrt(t->var[i] + (L > 1 ? t->lev[l] : 0.0)), d2 = 0;
                for (int k = 0; k < q; k++) {
                    size_t e = (size_t)i * (size_t)q + (size_t)k;
                    double dx = sd * gpm_rng_normal(rng);
                    t->X[e] = t->Xn[e] + dx;
                    d2 += dx * dx;
                }
                t->d2[i] = d2;
            }
            /* the predicted mean stands in for the missing joints of the regress likelihood */
            for (int i = 0; i < n; i++) t->w[i] = 1.0 / n;
            gpm_particle_mean(t->X, n, q, t->w, xm);
            if ((rc = log_weights(t, n, t->X, ob, t->mk, xm, t->w)) < 0) goto done;
            res->loglik[f] = gpm_particle_log_mean_exp(t->w, n);
            if ((rc = gpm_particle_normalise(t->w, n, &res->ess[f])) < 0 ||
                (L > 1 && (rc = gpm_particle_mixture_update(n, q, t->w, t->d2, t->var, L, t->lev, GPM_TRACK_MIN_SHARE,
                                                            alpha)) < 0)) {
                gpm_error_wrap(rc, "frame %d", f + 1);
                goto done;
            }
        }
        double k2 = 0;
        for (int l = 0; l < L; l++) k2 += (L > 1 ? alpha[l] : 1.0) * t->lev_k[l] * t->lev_k[l];
        res->diff[f] = sqrt(k2);
        gpm_particle_mean(t->X, n, q, t->w, xm);
        for (int k = 0; k < q; k++) GPM_AT(&res->xmean, f, k) = xm[k];
        if (t->o.estimate == GPM_TRACK_EST_POSE) {
            /* the direct likelihood has just put every particle through f_O: t->Y holds it */
            if ((f == 0 || t->o.likelihood != GPM_TRACK_DIRECT) && (rc = maps_observe(t, n, t->X, t->Y)) < 0) goto done;
            for (int d = 0; d < t->D; d++) t->pose[d] = 0;
            for (int i = 0; i < n; i++)
                for (int d = 0; d < t->D; d++) t->pose[d] += t->w[i] * t->Y[(size_t)i * (size_t)t->D + (size_t)d];
        } else if ((rc = maps_observe(t, 1, xm, t->pose)) < 0) {
            goto done;
        }
        for (int d = 0; d < t->D; d++) GPM_AT(&res->pose, f, d) = t->pose[d];
        truth_of_row(t, t->pose, 0, t->pos);
        double e2 = 0;
        for (int j = 0; j < t->P; j++)
            for (int k = 0; k < t->tdim; k++) {
                int c = j * t->tdim + k;
                double d = t->pos[c] - GPM_AT(truth, f, c);
                GPM_AT(&res->joints, f, c) = t->pos[c];
                e2 += d * d;
            }
        res->err[f] = sqrt(e2 / t->P) * t->unit_mm;
        res->act[f] = -1;
        if (t->o.diagnose) {
            res->act[f] = t->row_act[nearest_row(t, xm)];
            for (int i = 0; i < n; i++) {
                int a = t->row_act[nearest_row(t, t->X + (size_t)i * (size_t)q)];
                if (a >= 0) res->share[(size_t)f * (size_t)t->nact + (size_t)a] += t->w[i];
            }
        }
        /* resample, systematic */
        gpm_particle_systematic(t->w, n, n, gpm_rng_uniform(rng), t->idx);
        for (int i = 0; i < n; i++)
            memcpy(t->Xn + (size_t)i * (size_t)q, t->X + (size_t)t->idx[i] * (size_t)q, (size_t)q * sizeof *t->Xn);
        double *sw = t->X;
        t->X = t->Xn;
        t->Xn = sw;
    }
    rc = 0;
done:
    free(ob);
    return rc;
}

int gpm_track_changes(const gpm_tracker_t *t, const gpm_annotations_t *a, const char *trial, long first, long last,
                      double src_fps, gpm_track_change_t **out, int *n)
{
    *out = NULL;
    *n = 0;
    int k0 = -1, k1 = -1;
    for (int i = 0; i < a->n; i++)
        if (strcmp(a->ph[i].trial, trial) == 0) {
            if (k0 < 0) k0 = i;
            k1 = i;
        }
    if (k0 < 0) return gpm_error(GPM_EDATA, "trial %s is not in the annotations", trial);
    if (last <= 0) last = a->ph[k1].last;
    gpm_track_change_t *c = gpm_calloc((size_t)(k1 - k0 + 1), sizeof *c);
    if (!c) return GPM_ENOMEM;
    int m = 0;
    for (int i = k0 + 1; i <= k1; i++) {
        const gpm_phase_t *p = &a->ph[i], *pp = &a->ph[i - 1];
        if (strcmp(pp->trial, trial) != 0) continue;
        if (p->first <= first || p->first > last) continue;
        c[m].frame = p->first;
        c[m].time = (p->first - first) / src_fps;
        c[m].from = gpm_tracker_phase_action(t, pp->phase);
        c[m].to = gpm_tracker_phase_action(t, p->phase);
        c[m].from_phase = pp->phase;
        c[m].to_phase = p->phase;
        m++;
    }
    *out = c;
    *n = m;
    return 0;
}

int gpm_track_near_change(const gpm_track_change_t *c, int n, double window, double time)
{
    for (int i = 0; i < n; i++)
        if (c[i].from >= 0 && c[i].to >= 0 && c[i].from != c[i].to && fabs(time - c[i].time) <= window + 1e-9)
            return 1;
    return 0;
}

int gpm_track_check_disjoint(const gpm_model_t *m, const char *path, long first, long last)
{
    char tn[256], sn[256];
    if (gpm_annotations_trial_of(path, tn, sizeof tn) < 0) return GPM_EUSAGE;
    for (int s = 0; s < m->nseq; s++) {
        const gpm_model_seq_t *q = &m->seq[s];
        if (!q->source || gpm_annotations_trial_of(q->source, sn, sizeof sn) < 0 || strcmp(tn, sn) != 0) continue;
        long a = first > q->first ? first : q->first;
        long b = last <= 0 ? q->last : (last < q->last ? last : q->last);
        if (q->first == 0 && q->last == 0) a = first, b = last > 0 ? last : first;
        if (a <= b)
            return gpm_error(GPM_EUSAGE, "test frames %ld-%ld of %s are training frames (sequence %d, %s:%d-%d, action %s)",
                             a, b, path, s + 1, q->source, q->first, q->last, q->action);
    }
    return 0;
}

void gpm_track_frames(const gpm_tracker_t *t, const gpm_annotations_t *a, const char *trial, long first,
                      double src_fps, double frame_time, int T, const gpm_track_change_t *changes, int nchanges,
                      double window, gpm_track_frame_t *out)
{
    int k = 0;
    for (int f = 0; f < T; f++) {
        double time = f * frame_time;
        gpm_track_frame_t *o = &out[f];
        o->src = (int)(first + lround(time * src_fps));
        o->phase = NULL;
        o->act = -1;
        o->near = gpm_track_near_change(changes, nchanges, window, time);
        if (!a) continue;
        /* phases are in frame order per trial, and so are the frames: one forward scan */
        for (; k < a->n; k++) {
            const gpm_phase_t *p = &a->ph[k];
            if (strcmp(p->trial, trial) == 0 && o->src <= p->last) break;
        }
        if (k < a->n && a->ph[k].first <= o->src) {
            o->phase = a->ph[k].phase;
            o->act = gpm_tracker_phase_action(t, o->phase);
        }
    }
}

void gpm_track_score_add(gpm_track_score_t *s, const gpm_track_result_t *r, const gpm_track_frame_t *fr)
{
    for (int f = 0; f < r->nframes; f++) {
        double e2 = r->err[f] * r->err[f];
        s->se_all += e2;
        s->n_all++;
        s->ess += r->ess[f];
        if (fr[f].near) {
            s->se_near += e2;
            s->n_near++;
        }
        if (fr[f].act >= 0) {
            int hit = r->act[f] == fr[f].act;
            s->hits += hit;
            s->nlab++;
            if (fr[f].near) {
                s->hits_near += hit;
                s->nlab_near++;
            }
        }
    }
}

double gpm_track_score_rms(const gpm_track_score_t *s, int near)
{
    int n = near ? s->n_near : s->n_all;
    return n ? sqrt((near ? s->se_near : s->se_all) / n) : NAN;
}
