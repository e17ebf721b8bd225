/* test_compose.c: action scripts: parsing, refusals that name the step, and the timing of a plan
 * on a constructed model whose switch points are known (every path a direct cut between two
 * sample frames, so the frame arithmetic can be done by hand). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "compose.h"
#include "eval.h"
#include "fileio.h"
#include "fixture.h"

/* walk (120 frames) and jog (120 frames) with cuts: walk 60 -> jog 30 (jog 100 when late_entry),
 * jog 90 -> walk 20, and loops walk 100 -> walk 40, jog 110 -> jog 35 (each a 2-frame path). */
static gpm_model_t *model_at(int with_loops, int late_entry)
{
    gpm_clip_t *c[2] = {fx_synth(GPM_SYNTH_WALK, 4, 1), fx_synth(GPM_SYNTH_JOG, 4, 2)};
    const char *acts[2] = {"walk", "jog"};
    assert_int_equal(c[0]->nframes, 120);
    assert_int_equal(c[1]->nframes, 120);
    gpm_model_t *m = fx_model_from_clips(c, 2, acts);
    gpm_clip_destroy(c[0]);
    gpm_clip_destroy(c[1]);
    m->refit.nbase = m->Y.rows;
    assert_int_equal(gpm_mat_dup(&m->refit.Y, &m->Y), 0);
    assert_int_equal(gpm_mat_dup(&m->refit.X, &m->X), 0);
    int cut[4][4] = {{0, 60, 1, 30}, {1, 90, 0, 20}, {0, 100, 0, 40}, {1, 110, 1, 35}};
    if (late_entry) cut[0][3] = 100;
    m->npaths = with_loops ? 4 : 2;
    m->paths = calloc(4, sizeof *m->paths);
    for (int p = 0; p < m->npaths; p++) {
        gpm_model_path_t *P = &m->paths[p];
        P->from = cut[p][0];
        P->to = cut[p][2];
        P->nnodes = 2;
        P->nodes = malloc(2 * sizeof(int));
        P->nodes[0] = m->seq[cut[p][0]].start + cut[p][1];
        P->nodes[1] = m->seq[cut[p][2]].start + cut[p][3];
        P->cost = 1;
    }
    m->stage = GPM_STAGE_REFIT;
    return m;
}

static gpm_model_t *model(int with_loops) { return model_at(with_loops, 0); }

/* The constructed loops are 2-frame cuts, which eval's smoothness check fails: the timing tests
 * play them anyway (loop_check off) unless check is set. */
static gpm_compose_t *run_check(const gpm_model_t *m, const char *script, unsigned long seed, int check)
{
    gpm_compose_script_t *s = NULL;
    gpm_compose_t *c = NULL;
    gpm_compose_opts_t o;
    gpm_compose_opts_init(&o);
    o.seed = seed;
    o.loop_check = check;
    assert_int_equal(gpm_compose_script_parse("t", script, &s), 0);
    int rc = gpm_compose_run(m, s, &o, &c);
    gpm_compose_script_destroy(s);
    if (rc < 0) {
        print_message("compose: %s\n", gpm_last_error());
        return NULL;
    }
    return c;
}

static gpm_compose_t *run(const gpm_model_t *m, const char *script, unsigned long seed)
{
    return run_check(m, script, seed, 0);
}

static void test_script_parse(void **state)
{
    (void)state;
    gpm_compose_script_t *s = NULL;
    assert_int_equal(gpm_compose_script_parse("t", "walk 3s, jump;\n# a comment\n walk 2.5 s # tail\nrun 90f, sit 500ms", &s), 0);
    assert_int_equal(s->nsteps, 5);
    assert_string_equal(s->steps[0].action, "walk");
    assert_true(s->steps[0].seconds == 3);
    assert_true(s->steps[1].seconds < 0 && s->steps[1].frames == 0);
    assert_true(s->steps[2].seconds == 2.5);
    assert_int_equal(s->steps[2].line, 3);
    assert_int_equal(s->steps[2].col, 2);
    assert_true(s->steps[3].seconds < 0 && s->steps[3].frames == 90);
    assert_true(s->steps[4].seconds == 0.5);
    gpm_compose_script_destroy(s);
    s = NULL;
    assert_int_equal(gpm_compose_script_parse("t", "walk 3", &s), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "t:1:6: expected a duration with a unit"));
    assert_int_equal(gpm_compose_script_parse("t", "walk 3s\njump 2x", &s), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "t:2:6:"));
    assert_int_equal(gpm_compose_script_parse("t", "walk 3s 4s 5s", &s), GPM_EDATA);
    assert_int_equal(gpm_compose_script_parse("t", " , # nothing\n", &s), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "expected at least one step"));
    assert_int_equal(gpm_compose_script_parse("t", "walk -2s", &s), GPM_EDATA);
    assert_null(s);
}

static void test_refusals(void **state)
{
    (void)state;
    gpm_model_t *m = model(0);
    gpm_compose_script_t *s = NULL;
    gpm_compose_t *c = NULL;
    struct {
        const char *script, *msg;
    } cases[] = {
        {"walk 1s, jmup", "step 2 ('jmup', script 1:10): the model has no action 'jmup' (it has walk, jog)"},
        {"walk 1s, walk 2s", "step 2 ('walk', script 1:10) repeats the action of step 1"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        assert_int_equal(gpm_compose_script_parse("t", cases[k].script, &s), 0);
        int rc = gpm_compose_run(m, s, NULL, &c);
        gpm_compose_script_destroy(s);
        assert_int_equal(rc, GPM_EDATA);
        assert_null(c);
        if (!strstr(gpm_last_error(), cases[k].msg)) fail_msg("got '%s'", gpm_last_error());
    }
    /* a transition the model does not keep: drop jog -> walk */
    m->npaths = 1;
    assert_int_equal(gpm_compose_script_parse("t", "walk 1s,\njog 2s, walk", &s), 0);
    assert_int_equal(gpm_compose_run(m, s, NULL, &c), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "step 3 ('walk', script 2:9): the model keeps no transition from jog to walk"));
    gpm_compose_script_destroy(s);
    m->npaths = 2;
    /* every pair kept, but walk -> jog leaving walk at frame 10, before jog -> walk enters it (21):
     * no walk loop to come round again, so jog, walk, jog cannot be played */
    m->paths[0].nodes[0] = m->seq[0].start + 10;
    assert_int_equal(gpm_compose_script_parse("t", "jog 1s, walk 1s, jog", &s), 0);
    assert_int_equal(gpm_compose_run(m, s, NULL, &c), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "step 3 ('jog', script 1:18): no sequence of the model's kept transitions"));
    gpm_compose_script_destroy(s);
    gpm_model_destroy(&m);
}

static void test_timing(void **state)
{
    (void)state;
    gpm_model_t *m = model(1);
    gpm_compose_t *c = run(m, "walk 3s, jog 2s, walk 4s", 1);
    assert_non_null(c);
    /* walk starts at its frame 31, plays to 99, loops (2 frames) to 41, leaves at 60: the switch
     * is at output frame (100 - 31) + 2 + (60 - 41) = 90 = 3 s exactly */
    assert_int_equal(c->steps[0].first, 0);
    assert_int_equal(c->steps[0].seq_first, 31);
    assert_int_equal(c->steps[0].loops, 1);
    assert_int_equal(c->steps[1].first, 90);
    assert_int_equal(c->steps[1].path_in, 0);
    assert_int_equal(c->steps[1].trans_frames, 2);
    /* jog entered at 31 at frame 92 can only leave at 90: frame 92 + 59 = 151, one frame late
     * (its loop would come back 75 frames later) */
    assert_int_equal(c->steps[1].loops, 0);
    assert_int_equal(c->steps[2].first, 151);
    assert_int_equal(c->steps[2].path_in, 1);
    /* walk entered at 21 at 153 must end at 270: 79 frames to 99, the loop, then 41..76 */
    assert_int_equal(c->steps[2].loops, 1);
    assert_int_equal(c->clip->nframes, 270);
    assert_int_equal(c->nseams, 4);
    assert_true(fabs(c->max_start_error - 1.0 / 30) < 1e-9);
    assert_true(fabs(c->steps[2].req_start - 5.0) < 1e-9);
    gpm_str_t t = GPM_STR_INIT;
    assert_int_equal(gpm_compose_tsv(c, m, &t), 0);
    /* the paths column: every path played, the switch first (1-based output frames) */
    assert_non_null(strstr(t.s, "\n1\twalk\t0.000\t0.000\t3.000\t3.000\t1\t90\t-\t0\t1\t-\t70:2:walk-walk-1\n"));
    assert_non_null(strstr(t.s, "\n2\tjog\t3.000\t3.000\t2.000\t2.033\t91\t61\twalk-jog-1\t2\t0\t-\t91:2:walk-jog-1\n"));
    assert_non_null(strstr(t.s, "\n3\twalk\t5.000\t5.033\t4.000\t3.967\t152\t119\tjog-walk-1\t2\t1\t-\t"
                                "152:2:jog-walk-1,233:2:walk-walk-1\n"));
    gpm_str_free(&t);
    /* the same script, the same clip; the root is continuous: no frame moves the root further
     * than the fastest captured step (the trajectory is integrated across the cuts) */
    gpm_compose_t *c2 = run(m, "walk 3s, jog 2s, walk 4s", 1);
    assert_int_equal(c2->clip->nframes, c->clip->nframes);
    assert_memory_equal(c2->clip->data, c->clip->data,
                        (size_t)c->clip->nframes * (size_t)c->clip->skel->nchan * sizeof(double));
    gpm_compose_destroy(c2);
    int tj = m->layout.traj_joint, ch0 = c->clip->skel->joints[tj].chan0, nch = c->clip->skel->nchan;
    double maxstep = 0;
    for (int f = 1; f < c->clip->nframes; f++) {
        double d2 = 0;
        for (int a = 0; a < 3; a++) {
            double dv = c->clip->data[(size_t)f * nch + ch0 + a] - c->clip->data[(size_t)(f - 1) * nch + ch0 + a];
            d2 += dv * dv;
        }
        if (sqrt(d2) > maxstep) maxstep = sqrt(d2);
    }
    assert_true(maxstep < 0.1 * gpm_skeleton_height(m->skel));
    gpm_compose_destroy(c);

    /* an open step plays to the end of its clip, or to the latest switch; without loops a long
     * step says why it ends early */
    gpm_model_t *m2 = model(0);
    c = run(m2, "walk, jog 1s", 1);
    assert_non_null(c);
    assert_int_equal(c->steps[1].first, 60); /* walk from 0 leaves at its only switch, 60 */
    assert_true(strstr(c->steps[0].note, "played frames 1-61 of ") &&
                    strstr(c->steps[0].note, "the latest transition to jog leaves there"));
    assert_string_equal(c->steps[1].note, "");
    assert_int_equal(c->clip->nframes, 90);
    gpm_compose_destroy(c);
    c = run(m2, "walk 5s, jog", 1);
    assert_non_null(c);
    assert_non_null(strstr(c->steps[1].note, "starts 3.00 s early"));
    assert_non_null(strstr(c->steps[1].note, "no walk loop: build with --loops"));
    gpm_compose_destroy(c);
    gpm_model_destroy(&m2);
    gpm_model_destroy(&m);
}

/* Why a step starts off its time; a step within 0.5 s whenever some plan can; an open step that
 * loops to reach its only exit; loops that fail eval's checks are not played. */
static void test_timing_why(void **state)
{
    (void)state;
    gpm_model_t *m = model(1);
    /* jog entered at its frame 31 leaves only at 90 (or 76 frames later through its loop), so a
     * jog step lasts at least 2 + 59 frames = 2.03 s: a 1 s step cannot be played. Rather than
     * start walk 1.03 s late, the plan ends the first walk 0.5 s early (walk from frame 46 to 60:
     * 75 frames) and starts the last walk 0.53 s late, and says why */
    gpm_compose_t *c = run(m, "walk 3s, jog 1s, walk", 1);
    assert_non_null(c);
    assert_int_equal(c->steps[1].first, 75);
    assert_string_equal(c->steps[1].note, "");
    assert_int_equal(c->steps[2].first, 75 + 61);
    assert_non_null(strstr(c->steps[2].note, "starts 0.53 s late: step 2 (jog, 2.50-4.00 s) is shorter than the "
                                             "model's shortest switch interval there: its first switch to walk starts "
                                             "2.03 s after the step starts"));
    gpm_compose_destroy(c);
    /* jog 3.5 s: from its entry jog switches to walk 2.03 s after the step starts, or through its
     * loop (110 -> 35: 76 frames) 2.53 s later; 3.5 s lies between, over 0.5 s from each. The plan
     * starts the jog 0.5 s early (walk 75 frames) and the last walk 0.57 s late, and lists them */
    c = run(m, "walk 3s, jog 3.5s, walk", 1);
    assert_non_null(c);
    assert_int_equal(c->steps[1].first, 75);
    assert_int_equal(c->steps[1].loops, 1);
    assert_int_equal(c->steps[2].first, 75 + 61 + 76);
    assert_non_null(strstr(c->steps[2].note, "starts 0.57 s late: jog (from 2.50 s) switches to walk only at 4.53, "
                                             "7.07, 9.60 s, none within 0.5 s of 6.50 s"));
    gpm_compose_destroy(c);
    /* with the loops judged by eval, the cuts fail its checks: a 5 s walk would need its loop, but
     * a flawed loop plays only where the script cannot be played otherwise, so walk ends early */
    c = run_check(m, "walk 5s, jog", 1, 1);
    assert_non_null(c);
    assert_int_equal(c->steps[0].loops, 0);
    assert_non_null(c->loops_dropped);
    assert_non_null(strstr(c->loops_dropped, "walk-walk-1 ("));
    assert_non_null(strstr(c->steps[1].note, "its loops fail eval's checks"));
    gpm_compose_destroy(c);
    gpm_model_destroy(&m);

    /* a step that cannot last its duration from where it is entered: jog lasts 2 + (90 - 30) = 61
     * frames, or 76 more per loop (2.03, 4.57, 7.10 s), so for 3.3 s the plan moves its start
     * (walk 1 s ends at 1.77 s, 0.77 s late) and the note says what the jog can last */
    m = model(1);
    c = run(m, "walk 1s, jog 3.3s, walk 1s", 1);
    assert_non_null(c);
    assert_non_null(strstr(c->steps[1].note, "starts 0.77 s late: a switch nearer its time would put a later step "
                                             "further off: from where it is entered, jog can last only 2.03, 4.57, "
                                             "7.10 s before its switch to walk (each loop adds a whole cycle), none "
                                             "within 0.5 s of the 3.30 s asked"));
    gpm_compose_destroy(c);
    gpm_model_destroy(&m);

    /* jog entered at 101, after its only exit (90): the open step loops (110 -> 35) to reach it */
    m = model_at(1, 1);
    c = run(m, "walk 1s, jog, walk", 1);
    assert_non_null(c);
    assert_int_equal(c->steps[1].loops, 1);
    assert_int_equal(c->steps[1].nframes, 2 + (110 - 101) + 2 + (90 - 36));
    assert_non_null(strstr(c->steps[1].note, "looped back 1 time and left at frame 91 ("));
    gpm_compose_destroy(c);
    /* a loop that fails eval's checks still plays where nothing else plays the script, and says so
     * (the 2-frame cut also slides the jog's feet along the floor further than its source does) */
    c = run_check(m, "walk 1s, jog, walk", 1, 1);
    assert_non_null(c);
    assert_int_equal(c->steps[1].loops, 1);
    assert_non_null(strstr(c->steps[1].note, "plays loop jog-jog-1, which fails eval's seam, smoothness and floor-slide "
                                             "checks: the script has no other way"));
    gpm_compose_destroy(c);
    gpm_model_destroy(&m);
    /* a last step longer than its clip, without loops: it ends early and says why */
    m = model_at(0, 0);
    c = run(m, "walk 1s, jog 5s", 1);
    assert_non_null(c);
    assert_non_null(strstr(c->steps[1].note, "ends 1.97 s early: its clip runs out and the model has no loop for it"));
    gpm_compose_destroy(c);
    gpm_model_destroy(&m);
    m = model_at(0, 1);
    gpm_compose_script_t *s = NULL;
    assert_int_equal(gpm_compose_script_parse("t", "walk 1s, jog, walk", &s), 0);
    assert_int_equal(gpm_compose_run(m, s, NULL, &c), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "and it has no loop (build with --loops)"));
    gpm_compose_script_destroy(s);
    gpm_model_destroy(&m);
}

/* eval's windows of a composed clip: 1 s of context either side of each played path (as export
 * gives a transition clip), cut at the nearest switch between actions (a step's loops count as
 * its action), and no lead check for a loop. On test_timing's plan, 270 frames at 30 fps, paths at
 * output frames (0-based) 69 (walk loop), 90 (walk -> jog), 151 (jog -> walk), 232 (walk loop),
 * each 2 frames. Before, a window ran from the path before to the path after (the first one
 * 0..90, the second 71..151), so a switch followed closely by a loop was judged on a few frames. */
static void test_windows(void **state)
{
    (void)state;
    gpm_model_t *m = model(1);
    gpm_compose_t *c = run(m, "walk 3s, jog 2s, walk 4s", 1);
    assert_non_null(c);
    assert_int_equal(c->clip->nframes, 270);
    gpm_str_t t = GPM_STR_INIT;
    assert_int_equal(gpm_compose_tsv(c, m, &t), 0);
    char dir[] = "/tmp/gpmgm-compose-XXXXXX", tsv[300];
    assert_non_null(mkdtemp(dir));
    snprintf(tsv, sizeof tsv, "%s/c.tsv", dir);
    assert_int_equal(gpm_file_save(tsv, t.s, t.l), 0);
    gpm_str_free(&t);
    gpm_compose_window_t *w = NULL;
    int n = gpm_compose_windows(m, c->clip, "c.bvh", tsv, &w);
    remove(tsv);
    rmdir(dir);
    assert_int_equal(n, 4);
    /* {lead_in, path_frames, lead_out, no_lead}; the window starts path_first - lead_in */
    const int want[4][5] = {{69, 30, 2, 19, 1},  /* the loop: its 1 s after stops at the switch at 90 */
                            {90, 30, 2, 30, 0},  /* the switch: 1 s either side, the loop at 69 inside */
                            {151, 30, 2, 30, 0}, /* the return */
                            {232, 30, 2, 30, 1}};
    for (int k = 0; k < 4; k++) {
        assert_int_equal(w[k].lead_in, want[k][1]);
        assert_int_equal(w[k].path_frames, want[k][2]);
        assert_int_equal(w[k].lead_out, want[k][3]);
        assert_int_equal(w[k].no_lead, want[k][4]);
        assert_int_equal(w[k].clip->nframes, want[k][1] + want[k][2] + want[k][3]);
        /* the window is the clip's own frames from path_first - lead_in on */
        const size_t nch = (size_t)c->clip->skel->nchan;
        assert_memory_equal(w[k].clip->data, c->clip->data + (size_t)(want[k][0] - want[k][1]) * nch,
                            (size_t)w[k].clip->nframes * nch * sizeof(double));
    }
    assert_non_null(strstr(w[0].name, "c.bvh seam 1 (walk-walk-1)"));
    assert_int_equal(w[1].source_seq, 0);
    assert_int_equal(w[1].target_seq, 1);
    /* eval applies the lead check to the switches and not to the loops */
    gpm_eval_clip_t ec[4];
    for (int k = 0; k < 4; k++)
        ec[k] = (gpm_eval_clip_t){w[k].name, w[k].clip, w[k].source_seq, w[k].target_seq, w[k].lead_in,
                                  w[k].path_frames, w[k].lead_out, w[k].no_lead};
    gpm_eval_t *e = NULL;
    assert_int_equal(gpm_eval_clips(m, NULL, ec, 4, &e), 0);
    for (int k = 0; k < 4; k++) {
        assert_int_equal((e->clips[k].known & GPM_EVAL_FAIL_LEAD) != 0, !w[k].no_lead);
        assert_int_equal((e->clips[k].known & GPM_EVAL_FAIL_SEAM) != 0, 1);
    }
    assert_true(fabs(e->lead_min_s - 1.0) < 1e-9); /* the switches' 30 frames, not the loop's 19 */
    gpm_eval_destroy(e);
    gpm_compose_windows_free(w, n);
    gpm_compose_destroy(c);
    gpm_model_destroy(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_script_parse),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_timing),
        cmocka_unit_test(test_timing_why),
        cmocka_unit_test(test_windows),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
