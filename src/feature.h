/* feature.h: the feature layout gpmgm learns from, and encode/decode between clips and rows.
 *
 * Full layout per frame (before constant dims are dropped), documented in the README:
 *   [0]      trajectory joint height (up-axis coordinate, skeleton units)
 *   [1..2]   its planar velocity in the heading frame (forward, lateral), units per frame
 *   [3]      its heading rate (radians per frame, about the up axis)
 *   [4..6]   its tilt: exp map of the root rotation with the heading removed
 *   then for every other joint with channels, in skeleton order:
 *            its position channels (raw values), then 3 exp-map dims if it has rotation channels
 * The trajectory joint is the topmost joint whose position channels move (not a static top joint).
 * Constant dims (range below a tolerance over all training clips) are dropped and their values kept
 * in `mean`, so decoding restores them. Each sequence's start position and heading are stored so
 * that integrating the root gives back the trajectory exactly. */
#ifndef GPM_FEATURE_H
#define GPM_FEATURE_H

#include "matrix.h"
#include "skeleton.h"

typedef struct {
    int nfull;          /* dims of the full layout */
    int ndims;          /* dims kept */
    int *keep;          /* ndims indices into the full layout, increasing */
    double *mean;       /* nfull values: mean of kept dims, the constant value of dropped ones */
    double frame_time;  /* seconds per frame of the encoded rows */
    int traj_joint;     /* joint index of the trajectory joint */
} gpm_layout_t;

/* Where a sequence starts: needed to decode its rows back to a placed trajectory. */
typedef struct {
    double pos[3];      /* trajectory joint's first-frame position */
    double heading;     /* its first-frame heading (radians about the up axis) */
} gpm_seq_start_t;

#endif
