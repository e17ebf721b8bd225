/* mocap.h: open any clip the user names: `PATH[:FIRST-LAST]`, BVH or ASF/AMC, plain or gzip.
 *
 * The format is chosen by the file name (.bvh, .amc, optionally .gz); an AMC is paired with its
 * skeleton by opts->asf, else by the subject's NN.asf beside it (CMU layout), else an error. */
#ifndef GPM_MOCAP_H
#define GPM_MOCAP_H

#include <stddef.h>
#include "skeleton.h"

typedef struct {
    const char *asf;   /* skeleton for AMC input (--asf), NULL: find NN.asf beside the AMC */
    double input_fps;  /* AMC capture rate (--input-fps), default 120 (CMU) */
    double unit_m;     /* BVH metres per unit (--unit), 0 = guess (see bvh.h) */
    int up;            /* up axis 0/1/2 (--up), -1 = detect */
} gpm_mocap_opts_t;

/* GPM_MOCAP_MODEL: a gpmgm model file (.xml), no motion, named so that every command that takes
 * either tells them apart by one rule. */
enum { GPM_MOCAP_UNKNOWN = 0, GPM_MOCAP_BVH, GPM_MOCAP_AMC, GPM_MOCAP_ASF, GPM_MOCAP_MODEL };

void gpm_mocap_opts_init(gpm_mocap_opts_t *o);
/* The kind of file by its name (ignoring a .gz suffix and case). */
int gpm_mocap_kind(const char *path);
/* Split "PATH:FIRST-LAST" (also "PATH:FIRST-" and "PATH:N") into path (copied into buf) and a
 * 1-based inclusive range; no suffix gives first = 1, last = 0 (to the end). A colon not followed
 * by such a range belongs to the path. Returns 0, or GPM_EUSAGE for a bad range (e.g. 5-2). */
int gpm_clipspec_parse(const char *spec, char *buf, size_t size, long *first, long *last) GPM_RESULT_USED;
/* Read the clip a spec names. *out: new clip (gpm_clip_destroy), source = the spec's path as
 * given. Returns 0 or a negative status with the message recorded. */
int gpm_mocap_read(const char *spec, const gpm_mocap_opts_t *opts, gpm_clip_t **out) GPM_RESULT_USED;

#endif
