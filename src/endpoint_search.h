/* endpoint_search.h: transition end points between actions (GPMGM, Ukita & Kanade, eq. 1).
 *
 * For two frames i (action a) and j (action b) of the latent trajectories
 *   c(i, j) = |x_i - x_j| / mu_x + |v_i - v_j| / mu_v
 * where mu_x = (1/N) sum_n |x_n| and mu_v = (1/N) sum_n |v_n| are the means of the Euclidean row
 * norms over all N samples (rows) given, whatever their action; in the pipeline v = f_D(x) - x.
 * (The norms are of x itself, so they depend on the latent origin; GPDM latents are centred.)
 *
 * For every pair of sequences (s, t) of different actions, the end points are the local minima of
 * c over the grid of frame pairs of s x t: cells no greater than any of their (up to 8) neighbours
 * inside that grid. Per ordered action pair (a -> b: leave a at frame i, enter b at frame j) the
 * minima are sorted by (cost, i, j) and thinned greedily: a minimum is dropped when an already kept
 * one of the same sequence pair is closer than min_separation frames in both i and j, so the
 * cheapest of a near-duplicate cluster survives. At most max_per_pair are kept per ordered pair.
 * c is symmetric, so b -> a holds the mirrored minima, thinned and capped on its own order.
 *
 * Loops (loop_gap > 0): also, within each sequence of n frames, the local minima of c over the
 * frame pairs (i, j) with i - j >= loop_gap (leave at i, enter the same clip loop_gap or more
 * frames earlier), i in the clip's last third (3i >= 2n) and j in its first (3j < n), each
 * minimum's 8 neighbours inside that region, so that the region's edge makes none (a clip whose
 * region holds no such minimum gets the region's cheapest cell instead); an ordered
 * pair a -> a, thinned and capped as the others but per sequence (each clip of a gets up to
 * max_per_pair loops: a clip entered after the last switch out of it leaves can only go on through
 * a loop of its own). Such a pair plays its clip again, as a classic
 * motion graph's loop does; leaving late and entering early, one loop replays at least the clip's
 * middle third, and a clip entered anywhere before its last third can loop. */
#ifndef GPM_ENDPOINT_SEARCH_H
#define GPM_ENDPOINT_SEARCH_H

#include <stddef.h>
#include "matrix.h"
#include "util.h"

typedef struct {
    int action_a; /* action left */
    int frame_i;  /* row of X in action_a where the transition leaves */
    int action_b; /* action entered */
    int frame_j;  /* row of X in action_b where the transition arrives */
    double cost;  /* c(i, j) */
} gpm_endpoint_t;

typedef struct {
    int min_separation;  /* frames; minima closer than this in both i and j collapse; default 10 */
    int max_per_pair;    /* K, cap per ordered action pair; 0 = no cap; default 10 */
    size_t max_cells;    /* cap on one sequence-pair grid (GPM_ENOMEM beyond); default 1e8 */
    int loop_gap;        /* > 0: also loops within each sequence, at least this many frames back
                          * (see above); default 0 (none) */
    int support_ends;    /* 1: the pipeline's endpoints stage allows only frames where at least one
                          * foot is in contact (contact.h) as end points, in both the frame left
                          * and the frame entered, except in an action with no contact frame
                          * where end points may go (a transition from or into mid-flight is
                          * one no animator keeps); the search here never reads it, the stage
                          * cuts `allowed` with it; default 0 (off) */
} gpm_endpoints_opts_t;

/* Defaults as documented on the fields. */
void gpm_endpoints_opts_init(gpm_endpoints_opts_t *opt);
/* 0 when usable, else GPM_EUSAGE with a message naming the bad field. */
int gpm_endpoints_opts_check(const gpm_endpoints_opts_t *opt) GPM_RESULT_USED;

/* mu_x and mu_v as defined above (either pointer may be NULL). X and V must have the same shape.
 * Returns 0 or GPM_EUSAGE. */
int gpm_endpoints_means(const gpm_mat_t *X, const gpm_mat_t *V, double *mu_x, double *mu_v)
    GPM_RESULT_USED;

/* Find the end points. X, V: N x q latent points and velocities (finite). action[N]: action index
 * of each row, constant inside a sequence. seq_begin[0..n_seq]: sequence s is rows
 * [seq_begin[s], seq_begin[s+1]), with seq_begin[0] = 0, increasing, seq_begin[n_seq] = N.
 * On success *out is a new array of *n_out end points (free with free()), ordered by
 * (action_a, action_b), then (cost, frame_i, frame_j) (loops: by sequence before cost).
 * Returns 0 or a negative code: GPM_EUSAGE
 * for bad arguments, GPM_EDATA for non-finite values, inconsistent actions or zero mean norms,
 * GPM_ENOMEM. */
int gpm_endpoints_find(const gpm_mat_t *X, const gpm_mat_t *V, const int *action,
                       const int *seq_begin, int n_seq, const gpm_endpoints_opts_t *opt,
                       gpm_endpoint_t **out, size_t *n_out) GPM_RESULT_USED;

/* The same over the rows with allowed[row] != 0 only (allowed NULL = all): the grid is cut to
 * them, so a minimum and its neighbours are allowed rows (the pipeline keeps end points
 * min_action away from each clip's ends). */
int gpm_endpoints_find_in(const gpm_mat_t *X, const gpm_mat_t *V, const int *action, const int *seq_begin,
                          int n_seq, const unsigned char *allowed, const gpm_endpoints_opts_t *opt,
                          gpm_endpoint_t **out, size_t *n_out) GPM_RESULT_USED;

#endif
