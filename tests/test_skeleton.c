/* test_skeleton.c: skeleton building, channel conventions and forward kinematics, pinned by
 * positions derived by hand. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rotation.h"
#include "skeleton.h"

#define D90 (3.14159265358979323846 / 2)

static void set_chan(gpm_skeleton_t *s, int j, int n, const gpm_chan_t *ch)
{
    s->joints[j].nchan = n;
    for (int i = 0; i < n; i++) s->joints[j].chan[i] = ch[i];
}

static void set_off(gpm_skeleton_t *s, int j, double x, double y, double z)
{
    s->joints[j].offset[0] = x;
    s->joints[j].offset[1] = y;
    s->joints[j].offset[2] = z;
}

static void assert_pos(const double *pos, int j, double x, double y, double z)
{
    const double *p = pos + 3 * j;
    if (fabs(p[0] - x) > 1e-12 || fabs(p[1] - y) > 1e-12 || fabs(p[2] - z) > 1e-12)
        fail_msg("joint %d at (%.15g, %.15g, %.15g), expected (%g, %g, %g)", j, p[0], p[1], p[2], x,
                 y, z);
}

/* Hips (6 channels, Zrot Xrot Yrot) -> Chest (0,10,0) -> Chest_End (0,0,5); Hips -> Arm (10,0,0)
 * with Zrot Xrot Yrot -> Arm_End (0,-4,0). */
static gpm_skeleton_t *bvh_skel(void)
{
    gpm_skeleton_t *s = gpm_skeleton_init();
    assert_non_null(s);
    static const gpm_chan_t six[6] = {GPM_CH_XPOS, GPM_CH_YPOS, GPM_CH_ZPOS,
                                      GPM_CH_ZROT, GPM_CH_XROT, GPM_CH_YROT};
    static const gpm_chan_t zxy[3] = {GPM_CH_ZROT, GPM_CH_XROT, GPM_CH_YROT};
    assert_int_equal(gpm_skeleton_add_joint(s, "Hips", -1), 0);
    assert_int_equal(gpm_skeleton_add_joint(s, "Chest", 0), 1);
    assert_int_equal(gpm_skeleton_add_joint(s, "Chest_End", 1), 2);
    assert_int_equal(gpm_skeleton_add_joint(s, "Arm", 0), 3);
    assert_int_equal(gpm_skeleton_add_joint(s, "Arm_End", 3), 4);
    set_chan(s, 0, 6, six);
    set_chan(s, 1, 3, zxy);
    set_chan(s, 3, 3, zxy);
    s->joints[2].end_site = s->joints[4].end_site = 1;
    set_off(s, 1, 0, 10, 0);
    set_off(s, 2, 0, 0, 5);
    set_off(s, 3, 10, 0, 0);
    set_off(s, 4, 0, -4, 0);
    assert_int_equal(gpm_skeleton_finish(s), 0);
    return s;
}

static void test_build_find_dup(void **state)
{
    (void)state;
    gpm_skeleton_t *s = bvh_skel();
    assert_int_equal(s->nchan, 12);
    assert_int_equal(s->joints[1].chan0, 6);
    assert_int_equal(s->joints[3].chan0, 9);
    assert_int_equal(gpm_skeleton_find(s, "Arm"), 3);
    assert_int_equal(gpm_skeleton_find(s, "Nope"), -1);
    assert_true(s->joints[1].limits[0][0] == -INFINITY && s->joints[1].limits[0][1] == INFINITY);
    assert_true(s->joints[1].axis[0] == 1 && s->joints[1].axis[4] == 1 && s->joints[1].axis[1] == 0);
    gpm_skeleton_t *d = gpm_skeleton_dup(s);
    assert_non_null(d);
    assert_int_equal(d->njoints, 5);
    assert_string_equal(d->joints[4].name, "Arm_End");
    assert_ptr_not_equal(d->joints[4].name, s->joints[4].name);
    gpm_skeleton_destroy(s);
    gpm_skeleton_destroy(d);
    gpm_skeleton_destroy(NULL);

    /* a bad parent is refused by add_joint and by finish */
    s = gpm_skeleton_init();
    assert_int_equal(gpm_skeleton_add_joint(s, "a", -1), 0);
    assert_true(gpm_skeleton_add_joint(s, "b", 5) < 0);
    assert_int_equal(gpm_skeleton_add_joint(s, "b", 0), 1);
    s->joints[1].parent = 1;
    assert_true(gpm_skeleton_finish(s) < 0);
    s->joints[1].parent = 0;
    s->joints[1].end_site = 1;
    s->joints[1].nchan = 1;
    assert_true(gpm_skeleton_finish(s) < 0);
    gpm_skeleton_destroy(s);
}

static void test_bvh_golden(void **state)
{
    (void)state;
    gpm_skeleton_t *s = bvh_skel();
    double f[12] = {0}, pos[15], rot[45];

    /* Frame A. Hips at (1,2,3), Zrot 90 Xrot 90 Yrot 0 -> R_hips = Rz(90) Rx(90).
     * Chest offset (0,10,0): Rx(90)(0,10,0) = (0,0,10); Rz(90)(0,0,10) = (0,0,10)
     *   -> Chest at (1,2,13). (The other order Rx Rz would give (-9,2,3).)
     * Chest Yrot 90 -> R_chest = Rz Rx Ry. Chest_End offset (0,0,5): Ry(90)(0,0,5) = (5,0,0);
     *   Rx(90)(5,0,0) = (5,0,0); Rz(90)(5,0,0) = (0,5,0) -> Chest_End at (1,7,13).
     * Arm offset (10,0,0): Rx(90)(10,0,0) = (10,0,0); Rz(90)(10,0,0) = (0,10,0) -> Arm (1,12,3).
     * Arm rotations 0: Arm_End (0,-4,0) -> Rx(90)(0,-4,0) = (0,0,-4), Rz(90) keeps it
     *   -> Arm_End (1,12,-1). */
    double fa[12] = {1, 2, 3, D90, D90, 0, 0, 0, D90, 0, 0, 0};
    memcpy(f, fa, sizeof f);
    gpm_skeleton_fk(s, f, pos, rot);
    assert_pos(pos, 0, 1, 2, 3);
    assert_pos(pos, 1, 1, 2, 13);
    assert_pos(pos, 2, 1, 7, 13);
    assert_pos(pos, 3, 1, 12, 3);
    assert_pos(pos, 4, 1, 12, -1);

    /* Frame B. Hips at 0 with Z = X = Y = 90: R = Rz Rx Ry. Arm offset (10,0,0):
     * Ry(90)(10,0,0) = (0,0,-10); Rx(90)(0,0,-10) = (0,10,0); Rz(90)(0,10,0) = (-10,0,0).
     * Arm Zrot 90 only: R_arm = R_hips Rz(90). Arm_End (0,-4,0): Rz(90)(0,-4,0) = (4,0,0);
     * Ry(90)(4,0,0) = (0,0,-4); Rx(90)(0,0,-4) = (0,4,0); Rz(90)(0,4,0) = (-4,0,0)
     *   -> Arm_End at (-14,0,0). */
    double fb[12] = {0, 0, 0, D90, D90, D90, 0, 0, 0, D90, 0, 0};
    gpm_skeleton_fk(s, fb, pos, NULL);
    assert_pos(pos, 3, -10, 0, 0);
    assert_pos(pos, 4, -14, 0, 0);

    /* Rest height: Y up, positions 0, 10, 10, 0, -4 -> 14; with Z up: 0,0,5,0,0 -> 5. */
    assert_true(fabs(gpm_skeleton_height(s) - 14) < 1e-12);
    s->up = 2;
    assert_true(fabs(gpm_skeleton_height(s) - 5) < 1e-12);
    gpm_skeleton_destroy(s);
}

static void test_asf_golden(void **state)
{
    (void)state;
    gpm_skeleton_t *s = gpm_skeleton_init();
    s->source = GPM_SRC_ASF;
    static const gpm_chan_t dof[4] = {GPM_CH_XROT, GPM_CH_YROT, GPM_CH_ZROT, GPM_CH_LEN};
    assert_int_equal(gpm_skeleton_add_joint(s, "root", -1), 0);
    assert_int_equal(gpm_skeleton_add_joint(s, "femur", 0), 1);
    assert_int_equal(gpm_skeleton_add_joint(s, "tibia", 1), 2);
    set_off(s, 1, 0, -10, 0);
    set_off(s, 2, 0, 0, 5);
    set_chan(s, 1, 4, dof);
    s->joints[1].euler = GPM_EULER_ASF;
    /* axis 0 0 90 XYZ: C = Rz(90) Ry(0) Rx(0) = Rz(90) = [[0,-1,0],[1,0,0],[0,0,1]] */
    int xyz[3] = {0, 1, 2};
    double ax[3] = {0, 0, D90};
    gpm_euler_to_mat(xyz, GPM_EULER_ASF, ax, s->joints[1].axis);
    assert_int_equal(gpm_skeleton_finish(s), 0);
    double pos[9];

    /* rx = 90: M = Rx(90), L = C M C^T = rotation by 90 about C x = y, i.e. Ry(90).
     * tibia = (0,-10,0) + Ry(90)(0,0,5) = (0,-10,0) + (5,0,0) = (5,-10,0). */
    double f1[4] = {D90, 0, 0, 0};
    gpm_skeleton_fk(s, f1, pos, NULL);
    assert_pos(pos, 1, 0, -10, 0);
    assert_pos(pos, 2, 5, -10, 0);

    /* rx = 90, rz = 90: ASF "rx ry rz" is M = Rz Ry Rx = Rz(90) Rx(90);
     * L = C Rz(90) C^T C Rx(90) C^T = Rz(90) Ry(90). Ry(90)(0,0,5) = (5,0,0), Rz(90) -> (0,5,0):
     * tibia at (0,-5,0). (BVH order Rx Rz would give Ry(90) Rz(90) (0,0,5) = (5,-10,0).) */
    double f2[4] = {D90, 0, D90, 0};
    gpm_skeleton_fk(s, f2, pos, NULL);
    assert_pos(pos, 2, 0, -5, 0);

    /* l = 2 on femur lengthens femur's bone: tibia offset (0,0,5) -> (0,0,7). */
    double f3[4] = {0, 0, 0, 2};
    gpm_skeleton_fk(s, f3, pos, NULL);
    assert_pos(pos, 2, 0, -10, 7);
    gpm_skeleton_destroy(s);
}

static void test_position_channels(void **state)
{
    (void)state;
    gpm_skeleton_t *s = gpm_skeleton_init();
    assert_int_equal(gpm_skeleton_add_joint(s, "root", -1), 0);
    assert_int_equal(gpm_skeleton_add_joint(s, "slide", 0), 1);
    set_off(s, 0, 4, 5, 6);
    set_off(s, 1, 1, 2, 3);
    static const gpm_chan_t ypos[1] = {GPM_CH_YPOS};
    static const gpm_chan_t rot[1] = {GPM_CH_XROT};
    set_chan(s, 0, 1, rot);
    set_chan(s, 1, 1, ypos);
    assert_int_equal(gpm_skeleton_finish(s), 0);
    /* root at its offset (4,5,6) rotated Xrot 90; slide's Ypos 7 replaces the y offset:
     * t = (1,7,3); Rx(90)(1,7,3) = (1,-3,7) -> slide at (5,2,13). */
    double f[2] = {D90, 7}, pos[6], t[3];
    gpm_joint_local_translation(s, 1, f, t);
    assert_true(t[0] == 1 && t[1] == 7 && t[2] == 3);
    gpm_skeleton_fk(s, f, pos, NULL);
    assert_pos(pos, 0, 4, 5, 6);
    assert_pos(pos, 1, 5, 2, 13);
    /* rest frame puts the offset into position channels */
    double rf[2];
    gpm_skeleton_rest_frame(s, rf);
    assert_true(rf[0] == 0 && rf[1] == 2);
    gpm_skeleton_destroy(s);
}

static void test_partial_rotation_channels(void **state)
{
    (void)state;
    /* a joint with Yrotation Xrotation only composes those two, in listed order (BVH) and
     * reversed (ASF) */
    gpm_joint_t j;
    memset(&j, 0, sizeof j);
    gpm_mat3_identity(j.axis);
    j.nchan = 2;
    j.chan[0] = GPM_CH_YROT;
    j.chan[1] = GPM_CH_XROT;
    double f[2] = {0.4, -1.3}, L[9], A[9], B[9], E[9];
    gpm_rot_axis(1, 0.4, A);
    gpm_rot_axis(0, -1.3, B);
    j.euler = GPM_EULER_BVH;
    gpm_joint_local_rotation(&j, f, L);
    gpm_mat3_mul(A, B, E);
    for (int i = 0; i < 9; i++) assert_true(fabs(L[i] - E[i]) < 1e-15);
    j.euler = GPM_EULER_ASF;
    gpm_joint_local_rotation(&j, f, L);
    gpm_mat3_mul(B, A, E);
    for (int i = 0; i < 9; i++) assert_true(fabs(L[i] - E[i]) < 1e-15);
}

static void test_clip(void **state)
{
    (void)state;
    gpm_skeleton_t *s = bvh_skel();
    gpm_clip_t *c = gpm_clip_init(s, 7, 1.0 / 120);
    assert_non_null(c);
    assert_ptr_equal(c->skel, s);
    for (int i = 0; i < 7 * 12; i++) assert_true(c->data[i] == 0.0);
    c->data[5] = 3;
    gpm_clip_t *d = gpm_clip_dup(c);
    assert_non_null(d);
    assert_true(d->data[5] == 3 && d->nframes == 7 && d->frame_time == c->frame_time);
    gpm_clip_destroy(c);
    gpm_clip_destroy(d);
    gpm_clip_destroy(NULL);
    gpm_clip_t *e = gpm_clip_init(bvh_skel(), 0, 0.01);
    assert_non_null(e);
    assert_null(e->data);
    gpm_clip_destroy(e);
    assert_null(gpm_clip_init(bvh_skel(), -1, 0.01)); /* frees the skeleton it was given */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_build_find_dup),
        cmocka_unit_test(test_bvh_golden),
        cmocka_unit_test(test_asf_golden),
        cmocka_unit_test(test_position_channels),
        cmocka_unit_test(test_partial_rotation_channels),
        cmocka_unit_test(test_clip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
