/* util.h: error codes, the last-error message, logging, checked allocation.
 *
 * Library code never exits or prints: it returns a negative gpm_status and records a message with
 * gpm_error(); the CLI reads gpm_last_error() and decides the exit code. Messages that concern a
 * file read "path:line: what was expected, what was found". */
#ifndef GPM_UTIL_H
#define GPM_UTIL_H

#include <stddef.h>
#include <stdarg.h>

#if defined(__GNUC__)
#define GPM_FORMAT(fmt, args) __attribute__((format(printf, fmt, args)))
#define GPM_RESULT_USED __attribute__((warn_unused_result))
#define GPM_NORETURN __attribute__((noreturn))
#else
#define GPM_FORMAT(fmt, args)
#define GPM_RESULT_USED
#define GPM_NORETURN
#endif

/* Strict C11 + POSIX hides M_PI in <math.h>; every module gets it here. */
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Status codes. Readers return >= 0 for a record, GPM_EOF at a clean end, < GPM_EOF on error. */
enum {
    GPM_OK = 0,
    GPM_EOF = -1,
    GPM_EDATA = -2,   /* malformed or out-of-range input */
    GPM_EIO = -3,     /* open/read/write failure */
    GPM_ENOMEM = -4,  /* allocation failed or a size cap was exceeded */
    GPM_EUSAGE = -5,  /* invalid arguments or settings */
    GPM_ENUM = -6     /* numerical failure (not positive definite, NaN) */
};

/* Record the message for the current thread's last error; always returns GPM_EDATA-style callers'
 * code unchanged so it can be used as `return gpm_error(GPM_EDATA, "...")`. */
int gpm_error(int code, const char *fmt, ...) GPM_FORMAT(2, 3);
/* Prefix the recorded message with "context: " (e.g. the stage that failed). Returns code. */
int gpm_error_wrap(int code, const char *fmt, ...) GPM_FORMAT(2, 3);
/* The last recorded message of this thread ("" when none); valid until the next gpm_error. */
const char *gpm_last_error(void);
void gpm_error_clear(void);

/* Logging with levels and a sink the CLI can set; default sink writes to stderr. */
enum { GPM_LOG_ERROR = 0, GPM_LOG_WARN = 1, GPM_LOG_INFO = 2, GPM_LOG_DEBUG = 3 };
typedef void (*gpm_log_sink_f)(int level, const char *msg, void *ctx);
void gpm_log(int level, const char *fmt, ...) GPM_FORMAT(2, 3);
void gpm_log_set_level(int level);
int gpm_log_get_level(void);
void gpm_log_set_sink(gpm_log_sink_f sink, void *ctx);

/* Allocation that records GPM_ENOMEM on failure and refuses sizes whose product overflows.
 * Return NULL on failure (message recorded); free with free(). */
void *gpm_malloc(size_t n, size_t size);
void *gpm_calloc(size_t n, size_t size);
void *gpm_realloc(void *p, size_t n, size_t size);
char *gpm_strdup(const char *s);

/* Wall-clock seconds (monotonic) and process CPU seconds, for progress lines and benchmarks. */
double gpm_wall_seconds(void);
double gpm_cpu_seconds(void);
/* Peak resident set size in bytes (0 when unknown). */
size_t gpm_peak_rss(void);

#endif
