/* cmd_convert.c: `gpmgm convert IN OUT`: BVH->BVH and ASF/AMC->BVH, with rotation order, frame
 * rate and scale. */
#include <stdio.h>
#include <string.h>

#include "bvh.h"
#include "cli.h"
#include "commands.h"
#include "mocap_opts.h"
#include "resample.h"

static void usage(FILE *fp)
{
    gpm_mocap_opts_t d;
    gpm_bvh_write_opts_t w;
    gpm_mocap_opts_init(&d);
    gpm_bvh_write_opts_init(&w);
    fprintf(fp,
            "Usage: gpmgm convert [options] IN OUT.bvh\n\n"
            "Convert a clip (BVH, or AMC with its ASF skeleton; .gz ok; IN may be PATH:FIRST-LAST)\n"
            "to BVH with the same world joint positions. ASF axes are folded into the rotations.\n\n"
            "Options:\n"
            "      --order XYZ     rotation order of every written joint [%s]\n"
            "      --fps F         output frame rate: integer decimation when F divides the\n"
            "                      input rate, else slerp resampling [the input rate]\n"
            "      --scale S       multiply all lengths by S (after --out-unit) [%g]\n"
            "      --out-unit U    length unit written: " GPM_UNIT_CHOICES "\n"
            "                      [m for ASF/AMC input, the input's own for BVH]\n",
            w.order ? w.order : "each BVH joint's own order, ZXY for the rest", w.scale);
    gpm_mocap_opts_help(fp, &d);
    fprintf(fp, "  -h, --help          this help\n");
}

int gpm_cmd_convert(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"order", required_argument, NULL, 3101}, {"fps", required_argument, NULL, 3102},
        {"scale", required_argument, NULL, 3103}, {"out-unit", required_argument, NULL, 3104}, GPM_MOCAP_LONGOPTS,
        {"help", no_argument, NULL, 'h'}, {NULL, 0, NULL, 0}};
    gpm_mocap_opts_t mo;
    gpm_bvh_write_opts_t wo;
    double fps = 0;
    int c, rc;

    gpm_mocap_opts_init(&mo);
    gpm_bvh_write_opts_init(&wo);
    optind = 1;
    while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
        int r = gpm_mocap_opt("convert", c, optarg, &mo);
        if (r < 0) return GPM_EXIT_USAGE;
        if (r > 0) continue;
        switch (c) {
        case 3101:
            if (strlen(optarg) != 3 || strspn(optarg, "XYZ") != 3 || optarg[0] == optarg[1] ||
                optarg[1] == optarg[2] || optarg[0] == optarg[2])
                return gpm_cli_usage("convert", "--order expects a permutation of XYZ, found '%s'", optarg);
            wo.order = optarg;
            break;
        case 3102:
            if (gpm_cli_parse_double(optarg, &fps) < 0 || fps <= 0)
                return gpm_cli_usage("convert", "--fps expects a positive frame rate, found '%s'", optarg);
            break;
        case 3103:
            if (gpm_cli_parse_double(optarg, &wo.scale) < 0 || wo.scale <= 0)
                return gpm_cli_usage("convert", "--scale expects a positive number, found '%s'", optarg);
            break;
        case 3104:
            if (gpm_cli_parse_unit(optarg, &wo.out_unit_m) < 0)
                return gpm_cli_usage("convert", "--out-unit expects " GPM_UNIT_CHOICES ", found '%s'", optarg);
            break;
        case 'h': usage(stdout); return GPM_EXIT_OK;
        default: return gpm_cli_bad_option("convert", argv);
        }
    }
    if (argc - optind != 2) return gpm_cli_usage("convert", "expected IN and OUT");
    if ((rc = gpm_cli_check_out_file("convert", "OUT", argv[optind + 1], 0)) != 0) return rc;
    gpm_clip_t *clip = NULL;
    if ((rc = gpm_mocap_read(argv[optind], &mo, &clip)) < 0) return gpm_cli_fail("convert", rc);
    if (fps > 0) {
        gpm_clip_t *r = NULL;
        rc = gpm_clip_resample(clip, fps, &r);
        gpm_clip_destroy(clip);
        if (rc < 0) return gpm_cli_fail("convert", rc);
        clip = r;
    }
    rc = gpm_bvh_save(argv[optind + 1], clip, &wo);
    gpm_clip_destroy(clip);
    return rc < 0 ? gpm_cli_fail("convert", rc) : GPM_EXIT_OK;
}
