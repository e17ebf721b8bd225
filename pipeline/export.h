/* export.h: the export stage: one BVH per kept path plus a TSV index (GPMGM Sec. 6).
 *
 * Each clip is one continuous take: the source sequence's lead_in frames just before the path's
 * first node (a training row of the source sequence), the path's poses (one frame per node; a node
 * below refit.nbase is a training row of Y, above it a row of refit.Y), then the target sequence's
 * lead_out frames just after the path's last node (a training row of the target sequence); lead-in
 * and lead-out are shortened where the sequence ends, never padded. The rows are decoded as ONE
 * sequence by gpm_feature_decode, placed where the source sequence's own trajectory (decoded from
 * its origin) is at the clip's first frame, so the root trajectory is continuous through both
 * seams and the lead-in is exactly the source motion. The frame rate is the layout's.
 *
 * Name: <from>-<to>-<k>.bvh with the action labels of the path's sequences (characters other
 * than letters, digits and ._+- replaced by '_') and k = rank + 1; two paths giving the same name
 * is an error. The index, written after every clip with gpm_file_save, is tab-separated with the
 * header line
 *   clip from to rank source_seq source_frame target_seq target_frame cost lead_in path_frames lead_out
 *   leave_s leave_s_to_end enter_s enter_s_to_end
 * where clip is the file name (relative to outdir), rank is k, *_seq are 0-based sequence indices,
 * source_frame / target_frame are the path's first / last node as 1-based frames of the source
 * clip: first + round(row * (last - first) / (nframes - 1)) over the sequence's recorded frame
 * range (exactly first + row when the rows are those frames; by time when the fit resampled), or
 * row + 1 when no range is recorded; cost is the path cost (round-trip number), lead_in
 * path_frames lead_out are the frame counts of the three parts, and the last four say where the
 * transition leaves its source clip and enters its target, in seconds (%.3f) from each clip's
 * first and to its last frame (the clips as the model holds them: trimmed and resampled).
 *
 * Feet: with o->foot_fix every clip gets the foot cleanup (footplant.h) with the contacts of
 * contact.h, the floor taken from the model's sources (gpm_export_feet). When the source clip
 * has fewer frames before the leave point than the lead-in asks (or the target after the enter
 * point than the lead-out), the clip is shortened there and a warning names the clip, once per
 * source clip. */
#ifndef GPM_EXPORT_H
#define GPM_EXPORT_H

#include "contact.h"
#include "gpmgm.h"
#include "pipeline.h"

typedef struct {
    int source_seq, source_frame; /* sequence and 0-based frame of the path's first node */
    int target_seq, target_frame; /* ... of its last node */
    int lead_in, path_frames, lead_out;
} gpm_export_info_t;

/* The clip of path p of m (stage REFIT, with skeleton and layout): *out is new (free with
 * gpm_clip_destroy), info (may be NULL) says what went in. Returns 0, GPM_EUSAGE (no skeleton or
 * layout, p out of range), GPM_EDATA (a node outside the refit set, a path not starting/ending in
 * its sequences), GPM_ENOMEM. */
int gpm_export_path_clip(const gpm_model_t *m, int p, int lead_in, int lead_out, gpm_clip_t **out,
                         gpm_export_info_t *info) GPM_RESULT_USED;

/* Sequence q of m (stage FIT or later, with skeleton, layout and Y) decoded from its origin:
 * the source clip as the model holds it. *out: free with gpm_clip_destroy. 0 or a negative
 * status. */
int gpm_export_source_clip(const gpm_model_t *m, int q, gpm_clip_t **out) GPM_RESULT_USED;

/* The feet of m's skeleton (spec as contact.h's gpm_feet_find) and the floor level of each contact
 * point over m's sources (floor: GPM_CONTACT_MAX_POINTS values). Returns the number of feet (0:
 * none found, floor all +INFINITY) or a negative status. */
int gpm_export_feet(const gpm_model_t *m, const char *spec, const gpm_contact_opts_t *co, gpm_feet_t *f,
                    double *floor) GPM_RESULT_USED;

/* The sources' floor-slide figure (contact.h's gpm_contact_slide_ref) over m's sequences of the
 * actions of sequences a and b (both out of range: every sequence), feet and floor from
 * gpm_export_feet: what the foot cleanup lifts a longer slide above, and eval judges it by. 0 or a
 * negative status. */
int gpm_export_slide_ref(const gpm_model_t *m, const gpm_feet_t *f, const double *floor, const gpm_contact_opts_t *co,
                         int a, int b, double ref[2]) GPM_RESULT_USED;

/* The same figure from episodes a caller already has (eval, from the sources as written):
 * sequence q's are ep[off[q] .. off[q + 1]), off holding m->nseq + 1 offsets. 0 or GPM_ENOMEM. */
int gpm_export_slide_ref_of(const gpm_model_t *m, const gpm_slide_t *ep, const int *off, int a, int b,
                            const gpm_contact_opts_t *co, double ref[2]) GPM_RESULT_USED;

/* 1 when sequence q of m is of the action of sequence a or of b (both out of range: every
 * sequence): the sources a clip from a to b is judged against. */
int gpm_export_same_actions(const gpm_model_t *m, int q, int a, int b);

/* The same with the path's poses decoded from its latent points through f_O (fo: the refitted
 * model's maps, gpm_prior_init(m, GPM_PRIOR_REFIT); NULL = the stored poses, as above). */

int gpm_export_path_clip_fo(const gpm_model_t *m, int p, int lead_in, int lead_out, const gpm_prior_t *fo,
                            gpm_clip_t **out, gpm_export_info_t *info) GPM_RESULT_USED;

/* Path p's clip exactly as gpm_stage_export writes it with options o (NULL: the defaults): its
 * lead-in and lead-out, --decode, and the foot cleanup (feet and floor from m's sources). m at
 * stage REFIT. *out: free with gpm_clip_destroy. What `gpmgm plot --strip` draws from a refit
 * model. 0 or a negative status. */
int gpm_export_written_clip(const gpm_model_t *m, int p, const gpm_pipeline_opts_t *o, gpm_clip_t **out,
                            gpm_export_info_t *info) GPM_RESULT_USED;

/* Path p's clip as export makes it from the stored poses: lead_in / lead_out frames, then the
 * foot cleanup when feet has any (feet and floor from gpm_export_feet, found once by a caller that
 * judges many paths, as compose does its loops). *out: free with gpm_clip_destroy. */
int gpm_export_cleaned_clip(const gpm_model_t *m, int p, int lead_in, int lead_out, const gpm_feet_t *feet,
                            const double *floor, gpm_clip_t **out, gpm_export_info_t *info) GPM_RESULT_USED;

/* The file name of path p ("walk-jog-1.bvh") into buf. 0, or GPM_EUSAGE when it does not fit. */
int gpm_export_clip_name(const gpm_model_t *m, int p, char *buf, size_t size) GPM_RESULT_USED;

#endif
