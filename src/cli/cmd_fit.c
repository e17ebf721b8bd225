/* cmd_fit.c: `gpmgm fit`: fit a GPDM to a matrix of observations and save the model. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "commands.h"
#include "gpdm.h"
#include "matrix_text.h"
#include "model.h"
#include "pipeline.h"
#include "version.h"

#define CMD "fit"

static void usage(FILE *fp)
{
    gpm_gpdm_opts_t d;
    gpm_pipeline_opts_t pd;
    gpm_gpdm_opts_init(&d);
    gpm_pipeline_opts_init(&pd);
    fprintf(fp,
            "Usage: gpmgm fit --matrix Y.txt [options] -o MODEL.xml\n"
            "       gpmgm fit (--action LABEL CLIP... [--action ...] | --actions FILE) [options] -o MODEL.xml\n"
            "\n"
            "Matrix form: fit a Gaussian Process Dynamical Model (MAP, L-BFGS) to the rows of a plain-text matrix\n"
            "(one frame per line, blank-separated numbers, '#' comment lines). The columns are centred\n"
            "here; their means are stored in the model's layout, the raw rows as Y. Prints\n"
            "'objective start=F0 end=F1' on stderr.\n\n"
            "Matrix form options:\n"
            "      --matrix FILE     observations, N x D (.gz ok)\n"
            "      --segments LIST   0-based first rows of the sequences, e.g. 0,249 [0]\n"
            "      --init-x FILE     start latent points (N x q) instead of the whitened PCA\n"
            "      --dims N          latent dimensions q [%d]\n"
            "      --objective O     fixed: theta and thetad held, only X fitted; reference: the\n"
            "                        reference GPDM's MAP, every hyperparameter but theta's B learnt [%s]\n"
            "      --theta A,B,C     observation kernel: inverse width, variance (held), precision\n"
            "                        [fixed: %g,%g,%g; reference: start at 1,1,e]\n"
            "      --thetad A,B,C,D  dynamics: linear, inverse width, RBF variance, precision\n"
            "                        [fixed: %g,%g,%g,%g; reference: start at 0.9,1,0.1,e]\n"
            "      --lambda L        dynamics weight [%g]\n"
            "      --balanced        lambda = D/q (balanced GPDM)\n"
            "      --iters N         L-BFGS iterations; 0 only evaluates the start [%d]\n"
            "      --tol T           stop when f fell by < T*max(1,|f|) over 10 iterations; 0 off [%g]\n"
            "      --stop-at F       stop once the objective is <= F [off]\n"
            "      --memory M        L-BFGS corrections [%d]\n"
            "      --init-noise S    add N(0, S^2) noise (seeded by --seed) to the PCA start [%g]\n"
            "      --approx A        f_O, f_D GPs: dense, dtc, fitc, vfe; auto: dense up to %d rows [%s]\n"
            "      --inducing M      inducing points of a sparse fit [%d]\n",
            d.q, d.objective == GPM_GPDM_OBJ_FIXED ? "fixed" : "reference", d.theta_fixed[0], d.theta_fixed[1],
            d.theta_fixed[2], d.thetad_fixed[0], d.thetad_fixed[1], d.thetad_fixed[2], d.thetad_fixed[3], d.lambda, d.iters,
            d.tol, d.memory, d.init_noise, GPM_APPROX_AUTO_MAX_DENSE, gpm_approx_name(pd.approx), pd.inducing);
    fputs("\nClip form: one GPDM over clips grouped by action (the pipeline's first stage).\n", fp);
    gpm_cmd_fit_clips_help(fp);
    fputs("\nCommon options:\n", fp);
    fputs(GPM_COMMON_HELP_CLIPS, fp);
}

/* n comma-separated finite numbers, all > 0 when positive is set. */
static int parse_list(const char *s, double *out, int n, int positive)
{
    char buf[512];
    if (strlen(s) >= sizeof buf) return -1;
    strcpy(buf, s);
    char *p = buf;
    for (int i = 0; i < n; i++) {
        char *comma = strchr(p, ',');
        if ((comma != NULL) != (i < n - 1)) return -1;
        if (comma) *comma = '\0';
        if (gpm_cli_parse_double(p, &out[i]) < 0 || (positive && !(out[i] > 0.0))) return -1;
        p = comma ? comma + 1 : p;
    }
    return 0;
}

static int parse_segments(const char *s, int **starts, int *n)
{
    int cap = 1;
    for (const char *p = s; *p; p++) cap += *p == ',';
    int *v = malloc((size_t)cap * sizeof *v);
    if (!v) return -1;
    char *buf = strdup(s);
    if (!buf) {
        free(v);
        return -1;
    }
    int k = 0;
    for (char *tok = buf, *next; tok; tok = next) {
        next = strchr(tok, ',');
        if (next) *next++ = '\0';
        long x;
        if (gpm_cli_parse_long(tok, 0, 2147483647L, &x) < 0 || (k > 0 && x <= v[k - 1])) {
            free(v);
            free(buf);
            return -1;
        }
        v[k++] = (int)x;
    }
    free(buf);
    *starts = v;
    *n = k;
    return 0;
}

/* Fill a model record from the fitted problem (raw rows as Y, the mean in the layout). */
static int save_model(const char *path, const char *matrix_path, const gpm_mat_t *Yraw, const gpm_gpdm_t *m,
                      const gpm_gpdm_fit_t *r, const gpm_common_opts_t *co)
{
    int rc = GPM_ENOMEM;
    gpm_model_t *md = gpm_model_init();
    if (!md) return GPM_ENOMEM;
    md->stage = GPM_STAGE_FIT;
    md->fit.objective_start = r->f_start;
    md->fit.objective_end = r->f_end;
    md->fit.iterations = r->iterations;
    md->fit.seed = co->seed;
    if (!co->no_provenance) {
        if (!(md->fit.command = gpm_strdup(gpm_cli_command_line())) || !(md->fit.tool_version = gpm_strdup(GPM_VERSION)))
            goto done;
    }
    md->layout.nfull = md->layout.ndims = m->D;
    md->layout.keep = gpm_malloc((size_t)m->D, sizeof *md->layout.keep);
    md->layout.mean = gpm_malloc((size_t)m->D, sizeof *md->layout.mean);
    md->W = gpm_malloc((size_t)m->D, sizeof *md->W);
    md->seq = gpm_calloc((size_t)m->nseq, sizeof *md->seq);
    if (!md->layout.keep || !md->layout.mean || !md->W || !md->seq) goto done;
    md->layout.frame_time = 0.0;
    md->layout.traj_joint = -1;
    for (int d = 0; d < m->D; d++) {
        md->layout.keep[d] = d;
        md->layout.mean[d] = m->mean[d];
        md->W[d] = m->W[d];
    }
    md->D = m->D;
    md->nseq = m->nseq;
    for (int s = 0; s < m->nseq; s++) {
        char label[32];
        snprintf(label, sizeof label, "seq%d", s + 1);
        gpm_model_seq_t *S = &md->seq[s];
        S->start = m->seq_start[s];
        S->nframes = (s + 1 < m->nseq ? m->seq_start[s + 1] : m->N) - S->start;
        if (!(S->action = gpm_strdup(label)) || !(S->source = gpm_strdup(matrix_path))) goto done;
    }
    if ((rc = gpm_mat_dup(&md->Y, Yraw)) < 0 || (rc = gpm_mat_dup(&md->X, &m->X)) < 0) goto done;
    memcpy(md->theta, m->theta, sizeof md->theta);
    memcpy(md->thetad, m->thetad, sizeof md->thetad);
    md->lambda = m->lambda;
    md->approx = m->approx;
    if (m->approx && ((rc = gpm_mat_dup(&md->U, &m->U)) < 0 || (rc = gpm_mat_dup(&md->Ud, &m->Ud)) < 0)) goto done;
    rc = gpm_model_save(path, md);
done:
    gpm_model_destroy(&md);
    return rc;
}

enum { O_MATRIX = 2001, O_SEGMENTS, O_INITX, O_DIMS, O_THETA, O_THETAD, O_LAMBDA, O_BALANCED, O_ITERS, O_TOL,
       O_STOPAT, O_MEMORY, O_NOISE, O_OBJECTIVE, O_APPROX, O_INDUCING };

int gpm_cmd_fit(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"matrix", required_argument, NULL, O_MATRIX},   {"segments", required_argument, NULL, O_SEGMENTS},
        {"init-x", required_argument, NULL, O_INITX},    {"dims", required_argument, NULL, O_DIMS},
        {"theta", required_argument, NULL, O_THETA},     {"thetad", required_argument, NULL, O_THETAD},
        {"lambda", required_argument, NULL, O_LAMBDA},   {"balanced", no_argument, NULL, O_BALANCED},
        {"iters", required_argument, NULL, O_ITERS},     {"tol", required_argument, NULL, O_TOL},
        {"stop-at", required_argument, NULL, O_STOPAT},  {"memory", required_argument, NULL, O_MEMORY},
        {"init-noise", required_argument, NULL, O_NOISE}, {"objective", required_argument, NULL, O_OBJECTIVE},
        {"approx", required_argument, NULL, O_APPROX},   {"inducing", required_argument, NULL, O_INDUCING},
        GPM_COMMON_LONGOPTS,
        {NULL, 0, NULL, 0}};
    gpm_common_opts_t co;
    gpm_gpdm_opts_t o;
    gpm_pipeline_opts_t po; /* the clip form's --approx and --inducing, their defaults and auto rule */
    const char *matrix = NULL, *initx = NULL, *segments = NULL;
    double theta[3], thetad[4];
    int have_theta = 0, have_thetad = 0, have_lambda = 0, c, r;
    long v;
    /* Clips grouped by action are the pipeline's fit stage (cmd_stage.c); this file keeps the
     * plain-matrix path. */
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--action") == 0 || strncmp(argv[i], "--action=", 9) == 0 ||
            strcmp(argv[i], "--actions") == 0 || strncmp(argv[i], "--actions=", 10) == 0)
            return gpm_cmd_fit_clips(argc, argv);
    gpm_common_opts_init(&co);
    gpm_gpdm_opts_init(&o);
    gpm_pipeline_opts_init(&po);
    optind = 1;
    while ((c = getopt_long(argc, argv, GPM_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        if ((r = gpm_cli_common_opt(CMD, c, optarg, &co)) > 0) continue;
        if (r < 0) return GPM_EXIT_USAGE;
        switch (c) {
        case 'h': usage(stdout); return GPM_EXIT_OK;
        case O_MATRIX: matrix = optarg; break;
        case O_SEGMENTS: segments = optarg; break;
        case O_INITX: initx = optarg; break;
        case O_DIMS:
            if (gpm_cli_int_opt(CMD, "dims", optarg, 1, 64, &o.q) < 0) return GPM_EXIT_USAGE;
            break;
        case O_THETA:
            if (parse_list(optarg, theta, 3, 1) < 0) return gpm_cli_usage(CMD, "--theta expects 3 positive numbers A,B,C, found '%s'", optarg);
            have_theta = 1;
            break;
        case O_THETAD:
            if (parse_list(optarg, thetad, 4, 1) < 0) return gpm_cli_usage(CMD, "--thetad expects 4 positive numbers A,B,C,D, found '%s'", optarg);
            have_thetad = 1;
            break;
        case O_LAMBDA:
            if (gpm_cli_parse_double(optarg, &o.lambda) < 0 || o.lambda < 0) return gpm_cli_usage(CMD, "--lambda expects a number >= 0, found '%s'", optarg);
            have_lambda = 1;
            break;
        case O_BALANCED: o.balanced = 1; break;
        case O_OBJECTIVE:
            if (strcmp(optarg, "fixed") == 0) o.objective = GPM_GPDM_OBJ_FIXED;
            else if (strcmp(optarg, "reference") == 0) o.objective = GPM_GPDM_OBJ_REFERENCE;
            else return gpm_cli_usage(CMD, "--objective expects fixed or reference, found '%s'", optarg);
            break;
        case O_ITERS:
            if (gpm_cli_parse_long(optarg, 0, 100000000L, &v) < 0) return gpm_cli_usage(CMD, "--iters expects an integer >= 0, found '%s'", optarg);
            o.iters = (int)v;
            break;
        case O_TOL:
            if (gpm_cli_parse_double(optarg, &o.tol) < 0 || o.tol < 0) return gpm_cli_usage(CMD, "--tol expects a number >= 0, found '%s'", optarg);
            break;
        case O_STOPAT:
            if (gpm_cli_parse_double(optarg, &o.f_stop) < 0) return gpm_cli_usage(CMD, "--stop-at expects a number, found '%s'", optarg);
            break;
        case O_MEMORY:
            if (gpm_cli_int_opt(CMD, "memory", optarg, 1, 1000, &o.memory) < 0) return GPM_EXIT_USAGE;
            break;
        case O_NOISE:
            if (gpm_cli_parse_double(optarg, &o.init_noise) < 0 || o.init_noise < 0) return gpm_cli_usage(CMD, "--init-noise expects a number >= 0, found '%s'", optarg);
            break;
        case O_APPROX:
            po.approx = gpm_approx_parse(optarg);
            if (po.approx < 0) return gpm_cli_usage(CMD, "--approx expects dense, dtc, fitc, vfe or auto, found '%s'", optarg);
            break;
        case O_INDUCING:
            if (gpm_cli_int_opt(CMD, "inducing", optarg, 1, 1000000, &po.inducing) < 0) return GPM_EXIT_USAGE;
            break;
        default: return gpm_cli_bad_option(CMD, argv);
        }
    }
    if (optind < argc) return gpm_cli_usage(CMD, "unexpected argument '%s'", argv[optind]);
    if (!matrix) return gpm_cli_usage(CMD, "--matrix is required (the clip path is not available yet)");
    if (!co.out) return gpm_cli_usage(CMD, "-o MODEL is required");
    if ((r = gpm_cli_check_out_file(CMD, "-o", co.out, 0)) != 0) return r;
    if (have_lambda && o.balanced) return gpm_cli_usage(CMD, "--lambda and --balanced exclude each other");
    o.seed = co.seed;
    o.verbosity = co.verbosity;
    if (gpm_gpdm_opts_check(&o) < 0) return gpm_cli_usage(CMD, "%s", gpm_last_error());
    /* the clip form's progress: a live line on a terminal, one line at the end (-v: every one) */
    gpm_cli_progress_begin();
    gpm_cli_apply(&co);

    int status, *starts = NULL, nseq = 1;
    gpm_mat_t Y = GPM_MAT_INIT, X0 = GPM_MAT_INIT;
    gpm_gpdm_t m;
    gpm_gpdm_fit_t res;
    memset(&m, 0, sizeof m);
    if (segments && parse_segments(segments, &starts, &nseq) < 0) {
        status = gpm_cli_usage(CMD, "--segments expects increasing non-negative row numbers, found '%s'", segments);
        goto done;
    }
    if ((r = gpm_matrix_text_read(matrix, &Y)) < 0) goto fail;
    if (initx && (r = gpm_matrix_text_read(initx, &X0)) < 0) goto fail;
    if (starts && starts[nseq - 1] >= Y.rows) {
        r = gpm_error(GPM_EUSAGE, "--segments: row %d is beyond the %d rows of %s", starts[nseq - 1], Y.rows, matrix);
        goto fail;
    }
    int approx = gpm_pipeline_approx(&po, Y.rows);
    if ((r = gpm_gpdm_init_approx(&m, &Y, nseq, starts, o.q, approx, approx ? (po.inducing < Y.rows ? po.inducing : Y.rows) : 0)) < 0) {
        gpm_error_wrap(r, "%s", matrix);
        goto fail;
    }
    if (initx) {
        if (X0.rows != m.N || X0.cols != m.q) {
            r = gpm_error(GPM_EDATA, "%s: expected %d x %d latent points, found %d x %d", initx, m.N, m.q, X0.rows, X0.cols);
            goto fail;
        }
        for (int k = 0; k < m.q; k++)
            for (int i = 0; i < m.N; i++) GPM_AT(&m.X, i, k) = GPM_AT(&X0, i, k);
    } else if ((r = gpm_gpdm_init_start(&m, &o)) < 0) {
        goto fail;
    }
    if ((r = gpm_gpdm_init_inducing(&m)) < 0) goto fail;
    /* under the fixed objective the values given are the ones held */
    if (have_theta) memcpy(o.objective == GPM_GPDM_OBJ_FIXED ? o.theta_fixed : m.theta, theta, sizeof theta);
    if (have_thetad) memcpy(o.objective == GPM_GPDM_OBJ_FIXED ? o.thetad_fixed : m.thetad, thetad, sizeof thetad);
    if (o.objective == GPM_GPDM_OBJ_FIXED) {
        memcpy(m.theta, o.theta_fixed, sizeof m.theta);
        memcpy(m.thetad, o.thetad_fixed, sizeof m.thetad);
    }
    if ((r = gpm_gpdm_fit(&m, &o, &res)) < 0) goto fail;
    if (co.verbosity >= 1) {
        fflush(stdout);
        fprintf(stderr, "objective start=%.16g end=%.16g\n", res.f_start, res.f_end);
    }
    if ((r = save_model(co.out, matrix, &Y, &m, &res, &co)) < 0) goto fail;
    if (co.verbosity >= 1)
        gpm_log(GPM_LOG_INFO, "fit: %d x %d rows, %d sequence(s), q = %d: %d iterations in %.3f s, peak RSS %.1f MB",
                m.N, m.D, m.nseq, m.q, res.iterations, res.wall_s, gpm_peak_rss() / 1048576.0);
    gpm_cli_stage_done("");
    status = GPM_EXIT_OK;
    goto done;
fail:
    status = gpm_cli_fail(CMD, r);
done:
    free(starts);
    gpm_mat_destroy(&Y);
    gpm_mat_destroy(&X0);
    gpm_gpdm_destroy(&m);
    return status;
}
