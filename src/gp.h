/* gp.h: Gaussian-process regression with a kernel.h covariance: condition on training pairs,
 * predict the posterior mean and variance at new inputs.
 *
 * Used for the GPDM's three maps: the observation map f_O (latent -> pose), the dynamics f_D
 * (x_t -> x_{t+1}) and the inverse map f_O^-1 (pose -> latent point), each a zero-mean GP:
 *   mean(x*) = k(x*, X) K^-1 T,  var(x*) = k(x*, x*) - k(x*, X) K^-1 k(X, x*)
 * with K = k(X, X) including the white-noise term. var is the variance of the noise-free
 * function value f(x*), the same for every output dimension; add 1/precision for a noisy
 * observation. A gpm_gp_t is immutable after gpm_gp_init: concurrent predictions are safe. */
#ifndef GPM_GP_H
#define GPM_GP_H

#include "matrix.h"
#include "kernel.h"

typedef struct gpm_gp gpm_gp_t;

/* Condition on inputs X (n x q) and targets T (n x d), both copied. *gp receives the handle
 * (free with gpm_gp_destroy). Returns 0, GPM_EUSAGE (sizes, hyperparameters), GPM_ENUM (kernel
 * not positive definite after jitter) or GPM_ENOMEM. */
int gpm_gp_init(gpm_gp_t **gp, const gpm_kernel_t *k, const gpm_mat_t *X, const gpm_mat_t *T) GPM_RESULT_USED;
void gpm_gp_destroy(gpm_gp_t *gp);
/* The DTC, FITC or VFE approximation (sgp.h; approx GPM_APPROX_DTC, _FITC or _VFE) of the same GP
 * with inducing inputs U (m x q): conditioned once in O(n m^2), then every prediction costs O(m)
 * for the mean and O(m^2) for the variance, as if the GP had m training points (gpm_gp_dims gives
 * n = m, the size of the work buffers). With U = X it is the exact GP. Returns as gpm_gp_init. */
int gpm_gp_init_sparse(gpm_gp_t **gp, const gpm_kernel_t *k, int approx, const gpm_mat_t *X, const gpm_mat_t *T,
                       const gpm_mat_t *U) GPM_RESULT_USED;

/* Sizes: training points (inducing points when sparse), input and output dimensions (any pointer
 * may be NULL). */
void gpm_gp_dims(const gpm_gp_t *gp, int *n, int *q, int *d);

/* Predict at one input x (q values, stride incx): mean (d values) and, when var is not NULL,
 * the variance. work holds n doubles (gpm_gp_dims). No allocation. Returns 0. */
int gpm_gp_predict1(const gpm_gp_t *gp, const double *x, int incx, double *mean, double *var,
                    double *work);

/* Predict at m inputs without allocating: Xs column-major (input j's dim c at Xs[c*ldx + j],
 * ldx >= m). mean receives the means: when rowmajor, input j's d values at mean + j*ldm; else a
 * column-major m x d matrix with leading dimension ldm. var (m values) is computed only when not
 * NULL (an O(n^2) triangular solve per input; the mean costs O(n)). work holds n*m doubles. */
void gpm_gp_predict_block(const gpm_gp_t *gp, const double *Xs, int ldx, int m, double *mean, int ldm,
                          int rowmajor, double *var, double *work);

/* Predict at the rows of Xs (m x q): *mean is initialised here (m x d; free with
 * gpm_mat_destroy), var (m values, may be NULL) receives the variances. Returns 0, GPM_EUSAGE or
 * GPM_ENOMEM. */
int gpm_gp_predict(const gpm_gp_t *gp, const gpm_mat_t *Xs, gpm_mat_t *mean, double *var) GPM_RESULT_USED;

/* The inverse map f_O^-1: a GP from poses Y (n x D rows) to latent points X (n x q rows) with
 * the RBF kernel exp(-gamma/2 |y-y'|^2) + delta/precision, where gamma = 1 / median of the
 * squared distances between distinct training poses (so a typical pair of poses has covariance
 * e^-0.5, whatever the units of Y) and precision = 1e4 when precision <= 0 (near-interpolation
 * of the training pairs; a larger width or noise would pull poses towards the latent origin).
 * Returns as gpm_gp_init; GPM_EDATA when all poses coincide. */
#define GPM_GP_INVERSE_PRECISION 1e4
int gpm_gp_init_inverse(gpm_gp_t **gp, const gpm_mat_t *Y, const gpm_mat_t *X, double precision) GPM_RESULT_USED;

/* Median of the squared distances |y_i - y_j|^2 over pairs i < j of the rows of Y (0 when fewer
 * than 2 rows). *med receives it. Returns 0 or GPM_ENOMEM. */
int gpm_gp_median_sqdist(const gpm_mat_t *Y, double *med) GPM_RESULT_USED;

#endif
