/* plot.c: SVG figures of a model (see plot.h). */
#include "plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "eval.h"
#include "model_lookup.h"
#include "rotation.h"

static const char *palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                "#9467bd", "#8c564b", "#e377c2", "#17becf"};
#define NPALETTE ((int)(sizeof palette / sizeof palette[0]))
/* Kept paths: darker colours than the actions', so a path stands out from the clips it joins. */
static const char *path_palette[] = {"#000000", "#6a3d9a", "#b15928", "#006d2c",
                                     "#08306b", "#a50f15", "#525252", "#dd3497"};
#define NPATHPAL ((int)(sizeof path_palette / sizeof path_palette[0]))
static const char *path_colour(int p) { return path_palette[p % NPATHPAL]; }

/* Round tick positions over [lo, hi]: a step of 1, 2 or 5 x 10^k giving 4 to 10 ticks; the first
 * tick and their count into *t0, *step, *n; the decimals that step needs into *dec. */
static void nice_ticks(double lo, double hi, double *t0, double *step, int *n, int *dec)
{
    double range = hi - lo;
    if (!(range > 0)) range = 1;
    double raw = range / 5, mag = pow(10, floor(log10(raw))), f = raw / mag;
    double s = (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * mag;
    *step = s;
    *t0 = ceil(lo / s - 1e-9) * s;
    *n = (int)floor((hi - *t0) / s + 1e-9) + 1;
    int d = (int)-floor(log10(s) + 1e-9);
    *dec = d > 0 ? d : 0;
}

void gpm_plot_opts_init(gpm_plot_opts_t *o)
{
    o->width = 900;
    o->height = 640;
    o->every = 3;
    o->lead = 9;
    o->figure_height = 150;
    o->context = NULL;
    o->clip = NULL;
    o->clip_lead_in = 0;
    o->clip_name = NULL;
    o->per_row = 10;
}

int gpm_plot_opts_check(const gpm_plot_opts_t *o)
{
    if (o->width < 200 || o->width > 20000 || o->height < 200 || o->height > 20000)
        return gpm_error(GPM_EUSAGE, "plot size must be in [200, 20000] pixels, found %d x %d", o->width, o->height);
    if (o->every < 1 || o->every > 10000)
        return gpm_error(GPM_EUSAGE, "frame spacing must be in [1, 10000], found %d", o->every);
    if (o->lead < 0 || o->lead > 10000)
        return gpm_error(GPM_EUSAGE, "lead frames must be in [0, 10000], found %d", o->lead);
    if (!(o->figure_height >= 20 && o->figure_height <= 2000))
        return gpm_error(GPM_EUSAGE, "figure height must be in [20, 2000] pixels, found %g", o->figure_height);
    if (o->per_row < 1 || o->per_row > 10000)
        return gpm_error(GPM_EUSAGE, "figures per row must be in [1, 10000], found %d", o->per_row);
    return 0;
}

static int put_num(gpm_str_t *s, double v) { return gpm_str_put_fixed(s, v, 2); }

static int put_xy(gpm_str_t *s, double x, double y)
{
    int rc;
    if ((rc = put_num(s, x)) < 0 || (rc = gpm_str_putc(s, ',')) < 0 || (rc = put_num(s, y)) < 0) return rc;
    return 0;
}

static int put_escaped(gpm_str_t *s, const char *t) { return gpm_str_put_xml(s, t); }

/* Distinct action labels in order of first appearance (gpm_model_seq_actions: act[s] = index of
 * sequence s's label), and their names. */
static int actions_of(const gpm_model_t *m, int *act, const char ***names, int *nact)
{
    const char **nm = gpm_malloc((size_t)m->nseq + 1, sizeof(char *));
    if (!nm) return GPM_ENOMEM;
    int n = gpm_model_seq_actions(m, act);
    if (n < 0) {
        free(nm);
        return n;
    }
    for (int s = m->nseq - 1; s >= 0; s--) nm[act[s]] = m->seq[s].action;
    *names = nm;
    *nact = n;
    return 0;
}

const char *gpm_plot_colour(int k) { return palette[(k % NPALETTE + NPALETTE) % NPALETTE]; }
static const char *colour(int k) { return gpm_plot_colour(k); }

/* Symmetric q x q eigen-decomposition by cyclic Jacobi (q is the latent dimension, tiny):
 * on return A's diagonal holds the eigenvalues and V's columns (row-major q x q) the vectors. */
static void jacobi(double *A, double *V, int q)
{
    for (int i = 0; i < q; i++)
        for (int j = 0; j < q; j++) V[i * q + j] = i == j;
    for (int sweep = 0; sweep < 100; sweep++) {
        double off = 0;
        for (int i = 0; i < q; i++)
            for (int j = i + 1; j < q; j++) off += A[i * q + j] * A[i * q + j];
        if (off < 1e-30) break;
        for (int p = 0; p < q; p++)
            for (int r = p + 1; r < q; r++) {
                double apr = A[p * q + r];
                if (fabs(apr) < 1e-300) continue;
                double th = (A[r * q + r] - A[p * q + p]) / (2 * apr);
                double t = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1));
                double c = 1 / sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < q; k++) {
                    double akp = A[k * q + p], akr = A[k * q + r];
                    A[k * q + p] = c * akp - s * akr;
                    A[k * q + r] = s * akp + c * akr;
                }
                for (int k = 0; k < q; k++) {
                    double apk = A[p * q + k], ark = A[r * q + k];
                    A[p * q + k] = c * apk - s * ark;
                    A[r * q + k] = s * apk + c * ark;
                }
                for (int k = 0; k < q; k++) {
                    double vkp = V[k * q + p], vkr = V[k * q + r];
                    V[k * q + p] = c * vkp - s * vkr;
                    V[k * q + r] = s * vkp + c * vkr;
                }
            }
    }
}

typedef struct {
    int q;
    double mean[64];
    double axis[2][64];
    double share[2];          /* fraction of the variance along each axis */
    double x0, y0, scale;     /* data -> pixels */
    double left, top, pw, ph; /* plot area */
    double cx, cy;            /* data centre of the box */
} proj_t;

static void project(const proj_t *P, const double *x, double *u, double *v)
{
    double a = 0, b = 0;
    for (int d = 0; d < P->q; d++) {
        a += (x[d] - P->mean[d]) * P->axis[0][d];
        b += (x[d] - P->mean[d]) * P->axis[1][d];
    }
    *u = a;
    *v = b;
}

static void to_px(const proj_t *P, double u, double v, double *px, double *py)
{
    *px = P->left + P->pw / 2 + (u - P->cx) * P->scale;
    *py = P->top + P->ph / 2 - (v - P->cy) * P->scale;
}

static int pca(const gpm_model_t *m, proj_t *P)
{
    int q = m->X.cols, N = m->X.rows;
    if (q > 64) return gpm_error(GPM_EUSAGE, "plot: latent dimension %d above 64", q);
    double A[64 * 64], V[64 * 64];
    memset(P, 0, sizeof *P);
    P->q = q;
    for (int d = 0; d < q; d++) {
        double s = 0;
        for (int r = 0; r < N; r++) s += GPM_AT(&m->X, r, d);
        P->mean[d] = s / N;
    }
    for (int a = 0; a < q; a++)
        for (int b = 0; b < q; b++) {
            double s = 0;
            for (int r = 0; r < N; r++) s += (GPM_AT(&m->X, r, a) - P->mean[a]) * (GPM_AT(&m->X, r, b) - P->mean[b]);
            A[a * q + b] = s / N;
        }
    jacobi(A, V, q);
    int order[64];
    for (int d = 0; d < q; d++) order[d] = d;
    /* Largest eigenvalue first; equal ones keep index order, so the result is deterministic. */
    for (int i = 1; i < q; i++)
        for (int j = i; j > 0 && A[order[j] * q + order[j]] > A[order[j - 1] * q + order[j - 1]]; j--) {
            int t = order[j];
            order[j] = order[j - 1];
            order[j - 1] = t;
        }
    double total = 0;
    for (int d = 0; d < q; d++) total += fmax(A[d * q + d], 0);
    for (int k = 0; k < 2 && k < q; k++) {
        int e = order[k], big = 0;
        for (int d = 1; d < q; d++)
            if (fabs(V[d * q + e]) > fabs(V[big * q + e]) + 1e-12) big = d;
        double sg = V[big * q + e] < 0 ? -1 : 1;
        for (int d = 0; d < q; d++) P->axis[k][d] = sg * V[d * q + e];
        P->share[k] = total > 0 ? fmax(A[e * q + e], 0) / total : 0;
    }
    return 0;
}

static int node_latent(const gpm_model_t *m, int node, double *x)
{
    return gpm_eval_node(m, node, NULL, x, NULL, NULL);
}

/* One legend row's swatch (a short line in the given stroke) and the opening of its label, so
 * the caller writes only the label text and "</text>". */
static int legend_swatch(gpm_str_t *out, double lx, double ly, const char *stroke, const char *width)
{
    int rc;
    if ((rc = gpm_str_puts(out, "<line x1=\"")) < 0 || (rc = put_num(out, lx)) < 0 ||
        (rc = gpm_str_puts(out, "\" y1=\"")) < 0 || (rc = put_num(out, ly + 6)) < 0 ||
        (rc = gpm_str_puts(out, "\" x2=\"")) < 0 || (rc = put_num(out, lx + 22)) < 0 ||
        (rc = gpm_str_puts(out, "\" y2=\"")) < 0 || (rc = put_num(out, ly + 6)) < 0 ||
        (rc = gpm_str_printf(out, "\" stroke=\"%s\" stroke-width=\"%s\"/>\n<text x=\"", stroke, width)) < 0 ||
        (rc = put_num(out, lx + 28)) < 0 || (rc = gpm_str_puts(out, "\" y=\"")) < 0 ||
        (rc = put_num(out, ly + 10)) < 0 ||
        (rc = gpm_str_puts(out, "\" font-family=\"sans-serif\" font-size=\"12\">")) < 0)
        return rc;
    return 0;
}

/* The context model cm (whose candidates are drawn) must hold the same samples as m, and every
 * latent set the same q dims. */
static int latent_check(const gpm_model_t *m, const gpm_model_t *cm, int q)
{
    if (m->stage >= GPM_STAGE_REFIT && m->refit.X.cols != q)
        return gpm_error(GPM_EDATA, "plot: refit latent points have %d dims, expected %d", m->refit.X.cols, q);
    if (cm != m && (cm->X.rows != m->X.rows || cm->X.cols != q))
        return gpm_error(GPM_EUSAGE, "plot: the candidates' model has %d x %d sample points, the model %d x %d",
                         cm->X.rows, cm->X.cols, m->X.rows, q);
    for (int d = 0; cm != m && d < q; d++)
        for (int r = 0; r < m->X.rows; r++)
            if (GPM_AT(&cm->X, r, d) != GPM_AT(&m->X, r, d))
                return gpm_error(GPM_EUSAGE, "plot: the candidates' model has other sample points (X[%d][%d]): "
                                             "not a stage of the same run", r, d);
    for (int c = 0; c < cm->ncandidates; c++)
        if (cm->candidates[c].latent.rows > 0 && cm->candidates[c].latent.cols != q)
            return gpm_error(GPM_EDATA, "plot: candidate %d latent points have %d dims, expected %d", c,
                             cm->candidates[c].latent.cols, q);
    return 0;
}

/* The projection's page placement P (box over everything drawn, plot area beside a legend of
 * width *legend_wp sized to its longest label). */
static int latent_layout(const gpm_model_t *m, const gpm_model_t *cm, const gpm_plot_opts_t *o, proj_t *P,
                         double *legend_wp)
{
    int rc, q = m->X.cols;
    double x[64];
    /* Bounding box over everything drawn. */
    double umin = INFINITY, umax = -INFINITY, vmin = INFINITY, vmax = -INFINITY, u, v;
#define GROW(u_, v_) do { umin = fmin(umin, u_); umax = fmax(umax, u_); vmin = fmin(vmin, v_); vmax = fmax(vmax, v_); } while (0)
    for (int r = 0; r < m->X.rows; r++) {
        for (int d = 0; d < q; d++) x[d] = GPM_AT(&m->X, r, d);
        project(P, x, &u, &v);
        GROW(u, v);
    }
    for (int c = 0; c < cm->ncandidates; c++)
        for (int r = 0; r < cm->candidates[c].latent.rows; r++) {
            for (int d = 0; d < q; d++) x[d] = GPM_AT(&cm->candidates[c].latent, r, d);
            project(P, x, &u, &v);
            GROW(u, v);
        }
    for (int p = 0; p < m->npaths; p++)
        for (int k = 0; k < m->paths[p].nnodes; k++) {
            if ((rc = node_latent(m, m->paths[p].nodes[k], x)) < 0) return rc;
            project(P, x, &u, &v);
            GROW(u, v);
        }
#undef GROW
    double W = o->width, H = o->height;
    P->left = 70;
    P->top = 40;
    /* Legend width from its longest label (about 6.4 px per character at 12 px sans-serif). */
    size_t longest = strlen("interpolated candidates");
    for (int sq = 0; sq < m->nseq; sq++)
        if (m->seq[sq].action && strlen(m->seq[sq].action) > longest) longest = strlen(m->seq[sq].action);
    for (int p = 0; p < m->npaths; p++) {
        const gpm_model_path_t *Pa = &m->paths[p];
        size_t l = 36; /* "path N: " + " -> " + " (rank N, N nodes)" */
        if (Pa->from >= 0 && Pa->from < m->nseq && m->seq[Pa->from].action) l += strlen(m->seq[Pa->from].action);
        if (Pa->to >= 0 && Pa->to < m->nseq && m->seq[Pa->to].action) l += strlen(m->seq[Pa->to].action);
        if (l > longest) longest = l;
    }
    double legend_w = 44 + 6.4 * (double)longest;
    if (legend_w > W / 2) legend_w = W / 2;
    *legend_wp = legend_w;
    P->pw = W - P->left - legend_w - 30;
    P->ph = H - P->top - 60;
    double ru = umax - umin, rv = vmax - vmin;
    if (!(ru > 1e-12)) ru = 1e-12;
    if (!(rv > 1e-12)) rv = 1e-12;
    P->scale = fmin(P->pw / (ru * 1.08), P->ph / (rv * 1.08));
    P->cx = (umin + umax) / 2;
    P->cy = (vmin + vmax) / 2;
    return 0;
}

/* Writers for the SVG helpers below: each returns the first failure. */
#define S(str) do { if ((rc = gpm_str_puts(out, str)) < 0) return rc; } while (0)
#define F(...) do { if ((rc = gpm_str_printf(out, __VA_ARGS__)) < 0) return rc; } while (0)
#define N(val) do { if ((rc = put_num(out, val)) < 0) return rc; } while (0)
#define XY(a, b) do { if ((rc = put_xy(out, a, b)) < 0) return rc; } while (0)
#define E(str) do { if ((rc = put_escaped(out, str)) < 0) return rc; } while (0)

/* The document head, the plot frame with its ticks, the axis labels and the title. */
static int latent_frame(gpm_str_t *out, const gpm_model_t *m, const gpm_model_t *cm, const gpm_plot_opts_t *o,
                        const proj_t *P)
{
    int rc;
    S("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    F("<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\">\n",
      o->width, o->height, o->width, o->height);
    S("<title>gpmgm latent space</title>\n");
    S("<defs>\n<marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"4\" markerHeight=\"4\" "
      "orient=\"auto\" markerUnits=\"strokeWidth\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#000000\"/></marker>\n"
      "<marker id=\"dot\" viewBox=\"0 0 10 10\" refX=\"5\" refY=\"5\" markerWidth=\"3\" markerHeight=\"3\" "
      "markerUnits=\"strokeWidth\"><circle cx=\"5\" cy=\"5\" r=\"4\" fill=\"#ffffff\" stroke=\"#000000\" stroke-width=\"2\"/></marker>\n"
      );
    for (int k = 0; k < NPATHPAL && k < m->npaths; k++)
        F("<marker id=\"arrow%d\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"4\" markerHeight=\"4\" "
          "orient=\"auto\" markerUnits=\"strokeWidth\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"%s\"/></marker>\n",
          k, path_colour(k));
    S("</defs>\n");
    F("<rect x=\"0\" y=\"0\" width=\"%d\" height=\"%d\" fill=\"#ffffff\"/>\n", o->width, o->height);
    /* Frame, ticks, axis labels. */
    S("<rect x=\"");
    N(P->left);
    S("\" y=\"");
    N(P->top);
    S("\" width=\"");
    N(P->pw);
    S("\" height=\"");
    N(P->ph);
    S("\" fill=\"none\" stroke=\"#444444\" stroke-width=\"1\"/>\n");
    for (int axis = 0; axis < 2; axis++) {
        /* the data range the frame shows along this axis, ticked at round values */
        double half = (axis == 0 ? P->pw : P->ph) / 2 / P->scale, c = axis == 0 ? P->cx : P->cy, t0, step;
        int nt, dec;
        nice_ticks(c - half, c + half, &t0, &step, &nt, &dec);
        for (int k = 0; k < nt; k++) {
            double val = t0 + k * step, px, py;
            if (fabs(val) < step * 1e-6) val = 0; /* no "-0" */
            to_px(P, axis == 0 ? val : P->cx, axis == 0 ? P->cy : val, &px, &py);
            if (axis == 0) {
                F("<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#444444\" stroke-width=\"1\"/>\n", px,
                  P->top + P->ph, px, P->top + P->ph + 4);
                F("<text x=\"%.2f\" y=\"%.2f\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"middle\">%.*f</text>\n",
                  px, P->top + P->ph + 16, dec, val);
            } else {
                F("<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"#444444\" stroke-width=\"1\"/>\n",
                  P->left - 4, py, P->left, py);
                F("<text x=\"%.2f\" y=\"%.2f\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"end\">%.*f</text>\n",
                  P->left - 6, py + 4, dec, val);
            }
        }
    }
    S("<text x=\"");
    N(P->left + P->pw / 2);
    S("\" y=\"");
    N(P->top + P->ph + 40);
    F("\" font-family=\"sans-serif\" font-size=\"13\" text-anchor=\"middle\">latent PC1 (%.1f%% of variance)</text>\n",
      100 * P->share[0]);
    S("<text x=\"18\" y=\"");
    N(P->top + P->ph / 2);
    S("\" font-family=\"sans-serif\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(-90 18,");
    N(P->top + P->ph / 2);
    F(")\">latent PC2 (%.1f%% of variance)</text>\n", 100 * P->share[1]);
    S("<text x=\"");
    N(P->left);
    F("\" y=\"24\" font-family=\"sans-serif\" font-size=\"15\">latent space: %d samples, %d candidates, %d kept paths (stage ",
      m->X.rows, cm->ncandidates, m->npaths);
    E(gpm_model_stage_name(m->stage) ? gpm_model_stage_name(m->stage) : "?");
    S(")</text>\n");
    return 0;
}

/* The candidates (faint), each action's sample curves, and the kept paths with their numbers;
 * *anycandp: whether any candidate was drawn. */
static int latent_curves(gpm_str_t *out, const gpm_model_t *m, const gpm_model_t *cm, const proj_t *P,
                         const int *act, const char **names, int nact, int *anycandp)
{
    int rc, q = m->X.cols;
    double x[64], u, v;
    /* Candidates first, so that samples and paths are drawn over them. */
    int anycand = 0;
    for (int c = 0; c < cm->ncandidates; c++) anycand |= cm->candidates[c].latent.rows > 0;
    *anycandp = anycand;
    if (anycand) {
        /* Hundreds of candidates would hide the samples unless drawn faint. */
        F("<path class=\"candidates\" fill=\"none\" stroke=\"#a0a0a0\" stroke-width=\"%s\" stroke-opacity=\"%s\" d=\"",
          cm->ncandidates > 50 ? "0.5" : "1", cm->ncandidates > 50 ? "0.45" : "0.9");
        for (int c = 0; c < cm->ncandidates; c++)
            for (int r = 0; r < cm->candidates[c].latent.rows; r++) {
                double px, py;
                for (int d = 0; d < q; d++) x[d] = GPM_AT(&cm->candidates[c].latent, r, d);
                project(P, x, &u, &v);
                to_px(P, u, v, &px, &py);
                S(r == 0 ? (c == 0 ? "M" : " M") : " L");
                XY(px, py);
            }
        S("\"/>\n");
    }
    for (int a = 0; a < nact; a++) {
        S("<path class=\"action\" data-action=\"");
        E(names[a]);
        F("\" fill=\"none\" stroke=\"%s\" stroke-width=\"1.3\" stroke-linejoin=\"round\" d=\"", colour(a));
        int first = 1;
        for (int s = 0; s < m->nseq; s++) {
            if (act[s] != a) continue;
            for (int k = 0; k < m->seq[s].nframes; k++) {
                int r = m->seq[s].start + k;
                double px, py;
                if (r < 0 || r >= m->X.rows) continue;
                for (int d = 0; d < q; d++) x[d] = GPM_AT(&m->X, r, d);
                project(P, x, &u, &v);
                to_px(P, u, v, &px, &py);
                S(k == 0 ? (first ? "M" : " M") : " L");
                XY(px, py);
                first = 0;
            }
        }
        S("\"/>\n");
    }
    for (int p = 0; p < m->npaths; p++) {
        const gpm_model_path_t *Pa = &m->paths[p];
        double sx = 0, sy = 0;
        F("<polyline class=\"kept\" data-path=\"%d\" fill=\"none\" stroke=\"%s\" stroke-width=\"2.6\" "
          "stroke-linejoin=\"round\" marker-start=\"url(#dot)\" marker-end=\"url(#arrow%d)\" points=\"", p + 1,
          path_colour(p), p % NPATHPAL);
        for (int k = 0; k < Pa->nnodes; k++) {
            double px, py;
            if ((rc = node_latent(m, Pa->nodes[k], x)) < 0) return rc;
            project(P, x, &u, &v);
            to_px(P, u, v, &px, &py);
            if (k) S(" ");
            XY(px, py);
            if (k == 0) {
                sx = px;
                sy = py;
            }
        }
        S("\"/>\n<text x=\"");
        N(sx + 5);
        S("\" y=\"");
        N(sy - 5);
        F("\" font-family=\"sans-serif\" font-size=\"11\" font-weight=\"bold\" fill=\"%s\">%d</text>\n", path_colour(p), p + 1);
    }
    return 0;
}

static int latent_legend(gpm_str_t *out, const gpm_model_t *m, const proj_t *P, double legend_w,
                         const char **names, int nact, int anycand)
{
    int rc;
    /* Legend. */
    double lx = P->left + P->pw + 16, ly = P->top + 8;
    int lines = nact + (anycand ? 1 : 0) + m->npaths;
    S("<rect x=\"");
    N(lx - 8);
    S("\" y=\"");
    N(ly - 8);
    S("\" width=\"");
    N(legend_w);
    S("\" height=\"");
    N(lines * 18 + 10);
    S("\" fill=\"#ffffff\" stroke=\"#888888\" stroke-width=\"0.8\"/>\n");
    for (int a = 0; a < nact; a++, ly += 18) {
        if ((rc = legend_swatch(out, lx, ly, colour(a), "2")) < 0) return rc;
        E(names[a]);
        S("</text>\n");
    }
    if (anycand) {
        if ((rc = legend_swatch(out, lx, ly, "#9a9a9a", "0.7")) < 0) return rc;
        S("interpolated candidates</text>\n");
        ly += 18;
    }
    for (int p = 0; p < m->npaths; p++, ly += 18) {
        const gpm_model_path_t *Pa = &m->paths[p];
        if ((rc = legend_swatch(out, lx, ly, path_colour(p), "2.6")) < 0) return rc;
        F("path %d: ", p + 1);
        E(Pa->from >= 0 && Pa->from < m->nseq ? m->seq[Pa->from].action : "?");
        S(" -&gt; ");
        E(Pa->to >= 0 && Pa->to < m->nseq ? m->seq[Pa->to].action : "?");
        F(" (rank %d, %d nodes)</text>\n", Pa->rank + 1, Pa->nnodes);
    }
    return 0;
}
#undef S
#undef F
#undef N
#undef XY
#undef E

int gpm_plot_latent(const gpm_model_t *m, const gpm_plot_opts_t *o, gpm_str_t *out)
{
    gpm_plot_opts_t defaults;
    proj_t P;
    int rc, q = m->X.cols, nact = 0, anycand = 0;
    int *act = NULL;
    const char **names = NULL;
    double legend_w = 0;
    if (!o) {
        gpm_plot_opts_init(&defaults);
        o = &defaults;
    }
    if ((rc = gpm_plot_opts_check(o)) < 0) return rc;
    if (m->X.rows < 1 || q < 1) return gpm_error(GPM_EUSAGE, "plot: model has no latent points");
    if ((rc = pca(m, &P)) < 0) return rc;
    /* cm: the model whose candidates are drawn; the same X, so the same projection */
    const gpm_model_t *cm = o->context ? o->context : m;
    if ((rc = latent_check(m, cm, q)) < 0) return rc;
    if ((rc = latent_layout(m, cm, o, &P, &legend_w)) < 0) return rc;
    if (!(act = gpm_malloc((size_t)m->nseq + 1, sizeof(int)))) return GPM_ENOMEM;
    if ((rc = actions_of(m, act, &names, &nact)) < 0) goto done;
    if ((rc = latent_frame(out, m, cm, o, &P)) < 0 || (rc = latent_curves(out, m, cm, &P, act, names, nact, &anycand)) < 0 ||
        (rc = latent_legend(out, m, &P, legend_w, names, nact, anycand)) < 0 || (rc = gpm_str_puts(out, "</svg>\n")) < 0)
        goto done;
    rc = 0;
done:
    free(act);
    free((void *)names);
    return rc;
}

/* ---- pose strip ---------------------------------------------------------------------------- */

/* What the strip's parts share: the T frames drawn (before source frames, the n path frames,
 * after target frames) and where each comes from, the joints' side-view points, the page. */
typedef struct {
    const gpm_model_t *m;
    const gpm_model_path_t *Pa;
    const gpm_plot_opts_t *o;
    const gpm_skeleton_t *sk;
    int path, n, T, before, after, fseg, frow, lseg, lrow;
    int *seg, *row, *kind;    /* per frame: segment (eval.h), row in it, 0 source 1 path 2 target */
    int *act;                 /* per sequence: action index (colour) */
    int up, fw, lat, tj;      /* up, forward and lateral axes; trajectory joint */
    double *pts;              /* T x njoints x (forward, up), each frame in its own heading frame */
    unsigned char *far;       /* per joint: on the body's far side, drawn faded */
    double fmin, fmax, umin, umax; /* bounds of the drawn frames' points */
    double sc, slot, left, top, W, H;
    int nfig;
    const char **col;         /* per frame: its figure's colour */
    unsigned char *cut;       /* per frame: a seam between the frame before and this one */
    double label_ft;          /* > 0: figures labelled with their time, frame x label_ft seconds;
                               * else with their frame relative to the first path frame */
    int per_row;              /* figures per row; rows row_h pixels apart */
    double row_h;
} strip_t;

/* The poses of the T frames into R (and where each comes from). */
static int strip_poses(strip_t *st, gpm_mat_t *R, double *pose)
{
    int rc, D = st->m->Y.cols;
    for (int t = 0; t < st->T; t++) {
        if (t < st->before || t >= st->before + st->n) {
            int s = t < st->before ? st->fseg : st->lseg;
            int r = t < st->before ? st->frow - st->before + t : st->lrow + 1 + (t - st->before - st->n);
            st->seg[t] = s;
            st->row[t] = r;
            st->kind[t] = t < st->before ? 0 : 2;
            for (int d = 0; d < D; d++) pose[d] = GPM_AT(&st->m->Y, st->m->seq[s].start + r, d);
        } else {
            if ((rc = gpm_eval_node(st->m, st->Pa->nodes[t - st->before], pose, NULL, &st->seg[t], &st->row[t])) < 0) return rc;
            st->kind[t] = 1;
        }
        for (int d = 0; d < D; d++) GPM_AT(R, t, d) = pose[d];
    }
    return 0;
}

/* Side view of every frame in its own heading frame, and the bounds of the frames drawn. */
static void strip_side_view(strip_t *st, const gpm_clip_t *clip, double *wpos, double *wrot)
{
    st->fmin = INFINITY, st->fmax = -INFINITY, st->umin = INFINITY, st->umax = -INFINITY;
    for (int t = 0; t < st->T; t++) {
        gpm_skeleton_fk(clip->skel, clip->data + (size_t)t * clip->skel->nchan, wpos, wrot);
        const double *Rr = wrot + 9 * st->tj;
        double dl = Rr[st->lat * 3 + st->fw], df = Rr[st->fw * 3 + st->fw]; /* R e_f, lateral and forward parts */
        double h = atan2(dl, df), ch = cos(h), sh = sin(h);
        for (int j = 0; j < st->sk->njoints; j++) {
            double pf = wpos[3 * j + st->fw] - wpos[3 * st->tj + st->fw], pl = wpos[3 * j + st->lat] - wpos[3 * st->tj + st->lat];
            /* R_up(-h): heading h turns forward towards lateral, so undo it. */
            double f = ch * pf + sh * pl;
            double uu = wpos[3 * j + st->up];
            st->pts[((size_t)t * st->sk->njoints + j) * 2] = f;
            st->pts[((size_t)t * st->sk->njoints + j) * 2 + 1] = uu;
            int above = 0; /* a static joint above the trajectory joint is not drawn */
            for (int a = st->sk->joints[st->tj].parent; a >= 0 && !above; a = st->sk->joints[a].parent) above = a == j;
            if (t % st->o->every == 0 && !above) {
                st->fmin = fmin(st->fmin, f);
                st->fmax = fmax(st->fmax, f);
                st->umin = fmin(st->umin, uu);
                st->umax = fmax(st->umax, uu);
            }
        }
    }
}

/* The side of the body away from the viewer (positive lateral in the rest pose) is drawn
 * faded, so that crossing limbs stay readable. */
static int strip_far_side(strip_t *st, double *wpos)
{
    double *rest = gpm_malloc((size_t)st->sk->nchan + 1, sizeof(double));
    st->far = gpm_calloc((size_t)st->sk->njoints + 1, 1);
    if (!rest || !st->far) {
        free(rest);
        return GPM_ENOMEM;
    }
    gpm_skeleton_rest_frame(st->sk, rest);
    gpm_skeleton_fk(st->sk, rest, wpos, NULL);
    double thr = 0.01 * gpm_skeleton_height(st->sk);
    for (int j = 0; j < st->sk->njoints; j++) st->far[j] = wpos[3 * j + st->lat] - wpos[3 * st->tj + st->lat] > thr;
    free(rest);
    return 0;
}

/* The axes, the side view of every frame of drawn (st->T of them, skeleton st->sk) and the page:
 * figures st->o->every frames apart, per_row to a row (0: all in one), at least 620 pixels wide. */
static int strip_layout(strip_t *st, const gpm_clip_t *drawn, double *wpos, double *wrot, int per_row)
{
    int rc;
    const gpm_plot_opts_t *o = st->o;
    const gpm_model_t *m = st->m;
    const gpm_skeleton_t *sk = st->sk;
    st->up = sk->up;
    st->fw = (st->up + 1) % 3;
    st->lat = (st->up + 2) % 3;
    st->tj = m->layout.traj_joint >= 0 && m->layout.traj_joint < m->skel->njoints
                 ? gpm_skeleton_find(sk, m->skel->joints[m->layout.traj_joint].name)
                 : -1;
    if (st->tj < 0 || st->tj >= sk->njoints) st->tj = 0;
    strip_side_view(st, drawn, wpos, wrot);
    if ((rc = strip_far_side(st, wpos)) < 0) return rc;
    double height = st->umax - st->umin;
    if (!(height > 1e-9)) height = 1;
    st->sc = o->figure_height / height;
    st->slot = (st->fmax - st->fmin) * st->sc + 14;
    if (st->slot < 30) st->slot = 30;
    st->nfig = (st->T + o->every - 1) / o->every;
    st->per_row = per_row > 0 && per_row < st->nfig ? per_row : st->nfig;
    int rows = (st->nfig + st->per_row - 1) / st->per_row;
    st->row_h = o->figure_height + 60;
    st->left = 20;
    st->top = 60;
    st->W = st->left * 2 + st->per_row * st->slot;
    st->H = st->top + o->figure_height + 84 + (rows - 1) * st->row_h;
    if (st->W < 620) st->W = 620;
    return 0;
}

/* What a strip owns, and its two title lines. */
static void strip_free(strip_t *st, gpm_str_t *title, gpm_str_t *sub)
{
    gpm_str_free(title);
    gpm_str_free(sub);
    free(st->col);
    free(st->cut);
    free(st->seg);
    free(st->row);
    free(st->kind);
    free(st->act);
    free(st->pts);
    free(st->far);
}

/* Writers for the strip's SVG parts: each returns the first failure. */
#define S(str) do { if ((rc = gpm_str_puts(out, str)) < 0) return rc; } while (0)
#define F(...) do { if ((rc = gpm_str_printf(out, __VA_ARGS__)) < 0) return rc; } while (0)
#define N(val) do { if ((rc = put_num(out, val)) < 0) return rc; } while (0)
#define XY(a, b) do { if ((rc = put_xy(out, a, b)) < 0) return rc; } while (0)
#define E(str) do { if ((rc = put_escaped(out, str)) < 0) return rc; } while (0)
/* The document head, the two title lines (XML already escaped) and the ground line of each row. */
static int strip_head(gpm_str_t *out, const strip_t *st, const char *title, const char *subtitle)
{
    int rc;
    S("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    S("<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"");
    N(st->W);
    S("\" height=\"");
    N(st->H);
    S("\" viewBox=\"0 0 ");
    N(st->W);
    S(" ");
    N(st->H);
    S("\">\n<title>gpmgm transition strip</title>\n<rect x=\"0\" y=\"0\" width=\"");
    N(st->W);
    S("\" height=\"");
    N(st->H);
    S("\" fill=\"#ffffff\"/>\n");
    S("<text x=\"20\" y=\"20\" font-family=\"sans-serif\" font-size=\"15\">");
    S(title);
    S("</text>\n<text x=\"20\" y=\"36\" font-family=\"sans-serif\" font-size=\"11\">");
    S(subtitle);
    S("</text>\n");
    /* Ground line at the lowest drawn joint. */
    for (int r = 0; r * st->per_row < st->nfig; r++) {
        double ground = st->top + st->o->figure_height + r * st->row_h;
        S("<line x1=\"");
        N(st->left);
        S("\" y1=\"");
        N(ground);
        S("\" x2=\"");
        N(st->W - st->left);
        S("\" y2=\"");
        N(ground);
        S("\" stroke=\"#bbbbbb\" stroke-width=\"1\"/>\n");
    }
    return 0;
}

/* The path strip's title lines. */
static int strip_titles(const strip_t *st, gpm_str_t *title, gpm_str_t *sub)
{
    int rc;
    const gpm_model_t *m = st->m;
    if ((rc = gpm_str_printf(title, "path %d: ", st->path + 1)) < 0 ||
        (rc = gpm_str_put_xml(title, st->Pa->from >= 0 && st->Pa->from < m->nseq ? m->seq[st->Pa->from].action : "?")) < 0 ||
        (rc = gpm_str_puts(title, " -&gt; ")) < 0 ||
        (rc = gpm_str_put_xml(title, st->Pa->to >= 0 && st->Pa->to < m->nseq ? m->seq[st->Pa->to].action : "?")) < 0 ||
        (rc = gpm_str_printf(title, " (rank %d)", st->Pa->rank + 1)) < 0 ||
        (rc = gpm_str_printf(sub, "%d path frames, %d source and %d target frames around them; every %d frames; side view; ",
                             st->n, st->before, st->after, st->o->every)) < 0)
        return rc;
    if (!st->o->clip) return gpm_str_puts(sub, "the path's poses (before export's foot cleanup)");
    if ((rc = gpm_str_puts(sub, "the clip as written")) < 0) return rc;
    if (st->o->clip_name && ((rc = gpm_str_puts(sub, ", ")) < 0 || (rc = gpm_str_put_xml(sub, st->o->clip_name)) < 0))
        return rc;
    return 0;
}

/* Every drawn frame's figure (near and far side), its frame number, the seams between them,
 * and the closing note. */
static int strip_figures(gpm_str_t *out, const strip_t *st, const char *caption1, const char *caption2)
{
    int rc;
    int prev_t = -1;
    for (int k = 0; k < st->nfig; k++) {
        int t = k * st->o->every, c = k % st->per_row;
        double ground = st->top + st->o->figure_height + (k / st->per_row) * st->row_h, top = ground - st->o->figure_height;
        double cx = st->left + st->slot * c + (0 - st->fmin) * st->sc + 7;
        /* A seam between the previous drawn frame and this one. */
        if (prev_t >= 0) {
            int seam = 0;
            for (int u = prev_t; u < t; u++) seam |= st->cut[u + 1];
            if (seam) {
                double sx = st->left + st->slot * c;
                S("<line class=\"seam\" x1=\"");
                N(sx);
                S("\" y1=\"");
                N(top - 8);
                S("\" x2=\"");
                N(sx);
                S("\" y2=\"");
                N(ground + 30);
                S("\" stroke=\"#e00000\" stroke-width=\"1.2\" stroke-dasharray=\"5,4\"/>\n<text x=\"");
                N(sx);
                S("\" y=\"");
                N(top - 12);
                S("\" font-family=\"sans-serif\" font-size=\"10\" fill=\"#e00000\" text-anchor=\"middle\">seam</text>\n");
            }
        }
        prev_t = t;
        const char *col = st->col[t];
        for (int side = 1; side >= 0; side--) {
            F("<path class=\"%s\" data-frame=\"%d\" fill=\"none\" stroke=\"%s\" stroke-width=\"2\" "
              "stroke-linecap=\"round\"%s d=\"", side ? "pose-far" : "pose", t - st->before, col,
              side ? " stroke-opacity=\"0.4\"" : "");
            int firstseg = 1;
            for (int j = 0; j < st->sk->njoints; j++) {
                int pj = st->sk->joints[j].parent;
                if (pj < 0 || st->far[j] != side) continue;
                /* a bone from a joint above the trajectory joint (Bandai's static joint_Root at
                 * the origin) would cross the page: each figure stands in its own heading frame */
                int above = 0;
                for (int a = st->sk->joints[st->tj].parent; a >= 0 && !above; a = st->sk->joints[a].parent) above = a == pj;
                if (above) continue;
                const double *a = st->pts + ((size_t)t * st->sk->njoints + pj) * 2, *b = st->pts + ((size_t)t * st->sk->njoints + j) * 2;
                S(firstseg ? "M" : " M");
                XY(cx + a[0] * st->sc, ground - (a[1] - st->umin) * st->sc);
                S(" L");
                XY(cx + b[0] * st->sc, ground - (b[1] - st->umin) * st->sc);
                firstseg = 0;
            }
            S("\"/>\n");
        }
        S("<text x=\"");
        N(cx);
        S("\" y=\"");
        N(ground + 18);
        if (st->label_ft > 0)
            F("\" font-family=\"sans-serif\" font-size=\"10\" text-anchor=\"middle\">%.1f</text>\n", t * st->label_ft);
        else
            F("\" font-family=\"sans-serif\" font-size=\"10\" text-anchor=\"middle\">%d</text>\n", t - st->before);
    }
    /* the caption in two lines, so it fits the narrowest strip */
    S("<text x=\"20\" y=\"");
    N(st->H - 26);
    S("\" font-family=\"sans-serif\" font-size=\"11\">");
    S(caption1);
    S("</text>\n<text x=\"20\" y=\"");
    N(st->H - 12);
    S("\" font-family=\"sans-serif\" font-size=\"11\">");
    S(caption2);
    S("</text>\n");
    S("</svg>\n");
    return 0;
}
#undef S
#undef F
#undef N
#undef XY
#undef E

int gpm_plot_strip(const gpm_model_t *m, int path, const gpm_plot_opts_t *o, gpm_str_t *out)
{
    gpm_plot_opts_t defaults;
    int rc = 0, nact = 0;
    const char **names = NULL;
    double *pose = NULL, *wpos = NULL, *wrot = NULL;
    gpm_mat_t R = GPM_MAT_INIT;
    gpm_clip_t *clip = NULL;
    gpm_str_t title = GPM_STR_INIT, sub = GPM_STR_INIT;
    strip_t st;
    memset(&st, 0, sizeof st);
    if (!o) {
        gpm_plot_opts_init(&defaults);
        o = &defaults;
    }
    if ((rc = gpm_plot_opts_check(o)) < 0) return rc;
    if (m->stage < GPM_STAGE_GRAPH || path < 0 || path >= m->npaths)
        return gpm_error(GPM_EUSAGE, "plot: no kept path %d (the model has %d)", path,
                         m->stage >= GPM_STAGE_GRAPH ? m->npaths : 0);
    if (!m->skel || m->layout.nfull == 0 || m->Y.rows == 0 || m->Y.cols != m->layout.ndims)
        return gpm_error(GPM_EUSAGE, "plot: a strip needs a skeleton, a feature layout and training poses");
    const gpm_model_path_t *Pa = &m->paths[path];
    const gpm_skeleton_t *sk = m->skel;
    int D = m->Y.cols, n = Pa->nnodes;
    st.m = m;
    st.Pa = Pa;
    st.o = o;
    st.sk = sk;
    st.path = path;
    st.n = n;
    if (n < 1) return gpm_error(GPM_EDATA, "plot: path %d has no nodes", path);
    if ((rc = gpm_eval_node(m, Pa->nodes[0], NULL, NULL, &st.fseg, &st.frow)) < 0) return rc;
    if ((rc = gpm_eval_node(m, Pa->nodes[n - 1], NULL, NULL, &st.lseg, &st.lrow)) < 0) return rc;
    st.before = st.fseg < m->nseq ? (st.frow < o->lead ? st.frow : o->lead) : 0;
    if (st.lseg < m->nseq) {
        int rest = m->seq[st.lseg].nframes - 1 - st.lrow;
        st.after = rest < o->lead ? rest : o->lead;
    }
    if (o->clip) {
        /* the clip as written: its lead-in, the path's frames, its lead-out */
        const gpm_clip_t *C = o->clip;
        int rest = C->nframes - o->clip_lead_in - n;
        if (o->clip_lead_in < 0 || rest < 0)
            return gpm_error(GPM_EUSAGE, "plot: the clip's %d frames do not hold a lead-in of %d and the path's %d frames",
                             C->nframes, o->clip_lead_in, n);
        if (C->skel->njoints != sk->njoints)
            return gpm_error(GPM_EUSAGE, "plot: the clip has %d joints, the model's skeleton %d", C->skel->njoints,
                             sk->njoints);
        if (st.before > o->clip_lead_in) st.before = o->clip_lead_in;
        if (st.after > rest) st.after = rest;
        sk = st.sk = C->skel;
    }
    int T = st.T = st.before + n + st.after;
    st.seg = gpm_malloc((size_t)T, sizeof(int));
    st.row = gpm_malloc((size_t)T, sizeof(int));
    st.kind = gpm_malloc((size_t)T, sizeof(int));
    pose = gpm_malloc((size_t)D, sizeof(double));
    st.act = gpm_malloc((size_t)m->nseq + 1, sizeof(int));
    wpos = gpm_malloc((size_t)sk->njoints, 3 * sizeof(double));
    wrot = gpm_malloc((size_t)sk->njoints, 9 * sizeof(double));
    st.pts = gpm_malloc((size_t)T * sk->njoints, 2 * sizeof(double));
    st.col = gpm_malloc((size_t)T, sizeof *st.col);
    st.cut = gpm_malloc((size_t)T, 1);
    if (!st.seg || !st.row || !st.kind || !pose || !st.act || !wpos || !wrot || !st.pts || !st.col || !st.cut) {
        rc = GPM_ENOMEM;
        goto done;
    }
    if ((rc = actions_of(m, st.act, &names, &nact)) < 0) goto done;
    if ((rc = gpm_mat_init(&R, T, D)) < 0) goto done;
    if ((rc = strip_poses(&st, &R, pose)) < 0) goto done;
    gpm_clip_t view;
    const gpm_clip_t *drawn = &view;
    if (o->clip) { /* the T frames of the written clip around its path frames */
        view = *o->clip;
        view.data = o->clip->data + (size_t)(o->clip_lead_in - st.before) * (size_t)sk->nchan;
        view.nframes = T;
    } else {
        int sq = Pa->from >= 0 && Pa->from < m->nseq ? Pa->from : 0;
        if ((rc = gpm_feature_decode(&m->layout, sk, &R, 0, T, &m->seq[sq].origin, &clip)) < 0) goto done;
        drawn = clip;
    }
    for (int t = 0; t < T; t++) {
        st.col[t] = st.kind[t] == 1 ? "#000000" : colour(st.act[st.kind[t] == 0 ? st.fseg : st.lseg]);
        st.cut[t] = t > 0 && !(st.seg[t - 1] == st.seg[t] && st.row[t] == st.row[t - 1] + 1);
    }
    if ((rc = strip_layout(&st, drawn, wpos, wrot, 0)) < 0) goto done;
    if ((rc = strip_titles(&st, &title, &sub)) < 0 || (rc = strip_head(out, &st, title.s, sub.s)) < 0 ||
        (rc = strip_figures(out, &st, "frame numbers relative to the first transition frame; red dashes: seams",
                            "coloured: source / target clip frames; black: transition frames; faded: far side")) < 0)
        goto done;
    rc = 0;
done:
    strip_free(&st, &title, &sub);
    free(pose);
    free((void *)names);
    free(wpos);
    free(wrot);
    gpm_mat_destroy(&R);
    gpm_clip_destroy(clip);
    return rc;
}

int gpm_plot_strip_clip(const gpm_model_t *m, const gpm_clip_t *clip, const int *seq_at, const int *path_at,
                        const gpm_plot_opts_t *o, gpm_str_t *out)
{
    gpm_plot_opts_t defaults;
    int rc = 0, nact = 0;
    const char **names = NULL;
    double *wpos = NULL, *wrot = NULL;
    gpm_str_t title = GPM_STR_INIT, sub = GPM_STR_INIT;
    strip_t st;
    memset(&st, 0, sizeof st);
    if (!o) {
        gpm_plot_opts_init(&defaults);
        o = &defaults;
    }
    if ((rc = gpm_plot_opts_check(o)) < 0) return rc;
    if (!m->skel || !clip || clip->nframes < 1) return gpm_error(GPM_EUSAGE, "plot: a strip needs a model with a skeleton and a clip");
    if (clip->skel->njoints != m->skel->njoints)
        return gpm_error(GPM_EUSAGE, "plot: the clip has %d joints, the model's skeleton %d", clip->skel->njoints,
                         m->skel->njoints);
    const gpm_skeleton_t *sk = st.sk = clip->skel;
    const int T = st.T = clip->nframes;
    st.m = m;
    st.o = o;
    st.label_ft = clip->frame_time > 0 ? clip->frame_time : m->layout.frame_time;
    st.act = gpm_malloc((size_t)m->nseq + 1, sizeof(int));
    st.col = gpm_malloc((size_t)T, sizeof *st.col);
    st.cut = gpm_malloc((size_t)T, 1);
    wpos = gpm_malloc((size_t)sk->njoints, 3 * sizeof(double));
    wrot = gpm_malloc((size_t)sk->njoints, 9 * sizeof(double));
    st.pts = gpm_malloc((size_t)T * sk->njoints, 2 * sizeof(double));
    if (!st.act || !st.col || !st.cut || !wpos || !wrot || !st.pts) {
        rc = GPM_ENOMEM;
        goto done;
    }
    if ((rc = actions_of(m, st.act, &names, &nact)) < 0) goto done;
    int npaths = 0, nloops = 0;
    if ((rc = gpm_str_puts(&title, "composed clip: ")) < 0) goto done;
    for (int t = 0; t < T; t++) {
        int q = seq_at[t] >= 0 && seq_at[t] < m->nseq ? seq_at[t] : 0, p = path_at[t];
        st.col[t] = p >= 0 ? "#000000" : colour(st.act[q]);
        st.cut[t] = t > 0 && p != path_at[t - 1];
        if (p >= 0 && (t == 0 || p != path_at[t - 1])) {
            npaths++;
            nloops += p < m->npaths && strcmp(m->seq[m->paths[p].from].action, m->seq[m->paths[p].to].action) == 0;
        }
        /* the title: the steps' actions in order */
        if (t == 0 || seq_at[t] != seq_at[t - 1]) {
            if ((t > 0 && (rc = gpm_str_puts(&title, " -&gt; ")) < 0) || (rc = gpm_str_put_xml(&title, m->seq[q].action)) < 0)
                goto done;
        }
    }
    if ((rc = strip_layout(&st, clip, wpos, wrot, o->per_row)) < 0) goto done;
    if ((rc = gpm_str_printf(&sub, "%d frames (%.2f s), %d transitions of which %d loop%s; every %d frames; side view; "
                                   "the clip as written", T, T * st.label_ft, npaths, nloops, nloops == 1 ? "" : "s", o->every)) < 0 ||
        (o->clip_name && ((rc = gpm_str_puts(&sub, ", ")) < 0 || (rc = gpm_str_put_xml(&sub, o->clip_name)) < 0)))
        goto done;
    if ((rc = strip_head(out, &st, title.s, sub.s)) < 0 ||
        (rc = strip_figures(out, &st, "seconds from the clip's start; red dashes: seams (where a transition or loop starts or ends)",
                            "coloured: each step's captured frames, by action; black: transition and loop frames; faded: far side")) < 0)
        goto done;
    rc = 0;
done:
    strip_free(&st, &title, &sub);
    free((void *)names);
    free(wpos);
    free(wrot);
    return rc;
}
