"""Import BVH files with Blender's own importer and compare them with gpmgm's forward kinematics.

Run by `make check-blender` (not part of CI):
    blender -b --factory-startup --python scripts/check_blender.py -- OUT.tsv FILE.bvh POS.tsv ...
Each BVH comes with the world joint positions gpmgm computed for it (`gpmgm info --positions`).
Prints per file: frame counts (the imported action's key range vs gpmgm) and the largest joint position
difference relative to the figure's height; exits 1 when a file differs by more than 1e-4.
"""
import builtins
import math
import sys

import bpy
from mathutils import Matrix

# Blender 3.4's importer opens files with mode 'rU', which Python 3.11 rejects: drop the 'U'.
_open = builtins.open


def _open_no_u(file, mode="r", *args, **kwargs):
    if isinstance(mode, str) and "U" in mode:
        mode = mode.replace("U", "") or "r"
    return _open(file, mode, *args, **kwargs)


def read_positions(path):
    frames = {}
    with _open(path) as f:
        next(f)
        for line in f:
            fr, joint, x, y, z = line.rstrip("\n").split("\t")
            frames.setdefault(int(fr), {})[joint] = (float(x), float(y), float(z))
    return frames


def check(bvh, pos_path):
    import io_anim_bvh.import_bvh as ib

    ib.open = _open_no_u  # the module's global lookup finds this before the builtin
    bpy.ops.wm.read_factory_settings(use_empty=True)
    # axis_forward='Y', axis_up='Z' is the identity conversion: Blender keeps the file's axes.
    bpy.ops.import_anim.bvh(filepath=bvh, axis_forward="Y", axis_up="Z", global_scale=1.0,
                            rotate_mode="NATIVE", use_fps_scale=False, update_scene_fps=False,
                            update_scene_duration=True, use_cyclic=False)
    arm = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    ref = read_positions(pos_path)
    scene = bpy.context.scene
    fr0, fr1 = arm.animation_data.action.frame_range
    nframes_blender = int(round(fr1 - fr0)) + 1
    heights = []
    worst = 0.0
    for k, fr in enumerate(sorted(ref)):
        scene.frame_set(int(round(fr0)) + k)
        pts = ref[fr]
        ys = [p for p in pts.values()]
        ext = max(max(p[i] for p in ys) - min(p[i] for p in ys) for i in range(3))
        heights.append(ext)
        for pb in arm.pose.bones:
            head = arm.matrix_world @ pb.head
            if pb.name in pts:
                p = pts[pb.name]
                d = math.sqrt(sum((head[i] - p[i]) ** 2 for i in range(3)))
                worst = max(worst, d)
    h = max(heights) if heights else 1.0
    return nframes_blender, len(ref), worst / h


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    out, pairs = argv[0], argv[1:]
    bad = 0
    lines = ["file\tframes_blender\tframes_gpmgm\tmax_err_rel_height\tok"]
    for bvh, pos in zip(pairs[0::2], pairs[1::2]):
        nb, ng, err = check(bvh, pos)
        ok = nb == ng and err < 1e-4
        bad += not ok
        lines.append(f"{bvh}\t{nb}\t{ng}\t{err:.3g}\t{'ok' if ok else 'FAIL'}")
        print(lines[-1], flush=True)
    with _open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    sys.exit(1 if bad else 0)


main()
