/* test_plot.c: SVG figures: well-formed XML, one element per action and per kept path,
 * byte-identical across runs. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <libxml/parser.h>
#include <libxml/tree.h>

#include "commands.h"
#include "eval.h"
#include "feature.h"
#include "fileio.h"
#include "model.h"
#include "pipeline.h"
#include "plot.h"
#include "synth.h"

static gpm_clip_t *synth(gpm_synth_action_t a, unsigned long seed, double seconds)
{
    gpm_synth_opts_t so;
    gpm_clip_t *c = NULL;
    gpm_synth_opts_init(&so);
    so.action = a;
    so.seed = seed;
    so.seconds = seconds;
    assert_int_equal(gpm_synth_clip(&so, &c), 0);
    return c;
}

/* Candidate from row i of sequence a to row j of sequence b, n frames: the kept dims blended
 * linearly with the smoothstep weight of interpolate.h (enough for a picture), latent likewise. */
static void add_candidate(gpm_model_t *m, int e, int n)
{
    const gpm_model_endpoint_t *E = &m->endpoints[e];
    gpm_model_candidate_t *C = &m->candidates[m->ncandidates++];
    int ra0 = m->seq[E->a].start + E->i, rb0 = m->seq[E->b].start + E->j - n + 1;
    C->endpoint = e;
    C->length = n;
    C->method = strdup("test-linear");
    assert_int_equal(gpm_mat_init(&C->poses, n, m->D), 0);
    assert_int_equal(gpm_mat_init(&C->latent, n, m->X.cols), 0);
    for (int k = 0; k < n; k++) {
        double t = (double)k / (n - 1), w = 2 * t * t * t - 3 * t * t + 1;
        int ra = ra0 + k, rb = rb0 + k;
        if (ra >= m->seq[E->a].start + m->seq[E->a].nframes) ra = m->seq[E->a].start + m->seq[E->a].nframes - 1;
        if (rb < m->seq[E->b].start) rb = m->seq[E->b].start;
        for (int d = 0; d < m->D; d++) GPM_AT(&C->poses, k, d) = w * GPM_AT(&m->Y, ra, d) + (1 - w) * GPM_AT(&m->Y, rb, d);
        for (int d = 0; d < m->X.cols; d++)
            GPM_AT(&C->latent, k, d) = w * GPM_AT(&m->X, ra, d) + (1 - w) * GPM_AT(&m->X, rb, d);
    }
}

/* Walk and jog, three candidates, two kept paths (walk -> jog through candidate 0, jog -> walk
 * through candidate 2; candidate 1 is on no path). Stage PRUNED. */
static gpm_model_t *model(void)
{
    gpm_clip_t *a = synth(GPM_SYNTH_WALK, 1, 3), *b = synth(GPM_SYNTH_JOG, 2, 3);
    const gpm_clip_t *clips[2] = {a, b};
    gpm_model_t *m = gpm_model_init();
    gpm_mat_t R[2] = {GPM_MAT_INIT, GPM_MAT_INIT};
    assert_non_null(m);
    assert_int_equal(gpm_layout_build(clips, 2, 1e-6, &m->layout), 0);
    m->skel = gpm_skeleton_dup(a->skel);
    m->nseq = 2;
    m->seq = calloc(2, sizeof *m->seq);
    int N = 0;
    for (int s = 0; s < 2; s++) {
        assert_int_equal(gpm_feature_encode(&m->layout, clips[s], &R[s], &m->seq[s].origin), 0);
        m->seq[s].action = strdup(s ? "jog" : "walk");
        m->seq[s].start = N;
        m->seq[s].nframes = R[s].rows;
        N += R[s].rows;
    }
    m->D = m->layout.ndims;
    assert_int_equal(gpm_mat_init(&m->Y, N, m->D), 0);
    assert_int_equal(gpm_mat_init(&m->X, N, 3), 0);
    for (int s = 0; s < 2; s++)
        for (int r = 0; r < R[s].rows; r++) {
            int g = m->seq[s].start + r;
            for (int d = 0; d < m->D; d++) GPM_AT(&m->Y, g, d) = GPM_AT(&R[s], r, d);
            /* two tilted loops of different radius, drifting along the third axis */
            double ph = 2 * M_PI * r / (s ? 20.0 : 30.0), rad = s ? 1.6 : 1.0;
            GPM_AT(&m->X, g, 0) = rad * cos(ph) + 0.2 * s;
            GPM_AT(&m->X, g, 1) = rad * sin(ph) * 0.7;
            GPM_AT(&m->X, g, 2) = 0.3 * rad * sin(ph) + 0.004 * r;
        }
    gpm_mat_destroy(&R[0]);
    gpm_mat_destroy(&R[1]);
    m->W = calloc((size_t)m->D, sizeof(double));
    for (int d = 0; d < m->D; d++) m->W[d] = 1;
    m->theta[0] = 1, m->theta[1] = 1, m->theta[2] = 100;
    m->thetad[0] = 0.1, m->thetad[1] = 1, m->thetad[2] = 1, m->thetad[3] = 100;
    m->lambda = 1;
    m->nendpoints = 2;
    m->endpoints = calloc(2, sizeof *m->endpoints);
    m->endpoints[0] = (gpm_model_endpoint_t){0, 40, 1, 30, 1.0};
    m->endpoints[1] = (gpm_model_endpoint_t){1, 50, 0, 60, 1.5};
    m->candidates = calloc(3, sizeof *m->candidates);
    add_candidate(m, 0, 12);
    add_candidate(m, 0, 8);
    add_candidate(m, 1, 10);
    m->npaths = 2;
    m->paths = calloc(2, sizeof *m->paths);
    int base[3] = {N, N + 12, N + 20};
    for (int p = 0; p < 2; p++) {
        gpm_model_path_t *P = &m->paths[p];
        const gpm_model_endpoint_t *E = &m->endpoints[p];
        int c = p ? 2 : 0, L = m->candidates[c].length, k = 0;
        P->from = E->a;
        P->to = E->b;
        P->nnodes = 4 + L + 4;
        P->nodes = calloc((size_t)P->nnodes, sizeof(int));
        for (int i = 4; i >= 1; i--) P->nodes[k++] = m->seq[E->a].start + E->i - i;
        for (int i = 0; i < L; i++) P->nodes[k++] = base[c] + i;
        for (int i = 1; i <= 4; i++) P->nodes[k++] = m->seq[E->b].start + E->j + i;
        P->cost = 1 + p;
    }
    m->stage = GPM_STAGE_PRUNED;
    assert_int_equal(gpm_model_check(m), 0);
    gpm_clip_destroy(a);
    gpm_clip_destroy(b);
    return m;
}

/* Parse with libxml2 (no network, errors fatal) and count elements by name and class. */
static int count(xmlNode *n, const char *name, const char *cls)
{
    int k = 0;
    for (; n; n = n->next) {
        if (n->type != XML_ELEMENT_NODE) continue;
        if (strcmp((const char *)n->name, name) == 0) {
            xmlChar *c = xmlGetProp(n, (const xmlChar *)"class");
            if (!cls || (c && strcmp((const char *)c, cls) == 0)) k++;
            xmlFree(c);
        }
        k += count(n->children, name, cls);
    }
    return k;
}

static xmlDoc *parse(const gpm_str_t *s)
{
    xmlDoc *d = xmlReadMemory(s->s, (int)s->l, "plot.svg", NULL, XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
    assert_non_null(d);
    xmlNode *root = xmlDocGetRootElement(d);
    assert_non_null(root);
    assert_string_equal((const char *)root->name, "svg");
    assert_non_null(root->ns);
    assert_string_equal((const char *)root->ns->href, "http://www.w3.org/2000/svg");
    return d;
}

static void test_latent(void **state)
{
    (void)state;
    gpm_model_t *m = model();
    gpm_str_t a = GPM_STR_INIT, b = GPM_STR_INIT;
    assert_int_equal(gpm_plot_latent(m, NULL, &a), 0);
    assert_int_equal(gpm_plot_latent(m, NULL, &b), 0);
    assert_true(a.l > 1000);
    assert_int_equal((int)a.l, (int)b.l);
    assert_memory_equal(a.s, b.s, a.l);
    xmlDoc *d = parse(&a);
    xmlNode *root = xmlDocGetRootElement(d);
    assert_int_equal(count(root, "path", "action"), 2);
    assert_int_equal(count(root, "polyline", "kept"), 2);
    assert_int_equal(count(root, "path", "candidates"), 1);
    /* the legend names both actions and both paths */
    assert_non_null(strstr(a.s, ">walk</text>"));
    assert_non_null(strstr(a.s, ">jog</text>"));
    assert_non_null(strstr(a.s, "path 2: jog -&gt; walk")); /* paths counted from 1 */
    assert_non_null(strstr(a.s, "latent PC1 ("));
    /* fixed formatting: no exponent, no negative zero, two decimals */
    assert_null(strstr(a.s, "e+"));
    assert_null(strstr(a.s, "-0.00"));
    /* every kept polyline has one point per node */
    int seen = 0;
    for (xmlNode *n = root->children; n; n = n->next) {
        if (n->type != XML_ELEMENT_NODE || strcmp((const char *)n->name, "polyline") != 0) continue;
        xmlChar *pts = xmlGetProp(n, (const xmlChar *)"points");
        int np = 1;
        for (const xmlChar *c = pts; *c; c++) np += *c == ' ';
        assert_int_equal(np, m->paths[seen].nnodes);
        seen++;
        xmlFree(pts);
    }
    assert_int_equal(seen, 2);
    printf("latent svg: %zu bytes\n", a.l);
    xmlFreeDoc(d);
    /* a stage-fit model: actions only */
    m->stage = GPM_STAGE_FIT;
    int np = m->npaths, nc = m->ncandidates;
    m->npaths = 0;
    m->ncandidates = 0;
    gpm_str_t c = GPM_STR_INIT;
    assert_int_equal(gpm_plot_latent(m, NULL, &c), 0);
    d = parse(&c);
    assert_int_equal(count(xmlDocGetRootElement(d), "path", "action"), 2);
    assert_int_equal(count(xmlDocGetRootElement(d), "polyline", "kept"), 0);
    xmlFreeDoc(d);
    m->npaths = np;
    m->ncandidates = nc;
    gpm_str_free(&a);
    gpm_str_free(&b);
    gpm_str_free(&c);
    gpm_model_destroy(&m);
}

static void test_strip(void **state)
{
    (void)state;
    gpm_model_t *m = model();
    gpm_plot_opts_t o;
    gpm_plot_opts_init(&o);
    for (int p = 0; p < 2; p++) {
        gpm_str_t a = GPM_STR_INIT, b = GPM_STR_INIT;
        assert_int_equal(gpm_plot_strip(m, p, &o, &a), 0);
        assert_int_equal(gpm_plot_strip(m, p, &o, &b), 0);
        assert_int_equal((int)a.l, (int)b.l);
        assert_memory_equal(a.s, b.s, a.l);
        xmlDoc *d = parse(&a);
        xmlNode *root = xmlDocGetRootElement(d);
        int T = o.lead + m->paths[p].nnodes + o.lead;
        assert_int_equal(count(root, "path", "pose"), (T + o.every - 1) / o.every);
        /* sample -> candidate -> sample: two seams, both between drawn frames */
        int seams = count(root, "line", "seam");
        printf("strip %d: %d frames, %d figures, %d seams, %zu bytes\n", p, T, count(root, "path", "pose"), seams, a.l);
        assert_int_equal(seams, 2);
        assert_null(strstr(a.s, "-0.00"));
        xmlFreeDoc(d);
        gpm_str_free(&a);
        gpm_str_free(&b);
    }
    gpm_str_t s = GPM_STR_INIT;
    assert_int_equal(gpm_plot_strip(m, 2, &o, &s), GPM_EUSAGE);
    o.every = 0;
    assert_int_equal(gpm_plot_strip(m, 0, &o, &s), GPM_EUSAGE);
    gpm_str_free(&s);
    gpm_model_destroy(&m);
}

/* With the clip as written the strip draws that clip's frames: the path's poses decoded into a
 * clip give the same figures as the strip of the path itself; bending a knee in the clip's path
 * frames changes exactly the figures drawn there; a lead-in the clip cannot hold is refused. */
static void test_strip_written_clip(void **state)
{
    (void)state;
    gpm_model_t *m = model();
    gpm_plot_opts_t o;
    gpm_plot_opts_init(&o);
    const gpm_model_path_t *P = &m->paths[0];
    int fseg, frow, lseg, lrow, D = m->D;
    assert_int_equal(gpm_eval_node(m, P->nodes[0], NULL, NULL, &fseg, &frow), 0);
    assert_int_equal(gpm_eval_node(m, P->nodes[P->nnodes - 1], NULL, NULL, &lseg, &lrow), 0);
    assert_true(frow >= o.lead && lrow + o.lead < m->seq[lseg].nframes);
    int T = o.lead + P->nnodes + o.lead;
    gpm_mat_t R = GPM_MAT_INIT;
    double *pose = malloc((size_t)D * sizeof *pose);
    assert_non_null(pose);
    assert_int_equal(gpm_mat_init(&R, T, D), 0);
    for (int t = 0; t < T; t++) {
        if (t < o.lead) assert_int_equal(gpm_eval_node(m, m->seq[fseg].start + frow - o.lead + t, pose, NULL, NULL, NULL), 0);
        else if (t < o.lead + P->nnodes) assert_int_equal(gpm_eval_node(m, P->nodes[t - o.lead], pose, NULL, NULL, NULL), 0);
        else assert_int_equal(gpm_eval_node(m, m->seq[lseg].start + lrow + 1 + t - o.lead - P->nnodes, pose, NULL, NULL, NULL), 0);
        for (int d = 0; d < D; d++) GPM_AT(&R, t, d) = pose[d];
    }
    gpm_clip_t *clip = NULL;
    assert_int_equal(gpm_feature_decode(&m->layout, m->skel, &R, 0, T, &m->seq[P->from].origin, &clip), 0);
    gpm_str_t a = GPM_STR_INIT, b = GPM_STR_INIT, c = GPM_STR_INIT;
    assert_int_equal(gpm_plot_strip(m, 0, &o, &a), 0);
    o.clip = clip;
    o.clip_lead_in = o.lead;
    o.clip_name = "walk-jog-1.bvh";
    assert_int_equal(gpm_plot_strip(m, 0, &o, &b), 0);
    assert_non_null(strstr(b.s, "the clip as written, walk-jog-1.bvh"));
    assert_non_null(strstr(a.s, "before export's foot cleanup"));
    /* the same figures: every <path ...> element equal */
    assert_string_equal(strstr(a.s, "<path class="), strstr(b.s, "<path class="));
    /* a knee bent in the clip's first path frame: its figure changes, the lead-in's do not */
    int knee = gpm_skeleton_find(clip->skel, "LeftLeg");
    assert_true(knee >= 0);
    const gpm_joint_t *K = &clip->skel->joints[knee];
    for (int k = 0; k < K->nchan; k++)
        if (K->chan[k] >= GPM_CH_XROT && K->chan[k] <= GPM_CH_ZROT) {
            clip->data[(size_t)o.lead * clip->skel->nchan + K->chan0 + k] += 0.5;
            break;
        }
    assert_int_equal(gpm_plot_strip(m, 0, &o, &c), 0);
    const char *f0b = strstr(b.s, "data-frame=\"0\""), *f0c = strstr(c.s, "data-frame=\"0\"");
    assert_non_null(f0b);
    assert_non_null(f0c);
    assert_int_equal(memcmp(b.s, c.s, (size_t)(f0b - b.s)), 0);
    assert_true(strcmp(f0b, f0c) != 0);
    o.clip_lead_in = T; /* no room for the path after it */
    assert_int_equal(gpm_plot_strip(m, 0, &o, &c), GPM_EUSAGE);
    gpm_str_free(&a);
    gpm_str_free(&b);
    gpm_str_free(&c);
    gpm_clip_destroy(clip);
    gpm_mat_destroy(&R);
    free(pose);
    gpm_model_destroy(&m);
}

/* The prune stage drops candidate 1 (on no path); drawing the unpruned model's candidates gives
 * the plot of the unpruned model back, byte for byte, through the library and the command. */
static void test_latent_context(void **state)
{
    (void)state;
    gpm_model_t *m = model(), *p = NULL;
    gpm_str_t w = GPM_STR_INIT, a = GPM_STR_INIT, b = GPM_STR_INIT, c = GPM_STR_INIT;
    assert_int_equal(gpm_model_write(m, &w), 0);
    assert_int_equal(gpm_model_parse("dup.xml", w.s, w.l, &p), 0);
    p->stage = GPM_STAGE_GRAPH;
    gpm_pipeline_opts_t po;
    gpm_pipeline_opts_init(&po);
    assert_int_equal(gpm_stage_prune(p, &po), 0);
    assert_int_equal(p->ncandidates, 2);
    gpm_plot_opts_t o;
    gpm_plot_opts_init(&o);
    assert_null(o.context);
    assert_int_equal(gpm_plot_latent(m, &o, &a), 0);
    assert_int_equal(gpm_plot_latent(p, &o, &b), 0);
    assert_true(b.l < a.l); /* its own candidates: one fewer */
    assert_non_null(strstr(b.s, "2 candidates"));
    o.context = m;
    assert_int_equal(gpm_plot_latent(p, &o, &c), 0);
    assert_int_equal((int)c.l, (int)a.l);
    assert_memory_equal(c.s, a.s, a.l);
    /* the command, with the unpruned model as a file */
    char mp[] = "/tmp/test_plot_ctx_model.xml.tmp", pp[] = "/tmp/test_plot_ctx_pruned.xml.tmp",
         lat[] = "/tmp/test_plot_ctx_latent.svg.tmp";
    assert_int_equal(gpm_model_save(mp, m), 0);
    assert_int_equal(gpm_model_save(pp, p), 0);
    char *argv[] = {"plot", pp, "--latent", lat, "--candidates-from", mp, NULL};
    assert_int_equal(gpm_cmd_plot(6, argv), 0);
    char *buf = NULL;
    size_t len = 0;
    assert_int_equal(gpm_file_slurp(lat, &buf, &len), 0);
    assert_int_equal((int)len, (int)a.l);
    assert_memory_equal(buf, a.s, len);
    free(buf);
    char *nolatent[] = {"plot", pp, "--strip", lat, "--candidates-from", mp, NULL};
    assert_int_equal(gpm_cmd_plot(6, nolatent), 2);
    /* a model of another run (other sample points) is refused */
    GPM_AT(&m->X, 5, 1) += 0.25;
    c.l = 0;
    assert_int_equal(gpm_plot_latent(p, &o, &c), GPM_EUSAGE);
    assert_non_null(strstr(gpm_last_error(), "X[5][1]"));
    unlink(mp);
    unlink(pp);
    unlink(lat);
    gpm_str_free(&w);
    gpm_str_free(&a);
    gpm_str_free(&b);
    gpm_str_free(&c);
    gpm_model_destroy(&p);
    gpm_model_destroy(&m);
}

static void test_cli(void **state)
{
    (void)state;
    gpm_model_t *m = model();
    char model_path[] = "/tmp/test_plot_model.xml.tmp", lat[] = "/tmp/test_plot_latent.svg.tmp",
         strip[] = "/tmp/test_plot_strip.svg.tmp";
    assert_int_equal(gpm_model_save(model_path, m), 0);
    char *argv[] = {"plot", model_path, "--latent", lat, "--strip", strip, "--path", "2", NULL};
    assert_int_equal(gpm_cmd_plot(8, argv), 0);
    char *buf = NULL;
    size_t len = 0;
    assert_int_equal(gpm_file_slurp(lat, &buf, &len), 0);
    gpm_str_t s = GPM_STR_INIT;
    /* the command writes what the library call gives for the loaded model */
    gpm_model_t *l = NULL;
    assert_int_equal(gpm_model_load(model_path, &l), 0);
    assert_int_equal(gpm_plot_latent(l, NULL, &s), 0);
    assert_int_equal((int)len, (int)s.l);
    assert_memory_equal(buf, s.s, len);
    free(buf);
    s.l = 0;
    assert_int_equal(gpm_file_slurp(strip, &buf, &len), 0);
    assert_int_equal(gpm_plot_strip(l, 1, NULL, &s), 0);
    assert_int_equal((int)len, (int)s.l);
    assert_memory_equal(buf, s.s, len);
    free(buf);
    char *bad[] = {"plot", model_path, NULL};
    assert_int_equal(gpm_cmd_plot(2, bad), 2);
    char *nopath[] = {"plot", model_path, "--strip", strip, "--path", "7", NULL};
    assert_int_equal(gpm_cmd_plot(6, nopath), 2);
    gpm_str_free(&s);
    gpm_model_destroy(&l);
    gpm_model_destroy(&m);
    unlink(model_path);
    unlink(lat);
    unlink(strip);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_latent),
        cmocka_unit_test(test_strip),
        cmocka_unit_test(test_strip_written_clip),
        cmocka_unit_test(test_latent_context),
        cmocka_unit_test(test_cli),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    xmlCleanupParser();
    return rc;
}
