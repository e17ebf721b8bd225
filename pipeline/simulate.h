/* simulate.h: mean-prediction rollout of a model's dynamics, mapped to poses (gpmgm simulate). */
#ifndef GPM_SIMULATE_H
#define GPM_SIMULATE_H

#include "model.h"

typedef struct {
    int seq;            /* start at a training frame: sequence index (0-based) [0] */
    int frame;          /* and that frame, 1-based, of the sequence's source file (the numbering
                         * index.tsv uses); 0 = the first frame the sequence holds [0] */
    double seconds;     /* >= 0: start at this time from the source file's first frame instead [-1] */
    int use_latent;     /* 1: start at latent point x0 instead */
    double x0[8];       /* the start latent point (q <= 8) */
    int steps;          /* frames to generate, the start included [120] */
} gpm_simulate_opts_t;

void gpm_simulate_opts_init(gpm_simulate_opts_t *o);
/* The training row (0-based, within sequence o->seq) the start frame or time falls on. Returns 0,
 * or GPM_EUSAGE naming the sequence's file and the frames it holds when the start lies outside. */
int gpm_simulate_start_row(const gpm_model_t *m, const gpm_simulate_opts_t *o, int *row) GPM_RESULT_USED;
/* Roll f_D out from the start (x_{t+1} = E[f_D(x_t)]), map every latent point by E[f_O] to a pose
 * and decode the poses into a clip placed at the start sequence's origin (the clip's first frame
 * sits where that sequence starts). *latent (steps x q, may be NULL) receives the rollout, *poses
 * (steps x D, may be NULL) the poses, *clip (may be NULL; needs a model with a skeleton) the
 * decoded clip. Returns 0 or a negative status. */
int gpm_simulate_run(const gpm_model_t *m, const gpm_simulate_opts_t *o, gpm_mat_t *latent,
                     gpm_mat_t *poses, gpm_clip_t **clip) GPM_RESULT_USED;

#endif
