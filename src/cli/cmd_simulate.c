/* cmd_simulate.c: `gpmgm simulate MODEL`: watch what the learned dynamics do. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bvh.h"
#include "cli.h"
#include "commands.h"
#include "matrix_text.h"
#include "simulate.h"

#define CMD "simulate"

static void usage(FILE *fp)
{
    gpm_simulate_opts_t d;
    gpm_simulate_opts_init(&d);
    fprintf(fp,
            "Usage: gpmgm simulate MODEL [options] -o OUT.bvh\n\n"
            "Roll the model's dynamics f_D out from a training frame or a latent point (mean\n"
            "prediction, x_{t+1} = E[f_D(x_t)]), map each latent point to a pose by f_O, and decode\n"
            "the poses to a BVH placed where the start sequence begins. A model after `gpmgm refit`\n"
            "uses its transitions too.\n\n"
            "Options:\n"
            "      --from SEQ:FRAME   start at this frame of sequence SEQ's source file (both from 1,\n"
            "                         as index.tsv numbers them; SEQ:2.5s: seconds from the file's\n"
            "                         first frame) [1 at its first frame used]\n"
            "      --from-latent X,Y,Z  start at this latent point instead\n"
            "      --steps N|Ts       frames to generate, the start included, or seconds (4s: at\n"
            "                         the model's frame rate) [%d]\n"
            "      --latent FILE      also write the latent rollout as a text matrix\n"
            "  -o, --output FILE      the BVH to write (required)\n"
            "  -h, --help             this help\n",
            d.steps);
}

int gpm_cmd_simulate(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"from", required_argument, NULL, 3401}, {"from-latent", required_argument, NULL, 3402},
        {"steps", required_argument, NULL, 3403}, {"latent", required_argument, NULL, 3404},
        {"output", required_argument, NULL, 'o'}, {"help", no_argument, NULL, 'h'}, {NULL, 0, NULL, 0}};
    gpm_simulate_opts_t so;
    const char *out = NULL, *latent_out = NULL;
    double steps_s = -1; /* --steps in seconds, resolved at the model's rate */
    int c, rc;
    gpm_simulate_opts_init(&so);
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:h", longopts, NULL)) != -1) {
        switch (c) {
        case 3401: {
            int s, n = 0;
            if (sscanf(optarg, "%d:%n", &s, &n) != 1 || n == 0 || s < 1)
                return gpm_cli_usage(CMD, "--from expects SEQ:FRAME or SEQ:SECONDSs (1-based), found '%s'", optarg);
            if (gpm_cli_time_opt(CMD, "from", optarg + n, 1, 100000000L, 1e9, &so.frame, &so.seconds) < 0) return GPM_EXIT_USAGE;
            so.seq = s - 1;
            break;
        }
        case 3402: {
            char buf[256];
            snprintf(buf, sizeof buf, "%s", optarg);
            int k = 0;
            for (char *t = strtok(buf, ","); t; t = strtok(NULL, ","))
                if (k >= 8 || gpm_cli_parse_double(t, &so.x0[k++]) < 0)
                    return gpm_cli_usage(CMD, "--from-latent expects comma-separated numbers, found '%s'", optarg);
            so.use_latent = k;
            break;
        }
        case 3403:
            if (gpm_cli_time_opt(CMD, "steps", optarg, 1, 10000000L, 1e5, &so.steps, &steps_s) < 0) return GPM_EXIT_USAGE;
            break;
        case 3404: latent_out = optarg; break;
        case 'o': out = optarg; break;
        case 'h': usage(stdout); return GPM_EXIT_OK;
        default: return gpm_cli_bad_option(CMD, argv);
        }
    }
    if (argc - optind != 1) return gpm_cli_usage(CMD, "expected one MODEL");
    if (!out) return gpm_cli_usage(CMD, "an output file is required (-o OUT.bvh)");
    if ((rc = gpm_cli_check_out_file(CMD, "-o", out, 0)) != 0 ||
        (latent_out && (rc = gpm_cli_check_out_file(CMD, "--latent", latent_out, 0)) != 0))
        return rc;
    gpm_model_t *m = NULL;
    if ((rc = gpm_model_load(argv[optind], &m)) < 0) return gpm_cli_fail_data(CMD, rc);
    if (so.use_latent && so.use_latent != m->X.cols) {
        int q = m->X.cols;
        gpm_model_destroy(&m);
        return gpm_cli_usage(CMD, "--from-latent has %d values, the model's latent space has %d", so.use_latent, q);
    }
    if (gpm_cli_time_frames(steps_s, m->layout.frame_time, 1, &so.steps) < 0) {
        gpm_model_destroy(&m);
        return gpm_cli_usage(CMD, "--steps in seconds needs the model's frame rate, which it does not record");
    }
    int row;
    if (!so.use_latent && gpm_simulate_start_row(m, &so, &row) < 0) {
        gpm_model_destroy(&m);
        return gpm_cli_usage(CMD, "--from: %s", gpm_last_error());
    }
    gpm_mat_t X = GPM_MAT_INIT;
    gpm_clip_t *clip = NULL;
    rc = gpm_simulate_run(m, &so, &X, NULL, &clip);
    if (rc == 0) rc = gpm_bvh_save(out, clip, NULL);
    if (rc == 0 && latent_out) rc = gpm_matrix_text_write(latent_out, &X);
    gpm_mat_destroy(&X);
    gpm_clip_destroy(clip);
    gpm_model_destroy(&m);
    return rc < 0 ? gpm_cli_fail_data(CMD, rc) : GPM_EXIT_OK;
}
