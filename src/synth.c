#include "synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rotation.h"

void gpm_synth_opts_init(gpm_synth_opts_t *o)
{
    o->action = GPM_SYNTH_WALK;
    o->seconds = 4.0;
    o->fps = 30.0;
    o->seed = 1;
    o->start[0] = o->start[1] = 0.0;
    o->heading = 0.0;
}

int gpm_synth_opts_check(const gpm_synth_opts_t *o)
{
    if (!(o->seconds > 0 && o->seconds <= 600))
        return gpm_error(GPM_EUSAGE, "duration must be in (0, 600] seconds, found %g", o->seconds);
    if (!(o->fps >= 1 && o->fps <= 1000))
        return gpm_error(GPM_EUSAGE, "frame rate must be in [1, 1000], found %g", o->fps);
    if (o->action != GPM_SYNTH_WALK && o->action != GPM_SYNTH_JOG)
        return gpm_error(GPM_EUSAGE, "unknown action %d", (int)o->action);
    return 0;
}

int gpm_synth_parse_action(const char *s, gpm_synth_action_t *a)
{
    if (strcmp(s, "walk") == 0) *a = GPM_SYNTH_WALK;
    else if (strcmp(s, "jog") == 0) *a = GPM_SYNTH_JOG;
    else return gpm_error(GPM_EUSAGE, "unknown action '%s' (expected walk or jog)", s);
    return 0;
}

enum { HIPS, LUPLEG, LLEG, LFOOT, LTOE, RUPLEG, RLEG, RFOOT, RTOE, SPINE, SPINE1, NECK, HEAD,
       LSHOULDER, LARM, LFOREARM, LHAND, RSHOULDER, RARM, RFOREARM, RHAND, NJ };

static const struct {
    const char *name;
    int parent;
    double off[3];
    double end[3]; /* end-site offset for leaves, zero otherwise */
} bones[NJ] = {
    [HIPS] = {"Hips", -1, {0, 0, 0}, {0, 0, 0}},
    [LUPLEG] = {"LeftUpLeg", HIPS, {9, -5, 0}, {0, 0, 0}},
    [LLEG] = {"LeftLeg", LUPLEG, {0, -42, 0}, {0, 0, 0}},
    [LFOOT] = {"LeftFoot", LLEG, {0, -42, 0}, {0, 0, 0}},
    [LTOE] = {"LeftToeBase", LFOOT, {0, -7, 12}, {0, 0, 6}},
    [RUPLEG] = {"RightUpLeg", HIPS, {-9, -5, 0}, {0, 0, 0}},
    [RLEG] = {"RightLeg", RUPLEG, {0, -42, 0}, {0, 0, 0}},
    [RFOOT] = {"RightFoot", RLEG, {0, -42, 0}, {0, 0, 0}},
    [RTOE] = {"RightToeBase", RFOOT, {0, -7, 12}, {0, 0, 6}},
    [SPINE] = {"Spine", HIPS, {0, 10, 0}, {0, 0, 0}},
    [SPINE1] = {"Spine1", SPINE, {0, 16, 0}, {0, 0, 0}},
    [NECK] = {"Neck", SPINE1, {0, 20, 0}, {0, 0, 0}},
    [HEAD] = {"Head", NECK, {0, 9, 2}, {0, 16, 0}},
    [LSHOULDER] = {"LeftShoulder", SPINE1, {4, 17, 0}, {0, 0, 0}},
    [LARM] = {"LeftArm", LSHOULDER, {13, 0, 0}, {0, 0, 0}},
    [LFOREARM] = {"LeftForeArm", LARM, {28, 0, 0}, {0, 0, 0}},
    [LHAND] = {"LeftHand", LFOREARM, {25, 0, 0}, {9, 0, 0}},
    [RSHOULDER] = {"RightShoulder", SPINE1, {-4, 17, 0}, {0, 0, 0}},
    [RARM] = {"RightArm", RSHOULDER, {-13, 0, 0}, {0, 0, 0}},
    [RFOREARM] = {"RightForeArm", RARM, {-28, 0, 0}, {0, 0, 0}},
    [RHAND] = {"RightHand", RFOREARM, {-25, 0, 0}, {-9, 0, 0}},
};

static const int zxy[3] = {2, 0, 1};

gpm_skeleton_t *gpm_synth_skeleton(void)
{
    gpm_skeleton_t *s = gpm_skeleton_init();
    int index[NJ];
    if (!s) return NULL;
    s->unit_m = 0.01;
    s->up = 1;
    s->source = GPM_SRC_BVH;
    for (int b = 0; b < NJ; b++) {
        int j = gpm_skeleton_add_joint(s, bones[b].name, bones[b].parent < 0 ? -1 : index[bones[b].parent]);
        if (j < 0) goto fail;
        index[b] = j;
        gpm_joint_t *jt = &s->joints[j];
        memcpy(jt->offset, bones[b].off, sizeof jt->offset);
        jt->euler = GPM_EULER_BVH;
        jt->nchan = 0;
        if (b == HIPS) {
            jt->chan[jt->nchan++] = GPM_CH_XPOS;
            jt->chan[jt->nchan++] = GPM_CH_YPOS;
            jt->chan[jt->nchan++] = GPM_CH_ZPOS;
        }
        jt->chan[jt->nchan++] = GPM_CH_ZROT;
        jt->chan[jt->nchan++] = GPM_CH_XROT;
        jt->chan[jt->nchan++] = GPM_CH_YROT;
        if (bones[b].end[0] != 0 || bones[b].end[1] != 0 || bones[b].end[2] != 0) {
            char name[64];
            snprintf(name, sizeof name, "%s_End", bones[b].name);
            int e = gpm_skeleton_add_joint(s, name, j);
            if (e < 0) goto fail;
            s->joints[e].end_site = 1;
            memcpy(s->joints[e].offset, bones[b].end, sizeof s->joints[e].offset);
        }
    }
    if (gpm_skeleton_finish(s) < 0) goto fail;
    return s;
fail:
    gpm_skeleton_destroy(s);
    return NULL;
}

/* splitmix64: a tiny explicit-state generator, so the variation depends only on the seed. */
static double uniform(unsigned long long *state)
{
    unsigned long long z = (*state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

typedef struct {
    double speed;      /* cm/s */
    double cadence;    /* gait cycles per second */
    double hip_height; /* cm */
    double bounce;     /* vertical pelvis amplitude, cm */
    double thigh_amp, thigh_off;
    double knee_base, knee_amp;
    double ankle_amp;
    double arm_amp, elbow_base, elbow_amp;
    double lean, yaw_amp, roll_amp;
} gait_t;

static const gait_t walk_gait = {130, 0.9, 92, 2.0, 25, 5, 6, 45, 12, 18, 12, 8, 3, 5, 3};
static const gait_t jog_gait = {300, 1.35, 88, 4.5, 38, 12, 25, 70, 18, 35, 80, 12, 10, 7, 4};

static double deg(double d) { return d * M_PI / 180.0; }

/* R = Rx(a) about the parent's X axis then Z: used for flexion of limbs hanging from the body. */
static void flex(double xdeg, double zdeg, double ydeg, double R[9])
{
    double Rx[9], Ry[9], Rz[9], T[9];
    gpm_rot_axis(0, deg(xdeg), Rx);
    gpm_rot_axis(1, deg(ydeg), Ry);
    gpm_rot_axis(2, deg(zdeg), Rz);
    gpm_mat3_mul(Rx, Rz, T);
    gpm_mat3_mul(T, Ry, R);
}

int gpm_synth_clip(const gpm_synth_opts_t *o, gpm_clip_t **out)
{
    int rc = gpm_synth_opts_check(o);
    *out = NULL;
    if (rc < 0) return rc;
    gpm_skeleton_t *s = gpm_synth_skeleton();
    if (!s) return GPM_ENOMEM;
    int nframes = (int)floor(o->seconds * o->fps + 0.5);
    if (nframes < 2) nframes = 2;
    gpm_clip_t *c = gpm_clip_init(s, nframes, 1.0 / o->fps);
    if (!c) return GPM_ENOMEM;

    const gait_t *g = o->action == GPM_SYNTH_JOG ? &jog_gait : &walk_gait;
    unsigned long long st = (unsigned long long)o->seed * 0x2545F4914F6CDD1DULL + (unsigned)o->action;
    /* Per-cycle variation: amplitude and speed change smoothly between cycles. */
    int ncycles = (int)(o->seconds * g->cadence) + 3;
    double *var = gpm_malloc((size_t)ncycles, sizeof(double));
    if (!var) {
        gpm_clip_destroy(c);
        return GPM_ENOMEM;
    }
    for (int k = 0; k < ncycles; k++) var[k] = 0.08 * (2 * uniform(&st) - 1);

    double px = o->start[0], pz = o->start[1], phase = 0;
    double prev[NJ][3];
    int have_prev = 0;
    for (int f = 0; f < nframes; f++) {
        double t = f / o->fps;
        int k = (int)(phase / (2 * M_PI));
        double frac = phase / (2 * M_PI) - k;
        double v = var[k < ncycles - 1 ? k : ncycles - 2] * (1 - frac) + var[k < ncycles - 1 ? k + 1 : ncycles - 1] * frac;
        double amp = 1 + v, ph = phase;
        double R[NJ][9];
        (void)t;

        double heading = o->heading + deg(g->yaw_amp * amp) * sin(ph) * 0.3;
        flex(g->lean, g->roll_amp * amp * sin(ph), 0, R[HIPS]);
        {
            double Ry[9], T[9];
            gpm_rot_axis(1, heading, Ry);
            gpm_mat3_mul(Ry, R[HIPS], T);
            memcpy(R[HIPS], T, sizeof T);
        }
        for (int side = 0; side < 2; side++) {
            double p = ph + side * M_PI, sgn = side ? -1 : 1;
            int up = side ? RUPLEG : LUPLEG, kn = side ? RLEG : LLEG, an = side ? RFOOT : LFOOT, to = side ? RTOE : LTOE;
            double thigh = -(g->thigh_off + g->thigh_amp * amp * sin(p));
            double knee = g->knee_base + g->knee_amp * amp * 0.5 * (1 + sin(p - 1.9));
            double ankle = g->ankle_amp * amp * sin(p + 0.8);
            flex(thigh, 2 * sgn, 3 * sgn * sin(p), R[up]);
            flex(knee, 0, 0, R[kn]);
            flex(ankle, 0, 0, R[an]);
            flex(10 * (1 - cos(p)) * 0.5, 0, 0, R[to]);
            int sh = side ? RSHOULDER : LSHOULDER, ar = side ? RARM : LARM, fa = side ? RFOREARM : LFOREARM, hd = side ? RHAND : LHAND;
            double swing = g->arm_amp * amp * sin(p);     /* opposite to the same-side leg */
            double elbow = g->elbow_base + g->elbow_amp * amp * 0.5 * (1 + sin(p));
            flex(0, 0, 0, R[sh]);
            flex(swing, -sgn * 78, 0, R[ar]);
            /* the forearm bends about the arm's own axis perpendicular to the swing plane */
            flex(0, 0, sgn * elbow, R[fa]);
            flex(0, 0, 0, R[hd]);
        }
        flex(g->lean * 0.3 + 2 * sin(2 * ph), 0, -4 * sin(ph) * amp, R[SPINE]);
        flex(1 * sin(2 * ph), 0, -3 * sin(ph) * amp, R[SPINE1]);
        flex(-g->lean * 0.8, 0, 3 * sin(ph) * amp, R[NECK]);
        flex(-1 * sin(2 * ph), 0, 2 * sin(ph), R[HEAD]);

        double *row = c->data + (size_t)f * (size_t)s->nchan;
        for (int b = 0; b < NJ; b++) {
            int j = gpm_skeleton_find(s, bones[b].name);
            gpm_joint_t *jt = &s->joints[j];
            double ang[3];
            gpm_mat_to_euler_near(R[b], zxy, GPM_EULER_BVH, have_prev ? prev[b] : NULL, ang);
            memcpy(prev[b], ang, sizeof ang);
            int r = 0;
            for (int ch = 0; ch < jt->nchan; ch++) {
                double val;
                switch (jt->chan[ch]) {
                case GPM_CH_XPOS: val = px; break;
                case GPM_CH_YPOS: val = g->hip_height - g->bounce * amp * cos(2 * ph); break;
                case GPM_CH_ZPOS: val = pz; break;
                default: val = ang[r++]; break;
                }
                row[jt->chan0 + ch] = val;
            }
        }
        have_prev = 1;
        double speed = g->speed * (1 + 0.5 * v);
        px += sin(heading) * speed / o->fps;
        pz += cos(heading) * speed / o->fps;
        phase += 2 * M_PI * g->cadence * (1 + 0.5 * v) / o->fps;
    }
    free(var);
    *out = c;
    return 0;
}
