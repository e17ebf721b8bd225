/* fuzz_asf.c: libFuzzer target for the ASF skeleton reader (gpm_asf_parse, from memory).
 *
 * A parsed skeleton is checked (fuzz_common.h), then paired with the AMC reader: one frame of
 * zeros written for every joint that has channels must read back as a one-frame clip, so every
 * skeleton the ASF reader accepts is one the AMC reader can use (GPM_FUZZ_LAX=1 skips this). */
#include "fuzz_common.h"

#include "amc.h"
#include "asf.h"
#include "strbuf.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_setup();
    return 0;
}

static void pair_with_amc(const gpm_skeleton_t *s)
{
    gpm_str_t t = GPM_STR_INIT;
    int ok = gpm_str_puts(&t, ":FULLY-SPECIFIED\n:DEGREES\n1\n") == 0;
    for (int j = 0; ok && j < s->njoints; j++) {
        const gpm_joint_t *jt = &s->joints[j];
        if (jt->nchan == 0) continue;
        ok = gpm_str_puts(&t, jt->name) == 0;
        for (int c = 0; ok && c < jt->nchan; c++) ok = gpm_str_puts(&t, " 0") == 0;
        ok = ok && gpm_str_putc(&t, '\n') == 0;
    }
    if (ok) {
        gpm_clip_t *clip = NULL;
        int rc = gpm_amc_parse("pair.amc", t.s, t.l, s, NULL, &clip);
        FUZZ_CHECK(rc == 0, "AMC of this skeleton's own bones rejected: %s", gpm_last_error());
        if (rc == 0) {
            FUZZ_CHECK(clip->nframes == 1, "frames %d", clip->nframes);
            fuzz_check_clip(clip);
        }
        gpm_clip_destroy(clip);
    }
    gpm_str_free(&t);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *path = "fuzz-input.asf";
    gpm_skeleton_t *skel = (gpm_skeleton_t *)(uintptr_t)1; /* must become NULL on failure */
    if (size > FUZZ_MAX_INPUT) return 0;
    gpm_error_clear();
    int rc = gpm_asf_parse(path, (const char *)data, size, NULL, &skel);
    if (rc < 0) {
        fuzz_check_failure(rc, skel, path);
        return 0;
    }
    FUZZ_CHECK(rc == 0, "status %d", rc);
    fuzz_check_skeleton(skel);
    fuzz_touch_fk(skel, NULL);
    (void)gpm_skeleton_height(skel);
    if (!fuzz_lax) pair_with_amc(skel);
    gpm_skeleton_destroy(skel);
    return 0;
}
