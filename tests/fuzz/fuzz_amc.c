/* fuzz_amc.c: libFuzzer target for the AMC motion reader (gpm_amc_parse, from memory).
 *
 * The skeletons are fixed: the small CMU-style ASF below (root with the usual TX TY TZ RX RY RZ
 * order, bones with 1-3 rotation dofs, one with `l`, limits) and, when GPM_FUZZ_ASF names one, that
 * ASF too (scripts/fuzz.sh passes tests/data/asf/tiny.asf, whose AMCs are seeds). Each input is read
 * against each skeleton: whole, and (when it has 3+ frames) with the frame range 2..3, which must
 * give two frames equal to rows 2 and 3 of the whole read. */
#include "fuzz_common.h"

#include "amc.h"
#include "asf.h"

static const char fuzz_asf_text[] =
    ":version 1.10\n"
    ":name fuzzskel\n"
    ":units\n  mass 1.0\n  length 0.45\n  angle deg\n"
    ":documentation\n  made for fuzzing\n"
    ":root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n"
    ":bonedata\n"
    "  begin\n    id 1\n    name lhipjoint\n    direction 0.69 -0.66 0.29\n    length 2.4\n"
    "    axis 0 0 0 XYZ\n  end\n"
    "  begin\n    id 2\n    name lfemur\n    direction 0.34 -0.94 0\n    length 7.1\n"
    "    axis 0 0 20 XYZ\n    dof rx ry rz\n    limits (-160.0 20.0)\n  (-70.0 70.0)\n  (-60.0 70.0)\n  end\n"
    "  begin\n    id 3\n    name ltibia\n    direction 0.34 -0.94 0\n    length 7.4\n"
    "    axis 0 0 20 XYZ\n    dof rx\n    limits (-10.0 170.0)\n  end\n"
    "  begin\n    id 4\n    name lowerback\n    direction 0 1 0\n    length 2.0\n"
    "    axis 0 0 0 XYZ\n    dof rx ry rz l\n    limits (-20 45)\n (-30 30)\n (-30 30)\n (-1 1)\n  end\n"
    "  begin\n    id 5\n    name head\n    direction 0 1 0\n    length 3.0\n"
    "    axis 0 0 0 XYZ\n    dof ry tx\n  end\n"
    ":hierarchy\n  begin\n    root lhipjoint lowerback\n    lhipjoint lfemur\n    lfemur ltibia\n"
    "    lowerback head\n  end\n";

static gpm_skeleton_t *skels[2];
static int nskels;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_setup();
    const char *asf = getenv("GPM_FUZZ_ASF");
    int rc = gpm_asf_parse("fuzz_amc.asf", fuzz_asf_text, sizeof fuzz_asf_text - 1, NULL, &skels[0]);
    if (rc == 0 && asf && *asf) rc = gpm_asf_read(asf, NULL, &skels[1]);
    if (rc < 0) {
        fprintf(stderr, "fuzz_amc: cannot read a fixed skeleton: %s\n", gpm_last_error());
        abort();
    }
    nskels = skels[1] ? 2 : 1;
    return 0;
}

static void one_skeleton(const gpm_skeleton_t *skel, const uint8_t *data, size_t size)
{
    static const char *path = "fuzz-input.amc";
    gpm_clip_t *clip = (gpm_clip_t *)(uintptr_t)1; /* must become NULL on failure */
    gpm_error_clear();
    int rc = gpm_amc_parse(path, (const char *)data, size, skel, NULL, &clip);
    if (rc < 0) {
        fuzz_check_failure(rc, clip, path);
        return;
    }
    FUZZ_CHECK(rc == 0, "status %d", rc);
    fuzz_check_clip(clip);
    if (!fuzz_lax && clip && clip->nframes >= 3) {
        gpm_amc_read_opts_t o;
        gpm_amc_read_opts_init(&o);
        o.first = 2;
        o.last = 3;
        gpm_clip_t *part = NULL;
        int rc2 = gpm_amc_parse(path, (const char *)data, size, skel, &o, &part);
        FUZZ_CHECK(rc2 == 0, "range 2..3 of a readable file failed: %s", gpm_last_error());
        if (rc2 == 0) {
            size_t nch = (size_t)skel->nchan;
            FUZZ_CHECK(part->nframes == 2, "range 2..3 gave %d frames", part->nframes);
            if (part->nframes == 2 && nch)
                FUZZ_CHECK(memcmp(part->data, clip->data + nch, 2 * nch * sizeof(double)) == 0,
                           "range 2..3 differs from rows 2..3 of the whole read");
        }
        gpm_clip_destroy(part);
    }
    gpm_clip_destroy(clip);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > FUZZ_MAX_INPUT) return 0;
    for (int k = 0; k < nskels; k++) one_skeleton(skels[k], data, size);
    return 0;
}
