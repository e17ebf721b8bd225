/* resample.h: change a clip's frame rate. Integer ratios decimate (every k-th frame, exact);
 * other ratios interpolate: position channels linearly, each joint's local rotation by quaternion
 * slerp, converted back to the joint's own channels nearest the previous frame. */
#ifndef GPM_RESAMPLE_H
#define GPM_RESAMPLE_H

#include "skeleton.h"

/* New clip at fps frames per second from clip (*out: gpm_clip_destroy). The output covers the
 * input's time span [0, (n-1) dt]. Returns 0, GPM_EUSAGE for fps <= 0 or above 10x the input
 * rate, GPM_ENOMEM. */
int gpm_clip_resample(const gpm_clip_t *clip, double fps, gpm_clip_t **out) GPM_RESULT_USED;
/* The decimation step when fps divides the clip's rate (within 1e-6 relative), else 0. */
int gpm_clip_decimation(const gpm_clip_t *clip, double fps);

#endif
