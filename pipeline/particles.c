/* particles.c: mean rollouts of f_D and the reachability experiment (Ukita & Kanade Sec. 3.2).
 *
 * Nearest training points are found by brute force: models hold at most a few thousand latent
 * points in q = 3 dimensions, so one pass over them per particle and step is cheaper than any
 * index would be to build and keeps the answer exact (ties go to the lower row). */
#include "particles.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gp.h"
#include "model_lookup.h"
#include "particle.h"
#include "prior.h"
#include "rng.h"

int gpm_model_actions(const gpm_model_t *m, char (*labels)[64], int *seq_action)
{
    int *act = gpm_malloc((size_t)m->nseq + 1, sizeof(int));
    if (!act) return GPM_ENOMEM;
    int n = gpm_model_seq_actions(m, act);
    if (n > GPM_PARTICLES_MAX_ACTIONS) n = gpm_error(GPM_EDATA, "the model has %d actions, more than %d", n, GPM_PARTICLES_MAX_ACTIONS);
    for (int s = n < 0 ? m->nseq : 0; s < m->nseq; s++) {
        if (seq_action) seq_action[s] = act[s];
        snprintf(labels[act[s]], 64, "%s", m->seq[s].action);
    }
    free(act);
    return n;
}

static double dist2_rows(const gpm_mat_t *A, int i, const gpm_mat_t *B, int j)
{
    double s = 0;
    for (int c = 0; c < A->cols; c++) {
        double d = GPM_AT(A, i, c) - GPM_AT(B, j, c);
        s += d * d;
    }
    return s;
}

/* Which training latent points the model's maps condition on, and the action of each (-1: a
 * refit path point). */
typedef struct {
    const gpm_mat_t *X;
    int *label;
    double beta;        /* dynamics noise precision */
} latent_set_t;

static int latent_set(const gpm_model_t *m, const int *seq_action, latent_set_t *ls)
{
    int refit = m->stage >= GPM_STAGE_REFIT;
    ls->X = refit ? &m->refit.X : &m->X;
    ls->beta = refit ? m->refit.thetad[3] : m->thetad[3];
    if (!(ls->label = gpm_malloc((size_t)ls->X->rows + 1, sizeof(int)))) return GPM_ENOMEM;
    for (int i = 0; i < ls->X->rows; i++) ls->label[i] = -1;
    for (int s = 0; s < m->nseq; s++)
        for (int t = 0; t < m->seq[s].nframes && m->seq[s].start + t < ls->X->rows; t++)
            ls->label[m->seq[s].start + t] = seq_action[s];
    return 0;
}

/* Squared distance from x (q values) to the nearest row of X, over the rows whose label is want
 * (any label when want < -1); *row gets that row. */
static double nearest(const gpm_mat_t *X, const int *label, int want, const double *x, int *row)
{
    double best = INFINITY;
    int bi = -1;
    for (int i = 0; i < X->rows; i++) {
        if (want >= -1 && label[i] != want) continue;
        double s = 0;
        for (int c = 0; c < X->cols; c++) {
            double d = GPM_AT(X, i, c) - x[c];
            s += d * d;
        }
        if (s < best) {
            best = s;
            bi = i;
        }
    }
    if (row) *row = bi;
    return best;
}

int gpm_rollout_figures(const gpm_model_t *m, double radius, gpm_rollout_figures_t *out)
{
    int rc = 0, q = m->X.cols, N = m->X.rows;
    int seq_action[4096];
    gpm_prior_t *p = NULL;
    latent_set_t ls = {0};
    double *buf = NULL, *work = NULL;
    memset(out, 0, sizeof *out);
    if (m->nseq > 4096) return gpm_error(GPM_EDATA, "the model has more than 4096 sequences");
    if (!(radius > 0) || !isfinite(radius)) return gpm_error(GPM_EUSAGE, "rollout: radius must be > 0, found %g", radius);
    if ((rc = gpm_model_actions(m, out->labels, seq_action)) < 0) return rc;
    out->nactions = rc;
    rc = 0;
    if ((rc = gpm_prior_init(m, GPM_PRIOR_AUTO, &p)) < 0) return rc;
    if ((rc = latent_set(m, seq_action, &ls)) < 0) goto done;
    const gpm_gp_t *fd = gpm_prior_gp_step(p);
    int nfd;
    gpm_gp_dims(fd, &nfd, NULL, NULL);
    buf = gpm_malloc((size_t)N + 1, sizeof *buf);
    work = gpm_malloc((size_t)nfd + 2 * (size_t)q, sizeof *work);
    if (!buf || !work) { rc = GPM_ENOMEM; goto done; }
    double *x = work + nfd, *x1 = x + q;
    if ((rc = gpm_median_nn_distance(&m->X, &out->spacing)) < 0) goto done;
    double r2 = radius * out->spacing * radius * out->spacing;
    for (int a = 0; a < out->nactions; a++) {
        /* the action's sample steps and in-sample one-step ratios */
        int n = 0, first = -1;
        for (int s = 0; s < m->nseq; s++) {
            if (seq_action[s] != a) continue;
            if (first < 0) first = s;
            for (int t = m->seq[s].start; t + 1 < m->seq[s].start + m->seq[s].nframes; t++) buf[n++] = sqrt(dist2_rows(&m->X, t, &m->X, t + 1));
        }
        out->step[a] = gpm_median(buf, n);
        n = 0;
        for (int s = 0; s < m->nseq; s++) {
            if (seq_action[s] != a) continue;
            for (int t = m->seq[s].start; t + 1 < m->seq[s].start + m->seq[s].nframes; t++) {
                double st = sqrt(dist2_rows(&m->X, t, &m->X, t + 1)), e = 0;
                for (int c = 0; c < q; c++) x[c] = GPM_AT(&m->X, t, c);
                gpm_gp_predict1(fd, x, 1, x1, NULL, work);
                for (int c = 0; c < q; c++) e += (x1[c] - GPM_AT(&m->X, t + 1, c)) * (x1[c] - GPM_AT(&m->X, t + 1, c));
                buf[n++] = st > 0 ? sqrt(e) / st : (e > 0 ? INFINITY : 0);
            }
        }
        out->onestep[a] = gpm_median(buf, n);
        /* the mean rollout from the first sequence's first point, for that sequence's length */
        int L = m->seq[first].nframes, moving = 0, near = 0;
        out->steps[a] = L;
        for (int t = m->seq[first].start; t + 1 < m->seq[first].start + L; t++)
            out->moving_data[a] += sqrt(dist2_rows(&m->X, t, &m->X, t + 1)) >= 0.5 * out->step[a];
        if (L > 1) out->moving_data[a] /= L - 1;
        for (int c = 0; c < q; c++) x[c] = GPM_AT(&m->X, m->seq[first].start, c);
        for (int t = 1; t < L; t++) {
            double st = 0;
            gpm_gp_predict1(fd, x, 1, x1, NULL, work);
            for (int c = 0; c < q; c++) {
                st += (x1[c] - x[c]) * (x1[c] - x[c]);
                x[c] = x1[c];
            }
            moving += sqrt(st) >= 0.5 * out->step[a];
            near += nearest(ls.X, ls.label, a, x, NULL) <= r2;
        }
        out->moving[a] = L > 1 ? (double)moving / (L - 1) : 0;
        out->near[a] = L > 1 ? (double)near / (L - 1) : 0;
    }
done:
    gpm_prior_destroy(p);
    free(ls.label);
    free(buf);
    free(work);
    return rc;
}

int gpm_particles_step(const gpm_gp_t *fd, double beta, double noise, gpm_mat_t *P, double *var, gpm_rng_t *rng)
{
    gpm_mat_t mean = GPM_MAT_INIT;
    int rc;
    if (noise > 0 && (!var || !rng || !(beta > 0)))
        return gpm_error(GPM_EUSAGE, "particles: a noisy step needs a variance buffer, a generator and a precision > 0");
    if ((rc = gpm_gp_predict(fd, P, &mean, noise > 0 ? var : NULL)) < 0) return rc;
    for (int i = 0; i < P->rows; i++) {
        double sd = noise > 0 ? noise * sqrt(var[i] + 1.0 / beta) : 0.0;
        for (int c = 0; c < P->cols; c++) GPM_AT(P, i, c) = GPM_AT(&mean, i, c) + (sd > 0 ? sd * gpm_rng_normal(rng) : 0.0);
    }
    gpm_mat_destroy(&mean);
    return 0;
}

void gpm_particles_opts_init(gpm_particles_opts_t *o)
{
    o->n = 256;
    o->steps = 0;
    o->noise = 1.0;
    o->hold = 10;
    o->radius = 3.0;
    o->seed = 1;
}

int gpm_particles_opts_check(const gpm_particles_opts_t *o)
{
    if (o->n < 1 || o->n > 1000000) return gpm_error(GPM_EUSAGE, "particles: --n must be in [1, 1000000], found %d", o->n);
    if (o->steps < 0) return gpm_error(GPM_EUSAGE, "particles: --steps must be >= 0, found %d", o->steps);
    if (!isfinite(o->noise) || o->noise < 0) return gpm_error(GPM_EUSAGE, "particles: --noise must be >= 0, found %g", o->noise);
    if (o->hold < 1) return gpm_error(GPM_EUSAGE, "particles: --hold must be >= 1, found %d", o->hold);
    if (!isfinite(o->radius) || !(o->radius > 0)) return gpm_error(GPM_EUSAGE, "particles: --radius must be > 0, found %g", o->radius);
    return 0;
}

int gpm_particles_run(const gpm_model_t *m, const gpm_particles_opts_t *o, gpm_particles_result_t *out)
{
    int rc, q = m->X.cols, seq_action[4096];
    gpm_prior_t *p = NULL;
    latent_set_t ls = {0};
    gpm_mat_t P = GPM_MAT_INIT;
    double *var = NULL, *reached_at = NULL, *buf = NULL;
    int *run_label = NULL, *run_len = NULL, *run_start = NULL;
    memset(out, 0, sizeof *out);
    if ((rc = gpm_particles_opts_check(o)) < 0) return rc;
    if (m->nseq > 4096) return gpm_error(GPM_EDATA, "the model has more than 4096 sequences");
    if ((rc = gpm_model_actions(m, out->labels, seq_action)) < 0) return rc;
    int A = out->nactions = rc, n = o->n;
    int steps = o->steps;
    if (steps == 0)
        for (int s = 0; s < m->nseq; s++)
            if (2 * m->seq[s].nframes > steps) steps = 2 * m->seq[s].nframes;
    out->n = n;
    out->steps = steps;
    if ((rc = gpm_prior_init(m, GPM_PRIOR_AUTO, &p)) < 0) return rc;
    if ((rc = latent_set(m, seq_action, &ls)) < 0) goto done;
    const gpm_gp_t *fd = gpm_prior_gp_step(p);
    if ((rc = gpm_median_nn_distance(&m->X, &out->spacing)) < 0) goto done;
    double r2 = o->radius * out->spacing * o->radius * out->spacing, sd0 = out->spacing / sqrt((double)q);
    for (int a = 0; a < A; a++) out->end_other[a] = INFINITY;
    for (int s = 0; s < m->nseq; s++) {
        int last = m->seq[s].start + m->seq[s].nframes - 1, a = seq_action[s];
        for (int i = 0; i < ls.X->rows; i++) {
            if (ls.label[i] < 0 || ls.label[i] == a) continue;
            double d = sqrt(dist2_rows(&m->X, last, ls.X, i)) / out->spacing;
            if (d < out->end_other[a]) out->end_other[a] = d;
        }
    }
    if ((rc = gpm_mat_init(&P, n, q)) < 0) goto done;
    var = gpm_malloc((size_t)n, sizeof *var);
    reached_at = gpm_malloc((size_t)n * (size_t)A, sizeof *reached_at);
    buf = gpm_malloc((size_t)n, sizeof *buf);
    run_label = gpm_malloc((size_t)n, sizeof *run_label);
    run_len = gpm_malloc((size_t)n, sizeof *run_len);
    run_start = gpm_malloc((size_t)n, sizeof *run_start);
    if (!var || !reached_at || !buf || !run_label || !run_len || !run_start) { rc = GPM_ENOMEM; goto done; }
    for (int a = 0; a < A; a++) {
        /* one stream per source action, so adding an action does not change the others' draws */
        gpm_rng_t rng;
        gpm_rng_seed(&rng, (uint64_t)o->seed * 0x100000001b3ULL + (uint64_t)a);
        int k = 0;
        for (int s = 0; k < n; s = (s + 1) % m->nseq) {
            if (seq_action[s] != a) continue;
            for (int c = 0; c < q; c++) GPM_AT(&P, k, c) = GPM_AT(&m->X, m->seq[s].start, c) + sd0 * gpm_rng_normal(&rng);
            k++;
        }
        for (int i = 0; i < n * A; i++) reached_at[i] = -1;
        for (int i = 0; i < n; i++) run_label[i] = -2, run_len[i] = 0, run_start[i] = 0;
        for (int t = 1; t <= steps; t++) {
            if ((rc = gpm_particles_step(fd, ls.beta, o->noise, &P, var, &rng)) < 0) goto done;
            for (int i = 0; i < n; i++) {
                double x[64];
                for (int c = 0; c < q; c++) x[c] = GPM_AT(&P, i, c);
                int row;
                double d2 = nearest(ls.X, ls.label, -2, x, &row);
                int lab = row >= 0 && d2 <= r2 ? ls.label[row] : -1;
                if (lab == run_label[i]) run_len[i]++;
                else {
                    run_label[i] = lab;
                    run_len[i] = 1;
                    run_start[i] = t;
                }
                if (lab >= 0 && run_len[i] >= o->hold && reached_at[(size_t)i * A + lab] < 0)
                    reached_at[(size_t)i * A + lab] = run_start[i];
            }
        }
        for (int b = 0; b < A; b++) {
            int got = 0;
            if (b == a) {
                for (int i = 0; i < n; i++) got += run_label[i] == a;
                out->reached[a][a] = (double)got / n;
                out->median_steps[a][a] = NAN;
                continue;
            }
            for (int i = 0; i < n; i++)
                if (reached_at[(size_t)i * A + b] > 0) buf[got++] = reached_at[(size_t)i * A + b];
            out->reached[a][b] = (double)got / n;
            out->median_steps[a][b] = gpm_median(buf, got);
        }
    }
done:
    gpm_mat_destroy(&P);
    gpm_prior_destroy(p);
    free(ls.label);
    free(var);
    free(reached_at);
    free(buf);
    free(run_label);
    free(run_len);
    free(run_start);
    return rc;
}
