/* cmd_compose.c: `gpmgm compose MODEL --script "walk 3s, jump, walk 5s" -o out.bvh` (pipeline/compose.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "cli.h"
#include "commands.h"
#include "compose.h"
#include "fileio.h"
#include "model.h"

#define CMD "compose"

static void usage(FILE *fp)
{
    gpm_compose_opts_t d;
    gpm_compose_opts_init(&d);
    fprintf(fp,
            "Usage: gpmgm compose [options] MODEL (--script TEXT | --script-file FILE) -o OUT.bvh\n\n"
            "One clip from an action script, e.g. \"walk 3s, jump, walk 5s\": each step is an action of\n"
            "MODEL (the refit stage's model) and a duration (3s, 2.5s, 500ms, 90f) or none. The clip plays\n"
            "the actions' captured frames and switches between them only through the model's kept\n"
            "transitions, at the switch points nearest each step's requested start; an action asked to\n"
            "run longer than its clips loops through the model's loops (build with --loops); a step with\n"
            "no duration plays once through its clip, or as far as the transitions allow (the timing\n"
            "report says which). Steps are separated by commas, semicolons or line breaks; '#' comments.\n"
            "A step naming an action the model lacks, or a transition it does not keep, is refused\n"
            "before anything is written. Writes OUT.bvh (at the model's frame rate, the root trajectory\n"
            "continuous through every seam), then OUT.tsv, the timing report (per step: requested and\n"
            "achieved start and duration, the transition used); prints one summary line on stderr.\n"
            "`gpmgm eval MODEL --clip OUT.bvh` judges the clip at each of its seams.\n\n"
            "Options:\n"
            "      --script TEXT       the script [none]\n"
            "      --script-file FILE  read the script from FILE [none]\n"
            "      --max-seconds S     refuse scripts asking for more than S seconds [%g]\n"
            "      --no-foot-fix       do not hold planted feet (export's foot cleanup) [%s]\n"
            "      --feet SPEC         foot joints, \"ANKLE[+TOE],ANKLE[+TOE]\" [%s]\n"
            "      --any-loop          also play loops whose own clip fails eval's seam, smoothness,\n"
            "                          foot, floor or floor-slide check [%s]\n"
            "  -o, --output FILE       the clip (.bvh); the report goes beside it as .tsv (required)\n"
            "      --seed N            picks among equally good choices [%lu]\n"
            "  -v, --verbose / -q, --quiet\n"
            "  -h, --help              this help\n",
            d.max_seconds, d.foot_fix ? "feet held" : "off", d.feet ? d.feet : "by name",
            d.loop_check ? "only loops that pass" : "any", d.seed);
}

enum { O_SCRIPT = 3400, O_SCRIPT_FILE, O_MAXSEC, O_NOFOOT, O_FEET, O_ANYLOOP };

int gpm_cmd_compose(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"script", required_argument, NULL, O_SCRIPT}, {"script-file", required_argument, NULL, O_SCRIPT_FILE},
        {"max-seconds", required_argument, NULL, O_MAXSEC}, {"no-foot-fix", no_argument, NULL, O_NOFOOT},
        {"feet", required_argument, NULL, O_FEET}, {"any-loop", no_argument, NULL, O_ANYLOOP}, GPM_COMMON_LONGOPTS, {NULL, 0, NULL, 0}};
    gpm_common_opts_t co;
    gpm_compose_opts_t o;
    const char *script = NULL, *script_file = NULL;
    int c, r;
    gpm_common_opts_init(&co);
    gpm_compose_opts_init(&o);
    optind = 1;
    while ((c = getopt_long(argc, argv, GPM_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        if ((r = gpm_cli_common_opt(CMD, c, optarg, &co)) > 0) continue;
        if (r < 0) return GPM_EXIT_USAGE;
        switch (c) {
        case 'h': usage(stdout); return GPM_EXIT_OK;
        case O_SCRIPT: script = optarg; break;
        case O_SCRIPT_FILE: script_file = optarg; break;
        case O_MAXSEC:
            if (gpm_cli_parse_double(optarg, &o.max_seconds) < 0 || !(o.max_seconds > 0))
                return gpm_cli_usage(CMD, "--max-seconds expects a positive number, found '%s'", optarg);
            break;
        case O_NOFOOT: o.foot_fix = 0; break;
        case O_FEET: o.feet = optarg; break;
        case O_ANYLOOP: o.loop_check = 0; break;
        default: return gpm_cli_usage(CMD, "unknown option");
        }
    }
    o.seed = co.seed;
    if (argc - optind != 1) return gpm_cli_usage(CMD, "expected one model file, found %d argument(s)", argc - optind);
    if (!script == !script_file) return gpm_cli_usage(CMD, "give the script with --script TEXT or --script-file FILE");
    if (!co.out || strcmp(co.out, "-") == 0) return gpm_cli_usage(CMD, "-o OUT.bvh is required (a file: OUT.tsv goes beside it)");
    if ((r = gpm_cli_check_out_file(CMD, "-o", co.out, 0)) != 0) return r;
    gpm_cli_apply(&co);

    gpm_model_t *m = NULL;
    gpm_compose_script_t *sc = NULL;
    gpm_compose_t *res = NULL;
    gpm_str_t tsv = GPM_STR_INIT, sum = GPM_STR_INIT;
    char *text = NULL, *tpath = gpm_path_swap_ext(co.out, ".bvh", ".tsv"); /* OUT.tsv beside OUT.bvh */
    size_t len;
    if (!tpath) {
        r = GPM_ENOMEM;
        goto fail;
    }
    if (script_file && (r = gpm_file_slurp(script_file, &text, &len)) < 0) goto fail;
    if ((r = gpm_compose_script_parse(script_file ? script_file : "--script", script_file ? text : script, &sc)) < 0)
        goto fail;
    if ((r = gpm_model_load(argv[optind], &m)) < 0) goto fail;
    if ((r = gpm_compose_run(m, sc, &o, &res)) < 0) goto fail;
    if ((r = gpm_compose_tsv(res, m, &tsv)) < 0 || (r = gpm_compose_summary(res, m, &sum)) < 0) goto fail;
    if ((r = gpm_bvh_save(co.out, res->clip, NULL)) < 0) goto fail;
    if ((r = gpm_file_save(tpath, tsv.s, tsv.l)) < 0) {
        remove(co.out); /* no clip without its timing report */
        goto fail;
    }
    if (co.verbosity > 0) fprintf(stderr, "compose: %s: %s\n", co.out, sum.s);
    r = 0;
fail:
    gpm_compose_destroy(res);
    gpm_compose_script_destroy(sc);
    gpm_model_destroy(&m);
    gpm_str_free(&tsv);
    gpm_str_free(&sum);
    free(text);
    free(tpath);
    return r < 0 ? gpm_cli_fail(CMD, r) : GPM_EXIT_OK;
}
