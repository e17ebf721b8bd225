/* compose.h: clips on demand from an action script (`gpmgm compose`).
 *
 * A script is a list of steps, "walk 3s, jump, walk 5s": an action label of the model, and a
 * duration (a number with a unit: s, ms or f for frames; "3 s" also reads) or none. Steps are
 * separated by commas, semicolons or line breaks; '#' starts a comment to the end of the line.
 *
 * The clip plays the model's own captured frames (rows of Y, sequence by sequence) and switches
 * between them only through the model's kept paths (stage REFIT), whose frames it plays as export
 * does: leaving sequence s at a path's first node (a frame of s) and continuing after its last
 * node. A path between two actions is a switch from one step to the next; a path from an action to
 * itself (`--loops` on the build) is a loop inside a step, so a step can run longer than its clips.
 * The first step starts in a sequence of its action: at its first frame when the step has no
 * duration, else at whichever frame times the first switch best (the first frame when as good).
 *
 * Timing, in frames at the model's frame rate. A step starts at the first frame of the transition
 * into it (the first step at frame 0) and lasts until the next starts (the last: to the clip's
 * end). Requested starts: the first step at 0; a step after one with a duration d at the previous
 * requested start + d; a step after an open one (no duration) at the time that step actually
 * ended, so an open step sets the schedule from there on. The plan minimises, over every choice
 * of start sequence, loop and switch, the sum of the start costs, |achieved - requested| frames
 * plus 100 per frame beyond 0.5 s (so every step starts within 0.5 s of its time whenever some
 * plan can; a start still further off gets a note saying why: the switch times the step before
 * offers from where it was entered, or that it is shorter than the model's shortest switch interval
 * there), and half the last step's miss of its requested end, plus for each open step the frames of
 * its sequence it leaves unplayed (an open step plays once, to the end of its clip or as far as
 * the latest transition to the next step allows; it loops, at a cost above any of those, only when
 * the transition out of its clip leaves before the one into it enters, as a return such as
 * walk / jump / walk may need), plus 0.01 frame per transition (fewer seams win a tie). Only the
 * loops whose own clip (as export writes it) passes eval's seam, smoothness, foot and floor checks
 * are played (loop_check). Exact dynamic programming over (step, entry point, time); remaining
 * ties go to a hash of the seed and the choice, so --seed picks among equal choices and the
 * same script gives the same clip. The rows are decoded as one sequence (gpm_feature_decode), so the root trajectory
 * (heading and position) is continuous through every seam, before any contact is found; then
 * planted feet are held through every seam by the same foot cleanup export gives each
 * transition clip (footplant.h). */
#ifndef GPM_COMPOSE_H
#define GPM_COMPOSE_H

#include "model.h"
#include "skeleton.h"
#include "strbuf.h"

typedef struct {
    char action[64];
    double seconds;          /* requested duration in seconds, < 0 = none (an open step) */
    double frames;           /* > 0 when the script gave it in frames (90f): then seconds is -1 */
    int line, col;           /* where the step starts in the script, 1-based */
} gpm_compose_step_t;

typedef struct {
    int nsteps;
    gpm_compose_step_t *steps; /* owned */
} gpm_compose_script_t;

/* Parse a script; name is used in messages ("name:line:col: ..."). *out: free with
 * gpm_compose_script_destroy. Returns 0, GPM_EDATA (a bad duration, an empty script, a label too
 * long), GPM_ENOMEM. */
int gpm_compose_script_parse(const char *name, const char *text, gpm_compose_script_t **out) GPM_RESULT_USED;
void gpm_compose_script_destroy(gpm_compose_script_t *s);

typedef struct {
    unsigned long seed;      /* picks among equal choices [1] */
    double max_seconds;      /* refuse scripts asking for longer clips [3600] */
    int foot_fix;            /* hold planted feet through the whole clip, as export does for every
                              * transition clip (footplant.h; floor from the model's sources) [1] */
    const char *feet;        /* foot joints (contact.h spec), NULL = by name [NULL] */
    int loop_check;          /* play only the loops whose own clip (as export writes it) passes eval's
                              * seam, smoothness, foot, floor and floor-slide checks [1] */
} gpm_compose_opts_t;

void gpm_compose_opts_init(gpm_compose_opts_t *o);

/* One step as composed. Frames are 0-based output frames. */
typedef struct {
    int path_in;             /* the kept path (index into m->paths) entering the step, -1 for the first */
    int first;               /* first frame (the transition's first frame) */
    int nframes;             /* frames until the next step starts (or the clip ends) */
    int trans_frames;        /* frames of path_in */
    int loops;               /* loops (paths from the action to itself) played in the step */
    int seq, seq_first, seq_last; /* the sequence the step enters (or starts in), its frame there and
                                   * the last frame played before the step's switch (0-based) */
    double req_start, req_seconds; /* seconds; req_seconds < 0 for an open step */
    char note[512];          /* why a step is off its time, or what an open step played */
} gpm_compose_result_t;

typedef struct {
    int nsteps;
    gpm_compose_result_t *steps; /* owned, nsteps */
    gpm_compose_step_t *script;  /* owned copy of the script's steps */
    gpm_clip_t *clip;            /* owned: the composed clip */
    double frame_time;
    int nseams;                  /* transitions played, loops included */
    int *seam_first, *seam_len;  /* owned: output frames of each played path */
    int *seam_path;              /* owned: which kept path each one is */
    double max_start_error;      /* seconds, over the steps after the first */
    int foot_frames;             /* frames in which the foot cleanup held a foot (0: none or off) */
    double foot_shift_mm;        /* its largest ankle correction */
    int foot_shift_frame;        /* the output frame (0-based) of that correction */
    char *loops_dropped;         /* owned, NULL for none: the loops not played, "walk-walk-1 (smooth), ..." */
} gpm_compose_t;

/* Compose the script from m (stage REFIT, with skeleton and layout). Refuses before composing
 * anything, naming the step (1-based, with its script position): an action the model does not
 * have, a step repeating the previous step's action, two consecutive actions the model keeps no
 * transition between, a script no sequence of transitions can play. *out: free with
 * gpm_compose_destroy. Returns 0, GPM_EDATA (refused), GPM_EUSAGE (stage, no skeleton), GPM_ENOMEM. */
int gpm_compose_run(const gpm_model_t *m, const gpm_compose_script_t *s, const gpm_compose_opts_t *o,
                    gpm_compose_t **out) GPM_RESULT_USED;
void gpm_compose_destroy(gpm_compose_t *c);

/* The timing report: a header line
 *   step action requested_start_s start_s requested_duration_s duration_s first_frame frames
 *   transition transition_frames loops note paths
 * then one line per step (step 1-based; seconds with 3 decimals; requested_duration_s "once" for
 * an open step; first_frame 1-based; transition the clip name export gives the path, without
 * .bvh, "-" for the first step; paths every path played in the step, the transition into it first,
 * as FIRST:FRAMES:NAME, comma-separated, FIRST 1-based, "-" for none). 0 or GPM_ENOMEM. */
int gpm_compose_tsv(const gpm_compose_t *c, const gpm_model_t *m, gpm_str_t *out) GPM_RESULT_USED;
/* One summary line (no newline): steps, duration, transitions and loops, the largest start error,
 * the foot cleanup's largest correction and where (m names the path), the loops not played. */
int gpm_compose_summary(const gpm_compose_t *c, const gpm_model_t *m, gpm_str_t *out) GPM_RESULT_USED;

/* A composed clip (as read back from its BVH) cut at its seams, for gpmgm eval: one window per
 * path the timing report at tsv_path lists (its `paths` column), 1 s either side of the path (the
 * context export gives a transition clip) but not past the nearest switch between two actions on
 * either side nor the clip's ends (a step's loops show its action, so they count as its frames),
 * with the path's sequences and the frame counts before, in and after it; named "CLIP seam K
 * (PATH)". The lead check then asks each switch to show 0.5 s of each action around it, and not a
 * loop: it shows its action on both sides and throughout. *win: a new array (free with
 * gpm_compose_windows_free). Returns
 * the number of windows (>= 0), GPM_EDATA (the report does not fit the clip or names a path the
 * model does not keep, with path:line), GPM_EIO, GPM_ENOMEM. */
typedef struct {
    gpm_clip_t *clip;            /* owned */
    char *name;                  /* owned */
    int source_seq, target_seq;
    int lead_in, path_frames, lead_out;
    int no_lead;                 /* 1 for a loop: eval's lead check does not apply (eval.h) */
} gpm_compose_window_t;
int gpm_compose_windows(const gpm_model_t *m, const gpm_clip_t *clip, const char *clip_name, const char *tsv_path,
                        gpm_compose_window_t **win) GPM_RESULT_USED;
void gpm_compose_windows_free(gpm_compose_window_t *win, int n);

/* Per frame of a composed clip (clip->nframes entries each, caller's arrays), from its timing
 * report at tsv_path: seq_at a sequence of the action of the step the frame belongs to (the
 * model's first of that action), path_at the kept path it plays (-1 for the step's captured
 * frames). For `gpmgm plot --strip --clip`. 0, GPM_EDATA (with path:line), GPM_EIO, GPM_ENOMEM. */
int gpm_compose_frames(const gpm_model_t *m, const gpm_clip_t *clip, const char *tsv_path, int *seq_at,
                       int *path_at) GPM_RESULT_USED;

#endif
