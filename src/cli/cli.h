/* cli.h: what every subcommand shares: the command table entry, error reporting in the
 * `gpmgm CMD: message` form with exit codes make understands, and the common options. */
#ifndef GPM_CLI_H
#define GPM_CLI_H

#include <getopt.h>
#include <stdio.h>
#include "model.h"
#include "util.h"

/* Exit codes: 0 ok, 1 data or runtime error, 2 usage error. */
enum { GPM_EXIT_OK = 0, GPM_EXIT_DATA = 1, GPM_EXIT_USAGE = 2 };

typedef int (*gpm_cmd_f)(int argc, char **argv);

typedef struct {
    const char *name;
    gpm_cmd_f run;
    const char *summary;
    const char *group;
} gpm_cmd_t;

/* Options every subcommand that writes output accepts, parsed by gpm_cli_common_opt. */
typedef struct {
    const char *out;       /* -o FILE */
    int verbosity;         /* -v raises, -q lowers; default 1 (progress) */
    int threads;           /* --threads N (BLAS); default 1 for reproducible output */
    unsigned long seed;    /* --seed N; default 1 */
    int no_provenance;     /* --no-provenance */
} gpm_common_opts_t;

#define GPM_COMMON_LONGOPTS \
    {"output", required_argument, NULL, 'o'}, \
    {"verbose", no_argument, NULL, 'v'}, \
    {"quiet", no_argument, NULL, 'q'}, \
    {"threads", required_argument, NULL, 1001}, \
    {"seed", required_argument, NULL, 1002}, \
    {"no-provenance", no_argument, NULL, 1003}, \
    {"max-memory", required_argument, NULL, 1004}, \
    {"max-input", required_argument, NULL, 1005}, \
    {"help", no_argument, NULL, 'h'}

#define GPM_COMMON_SHORTOPTS "o:vqh"

#define GPM_COMMON_HELP GPM_COMMON_HELP_HEAD GPM_MAX_INPUT_HELP "  -h, --help          this help\n"
/* for commands whose clip options (gpm_mocap_opts_help) list --max-input already */
#define GPM_COMMON_HELP_CLIPS GPM_COMMON_HELP_HEAD "  -h, --help          this help\n"
#define GPM_MAX_INPUT_HELP "      --max-input MB  refuse input files larger than this, after gunzip [2048]\n"
#define GPM_COMMON_HELP_HEAD \
    "  -o, --output FILE   write the result to FILE (atomically: temp file, then rename)\n" \
    "  -v, --verbose       more progress on stderr; -q, --quiet: errors only\n" \
    "      --threads N     BLAS threads [1]; results are byte-identical for a fixed N\n" \
    "      --seed N        random seed [1]\n" \
    "      --no-provenance omit the command line and version from output files\n" \
    "      --max-memory GB refuse fits whose N x N matrices need more [16]\n"

void gpm_common_opts_init(gpm_common_opts_t *o);
/* Handle a getopt_long result that is a common option. Returns 1 if handled, 0 if not common,
 * -1 on a bad value (message printed). */
int gpm_cli_common_opt(const char *cmd, int c, const char *arg, gpm_common_opts_t *o);
/* Apply verbosity and the BLAS thread count. */
void gpm_cli_apply(const gpm_common_opts_t *o);

/* Progress of the pipeline commands: after gpm_cli_progress_begin (and gpm_cli_apply) at the
 * default verbosity, the stages' progress lines are held back, a live line on a terminal (the
 * latest of them, the optimiser's ETA included), and gpm_cli_stage_done prints ONE line per stage:
 * "gpmgm CMD: LABEL<the stage's last progress line>". Warnings are printed at once, each kind
 * once per sequence (a repeat for the same clip is counted, and the count said at the stage's
 * end). With -v every line is printed as it comes; with -q none. */
void gpm_cli_progress_begin(void);
/* The stage's line: "gpmgm CMD: LABEL SUMMARY" held back (-v: LABEL alone, at once, as the
 * summary was printed when it came). */
void gpm_cli_stage_done(const char *label);

/* Print "gpmgm CMD: message" to stderr (stdout flushed first). */
void gpm_cli_error(const char *cmd, const char *fmt, ...) GPM_FORMAT(2, 3);
/* Report the library's last error and map a gpm status to an exit code. */
int gpm_cli_fail(const char *cmd, int status);
/* The same once the arguments were checked: whatever the library refuses now (a model at the
 * wrong stage, say) is bad data, exit 1, never 2. */
int gpm_cli_fail_data(const char *cmd, int status);
/* Usage error: message, a hint to run --help, exit code 2. */
int gpm_cli_usage(const char *cmd, const char *fmt, ...) GPM_FORMAT(2, 3);

/* getopt's '?' as one usage message naming the option ("unknown option '--x'", or a value
 * missing); main turns getopt's own messages off. Returns GPM_EXIT_USAGE. */
int gpm_cli_bad_option(const char *cmd, char **argv);

/* --max-input MB: set the input size cap (formats/fileio.h). 0 ok, -1 bad value (usage printed). */
int gpm_cli_max_input(const char *cmd, const char *arg);

/* A length unit: m, cm, mm, inch or a number of metres per unit, into *metres. 0 ok, -1 bad. */
int gpm_cli_parse_unit(const char *s, double *metres);
#define GPM_UNIT_CHOICES "m, cm, mm, inch or metres per unit"

/* Strict integer / double option parsing (whole string, finite, in range). 0 ok, -1 bad. */
int gpm_cli_parse_long(const char *s, long lo, long hi, long *out);
int gpm_cli_parse_double(const char *s, double *out);
/* --NAME taking an integer in [lo, hi] into *out. 0 ok, -1 bad (usage printed, naming the range). */
int gpm_cli_int_opt(const char *cmd, const char *name, const char *arg, long lo, long hi, int *out);

/* --NAME taking a duration, the one parser of every time flag: "0.5s" (seconds in [0, max_seconds]:
 * *seconds set, *frames untouched) or "30f" / "30" (frames in [lo, hi], a bare number as before:
 * *frames set, *seconds = -1). 0 ok, -1 bad (usage printed, naming the flag and the forms). */
int gpm_cli_time_opt(const char *cmd, const char *name, const char *arg, long lo, long hi, double max_seconds,
                     int *frames, double *seconds);
/* A time flag's seconds (gpm_cli_time_opt's *seconds; < 0: given in frames, nothing to do) as
 * frames at the model's frame_time, rounded, at least lo, into *frames. 0, or -1 (no message: the
 * caller names its flag) when frame_time is not positive (a model that does not record its rate). */
int gpm_cli_time_frames(double seconds, double frame_time, int lo, int *frames);
/* Up-front checks of outputs, so a long run does not fail at its end: the folder of file path
 * (what = the option naming it, "-o") exists and can be written ("-" passes; with create, a
 * folder the command will create passes too), or folder dir can be created (its nearest existing
 * ancestor is a writable folder). 0, or a usage message printed and GPM_EXIT_USAGE returned. */
int gpm_cli_check_out_file(const char *cmd, const char *what, const char *path, int create);
int gpm_cli_check_out_dir(const char *cmd, const char *what, const char *dir);

/* A loaded model (from path) at the stage command cmd takes (need, a gpm_stage_t; or_later: any
 * stage from need on)? 0, else GPM_EDATA with a message naming the file and the command to run
 * first. (cmd_stage.c, which holds the stage table.) */
int gpm_cli_need_stage(const char *path, const gpm_model_t *m, int need, int or_later, const char *cmd);

/* The command line as one string, for provenance (static storage, set by main). */
const char *gpm_cli_command_line(void);
void gpm_cli_set_command_line(int argc, char **argv);

#endif
