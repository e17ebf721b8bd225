/* gpdm.h: the Gaussian Process Dynamical Model (Wang, Fleet, Hertzmann): MAP objective with its
 * analytic gradient, whitened-PCA initialisation, the L-BFGS fit and the mean rollout of f_D.
 *
 * The objective (minimised; q latent dimensions, N rows, D observed dimensions, S sequences):
 *   L = (D/2) ln|K_Y| + 1/2 sum_d w_d^2 y_d' K_Y^-1 y_d - N sum_d ln w_d + sum_d w_d^2/(2 kappa^2)
 *     + sum_i ln theta_i
 *     + lambda [ (q/2) ln|K_X| + 1/2 tr(K_X^-1 Xout Xout') + 1/2 sum_s |x_{s,1}|^2 ]
 *     + sum_j ln thetad_j + const  [+ (gamma/2) |(I - W_llr) X|^2 with a topological prior, below]
 *   const = (D N/2) ln 2pi - D ln 2 + (D/2) ln(2 pi kappa^2) + lambda (q (N-S)/2 + S q/2) ln 2pi
 * with K_Y the observation kernel (theta) and K_X the dynamics kernel (thetad) of kernel.h, over
 * Xin = every row but each sequence's last and Xout = every row but each sequence's first (no pair
 * crosses a sequence boundary). W is profiled out: every evaluation sets it to its exact
 * minimiser w_d^2 = N / (y_d' K_Y^-1 y_d + 1/kappa^2), so the gradient of the profiled objective is
 * the partial gradient at that W. lambda = 1 is the plain GPDM, lambda = D/q the balanced GPDM
 * (it weights the dynamics bracket and its share of const, not sum ln thetad).
 *
 * Parameter vector (gpm_gpdm_get_params): p = [vec(X) column-major (N q), ln theta (3),
 * ln thetad (4)]. theta[1] (the observation RBF variance) is held fixed: its gradient entry is 0
 * (and so is every entry m->hold names).
 * This is the reference code's layout, so gradients compare entry by entry. */
#ifndef GPM_GPDM_H
#define GPM_GPDM_H

#include "matrix.h"
#include "kernel.h"
#include "sgp.h"

#define GPM_GPDM_KAPPA2 1e6
/* The held hyperparameters of GPM_GPDM_OBJ_FIXED. Observation [inverse width, variance,
 * precision]: width 1 on the whitened-PCA scale (unit variance per latent dimension), noise at 1%
 * of each scaled pose dimension's variance. Dynamics [linear, inverse width, RBF variance,
 * precision]: Wang et al.'s smooth setting with the noise precision lowered from 1e6 to 1e4, which
 * keeps the objective well conditioned (at 1e6 the fit was still moving after 3000 iterations). */
#define GPM_GPDM_THETA_FIXED {1.0, 1.0, 100.0}
#define GPM_GPDM_THETAD_FIXED {0.001, 0.2, 0.009, 1e4}
/* Bits of gpm_gpdm_t.hold: hyperparameter i of [ln theta (3), ln thetad (4)] stays put. */
#define GPM_GPDM_HOLD_THETA2 (1u << 1)
#define GPM_GPDM_HOLD_ALL 0x7fu

/* What the fit optimises. The reference objective learns every hyperparameter but theta[1]; on
 * motion capture its noise precisions keep growing as it goes on (the objective keeps falling),
 * so a model depends on where the fit stops, and its mean f_D stalls or wanders off the
 * training trajectories. Holding the hyperparameters (Wang, Fleet & Hertzmann 2008, Sec. 4:
 * "fixed hyperparameters" that favour smooth dynamics) leaves only X to fit: the latent scale is
 * then set by the whitened-PCA start and the observation kernel's width, the dynamics cannot
 * trade their noise for a collapsed latent space, and L-BFGS converges in a few hundred
 * iterations. README "The GPDM" has the figures. */
typedef enum {
    GPM_GPDM_OBJ_REFERENCE = 0, /* the reference implementation's MAP objective, exactly */
    GPM_GPDM_OBJ_FIXED          /* the same objective with theta and thetad held at the options'
                                 * theta_fixed and thetad_fixed: only X is fitted */
} gpm_gpdm_objective_t;

struct gpm_gpdm_state;

/* Fit settings (minimap2 style: defaults, then explicit overrides, then the validator). */
typedef struct {
    int q;              /* latent dimensions [3] */
    double lambda;      /* dynamics weight [1]; ignored when balanced */
    int balanced;       /* 1: lambda = D/q [0] */
    int iters;          /* maximum L-BFGS iterations; 0 evaluates the start only [1000] */
    double tol;         /* stop when the objective decreased by less than tol * max(1,|f|) over the
                           last 10 iterations; 0 disables the test [1e-10] */
    double gtol;        /* stop when |grad| < gtol * max(1, |p|) [1e-8] */
    int memory;         /* L-BFGS corrections kept [20] */
    double f_stop;      /* stop once the objective is <= f_stop (e.g. a reference value to time
                           against); -HUGE_VAL disables [-HUGE_VAL] */
    unsigned long seed; /* seeds init_noise [1] */
    double init_noise;  /* std. dev. of Gaussian noise added to a PCA start [0] */
    int verbosity;      /* 0 quiet, 1 progress lines at GPM_LOG_INFO, 2 every iteration [1] */
    int restart_every;  /* > 0: run L-BFGS in segments of this many iterations, each a fresh
                           optimiser started from the best point so far; 0: one run [0]. The
                           checkpoint boundaries (below), so resumed and uninterrupted fits agree. */
    /* Called at every segment boundary (restart_every > 0) with the state a resumed fit needs;
     * a negative return stops the fit with that status. NULL: none. */
    int (*checkpoint)(const struct gpm_gpdm_state *st, void *ctx);
    void *checkpoint_ctx;
    const struct gpm_gpdm_state *resume; /* continue from this state instead of the current X [NULL] */
    gpm_gpdm_objective_t objective; /* [GPM_GPDM_OBJ_FIXED] */
    double theta_fixed[3];          /* what GPM_GPDM_OBJ_FIXED holds theta at [GPM_GPDM_THETA_FIXED] */
    double thetad_fixed[4];         /* and thetad [GPM_GPDM_THETAD_FIXED] */
    /* Stopping on held-out frames: every holdout_every iterations the current point is scored by
     * its leave-one-out errors (gpm_gpdm_holdout_score); the fit stops after holdout_patience
     * checks without a better score and ends at the best-scoring point, so iters is a cap. The
     * fit's X keeps moving long after the held-out errors have settled (they then wander by
     * 10-40% with the iteration count), so without it a model depends on where the fit stops.
     * Fits without restarts only (a checkpoint does not hold the stop's state); a sparse fit is
     * scored through its own approximation. 0: off [0] */
    int holdout_every;
    int holdout_patience;           /* [3] */
} gpm_gpdm_opts_t;

/* Where a segmented fit stands at a segment boundary: everything the rest of the fit depends on.
 * liblbfgs has no API to save or restore its memory (the last m correction pairs), so a fit that
 * must be resumable restarts the optimiser at each boundary in EVERY run: the next segment then
 * depends only on this record, and a fit resumed from it retraces the uninterrupted one bit for bit
 * (same thread count). The cost is the curvature memory thrown away every restart_every
 * iterations. */
#define GPM_GPDM_PAST 10
typedef struct gpm_gpdm_state {
    unsigned long long fingerprint; /* gpm_gpdm_fingerprint of the problem and settings */
    int restart_every;
    int iterations;                 /* L-BFGS iterations done */
    int evaluations;
    double f_start, best_f, last_good;
    double past[GPM_GPDM_PAST];     /* objective history of the tolerance test */
    int np;
    double *p;                      /* np: the best point so far, where the next segment starts */
} gpm_gpdm_state_t;
void gpm_gpdm_state_destroy(gpm_gpdm_state_t *st);

void gpm_gpdm_opts_init(gpm_gpdm_opts_t *o);
/* 0 when the settings are usable, else GPM_EUSAGE with a readable message. */
int gpm_gpdm_opts_check(const gpm_gpdm_opts_t *o) GPM_RESULT_USED;
/* The dynamics weight these settings imply for D observed and q latent dimensions. */
double gpm_gpdm_opts_lambda(const gpm_gpdm_opts_t *o, int D);

struct gpm_gpdm_ws;

/* Memory a fit of N frames, D dims and q latent dims allocates (bytes, about 16 N^2), and the cap
 * gpm_gpdm_init refuses beyond, up front and with the figure, instead of failing an allocation
 * half way (default GPM_GPDM_MAX_BYTES_DEFAULT = 16 GiB; `--max-memory` sets it). */
#define GPM_GPDM_MAX_BYTES_DEFAULT ((size_t)16 << 30)
size_t gpm_gpdm_bytes_needed(int N, int D, int q);
void gpm_gpdm_set_max_bytes(size_t bytes);

/* Topologically-constrained GPDM (after Urtasun et al., "Topologically-constrained latent
 * variable models", ICML 2008): a locally-linear-reconstruction (LLR) prior on X
 *     L_topo = (gamma/2) sum_i | x_i - sum_{j in N(i)} w_ij x_j |^2 = (gamma/2) |(I - W) X|_F^2
 * where N(i) is row i's neighbour set and w_ij its LLE reconstruction weights computed once in
 * observation space: N(i) = the k nearest rows of Y (Euclidean; ties by lower index) plus every row
 * paired with i by a constraint pair (pairs are symmetric: (a, b) adds b to N(a) and a to N(b)),
 * and w_i = argmin |y_i - sum_j w_ij y_j|^2 subject to sum_j w_ij = 1, with the local Gram matrix
 * regularised by reg * trace / |N(i)| (reg * 1 for a zero trace) as in LLE. The prior keeps the
 * latent space's neighbourhoods as in pose space and pulls constraint pairs (e.g. the frames a
 * motion-graph transition should join) onto each other's reconstruction. Gradient:
 *     dL_topo/dX = gamma (I - W)' (I - W) X.
 * Sparse rows: row i's neighbours are idx[off[i] .. off[i+1]-1] with weights w[...]. */
typedef struct {
    int N;
    int *off;     /* N + 1 row offsets (owned) */
    int *idx;     /* neighbour rows (owned) */
    double *w;    /* reconstruction weights, each row sums to 1 (owned) */
} gpm_gpdm_llr_t;

/* Build the LLR weights for the rows of Y (N x D; centred or not, the weights are translation
 * invariant) with k nearest neighbours (1 <= k < N), LLE regulariser reg > 0 (1e-3 is usual) and
 * npairs constraint pairs of distinct rows in [0, N). *out is filled here (free with
 * gpm_gpdm_llr_destroy). Returns 0, GPM_EUSAGE (bad k, reg or pair), GPM_ENUM (a local solve
 * failed) or GPM_ENOMEM. */
int gpm_gpdm_llr_build(const gpm_mat_t *Y, int k, double reg, int npairs, const int (*pairs)[2],
                       gpm_gpdm_llr_t *out) GPM_RESULT_USED;
void gpm_gpdm_llr_destroy(gpm_gpdm_llr_t *l);
/* Add (gamma/2) |(I - W) X|_F^2 to *f and, when gradX (N x q, leading dimension N) is not NULL,
 * its gradient to gradX. X is N x q. Returns 0 or GPM_EUSAGE for mismatched sizes. */
int gpm_gpdm_llr_prior(const gpm_gpdm_llr_t *l, double gamma, const gpm_mat_t *X, double *f, double *gradX) GPM_RESULT_USED;

/* A GPDM problem and its current state. Fields are plain data the caller may read; change X,
 * theta, thetad, lambda freely between calls (the workspace is sized by N, D, q, sequences). */
typedef struct {
    int N, D, q;
    gpm_mat_t Y;        /* N x D centred observations (owned) */
    double *mean;       /* D column means removed from the input (owned) */
    int nseq;
    int *seq_start;     /* nseq first rows, seq_start[0] = 0, ascending, each sequence >= 2 rows */
    gpm_mat_t X;        /* N x q latent points (owned) */
    double theta[3];    /* observation kernel [inverse width, variance (fixed), precision] */
    double thetad[4];   /* dynamics kernel [linear, inverse width, RBF variance, precision] */
    double lambda;      /* dynamics weight */
    unsigned hold;      /* GPM_GPDM_HOLD_* bits: hyperparameters whose gradient entry is 0, so the
                         * optimiser leaves them [GPM_GPDM_HOLD_THETA2] */
    double kappa2;      /* W prior variance, GPM_GPDM_KAPPA2 */
    double *W;          /* D scales set by the last objective evaluation (owned) */
    const gpm_gpdm_llr_t *topo; /* optional topological prior (borrowed; NULL = plain GPDM) */
    double topo_gamma;  /* its weight gamma (used when topo is set) */
    int npairs;         /* optional pair prior (pair_gamma/2) sum |x_a - x_b|^2 / s^2 over these row */
    const int (*pairs)[2]; /* pairs, s^2 the latent spread (borrowed; npairs 0 = none): the
                           * constrained fit's pull */
    double pair_gamma;
    /* Sparse GPs (sgp.h): approx GPM_APPROX_DTC or GPM_APPROX_FITC replaces both kernels' exact
     * terms by the approximation with nind inducing inputs U for f_O and nindd = min(nind, N -
     * nseq) inputs Ud for f_D (owned), fitted with the rest: p then ends with [vec(U), vec(Ud)]. */
    int approx;         /* GPM_APPROX_DENSE [0] */
    int nind, nindd;
    gpm_mat_t U, Ud;
    struct gpm_gpdm_ws *ws; /* evaluation workspace (private) */
} gpm_gpdm_t;

/* Set up a problem from raw observations Y (N x D; copied and centred, the mean kept) split into
 * nseq sequences starting at seq_start (copied; NULL with nseq 1 means one sequence). X is
 * zeroed (set it, or call gpm_gpdm_init_pca), theta = [1 1 e], thetad = [0.9 1 0.1 e],
 * lambda = 1. Returns 0, GPM_EUSAGE for bad sizes/sequences or GPM_ENOMEM; free with
 * gpm_gpdm_destroy (also after a failure). */
int gpm_gpdm_init(gpm_gpdm_t *m, const gpm_mat_t *Y, int nseq, const int *seq_start, int q) GPM_RESULT_USED;
void gpm_gpdm_destroy(gpm_gpdm_t *m);
/* The same with a sparse approximation (approx GPM_APPROX_DTC or GPM_APPROX_FITC, 1 <= nind <= N
 * inducing inputs; GPM_APPROX_DENSE is gpm_gpdm_init). U and Ud are zero until
 * gpm_gpdm_init_inducing. Memory O(N (nind + D)) instead of O(N^2). */
int gpm_gpdm_init_approx(gpm_gpdm_t *m, const gpm_mat_t *Y, int nseq, const int *seq_start, int q, int approx,
                         int nind) GPM_RESULT_USED;
/* Inducing inputs from the current X: U = nind rows of X and Ud = nindd dynamics inputs, evenly
 * spaced (row floor((k + 1/2) n / nind); all of them when nind = n). A no-op for a dense problem. Returns 0. */
int gpm_gpdm_init_inducing(gpm_gpdm_t *m) GPM_RESULT_USED;
/* Bytes a sparse fit allocates (gpm_gpdm_bytes_needed for GPM_APPROX_DENSE). */
size_t gpm_gpdm_bytes_needed_approx(int N, int D, int q, int approx, int nind);

/* X = Yc U_q diag(1/sqrt(lambda_q)) with the top q eigenpairs of Yc'Yc/(N-1) (LAPACKE dsyevd).
 * Each eigenvector's sign is fixed so that its largest-magnitude entry is positive. Returns 0,
 * GPM_ENUM (eigen solver failure or fewer than q positive eigenvalues) or GPM_ENOMEM. */
int gpm_gpdm_init_pca(gpm_gpdm_t *m) GPM_RESULT_USED;

/* The default start: gpm_gpdm_init_pca, then (when o->init_noise > 0) independent Gaussian noise
 * of that standard deviation on every latent coordinate, from a generator seeded by o->seed alone
 * (same seed, same start, on every platform). Returns as gpm_gpdm_init_pca, or GPM_EUSAGE for bad
 * settings. */
int gpm_gpdm_init_start(gpm_gpdm_t *m, const gpm_gpdm_opts_t *o) GPM_RESULT_USED;

/* Length of the parameter vector, N q + 7 (+ (nind + nindd) q when sparse). */
int gpm_gpdm_nparams(const gpm_gpdm_t *m);
void gpm_gpdm_get_params(const gpm_gpdm_t *m, double *p);
/* Copy p into X, theta, thetad (exp of the log entries; the entries m->hold names are left as
 * they are). GPM_ENUM when a value is not finite. */
int gpm_gpdm_set_params(gpm_gpdm_t *m, const double *p) GPM_RESULT_USED;

/* Evaluate the objective at the current state into *f and, when grad is not NULL, its gradient
 * wrt p (gpm_gpdm_nparams entries). Updates m->W. Returns 0, GPM_EUSAGE (bad hyperparameters),
 * GPM_ENUM (kernel not positive definite after jitter, non-finite result) or GPM_ENOMEM. On
 * failure *f and grad are left unspecified; they never receive a NaN on success. */
int gpm_gpdm_objective(gpm_gpdm_t *m, double *f, double *grad) GPM_RESULT_USED;

typedef struct {
    double f_start, f_end;  /* objective before and after */
    double gnorm_end;       /* |grad| at the end */
    int iterations;         /* L-BFGS iterations completed */
    int evaluations;        /* objective+gradient evaluations */
    int lbfgs_status;       /* liblbfgs return code (0 when iters = 0) */
    const char *stop;       /* why it stopped (static string) */
    double wall_s;          /* wall-clock seconds of the fit */
    double cpu_s;           /* process CPU seconds of the fit (all threads) */
    int holdout_iteration;  /* the iteration whose point the fit kept by its held-out score, -1: none */
    double holdout_score;   /* that score */
} gpm_gpdm_fit_t;

/* Minimise the objective over p with liblbfgs from the current state; sets m->lambda from the
 * options (and, for GPM_GPDM_OBJ_FIXED, m->theta, m->thetad and m->hold), leaves m at the best
 * point found and fills *res (may be NULL). Progress goes to
 * gpm_log at GPM_LOG_INFO when o->verbosity >= 1. With o->iters = 0 it only evaluates.
 * Returns 0 (also when stopped by the iteration cap or a line-search failure: see res->stop),
 * or the error of the start evaluation. */
int gpm_gpdm_fit(gpm_gpdm_t *m, const gpm_gpdm_opts_t *o, gpm_gpdm_fit_t *res) GPM_RESULT_USED;

/* Squared residuals of a GP (kernel k, white-noise precision beta, inputs X n x q, centred targets
 * T n x d) at each training row: fit[i] with the GP's own mean, loo[i] held out (each row
 * predicted by the GP without it, Rasmussen & Williams eq. 5.12). fit or loo may be NULL.
 * Returns 0, GPM_ENUM (kernel not positive definite after jitter) or GPM_ENOMEM. */
int gpm_gp_residuals_sq(const gpm_kernel_t *k, double beta, const gpm_mat_t *X, const gpm_mat_t *T, double *fit,
                        double *loo) GPM_RESULT_USED;
/* The same for a model's own GP: approx GPM_APPROX_DENSE (0) is gpm_gp_residuals_sq, any other
 * its sparse approximation with the first nu rows of U as inducing inputs (sgp.h's
 * gpm_sgp_residuals_sq, O(n nu^2)), so the figures hold at the sizes a sparse model is for. */
int gpm_gp_residuals_sq_approx(const gpm_kernel_t *k, int approx, double beta, const gpm_mat_t *X, const gpm_mat_t *U,
                               int nu, const gpm_mat_t *T, double *fit, double *loo) GPM_RESULT_USED;

/* Held-out score of m's current latent points and hyperparameters: ln of the pooled held-out
 * reconstruction error (sum over frames of the leave-one-out |y_t - E[f_O(x_t)]|^2 over the sum of
 * |y_t|^2, Y centred) plus ln of the pooled held-out one-step error (the same for f_D's pairs over
 * the sum of |x_{t+1} - x_t|^2). Both ratios are scale-free, so the sum weighs a relative change
 * of either the same. A sparse problem's through its own approximation (sgp.h), O(N M^2). */
int gpm_gpdm_holdout_score(const gpm_gpdm_t *m, double *score) GPM_RESULT_USED;
/* The errors that score combines: err[0] the pooled held-out reconstruction error, err[1] the
 * pooled one-step error (score = ln err[0] + ln err[1]), err[2] and err[3] the same two per
 * sequence, averaged over the sequences (what bench_sparse and constrain's figures report per
 * action, when each sequence is its own action). The fit logs them at every check (debug level). */
int gpm_gpdm_holdout_errors(const gpm_gpdm_t *m, double err[4]) GPM_RESULT_USED;

/* A 64-bit hash (FNV-1a) of what a fit's trajectory depends on apart from the iteration cap: the
 * observations, sequences, current parameters and the settings o. A checkpoint records it, and a
 * resume refuses a checkpoint of another problem. */
unsigned long long gpm_gpdm_fingerprint(const gpm_gpdm_t *m, const gpm_gpdm_opts_t *o);

/* Mean rollout of the dynamics: out (initialised here, steps x q; free with gpm_mat_destroy)
 * gets x0 (q values) as row 0 and x_{t+1} = E[f_D(x_t)] after it, with f_D the GP conditioned on
 * Xin -> Xout of the current X and thetad. Returns 0, GPM_EUSAGE, GPM_ENUM or GPM_ENOMEM. */
int gpm_gpdm_rollout(const gpm_gpdm_t *m, const double *x0, int steps, gpm_mat_t *out) GPM_RESULT_USED;

#endif
