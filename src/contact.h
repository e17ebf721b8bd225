/* contact.h: foot contacts from the motion itself, one detector for the source clips, every
 * exported clip and eval.
 *
 * Feet. Each side has up to two contact points: the ankle (heel proxy) and the ball/toe joint
 * below it. They are found from the skeleton: an ankle is a joint (not an end site) whose name
 * holds "foot" or "ankle" and whose parent chain holds no other such joint; its toe point is the
 * child whose name holds "toe" or "ball", else its first non-end-site child, else its end site.
 * The two-link chain above the ankle (knee = parent, hip = grandparent) is what leg IK bends.
 * A spec overrides it: "ANKLE[+TOE],ANKLE[+TOE]" (joint names).
 *
 * Floor. Per contact point, the floor level is the point's lowest up-axis height in the
 * sources: the floor_pct percentile of its heights in each source clip, the minimum over clips
 * (a percentile, not the minimum, so that one glitched frame does not lower it).
 *
 * Contact. Point p is in contact at frame t when it is low (height above its floor at most
 * enter_height) and slow (speed, central differences, at most enter_speed); once in contact it
 * stays so while height <= exit_height and speed <= exit_speed (hysteresis), unless it is both
 * faster than enter_speed and more than `lift` above its lowest height in this contact (a
 * lift-off rises as it speeds up; a skating foot stays down). Gaps shorter than
 * min_gap seconds between contacts are filled, then contacts shorter than min_contact seconds
 * dropped. Thresholds are metres and metres per second, converted with the skeleton's unit
 * (when the unit is unknown the skeleton is taken as 1.7 m tall). */
#ifndef GPM_CONTACT_H
#define GPM_CONTACT_H

#include "skeleton.h"

#define GPM_FEET_MAX 2
#define GPM_CONTACT_MAX_POINTS (2 * GPM_FEET_MAX)

typedef struct {
    int nfeet;                 /* 0 .. GPM_FEET_MAX */
    int ankle[GPM_FEET_MAX];   /* joint indices */
    int toe[GPM_FEET_MAX];     /* -1 when the foot has no toe point */
    int knee[GPM_FEET_MAX];    /* parent of the ankle */
    int hip[GPM_FEET_MAX];     /* parent of the knee (the joint whose rotation swings the thigh) */
    int npoints;               /* contact points: foot f has point 2f (ankle) and 2f+1 (toe) */
} gpm_feet_t;

typedef struct {
    double enter_height, exit_height; /* metres above the point's floor [0.04, 0.06] */
    double enter_speed, exit_speed;   /* metres per second [0.35, 1.5] */
    double lift;                      /* metres [0.01] */
    double min_contact;               /* seconds [0.1] */
    double min_gap;                   /* seconds [0.1] */
    double floor_pct;                 /* percentile of a clip's heights taken as its floor [2] */
} gpm_contact_opts_t;

void gpm_contact_opts_init(gpm_contact_opts_t *o);
/* 0 or GPM_EUSAGE naming the bad setting. */
int gpm_contact_opts_check(const gpm_contact_opts_t *o) GPM_RESULT_USED;

/* 1 when joint name contains word (lower case) in any letter case: how feet, ankles and toes are
 * recognised by name. */
int gpm_name_has(const char *name, const char *word);
/* Find the feet of s (spec NULL or "" = by name, else the override above). Returns the number
 * of feet (>= 0; 0 = none found, f->nfeet 0) or GPM_EUSAGE when the spec names an unknown joint
 * or a chain without knee and hip. */
int gpm_feet_find(const gpm_skeleton_t *s, const char *spec, gpm_feet_t *f) GPM_RESULT_USED;
/* Point p is foot p/2's ankle (even p) or toe (odd p); its joint, or -1 when the foot has none. */
int gpm_feet_point_joint(const gpm_feet_t *f, int p);

/* Metres per skeleton unit of s (unit_m, else the 1.7 m assumption). */
double gpm_contact_unit(const gpm_skeleton_t *s);

/* World positions of the contact points over the clip: *pts = nframes x npoints x 3 (a point
 * without a joint repeats its foot's ankle). Free with free(). 0 or GPM_ENOMEM. */
int gpm_contact_track(const gpm_clip_t *c, const gpm_feet_t *f, double **pts) GPM_RESULT_USED;

/* Lower floor[p] (npoints values, start them at +INFINITY) to this clip's floor of each point. */
void gpm_contact_floor_add(const double *pts, int nframes, int npoints, int up, const gpm_contact_opts_t *o,
                           double *floor);

/* Speed of each point at each frame (nframes x npoints, metres per second): central
 * differences, one-sided at the ends, 0 for a one-frame clip. */
void gpm_contact_speed(const double *pts, int nframes, int npoints, double frame_time, double unit_m,
                       double *speed);

/* Contacts: contact[t * npoints + p] = 1 when point p is in contact at frame t. floor as above
 * (a point with a non-finite floor is never in contact). 0, GPM_EUSAGE (bad options), GPM_ENOMEM. */
int gpm_contact_detect(const double *pts, int nframes, int npoints, double frame_time, double unit_m, int up,
                       const double *floor, const gpm_contact_opts_t *o, unsigned char *contact) GPM_RESULT_USED;

/* A floor slide: what the contact detector does not hold, a foot point moving along its floor
 * faster than a contact starts. Point p slides at frame t when neither point of its foot is in
 * contact while p is within enter_height of its floor and faster than enter_speed. An episode is
 * a run of such frames of one point; its distance is the sum over them of the point's speed times
 * the frame time, each frame weighted by 1 - height / enter_height (a point on the floor counts
 * fully, one at the band's top not at all: a swing foot comes down slowing, a skating one stays
 * fast on the floor; unweighted, the Bandai walk's heel covers 0.4-0.6 m in the band on every
 * step as it comes down, as much as a blend sweeping a foot along the floor). */
typedef struct {
    int point, first, n;  /* contact point (even: an ankle, odd: a toe), first frame, frames */
    double dist;          /* metres, weighted as above */
    double hmin;          /* metres: the lowest the point came above its floor */
} gpm_slide_t;

/* The floor slides of a clip, from its points' track, speed (gpm_contact_speed) and contacts
 * (gpm_contact_detect with the same o, floor and unit). Writes up to max episodes (in point, then
 * frame order) to ep (may be NULL) and returns how many there are (at most
 * npoints * ((nframes + 1) / 2)). */
int gpm_contact_slides(const double *pts, const double *speed, const unsigned char *contact, int nframes, int npoints,
                       double frame_time, double unit_m, int up, const double *floor, const gpm_contact_opts_t *o,
                       gpm_slide_t *ep, int max);
/* Track and contacts of clip c in one: *pts as gpm_contact_track (free with free()), contact
 * (nframes x npoints, the caller's) as gpm_contact_detect with o and floor. 0 or a negative
 * status (*pts NULL). */
int gpm_contact_clip_detect(const gpm_clip_t *c, const gpm_feet_t *f, const double *floor, const gpm_contact_opts_t *o,
                            double **pts, unsigned char *contact) GPM_RESULT_USED;
/* Track, contacts (o, floor), speeds and floor slides of clip c in one: *ep (free with free())
 * of *n episodes. 0 or a negative status (*ep NULL). */
int gpm_contact_clip_slides(const gpm_clip_t *c, const gpm_feet_t *f, const double *floor, const gpm_contact_opts_t *o,
                            gpm_slide_t **ep, int *n) GPM_RESULT_USED;
/* The sources' slide figure a clip's slides are judged by, per point kind (ref[0] ankles, ref[1]
 * toes): the p95 of the distances of the n episodes ep of that kind, at least enter_speed x
 * min_contact (a slide shorter than a contact the detector would drop). 0 or GPM_ENOMEM. */
int gpm_contact_slide_ref(const gpm_slide_t *ep, int n, const gpm_contact_opts_t *o, double ref[2]) GPM_RESULT_USED;
/* The largest ratio of an episode's distance to its kind's ref (0 without episodes); *which (may
 * be NULL) gets that episode's index, or -1. */
double gpm_contact_slide_worst(const gpm_slide_t *ep, int n, const double ref[2], int *which);

/* Percentile p (0..100) of v (n values, sorted in place), linear between order statistics; NAN
 * for n == 0. */
double gpm_percentile(double *v, int n, double p);

#endif
