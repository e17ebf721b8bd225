/* asf.h: Acclaim ASF skeleton reader (CMU motion capture database dialect).
 *
 * The ASF is mapped onto the unified skeleton of skeleton.h: joint "root" carries the `order`
 * channels, and every bone becomes a joint placed where the bone BEGINS (the end of its parent
 * bone), so its offset is the parent's direction*length (0 for bones hanging off the root). Its
 * channels are its `dof` in listed order, composed with GPM_EULER_ASF, and its axis C is its
 * `axis a b c ORDER` (ORDER XYZ: C = Rz(c) Ry(b) Rx(a)). A bone without children gets an extra
 * end-site joint "<bone>_End" at its tip, so every bone end is a joint position.
 *
 * Units: `:units length F` says file lengths are inches * F (CMU: F = 0.45), so one file unit is
 * 1/F inches and skel->unit_m = 0.0254 / F. Angles in the file (axis, orientation, limits) are
 * converted to radians when `angle deg`; lengths stay in file units. */
#ifndef GPM_ASF_H
#define GPM_ASF_H

#include <stddef.h>
#include "skeleton.h"

#define GPM_ASF_MAX_BONES 1024  /* cap on bones in one file */
#define GPM_ASF_MAX_NAME 255    /* cap on a bone name's length */

typedef struct {
    int up;  /* up axis 0/1/2 to store in skel->up, or -1 (default) to detect it from the rest
              * pose: the axis carrying the most bone length (sum of |offset| components; legs
              * and spine outweigh a T-pose's arms), ties broken towards Y */
} gpm_asf_read_opts_t;

/* Defaults: up = -1 (detect). */
void gpm_asf_read_opts_init(gpm_asf_read_opts_t *o);

/* Read the ASF file at path (plain or gzip) into *out (free with gpm_skeleton_destroy).
 * opts may be NULL for defaults. Returns 0, or GPM_EDATA ("path:line: ..."), GPM_EIO, GPM_ENOMEM
 * with the message recorded; *out is NULL on failure. */
int gpm_asf_read(const char *path, const gpm_asf_read_opts_t *opts, gpm_skeleton_t **out)
    GPM_RESULT_USED;

/* As gpm_asf_read, from len bytes at buf; path is only used in messages. */
int gpm_asf_parse(const char *path, const char *buf, size_t len, const gpm_asf_read_opts_t *opts,
                  gpm_skeleton_t **out) GPM_RESULT_USED;

#endif
