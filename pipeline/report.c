/* report.c: the self-contained HTML page of a model's transitions (see report.h). */
#include "report.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "compose.h"
#include "eval.h"
#include "export.h"
#include "fileio.h"
#include "model_lookup.h"
#include "plot.h"
#include "tsv.h"

/* Canvas size of one view, CSS pixels. */
#define VIEW_W 360
#define VIEW_H 300

static const char page_style[] =
    "body{font:14px/1.4 sans-serif;margin:16px;color:#222;background:#fafafa}\n"
    "h1{font-size:20px}h2{font-size:16px;margin:0 0 6px 0}\n"
    ".preview{background:#fff;border:1px solid #ccc;padding:8px;margin:0 0 16px 0;width:740px}\n"
    "canvas{border:1px solid #ddd;margin:0 6px 0 0;vertical-align:top}\n"
    ".ctl{margin:6px 0}.ctl input{width:420px;vertical-align:middle}.ctl button{width:64px}\n"
    ".time{font-size:12px;margin-left:6px}\n"
    ".timeline{position:relative;height:18px;background:#eee;font-size:11px;line-height:18px;overflow:hidden}\n"
    ".timeline span{position:absolute;top:0;height:18px;color:#fff;white-space:nowrap;overflow:hidden;"
    "text-indent:3px;box-sizing:border-box;border-right:1px solid #fff}\n"
    ".verdict{font-weight:bold;margin:6px 0 0 0}.ok{color:#080}.fail{color:#b00}\n"
    ".latent svg{max-width:100%;height:auto}\n"
    "pre{font-size:12px;background:#f4f4f4;padding:6px;margin:6px 0 0 0;white-space:pre-wrap}\n";

/* The player. Data: clips[i] = {fps, nf, nj, root, parents, marks: [[first, n, label, colour]],
 * p: nf x nj x (forward, lateral, up) metres}. */
static const char page_script[] =
    "(function () {\n"
    "'use strict';\n"
    "var data = JSON.parse(document.getElementById('gpm-data').textContent);\n"
    "var fixed = null, only = 0;\n"
    "location.hash.replace(/^#/, '').split('&').forEach(function (kv) {\n"
    "  var m = /^t=([0-9]*\\.?[0-9]+)$/.exec(kv), c = /^clip=([0-9]+)$/.exec(kv);\n"
    "  if (m) fixed = parseFloat(m[1]);\n"
    "  if (c) only = parseInt(c[1], 10);\n"
    "});\n"
    "function Player(el, c) {\n"
    "  var self = this, k, f;\n"
    "  this.c = c; this.frame = -1; this.playing = fixed === null; this.t0 = null;\n"
    "  this.views = [];\n"
    "  var cv = el.querySelectorAll('canvas.view');\n"
    "  for (k = 0; k < cv.length; k++) this.views.push({cv: cv[k], ax: k === 0 ? 0 : 1, name: k === 0 ? 'side' : 'front'});\n"
    "  this.btn = el.querySelector('button');\n"
    "  this.slider = el.querySelector('input');\n"
    "  this.label = el.querySelector('.time');\n"
    "  this.slider.max = String(c.nf - 1);\n"
    "  this.btn.onclick = function () { self.playing = !self.playing; self.t0 = null; self.sync(); };\n"
    "  this.slider.oninput = function () { self.playing = false; self.sync(); self.show(parseInt(self.slider.value, 10)); };\n"
    "  this.col = [];\n"
    "  for (f = 0; f < c.nf; f++) this.col.push('#333333');\n"
    "  c.marks.forEach(function (mk) { for (var g = mk[0]; g < mk[0] + mk[1] && g < c.nf; g++) self.col[g] = mk[3]; });\n"
    "  var lo = Infinity, hi = -Infinity;\n"
    "  for (k = 2; k < c.p.length; k += 3) { lo = Math.min(lo, c.p[k]); hi = Math.max(hi, c.p[k]); }\n"
    "  this.floor = lo; this.height = Math.max(hi - lo, 0.1);\n"
    "  /* a static joint above the moving root (Bandai's joint_Root) is not part of the figure */\n"
    "  this.skip = [];\n"
    "  for (k = 0; k < c.nj; k++) this.skip.push(false);\n"
    "  for (k = c.root; k >= 0; k = c.parents[k]) this.skip[k] = k !== c.root;\n"
    "  this.skip[c.root] = c.parents[c.root] >= 0;\n"
    "}\n"
    "Player.prototype.sync = function () { this.btn.textContent = this.playing ? 'pause' : 'play'; };\n"
    "Player.prototype.show = function (f) {\n"
    "  var c = this.c;\n"
    "  f = Math.max(0, Math.min(c.nf - 1, f));\n"
    "  if (f === this.frame) return;\n"
    "  this.frame = f;\n"
    "  this.slider.value = String(f);\n"
    "  this.label.textContent = (f / c.fps).toFixed(2) + ' s, frame ' + (f + 1) + ' of ' + c.nf;\n"
    "  for (var k = 0; k < this.views.length; k++) this.draw(this.views[k], f);\n"
    "};\n"
    "Player.prototype.draw = function (v, f) {\n"
    "  var c = this.c, g = v.cv.getContext('2d'), W = v.cv.width, H = v.cv.height;\n"
    "  var s = (H - 60) / this.height, base = 3 * c.nj * f, ax = v.ax, floor = this.floor, p = c.p;\n"
    "  var cx = p[base + 3 * c.root + ax];\n"
    "  function X(x) { return W / 2 + (x - cx) * s; }\n"
    "  function Y(u) { return H - 30 - (u - floor) * s; }\n"
    "  g.fillStyle = '#ffffff'; g.fillRect(0, 0, W, H);\n"
    "  g.strokeStyle = '#999999'; g.lineWidth = 1; g.beginPath();\n"
    "  g.moveTo(0, Y(floor) + 0.5); g.lineTo(W, Y(floor) + 0.5);\n"
    "  var half = W / 2 / s, t0 = Math.floor((cx - half) / 0.5) * 0.5;\n"
    "  for (var t = t0; t <= cx + half + 0.5; t += 0.5) { g.moveTo(X(t), Y(floor)); g.lineTo(X(t), Y(floor) + 6); }\n"
    "  g.stroke();\n"
    "  g.strokeStyle = this.col[f]; g.fillStyle = this.col[f]; g.lineWidth = 3; g.lineCap = 'round';\n"
    "  g.beginPath();\n"
    "  for (var j = 0; j < c.nj; j++) {\n"
    "    var q = c.parents[j];\n"
    "    if (q < 0 || this.skip[j]) continue;\n"
    "    g.moveTo(X(p[base + 3 * q + ax]), Y(p[base + 3 * q + 2]));\n"
    "    g.lineTo(X(p[base + 3 * j + ax]), Y(p[base + 3 * j + 2]));\n"
    "  }\n"
    "  g.stroke();\n"
    "  for (j = 0; j < c.nj; j++) { if (this.skip[j] && j !== c.root) continue; g.beginPath(); g.arc(X(p[base + 3 * j + ax]), Y(p[base + 3 * j + 2]), 2.5, 0, 2 * Math.PI); g.fill(); }\n"
    "  g.fillStyle = '#666666'; g.font = '12px sans-serif'; g.fillText(v.name, 6, 16);\n"
    "};\n"
    "Player.prototype.strip = function (cv) {\n"
    "  var c = this.c, g = cv.getContext('2d'), W = cv.width, H = cv.height, n = Math.min(16, c.nf), p = c.p;\n"
    "  var s = (H - 16) / this.height, slot = W / n, floor = this.floor;\n"
    "  g.fillStyle = '#ffffff'; g.fillRect(0, 0, W, H);\n"
    "  g.strokeStyle = '#bbbbbb'; g.lineWidth = 1; g.beginPath(); g.moveTo(0, H - 8.5); g.lineTo(W, H - 8.5); g.stroke();\n"
    "  for (var k = 0; k < n; k++) {\n"
    "    var f = n > 1 ? Math.round(k * (c.nf - 1) / (n - 1)) : 0, base = 3 * c.nj * f, cx = p[base + 3 * c.root];\n"
    "    g.strokeStyle = this.col[f]; g.lineWidth = 2; g.lineCap = 'round'; g.beginPath();\n"
    "    for (var j = 0; j < c.nj; j++) {\n"
    "      var q = c.parents[j];\n"
    "      if (q < 0 || this.skip[j]) continue;\n"
    "      g.moveTo(slot * (k + 0.5) + (p[base + 3 * q] - cx) * s, H - 8 - (p[base + 3 * q + 2] - floor) * s);\n"
    "      g.lineTo(slot * (k + 0.5) + (p[base + 3 * j] - cx) * s, H - 8 - (p[base + 3 * j + 2] - floor) * s);\n"
    "    }\n"
    "    g.stroke();\n"
    "  }\n"
    "};\n"
    "var players = [], els = document.querySelectorAll('.preview');\n"
    "if (only > 0) {\n"
    "  for (var h = 0; h < els.length; h++) if (h !== only - 1) els[h].style.display = 'none';\n"
    "  var lat = document.querySelectorAll('.latent, h2.lh');\n"
    "  for (h = 0; h < lat.length; h++) lat[h].style.display = 'none';\n"
    "}\n"
    "for (var i = 0; i < els.length && i < data.clips.length; i++) {\n"
    "  var pl = new Player(els[i], data.clips[i]);\n"
    "  players.push(pl);\n"
    "  pl.strip(els[i].querySelector('canvas.strip'));\n"
    "  pl.sync();\n"
    "  pl.show(fixed === null ? 0 : Math.round(fixed * pl.c.fps));\n"
    "}\n"
    "if (players.length) {\n"
    "  var r = players[0].views[0].cv.getBoundingClientRect();\n"
    "  document.body.setAttribute('data-rect', [Math.round(r.left + window.scrollX), Math.round(r.top + window.scrollY),\n"
    "    Math.round(r.width), Math.round(r.height)].join(','));\n"
    "}\n"
    "document.body.setAttribute('data-ready', '1');\n"
    "function tick(ts) {\n"
    "  players.forEach(function (p) {\n"
    "    if (!p.playing) return;\n"
    "    if (p.t0 === null) p.t0 = ts - Math.max(p.frame, 0) / p.c.fps * 1000;\n"
    "    var f = Math.floor((ts - p.t0) / 1000 * p.c.fps);\n"
    "    if (f >= p.c.nf) { p.t0 = ts; f = 0; }\n"
    "    p.show(f);\n"
    "  });\n"
    "  window.requestAnimationFrame(tick);\n"
    "}\n"
    "window.requestAnimationFrame(tick);\n"
    "})();\n";

#define PUT(expr) do { if ((rc = (expr)) < 0) goto done; } while (0)

/* A JSON string; '<' as \u003c so that no "</script>" can end the data block early. */
static int put_json_string(gpm_str_t *s, const char *t)
{
    int rc;
    if ((rc = gpm_str_putc(s, '"')) < 0) return rc;
    for (; *t; t++) {
        unsigned char c = (unsigned char)*t;
        if (c == '"' || c == '\\') rc = gpm_str_printf(s, "\\%c", c);
        else if (c < 0x20 || c == '<' || c == '>' || c == '&') rc = gpm_str_printf(s, "\\u%04x", c);
        else rc = gpm_str_putc(s, c);
        if (rc < 0) return rc;
    }
    return gpm_str_putc(s, '"');
}

static int check_item(const gpm_report_item_t *it, int k)
{
    if (!it->clip || it->clip->nframes < 1 || !it->clip->skel || it->clip->skel->njoints < 1)
        return gpm_error(GPM_EUSAGE, "report: item %d has no clip, frames or joints", k + 1);
    if (!(it->clip->frame_time > 0)) return gpm_error(GPM_EUSAGE, "report: item %d has no frame time", k + 1);
    for (int j = 0; j < it->nmarks; j++) {
        const gpm_report_mark_t *M = &it->marks[j];
        if (M->first < 0 || M->nframes < 0 || M->first + M->nframes > it->clip->nframes)
            return gpm_error(GPM_EUSAGE, "report: %s: timeline mark %d (frames %d..%d) outside its %d frames",
                             it->title ? it->title : "clip", j + 1, M->first + 1, M->first + M->nframes,
                             it->clip->nframes);
    }
    return 0;
}

/* The JSON of one clip (see page_script). */
static int put_clip_json(gpm_str_t *s, const gpm_report_item_t *it)
{
    const gpm_clip_t *c = it->clip;
    const gpm_skeleton_t *sk = c->skel;
    const int nj = sk->njoints, u = sk->up >= 0 && sk->up < 3 ? sk->up : 1, fw = (u + 1) % 3, l = (u + 2) % 3;
    const double unit = sk->unit_m > 0 ? sk->unit_m : 1;
    int rc, root = 0;
    double *pos = gpm_malloc((size_t)nj, 3 * sizeof *pos);
    if (!pos) return GPM_ENOMEM;
    /* the camera follows the first joint whose position channels move (the trajectory joint) */
    for (int j = 0; j < nj; j++) {
        int moves = 0;
        for (int k = 0; k < sk->joints[j].nchan; k++)
            if (sk->joints[j].chan[k] <= GPM_CH_ZPOS) moves = 1;
        if (moves) {
            double lo = INFINITY, hi = -INFINITY;
            for (int f = 0; f < c->nframes; f++) {
                double v = c->data[(size_t)f * (size_t)sk->nchan + (size_t)sk->joints[j].chan0];
                lo = fmin(lo, v);
                hi = fmax(hi, v);
            }
            if (hi > lo || c->nframes == 1) {
                root = j;
                break;
            }
        }
    }
    PUT(gpm_str_printf(s, "{\"fps\":"));
    PUT(gpm_str_put_fixed(s, 1 / c->frame_time, 6));
    PUT(gpm_str_printf(s, ",\"nf\":%d,\"nj\":%d,\"root\":%d,\"parents\":[", c->nframes, nj, root));
    for (int j = 0; j < nj; j++) PUT(gpm_str_printf(s, "%s%d", j ? "," : "", sk->joints[j].parent));
    PUT(gpm_str_puts(s, "],\"marks\":["));
    for (int k = 0; k < it->nmarks; k++) {
        const gpm_report_mark_t *M = &it->marks[k];
        PUT(gpm_str_printf(s, "%s[%d,%d,", k ? "," : "", M->first, M->nframes));
        PUT(put_json_string(s, M->label ? M->label : ""));
        PUT(gpm_str_putc(s, ','));
        PUT(put_json_string(s, M->colour ? M->colour : "#333333"));
        PUT(gpm_str_putc(s, ']'));
    }
    PUT(gpm_str_puts(s, "],\"p\":["));
    for (int f = 0; f < c->nframes; f++) {
        gpm_skeleton_fk(sk, c->data + (size_t)f * (size_t)sk->nchan, pos, NULL);
        for (int j = 0; j < nj; j++) {
            const double *P = pos + 3 * j;
            if (!isfinite(P[0]) || !isfinite(P[1]) || !isfinite(P[2])) {
                rc = gpm_error(GPM_EDATA, "report: %s: joint %s is not finite at frame %d",
                               it->title ? it->title : "clip", sk->joints[j].name, f + 1);
                goto done;
            }
            PUT(gpm_str_puts(s, f || j ? "," : ""));
            PUT(gpm_str_put_fixed(s, P[fw] * unit, 3));
            PUT(gpm_str_putc(s, ','));
            PUT(gpm_str_put_fixed(s, P[l] * unit, 3));
            PUT(gpm_str_putc(s, ','));
            PUT(gpm_str_put_fixed(s, P[u] * unit, 3));
        }
    }
    PUT(gpm_str_puts(s, "]}"));
    rc = 0;
done:
    free(pos);
    return rc;
}

static int put_preview(gpm_str_t *s, const gpm_report_item_t *it, int k)
{
    int rc;
    const int nf = it->clip->nframes;
    PUT(gpm_str_printf(s, "<div class=\"preview\" id=\"clip-%d\">\n<h2>", k + 1));
    PUT(gpm_str_put_xml(s, it->title ? it->title : "clip"));
    PUT(gpm_str_printf(s, " <small>(%d frames, ", nf));
    PUT(gpm_str_put_fixed(s, nf * it->clip->frame_time, 2));
    PUT(gpm_str_puts(s, " s)</small></h2>\n"));
    PUT(gpm_str_printf(s, "<canvas class=\"view\" width=\"%d\" height=\"%d\" title=\"side view\"></canvas>"
                          "<canvas class=\"view\" width=\"%d\" height=\"%d\" title=\"front view\"></canvas>\n",
                       VIEW_W, VIEW_H, VIEW_W, VIEW_H));
    PUT(gpm_str_printf(s, "<div class=\"ctl\"><button type=\"button\">play</button>"
                          "<input type=\"range\" min=\"0\" max=\"%d\" value=\"0\" step=\"1\">"
                          "<span class=\"time\"></span></div>\n<div class=\"timeline\">",
                       nf - 1));
    for (int j = 0; j < it->nmarks; j++) {
        const gpm_report_mark_t *M = &it->marks[j];
        PUT(gpm_str_puts(s, "<span style=\"left:"));
        PUT(gpm_str_put_fixed(s, 100.0 * M->first / nf, 3));
        PUT(gpm_str_puts(s, "%;width:"));
        PUT(gpm_str_put_fixed(s, 100.0 * M->nframes / nf, 3));
        PUT(gpm_str_puts(s, "%;background:"));
        PUT(gpm_str_put_xml(s, M->colour ? M->colour : "#333333"));
        PUT(gpm_str_puts(s, "\" title=\""));
        PUT(gpm_str_put_xml(s, M->label ? M->label : ""));
        PUT(gpm_str_printf(s, " (frames %d-%d)\">", M->first + 1, M->first + M->nframes));
        PUT(gpm_str_put_xml(s, M->label ? M->label : ""));
        PUT(gpm_str_puts(s, "</span>"));
    }
    PUT(gpm_str_printf(s, "</div>\n<canvas class=\"strip\" width=\"%d\" height=\"110\" "
                          "title=\"16 poses along the clip, side view\"></canvas>\n",
                       2 * VIEW_W + 16));
    if (it->verdict) {
        PUT(gpm_str_printf(s, "<p class=\"verdict %s\">eval: ", strcmp(it->verdict, "ok") == 0 ? "ok" : "fail"));
        PUT(gpm_str_put_xml(s, it->verdict));
        PUT(gpm_str_puts(s, "</p>\n"));
    }
    if (it->figures) {
        PUT(gpm_str_puts(s, "<pre>"));
        PUT(gpm_str_put_xml(s, it->figures));
        PUT(gpm_str_puts(s, "</pre>\n"));
    }
    PUT(gpm_str_puts(s, "</div>\n"));
    rc = 0;
done:
    return rc;
}

int gpm_report_page(const char *title, const gpm_report_item_t *items, int nitems, const char *latent_svg,
                    gpm_str_t *out)
{
    int rc;
    if (nitems < 0 || (nitems > 0 && !items)) return gpm_error(GPM_EUSAGE, "report: no items");
    for (int k = 0; k < nitems; k++)
        if ((rc = check_item(&items[k], k)) < 0) return rc;
    if (!title) title = "gpmgm report";
    PUT(gpm_str_puts(out, "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"));
    PUT(gpm_str_put_xml(out, title));
    PUT(gpm_str_puts(out, "</title>\n<style>\n"));
    PUT(gpm_str_puts(out, page_style));
    PUT(gpm_str_puts(out, "</style>\n</head>\n<body>\n<h1>"));
    PUT(gpm_str_put_xml(out, title));
    PUT(gpm_str_puts(out, "</h1>\n"));
    if (nitems == 0) PUT(gpm_str_puts(out, "<p>No clips to show.</p>\n"));
    for (int k = 0; k < nitems; k++) PUT(put_preview(out, &items[k], k));
    if (latent_svg) {
        const char *svg = strstr(latent_svg, "<svg");
        if (!svg) return gpm_error(GPM_EUSAGE, "report: the latent plot is not an SVG document");
        PUT(gpm_str_puts(out, "<h2 class=\"lh\">Latent space: the actions' samples and the kept paths</h2>\n"
                              "<div class=\"latent\">\n"));
        PUT(gpm_str_puts(out, svg));
        PUT(gpm_str_puts(out, "</div>\n"));
    }
    PUT(gpm_str_puts(out, "<script type=\"application/json\" id=\"gpm-data\">{\"clips\":["));
    for (int k = 0; k < nitems; k++) {
        if (k) PUT(gpm_str_puts(out, ",\n"));
        PUT(put_clip_json(out, &items[k]));
    }
    PUT(gpm_str_puts(out, "]}</script>\n<script>\n"));
    PUT(gpm_str_puts(out, page_script));
    PUT(gpm_str_puts(out, "</script>\n</body>\n</html>\n"));
    rc = 0;
done:
    return rc;
}

/* ---- the report of a model from its files ------------------------------------------------------ */

typedef struct {
    gpm_clip_t *clip;
    gpm_str_t title, verdict, figures;
    gpm_report_mark_t *marks;
    char (*labels)[96];
    int nmarks;
    /* what eval judges: the clip itself (an index clip) or its seams (a composed clip) */
    gpm_eval_clip_t ev;
    gpm_compose_window_t *win;
    int nwin, eval_first;
} slot_t;

static void slot_free(slot_t *s)
{
    gpm_compose_windows_free(s->win, s->nwin);
    gpm_clip_destroy(s->clip);
    gpm_str_free(&s->title);
    gpm_str_free(&s->verdict);
    gpm_str_free(&s->figures);
    free(s->marks);
    free(s->labels);
}

static int slot_marks(slot_t *s, int n)
{
    s->marks = gpm_calloc((size_t)n + 1, sizeof *s->marks);
    s->labels = gpm_calloc((size_t)n + 1, sizeof *s->labels);
    if (!s->marks || !s->labels) return GPM_ENOMEM;
    return 0;
}

/* Colour of an action label: its first-seen index among m's sequences. */
static const char *label_colour(const gpm_model_t *m, const int *act, const char *label)
{
    for (int s = 0; s < m->nseq; s++)
        if (m->seq[s].action && strcmp(m->seq[s].action, label) == 0) return gpm_plot_colour(act[s]);
    return "#333333";
}

static int add_mark(slot_t *s, int first, int n, const char *colour, const char *label)
{
    if (n <= 0) return 0;
    if (first + n > s->clip->nframes) n = s->clip->nframes - first;
    if (n <= 0) return 0;
    gpm_report_mark_t *M = &s->marks[s->nmarks];
    snprintf(s->labels[s->nmarks], sizeof *s->labels, "%s", label);
    *M = (gpm_report_mark_t){first, n, s->labels[s->nmarks], colour};
    s->nmarks++;
    return 0;
}

static int read_clip(const gpm_model_t *m, const char *path, gpm_clip_t **out)
{
    gpm_bvh_read_opts_t bo;
    gpm_bvh_read_opts_init(&bo);
    bo.up = m->skel->up; /* the unit is the file's (export may write another, --out-unit) */
    return gpm_bvh_read(path, &bo, out);
}

/* A figure with d decimals, "na" when it does not apply (NaN). */
static const char *fig(char *buf, size_t n, double v, int d)
{
    if (isfinite(v)) snprintf(buf, n, "%.*f", d, v);
    else snprintf(buf, n, "na");
    return buf;
}

/* One clip's figures from gpm_eval_clips, as text. */
static int clip_figures(const gpm_eval_clipres_t *R, const char *label, gpm_str_t *out)
{
    char v[128], f[13][32];
    gpm_eval_verdict(R->fails, v, sizeof v);
    return gpm_str_printf(out,
                          "%s%s: %s. Seam jump %s of the sources' p99 step; joint velocity / acceleration at the "
                          "seams %s / %s, inside %s / %s of the sources' p99; foot speed in contact p95 %s m/s (%s of "
                          "the sources'); floor %s mm below; floor slide %s m (%s of the sources'); lead-in %s s, "
                          "transition %s s, lead-out %s s%s",
                          out->l ? "\n" : "", label, v, fig(f[0], 32, R->seam_jump, 2), fig(f[1], 32, R->seam_vel, 2),
                          fig(f[2], 32, R->seam_acc, 2), fig(f[3], 32, R->inner_vel, 2), fig(f[4], 32, R->inner_acc, 2),
                          fig(f[5], 32, R->foot_p95, 3), fig(f[6], 32, R->foot_ratio, 2), fig(f[7], 32, R->floor_mm, 1),
                          fig(f[11], 32, R->slide_m, 3), fig(f[12], 32, R->slide_ratio, 2), fig(f[8], 32, R->lead_in_s, 2),
                          fig(f[9], 32, R->trans_s, 2), fig(f[10], 32, R->lead_out_s, 2),
                          /* a composed clip's loop (compose.h's windows) */
                          !(R->known & GPM_EVAL_FAIL_LEAD) && isfinite(R->lead_in_s)
                              ? " (a loop: its action on both sides, no lead check)" : "");
}

/* dir + "/" + name */
static char *join(const char *dir, const char *name)
{
    size_t a = strlen(dir), b = strlen(name);
    char *p = gpm_malloc(a + b + 2, 1);
    if (!p) return NULL;
    memcpy(p, dir, a);
    size_t k = a;
    if (a && dir[a - 1] != '/') p[k++] = '/';
    memcpy(p + k, name, b + 1);
    return p;
}

/* The transitions the index lists. */
static int index_slots(const gpm_model_t *m, const int *act, const char *dir, slot_t *slots,
                       int *nslots, int cap)
{
    gpm_tsv_t t;
    char *ipath = join(dir, "index.tsv"), *cpath = NULL;
    int rc;
    if (!ipath) return GPM_ENOMEM;
    if ((rc = gpm_tsv_load(ipath, &t)) < 0) {
        free(ipath);
        return rc;
    }
    int kc = gpm_tsv_col(&t, "clip"), kf = gpm_tsv_col(&t, "from"), kt = gpm_tsv_col(&t, "to");
    if (kc < 0) {
        rc = gpm_error(GPM_EDATA, "%s:%d: expected a 'clip' column in the header", ipath, t.line[0]);
        goto done;
    }
    for (int r = 0; r < t.nrows; r++) {
        if (*nslots >= cap) {
            rc = gpm_error(GPM_EDATA, "%s: more clips than the model has paths (%d)", ipath, m->npaths);
            goto done;
        }
        const char *name = gpm_tsv_get(&t, r, kc);
        if (!*name || strchr(name, '/')) {
            rc = gpm_error(GPM_EDATA, "%s:%d: expected a clip file name, found '%s'", ipath, t.line[r + 1], name);
            goto done;
        }
        slot_t *s = &slots[(*nslots)++];
        free(cpath);
        if (!(cpath = join(dir, name))) {
            rc = GPM_ENOMEM;
            goto done;
        }
        if ((rc = read_clip(m, cpath, &s->clip)) < 0 || (rc = gpm_str_puts(&s->title, name)) < 0) goto done;
        int lin, pf, lout;
        if ((rc = gpm_tsv_int(&t, r, "lead_in", 0, &lin)) < 0 || (rc = gpm_tsv_int(&t, r, "path_frames", 0, &pf)) < 0 ||
            (rc = gpm_tsv_int(&t, r, "lead_out", 0, &lout)) < 0 || (rc = slot_marks(s, 3)) < 0)
            goto done;
        const char *from = kf >= 0 ? gpm_tsv_get(&t, r, kf) : "source", *to = kt >= 0 ? gpm_tsv_get(&t, r, kt) : "target";
        if ((rc = add_mark(s, 0, lin, label_colour(m, act, from), from)) < 0 ||
            (rc = add_mark(s, lin, pf, "#000000", "transition")) < 0 ||
            (rc = add_mark(s, lin + pf, lout, label_colour(m, act, to), to)) < 0)
            goto done;
        int p = 0;
        char buf[256];
        for (; p < m->npaths; p++)
            if (gpm_export_clip_name(m, p, buf, sizeof buf) == 0 && strcmp(buf, name) == 0) break;
        /* the path the clip was exported from says which sequences it joins */
        s->ev = (gpm_eval_clip_t){s->title.s, s->clip, p < m->npaths ? m->paths[p].from : -1,
                                  p < m->npaths ? m->paths[p].to : -1, lin, pf, lout, 0};
        s->nwin = -1;
    }
    rc = 0;
done:
    gpm_tsv_free(&t);
    free(ipath);
    free(cpath);
    return rc;
}

/* A composed clip and its steps (compose.h's TSV, when beside it). */
static int composed_slot(const gpm_model_t *m, const int *act, const char *path, slot_t *s)
{
    int rc;
    gpm_tsv_t t = {0};
    char *tpath = NULL;
    if ((rc = read_clip(m, path, &s->clip)) < 0) return rc;
    const char *base = strrchr(path, '/');
    if ((rc = gpm_str_puts(&s->title, base ? base + 1 : path)) < 0) return rc;
    if (!(tpath = gpm_path_swap_ext(path, ".bvh", ".tsv"))) return GPM_ENOMEM;
    FILE *fp = fopen(tpath, "r");
    s->ev = (gpm_eval_clip_t){s->title.s, s->clip, -1, -1, -1, -1, -1, 0};
    s->nwin = -1;
    if (!fp) {
        rc = gpm_str_puts(&s->figures, "no timing report (.tsv) beside the clip");
        goto done;
    }
    fclose(fp);
    if ((rc = gpm_compose_windows(m, s->clip, s->title.s, tpath, &s->win)) < 0) goto done;
    s->nwin = rc;
    if ((rc = gpm_tsv_load(tpath, &t)) < 0) goto done;
    int ka = gpm_tsv_col(&t, "action"), ktr = gpm_tsv_col(&t, "transition");
    if (ka < 0 || ktr < 0 || gpm_tsv_col(&t, "first_frame") < 0 || gpm_tsv_col(&t, "frames") < 0) {
        rc = gpm_error(GPM_EDATA, "%s:%d: expected the columns action, transition, first_frame and frames", tpath,
                       t.line[0]);
        goto done;
    }
    if ((rc = slot_marks(s, 2 * t.nrows)) < 0) goto done;
    for (int r = 0; r < t.nrows; r++) {
        int first, frames, tf;
        if ((rc = gpm_tsv_int(&t, r, "first_frame", 0, &first)) < 0 || (rc = gpm_tsv_int(&t, r, "frames", 0, &frames)) < 0 ||
            (rc = gpm_tsv_int(&t, r, "transition_frames", 0, &tf)) < 0)
            goto done;
        if (first < 1 || first - 1 + frames > s->clip->nframes) {
            rc = gpm_error(GPM_EDATA, "%s:%d: frames %d..%d outside the clip's %d frames", tpath, t.line[r + 1], first,
                           first - 1 + frames, s->clip->nframes);
            goto done;
        }
        if (tf > frames) tf = frames;
        const char *a = gpm_tsv_get(&t, r, ka), *tr = gpm_tsv_get(&t, r, ktr);
        char stepname[96];
        snprintf(stepname, sizeof stepname, "%d: %s", r + 1, a);
        if ((rc = add_mark(s, first - 1, tf, "#000000", tr)) < 0 ||
            (rc = add_mark(s, first - 1 + tf, frames - tf, label_colour(m, act, a), stepname)) < 0)
            goto done;
    }
    /* the timing report, one line per step */
    int kq = gpm_tsv_col(&t, "requested_start_s"), ks = gpm_tsv_col(&t, "start_s"), kqd = gpm_tsv_col(&t, "requested_duration_s"),
        kd = gpm_tsv_col(&t, "duration_s"), kl = gpm_tsv_col(&t, "loops"), kn = gpm_tsv_col(&t, "note");
    for (int r = 0; r < t.nrows; r++) {
        const char *tr = gpm_tsv_get(&t, r, ktr), *note = kn >= 0 ? gpm_tsv_get(&t, r, kn) : "-";
        const char *qd = kqd >= 0 ? gpm_tsv_get(&t, r, kqd) : "?";
        int once = strcmp(qd, "once") == 0;
        if ((rc = gpm_str_printf(&s->figures, "%s%d %s%s%s%s: asked %s s + %s%s, got %s s + %s s", r ? "\n" : "", r + 1,
                                 gpm_tsv_get(&t, r, ka), strcmp(tr, "-") ? " (through " : "", strcmp(tr, "-") ? tr : "",
                                 strcmp(tr, "-") ? ")" : "", kq >= 0 ? gpm_tsv_get(&t, r, kq) : "?", qd,
                                 once ? "" : " s", ks >= 0 ? gpm_tsv_get(&t, r, ks) : "?", kd >= 0 ? gpm_tsv_get(&t, r, kd) : "?")) < 0)
            goto done;
        if (kl >= 0 && strcmp(gpm_tsv_get(&t, r, kl), "0") != 0 &&
            (rc = gpm_str_printf(&s->figures, ", %s loop(s)", gpm_tsv_get(&t, r, kl))) < 0)
            goto done;
        if (strcmp(note, "-") != 0 && (rc = gpm_str_printf(&s->figures, "; %s", note)) < 0) goto done;
    }
    rc = 0;
done:
    gpm_tsv_free(&t);
    free(tpath);
    return rc;
}

int gpm_report_build(const gpm_model_t *m, const char *clips_dir, const char *const *composed, int ncomposed,
                     gpm_str_t *out)
{
    if (!m || !out || ncomposed < 0 || (ncomposed > 0 && !composed))
        return gpm_error(GPM_EUSAGE, "report: a model and an output are needed");
    if (m->stage != GPM_STAGE_REFIT)
        return gpm_error(GPM_EDATA, "report: the model is at stage %s, expected refit",
                         gpm_model_stage_name(m->stage) ? gpm_model_stage_name(m->stage) : "?");
    if (!m->skel || m->layout.nfull == 0) return gpm_error(GPM_EDATA, "report: the model has no skeleton");
    int rc, nslots = 0, cap = m->npaths + ncomposed;
    int *act = gpm_malloc((size_t)m->nseq + 1, sizeof *act);
    slot_t *slots = gpm_calloc((size_t)cap + 1, sizeof *slots);
    gpm_report_item_t *items = gpm_calloc((size_t)cap + 1, sizeof *items);
    gpm_eval_t *e = NULL;
    gpm_eval_clip_t *ev = NULL;
    gpm_str_t svg = GPM_STR_INIT;
    if (!act || !slots || !items) {
        rc = GPM_ENOMEM;
        goto done;
    }
    PUT(gpm_model_seq_actions(m, act));
    if (clips_dir) PUT(index_slots(m, act, clips_dir, slots, &nslots, m->npaths));
    for (int k = 0; k < ncomposed; k++) PUT(composed_slot(m, act, composed[k], &slots[nslots++]));
    /* gpmgm eval's figures: every index clip, and every seam of each composed clip */
    int nev = 0;
    for (int k = 0; k < nslots; k++) nev += slots[k].nwin >= 0 ? slots[k].nwin : 1;
    if (!(ev = gpm_calloc((size_t)nev + 1, sizeof *ev))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    nev = 0;
    for (int k = 0; k < nslots; k++) {
        slot_t *s = &slots[k];
        s->eval_first = nev;
        if (s->nwin < 0) {
            ev[nev++] = s->ev;
            continue;
        }
        for (int w = 0; w < s->nwin; w++) {
            const gpm_compose_window_t *W = &s->win[w];
            ev[nev++] = (gpm_eval_clip_t){W->name, W->clip, W->source_seq, W->target_seq, W->lead_in, W->path_frames,
                                          W->lead_out, W->no_lead};
        }
    }
    if (nev > 0) {
        gpm_eval_opts_t eo;
        gpm_eval_opts_init(&eo);
        PUT(gpm_eval_clips(m, &eo, ev, nev, &e));
    }
    for (int k = 0; k < nslots; k++) {
        slot_t *s = &slots[k];
        int n = s->nwin >= 0 ? s->nwin : 1;
        unsigned fails = 0;
        gpm_str_t fig = GPM_STR_INIT;
        for (int w = 0; w < n && e; w++) {
            const gpm_eval_clipres_t *R = &e->clips[s->eval_first + w];
            fails |= R->fails;
            char label[96];
            snprintf(label, sizeof label, s->nwin >= 0 ? "seam %d" : "eval", w + 1);
            if ((rc = clip_figures(R, label, &fig)) < 0) {
                gpm_str_free(&fig);
                goto done;
            }
        }
        char v[128];
        gpm_eval_verdict(fails, v, sizeof v);
        if ((e && n > 0 && (rc = gpm_str_puts(&s->verdict, v)) < 0) ||
            (fig.l && (rc = gpm_str_printf(&s->figures, "%s%s", s->figures.l ? "\n" : "", fig.s)) < 0)) {
            gpm_str_free(&fig);
            goto done;
        }
        gpm_str_free(&fig);
    }
    for (int k = 0; k < nslots; k++) {
        slot_t *s = &slots[k];
        items[k] = (gpm_report_item_t){s->title.s, s->clip, s->verdict.l ? s->verdict.s : NULL,
                                       s->figures.l ? s->figures.s : NULL, s->marks, s->nmarks};
    }
    PUT(gpm_plot_latent(m, NULL, &svg));
    PUT(gpm_report_page("gpmgm report: transitions and composed clips", items, nslots, svg.s, out));
    rc = 0;
done:
    if (rc < 0) gpm_error_wrap(rc, "report");
    for (int k = 0; k < nslots; k++) slot_free(&slots[k]);
    free(slots);
    free(items);
    free(act);
    free(ev);
    gpm_eval_destroy(e);
    gpm_str_free(&svg);
    return rc;
}
