/* amc.h: Acclaim AMC motion reader, paired with a skeleton read by asf.h.
 *
 * An AMC holds a header (`:FULLY-SPECIFIED`, `:DEGREES` or `:RADIANS`, '#' comments) and frames:
 * a frame-number line, then one "bone v1 v2 ..." line per bone with exactly that bone's dof count,
 * in the bone's dof order (root: its `order`). Bones a frame omits keep their rest pose (0, root
 * position channels: the root position). Rotations become radians; translations and `l` stay in
 * the ASF's length units. The root's TX TY TZ are absolute; a bone's tx ty tz are offsets from its
 * rest place, stored as rest offset + value because position channels replace the offset
 * (skeleton.h). That treats them as parent-frame axes, exact when the bone's axis C is identity
 * (no CMU bone has translation dof). The AMC stores no frame rate: it comes from opts (CMU 120). */
#ifndef GPM_AMC_H
#define GPM_AMC_H

#include <stddef.h>
#include "skeleton.h"

#define GPM_AMC_MAX_VALUES ((size_t)1 << 28) /* cap on frames * channels held in memory */

typedef struct {
    double input_fps;     /* frames per second of the capture (default 120, CMU) */
    long first, last;     /* 1-based inclusive range of frames (by position in the file) to keep;
                           * first = 1, last = 0 (to the end) by default */
    const char *asf_name; /* skeleton file named in "unknown bone" messages; NULL: "the ASF" */
} gpm_amc_read_opts_t;

/* Defaults: input_fps 120, first 1, last 0, asf_name NULL. */
void gpm_amc_read_opts_init(gpm_amc_read_opts_t *o);

/* Read the AMC at path (plain or gzip) for skeleton skel (from gpm_asf_read) into *out (free with
 * gpm_clip_destroy; the clip owns a copy of skel). opts may be NULL for defaults. Returns 0, or
 * GPM_EDATA ("path:line: ..."), GPM_EIO, GPM_ENOMEM, GPM_EUSAGE (bad opts); *out NULL on failure. */
int gpm_amc_read(const char *path, const gpm_skeleton_t *skel, const gpm_amc_read_opts_t *opts,
                 gpm_clip_t **out) GPM_RESULT_USED;

/* As gpm_amc_read, from len bytes at buf; path is used in messages and as the clip's source. */
int gpm_amc_parse(const char *path, const char *buf, size_t len, const gpm_skeleton_t *skel,
                  const gpm_amc_read_opts_t *opts, gpm_clip_t **out) GPM_RESULT_USED;

/* The subject skeleton paired with an AMC in the CMU layout: "DIR/16_15.amc[.gz]" -> "DIR/16.asf"
 * (the part of the file name before the first '_'; a name without '_' gives "DIR/NAME.asf").
 * The `#!OML:ASF` header line is never used: it names a capture-session file, not the subject.
 * Writes the path into buf (size bytes) and returns 0; GPM_EDATA when that file does not exist
 * (message suggests --asf), GPM_EUSAGE when it does not fit in buf. */
int gpm_amc_find_asf(const char *amc_path, char *buf, size_t size) GPM_RESULT_USED;

#endif
