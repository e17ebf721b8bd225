/* cmd_synth.c: `gpmgm synth`: the project's own example clips (see synth.h). */
#include <stdio.h>
#include <string.h>

#include "bvh.h"
#include "cli.h"
#include "commands.h"
#include "synth.h"

static void usage(FILE *fp)
{
    gpm_synth_opts_t d;
    gpm_synth_opts_init(&d);
    fprintf(fp,
            "Usage: gpmgm synth [options] -o OUT.bvh\n\n"
            "Write a procedural walk or jog clip on the project's CMU-like example skeleton\n"
            "(centimetres, Y up). The demo and the golden tests are built from these clips.\n\n"
            "Options:\n"
            "  -a, --action A      walk or jog [%s]\n"
            "  -d, --seconds S     duration [%g]\n"
            "  -r, --fps F         frame rate [%g]\n"
            "      --start X,Z     start position on the ground, cm [%g,%g]\n"
            "      --heading DEG   start heading about +Y, degrees [%g]\n"
            "      --seed N        variation between gait cycles [%lu]\n"
            "  -o, --output FILE   BVH to write (required)\n"
            "  -h, --help          this help\n",
            d.action == GPM_SYNTH_JOG ? "jog" : "walk", d.seconds, d.fps, d.start[0], d.start[1],
            d.heading, d.seed);
}

int gpm_cmd_synth(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"action", required_argument, NULL, 'a'}, {"seconds", required_argument, NULL, 'd'},
        {"fps", required_argument, NULL, 'r'}, {"start", required_argument, NULL, 3001},
        {"heading", required_argument, NULL, 3002}, GPM_COMMON_LONGOPTS, {NULL, 0, NULL, 0}};
    gpm_synth_opts_t so;
    gpm_common_opts_t co;
    gpm_clip_t *clip = NULL;
    int c, rc;

    gpm_synth_opts_init(&so);
    gpm_common_opts_init(&co);
    optind = 1;
    while ((c = getopt_long(argc, argv, "a:d:r:" GPM_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        int r = gpm_cli_common_opt("synth", c, optarg, &co);
        if (r < 0) return GPM_EXIT_USAGE;
        if (r > 0) continue;
        switch (c) {
        case 'a':
            if (gpm_synth_parse_action(optarg, &so.action) < 0) return gpm_cli_usage("synth", "%s", gpm_last_error());
            break;
        case 'd':
            if (gpm_cli_parse_double(optarg, &so.seconds) < 0) return gpm_cli_usage("synth", "--seconds expects a number, found '%s'", optarg);
            break;
        case 'r':
            if (gpm_cli_parse_double(optarg, &so.fps) < 0) return gpm_cli_usage("synth", "--fps expects a number, found '%s'", optarg);
            break;
        case 3001:
            if (sscanf(optarg, "%lf,%lf", &so.start[0], &so.start[1]) != 2)
                return gpm_cli_usage("synth", "--start expects X,Z, found '%s'", optarg);
            break;
        case 3002:
            if (gpm_cli_parse_double(optarg, &so.heading) < 0) return gpm_cli_usage("synth", "--heading expects degrees, found '%s'", optarg);
            so.heading *= M_PI / 180.0;
            break;
        case 'h': usage(stdout); return GPM_EXIT_OK;
        default: return gpm_cli_bad_option("synth", argv);
        }
    }
    so.seed = co.seed;
    if (optind < argc) return gpm_cli_usage("synth", "unexpected argument '%s'", argv[optind]);
    if (!co.out) return gpm_cli_usage("synth", "an output file is required (-o OUT.bvh)");
    if (gpm_synth_opts_check(&so) < 0) return gpm_cli_usage("synth", "%s", gpm_last_error());
    if ((rc = gpm_cli_check_out_file("synth", "-o", co.out, 0)) != 0) return rc;
    if ((rc = gpm_synth_clip(&so, &clip)) < 0) return gpm_cli_fail("synth", rc);
    rc = gpm_bvh_save(co.out, clip, NULL);
    gpm_clip_destroy(clip);
    if (rc < 0) return gpm_cli_fail("synth", rc);
    return GPM_EXIT_OK;
}
