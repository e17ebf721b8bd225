#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fileio.h"
#include "gpdm.h"
#include "strbuf.h"

void openblas_set_num_threads(int num_threads); /* from OpenBLAS; avoids including cblas.h here */

void gpm_common_opts_init(gpm_common_opts_t *o)
{
    o->out = NULL;
    o->verbosity = 1;
    o->threads = 1;
    o->seed = 1;
    o->no_provenance = 0;
}

int gpm_cli_parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (!*s || *end || errno == ERANGE || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

int gpm_cli_parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (!*s || *end || !isfinite(v)) return -1;
    *out = v;
    return 0;
}

int gpm_cli_parse_unit(const char *s, double *metres)
{
    static const struct { const char *name; double m; } units[] = {
        {"m", 1}, {"cm", 0.01}, {"mm", 0.001}, {"inch", 0.0254}};
    for (size_t k = 0; k < sizeof units / sizeof units[0]; k++)
        if (strcmp(s, units[k].name) == 0) {
            *metres = units[k].m;
            return 0;
        }
    double v;
    if (gpm_cli_parse_double(s, &v) < 0 || !(v > 0)) return -1;
    *metres = v;
    return 0;
}

int gpm_cli_int_opt(const char *cmd, const char *name, const char *arg, long lo, long hi, int *out)
{
    long v;
    if (gpm_cli_parse_long(arg, lo, hi, &v) < 0) {
        gpm_cli_usage(cmd, "--%s expects an integer in [%ld, %ld], found '%s'", name, lo, hi, arg);
        return -1;
    }
    *out = (int)v;
    return 0;
}

int gpm_cli_common_opt(const char *cmd, int c, const char *arg, gpm_common_opts_t *o)
{
    long v;
    switch (c) {
    case 'o': o->out = arg; return 1;
    case 'v': o->verbosity++; return 1;
    case 'q': o->verbosity = 0; return 1;
    case 1001:
        return gpm_cli_int_opt(cmd, "threads", arg, 1, 256, &o->threads) < 0 ? -1 : 1;
    case 1002:
        if (gpm_cli_parse_long(arg, 0, 2147483647L, &v) < 0) {
            gpm_cli_usage(cmd, "--seed expects a non-negative integer, found '%s'", arg);
            return -1;
        }
        o->seed = (unsigned long)v;
        return 1;
    case 1003: o->no_provenance = 1; return 1;
    case 1004: {
        double gb;
        if (gpm_cli_parse_double(arg, &gb) < 0 || gb <= 0 || gb > 1e6) {
            gpm_cli_usage(cmd, "--max-memory expects a positive number of GiB, found '%s'", arg);
            return -1;
        }
        gpm_gpdm_set_max_bytes((size_t)(gb * 1073741824.0));
        return 1;
    }
    case 1005: return gpm_cli_max_input(cmd, arg) < 0 ? -1 : 1;
    default: return 0;
    }
}

int gpm_cli_max_input(const char *cmd, const char *arg)
{
    double mb;
    if (gpm_cli_parse_double(arg, &mb) < 0 || mb <= 0 || mb > 1e9) {
        gpm_cli_usage(cmd, "--max-input expects a positive number of MB, found '%s'", arg);
        return -1;
    }
    gpm_file_set_max((size_t)(mb * 1048576.0));
    return 0;
}

/* ---- progress: one line per stage ---------------------------------------------------------- */

#define MAX_WARN_KEYS 64
static struct {
    int on, tty, live;
    char last[512];
    char keys[MAX_WARN_KEYS][160];
    int nkeys, repeats;
} prog;

static const char *command_name(void);

/* A warning's kind and clip: for one naming a sequence, the text up to its number and the last
 * clause (what happened), so the same warning for another end point of that clip is a repeat;
 * else the text with its numbers blanked. */
static void warn_key(const char *msg, char *key, size_t n)
{
    const char *seq = strstr(msg, "sequence "), *what = strrchr(msg, ':');
    if (seq && what) {
        const char *e = seq + 9;
        while (*e >= '0' && *e <= '9') e++;
        snprintf(key, n, "%.*s|%s", (int)(e - msg), msg, what);
        return;
    }
    size_t k = 0;
    for (const char *p = msg; *p && k + 1 < n; p++) {
        int keep = p >= msg + 9 && strncmp(p - 9, "sequence ", 9) == 0;
        if (*p >= '0' && *p <= '9' && !keep) {
            while (p[1] >= '0' && p[1] <= '9') p++;
            key[k++] = '#';
        } else if (keep) {
            while (*p >= '0' && *p <= '9' && k + 1 < n) key[k++] = *p++;
            p--;
        } else {
            key[k++] = *p;
        }
    }
    key[k] = '\0';
}

/* Drop the stage's own "[gpmgm fit] " or "endpoints: " in front of a summary. */
static const char *summary_text(const char *msg)
{
    if (msg[0] == '[') {
        const char *e = strstr(msg, "] ");
        if (e) return e + 2;
    }
    const char *c = strstr(msg, ": ");
    if (c && (size_t)(c - msg) < 16 && !memchr(msg, ' ', (size_t)(c - msg))) return c + 2;
    return msg;
}

static void clear_live(void)
{
    if (prog.live) fputs("\r\033[K", stderr);
    prog.live = 0;
}

static void progress_sink(int level, const char *msg, void *ctx)
{
    (void)ctx;
    fflush(stdout);
    if (level >= GPM_LOG_INFO) {
        snprintf(prog.last, sizeof prog.last, "%s", summary_text(msg));
        if (prog.tty) {
            fprintf(stderr, "\r\033[K%.*s", 100, msg);
            prog.live = 1;
        }
        return;
    }
    if (level == GPM_LOG_WARN) {
        char key[160];
        warn_key(msg, key, sizeof key);
        for (int k = 0; k < prog.nkeys; k++)
            if (strcmp(prog.keys[k], key) == 0) {
                prog.repeats++;
                return;
            }
        if (prog.nkeys < MAX_WARN_KEYS) snprintf(prog.keys[prog.nkeys++], sizeof prog.keys[0], "%s", key);
    }
    clear_live();
    const char *name = command_name();
    size_t n = strlen(name);
    if (strncmp(msg, name, n) == 0 && msg[n] == ':' && msg[n + 1] == ' ') msg += n + 2;
    fprintf(stderr, "gpmgm %s: %s\n", name, msg);
}

void gpm_cli_progress_begin(void) { prog.on = 1; }

void gpm_cli_stage_done(const char *label)
{
    if (!prog.on || gpm_log_get_level() != GPM_LOG_INFO) {
        size_t n = label ? strlen(label) : 0;
        while (n && (label[n - 1] == ' ' || label[n - 1] == ':')) n--;
        if (n) gpm_log(GPM_LOG_INFO, "%s: %.*s", command_name(), (int)n, label);
        return;
    }
    clear_live();
    fprintf(stderr, "gpmgm %s: %s%s\n", command_name(), label ? label : "", prog.last);
    if (prog.repeats)
        fprintf(stderr, "gpmgm %s: (%d more warning%s like the above for the same clips; -v shows them)\n", command_name(),
                prog.repeats, prog.repeats == 1 ? "" : "s");
    prog.last[0] = '\0';
    prog.repeats = 0;
}

void gpm_cli_apply(const gpm_common_opts_t *o)
{
    gpm_log_set_level(o->verbosity <= 0 ? GPM_LOG_ERROR : o->verbosity == 1 ? GPM_LOG_INFO : GPM_LOG_DEBUG);
    if (prog.on && o->verbosity == 1) {
        prog.tty = isatty(fileno(stderr));
        gpm_log_set_sink(progress_sink, NULL);
    }
    openblas_set_num_threads(o->threads);
}

/* "gpmgm CMD: message" on stderr, after anything stdout still holds, without its line's end */
static void say(const char *cmd, const char *fmt, va_list ap) GPM_FORMAT(2, 0);
static void say(const char *cmd, const char *fmt, va_list ap)
{
    fflush(stdout);
    fprintf(stderr, "gpmgm %s: ", cmd);
    vfprintf(stderr, fmt, ap);
}

void gpm_cli_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    say(cmd, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

int gpm_cli_fail(const char *cmd, int status)
{
    const char *msg = gpm_last_error();
    size_t n = strlen(cmd);
    /* a stage's own "graph: ..." under "gpmgm graph: " would say it twice */
    if (strncmp(msg, cmd, n) == 0 && msg[n] == ':' && msg[n + 1] == ' ') msg += n + 2;
    gpm_cli_error(cmd, "%s", *msg ? msg : "failed");
    return status == GPM_EUSAGE ? GPM_EXIT_USAGE : GPM_EXIT_DATA;
}

int gpm_cli_fail_data(const char *cmd, int status)
{
    return gpm_cli_fail(cmd, status == GPM_EUSAGE ? GPM_EDATA : status);
}

int gpm_cli_bad_option(const char *cmd, char **argv)
{
    const char *arg = optind > 0 ? argv[optind - 1] : "?";
    if (optopt && strchr(arg, optopt) && arg[1] != '-')
        return gpm_cli_usage(cmd, "option -%c is unknown or lacks its value", optopt);
    return gpm_cli_usage(cmd, "option '%s' is unknown or lacks its value", arg);
}

int gpm_cli_usage(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    say(cmd, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n(see 'gpmgm help %s')\n", cmd);
    return GPM_EXIT_USAGE;
}

/* dir is a folder we may create files in: 0, else a reason in why. */
static int writable_dir(const char *dir, const char **why)
{
    struct stat sb;
    if (stat(dir, &sb) != 0) *why = strerror(errno);
    else if (!S_ISDIR(sb.st_mode)) *why = "not a folder";
    else if (access(dir, W_OK | X_OK) != 0) *why = strerror(errno);
    else return 0;
    return -1;
}

int gpm_cli_check_out_file(const char *cmd, const char *what, const char *path, int create)
{
    if (!path || strcmp(path, "-") == 0) return 0;
    char dir[4096];
    const char *slash = strrchr(path, '/'), *why;
    size_t n = slash ? (size_t)(slash - path) : 0;
    if (n >= sizeof dir) return gpm_cli_usage(cmd, "%s %s: path too long", what, path);
    if (!slash) snprintf(dir, sizeof dir, ".");
    else if (n == 0) snprintf(dir, sizeof dir, "/");
    else snprintf(dir, sizeof dir, "%.*s", (int)n, path);
    struct stat sb;
    if (create && stat(dir, &sb) != 0 && errno == ENOENT) return gpm_cli_check_out_dir(cmd, what, dir);
    if (writable_dir(dir, &why) < 0)
        return gpm_cli_usage(cmd, "%s %s: cannot write into the folder '%s': %s", what, path, dir, why);
    return 0;
}

int gpm_cli_check_out_dir(const char *cmd, const char *what, const char *dir)
{
    char d[4096];
    const char *why;
    struct stat sb;
    if ((size_t)snprintf(d, sizeof d, "%s", dir) >= sizeof d) return gpm_cli_usage(cmd, "%s %s: path too long", what, dir);
    /* the nearest part of the path that exists must be a folder we can write into */
    for (;;) {
        if (stat(d, &sb) == 0 || errno != ENOENT) break;
        char *slash = strrchr(d, '/');
        while (slash && slash > d && slash[1] == '\0') { /* "a/b/" */
            *slash = '\0';
            slash = strrchr(d, '/');
        }
        if (!slash) {
            snprintf(d, sizeof d, ".");
            break;
        }
        if (slash == d) slash[1] = '\0';
        else *slash = '\0';
    }
    if (writable_dir(d, &why) < 0)
        return gpm_cli_usage(cmd, "%s %s: cannot create or write the folder ('%s': %s)", what, dir, d, why);
    return 0;
}

static char command_line[4096];

void gpm_cli_set_command_line(int argc, char **argv)
{
    size_t o = 0;
    command_line[0] = '\0';
    for (int i = 0; i < argc && o + 2 < sizeof command_line; i++) {
        int n = snprintf(command_line + o, sizeof command_line - o, "%s%s", i ? " " : "", argv[i]);
        if (n < 0) break;
        o += (size_t)n;
    }
    if (o >= sizeof command_line) command_line[sizeof command_line - 1] = '\0';
}

const char *gpm_cli_command_line(void) { return command_line; }

int gpm_cli_time_opt(const char *cmd, const char *name, const char *arg, long lo, long hi, double max_seconds,
                     int *frames, double *seconds)
{
    size_t n = strlen(arg);
    char buf[64];
    if (n > 0 && n < sizeof buf && (arg[n - 1] == 's' || arg[n - 1] == 'f')) {
        memcpy(buf, arg, n - 1);
        buf[n - 1] = '\0';
    } else if (n < sizeof buf) {
        memcpy(buf, arg, n + 1);
    } else {
        buf[0] = '\0';
    }
    if (n > 1 && arg[n - 1] == 's') {
        double v;
        if (gpm_cli_parse_double(buf, &v) == 0 && v >= 0 && v <= max_seconds) {
            *seconds = v;
            return 0;
        }
    } else if (buf[0] && buf[strspn(buf, "-0123456789")] == '\0') {
        long v;
        if (gpm_cli_parse_long(buf, lo, hi, &v) == 0) {
            *frames = (int)v;
            *seconds = -1;
            return 0;
        }
        gpm_cli_usage(cmd, "--%s expects an integer in [%ld, %ld] (frames, or seconds: 1.0s), found '%s'", name, lo, hi, arg);
        return -1;
    }
    gpm_cli_usage(cmd, "--%s expects frames or seconds (e.g. 30, 30f or 1.0s), found '%s'", name, arg);
    return -1;
}

int gpm_cli_time_frames(double seconds, double frame_time, int lo, int *frames)
{
    if (seconds < 0) return 0;
    if (!(frame_time > 0)) return -1;
    long f = lround(seconds / frame_time);
    *frames = f < lo ? lo : (int)f;
    return 0;
}

/* The subcommand, for messages: the second word of the command line. */
static const char *command_name(void)
{
    static char name[32];
    const char *p = strchr(command_line, ' ');
    size_t n = p ? strcspn(p + 1, " ") : 0;
    snprintf(name, sizeof name, "%.*s", (int)n, p ? p + 1 : "");
    return name;
}
