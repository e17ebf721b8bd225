#include "synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "legik.h"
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
    double planted;    /* share of the cycle a foot stays planted (the rest: heel rise and swing) */
    double root_mid;   /* the cap on the root height, root_mid - bounce cos(...), cm */
    double bounce;     /* its amplitude, cm */
    double dip;        /* the cap is lowest this share of the cycle after a foot strikes */
    double knee_min;   /* the least knee flexion of a leg at full stretch, degrees: limits the root height */
    double load;       /* extra knee flexion as a planted leg takes the body's weight, degrees */
    double load_end;   /* share of the planted phase over which that flexion comes and goes */
    double sway;       /* lateral root shift towards the planted foot, cm */
    double lift;       /* largest ankle clearance in swing, cm */
    int late_lift;     /* clearance profile peaking at mid-swing rather than early */
    double roll;       /* forward ankle travel while planted, at a steady speed (the foot rolls heel to toe), cm */
    double push;       /* ankle plantar flexion at the start of swing, degrees */
    double toe;        /* toe extension while the heel rises, degrees */
    double arm_amp, elbow_base, elbow_amp;
    double lean, yaw_amp, roll_amp;
} gait_t;

/* The root height is the lowest of a cap and of what each leg allows (84 cm hip to ankle, see
 * gpm_synth_clip). The walk plants each foot for 38% of its cycle, heel strike to heel rise, and
 * always has a foot on or near the ground; its cap sits above the legs' reach, so the planted
 * knee's profile (nearly straight, a loading flexion after the strike) sets the height. The jog
 * plants each foot for 30%, so both feet are off the ground twice per cycle; its cap makes the
 * bounce: lowest at mid-stance with the knee flexed about 50 degrees, highest in flight. */
static const gait_t walk_gait = {120, 0.95, 0.38, 97.0, 0.5, 0.05, 4, 12, 0.7, 2.0, 11, 0, 2.0, 18, 25, 18, 12, 8, 3, 5, 3};
static const gait_t jog_gait = {220, 1.4, 0.3, 89.2, 2.0, 0.15, 12, 0, 1.0, 1.0, 24, 1, 1.0, 25, 30, 35, 80, 12, 10, 7, 4};

#define LEG 42.0       /* thigh and shank length, cm (bones[]) */
#define ANKLE_UP 7.0   /* the planted ankle's height: the toe base (7 cm below it) then touches y = 0 */
#define SOFT 1.0       /* softness of the reach limit on the root height, cm */
#define FOOT_SIDE 2.9  /* the foot sits this much outside the hip joint (2 degrees of abduction) */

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

/* Quintic ease 0 -> 1 with zero velocity and acceleration at both ends. */
static double ease(double s) { return s * s * s * (10 - 15 * s + 6 * s * s); }

/* Root progress along the heading at global phase ph, from the per-frame table (phase increasing),
 * extended linearly beyond its ends: footprints of steps that begin before the clip or end after
 * it need it. */
static double progress_at(const double *phase, const double *prog, int n, double ph)
{
    int lo = 0, hi = n - 1;
    if (ph <= phase[0]) hi = 1;
    else if (ph >= phase[n - 1]) lo = n - 2;
    else
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (phase[mid] <= ph) lo = mid;
            else hi = mid;
        }
    double t = (ph - phase[lo]) / (phase[hi] - phase[lo]);
    return prog[lo] + t * (prog[hi] - prog[lo]);
}

/* One frame's pose while it is built: joint rotations (bones order), root position, and per foot
 * (0 left, 1 right) its target, pitch and toe angle and the hip's offset from the root. */
typedef struct {
    double R[NJ][9];
    double root[3], target[2][3], pitch[2], toe[2], hoff[2][3];
} frame_pose_t;

/* Phase, progress along the heading and the smooth per-cycle variation vs of every frame. Phase
 * and progress come first: a footprint is where the root will be at the middle of its stance,
 * so the stance foot is placed before the frames that reach it. */
static void timeline(const gpm_synth_opts_t *o, const gait_t *g, unsigned long long *st, double *var, int ncycles,
                     double *phase, double *prog, double *vs, int nframes)
{
for (int k = 0; k < ncycles; k++) var[k] = 0.08 * (2 * uniform(st) - 1);
/* Phase and progress first: a footprint is where the root will be at the middle of its stance,
 * so the stance foot is placed before the frames that reach it. */
for (int f = 0; f < nframes; f++) {
    if (f == 0) phase[0] = prog[0] = 0;
    else {
        /* speed varies more than cadence: the stride changes from cycle to cycle too */
        phase[f] = phase[f - 1] + 2 * M_PI * g->cadence * (1 + 0.25 * vs[f - 1]) / o->fps;
        prog[f] = prog[f - 1] + g->speed * (1 + 0.5 * vs[f - 1]) / o->fps;
    }
    double cyc = phase[f] / (2 * M_PI);
    int k = (int)cyc;
    double frac = cyc - k;
    vs[f] = var[k < ncycles - 1 ? k : ncycles - 2] * (1 - frac) + var[k < ncycles - 1 ? k + 1 : ncycles - 1] * frac;
}
}

/* The hips' rotation, the root and both feet's targets at frame f (amplitude amp). */
static void place_root_and_feet(const gpm_synth_opts_t *o, const gait_t *g, const double Rhead[9],
                                const double *phase, const double *prog, int nframes, int f, double amp,
                                frame_pose_t *P)
{
    /* The left foot strikes the ground where its thigh is furthest forward (ph = pi/2); the
     * arms keep their old relation to ph. uL: the left foot's position in its own cycle. */
    double ph = phase[f], uL = (ph - M_PI / 2) / (2 * M_PI);
    uL -= floor(uL);

    double heading = o->heading + deg(g->yaw_amp * amp) * sin(ph) * 0.3;
    flex(g->lean, g->roll_amp * amp * sin(ph), 0, P->R[HIPS]);
    {
        double Ry[9], T[9];
        gpm_rot_axis(1, heading, Ry);
        gpm_mat3_mul(Ry, P->R[HIPS], T);
        memcpy(P->R[HIPS], T, sizeof T);
    }
    /* Root: along the start heading, shifted towards the planted foot, lowest just after a foot
     * strikes (walk: the knee takes the load) or at mid-stance (jog); then lowered wherever a
     * foot would be out of the leg's reach. */
    double sway = g->sway * cos(2 * M_PI * (uL - g->planted / 2));
    double local[3] = {sway, g->root_mid - g->bounce * amp * cos(4 * M_PI * (uL - g->dip)), prog[f]};
    gpm_mat3_apply(Rhead, local, P->root);
    P->root[0] += o->start[0];
    P->root[2] += o->start[1];

    for (int side = 0; side < 2; side++) {
        double p = ph + side * M_PI, sgn = side ? -1 : 1;
        double cyc = (p - M_PI / 2) / (2 * M_PI), n = floor(cyc), u = cyc - n;
        /* footprint of this cycle's stance and of the next one (progress along the heading) */
        double ph0 = M_PI / 2 + 2 * M_PI * (n + g->planted / 2) - side * M_PI;
        double F0 = progress_at(phase, prog, nframes, ph0);
        double F1 = progress_at(phase, prog, nframes, ph0 + 2 * M_PI);
        double fwd, lift = 0;
        P->pitch[side] = P->toe[side] = 0;
        if (u < g->planted) {
            fwd = F0 + g->roll * (u / g->planted - 0.5);
        } else {
            double sg = (u - g->planted) / (1 - g->planted);
            /* leave and meet the ground at the planted ankle's rolling speed: the stance
             * frames are then the slowest ones, which is how eval tells contact */
            double span = F1 - F0 - g->roll, m = g->roll * (1 - g->planted) / g->planted / span;
            fwd = F0 + g->roll / 2 + span * ((1 - m) * ease(sg) + m * sg);
            /* walk: clearance peaks early in the swing, as the knee flexes after P->toe-off; jog: at
             * mid-swing, and the foot comes down late so the P->root need not dip for it */
            lift = g->late_lift ? g->lift * amp * 16 * sg * sg * (1 - sg) * (1 - sg)
                                : g->lift * amp * sg * sg * (1 - sg) * (1 - sg) * (1 - sg) / 0.03456;
            /* toes down as the heel rises, up before the next strike */
            P->pitch[side] = g->push * amp * sin(M_PI * sg) * (1 - 1.6 * sg);
            P->toe[side] = -g->toe * sin(M_PI * sg) * (1 - sg) * (1 - sg) * 2.3;
        }
        double foot_local[3] = {sgn * (9 + FOOT_SIDE), ANKLE_UP + lift, fwd};
        gpm_mat3_apply(Rhead, foot_local, P->target[side]);
        P->target[side][0] += o->start[0];
        P->target[side][2] += o->start[1];
        gpm_mat3_apply(P->R[HIPS], bones[side ? RUPLEG : LUPLEG].off, P->hoff[side]);
        /* The highest P->root that leaves the knee flexed at least knee_min (any foot: it must
         * reach its P->target), and while planted at least knee_min plus the loading flexion, a
         * bump over the first load_end of the stance. Both agree at the stance's ends, and a
         * soft minimum keeps the height smooth where one limit takes over from another. */
        double kmin = g->knee_min;
        if (u < g->planted) {
            double q = u / g->planted / g->load_end;
            if (q < 1) kmin += g->load * amp * sin(M_PI * q) * sin(M_PI * q);
        }
        double reach = 2 * LEG * cos(deg(kmin) / 2);
        double dx = P->target[side][0] - P->root[0] - P->hoff[side][0], dz = P->target[side][2] - P->root[2] - P->hoff[side][2];
        double h2 = dx * dx + dz * dz, r2 = 0.98 * reach * reach;
        double ymax = P->target[side][1] - P->hoff[side][1] + sqrt(reach * reach - (h2 < r2 ? h2 : r2));
        double m = P->root[1] < ymax ? P->root[1] : ymax;
        P->root[1] = m - SOFT * log(exp((m - P->root[1]) / SOFT) + exp((m - ymax) / SOFT));
    }
}

/* Each thigh's twist about its own axis, degrees: it sets the knee's hinge (legs_ik). */
static double leg_twist(int side, double ph) { return 3 * (side ? -1 : 1) * sin(ph + side * M_PI); }

/* Arms, spine and toes; the legs straight, each thigh turned by its twist about its own axis
 * (legs_ik then bends them to their targets). */
static void place_limbs(const gait_t *g, double ph, double amp, frame_pose_t *P)
{
    for (int side = 0; side < 2; side++) {
        double p = ph + side * M_PI, sgn = side ? -1 : 1;
        int up = side ? RUPLEG : LUPLEG, kn = side ? RLEG : LLEG, an = side ? RFOOT : LFOOT, to = side ? RTOE : LTOE;
        flex(0, 0, leg_twist(side, ph), P->R[up]);
        gpm_mat3_identity(P->R[kn]);
        gpm_mat3_identity(P->R[an]);
        flex(P->toe[side], 0, 0, P->R[to]);
        int sh = side ? RSHOULDER : LSHOULDER, ar = side ? RARM : LARM, fa = side ? RFOREARM : LFOREARM, hd = side ? RHAND : LHAND;
        double swing = g->arm_amp * amp * sin(p);     /* opposite to the same-side leg */
        double elbow = g->elbow_base + g->elbow_amp * amp * 0.5 * (1 + sin(p));
        flex(0, 0, 0, P->R[sh]);
        flex(swing, -sgn * 78, 0, P->R[ar]);
        /* the forearm bends about the arm's own axis perpendicular to the swing plane */
        flex(0, 0, sgn * elbow, P->R[fa]);
        flex(0, 0, 0, P->R[hd]);
    }
    flex(g->lean * 0.3 + 2 * sin(2 * ph), 0, -4 * sin(ph) * amp, P->R[SPINE]);
    flex(1 * sin(2 * ph), 0, -3 * sin(ph) * amp, P->R[SPINE1]);
    flex(-g->lean * 0.8, 0, 3 * sin(ph) * amp, P->R[NECK]);
    flex(-1 * sin(2 * ph), 0, 2 * sin(ph), P->R[HEAD]);
}

/* Each leg bent by legik to its target, from row (P written with its legs straight), into P. The
 * knee's hinge is the hips' X axis across the thigh, turned by the thigh's twist: the thigh's X
 * axis after a swing Rx Rz and the twist Ry, so the knee bends about its own X, as the gait is
 * drawn (legik's smallest rotation alone would swivel the leg about the hip-ankle line its own way,
 * 3-8 degrees off). Then the ankle hinge keeps the sole level with the ground and pitches it. */
static int legs_ik(const gpm_skeleton_t *s, double ph, frame_pose_t *P, double *row)
{
    for (int side = 0; side < 2; side++) {
        int up = side ? RUPLEG : LUPLEG, kn = side ? RLEG : LLEG, an = side ? RFOOT : LFOOT;
        gpm_leg_t leg = {gpm_skeleton_find(s, bones[up].name), gpm_skeleton_find(s, bones[kn].name),
                         gpm_skeleton_find(s, bones[an].name)};
        double x[3], ex[3] = {1, 0, 0};
        gpm_mat3_apply(P->R[HIPS], ex, x);
        /* the twist is about the thigh's +Y, from knee to hip */
        double left = gpm_leg_ik_hinge(s, &leg, P->target[side], NULL, x, -deg(leg_twist(side, ph)), 1.0, 0, row);
        if (left < 0) return (int)left;
        gpm_joint_local_rotation(&s->joints[leg.hip], row, P->R[up]);
        gpm_joint_local_rotation(&s->joints[leg.knee], row, P->R[kn]);
        double S[9], T[9];
        gpm_mat3_mul(P->R[HIPS], P->R[up], T);
        gpm_mat3_mul(T, P->R[kn], S);
        gpm_rot_axis(0, atan2(S[5], S[4]) + deg(P->pitch[side]), P->R[an]);
    }
    return 0;
}

/* The frame's channel values into row, each joint's Euler angles nearest its previous frame's. */
static void write_frame(const gpm_skeleton_t *s, const frame_pose_t *P, double prev[NJ][3], int have_prev,
                        double *row)
{
    for (int b = 0; b < NJ; b++) {
        int j = gpm_skeleton_find(s, bones[b].name);
        const gpm_joint_t *jt = &s->joints[j];
        double ang[3];
        gpm_mat_to_euler_near(P->R[b], zxy, GPM_EULER_BVH, have_prev ? prev[b] : NULL, ang);
        memcpy(prev[b], ang, sizeof ang);
        int r = 0;
        for (int ch = 0; ch < jt->nchan; ch++) {
            double val;
            switch (jt->chan[ch]) {
            case GPM_CH_XPOS: val = P->root[0]; break;
            case GPM_CH_YPOS: val = P->root[1]; break;
            case GPM_CH_ZPOS: val = P->root[2]; break;
            default: val = ang[r++]; break;
            }
            row[jt->chan0 + ch] = val;
        }
    }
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
    double *phase = gpm_malloc((size_t)nframes, sizeof(double)), *prog = gpm_malloc((size_t)nframes, sizeof(double));
    double *vs = gpm_malloc((size_t)nframes, sizeof(double));
    if (!var || !phase || !prog || !vs) {
        free(var);
        free(phase);
        free(prog);
        free(vs);
        gpm_clip_destroy(c);
        return GPM_ENOMEM;
    }
    timeline(o, g, &st, var, ncycles, phase, prog, vs, nframes);

    double Rhead[9];
    gpm_rot_axis(1, o->heading, Rhead);
    double prev[NJ][3] = {{0}}, straight[NJ][3];
    for (int f = 0; f < nframes && rc == 0; f++) {
        double v = vs[f], amp = 1 + v, ph = phase[f], *row = c->data + (size_t)f * (size_t)s->nchan;
        frame_pose_t P;
        place_root_and_feet(o, g, Rhead, phase, prog, nframes, f, amp, &P);
        place_limbs(g, ph, amp, &P);
        memcpy(straight, prev, sizeof prev);
        write_frame(s, &P, straight, f > 0, row);
        rc = legs_ik(s, ph, &P, row);
        write_frame(s, &P, prev, f > 0, row);
    }
    free(var);
    free(phase);
    free(prog);
    free(vs);
    if (rc < 0) {
        gpm_clip_destroy(c);
        return rc;
    }
    *out = c;
    return 0;
}
