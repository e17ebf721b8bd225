/* test_bvh.c: the BVH reader (every quirk on hand-written files in tests/data/bvh, the malformed
 * corpus tests/data/bad/bvh-*.bvh, gzip input), the writer (golden output, unwrapping, ASF-style
 * joints), round trips and the SOURCES.md facts on the shared data. (Parse speed: make bench,
 * tests/bench_parse.c.)
 *
 * Run from the project root (paths are relative). Temporary files are /tmp/gpm_test_bvh.*.tmp. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "bvh.h"
#include "fileio.h"
#include "golden.h"
#include "rotation.h"
#include "skeleton.h"
#include "strbuf.h"
#include "util.h"

#include "fixture.h" /* PI */
#define DEG (PI / 180.0)

#define assert_near(a, b, eps) assert_near_at((a), (b), (eps), __FILE__, __LINE__)
static void assert_near_at(double a, double b, double eps, const char *file, int line)
{
    if (!(fabs(a - b) <= eps)) {
        print_error("%s:%d: %.17g != %.17g (eps %g)\n", file, line, a, b, eps);
        _fail(file, line);
    }
}

static const char *mocap_dir(void)
{
    const char *d = getenv("MOCAP_DIR");
    struct stat st;
    if (!d || stat(d, &st) != 0 || !S_ISDIR(st.st_mode)) return NULL;
    return d;
}

#define NEED_MOCAP(dir)                                                   \
    do {                                                                  \
        if (!(dir = mocap_dir())) {                                       \
            print_message("SKIPPED: MOCAP_DIR not found\n");              \
            skip();                                                       \
        }                                                                 \
    } while (0)

static gpm_clip_t *read_ok(const char *path, const gpm_bvh_read_opts_t *o)
{
    gpm_clip_t *c = NULL;
    int rc = gpm_bvh_read(path, o, &c);
    if (rc != 0) print_error("%s: %s\n", path, gpm_last_error());
    assert_int_equal(rc, 0);
    assert_non_null(c);
    return c;
}

static int count_real_joints(const gpm_skeleton_t *s)
{
    int n = 0;
    for (int j = 0; j < s->njoints; j++) n += !s->joints[j].end_site;
    return n;
}

/* ------------------------------------------------------------------------------------------ */

static void test_quirks(void **state)
{
    (void)state;
    gpm_clip_t *c = read_ok("tests/data/bvh/quirks.bvh", NULL);
    const gpm_skeleton_t *s = c->skel;
    static const char *names[] = {"mixamorig:Hips", "Spine Upper", "Spine Upper_End", "Spine Upper_End_2",
                                  "Arm", "Arm_End_2", "Arm_End", "Arm_End_End", "Prop", "Prop_End"};
    static const int parents[] = {-1, 0, 1, 1, 0, 4, 0, 6, -1, 8};
    static const int nchan[] = {6, 3, 0, 0, 0, 0, 2, 0, 1, 0};
    assert_int_equal(s->njoints, 10);
    assert_int_equal(s->nchan, 12);
    assert_int_equal(s->source, GPM_SRC_BVH);
    for (int j = 0; j < 10; j++) {
        assert_string_equal(s->joints[j].name, names[j]);
        assert_int_equal(s->joints[j].parent, parents[j]);
        assert_int_equal(s->joints[j].nchan, nchan[j]);
        assert_int_equal(s->joints[j].euler, GPM_EULER_BVH);
        assert_int_equal(s->joints[j].end_site, strstr(names[j], "_End") && j != 6);
        for (int k = 0; k < 9; k++) assert_near(s->joints[j].axis[k], k % 4 == 0, 0);
    }
    /* case-insensitive channel names, any order, position channels anywhere */
    static const gpm_chan_t ch0[] = {GPM_CH_XPOS, GPM_CH_YPOS, GPM_CH_ZPOS, GPM_CH_ZROT, GPM_CH_YROT, GPM_CH_XROT};
    for (int k = 0; k < 6; k++) assert_int_equal(s->joints[0].chan[k], ch0[k]);
    assert_int_equal(s->joints[1].chan[0], GPM_CH_YROT);
    assert_int_equal(s->joints[1].chan[1], GPM_CH_XPOS);
    assert_int_equal(s->joints[1].chan[2], GPM_CH_ZROT);
    assert_int_equal(s->joints[6].chan[0], GPM_CH_XROT);
    assert_int_equal(s->joints[8].chan[0], GPM_CH_YROT);
    /* tab-separated offsets, exponent, leading-dot, trailing blanks */
    assert_near(s->joints[0].offset[0], 1.5, 0);
    assert_near(s->joints[0].offset[1], -20, 0);
    assert_near(s->joints[0].offset[2], 0.5, 0);
    assert_near(s->joints[3].offset[0], 1, 0);
    assert_near(s->joints[8].offset[0], 100, 0);
    assert_int_equal(s->joints[6].chan0, 9);
    assert_int_equal(s->joints[8].chan0, 11);
    /* MOTION header: Frames:\t3 with CRLF, Frame Time: .0083333 with trailing blanks */
    assert_int_equal(c->nframes, 3);
    assert_near(c->frame_time, 0.0083333, 0);
    assert_string_equal(c->source, "tests/data/bvh/quirks.bvh");
    const double *f = c->data;
    assert_near(f[0], 1, 0);
    assert_near(f[3], 90 * DEG, 1e-15);
    assert_near(f[6], 10 * DEG, 1e-15);
    assert_near(f[7], 0.5, 0); /* Xposition: not converted */
    assert_near(f[9], 0.5 * DEG, 1e-15);
    assert_near(f[10], 10 * DEG, 1e-15);
    f += 12;
    assert_near(f[0], -1, 0);
    assert_near(f[7], -0.5, 0);
    assert_near(f[9], 0, 0);
    assert_true(signbit(f[10]));
    assert_near(f[11], -45 * DEG, 1e-15);
    f += 12;
    assert_near(f[5], PI, 1e-15);
    assert_near(f[11], 2 * PI, 1e-15);
    gpm_clip_destroy(c);
}

/* Several ROOTs, 0-channel joints and position channels must come out of FK as skeleton.h says. */
static void test_quirks_fk(void **state)
{
    (void)state;
    gpm_clip_t *c = read_ok("tests/data/bvh/quirks.bvh", NULL);
    double pos[30];
    gpm_skeleton_fk(c->skel, c->data + 24, pos, NULL); /* frame 3: root Xrotation 180, Prop Yrotation 360 */
    /* root: its position channels replace the offset */
    assert_near(pos[0], 0, 1e-12);
    /* Spine Upper: offset (0,10,0) with x replaced by its Xposition (0), rotated 180 about X */
    assert_near(pos[3], 0, 1e-12);
    assert_near(pos[4], -10, 1e-12);
    /* Prop is a second root with only a Yrotation: its offset stays */
    assert_near(pos[24], 100, 1e-12);
    assert_near(pos[27], 100, 1e-12);
    assert_near(pos[28], 1, 1e-12);
    gpm_clip_destroy(c);
}

/* CR-only line ends, lower-case keywords, braces on the keyword line or glued to the name, a named
 * End Site, FRAMES:2 without a blank, no line end after the last frame. */
static void test_variants(void **state)
{
    (void)state;
    gpm_clip_t *c = read_ok("tests/data/bvh/variants.bvh", NULL);
    const gpm_skeleton_t *s = c->skel;
    assert_int_equal(s->njoints, 3);
    assert_string_equal(s->joints[1].name, "Head");
    assert_string_equal(s->joints[2].name, "Head_End");
    assert_int_equal(s->joints[2].end_site, 1);
    assert_near(s->joints[1].offset[1], 10, 0);
    assert_near(s->joints[2].offset[1], 5, 0);
    assert_int_equal(s->nchan, 6);
    assert_int_equal(c->nframes, 2);
    assert_near(c->frame_time, 0.01, 0);
    assert_near(c->data[6 + 2], 6, 0);
    assert_near(c->data[6 + 3], PI / 2, 1e-15);
    gpm_clip_destroy(c);

    /* line numbers count CR-only line ends: a bad value on the last line (17) */
    char *buf;
    size_t len;
    assert_int_equal(gpm_file_slurp("tests/data/bvh/variants.bvh", &buf, &len), 0);
    buf[len - 1] = 'x';
    assert_int_equal(gpm_bvh_parse("v.bvh", buf, len, NULL, &c), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "v.bvh:17: expected channel value 6 of 6"));
    /* a lone CR or CRLF counts once */
    char crlf[] = "HIERARCHY\r\n\r\nROOT a\r\n{\r\nOFFSET 0 0\r\n";
    assert_int_equal(gpm_bvh_parse("w.bvh", crlf, strlen(crlf), NULL, &c), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "w.bvh:5: expected 3 OFFSET values"));
    free(buf);

    /* names from elsewhere with blanks or braces are written as one brace-free token */
    c = read_ok("tests/data/bvh/tiny.bvh", NULL);
    free(c->skel->joints[1].name);
    c->skel->joints[1].name = strdup("a{b} c");
    gpm_str_t w = GPM_STR_INIT;
    assert_int_equal(gpm_bvh_write(c, NULL, &w), 0);
    gpm_clip_t *b = NULL;
    assert_int_equal(gpm_bvh_parse("n.bvh", w.s, w.l, NULL, &b), 0);
    assert_string_equal(b->skel->joints[1].name, "a_b__c");
    assert_string_equal(b->skel->joints[2].name, "a_b__c_End");
    gpm_str_free(&w);
    gpm_clip_destroy(b);
    gpm_clip_destroy(c);
}

/* Size caps are GPM_ENOMEM and checked before allocating. */
static void test_caps(void **state)
{
    (void)state;
    gpm_clip_t *c = NULL;
    char *buf;
    size_t len;
    assert_int_equal(gpm_file_slurp("tests/data/bvh/tiny.bvh", &buf, &len), 0);
    /* 2 x 9 values: allowed with the default cap, refused when the byte cap says 17 values max */
    size_t old = gpm_file_get_max();
    gpm_file_set_max(34);
    int rc = gpm_bvh_parse("t.bvh", buf, len, NULL, &c);
    gpm_file_set_max(old);
    assert_int_equal(rc, GPM_ENOMEM);
    assert_non_null(strstr(gpm_last_error(), "t.bvh:17: "));
    free(buf);

    /* one joint more than GPM_BVH_MAX_JOINTS */
    gpm_str_t s = GPM_STR_INIT;
    assert_int_equal(gpm_str_puts(&s, "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\n"), 0);
    for (int j = 1; j <= GPM_BVH_MAX_JOINTS; j++)
        assert_int_equal(gpm_str_printf(&s, "JOINT j%d\n{\nOFFSET 0 0 0\n}\n", j), 0);
    rc = gpm_bvh_parse("j.bvh", s.s, s.l, NULL, &c);
    assert_int_equal(rc, GPM_ENOMEM);
    char want[64];
    snprintf(want, sizeof want, "j.bvh:%d: more than %d joints", 5 + 4 * (GPM_BVH_MAX_JOINTS - 1), GPM_BVH_MAX_JOINTS);
    assert_non_null(strstr(gpm_last_error(), want));
    assert_null(c);
    gpm_str_free(&s);
}

static void test_tiny_and_opts(void **state)
{
    (void)state;
    gpm_bvh_read_opts_t o;
    gpm_bvh_read_opts_init(&o);
    assert_int_equal(o.up, -1);
    assert_near(o.unit_m, 0, 0);
    assert_int_equal(o.first, 1);
    assert_int_equal(o.last, 0);
    gpm_clip_t *c = read_ok("tests/data/bvh/tiny.bvh", &o);
    assert_int_equal(c->skel->njoints, 3);
    assert_string_equal(c->skel->joints[2].name, "Chest_End");
    assert_int_equal(c->skel->up, 1);
    /* the non-root joints span about 5 units: nearest to 1.7 m is the metre */
    assert_near(c->skel->unit_m, 1.0, 0);
    gpm_clip_destroy(c);

    /* overrides and frame ranges */
    o.up = 2;
    o.unit_m = 0.01;
    o.first = 2;
    c = read_ok("tests/data/bvh/tiny.bvh", &o);
    assert_int_equal(c->skel->up, 2);
    assert_near(c->skel->unit_m, 0.01, 0);
    assert_int_equal(c->nframes, 1);
    assert_near(c->data[0], 1, 0);
    assert_near(c->data[8], 35 * DEG, 1e-15);
    gpm_clip_destroy(c);
    o.first = 1;
    o.last = 1;
    c = read_ok("tests/data/bvh/tiny.bvh", &o);
    assert_int_equal(c->nframes, 1);
    assert_near(c->data[0], 0, 0);
    gpm_clip_destroy(c);

    /* bad options */
    o.first = 1;
    o.last = 3;
    assert_int_equal(gpm_bvh_read("tests/data/bvh/tiny.bvh", &o, &c), GPM_EUSAGE);
    assert_null(c);
    o.first = 2;
    o.last = 1;
    assert_int_equal(gpm_bvh_read("tests/data/bvh/tiny.bvh", &o, &c), GPM_EUSAGE);
    gpm_bvh_read_opts_init(&o);
    o.up = 3;
    assert_int_equal(gpm_bvh_read("tests/data/bvh/tiny.bvh", &o, &c), GPM_EUSAGE);
    assert_int_equal(gpm_bvh_read("tests/data/bvh/does-not-exist.bvh", NULL, &c), GPM_EIO);
    assert_null(c);
}

/* ------------------------------------------------------------------------------------------ */

static const struct {
    const char *file;
    int code;
    long line;
    const char *what; /* a fragment of the message */
} bad[] = {
    {"bvh-truncated-header.bvh", GPM_EDATA, 12, "expected '}' closing End Site"},
    {"bvh-truncated-frames.bvh", GPM_EDATA, 20, "expected 9 channel values, found 4"},
    {"bvh-short-frame.bvh", GPM_EDATA, 19, "expected 9 channel values, found 8"},
    {"bvh-long-frame.bvh", GPM_EDATA, 20, "expected 9 channel values, found 10"},
    {"bvh-frames-fewer.bvh", GPM_EDATA, 21, "expected 3 frames"},
    {"bvh-frames-more.bvh", GPM_EDATA, 20, "expected end of file after 1 frames"},
    {"bvh-nan.bvh", GPM_EDATA, 20, "'nan'"},
    {"bvh-inf.bvh", GPM_EDATA, 19, "'inf'"},
    {"bvh-overflow.bvh", GPM_EDATA, 19, "'1e999'"},
    {"bvh-hex.bvh", GPM_EDATA, 19, "'0x1p3'"},
    {"bvh-junk.bvh", GPM_EDATA, 20, "'15abc'"},
    {"bvh-frames-absurd.bvh", GPM_ENOMEM, 17, "999999999999"},
    {"bvh-frames-bytes.bvh", GPM_EDATA, 17, "needs at least"},
    {"bvh-frames-negative.bvh", GPM_EDATA, 17, "frame count"},
    {"bvh-chan-absurd.bvh", GPM_EDATA, 5, "channel count"},
    {"bvh-chan-unknown.bvh", GPM_EDATA, 9, "'Wrotation'"},
    {"bvh-missing-open.bvh", GPM_EDATA, 7, "expected '{' after JOINT Chest"},
    {"bvh-missing-close.bvh", GPM_EDATA, 15, "expected '}' closing ROOT Hips (line 2), found MOTION"},
    {"bvh-no-motion.bvh", GPM_EDATA, 16, "expected ROOT or MOTION, found end of file"},
    {"bvh-frametime-zero.bvh", GPM_EDATA, 18, "positive Frame Time"},
    {"bvh-frametime-neg.bvh", GPM_EDATA, 18, "positive Frame Time"},
    {"bvh-no-offset.bvh", GPM_EDATA, 9, "expected OFFSET in JOINT Chest"},
    {"bvh-endsite-channels.bvh", GPM_EDATA, 13, "found CHANNELS"},
    {"bvh-empty.bvh", GPM_EDATA, 1, "expected HIERARCHY"},
    {"bvh-binary.bvh", GPM_EDATA, 1, "expected HIERARCHY"},
    {"bvh-binary-frames.bvh", GPM_EDATA, 20, "expected channel value 1 of 9"},
    {"bvh-name-brace.bvh", GPM_EDATA, 6, "expected a joint name after JOINT"},
};

static void test_bad_corpus(void **state)
{
    (void)state;
    size_t n = sizeof bad / sizeof bad[0];
    for (size_t i = 0; i < n; i++) {
        char path[256], want[300];
        gpm_clip_t *c = (gpm_clip_t *)1;
        snprintf(path, sizeof path, "tests/data/bad/%s", bad[i].file);
        gpm_error_clear();
        int rc = gpm_bvh_read(path, NULL, &c);
        const char *msg = gpm_last_error();
        snprintf(want, sizeof want, "%s:%ld: ", path, bad[i].line);
        if (rc != bad[i].code || !strstr(msg, want) || !strstr(msg, bad[i].what))
            print_error("%s: rc %d (want %d), message \"%s\" (want \"%s\" and \"%s\")\n", bad[i].file, rc,
                        bad[i].code, msg, want, bad[i].what);
        assert_int_equal(rc, bad[i].code);
        assert_null(c);
        assert_non_null(strstr(msg, want));
        assert_non_null(strstr(msg, bad[i].what));
    }
    /* every bvh-* file of the corpus is in the table */
    DIR *d = opendir("tests/data/bad");
    struct dirent *e;
    int seen = 0;
    assert_non_null(d);
    while ((e = readdir(d)) != NULL) {
        if (strncmp(e->d_name, "bvh-", 4) != 0) continue;
        int found = 0;
        for (size_t i = 0; i < n; i++) found |= strcmp(e->d_name, bad[i].file) == 0;
        if (!found) print_error("tests/data/bad/%s is not in the table\n", e->d_name);
        assert_true(found);
        seen++;
    }
    closedir(d);
    assert_int_equal(seen, (int)n);
}

/* Every prefix of a valid file is either a valid file or a clean error; so is every byte flip. */
static void test_prefixes_and_flips(void **state)
{
    (void)state;
    char *buf;
    size_t len;
    assert_int_equal(gpm_file_slurp("tests/data/bvh/quirks.bvh", &buf, &len), 0);
    for (size_t n = 0; n < len; n++) {
        gpm_clip_t *c = NULL;
        int rc = gpm_bvh_parse("p.bvh", buf, n, NULL, &c);
        if (rc == 0) {
            gpm_clip_destroy(c);
            continue;
        }
        assert_true(rc == GPM_EDATA);
        assert_null(c);
        assert_true(strncmp(gpm_last_error(), "p.bvh:", 6) == 0);
    }
    char *cp = malloc(len);
    assert_non_null(cp);
    static const char subst[] = {'\0', '{', '}', ' ', '\n', 'x', '9', '-', '.', (char)0xff};
    for (size_t i = 0; i < len; i++)
        for (size_t k = 0; k < sizeof subst; k++) {
            gpm_clip_t *c = NULL;
            memcpy(cp, buf, len);
            cp[i] = subst[k];
            int rc = gpm_bvh_parse("f.bvh", cp, len, NULL, &c);
            assert_true(rc == 0 || rc == GPM_EDATA || rc == GPM_ENOMEM);
            if (rc == 0) gpm_clip_destroy(c);
            else assert_true(strncmp(gpm_last_error(), "f.bvh:", 6) == 0);
        }
    free(cp);
    free(buf);
}

static void test_gzip_input(void **state)
{
    (void)state;
    char *buf;
    size_t len;
    char path[128];
    assert_int_equal(gpm_file_slurp("tests/data/bvh/quirks.bvh", &buf, &len), 0);
    snprintf(path, sizeof path, "/tmp/gpm_test_bvh.%ld.bvh.gz.tmp", (long)getpid());
    gzFile gz = gzopen(path, "wb9");
    assert_non_null(gz);
    assert_int_equal(gzwrite(gz, buf, (unsigned)len), (int)len);
    assert_int_equal(gzclose(gz), Z_OK);
    gpm_clip_t *a = read_ok("tests/data/bvh/quirks.bvh", NULL), *b = read_ok(path, NULL);
    assert_int_equal(a->nframes, b->nframes);
    assert_int_equal(a->skel->nchan, b->skel->nchan);
    assert_memory_equal(a->data, b->data, sizeof(double) * (size_t)a->nframes * (size_t)a->skel->nchan);
    unlink(path);
    gpm_clip_destroy(a);
    gpm_clip_destroy(b);
    free(buf);
}

/* ------------------------------------------------------------------------------------------ */

static void golden(const char *in, const char *order, double scale, const char *gold)
{
    gpm_bvh_write_opts_t w;
    gpm_str_t s = GPM_STR_INIT;
    gpm_bvh_write_opts_init(&w);
    w.order = order;
    w.scale = scale;
    gpm_clip_t *c = read_ok(in, NULL);
    assert_int_equal(gpm_bvh_write(c, &w, &s), 0);
    fx_golden(gold, s.s, s.l, 1, 0); /* the writer's exact bytes */
    gpm_str_free(&s);
    gpm_clip_destroy(c);
}

static void test_golden(void **state)
{
    (void)state;
    golden("tests/data/bvh/tiny.bvh", NULL, 1.0, "tests/data/bvh/golden-tiny.bvh");
    golden("tests/data/bvh/tiny.bvh", "XYZ", 2.0, "tests/data/bvh/golden-tiny-xyz-x2.bvh");
    golden("tests/data/bvh/quirks.bvh", NULL, 1.0, "tests/data/bvh/golden-quirks.bvh");
}

static void test_write_opts(void **state)
{
    (void)state;
    gpm_bvh_write_opts_t w;
    gpm_str_t s = GPM_STR_INIT;
    gpm_bvh_write_opts_init(&w);
    assert_null(w.order);
    assert_near(w.scale, 1.0, 0);
    gpm_clip_t *c = read_ok("tests/data/bvh/tiny.bvh", NULL);
    w.order = "XXY";
    assert_int_equal(gpm_bvh_write(c, &w, &s), GPM_EUSAGE);
    w.order = "ZX";
    assert_int_equal(gpm_bvh_write(c, &w, &s), GPM_EUSAGE);
    w.order = NULL;
    w.scale = 0;
    assert_int_equal(gpm_bvh_write(c, &w, &s), GPM_EUSAGE);
    w.scale = 1;
    /* whatever the reader accepts, the writer writes readably: tiny frame times, huge values */
    c->frame_time = 1e-9;
    c->skel->joints[1].offset[0] = 1e300;
    c->data[0] = -2.5e200;
    assert_int_equal(gpm_bvh_write(c, &w, &s), 0);
    gpm_clip_t *b = NULL;
    assert_int_equal(gpm_bvh_parse("big.bvh", s.s, s.l, NULL, &b), 0);
    assert_true(b->frame_time == 1e-9);
    assert_true(b->skel->joints[1].offset[0] == 1e300);
    assert_true(b->data[0] == -2.5e200);
    gpm_clip_destroy(b);
    s.l = 0;
    c->data[3] = NAN;
    assert_int_equal(gpm_bvh_write(c, &w, &s), GPM_EDATA);
    gpm_str_free(&s);
    gpm_clip_destroy(c);
}

/* Max distance between the world positions of two clips with the same joints, over all frames. */
static double max_world_diff(const gpm_clip_t *a, const gpm_clip_t *b)
{
    const gpm_skeleton_t *sa = a->skel, *sb = b->skel;
    double *pa = malloc(sizeof(double) * 3 * (size_t)sa->njoints);
    double *pb = malloc(sizeof(double) * 3 * (size_t)sb->njoints);
    double worst = 0;
    assert_non_null(pa);
    assert_non_null(pb);
    for (int f = 0; f < a->nframes; f++) {
        gpm_skeleton_fk(sa, a->data + (size_t)f * (size_t)sa->nchan, pa, NULL);
        gpm_skeleton_fk(sb, b->data + (size_t)f * (size_t)sb->nchan, pb, NULL);
        for (int j = 0; j < sa->njoints; j++) {
            double d = 0;
            for (int k = 0; k < 3; k++) d += (pa[3 * j + k] - pb[3 * j + k]) * (pa[3 * j + k] - pb[3 * j + k]);
            d = sqrt(d);
            if (!(d <= worst)) worst = d; /* NaN sticks */
        }
    }
    free(pa);
    free(pb);
    return worst;
}

/* Write c (order/scale), re-read, compare world positions (divided by scale) joint by joint. */
static double roundtrip(const gpm_clip_t *c, const char *order, gpm_clip_t **back)
{
    gpm_bvh_write_opts_t w;
    gpm_str_t s = GPM_STR_INIT;
    gpm_bvh_write_opts_init(&w);
    w.order = order;
    assert_int_equal(gpm_bvh_write(c, &w, &s), 0);
    gpm_clip_t *b = NULL;
    int rc = gpm_bvh_parse("roundtrip.bvh", s.s, s.l, NULL, &b);
    if (rc) print_error("%s\n", gpm_last_error());
    assert_int_equal(rc, 0);
    gpm_str_free(&s);
    assert_int_equal(b->nframes, c->nframes);
    assert_int_equal(b->skel->njoints, c->skel->njoints);
    assert_near(b->frame_time, c->frame_time, 5e-9);
    for (int j = 0; j < c->skel->njoints; j++) {
        assert_int_equal(b->skel->joints[j].parent, c->skel->joints[j].parent);
        assert_int_equal(b->skel->joints[j].end_site, c->skel->joints[j].end_site);
    }
    double d = max_world_diff(c, b);
    if (back) *back = b;
    else gpm_clip_destroy(b);
    return d;
}

static void test_roundtrip_small(void **state)
{
    (void)state;
    gpm_clip_t *c = read_ok("tests/data/bvh/quirks.bvh", NULL), *b;
    assert_true(roundtrip(c, NULL, &b) < 1e-5);
    /* names (including ':' and the End Site names) survive; the name with a blank becomes '_' */
    for (int j = 0; j < c->skel->njoints; j++)
        if (!strchr(c->skel->joints[j].name, ' ')) assert_string_equal(b->skel->joints[j].name, c->skel->joints[j].name);
    assert_string_equal(b->skel->joints[1].name, "Spine_Upper");
    gpm_clip_destroy(b);
    assert_true(roundtrip(c, "XYZ", NULL) < 1e-5);
    assert_true(roundtrip(c, "yxz", NULL) < 1e-5);
    gpm_clip_destroy(c);
}

/* A joint spinning about a tilted axis for 2.5 turns: written angles never jump, and in the joint's
 * own order the angle keeps counting past 360. */
static void test_unwrap(void **state)
{
    (void)state;
    gpm_skeleton_t *s = gpm_skeleton_init();
    assert_non_null(s);
    int r = gpm_skeleton_add_joint(s, "root", -1);
    int a = gpm_skeleton_add_joint(s, "arm", r);
    int e = gpm_skeleton_add_joint(s, "tip", a);
    assert_true(r == 0 && a == 1 && e == 2);
    s->joints[0].nchan = 6;
    for (int k = 0; k < 3; k++) s->joints[0].chan[k] = (gpm_chan_t)(GPM_CH_XPOS + k);
    s->joints[0].chan[3] = GPM_CH_ZROT, s->joints[0].chan[4] = GPM_CH_XROT, s->joints[0].chan[5] = GPM_CH_YROT;
    s->joints[1].nchan = 3;
    s->joints[1].chan[0] = GPM_CH_ZROT, s->joints[1].chan[1] = GPM_CH_XROT, s->joints[1].chan[2] = GPM_CH_YROT;
    s->joints[1].offset[1] = 10;
    s->joints[2].end_site = 1;
    s->joints[2].offset[0] = 5;
    assert_int_equal(gpm_skeleton_finish(s), 0);
    int nf = 400;
    gpm_clip_t *c = gpm_clip_init(s, nf, 1.0 / 120);
    assert_non_null(c);
    for (int f = 0; f < nf; f++) {
        double *row = c->data + (size_t)f * 9;
        row[5] = f * 2.25 * DEG;         /* root Y: 900 degrees in all */
        row[4] = 20 * DEG;               /* tilted */
        row[6] = 10 * sin(f * 0.05) * DEG;
        row[8] = f * 2.0 * DEG;          /* arm: 800 degrees about its own Y */
    }
    /* Orders with Y first or last keep the spin away from gimbal lock; in XYZ and ZYX the spin
     * axis is the middle one, where the angles pass the lock and change fast (continuously): there
     * jumps are only checked on frames whose middle angle is 45 degrees or more from the lock. */
    static const char *orders[] = {NULL, "ZXY", "YXZ", "YZX", "XZY", "XYZ", "ZYX"};
    for (int o = 0; o < 7; o++) {
        gpm_clip_t *b;
        assert_true(roundtrip(c, orders[o], &b) < 1e-6 * 15);
        double worst = 0;
        for (int f = 1; f < nf; f++)
            for (int jt = 0; jt < 2; jt++) {
                const double *p0 = b->data + (size_t)(f - 1) * 9 + 3 + 3 * jt, *p1 = p0 + 9;
                if (fabs(cos(p0[1])) < cos(45 * DEG) || fabs(cos(p1[1])) < cos(45 * DEG)) continue;
                for (int k = 0; k < 3; k++) {
                    double d = fabs(p1[k] - p0[k]);
                    if (d > 5 * DEG)
                        print_error("order %s frame %d joint %d angle %d: %g -> %g\n", orders[o] ? orders[o] : "own",
                                    f, jt, k, p0[k] / DEG, p1[k] / DEG);
                    if (d > worst) worst = d;
                }
            }
        assert_true(worst <= 5 * DEG);
        if (!orders[o] || strcmp(orders[o], "ZXY") == 0) {
            /* the joint's own order: the spin keeps counting past 360 degrees */
            assert_near(b->data[(size_t)(nf - 1) * 9 + 5], (nf - 1) * 2.25 * DEG, 1e-6);
            assert_near(b->data[(size_t)(nf - 1) * 9 + 8], (nf - 1) * 2.0 * DEG, 1e-6);
        }
        gpm_clip_destroy(b);
    }
    gpm_clip_destroy(c);
}

/* ASF-style joints: an axis C, ASF Euler convention, dofs on some joints, none on others, and a
 * length channel: the written BVH reproduces world positions (length folded from frame 1). */
static void test_asf_style(void **state)
{
    (void)state;
    gpm_skeleton_t *s = gpm_skeleton_init();
    assert_non_null(s);
    s->source = GPM_SRC_ASF;
    assert_int_equal(gpm_skeleton_add_joint(s, "root", -1), 0);
    assert_int_equal(gpm_skeleton_add_joint(s, "hipjoint", 0), 1);
    assert_int_equal(gpm_skeleton_add_joint(s, "femur", 1), 2);
    assert_int_equal(gpm_skeleton_add_joint(s, "tibia", 2), 3);
    assert_int_equal(gpm_skeleton_add_joint(s, "tibia_tip", 3), 4);
    gpm_joint_t *J = s->joints;
    for (int j = 0; j < 5; j++) J[j].euler = GPM_EULER_ASF;
    J[0].nchan = 6;
    for (int k = 0; k < 6; k++) J[0].chan[k] = (gpm_chan_t)k;
    J[1].offset[0] = 1;                    /* no dofs */
    J[2].offset[1] = -2;
    J[2].nchan = 3;
    J[2].chan[0] = GPM_CH_XROT, J[2].chan[1] = GPM_CH_YROT, J[2].chan[2] = GPM_CH_ZROT;
    double ang[3] = {30 * DEG, -20 * DEG, 10 * DEG};
    static const int xyz[3] = {0, 1, 2};
    gpm_euler_to_mat(xyz, GPM_EULER_ASF, ang, J[2].axis);
    J[3].offset[1] = -4;
    J[3].nchan = 2;
    J[3].chan[0] = GPM_CH_XROT, J[3].chan[1] = GPM_CH_LEN;
    gpm_rot_axis(2, 25 * DEG, J[3].axis);
    J[4].offset[1] = -1;
    J[4].end_site = 1;
    assert_int_equal(gpm_skeleton_finish(s), 0);
    int nf = 50;
    gpm_clip_t *c = gpm_clip_init(s, nf, 1.0 / 120);
    assert_non_null(c);
    for (int f = 0; f < nf; f++) {
        double *row = c->data + (size_t)f * c->skel->nchan;
        row[0] = f * 0.1, row[1] = 9, row[2] = -f * 0.05;
        row[3] = 5 * DEG, row[4] = f * 3 * DEG, row[5] = -8 * DEG;
        row[6] = 40 * sin(f * 0.2) * DEG, row[7] = 10 * DEG, row[8] = -f * DEG;
        row[9] = 30 * DEG * f / nf, row[10] = 0.5; /* constant length change */
    }
    gpm_clip_t *b;
    assert_true(roundtrip(c, NULL, &b) < 1e-5 * 7);
    /* hipjoint had no dofs: written with no channels */
    assert_int_equal(b->skel->joints[1].nchan, 0);
    assert_int_equal(b->skel->joints[2].nchan, 3);
    assert_int_equal(b->skel->joints[2].chan[0], GPM_CH_ZROT); /* default order for non-BVH: ZXY */
    assert_near(b->skel->joints[4].offset[1], -1.5, 1e-6); /* tibia's l = 0.5 lengthens its bone 1 -> 1.5 */
    gpm_clip_destroy(b);
    assert_true(roundtrip(c, "XZY", NULL) < 1e-5 * 7);
    /* as a viewer reads it: an ASF skeleton of 0.5 m units comes back in metres by default (the
     * unit and up axis told to the reader, not guessed), in the unit asked otherwise */
    c->skel->unit_m = 0.5;
    c->skel->up = 2;
    assert_int_equal(gpm_bvh_reread(c, NULL, "asf", &b), 0);
    assert_near(b->skel->unit_m, 1, 1e-12);
    assert_int_equal(b->skel->up, 2);
    assert_near(b->skel->joints[2].offset[1], -2 * 0.5, 1e-9);
    assert_int_equal(b->nframes, nf);
    gpm_clip_destroy(b);
    gpm_bvh_write_opts_t w;
    gpm_bvh_write_opts_init(&w);
    w.out_unit_m = 0.01;
    assert_int_equal(gpm_bvh_reread(c, &w, "asf", &b), 0);
    assert_near(b->skel->unit_m, 0.01, 1e-15);
    assert_near(b->skel->joints[2].offset[1], -2 * 50, 1e-6);
    gpm_clip_destroy(b);
    w.scale = 0;
    assert_int_equal(gpm_bvh_reread(c, &w, "asf", &b), GPM_EUSAGE);
    assert_null(b);
    gpm_clip_destroy(c);
}

static void test_save(void **state)
{
    (void)state;
    char path[128];
    snprintf(path, sizeof path, "/tmp/gpm_test_bvh.%ld.save.tmp", (long)getpid());
    gpm_clip_t *c = read_ok("tests/data/bvh/tiny.bvh", NULL);
    assert_int_equal(gpm_bvh_save(path, c, NULL), 0);
    gpm_clip_t *b = read_ok(path, NULL);
    assert_true(max_world_diff(c, b) < 1e-5);
    unlink(path);
    gpm_clip_destroy(b);
    assert_true(gpm_bvh_save("/nonexistent-dir/x.bvh", c, NULL) < 0);
    gpm_clip_destroy(c);
}

/* ------------------------------------------------------------------------------------------ */
/* Shared data */

/* Facts about the shared files, copied from MOCAP_DIR/SOURCES.md: frames, joints without End
 * Sites, End Sites, frame time as written in the file. */
static const struct {
    const char *file;
    int frames, joints, ends;
    double ft;
} facts[] = {
    {"cmu/16/16_15.bvh", 471, 29, 7, 0.00833333},
    {"cmu/01/01_01.bvh", 2752, 31, 7, .0083333},
    {"bvh/bandai/ds1_normal/dataset-1_walk_normal_001.bvh", 195, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_normal/dataset-1_walk_normal_002.bvh", 31, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_normal/dataset-1_run_normal_001.bvh", 24, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_normal/dataset-1_dash_normal_001.bvh", 20, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_normal/dataset-1_walk-back_normal_001.bvh", 31, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_normal/dataset-1_walk-left_normal_001.bvh", 135, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_normal/dataset-1_walk-right_normal_001.bvh", 135, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_normal/dataset-1_kick_normal_001.bvh", 358, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_normal/dataset-1_punch_normal_001.bvh", 224, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_normal/dataset-1_bow_normal_001.bvh", 138, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_normal/dataset-1_dance-short_normal_001.bvh", 1901, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_tired/dataset-1_walk_tired_001.bvh", 247, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_tired/dataset-1_walk_tired_002.bvh", 226, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_tired/dataset-1_run_tired_001.bvh", 133, 22, 5, 0.0333333},
    {"bvh/bandai/ds1_tired/dataset-1_dash_tired_001.bvh", 93, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_normal/dataset-2_walk_normal_001.bvh", 273, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_normal/dataset-2_walk_normal_002.bvh", 265, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_normal/dataset-2_walk_normal_003.bvh", 280, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_normal/dataset-2_run_normal_001.bvh", 68, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_normal/dataset-2_run_normal_002.bvh", 70, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_normal/dataset-2_run_normal_003.bvh", 75, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_normal/dataset-2_walk-turn-left_normal_001.bvh", 102, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_normal/dataset-2_walk-turn-right_normal_001.bvh", 100, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_normal/dataset-2_wave-both-hands_normal_001.bvh", 201, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_exhausted/dataset-2_walk_exhausted_001.bvh", 289, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_exhausted/dataset-2_walk_exhausted_002.bvh", 315, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_exhausted/dataset-2_run_exhausted_001.bvh", 147, 22, 5, 0.0333333},
    {"bvh/bandai/ds2_exhausted/dataset-2_run_exhausted_002.bvh", 160, 22, 5, 0.0333333},
    {"bvh/cmu_daz/14_19.bvh", 2727, 43, 14, 0.00833333},
    {"bvh/misc/mocapbank_test.bvh", 455, 19, 5, 0.033333},
    {"bvh/misc/mixamo_freebvh_test.bvh", 69, 55, 15, 0.0333333},
    {"bvh/misc/pymo_AV_8Walk_Meredith_HVHA_Rep1.bvh", 1064, 23, 7, 0.008333},
    {"gz/dataset-1_run_normal_001.bvh.gz", 24, 22, 5, 0.0333333},
};

static void test_shared_facts(void **state)
{
    (void)state;
    const char *dir;
    NEED_MOCAP(dir);
    for (size_t i = 0; i < sizeof facts / sizeof facts[0]; i++) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s", dir, facts[i].file);
        gpm_clip_t *c = read_ok(path, NULL);
        const gpm_skeleton_t *s = c->skel;
        if (c->nframes != facts[i].frames || count_real_joints(s) != facts[i].joints ||
            s->njoints - count_real_joints(s) != facts[i].ends || c->frame_time != facts[i].ft)
            print_error("%s: %d frames, %d joints + %d End Sites, frame time %.17g\n", facts[i].file, c->nframes,
                        count_real_joints(s), s->njoints - count_real_joints(s), c->frame_time);
        assert_int_equal(c->nframes, facts[i].frames);
        assert_int_equal(count_real_joints(s), facts[i].joints);
        assert_int_equal(s->njoints - count_real_joints(s), facts[i].ends);
        assert_true(c->frame_time == facts[i].ft);
        /* every shared figure stands along Y */
        assert_int_equal(s->up, 1);
        /* units: Bandai and IMUSim are cm; cgspeed's is the CMU unit; PyMO's is inches */
        if (strstr(facts[i].file, "bandai") || strstr(facts[i].file, "gz/") || strstr(facts[i].file, "16_15"))
            assert_near(s->unit_m, 0.01, 0);
        if (strstr(facts[i].file, "01_01")) assert_near(s->unit_m, 0.0254 / 0.45, 1e-15);
        if (strstr(facts[i].file, "pymo")) assert_near(s->unit_m, 0.0254, 0);
        gpm_clip_destroy(c);
    }
    /* the gz twin reads exactly as the plain file */
    char pa[512], pb[512];
    snprintf(pa, sizeof pa, "%s/bvh/bandai/ds1_normal/dataset-1_run_normal_001.bvh", dir);
    snprintf(pb, sizeof pb, "%s/gz/dataset-1_run_normal_001.bvh.gz", dir);
    gpm_clip_t *a = read_ok(pa, NULL), *b = read_ok(pb, NULL);
    assert_int_equal(a->skel->nchan, b->skel->nchan);
    assert_memory_equal(a->data, b->data, sizeof(double) * (size_t)a->nframes * (size_t)a->skel->nchan);
    gpm_clip_destroy(a);
    gpm_clip_destroy(b);
}

/* Collect regular files ending in .bvh or .bvh.gz below dir (sorted). */
static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }
static void collect(const char *dir, char ***list, int *n)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    if (!d) return;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') continue;
        char p[1024];
        struct stat st;
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        if (stat(p, &st) != 0) continue;
        if (S_ISDIR(st.st_mode)) {
            collect(p, list, n);
            continue;
        }
        size_t l = strlen(p);
        if ((l > 4 && strcmp(p + l - 4, ".bvh") == 0) || (l > 7 && strcmp(p + l - 7, ".bvh.gz") == 0)) {
            *list = realloc(*list, sizeof **list * (size_t)(*n + 1));
            assert_non_null(*list);
            (*list)[(*n)++] = strdup(p);
        }
    }
    closedir(d);
}

static void test_shared_roundtrip(void **state)
{
    (void)state;
    const char *dir;
    NEED_MOCAP(dir);
    char **list = NULL, sub[512];
    int n = 0;
    static const char *subs[] = {"bvh", "gz", "cmu"};
    for (int k = 0; k < 3; k++) {
        snprintf(sub, sizeof sub, "%s/%s", dir, subs[k]);
        collect(sub, &list, &n);
    }
    qsort(list, (size_t)n, sizeof *list, cmp_str);
    assert_true(n >= 35);
    for (int i = 0; i < n; i++) {
        gpm_clip_t *c = read_ok(list[i], NULL);
        double h = gpm_skeleton_height(c->skel);
        double d1 = roundtrip(c, NULL, NULL), d2 = roundtrip(c, "XYZ", NULL);
        if (!(d1 <= 1e-5 * h && d2 <= 1e-5 * h))
            print_error("%s: height %g, world error %g (own order), %g (XYZ)\n", list[i], h, d1, d2);
        assert_true(h > 0);
        assert_true(d1 <= 1e-5 * h);
        assert_true(d2 <= 1e-5 * h);
        gpm_clip_destroy(c);
        free(list[i]);
    }
    free(list);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quirks),
        cmocka_unit_test(test_quirks_fk),
        cmocka_unit_test(test_variants),
        cmocka_unit_test(test_caps),
        cmocka_unit_test(test_tiny_and_opts),
        cmocka_unit_test(test_bad_corpus),
        cmocka_unit_test(test_prefixes_and_flips),
        cmocka_unit_test(test_gzip_input),
        cmocka_unit_test(test_golden),
        cmocka_unit_test(test_write_opts),
        cmocka_unit_test(test_roundtrip_small),
        cmocka_unit_test(test_unwrap),
        cmocka_unit_test(test_asf_style),
        cmocka_unit_test(test_save),
        cmocka_unit_test(test_shared_facts),
        cmocka_unit_test(test_shared_roundtrip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
