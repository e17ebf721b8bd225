/* cmd_report.c: `gpmgm report MODEL -d CLIPS [--clip OUT.bvh]... -o report.html` (pipeline/report.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "fileio.h"
#include "model.h"
#include "report.h"

#define CMD "report"

static void usage(FILE *fp)
{
    fprintf(fp,
            "Usage: gpmgm report [options] MODEL [-d CLIPS] [--clip FILE.bvh]... -o REPORT.html\n\n"
            "One self-contained HTML page (no network, no external script or font) with, for every clip\n"
            "that CLIPS/index.tsv lists (gpmgm export), an animated stick figure (side and front view,\n"
            "play / pause / scrub, the lead-in, transition and lead-out on its timeline), gpmgm eval's\n"
            "verdict and figures; then each --clip (a clip made by gpmgm compose from MODEL) with its\n"
            "script's steps from the .tsv beside it; then the latent plot with the kept paths.\n"
            "MODEL is the refit stage's model. Open the page with #t=SECONDS to stop every preview there.\n\n"
            "Options:\n"
            "  -d, --clips DIR     the export folder (with index.tsv) [none]\n"
            "      --clip FILE     a composed clip to show (repeatable) [none]\n"
            "  -o, --output FILE   the page, written atomically (required)\n"
            "  -v, --verbose / -q, --quiet\n"
            "  -h, --help          this help\n");
}

enum { O_CLIP = 3300 };

int gpm_cmd_report(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"clips", required_argument, NULL, 'd'}, {"clip", required_argument, NULL, O_CLIP}, GPM_COMMON_LONGOPTS,
        {NULL, 0, NULL, 0}};
    gpm_common_opts_t co;
    const char *dir = NULL;
    const char **clips = NULL;
    int nclips = 0, c, r;
    gpm_common_opts_init(&co);
    optind = 1;
    if (!(clips = calloc((size_t)argc + 1, sizeof *clips))) return gpm_cli_fail(CMD, GPM_ENOMEM);
    while ((c = getopt_long(argc, argv, GPM_COMMON_SHORTOPTS "d:", longopts, NULL)) != -1) {
        if ((r = gpm_cli_common_opt(CMD, c, optarg, &co)) > 0) continue;
        if (r < 0) goto usage_fail;
        switch (c) {
        case 'h': usage(stdout); free(clips); return GPM_EXIT_OK;
        case 'd': dir = optarg; break;
        case O_CLIP: clips[nclips++] = optarg; break;
        default: gpm_cli_usage(CMD, "unknown option"); goto usage_fail;
        }
    }
    if (argc - optind != 1) {
        gpm_cli_usage(CMD, "expected one model file, found %d argument(s)", argc - optind);
        goto usage_fail;
    }
    if (!co.out) {
        gpm_cli_usage(CMD, "-o REPORT.html is required");
        goto usage_fail;
    }
    if ((r = gpm_cli_check_out_file(CMD, "-o", co.out, 0)) != 0) {
        free(clips);
        return r;
    }
    if (!dir && nclips == 0) {
        gpm_cli_usage(CMD, "nothing to show: give -d CLIPS and/or --clip FILE.bvh");
        goto usage_fail;
    }
    gpm_cli_apply(&co);

    gpm_model_t *m = NULL;
    gpm_str_t s = GPM_STR_INIT;
    if ((r = gpm_model_load(argv[optind], &m)) < 0 || (r = gpm_report_build(m, dir, clips, nclips, &s)) < 0 ||
        (r = gpm_file_save(co.out, s.s, s.l)) < 0) {
        gpm_model_destroy(&m);
        gpm_str_free(&s);
        free(clips);
        return gpm_cli_fail(CMD, r);
    }
    gpm_model_destroy(&m);
    gpm_str_free(&s);
    free(clips);
    return GPM_EXIT_OK;
usage_fail:
    free(clips);
    return GPM_EXIT_USAGE;
}
