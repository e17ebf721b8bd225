/* fuzz_model.c: libFuzzer target for the model XML reader (gpm_model_parse, from memory).
 *
 * A model that loads must pass gpm_model_check, be writable, and be a fixed point of load+save:
 * write(load(write(m))) is byte-identical to write(m) and gpm_model_diff finds no difference
 * (GPM_FUZZ_LAX=1 skips these). */
#include "fuzz_common.h"

#include "model.h"
#include "strbuf.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_setup();
    return 0;
}

static void round_trip(const gpm_model_t *m)
{
    gpm_str_t t1 = GPM_STR_INIT, t2 = GPM_STR_INIT;
    gpm_model_t *back = NULL;
    char msg[512];
    int rc = gpm_model_write(m, &t1);
    FUZZ_CHECK(rc == 0 || rc == GPM_ENOMEM, "a loaded model cannot be written: %s", gpm_last_error());
    if (rc == 0) {
        rc = gpm_model_parse("roundtrip.xml", t1.s, t1.l, &back);
        FUZZ_CHECK(rc == 0, "written model does not load: %s", gpm_last_error());
    }
    if (rc == 0 && back) {
        rc = gpm_model_write(back, &t2);
        FUZZ_CHECK(rc == 0, "reloaded model cannot be written: %s", gpm_last_error());
        if (rc == 0)
            FUZZ_CHECK(t1.l == t2.l && memcmp(t1.s, t2.s, t1.l) == 0, "load+save is not byte-identical");
        msg[0] = '\0';
        int d = gpm_model_diff(m, back, 0.0, msg, sizeof msg);
        FUZZ_CHECK(d == 0, "reloaded model differs (%d): %s", d, msg);
    }
    gpm_model_destroy(&back);
    gpm_str_free(&t1);
    gpm_str_free(&t2);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *path = "fuzz-input.xml";
    gpm_model_t *m = (gpm_model_t *)(uintptr_t)1; /* must become NULL on failure */
    if (size > FUZZ_MAX_INPUT) return 0;
    gpm_error_clear();
    int rc = gpm_model_parse(path, (const char *)data, size, &m);
    if (rc < 0) {
        fuzz_check_failure(rc, m, path);
        return 0;
    }
    FUZZ_CHECK(rc == 0 && m != NULL, "status %d", rc);
    if (!m) return 0;
    FUZZ_CHECK(gpm_model_check(m) == 0, "a loaded model fails gpm_model_check: %s", gpm_last_error());
    if (m->skel) fuzz_check_skeleton(m->skel);
    if (!fuzz_lax) round_trip(m);
    gpm_model_destroy(&m);
    return 0;
}
