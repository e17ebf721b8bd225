/* pipeline.h: the GPMGM pipeline (Ukita & Kanade, Sec. 6): one stage per file in pipeline/, each
 * reading a model at the previous stage and raising it to its own (formats/model.h, gpm_stage_t).
 *
 *   fit          clips grouped by action -> GPDM on all actions together          (pipeline/fit.c)
 *   endpoints    local minima of eq. (1) over frame pairs of different actions     (endpoints.c)
 *   constrain    topologically-constrained refit pulling end-point pairs together   (constrain.c)
 *   interpolate  blended candidate segments around each end-point pair, S frames   (interpolate.c)
 *   project      candidate poses -> latent points by f_O^-1                        (project.c)
 *   graph        latent motion graph of eq. (2), Dijkstra between sample poses     (graph_stage.c)
 *   prune        top N^p paths per ordered action pair, and only their candidates   (prune.c)
 *   refit        f_O and f_D recomputed with the kept points (sample X fixed)      (refit.c)
 *   export       one BVH per kept path plus an index file                          (export.c)
 *
 * Every stage takes the whole settings struct, so `gpmgm build` and the single-stage commands
 * mean the same thing by each option.
 *
 * Conventions every stage relies on:
 *  - m->Y holds the training rows UNCENTRED, in the layout's kept dims; the pose mean is derived
 *    (gpm_model_pose_mean). Candidate poses are in the same space.
 *  - Latent node ids (graph, paths): before REFIT they index the augmented set
 *    [X rows 0..N-1; then every candidate's latent rows, candidates in order]. The prune stage
 *    drops the candidates no kept path runs through (unless prune.keep_candidates), keeping the
 *    others in order, and renumbers the nodes, so this holds for the candidates left. The refit stage
 *    rebuilds refit.X = [X; the kept paths' candidate points, in path order, each once] and
 *    renumbers paths[].nodes to rows of refit.X (prior.c relies on this for f_D's extra edges).
 *  - A path starts at a sample row of the source sequence within S frames of its end point and
 *    ends at a sample row of the target sequence within S frames of the other end point.
 *  - Stages never print; progress goes through gpm_log. */
#ifndef GPM_PIPELINE_H
#define GPM_PIPELINE_H

#include "endpoint_search.h"
#include "gpdm.h"
#include "mocap.h"
#include "graph.h"
#include "model.h"
#include "path_rank.h"

/* The three motion priors of the paper's Sec. 7, built from the same input. */
typedef enum {
    GPM_METHOD_GPDM = 0,    /* plain GPDM, no transitions (stops after fit) */
    GPM_METHOD_TGPDM_MG,    /* T-GPDM + observation-space motion graph (Kovar-style point-cloud
                             * distance over the same candidates): the paper's baseline (b) */
    GPM_METHOD_GPMGM        /* the latent motion graph of eq. (2) */
} gpm_method_t;

typedef enum { GPM_INTERP_SLERP = 0, GPM_INTERP_EXPMAP = 1 } gpm_interp_t;

/* constrain_weight's value for `--constrain-weight auto` (constrain.h). */
#define GPM_CONSTRAIN_WEIGHT_AUTO (-1.0)

/* Where the constrained refit starts (constrain.c). */
typedef enum {
    GPM_CSTART_FIT = 0,     /* the unconstrained fit's latent points */
    GPM_CSTART_ISOMAP       /* Isomap over a neighbour graph holding the pairs (src/embed.h) */
} gpm_cstart_t;

typedef struct {
    gpm_method_t method;          /* [GPM_METHOD_GPMGM] */
    /* fit */
    double fps;                   /* clips resampled to this rate before fitting, 0 = keep [30] */
    int iters;                    /* optimiser iterations [300] */
    int balanced;                 /* lambda = D/q [0] */
    int checkpoint_every;         /* restart L-BFGS (and save the checkpoint) every K iterations;
                                   * 0 = one run, no checkpoints [0] (gpdm.h gpm_gpdm_state_t) */
    int holdout_every;            /* stop the fit on held-out frames: check every K iterations, 0 = off
                                   * [10] (gpdm.h holdout_every) */
    int holdout_patience;         /* checks without improvement before the stop [3] */
    const char *checkpoint;       /* checkpoint file, rewritten atomically at each restart [NULL] */
    const char *resume;           /* continue the fit from this checkpoint [NULL] */
    gpm_gpdm_objective_t objective; /* what fit and constrain optimise (src/gpdm.h)
                                   * [GPM_GPDM_OBJ_FIXED] */
    int approx;                   /* GPM_APPROX_* of src/sgp.h for f_O and f_D [GPM_APPROX_AUTO: dense
                                   * up to GPM_APPROX_AUTO_MAX_DENSE frames, FITC beyond] */
    int inducing;                 /* inducing inputs M of a sparse fit (at most N) [256] */
    /* endpoints */
    gpm_endpoints_opts_t endpoints;
    int loops;                    /* also loops: end points (and so paths) from each sequence back
                                   * into itself, at least 2S + 1 frames back (so the graph's
                                   * windows do not overlap); no constraint pairs (gpm compose) [0] */
    /* constrain */
    int constrain_iters;          /* [200] */
    double constrain_weight;      /* pull on the end-point pairs; 0 = constrain.h's default,
                                   * GPM_CONSTRAIN_WEIGHT_AUTO = search its criterion [0] */
    gpm_cstart_t constrain_start; /* [GPM_CSTART_FIT] */
    /* interpolate */
    int S;                        /* sample frames before and after each end point [30] */
    gpm_interp_t interp;          /* [GPM_INTERP_SLERP] */
    int max_candidates;           /* cap on interpolated segments, the nearest to each end point
                                   * kept; it bounds the graph's size and time [300] */
    /* graph */
    gpm_mgraph_opts_t graph;
    int graph_free;               /* gpmgm: 1 = the paper's graph, any nearby latent points join
                                   * (samples of any action, points of different candidates);
                                   * 0 = a path runs along one candidate [0] */
    double w_accel;               /* gpmgm: weight of the path's largest joint acceleration (and
                                   * seam speed) over the sources' p99 next to eq. (2)'s mean
                                   * junction cost (graph_stage.h) [10] */
    /* prune */
    gpm_prune_opts_t prune;        /* per_pair is N^p [1]; keep_candidates [0] */
    /* export */
    int lead_in, lead_out;        /* source / target frames around each transition [30, 30] */
    double lead_in_s, lead_out_s; /* the same in seconds when given with a unit ("1s"); < 0 = use
                                   * the frame counts above [-1, -1] */
    double min_action_s;          /* seconds of each clip kept clear of transitions at both of its
                                   * ends, so that each action is on screen (a third of a clip
                                   * shorter than three times this) [0.5] */
    int min_action_frames;        /* the same in frames when given so ("15f"); < 0 = seconds [-1] */
    int decode_fo;                /* export: 1 = the path's poses are f_O's mean at its latent
                                   * points (the refitted model's own motion, paper Sec. 5-6);
                                   * 0 = the stored poses of its nodes [0] */
    int foot_fix;                 /* hold planted feet in every exported clip (footplant.h) [1] */
    const char *feet;             /* foot joints, "ANKLE[+TOE],..." (contact.h); NULL = by name */
    double out_unit_m;            /* metres per length unit of the written clips; 0 = metres for
                                   * ASF/AMC input, the input's own unit for BVH (bvh.h) [0] */
    unsigned long seed;           /* [1] */
} gpm_pipeline_opts_t;

/* --approx auto keeps the exact GPs up to this many frames (README "Sparse fits" has the timings
 * behind it). */
#define GPM_APPROX_AUTO_MAX_DENSE 2000
/* The approximation a fit of N frames uses under these settings (never GPM_APPROX_AUTO). */
int gpm_pipeline_approx(const gpm_pipeline_opts_t *o, int N);

void gpm_pipeline_opts_init(gpm_pipeline_opts_t *o);
/* 0, or GPM_EUSAGE with a message naming the bad setting. */
int gpm_pipeline_opts_check(const gpm_pipeline_opts_t *o) GPM_RESULT_USED;

/* Frames at each end of sequence q of m that no end point, candidate leave/enter frame or path
 * end may use (o->min_action_s, or _frames, at the model's frame rate; ceil(nframes / 3) for a
 * clip shorter than three times that). A transition then leaves and enters at frames in
 * [margin, nframes - 1 - margin]. */
int gpm_pipeline_min_action(const gpm_model_t *m, const gpm_pipeline_opts_t *o, int q);
/* The same from the two settings themselves (seconds, frames < 0 = use seconds). */
int gpm_min_action_frames(const gpm_model_t *m, double seconds, int frames, int q);

/* One clip of the training set: its action label and its spec (PATH[:FIRST-LAST]). */
typedef struct {
    const char *action;
    const char *spec;
} gpm_fit_clip_t;

/* Each stage returns 0 or a negative status with the message recorded; on failure the model may
 * be partly changed and must not be saved. Each checks that m->stage is the one it follows. */
int gpm_stage_fit(const gpm_fit_clip_t *clips, int nclips, const gpm_mocap_opts_t *mo,
                  const gpm_pipeline_opts_t *o, gpm_model_t **out) GPM_RESULT_USED;
/* The same from clips in memory (already at the wanted frame rate; o->fps is ignored), each with
 * its action label; the clips are not kept. Sequences keep the clips' order. */
int gpm_stage_fit_clips(const gpm_clip_t *const *clips, const char *const *actions, int nclips,
                        const gpm_pipeline_opts_t *o, gpm_model_t **out) GPM_RESULT_USED;
int gpm_stage_endpoints(gpm_model_t *m, const gpm_pipeline_opts_t *o) GPM_RESULT_USED;
int gpm_stage_constrain(gpm_model_t *m, const gpm_pipeline_opts_t *o) GPM_RESULT_USED;
int gpm_stage_interpolate(gpm_model_t *m, const gpm_pipeline_opts_t *o) GPM_RESULT_USED;
int gpm_stage_project(gpm_model_t *m, const gpm_pipeline_opts_t *o) GPM_RESULT_USED;
int gpm_stage_graph(gpm_model_t *m, const gpm_pipeline_opts_t *o) GPM_RESULT_USED;
int gpm_stage_prune(gpm_model_t *m, const gpm_pipeline_opts_t *o) GPM_RESULT_USED;
int gpm_stage_refit(gpm_model_t *m, const gpm_pipeline_opts_t *o) GPM_RESULT_USED;
/* The part of refit model m's path k that f_D chains: its nodes h+1 .. t-1, entered from frame ra
 * of the source sequence and left into frame rb of the target (rows of refit.X). Nodes h and t
 * are the last of the path's leading run within eps of a frame of its source sequence and the
 * first of its trailing run within eps of its target's (a candidate's blend starts and ends as
 * copies of those frames), ra and rb the frames nearest them. A path that never leaves, and any
 * path when eps <= 0, is chained whole: h = 0, t = nnodes - 1, ra, rb its end nodes. 0 or
 * GPM_EDATA (a node outside refit.X). */
int gpm_refit_path_span(const gpm_model_t *m, int k, double eps, int *h, int *t, int *ra, int *rb) GPM_RESULT_USED;
/* The refit stage's choice of f_D's inverse width for refit model m (exact GPs), into
 * m->refit.thetad[1]: of m->thetad[1] times 1, 2.5, 5, 10, 15 and 25, the one with the smallest
 * ln(held-out one-step error of the actions' pairs) + ln(the same of the paths' pairs) (R&W eq.
 * 5.12, each pooled relative to its squared steps); the fit's own when the model has no path
 * pairs. 0, GPM_ENUM or GPM_ENOMEM. */
int gpm_refit_choose_width(gpm_model_t *m) GPM_RESULT_USED;
/* One BVH per kept path into outdir, named <from>-<to>-<k>.bvh, then the index file (written
 * last and atomically: it is the make target). */
int gpm_stage_export(const gpm_model_t *m, const gpm_pipeline_opts_t *o, const char *outdir,
                     const char *index_path) GPM_RESULT_USED;

#endif
