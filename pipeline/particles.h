/* particles.h: the model as a motion prior, measured in its latent space: the mean rollout of f_D
 * from each action's first frame (does the flow carry the motion?) and the reachability
 * experiment of Ukita & Kanade's Sec. 3.2 (do particles moved by f_D reach another action?).
 *
 * Both use the maps a model conditions on (prior.h, GPM_PRIOR_AUTO: after `refit` the kept
 * paths' points and edges join the samples'). The refit's path points belong to no action. */
#ifndef GPM_PARTICLES_H
#define GPM_PARTICLES_H

#include "gp.h"
#include "model.h"
#include "particle.h"
#include "rng.h"

#define GPM_PARTICLES_MAX_ACTIONS 16

/* Action labels of a model in order of first appearance (gpm_model_seq_actions), and each
 * sequence's index into them (seq_action: m->nseq values, may be NULL). Returns the number of
 * labels, or GPM_EDATA when there are more than GPM_PARTICLES_MAX_ACTIONS. */
int gpm_model_actions(const gpm_model_t *m, char (*labels)[64], int *seq_action) GPM_RESULT_USED;


/* Mean rollout of f_D per action (the figures of issue 10, section 3). */
typedef struct {
    int nactions;
    char labels[GPM_PARTICLES_MAX_ACTIONS][64];
    double spacing;      /* median nearest-neighbour distance of the sample latent points */
    int steps[GPM_PARTICLES_MAX_ACTIONS];      /* rollout length: frames of the action's first sequence */
    double step[GPM_PARTICLES_MAX_ACTIONS];    /* median latent step |x_{t+1} - x_t| of the action's samples */
    double moving[GPM_PARTICLES_MAX_ACTIONS];  /* fraction of rollout steps at least half that long */
    double moving_data[GPM_PARTICLES_MAX_ACTIONS]; /* the same of the sequence's own steps */
    double near[GPM_PARTICLES_MAX_ACTIONS];    /* fraction of rollout points whose nearest sample of
                                                * the action is within radius x spacing */
    double onestep[GPM_PARTICLES_MAX_ACTIONS]; /* median over the action's sample steps of
                                                * |E[f_D(x_t)] - x_{t+1}| / |x_{t+1} - x_t| (in sample) */
} gpm_rollout_figures_t;

/* Roll E[f_D] out from the first latent point of each action's first sequence for that sequence's
 * length and fill *out. radius is in spacings (3 in the issue). Returns 0 or a negative status. */
int gpm_rollout_figures(const gpm_model_t *m, double radius, gpm_rollout_figures_t *out) GPM_RESULT_USED;

typedef struct {
    int n;              /* particles per action [256] */
    int steps;          /* steps each particle makes; 0 = twice the longest sequence [0] */
    double noise;       /* scale of f_D's predictive standard deviation: 1 as predicted, 0 the
                         * mean flow [1] */
    int hold;           /* consecutive steps near b that count as reaching b [10] */
    double radius;      /* near = nearest training point within radius x spacing [3] */
    unsigned long seed; /* [1] */
} gpm_particles_opts_t;

void gpm_particles_opts_init(gpm_particles_opts_t *o);
int gpm_particles_opts_check(const gpm_particles_opts_t *o) GPM_RESULT_USED;

typedef struct {
    int nactions;
    char labels[GPM_PARTICLES_MAX_ACTIONS][64];
    int n, steps;
    double spacing;
    /* from action a (rows) to action b (columns), a != b: the fraction of a's particles that
     * reached b, and the median over them of the step at which their first run of `hold` steps
     * near b began (1-based: the first move is step 1; NAN when none reached). reached[a][a] is the
     * fraction of a's particles that are near a at the last step. */
    double reached[GPM_PARTICLES_MAX_ACTIONS][GPM_PARTICLES_MAX_ACTIONS];
    double median_steps[GPM_PARTICLES_MAX_ACTIONS][GPM_PARTICLES_MAX_ACTIONS];
    /* per action: the distance, in spacings, from the last frame of its sequences to the nearest
     * sample latent point of another action, the least over its sequences (INFINITY: no other
     * action). Where an action's flow ends, particles drift to what lies nearest. */
    double end_other[GPM_PARTICLES_MAX_ACTIONS];
} gpm_particles_result_t;

/* One step of f_D for every row of P (n x q particles), in place:
 * x <- E[f_D(x)] + noise * sqrt(var_D(x) + 1/beta) e, e ~ N(0, I) from rng (noise 0: the mean,
 * rng unused). fd is the dynamics GP (prior.h, gpm_prior_gp_step), beta its noise precision;
 * var (n values, may be NULL when noise is 0) is scratch. Returns 0 or GPM_ENOMEM / GPM_EUSAGE. */
int gpm_particles_step(const gpm_gp_t *fd, double beta, double noise, gpm_mat_t *P, double *var, gpm_rng_t *rng) GPM_RESULT_USED;

/* The reachability experiment. For each action a, o->n particles start at the first latent point
 * of a's sequences (in turn) plus isotropic Gaussian noise of RMS radius `spacing`, then move by
 * x_{t+1} = E[f_D(x_t)] + noise * sqrt(var_D(x_t) + 1/beta_D) e, e ~ N(0, I), beta_D the
 * dynamics noise precision. Each step, a particle's nearest training latent point names its
 * action (none for a refit path point, or when it is farther than radius x spacing). Same model,
 * options and seed give the same result. Returns 0 or a negative status. */
int gpm_particles_run(const gpm_model_t *m, const gpm_particles_opts_t *o, gpm_particles_result_t *out) GPM_RESULT_USED;

#endif
