/* gpmgm.h: the public C API: load a gpmgm model and use it as a motion prior.
 *
 *   gpm_prior_t *p;
 *   if (gpm_prior_load("model.xml", &p) < 0) { fprintf(stderr, "%s\n", gpm_last_error()); ... }
 *   gpm_prior_observe(p, x, y, &var);   // f_O:    latent point -> pose features (+ variance)
 *   gpm_prior_step(p, x, x1, &var);     // f_D:    latent point -> next latent point
 *   gpm_prior_invert(p, y, x, &var);    // f_O^-1: pose features -> latent point
 *   gpm_prior_destroy(p);
 *
 * Latent points have gpm_prior_latent_dims() values; poses have gpm_prior_pose_dims() values in
 * the model's feature layout (README: "Feature layout"), not centred. A model that has been
 * through `gpmgm refit` gives the maps with the transitions added; otherwise those of the fit.
 * Every function returns 0 or a negative gpm status with gpm_last_error() set; none exits.
 * A loaded prior is read-only: predictions from several threads are safe. Link with
 * `pkg-config --libs gpmgm`. */
#ifndef GPMGM_H
#define GPMGM_H

#include "util.h"

typedef struct gpm_prior gpm_prior_t;

/* Load the model file at path (XML, optionally .gz) and build its three GP maps. *out: free with
 * gpm_prior_destroy. */
int gpm_prior_load(const char *path, gpm_prior_t **out) GPM_RESULT_USED;
void gpm_prior_destroy(gpm_prior_t *p);
int gpm_prior_latent_dims(const gpm_prior_t *p);
int gpm_prior_pose_dims(const gpm_prior_t *p);
/* Name of pose dim d ("Hips.rx", "traj.height", ...; "y<d>" for a matrix model) into buf. */
int gpm_prior_pose_name(const gpm_prior_t *p, int d, char *buf, size_t size) GPM_RESULT_USED;

/* f_O: mean pose y (pose_dims values) at latent point x, and when var is not NULL the predictive
 * variance of the noise-free map, per pose dim (pose_dims values). */
int gpm_prior_observe(const gpm_prior_t *p, const double *x, double *y, double *var) GPM_RESULT_USED;
/* f_D: mean next latent point x1 from x, and when var is not NULL its variance (one value). */
int gpm_prior_step(const gpm_prior_t *p, const double *x, double *x1, double *var) GPM_RESULT_USED;
/* f_O^-1: the latent point x of pose y, and when var is not NULL its variance (one value). */
int gpm_prior_invert(const gpm_prior_t *p, const double *y, double *x, double *var) GPM_RESULT_USED;

#endif
