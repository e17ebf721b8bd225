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
 * "nan". */
#ifndef GPM_EVAL_H
#define GPM_EVAL_H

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
} gpm_eval_opts_t;

typedef struct {
    int joint;              /* skeleton joint index */
    int dof;                /* rotation channels in the original skeleton (see above) */
    int ntrain, nheld, ntrans;
    double lengthscale;
    double held_mean, trans_mean; /* mean scores */
    double ratio;           /* trans_mean / held_mean */
    double vel_ref, acc_ref; /* smooth_pct percentiles over the source steps */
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
} gpm_eval_t;

void gpm_eval_opts_init(gpm_eval_opts_t *o);
/* 0 or GPM_EUSAGE naming the bad setting. */
int gpm_eval_opts_check(const gpm_eval_opts_t *o) GPM_RESULT_USED;

/* Evaluate m (stage GRAPH or later, with skeleton, layout and Y). *out: free with
 * gpm_eval_destroy. Returns 0, GPM_EUSAGE (stage, no skeleton/layout/Y), GPM_EDATA (node ids out
 * of range), GPM_ENUM, GPM_ENOMEM. */
int gpm_eval_run(const gpm_model_t *m, const gpm_eval_opts_t *o, gpm_eval_t **out) GPM_RESULT_USED;
void gpm_eval_destroy(gpm_eval_t *e);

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
