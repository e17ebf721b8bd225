/* test_eval.c: quality figures of kept transitions on constructed models whose answers we know. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "commands.h"
#include "eval.h"
#include "export.h"
#include "feature.h"
#include "fileio.h"
#include "fixture.h"
#include "model.h"
#include "pipeline.h"
#include "synth.h"

/* ---- fixture: two sequences cut from one synth walk, plus one hand-made transition ------------ */

/* Frames first..first+n-1 of c as a clip of their own. */
static gpm_clip_t *cut(const gpm_clip_t *c, int first, int n)
{
    gpm_clip_t *o = gpm_clip_init(gpm_skeleton_dup(c->skel), n, c->frame_time);
    assert_non_null(o);
    memcpy(o->data, c->data + (size_t)first * c->skel->nchan, (size_t)n * c->skel->nchan * sizeof(double));
    return o;
}

static gpm_clip_t *synth(gpm_synth_action_t a, unsigned long seed)
{
    gpm_synth_opts_t so;
    gpm_clip_t *c = NULL;
    gpm_synth_opts_init(&so);
    so.action = a;
    so.seed = seed;
    assert_int_equal(gpm_synth_clip(&so, &c), 0);
    return c;
}

/* A stage-FIT model on clips a and b (labels la, lb): layout, Y, a simple periodic latent X. */
static gpm_model_t *base_model(const gpm_clip_t *a, const gpm_clip_t *b, const char *la, const char *lb)
{
    const gpm_clip_t *clips[2] = {a, b};
    gpm_model_t *m = gpm_model_init();
    gpm_mat_t R[2] = {GPM_MAT_INIT, GPM_MAT_INIT};
    assert_non_null(m);
    assert_int_equal(gpm_layout_build(clips, 2, 1e-6, &m->layout), 0);
    m->skel = gpm_skeleton_dup(a->skel);
    m->nseq = 2;
    m->seq = calloc(2, sizeof *m->seq);
    int N = 0;
    for (int s = 0; s < 2; s++) {
        assert_int_equal(gpm_feature_encode(&m->layout, clips[s], &R[s], &m->seq[s].origin), 0);
        m->seq[s].action = strdup(s ? lb : la);
        m->seq[s].start = N;
        m->seq[s].nframes = R[s].rows;
        N += R[s].rows;
    }
    int D = m->layout.ndims;
    assert_int_equal(gpm_mat_init(&m->Y, N, D), 0);
    assert_int_equal(gpm_mat_init(&m->X, N, 3), 0);
    for (int s = 0; s < 2; s++)
        for (int r = 0; r < R[s].rows; r++) {
            int g = m->seq[s].start + r;
            for (int d = 0; d < D; d++) GPM_AT(&m->Y, g, d) = GPM_AT(&R[s], r, d);
            double ph = 2 * M_PI * r / 30.0;
            GPM_AT(&m->X, g, 0) = cos(ph) * (1 + s);
            GPM_AT(&m->X, g, 1) = sin(ph) * (1 + s);
            GPM_AT(&m->X, g, 2) = s ? 1.0 : -1.0;
        }
    gpm_mat_destroy(&R[0]);
    gpm_mat_destroy(&R[1]);
    m->D = D;
    m->W = calloc((size_t)D, sizeof(double));
    for (int d = 0; d < D; d++) m->W[d] = 1;
    m->theta[0] = 1, m->theta[1] = 1, m->theta[2] = 100;
    m->thetad[0] = 0.1, m->thetad[1] = 1, m->thetad[2] = 1, m->thetad[3] = 100;
    m->lambda = 1;
    return m;
}

/* Add one candidate (poses: L x D, latent interpolated between the rows the path joins) and one
 * kept path: sample rows pre[0..npre), the candidate, sample rows post[0..npost). Stage PRUNED. */
static void add_transition(gpm_model_t *m, const gpm_mat_t *poses, const int *pre, int npre, const int *post, int npost,
                           int blend_row)
{
    int L = poses->rows, N = m->X.rows;
    m->nendpoints = 1;
    m->endpoints = calloc(1, sizeof *m->endpoints);
    /* The candidate "blends" rows blend_row.. of sequence 1 with themselves (interpolate.h's frame
     * rule with da = 0, db = 0), i.e. it copies them; foot contact labels follow from that. */
    m->endpoints[0] = (gpm_model_endpoint_t){1, blend_row, 1, blend_row + L - 1, 1.0};
    m->ncandidates = 1;
    m->candidates = calloc(1, sizeof *m->candidates);
    gpm_model_candidate_t *C = &m->candidates[0];
    C->endpoint = 0;
    C->length = L;
    C->method = strdup("test");
    assert_int_equal(gpm_mat_dup(&C->poses, poses), 0);
    assert_int_equal(gpm_mat_init(&C->latent, L, 3), 0);
    for (int k = 0; k < L; k++)
        for (int d = 0; d < 3; d++) {
            double t = (k + 1.0) / (L + 1.0);
            GPM_AT(&C->latent, k, d) = (1 - t) * GPM_AT(&m->X, pre[npre - 1], d) + t * GPM_AT(&m->X, post[0], d);
        }
    m->npaths = 1;
    m->paths = calloc(1, sizeof *m->paths);
    gpm_model_path_t *P = &m->paths[0];
    P->from = 0;
    P->to = 1;
    P->nnodes = npre + L + npost;
    P->nodes = calloc((size_t)P->nnodes, sizeof(int));
    int k = 0;
    for (int i = 0; i < npre; i++) P->nodes[k++] = pre[i];
    for (int i = 0; i < L; i++) P->nodes[k++] = N + i;
    for (int i = 0; i < npost; i++) P->nodes[k++] = post[i];
    m->stage = GPM_STAGE_PRUNED;
    assert_int_equal(gpm_model_check(m), 0);
}

/* Candidate poses = rows of Y. */
static void rows_of(const gpm_model_t *m, const int *rows, int n, gpm_mat_t *out)
{
    assert_int_equal(gpm_mat_init(out, n, m->Y.cols), 0);
    for (int k = 0; k < n; k++)
        for (int d = 0; d < m->Y.cols; d++) GPM_AT(out, k, d) = GPM_AT(&m->Y, rows[k], d);
}

static void range(int *v, int first, int n)
{
    for (int k = 0; k < n; k++) v[k] = first + k;
}

/* Channel `ch` of joint `name` in frame t. */
static double *chan(gpm_clip_t *c, int t, const char *name, gpm_chan_t ch)
{
    int j = gpm_skeleton_find(c->skel, name);
    assert_true(j >= 0);
    const gpm_joint_t *J = &c->skel->joints[j];
    for (int k = 0; k < J->nchan; k++)
        if (J->chan[k] == ch) return c->data + (size_t)t * c->skel->nchan + J->chan0 + k;
    fail_msg("joint %s has no channel %d", name, (int)ch);
    return NULL;
}

/* Marching in place on the synth skeleton: each leg lifts during half a cycle and stands still
 * (straight, at its lowest) during the other half, so a foot is planted half of the time; the
 * pelvis sways 1 cm sideways and drifts a little forward, so planted feet move slowly. (The synth
 * walk itself never plants a foot: its feet are lowest when they swing fastest.) */
static gpm_clip_t *march(int n)
{
    gpm_skeleton_t *sk = gpm_synth_skeleton();
    assert_non_null(sk);
    gpm_clip_t *c = gpm_clip_init(sk, n, 1.0 / 30);
    assert_non_null(c);
    double w = 2 * M_PI / 30;
    for (int t = 0; t < n; t++) {
        gpm_skeleton_rest_frame(c->skel, c->data + (size_t)t * c->skel->nchan);
        double l = fmax(0, sin(w * t)), r = fmax(0, -sin(w * t));
        *chan(c, t, "LeftUpLeg", GPM_CH_XROT) = -0.9 * l * l * (1 + 0.05 * sin(0.37 * t));
        *chan(c, t, "LeftLeg", GPM_CH_XROT) = 1.4 * l * l;
        *chan(c, t, "RightUpLeg", GPM_CH_XROT) = -0.9 * r * r * (1 + 0.05 * sin(0.41 * t));
        *chan(c, t, "RightLeg", GPM_CH_XROT) = 1.4 * r * r;
        *chan(c, t, "LeftArm", GPM_CH_ZROT) = -1.2 + 0.3 * sin(w * t);
        /* not quite periodic, so that no frame repeats another exactly */
        *chan(c, t, "LeftArm", GPM_CH_XROT) = 0.4 * cos(w * t) * (1 + 0.1 * sin(0.29 * t));
        *chan(c, t, "LeftArm", GPM_CH_YROT) = 0.3 * sin(2 * w * t) * (1 + 0.1 * cos(0.23 * t));
        *chan(c, t, "RightArm", GPM_CH_ZROT) = 1.2 + 0.3 * sin(w * t);
        *chan(c, t, "Spine", GPM_CH_YROT) = 0.1 * sin(w * t);
        *chan(c, t, "Hips", GPM_CH_XPOS) += sin(w * t);
        *chan(c, t, "Hips", GPM_CH_ZPOS) += 0.02 * t + 0.2 * sin(0.5 * w * t);
    }
    return c;
}

/* Clip c split in two sequences la (frames 0..59) and lb (60..119): a transition made of lb's own
 * first frames continues the motion exactly. */
static gpm_model_t *split_clip(gpm_clip_t *c, const char *la, const char *lb)
{
    assert_true(c->nframes >= 120);
    gpm_clip_t *a = cut(c, 0, 60), *b = cut(c, 60, 60);
    gpm_model_t *m = base_model(a, b, la, lb);
    gpm_clip_destroy(c);
    gpm_clip_destroy(a);
    gpm_clip_destroy(b);
    return m;
}

static gpm_model_t *split_walk(void) { return split_clip(synth(GPM_SYNTH_WALK, 1), "walk", "walk2"); }

/* The smooth transition: rows 50..59 of the first sequence, copies of the second's rows 0..9,
 * then its rows 10..15. */
static gpm_model_t *smooth_on(gpm_model_t *m, void (*edit)(gpm_model_t *, gpm_mat_t *))
{
    int pre[10], mid[10], post[6];
    range(pre, 50, 10);
    range(mid, 60, 10);
    range(post, 70, 6);
    gpm_mat_t P;
    rows_of(m, mid, 10, &P);
    if (edit) edit(m, &P);
    add_transition(m, &P, pre, 10, post, 6, 0);
    gpm_mat_destroy(&P);
    return m;
}

static gpm_model_t *smooth_model(void (*edit)(gpm_model_t *, gpm_mat_t *)) { return smooth_on(split_walk(), edit); }

static gpm_eval_t *run(const gpm_model_t *m)
{
    gpm_eval_t *e = NULL;
    int rc = gpm_eval_run(m, NULL, &e);
    if (rc < 0) fprintf(stderr, "eval: %s\n", gpm_last_error());
    assert_int_equal(rc, 0);
    assert_non_null(e);
    return e;
}

/* Kept column of a full-layout dim named name, or -1. */
static int column(const gpm_model_t *m, const char *name)
{
    for (int k = 0; k < m->layout.ndims; k++) {
        char buf[256];
        assert_int_equal(gpm_layout_dim_name(&m->layout, m->skel, m->layout.keep[k], buf, sizeof buf), 0);
        if (strcmp(buf, name) == 0) return k;
    }
    return -1;
}

/* ---- tests -------------------------------------------------------------------------------- */

static void test_plaus_heldout_copies_is_one(void **state)
{
    (void)state;
    /* The transition frames are exactly the held-out frames: the ratio must be 1. */
    gpm_model_t *m = split_walk();
    int held[12], nh = 0;
    for (int s = 0; s < 2; s++)
        for (int k = 9; k < m->seq[s].nframes; k += 10) held[nh++] = m->seq[s].start + k;
    assert_int_equal(nh, 12);
    int pre[2] = {48, 49}, post[2] = {100, 101};
    gpm_mat_t P;
    rows_of(m, held, nh, &P);
    add_transition(m, &P, pre, 2, post, 2, 0);
    gpm_eval_t *e = run(m);
    printf("held-out copies: plaus_all %.6f 3dof %.6f 1dof %.6f over %d joints\n", e->plaus_all, e->plaus_3dof,
           e->plaus_1dof, e->njoints);
    assert_true(e->njoints >= 10);
    assert_true(fabs(e->plaus_all - 1) < 1e-9);
    for (int i = 0; i < e->njoints; i++) {
        assert_int_equal(e->joints[i].ntrans, 12);
        assert_int_equal(e->joints[i].nheld, 12);
        if (!isnan(e->joints[i].ratio)) assert_true(fabs(e->joints[i].ratio - 1) < 1e-9);
        /* held-out scores lie in (e^-1, 1] */
        if (!isnan(e->joints[i].held_mean)) assert_true(e->joints[i].held_mean > exp(-1) && e->joints[i].held_mean <= 1);
    }
    gpm_eval_destroy(e);
    gpm_mat_destroy(&P);
    gpm_model_destroy(&m);
}

static void test_plaus_training_copies_near_one(void **state)
{
    (void)state;
    gpm_model_t *m = smooth_model(NULL);
    gpm_eval_t *e = run(m);
    printf("training copies: plaus_all %.4f 3dof %.4f 1dof %.4f seam_vel %.3f seam_acc %.3f inner_vel %.3f\n",
           e->plaus_all, e->plaus_3dof, e->plaus_1dof, e->seam_vel_ratio, e->seam_acc_ratio, e->inner_vel_ratio);
    /* Copies of training frames score at least as well as held-out frames, and not by much more. */
    /* Copies of training frames score ~1 (posterior variance ~ the noise), held-out frames less:
     * the ratio is 1 / (held-out mean score), at least 1 and below e. */
    assert_true(e->plaus_all >= 0.99 && e->plaus_all < exp(1));
    for (int i = 0; i < e->njoints; i++)
        if (!isnan(e->joints[i].trans_mean)) assert_true(e->joints[i].trans_mean > 0.9);
    assert_int_equal(e->npaths, 1);
    assert_int_equal(e->paths[0].ntrans, 10);
    assert_int_equal(e->paths[0].nnodes, 26);
    assert_int_equal(e->min_len, 26);
    assert_int_equal(e->max_len, 26);
    assert_true(fabs(e->mean_len - 26) < 1e-12);
    /* The synth skeleton has 3-dof hips and shoulders and 1-dof knees. */
    int n3 = 0, n1 = 0;
    for (int i = 0; i < e->njoints; i++) {
        const char *name = m->skel->joints[e->joints[i].joint].name;
        printf(" %s:%d", name, e->joints[i].dof);
        /* BVH: rotation channels that vary. The synth knees are hinges, the spine bends and twists. */
        if (strcmp(name, "LeftLeg") == 0 || strcmp(name, "RightLeg") == 0) assert_int_equal(e->joints[i].dof, 1);
        if (strcmp(name, "Spine") == 0) assert_int_equal(e->joints[i].dof, 2);
        n3 += e->joints[i].dof == 3;
        n1 += e->joints[i].dof == 1;
    }
    printf("\ndof groups: %d 3-dof, %d 1-dof joints\n", n3, n1);
    assert_true(n1 > 0);
    assert_false(isnan(e->plaus_1dof));
    /* A transition that continues the clip exactly: seams like any source step. */
    assert_int_equal(e->paths[0].nseams, 2);
    assert_true(e->seam_vel_ratio <= 1.5);
    assert_true(e->seam_acc_ratio <= 1.5);
    assert_int_equal(e->smooth_fail, 0);
    assert_int_equal(e->paths[0].smooth_ok, 1);
    gpm_eval_destroy(e);
    gpm_model_destroy(&m);
}

/* Rotate every joint's exp map far from anything in the training set: each rotation dim moves by
 * at least 0.6 rad and by 0.3 rad more than its range over the training rows (the synth knee
 * sweeps about 1 rad, so a fixed shift would land inside its range). */
static void push_far(gpm_model_t *m, gpm_mat_t *P)
{
    int n = 0;
    for (int k = 0; k < m->layout.ndims; k++) {
        char buf[256];
        assert_int_equal(gpm_layout_dim_name(&m->layout, m->skel, m->layout.keep[k], buf, sizeof buf), 0);
        size_t l = strlen(buf);
        if (l > 3 && buf[l - 3] == '.' && buf[l - 2] == 'r') {
            double lo = INFINITY, hi = -INFINITY;
            for (int r = 0; r < m->Y.rows; r++) {
                lo = fmin(lo, GPM_AT(&m->Y, r, k));
                hi = fmax(hi, GPM_AT(&m->Y, r, k));
            }
            double shift = fmax(0.6, hi - lo + 0.3);
            for (int r = 0; r < P->rows; r++) GPM_AT(P, r, k) += shift;
            n++;
        }
    }
    assert_true(n > 20);
}

static void test_plaus_far_rotations_low(void **state)
{
    (void)state;
    gpm_model_t *near = smooth_model(NULL), *far = smooth_model(push_far);
    gpm_eval_t *en = run(near), *ef = run(far);
    printf("far rotations: plaus_all %.4f (near %.4f), 3dof %.4f, 1dof %.4f\n", ef->plaus_all, en->plaus_all,
           ef->plaus_3dof, ef->plaus_1dof);
    assert_true(ef->plaus_all < 0.7);
    assert_true(ef->plaus_all < en->plaus_all - 0.3);
    for (int i = 0; i < ef->njoints; i++)
        if (!isnan(ef->joints[i].ratio)) assert_true(ef->joints[i].ratio < 0.8);
    /* scores never fall below e^-1 of the held-out mean's scale */
    assert_true(ef->plaus_all > exp(-1) * 0.99);
    gpm_eval_destroy(en);
    gpm_eval_destroy(ef);
    gpm_model_destroy(&near);
    gpm_model_destroy(&far);
}

static void test_seam_jump_fails(void **state)
{
    (void)state;
    gpm_model_t *m = split_walk();
    /* Continue into walk2 at the row least like walk2 row 9: a jump at the closing seam. */
    int best = -1;
    double bestd = -1;
    for (int r = 25; r < 50; r++) {
        double d = 0;
        for (int c = 0; c < m->Y.cols; c++) {
            double x = GPM_AT(&m->Y, 69, c) - GPM_AT(&m->Y, 60 + r, c);
            d += x * x;
        }
        if (d > bestd) {
            bestd = d;
            best = r;
        }
    }
    int pre[10], mid[10], post[6];
    range(pre, 50, 10);
    range(mid, 60, 10);
    range(post, 60 + best, 6);
    gpm_mat_t P;
    rows_of(m, mid, 10, &P);
    add_transition(m, &P, pre, 10, post, 6, 0);
    gpm_eval_t *e = run(m);
    printf("seam jump to walk2 row %d: seam_vel %.3f seam_acc %.3f inner_vel %.3f, fails %d\n", best,
           e->seam_vel_ratio, e->seam_acc_ratio, e->inner_vel_ratio, e->smooth_fail);
    assert_true(e->seam_vel_ratio > 1.5);
    assert_int_equal(e->smooth_fail, 1);
    assert_int_equal(e->paths[0].smooth_ok, 0);
    /* inside the path the motion is the source's own */
    assert_true(e->inner_vel_ratio <= 1.5);
    gpm_eval_destroy(e);
    gpm_mat_destroy(&P);
    gpm_model_destroy(&m);
}

/* Move the body forward faster during the transition while the legs keep their gait: planted
 * feet slide. */
static void slide(gpm_model_t *m, gpm_mat_t *P)
{
    int c = column(m, "traj.vfwd");
    assert_true(c >= 0);
    for (int r = 0; r < P->rows; r++) GPM_AT(P, r, c) += 6.0;
}

static void test_foot_sliding(void **state)
{
    (void)state;
    gpm_model_t *ok = smooth_on(split_clip(march(120), "march", "march2"), NULL);
    gpm_model_t *sl = smooth_on(split_clip(march(120), "march", "march2"), slide);
    gpm_eval_t *eo = run(ok), *es = run(sl);
    printf("foot sliding: source contact speed %.4f, clean seams %.4f (ratio %.3f, %d steps), sliding seams %.4f "
           "(ratio %.3f, %d steps)\n", eo->source_contact_speed, eo->seam_contact_speed, eo->foot_slide_ratio,
           eo->paths[0].foot_steps, es->seam_contact_speed, es->foot_slide_ratio, es->paths[0].foot_steps);
    assert_int_equal(eo->nfeet, 2);
    assert_string_equal(ok->skel->joints[eo->feet[0]].name, "LeftFoot");
    assert_false(isnan(eo->foot_slide_ratio));
    assert_false(isnan(es->foot_slide_ratio));
    assert_true(eo->source_contact_speed > 0);
    /* a clean transition plants its feet like the source; the sliding one moves them ~6 cm/frame */
    assert_true(eo->foot_slide_ratio < 2);
    assert_true(es->foot_slide_ratio > 5 * eo->foot_slide_ratio);
    assert_true(es->seam_contact_speed > 3);
    /* the marching left shoulder moves in three axes, the right one in one, knees are hinges */
    for (int i = 0; i < eo->njoints; i++) {
        const char *name = ok->skel->joints[eo->joints[i].joint].name;
        if (strcmp(name, "LeftArm") == 0) assert_int_equal(eo->joints[i].dof, 3);
        if (strcmp(name, "RightArm") == 0 || strcmp(name, "LeftLeg") == 0) assert_int_equal(eo->joints[i].dof, 1);
    }
    assert_false(isnan(eo->plaus_3dof));
    assert_false(isnan(eo->plaus_1dof));
    /* sliding does not change joint rotations: plausibility is unaffected */
    assert_true(fabs(es->plaus_all - eo->plaus_all) < 1e-12);
    gpm_eval_destroy(eo);
    gpm_eval_destroy(es);
    gpm_model_destroy(&ok);
    gpm_model_destroy(&sl);
    /* the synth walk plants its feet: contact is found in the source clips, the planted feet move
     * well under 1 cm per frame, and a transition that copies the clip slides no more than it */
    gpm_model_t *w = smooth_model(NULL);
    gpm_eval_t *ew = run(w);
    printf("synth walk: source contact speed %.4f, seams %.4f (ratio %.3f, %d steps)\n", ew->source_contact_speed,
           ew->seam_contact_speed, ew->foot_slide_ratio, ew->paths[0].foot_steps);
    assert_true(isfinite(ew->source_contact_speed));
    assert_true(ew->source_contact_speed > 0 && ew->source_contact_speed < 0.5);
    assert_true(isfinite(ew->foot_slide_ratio));
    assert_true(ew->foot_slide_ratio < 2);
    gpm_eval_destroy(ew);
    gpm_model_destroy(&w);
}

/* Parse the machine-readable line back. */
static void test_line_parses(void **state)
{
    (void)state;
    static const char *keys[] = {"plaus_all", "plaus_3dof", "plaus_1dof", "seam_vel_ratio", "seam_acc_ratio",
                                 "inner_vel_ratio", "inner_acc_ratio", "smooth_fail", "foot_slide_ratio", "paths",
                                 "mean_len", "min_len", "max_len"};
    gpm_model_t *m = smooth_on(split_clip(march(120), "march", "march2"), NULL);
    gpm_eval_t *e = run(m);
    gpm_str_t s = GPM_STR_INIT, rep = GPM_STR_INIT;
    assert_int_equal(gpm_eval_line(e, &s), 0);
    assert_int_equal(gpm_eval_report(e, m, &rep), 0);
    /* the report ends with the same line */
    assert_true(rep.l > s.l);
    assert_memory_equal(rep.s + rep.l - s.l, s.s, s.l);
    assert_true(rep.s[rep.l - s.l - 1] == '\n');
    assert_true(strncmp(s.s, "eval\t", 5) == 0);
    assert_true(s.s[s.l - 1] == '\n');
    int nl = 0;
    for (size_t i = 0; i < s.l; i++) nl += s.s[i] == '\n';
    assert_int_equal(nl, 1);
    char *line = strdup(s.s), *save = NULL;
    line[strlen(line) - 1] = 0;
    char *tok = strtok_r(line, "\t", &save);
    assert_string_equal(tok, "eval");
    double vals[13];
    for (int k = 0; k < 13; k++) {
        tok = strtok_r(NULL, "\t", &save);
        assert_non_null(tok);
        char *eq = strchr(tok, '=');
        assert_non_null(eq);
        *eq = 0;
        assert_string_equal(tok, keys[k]);
        char *end;
        vals[k] = strtod(eq + 1, &end);
        assert_true(*end == 0 && end > eq + 1);
    }
    assert_null(strtok_r(NULL, "\t", &save));
    assert_true(fabs(vals[0] - e->plaus_all) < 1e-4);
    assert_true(fabs(vals[3] - e->seam_vel_ratio) < 1e-4);
    assert_true(fabs(vals[8] - e->foot_slide_ratio) < 1e-4);
    assert_int_equal((int)vals[9], 1);
    assert_int_equal((int)vals[11], 26);
    printf("%s", s.s);
    free(line);
    gpm_str_free(&s);
    gpm_str_free(&rep);
    gpm_eval_destroy(e);
    gpm_model_destroy(&m);
}

/* The same transition after REFIT (nodes renumbered into refit.Y) gives the same figures. */
static void test_refit_matches(void **state)
{
    (void)state;
    gpm_model_t *m = smooth_model(NULL);
    gpm_eval_t *e0 = run(m);
    int N = m->Y.rows, L = m->candidates[0].length, D = m->D;
    gpm_model_refit_t *R = &m->refit;
    R->nbase = N;
    assert_int_equal(gpm_mat_init(&R->Y, N + L, D), 0);
    assert_int_equal(gpm_mat_init(&R->X, N + L, 3), 0);
    for (int r = 0; r < N + L; r++) {
        for (int d = 0; d < D; d++) GPM_AT(&R->Y, r, d) = r < N ? GPM_AT(&m->Y, r, d) : GPM_AT(&m->candidates[0].poses, r - N, d);
        for (int d = 0; d < 3; d++) GPM_AT(&R->X, r, d) = r < N ? GPM_AT(&m->X, r, d) : GPM_AT(&m->candidates[0].latent, r - N, d);
    }
    R->W = calloc((size_t)D, sizeof(double));
    for (int d = 0; d < D; d++) R->W[d] = 1;
    memcpy(R->theta, m->theta, sizeof R->theta);
    memcpy(R->thetad, m->thetad, sizeof R->thetad);
    R->lambda = 1;
    m->stage = GPM_STAGE_REFIT;
    assert_int_equal(gpm_model_check(m), 0);
    gpm_eval_t *e1 = run(m);
    assert_true(fabs(e1->plaus_all - e0->plaus_all) < 1e-12);
    assert_true(fabs(e1->seam_vel_ratio - e0->seam_vel_ratio) < 1e-12);
    assert_true(isnan(e0->foot_slide_ratio) ? isnan(e1->foot_slide_ratio) : fabs(e1->foot_slide_ratio - e0->foot_slide_ratio) < 1e-12);
    assert_int_equal(e1->paths[0].nseams, e0->paths[0].nseams);
    assert_int_equal(e1->paths[0].ntrans, 10);
    int seg, row;
    assert_int_equal(gpm_eval_node(m, N + 3, NULL, NULL, &seg, &row), 0);
    assert_int_equal(seg, m->nseq + m->ncandidates);
    assert_int_equal(row, 3);
    assert_int_equal(gpm_eval_node(m, N + L, NULL, NULL, &seg, &row), GPM_EDATA);
    gpm_eval_destroy(e0);
    gpm_eval_destroy(e1);
    gpm_model_destroy(&m);
}

/* After a real refit (refit.c), the foot labels of the path's frames still come from the candidate
 * the path runs through, also when another candidate, listed first, holds each of its poses (here
 * in reverse order, blending other frames): the figures are those of the pruned model, whose node
 * ids name the candidate. (Matching each refit row's pose alone took the decoy's labels.) */
static void test_refit_shared_poses(void **state)
{
    (void)state;
    /* the sliding march: its seams' contact figure depends on which foot is labelled planted; the
     * decoy blends frames half a march cycle (15 frames) on, where the other foot is */
    gpm_model_t *m = smooth_on(split_clip(march(120), "march", "march2"), slide);
    const int N = m->X.rows, L = m->candidates[0].length, D = m->D;
    gpm_model_endpoint_t *ep = realloc(m->endpoints, 2 * sizeof *ep);
    assert_non_null(ep);
    m->endpoints = ep;
    m->endpoints[1] = (gpm_model_endpoint_t){1, 15, 1, 15 + L - 1, 1.0};
    m->nendpoints = 2;
    gpm_model_candidate_t *cs = realloc(m->candidates, 2 * sizeof *cs);
    assert_non_null(cs);
    m->candidates = cs;
    cs[1] = cs[0];
    gpm_model_candidate_t *Dc = &cs[0];
    memset(Dc, 0, sizeof *Dc);
    Dc->endpoint = 1;
    Dc->length = L;
    Dc->method = strdup("decoy");
    assert_int_equal(gpm_mat_init(&Dc->poses, L, D), 0);
    assert_int_equal(gpm_mat_init(&Dc->latent, L, 3), 0);
    for (int k = 0; k < L; k++) {
        for (int d = 0; d < D; d++) GPM_AT(&Dc->poses, k, d) = GPM_AT(&cs[1].poses, L - 1 - k, d);
        for (int d = 0; d < 3; d++) GPM_AT(&Dc->latent, k, d) = GPM_AT(&cs[1].latent, L - 1 - k, d);
    }
    m->ncandidates = 2;
    for (int k = 0; k < m->paths[0].nnodes; k++)
        if (m->paths[0].nodes[k] >= N) m->paths[0].nodes[k] += L; /* the decoy's rows come first */
    assert_int_equal(gpm_model_check(m), 0);
    gpm_eval_t *e0 = run(m);
    assert_true(e0->paths[0].foot_steps > 0);
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    assert_int_equal(gpm_stage_refit(m, &o), 0);
    assert_int_equal(m->refit.Y.rows, N + L);
    gpm_eval_t *e1 = run(m);
    printf("shared poses: foot seam speed %.6g pruned, %.6g refit (%d, %d steps)\n", e0->paths[0].foot_seam_speed,
           e1->paths[0].foot_seam_speed, e0->paths[0].foot_steps, e1->paths[0].foot_steps);
    assert_int_equal(e1->paths[0].foot_steps, e0->paths[0].foot_steps);
    assert_true(e1->paths[0].foot_seam_speed == e0->paths[0].foot_seam_speed);
    assert_true(e1->foot_slide_ratio == e0->foot_slide_ratio);
    assert_int_equal(e1->paths[0].nseams, e0->paths[0].nseams);
    gpm_eval_destroy(e0);
    gpm_eval_destroy(e1);
    gpm_model_destroy(&m);
}

static void test_rejects(void **state)
{
    (void)state;
    gpm_model_t *m = split_walk();
    gpm_eval_t *e = NULL;
    assert_int_equal(gpm_eval_run(m, NULL, &e), GPM_EUSAGE); /* stage fit */
    assert_null(e);
    gpm_eval_opts_t o;
    gpm_eval_opts_init(&o);
    o.heldout_every = 1;
    assert_int_equal(gpm_eval_opts_check(&o), GPM_EUSAGE);
    gpm_model_destroy(&m);
    /* a node id beyond the augmented set */
    m = smooth_model(NULL);
    m->paths[0].nodes[12] = m->X.rows + 10;
    assert_int_equal(gpm_eval_run(m, NULL, &e), GPM_EDATA);
    assert_null(e);
    gpm_model_destroy(&m);
}

/* The command: load, evaluate, write the report atomically with -o. */
static void test_cli(void **state)
{
    (void)state;
    gpm_model_t *m = smooth_model(NULL);
    char model[] = "/tmp/test_eval_model.xml.tmp", out[] = "/tmp/test_eval_out.txt.tmp";
    assert_int_equal(gpm_model_save(model, m), 0);
    char *argv[] = {"eval", "-q", "-o", out, model, NULL};
    assert_int_equal(gpm_cmd_eval(5, argv), 0);
    char *buf = NULL;
    size_t len = 0;
    assert_int_equal(gpm_file_slurp(out, &buf, &len), 0);
    assert_non_null(strstr(buf, "\neval\tplaus_all="));
    assert_non_null(strstr(buf, "\nLeftLeg\t1\t"));
    /* the same figures as the library call on the loaded model */
    gpm_eval_t *e = run(m);
    gpm_str_t s = GPM_STR_INIT;
    assert_int_equal(gpm_eval_line(e, &s), 0);
    assert_non_null(strstr(buf, s.s));
    char *bad[] = {"eval", "--heldout-every", "1", model, NULL};
    assert_int_equal(gpm_cmd_eval(4, bad), 2);
    char *none[] = {"eval", NULL};
    assert_int_equal(gpm_cmd_eval(1, none), 2);
    free(buf);
    gpm_str_free(&s);
    gpm_eval_destroy(e);
    unlink(model);
    unlink(out);
    gpm_model_destroy(&m);
}

/* The real stages on synth walk + jog (fit with few iterations), as far as prune: eval runs on
 * what they produce and its figures are consistent with the model. */
static void test_pipeline_synth(void **state)
{
    (void)state;
    gpm_clip_t *w = synth(GPM_SYNTH_WALK, 1), *j = synth(GPM_SYNTH_JOG, 2);
    const gpm_clip_t *clips[2] = {w, j};
    const char *actions[2] = {"walk", "jog"};
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.iters = 30;
    o.constrain_iters = 30;
    o.S = 5;
    o.endpoints.max_per_pair = 1; /* keeps the graph small: this is a test of eval, not of the stages */
    gpm_model_t *m = NULL;
    int rc = gpm_stage_fit_clips(clips, actions, 2, &o, &m);
    if (rc == 0) rc = gpm_stage_endpoints(m, &o);
    if (rc == 0) rc = gpm_stage_constrain(m, &o);
    if (rc == 0) rc = gpm_stage_interpolate(m, &o);
    if (rc == 0) rc = gpm_stage_project(m, &o);
    if (rc == 0) rc = gpm_stage_graph(m, &o);
    if (rc == 0) rc = gpm_stage_prune(m, &o);
    if (rc < 0) fprintf(stderr, "pipeline: %s\n", gpm_last_error());
    assert_int_equal(rc, 0);
    gpm_eval_t *e = run(m);
    gpm_str_t s = GPM_STR_INIT;
    assert_int_equal(gpm_eval_line(e, &s), 0);
    printf("synth pipeline (%d candidates): %s", m->ncandidates, s.s);
    assert_int_equal(e->npaths, m->npaths);
    assert_true(m->npaths >= 1);
    int nodes = 0, trans = 0;
    for (int p = 0; p < e->npaths; p++) {
        nodes += m->paths[p].nnodes;
        trans += e->paths[p].ntrans;
        assert_true(e->paths[p].nseams >= 1); /* a path joins two different sequences */
    }
    assert_true(fabs(e->mean_len - (double)nodes / m->npaths) < 1e-12);
    for (int i = 0; i < e->njoints; i++) assert_int_equal(e->joints[i].ntrans, trans);
    /* the source clips are BVH: dof counts are 1..3, and knees are hinges */
    for (int i = 0; i < e->njoints; i++) {
        assert_true(e->joints[i].dof >= 0 && e->joints[i].dof <= 3);
        if (strcmp(m->skel->joints[e->joints[i].joint].name, "RightLeg") == 0) assert_int_equal(e->joints[i].dof, 1);
    }
    gpm_str_free(&s);
    gpm_eval_destroy(e);
    gpm_model_destroy(&m);
    gpm_clip_destroy(w);
    gpm_clip_destroy(j);
}

/* eval of the clips as written: the source clips themselves pass every foot check, and the
 * same walk with its root carried sideways at a known 0.2 m/s shows that speed as the median
 * foot speed in contact and fails the foot check; the seconds of each part come from the row. */
static void test_clips_known_slide(void **state)
{
    (void)state;
    gpm_clip_t *w = synth(GPM_SYNTH_WALK, 1), *j = synth(GPM_SYNTH_JOG, 2);
    gpm_model_t *m = base_model(w, j, "walk", "jog");
    gpm_clip_t *src = NULL;
    assert_int_equal(gpm_export_source_clip(m, 0, &src), 0);
    gpm_clip_t *sl = gpm_clip_dup(src);
    int hips = gpm_skeleton_find(sl->skel, "Hips");
    const double v = 0.2; /* m/s, the skeleton in cm */
    for (int t = 0; t < sl->nframes; t++) sl->data[(size_t)t * sl->skel->nchan + sl->skel->joints[hips].chan0] += 100 * v * t * sl->frame_time;
    int n = src->nframes;
    gpm_eval_clip_t clips[2] = {{"walk.bvh", src, 0, 0, 30, n - 60, 30, 0}, {"slide.bvh", sl, 0, 0, 30, n - 60, 30, 0}};
    gpm_eval_t *e = NULL;
    assert_int_equal(gpm_eval_clips(m, NULL, clips, 2, &e), 0);
    assert_int_equal(e->nclips, 2);
    const gpm_eval_clipres_t *A = &e->clips[0], *B = &e->clips[1];
    print_message("sources p95 %.3f m/s; walk median %.3f p95 %.3f ratio %.2f floor %.2f mm; slide median %.3f p95 %.3f "
                  "ratio %.2f\n", e->src_foot_p95, A->foot_med, A->foot_p95, A->foot_ratio, A->floor_mm, B->foot_med,
                  B->foot_p95, B->foot_ratio);
    assert_true(A->ncontact > 0 && B->ncontact > 0);
    assert_true(fabs(A->foot_ratio - 1) < 0.3);
    assert_true(A->floor_mm < 1);
    assert_true(A->foot_med < 0.08);
    assert_true(fabs(B->foot_med - hypot(A->foot_med, v)) < 0.05); /* sideways to the roll */
    assert_true(B->fails & GPM_EVAL_FAIL_FOOT);
    assert_false(A->fails);
    assert_true(fabs(A->lead_in_s - 1.0) < 1e-9 && fabs(A->trans_s - (n - 60) / 30.0) < 1e-9);
    gpm_str_t s = GPM_STR_INIT;
    assert_int_equal(gpm_eval_clips_report(e, &s), 0);
    assert_null(strstr(s.s, "nan"));
    assert_non_null(strstr(s.s, "FAIL:foot"));
    gpm_str_free(&s);
    gpm_eval_destroy(e);
    /* a clip of unknown parts: its lead and seam figures say na, and why */
    gpm_eval_clip_t one = {"any.bvh", src, -1, -1, -1, -1, -1, 0};
    assert_int_equal(gpm_eval_clips(m, NULL, &one, 1, &e), 0);
    assert_int_equal(gpm_eval_clips_report(e, &s), 0);
    assert_non_null(strstr(s.s, "lead_min_s=na(no index)"));
    assert_null(strstr(s.s, "nan"));
    gpm_str_free(&s);
    gpm_eval_destroy(e);
    gpm_clip_destroy(sl);
    gpm_clip_destroy(src);
    gpm_clip_destroy(w);
    gpm_clip_destroy(j);
    gpm_model_destroy(&m);
}

/* A floor slide eval sees: the walk source clip passes the slide check (its own touch-downs are
 * the sources' figure), and the same clip with its left foot swept along the floor through a swing
 * (fx_glide, 3 mm above its floor) fails it, the slide's distance at most the glide's (weighted
 * by closeness to the floor). A factor under the clean clip's ratio fails it too, one over the
 * glide's passes the glide. */
static void test_clips_floor_slide(void **state)
{
    (void)state;
    gpm_clip_t *w = synth(GPM_SYNTH_WALK, 1), *j = synth(GPM_SYNTH_JOG, 2);
    gpm_model_t *m = base_model(w, j, "walk", "jog");
    gpm_clip_t *src = NULL;
    assert_int_equal(gpm_export_source_clip(m, 0, &src), 0);
    gpm_feet_t f;
    gpm_contact_opts_t co;
    double floor[GPM_CONTACT_MAX_POINTS], *pts = NULL;
    gpm_contact_opts_init(&co);
    assert_int_equal(gpm_export_feet(m, NULL, &co, &f, floor), 2);
    int n = src->nframes, np = f.npoints, a, b;
    unsigned char *con = malloc((size_t)n * np);
    assert_int_equal(gpm_contact_track(src, &f, &pts), 0);
    assert_int_equal(gpm_contact_detect(pts, n, np, src->frame_time, gpm_contact_unit(src->skel), src->skel->up, floor,
                                        &co, con), 0);
    fx_swing(con, n, np, 0, 30, n - 30 - 8, &a, &b); /* a left swing inside the transition's frames */
    gpm_clip_t *gl = gpm_clip_dup(src);
    double dist = fx_glide(gl, &f, 0, floor[0] + 0.003 / gpm_contact_unit(src->skel), a + 1, b - 1, 2) *
                  gpm_contact_unit(src->skel);
    gpm_eval_clip_t clips[2] = {{"walk.bvh", src, 0, 0, 30, n - 60, 30, 0}, {"glide.bvh", gl, 0, 0, 30, n - 60, 30, 0}};
    gpm_eval_t *e = NULL;
    assert_int_equal(gpm_eval_clips(m, NULL, clips, 2, &e), 0);
    const gpm_eval_clipres_t *A = &e->clips[0], *B = &e->clips[1];
    print_message("floor slide: the sources' figure %.3f / %.3f m (ankles / toes); walk worst %.3f m (%.2f x); glide "
                  "%.3f m across the floor, worst slide %.3f m (%.2f x), verdict %s\n", A->slide_ref[0], A->slide_ref[1],
                  A->slide_m, A->slide_ratio, dist, B->slide_m, B->slide_ratio,
                  B->fails & GPM_EVAL_FAIL_SLIDE ? "slide" : "ok");
    assert_true(A->known & GPM_EVAL_FAIL_SLIDE);
    assert_false(A->fails);
    assert_true(A->slide_ratio <= 1.5);
    assert_true(B->fails & GPM_EVAL_FAIL_SLIDE);
    assert_true(B->slide_ratio > 1.5);
    /* where the swing leg cannot reach that low the foot glides higher, and counts less */
    assert_true(B->slide_m <= dist && B->slide_m > 0.25 * dist);
    assert_true(fabs(e->slide_ratio_max - B->slide_ratio) < 1e-12);
    gpm_str_t s = GPM_STR_INIT;
    assert_int_equal(gpm_eval_clips_report(e, &s), 0);
    assert_non_null(strstr(s.s, "FAIL:slide"));
    assert_non_null(strstr(s.s, "\tslide_ratio="));
    assert_null(strstr(s.s, "nan"));
    gpm_str_free(&s);
    const double ra = A->slide_ratio, rb = B->slide_ratio;
    gpm_eval_destroy(e);
    /* a stricter factor fails the clean clip too; a looser one passes the glide */
    gpm_eval_opts_t o;
    gpm_eval_opts_init(&o);
    o.slide_factor = 0.5 * ra;
    assert_int_equal(gpm_eval_clips(m, &o, clips, 2, &e), 0);
    assert_true(e->clips[0].fails & GPM_EVAL_FAIL_SLIDE);
    gpm_eval_destroy(e);
    o.slide_factor = 2 * rb;
    assert_int_equal(gpm_eval_clips(m, &o, clips, 2, &e), 0);
    assert_false(e->clips[1].fails & GPM_EVAL_FAIL_SLIDE);
    gpm_eval_destroy(e);
    free(con);
    free(pts);
    gpm_clip_destroy(gl);
    gpm_clip_destroy(src);
    gpm_clip_destroy(w);
    gpm_clip_destroy(j);
    gpm_model_destroy(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plaus_heldout_copies_is_one),
        cmocka_unit_test(test_plaus_training_copies_near_one),
        cmocka_unit_test(test_plaus_far_rotations_low),
        cmocka_unit_test(test_seam_jump_fails),
        cmocka_unit_test(test_foot_sliding),
        cmocka_unit_test(test_line_parses),
        cmocka_unit_test(test_refit_matches),
        cmocka_unit_test(test_refit_shared_poses),
        cmocka_unit_test(test_rejects),
        cmocka_unit_test(test_cli),
        cmocka_unit_test(test_pipeline_synth),
        cmocka_unit_test(test_clips_known_slide),
        cmocka_unit_test(test_clips_floor_slide),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
