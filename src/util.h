/* util.h: error codes, the last-error message, logging, checked allocation.
 *
 * Library code never exits or prints: it returns a negative gpm_status and records a message with
 * gpm_error(); the CLI reads gpm_last_error() and decides the exit code. Messages that concern a
 * file read "path:line: what was expected, what was found". */
#ifndef GPM_UTIL_H
#define GPM_UTIL_H

#include <stddef.h>
#include <stdarg.h>

#include "gpmgm_defs.h" /* attribute macros, status codes, gpm_last_error, the log sink */

/* Strict C11 + POSIX hides M_PI in <math.h>; every module gets it here, with the degree
 * conversions the mocap formats need (each equal to M_PI / 180.0 and 180.0 / M_PI in double). */
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#define GPM_DEG2RAD 0.017453292519943295769
#define GPM_RAD2DEG 57.295779513082320877

/* Record the message for the current thread's last error; always returns GPM_EDATA-style callers'
 * code unchanged so it can be used as `return gpm_error(GPM_EDATA, "...")`. */
int gpm_error(int code, const char *fmt, ...) GPM_FORMAT(2, 3);
/* Prefix the recorded message with "context: " (e.g. the stage that failed). Returns code. */
int gpm_error_wrap(int code, const char *fmt, ...) GPM_FORMAT(2, 3);
/* Log one message at level through the sink of gpm_log_set_sink (default: stderr). */
void gpm_log(int level, const char *fmt, ...) GPM_FORMAT(2, 3);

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

/* qsort comparators. A value and the index it belongs to sort by value, ties by index, so that a
 * sort of them comes out the same from every C library's qsort (which is not stable). */
typedef struct {
    double key;
    int idx;
} gpm_keyed_t;
int gpm_cmp_keyed(const void *a, const void *b);
int gpm_cmp_double(const void *a, const void *b);

#endif
