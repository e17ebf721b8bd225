/* embed.h: Isomap (Tenenbaum, de Silva & Langford, Science 2000) with extra zero-length edges,
 * the start point of the topologically-constrained refit.
 *
 * Urtasun et al. (ICML 2008) start their constrained latent models from an embedding whose
 * neighbour graph already holds the constraints. Here the graph joins each row of Y to its k
 * nearest rows (Euclidean, made symmetric) and each given pair by an edge of length zero, so the
 * geodesic distance between a pair's rows is 0 and classical MDS of the geodesic distances
 * places them together, with the rest of each action laid out around them as in pose space.
 * Components the neighbours and pairs leave apart are joined by their shortest pose distance. */
#ifndef GPM_EMBED_H
#define GPM_EMBED_H

#include "matrix.h"
#include "util.h"

/* X (N x q, allocated by the caller) = the top q classical-MDS coordinates of the geodesic
 * distances over that graph, centred and scaled to a total variance of q (the whitened PCA's
 * scale); each column's sign is fixed so that its largest-magnitude entry is positive. Needs
 * 1 <= k < N, q < N, pairs of rows in [0, N). Memory: two N x N doubles. Returns 0, GPM_EUSAGE,
 * GPM_ENUM (non-finite distances, eigen solver) or GPM_ENOMEM. */
int gpm_embed_isomap(const gpm_mat_t *Y, int k, int npairs, const int (*pairs)[2], gpm_mat_t *X) GPM_RESULT_USED;

#endif
