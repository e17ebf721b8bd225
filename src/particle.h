/* particle.h: the arithmetic of a particle filter (sequential importance resampling), apart from
 * any model: weights from log-likelihoods, systematic resampling, the weighted mean.
 * Particles are the rows of a column-major n x q array (gpm_mat_t layout). */
#ifndef GPM_PARTICLE_H
#define GPM_PARTICLE_H

#include "matrix.h"
#include "util.h"

/* Turn n log weights into weights summing to 1, in place. The largest is subtracted first, so
 * log weights far below 0 (a sharp likelihood) keep their ratios instead of underflowing to all
 * zeros. *ess (may be NULL) receives the effective sample size 1 / sum w^2 (1 .. n). Returns 0,
 * GPM_EUSAGE for n < 1, GPM_ENUM when a log weight is NaN or +inf or all are -inf. */
int gpm_particle_normalise(double *w, int n, double *ess) GPM_RESULT_USED;

/* log((1/n) sum_i exp(lw_i)) without overflow or underflow: with lw the log-likelihoods of
 * particles drawn from the prediction, the log of the frame's predictive likelihood
 * p(y_t | y_1..t-1) up to the likelihood's constant. -inf when every lw is -inf. */
double gpm_particle_log_mean_exp(const double *lw, int n);

/* Systematic resampling (Kitagawa 1996): m draws from n weighted particles: idx[k] = the particle
 * whose interval of the cumulative weights holds (k + u) / m, for k = 0..m-1, with weights w
 * summing to 1 and u in [0, 1) (one uniform draw per step). A particle of weight w_i is drawn
 * floor(m w_i) or ceil(m w_i) times; idx comes out increasing. */
void gpm_particle_systematic(const double *w, int n, int m, double u, int *idx);

/* Weighted mean of the n particles X (n x q, row-major) into mean (q values). */
void gpm_particle_mean(const double *X, int n, int q, const double *w, double *mean);

/* The proposal of an adaptive filter as a mixture of L Gaussian random walks about each particle's
 * prediction, level l adding variance lev[l] to the particle's own base[i] (f_D's predictive
 * variance and noise). */
#define GPM_PARTICLE_MAXLEV 8

/* The level whose interval of the cumulative shares alpha (L values summing to 1) holds u in
 * [0, 1): one uniform draw picks a particle's level. */
int gpm_particle_pick(const double *alpha, int L, double u);

/* One EM step on the mixture's shares alpha (L values, updated in place) from a weighted frame:
 * alpha_l <- sum_i w_i r_il, r_il the posterior probability that level l made particle i's move
 * (d2[i] its squared length in q dims) under the current shares (the Rao-Blackwellised D-kernel
 * update of population Monte Carlo, Douc, Guillin, Marin & Robert 2007): the shares move towards
 * the mixture that best predicts the frame's observation. w: normalised weights. Each share is
 * then kept at least min_share (alpha_l = min_share + (1 - L min_share) * EM share), so no level dies out
 * and a level the data ask for again can win back its particles within a frame. Returns 0,
 * GPM_EUSAGE (sizes, min_share * L >= 1), GPM_ENUM (a particle no level could have moved, zero
 * weights). */
int gpm_particle_mixture_update(int n, int q, const double *w, const double *d2, const double *base, int L,
                                const double *lev, double min_share, double *alpha) GPM_RESULT_USED;

/* The nearest of n fixed points (the rows of X, n x q row-major) to a query, for many queries: a
 * copy of the rows sorted by their coordinate of widest spread, so a query scans outward from its
 * own place and stops where that coordinate alone lies farther than the best row found.
 * The answer is a linear scan's exactly: the least squared distance (summed over the q coordinates
 * in order), ties to the lowest row, row 0 when no distance is below +inf. */
typedef struct {
    int n, q;
    int axis;    /* the coordinate sorted on: the widest spread */
    int *order;  /* rows of X by that coordinate, ties by row */
    double *Xs;  /* those rows in that order (n x q, row-major) */
} gpm_nearest_t;

/* 0 or GPM_EUSAGE (n < 1, q < 1), GPM_ENOMEM. */
int gpm_nearest_init(gpm_nearest_t *s, const double *X, int n, int q) GPM_RESULT_USED;
int gpm_nearest_row(const gpm_nearest_t *s, const double *x);
void gpm_nearest_destroy(gpm_nearest_t *s);

/* Median of v[0..n-1] (reordered); NAN for n = 0. */
double gpm_median(double *v, int n);

/* Median over the rows of X (n x d, any d) of the distance to the nearest other row that does not
 * coincide with it (a cycle repeated exactly would give 0), into *out: the latent scale of the
 * particle experiments and the filter. 0 for fewer than 2 distinct rows. O(n^2 d). Returns 0 or
 * GPM_ENOMEM. */
int gpm_median_nn_distance(const gpm_mat_t *X, double *out) GPM_RESULT_USED;

#endif
