/* track_report.h: what `gpmgm track` writes: the per-frame CSV, the SVG error curves, and the
 * summary lines. Each appends to a string the caller saves (formats/fileio.h), so output files are
 * written whole or not at all; numbers are printed with fixed formats, so the same run gives the
 * same bytes. */
#ifndef GPM_TRACK_REPORT_H
#define GPM_TRACK_REPORT_H

#include "strbuf.h"
#include "track.h"

/* One tracked clip, as the report needs it (everything borrowed). */
typedef struct {
    const char *name;                /* the clip as given */
    const gpm_track_result_t *res;
    const gpm_track_frame_t *frames; /* res->nframes entries */
    const gpm_track_change_t *changes;
    int nchanges;
    double frame_time;               /* seconds per tracked frame */
    double window;                   /* seconds either side of a transition (shaded) */
} gpm_track_clip_t;

/* The per-frame CSV of every clip, one header line:
 *   clip,frame,source_frame,time_s,phase,action,err_mm,near_transition,ess,diffusion,loglik,
 *   estimate_action,x1..xq,share_<action>...
 * frame 1-based at the model's rate; source_frame in the trial's numbering; phase and action
 * empty when not annotated; diffusion the extra noise of the next frame's proposal, spacings
 * (gpm_track_result_t.diff); loglik the log of the frame's predictive likelihood (.loglik);
 * estimate_action the action of the training point nearest the estimate ("path" for a
 * transition point of the refit); share_A the weight of the particles nearest a training point
 * of action A. */
int gpm_track_csv(const gpm_tracker_t *t, const gpm_track_clip_t *clips, int n, gpm_str_t *out) GPM_RESULT_USED;

/* An SVG with one panel per clip: the error curve over time, the windows around the transitions
 * that count shaded and their frames marked (solid line, labelled FROM->TO), other phase changes
 * dotted, and two bands under the curve: the annotated action and the estimate's nearest action
 * per frame, one colour per action. title (may be NULL) heads the figure. */
int gpm_track_svg(const gpm_tracker_t *t, const gpm_track_clip_t *clips, int n, const char *title,
                  gpm_str_t *out) GPM_RESULT_USED;

/* The summary: one line per clip and one for all, human-readable, then a last machine-readable
 * line "track<TAB>key=value..." (rms_all, rms_near, frames, frames_near, action_acc,
 * action_acc_near, ess_mean). */
int gpm_track_summary(const gpm_tracker_t *t, const gpm_track_clip_t *clips, int n, gpm_str_t *out) GPM_RESULT_USED;

#endif
