/* cmd_eval.c: `gpmgm eval MODEL`: quality figures of the kept transitions (pipeline/eval.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "bvh.h"
#include "cli.h"
#include "compose.h"
#include "commands.h"
#include "eval.h"
#include "fileio.h"
#include "model.h"
#include "tsv.h"

#define CMD "eval"

static void usage(FILE *fp)
{
    gpm_eval_opts_t d;
    gpm_eval_opts_init(&d);
    fprintf(fp,
            "Usage: gpmgm eval [options] MODEL [-d DIR] [--clip X.bvh ...]\n\n"
            "With -d DIR (the clips DIR/index.tsv lists) or --clip X.bvh (any clip made from MODEL's\n"
            "sources), every figure comes from the clips as written, in world joint positions:\n"
            "  contacts found in the motion (the same detector export uses), foot speed in contact\n"
            "    (median, p95, p95 over the sources' p95), floor penetration (mm below the sources' floor),\n"
            "  floor slides (a foot out of contact, within the contact band of its floor and faster than\n"
            "    a contact starts: the worst slide's distance, weighted by closeness to the floor, over\n"
            "    the sources' p95),\n"
            "  seam jumps (largest joint step at a seam over the sources' p99), smoothness and\n"
            "    plausibility over the clips' rotations, the transition's duration, the lead-in and\n"
            "    lead-out shown; one verdict per clip (ok, or the checks it fails) and a summary.\n"
            "Without them, the figures come from the model's kept paths:\n"
            "Quality figures for the kept transitions of MODEL (stage graph or later):\n"
            "  kinematic plausibility (paper Sec. 4.2): per joint a GP over its exp-map rotations in the\n"
            "    sample frames but every N-th (held out); score exp(-posterior variance); ratio of the\n"
            "    transition frames' mean score to the held-out frames', per joint, all, 3-dof, 1-dof;\n"
            "  smoothness: joint angular velocity / acceleration at the seams and inside the paths,\n"
            "    as a ratio to a percentile of the source clips' steps;\n"
            "  foot sliding: mean foot speed in contact near the seams / in the source clips;\n"
            "  path count and lengths.\n"
            "Prints one summary line, machine-readable: \"eval\" then TAB-separated key=value pairs;\n"
            "the per-joint and per-path tables (paths and ranks from 1) go to -o FILE, or with -v to\n"
            "stdout before it.\n\n"
            "Options:\n"
            "      --heldout-every N   hold out every N-th frame of each sequence [%d]\n"
            "      --noise V           GP noise variance [%g]\n"
            "      --smooth-pct P      source percentile the smoothness ratios refer to [%g]\n"
            "      --smooth-factor F   a seam ratio above F fails the path [%g]\n"
            "      --contact-height M  foot contact: metres above the clip's lowest foot height [%g]\n"
            "      --contact-pct P     foot contact: speed at most this percentile of the clip's [%g]\n"
            "      --seam-window N     steps either side of a seam counted for foot sliding [%d]\n"
            "  -d, --dir DIR           evaluate the clips DIR/index.tsv lists\n"
            "      --clip FILE         evaluate this BVH clip too (repeatable); a clip gpmgm compose made\n"
            "                          (FILE.tsv beside it) is judged at each of its seams\n"
            "      --feet J            foot joints ANKLE[+TOE],ANKLE[+TOE] [by name]\n"
            "      --foot-factor F     a clip fails when its p95 foot speed in contact is above F x the\n"
            "                          sources' p95 [%g]\n"
            "      --floor-mm MM       ... or a foot goes deeper than MM below the floor [%g]\n"
            "      --slide-factor F    ... or a foot slides along the floor more than F x the sources' [%g]\n"
            "      --min-action T      ... or shows less of either action (seconds; a third of a clip\n"
            "                          shorter than 3 T) [%gs]\n"
            "  -o, --output FILE       write the whole report to FILE (atomically)\n"
            "  -v, --verbose / -q, --quiet\n"
            "  -h, --help              this help\n",
            d.heldout_every, d.noise, d.smooth_pct, d.smooth_factor, d.contact_height, d.contact_pct,
            d.seam_window, d.foot_factor, d.floor_mm, d.slide_factor, d.min_action);
}

enum { O_HELD = 3100, O_NOISE, O_SPCT, O_SFAC, O_CH, O_CPCT, O_WIN, O_CLIP, O_FEET, O_FFAC, O_FLOOR, O_MINACT, O_SLIDE };

static int parse_pos(const char *name, const char *arg, double *out)
{
    if (gpm_cli_parse_double(arg, out) < 0 || !(*out > 0))
        return gpm_cli_usage(CMD, "--%s expects a positive number, found '%s'", name, arg);
    return 0;
}

/* A sequence index from the index: 0-based as export writes it, or 1-based, whichever names the
 * sequence whose action the row says. */
static int seq_of(const gpm_model_t *m, long v, const char *action)
{
    if (v >= 0 && v < m->nseq && (!action || strcmp(m->seq[v].action, action) == 0)) return (int)v;
    if (v >= 1 && v <= m->nseq && (!action || strcmp(m->seq[v - 1].action, action) == 0)) return (int)v - 1;
    return -1;
}

static int eval_clips(const char *model, const char *dir, char **extra, int nextra, const gpm_eval_opts_t *o,
                      const char *outpath, int verbosity)
{
    gpm_model_t *m = NULL;
    gpm_eval_t *e = NULL;
    gpm_str_t s = GPM_STR_INIT;
    char *path = NULL;
    gpm_tsv_t idx;
    gpm_eval_clip_t *clips = NULL;
    gpm_clip_t **loaded = NULL;
    char **names = NULL;
    gpm_compose_window_t **wins = NULL;
    int *nwin = NULL;
    int n = 0, cap = nextra + 1, r;
    memset(&idx, 0, sizeof idx);
    if ((r = gpm_model_load(model, &m)) < 0) goto fail;
    size_t plen = (dir ? strlen(dir) : 0) + 4096;
    if (!(path = malloc(plen))) {
        r = gpm_error(GPM_ENOMEM, "out of memory");
        goto fail;
    }
    if (dir) {
        snprintf(path, plen, "%s/index.tsv", dir);
        if ((r = gpm_tsv_load(path, &idx)) < 0) goto fail;
        cap += idx.nrows;
    }
    gpm_bvh_read_opts_t ro;
    gpm_bvh_read_opts_init(&ro);
    /* the unit is guessed from each clip (it may be written with --out-unit); eval converts */
    ro.up = m->skel ? m->skel->up : -1;
    /* a clip gpmgm compose made (its timing report X.tsv beside X.bvh) is judged at each seam */
    if (!(wins = calloc((size_t)nextra + 1, sizeof *wins)) || !(nwin = calloc((size_t)nextra + 1, sizeof *nwin))) {
        r = gpm_error(GPM_ENOMEM, "out of memory");
        goto fail;
    }
    for (int k = 0; k < nextra; k++) {
        size_t l = strlen(extra[k]);
        struct stat sb;
        if (l < 5 || strcmp(extra[k] + l - 4, ".bvh") != 0 || l + 1 > plen) continue;
        snprintf(path, plen, "%.*s.tsv", (int)(l - 4), extra[k]);
        if (stat(path, &sb) != 0) continue;
        gpm_clip_t *whole = NULL;
        if ((r = gpm_bvh_read(extra[k], &ro, &whole)) < 0) goto fail;
        r = gpm_compose_windows(m, whole, extra[k], path, &wins[k]);
        gpm_clip_destroy(whole);
        if (r < 0) goto fail;
        nwin[k] = r;
        cap += r;
    }
    clips = calloc((size_t)cap + 1, sizeof *clips);
    loaded = calloc((size_t)cap + 1, sizeof *loaded);
    names = calloc((size_t)cap + 1, sizeof *names);
    if (!clips || !loaded || !names) {
        r = gpm_error(GPM_ENOMEM, "out of memory");
        goto fail;
    }
    if (dir) {
        /* the index's columns eval reads, by header name (the other columns may change) */
        int kc = gpm_tsv_col(&idx, "clip"), kf = gpm_tsv_col(&idx, "from"), kt = gpm_tsv_col(&idx, "to");
        if (kc < 0) {
            r = gpm_error(GPM_EDATA, "%s:1: expected a header with a 'clip' column", idx.path);
            goto fail;
        }
        for (int row = 0; row < idx.nrows; row++, n++) {
            gpm_eval_clip_t *K = &clips[n];
            int sseq, tseq;
            const char *name = gpm_tsv_get(&idx, row, kc);
            if ((r = gpm_tsv_int(&idx, row, "source_seq", -1, &sseq)) < 0 ||
                (r = gpm_tsv_int(&idx, row, "target_seq", -1, &tseq)) < 0 ||
                (r = gpm_tsv_int(&idx, row, "lead_in", -1, &K->lead_in)) < 0 ||
                (r = gpm_tsv_int(&idx, row, "path_frames", -1, &K->path_frames)) < 0 ||
                (r = gpm_tsv_int(&idx, row, "lead_out", -1, &K->lead_out)) < 0)
                goto fail;
            snprintf(path, plen, "%s/%s", dir, name);
            if (!(names[n] = strdup(name))) {
                r = gpm_error(GPM_ENOMEM, "out of memory");
                goto fail;
            }
            if ((r = gpm_bvh_read(path, &ro, &loaded[n])) < 0) goto fail;
            K->name = names[n];
            K->clip = loaded[n];
            K->source_seq = seq_of(m, sseq, kf >= 0 ? gpm_tsv_get(&idx, row, kf) : NULL);
            K->target_seq = seq_of(m, tseq, kt >= 0 ? gpm_tsv_get(&idx, row, kt) : NULL);
        }
    }
    for (int k = 0; k < nextra; k++) {
        for (int w = 0; w < nwin[k]; w++, n++) {
            const gpm_compose_window_t *W = &wins[k][w];
            clips[n] = (gpm_eval_clip_t){W->name, W->clip, W->source_seq, W->target_seq, W->lead_in, W->path_frames,
                                         W->lead_out, W->no_lead};
        }
        if (nwin[k] > 0) continue;
        if ((r = gpm_bvh_read(extra[k], &ro, &loaded[n])) < 0) goto fail;
        clips[n] = (gpm_eval_clip_t){extra[k], loaded[n], -1, -1, -1, -1, -1, 0};
        n++;
    }
    if ((r = gpm_eval_clips(m, o, clips, n, &e)) < 0) goto fail;
    if ((r = gpm_eval_clips_report(e, &s)) < 0) goto fail;
    /* as the model form: the whole report (a verdict per clip) to -o FILE, or with -v to stdout;
     * its last line, the summary, on stdout */
    if (outpath || verbosity >= 2)
        if ((r = gpm_file_save(outpath ? outpath : "-", s.s, s.l)) < 0) goto fail;
    if (verbosity >= 1 && !(verbosity >= 2 && !outpath)) {
        const char *last = s.l > 1 ? s.s + s.l - 1 : s.s;
        while (last > s.s && last[-1] != '\n') last--;
        if ((r = gpm_file_save("-", last, (size_t)(s.s + s.l - last))) < 0) goto fail;
    }
    r = 0;
fail:
    for (int k = 0; k < nextra && wins; k++) gpm_compose_windows_free(wins[k], nwin ? nwin[k] : 0);
    free(wins);
    free(nwin);
    for (int k = 0; k < cap && loaded; k++) gpm_clip_destroy(loaded[k]);
    for (int k = 0; k < cap && names; k++) free(names[k]);
    free(loaded);
    free(names);
    free(clips);
    gpm_tsv_free(&idx);
    free(path);
    gpm_eval_destroy(e);
    gpm_model_destroy(&m);
    gpm_str_free(&s);
    return r < 0 ? gpm_cli_fail(CMD, r) : GPM_EXIT_OK;
}

int gpm_cmd_eval(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"heldout-every", required_argument, NULL, O_HELD}, {"noise", required_argument, NULL, O_NOISE},
        {"smooth-pct", required_argument, NULL, O_SPCT},    {"smooth-factor", required_argument, NULL, O_SFAC},
        {"contact-height", required_argument, NULL, O_CH},  {"contact-pct", required_argument, NULL, O_CPCT},
        {"seam-window", required_argument, NULL, O_WIN},    {"dir", required_argument, NULL, 'd'},
        {"clip", required_argument, NULL, O_CLIP},          {"feet", required_argument, NULL, O_FEET},
        {"foot-factor", required_argument, NULL, O_FFAC},   {"floor-mm", required_argument, NULL, O_FLOOR},
        {"min-action", required_argument, NULL, O_MINACT},  {"slide-factor", required_argument, NULL, O_SLIDE},
        GPM_COMMON_LONGOPTS,
        {NULL, 0, NULL, 0}};
    gpm_common_opts_t co;
    gpm_eval_opts_t o;
    int c, r, nextra = 0;
    const char *dir = NULL;
    char **extra = calloc((size_t)argc + 1, sizeof *extra);
    if (!extra) return gpm_cli_fail(CMD, GPM_ENOMEM);
    gpm_common_opts_init(&co);
    gpm_eval_opts_init(&o);
    optind = 1;
    while ((c = getopt_long(argc, argv, "d:" GPM_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        if ((r = gpm_cli_common_opt(CMD, c, optarg, &co)) > 0) continue;
        if (r < 0) goto usage_fail;
        switch (c) {
        case 'h': usage(stdout); free(extra); return GPM_EXIT_OK;
        case 'd': dir = optarg; break;
        case O_CLIP: extra[nextra++] = optarg; break;
        case O_FEET: o.feet = optarg; break;
        case O_FFAC: if (parse_pos("foot-factor", optarg, &o.foot_factor) < 0) goto usage_fail; break;
        case O_FLOOR: if (parse_pos("floor-mm", optarg, &o.floor_mm) < 0) goto usage_fail; break;
        case O_SLIDE: if (parse_pos("slide-factor", optarg, &o.slide_factor) < 0) goto usage_fail; break;
        case O_MINACT: {
            int fr = 0;
            double sec = -1;
            if (gpm_cli_time_opt(CMD, "min-action", optarg, 0, 1000000L, 1e6 / 30, &fr, &sec) < 0) goto usage_fail;
            if (sec < 0) {
                gpm_cli_usage(CMD, "--min-action takes seconds (0.5s): the clips' frame rate is the model's");
                goto usage_fail;
            }
            o.min_action = sec;
            break;
        }
        case O_HELD:
            if (gpm_cli_int_opt(CMD, "heldout-every", optarg, 2, 1000, &o.heldout_every) < 0) goto usage_fail;
            break;
        case O_WIN:
            if (gpm_cli_int_opt(CMD, "seam-window", optarg, 0, 1000, &o.seam_window) < 0) goto usage_fail;
            break;
        case O_NOISE: if (parse_pos("noise", optarg, &o.noise) < 0) goto usage_fail; break;
        case O_SPCT: if (parse_pos("smooth-pct", optarg, &o.smooth_pct) < 0) goto usage_fail; break;
        case O_SFAC: if (parse_pos("smooth-factor", optarg, &o.smooth_factor) < 0) goto usage_fail; break;
        case O_CH: if (parse_pos("contact-height", optarg, &o.contact_height) < 0) goto usage_fail; break;
        case O_CPCT: if (parse_pos("contact-pct", optarg, &o.contact_pct) < 0) goto usage_fail; break;
        default: free(extra); return gpm_cli_bad_option(CMD, argv);
        }
    }
    if (argc - optind != 1) {
        gpm_cli_usage(CMD, "expected one model file, found %d argument(s)", argc - optind);
        goto usage_fail;
    }
    if (gpm_eval_opts_check(&o) < 0) {
        gpm_cli_usage(CMD, "%s", gpm_last_error());
        goto usage_fail;
    }
    if (co.out && (r = gpm_cli_check_out_file(CMD, "-o", co.out, 0)) != 0) {
        free(extra);
        return r;
    }
    gpm_cli_apply(&co);
    if (dir || nextra) {
        r = eval_clips(argv[optind], dir, extra, nextra, &o, co.out, co.verbosity);
        free(extra);
        return r;
    }
    free(extra);

    gpm_model_t *m = NULL;
    gpm_eval_t *e = NULL;
    gpm_str_t s = GPM_STR_INIT;
    if ((r = gpm_model_load(argv[optind], &m)) < 0) goto fail;
    if ((r = gpm_cli_need_stage(argv[optind], m, GPM_STAGE_GRAPH, 1, CMD)) < 0) goto fail;
    if ((r = gpm_eval_run(m, &o, &e)) < 0) goto fail;
    /* one summary line on stdout; the per-joint and per-path tables go to -o FILE, or with -v to
     * stdout too */
    if (co.out || co.verbosity >= 2) {
        if ((r = gpm_eval_report(e, m, &s)) < 0) goto fail;
        if ((r = gpm_file_save(co.out ? co.out : "-", s.s, s.l)) < 0) goto fail;
    }
    if (co.verbosity >= 1 && !(co.verbosity >= 2 && !co.out)) {
        s.l = 0;
        if ((r = gpm_eval_line(e, &s)) < 0 || (r = gpm_file_save("-", s.s, s.l)) < 0) goto fail;
    }
    gpm_eval_destroy(e);
    gpm_model_destroy(&m);
    gpm_str_free(&s);
    return GPM_EXIT_OK;
fail:
    gpm_eval_destroy(e);
    gpm_model_destroy(&m);
    gpm_str_free(&s);
    return gpm_cli_fail_data(CMD, r);
usage_fail:
    free(extra);
    return GPM_EXIT_USAGE;
}
