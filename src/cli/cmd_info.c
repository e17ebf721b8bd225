/* cmd_info.c: `gpmgm info FILE...`: what a clip holds, in the units the rest of gpmgm uses, or
 * what a model file holds (stage, actions, sizes, hyperparameters, kept paths): users reach for
 * `info` on whatever gpmgm wrote, and a model is one of those files. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <stdlib.h>

#include "cli.h"
#include "fileio.h"
#include "strbuf.h"
#include "commands.h"
#include "mocap.h"
#include "mocap_opts.h"
#include "model.h"
#include "model_lookup.h"
#include "sgp.h"

static void usage(FILE *fp)
{
    gpm_mocap_opts_t d;
    gpm_mocap_opts_init(&d);
    fprintf(fp,
            "Usage: gpmgm info [options] CLIP...\n\n"
            "Print each clip's skeleton (joints, channels), frames, frame rate, duration, length\n"
            "unit and up axis. CLIP is PATH[:FIRST-LAST] (1-based, inclusive), BVH or AMC, .gz ok.\n"
            "A model file (.xml, .xml.gz) prints its stage, actions and sequences (frames, seconds),\n"
            "sizes, hyperparameters, fit record and kept paths instead.\n\n"
            "Options:\n"
            "      --positions FILE  also write every joint's world position per frame (forward\n"
            "                        kinematics) as TSV: frame, joint, x, y, z (one clip only)\n");
    gpm_mocap_opts_help(fp, &d);
    fprintf(fp, "  -h, --help          this help\n");
}

static const char *axis_name(int a) { return a == 0 ? "X" : a == 1 ? "Y" : a == 2 ? "Z" : "?"; }

static const char *unit_name(double u)
{
    static const struct { double m; const char *name; } units[] = {
        {1.0, "m"}, {0.01, "cm"}, {0.001, "mm"}, {0.0254, "inch"}, {0.0254 / 0.45, "CMU unit, 1/0.45 inch"},
    };
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
        if (u > units[i].m * (1 - 1e-9) && u < units[i].m * (1 + 1e-9)) return units[i].name;
    return u > 0 ? "custom" : "unknown";
}

/* The figure's height as captured: the median over (up to 256 evenly spaced) frames of the
 * joints' extent along the up axis, roots left out (a static root at the origin would count).
 * The rest pose can mislead: some exporters lay the rest skeleton along X. */
static double frame_height(const gpm_clip_t *c)
{
    const gpm_skeleton_t *s = c->skel;
    int n = c->nframes < 256 ? c->nframes : 256, up = s->up;
    double *pos = malloc(sizeof(double) * 3 * (size_t)s->njoints), *ext = malloc(sizeof(double) * (size_t)(n ? n : 1));
    double h = 0;
    if (!pos || !ext || n == 0) goto done;
    for (int k = 0; k < n; k++) {
        int f = n > 1 ? (int)((long)k * (c->nframes - 1) / (n - 1)) : 0;
        gpm_skeleton_fk(s, c->data + (size_t)f * (size_t)s->nchan, pos, NULL);
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        for (int j = 0; j < s->njoints; j++) {
            if (s->joints[j].parent < 0) continue;
            lo = fmin(lo, pos[3 * j + up]);
            hi = fmax(hi, pos[3 * j + up]);
        }
        ext[k] = hi > lo ? hi - lo : 0;
    }
    qsort(ext, (size_t)n, sizeof *ext, gpm_cmp_double);
    h = ext[n / 2];
done:
    free(pos);
    free(ext);
    return h;
}

static void print_info(const char *spec, const gpm_clip_t *c)
{
    const gpm_skeleton_t *s = c->skel;
    int ends = 0, rot = 0, pos = 0;
    for (int j = 0; j < s->njoints; j++) {
        ends += s->joints[j].end_site;
        for (int k = 0; k < s->joints[j].nchan; k++) {
            if (s->joints[j].chan[k] <= GPM_CH_ZPOS) pos++;
            else if (s->joints[j].chan[k] <= GPM_CH_ZROT) rot++;
        }
    }
    double h = gpm_skeleton_height(s);
    printf("file\t%s\n", spec);
    printf("format\t%s\n", s->source == GPM_SRC_ASF ? "ASF/AMC" : "BVH");
    if (s->name) printf("skeleton\t%s\n", s->name);
    printf("joints\t%d\n", s->njoints - ends);
    printf("end_sites\t%d\n", ends);
    printf("channels\t%d (%d rotation, %d position)\n", s->nchan, rot, pos);
    printf("frames\t%d\n", c->nframes);
    printf("frame_time\t%.8f s (%.6g fps)\n", c->frame_time, 1.0 / c->frame_time);
    printf("duration\t%.6g s\n", c->nframes * c->frame_time);
    printf("length_unit\t%.9g m (%s)\n", s->unit_m, unit_name(s->unit_m));
    printf("up_axis\t%s\n", axis_name(s->up));
    double hf = frame_height(c);
    if (s->unit_m > 0) printf("height\t%.6g units (%.4g m, median over frames; rest pose %.6g)\n", hf, hf * s->unit_m, h);
    else printf("height\t%.6g units (median over frames; rest pose %.6g)\n", hf, h);
}

static int print_model(const char *path)
{
    gpm_model_t *m = NULL;
    int rc = gpm_model_load(path, &m);
    if (rc < 0) return rc;
    double ft = m->layout.frame_time;
    int *act = gpm_malloc((size_t)(m->nseq ? m->nseq : 1), sizeof(int));
    int nact = act ? gpm_model_seq_actions(m, act) : GPM_ENOMEM;
    if (nact < 0) {
        free(act);
        gpm_model_destroy(&m);
        return nact;
    }
    printf("file\t%s\n", path);
    printf("format\tgpmgm model (version %d)\n", m->version);
    printf("stage\t%s\n", gpm_model_stage_name(m->stage));
    if (ft > 0) printf("frame_time\t%.8f s (%.6g fps)\n", ft, 1.0 / ft);
    printf("actions\t%d\n", nact);
    for (int a = 0; a < nact; a++) {
        int nseq = 0, nfr = 0;
        const char *name = NULL;
        for (int s = 0; s < m->nseq; s++)
            if (act[s] == a) nseq++, nfr += m->seq[s].nframes, name = m->seq[s].action;
        printf("action\t%d\t%s\t%d sequence%s, %d frames", a + 1, name, nseq, nseq == 1 ? "" : "s", nfr);
        if (ft > 0) printf(", %.3f s", nfr * ft);
        printf("\n");
    }
    for (int s = 0; s < m->nseq; s++) {
        const gpm_model_seq_t *S = &m->seq[s];
        printf("sequence\t%d\t%s\t%s\t%d frames", s + 1, S->action, S->source ? S->source : "-", S->nframes);
        if (S->first >= 1) printf(" (source frames %d-%d)", S->first, S->last);
        printf("\n");
    }
    printf("latent\t%d points x %d dims\n", m->X.rows, m->X.cols);
    printf("observation_dims\t%d\n", m->D);
    if (m->skel) printf("skeleton\t%d joints\n", m->skel->njoints);
    printf("approx\t%s", gpm_approx_name(m->approx) ? gpm_approx_name(m->approx) : "?");
    if (GPM_APPROX_IS_SPARSE(m->approx)) printf(" (%d inducing points for f_O, %d for f_D)", m->U.rows, m->Ud.rows);
    printf("\n");
    printf("theta\t%.6g %.6g %.6g (f_O: inverse width, variance, noise precision)\n", m->theta[0], m->theta[1],
           m->theta[2]);
    printf("thetad\t%.6g %.6g %.6g %.6g (f_D: linear, inverse width, RBF variance, precision)\n", m->thetad[0],
           m->thetad[1], m->thetad[2], m->thetad[3]);
    printf("fit\t%d iterations, objective %.10g -> %.10g, seed %lu\n", m->fit.iterations, m->fit.objective_start,
           m->fit.objective_end, m->fit.seed);
    if (m->fit.command && *m->fit.command) printf("command\t%s\n", m->fit.command);
    if (m->stage >= GPM_STAGE_ENDPOINTS) printf("endpoints\t%d\n", m->nendpoints);
    if (m->stage >= GPM_STAGE_CONSTRAINED) printf("constraints\t%d\n", m->nconstraints);
    if (m->stage >= GPM_STAGE_INTERPOLATED) printf("candidates\t%d\n", m->ncandidates);
    if (m->stage >= GPM_STAGE_GRAPH) {
        printf("paths\t%d\n", m->npaths);
        for (int k = 0; k < m->npaths; k++) {
            const gpm_model_path_t *P = &m->paths[k];
            int okf = P->from >= 0 && P->from < m->nseq, okt = P->to >= 0 && P->to < m->nseq;
            printf("path\t%d\t%s -> %s\t%d nodes", k + 1, okf ? m->seq[P->from].action : "?",
                   okt ? m->seq[P->to].action : "?", P->nnodes);
            if (ft > 0) printf(", %.3f s", P->nnodes * ft);
            printf(", cost %.6g\n", P->cost);
        }
    }
    if (m->stage >= GPM_STAGE_REFIT)
        printf("refit\t%d training rows + %d transition rows, f_D inverse width %.6g\n", m->refit.nbase,
               m->refit.X.rows - m->refit.nbase, m->refit.thetad[1]);
    free(act);
    gpm_model_destroy(&m);
    return 0;
}

/* World joint positions of every frame, for checks against other tools (make check-blender). */
static int write_positions(const char *path, const gpm_clip_t *c)
{
    const gpm_skeleton_t *s = c->skel;
    gpm_str_t out = GPM_STR_INIT;
    double *pos = gpm_malloc((size_t)s->njoints * 3, sizeof(double));
    int rc = pos ? gpm_str_puts(&out, "frame\tjoint\tx\ty\tz\n") : GPM_ENOMEM;
    for (int f = 0; rc == 0 && f < c->nframes; f++) {
        gpm_skeleton_fk(s, c->data + (size_t)f * (size_t)s->nchan, pos, NULL);
        for (int j = 0; rc == 0 && j < s->njoints; j++)
            rc = gpm_str_printf(&out, "%d\t%s\t%.9g\t%.9g\t%.9g\n", f + 1, s->joints[j].name, pos[3 * j],
                                pos[3 * j + 1], pos[3 * j + 2]);
    }
    if (rc == 0) rc = gpm_file_save(path, out.s, out.l);
    gpm_str_free(&out);
    free(pos);
    return rc;
}

int gpm_cmd_info(int argc, char **argv)
{
    static const struct option longopts[] = {GPM_MOCAP_LONGOPTS, {"positions", required_argument, NULL, 3201},
                                             {"help", no_argument, NULL, 'h'}, {NULL, 0, NULL, 0}};
    const char *positions = NULL;
    gpm_mocap_opts_t mo;
    int c, rc, status = GPM_EXIT_OK;

    gpm_mocap_opts_init(&mo);
    optind = 1;
    while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
        int r = gpm_mocap_opt("info", c, optarg, &mo);
        if (r > 0) continue;
        if (r < 0) return GPM_EXIT_USAGE;
        if (c == 'h') {
            usage(stdout);
            return GPM_EXIT_OK;
        }
        if (c == 3201) {
            positions = optarg;
            continue;
        }
        return gpm_cli_bad_option("info", argv);
    }
    if (optind >= argc) return gpm_cli_usage("info", "expected at least one clip");
    if (positions && argc - optind != 1) return gpm_cli_usage("info", "--positions takes exactly one clip");
    if (positions && (rc = gpm_cli_check_out_file("info", "--positions", positions, 0)) != 0) return rc;
    if (positions && gpm_mocap_kind(argv[optind]) == GPM_MOCAP_MODEL)
        return gpm_cli_usage("info", "--positions takes a clip, not a model file");
    for (int i = optind; i < argc; i++) {
        gpm_clip_t *clip = NULL;
        if (gpm_mocap_kind(argv[i]) == GPM_MOCAP_MODEL) {
            if (i > optind) printf("\n");
            if ((rc = print_model(argv[i])) < 0) status = gpm_cli_fail("info", rc);
            continue;
        }
        rc = gpm_mocap_read(argv[i], &mo, &clip);
        if (rc < 0) {
            status = gpm_cli_fail("info", rc);
            continue;
        }
        if (i > optind) printf("\n");
        print_info(argv[i], clip);
        if (positions && (rc = write_positions(positions, clip)) < 0) status = gpm_cli_fail("info", rc);
        gpm_clip_destroy(clip);
    }
    return status;
}
