/* track.h: pose tracking with a model as the motion prior (Ukita & Kanade, Sec. 7.1), the
 * experiment of `gpmgm track`.
 *
 * A particle filter in the latent space: at every frame each particle moves by f_D plus its
 * predictive noise, x' = mean_D(x) + sqrt(var_D(x) + 1/beta_D + (diffusion * spacing)^2) e,
 * e ~ N(0, I) (beta_D the dynamics noise precision, spacing below; diffusion 0 is the paper's
 * filter), is weighted against the frame's observation, and the particles are resampled
 * systematically (src/particle.h); the estimate is the weighted mean of the particles' f_O poses
 * (or f_O of their weighted mean: gpm_track_estimate_t). At the first frame
 * the particles are drawn from the model's training latent points weighted by the same
 * likelihood, each moved by N(0, (spacing/2)^2) so that no two coincide.
 *
 * Adaptive process noise (diffusion_auto): the extra noise is a mixture of levels, spacings
 * diffusion_lo .. diffusion_hi in steps of at most a factor 2 (1, 2, 4); each particle draws its
 * level from the current shares, and after the frame is weighted the shares take one EM step
 * towards the mixture that best predicted the observation (gpm_particle_mixture_update, each level
 * kept at GPM_TRACK_MIN_SHARE at least). Where f_D explains the motion the narrow level's particles
 * carry the weight and the filter leans on the prior; where the motion leaves f_D's flow (a change
 * of action the flow does not carry, another tempo) the wide level's do and the shares widen
 * within a frame or two. diffusion_lo == diffusion_hi is the fixed diffusion.
 *
 * Observations are made from a clip of real capture (never one of the training frames):
 *  - 3d: each joint's 3-D position plus N(0, noise^2) per coordinate, each joint missing in a frame
 *        with probability `missing` (a multi-view reconstruction);
 *  - 2d: each joint projected into a virtual pinhole camera plus N(0, pixel_noise^2) per pixel
 *        coordinate (a single view).
 * Positions are of the pose without its place on the floor (gpm_feature_pose_positions: the
 * trajectory joint at the planar origin facing heading 0); the camera stands in that frame,
 * cam_distance in front of the figure turned cam_azimuth about the up axis, at cam_height, looking
 * horizontally: the filter tracks the pose, not the path over the floor.
 *
 * Likelihood, weight exp(-v l) either way:
 *  - regress (the paper's): a GP regression f_FO^-1 from the observation features of the model's
 *    training poses to their latent points (the inverse-map kernel of gp.h); a missing joint is
 *    filled with the joint of f_O of the predicted particles' mean; l = |x - f_FO^-1(obs)|^2 /
 *    (lik_spacings * spacing)^2, spacing the median nearest-neighbour distance of the training
 *    latent points;
 *  - direct: each particle's f_O pose through the skeleton (and the camera for 2d) compared with
 *    the observed joints: l = the mean over the observed joints of |residual|^2 / lik_sigma^2,
 *    a 2-D residual taken back to millimetres at the camera distance (pixels * distance / focal).
 * Errors are the RMS over joints of the 3-D position error of the estimate, in millimetres
 * (through the skeleton's unit). A model without a skeleton (a text-matrix fit) is tracked on its
 * pose dims themselves: each dim a 1-D "joint", observed with noise (3d only), errors in its units.
 *
 * Randomness: one gpm_rng_t per tracked clip, seeded from --seed and the clip's name; the same
 * model, clip, options and seed give the same figures. */
#ifndef GPM_TRACK_H
#define GPM_TRACK_H

#include "annotations.h"
#include "matrix.h"
#include "model.h"
#include "rng.h"
#include "skeleton.h"
#include "strbuf.h"

typedef enum { GPM_TRACK_3D = 0, GPM_TRACK_2D = 1 } gpm_track_features_t;

/* The generator seed of one tracked clip: --seed mixed with the clip's name (FNV-1a), so two
 * clips of one run draw independent streams and a clip's figures do not depend on the others. */
uint64_t gpm_track_seed(unsigned long seed, const char *name);
typedef enum { GPM_TRACK_REGRESS = 0, GPM_TRACK_DIRECT = 1 } gpm_track_lik_t;
/* AUTO: POSE with the direct likelihood (it has every particle's pose already, and tracks better
 * there: README "Tracking"), LATENT with the paper's regress likelihood, whose broad weights
 * average poses round a cycle's curve towards its inside (tests/test_track.c test_cycle_tracks). */
typedef enum { GPM_TRACK_EST_LATENT = 0, GPM_TRACK_EST_POSE = 1, GPM_TRACK_EST_AUTO = 2 } gpm_track_estimate_t;

/* The least share of the adaptive proposal's every level: 5%, about 13 of 256 particles, enough
 * that a jump is caught by some of them in the frame it happens. */
#define GPM_TRACK_MIN_SHARE 0.05

typedef struct {
    int particles;                 /* [256] */
    gpm_track_features_t features; /* [3d] */
    gpm_track_lik_t likelihood;    /* [direct] */
    double noise_mm;               /* 3d: observation noise per coordinate, mm [20] */
    double missing;                /* 3d: probability that a joint is missing in a frame [0.1] */
    double pixel_noise;            /* 2d: noise per pixel coordinate [2] */
    double cam_distance;           /* 2d: metres from the figure [4] */
    double cam_azimuth;            /* 2d: degrees about the up axis from straight in front [30] */
    double cam_height;             /* 2d: metres above the floor plane of the root [1] */
    double focal;                  /* 2d: focal length, pixels [1000] */
    double v;                      /* likelihood exp(-v l) [1] */
    double lik_spacings;           /* regress: latent scale of l, in median NN spacings [2] */
    double diffusion;              /* extra process noise, sd in median NN spacings [4] */
    int diffusion_auto;            /* adapt the extra noise per frame instead (below) [0] */
    double diffusion_lo, diffusion_hi; /* auto: the ladder's ends, spacings [1, 4] */
    double lik_sigma;              /* direct: residual scale of l, mm [20] */
    double window;                 /* seconds either side of a transition counted around it [0.5] */
    int diagnose;                  /* record the particles' nearest actions per frame [1] */
    gpm_track_estimate_t estimate; /* the frame's pose: f_O of the particles' weighted mean, or
                                    * the weighted mean of their f_O poses (the posterior mean of
                                    * the pose, which a posterior split between two actions or a
                                    * path does not pull onto a point between them) [auto] */
} gpm_track_opts_t;

void gpm_track_opts_init(gpm_track_opts_t *o);
/* 0, or GPM_EUSAGE naming the bad setting. */
int gpm_track_opts_check(const gpm_track_opts_t *o) GPM_RESULT_USED;

typedef struct gpm_tracker gpm_tracker_t;

/* A tracker for model m (any stage; the refit maps when it has them, as gpm_prior_init). m is not
 * kept. *out: free with gpm_tracker_destroy. Returns 0, GPM_EUSAGE (2d without a skeleton or a
 * length unit, settings), GPM_EDATA, GPM_ENUM, GPM_ENOMEM. */
int gpm_tracker_init(const gpm_model_t *m, const gpm_track_opts_t *o, gpm_tracker_t **out) GPM_RESULT_USED;
void gpm_tracker_destroy(gpm_tracker_t *t);

/* Joints (observed points) and the coordinates of one observed point (3 or 2; 1 for a matrix
 * model). */
int gpm_tracker_points(const gpm_tracker_t *t);
int gpm_tracker_obs_dim(const gpm_tracker_t *t);
/* The model's actions, in order of first appearance among its sequences. */
int gpm_tracker_nactions(const gpm_tracker_t *t);
const char *gpm_tracker_action(const gpm_tracker_t *t, int a);
/* The action of an annotated phase: the action of that name, else the one named by the phase's
 * part before its first '_' (jump_takeoff -> jump), else -1 (not a trained action). */
int gpm_tracker_phase_action(const gpm_tracker_t *t, const char *phase);
/* Millimetres per skeleton unit (1 for a matrix model: errors in its own units). */
double gpm_tracker_unit_mm(const gpm_tracker_t *t);

/* The true 3-D joint positions of a clip (nframes x 3*points, skeleton units) into *truth (a new
 * matrix). The clip is resampled to the model's frame rate first when its rate differs; *nframes
 * receives the frames tracked. Returns 0, GPM_EUSAGE (the clip's skeleton is not the model's),
 * GPM_ENOMEM. */
int gpm_track_truth_clip(const gpm_tracker_t *t, const gpm_clip_t *clip, gpm_mat_t *truth) GPM_RESULT_USED;
/* The same from pose rows in the model's kept dims (a matrix model: the rows themselves). */
int gpm_track_truth_rows(const gpm_tracker_t *t, const gpm_mat_t *rows, gpm_mat_t *truth) GPM_RESULT_USED;
/* Observations of truth: obs (a new nframes x points*obs_dim matrix) and *mask (nframes * points
 * bytes, 1 = observed, malloc'd). Draws from rng. Returns 0, GPM_ENOMEM. */
int gpm_track_observe(const gpm_tracker_t *t, const gpm_mat_t *truth, gpm_rng_t *rng, gpm_mat_t *obs,
                      unsigned char **mask) GPM_RESULT_USED;

typedef struct {
    int nframes, nactions;
    gpm_mat_t pose;   /* nframes x D estimated poses (kept dims, raw) */
    gpm_mat_t xmean;  /* nframes x q weighted means */
    gpm_mat_t joints; /* nframes x 3*points estimated joint positions (skeleton units) */
    double *err;      /* nframes: RMS joint-position error (mm; a matrix model's units) */
    double *ess;      /* nframes: effective sample size of the weights */
    double *loglik;   /* nframes: log of the frame's predictive likelihood, the log mean of the
                       * predicted particles' likelihoods exp(-v l) (frame 1: of the training
                       * points'); its sum is the filter's log evidence of the clip */
    double *diff;     /* nframes: RMS extra noise, spacings, of the next frame's proposal (the
                       * fixed diffusion, or sqrt(sum alpha_l K_l^2) after this frame's update) */
    int *act;         /* nframes: action of the training point nearest the estimate, -1 a
                       * transition point of the refit (diagnose only, else all -1) */
    double *share;    /* nframes x nactions, row-major: the particles' share whose nearest training
                       * point has that action (diagnose only, else 0) */
} gpm_track_result_t;

void gpm_track_result_destroy(gpm_track_result_t *r);

/* Track one sequence: obs and mask as from gpm_track_observe, truth for the errors. res is filled
 * (destroy it with gpm_track_result_destroy, also after a failure). Returns 0, GPM_EUSAGE (sizes),
 * GPM_ENUM (every particle's weight zero), GPM_ENOMEM. */
int gpm_track_run(gpm_tracker_t *t, const gpm_mat_t *obs, const unsigned char *mask, const gpm_mat_t *truth,
                  gpm_rng_t *rng, gpm_track_result_t *res) GPM_RESULT_USED;

/* A change of phase inside a tracked clip. */
typedef struct {
    double time;        /* seconds from the clip's first frame */
    int frame;          /* the new phase's first frame in the trial's numbering (1-based) */
    int from, to;       /* actions (gpm_tracker_phase_action), -1 when not trained */
    const char *from_phase, *to_phase; /* borrowed from the annotations */
} gpm_track_change_t;

/* The phase changes of trial `trial` strictly inside source frames first..last (1-based,
 * inclusive; last 0 = to the trial's end) of a clip captured at src_fps. *out: malloc'd (free()),
 * *n entries, in time order. A change counts around transitions when both actions are trained
 * and differ. Returns 0, GPM_EDATA (the trial is not annotated), GPM_ENOMEM. */
int gpm_track_changes(const gpm_tracker_t *t, const gpm_annotations_t *a, const char *trial, long first, long last,
                      double src_fps, gpm_track_change_t **out, int *n) GPM_RESULT_USED;

/* 1 for frame time `time` (seconds) within window of a change that counts. */
int gpm_track_near_change(const gpm_track_change_t *c, int n, double window, double time);

/* What is known of one tracked frame beyond the filter: where it is in the trial. */
typedef struct {
    int src;            /* frame in the trial's numbering (1-based) */
    const char *phase;  /* annotated phase (borrowed), NULL when not annotated */
    int act;            /* its action (gpm_tracker_phase_action), -1 untrained or unknown */
    int near;           /* within the window of a change that counts */
} gpm_track_frame_t;

/* Frames 0..T-1 of a clip tracked at frame_time seconds per frame that starts at source frame
 * `first` of trial `trial` captured at src_fps: out (T entries). a may be NULL (no annotations:
 * phases NULL, nothing near). changes as from gpm_track_changes. */
void gpm_track_frames(const gpm_tracker_t *t, const gpm_annotations_t *a, const char *trial, long first,
                      double src_fps, double frame_time, int T, const gpm_track_change_t *changes, int nchanges,
                      double window, gpm_track_frame_t *out);

/* Pooled figures over frames of one or more clips: add each clip with gpm_track_score_add. */
typedef struct {
    double se_all, se_near; /* sums of squared per-frame RMS errors */
    int n_all, n_near;
    int hits, nlab;         /* frames whose estimate's nearest action is the annotated one, of the
                             * frames with a trained annotated action */
    int hits_near, nlab_near;
    double ess;             /* sum of effective sample sizes */
} gpm_track_score_t;

void gpm_track_score_add(gpm_track_score_t *s, const gpm_track_result_t *r, const gpm_track_frame_t *fr);
/* RMS over the frames counted (the square root of the mean squared per-frame RMS): all frames, or
 * those around transitions; NaN when none. */
double gpm_track_score_rms(const gpm_track_score_t *s, int near);

/* Training frames of m that a clip of source `path`, frames first..last (1-based; last 0 = to
 * its end), would share: 0 when none, else GPM_EUSAGE naming the training sequence and the
 * frames. Sources are compared by trial name (gpm_annotations_trial_of), so a copy under another
 * folder counts as the same trial. */
int gpm_track_check_disjoint(const gpm_model_t *m, const char *path, long first, long last) GPM_RESULT_USED;

#endif
