/* constrain.h: stage 3, the topologically-constrained refit (Urtasun et al., ICML 2008), and the
 * figures that say whether it worked. See constrain.c for the exact prior. */
#ifndef GPM_CONSTRAIN_H
#define GPM_CONSTRAIN_H

#include "model.h"
#include "particles.h"
#include "pipeline.h"

/* Per-action quality of a model's latent space, and how close its constraint pairs lie. */
typedef struct {
    int nactions;
    char labels[16][64];  /* action labels in order of first appearance (gpm_model_actions) */
    double recon[16];     /* per action: |E[f_O(x_t)] - y_t|^2 summed over its frames, over the sum
                           * of |y_t - mean|^2 (the model's reconstruction of its training poses) */
    double onestep[16];   /* per action: |E[f_D(x_t)] - x_{t+1}|^2 summed, over the sum of
                           * |x_{t+1} - x_t|^2 (relative, so a rescaled latent space scores the same) */
    double recon_loo[16]; /* the same two held out: each frame predicted by the GP without it */
    double onestep_loo[16];
    double recon_fit[16];   /* the same with the model's own mean at its training points */
    double onestep_fit[16];
    double pair_max;      /* largest latent distance of a constrained pair */
    double pair_mean;
    double nn_median;     /* median nearest-neighbour distance of the latent points */
} gpm_constrain_figures_t;

/* Issue 10's criterion for a constrained refit, against the unconstrained refit of the same fit:
 *  (a) every pair's latent distance over the median latent NN spacing is at most a third of its
 *      pose distance over the median pose NN spacing (pair_ratio_max <= GPM_CONSTRAIN_PAIR_RATIO);
 *  (b) every action's in-sample reconstruction and one-step errors grow by at most 20%
 *      (recon_growth_max, onestep_growth_max <= GPM_CONSTRAIN_GROWTH).
 * The third part, (c), needs particles, not figures: gpm_constrain_reach below. */
#define GPM_CONSTRAIN_PAIR_RATIO (1.0 / 3.0)
#define GPM_CONSTRAIN_GROWTH 1.2
typedef struct {
    double pair_ratio_max;      /* max over pairs of (|x_a - x_b| / latent NN) / (|y_a - y_b| / pose NN) */
    double recon_growth_max;    /* max over actions of after.recon / before.recon */
    double onestep_growth_max;  /* the same for the one-step error */
    double recon_loo_growth_max, onestep_loo_growth_max; /* the same held out (reported, not judged:
                                 * a pair row's held-out prediction comes from its partner) */
    int met;                    /* (a) and (b) hold */
} gpm_constrain_criterion_t;

/* The criterion for model m (the constrained refit; its X, and its Y for the pose distances),
 * its figures `after` and the unconstrained refit's `before` (same actions), over the pairs.
 * Returns 0, GPM_EUSAGE (figures of different actions) or GPM_ENOMEM. */
int gpm_constrain_criterion(const gpm_model_t *m, int npairs, const int (*pairs)[2], const gpm_constrain_figures_t *before,
                            const gpm_constrain_figures_t *after, gpm_constrain_criterion_t *out) GPM_RESULT_USED;

/* (c): particle reachability between the paired actions (the actions a constraint pair joins) is
 * higher than the unconstrained fit's. "Between a and b" is one figure for the pair, as the pull
 * is one for both directions: the share of the 2n particles of a and b (gpm_particles_run, n from
 * each) that reached the other action, (reached[a][b] + reached[b][a]) / 2. Higher is strictly
 * higher, for every joined pair of actions (0% against 0% is not met). */
#define GPM_CONSTRAIN_MAX_APAIRS (GPM_PARTICLES_MAX_ACTIONS * (GPM_PARTICLES_MAX_ACTIONS - 1) / 2)
typedef struct {
    int napairs;                        /* pairs of actions joined by a constraint pair */
    int a[GPM_CONSTRAIN_MAX_APAIRS], b[GPM_CONSTRAIN_MAX_APAIRS]; /* a < b, action indices */
    double before_ab[GPM_CONSTRAIN_MAX_APAIRS], before_ba[GPM_CONSTRAIN_MAX_APAIRS]; /* the fit's */
    double after_ab[GPM_CONSTRAIN_MAX_APAIRS], after_ba[GPM_CONSTRAIN_MAX_APAIRS];   /* the refit's */
    double margin;                      /* min over joined pairs of after - before (both the mean of
                                         * the two directions); > 0 is met */
    int met;
} gpm_constrain_reach_t;

/* (c) for model m's constraint pairs (rows) from the particle results of the fit (`before`) and
 * of the constrained refit (`after`), both of m's actions. Returns 0 or GPM_EUSAGE. */
int gpm_constrain_reach(const gpm_model_t *m, int npairs, const int (*pairs)[2], const gpm_particles_result_t *before,
                        const gpm_particles_result_t *after, gpm_constrain_reach_t *out) GPM_RESULT_USED;

/* --constrain-weight auto: the stage refits with each weight of this ladder (smallest first) and
 * keeps the first that meets (a), (b) and (c); (c) is measured only where (a) and (b) hold. When
 * none meets all three it says so and keeps GPM_CONSTRAIN_WEIGHT_DEFAULT. */
#define GPM_CONSTRAIN_WEIGHT_DEFAULT 1e3
#define GPM_CONSTRAIN_LADDER {1e2, 3e2, 1e3, 3e3, 1e4, 3e4, 1e5, 3e5}
#define GPM_CONSTRAIN_LADDER_MAX 16

/* One weight the search tried. */
typedef struct {
    double weight;
    gpm_constrain_criterion_t crit; /* (a), (b) */
    int reach_measured;             /* (c) was measured (only where (a) and (b) hold) */
    gpm_constrain_reach_t reach;    /* (c) */
    int met;                        /* all three */
} gpm_constrain_try_t;

typedef struct {
    int ntries;
    gpm_constrain_try_t tries[GPM_CONSTRAIN_LADDER_MAX];
    int chosen;    /* index into tries of the kept weight, -1: none met, the default was kept */
    double weight; /* the weight the model was refitted with */
} gpm_constrain_search_t;

/* The constrain stage with --constrain-weight auto on ladder[0..nl-1] (smallest first; NULL: the
 * default ladder), reachability by gpm_particles_run with po (NULL: gpm_particles_opts_init's,
 * the figures `gpmgm particles MODEL` prints). out (may be NULL) gets every weight's figures.
 * gpm_stage_constrain calls this when o->constrain_weight is GPM_CONSTRAIN_WEIGHT_AUTO. */
int gpm_stage_constrain_auto(gpm_model_t *m, const gpm_pipeline_opts_t *o, const double *ladder, int nl,
                             const gpm_particles_opts_t *po, gpm_constrain_search_t *out) GPM_RESULT_USED;

/* Compute the figures for model m with constraint pairs (rows) pairs[0..npairs-1]. */
int gpm_constrain_figures(const gpm_model_t *m, int npairs, const int (*pairs)[2],
                          gpm_constrain_figures_t *out) GPM_RESULT_USED;
/* The end points of m as row pairs (malloc'd, *npairs entries); duplicates removed, and loops (an
 * end point from a sequence to itself, --loops) left out: they are not pulled together. */
int gpm_constrain_pairs(const gpm_model_t *m, int (**pairs)[2], int *npairs) GPM_RESULT_USED;

#endif
