/* fuzz_bvh.c: libFuzzer target for the BVH reader (gpm_bvh_parse, from memory).
 *
 * After a successful parse the clip's contract is checked (fuzz_common.h), then the clip is written
 * back with gpm_bvh_write and read again: whatever the writer emits, the reader must accept, with
 * the same joints and frame count (GPM_FUZZ_LAX=1 skips this). */
#include "fuzz_common.h"

#include "bvh.h"
#include "strbuf.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_setup();
    return 0;
}

static void round_trip(const gpm_clip_t *clip)
{
    gpm_str_t s = GPM_STR_INIT;
    /* keep the written text small enough that one input stays fast */
    if ((size_t)clip->nframes * (size_t)(clip->skel->nchan + 1) > 200000) return;
    int rc = gpm_bvh_write(clip, NULL, &s);
    if (rc == 0) {
        gpm_clip_t *back = NULL;
        int rc2 = gpm_bvh_parse("roundtrip.bvh", s.s, s.l, NULL, &back);
        FUZZ_CHECK(rc2 == 0, "writer output rejected by the reader: %s", gpm_last_error());
        if (rc2 == 0) {
            FUZZ_CHECK(back->nframes == clip->nframes, "frames %d -> %d", clip->nframes, back->nframes);
            FUZZ_CHECK(back->skel->njoints == clip->skel->njoints, "joints %d -> %d",
                       clip->skel->njoints, back->skel->njoints);
            fuzz_check_clip(back);
        }
        gpm_clip_destroy(back);
    } else {
        /* the clip came from a file, so every value is finite and expressible: only a cap may
         * stop the writer (it once refused values above 1e15 the reader accepts) */
        FUZZ_CHECK(rc == GPM_ENOMEM, "writer failed on a clip the reader produced: %d %s", rc,
                   gpm_last_error());
    }
    gpm_str_free(&s);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *path = "fuzz-input.bvh";
    gpm_clip_t *clip = (gpm_clip_t *)(uintptr_t)1; /* must be overwritten with NULL on failure */
    if (size > FUZZ_MAX_INPUT) return 0;
    gpm_error_clear();
    int rc = gpm_bvh_parse(path, (const char *)data, size, NULL, &clip);
    if (rc < 0) {
        fuzz_check_failure(rc, clip, path);
        return 0;
    }
    FUZZ_CHECK(rc == 0, "status %d", rc);
    fuzz_check_clip(clip);
    if (!fuzz_lax && clip) round_trip(clip);
    gpm_clip_destroy(clip);
    return 0;
}
