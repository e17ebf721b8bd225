/* bvh.h: Biovision Hierarchy (BVH) motion files, read into and written from gpm_clip_t.
 *
 * Reading accepts what real exporters write: 0-6 channels per joint in any order (position channels
 * replace the OFFSET per axis, see skeleton.h), several ROOTs, keywords in any ASCII case
 * (Xrotation / XROTATION), tabs, CRLF / CR / mixed line ends, trailing blanks, exponent notation and
 * `.5`, `Frames:\t471`, names containing `:` or spaces. End Sites become joints with end_site = 1,
 * no channels, named "<parent>_End" (made unique with "_2", "_3", ...). Angles are converted to
 * radians; lengths stay in file units (skel->unit_m says what a unit is). Every error is recorded as
 * "path:line: what was expected, what was found".
 *
 * Writing produces what Blender's line-based importer reads: one keyword per line, braces on their
 * own lines, tab indentation, OFFSET before CHANNELS, one frame per line, "%.6f" numbers; the Frame Time in the shortest form that reads back
 * exactly (0.03333333333333333 for 30 fps, so tools read the rate as 30, not 30.0000003). */
#ifndef GPM_BVH_H
#define GPM_BVH_H

#include "skeleton.h"
#include "strbuf.h"

/* Caps on sizes read from a file, checked before allocating (GPM_ENOMEM when exceeded). Also:
 * frames x channels <= gpm_file_get_max() / 2 (every value takes at least 2 bytes of text, so the
 * data array is at most 4x the largest accepted input), and a `Frames:` count whose values cannot
 * fit in the bytes left after the header is GPM_EDATA, before anything is allocated for it. */
#define GPM_BVH_MAX_JOINTS 10000
#define GPM_BVH_MAX_FRAMES 10000000L

typedef struct {
    /* Metres per file length unit; 0 = guess from the figure's height H in file units: the
     * median, over up to 256 evenly spaced frames, of the extent along the up axis of the world
     * positions of all non-root joints (the OFFSET rest pose when the file has no frames). The
     * guess is the unit among metre, cm, mm, inch and the CMU unit (0.0254/0.45 m) that puts H
     * closest to 1.7 m on a log scale: H < 7.1 -> metre, 7.1-45 -> CMU unit, 45-107 -> inch,
     * 107-537 -> cm, above -> mm. (A plain "H > 20 means cm" rule would call the CMU conversions,
     * H ~ 30, cm.) On the shared data this gives cm for Bandai, IMUSim, Daz, Mixamo and mocapbank,
     * inch for PyMO and the CMU unit for cgspeed's 01_01. Default 0. */
    double unit_m;
    /* Up axis 0/1/2, or -1 = detect: the axis with the largest such median extent. Frames are
     * used rather than the OFFSET rest pose because some exporters (Bandai) lay the rest skeleton
     * along X and stand it up with the rotations; roots are left out because Bandai keeps a root
     * at the world origin above the walking Hips. Default -1. */
    int up;
    /* Frames kept, 1-based inclusive; last = 0 means to the end. The whole file is validated
     * either way. Defaults 1 and 0. */
    long first, last;
} gpm_bvh_read_opts_t;

typedef struct {
    /* Rotation order of every written joint, three letters of XYZ (e.g. "ZXY"), or NULL: a joint
     * read from a BVH with 3 rotation channels keeps its own order, every other joint gets ZXY.
     * Default NULL. */
    const char *order;
    /* Multiplies every length (offsets and position channels). Default 1. */
    double scale;
    /* Metres per written length unit, applied on top of scale (lengths x skel->unit_m / out_unit_m),
     * or 0: metres for an ASF skeleton (its unit is an artefact of the capture file: CMU's makes a
     * figure ~27 units tall), the skeleton's own unit otherwise (a BVH keeps its unit). A clip
     * whose unit is unknown (skel->unit_m 0) is written in its own unit when out_unit_m is 0 and
     * refused (GPM_EUSAGE) otherwise. Default 0. */
    double out_unit_m;
} gpm_bvh_write_opts_t;

/* The factor gpm_bvh_write applies to skel's lengths under opts (scale and out_unit_m), or
 * GPM_EUSAGE (message recorded) when it cannot be worked out. */
int gpm_bvh_write_scale(const gpm_skeleton_t *skel, const gpm_bvh_write_opts_t *opts, double *factor) GPM_RESULT_USED;

void gpm_bvh_read_opts_init(gpm_bvh_read_opts_t *o);
void gpm_bvh_write_opts_init(gpm_bvh_write_opts_t *o);

/* Read the BVH file at path (plain or gzip; "-" = stdin). opts may be NULL (defaults). On success
 * *out is a new clip (free with gpm_clip_destroy) with skel->source = GPM_SRC_BVH, every joint
 * euler = GPM_EULER_BVH and identity axis, and 0 is returned. On failure *out is NULL and
 * GPM_EDATA (malformed), GPM_ENOMEM (a size cap or allocation), GPM_EIO or GPM_EUSAGE (bad opts)
 * is returned with the message recorded. */
int gpm_bvh_read(const char *path, const gpm_bvh_read_opts_t *opts, gpm_clip_t **out) GPM_RESULT_USED;

/* As gpm_bvh_read, from len bytes in memory (need not be NUL-terminated); path is used only in
 * messages and as clip->source. */
int gpm_bvh_parse(const char *path, const char *buf, size_t len, const gpm_bvh_read_opts_t *opts,
                  gpm_clip_t **out) GPM_RESULT_USED;

/* Append the BVH text of clip to out (opts may be NULL). Rotation channels are written for every
 * joint that has rotation channels, as Euler angles in degrees of L = gpm_joint_local_rotation
 * (so an ASF axis is folded in), each frame's solution nearest the previous frame's (no wraps or
 * flips). Position channels are kept where the joint had any (all three are written) and the first
 * root always gets them. GPM_CH_LEN channels cannot be expressed: the first frame's lengths are
 * folded into the offsets and a warning is logged. Joints are written depth first, children in
 * index order. Returns 0, GPM_EUSAGE (bad opts or clip), GPM_ENOMEM or GPM_EDATA (non-finite
 * value). On failure out may hold a partial text. */
int gpm_bvh_write(const gpm_clip_t *clip, const gpm_bvh_write_opts_t *opts, gpm_str_t *out) GPM_RESULT_USED;

/* clip as a viewer reads it: written with opts (NULL: defaults, so an ASF skeleton in metres) and
 * parsed back (name: in messages and as clip->source) in the written unit and clip's up axis. *out:
 * new (free with gpm_clip_destroy), NULL on failure. 0 or as gpm_bvh_write / gpm_bvh_parse. */
int gpm_bvh_reread(const gpm_clip_t *clip, const gpm_bvh_write_opts_t *opts, const char *name,
                   gpm_clip_t **out) GPM_RESULT_USED;

/* gpm_bvh_write, then gpm_file_save to path (atomic; gzip when path ends in .gz). */
int gpm_bvh_save(const char *path, const gpm_clip_t *clip, const gpm_bvh_write_opts_t *opts) GPM_RESULT_USED;

#endif
