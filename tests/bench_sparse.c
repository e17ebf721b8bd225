/* bench_sparse: dense against sparse (DTC, auto's choice; M inducing points) GPDM fits at growing
 * N on real shared mocap: CMU subject 16's ten trials at their 120 Hz (4,130 frames), repeated with
 * small Gaussian noise (1e-3 of each channel's range, seeded) to reach N = 500, 2,000, 8,000,
 * 20,000 frames. Each configuration runs in its own child process, so its peak RSS is its own.
 * Printed: time per objective+gradient evaluation, peak memory, and at N = 2,000 both models'
 * held-out (leave-one-out) reconstruction and one-step errors after the default fit, the sparse
 * ones within 10% of the dense ones as the target. GPM_BENCH_FULL=1 also runs the target fit:
 * 20,000 frames, M = 256, the pipeline's default fit (300 iterations at most, held-out stop), under
 * 10 min and 2 GB. Knobs: GPM_BENCH_SIZES=500,2000 the sizes, GPM_BENCH_APPROX=fitc|vfe another
 * approximation, GPM_BENCH_M the inducing points (256), GPM_BENCH_ITERS the iteration cap of the
 * held-out comparison (300, the pipeline's), GPM_BENCH_DENSE=0 no dense runs, GPM_BENCH_THREADS the
 * BLAS threads of the target fit (1; everything else runs on one), GPM_BENCH_HOLDOUT=K the held-out
 * check interval of both fits (0: off, both run their full cap), GPM_BENCH_PATIENCE=P its patience
 * (with a large P both fits run to the cap, their trajectory unchanged, and keep the best-scoring
 * check), GPM_BENCH_VERBOSE=1|2 the fit's log (2: every held-out check's errors, pooled and per
 * sequence; at N = 2,000 each sequence is its own trial, so the per-sequence means are the figures
 * printed here). Wall and CPU seconds, peak RSS and the load average before and after each run are printed.
 * Exit status 1 when a target is missed. */
#define _DEFAULT_SOURCE 1 /* getloadavg */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "constrain.h"
#include "gpdm.h"
#include "pipeline.h"
#include "resample.h"

void openblas_set_num_threads(int num_threads);

#define NCLIPS 10
static const char *const trials[NCLIPS] = {"16_01", "16_02", "16_03", "16_04", "16_05",
                                           "16_06", "16_07", "16_09", "16_10", "16_15"};
static int MIND = 256, ERR_ITERS = 300, THREADS = 1, child_threads = 1;
/* GPM_BENCH_HOLDOUT=0: both fits run their full ERR_ITERS (like for like), not the default held-out stop */
static int HOLDOUT = -1, PATIENCE = -1; /* -1: the pipeline's defaults */

static double load1(void)
{
    double l[1];
    return getloadavg(l, 1) == 1 ? l[0] : -1.0;
}

typedef struct {
    double eval_s, eval_cpu, peak_mb, fit_s, fit_cpu, recon_loo, onestep_loo, recon_loo_exact, onestep_loo_exact;
    double load0, load1; /* the 1-minute load average before and after */
    int evals_timed, iterations, ok;
} result_t;

static uint64_t rng_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
static double rng_normal(uint64_t *s)
{
    double u1 = ((rng_next(s) >> 11) + 0.5) / 9007199254740992.0, u2 = ((rng_next(s) >> 11) + 0.5) / 9007199254740992.0;
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

/* Clips adding up to exactly N frames: the trials in turn, every pass after the first with noise. */
static int make_clips(gpm_clip_t *const *src, int N, gpm_clip_t ***out, int *nout)
{
    int cap = 64, n = 0, total = 0;
    gpm_clip_t **c = malloc((size_t)cap * sizeof *c);
    uint64_t st = 16;
    for (int k = 0; total < N; k++) {
        const gpm_clip_t *s = src[k % NCLIPS];
        gpm_clip_t *d = gpm_clip_dup(s);
        if (!d) return -1;
        if (d->nframes > N - total) d->nframes = N - total;
        if (d->nframes < 2) { gpm_clip_destroy(d); break; }
        if (k >= NCLIPS) {
            int nc = d->skel->nchan;
            for (int ch = 0; ch < nc; ch++) {
                double lo = HUGE_VAL, hi = -HUGE_VAL;
                for (int f = 0; f < s->nframes; f++) {
                    double v = s->data[(size_t)f * (size_t)nc + (size_t)ch];
                    lo = v < lo ? v : lo;
                    hi = v > hi ? v : hi;
                }
                for (int f = 0; f < d->nframes; f++) d->data[(size_t)f * (size_t)nc + (size_t)ch] += 1e-3 * (hi - lo) * rng_normal(&st);
            }
        }
        if (n == cap) c = realloc(c, (size_t)(cap *= 2) * sizeof *c);
        c[n++] = d;
        total += d->nframes;
    }
    *out = c;
    *nout = n;
    return 0;
}

/* One configuration, in the child: time evaluations, optionally fit, report through fd. */
static void run_child(gpm_clip_t **clips, int nclips, int approx, int evals, int iters, int fd)
{
    result_t r;
    memset(&r, 0, sizeof r);
    openblas_set_num_threads(child_threads);
    const char **actions = malloc((size_t)nclips * sizeof *actions);
    for (int c = 0; c < nclips; c++) actions[c] = trials[c % NCLIPS];
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    /* the features and sequences as the fit stage makes them (a cheap sparse start evaluation) */
    o.approx = GPM_APPROX_FITC;
    o.inducing = 16;
    o.iters = 0;
    gpm_model_t *m = NULL;
    if (gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, nclips, &o, &m) < 0) goto out;
    o.approx = approx;
    o.inducing = MIND;
    int N = m->X.rows, *starts = malloc((size_t)m->nseq * sizeof *starts);
    for (int s = 0; s < m->nseq; s++) starts[s] = m->seq[s].start;
    gpm_gpdm_t g;
    int nind = approx ? (MIND < N ? MIND : N) : 0;
    if (gpm_gpdm_init_approx(&g, &m->Y, m->nseq, starts, 3, approx, nind) < 0 || gpm_gpdm_init_pca(&g) < 0 ||
        gpm_gpdm_init_inducing(&g) < 0)
        goto out;
    double *grad = malloc((size_t)gpm_gpdm_nparams(&g) * sizeof *grad), f;
    double t0 = gpm_wall_seconds(), c0 = gpm_cpu_seconds();
    for (int e = 0; e < evals; e++)
        if (gpm_gpdm_objective(&g, &f, grad) < 0) goto out;
    r.eval_s = (gpm_wall_seconds() - t0) / evals;
    r.eval_cpu = (gpm_cpu_seconds() - c0) / evals;
    r.evals_timed = evals;
    gpm_gpdm_destroy(&g);
    free(grad);
    gpm_model_destroy(&m);
    if (iters > 0) {
        o.iters = iters;
        if (HOLDOUT >= 0) o.holdout_every = HOLDOUT;
        if (PATIENCE > 0) o.holdout_patience = PATIENCE;
        t0 = gpm_wall_seconds();
        c0 = gpm_cpu_seconds();
        if (gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, nclips, &o, &m) < 0) goto out;
        r.fit_s = gpm_wall_seconds() - t0;
        r.fit_cpu = gpm_cpu_seconds() - c0;
        r.iterations = m->fit.iterations;
        if (N <= 4000) {
            /* the model's own held-out errors (a sparse model's through its approximation), and
             * for a sparse model also the exact GPs' at its latent points */
            gpm_constrain_figures_t fg;
            for (int pass = 0; pass < (m->approx ? 2 : 1); pass++) {
                if (pass == 1) m->approx = GPM_APPROX_DENSE;
                if (gpm_constrain_figures(m, 0, NULL, &fg) < 0) goto out;
                double *rl = pass ? &r.recon_loo_exact : &r.recon_loo, *ol = pass ? &r.onestep_loo_exact : &r.onestep_loo;
                for (int a = 0; a < fg.nactions; a++) {
                    *rl += fg.recon_loo[a] / fg.nactions;
                    *ol += fg.onestep_loo[a] / fg.nactions;
                }
            }
        }
    }
    r.ok = 1;
out:
    if (!r.ok) fprintf(stderr, "bench_sparse: %s\n", gpm_last_error());
    r.peak_mb = gpm_peak_rss() / 1048576.0;
    if (write(fd, &r, sizeof r) != (ssize_t)sizeof r) _exit(2);
    _exit(r.ok ? 0 : 1);
}

static int run(gpm_clip_t **clips, int nclips, int approx, int evals, int iters, result_t *r)
{
    int p[2];
    memset(r, 0, sizeof *r);
    if (pipe(p) < 0) return -1;
    fflush(stdout);
    double l0 = load1();
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        close(p[0]);
        run_child(clips, nclips, approx, evals, iters, p[1]);
    }
    close(p[1]);
    ssize_t got = read(p[0], r, sizeof *r);
    close(p[0]);
    int st;
    waitpid(pid, &st, 0);
    r->load0 = l0;
    r->load1 = load1();
    return got == (ssize_t)sizeof *r && r->ok ? 0 : -1;
}

int main(void)
{
    const char *ev;
    if ((ev = getenv("GPM_BENCH_M")) && atoi(ev) > 0) MIND = atoi(ev);
    if ((ev = getenv("GPM_BENCH_ITERS")) && atoi(ev) > 0) ERR_ITERS = atoi(ev);
    if ((ev = getenv("GPM_BENCH_THREADS")) && atoi(ev) > 0) THREADS = atoi(ev);
    if ((ev = getenv("GPM_BENCH_HOLDOUT")) && *ev) HOLDOUT = atoi(ev);
    if ((ev = getenv("GPM_BENCH_PATIENCE")) && atoi(ev) > 0) PATIENCE = atoi(ev);
    int want_dense = !((ev = getenv("GPM_BENCH_DENSE")) && strcmp(ev, "0") == 0);
    openblas_set_num_threads(1);
    gpm_log_set_level(!getenv("GPM_BENCH_VERBOSE") ? GPM_LOG_WARN : atoi(getenv("GPM_BENCH_VERBOSE")) > 1 ? GPM_LOG_DEBUG : GPM_LOG_INFO);
    const char *dir = getenv("MOCAP_DIR");
    char path[4096];
    gpm_clip_t *src[NCLIPS];
    gpm_mocap_opts_t mo;
    gpm_mocap_opts_init(&mo);
    for (int c = 0; c < NCLIPS; c++) {
        snprintf(path, sizeof path, "%s/cmu/16/%s.amc", dir && *dir ? dir : "../shared/mocap", trials[c]);
        if (gpm_mocap_read(path, &mo, &src[c]) < 0) {
            printf("bench_sparse: SKIPPED (%s)\n", gpm_last_error());
            return 0;
        }
    }
    int sizes[8] = {500, 2000, 8000, 20000}, ns = 4;
    const char *e = getenv("GPM_BENCH_SIZES");
    if (e && *e) {
        ns = 0;
        for (const char *p = e; *p && ns < 8; p = strchr(p, ',') ? strchr(p, ',') + 1 : p + strlen(p)) sizes[ns++] = atoi(p);
    }
    const char *ea = getenv("GPM_BENCH_APPROX");
    int sp = ea && GPM_APPROX_IS_SPARSE(gpm_approx_parse(ea)) ? gpm_approx_parse(ea) : GPM_APPROX_DTC; /* auto's */
    const char *spn = gpm_approx_name(sp);
    int full = getenv("GPM_BENCH_FULL") && strcmp(getenv("GPM_BENCH_FULL"), "1") == 0, missed = 0;
    printf("sparse GPs: CMU 16 (10 trials, 120 Hz) repeated with 1e-3 noise, q = 3, M = %d inducing points, %s\n", MIND, spn);
    printf("(wall and CPU seconds: on a shared machine the CPU figure is the steadier one)\n");
    printf("%7s  %-6s  %12s  %12s  %10s  %s\n", "N", "GPs", "wall s/eval", "CPU s/eval", "peak MB", "load average before/after, notes");
    for (int k = 0; k < ns; k++) {
        int N = sizes[k], nclips;
        gpm_clip_t **clips;
        if (make_clips(src, N, &clips, &nclips) < 0) return 1;
        result_t d = {0}, s = {0};
        int dense_ok = N <= 8000 && want_dense; /* 20,000 frames need 2 x 3.2 GB of N x N kernels */
        int iters = N == 2000 ? ERR_ITERS : 0;
        if (dense_ok) {
            if (run(clips, nclips, GPM_APPROX_DENSE, N <= 2000 ? 3 : 1, iters, &d) == 0)
                printf("%7d  %-6s  %12.4f  %12.4f  %10.1f  %.1f/%.1f %s\n", N, "dense", d.eval_s, d.eval_cpu, d.peak_mb, d.load0, d.load1, N == 2000 ? "(+ fit)" : "");
            else
                printf("%7d  %-6s  failed\n", N, "dense");
        } else if (want_dense) {
            printf("%7d  %-6s  %12s  %12s  %10.0f  not run: its N x N kernels alone are %.1f GB\n", N, "dense", "-", "-",
                   gpm_gpdm_bytes_needed(N, 60, 3) / 1048576.0, gpm_gpdm_bytes_needed(N, 60, 3) / 1e9);
        }
        if (run(clips, nclips, sp, 3, iters, &s) == 0)
            printf("%7d  %-6s  %12.4f  %12.4f  %10.1f  %.1f/%.1f %s\n", N, spn, s.eval_s, s.eval_cpu, s.peak_mb, s.load0, s.load1, N == 2000 ? "(+ fit)" : "");
        else
            printf("%7d  %-6s  failed\n", N, spn);
        if (dense_ok && d.eval_s > 0 && s.eval_s > 0)
            printf("         %s / dense: CPU time per evaluation %.3fx, peak memory %.3fx\n", spn, s.eval_cpu / d.eval_cpu, s.peak_mb / d.peak_mb);
        if (iters > 0 && s.ok)
            printf("         %s after %d of %d iterations (%.1f s CPU): held-out reconstruction %.4g, one-step %.4g (the exact GPs at its "
                   "latent points: %.4g, %.4g)\n", spn, s.iterations, ERR_ITERS, s.fit_cpu, s.recon_loo, s.onestep_loo, s.recon_loo_exact,
                   s.onestep_loo_exact);
        if (iters > 0 && d.ok && s.ok) {
            double rr = s.recon_loo / d.recon_loo, ro = s.onestep_loo / d.onestep_loo;
            printf("         after the fits (at most %d iterations; dense ran %d in %.1f s CPU, %s %d in %.1f s), held-out (LOO) errors, "
                   "mean over the trials:\n"
                   "           reconstruction dense %.4g %s %.4g (%.3fx), one-step dense %.4g %s %.4g (%.3fx)  [target <= 1.10x: %s]\n",
                   ERR_ITERS, d.iterations, d.fit_cpu, spn, s.iterations, s.fit_cpu, d.recon_loo, spn, s.recon_loo, rr, d.onestep_loo, spn, s.onestep_loo, ro,
                   rr > 1.10 || ro > 1.10 ? "MISSED" : "met");
            if (rr > 1.10 || ro > 1.10) missed++;
        }
        if (N == 20000 && full) {
            result_t t;
            gpm_pipeline_opts_t po;
            gpm_pipeline_opts_init(&po);
            child_threads = THREADS;
            int rc = run(clips, nclips, sp, 1, po.iters, &t);
            child_threads = 1;
            if (rc == 0) {
                int met = t.fit_s < 600 && t.peak_mb < 2048;
                printf("  target fit: %d frames, M = %d, %d iterations, %d BLAS thread(s): %.1f s wall, %.1f s CPU, peak RSS %.0f MB, "
                       "load average %.1f before, %.1f after  [target < 600 s wall, < 2048 MB: %s]\n",
                       N, MIND, t.iterations, THREADS, t.fit_s, t.fit_cpu, t.peak_mb, t.load0, t.load1, met ? "met" : "MISSED");
                missed += !met;
            } else {
                printf("  target fit: failed\n");
                missed++;
            }
        } else if (N == 20000) {
            printf("  (the 20,000-frame target fit runs with GPM_BENCH_FULL=1)\n");
        }
        for (int c = 0; c < nclips; c++) gpm_clip_destroy(clips[c]);
        free(clips);
    }
    for (int c = 0; c < NCLIPS; c++) gpm_clip_destroy(src[c]);
    return missed ? 1 : 0;
}
