/* cmd_particles.c: `gpmgm particles MODEL`: the model as a motion prior: the mean rollout of f_D
 * per action and the reachability experiment of Ukita & Kanade Sec. 3.2 (pipeline/particles.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "constrain.h"
#include "fileio.h"
#include "model.h"
#include "particles.h"
#include "strbuf.h"

#define CMD "particles"

static void usage(FILE *fp)
{
    gpm_particles_opts_t d;
    gpm_particles_opts_init(&d);
    fprintf(fp,
            "Usage: gpmgm particles [options] MODEL\n\n"
            "How well MODEL's dynamics f_D carry its actions, in the latent space (stage fit or later;\n"
            "after refit the kept transitions are part of f_D, their points belong to no action).\n"
            "Spacing is the median distance from a sample latent point to its nearest neighbour.\n\n"
            "Rollout, per action: x_{t+1} = E[f_D(x_t)] from the first frame of the action's first\n"
            "  sequence for that sequence's length; 'moving' = share of steps at least half the\n"
            "  action's median latent step, 'near' = share of points within --radius spacings of a\n"
            "  sample of the action; 'one-step' = median over the action's frames of\n"
            "  |E[f_D(x_t)] - x_{t+1}| / |x_{t+1} - x_t| (in sample); then the relative reconstruction\n"
            "  and one-step errors in sample and held out (as `gpmgm constrain -v` prints them).\n"
            "Reachability (Sec. 3.2): --n particles per action start around the first frame of each of\n"
            "  its sequences (Gaussian, RMS radius one spacing) and move by f_D plus its predictive\n"
            "  noise for --steps steps. A particle has reached action b once its nearest training\n"
            "  latent point is b's, within --radius spacings, for --hold consecutive steps. Per ordered\n"
            "  pair: the share of particles that reached b and the median step at which they did;\n"
            "  FROM -> FROM is the share near FROM at the last step. Then, per action, how far its\n"
            "  sequences end from a sample of another action, in spacings (least over its sequences):\n"
            "  particles that run off an action's end drift to whatever lies nearest there.\n"
            "The last lines are machine-readable: \"rollout\", \"reach\" and \"end\" then TAB-separated\n"
            "key=value.\n\n"
            "Options:\n"
            "      --n N          particles per action [%d]\n"
            "      --steps N      steps per particle; 0 = twice the longest sequence [%d]\n"
            "      --noise S      scale of f_D's predictive standard deviation; 0 = the mean flow [%g]\n"
            "      --hold N       consecutive steps that count as reaching an action [%d]\n"
            "      --radius R     'near' radius, in spacings [%g]\n"
            "      --rollout-only skip the particles\n"
            "      --seed N       random seed [%lu]\n"
            "  -o, --output FILE  write the report to FILE (atomically) instead of stdout\n"
            "  -v, --verbose / -q, --quiet\n"
            "  -h, --help         this help\n",
            d.n, d.steps, d.noise, d.hold, d.radius, d.seed);
}

/* Append to the report, returning from the caller on failure. */
#define P(...) do { if ((rc = gpm_str_printf(s, __VA_ARGS__)) < 0) return rc; } while (0)

enum { O_N = 3500, O_STEPS, O_NOISE, O_HOLD, O_RADIUS, O_ROLLOUT };

/* The rollout section; one "rollout" machine line per action. */
static int report_rollout(const gpm_model_t *m, double radius, gpm_str_t *s)
{
    gpm_rollout_figures_t r;
    gpm_constrain_figures_t f;
    int rc;
    if ((rc = gpm_rollout_figures(m, radius, &r)) < 0) return rc;
    if ((rc = gpm_constrain_figures(m, 0, NULL, &f)) < 0) return rc;
    P("# mean rollout of f_D (stage %s), latent spacing %.4g\n", gpm_model_stage_name(m->stage), r.spacing);
    P("# %-12s %6s %8s %8s %8s %9s %14s %14s %14s %14s\n", "action", "frames", "moving", "(data)", "near", "one-step",
                   "reconstr.", "recon.held-out", "one-step rel.", "one-step h-o");
    for (int a = 0; a < r.nactions; a++)
        P("  %-12s %6d %7.1f%% %7.1f%% %7.1f%% %8.3fx %14.4g %14.4g %14.4g %14.4g\n", r.labels[a], r.steps[a],
                       100 * r.moving[a], 100 * r.moving_data[a], 100 * r.near[a], r.onestep[a], f.recon[a], f.recon_loo[a], f.onestep[a], f.onestep_loo[a]);
    for (int a = 0; a < r.nactions; a++)
        P("rollout\taction=%s\tframes=%d\tmoving=%.4f\tmoving_data=%.4f\tnear=%.4f\tonestep_ratio=%.4f\trecon=%.6g\trecon_heldout=%.6g\tonestep=%.6g\tonestep_heldout=%.6g\n",
                       r.labels[a], r.steps[a], r.moving[a], r.moving_data[a], r.near[a], r.onestep[a], f.recon[a], f.recon_loo[a],
                       f.onestep[a], f.onestep_loo[a]);
    return 0;
}

static int report_particles(const gpm_model_t *m, const gpm_particles_opts_t *o, gpm_str_t *s)
{
    gpm_particles_result_t r;
    int rc = gpm_particles_run(m, o, &r);
    if (rc < 0) return rc;
    P("# reachability: %d particles per action, %d steps, noise %g, hold %d, radius %g x spacing %.4g, seed %lu\n",
                   r.n, r.steps, o->noise, o->hold, o->radius, r.spacing, o->seed);
    P("# %-12s %-12s %8s %12s\n", "from", "to", "reached", "median step");
    for (int a = 0; a < r.nactions; a++)
        for (int b = 0; b < r.nactions; b++) {
            if (isnan(r.median_steps[a][b]))
                P("  %-12s %-12s %7.1f%% %12s\n", r.labels[a], r.labels[b], 100 * r.reached[a][b], "-");
            else
                P("  %-12s %-12s %7.1f%% %12.1f\n", r.labels[a], r.labels[b], 100 * r.reached[a][b],
                               r.median_steps[a][b]);
        }
    P("# where each action's sequences end: the nearest sample of another action, in spacings (least over its sequences)\n");
    for (int a = 0; a < r.nactions; a++) P("  %-12s %8.1f\n", r.labels[a], r.end_other[a]);
    for (int a = 0; a < r.nactions; a++)
        for (int b = 0; b < r.nactions; b++) {
            P("reach\tfrom=%s\tto=%s\treached=%.4f\tmedian_steps=", r.labels[a], r.labels[b], r.reached[a][b]);
            if (isnan(r.median_steps[a][b])) P("-\n");
            else P("%.1f\n", r.median_steps[a][b]);
        }
    for (int a = 0; a < r.nactions; a++) P("end\taction=%s\tnearest_other=%.2f\n", r.labels[a], r.end_other[a]);
    return 0;
}

int gpm_cmd_particles(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"n", required_argument, NULL, O_N},         {"steps", required_argument, NULL, O_STEPS},
        {"noise", required_argument, NULL, O_NOISE}, {"hold", required_argument, NULL, O_HOLD},
        {"radius", required_argument, NULL, O_RADIUS}, {"rollout-only", no_argument, NULL, O_ROLLOUT},
        GPM_COMMON_LONGOPTS,                          {NULL, 0, NULL, 0}};
    gpm_common_opts_t co;
    gpm_particles_opts_t o;
    int c, r, rollout_only = 0;
    gpm_common_opts_init(&co);
    gpm_particles_opts_init(&o);
    optind = 1;
    while ((c = getopt_long(argc, argv, GPM_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        if ((r = gpm_cli_common_opt(CMD, c, optarg, &co)) > 0) continue;
        if (r < 0) return GPM_EXIT_USAGE;
        switch (c) {
        case 'h': usage(stdout); return GPM_EXIT_OK;
        case O_N:
            if (gpm_cli_int_opt(CMD, "n", optarg, 1, 1000000, &o.n) < 0) return GPM_EXIT_USAGE;
            break;
        case O_STEPS:
            if (gpm_cli_int_opt(CMD, "steps", optarg, 0, 10000000, &o.steps) < 0) return GPM_EXIT_USAGE;
            break;
        case O_HOLD:
            if (gpm_cli_int_opt(CMD, "hold", optarg, 1, 1000000, &o.hold) < 0) return GPM_EXIT_USAGE;
            break;
        case O_NOISE:
            if (gpm_cli_parse_double(optarg, &o.noise) < 0 || !(o.noise >= 0))
                return gpm_cli_usage(CMD, "--noise expects a number >= 0, found '%s'", optarg);
            break;
        case O_RADIUS:
            if (gpm_cli_parse_double(optarg, &o.radius) < 0 || !(o.radius > 0))
                return gpm_cli_usage(CMD, "--radius expects a positive number, found '%s'", optarg);
            break;
        case O_ROLLOUT: rollout_only = 1; break;
        default: return gpm_cli_usage(CMD, "unknown option");
        }
    }
    if (argc - optind != 1) return gpm_cli_usage(CMD, "expected one model file, found %d argument(s)", argc - optind);
    o.seed = co.seed;
    if (gpm_particles_opts_check(&o) < 0) return gpm_cli_usage(CMD, "%s", gpm_last_error());
    if (co.out && (r = gpm_cli_check_out_file(CMD, "-o", co.out, 0)) != 0) return r;
    gpm_cli_apply(&co);

    gpm_model_t *m = NULL;
    gpm_str_t s = GPM_STR_INIT;
    if ((r = gpm_model_load(argv[optind], &m)) < 0) goto fail;
    if ((r = report_rollout(m, o.radius, &s)) < 0) goto fail;
    if (!rollout_only && (r = report_particles(m, &o, &s)) < 0) goto fail;
    if ((r = gpm_file_save(co.out ? co.out : "-", s.s, s.l)) < 0) goto fail;
    gpm_model_destroy(&m);
    gpm_str_free(&s);
    return GPM_EXIT_OK;
fail:
    gpm_model_destroy(&m);
    gpm_str_free(&s);
    return gpm_cli_fail(CMD, r);
}
