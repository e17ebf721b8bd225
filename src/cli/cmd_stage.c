/* cmd_stage.c: the pipeline subcommands: one per stage (endpoints .. refit, export), `build` (all
 * stages in memory) and the clip form of `fit`. They share ONE option parser over
 * gpm_pipeline_opts_t, so an option means the same in every command and one flag list (the make
 * fragment's GPMGM_FLAGS) can be handed to all of them; each command's help lists the options its
 * stages use, with defaults from gpm_pipeline_opts_init. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "constrain.h"
#include "commands.h"
#include "fileio.h"
#include "mocap_opts.h"
#include "model.h"
#include "pipeline.h"
#include "textscan.h"
#include "version.h"

typedef int (*stage_fn)(gpm_model_t *m, const gpm_pipeline_opts_t *o);

/* One bit per stage, in pipeline order; an option's `used` mask says which stages read it. */
enum {
    U_FIT = 1 << 0, U_ENDPOINTS = 1 << 1, U_CONSTRAIN = 1 << 2, U_INTERPOLATE = 1 << 3,
    U_PROJECT = 1 << 4, U_GRAPH = 1 << 5, U_PRUNE = 1 << 6, U_REFIT = 1 << 7, U_EXPORT = 1 << 8,
    U_BUILD = 1 << 9, /* build-only settings */
    U_ALL = (1 << 10) - 1
};
#define NSTAGES 9

typedef struct {
    const char *name;  /* command and stage name */
    unsigned bit;
    stage_fn fn;       /* model -> model stages; NULL for fit and export */
    const char *what;  /* one paragraph for --help */
} stage_t;

static const stage_t stages[NSTAGES] = {
    {"fit", U_FIT, NULL,
     "Fit one GPDM to all clips together, grouped by action (pipeline/fit.c)."},
    {"endpoints", U_ENDPOINTS, gpm_stage_endpoints,
     "Find transition end points: local minima of the latent position + velocity distance of\n"
     "eq. (1) over frame pairs of different actions."},
    {"constrain", U_CONSTRAIN, gpm_stage_constrain,
     "Refit the GPDM with a topological prior pulling each end-point pair together."},
    {"interpolate", U_INTERPOLATE, gpm_stage_interpolate,
     "Blend candidate transition segments around each end-point pair (S frames either side)."},
    {"project", U_PROJECT, gpm_stage_project,
     "Map the candidate poses to latent points with the inverse mapping f_O^-1."},
    {"graph", U_GRAPH, gpm_stage_graph,
     "Build the latent motion graph of eq. (2) and search the cheapest paths between sample poses\n"
     "of different actions."},
    {"prune", U_PRUNE, gpm_stage_prune,
     "Keep the N^p cheapest paths per ordered action pair, and only the interpolated candidates\n"
     "they run through (renumbering the paths' nodes)."},
    {"refit", U_REFIT, gpm_stage_refit,
     "Recompute the mappings f_O and f_D with the kept transition points added (sample X fixed)."},
    {"export", U_EXPORT, NULL,
     "Write one BVH per kept path into DIR (named FROM-TO-K.bvh) and, last, the index file\n"
     "(the make target); then remove the clips DIR's earlier index listed and this one does not."},
};

/* ---- the shared option table ----------------------------------------------------------------- */

#define GPM_STR_(x) #x
#define GPM_STR(x) GPM_STR_(x)

enum {
    O_METHOD = 3001, O_FPS, O_ITERS, O_BALANCED, O_MINSEP, O_MAXPP, O_MAXCELLS, O_CITERS, O_CWEIGHT, O_CSTART,
    O_SAMPLES, O_INTERP, O_KNN, O_RADIUS, O_WD, O_WA, O_WL, O_MAXJ, O_NP, O_DISTINCT, O_KEEPCAND, O_LEADIN,
    O_LEADOUT, O_MAXCAND, O_NOFOOTFIX, O_FEET, O_WACC, O_MINACT, O_OUTUNIT, O_GRAPHK, O_DECODE, O_CKPT,
    O_CKPT_EVERY, O_RESUME, O_OBJECTIVE, O_APPROX, O_INDUCING, O_LOOPS, O_HOEVERY, O_HOPAT,
    /* structural options, accepted only where they make sense */
    O_ACTION = 3101, O_ACTIONS, O_INDEX, O_DIR = 'd'
};

typedef struct {
    const char *name;
    int has_arg;
    int id;
    const char *arg;   /* metavariable, NULL for a flag */
    unsigned used;
    const char *help;
} popt_t;

static const popt_t popts[] = {
    {"method", required_argument, O_METHOD, "M", U_GRAPH | U_BUILD,
     "gpdm (build stops after fit), tgpdm-mg (baseline: observation-space\n"
     "                            motion graph) or gpmgm (latent motion graph)"},
    {"fps", required_argument, O_FPS, "F", U_FIT, "resample clips to F frames/s before fitting; 0 keeps their rate"},
    {"iters", required_argument, O_ITERS, "N", U_FIT, "optimiser iterations"},
    {"balanced", no_argument, O_BALANCED, NULL, U_FIT, "lambda = D/q (balanced GPDM)"},
    {"approx", required_argument, O_APPROX, "A", U_FIT,
     "f_O, f_D GPs: dense, dtc, fitc, vfe; auto: dense up to " GPM_STR(GPM_APPROX_AUTO_MAX_DENSE) " frames"},
    {"inducing", required_argument, O_INDUCING, "M", U_FIT, "inducing points of a sparse fit (dtc, fitc, vfe)"},
    {"holdout-every", required_argument, O_HOEVERY, "K", U_FIT,
     "check the held-out (leave-one-out) errors every K iterations, stop when\n"
     "                            they stop improving, keep the best point; 0 = off (fits\n"
     "                            without --checkpoint-every)"},
    {"holdout-patience", required_argument, O_HOPAT, "N", U_FIT, "held-out checks without improvement before the stop"},
    {"checkpoint-every", required_argument, O_CKPT_EVERY, "K", U_FIT,
     "restart L-BFGS every K iterations, 0 = never; --checkpoint needs K >= 1"},
    {"checkpoint", required_argument, O_CKPT, "FILE", U_FIT, "save the fit's state there at every restart"},
    {"resume", required_argument, O_RESUME, "FILE", U_FIT, "continue a killed fit from its checkpoint"},
    {"objective", required_argument, O_OBJECTIVE, "O", U_FIT | U_CONSTRAIN,
     "fixed (hyperparameters held, only X fitted) or reference (the\n"
     "                            reference GPDM's MAP, every hyperparameter learnt)"},
    {"min-separation", required_argument, O_MINSEP, "N", U_ENDPOINTS,
     "end points closer than N frames (or seconds: 0.3s) in both clips collapse"},
    {"max-per-pair", required_argument, O_MAXPP, "K", U_ENDPOINTS, "end points kept per ordered action pair; 0 = all"},
    {"max-cells", required_argument, O_MAXCELLS, "N", U_ENDPOINTS, "cap on one sequence pair's cost grid"},
    {"loops", no_argument, O_LOOPS, NULL, U_ENDPOINTS,
     "also loops: paths from each clip back into itself, 2S+1 or more frames\n"
     "                            earlier, no constraint pairs (for gpmgm compose)"},
    {"constrain-iters", required_argument, O_CITERS, "N", U_CONSTRAIN, "iterations of the constrained refit"},
    {"constrain-weight", required_argument, O_CWEIGHT, "W", U_CONSTRAIN,
     "pull on the end-point pairs; 0 = the default; auto = the smallest\n"
     "                            of 1e2 .. 3e5 meeting the criterion (README), else the default"},
    {"constrain-start", required_argument, O_CSTART, "S", U_CONSTRAIN,
     "start from the fit (fit) or from Isomap holding the pairs (isomap)"},
    {"samples", required_argument, O_SAMPLES, "N", U_INTERPOLATE | U_PROJECT | U_GRAPH,
     "-S N: sample frames (or seconds: 1s) before and after each end point"},
    {"interp", required_argument, O_INTERP, "I", U_INTERPOLATE, "pose blending: slerp or expmap"},
    {"max-candidates", required_argument, O_MAXCAND, "N", U_INTERPOLATE,
     "cap on candidate segments (the nearest to each end point kept); bounds the graph"},
    {"k-nearest", required_argument, O_KNN, "N", U_GRAPH, "graph neighbours per latent point; 0 = use --radius"},
    {"radius", required_argument, O_RADIUS, "R", U_GRAPH, "neighbourhood radius when --k-nearest is 0"},
    {"w-length", required_argument, O_WD, "W", U_GRAPH, "weight of the segment-length term of eq. (2)"},
    {"w-angle", required_argument, O_WA, "W", U_GRAPH, "weight of the turning-angle term"},
    {"w-variance", required_argument, O_WL, "W", U_GRAPH, "weight of the GP-variance term"},
    {"max-junctions", required_argument, O_MAXJ, "N", U_GRAPH, "cap on the graph's junctions"},
    {"graph", required_argument, O_GRAPHK, "G", U_GRAPH,
     "gpmgm: candidate (a path runs along one candidate) or free (the paper's:\n"
     "                            any nearby latent points join)"},
    {"w-accel", required_argument, O_WACC, "W", U_GRAPH,
     "gpmgm: weight of the path's largest joint acceleration (over the sources'\n"
     "                            p99) beside eq. (2)'s mean junction cost"},
    {"min-action", required_argument, O_MINACT, "T", U_ENDPOINTS | U_INTERPOLATE | U_GRAPH,
     "no transition within T of a clip end (0.5s, 15f; a third of a clip\n"
     "                            shorter than 3 T), so that both actions are on screen"},
    {"paths-per-pair", required_argument, O_NP, "N", U_PRUNE, "N^p: paths kept per ordered action pair"},
    {"distinct-ends", no_argument, O_DISTINCT, NULL, U_PRUNE,
     "a kept path may not share its start or end with a cheaper one"},
    {"keep-candidates", no_argument, O_KEEPCAND, NULL, U_PRUNE,
     "also keep the candidates no kept path runs through (to plot them all)"},
    {"lead-in", required_argument, O_LEADIN, "T", U_EXPORT,
     "source action shown before each transition: 1s, 0.5s, 30f (a bare number: frames)"},
    {"lead-out", required_argument, O_LEADOUT, "T", U_EXPORT, "target action shown after each transition (as --lead-in)"},
    {"decode", required_argument, O_DECODE, "D", U_EXPORT,
     "poses (the path nodes' stored poses) or fo (f_O's mean at the path's\n"
     "                            latent points: the model's own motion)"},
    {"no-foot-fix", no_argument, O_NOFOOTFIX, NULL, U_EXPORT,
     "export the clips as decoded, without holding planted feet\n"
     "                            (foot cleanup: contacts from the motion, two-link leg IK)"},
    {"feet", required_argument, O_FEET, "J", U_EXPORT,
     "foot joints ANKLE[+TOE],ANKLE[+TOE]; default: found by name (foot, ankle; toe, ball)"},
    {"out-unit", required_argument, O_OUTUNIT, "U", U_EXPORT,
     "length unit of the written clips: " GPM_UNIT_CHOICES},
};
#define NPOPTS (sizeof popts / sizeof popts[0])

/* Names of the choice options' values, indexed by their enums. */
static const char *const method_names[] = {"gpdm", "tgpdm-mg", "gpmgm"};
static const char *const interp_names[] = {"slerp", "expmap"};
static const char *const cstart_names[] = {"fit", "isomap"};
static const char *const graph_names[] = {"candidate", "free"};
static const char *const decode_names[] = {"poses", "fo"};
static const char *const objective_names[] = {"reference", "fixed"};
#define NCHOICES(a) ((int)(sizeof(a) / sizeof(a)[0]))

static const char *method_name(gpm_method_t m) { return method_names[m]; }

/* The default of option id, as text, from the real defaults struct. */
static void default_text(int id, const gpm_pipeline_opts_t *d, char *buf, size_t n)
{
    switch (id) {
    case O_METHOD: snprintf(buf, n, "%s", method_name(d->method)); break;
    case O_FPS: snprintf(buf, n, "%g", d->fps); break;
    case O_ITERS: snprintf(buf, n, "%d", d->iters); break;
    case O_BALANCED: snprintf(buf, n, "%s", d->balanced ? "on" : "off"); break;
    case O_OBJECTIVE: snprintf(buf, n, "%s", objective_names[d->objective]); break;
    case O_MINSEP: snprintf(buf, n, "%d", d->endpoints.min_separation); break;
    case O_MAXPP: snprintf(buf, n, "%d", d->endpoints.max_per_pair); break;
    case O_MAXCELLS: snprintf(buf, n, "%zu", d->endpoints.max_cells); break;
    case O_CITERS: snprintf(buf, n, "%d", d->constrain_iters); break;
    case O_CWEIGHT:
        if (d->constrain_weight == GPM_CONSTRAIN_WEIGHT_AUTO) snprintf(buf, n, "auto");
        else snprintf(buf, n, "%g", d->constrain_weight > 0 ? d->constrain_weight : GPM_CONSTRAIN_WEIGHT_DEFAULT);
        break;
    case O_CSTART: snprintf(buf, n, "%s", cstart_names[d->constrain_start]); break;
    case O_SAMPLES: snprintf(buf, n, "%d", d->S); break;
    case O_INTERP: snprintf(buf, n, "%s", interp_names[d->interp]); break;
    case O_MAXCAND: snprintf(buf, n, "%d", d->max_candidates); break;
    case O_CKPT_EVERY: snprintf(buf, n, "%d", d->checkpoint_every); break;
    case O_HOEVERY: snprintf(buf, n, "%d", d->holdout_every); break;
    case O_HOPAT: snprintf(buf, n, "%d", d->holdout_patience); break;
    case O_APPROX: snprintf(buf, n, "%s", gpm_approx_name(d->approx)); break;
    case O_INDUCING: snprintf(buf, n, "%d", d->inducing); break;
    case O_CKPT: snprintf(buf, n, "%s", d->checkpoint ? d->checkpoint : "none"); break;
    case O_RESUME: snprintf(buf, n, "%s", d->resume ? d->resume : "none"); break;
    case O_KNN: snprintf(buf, n, "%d", d->graph.k_nearest); break;
    case O_RADIUS: snprintf(buf, n, "%g", d->graph.radius); break;
    case O_WD: snprintf(buf, n, "%g", d->graph.w_d); break;
    case O_WA: snprintf(buf, n, "%g", d->graph.w_a); break;
    case O_WL: snprintf(buf, n, "%g", d->graph.w_l); break;
    case O_MAXJ: snprintf(buf, n, "%zu", d->graph.max_junctions); break;
    case O_NP: snprintf(buf, n, "%d", d->prune.per_pair); break;
    case O_DISTINCT: snprintf(buf, n, "%s", d->prune.distinct_ends ? "on" : "off"); break;
    case O_KEEPCAND: snprintf(buf, n, "%s", d->prune.keep_candidates ? "on" : "off"); break;
    case O_LOOPS: snprintf(buf, n, "%s", d->loops ? "on" : "off"); break;
    case O_LEADIN:
        if (d->lead_in_s >= 0) snprintf(buf, n, "%gs", d->lead_in_s);
        else snprintf(buf, n, "%df", d->lead_in);
        break;
    case O_LEADOUT:
        if (d->lead_out_s >= 0) snprintf(buf, n, "%gs", d->lead_out_s);
        else snprintf(buf, n, "%df", d->lead_out);
        break;
    case O_WACC: snprintf(buf, n, "%g", d->w_accel); break;
    case O_GRAPHK: snprintf(buf, n, "%s", graph_names[d->graph_free]); break;
    case O_DECODE: snprintf(buf, n, "%s", decode_names[d->decode_fo]); break;
    case O_MINACT:
        if (d->min_action_frames >= 0) snprintf(buf, n, "%df", d->min_action_frames);
        else snprintf(buf, n, "%gs", d->min_action_s);
        break;
    case O_NOFOOTFIX: snprintf(buf, n, "%s", d->foot_fix ? "feet held" : "off"); break;
    case O_FEET: snprintf(buf, n, "%s", d->feet ? d->feet : "by name"); break;
    case O_OUTUNIT:
        if (d->out_unit_m > 0) snprintf(buf, n, "%g", d->out_unit_m);
        else snprintf(buf, n, "m for ASF/AMC input, the input's own for BVH");
        break;
    default: snprintf(buf, n, "?"); break;
    }
}

static int int_opt(const char *cmd, const char *name, const char *arg, long lo, long hi, int *out)
{
    return gpm_cli_int_opt(cmd, name, arg, lo, hi, out) < 0 ? -1 : 1;
}

static int size_opt(const char *cmd, const char *name, const char *arg, size_t *out)
{
    long v;
    if (gpm_cli_parse_long(arg, 1, 2147483647L, &v) < 0) {
        gpm_cli_usage(cmd, "--%s expects a positive integer, found '%s'", name, arg);
        return -1;
    }
    *out = (size_t)v;
    return 1;
}

static int dbl_opt(const char *cmd, const char *name, const char *arg, double *out)
{
    double v;
    if (gpm_cli_parse_double(arg, &v) < 0 || v < 0) {
        gpm_cli_usage(cmd, "--%s expects a number >= 0, found '%s'", name, arg);
        return -1;
    }
    *out = v;
    return 1;
}

/* One of n names; the usage message lists them ("a, b or c"). */
static int choice_opt(const char *cmd, const char *name, const char *arg, const char *const *names, int n, int *out)
{
    char list[256] = "";
    for (int i = 0; i < n; i++) {
        if (strcmp(arg, names[i]) == 0) {
            *out = i;
            return 1;
        }
        size_t l = strlen(list);
        snprintf(list + l, sizeof list - l, "%s%s", i == 0 ? "" : i == n - 1 ? " or " : ", ", names[i]);
    }
    gpm_cli_usage(cmd, "--%s expects %s, found '%s'", name, list, arg);
    return -1;
}

/* Frame counts given in seconds ("1.5s"), converted once the frame rate is known (-1 = given in
 * frames). */
typedef struct {
    double S, min_separation, lead_in, lead_out;
} time_secs_t;

/* A frame count or a duration in seconds into *secs (-1 = given in frames), by the CLI's one parser. */
static int frames_opt(const char *cmd, const char *name, const char *arg, long lo, long hi, int *out, double *secs)
{
    return gpm_cli_time_opt(cmd, name, arg, lo, hi, 1e6, out, secs) < 0 ? -1 : 1;
}

/* The frame counts given in seconds, at the model's frame rate (rows frame_time apart). */
static int resolve_secs(const time_secs_t *ts, double frame_time, gpm_pipeline_opts_t *o)
{
    const double *sec[4] = {&ts->S, &ts->min_separation, &ts->lead_in, &ts->lead_out};
    int *fr[4] = {&o->S, &o->endpoints.min_separation, &o->lead_in, &o->lead_out};
    for (int k = 0; k < 4; k++)
        if (gpm_cli_time_frames(*sec[k], frame_time, k == 0 ? 1 : 0, fr[k]) < 0)
            return gpm_error(GPM_EDATA, "a time in seconds needs the model's frame rate, which it does not record");
    return 0;
}

/* 1 handled, 0 not a pipeline option, -1 bad value (usage message printed). */
static int pipeline_opt(const char *cmd, int c, const char *arg, gpm_pipeline_opts_t *o, time_secs_t *ts)
{
    switch (c) {
    case O_METHOD: {
        int v, r = choice_opt(cmd, "method", arg, method_names, NCHOICES(method_names), &v);
        if (r > 0) o->method = (gpm_method_t)v;
        return r;
    }
    case O_FPS:
        if (gpm_cli_parse_double(arg, &o->fps) < 0 || o->fps < 0 || o->fps > 1000) {
            gpm_cli_usage(cmd, "--fps expects a frame rate in [0, 1000], found '%s'", arg);
            return -1;
        }
        return 1;
    case O_ITERS: return int_opt(cmd, "iters", arg, 0, 100000000L, &o->iters);
    case O_BALANCED: o->balanced = 1; return 1;
    case O_OBJECTIVE: {
        int v, r = choice_opt(cmd, "objective", arg, objective_names, NCHOICES(objective_names), &v);
        if (r > 0) o->objective = (gpm_gpdm_objective_t)v;
        return r;
    }
    case O_MINSEP: return frames_opt(cmd, "min-separation", arg, 0, 1000000L, &o->endpoints.min_separation, &ts->min_separation);
    case O_MAXPP: return int_opt(cmd, "max-per-pair", arg, 0, 1000000L, &o->endpoints.max_per_pair);
    case O_MAXCELLS: return size_opt(cmd, "max-cells", arg, &o->endpoints.max_cells);
    case O_CITERS: return int_opt(cmd, "constrain-iters", arg, 0, 100000000L, &o->constrain_iters);
    case O_CWEIGHT:
        if (strcmp(arg, "auto") == 0) {
            o->constrain_weight = GPM_CONSTRAIN_WEIGHT_AUTO;
            return 1;
        }
        return dbl_opt(cmd, "constrain-weight", arg, &o->constrain_weight);
    case O_SAMPLES: return frames_opt(cmd, "samples", arg, 1, 10000, &o->S, &ts->S);
    case O_CSTART: {
        int v, r = choice_opt(cmd, "constrain-start", arg, cstart_names, NCHOICES(cstart_names), &v);
        if (r > 0) o->constrain_start = (gpm_cstart_t)v;
        return r;
    }
    case O_INTERP: {
        int v, r = choice_opt(cmd, "interp", arg, interp_names, NCHOICES(interp_names), &v);
        if (r > 0) o->interp = (gpm_interp_t)v;
        return r;
    }
    case O_MAXCAND: return int_opt(cmd, "max-candidates", arg, 1, 100000000L, &o->max_candidates);
    case O_CKPT_EVERY: return int_opt(cmd, "checkpoint-every", arg, 0, 100000000L, &o->checkpoint_every);
    case O_HOEVERY: return int_opt(cmd, "holdout-every", arg, 0, 100000000L, &o->holdout_every);
    case O_HOPAT: return int_opt(cmd, "holdout-patience", arg, 1, 100000000L, &o->holdout_patience);
    case O_APPROX: {
        const char *names[GPM_APPROX_AUTO + 1];
        for (int i = 0; i <= GPM_APPROX_AUTO; i++) names[i] = gpm_approx_name(i);
        return choice_opt(cmd, "approx", arg, names, GPM_APPROX_AUTO + 1, &o->approx);
    }
    case O_INDUCING: return int_opt(cmd, "inducing", arg, 1, 1000000L, &o->inducing);
    case O_CKPT: o->checkpoint = arg; return 1;
    case O_RESUME: o->resume = arg; return 1;
    case O_KNN: return int_opt(cmd, "k-nearest", arg, 0, 100000, &o->graph.k_nearest);
    case O_RADIUS: return dbl_opt(cmd, "radius", arg, &o->graph.radius);
    case O_WD: return dbl_opt(cmd, "w-length", arg, &o->graph.w_d);
    case O_WA: return dbl_opt(cmd, "w-angle", arg, &o->graph.w_a);
    case O_WL: return dbl_opt(cmd, "w-variance", arg, &o->graph.w_l);
    case O_MAXJ: return size_opt(cmd, "max-junctions", arg, &o->graph.max_junctions);
    case O_NP: return int_opt(cmd, "paths-per-pair", arg, 1, 1000000L, &o->prune.per_pair);
    case O_DISTINCT: o->prune.distinct_ends = 1; return 1;
    case O_KEEPCAND: o->prune.keep_candidates = 1; return 1;
    case O_LOOPS: o->loops = 1; return 1;
    case O_LEADIN: return gpm_cli_time_opt(cmd, "lead-in", arg, 0, 1000000L, 1e6 / 30, &o->lead_in, &o->lead_in_s) < 0 ? -1 : 1;
    case O_LEADOUT: return gpm_cli_time_opt(cmd, "lead-out", arg, 0, 1000000L, 1e6 / 30, &o->lead_out, &o->lead_out_s) < 0 ? -1 : 1;
    case O_NOFOOTFIX: o->foot_fix = 0; return 1;
    case O_WACC: return dbl_opt(cmd, "w-accel", arg, &o->w_accel);
    case O_GRAPHK: return choice_opt(cmd, "graph", arg, graph_names, NCHOICES(graph_names), &o->graph_free);
    case O_DECODE: return choice_opt(cmd, "decode", arg, decode_names, NCHOICES(decode_names), &o->decode_fo);
    case O_MINACT: {
        int fr = -1;
        double sec = -1;
        if (gpm_cli_time_opt(cmd, "min-action", arg, 0, 1000000L, 1e6 / 30, &fr, &sec) < 0) return -1;
        if (sec >= 0) {
            o->min_action_s = sec;
            o->min_action_frames = -1;
        } else {
            o->min_action_frames = fr;
        }
        return 1;
    }
    case O_FEET: o->feet = arg; return 1;
    case O_OUTUNIT:
        if (gpm_cli_parse_unit(arg, &o->out_unit_m) < 0) {
            gpm_cli_usage(cmd, "--out-unit expects " GPM_UNIT_CHOICES ", found '%s'", arg);
            return -1;
        }
        return 1;
    default: return 0;
    }
}

/* ---- the commands ------------------------------------------------------------------------------ */

enum { K_MODEL, K_EXPORT, K_BUILD, K_FIT };

typedef struct {
    const char *name;
    int kind;
    unsigned used;       /* stages whose options the help lists */
    const char *synopsis;
} command_t;

static const command_t cmd_fit = {"fit", K_FIT, U_FIT,
                                  "gpmgm fit (--action LABEL CLIP... [--action ...] | --actions FILE) [options] -o MODEL.xml"};
static const command_t cmd_build = {"build", K_BUILD, U_ALL,
                                    "gpmgm build (--action LABEL CLIP... [--action ...] | --actions FILE) [options]\n"
                                    "                   -o MODEL.xml [-d DIR [--index FILE]]"};
static const command_t cmd_export = {"export", K_EXPORT, U_EXPORT, "gpmgm export IN.xml -d DIR [-o INDEX.tsv] [options]"};

int gpm_cli_need_stage(const char *path, const gpm_model_t *m, int need, int or_later, const char *cmd)
{
    int at = (int)m->stage;
    if (at == need || (or_later && at > need)) return 0;
    const char *name = gpm_model_stage_name(at);
    if (at < need)
        return gpm_error(GPM_EDATA, "%s: the model is at stage %s; run `gpmgm %s` on it first (%s takes the output of `gpmgm %s`)",
                         path, name, stages[at + 1].name, cmd, stages[need].name);
    return gpm_error(GPM_EDATA, "%s: the model is at stage %s, past what %s takes (the output of `gpmgm %s`)", path, name,
                     cmd, stages[need].name);
}

static const stage_t *stage_named(const char *name)
{
    for (int i = 0; i < NSTAGES; i++)
        if (strcmp(stages[i].name, name) == 0) return &stages[i];
    return NULL;
}

static const char clip_help[] =
    "Clips:\n"
    "      --action LABEL CLIP...  the clips that follow (PATH[:FIRST-LAST], BVH or ASF/AMC,\n"
    "                            .gz ok) show action LABEL; repeat for each action\n"
    "      --actions FILE        the same from a file: one 'LABEL PATH[:FIRST-LAST]' a line,\n"
    "                            '#' comments, blank lines ignored, paths relative to FILE's folder\n";

static void print_options(FILE *fp, unsigned used, int grouped)
{
    gpm_pipeline_opts_t d;
    gpm_pipeline_opts_init(&d);
    for (int s = 0; s <= NSTAGES; s++) {
        unsigned bit = s < NSTAGES ? stages[s].bit : U_BUILD;
        int shown = 0;
        for (size_t i = 0; i < NPOPTS; i++) {
            const popt_t *p = &popts[i];
            char def[64], left[64];
            /* each option once: under the first stage of this command that uses it */
            unsigned mine = p->used & used;
            if (!mine || (mine & (unsigned)-(int)mine) != bit) continue;
            if (grouped && !shown++) fprintf(fp, "  %s:\n", s < NSTAGES ? stages[s].name : "build");
            default_text(p->id, &d, def, sizeof def);
            if (p->id == O_SAMPLES)
                snprintf(left, sizeof left, "-S, --samples N");
            else
                snprintf(left, sizeof left, "    --%s%s%s", p->name, p->arg ? " " : "", p->arg ? p->arg : "");
            const char *h = p->id == O_SAMPLES ? p->help + 6 : p->help;
            fprintf(fp, "  %-24s  %s [%s]\n", left, h, def);
        }
    }
}

static void usage(FILE *fp, const command_t *c, const stage_t *st)
{
    gpm_mocap_opts_t md;
    fprintf(fp, "Usage: %s\n\n", c->synopsis);
    if (c->kind == K_BUILD)
        fputs("Run the whole pipeline in memory: fit, endpoints, constrain, interpolate, project, graph,\n"
              "prune, refit (--method gpdm stops after fit), then save the model; with -d DIR also\n"
              "export the transition clips and DIR/index.tsv. Progress per stage on stderr; with -v a\n"
              "final line with real and CPU time and peak RSS.\n",
              fp);
    else if (c->kind == K_FIT)
        fputs("Fit one GPDM to all clips together, grouped by action, and save a stage-fit model\n"
              "(the clip form of `gpmgm fit`; see pipeline.h).\n",
              fp);
    else {
        fputs(st->what, fp);
        if (c->kind == K_MODEL)
            fputs("\nReads a model at the previous stage, saves it raised to this one ('-' = stdin/stdout).\n", fp);
        else
            fputs("\n-o defaults to DIR/index.tsv.\n", fp);
    }
    if (c->kind == K_BUILD || c->kind == K_FIT) {
        fputc('\n', fp);
        fputs(clip_help, fp);
        gpm_mocap_opts_init(&md);
        gpm_mocap_opts_help(fp, &md);
    }
    if (c->kind == K_BUILD)
        fprintf(fp, "\nPipeline options, by the stage that reads them (every stage command accepts them all):\n");
    else
        fprintf(fp, "\nPipeline options used here (every pipeline option is accepted by every stage command,\n"
                    "so one flag list can serve all; see 'gpmgm help build' for the full list):\n");
    print_options(fp, c->used, c->kind == K_BUILD);
    if (c->kind == K_EXPORT || c->kind == K_BUILD)
        fputs("\n  -d, --dir DIR             folder for the transition BVHs (created if missing)\n", fp);
    if (c->kind == K_BUILD)
        fputs("      --index FILE          index file of the export [DIR/index.tsv]\n", fp);
    fputs("\nCommon options:\n", fp);
    fputs(c->kind == K_BUILD || c->kind == K_FIT ? GPM_COMMON_HELP_CLIPS : GPM_COMMON_HELP, fp);
}

void gpm_cmd_fit_clips_help(FILE *fp)
{
    gpm_mocap_opts_t md;
    fputs(clip_help, fp);
    gpm_mocap_opts_init(&md);
    gpm_mocap_opts_help(fp, &md);
    fputs("\nClip form options (the pipeline's fit stage):\n", fp);
    print_options(fp, U_FIT, 0);
}

/* ---- parsed arguments ---------------------------------------------------------------------------- */

typedef struct {
    gpm_common_opts_t co;
    gpm_pipeline_opts_t po;
    gpm_mocap_opts_t mo;
    const char *input;      /* model stages: IN.xml */
    const char *dir;        /* -d */
    const char *index;      /* --index */
    gpm_fit_clip_t *clips;  /* action and spec owned (strdup) */
    int nclips, cap;
    int have_action;        /* an --action was seen (clips follow it) */
    const char *actions_file;
    time_secs_t secs;       /* frame counts given in seconds */
} args_t;

static void args_free(args_t *a)
{
    for (int i = 0; i < a->nclips; i++) {
        free((char *)a->clips[i].action);
        free((char *)a->clips[i].spec);
    }
    free(a->clips);
    a->clips = NULL;
    a->nclips = a->cap = 0;
}

/* Append a clip (both strings copied; spec is dir/spec when dir is given and spec is relative). */
static int add_clip(args_t *a, const char *action, const char *spec, size_t speclen, const char *dir)
{
    if (a->nclips == a->cap) {
        int ncap = a->cap ? 2 * a->cap : 8;
        gpm_fit_clip_t *p = gpm_realloc(a->clips, (size_t)ncap, sizeof *p);
        if (!p) return GPM_ENOMEM;
        a->clips = p;
        a->cap = ncap;
    }
    size_t dl = (dir && spec[0] != '/') ? strlen(dir) + 1 : 0;
    char *s = gpm_malloc(dl + speclen + 1, 1), *act = gpm_strdup(action);
    if (!s || !act) {
        free(s);
        free(act);
        return GPM_ENOMEM;
    }
    if (dl) {
        memcpy(s, dir, dl - 1);
        s[dl - 1] = '/';
    }
    memcpy(s + dl, spec, speclen);
    s[dl + speclen] = '\0';
    a->clips[a->nclips].action = act;
    a->clips[a->nclips].spec = s;
    a->nclips++;
    return 0;
}

static int label_ok(const char *s, size_t n)
{
    if (n == 0 || n > 64) return 0;
    for (size_t i = 0; i < n; i++)
        if (!(s[i] == '-' || s[i] == '_' || s[i] == '.' || (s[i] >= '0' && s[i] <= '9') ||
              (s[i] >= 'a' && s[i] <= 'z') || (s[i] >= 'A' && s[i] <= 'Z')))
            return 0;
    return 1;
}

/* Check a clip spec's range and that its file can be opened; errors name where the spec came from
 * (sc for an actions file, NULL for the command line). A clip with a range is read here, so a
 * range past its end is refused before any work (a usage error on the command line, data in an
 * actions file). */
static int check_spec(const gpm_scan_t *sc, const char *spec, const gpm_mocap_opts_t *mo)
{
    char path[4096];
    long first, last;
    struct stat st;
    if (gpm_clipspec_parse(spec, path, sizeof path, &first, &last) < 0) {
        if (sc) return gpm_scan_error(sc, "expected PATH[:FIRST-LAST], found '%s' (%s)", spec, gpm_last_error());
        return gpm_error(GPM_EUSAGE, "clip '%s': %s", spec, gpm_last_error());
    }
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) {
        if (sc) return gpm_scan_error(sc, "cannot open clip '%s': %s", path, stat(path, &st) != 0 ? strerror(errno) : "not a regular file");
        return gpm_error(GPM_EIO, "cannot open clip '%s': %s", path, stat(path, &st) != 0 ? strerror(errno) : "not a regular file");
    }
    if (first > 1 || last > 0) {
        gpm_clip_t *c = NULL;
        int rc = gpm_mocap_read(spec, mo, &c);
        gpm_clip_destroy(c);
        if (rc < 0) {
            char msg[1024];
            snprintf(msg, sizeof msg, "%s", gpm_last_error());
            if (sc) return gpm_scan_error(sc, "clip '%s': %s", spec, msg);
            return gpm_error(rc, "clip '%s': %s", spec, msg);
        }
    }
    return 0;
}

/* Read an actions file: one `label path[:first-last]` a line, '#' comments, paths relative to the
 * file's folder. Errors read "file:line: ...". */
static int read_actions(args_t *a, const char *file)
{
    char *buf = NULL, *dir = NULL;
    size_t len;
    int rc, n0 = a->nclips;
    gpm_scan_t sc;
    if ((rc = gpm_file_slurp(file, &buf, &len)) < 0) return rc;
    const char *slash = strrchr(file, '/');
    if (slash && strcmp(file, "-") != 0) {
        size_t dl = (size_t)(slash - file);
        if (!(dir = gpm_malloc(dl + 2, 1))) {
            free(buf);
            return GPM_ENOMEM;
        }
        memcpy(dir, file, dl ? dl : 1); /* "/x.txt" -> "/" */
        dir[dl ? dl : 1] = '\0';
        if (strcmp(dir, "/") == 0) dir[0] = '\0'; /* joined as "" + "/" + spec */
    }
    gpm_scan_init(&sc, file, buf, len);
    while (!gpm_scan_eof(&sc)) {
        const char *lab, *spec, *extra;
        size_t ll, sl, el;
        gpm_scan_blank(&sc);
        if (gpm_scan_at_eol(&sc) || *sc.p == '#') {
            gpm_scan_skip_line(&sc);
            continue;
        }
        char q[40];
        if (!gpm_scan_token(&sc, &lab, &ll)) break;
        if (!label_ok(lab, ll)) {
            rc = gpm_scan_error(&sc, "expected an action label (letters, digits, - _ .), found %s",
                                gpm_tok_quote(lab, ll, q, sizeof q));
            goto fail;
        }
        if (!gpm_scan_token(&sc, &spec, &sl) || spec[0] == '#') {
            rc = gpm_scan_error(&sc, "expected 'LABEL PATH[:FIRST-LAST]', found only the label %s",
                                gpm_tok_quote(lab, ll, q, sizeof q));
            goto fail;
        }
        if (gpm_scan_token(&sc, &extra, &el) && extra[0] != '#') {
            rc = gpm_scan_error(&sc, "expected 'LABEL PATH[:FIRST-LAST]', found an extra field %s (paths with blanks are not supported)",
                                gpm_tok_quote(extra, el, q, sizeof q));
            goto fail;
        }
        char label[72];
        memcpy(label, lab, ll);
        label[ll] = '\0';
        if ((rc = add_clip(a, label, spec, sl, dir)) < 0) goto fail;
        if ((rc = check_spec(&sc, a->clips[a->nclips - 1].spec, &a->mo)) < 0) goto fail;
        gpm_scan_skip_line(&sc);
    }
    if (a->nclips == n0) {
        rc = gpm_error(GPM_EDATA, "%s: expected at least one 'LABEL PATH[:FIRST-LAST]' line, found none", file);
        goto fail;
    }
    free(buf);
    free(dir);
    return 0;
fail:
    free(buf);
    free(dir);
    return rc;
}

/* Every option the pipeline commands take: the table's, the common ones, the clip readers'. */
#define SHORTOPTS "-d:S:" GPM_COMMON_SHORTOPTS
static const struct option *pipeline_longopts(void)
{
    static struct option longopts[NPOPTS + 24];
    static const struct option fixed[] = {
        GPM_COMMON_LONGOPTS, GPM_MOCAP_LONGOPTS,
        {"action", required_argument, NULL, O_ACTION}, {"actions", required_argument, NULL, O_ACTIONS},
        {"dir", required_argument, NULL, O_DIR}, {"index", required_argument, NULL, O_INDEX},
        {NULL, 0, NULL, 0}};
    size_t n = 0;
    for (size_t i = 0; i < NPOPTS; i++)
        longopts[n++] = (struct option){popts[i].name, popts[i].has_arg, NULL, popts[i].id};
    for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++) longopts[n++] = fixed[i];
    return longopts;
}

/* The stages an option's result depends on (its mask), for `gpmgm stage-flags`: a pipeline
 * option its table mask; the clip readers' options fit; --threads, --seed and --no-provenance
 * every stage (they change output files); verbosity, caps and outputs none. */
static unsigned option_stages(int id)
{
    for (size_t i = 0; i < NPOPTS; i++)
        if (popts[i].id == id) return popts[i].used;
    switch (id) {
    case 'S': return U_INTERPOLATE | U_PROJECT | U_GRAPH;
    case 1001: case 1002: case 1003: return U_ALL;
    case 2001: case 2002: case 2003: case 2004: case O_ACTION: case O_ACTIONS: return U_FIT;
    case 1: return U_ALL; /* a positional: keep it, whatever it is */
    default: return 0;
    }
}

/* `gpmgm stage-flags STAGE FLAG...`: print "flags:" and the FLAGs (as given) that STAGE reads,
 * so the make fragment reruns a stage only when a flag it reads changed. */
int gpm_cmd_stage_flags(int argc, char **argv)
{
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        fputs("Usage: gpmgm stage-flags STAGE [FLAG...]\n\n"
              "Print 'flags:' and the FLAGs that stage STAGE (fit .. export) reads, as given (the make\n"
              "fragment's stage targets depend on them; see the stage option table in 'gpmgm help build').\n",
              argc < 2 ? stderr : stdout);
        return argc < 2 ? GPM_EXIT_USAGE : GPM_EXIT_OK;
    }
    const stage_t *st = stage_named(argv[1]);
    if (!st) return gpm_cli_usage("stage-flags", "unknown stage '%s'", argv[1]);
    const struct option *longopts = pipeline_longopts();
    int opt;
    optind = 1;
    fputs("flags:", stdout);
    for (int before = 1; (opt = getopt_long(argc - 1, argv + 1, SHORTOPTS, longopts, NULL)) != -1; before = optind) {
        if (opt == '?') return gpm_cli_bad_option("stage-flags", argv + 1);
        if (!(option_stages(opt) & st->bit)) continue;
        for (int k = before; k < optind; k++) printf(" %s", argv[1 + k]);
    }
    fputc('\n', stdout);
    return GPM_EXIT_OK;
}

/* Parse argv for command c. Returns -1 to go on, else the exit code to return (help, usage). */
static int parse_args(const command_t *c, const stage_t *st, int argc, char **argv, args_t *a)
{
    const struct option *longopts = pipeline_longopts();
    const char *cmd = c->name;
    const char *action = NULL;
    int clips_ok = c->kind == K_BUILD || c->kind == K_FIT;
    int opt, r, since = 0; /* clips since the last --action */
    memset(a, 0, sizeof *a);
    a->secs = (time_secs_t){-1, -1, -1, -1};
    gpm_common_opts_init(&a->co);
    gpm_pipeline_opts_init(&a->po);
    gpm_mocap_opts_init(&a->mo);
    optind = 1;
    /* Leading '-': positionals come back in order as option 1, so clips stay with their --action. */
    while ((opt = getopt_long(argc, argv, SHORTOPTS, longopts, NULL)) != -1) {
        if ((r = gpm_cli_common_opt(cmd, opt, optarg, &a->co)) > 0) continue;
        if (r < 0) return GPM_EXIT_USAGE;
        if ((r = pipeline_opt(cmd, opt == 'S' ? O_SAMPLES : opt, optarg, &a->po, &a->secs)) > 0) continue;
        if (r < 0) return GPM_EXIT_USAGE;
        if ((r = gpm_mocap_opt(cmd, opt, optarg, &a->mo)) > 0) continue;
        if (r < 0) return GPM_EXIT_USAGE;
        switch (opt) {
        case 'h': usage(stdout, c, st); return GPM_EXIT_OK;
        case 1:
            if (clips_ok) {
                if (!action) return gpm_cli_usage(cmd, "clip '%s' comes before any --action LABEL", optarg);
                if (add_clip(a, action, optarg, strlen(optarg), NULL) < 0) return gpm_cli_fail(cmd, GPM_ENOMEM);
                since++;
            } else {
                if (a->input) return gpm_cli_usage(cmd, "one input model expected, found a second: '%s'", optarg);
                a->input = optarg;
            }
            break;
        case O_ACTION:
            if (!clips_ok) return gpm_cli_usage(cmd, "--action belongs to fit and build");
            if (!label_ok(optarg, strlen(optarg)))
                return gpm_cli_usage(cmd, "--action expects a label (letters, digits, - _ .), found '%s'", optarg);
            if (action && since == 0) return gpm_cli_usage(cmd, "--action %s has no clips", action);
            action = optarg;
            since = 0;
            a->have_action = 1;
            break;
        case O_ACTIONS:
            if (!clips_ok) return gpm_cli_usage(cmd, "--actions belongs to fit and build");
            if (a->actions_file) return gpm_cli_usage(cmd, "--actions given twice");
            a->actions_file = optarg;
            break;
        case O_DIR:
            if (c->kind != K_EXPORT && c->kind != K_BUILD) return gpm_cli_usage(cmd, "-d belongs to export and build");
            a->dir = optarg;
            break;
        case O_INDEX:
            if (c->kind != K_BUILD) return gpm_cli_usage(cmd, "--index belongs to build (export takes -o)");
            a->index = optarg;
            break;
        default: return gpm_cli_bad_option(cmd, argv);
        }
    }
    for (; optind < argc; optind++) { /* after "--" */
        if (clips_ok || a->input) return gpm_cli_usage(cmd, "unexpected argument '%s'", argv[optind]);
        a->input = argv[optind];
    }
    if (action && since == 0)
        return gpm_cli_usage(cmd, "--action %s has no clips", action);
    if (clips_ok) {
        if (a->have_action && a->actions_file) return gpm_cli_usage(cmd, "--action and --actions exclude each other");
        if (!a->have_action && !a->actions_file) return gpm_cli_usage(cmd, "clips are required: --action LABEL CLIP... or --actions FILE");
    } else if (!a->input) {
        return gpm_cli_usage(cmd, "an input model is required (IN.xml)");
    }
    if (c->kind == K_EXPORT) {
        if (!a->dir) return gpm_cli_usage(cmd, "-d DIR is required");
    } else if (!a->co.out) {
        return gpm_cli_usage(cmd, "-o MODEL.xml is required");
    }
    if (a->index && !a->dir) return gpm_cli_usage(cmd, "--index needs -d DIR");
    if (c->kind == K_BUILD && a->dir && a->po.method == GPM_METHOD_GPDM)
        return gpm_cli_usage(cmd, "-d: --method gpdm has no transitions to export");
    a->po.seed = a->co.seed;
    gpm_cli_progress_begin();
    if (gpm_pipeline_opts_check(&a->po) < 0) return gpm_cli_usage(cmd, "%s", gpm_last_error());
    /* outputs first: they are cheap to check, and a run that cannot save its result is wasted */
    /* (export's -o is its index, which may go into the -d folder it creates) */
    if (a->co.out && (r = gpm_cli_check_out_file(cmd, "-o", a->co.out, c->kind == K_EXPORT)) != 0) return r;
    if (a->dir && (r = gpm_cli_check_out_dir(cmd, "-d", a->dir)) != 0) return r;
    if (a->index && (r = gpm_cli_check_out_file(cmd, "--index", a->index, 1)) != 0) return r;
    for (int i = 0; i < a->nclips; i++)
        if ((r = check_spec(NULL, a->clips[i].spec, &a->mo)) < 0) return gpm_cli_fail(cmd, r);
    if (a->actions_file) {
        int rc = read_actions(a, a->actions_file);
        if (rc < 0) return gpm_cli_fail(cmd, rc == GPM_EUSAGE ? GPM_EDATA : rc);
    }
    if (c->kind == K_BUILD && a->po.method != GPM_METHOD_GPDM) {
        int k = 1;
        while (k < a->nclips && strcmp(a->clips[k].action, a->clips[0].action) == 0) k++;
        if (k == a->nclips)
            return gpm_cli_usage(cmd, "only one action (%s): transitions need two or more (--method gpdm fits one)",
                                 a->clips[0].action);
    }
    gpm_cli_apply(&a->co);
    return -1;
}


/* Provenance of a model this run wrote from clips: the command line and version, or none. */
static int set_provenance(gpm_model_t *m, const gpm_common_opts_t *co, int fresh)
{
    if (co->no_provenance) {
        free(m->fit.command);
        free(m->fit.tool_version);
        m->fit.command = m->fit.tool_version = NULL;
        return 0;
    }
    if (!fresh) return 0;
    char *cmdline = gpm_strdup(gpm_cli_command_line()), *ver = gpm_strdup(GPM_VERSION);
    if (!cmdline || !ver) {
        free(cmdline);
        free(ver);
        return GPM_ENOMEM;
    }
    free(m->fit.command);
    free(m->fit.tool_version);
    m->fit.command = cmdline;
    m->fit.tool_version = ver;
    return 0;
}

static int run_fit(const args_t *a, gpm_model_t **m)
{
    int rc = gpm_stage_fit(a->clips, a->nclips, &a->mo, &a->po, m);
    if (rc < 0) return rc;
    if ((rc = set_provenance(*m, &a->co, 1)) < 0) gpm_model_destroy(m);
    return rc;
}

static int run_export(const gpm_model_t *m, const gpm_pipeline_opts_t *o, const char *dir, const char *index)
{
    /* the stage creates the folder itself, after checking the model, so a refused model leaves
     * nothing behind */
    char buf[4096];
    if (!index) {
        if ((size_t)snprintf(buf, sizeof buf, "%s/index.tsv", dir) >= sizeof buf)
            return gpm_error(GPM_EUSAGE, "folder name too long: '%s'", dir);
        index = buf;
    }
    return gpm_stage_export(m, o, dir, index);
}

/* endpoints .. refit: model in, stage, model out. */
static int stage_command(const char *name, int argc, char **argv)
{
    const stage_t *st = stage_named(name);
    command_t c = {name, K_MODEL, st->bit, NULL};
    char syn[128];
    snprintf(syn, sizeof syn, "gpmgm %s IN.xml [options] -o OUT.xml", name);
    c.synopsis = syn;
    args_t a;
    int rc = parse_args(&c, st, argc, argv, &a);
    if (rc >= 0) {
        args_free(&a);
        return rc;
    }
    gpm_model_t *m = NULL;
    double t0 = gpm_wall_seconds();
    if ((rc = gpm_model_load(a.input, &m)) < 0) goto fail;
    if ((rc = gpm_cli_need_stage(a.input, m, (int)(st - stages) - 1, 0, name)) < 0) goto fail;
    if ((rc = resolve_secs(&a.secs, m->layout.frame_time, &a.po)) < 0) goto fail;
    if ((rc = st->fn(m, &a.po)) < 0) goto fail;
    if ((rc = set_provenance(m, &a.co, 0)) < 0) goto fail;
    if ((rc = gpm_model_save(a.co.out, m)) < 0) goto fail;
    gpm_log(GPM_LOG_DEBUG, "%s: %.3f s, peak RSS %.1f MB", name, gpm_wall_seconds() - t0, gpm_peak_rss() / 1048576.0);
    {
        char label[512];
        snprintf(label, sizeof label, "%s in %.3f s: ", a.co.out, gpm_wall_seconds() - t0);
        gpm_cli_stage_done(label);
    }
    gpm_model_destroy(&m);
    args_free(&a);
    return GPM_EXIT_OK;
fail:
    gpm_model_destroy(&m);
    args_free(&a);
    return gpm_cli_fail_data(name, rc);
}

int gpm_cmd_endpoints(int argc, char **argv) { return stage_command("endpoints", argc, argv); }
int gpm_cmd_constrain(int argc, char **argv) { return stage_command("constrain", argc, argv); }
int gpm_cmd_interpolate(int argc, char **argv) { return stage_command("interpolate", argc, argv); }
int gpm_cmd_project(int argc, char **argv) { return stage_command("project", argc, argv); }
int gpm_cmd_graph(int argc, char **argv) { return stage_command("graph", argc, argv); }
int gpm_cmd_prune(int argc, char **argv) { return stage_command("prune", argc, argv); }
int gpm_cmd_refit(int argc, char **argv) { return stage_command("refit", argc, argv); }

int gpm_cmd_export(int argc, char **argv)
{
    args_t a;
    const stage_t *st = stage_named("export");
    int rc = parse_args(&cmd_export, st, argc, argv, &a);
    if (rc >= 0) {
        args_free(&a);
        return rc;
    }
    gpm_model_t *m = NULL;
    if ((rc = gpm_model_load(a.input, &m)) < 0 || (rc = gpm_cli_need_stage(a.input, m, GPM_STAGE_REFIT, 0, "export")) < 0 ||
        (rc = resolve_secs(&a.secs, m->layout.frame_time, &a.po)) < 0 ||
        (rc = run_export(m, &a.po, a.dir, a.co.out)) < 0) {
        gpm_model_destroy(&m);
        args_free(&a);
        return gpm_cli_fail_data("export", rc);
    }
    gpm_model_destroy(&m);
    args_free(&a);
    gpm_cli_stage_done("");
    return GPM_EXIT_OK;
}

int gpm_cmd_fit_clips(int argc, char **argv)
{
    args_t a;
    gpm_model_t *m = NULL;
    int rc = parse_args(&cmd_fit, &stages[0], argc, argv, &a);
    if (rc >= 0) {
        args_free(&a);
        return rc;
    }
    if ((rc = run_fit(&a, &m)) < 0 || (rc = gpm_model_save(a.co.out, m)) < 0) {
        gpm_model_destroy(&m);
        args_free(&a);
        return gpm_cli_fail_data("fit", rc);
    }
    gpm_model_destroy(&m);
    args_free(&a);
    {
        char label[512];
        snprintf(label, sizeof label, "%s: ", a.co.out);
        gpm_cli_stage_done(label);
    }
    return GPM_EXIT_OK;
}

int gpm_cmd_build(int argc, char **argv)
{
    args_t a;
    gpm_model_t *m = NULL;
    int rc = parse_args(&cmd_build, NULL, argc, argv, &a);
    if (rc >= 0) {
        args_free(&a);
        return rc;
    }
    int last = a.po.method == GPM_METHOD_GPDM ? 0 : a.dir ? NSTAGES - 1 : NSTAGES - 2;
    double w0 = gpm_wall_seconds(), c0 = gpm_cpu_seconds();
    for (int i = 0; i <= last; i++) {
        const stage_t *st = &stages[i];
        double t = gpm_wall_seconds();
        if (i == 0) {
            if ((rc = run_fit(&a, &m)) == 0) rc = resolve_secs(&a.secs, m->layout.frame_time, &a.po);
        }
        else if (st->fn) rc = st->fn(m, &a.po);
        else {
            /* export: the model is saved first so the index (the make target) is written last */
            if ((rc = gpm_model_save(a.co.out, m)) < 0) goto fail;
            rc = run_export(m, &a.po, a.dir, a.index);
        }
        if (rc < 0) {
            size_t n = strlen(st->name);
            const char *msg = gpm_last_error();
            if (!(strncmp(msg, st->name, n) == 0 && msg[n] == ':')) gpm_error_wrap(rc, "%s", st->name);
            goto fail;
        }
        char label[96];
        snprintf(label, sizeof label, "%-11s done in %.3f s (%.3f s elapsed): ", st->name, gpm_wall_seconds() - t,
                 gpm_wall_seconds() - w0);
        gpm_cli_stage_done(label);
    }
    if (last != NSTAGES - 1 && (rc = gpm_model_save(a.co.out, m)) < 0) goto fail;
    if (a.co.verbosity >= 2)
        gpm_log(GPM_LOG_INFO, "build: %s, %d clips, stage %s: real %.3f s, CPU %.3f s, peak RSS %.1f MB",
                method_name(a.po.method), a.nclips, gpm_model_stage_name((int)m->stage), gpm_wall_seconds() - w0,
                gpm_cpu_seconds() - c0, gpm_peak_rss() / 1048576.0);
    gpm_model_destroy(&m);
    args_free(&a);
    return GPM_EXIT_OK;
fail:
    gpm_model_destroy(&m);
    args_free(&a);
    return gpm_cli_fail_data("build", rc);
}
