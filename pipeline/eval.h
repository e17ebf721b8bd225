/* eval.h: quality figures for a model's kept transitions (`gpmgm eval`).
 *
 * Three groups of figures, all computed from the model file alone (its skeleton, layout, Y,
 * candidates and paths):
 *  (i) kinematic plausibility, after the paper's Sec. 4.2. Per joint, a GP over the joint's
 *      exp-map rotations in the sample frames except the held-out ones (frame k of a sequence is
 *      held out when k % heldout_every == heldout_every - 1), RBF kernel of unit variance,
 *      length-scale = median nearest-neighbour distance of those rotations, noise variance 1e-4.
 *      A pose's score is exp(-s2) of its posterior variance s2 (so in [e^-1, 1]). Figure: mean
 *      score of the transition frames / mean score of the held-out frames, per joint; overall
 *      and per dof group as (sum over joints of transition means) / (sum of held-out means).
 *      Exp maps are taken canonical (|v| <= pi) so that branch choices do not matter.
 *      "Transition frames" are the path nodes that are not sample rows (candidate poses, or refit
 *      rows >= nbase): the sample rows a path starts and ends on are training frames and would
 *      score ~1 trivially. Joints whose three exp-map dims were all dropped as constant are
 *      skipped. Dof = rotation channels in the original skeleton. ASF: its dof count. BVH: the
 *      rotation channels that vary, i.e. whose range over the training rows (decoded to channels)
 *      exceeds both 2 degrees and 10% of the joint's largest channel range; because decoded Euler
 *      angles can change branch near gimbal lock, the count is capped by the number of principal
 *      axes of the joint's exp maps whose range passes the same test. When a joint has more than
 *      3000 training frames its GP uses every k-th of them (k the smallest that fits).
 * (ii) smoothness. Per joint, the angular velocity of a step t -> t+1 is w_t = log(R_t^T R_{t+1})
 *      (radians per frame) and its acceleration |w_t - w_{t-1}|; the references are the
 *      smooth_pct percentiles of |w| and of the acceleration over the sample steps inside each
 *      sequence. A path is extended by one source frame before and one target frame after it (when
 *      they exist), so the seams where it joins the clips are measured too. A step is a seam when
 *      its two frames do not come from consecutive rows of the same segment (a sequence, or one
 *      candidate; refit extra rows count as one segment), otherwise inner. Figures: the largest
 *      ratio velocity / reference over joints and steps (seam, inner; velocity, acceleration;
 *      the acceleration at frame t is a seam value when either step around t is a seam). A path
 *      fails the smoothness check when a seam ratio exceeds smooth_factor.
 * (iii) path count and lengths (nodes per kept path).
 * Foot sliding: foot joints are those whose name contains "foot" (case-insensitive; else "ankle",
 *      else "toe"), end sites excluded. In the source clips (training rows decoded and run through
 *      forward kinematics) a foot is in contact at frame t when its up coordinate is within
 *      contact_height metres (converted with skel->unit_m; 2% of the skeleton height when the unit
 *      is unknown) of its minimum over that clip AND its speed |p_{t+1} - p_t| is at most the
 *      contact_pct percentile of its speeds in that clip. The source contact speed is the mean
 *      speed over contact steps (both frames in contact). Along a path (decoded the same way), a
 *      sample frame keeps its source label, a transition frame is in contact when it is low by the
 *      same height rule (relative to the lower of the two clips' minima; its speed is what is
 *      measured). The seam figure is the mean foot speed over steps within seam_window steps of a
 *      seam with both frames in contact; foot_slide_ratio = seam figure / source contact speed.
 * Figures that cannot be computed (no transition frames, no contact step) are NaN and print as
 * "na(why)".
 *
 * THE CLIPS AS WRITTEN (gpm_eval_clips: `gpmgm eval MODEL -d DIR`, `--clip X.bvh`). Every figure
 * comes from the clips' world joint positions and local rotations, as an animation tool shows
 * them, against the model's sources decoded and passed through the same BVH writer and reader
 * (so both sides share one skeleton form and rounding):
 *  - contacts by contact.h over the whole clip, the floor of each contact point from the sources;
 *    foot speed in contact: per foot and frame in contact, the speed of the slowest of its points
 *    in contact (a foot rolling over its toe is planted at the toe while the heel rises; a
 *    skating foot moves all of them); median and p95 over those frames (m/s; the contact_edge
 *    seconds at each end of a foot's contact left out: touching down and lifting off move by
 *    nature), and the clip's p95 over the p95 of the sources of its two actions (foot_ratio);
 *  - floor penetration: the deepest any contact point goes below its floor, mm;
 *  - floor slide: contact.h's floor slides of the clip (a foot point out of contact, within the
 *    contact band of its floor and faster than a contact starts; distance weighted by closeness
 *    to the floor), the worst over the sources' p95 of its point kind (ankle, toe) among the
 *    sources of the clip's two actions (slide_ratio); swing feet pass low in capture too, so it
 *    is the sources' figure, not a threshold, that a clip is judged by;
 *  - seam jump: at each seam (the step from the path's first node, a source frame, into the
 *    blend, and the step from the blend into its last node, a target frame: the seams of (ii)),
 *    the largest world joint displacement over the sources' p99 of the per-frame largest joint
 *    displacement;
 *  - smoothness as in (ii) over the clip's local rotations (seam steps as above, an acceleration
 *    a seam value when either step around it is one; inner = the others inside the transition),
 *    plausibility as in (i) over the transition frames of every clip without the path's two end
 *    nodes (captured frames), both per joint without the root (its rotation carries the heading);
 *  - durations: the clip, the transition, and the lead-in / lead-out shown, seconds, from the
 *    index's frame counts; min_action (per clip: min(0.5 s, a third of the source clip when it is
 *    shorter than 1.5 s), likewise for the target).
 * Checks: seam jump <= 1 (under the sources' p99), seam smoothness <= smooth_factor, foot_ratio
 * <= foot_factor, floor <= floor_mm, slide_ratio <= slide_factor, lead-in and lead-out >= their
 * min_action. A clip passes
 * ("ok") or lists the checks it fails; a check whose figure does not apply (no index row, no
 * contact) is not counted and its figure prints na(why). */
#ifndef GPM_EVAL_H
#define GPM_EVAL_H

#include "contact.h"
#include "model.h"
#include "strbuf.h"

typedef struct {
    int heldout_every;      /* [10] */
    double noise;           /* GP noise variance [1e-4] */
    double smooth_pct;      /* reference percentile of the source steps [99] */
    double smooth_factor;   /* a seam fails above this ratio to the reference [1.5] */
    double contact_height;  /* metres above the clip's lowest foot height [0.03] */
    double contact_pct;     /* speed percentile under which a low foot is planted [40] */
    int seam_window;        /* steps either side of a seam that count for foot sliding [2] */
    /* gpm_eval_clips */
    gpm_contact_opts_t contact; /* contact.h defaults */
    const char *feet;       /* contact.h spec, NULL = by name */
    double foot_factor;     /* a clip fails when its in-contact p95 foot speed exceeds this
                             * multiple of the sources' p95 [1.5] */
    double floor_mm;        /* ... or a contact point goes deeper below the floor [10] */
    double slide_factor;    /* ... or a foot slides along the floor more than this multiple of the
                             * sources' figure (contact.h's floor slides) [1.5] */
    double min_action;      /* seconds of each action a clip must show [0.5] (a third of a
                             * clip shorter than 3 min_action) */
    double contact_edge;    /* seconds at each end of a contact left out of the foot speed
                             * figures (touch-down and lift-off; at most a quarter of the
                             * contact) [0.067] */
} gpm_eval_opts_t;

typedef struct {
    int joint;              /* skeleton joint index */
    int dof;                /* rotation channels in the original skeleton (see above) */
    int ntrain, nheld, ntrans;
    double lengthscale;
    double held_mean, trans_mean; /* mean scores */
    double ratio;           /* trans_mean / held_mean */
    double vel_ref, acc_ref; /* smooth_pct percentiles over the source steps */
    char name[64];          /* gpm_eval_clips: the joint's name */
} gpm_eval_joint_t;

typedef struct {
    int from, to, rank;
    int nnodes, ntrans;     /* nodes, of which transition frames */
    int nseams;
    double seam_vel, seam_acc, inner_vel, inner_acc; /* largest ratios to the references */
    double foot_seam_speed; /* mean contact speed near seams (units per frame), NaN if none */
    int foot_steps;         /* steps that entered foot_seam_speed */
    int smooth_ok;          /* 1 when every seam ratio <= smooth_factor */
} gpm_eval_path_t;

/* A clip to evaluate: as read back from a file. Unknown parts are -1. */
typedef struct {
    const char *name;             /* for the report */
    const gpm_clip_t *clip;
    int source_seq, target_seq;   /* the model's sequences it leaves and enters */
    int lead_in, path_frames, lead_out; /* frames */
    int no_lead;                  /* 1: no lead check, for a loop inside a composed clip (compose.h's
                                   * windows): the same action on both sides, shown throughout */
} gpm_eval_clip_t;

enum {
    GPM_EVAL_FAIL_SEAM = 1, GPM_EVAL_FAIL_SMOOTH = 2, GPM_EVAL_FAIL_FOOT = 4, GPM_EVAL_FAIL_FLOOR = 8,
    GPM_EVAL_FAIL_LEAD = 16, GPM_EVAL_FAIL_SLIDE = 32
};

typedef struct {
    char name[256];
    int nframes;
    double duration, trans_s, lead_in_s, lead_out_s, min_in_s, min_out_s; /* seconds, NaN unknown */
    int ncontact;                 /* point-frames in contact */
    double foot_med, foot_p95, foot_ratio; /* m/s, m/s, over foot_ref */
    double foot_ref;              /* p95 over the sources of the clip's two actions (all if unknown) */
    double floor_mm;              /* deepest below the floor, >= 0 */
    double slide_m;               /* the distance of the clip's worst floor slide (m, weighted as contact.h) */
    double slide_ratio;           /* its distance over slide_ref of its point's kind (0: none) */
    double slide_ref[2];          /* the sources' figure, ankles and toes (gpm_contact_slide_ref over
                                   * the sources of the clip's two actions, all if unknown) */
    double seam_jump;             /* largest seam step over the sources' p99 step */
    double seam_vel, seam_acc, inner_vel, inner_acc;
    unsigned fails;               /* GPM_EVAL_FAIL_* */
    unsigned known;               /* the checks that applied */
} gpm_eval_clipres_t;

typedef struct {
    int njoints;
    gpm_eval_joint_t *joints;     /* owned */
    int npaths;
    gpm_eval_path_t *paths;       /* owned */
    double plaus_all, plaus_3dof, plaus_1dof;
    double seam_vel_ratio, seam_acc_ratio, inner_vel_ratio, inner_acc_ratio; /* max over paths */
    int smooth_fail;              /* paths failing the smoothness check */
    int nfeet;
    int feet[4];                  /* foot joint indices */
    double source_contact_speed;  /* units per frame, NaN if no contact found */
    double seam_contact_speed;    /* pooled over all paths */
    double foot_slide_ratio;
    double mean_len;
    int min_len, max_len;
    double contact_height_units;  /* the height threshold actually used */
    /* gpm_eval_clips only (nclips 0 otherwise) */
    int nclips;
    gpm_eval_clipres_t *clips;    /* owned */
    gpm_feet_t cfeet;             /* feet of the clips' skeleton */
    char cfeet_names[GPM_CONTACT_MAX_POINTS][64];
    double src_foot_med, src_foot_p95; /* m/s over the sources' contact frames */
    double src_step_p99;          /* m: p99 of the sources' per-frame largest joint displacement */
    double foot_ratio_max, floor_mm_max, slide_ratio_max, seam_jump_max, lead_min_s, trans_min_s, trans_max_s;
    int clips_ok;
} gpm_eval_t;

/* One joint's rotation in a pose row of the model's layout: its three exp-map dims (the trajectory
 * joint's: its tilt), each a kept column or a dropped dim's constant. */
typedef struct {
    int joint;
    int col[3];      /* kept column of each exp-map dim, -1 when dropped */
    double fix[3];   /* the constant value of a dropped dim */
} gpm_rotdims_t;

/* The joints of m (skeleton and layout) with at least one kept exp-map dim, in skeleton order:
 * *out (free with free()) of *nout. 0 or GPM_ENOMEM. The graph stage ranks paths by the same
 * joint accelerations eval measures. */
int gpm_eval_rot_dims(const gpm_model_t *m, gpm_rotdims_t **out, int *nout) GPM_RESULT_USED;
/* The joint's rotation matrix in pose row `pose` (the layout's kept dims). */
void gpm_eval_pose_rot(const gpm_rotdims_t *R, const double *pose, double M[9]);
/* Angular velocity (radians per step, body frame) from rotation A to B: log(A^T B). */
void gpm_eval_body_velocity(const double A[9], const double B[9], double w[3]);

void gpm_eval_opts_init(gpm_eval_opts_t *o);
/* 0 or GPM_EUSAGE naming the bad setting. */
int gpm_eval_opts_check(const gpm_eval_opts_t *o) GPM_RESULT_USED;

/* Evaluate m (stage GRAPH or later, with skeleton, layout and Y). *out: free with
 * gpm_eval_destroy. Returns 0, GPM_EUSAGE (stage, no skeleton/layout/Y), GPM_EDATA (node ids out
 * of range), GPM_ENUM, GPM_ENOMEM. */
int gpm_eval_run(const gpm_model_t *m, const gpm_eval_opts_t *o, gpm_eval_t **out) GPM_RESULT_USED;
void gpm_eval_destroy(gpm_eval_t *e);

/* Evaluate the n clips (see THE CLIPS AS WRITTEN above) against the sources of m (stage FIT or
 * later, with skeleton, layout and Y). Each clip must have the skeleton the model's sources get
 * when written as BVH. *out: free with gpm_eval_destroy; joints and the smoothness maxima are
 * filled from the clips, paths is empty. 0, GPM_EUSAGE, GPM_EDATA (a clip of another skeleton,
 * naming it), GPM_ENOMEM, GPM_ENUM. */
int gpm_eval_clips(const gpm_model_t *m, const gpm_eval_opts_t *o, const gpm_eval_clip_t *clips, int n,
                   gpm_eval_t **out) GPM_RESULT_USED;
/* The report of gpm_eval_clips: per-joint table, one row per clip with its verdict, a summary, then
 * the machine-readable line "eval" + TAB key=value: clips clips_ok plaus_all plaus_3dof plaus_1dof
 * seam_vel_ratio seam_acc_ratio inner_vel_ratio inner_acc_ratio seam_jump_ratio foot_p95_ratio
 * floor_mm slide_ratio lead_min_s trans_min_s trans_max_s (reals %.4f, or "na(why)"). 0 or
 * GPM_ENOMEM. */
int gpm_eval_clips_report(const gpm_eval_t *e, gpm_str_t *out) GPM_RESULT_USED;
/* A clip's verdict as the report prints it: "ok", or "FAIL:" and the failed checks (seam, smooth,
 * foot, floor, lead, slide), comma-separated, into buf (n bytes). */
void gpm_eval_verdict(unsigned fails, char *buf, size_t n);

/* Append the human-readable report (joint and path tables) followed by the machine-readable
 * line (see gpm_eval_line). m is the model e was computed from (for names). 0 or GPM_ENOMEM. */
int gpm_eval_report(const gpm_eval_t *e, const gpm_model_t *m, gpm_str_t *out) GPM_RESULT_USED;
/* Append the one machine-readable line, "eval" then TAB-separated key=value pairs in this fixed
 * order: plaus_all plaus_3dof plaus_1dof seam_vel_ratio seam_acc_ratio inner_vel_ratio
 * inner_acc_ratio smooth_fail foot_slide_ratio paths mean_len min_len max_len, then '\n'.
 * Reals as %.4f ("nan" when undefined). 0 or GPM_ENOMEM. */
int gpm_eval_line(const gpm_eval_t *e, gpm_str_t *out) GPM_RESULT_USED;

/* Where node `node` of a path of m comes from (m at stage GRAPH or later; REFIT: rows of
 * refit.Y/X; else the augmented set [X; candidates' latent rows]). pose (D values) and latent
 * (q values) may be NULL. *segment: sequence index for a sample row, nseq + candidate index for a
 * candidate row, nseq + ncandidates for a refit extra row; *row: the row within that segment
 * (sample rows: within the sequence; refit extra rows: row - nbase). Returns 0, GPM_EDATA (id out
 * of range). */
int gpm_eval_node(const gpm_model_t *m, int node, double *pose, double *latent, int *segment,
                  int *row) GPM_RESULT_USED;

#endif
