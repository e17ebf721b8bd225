/* synth.h: the project's own example data: procedural walk and jog cycles on a CMU-like skeleton.
 *
 * `make demo` and the golden tests run on these clips, so the project never needs outside data to
 * show its main job. The motion is a parametric gait that plants its feet: footprints are laid
 * along the path, each foot stays on its footprint (rolling 2 cm forward) while planted, lifts and
 * swings to the next one, and the legs reach their targets by two-link inverse kinematics; the
 * root rises and falls with the legs' reach (walk) or bounces, lowest at mid-stance (jog, with a
 * flight phase). Counter-swinging arms, pelvic yaw and roll, and a small seeded variation per
 * cycle (amplitudes, speed, stride) so that no two cycles are identical, as in real capture.
 * Units are centimetres, Y up, Z forward; a planted foot's toe base touches y = 0. */
#ifndef GPM_SYNTH_H
#define GPM_SYNTH_H

#include "skeleton.h"

typedef enum { GPM_SYNTH_WALK = 0, GPM_SYNTH_JOG = 1 } gpm_synth_action_t;

typedef struct {
    gpm_synth_action_t action;
    double seconds;     /* clip duration */
    double fps;         /* frames per second */
    unsigned long seed; /* variation between cycles */
    double start[2];    /* start position on the ground plane (x, z), cm */
    double heading;     /* start heading, radians about +Y */
} gpm_synth_opts_t;

void gpm_synth_opts_init(gpm_synth_opts_t *o);
/* Returns 0 or GPM_EUSAGE with a message. */
int gpm_synth_opts_check(const gpm_synth_opts_t *o);
/* Parse "walk" / "jog" into *a; 0 or GPM_EUSAGE. */
int gpm_synth_parse_action(const char *s, gpm_synth_action_t *a);
/* The example skeleton: 19 joints plus end sites, ZXY rotations, 6 channels on Hips.
 * Free with gpm_skeleton_destroy; NULL on failure. */
gpm_skeleton_t *gpm_synth_skeleton(void);
/* Generate one clip; *out freed with gpm_clip_destroy. */
int gpm_synth_clip(const gpm_synth_opts_t *o, gpm_clip_t **out) GPM_RESULT_USED;

#endif
