#include "util.h"
#include "version.h" /* generated: GPM_VERSION */

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

static _Thread_local char last_error[2048];
static int log_level = GPM_LOG_INFO;
static gpm_log_sink_f log_sink;
static void *log_ctx;

int gpm_error(int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(last_error, sizeof last_error, fmt, ap);
    va_end(ap);
    return code;
}

int gpm_error_wrap(int code, const char *fmt, ...)
{
    char prefix[512], old[sizeof last_error];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(prefix, sizeof prefix, fmt, ap);
    va_end(ap);
    memcpy(old, last_error, sizeof old);
    /* prefix first, then as much of the old message as fits */
    size_t n = strlen(prefix);
    if (n > sizeof last_error - 3) n = sizeof last_error - 3;
    memcpy(last_error, prefix, n);
    memcpy(last_error + n, ": ", 2);
    size_t room = sizeof last_error - n - 3;
    size_t m = strnlen(old, room);
    memcpy(last_error + n + 2, old, m);
    last_error[n + 2 + m] = '\0';
    return code;
}

const char *gpm_version(void) { return GPM_VERSION; }
const char *gpm_last_error(void) { return last_error; }
void gpm_error_clear(void) { last_error[0] = '\0'; }

void gpm_log_set_level(int level) { log_level = level; }
int gpm_log_get_level(void) { return log_level; }
void gpm_log_set_sink(gpm_log_sink_f sink, void *ctx)
{
    log_sink = sink;
    log_ctx = ctx;
}

void gpm_log(int level, const char *fmt, ...)
{
    char msg[2048];
    va_list ap;
    if (level > log_level) return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (log_sink) {
        log_sink(level, msg, log_ctx);
    } else {
        fflush(stdout);
        fprintf(stderr, "%s\n", msg);
    }
}

static int size_overflows(size_t n, size_t size)
{
    return size != 0 && n > SIZE_MAX / size;
}

void *gpm_malloc(size_t n, size_t size)
{
    void *p;
    if (size_overflows(n, size)) {
        gpm_error(GPM_ENOMEM, "allocation of %zu x %zu bytes overflows", n, size);
        return NULL;
    }
    p = malloc(n * size != 0 ? n * size : 1);
    if (!p) gpm_error(GPM_ENOMEM, "out of memory allocating %zu bytes", n * size);
    return p;
}

void *gpm_calloc(size_t n, size_t size)
{
    void *p;
    if (size_overflows(n, size)) {
        gpm_error(GPM_ENOMEM, "allocation of %zu x %zu bytes overflows", n, size);
        return NULL;
    }
    p = calloc(n ? n : 1, size ? size : 1);
    if (!p) gpm_error(GPM_ENOMEM, "out of memory allocating %zu bytes", n * size);
    return p;
}

void *gpm_realloc(void *old, size_t n, size_t size)
{
    void *p;
    if (size_overflows(n, size)) {
        gpm_error(GPM_ENOMEM, "allocation of %zu x %zu bytes overflows", n, size);
        return NULL;
    }
    p = realloc(old, n * size != 0 ? n * size : 1);
    if (!p) gpm_error(GPM_ENOMEM, "out of memory allocating %zu bytes", n * size);
    return p;
}

char *gpm_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = gpm_malloc(n, 1);
    if (d) memcpy(d, s, n);
    return d;
}

double gpm_wall_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double gpm_cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

size_t gpm_peak_rss(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0) return 0;
    return (size_t)ru.ru_maxrss * 1024u; /* Linux reports kilobytes */
}

int gpm_cmp_keyed(const void *a, const void *b)
{
    const gpm_keyed_t *u = a, *v = b;
    if (u->key != v->key) return u->key < v->key ? -1 : 1;
    return (u->idx > v->idx) - (u->idx < v->idx);
}

int gpm_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}
