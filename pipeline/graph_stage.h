/* graph_stage.h: the graph stage (pipeline.h: gpm_stage_graph) and the pieces it is built from,
 * public so the tests check them (the lookups the stages share are in formats/model_lookup.h).
 *
 * gpm_stage_graph reads a model at stage PROJECTED and fills m->paths (stage GRAPH):
 *  - GPM_METHOD_GPMGM: the latent motion graph of eq. (2) (src/graph.h) over the augmented set
 *    P = [X; every candidate's latent rows, candidates in order] with
 *      sigma_j^2 = the predictive variance (noise-free, gp.h) at P_j of a GP f_O conditioned on
 *      the samples S only: the rows of X within o->S frames of an end point (frames i-S..i+S of
 *      the source sequence and j-S..j+S of the target sequence, over all end points, each row
 *      once, in row order), targets their centred poses, the model's observation kernel
 *      (RBF, theta). The raw GP variance is used (not divided by W_d^2 as gpm_prior_observe does
 *      per pose dim), so it is one number per point, at most theta[1].
 *    Neighbourhood: o->graph (k-NN or radius) plus guaranteed segments for every candidate c of
 *    end point (a, i, b, j), whose first pose is frame fa = i + from_offset of a and whose last is
 *    frame fb = j + to_offset of b (interpolate.h): the sample row of frame fa - 1 -> c's first
 *    point, c's consecutive points, c's last point -> the sample row of frame fb + 1 (the frames
 *    the blend continues from and into; fa or fb itself when that neighbour is outside the
 *    sequence or the S window). A candidate with fa or fb outside its sequence gets no end links.
 *    Per end point: Dijkstra from every sample row of a within S frames of i to every sample row
 *    of b within S frames of j (gpm_mgraph_search: the shortest path per (start, end) pair); the
 *    pairs already taken by an earlier end point of the same sequence pair are skipped; of the
 *    rest the GPM_GRAPH_KEEP_PER_ENDPOINT cheapest (cost, start, end) are kept.
 *  - GPM_METHOD_TGPDM_MG (the paper's baseline b): per end point, each of its candidates gives
 *    the path [sample row of fa - 1, the candidate's latent rows, sample row of fb + 1] (same
 *    end rows as the guaranteed segments above) with the cost gpm_stage_kovar_cost over the
 *    candidate's blend window: Kovar, Gleicher & Pighin's distance between the source frames the
 *    blend mixes and the target frames it mixes them with; the GPM_GRAPH_KEEP_PER_ENDPOINT
 *    cheapest (cost, candidate index) are kept.
 *  - GPM_METHOD_GPMGM ranks the paths of an end point by their cost per step (the summed
 *    junction, start and end terms over nnodes - 1) plus w_accel times the path's roughness: the
 *    largest joint angular acceleration (eval.h (ii), the root left out) over that joint's p99 in
 *    the sequences' own frames, over the path extended by the sample frame before and after it,
 *    and the largest joint speed over its p99 on the path's first and last step (eval's seams),
 *    so that a longer blend wins when it is smoother. With the
 *    candidate graph (the default) the ranked paths are the candidates' own paths (source frame,
 *    its points, target frame, priced by eq. (2) on the same graph): Dijkstra's cheapest path of
 *    a (start, end) pair could also hop between samples of one action, jumps in the clip; with
 *    `--graph free` Dijkstra's paths are ranked beside them; paths start and end only min_action inside their clips
 *    (gpm_pipeline_min_action).
 * Either way each path's nodes are ids into P, points its latent points (nnodes x q), from/to the
 * sequences, rank the order by (cost, start node, end node) within (from, to). */
#ifndef GPM_GRAPH_STAGE_H
#define GPM_GRAPH_STAGE_H

#include "pipeline.h"

/* Bound on the paths one end point contributes (the prune stage keeps N^p per action pair). */
#define GPM_GRAPH_KEEP_PER_ENDPOINT 8

/* sigma^2 at each row of P as defined above (sigma2: caller array of P->rows doubles). With no
 * end points (empty S) every variance is theta[1] (the prior variance). The model must hold Y.
 * Returns 0 or a negative code. */
int gpm_stage_graph_variance(const gpm_model_t *m, int S, const gpm_mat_t *P, double *sigma2)
    GPM_RESULT_USED;

/* Kovar, Gleicher & Pighin (2002) point-cloud distance between clouds p and q of n points
 * (3 values each): the mean over points of |p_k - T q_k|^2, minimised over T = a rotation about
 * axis `up` (0/1/2) followed by a translation in the plane orthogonal to it, in closed form
 * (uniform weights; the optimal rotation angle is atan2 of the cross and dot sums of the
 * centred planar coordinates). *d receives it (0 for n == 0). Returns 0 or GPM_EUSAGE. */
int gpm_pointcloud_distance(const double *p, const double *q, int n, int up, double *d)
    GPM_RESULT_USED;

/* Seam cost of the observation-space baseline for the transition that plays rows P[0..p] and then
 * Q[q..] (poses in the layout of m->Y, raw). The pairs compared are (P[p+1+t], Q[q+t]) for
 * t = -w .. w-1 where both rows exist: Q[q] takes the place of P's natural successor P[p+1]. With
 * a skeleton (m->skel and m->layout), each side's window of rows is decoded (gpm_feature_decode,
 * placed at the origin) and forward-kinematised, and the cost is gpm_pointcloud_distance between
 * the two clouds of all joints of all compared frames (one rigid planar transform for the whole
 * window, as Kovar et al.). Without a skeleton (matrix fit) it is the mean over compared pairs of
 * the squared Euclidean pose distance. When no pair exists (P ends at p and Q starts at q) the
 * single pair (P[p], Q[q]) is compared. Returns 0, GPM_EUSAGE (p or q out of range, w < 1, column
 * counts differ) or another negative code from decoding. */
int gpm_stage_seam_cost(const gpm_model_t *m, const gpm_mat_t *P, int p, const gpm_mat_t *Q, int q,
                        int w, double *cost) GPM_RESULT_USED;

/* Kovar-Gleicher transition distance of the baseline: the point-cloud distance (as above, decoded
 * at the origin, one rigid planar transform for the window) between the source frames
 * fa .. fa+n-1 of sequence a and the target frames fb-n+1 .. fb of sequence b that an n-frame
 * blend mixes (interpolate.h; each clamped into its sequence); n == 0 compares frame fa with fb.
 * Without a skeleton: the mean squared pose distance of those pairs. Returns 0, GPM_EUSAGE or a
 * decoding status. */
int gpm_stage_kovar_cost(const gpm_model_t *m, int a, int fa, int b, int fb, int n, double *cost) GPM_RESULT_USED;

/* Half-width w of the seam windows of the TGPDM-MG baseline. */
#define GPM_SEAM_WINDOW 5

#endif
