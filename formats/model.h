/* model.h: the GPMGM model record and its XML file (load/save/diff).
 *
 * The record is plain data; each pipeline stage fills its own optional section and raises `stage`,
 * so a reader knows how far a model has come. A section is in the file exactly when the stage
 * has reached it (see gpm_stage_t); gpm_model_check enforces that, so a stage that fills a
 * section must also raise `stage`. The file format is versioned and checked against the schema
 * of record, formats/gpmgm-model.xsd (embedded in the library), on load.
 *
 * File layout (fixed element and attribute order, two-space indentation, one matrix row per line,
 * numbers through gpm_str_putd, so load+save is byte-identical and files diff well):
 *   <gpmgm-model version="1" stage="fit">
 *     <fit .../>            objective start/end, iterations, seed; command, tool version optional
 *     <skeleton>            optional (absent for a matrix fit)
 *     <layout>              optional (absent when layout.nfull == 0)
 *     <sequences>
 *     <Y>                   optional (absent when Y.rows == Y.cols == 0)
 *     <X> <W> <theta> <thetad> <lambda>
 *     <endpoints>           stage >= ENDPOINTS
 *     <constraints>         stage >= CONSTRAINED
 *     <candidates>          stage >= INTERPOLATED (latent projections filled from PROJECTED on;
 *                           from PRUNED on usually only those the kept paths run through)
 *     <paths>               stage >= GRAPH (after PRUNED only the kept paths remain)
 *     <refit>               stage >= REFIT
 *   </gpmgm-model>
 * Indices in the file and the record are 0-based unless a field says otherwise. */
#ifndef GPM_MODEL_H
#define GPM_MODEL_H

#include <stddef.h>
#include "matrix.h"
#include "skeleton.h"
#include "feature.h"
#include "sgp.h"
#include "strbuf.h"

#define GPM_MODEL_FORMAT "gpmgm-model"
/* Version 2 added `source-frame-time` on <seq> and the <sparse> section; version 1 files load
 * (their frames are then estimates), and an older gpmgm refuses a version 2 file by its number
 * rather than by the first attribute it does not know. */
#define GPM_MODEL_VERSION 2

/* Pipeline stages, in order; a model at stage S holds every section of the stages <= S. */
typedef enum {
    GPM_STAGE_FIT = 0,      /* GPDM fitted: sequences, Y, X, W, theta, thetad, lambda */
    GPM_STAGE_ENDPOINTS,    /* + endpoints: candidate transition pairs between sequences */
    GPM_STAGE_CONSTRAINED,  /* + constraints: refitted with pairs pulled together */
    GPM_STAGE_INTERPOLATED, /* + candidates: interpolated transition poses */
    GPM_STAGE_PROJECTED,    /* candidates' latent projections filled */
    GPM_STAGE_GRAPH,        /* + paths: graph searched */
    GPM_STAGE_PRUNED,       /* paths pruned to the kept ones, and (by default) the candidates
                             * to those the kept paths run through */
    GPM_STAGE_REFIT,        /* + refit: mappings refitted with the transitions added */
    GPM_STAGE_COUNT
} gpm_stage_t;

typedef struct {
    char *action;        /* action label, owned, never NULL in a valid model */
    char *source;        /* file name as given (never made absolute), owned; may be NULL */
    int first, last;     /* 1-based source frame range used (inclusive), 0 0 when not a clip */
    int start;           /* first row of this sequence in X and Y */
    int nframes;         /* rows */
    gpm_seq_start_t origin;
    /* Seconds per frame of the source file (its own rate, before the fit resampled it): row r
     * lies at source frame first + r * layout.frame_time / source_frame_time. 0 = not recorded
     * (a matrix fit, or a model written before the attribute existed). */
    double source_frame_time;
} gpm_model_seq_t;

typedef struct {
    double objective_start, objective_end;
    int iterations;
    unsigned long seed;
    char *command;       /* command line, owned; NULL or "" = not written (--no-provenance) */
    char *tool_version;  /* owned; NULL = not written */
} gpm_fit_record_t;

/* A candidate transition: from frame i of sequence a to frame j of sequence b. */
typedef struct {
    int a, i;            /* sequence index, frame within that sequence (0-based) */
    int b, j;
    double cost;
} gpm_model_endpoint_t;

/* Rows r0 and r1 of X that the constrained fit pulls together with this weight. */
typedef struct {
    int r0, r1;
    double weight;
} gpm_model_constraint_t;

/* An interpolated transition segment. */
typedef struct {
    int endpoint;        /* index into endpoints */
    int from_offset;     /* frames added to the endpoint's i (may be negative) */
    int to_offset;       /* frames added to the endpoint's j */
    int length;          /* frames of the segment */
    char *method;        /* interpolation method name, owned, never NULL in a valid model */
    gpm_mat_t poses;     /* length x D, in the layout of Y */
    gpm_mat_t latent;    /* length x q after PROJECTED; 0 x 0 before */
} gpm_model_candidate_t;

/* A kept path of the motion graph. */
typedef struct {
    int from, to;        /* sequence indices (actions) it connects */
    int rank;            /* 0 = best path for this (from, to) */
    double cost;
    int nnodes;
    int *nodes;          /* nnodes node ids (rows of the augmented latent set), owned */
    gpm_mat_t points;    /* nnodes x q latent points, or 0 x 0 when not stored */
} gpm_model_path_t;

/* The mappings refitted on the training rows plus the transitions. */
typedef struct {
    int nbase;           /* the first nbase rows of X and Y are the original training rows */
    gpm_mat_t Y;         /* M x D, full augmented training set */
    gpm_mat_t X;         /* M x q */
    double *W;           /* D values (Y.cols), owned */
    double theta[3];
    double thetad[4];
    double lambda;
} gpm_model_refit_t;

typedef struct {
    int version;               /* GPM_MODEL_VERSION after init, the file's after load (saving writes the current one) */
    gpm_stage_t stage;         /* how far the pipeline has come */
    gpm_fit_record_t fit;
    gpm_skeleton_t *skel;      /* owned; NULL for a matrix fit */
    gpm_layout_t layout;       /* keep/mean owned; nfull == 0 for a matrix fit without layout */
    int nseq;
    gpm_model_seq_t *seq;      /* owned */
    gpm_mat_t Y;               /* N x D training rows, or 0 x 0 when not stored */
    gpm_mat_t X;               /* N x q latent points */
    int D;                     /* observation dims: length of W (Y.cols when Y is stored) */
    double *W;                 /* D per-dimension scales, owned */
    double theta[3];           /* observation kernel: inverse width, variance, noise precision */
    double thetad[4];          /* dynamics: linear weight, inverse width, RBF variance, precision */
    double lambda;             /* dynamics weight (1, or D/q balanced) */
    /* Sparse GPs (src/sgp.h): approx GPM_APPROX_DENSE (0), or DTC / FITC with inducing inputs U
     * for f_O and Ud for f_D (rows x q each, owned), the <sparse> section. Every map rebuilt from
     * the model (pipeline/prior.c) uses them, the refit's included. */
    int approx;
    gpm_mat_t U, Ud;
    /* stage >= ENDPOINTS */
    int nendpoints;
    gpm_model_endpoint_t *endpoints;
    /* stage >= CONSTRAINED */
    int nconstraints;
    gpm_model_constraint_t *constraints;
    /* stage >= INTERPOLATED */
    int ncandidates;
    gpm_model_candidate_t *candidates;
    /* stage >= GRAPH */
    int npaths;
    gpm_model_path_t *paths;
    /* stage >= REFIT */
    gpm_model_refit_t refit;
} gpm_model_t;

/* Row `row` (0-based) of sequence S, at the fit's frame_time, as a 1-based frame of its source
 * file, the nearest one (rows between two source frames when the fit interpolated a rate); *seconds
 * (may be NULL) the time of that frame from the file's first frame. Without source_frame_time
 * (older models) the rows are spread proportionally over first..last: exact when the fit kept
 * the rate, an estimate (to a frame or two) when it resampled; returns 1 then, else 0. */
int gpm_model_seq_frame(const gpm_model_seq_t *S, double frame_time, int row, int *frame, double *seconds);
/* The inverse: the row (0-based) of S nearest 1-based source frame `frame`, or -1 when the frame
 * lies outside the range first..last the sequence holds. */
int gpm_model_seq_row(const gpm_model_seq_t *S, double frame_time, int frame);

/* Options of gpm_model_diff_opts. */
typedef struct {
    double tol;          /* absolute part of the tolerance, atol [0] */
    double rtol;         /* relative part: numbers agree when |a - b| <= tol + rtol |b| [0] */
    int provenance;      /* 1: also compare the command line and tool version [0] */
    int ignore_provenance; /* 1: ignore the seed, command line, tool version and clip paths [0] */
    int max;             /* differences recorded before the comparison stops (>= 1) [1] */
} gpm_model_diff_opts_t;

/* Defaults: exact comparison (tol 0), absolute, provenance ignored. */
void gpm_model_diff_opts_init(gpm_model_diff_opts_t *o);

/* An empty model (stage FIT, version GPM_MODEL_VERSION, lambda 1, no sections), or NULL on
 * failure (message recorded). Free with gpm_model_destroy. */
gpm_model_t *gpm_model_init(void);
/* Free *m and everything it owns (skeleton included), then set *m = NULL. Accepts m or *m NULL. */
void gpm_model_destroy(gpm_model_t **m);

/* "fit", "endpoints", ... as written in the file; NULL for an out-of-range value. */
const char *gpm_model_stage_name(int stage);

/* Check sizes, index ranges and that the sections present match `stage`. Returns 0, or
 * GPM_EDATA with a message naming the first problem. Does not check numbers for finiteness
 * (gpm_model_write does); a load also checks values (hyperparameters positive, poses within
 * 1e10). */
int gpm_model_check(const gpm_model_t *m) GPM_RESULT_USED;

/* Read and schema-check a model file (gzip transparent, "-" = stdin). On success *out is a new
 * model (free with gpm_model_destroy) and 0 is returned; on failure *out is NULL and
 * GPM_EIO/GPM_ENOMEM/GPM_EDATA is returned with "path:line: message" recorded. */
int gpm_model_load(const char *path, gpm_model_t **out) GPM_RESULT_USED;
/* Parse a model from memory; path is used in messages only. Same contract as gpm_model_load. */
int gpm_model_parse(const char *path, const char *buf, size_t len, gpm_model_t **out) GPM_RESULT_USED;
/* Append the model's XML to out. Returns 0, GPM_EDATA (inconsistent model, NaN/inf value,
 * string that XML cannot hold; message names the element) or GPM_ENOMEM. On error out may hold
 * a partial document. */
int gpm_model_write(const gpm_model_t *m, gpm_str_t *out) GPM_RESULT_USED;
/* gpm_model_write, then gpm_file_save (atomic; gzip when path ends in .gz). Returns 0 or < 0. */
int gpm_model_save(const char *path, const gpm_model_t *m) GPM_RESULT_USED;

/* Compare two models structurally and numerically. Returns 0 when they agree (numbers within
 * |a-b| <= tol), 1 when they differ, with msg (if msgsize > 0) naming the first differing element,
 * e.g. "X[12][1]: 0.5 vs 0.50001 (|diff| 1e-05 > 1e-06 = atol 1e-06 + rtol 0 x |b|)"; < 0 on bad
 * arguments. The command line and tool version are ignored. */
int gpm_model_diff(const gpm_model_t *a, const gpm_model_t *b, double tol, char *msg, size_t msgsize);
/* As gpm_model_diff with options; o NULL = defaults. Returns the number of differences found, up
 * to o->max (the comparison stops there), each a line of msg (as many as fit); sections whose
 * counts differ are compared over the entries both have; clip paths that resolve (realpath) to
 * the same file agree; a stage mismatch is one difference and ends the comparison. */
int gpm_model_diff_opts(const gpm_model_t *a, const gpm_model_t *b, const gpm_model_diff_opts_t *o,
                        char *msg, size_t msgsize);

#endif
