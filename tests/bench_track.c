/* bench_track: tracking speed of `gpmgm track` at 256 particles on one core, on the CMU 16 model
 * of the tracking table (walk 16_15 and the idle and jump phases of 16_01/02/05/07/10, the whole
 * pipeline, fewer optimiser iterations: the speed depends on the sizes, not on the fit), tracking
 * test trial 16_06, next to the bare kernel and solve work the same filter cannot avoid, measured
 * in the same run on matrices of the same sizes: per frame, f_D at every particle (the kernel
 * vectors, the mean's dgemm, the variance's dtrsm and dot products), for the direct likelihood
 * f_O at every particle (kernel vectors and dgemm), for the paper's one f_FO^-1 prediction, and
 * f_O at the estimate. Targets: at most 1.5x that floor, and at least 30 frames per second.
 * Times are the process's CPU time with one BLAS thread, i.e. the time on one core, so that other
 * jobs on a shared machine do not count; the wall time is printed beside. Best of 5 runs each,
 * the filter's and the floor's alternating: another job's load on the shared cores moves one run's
 * CPU time by up to a quarter (12.0-15.5 ms a frame for the same filter run), and the best of each
 * comes from the quietest moments.
 * Exit status 1 when a target is missed. */
#include <cblas.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "annotations.h"
#include "gp.h"
#include "kernel.h"
#include "mocap.h"
#include "pipeline.h"
#include "prior.h"
#include "track.h"

void openblas_set_num_threads(int num_threads);

#define NPART 256

static int die(const char *what)
{
    fprintf(stderr, "bench_track: %s: %s\n", what, gpm_last_error());
    return 1;
}

/* The training set of the table's CMU 16 model, from the annotations. */
static int training_set(const char *mocap, gpm_fit_clip_t *clips, char specs[][600], int *n)
{
    char path[512];
    snprintf(path, sizeof path, "%s/annotations.tsv", mocap);
    gpm_annotations_t *a = NULL;
    if (gpm_annotations_load(path, &a) < 0) return -1;
    static const char *trials[] = {"16_01", "16_02", "16_05", "16_07", "16_10"};
    int k = 0;
    snprintf(specs[k], 600, "%s/cmu/16/16_15.amc", mocap);
    clips[k] = (gpm_fit_clip_t){"walk", specs[k]};
    k++;
    for (int t = 0; t < 5; t++) {
        int j0 = 0;
        for (int i = 0; i < a->n; i++) {
            const gpm_phase_t *p = &a->ph[i];
            if (strcmp(p->trial, trials[t]) != 0) continue;
            if (strcmp(p->phase, "idle") == 0) {
                snprintf(specs[k], 600, "%s/cmu/16/%s.amc:%d-%d", mocap, trials[t], p->first, p->last);
                clips[k] = (gpm_fit_clip_t){"idle", specs[k]};
                k++;
            } else if (strcmp(p->phase, "jump_takeoff") == 0) {
                j0 = p->first;
            } else if (strcmp(p->phase, "jump_landing") == 0) {
                snprintf(specs[k], 600, "%s/cmu/16/%s.amc:%d-%d", mocap, trials[t], j0, p->last);
                clips[k] = (gpm_fit_clip_t){"jump", specs[k]};
                k++;
            }
        }
    }
    gpm_annotations_destroy(a);
    *n = k;
    return 0;
}

/* The floor of one frame: the BLAS/kernel work on matrices of the filter's sizes. */
typedef struct {
    gpm_kernel_t kd, ko;
    gpm_mat_t Xd, Ld, Ad; /* dynamics inputs, Cholesky factor, alpha (n x q) */
    gpm_mat_t Xo, Ao;     /* observation inputs, alpha (N x D) */
    gpm_mat_t P, Ks, M;   /* particles, kernel block, means */
    int nd, no, q, D;
} floor_t;

static double floor_frame(floor_t *f, int direct, int reps)
{
    double t0 = gpm_cpu_seconds(), sink = 0;
    for (int r = 0; r < reps; r++) {
        /* f_D: kernel vectors, mean, variance */
        gpm_kernel_cross(&f->kd, f->Xd.data, f->Xd.ld, f->nd, f->P.data, f->P.ld, NPART, f->q, f->Ks.data, f->nd);
        cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, NPART, f->q, f->nd, 1.0, f->Ks.data, f->nd, f->Ad.data,
                    f->Ad.ld, 0.0, f->M.data, f->M.ld);
        cblas_dtrsm(CblasColMajor, CblasLeft, CblasLower, CblasNoTrans, CblasNonUnit, f->nd, NPART, 1.0, f->Ld.data,
                    f->Ld.ld, f->Ks.data, f->nd);
        for (int j = 0; j < NPART; j++) sink += cblas_ddot(f->nd, f->Ks.data + (size_t)j * f->nd, 1, f->Ks.data + (size_t)j * f->nd, 1);
        /* f_O at every particle (direct), or at one point (the estimate; the paper's f_FO^-1 is one
         * prediction of the same size class) */
        int m = direct ? NPART : 2;
        gpm_kernel_cross(&f->ko, f->Xo.data, f->Xo.ld, f->no, f->P.data, f->P.ld, m, f->q, f->Ks.data, f->no);
        cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, m, f->D, f->no, 1.0, f->Ks.data, f->no, f->Ao.data,
                    f->Ao.ld, 0.0, f->M.data, f->M.ld);
        sink += f->M.data[0];
    }
    double t = (gpm_cpu_seconds() - t0) / reps;
    return sink == 12345.678 ? 0 : t; /* keep the work */
}

static int floor_init(floor_t *f, const gpm_model_t *m, const gpm_prior_t *p)
{
    memset(f, 0, sizeof *f);
    const gpm_mat_t *X = &m->refit.X;
    int *pin = NULL, *pout = NULL, np = 0;
    f->q = X->cols;
    f->D = m->refit.Y.cols;
    if (gpm_model_dynamics_pairs(m, &pin, &pout, &np) < 0) return -1;
    gpm_gp_dims(gpm_prior_gp_step(p), &f->nd, NULL, NULL);
    gpm_gp_dims(gpm_prior_gp_observe(p), &f->no, NULL, NULL);
    if (gpm_mat_init(&f->Xd, f->nd, f->q) < 0 || gpm_mat_init(&f->Ld, f->nd, f->nd) < 0 ||
        gpm_mat_init(&f->Ad, f->nd, f->q) < 0 || gpm_mat_init(&f->Ao, f->no, f->D) < 0 ||
        gpm_mat_init(&f->P, NPART, f->q) < 0 || gpm_mat_init(&f->M, NPART, f->D > f->q ? f->D : f->q) < 0 ||
        gpm_mat_init(&f->Ks, (f->nd > f->no ? f->nd : f->no), NPART) < 0 || gpm_mat_dup(&f->Xo, X) < 0)
        return -1;
    /* the sequences' pairs, then the paths' points in order stand in for the paths' pairs: the
     * sizes, not the values, set the cost */
    for (int c = 0; c < f->q; c++)
        for (int i = 0; i < f->nd; i++) GPM_AT(&f->Xd, i, c) = GPM_AT(X, i < np ? pin[i] : i % X->rows, c);
    free(pin);
    free(pout);
    for (int c = 0; c < f->q; c++)
        for (int i = 0; i < NPART; i++) GPM_AT(&f->P, i, c) = GPM_AT(X, (i * 7) % X->rows, c);
    f->kd = (gpm_kernel_t){GPM_KERNEL_LIN_RBF, {m->refit.thetad[0], m->refit.thetad[1], m->refit.thetad[2], m->refit.thetad[3]}};
    f->ko = (gpm_kernel_t){GPM_KERNEL_RBF, {m->refit.theta[0], m->refit.theta[1], m->refit.theta[2], 0}};
    double logdet;
    if (gpm_kernel_chol(&f->kd, f->Xd.data, f->Xd.ld, f->nd, f->q, f->Ld.data, f->Ld.ld, 0, &logdet, NULL) < 0) return -1;
    for (size_t i = 0; i < (size_t)f->nd * f->q; i++) f->Ad.data[i] = 0.001 * (double)(i % 17);
    for (size_t i = 0; i < (size_t)f->no * f->D; i++) f->Ao.data[i] = 0.001 * (double)(i % 13);
    return 0;
}

static void floor_destroy(floor_t *f)
{
    gpm_mat_destroy(&f->Xd);
    gpm_mat_destroy(&f->Ld);
    gpm_mat_destroy(&f->Ad);
    gpm_mat_destroy(&f->Xo);
    gpm_mat_destroy(&f->Ao);
    gpm_mat_destroy(&f->P);
    gpm_mat_destroy(&f->Ks);
    gpm_mat_destroy(&f->M);
}

int main(void)
{
    openblas_set_num_threads(1);
    const char *mocap = getenv("MOCAP_DIR");
    if (!mocap || !*mocap) mocap = "../shared/mocap";
    char probe[600];
    snprintf(probe, sizeof probe, "%s/cmu/16/16_06.amc", mocap);
    FILE *fp = fopen(probe, "rb");
    if (!fp) {
        printf("bench_track: SKIPPED: %s not found\n", probe);
        return 0;
    }
    fclose(fp);
    gpm_log_set_level(GPM_LOG_ERROR);
    gpm_fit_clip_t clips[32];
    char specs[32][600];
    int nclips = 0;
    if (training_set(mocap, clips, specs, &nclips) < 0) return die("annotations");
    gpm_pipeline_opts_t po;
    gpm_pipeline_opts_init(&po);
    po.iters = 60;
    po.constrain_iters = 40;
    gpm_mocap_opts_t mo;
    gpm_mocap_opts_init(&mo);
    gpm_model_t *m = NULL;
    double tb = gpm_wall_seconds();
    if (gpm_stage_fit(clips, nclips, &mo, &po, &m) < 0) return die("fit");
    int (*const stages[])(gpm_model_t *, const gpm_pipeline_opts_t *) = {
        gpm_stage_endpoints, gpm_stage_constrain, gpm_stage_interpolate, gpm_stage_project,
        gpm_stage_graph, gpm_stage_prune, gpm_stage_refit};
    for (size_t s = 0; s < sizeof stages / sizeof stages[0]; s++)
        if (stages[s](m, &po) < 0) return die("pipeline");
    tb = gpm_wall_seconds() - tb;

    gpm_clip_t *test = NULL;
    if (gpm_mocap_read(probe, &mo, &test) < 0) return die("16_06");
    int missed = 0;
    for (int direct = 1; direct >= 0; direct--) {
        gpm_track_opts_t o;
        gpm_track_opts_init(&o);
        o.particles = NPART;
        o.likelihood = direct ? GPM_TRACK_DIRECT : GPM_TRACK_REGRESS;
        gpm_tracker_t *t = NULL;
        gpm_prior_t *p = NULL;
        gpm_mat_t truth = GPM_MAT_INIT, obs = GPM_MAT_INIT;
        unsigned char *mask = NULL;
        if (gpm_tracker_init(m, &o, &t) < 0 || gpm_prior_init(m, GPM_PRIOR_AUTO, &p) < 0) return die("tracker");
        if (gpm_track_truth_clip(t, test, &truth) < 0) return die("truth");
        gpm_rng_t rng;
        gpm_rng_seed(&rng, gpm_track_seed(1, "16_06"));
        if (gpm_track_observe(t, &truth, &rng, &obs, &mask) < 0) return die("observe");
        floor_t fl;
        if (floor_init(&fl, m, p) < 0) return die("floor");
        double best = INFINITY, bfloor = INFINITY, bwall = INFINITY;
        for (int rep = 0; rep < 5; rep++) {
            gpm_track_result_t res;
            double t0 = gpm_cpu_seconds(), w0 = gpm_wall_seconds();
            if (gpm_track_run(t, &obs, mask, &truth, &rng, &res) < 0) return die("track");
            double dt = (gpm_cpu_seconds() - t0) / res.nframes, dw = (gpm_wall_seconds() - w0) / res.nframes;
            if (dw < bwall) bwall = dw;
            gpm_track_result_destroy(&res);
            if (dt < best) best = dt;
            double ft = floor_frame(&fl, direct, truth.rows);
            if (ft < bfloor) bfloor = ft;
        }
        double fps = 1.0 / best, ratio = best / bfloor;
        int ok = ratio <= 1.5 && fps >= 30;
        missed += !ok;
        printf("track, %s likelihood, %d particles, CMU 16 GPMGM model N = %d (%d dynamics pairs), 16_06 (%d frames): "
               "%.0f frames/s (%.2f ms of CPU a frame; %.2f ms wall); bare kernel + solve work %.2f ms: %.2fx "
               "(target <= 1.5x and >= 30 frames/s) [%s]\n",
               direct ? "direct" : "paper's (regress)", NPART, m->refit.X.rows, fl.nd, truth.rows, fps, 1e3 * best,
               1e3 * bwall, 1e3 * bfloor, ratio, ok ? "ok" : "MISSED");
        floor_destroy(&fl);
        gpm_mat_destroy(&truth);
        gpm_mat_destroy(&obs);
        free(mask);
        gpm_prior_destroy(p);
        gpm_tracker_destroy(t);
    }
    printf("(model built in %.1f s with %d + %d iterations)\n", tb, po.iters, po.constrain_iters);
    gpm_clip_destroy(test);
    gpm_model_destroy(&m);
    return missed ? 1 : 0;
}
