/* model.h: the GPMGM model record and its XML file (load/save/diff).
 *
 * The record is plain data; each pipeline stage fills its own optional section, so a reader knows
 * how far a model has come (`stage`). The file format is versioned and checked against the schema
 * in formats/gpmgm-model.xsd on load. */
#ifndef GPM_MODEL_H
#define GPM_MODEL_H

#include "matrix.h"
#include "skeleton.h"
#include "feature.h"

#define GPM_MODEL_FORMAT "gpmgm-model"
#define GPM_MODEL_VERSION 1

typedef struct {
    char *action;        /* action label */
    char *source;        /* file name as given (never made absolute); may be NULL for a matrix */
    int first, last;     /* 1-based source frame range used (inclusive), 0 0 when not a clip */
    int start;           /* first row of this sequence in X and Y */
    int nframes;         /* rows */
    gpm_seq_start_t origin;
} gpm_model_seq_t;

typedef struct {
    double objective_start, objective_end;
    int iterations;
    unsigned long seed;
    char *command;       /* command line, may be NULL (dropped with --no-provenance) */
    char *tool_version;
} gpm_fit_record_t;

typedef struct {
    int version;
    int stage;                 /* how far the pipeline has come, see the README */
    gpm_skeleton_t *skel;      /* NULL for a matrix fit */
    gpm_layout_t layout;       /* ndims == 0 for a matrix fit without layout */
    int nseq;
    gpm_model_seq_t *seq;
    gpm_mat_t Y;               /* N x D training rows (centred as stored? see README) */
    gpm_mat_t X;               /* N x q latent points */
    double *W;                 /* D per-dimension scales */
    double theta[3];           /* observation kernel: inverse width, variance, noise precision */
    double thetad[4];          /* dynamics: linear weight, inverse width, RBF variance, precision */
    double lambda;             /* dynamics weight (1, or D/q balanced) */
    gpm_fit_record_t fit;
} gpm_model_t;

#endif
