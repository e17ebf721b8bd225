/* footplant.h: foot cleanup: planted feet stay where they were planted (Kovar, Schreiner &
 * Gleicher, "Footskate cleanup for motion capture editing", SCA 2002, simplified).
 *
 * Input: a clip, its feet (contact.h), the floor level of each contact point and the contacts
 * (gpm_contact_detect on the same clip). Per foot, frame by frame:
 *  - while its ankle is in contact the ankle is held at its anchor; while only its toe is (heel
 *    lifted), or when holding the ankle of a pitching foot would push a toe that is also in
 *    contact into the floor (heel rise), the foot is moved so the toe stays at its anchor. An anchor is where the point is
 *    when that mode starts, plus the offset the foot had in the frame before, so the correction
 *    is continuous; a foot planted at the first contact frame stays exactly there. While both
 *    points are in contact the toe is held too (the foot turned about the held ankle, and that
 *    turn kept through a heel rise and eased out with the release), so a blend that turns the
 *    foot does not slide its toe.
 *  - in the first and last `edge` seconds of a contact (less the frame beside them, and at most a
 *    quarter of a short contact; not at an end the clip cuts) a point faster than `hold_speed` is
 *    not held: touch-down and lift-off move by nature, and eval leaves those frames out too.
 *  - after a contact ends the correction eases back to zero over `release` seconds (quintic), or
 *    longer where it would return faster than `release_speed`.
 *  - the foot is raised wherever a contact point would go below its floor (out of contact: by a
 *    smooth upper envelope over `release` of what each frame needs, falling to zero at a held
 *    frame next to it, so a foot that sinks as it lifts off is raised smoothly from its hold),
 *    and likewise wherever a point out of contact is below the height `clear` asks (a floor slide,
 *    contact.h, raised out of the contact band: a blend that sweeps a foot along the floor).
 * The root is lowered, by a smooth upper envelope over `release` of what each frame needs, so
 * that each leg reaches its target within `reach` of its full length; then two-link IK
 * (legik.h) puts each ankle on its target and keeps the foot's world orientation. */
#ifndef GPM_FOOTPLANT_H
#define GPM_FOOTPLANT_H

#include "contact.h"

typedef struct {
    double slide_ref[2]; /* metres: the sources' floor-slide figure (contact.h's
                          * gpm_contact_slide_ref) of ankles (0) and toes (1), as export takes it
                          * [INFINITY: no slide raised] */
    double slide_factor; /* gpm_footplant_fix raises a floor slide longer than this x slide_ref out
                          * of the contact band (eval fails a clip at 1.5x; below 1.25x the sources'
                          * own slides vary: Bandai walk + run clips' captured frames reach 1.17x) [1.25] */
    double release; /* seconds over which a released foot's correction eases out [0.2] */
    double release_speed; /* m/s: a larger correction eases out over longer, so that the foot
                           * returns at most this fast (0: always `release`) [0.25] */
    double reach;   /* share of a leg's full length the IK may use [0.995] */
    double hold_speed; /* m/s: in the first and last `edge` seconds of a contact a point moving
                        * faster is not held (touch-down, lift-off) [0.5] */
    double edge;       /* seconds [0.067] */
} gpm_footplant_opts_t;

typedef struct {
    int frames_locked;      /* frames with a foot held (either point of either foot) */
    double max_shift;       /* largest correction of an ankle target, skeleton units (fix: the
                             * largest distance an ankle moved, over all passes) */
    double max_hold_shift;  /* fix: the largest distance a held ankle moved (a foot the motion
                             * slid, held where it was planted), skeleton units */
    int max_hold_frame;     /* fix: its frame (0-based; -1 none) */
    int slides_raised;      /* fix: floor slides raised, summed over passes */
    double max_root_drop;   /* largest root lowering, skeleton units */
    double max_residual;    /* largest distance left between an ankle and its target */
} gpm_footplant_stats_t;

void gpm_footplant_opts_init(gpm_footplant_opts_t *o);

/* Apply the cleanup to c in place (see above). contact: nframes x f->npoints; floor: npoints;
 * clear (may be NULL; nframes x npoints): the height above its floor, skeleton units, a point
 * must have where its foot is not held. hold (may be NULL; nframes x f->nfeet) receives which
 * point each foot holds per frame: 0 none, 1 ankle, 2 toe. st may be NULL. 0, GPM_EUSAGE (bad
 * options or a clip without a movable root), GPM_ENOMEM. */
int gpm_footplant_apply(gpm_clip_t *c, const gpm_feet_t *f, const double *floor, const unsigned char *contact,
                        const double *clear, const gpm_footplant_opts_t *o, unsigned char *hold,
                        gpm_footplant_stats_t *st) GPM_RESULT_USED;

/* Detect the contacts of c with co and floor, and its floor slides longer than o->slide_factor x o->slide_ref (to
 * clear the contact band there), then apply the cleanup; detect again on the result and apply
 * again while the contacts change (at most 4 passes: moving a foot can bring it down slowly where
 * it was not in contact before). What export does to every clip. st: the largest figures of any
 * pass (the root drops and slides summed; max_shift over all passes). 0 or a negative status. */
int gpm_footplant_fix(gpm_clip_t *c, const gpm_feet_t *f, const double *floor, const gpm_contact_opts_t *co,
                      const gpm_footplant_opts_t *o, gpm_footplant_stats_t *st) GPM_RESULT_USED;

#endif
