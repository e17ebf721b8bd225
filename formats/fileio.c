#include "fileio.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

static size_t file_max = GPM_FILE_MAX_DEFAULT;

void gpm_file_set_max(size_t bytes) { file_max = bytes; }
size_t gpm_file_get_max(void) { return file_max; }

int gpm_path_is_gz(const char *path)
{
    size_t n = strlen(path);
    return n > 3 && strcmp(path + n - 3, ".gz") == 0;
}

size_t gpm_path_stem_len(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    return n > e && strcmp(path + n - e, ext) == 0 ? n - e : n;
}

char *gpm_path_swap_ext(const char *path, const char *from, const char *to)
{
    size_t n = gpm_path_stem_len(path, from), e = strlen(to);
    char *t = gpm_malloc(n + e + 1, 1);
    if (!t) return NULL;
    memcpy(t, path, n);
    memcpy(t + n, to, e + 1);
    return t;
}

int gpm_file_slurp(const char *path, char **out, size_t *outlen)
{
    gzFile gz;
    char *buf = NULL;
    size_t len = 0, cap = 0;
    int fd = strcmp(path, "-") == 0 ? dup(0) : open(path, O_RDONLY);

    *out = NULL;
    *outlen = 0;
    if (fd < 0) return gpm_error(GPM_EIO, "%s: cannot open: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
        close(fd);
        return gpm_error(GPM_EIO, "%s: is a directory", path);
    }
    gz = gzdopen(fd, "rb");
    if (!gz) {
        close(fd);
        return gpm_error(GPM_ENOMEM, "%s: cannot start reading", path);
    }
    gzbuffer(gz, 1 << 17);
    for (;;) {
        if (cap - len < (1 << 16) + 1) {
            size_t ncap = cap ? cap * 2 : (1 << 17);
            char *p = realloc(buf, ncap);
            if (!p) {
                free(buf);
                gzclose(gz);
                return gpm_error(GPM_ENOMEM, "%s: out of memory reading", path);
            }
            buf = p;
            cap = ncap;
        }
        unsigned want = (unsigned)(cap - len - 1);
        int n = gzread(gz, buf + len, want);
        if (n < 0) {
            int zerr;
            const char *msg = gzerror(gz, &zerr);
            int rc = gpm_error(GPM_EIO, "%s: byte %zu: read failed: %s", path, len,
                               zerr == Z_ERRNO ? strerror(errno) : msg);
            free(buf);
            gzclose(gz);
            return rc;
        }
        if (n == 0) break;
        len += (size_t)n;
        if (len > file_max) {
            free(buf);
            gzclose(gz);
            return gpm_error(GPM_ENOMEM, "%s: larger than the %zu-byte input cap (--max-input MB)",
                             path, file_max);
        }
    }
    /* gzread stops silently at a truncated gzip stream; gzclose_r reports it. */
    int zrc = gzclose_r(gz);
    if (zrc != Z_OK && zrc != Z_BUF_ERROR) {
        free(buf);
        return gpm_error(GPM_EDATA, "%s: byte %zu: corrupt or truncated gzip stream", path, len);
    }
    if (zrc == Z_BUF_ERROR) {
        free(buf);
        return gpm_error(GPM_EDATA, "%s: byte %zu: truncated gzip stream", path, len);
    }
    buf[len] = '\0';
    *out = buf;
    *outlen = len;
    return 0;
}

/* Write n bytes, honouring the test hook that simulates a crash mid-write. */
static int write_all(int fd, const char *p, size_t n, long *budget)
{
    while (n > 0) {
        size_t chunk = n;
        if (*budget >= 0 && (size_t)*budget < chunk) chunk = (size_t)*budget;
        if (chunk == 0) {
            kill(getpid(), SIGKILL);
            pause();
        }
        ssize_t w = write(fd, p, chunk);
        if (w < 0) {
            if (errno == EINTR) continue;
            return -1;
        }
        p += w;
        n -= (size_t)w;
        if (*budget >= 0) *budget -= (long)w;
    }
    return 0;
}

static int compress_gz(const char *data, size_t len, char **out, size_t *outlen)
{
    z_stream zs;
    memset(&zs, 0, sizeof zs);
    /* windowBits 15+16: gzip wrapper; no file name or time stamp, so output is deterministic */
    if (deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
        return gpm_error(GPM_ENOMEM, "cannot start gzip compression");
    size_t cap = deflateBound(&zs, (uLong)len) + 64;
    char *buf = malloc(cap);
    if (!buf) {
        deflateEnd(&zs);
        return gpm_error(GPM_ENOMEM, "out of memory compressing %zu bytes", len);
    }
    zs.next_in = (Bytef *)(uintptr_t)data;
    zs.avail_in = (uInt)len;
    zs.next_out = (Bytef *)buf;
    zs.avail_out = (uInt)cap;
    int rc = deflate(&zs, Z_FINISH);
    size_t produced = zs.total_out;
    deflateEnd(&zs);
    if (rc != Z_STREAM_END) {
        free(buf);
        return gpm_error(GPM_EIO, "gzip compression failed");
    }
    *out = buf;
    *outlen = produced;
    return 0;
}

int gpm_file_save(const char *path, const char *data, size_t len)
{
    char *tmp = NULL, *zbuf = NULL;
    const char *step = "create temp file";
    int fd = -1, rc = 0;
    long budget = -1;
    const char *hook = getenv("GPM_TEST_KILL_AFTER_BYTES");

    if (hook && *hook) budget = strtol(hook, NULL, 10);
    if (gpm_path_is_gz(path)) {
        size_t zlen = 0;
        if ((rc = compress_gz(data, len, &zbuf, &zlen)) < 0) return gpm_error_wrap(rc, "%s", path);
        data = zbuf;
        len = zlen;
    }
    if (strcmp(path, "-") == 0) {
        fflush(stdout);
        if (write_all(1, data, len, &budget) < 0) rc = gpm_error(GPM_EIO, "stdout: write failed: %s", strerror(errno));
        free(zbuf);
        return rc;
    }

    /* hidden temp name beside the target: ".NAME.tmp.XXXXXX" (never a make target) */
    const char *slash = strrchr(path, '/');
    size_t dirlen = slash ? (size_t)(slash - path + 1) : 0;
    const char *base = path + dirlen;
    size_t tlen = dirlen + 1 + strlen(base) + sizeof ".tmp.XXXXXX";
    tmp = malloc(tlen);
    if (!tmp) {
        free(zbuf);
        return gpm_error(GPM_ENOMEM, "%s: out of memory", path);
    }
    snprintf(tmp, tlen, "%.*s.%s.tmp.XXXXXX", (int)dirlen, path, base);
    fd = mkstemp(tmp);
    if (fd < 0) {
        rc = gpm_error(GPM_EIO, "%s: cannot %s: %s", path, step, strerror(errno));
        free(tmp);
        free(zbuf);
        return rc;
    }
    {   /* mkstemp gives 0600; outputs are ordinary files, so honour the umask like fopen */
        mode_t um = umask(0);
        umask(um);
        fchmod(fd, 0666 & ~um);
    }
    step = "write";
    if (write_all(fd, data, len, &budget) < 0) goto fail_errno;
    step = "fsync";
    if (fsync(fd) < 0) goto fail_errno;
    step = "close";
    if (close(fd) < 0) {
        fd = -1;
        goto fail_errno;
    }
    fd = -1;
    step = "rename";
    if (rename(tmp, path) < 0) goto fail_errno;
    free(tmp);
    free(zbuf);
    return 0;

fail_errno:
    rc = gpm_error(GPM_EIO, "%s: cannot %s: %s", path, step, strerror(errno));
    if (fd >= 0) close(fd);
    unlink(tmp);
    free(tmp);
    free(zbuf);
    return rc;
}
