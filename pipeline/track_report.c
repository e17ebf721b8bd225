#include "track_report.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
#define NPAL (int)(sizeof palette / sizeof palette[0])
static const char *act_colour(int a) { return a < 0 ? "#bbbbbb" : palette[a % NPAL]; }

/* A CSV field: the name as is unless it holds a comma, quote or line end. */
static int put_field(gpm_str_t *s, const char *v)
{
    if (!v) return 0;
    if (!strpbrk(v, ",\"\n\r")) return gpm_str_puts(s, v);
    int rc = gpm_str_putc(s, '"');
    for (const char *p = v; rc == 0 && *p; p++) rc = *p == '"' ? gpm_str_puts(s, "\"\"") : gpm_str_putc(s, *p);
    return rc ? rc : gpm_str_putc(s, '"');
}

/* XML text: & < > " escaped. */
static int put_xml(gpm_str_t *s, const char *v)
{
    int rc = 0;
    for (const char *p = v; rc == 0 && *p; p++) {
        switch (*p) {
        case '&': rc = gpm_str_puts(s, "&amp;"); break;
        case '<': rc = gpm_str_puts(s, "&lt;"); break;
        case '>': rc = gpm_str_puts(s, "&gt;"); break;
        case '"': rc = gpm_str_puts(s, "&quot;"); break;
        default: rc = gpm_str_putc(s, *p);
        }
    }
    return rc;
}

/* %.6g with negative zero printed as 0, so files do not differ by the sign of a zero. */
static int put_g(gpm_str_t *s, double v) { return gpm_str_printf(s, "%.6g", v == 0 ? 0.0 : v); }

int gpm_track_csv(const gpm_tracker_t *t, const gpm_track_clip_t *clips, int n, gpm_str_t *out)
{
    int nact = gpm_tracker_nactions(t), q = n > 0 ? clips[0].res->xmean.cols : 0, rc;
    if ((rc = gpm_str_puts(out, "clip,frame,source_frame,time_s,phase,action,err_mm,near_transition,ess,diffusion,loglik,estimate_action")) < 0)
        return rc;
    for (int k = 0; k < q; k++)
        if ((rc = gpm_str_printf(out, ",x%d", k + 1)) < 0) return rc;
    for (int a = 0; a < nact; a++)
        if ((rc = gpm_str_puts(out, ",share_")) < 0 || (rc = put_field(out, gpm_tracker_action(t, a))) < 0) return rc;
    if ((rc = gpm_str_putc(out, '\n')) < 0) return rc;
    for (int c = 0; c < n; c++) {
        const gpm_track_result_t *r = clips[c].res;
        for (int f = 0; f < r->nframes; f++) {
            const gpm_track_frame_t *fr = &clips[c].frames[f];
            if ((rc = put_field(out, clips[c].name)) < 0 ||
                (rc = gpm_str_printf(out, ",%d,%d,%.4f,", f + 1, fr->src, f * clips[c].frame_time)) < 0 ||
                (rc = put_field(out, fr->phase)) < 0 || (rc = gpm_str_putc(out, ',')) < 0 ||
                (rc = put_field(out, fr->act >= 0 ? gpm_tracker_action(t, fr->act) : NULL)) < 0 ||
                (rc = gpm_str_printf(out, ",%.3f,%d,%.2f,%.3f,%.3f,", r->err[f], fr->near, r->ess[f], r->diff[f], r->loglik[f])) < 0 ||
                (rc = put_field(out, gpm_tracker_action(t, r->act[f]))) < 0)
                return rc;
            for (int k = 0; k < q; k++)
                if ((rc = gpm_str_putc(out, ',')) < 0 || (rc = put_g(out, GPM_AT(&r->xmean, f, k))) < 0) return rc;
            for (int a = 0; a < nact; a++)
                if ((rc = gpm_str_printf(out, ",%.4f", r->share[(size_t)f * (size_t)nact + (size_t)a])) < 0) return rc;
            if ((rc = gpm_str_putc(out, '\n')) < 0) return rc;
        }
    }
    return 0;
}

/* A tick step of 1, 2 or 5 times a power of ten giving about 5 ticks up to v. */
static double nice_step(double v)
{
    if (!(v > 0)) return 1;
    double raw = v / 5, p = pow(10, floor(log10(raw))), m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

enum { W = 960, PH = 250, ML = 60, MR = 20, MT = 34, MB = 58, BAND = 8 };

static int panel(gpm_str_t *o, const gpm_tracker_t *t, const gpm_track_clip_t *c, double y0)
{
    const gpm_track_result_t *r = c->res;
    int T = r->nframes, rc;
    double tmax = T > 1 ? (T - 1) * c->frame_time : 1, emax = 0;
    for (int f = 0; f < T; f++)
        if (r->err[f] > emax) emax = r->err[f];
    double ys = nice_step(emax), ytop = ys * ceil(emax / ys + 1e-9);
    if (!(ytop > 0)) ytop = 1;
    double pw = W - ML - MR, ph = PH - MT - MB;
#define PX(tt) (ML + (tt) / tmax * pw)
#define PY(e) (y0 + MT + ph - (e) / ytop * ph)
    gpm_track_score_t sc;
    memset(&sc, 0, sizeof sc);
    gpm_track_score_add(&sc, r, c->frames);
    if ((rc = gpm_str_printf(o, "<g class=\"clip\">\n<text x=\"%d\" y=\"%.2f\" font-size=\"13\">", ML, y0 + 20)) < 0 ||
        (rc = put_xml(o, c->name)) < 0 ||
        (rc = gpm_str_printf(o, ": RMS %.1f mm over all %d frames, %.1f mm within the windows (%d frames)</text>\n",
                             gpm_track_score_rms(&sc, 0), sc.n_all, sc.n_near ? gpm_track_score_rms(&sc, 1) : 0.0,
                             sc.n_near)) < 0)
        return rc;
    /* windows first, so the curve is drawn over them */
    for (int k = 0; k < c->nchanges; k++) {
        const gpm_track_change_t *ch = &c->changes[k];
        int counts = ch->from >= 0 && ch->to >= 0 && ch->from != ch->to;
        if (!counts) continue;
        double a = ch->time - c->window > 0 ? ch->time - c->window : 0;
        double b = ch->time + c->window < tmax ? ch->time + c->window : tmax;
        if ((rc = gpm_str_printf(o, "<rect class=\"window\" x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"#fde8c8\"/>\n",
                                 PX(a), PY(ytop), PX(b) - PX(a), ph)) < 0)
            return rc;
    }
    /* axes and ticks */
    if ((rc = gpm_str_printf(o, "<path class=\"axes\" d=\"M%.2f %.2fV%.2fH%.2f\" stroke=\"#000\" fill=\"none\"/>\n", (double)ML,
                             PY(ytop), PY(0), (double)(W - MR))) < 0)
        return rc;
    for (double e = 0; e <= ytop + 1e-9; e += ys)
        if ((rc = gpm_str_printf(o, "<text x=\"%d\" y=\"%.2f\" font-size=\"10\" text-anchor=\"end\">%g</text>\n", ML - 4,
                                 PY(e) + 3, e)) < 0)
            return rc;
    double xs = nice_step(tmax);
    for (double tt = 0; tt <= tmax + 1e-9; tt += xs)
        if ((rc = gpm_str_printf(o, "<text x=\"%.2f\" y=\"%.2f\" font-size=\"10\" text-anchor=\"middle\">%g</text>\n", PX(tt),
                                 PY(0) + 12, tt)) < 0)
            return rc;
    if ((rc = gpm_str_printf(o, "<text x=\"14\" y=\"%.2f\" font-size=\"11\" transform=\"rotate(-90 14 %.2f)\" text-anchor=\"middle\">error, mm</text>\n",
                             PY(ytop / 2), PY(ytop / 2))) < 0 ||
        (rc = gpm_str_printf(o, "<text x=\"%.2f\" y=\"%.2f\" font-size=\"11\" text-anchor=\"middle\">time, s</text>\n", ML + pw / 2,
                             PY(0) + 24)) < 0)
        return rc;
    /* phase changes */
    for (int k = 0; k < c->nchanges; k++) {
        const gpm_track_change_t *ch = &c->changes[k];
        int counts = ch->from >= 0 && ch->to >= 0 && ch->from != ch->to;
        if ((rc = gpm_str_printf(o, "<line class=\"%s\" x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\" stroke=\"%s\"%s/>\n",
                                 counts ? "transition" : "phase", PX(ch->time), PY(ytop), PX(ch->time), PY(0),
                                 counts ? "#c0392b" : "#999", counts ? " stroke-width=\"1.5\"" : " stroke-dasharray=\"2 3\"")) < 0)
            return rc;
        if (counts && ((rc = gpm_str_printf(o, "<text x=\"%.2f\" y=\"%.2f\" font-size=\"10\" fill=\"#c0392b\">", PX(ch->time) + 3,
                                             PY(ytop) + 10)) < 0 ||
                       (rc = put_xml(o, ch->from_phase)) < 0 || (rc = gpm_str_puts(o, "&#8594;")) < 0 ||
                       (rc = put_xml(o, ch->to_phase)) < 0 || (rc = gpm_str_puts(o, "</text>\n")) < 0))
            return rc;
    }
    /* the curve */
    if ((rc = gpm_str_puts(o, "<polyline class=\"error\" fill=\"none\" stroke=\"#000\" stroke-width=\"1.2\" points=\"")) < 0) return rc;
    for (int f = 0; f < T; f++)
        if ((rc = gpm_str_printf(o, "%s%.2f,%.2f", f ? " " : "", PX(f * c->frame_time), PY(r->err[f]))) < 0) return rc;
    if ((rc = gpm_str_puts(o, "\"/>\n")) < 0) return rc;
    /* action bands: annotated, then estimated */
    double bw = pw / (T > 1 ? T - 1 : 1);
    for (int band = 0; band < 2; band++) {
        double by = PY(0) + 30 + band * (BAND + 3);
        if ((rc = gpm_str_printf(o, "<text x=\"%d\" y=\"%.2f\" font-size=\"9\" text-anchor=\"end\">%s</text>\n", ML - 4, by + 7,
                                 band ? "estimate" : "annotated")) < 0)
            return rc;
        int f0 = 0;
        for (int f = 1; f <= T; f++) {
            int a0 = band ? r->act[f0] : c->frames[f0].act;
            if (f < T && (band ? r->act[f] : c->frames[f].act) == a0) continue;
            double xa = PX(f0 * c->frame_time) - bw / 2, xb = PX((f - 1) * c->frame_time) + bw / 2;
            if (xa < ML) xa = ML;
            if (xb > W - MR) xb = W - MR;
            if ((rc = gpm_str_printf(o, "<rect class=\"%s\" x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%d\" fill=\"%s\"/>\n",
                                     band ? "estimate" : "annotated", xa, by, xb - xa, BAND, act_colour(a0))) < 0)
                return rc;
            f0 = f;
        }
    }
    (void)t;
#undef PX
#undef PY
    return gpm_str_puts(o, "</g>\n");
}

int gpm_track_svg(const gpm_tracker_t *t, const gpm_track_clip_t *clips, int n, const char *title, gpm_str_t *out)
{
    int nact = gpm_tracker_nactions(t), rc;
    int H = 40 + n * PH + 20;
    if ((rc = gpm_str_printf(out,
                             "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                             "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" font-family=\"sans-serif\">\n"
                             "<rect width=\"%d\" height=\"%d\" fill=\"#fff\"/>\n",
                             W, H, W, H, W, H)) < 0)
        return rc;
    if (title && ((rc = gpm_str_printf(out, "<text x=\"%d\" y=\"22\" font-size=\"15\">", ML)) < 0 || (rc = put_xml(out, title)) < 0 ||
                  (rc = gpm_str_puts(out, "</text>\n")) < 0))
        return rc;
    /* legend: one swatch per action, then the untrained grey */
    double lx = W - MR - 110.0 * (nact + 1);
    for (int a = -1; a < nact; a++) {
        double x = lx + 110.0 * (a + 1);
        if ((rc = gpm_str_printf(out, "<rect x=\"%.2f\" y=\"30\" width=\"10\" height=\"8\" fill=\"%s\"/><text x=\"%.2f\" y=\"38\" font-size=\"10\">",
                                 x, act_colour(a), x + 13)) < 0 ||
            (rc = put_xml(out, a < 0 ? "untrained / path" : gpm_tracker_action(t, a))) < 0 || (rc = gpm_str_puts(out, "</text>\n")) < 0)
            return rc;
    }
    for (int c = 0; c < n; c++)
        if ((rc = panel(out, t, &clips[c], 40.0 + c * PH)) < 0) return rc;
    return gpm_str_puts(out, "</svg>\n");
}

static int summary_line(gpm_str_t *o, const char *name, const gpm_track_score_t *s)
{
    return gpm_str_printf(o, "%-28s frames %5d  RMS all %7.1f mm  around transitions %7.1f mm (%d frames)  action %5.1f%% / %5.1f%%  ESS %.1f\n",
                          name, s->n_all, gpm_track_score_rms(s, 0), s->n_near ? gpm_track_score_rms(s, 1) : NAN, s->n_near,
                          s->nlab ? 100.0 * s->hits / s->nlab : NAN, s->nlab_near ? 100.0 * s->hits_near / s->nlab_near : NAN,
                          s->n_all ? s->ess / s->n_all : 0.0);
}

int gpm_track_summary(const gpm_tracker_t *t, const gpm_track_clip_t *clips, int n, gpm_str_t *out)
{
    gpm_track_score_t all;
    int rc;
    memset(&all, 0, sizeof all);
    (void)t;
    for (int c = 0; c < n; c++) {
        gpm_track_score_t s;
        memset(&s, 0, sizeof s);
        gpm_track_score_add(&s, clips[c].res, clips[c].frames);
        gpm_track_score_add(&all, clips[c].res, clips[c].frames);
        if ((rc = summary_line(out, clips[c].name, &s)) < 0) return rc;
        for (int k = 0; k < clips[c].nchanges; k++) {
            const gpm_track_change_t *ch = &clips[c].changes[k];
            int counts = ch->from >= 0 && ch->to >= 0 && ch->from != ch->to;
            if ((rc = gpm_str_printf(out, "  %s %s -> %s at frame %d (%.2f s)\n", counts ? "transition" : "change (not counted)",
                                     ch->from_phase, ch->to_phase, ch->frame, ch->time)) < 0)
                return rc;
        }
    }
    if ((rc = summary_line(out, "all", &all)) < 0) return rc;
    return gpm_str_printf(out, "track\trms_all=%.2f\trms_near=%.2f\tframes=%d\tframes_near=%d\taction_acc=%.4f\taction_acc_near=%.4f\tess_mean=%.2f\n",
                          gpm_track_score_rms(&all, 0), all.n_near ? gpm_track_score_rms(&all, 1) : NAN, all.n_all, all.n_near,
                          all.nlab ? (double)all.hits / all.nlab : NAN, all.nlab_near ? (double)all.hits_near / all.nlab_near : NAN,
                          all.n_all ? all.ess / all.n_all : 0.0);
}
