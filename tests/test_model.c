/* test_model.c: the model file: byte-identical round trips, gzip, diff, and the malformed corpus. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "commands.h"
#include "fileio.h"
#include "golden.h"
#include "model.h"
#include "rotation.h"

/* Awkward numbers: shortest round trip, signed zero, subnormal-adjacent, huge, thirds. */
static const double awkward[] = {0.1, 1e-300, -0.0, 1.0 / 3, 1e300, -2.5e-17, 123456789.123,
                                 -7.0, 2.0 / 3, 5e-324, 0.3, -1e-5, 1.7976931348623157e308};
#define NAWK (sizeof awkward / sizeof awkward[0])

static double awk(int k) { return awkward[(unsigned)k % NAWK] * (k / (int)NAWK % 2 ? -1 : 1); }
/* An awkward number in a hyperparameter's domain (positive): a load refuses any other. */
static double awk_pos(int k) { double v = fabs(awk(k)); return v > 0 ? v : 0.5; }
/* Poses beyond 1e10 are refused on load (no stage makes them): keep the awkward digits, not the size. */
static void tame(gpm_mat_t *M)
{
    for (int i = 0; i < M->rows; i++)
        for (int j = 0; j < M->cols; j++)
            if (fabs(GPM_AT(M, i, j)) > 1e10) GPM_AT(M, i, j) = copysign(123456789.123, GPM_AT(M, i, j));
}

static void fill_mat(gpm_mat_t *M, int rows, int cols, int seed)
{
    assert_int_equal(gpm_mat_init(M, rows, cols), 0);
    for (int i = 0; i < rows; i++)
        for (int j = 0; j < cols; j++) GPM_AT(M, i, j) = awk(seed + i * cols + j);
}

/* W: positive awkward numbers (a load refuses any other) */
static double *fill_w(int n, int seed)
{
    double *v = calloc((size_t)n, sizeof *v);
    assert_non_null(v);
    for (int k = 0; k < n; k++) v[k] = awk_pos(seed + k);
    return v;
}

static double *fill_vec(int n, int seed)
{
    double *v = calloc((size_t)n, sizeof *v);
    assert_non_null(v);
    for (int k = 0; k < n; k++) v[k] = awk(seed + k);
    return v;
}

static char *sdup(const char *s)
{
    char *d = strdup(s);
    assert_non_null(d);
    return d;
}

/* A small matrix-fit model (no skeleton, no layout, no Y): the golden file. */
static gpm_model_t *make_small(void)
{
    gpm_model_t *m = gpm_model_init();
    assert_non_null(m);
    m->fit.objective_start = 1234.5;
    m->fit.objective_end = -0.1;
    m->fit.iterations = 20;
    m->fit.seed = 7;
    m->fit.tool_version = sdup("test");
    m->nseq = 1;
    m->seq = calloc(1, sizeof *m->seq);
    assert_non_null(m->seq);
    m->seq[0].action = sdup("walk");
    m->seq[0].nframes = 4;
    fill_mat(&m->X, 4, 2, 0);
    m->D = 3;
    m->W = fill_w(3, 5);
    m->theta[0] = 1; m->theta[1] = 0.5; m->theta[2] = 100;
    m->thetad[0] = 0.1; m->thetad[1] = 1; m->thetad[2] = 1; m->thetad[3] = 1e3;
    m->lambda = 1.5;
    return m;
}

/* Every section filled, stage REFIT. */
static gpm_model_t *make_full(void)
{
    gpm_model_t *m = gpm_model_init();
    assert_non_null(m);
    m->stage = GPM_STAGE_REFIT;
    m->fit.objective_start = 1e300;
    m->fit.objective_end = 1.0 / 3;
    m->fit.iterations = 123;
    m->fit.seed = 4294967295UL;
    m->fit.command = sdup("gpmgm fit -o \"m & n.xml\" <in>\tx\ny\rz");
    m->fit.tool_version = sdup("v0.1-\xc3\xa9t\xc3\xa9");

    gpm_skeleton_t *s = gpm_skeleton_init();
    assert_non_null(s);
    m->skel = s;
    s->name = sdup("test<skel>");
    s->unit_m = 0.0254;
    s->up = 2;
    s->source = GPM_SRC_ASF;
    assert_int_equal(gpm_skeleton_add_joint(s, "root", -1), 0);
    assert_int_equal(gpm_skeleton_add_joint(s, "knee", 0), 1);
    assert_int_equal(gpm_skeleton_add_joint(s, "knee_End", 1), 2);
    gpm_joint_t *J = s->joints;
    J[0].nchan = 6;
    for (int c = 0; c < 6; c++) J[0].chan[c] = (gpm_chan_t)c;
    J[0].offset[0] = 0.1; J[0].offset[1] = -0.0; J[0].offset[2] = 1e-300;
    J[1].euler = GPM_EULER_ASF;
    J[1].nchan = 4;
    J[1].chan[0] = GPM_CH_XROT; J[1].chan[1] = GPM_CH_ZROT; J[1].chan[2] = GPM_CH_YROT; J[1].chan[3] = GPM_CH_LEN;
    for (int k = 0; k < 9; k++) J[1].axis[k] = awk(k + 3);
    J[1].limits[0][0] = -1.0 / 3; J[1].limits[0][1] = 2.5;
    J[1].limits[1][0] = -INFINITY; J[1].limits[1][1] = 0.75;
    J[1].offset[1] = 17.25;
    J[2].end_site = 1;
    J[2].offset[2] = -3;
    assert_int_equal(gpm_skeleton_finish(s), 0);

    m->layout.nfull = 5;
    m->layout.ndims = 3;
    m->layout.keep = calloc(3, sizeof(int));
    assert_non_null(m->layout.keep);
    m->layout.keep[0] = 0; m->layout.keep[1] = 2; m->layout.keep[2] = 4;
    m->layout.mean = fill_vec(5, 1);
    m->layout.frame_time = 1.0 / 120;
    m->layout.traj_joint = 0;

    m->nseq = 2;
    m->seq = calloc(2, sizeof *m->seq);
    assert_non_null(m->seq);
    m->seq[0].action = sdup("walk");
    m->seq[0].source = sdup("data/walk & \"run\".bvh");
    m->seq[0].first = 1; m->seq[0].last = 4; m->seq[0].start = 0; m->seq[0].nframes = 4;
    m->seq[0].origin.pos[0] = 0.1; m->seq[0].origin.pos[1] = -0.0; m->seq[0].origin.pos[2] = 1e300;
    m->seq[0].origin.heading = 3.141592653589793;
    m->seq[1].action = sdup("jog");
    m->seq[1].source = sdup("");
    m->seq[1].start = 4; m->seq[1].nframes = 3;
    m->seq[1].origin.heading = -1.0 / 3;

    fill_mat(&m->Y, 7, 3, 2);
    tame(&m->Y);
    fill_mat(&m->X, 7, 2, 9);
    m->D = 3;
    m->W = fill_w(3, 4);
    for (int k = 0; k < 3; k++) m->theta[k] = awk_pos(k + 6);
    for (int k = 0; k < 4; k++) m->thetad[k] = awk_pos(k + 11);
    m->lambda = 1.5;

    m->nendpoints = 2;
    m->endpoints = calloc(2, sizeof *m->endpoints);
    assert_non_null(m->endpoints);
    m->endpoints[0] = (gpm_model_endpoint_t){0, 3, 1, 0, 0.25};
    m->endpoints[1] = (gpm_model_endpoint_t){1, 2, 0, 0, 1.0 / 3};

    m->nconstraints = 2;
    m->constraints = calloc(2, sizeof *m->constraints);
    assert_non_null(m->constraints);
    m->constraints[0] = (gpm_model_constraint_t){3, 4, 0.5};
    m->constraints[1] = (gpm_model_constraint_t){6, 0, 1e-300};

    m->ncandidates = 2;
    m->candidates = calloc(2, sizeof *m->candidates);
    assert_non_null(m->candidates);
    for (int c = 0; c < 2; c++) {
        gpm_model_candidate_t *C = &m->candidates[c];
        C->endpoint = c;
        C->from_offset = -1 + c;
        C->to_offset = 2;
        C->length = 3 - c;
        C->method = sdup(c ? "gp" : "slerp");
        fill_mat(&C->poses, C->length, 3, 20 + c);
        tame(&C->poses);
        fill_mat(&C->latent, C->length, 2, 30 + c);
    }

    m->npaths = 2;
    m->paths = calloc(2, sizeof *m->paths);
    assert_non_null(m->paths);
    m->paths[0].from = 0; m->paths[0].to = 1; m->paths[0].rank = 0; m->paths[0].cost = 1.5;
    m->paths[0].nnodes = 5;
    m->paths[0].nodes = calloc(5, sizeof(int));
    assert_non_null(m->paths[0].nodes);
    for (int k = 0; k < 5; k++) m->paths[0].nodes[k] = 3 + k; /* rows of refit.X */
    fill_mat(&m->paths[0].points, 5, 2, 40);
    m->paths[1].from = 1; m->paths[1].to = 0; m->paths[1].rank = 1; m->paths[1].cost = 2;
    m->paths[1].nnodes = 2;
    m->paths[1].nodes = calloc(2, sizeof(int));
    assert_non_null(m->paths[1].nodes);
    m->paths[1].nodes[0] = 6;

    m->refit.nbase = 7;
    fill_mat(&m->refit.Y, 10, 3, 50);
    tame(&m->refit.Y);
    fill_mat(&m->refit.X, 10, 2, 60);
    m->refit.W = fill_w(3, 70);
    for (int k = 0; k < 3; k++) m->refit.theta[k] = awk_pos(k + 1);
    for (int k = 0; k < 4; k++) m->refit.thetad[k] = awk_pos(k + 2);
    m->refit.lambda = 2.0 / 3;
    return m;
}

/* A fresh temp folder for one test's files (removed by the test). */
static void tmp_dir(char *dir, size_t size)
{
    snprintf(dir, size, "/tmp/gpm-test-model-XXXXXX");
    assert_non_null(mkdtemp(dir));
}

static char *write_str(const gpm_model_t *m, size_t *len)
{
    gpm_str_t s = GPM_STR_INIT;
    int rc = gpm_model_write(m, &s);
    if (rc < 0) fprintf(stderr, "write: %s\n", gpm_last_error());
    assert_int_equal(rc, 0);
    *len = s.l;
    return s.s;
}

static gpm_model_t *parse_str(const char *name, const char *s, size_t len)
{
    gpm_model_t *m = NULL;
    int rc = gpm_model_parse(name, s, len, &m);
    if (rc < 0) fprintf(stderr, "parse: %s\n", gpm_last_error());
    assert_int_equal(rc, 0);
    assert_non_null(m);
    return m;
}

static void test_roundtrip_full(void **state)
{
    (void)state;
    gpm_model_t *m = make_full();
    size_t l1, l2;
    char *s1 = write_str(m, &l1);
    gpm_model_t *m2 = parse_str("full.xml", s1, l1);
    char *s2 = write_str(m2, &l2);
    assert_int_equal(l1, l2);
    assert_memory_equal(s1, s2, l1);

    /* values came back exactly, not merely re-printed the same */
    char msg[256];
    assert_int_equal(gpm_model_diff_opts(m, m2, &(gpm_model_diff_opts_t){.provenance = 1, .max = 1}, msg, sizeof msg), 0);
    assert_true(signbit(m2->skel->joints[0].offset[1]));
    assert_true(m2->X.rows == 7 && m2->X.cols == 2);
    assert_true(GPM_AT(&m2->Y, 0, 0) == awk(2));
    assert_true(m2->refit.lambda == 2.0 / 3);
    assert_true(m2->skel->joints[1].limits[1][0] == -INFINITY);
    assert_true(m2->skel->joints[1].limits[2][1] == INFINITY);
    assert_int_equal(m2->skel->nchan, 10);
    assert_int_equal(m2->skel->joints[1].chan0, 6);
    assert_string_equal(m2->fit.command, m->fit.command);
    assert_string_equal(m2->seq[0].source, "data/walk & \"run\".bvh");
    assert_string_equal(m2->seq[1].source, "");
    assert_true(m2->stage == GPM_STAGE_REFIT);
    assert_int_equal(m2->paths[1].points.rows, 0);
    /* the file carries a number of every awkward kind in its shortest form */
    assert_non_null(strstr(s1, "1e-300"));
    assert_non_null(strstr(s1, "0.3333333333333333<"));
    assert_non_null(strstr(s1, "e-324"));
    if (getenv("GPM_DUMP")) fwrite(s1, 1, l1, stderr);
    assert_non_null(strstr(s1, " -0 "));
    assert_null(strstr(s1, "nan"));

    /* through a file as well */
    char dir[64], path[96];
    tmp_dir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/m.xml.tmp", dir);
    assert_int_equal(gpm_model_save(path, m2), 0);
    gpm_model_t *m3 = NULL;
    assert_int_equal(gpm_model_load(path, &m3), 0);
    char *s3 = write_str(m3, &l2);
    assert_int_equal(l1, l2);
    assert_memory_equal(s1, s3, l1);
    unlink(path);
    rmdir(dir);

    free(s1);
    free(s2);
    free(s3);
    gpm_model_destroy(&m);
    gpm_model_destroy(&m2);
    gpm_model_destroy(&m3);
    assert_null(m3);
    gpm_model_destroy(&m3); /* destroy-and-null accepts NULL */
    gpm_model_destroy(NULL);
}

/* Versions: the writer writes the current one; a version 1 file (written before source-frame-time
 * and <sparse>) loads, says so in the record, and is saved as the current version. */
static void test_version(void **state)
{
    (void)state;
    gpm_model_t *m = make_full();
    size_t l1, l2;
    char *s1 = write_str(m, &l1);
    char want[64];
    snprintf(want, sizeof want, "<gpmgm-model version=\"%d\"", GPM_MODEL_VERSION);
    assert_non_null(strstr(s1, want));
    assert_int_equal(GPM_MODEL_VERSION, 2);
    gpm_model_t *m2 = parse_str("v2.xml", s1, l1);
    assert_int_equal(m2->version, 2);
    char *v = strstr(s1, "version=\"2\"");
    v[9] = '1';
    gpm_model_t *m1 = parse_str("v1.xml", s1, l1);
    assert_int_equal(m1->version, 1);
    char *s2 = write_str(m1, &l2);
    assert_non_null(strstr(s2, want));
    free(s1);
    free(s2);
    gpm_model_destroy(&m);
    gpm_model_destroy(&m1);
    gpm_model_destroy(&m2);
}

/* The sparse section (inducing inputs of f_O and f_D) round-trips, diff sees it, bad ones are refused. */
static void test_roundtrip_sparse(void **state)
{
    (void)state;
    gpm_model_t *m = make_full(), *d = make_full();
    m->approx = GPM_APPROX_FITC;
    fill_mat(&m->U, 3, 2, 80);
    fill_mat(&m->Ud, 2, 2, 90);
    size_t l1, l2;
    char *s1 = write_str(m, &l1);
    assert_non_null(strstr(s1, "<sparse approx=\"fitc\">"));
    gpm_model_t *m2 = parse_str("sparse.xml", s1, l1);
    char *s2 = write_str(m2, &l2);
    assert_int_equal(l1, l2);
    assert_memory_equal(s1, s2, l1);
    assert_int_equal(m2->approx, GPM_APPROX_FITC);
    assert_true(m2->U.rows == 3 && m2->Ud.rows == 2 && GPM_AT(&m2->Ud, 1, 1) == GPM_AT(&m->Ud, 1, 1));
    char msg[256];
    assert_int_equal(gpm_model_diff_opts(m, m2, &(gpm_model_diff_opts_t){.provenance = 1, .max = 1}, msg, sizeof msg), 0);
    assert_int_not_equal(gpm_model_diff_opts(m, d, &(gpm_model_diff_opts_t){.provenance = 1, .max = 1}, msg, sizeof msg), 0);
    assert_non_null(strstr(msg, "sparse.approx"));
    /* an unknown approximation and inducing inputs of the wrong width are load errors */
    char *bad = strdup(s1), *at = strstr(bad, "approx=\"fitc\"");
    memcpy(at, "approx=\"fict\"", 13);
    gpm_model_t *b = NULL;
    assert_int_not_equal(gpm_model_parse("bad.xml", bad, l1, &b), 0);
    assert_null(b);
    free(bad);
    gpm_model_destroy(&d);
    d = make_full();
    d->approx = GPM_APPROX_DTC;
    fill_mat(&d->U, 3, 3, 80);
    fill_mat(&d->Ud, 2, 2, 90);
    gpm_str_t s = GPM_STR_INIT;
    assert_int_not_equal(gpm_model_write(d, &s), 0);
    gpm_str_free(&s);
    free(s1);
    free(s2);
    gpm_model_destroy(&m);
    gpm_model_destroy(&m2);
    gpm_model_destroy(&d);
}

/* Every stage can be written and read: sections appear exactly from their stage on. */
static void test_stages(void **state)
{
    (void)state;
    for (int st = GPM_STAGE_FIT; st < GPM_STAGE_COUNT; st++) {
        gpm_model_t *m = make_full();
        m->stage = (gpm_stage_t)st;
        if (st < GPM_STAGE_REFIT) {
            gpm_mat_destroy(&m->refit.X);
            gpm_mat_destroy(&m->refit.Y);
        }
        if (st < GPM_STAGE_GRAPH) {
            for (int p = 0; p < m->npaths; p++) {
                free(m->paths[p].nodes);
                gpm_mat_destroy(&m->paths[p].points);
            }
            m->npaths = 0;
        }
        if (st < GPM_STAGE_PROJECTED)
            for (int c = 0; c < m->ncandidates; c++) gpm_mat_destroy(&m->candidates[c].latent);
        if (st < GPM_STAGE_INTERPOLATED) {
            for (int c = 0; c < m->ncandidates; c++) {
                free(m->candidates[c].method);
                gpm_mat_destroy(&m->candidates[c].poses);
            }
            m->ncandidates = 0;
        }
        if (st < GPM_STAGE_CONSTRAINED) m->nconstraints = 0;
        if (st < GPM_STAGE_ENDPOINTS) m->nendpoints = 0;
        if (st == GPM_STAGE_FIT) { /* empty provenance strings round-trip too */
            free(m->fit.tool_version);
            m->fit.tool_version = sdup("");
            free(m->fit.command);
            m->fit.command = NULL;
        }
        size_t l1, l2;
        char *s1 = write_str(m, &l1);
        assert_true((strstr(s1, "<endpoints") != NULL) == (st >= GPM_STAGE_ENDPOINTS));
        assert_true((strstr(s1, "<refit") != NULL) == (st >= GPM_STAGE_REFIT));
        assert_true((strstr(s1, "<paths") != NULL) == (st >= GPM_STAGE_GRAPH));
        gpm_model_t *m2 = parse_str("stage.xml", s1, l1);
        assert_int_equal((int)m2->stage, st);
        char *s2 = write_str(m2, &l2);
        assert_int_equal(l1, l2);
        assert_memory_equal(s1, s2, l1);
        free(s1);
        free(s2);
        gpm_model_destroy(&m);
        gpm_model_destroy(&m2);
    }
    /* a stage that fills a section without raising the stage is refused on save */
    gpm_model_t *m = make_full();
    m->stage = GPM_STAGE_FIT;
    gpm_str_t s = GPM_STR_INIT;
    assert_int_equal(gpm_model_write(m, &s), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "raise the stage"));
    gpm_str_free(&s);
    gpm_model_destroy(&m);
}

static void test_gzip(void **state)
{
    (void)state;
    char dir[64], path[128];
    tmp_dir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/m.xml.gz", dir);
    gpm_model_t *m = make_full();
    assert_int_equal(gpm_model_save(path, m), 0);
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    unsigned char magic[2] = {0, 0};
    assert_int_equal(fread(magic, 1, 2, fp), 2);
    fclose(fp);
    assert_int_equal(magic[0], 0x1f);
    assert_int_equal(magic[1], 0x8b);
    gpm_model_t *m2 = NULL;
    assert_int_equal(gpm_model_load(path, &m2), 0);
    size_t l1, l2;
    char *s1 = write_str(m, &l1), *s2 = write_str(m2, &l2);
    assert_int_equal(l1, l2);
    assert_memory_equal(s1, s2, l1);
    free(s1);
    free(s2);
    unlink(path);
    rmdir(dir);
    gpm_model_destroy(&m);
    gpm_model_destroy(&m2);
}

static void test_diff(void **state)
{
    (void)state;
    gpm_model_t *a = make_full(), *b = make_full();
    char msg[256];
    assert_int_equal(gpm_model_diff(a, b, 0, msg, sizeof msg), 0);
    assert_string_equal(msg, "");

    GPM_AT(&b->X, 5, 1) = 0.5;
    GPM_AT(&a->X, 5, 1) = 0.5 + 1e-5;
    assert_int_equal(gpm_model_diff(a, b, 1e-6, msg, sizeof msg), 1);
    assert_non_null(strstr(msg, "X[5][1]: 0.50001 vs 0.5 (|diff| 1"));
    assert_non_null(strstr(msg, "> 1e-06 = atol 1e-06 + rtol 0 x |b|)"));
    assert_int_equal(gpm_model_diff(a, b, 1e-4, msg, sizeof msg), 0);
    /* relative: |a - b| <= atol + rtol |b|: 1e-5 > 1e-5 x 0.5, <= 1e-4 x 0.5 */
    gpm_model_diff_opts_t o;
    gpm_model_diff_opts_init(&o);
    o.rtol = 1e-5;
    assert_int_equal(gpm_model_diff_opts(a, b, &o, msg, sizeof msg), 1);
    assert_non_null(strstr(msg, "rtol 1e-05"));
    o.rtol = 1e-4;
    assert_int_equal(gpm_model_diff_opts(a, b, &o, msg, sizeof msg), 0);
    /* near zero the absolute part decides (0.0017 vs -0.0003 failed a relative-only tolerance) */
    GPM_AT(&a->X, 5, 1) = 0.0017;
    GPM_AT(&b->X, 5, 1) = -0.0003;
    o.rtol = 1;
    assert_int_equal(gpm_model_diff_opts(a, b, &o, msg, sizeof msg), 1);
    o.tol = 0.002;
    assert_int_equal(gpm_model_diff_opts(a, b, &o, msg, sizeof msg), 0);
    GPM_AT(&b->X, 5, 1) = 0.5;
    /* every difference up to max, one line each */
    GPM_AT(&a->X, 5, 1) = 0.6;
    double x60 = GPM_AT(&b->X, 6, 0);
    GPM_AT(&a->X, 6, 0) = 42;
    GPM_AT(&b->X, 6, 0) = 41;
    gpm_model_diff_opts_init(&o);
    o.max = 10;
    int nd = gpm_model_diff_opts(a, b, &o, msg, sizeof msg);
    if (nd != 2) print_message("%s\n", msg);
    assert_int_equal(nd, 2);
    assert_non_null(strstr(msg, "X[5][1]") && strstr(msg, "\nX[6][0]"));
    o.max = 1;
    assert_int_equal(gpm_model_diff_opts(a, b, &o, msg, sizeof msg), 1);
    assert_null(strchr(msg, '\n'));
    GPM_AT(&a->X, 6, 0) = GPM_AT(&b->X, 6, 0) = x60;
    GPM_AT(&a->X, 5, 1) = 0.5;
    /* the seed is provenance too */
    b->fit.seed = a->fit.seed + 2;
    assert_int_equal(gpm_model_diff(a, b, 0, msg, sizeof msg), 1);
    o.ignore_provenance = 1;
    assert_int_equal(gpm_model_diff_opts(a, b, &o, msg, sizeof msg), 0);
    b->fit.seed = a->fit.seed;

    /* provenance is ignored unless asked for */
    free(b->fit.command);
    b->fit.command = NULL;
    assert_int_equal(gpm_model_diff(a, b, 0, msg, sizeof msg), 0);
    gpm_model_diff_opts_init(&o);
    o.provenance = 1;
    assert_int_equal(gpm_model_diff_opts(a, b, &o, msg, sizeof msg), 1);
    assert_non_null(strstr(msg, "fit.command"));

    /* structure: sizes, strings, later sections */
    b->seq[1].nframes = 2;
    assert_int_equal(gpm_model_diff(a, b, 1, msg, sizeof msg), 1);
    assert_string_equal(msg, "seq[1].nframes: 3 vs 2");
    b->seq[1].nframes = 3;
    GPM_AT(&b->candidates[1].latent, 1, 0) += 1;
    assert_int_equal(gpm_model_diff(a, b, 0.5, msg, sizeof msg), 1);
    assert_non_null(strstr(msg, "candidates[1].latent[1][0]"));
    GPM_AT(&b->candidates[1].latent, 1, 0) -= 1;
    b->stage = GPM_STAGE_PRUNED;
    assert_int_equal(gpm_model_diff(a, b, 0, msg, sizeof msg), 1);
    assert_string_equal(msg, "stage: refit vs pruned");
    assert_true(gpm_model_diff(a, b, -1, msg, sizeof msg) < 0);
    gpm_model_destroy(&a);
    gpm_model_destroy(&b);
}

static void test_nan_refused(void **state)
{
    (void)state;
    gpm_model_t *m = make_full();
    GPM_AT(&m->X, 2, 0) = NAN;
    gpm_str_t s = GPM_STR_INIT;
    assert_int_equal(gpm_model_write(m, &s), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "X[2][0]"));
    gpm_str_free(&s);
    char dir[64], path[96];
    tmp_dir(dir, sizeof dir);
    snprintf(path, sizeof path, "%s/nan.xml.tmp", dir);
    assert_int_equal(gpm_model_save(path, m), GPM_EDATA);
    assert_true(access(path, F_OK) != 0); /* nothing written */
    assert_int_equal(rmdir(dir), 0);      /* and no temp file left behind */
    GPM_AT(&m->X, 2, 0) = 0;
    m->candidates[0].poses.data[1] = INFINITY;
    assert_int_equal(gpm_model_write(m, &s), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "candidates[0].poses[1][0]"));
    gpm_str_free(&s);
    gpm_model_destroy(&m);
}

/* The golden files pin the format byte for byte (tests/golden.sh --exact); REDO=1 rewrites them
 * on purpose (the change shows in review). What they hold must also read back as the model. */
static void check_golden(const char *golden, gpm_model_t *m)
{
    size_t l;
    char *s = write_str(m, &l);
    fx_golden(golden, s, l, 1, 0);
    gpm_model_t *m2 = NULL;
    assert_int_equal(gpm_model_load(golden, &m2), 0);
    char msg[128];
    assert_int_equal(gpm_model_diff(m, m2, 0, msg, sizeof msg), 0);
    free(s);
    gpm_model_destroy(&m2);
}

static void test_golden(void **state)
{
    (void)state;
    gpm_model_t *m = make_small();
    check_golden("tests/data/model/small.xml", m);
    gpm_model_t *m2 = NULL;
    assert_int_equal(gpm_model_load("tests/data/model/small.xml", &m2), 0);
    assert_null(m2->skel);
    assert_int_equal(m2->Y.rows, 0);
    assert_int_equal(m2->layout.nfull, 0);
    assert_null(m2->fit.command);
    gpm_model_destroy(&m2);
    gpm_model_destroy(&m);
    m = make_full();
    check_golden("tests/data/model/full.xml", m);
    gpm_model_destroy(&m);
}

typedef struct {
    const char *file;
    long line;          /* expected ":line:" in the message, 0 = any line */
    const char *needle; /* expected substring */
} bad_case_t;

static const bad_case_t bad_cases[] = {
    {"model-truncated.xml", 0, "model-truncated.xml:"},
    {"model-not-xml.xml", 1, "not a gpmgm model file"},
    {"model-wrong-root.xml", 2, "not a gpmgm model file: expected root element <gpmgm-model>, found <gpm-model>"},
    {"model-wrong-version.xml", 2, "unsupported gpmgm-model version '3'"},
    {"model-missing-x.xml", 9, "Expected is one of ( Y, X )"},
    {"model-unknown-element.xml", 9, "colour"},
    {"model-text-number.xml", 11, "abc"},
    {"model-row-count.xml", 9, "X: declares 4 rows, found 3"},
    {"model-col-count.xml", 12, "X row 3: expected 2 values, found 3"},
    {"model-nan.xml", 10, "expected a finite number, found 'NaN'"},
    {"model-stage.xml", 2, "stage 'endpoints' needs a <endpoints> section"},
    {"model-doctype.xml", 1, "DOCTYPE"},
    {"model-huge.xml", 9, "more than the file holds"},
};

static void test_bad_corpus(void **state)
{
    (void)state;
    char path[256], want[32];
    for (size_t k = 0; k < sizeof bad_cases / sizeof bad_cases[0]; k++) {
        const bad_case_t *c = &bad_cases[k];
        snprintf(path, sizeof path, "tests/data/bad/%s", c->file);
        gpm_model_t *m = (gpm_model_t *)1;
        gpm_error_clear();
        int rc = gpm_model_load(path, &m);
        const char *msg = gpm_last_error();
        printf("  %s -> %s\n", c->file, msg);
        assert_int_equal(rc, GPM_EDATA);
        assert_null(m);
        assert_non_null(strstr(msg, path));
        assert_non_null(strstr(msg, c->needle));
        if (c->line) {
            snprintf(want, sizeof want, ":%ld:", c->line);
            assert_non_null(strstr(msg, want));
        } else {
            const char *p = strstr(msg, path) + strlen(path);
            long line = 0;
            assert_int_equal(sscanf(p, ":%ld:", &line), 1);
            assert_true(line > 0);
        }
    }
}

/* A NaN in memory cannot reach a file; one typed into a file is refused with its line. */
static void test_load_missing(void **state)
{
    (void)state;
    gpm_model_t *m = NULL;
    assert_int_equal(gpm_model_load("/nonexistent/m.xml", &m), GPM_EIO);
    assert_null(m);
    assert_non_null(strstr(gpm_last_error(), "/nonexistent/m.xml"));
}

/* Past libxml2's 16-bit line counter (65535) messages still name the right line; timing of a
 * model of fit size is printed for the record. */
static void test_large(void **state)
{
    (void)state;
    gpm_model_t *m = make_small();
    int N = 70000;
    gpm_mat_destroy(&m->X);
    fill_mat(&m->X, N, 2, 3);
    m->seq[0].nframes = N;
    double t0 = gpm_wall_seconds();
    size_t l;
    char *s = write_str(m, &l);
    double t1 = gpm_wall_seconds();
    gpm_model_t *m2 = parse_str("large.xml", s, l);
    double t2 = gpm_wall_seconds();
    printf("  %d x 2 model, %zu bytes: write %.3f s, load+check %.3f s\n", N, l, t1 - t0, t2 - t1);
    char msg[128];
    assert_int_equal(gpm_model_diff(m, m2, 0, msg, sizeof msg), 0);
    gpm_model_destroy(&m2);

    /* break the row of X index 69000: the file line is 9 (<X>) + 1 + 69000 */
    long want_line = 9 + 1 + 69000, line = 1;
    char *p = s;
    while (line < want_line) {
        p = strchr(p, '\n');
        assert_non_null(p);
        p++;
        line++;
    }
    char *q = strstr(p, "<r>");
    assert_true(q == p + 4);
    q[2] = '&'; /* "<r&": not well-formed on that very line */
    gpm_model_t *m3 = NULL;
    assert_int_equal(gpm_model_parse("large.xml", s, l, &m3), GPM_EDATA);
    printf("  %s\n", gpm_last_error());
    char want[48];
    snprintf(want, sizeof want, "large.xml:%ld:", want_line);
    assert_non_null(strstr(gpm_last_error(), want));
    q[2] = '>';
    /* and an error found by the reader (value count), not the parser: "<r>7 a b</r>" */
    char *r = strstr(p, "<r>");
    assert_non_null(r);
    gpm_str_t t = GPM_STR_INIT;
    assert_int_equal(gpm_str_putsn(&t, s, (size_t)(r + 3 - s)), 0);
    assert_int_equal(gpm_str_puts(&t, "7 "), 0);
    assert_int_equal(gpm_str_puts(&t, r + 3), 0);
    assert_int_equal(gpm_model_parse("large.xml", t.s, t.l, &m3), GPM_EDATA);
    printf("  %s\n", gpm_last_error());
    assert_non_null(strstr(gpm_last_error(), want));
    assert_non_null(strstr(gpm_last_error(), "X row 69001: expected 2 values, found 3"));
    gpm_str_free(&t);
    free(s);
    gpm_model_destroy(&m);
}

static int run_diff(int n, const char *a0, const char *a1, const char *a2, const char *a3, const char *a4)
{
    char *argv[] = {"diff", (char *)a0, (char *)a1, (char *)a2, (char *)a3, (char *)a4, NULL};
    fflush(stdout);
    return gpm_cmd_diff(n + 1, argv);
}

/* gpmgm diff: 0 equal, 1 different, 2 usage or unreadable; plain and .gz compare equal. */
static void test_cmd_diff(void **state)
{
    (void)state;
    char dir[64], pa[96], pb[96], pz[96];
    tmp_dir(dir, sizeof dir);
    snprintf(pa, sizeof pa, "%s/a.xml.tmp", dir);
    snprintf(pb, sizeof pb, "%s/b.xml.tmp", dir);
    snprintf(pz, sizeof pz, "%s/a.xml.gz", dir);
    gpm_model_t *m = make_full();
    assert_int_equal(gpm_model_save(pa, m), 0);
    assert_int_equal(gpm_model_save(pz, m), 0);
    GPM_AT(&m->refit.X, 3, 1) += 1e-3;
    free(m->fit.command);
    m->fit.command = sdup("another command line");
    assert_int_equal(gpm_model_save(pb, m), 0);

    assert_int_equal(run_diff(2, pa, pz, NULL, NULL, NULL), 0);
    assert_int_equal(run_diff(2, pa, pb, NULL, NULL, NULL), 1);
    assert_int_equal(run_diff(4, "--tol", "0.01", pa, pb, NULL), 0);
    assert_int_equal(run_diff(5, "--tol", "0.01", "--provenance", pa, pb), 1);
    assert_int_equal(run_diff(5, "-q", "--rtol", "1e-9", "--provenance", pa), 2); /* one file only */
    assert_int_equal(run_diff(4, "--tol", "-1", pa, pa, NULL), 2);
    assert_int_equal(run_diff(2, pa, "/nonexistent/b.xml", NULL, NULL, NULL), 2);
    assert_int_equal(run_diff(2, "tests/data/bad/model-nan.xml", pa, NULL, NULL, NULL), 2);
    assert_int_equal(run_diff(1, "--help", NULL, NULL, NULL, NULL), 0);
    unlink(pa);
    unlink(pb);
    unlink(pz);
    assert_int_equal(rmdir(dir), 0);
    gpm_model_destroy(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip_full),
        cmocka_unit_test(test_roundtrip_sparse),
        cmocka_unit_test(test_version),
        cmocka_unit_test(test_stages),
        cmocka_unit_test(test_gzip),
        cmocka_unit_test(test_diff),
        cmocka_unit_test(test_nan_refused),
        cmocka_unit_test(test_golden),
        cmocka_unit_test(test_bad_corpus),
        cmocka_unit_test(test_load_missing),
        cmocka_unit_test(test_large),
        cmocka_unit_test(test_cmd_diff),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
