/* prior.h: the three GP maps of a model (f_O, f_D, f_O^-1), for the pipeline stages; the public
 * face of this module is gpmgm.h. */
#ifndef GPM_PRIOR_H
#define GPM_PRIOR_H

#include "gp.h"
#include "gpmgm.h"
#include "model.h"

/* Which training set the maps condition on. */
typedef enum {
    GPM_PRIOR_AUTO = 0,  /* the refit set when the model has one, else the fit's */
    GPM_PRIOR_FIT,       /* the fit's rows and sequence-internal dynamics pairs only */
    GPM_PRIOR_REFIT      /* the refit set (error if the model has none) */
} gpm_prior_source_t;

/* A sparse model's inverse map f_O^-1 conditions on at most this many evenly spaced training rows
 * (its f_O and f_D use the model's inducing inputs). */
#define GPM_PRIOR_INVERSE_MAX_ROWS 2000

/* Build the maps of m (which must hold Y) without keeping m. *out: gpm_prior_destroy. */
int gpm_prior_init(const gpm_model_t *m, gpm_prior_source_t src, gpm_prior_t **out) GPM_RESULT_USED;
/* The underlying GPs (borrowed), for batch predictions: f_O on centred poses, f_D, f_O^-1 on
 * centred poses. */
const gpm_gp_t *gpm_prior_gp_observe(const gpm_prior_t *p);
const gpm_gp_t *gpm_prior_gp_step(const gpm_prior_t *p);
const gpm_gp_t *gpm_prior_gp_invert(const gpm_prior_t *p);
/* Column means removed from the poses before conditioning (pose_dims values, borrowed). */
const double *gpm_prior_pose_mean(const gpm_prior_t *p);

/* Column means of Y into mean (Y.cols values). */
void gpm_model_pose_mean(const gpm_mat_t *Y, double *mean);
/* The dynamics training pairs of a model's fit: rows r with r and r+1 in the same sequence.
 * *in and *out (npairs values, free()) receive the row indices. */
int gpm_model_dynamics_pairs(const gpm_model_t *m, int **in, int **out, int *npairs) GPM_RESULT_USED;
/* The same plus, after the first nseq_pairs (may be NULL) sequence pairs, each kept path's
 * consecutive nodes as directed pairs (rows of refit.X): f_D of a refit model. GPM_EDATA when a
 * node lies outside refit.X. */
int gpm_model_refit_dynamics_pairs(const gpm_model_t *m, int **in, int **out, int *npairs, int *nseq_pairs) GPM_RESULT_USED;

#endif
