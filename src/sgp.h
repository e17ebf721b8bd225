/* sgp.h: sparse Gaussian-process likelihood terms with M inducing inputs: DTC and FITC.
 *
 * A GP term of the GPDM objective is F = c ln|K| + 1/2 sum_d s_d^2 t_d' K^-1 t_d over n inputs X
 * (n x q) and targets T (n x d). The sparse approximations replace K by
 *     K ~ Q + Lambda,  Q = K_fu K_uu^-1 K_uf   (K_uf = k(U, X), K_uu = k(U, U), no noise term)
 *     DTC  (deterministic training conditional, Seeger et al.; Lawrence's FGPLVM 'dtc'):
 *          Lambda = I / precision
 *     FITC (fully independent training conditional, Snelson & Ghahramani 2006; FGPLVM 'fitc'):
 *          Lambda = diag(K_ff - Q) + I / precision
 *     VFE  (Titsias 2009's variational free energy): DTC's K, and F gains c tr(K_ff - Q) precision,
 *          the bound's trace term; it is carried in the returned "log-determinant", which F
 *          multiplies by c (per output dimension the bound adds tr(K_ff - Q) / (2 sigma^2)). -F is
 *          then a lower bound on the exact log likelihood that tightens as U covers X, where
 *          FITC's heteroscedastic Lambda lets latent points buy noise away from U.
 * with U the m inducing inputs (m x q), optimised like every other parameter. With the matrix
 * inversion lemma everything costs O(n m^2 + n m (q + d)) time and O(n (m + d)) memory; no n x n
 * matrix is formed. With U = X (m = n) Q = K_ff and both equal the exact GP.
 *
 * Numerics: B = I + V Lambda^-1 V' with V = L_uu^-1 K_uf, so ln|K| = ln|B| + sum ln Lambda_i and
 * K^-1 = Lambda^-1 - Lambda^-1 V' B^-1 V Lambda^-1. K_uu always gets a fixed jitter,
 * GPM_SGP_JITTER mean(diag) (x10 per retry, 5 retries, where even that fails), as GPflow does:
 * jitter added only when a Cholesky fails (the dense kernels' rule) switches on and off as U
 * moves, and on CMU 16 at N = 2,000, M = 256 (K_uu needed it at every evaluation) L-BFGS then
 * stopped after 50 iterations on "rounding errors"; with 1e-6 it runs its 300. The price: with U =
 * X the objective is the exact one only to about the jitter (gpm_sgp_set_jitter(0) makes it
 * exact, as the tests do). The gradient
 * back-propagates dF/dK_fu = 2 (G - diag(g)_FITC) P', dF/dK_uu = -P (G - diag(g)_FITC) P' and
 * dF/dLambda = g = diag(G), G = c K^-1 - 1/2 K^-1 T S^2 T' K^-1, P = K_uu^-1 K_uf, without forming G. */
#ifndef GPM_SGP_H
#define GPM_SGP_H

#include "kernel.h"

typedef enum { GPM_APPROX_DENSE = 0, GPM_APPROX_DTC = 1, GPM_APPROX_FITC = 2, GPM_APPROX_VFE = 3, GPM_APPROX_AUTO = 4 } gpm_approx_t;
/* 1 for the sparse approximations (dtc, fitc, vfe). */
#define GPM_APPROX_IS_SPARSE(a) ((a) >= GPM_APPROX_DTC && (a) <= GPM_APPROX_VFE)
/* "dense", "dtc", "fitc", "vfe", "auto" (NULL for an unknown value), and back (-1 for an unknown name). */
const char *gpm_approx_name(int approx);
int gpm_approx_parse(const char *name);

typedef struct gpm_sgp gpm_sgp_t;

#define GPM_SGP_JITTER 1e-6
/* The relative jitter of every later factor (process-wide, for tests; a negative or non-finite
 * value restores GPM_SGP_JITTER). */
void gpm_sgp_set_jitter(double rel);

/* A workspace for n inputs, m inducing inputs, q input and d target dimensions (about
 * 8 (5 n m + 5 m^2 + 2 n d) bytes). *s receives it (free with gpm_sgp_destroy). Returns 0,
 * GPM_EUSAGE (sizes) or GPM_ENOMEM. */
int gpm_sgp_init(gpm_sgp_t **s, int n, int m, int q, int d) GPM_RESULT_USED;
void gpm_sgp_destroy(gpm_sgp_t *s);
/* Bytes gpm_sgp_init allocates for these sizes. */
size_t gpm_sgp_bytes(int n, int m, int q, int d);

/* Factor the approximation (approx GPM_APPROX_DTC, _FITC or _VFE) for kernel k, inputs X
 * (n x q, ldx), inducing inputs U (m x q, ldu) and targets T (n x d, ldt): *logdet = ln|K| (VFE:
 * plus tr(K_ff - Q) precision), and
 * K^-1 T is kept (gpm_sgp_alpha). X, U and T are borrowed until the next factor. Returns 0,
 * GPM_EUSAGE (bad hyperparameters or approx) or GPM_ENUM (K_uu or B not positive definite). */
int gpm_sgp_factor(gpm_sgp_t *s, const gpm_kernel_t *k, int approx, const double *X, int ldx, const double *U,
                   int ldu, const double *T, int ldt, double *logdet) GPM_RESULT_USED;
/* K^-1 T of the last factor (n x d, leading dimension n). */
const double *gpm_sgp_alpha(const gpm_sgp_t *s);

/* The gradient of F = c ln|K| + 1/2 sum_d scale_d^2 t_d' K^-1 t_d (scale NULL: all 1) at the last
 * factor: ADDS dF/dX to dX (n x q, lddx) and dF/dU to dU (m x q, lddu), WRITES dF/d ln(theta_i) to
 * dlt (gpm_kernel_nparams values). Returns 0. */
int gpm_sgp_grad(gpm_sgp_t *s, double c, const double *scale, double *dX, int lddx, double *dU, int lddu,
                 double *dlt) GPM_RESULT_USED;

/* The approximation's posterior at test inputs, for prediction (gp.h builds on it):
 *     mean(x*) = k(x*, U) beta,                  beta = Sigma K_uf Lambda^-1 T   (m x d)
 *     var(x*)  = k(x*, x*) - k(x*, U) C k(U, x*), C = K_uu^-1 - Sigma            (m x m)
 * with Sigma = (K_uu + K_uf Lambda^-1 K_fu)^-1 (the noise-free f(x*), as gp.h's dense variance).
 * Writes beta (ld m) and C (full, ld m) from the last factor. Returns 0. */
int gpm_sgp_posterior(const gpm_sgp_t *s, double *beta, double *C) GPM_RESULT_USED;

/* The approximation's squared residuals at its n training rows from the last factor, the sparse
 * twins of the exact GP's (constrain.c): in sample, |t_i - E[f(x_i)]|^2 = Lambda_i^2 |alpha_i|^2
 * (T - Q K^-1 T = Lambda K^-1 T), into fit; held out, |t_i - E[t_i | T_-i]|^2 =
 * |alpha_i|^2 / (K^-1)_ii^2 (Rasmussen & Williams eq. 5.12 on the approximate joint K = Q +
 * Lambda: the model's own leave-one-out prediction, inducing inputs kept), into loo. Either may be
 * NULL. O(n m^2), no n x n matrix. Returns 0. */
int gpm_sgp_residuals(gpm_sgp_t *s, double *fit, double *loo) GPM_RESULT_USED;
/* The same in one call for inputs X (n x q), inducing inputs U (m x q) and targets T (n x d): a
 * workspace, the factor, the residuals. The sparse twin of gpdm.h's gpm_gp_residuals_sq. */
int gpm_sgp_residuals_sq(const gpm_kernel_t *k, int approx, const double *X, int ldx, int n, const double *U, int ldu, int m,
                         int q, const double *T, int ldt, int d, double *fit, double *loo) GPM_RESULT_USED;

#endif
