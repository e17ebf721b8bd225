/* cmd_track.c: `gpmgm track MODEL --test CLIP...`: the model as the motion prior of a particle
 * filter tracking real capture (pipeline/track.h), scored in millimetres. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "annotations.h"
#include "cli.h"
#include "commands.h"
#include "fileio.h"
#include "mocap.h"
#include "mocap_opts.h"
#include "model.h"
#include "track.h"
#include "track_report.h"

#define CMD "track"

static void usage(FILE *fp)
{
    gpm_track_opts_t d;
    gpm_mocap_opts_t md;
    gpm_track_opts_init(&d);
    gpm_mocap_opts_init(&md);
    char dflt[32];
    if (d.diffusion_auto) snprintf(dflt, sizeof dflt, "auto");
    else snprintf(dflt, sizeof dflt, "%g", d.diffusion);
    fprintf(fp,
            "Usage: gpmgm track MODEL --test CLIP [CLIP...] [--annotations FILE] [options]\n\n"
            "Track each test clip (PATH[:FIRST-LAST], never a training frame of MODEL) with a particle\n"
            "filter in MODEL's latent space (Ukita & Kanade, Sec. 7.1): particles move by f_D plus its\n"
            "predictive noise, are weighted against the frame's observation and resampled\n"
            "(systematic); the estimate is the weighted mean of the particles' f_O poses (the paper's\n"
            "regress likelihood: f_O of their weighted mean).\n"
            "Observations are made from the clip: 3d = joint positions with Gaussian noise and\n"
            "joints missing at random (multi-view), 2d = joints projected into a virtual camera with\n"
            "pixel noise (single view); both of the pose without its place on the floor. Prints the\n"
            "RMS joint-position error in mm over all frames and within the window of each annotated\n"
            "change between two trained actions (a phase maps to the action of its name, or of its\n"
            "name up to the first '_').\n\n"
            "Options:\n"
            "      --test CLIP         a clip to track (repeat, or list more clips after MODEL)\n"
            "      --annotations FILE  phases of the test trials (annotations.tsv format)\n"
            "      --features K        3d or 2d [%s]\n"
            "      --likelihood L      regress (the paper's: a feature -> latent GP regression,\n"
            "                          weight exp(-v |x - x_obs|^2 / (K spacings)^2)) or direct\n"
            "                          (f_O's joints vs the observed ones, exp(-v mean|r|^2 / sigma^2)) [%s]\n"
            "      --particles N       particles [%d]\n"
            "      --noise MM          3d: noise per coordinate, mm [%g]\n"
            "      --missing P         3d: probability that a joint is missing in a frame [%g]\n"
            "      --pixel-noise PX    2d: noise per pixel coordinate [%g]\n"
            "      --camera-distance M 2d: metres from the figure [%g]\n"
            "      --camera-azimuth D  2d: degrees about the up axis from the front [%g]\n"
            "      --camera-height M   2d: metres above the root's floor [%g]\n"
            "      --focal PX          2d: focal length, pixels [%g]\n"
            "      --v V               likelihood exp(-v l) [%g]\n"
            "      --lik-spacings K    regress: l's latent scale, in median NN spacings [%g]\n"
            "      --lik-sigma MM      direct: l's residual scale, mm [%g]\n"
            "      --diffusion K|auto  extra process noise beyond f_D's own, sd in median latent\n"
            "                          NN spacings (0: f_D's predictive noise only, the paper's) [%s]\n"
            "                          auto: a mixture of levels from LO to HI (--diffusion-range),\n"
            "                          its shares updated every frame towards the levels whose\n"
            "                          particles explain the observation (EM, each kept >= %g)\n"
            "      --diffusion-range LO,HI\n"
            "                          auto: the narrowest and widest level, spacings [%g,%g]\n"
            "      --estimate E        the frame's pose: latent (f_O of the particles' weighted mean),\n"
            "                          pose (the weighted mean of the particles' f_O poses), or auto\n"
            "                          (pose with the direct likelihood, latent with regress) [%s]\n"
            "      --window S          seconds either side of a transition counted around it [%g]\n"
            "      --svg FILE          also write the error curves with the transitions marked\n"
            "      --title T           heading of the SVG [the model file]\n"
            "  -o, --output FILE       the per-frame CSV (atomically)\n",
            d.features == GPM_TRACK_2D ? "2d" : "3d", d.likelihood == GPM_TRACK_DIRECT ? "direct" : "regress",
            d.particles, d.noise_mm, d.missing, d.pixel_noise, d.cam_distance, d.cam_azimuth, d.cam_height, d.focal,
            d.v, d.lik_spacings, d.lik_sigma, dflt, GPM_TRACK_MIN_SHARE, d.diffusion_lo, d.diffusion_hi,
            d.estimate == GPM_TRACK_EST_AUTO ? "auto" : d.estimate == GPM_TRACK_EST_POSE ? "pose" : "latent", d.window);
    gpm_mocap_opts_help(fp, &md);
    fputs("  -v, --verbose / -q, --quiet\n"
          "      --threads N     BLAS threads [1]\n"
          "      --seed N        random seed [1]; each clip draws from its own stream (seed + name)\n"
          "  -h, --help          this help\n",
          fp);
}

enum {
    O_TEST = 3200, O_ANN, O_FEAT, O_LIK, O_NPART, O_NOISE, O_MISS, O_PIX, O_CDIST, O_CAZ, O_CH, O_FOCAL, O_V, O_KSP,
    O_SIG, O_WIN, O_SVG, O_TITLE, O_DIFF, O_DRANGE, O_EST
};

static int num_opt(const char *name, const char *arg, double lo, double hi, double *out)
{
    double v;
    if (gpm_cli_parse_double(arg, &v) < 0 || v < lo || v > hi)
        return gpm_cli_usage(CMD, "--%s expects a number in [%g, %g], found '%s'", name, lo, hi, arg);
    *out = v;
    return 0;
}

typedef struct {
    char *spec, *trial;
    long first, last;
    gpm_mat_t truth, obs;
    unsigned char *mask;
    gpm_track_result_t res;
    gpm_track_change_t *changes;
    int nchanges;
    gpm_track_frame_t *frames;
} clip_run_t;

static void clip_run_free(clip_run_t *c)
{
    free(c->trial);
    gpm_mat_destroy(&c->truth);
    gpm_mat_destroy(&c->obs);
    free(c->mask);
    gpm_track_result_destroy(&c->res);
    free(c->changes);
    free(c->frames);
}

/* Read, check and track one clip. */
static int run_clip(gpm_tracker_t *t, const gpm_model_t *m, const gpm_annotations_t *ann, const gpm_mocap_opts_t *mo,
                    unsigned long seed, double window, clip_run_t *c)
{
    char path[4096], trial[256];
    gpm_clip_t *clip = NULL;
    int rc;
    if ((rc = gpm_clipspec_parse(c->spec, path, sizeof path, &c->first, &c->last)) < 0) return rc;
    if ((rc = gpm_track_check_disjoint(m, path, c->first, c->last)) < 0) return rc;
    if ((rc = gpm_mocap_read(c->spec, mo, &clip)) < 0) return rc;
    double src_fps = 1.0 / clip->frame_time;
    if ((rc = gpm_track_truth_clip(t, clip, &c->truth)) < 0) goto done;
    if ((rc = gpm_annotations_trial_of(path, trial, sizeof trial)) < 0) goto done;
    if (!(c->trial = gpm_strdup(trial))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    long last = c->last > 0 ? c->last : c->first + clip->nframes - 1;
    if (ann && (rc = gpm_track_changes(t, ann, trial, c->first, last, src_fps, &c->changes, &c->nchanges)) < 0) goto done;
    gpm_rng_t rng;
    gpm_rng_seed(&rng, gpm_track_seed(seed, c->spec));
    if ((rc = gpm_track_observe(t, &c->truth, &rng, &c->obs, &c->mask)) < 0) goto done;
    if ((rc = gpm_track_run(t, &c->obs, c->mask, &c->truth, &rng, &c->res)) < 0) goto done;
    if (!(c->frames = gpm_calloc((size_t)c->res.nframes + 1, sizeof *c->frames))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    gpm_track_frames(t, ann, trial, c->first, src_fps, m->layout.frame_time, c->res.nframes, c->changes, c->nchanges,
                     window, c->frames);
done:
    if (rc < 0) gpm_error_wrap(rc, "%s", c->spec);
    gpm_clip_destroy(clip);
    return rc;
}

int gpm_cmd_track(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"test", required_argument, NULL, O_TEST},        {"annotations", required_argument, NULL, O_ANN},
        {"features", required_argument, NULL, O_FEAT},    {"likelihood", required_argument, NULL, O_LIK},
        {"particles", required_argument, NULL, O_NPART},  {"noise", required_argument, NULL, O_NOISE},
        {"missing", required_argument, NULL, O_MISS},     {"pixel-noise", required_argument, NULL, O_PIX},
        {"camera-distance", required_argument, NULL, O_CDIST}, {"camera-azimuth", required_argument, NULL, O_CAZ},
        {"camera-height", required_argument, NULL, O_CH}, {"focal", required_argument, NULL, O_FOCAL},
        {"v", required_argument, NULL, O_V},              {"lik-spacings", required_argument, NULL, O_KSP},
        {"lik-sigma", required_argument, NULL, O_SIG},    {"window", required_argument, NULL, O_WIN},
        {"diffusion", required_argument, NULL, O_DIFF},   {"diffusion-range", required_argument, NULL, O_DRANGE},
        {"estimate", required_argument, NULL, O_EST},  {"svg", required_argument, NULL, O_SVG},          {"title", required_argument, NULL, O_TITLE},
        GPM_COMMON_LONGOPTS, GPM_MOCAP_LONGOPTS,          {NULL, 0, NULL, 0}};
    gpm_common_opts_t co;
    gpm_mocap_opts_t mo;
    gpm_track_opts_t o;
    const char *ann_path = NULL, *svg_path = NULL, *title = NULL;
    char **specs = NULL;
    int nspecs = 0, c, r;
    gpm_common_opts_init(&co);
    gpm_mocap_opts_init(&mo);
    gpm_track_opts_init(&o);
    specs = calloc((size_t)argc + 1, sizeof *specs);
    if (!specs) return gpm_cli_fail(CMD, GPM_ENOMEM);
    optind = 1;
    while ((c = getopt_long(argc, argv, GPM_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        if ((r = gpm_cli_common_opt(CMD, c, optarg, &co)) > 0) continue;
        if (r < 0) goto usage_fail;
        if ((r = gpm_mocap_opt(CMD, c, optarg, &mo)) > 0) continue;
        if (r < 0) goto usage_fail;
        r = 0;
        switch (c) {
        case 'h': usage(stdout); free(specs); return GPM_EXIT_OK;
        case O_TEST: specs[nspecs++] = optarg; break;
        case O_ANN: ann_path = optarg; break;
        case O_SVG: svg_path = optarg; break;
        case O_TITLE: title = optarg; break;
        case O_FEAT:
            if (strcmp(optarg, "3d") == 0) o.features = GPM_TRACK_3D;
            else if (strcmp(optarg, "2d") == 0) o.features = GPM_TRACK_2D;
            else r = gpm_cli_usage(CMD, "--features expects 3d or 2d, found '%s'", optarg);
            break;
        case O_LIK:
            if (strcmp(optarg, "regress") == 0) o.likelihood = GPM_TRACK_REGRESS;
            else if (strcmp(optarg, "direct") == 0) o.likelihood = GPM_TRACK_DIRECT;
            else r = gpm_cli_usage(CMD, "--likelihood expects regress or direct, found '%s'", optarg);
            break;
        case O_NPART: r = gpm_cli_int_opt(CMD, "particles", optarg, 1, 1000000, &o.particles); break;
        case O_NOISE: r = num_opt("noise", optarg, 0, 1e6, &o.noise_mm); break;
        case O_MISS: r = num_opt("missing", optarg, 0, 0.99, &o.missing); break;
        case O_PIX: r = num_opt("pixel-noise", optarg, 0, 1e6, &o.pixel_noise); break;
        case O_CDIST: r = num_opt("camera-distance", optarg, 0.1, 1e4, &o.cam_distance); break;
        case O_CAZ: r = num_opt("camera-azimuth", optarg, -360, 360, &o.cam_azimuth); break;
        case O_CH: r = num_opt("camera-height", optarg, -100, 100, &o.cam_height); break;
        case O_FOCAL: r = num_opt("focal", optarg, 1, 1e6, &o.focal); break;
        case O_V: r = num_opt("v", optarg, 1e-9, 1e9, &o.v); break;
        case O_KSP: r = num_opt("lik-spacings", optarg, 1e-6, 1e6, &o.lik_spacings); break;
        case O_SIG: r = num_opt("lik-sigma", optarg, 1e-6, 1e9, &o.lik_sigma); break;
        case O_WIN: r = num_opt("window", optarg, 0, 1e4, &o.window); break;
        case O_DIFF:
            o.diffusion_auto = strcmp(optarg, "auto") == 0;
            if (!o.diffusion_auto && gpm_cli_parse_double(optarg, &o.diffusion) < 0) o.diffusion = -1;
            if (!o.diffusion_auto && !(o.diffusion >= 0 && o.diffusion <= 1e6))
                r = gpm_cli_usage(CMD, "--diffusion expects a number in [0, 1e+06] or auto, found '%s'", optarg);
            break;
        case O_EST:
            if (strcmp(optarg, "auto") == 0) o.estimate = GPM_TRACK_EST_AUTO;
            else if (strcmp(optarg, "latent") == 0) o.estimate = GPM_TRACK_EST_LATENT;
            else if (strcmp(optarg, "pose") == 0) o.estimate = GPM_TRACK_EST_POSE;
            else r = gpm_cli_usage(CMD, "--estimate expects auto, latent or pose, found '%s'", optarg);
            break;
        case O_DRANGE: {
            char lo[64];
            const char *comma = strchr(optarg, ',');
            int bad = !comma || (size_t)(comma - optarg) >= sizeof lo || gpm_cli_parse_double(comma + 1, &o.diffusion_hi) < 0;
            if (!bad) {
                memcpy(lo, optarg, (size_t)(comma - optarg));
                lo[comma - optarg] = '\0';
                bad = gpm_cli_parse_double(lo, &o.diffusion_lo) < 0;
            }
            if (bad || !(o.diffusion_lo > 0 && o.diffusion_hi >= o.diffusion_lo && o.diffusion_hi <= 128 * o.diffusion_lo))
                r = gpm_cli_usage(CMD, "--diffusion-range expects 0 < LO <= HI <= 128 LO, found '%s'", optarg);
            break;
        }
        default: r = gpm_cli_usage(CMD, "unknown option");
        }
        if (r < 0 || r == GPM_EXIT_USAGE) goto usage_fail;
    }
    if (optind >= argc) {
        gpm_cli_usage(CMD, "expected a model file");
        goto usage_fail;
    }
    const char *model_path = argv[optind];
    for (int i = optind + 1; i < argc; i++) specs[nspecs++] = argv[i];
    if (nspecs == 0) {
        gpm_cli_usage(CMD, "expected at least one test clip (--test CLIP)");
        goto usage_fail;
    }
    if (gpm_track_opts_check(&o) < 0) {
        gpm_cli_usage(CMD, "%s", gpm_last_error());
        goto usage_fail;
    }
    if ((co.out && gpm_cli_check_out_file(CMD, "-o", co.out, 0) != 0) ||
        (svg_path && gpm_cli_check_out_file(CMD, "--svg", svg_path, 0) != 0)) {
        free(specs);
        return GPM_EXIT_USAGE;
    }
    gpm_cli_apply(&co);

    gpm_model_t *m = NULL;
    gpm_annotations_t *ann = NULL;
    gpm_tracker_t *t = NULL;
    clip_run_t *runs = calloc((size_t)nspecs, sizeof *runs);
    gpm_track_clip_t *rep = calloc((size_t)nspecs, sizeof *rep);
    gpm_str_t s = GPM_STR_INIT;
    if (!runs || !rep) {
        r = GPM_ENOMEM;
        goto fail;
    }
    if ((r = gpm_model_load(model_path, &m)) < 0) goto fail;
    if (ann_path && (r = gpm_annotations_load(ann_path, &ann)) < 0) goto fail;
    if ((r = gpm_tracker_init(m, &o, &t)) < 0) goto fail;
    for (int i = 0; i < nspecs; i++) {
        runs[i].spec = specs[i];
        if ((r = run_clip(t, m, ann, &mo, co.seed, o.window, &runs[i])) < 0) goto fail;
        rep[i] = (gpm_track_clip_t){runs[i].spec, &runs[i].res, runs[i].frames, runs[i].changes, runs[i].nchanges,
                                    m->layout.frame_time, o.window};
        gpm_log(GPM_LOG_INFO, "[gpmgm track] %s: %d frames tracked", specs[i], runs[i].res.nframes);
    }
    if (co.out) {
        if ((r = gpm_track_csv(t, rep, nspecs, &s)) < 0 || (r = gpm_file_save(co.out, s.s, s.l)) < 0) goto fail;
        s.l = 0;
    }
    if (svg_path) {
        if ((r = gpm_track_svg(t, rep, nspecs, title ? title : model_path, &s)) < 0 || (r = gpm_file_save(svg_path, s.s, s.l)) < 0)
            goto fail;
        s.l = 0;
    }
    if ((r = gpm_track_summary(t, rep, nspecs, &s)) < 0 || (r = gpm_file_save("-", s.s, s.l)) < 0) goto fail;
    r = 0;
fail:
    for (int i = 0; runs && i < nspecs; i++) clip_run_free(&runs[i]);
    free(runs);
    free(rep);
    gpm_str_free(&s);
    gpm_tracker_destroy(t);
    gpm_annotations_destroy(ann);
    gpm_model_destroy(&m);
    free(specs);
    return r < 0 ? gpm_cli_fail(CMD, r) : GPM_EXIT_OK;
usage_fail:
    free(specs);
    return GPM_EXIT_USAGE;
}
