/* fuzz_common.h: shared checks for the libFuzzer targets in tests/fuzz/.
 *
 * A target feeds its input to one reader and then checks the reader's contract, not only memory
 * safety: on success the result is structurally sound (parents first, channel columns consistent,
 * every value finite); on failure the output pointer is NULL and a message naming the input was
 * recorded. A broken contract aborts, so libFuzzer saves the input like any crash.
 * GPM_FUZZ_LAX=1 in the environment keeps only the memory checks (to look past a known finding). */
#ifndef GPM_FUZZ_COMMON_H
#define GPM_FUZZ_COMMON_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fileio.h"
#include "skeleton.h"
#include "util.h"

/* Inputs above this are ignored; -max_len in scripts/fuzz.sh keeps them smaller anyway. */
#define FUZZ_MAX_INPUT ((size_t)1 << 20)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

static int fuzz_lax;

static inline void fuzz_null_sink(int level, const char *msg, void *ctx)
{
    (void)level;
    (void)msg;
    (void)ctx;
}

/* Quiet logging (readers warn about skipped sections), cap file input, read GPM_FUZZ_LAX. */
static inline void fuzz_setup(void)
{
    const char *lax = getenv("GPM_FUZZ_LAX");
    fuzz_lax = lax && *lax && *lax != '0';
    gpm_log_set_sink(fuzz_null_sink, NULL);
    gpm_file_set_max((size_t)1 << 20);
}

#define FUZZ_CHECK(cond, ...)                                                           \
    do {                                                                                \
        if (!fuzz_lax && !(cond)) {                                                     \
            fprintf(stderr, "fuzz contract broken at %s:%d: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                               \
            fprintf(stderr, "\n");                                                      \
            abort();                                                                    \
        }                                                                               \
    } while (0)

/* A reader that failed on in-memory input: only EDATA (malformed) or ENOMEM (a cap) make sense,
 * and the message must name the input so a user can find the bad file. */
static inline void fuzz_check_failure(int rc, const void *out, const char *path)
{
    const char *msg = gpm_last_error();
    FUZZ_CHECK(out == NULL, "rc %d but output not NULL", rc);
    FUZZ_CHECK(rc == GPM_EDATA || rc == GPM_ENOMEM, "unexpected status %d: %s", rc, msg);
    FUZZ_CHECK(msg && *msg, "status %d with no message", rc);
    FUZZ_CHECK(strstr(msg, path) != NULL, "message does not name '%s': %s", path, msg);
}

static inline void fuzz_check_skeleton(const gpm_skeleton_t *s)
{
    FUZZ_CHECK(s != NULL, "NULL skeleton");
    if (!s) return;
    FUZZ_CHECK(s->njoints >= 1 && s->joints != NULL, "njoints %d", s->njoints);
    int col = 0;
    for (int j = 0; j < s->njoints; j++) {
        const gpm_joint_t *jt = &s->joints[j];
        FUZZ_CHECK(jt->name != NULL, "joint %d has no name", j);
        if (jt->name) FUZZ_CHECK(strlen(jt->name) < 4096, "joint %d name too long", j);
        FUZZ_CHECK(jt->parent >= -1 && jt->parent < j, "joint %d parent %d", j, jt->parent);
        FUZZ_CHECK(jt->nchan >= 0 && jt->nchan <= GPM_MAX_CHAN, "joint %d nchan %d", j, jt->nchan);
        FUZZ_CHECK(!jt->end_site || jt->nchan == 0, "end site %d has channels", j);
        FUZZ_CHECK(jt->chan0 == col, "joint %d chan0 %d, expected %d", j, jt->chan0, col);
        for (int c = 0; c < jt->nchan && c < GPM_MAX_CHAN; c++)
            FUZZ_CHECK(jt->chan[c] >= GPM_CH_XPOS && jt->chan[c] <= GPM_CH_LEN, "joint %d chan %d", j, c);
        for (int k = 0; k < 3; k++) FUZZ_CHECK(isfinite(jt->offset[k]), "joint %d offset", j);
        for (int k = 0; k < 9; k++) FUZZ_CHECK(isfinite(jt->axis[k]), "joint %d axis", j);
        col += jt->nchan;
    }
    FUZZ_CHECK(s->nchan == col, "skeleton nchan %d, joints sum %d", s->nchan, col);
    FUZZ_CHECK(s->up >= 0 && s->up <= 2, "up axis %d", s->up);
    FUZZ_CHECK(isfinite(s->unit_m) && s->unit_m >= 0, "unit_m %g", s->unit_m);
}

/* Forward kinematics on a frame, for memory safety of the joint tables (values not checked:
 * huge but finite file values may legitimately overflow). */
static inline void fuzz_touch_fk(const gpm_skeleton_t *s, const double *frame)
{
    if (!s || s->njoints <= 0 || s->njoints > 100000) return;
    double *pos = malloc((size_t)s->njoints * 3 * sizeof *pos);
    double *rot = malloc((size_t)s->njoints * 9 * sizeof *rot);
    double *zero = calloc((size_t)s->nchan + 1, sizeof *zero);
    if (pos && rot && zero) {
        gpm_skeleton_fk(s, frame ? frame : zero, pos, rot);
        volatile double sink = 0;
        for (int k = 0; k < s->njoints * 3; k++) sink += pos[k];
        (void)sink;
    }
    free(pos);
    free(rot);
    free(zero);
}

static inline void fuzz_check_clip(const gpm_clip_t *c)
{
    FUZZ_CHECK(c != NULL, "NULL clip");
    if (!c) return;
    fuzz_check_skeleton(c->skel);
    if (!c->skel) return;
    FUZZ_CHECK(c->nframes >= 0, "nframes %d", c->nframes);
    FUZZ_CHECK(isfinite(c->frame_time) && c->frame_time > 0, "frame_time %g", c->frame_time);
    size_t n = (size_t)(c->nframes > 0 ? c->nframes : 0) * (size_t)(c->skel->nchan > 0 ? c->skel->nchan : 0);
    FUZZ_CHECK(n == 0 || c->data != NULL, "no data for %zu values", n);
    /* reading every value lets ASan catch a data array shorter than nframes x nchan */
    for (size_t i = 0; c->data && i < n; i++)
        FUZZ_CHECK(isfinite(c->data[i]), "value %zu not finite: %g", i, c->data[i]);
    if (c->nframes > 0 && c->data) {
        fuzz_touch_fk(c->skel, c->data);
        fuzz_touch_fk(c->skel, c->data + (size_t)(c->nframes - 1) * (size_t)c->skel->nchan);
    } else {
        fuzz_touch_fk(c->skel, NULL);
    }
}

#endif
