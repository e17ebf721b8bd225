/* plot.h: SVG figures of a model (`gpmgm plot`): the latent space with its transitions (the
 * paper's Fig. 10) and a strip of stick figures along one kept transition (Fig. 11).
 *
 * Plain SVG 1.1 (no CSS, no scripts), every coordinate printed with "%.2f" (negative zero
 * printed as 0.00), elements in a fixed order: the same model gives byte-identical files.
 *
 * Latent plot: the latent points are projected on the first two principal axes of the sample
 * points X (eigenvectors of their covariance, each signed so that its largest component is
 * positive; a 1-D latent space gets a zero second axis), drawn with equal scales on both axes.
 * Elements: one <path class="action"> per action (one subpath per sequence of that action,
 * colour per action), one <path class="candidates"> holding every projected candidate segment
 * of m, or of opts.context (thin grey), one <polyline class="kept"> per kept path (thick, dark, arrow at its end, dot at
 * its start, numbered), a legend and axis labels with each axis's share of the variance.
 * Strip: the poses of kept path k, with `lead` source frames before it and `lead` target frames
 * after it, decoded (gpm_feature_decode) and run through forward kinematics, or with opts.clip
 * the frames of the clip as written (the path's frames from clip_lead_in on, as many around it as
 * the clip holds up to `lead`; its skeleton must have m's joints); each pose is drawn in
 * its own heading frame (rotated about the up axis by minus the trajectory joint's heading, its
 * trajectory joint at the slot centre), side view: forward axis to the right, up axis up. Every
 * `every`-th frame is drawn, one <path class="pose"> per figure; source frames in the source
 * action's colour, transition frames black, target frames in the target's colour; a dashed
 * <line class="seam"> between two drawn figures whose frames straddle a seam (a change of
 * segment, see gpm_eval_node, or a jump within one). */
#ifndef GPM_PLOT_H
#define GPM_PLOT_H

#include "model.h"
#include "strbuf.h"

typedef struct {
    int width, height;      /* latent plot size in pixels [900, 640] */
    int every;              /* strip: draw every n-th frame [3] */
    int lead;               /* strip: source / target frames around the path [9] */
    double figure_height;   /* strip: pixels per skeleton height [150] */
    /* latent plot: draw this model's candidates instead of m's own [NULL: m's]. The prune stage
     * keeps only the candidates of the kept paths, so the graph or project stage's model of the
     * same run gives back the cloud they were chosen from; it must hold m's sample points X. */
    const gpm_model_t *context;
    /* strip: path k's clip as written (the BVH export wrote, or gpm_export_written_clip) and its
     * lead-in in frames: the strip draws that clip's frames (the feet as exported, after the foot
     * cleanup) around its path frames [NULL: the path's poses decoded from the model] */
    const gpm_clip_t *clip;
    int clip_lead_in;
    const char *clip_name;  /* named in the strip's subtitle [NULL] */
    int per_row;            /* strip of a whole clip (gpm_plot_strip_clip): figures per row [10] */
} gpm_plot_opts_t;

void gpm_plot_opts_init(gpm_plot_opts_t *o);
/* 0 or GPM_EUSAGE naming the bad setting. */
int gpm_plot_opts_check(const gpm_plot_opts_t *o) GPM_RESULT_USED;

/* Append the latent-space SVG of m (any stage; candidates from PROJECTED on, paths from GRAPH
 * on) to out. o NULL = defaults. Returns 0, GPM_EUSAGE (no latent points; o->context with other
 * sample points), GPM_EDATA (node ids out of range), GPM_ENOMEM. */
int gpm_plot_latent(const gpm_model_t *m, const gpm_plot_opts_t *o, gpm_str_t *out) GPM_RESULT_USED;
/* Append the pose-strip SVG of kept path `path` (0-based) to out. Needs a skeleton, a layout and
 * Y. Returns 0, GPM_EUSAGE (no such path, matrix model), GPM_EDATA, GPM_ENOMEM. */
int gpm_plot_strip(const gpm_model_t *m, int path, const gpm_plot_opts_t *o, gpm_str_t *out) GPM_RESULT_USED;

/* Append the pose-strip SVG of a whole clip of m's skeleton (a composed clip, gpmgm compose):
 * every o->every-th frame, o->per_row figures to a row, each labelled with its time in
 * seconds and drawn as the path strip draws its poses; frame t in the colour of sequence
 * seq_at[t]'s action, or black where path_at[t] >= 0 (a kept path's frames: a switch or a loop),
 * a dashed seam where path_at changes. o->clip_name is named in the subtitle. 0, GPM_EUSAGE (no
 * skeleton, another skeleton's clip), GPM_ENOMEM. */
int gpm_plot_strip_clip(const gpm_model_t *m, const gpm_clip_t *clip, const int *seq_at, const int *path_at,
                        const gpm_plot_opts_t *o, gpm_str_t *out) GPM_RESULT_USED;
/* The colour of action k (first-seen order of the labels) in every figure, "#rrggbb". */
const char *gpm_plot_colour(int k);

#endif
