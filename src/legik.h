/* legik.h: two-link leg inverse kinematics on any skeleton (hip - knee - ankle joints).
 *
 * One solver for every user: the synth gait puts its feet on footprints with it, and the foot
 * cleanup (footplant.h) holds planted feet with it. Analytic, as in Kovar, Schreiner & Gleicher
 * (SCA 2002): the knee bends in the leg's current plane until the hip-ankle distance is the
 * hip-target distance (capped at `reach` of the leg's full length, so the knee never snaps
 * straight), then the thigh turns about the hip by the smallest rotation that takes the ankle to
 * the target. When the leg is straight (its shank's part across the thigh below
 * GPM_LEG_STRAIGHT of its length, about 1 degree of bend, with `bend` given; exactly straight
 * without) its plane is taken from `bend` (the direction the shank should move to bend the knee,
 * e.g. backwards; gpm_leg_bend of a frame where the knee is bent). Joints with fewer than three rotation channels
 * (an ASF hinge knee) get the nearest rotation they can express, so the solve is repeated a few
 * times; the foot keeps its world orientation when asked. */
#ifndef GPM_LEGIK_H
#define GPM_LEGIK_H

#include "skeleton.h"

typedef struct {
    int hip, knee, ankle;   /* joint indices: knee's parent is hip, ankle's parent is knee */
} gpm_leg_t;

/* Move frame (s->nchan values, changed in place: the rotation channels of hip, knee and, with
 * keep_foot, ankle) so that the ankle lands on target (world, skeleton units). bend may be NULL
 * (then the current bend, else the world axis after up, negated). reach in (0, 1]. Returns the
 * distance left between the ankle and the target (0 when reached; larger when out of reach), or a
 * negative status (GPM_ENOMEM, GPM_EUSAGE for a chain that is not hip -> knee -> ankle). */
double gpm_leg_ik(const gpm_skeleton_t *s, const gpm_leg_t *leg, const double target[3], const double *bend,
                  double reach, int keep_foot, double *frame);

/* gpm_leg_ik with the leg's swivel about the hip-ankle line given rather than left to the
 * smallest rotation: with hinge (world, non-NULL) the knee ends up bending about hinge made
 * perpendicular to the thigh and then turned by twist radians about the thigh (right-handed about
 * hip -> knee): a thigh rotation that is a swing followed by a twist about the bone, whose knee
 * bends about the thigh's own axis, as the synth gait draws its legs. The thigh turns so that its
 * hinge (the same rule on its current direction) follows, so a knee that bent about it still
 * does. bend is used only when hinge lies along the hip-ankle line; hinge NULL is gpm_leg_ik. */
double gpm_leg_ik_hinge(const gpm_skeleton_t *s, const gpm_leg_t *leg, const double target[3], const double *bend,
                        const double *hinge, double twist, double reach, int keep_foot, double *frame);

#define GPM_LEG_STRAIGHT 0.02

/* The bend direction of a leg whose hip, knee and ankle are at H, K, A: the shank's part across
 * the thigh over the shank's length into v (unit length when the leg is bent). Returns that part's
 * length (0 for a straight leg, < GPM_LEG_STRAIGHT within about a degree of straight). */
double gpm_leg_bend(const double H[3], const double K[3], const double A[3], double v[3]);

/* Rotation matrix R taking direction a to direction b by the smallest angle (identity for a zero
 * vector). */
void gpm_rot_between(const double a[3], const double b[3], double R[9]);

#endif
