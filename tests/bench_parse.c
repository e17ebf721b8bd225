/* bench_parse: BVH and AMC parse throughput on the largest shared files, next to a plain strtod
 * loop over the same bytes measured in the same run (targets: >= 100 MB/s and >= 0.5x strtod). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "amc.h"
#include "asf.h"
#include "bvh.h"
#include "fileio.h"

/* The baseline: every number in the buffer through strtod, skipping anything else. */
static double strtod_loop(const char *buf, size_t len)
{
    const char *p = buf, *end = buf + len;
    double sum = 0;
    while (p < end) {
        char *e;
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) p++;
        if (p >= end) break;
        double v = strtod(p, &e);
        if (e == p) /* a word: skip it whole */
            while (p < end && *p != ' ' && *p != '\t' && *p != '\n' && *p != '\r') p++;
        else { sum += v; p = e; }
    }
    return sum;
}

static double best_of(int reps, double (*fn)(void *), void *ctx)
{
    double best = 1e30;
    for (int r = 0; r < reps; r++) {
        double t0 = gpm_wall_seconds();
        fn(ctx);
        double t = gpm_wall_seconds() - t0;
        if (t < best) best = t;
    }
    return best;
}

typedef struct { const char *path; char *buf; size_t len; gpm_skeleton_t *skel; int kind; } job_t;
static volatile double sink;

static double run_strtod(void *ctx) { job_t *j = ctx; sink = strtod_loop(j->buf, j->len); return 0; }
static double run_parse(void *ctx)
{
    job_t *j = ctx;
    gpm_clip_t *c = NULL;
    int rc = j->kind ? gpm_amc_parse(j->path, j->buf, j->len, j->skel, NULL, &c)
                     : gpm_bvh_parse(j->path, j->buf, j->len, NULL, &c);
    if (rc < 0) { fprintf(stderr, "%s\n", gpm_last_error()); exit(1); }
    gpm_clip_destroy(c);
    return 0;
}

static int bench(const char *label, job_t *j)
{
    if (gpm_file_slurp(j->path, &j->buf, &j->len) < 0) {
        printf("%-4s SKIPPED: %s\n", label, gpm_last_error());
        return 0;
    }
    double mb = (double)j->len / 1e6;
    double tp = best_of(5, run_parse, j), ts = best_of(5, run_strtod, j);
    int ok = mb / tp >= 100 && ts / tp >= 0.5;
    printf("%-4s %-45s %6.2f MB  parse %7.1f MB/s  strtod loop %7.1f MB/s  ratio %.2f  [%s]\n", label,
           strrchr(j->path, '/') ? strrchr(j->path, '/') + 1 : j->path, mb, mb / tp, mb / ts, ts / tp,
           ok ? "target met" : "TARGET MISSED");
    free(j->buf);
    return ok ? 0 : 1;
}

int main(void)
{
    const char *dir = getenv("MOCAP_DIR");
    char bvh[4096], amc[4096], asf[4096];
    int missed = 0;
    if (!dir) dir = "../shared/mocap";
    snprintf(bvh, sizeof bvh, "%s/bvh/cmu_daz/14_19.bvh", dir);
    snprintf(amc, sizeof amc, "%s/cmu/01/01_01.amc", dir);
    snprintf(asf, sizeof asf, "%s/cmu/01/01.asf", dir);
    job_t jb = {bvh, NULL, 0, NULL, 0};
    missed += bench("BVH", &jb);
    job_t ja = {amc, NULL, 0, NULL, 1};
    if (gpm_asf_read(asf, NULL, &ja.skel) < 0) printf("AMC  SKIPPED: %s\n", gpm_last_error());
    else missed += bench("AMC", &ja);
    gpm_skeleton_destroy(ja.skel);
    return missed ? 1 : 0;
}
