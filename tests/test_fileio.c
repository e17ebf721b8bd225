/* test_fileio.c: gpm_file_slurp (plain, gzip, truncated gzip, errors) and gpm_file_save (atomic
 * replace, gzip output, interrupted write via the SIGKILL hook, cleanup after write failures).
 *
 * Everything is written inside one mkdtemp folder /tmp/gpm_test_fileio.XXXXXX.tmp, removed at the
 * end; files in it are named *.tmp. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include "fileio.h"
#include "util.h"

static char tdir[128];

static int setup_dir(void **state)
{
    (void)state;
    snprintf(tdir, sizeof tdir, "/tmp/gpm_test_fileio.XXXXXX");
    if (!mkdtemp(tdir)) return -1;
    /* rename so the folder itself is a *.tmp name, as the test rules ask */
    char named[sizeof tdir];
    if ((size_t)snprintf(named, sizeof named, "%.100s.tmp", tdir) >= sizeof named) return -1;
    if (rename(tdir, named) < 0) return -1;
    memcpy(tdir, named, sizeof tdir);
    return 0;
}

/* Remove every entry of tdir (one level, plus a sub-folder's entries), then tdir. */
static void rm_tree(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    char p[512];
    if (!d) return;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        struct stat st;
        if (lstat(p, &st) == 0 && S_ISDIR(st.st_mode)) {
            chmod(p, 0700);
            rm_tree(p);
        } else {
            unlink(p);
        }
    }
    closedir(d);
    rmdir(dir);
}

static int teardown_dir(void **state)
{
    (void)state;
    rm_tree(tdir);
    return 0;
}

static void path_in(char *buf, size_t size, const char *name)
{
    snprintf(buf, size, "%s/%s", tdir, name);
}

static void write_raw(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, len, f), len);
    assert_int_equal(fclose(f), 0);
}

static char *read_raw(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    *len = (size_t)n;
    return b;
}

/* Deterministic, poorly compressible payload so gzip output is not trivially small. */
static char *make_payload(size_t n, unsigned seed)
{
    char *p = malloc(n);
    assert_non_null(p);
    uint32_t x = 2463534242u ^ seed;
    for (size_t i = 0; i < n; i++) {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        p[i] = (char)(x & 0xff);
    }
    return p;
}

static void gzip_to(const char *path, const char *data, size_t len)
{
    gzFile g = gzopen(path, "wb6");
    assert_non_null(g);
    assert_int_equal(gzwrite(g, data, (unsigned)len), (int)len);
    assert_int_equal(gzclose(g), Z_OK);
}

/* Entries of tdir other than the listed names; returns the count, names into out[]. */
static int other_entries(const char *keep1, const char *keep2, char out[][256], int max)
{
    DIR *d = opendir(tdir);
    struct dirent *e;
    int n = 0;
    assert_non_null(d);
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
        if (keep1 && strcmp(e->d_name, keep1) == 0) continue;
        if (keep2 && strcmp(e->d_name, keep2) == 0) continue;
        if (n < max) snprintf(out[n], 256, "%s", e->d_name);
        n++;
    }
    closedir(d);
    return n;
}

static void clear_dir(void)
{
    rm_tree(tdir);
    assert_int_equal(mkdir(tdir, 0700), 0);
}

/* ---------------------------------------------------------------- slurp */

static void test_slurp_plain(void **state)
{
    (void)state;
    char p[256], *buf = NULL;
    size_t len = 99;
    /* embedded NUL and CR bytes must come through unchanged */
    static const char data[] = "line one\r\nline\0two\nend";
    path_in(p, sizeof p, "plain.tmp");
    write_raw(p, data, sizeof data - 1);
    assert_int_equal(gpm_file_slurp(p, &buf, &len), 0);
    assert_non_null(buf);
    assert_int_equal(len, sizeof data - 1);
    assert_memory_equal(buf, data, len);
    assert_int_equal(buf[len], '\0');
    free(buf);
}

static void test_slurp_empty(void **state)
{
    (void)state;
    char p[256], *buf = NULL;
    size_t len = 99;
    path_in(p, sizeof p, "empty.tmp");
    write_raw(p, "", 0);
    assert_int_equal(gpm_file_slurp(p, &buf, &len), 0);
    assert_non_null(buf);
    assert_int_equal(len, 0);
    assert_int_equal(buf[0], '\0');
    free(buf);
}

static void test_slurp_large_plain(void **state)
{
    (void)state;
    /* larger than the reader's first buffer (128 KiB) so the growth path runs */
    size_t n = 1000003;
    char p[256], *buf = NULL, *data = make_payload(n, 1);
    size_t len = 0;
    path_in(p, sizeof p, "large.tmp");
    write_raw(p, data, n);
    assert_int_equal(gpm_file_slurp(p, &buf, &len), 0);
    assert_int_equal(len, n);
    assert_memory_equal(buf, data, n);
    free(buf);
    free(data);
}

static void test_slurp_gz(void **state)
{
    (void)state;
    size_t n = 300001;
    char p[256], q[256], *buf = NULL, *data = make_payload(n, 2);
    size_t len = 0;
    path_in(p, sizeof p, "data.gz.tmp");
    gzip_to(p, data, n);
    /* the compressed file must differ from the payload, or the test proves nothing */
    size_t rawlen;
    char *raw = read_raw(p, &rawlen);
    assert_non_null(raw);
    assert_int_equal((unsigned char)raw[0], 0x1f);
    assert_int_equal((unsigned char)raw[1], 0x8b);
    free(raw);
    assert_int_equal(gpm_file_slurp(p, &buf, &len), 0);
    assert_int_equal(len, n);
    assert_memory_equal(buf, data, n);
    assert_int_equal(buf[len], '\0');
    free(buf);
    /* detection is by the bytes, not by the name: a gzip file named .gz works too */
    path_in(q, sizeof q, "data.tmp.gz");
    gzip_to(q, data, n);
    assert_int_equal(gpm_file_slurp(q, &buf, &len), 0);
    assert_int_equal(len, n);
    assert_memory_equal(buf, data, n);
    free(buf);
    unlink(q);
    free(data);
}

/* Cut a gzip file at several points; every cut must be GPM_EDATA naming the path. */
static void test_slurp_truncated_gz(void **state)
{
    (void)state;
    size_t n = 200000;
    char full[256], cut[256], *data = make_payload(n, 3);
    path_in(full, sizeof full, "full.gz.tmp");
    path_in(cut, sizeof cut, "cut.gz.tmp");
    gzip_to(full, data, n);
    size_t zlen;
    char *z = read_raw(full, &zlen);
    assert_non_null(z);
    assert_true(zlen > 1000);
    size_t cuts[] = {11, 100, zlen / 2, zlen - 8, zlen - 4, zlen - 1};
    for (size_t i = 0; i < sizeof cuts / sizeof cuts[0]; i++) {
        char *buf = (char *)0x1, msg[1024];
        size_t len = 7;
        write_raw(cut, z, cuts[i]);
        gpm_error_clear();
        int rc = gpm_file_slurp(cut, &buf, &len);
        snprintf(msg, sizeof msg, "%s", gpm_last_error());
        if (rc != GPM_EDATA) fprintf(stderr, "cut at %zu of %zu: rc %d, message '%s'\n", cuts[i], zlen, rc, msg);
        assert_int_equal(rc, GPM_EDATA);
        assert_null(buf);
        assert_int_equal(len, 0);
        assert_non_null(strstr(msg, cut));
    }
    free(z);
    free(data);
}

static void test_slurp_corrupt_gz(void **state)
{
    (void)state;
    size_t n = 50000;
    char full[256], *data = make_payload(n, 4);
    path_in(full, sizeof full, "crc.gz.tmp");
    gzip_to(full, data, n);
    size_t zlen;
    char *z = read_raw(full, &zlen);
    assert_non_null(z);
    z[zlen - 6] ^= 0x55; /* inside the CRC-32 trailer */
    write_raw(full, z, zlen);
    char *buf = NULL;
    size_t len = 0;
    int rc = gpm_file_slurp(full, &buf, &len);
    assert_true(rc == GPM_EDATA || rc == GPM_EIO);
    assert_null(buf);
    assert_non_null(strstr(gpm_last_error(), full));
    free(z);
    free(data);
}

static void test_slurp_directory(void **state)
{
    (void)state;
    char *buf = (char *)0x1;
    size_t len = 5;
    int rc = gpm_file_slurp(tdir, &buf, &len);
    assert_int_equal(rc, GPM_EIO);
    assert_null(buf);
    assert_int_equal(len, 0);
    assert_non_null(strstr(gpm_last_error(), tdir));
    assert_non_null(strstr(gpm_last_error(), "directory"));
}

static void test_slurp_missing(void **state)
{
    (void)state;
    char p[256], *buf = (char *)0x1;
    size_t len = 5;
    path_in(p, sizeof p, "no-such-file.tmp");
    int rc = gpm_file_slurp(p, &buf, &len);
    assert_int_equal(rc, GPM_EIO);
    assert_null(buf);
    assert_non_null(strstr(gpm_last_error(), p));
    assert_non_null(strstr(gpm_last_error(), strerror(ENOENT)));
}

static void test_slurp_cap(void **state)
{
    (void)state;
    char p[256], zp[256], *buf = (char *)0x1, *data = make_payload(5000, 5);
    size_t len = 5, old = gpm_file_get_max();
    path_in(p, sizeof p, "cap.tmp");
    path_in(zp, sizeof zp, "cap.gz.tmp");
    write_raw(p, data, 5000);
    gzip_to(zp, data, 5000);
    gpm_file_set_max(4999);
    assert_int_equal(gpm_file_get_max(), 4999);
    assert_int_equal(gpm_file_slurp(p, &buf, &len), GPM_ENOMEM);
    assert_null(buf);
    assert_non_null(strstr(gpm_last_error(), p));
    /* the cap counts decompressed bytes: a small .gz cannot smuggle a big input in */
    assert_int_equal(gpm_file_slurp(zp, &buf, &len), GPM_ENOMEM);
    assert_null(buf);
    gpm_file_set_max(5000);
    assert_int_equal(gpm_file_slurp(p, &buf, &len), 0);
    assert_int_equal(len, 5000);
    free(buf);
    gpm_file_set_max(old);
    free(data);
}

/* ---------------------------------------------------------------- save */

static void test_path_is_gz(void **state)
{
    (void)state;
    assert_int_equal(gpm_path_is_gz("a.gz"), 1);
    assert_int_equal(gpm_path_is_gz("dir/x.bvh.gz"), 1);
    assert_int_equal(gpm_path_is_gz(".gz"), 0);
    assert_int_equal(gpm_path_is_gz("a.gzip"), 0);
    assert_int_equal(gpm_path_is_gz("a.GZ"), 0);
    assert_int_equal(gpm_path_is_gz("gz"), 0);
}

static void test_save_replaces(void **state)
{
    (void)state;
    char p[256], *got;
    size_t len;
    char names[8][256];
    clear_dir();
    path_in(p, sizeof p, "target.tmp");
    write_raw(p, "old content that is longer than the new one\n", 44);
    assert_int_equal(gpm_file_save(p, "new\n", 4), 0);
    got = read_raw(p, &len);
    assert_non_null(got);
    assert_int_equal(len, 4);
    assert_memory_equal(got, "new\n", 4);
    free(got);
    /* no temp file left beside the target */
    assert_int_equal(other_entries("target.tmp", NULL, names, 8), 0);
    /* creating a new file works too, and an empty payload gives an empty file */
    char q[256];
    path_in(q, sizeof q, "fresh.tmp");
    assert_int_equal(gpm_file_save(q, "", 0), 0);
    got = read_raw(q, &len);
    assert_non_null(got);
    assert_int_equal(len, 0);
    free(got);
    assert_int_equal(other_entries("target.tmp", "fresh.tmp", names, 8), 0);
}

static void test_save_mode_honours_umask(void **state)
{
    (void)state;
    char p[256];
    struct stat st;
    path_in(p, sizeof p, "mode.tmp");
    mode_t old = umask(022);
    assert_int_equal(gpm_file_save(p, "x", 1), 0);
    umask(old);
    assert_int_equal(stat(p, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0644);
}

static void test_save_gz(void **state)
{
    (void)state;
    size_t n = 100000, len, len2;
    char p[256], p2[256], *data = make_payload(n, 6), *raw, *raw2, *back = NULL;
    path_in(p, sizeof p, "out.tmp.gz");
    path_in(p2, sizeof p2, "out2.tmp.gz");
    assert_int_equal(gpm_file_save(p, data, n), 0);
    raw = read_raw(p, &len);
    assert_non_null(raw);
    assert_true(len > 18);
    assert_int_equal((unsigned char)raw[0], 0x1f);
    assert_int_equal((unsigned char)raw[1], 0x8b);
    size_t blen = 0;
    assert_int_equal(gpm_file_slurp(p, &back, &blen), 0);
    assert_int_equal(blen, n);
    assert_memory_equal(back, data, n);
    free(back);
    /* deterministic: no time stamp or name in the header, same bytes every time */
    assert_int_equal(gpm_file_save(p2, data, n), 0);
    raw2 = read_raw(p2, &len2);
    assert_non_null(raw2);
    assert_int_equal(len, len2);
    assert_memory_equal(raw, raw2, len);
    free(raw);
    free(raw2);
    /* a name without .gz is written plain */
    char q[256];
    path_in(q, sizeof q, "plainout.tmp");
    assert_int_equal(gpm_file_save(q, "abc", 3), 0);
    raw = read_raw(q, &len);
    assert_int_equal(len, 3);
    assert_memory_equal(raw, "abc", 3);
    free(raw);
    free(data);
}

/* The temp name must be hidden and carry a ".tmp.XXXXXX" suffix after the target's name. */
static void assert_temp_name(const char *entry, const char *target_base)
{
    size_t bl = strlen(target_base), el = strlen(entry);
    if (el != 1 + bl + 11 || entry[0] != '.' || strncmp(entry + 1, target_base, bl) != 0 ||
        strncmp(entry + 1 + bl, ".tmp.", 5) != 0)
        fail_msg("leftover '%s' is not '.%s.tmp.XXXXXX'", entry, target_base);
    for (size_t i = 1 + bl + 5; i < el; i++)
        if (!((entry[i] >= 'a' && entry[i] <= 'z') || (entry[i] >= 'A' && entry[i] <= 'Z') ||
              (entry[i] >= '0' && entry[i] <= '9')))
            fail_msg("leftover '%s' has a strange suffix", entry);
}

/* Fork a child that saves payload onto target with the kill hook at kill_after bytes; returns
 * after checking the child died by SIGKILL. */
static void kill_child_save(const char *target, const char *payload, size_t n, long kill_after)
{
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        char v[32];
        snprintf(v, sizeof v, "%ld", kill_after);
        setenv("GPM_TEST_KILL_AFTER_BYTES", v, 1);
        int rc = gpm_file_save(target, payload, n);
        /* reaching here means the hook did not fire */
        _exit(rc == 0 ? 3 : 4);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    if (!WIFSIGNALED(status))
        fail_msg("child was not killed: exit status %d", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    assert_int_equal(WTERMSIG(status), SIGKILL);
}

static void check_kill(const char *base, long kill_after, int gz)
{
    char p[256], names[8][256];
    size_t n = 65536 * 3 + 17, len;
    char *payload = make_payload(n, 7);
    static const char old[] = "#old target: must survive an interrupted save byte for byte\n";
    clear_dir();
    path_in(p, sizeof p, base);
    write_raw(p, old, sizeof old - 1);
    kill_child_save(p, payload, n, kill_after);
    char *got = read_raw(p, &len);
    assert_non_null(got);
    assert_int_equal(len, sizeof old - 1);
    assert_memory_equal(got, old, len);
    free(got);
    int k = other_entries(base, NULL, names, 8);
    /* the kill comes after the temp file was created, so exactly one leftover is expected */
    assert_int_equal(k, 1);
    assert_temp_name(names[0], base);
    char lp[600];
    struct stat st;
    snprintf(lp, sizeof lp, "%s/%s", tdir, names[0]);
    assert_int_equal(stat(lp, &st), 0);
    if (!gz) assert_int_equal((long)st.st_size, kill_after);
    else assert_true(st.st_size <= kill_after);
    free(payload);
}

static void test_save_kill_mid_write(void **state)
{
    (void)state;
    check_kill("target.tmp", 1000, 0);
    check_kill("target.tmp", 70000, 0); /* beyond one write chunk of a typical pipe/page */
    check_kill("target.tmp", 0, 0);     /* killed before the first byte */
}

static void test_save_kill_gz(void **state)
{
    (void)state;
    check_kill("target.tmp.gz", 500, 1);
}

/* Write failure after the temp file exists: the file size limit makes write() fail with EFBIG.
 * Works as root too (unlike a read-only folder). */
static void test_save_write_failure_cleanup(void **state)
{
    (void)state;
    char p[256];
    static const char old[] = "old\n";
    clear_dir();
    path_in(p, sizeof p, "full.tmp");
    write_raw(p, old, 4);
    size_t n = 100000;
    char *payload = make_payload(n, 8);
    fflush(NULL);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        struct rlimit rl = {4096, 4096};
        signal(SIGXFSZ, SIG_IGN);
        if (setrlimit(RLIMIT_FSIZE, &rl) < 0) _exit(10);
        int rc = gpm_file_save(p, payload, n);
        if (rc != GPM_EIO) _exit(11);
        if (!strstr(gpm_last_error(), p)) _exit(12);
        if (!strstr(gpm_last_error(), "write")) _exit(13);
        _exit(0);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    size_t len;
    char *got = read_raw(p, &len);
    assert_int_equal(len, 4);
    assert_memory_equal(got, old, 4);
    free(got);
    char names[8][256];
    int k = other_entries("full.tmp", NULL, names, 8);
    if (k) fail_msg("temp file left after a failed write: %s", names[0]);
    free(payload);
}

static void test_save_missing_folder(void **state)
{
    (void)state;
    char p[256], names[8][256];
    clear_dir();
    path_in(p, sizeof p, "no-such-dir.tmp/out.tmp");
    int rc = gpm_file_save(p, "x", 1);
    assert_int_equal(rc, GPM_EIO);
    assert_non_null(strstr(gpm_last_error(), p));
    assert_int_equal(other_entries(NULL, NULL, names, 8), 0);
}

static void test_save_unwritable_folder(void **state)
{
    (void)state;
    char d[256], p[300], names[8][256];
    clear_dir();
    path_in(d, sizeof d, "ro.tmp");
    assert_int_equal(mkdir(d, 0500), 0);
    snprintf(p, sizeof p, "%s/out.tmp", d);
    if (geteuid() == 0) {
        /* root writes into a 0500 folder anyway; the rlimit test covers cleanup for root */
        fprintf(stderr, "SKIPPED: unwritable-folder test needs a non-root user\n");
        rmdir(d);
        skip();
    }
    int rc = gpm_file_save(p, "x", 1);
    assert_int_equal(rc, GPM_EIO);
    assert_non_null(strstr(gpm_last_error(), p));
    assert_non_null(strstr(gpm_last_error(), strerror(EACCES)));
    DIR *dd = opendir(d);
    assert_non_null(dd);
    struct dirent *e;
    while ((e = readdir(dd)) != NULL)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) fail_msg("left %s", e->d_name);
    closedir(dd);
    chmod(d, 0700);
    rmdir(d);
    assert_int_equal(other_entries(NULL, NULL, names, 8), 0);
}

/* The target is a directory: rename fails after a complete temp file was written; the temp must
 * go and the directory must stay. */
static void test_save_rename_failure_cleanup(void **state)
{
    (void)state;
    char d[256], names[8][256];
    struct stat st;
    clear_dir();
    path_in(d, sizeof d, "isdir.tmp");
    assert_int_equal(mkdir(d, 0700), 0);
    int rc = gpm_file_save(d, "payload", 7);
    assert_int_equal(rc, GPM_EIO);
    assert_non_null(strstr(gpm_last_error(), d));
    assert_non_null(strstr(gpm_last_error(), "rename"));
    assert_int_equal(stat(d, &st), 0);
    assert_true(S_ISDIR(st.st_mode));
    int k = other_entries("isdir.tmp", NULL, names, 8);
    if (k) fail_msg("temp file left after a failed rename: %s", names[0]);
}

/* A composed clip's report path: the suffix swapped only when it is one (after a name), else added. */
static void test_path_ext(void **state)
{
    (void)state;
    static const char *cases[][2] = {{"out/C.bvh", "out/C.tsv"}, {"C", "C.tsv"},
                                     {".bvh", ".bvh.tsv"},       {"a.bvh.gz", "a.bvh.gz.tsv"},
                                     {"x.BVH", "x.BVH.tsv"},     {"d.bvh/e", "d.bvh/e.tsv"}};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char *t = gpm_path_swap_ext(cases[k][0], ".bvh", ".tsv");
        assert_non_null(t);
        assert_string_equal(t, cases[k][1]);
        free(t);
    }
    assert_int_equal(gpm_path_stem_len("walk-jog-1.bvh", ".bvh"), 10);
    assert_int_equal(gpm_path_stem_len(".bvh", ".bvh"), 4);
    assert_int_equal(gpm_path_stem_len("walk", ".bvh"), 4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_path_ext),
        cmocka_unit_test(test_slurp_plain),
        cmocka_unit_test(test_slurp_empty),
        cmocka_unit_test(test_slurp_large_plain),
        cmocka_unit_test(test_slurp_gz),
        cmocka_unit_test(test_slurp_truncated_gz),
        cmocka_unit_test(test_slurp_corrupt_gz),
        cmocka_unit_test(test_slurp_directory),
        cmocka_unit_test(test_slurp_missing),
        cmocka_unit_test(test_slurp_cap),
        cmocka_unit_test(test_path_is_gz),
        cmocka_unit_test(test_save_replaces),
        cmocka_unit_test(test_save_mode_honours_umask),
        cmocka_unit_test(test_save_gz),
        cmocka_unit_test(test_save_kill_mid_write),
        cmocka_unit_test(test_save_kill_gz),
        cmocka_unit_test(test_save_write_failure_cleanup),
        cmocka_unit_test(test_save_missing_folder),
        cmocka_unit_test(test_save_unwritable_folder),
        cmocka_unit_test(test_save_rename_failure_cleanup),
    };
    return cmocka_run_group_tests(tests, setup_dir, teardown_dir);
}
