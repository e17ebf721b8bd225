/* skeleton.h: the one skeleton and clip model for BVH and ASF/AMC, and forward kinematics.
 *
 * A joint's local transform is: translate by its offset (or by its position channels, which
 * replace the offset per axis they name), then rotate by L = C * M * C^T, where M is the rotation
 * its rotation channels describe (convention per joint, see rotation.h) and C is the ASF axis
 * (identity for BVH). World: R_j = R_parent * L_j, p_j = p_parent + R_parent * t_j. So an ASF
 * skeleton is stored as a BVH-like hierarchy whose offsets are the parent bone's direction*length,
 * and ASF -> BVH conversion is folding C into the channels. */
#ifndef GPM_SKELETON_H
#define GPM_SKELETON_H

#include <stddef.h>
#include "util.h"

typedef enum {
    GPM_CH_XPOS = 0, GPM_CH_YPOS, GPM_CH_ZPOS, /* translation along parent-frame axes */
    GPM_CH_XROT, GPM_CH_YROT, GPM_CH_ZROT,     /* rotation about local axes (radians) */
    GPM_CH_LEN                                 /* ASF `l`: change of this bone's length */
} gpm_chan_t;

#define GPM_MAX_CHAN 7
/* The channel's BVH name (and the model file's): "Xposition" .. "Zrotation", "length"; "?" out of range. */
const char *gpm_chan_name(gpm_chan_t c);

enum { GPM_SRC_BVH = 0, GPM_SRC_ASF = 1, GPM_SRC_MATRIX = 2 };

typedef struct {
    char *name;                 /* owned; BVH End Sites are named "<parent>_End" */
    int parent;                 /* index of the parent joint, -1 for a root; parents come first */
    int end_site;               /* 1 for a BVH End Site (or ASF leaf tip): no channels */
    double offset[3];           /* rest translation from the parent, in the parent's frame */
    double axis[9];             /* C, row-major; identity for BVH */
    int euler;                  /* GPM_EULER_BVH or GPM_EULER_ASF: how rotation channels compose */
    int nchan;
    gpm_chan_t chan[GPM_MAX_CHAN]; /* in file order */
    int chan0;                  /* column of this joint's first channel in a frame row */
    double limits[GPM_MAX_CHAN][2]; /* ASF limits (internal units), [-inf, inf] when none */
} gpm_joint_t;

typedef struct {
    int njoints;
    int nchan;          /* total channels per frame */
    gpm_joint_t *joints;
    double unit_m;      /* metres per skeleton length unit; 0 when unknown */
    int up;             /* up axis 0/1/2 (detected or set with --up) */
    int source;         /* GPM_SRC_BVH / GPM_SRC_ASF */
    char *name;         /* skeleton name (ASF :name), may be NULL */
    int mjoints;        /* joints allocated by gpm_skeleton_add_joint; 0 = exactly njoints */
} gpm_skeleton_t;

typedef struct {
    gpm_skeleton_t *skel; /* owned */
    int nframes;
    double frame_time;    /* seconds */
    double *data;         /* nframes x skel->nchan, row-major; radians, skeleton length units */
    char *source;         /* file name as given, owned, may be NULL */
} gpm_clip_t;

/* Allocate an empty skeleton (free with gpm_skeleton_destroy). */
gpm_skeleton_t *gpm_skeleton_init(void);
void gpm_skeleton_destroy(gpm_skeleton_t *s);
/* Deep copy, NULL on failure (message recorded). */
gpm_skeleton_t *gpm_skeleton_dup(const gpm_skeleton_t *s);
/* Append a joint (name copied), returning its index or GPM_ENOMEM. axis set to identity,
 * limits to +-inf, chan0 assigned by gpm_skeleton_finish. */
int gpm_skeleton_add_joint(gpm_skeleton_t *s, const char *name, int parent) GPM_RESULT_USED;
/* Assign chan0 for every joint and nchan; check parents precede children. */
int gpm_skeleton_finish(gpm_skeleton_t *s) GPM_RESULT_USED;
/* Index of the joint named name, or -1. */
int gpm_skeleton_find(const gpm_skeleton_t *s, const char *name);
/* Rest-pose height along the up axis (max - min of world positions), for tolerances. */
double gpm_skeleton_height(const gpm_skeleton_t *s);

/* Local rotation L = C M C^T of joint j for one frame's channel values. */
void gpm_joint_local_rotation(const gpm_joint_t *j, const double *frame, double L[9]);
/* The inverse of gpm_joint_local_rotation: write rotation L (= C M C^T) into joint j's rotation
 * channels of frame, each angle nearest prev (a frame of the same skeleton, or NULL). Joints with
 * one or two rotation channels get the nearest rotation they can express. */
void gpm_joint_set_local_rotation(const gpm_joint_t *j, const double L[9], const double *prev,
                                  double *frame);
/* Local translation of joint j (offset with position channels substituted). A GPM_CH_LEN value
 * len on j's parent lengthens the parent's bone: the offset becomes offset + len*unit(offset)
 * before position channels are substituted. */
void gpm_joint_local_translation(const gpm_skeleton_t *s, int j, const double *frame, double t[3]);

/* World positions (3 per joint) and optionally world rotations (9 per joint, may be NULL) of one
 * frame (skel->nchan values). */
void gpm_skeleton_fk(const gpm_skeleton_t *s, const double *frame, double *pos, double *rot);

/* A clip of nframes zeroed rows (data NULL when nframes * nchan == 0). Takes ownership of
 * take_skel, also on failure (it is freed then). NULL on failure (message recorded). */
/* Compare two skeletons for use in one model: same joints (names, parents, order), channels,
 * conventions and axes, offsets within tol (skeleton units), same up axis. Returns 0 when they
 * agree, 1 when not with msg (size bytes, may be 0) naming the first difference. */
int gpm_skeleton_compare(const gpm_skeleton_t *a, const gpm_skeleton_t *b, double tol, char *msg,
                         size_t size);

gpm_clip_t *gpm_clip_init(gpm_skeleton_t *take_skel, int nframes, double frame_time);
void gpm_clip_destroy(gpm_clip_t *c);

/* Added by the skeleton owner (no existing prototype changed):
 * Fill frame (s->nchan values) with the rest pose: position channels hold the offset component
 * they replace, rotation and length channels 0. gpm_skeleton_height measures this pose. */
void gpm_skeleton_rest_frame(const gpm_skeleton_t *s, double *frame);
/* Deep copy of a clip (its skeleton, data and source); NULL on failure (message recorded).
 * Free with gpm_clip_destroy. */
gpm_clip_t *gpm_clip_dup(const gpm_clip_t *c);

#endif
