"""The compiled sonar kernel against the numpy kernel and the shapely reference, and its switch."""

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely

from des_robot.geometry import (
    Obstacle,
    Pose,
    SonarRing,
    World,
    load_world,
    random_free_poses,
    ranges_reference,
)
from des_robot.geometry.sonar import cone_jit

pytest.importorskip("numba")
pytestmark = pytest.mark.skipif(cone_jit.switched_off(),
                                reason="DES_ROBOT_JIT switches the compiled kernels off")

WORLDS = Path(__file__).resolve().parent.parent / "sim" / "worlds"
RING = SonarRing()
GROUPS = [tuple(range(k, 24, 4)) for k in range(4)]  # the LABMATE's four firing groups


def _numpy(fn, *args):
    """``fn(*args)`` computed with the numpy kernel."""
    saved = cone_jit._STATE.get("kernels")
    cone_jit._STATE["kernels"] = None
    try:
        return fn(*args)
    finally:
        cone_jit._STATE["kernels"] = saved


def test_numba_is_the_default_backend_here():
    # numba is a dependency: on a machine where it installed, it computes the readings
    assert cone_jit.backend() == "numba"


@pytest.mark.parametrize("name", ["lab", "hallway"])
def test_compiled_readings_agree_with_numpy_and_the_reference(name):
    world = load_world(name, WORLDS)
    poses = random_free_poses(world, 60, np.random.default_rng(31))
    worst_np = worst_ref = 0.0
    for pose in poses:
        fast = RING.ranges(world, pose)
        worst_np = max(worst_np, float(np.abs(fast - _numpy(RING.ranges, world, pose)).max()))
        worst_ref = max(worst_ref, float(np.abs(fast - ranges_reference(world, pose, RING)).max()))
    assert worst_np < 1e-12
    assert worst_ref < 1e-9


def test_compiled_batch_of_groups_equals_one_firing_at_a_time():
    world = load_world("lab", WORLDS)
    poses = random_free_poses(world, 4, np.random.default_rng(2))
    firings = list(zip(poses, GROUPS, strict=True))
    batched = RING.ranges_batch(world, firings)
    assert [len(v) for v in batched] == [6, 6, 6, 6]
    for (pose, group), values in zip(firings, batched, strict=True):
        np.testing.assert_array_equal(values, RING.ranges(world, pose)[list(group)])
        np.testing.assert_allclose(values, _numpy(RING.ranges, world, pose, group), atol=1e-12)


def test_compiled_scan_finds_the_same_segments_points_and_incidence():
    world = load_world("hallway", WORLDS)
    agree = hits = 0
    for pose in random_free_poses(world, 30, np.random.default_rng(8)):
        fast, slow = RING.scan(world, pose), _numpy(RING.scan, world, pose)
        np.testing.assert_allclose(fast.distances, slow.distances, atol=1e-12)
        hit = np.isfinite(slow.distances)
        # where two segments tie (a shared corner) either may be named: compare the points
        np.testing.assert_allclose(fast.points[hit], slow.points[hit], atol=1e-9)
        same = hit & (fast.segments == slow.segments)
        np.testing.assert_allclose(fast.incidence[same], slow.incidence[same], atol=1e-6)
        assert ((fast.segments >= 0) == hit).all()
        agree += int(same.sum())
        hits += int(hit.sum())
    assert agree >= 0.9 * hits  # ties are corners: rare


@pytest.mark.parametrize(("y0", "seen"), [(1e-3, True), (-2e-3, False)])
def test_a_wall_exactly_parallel_to_a_cone_edge(y0, seen):
    # the transducer points at +theta, so the cone's lower edge ray is the x axis exactly
    # and a horizontal wall is parallel to it (n.D == 0): just inside it is seen at its near
    # corner, just outside it is missed (the room's walls are beyond y_max)
    ring = SonarRing(n=1, mount_radius=0.0, first_angle=math.radians(11.0))
    panel = Obstacle("panel", shapely.box(1.0, y0, 3.0, y0 + 1e-3))
    world = World("room", shapely.box(-20, -20, 20, 20), [panel])
    pose = Pose(0.0, 0.0)
    compiled, numpy_value = ring.ranges(world, pose)[0], _numpy(ring.ranges, world, pose)[0]
    expected = math.hypot(1.0, y0) if seen else ring.y_max
    assert compiled == pytest.approx(expected, abs=1e-12)
    assert numpy_value == pytest.approx(expected, abs=1e-12)
    assert ranges_reference(world, pose, ring)[0] == pytest.approx(expected, abs=1e-9)


def test_empty_world_reads_y_max_with_both_kernels():
    world = World("empty", shapely.box(-50, -50, 50, 50))
    pose = Pose(0.0, 0.0, 0.3)
    assert RING.ranges(world, pose).tolist() == [RING.y_max] * 24
    assert _numpy(RING.ranges, world, pose).tolist() == [RING.y_max] * 24


def test_bad_transducer_index_is_refused_by_the_compiled_path():
    world = load_world("lab", WORLDS)
    with pytest.raises(ValueError, match=r"transducer indices must be in 0\.\.23"):
        RING.ranges_batch(world, [(Pose(2.0, 2.0), (0, 24))])


@pytest.mark.parametrize(("value", "expected"), [("0", "numpy"), ("off", "numpy"),
                                                 ("1", "numba")])
def test_environment_switch_chooses_the_backend(value, expected):
    code = ("from des_robot.geometry.sonar import cone_jit; "
            "from des_robot.geometry import SonarRing, Pose, load_world; "
            "import sys; w = load_world('lab'); SonarRing().ranges(w, Pose(2.0, 2.0)); "
            "print(cone_jit.backend(), 'numba' in sys.modules)")
    env = {**os.environ, "DES_ROBOT_JIT": value}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=env)
    assert out.stdout.split() == [expected, str(expected == "numba")]


@pytest.mark.parametrize("world", ["lab", "hallway"])
def test_a_run_is_the_same_with_either_kernel(world):
    # the compiled kernel changes speed, not behaviour: experiment 2 (three clients) for 120 s
    # gives the same trace record for record, scans included
    from des_robot.experiments.build import prepare
    from des_robot.experiments.scenario import load_scenario

    sc = load_scenario(Path(__file__).resolve().parent.parent / "sim" / "experiment2.py")

    def records():
        prep = prepare(sc, world=world, seed=3)
        prep.sim.run(120.0)
        return prep.sim.trace.records

    compiled = records()
    assert sum(r["kind"] == "scan" for r in compiled) > 250  # the goal is reached at ~73 s
    assert compiled == _numpy(records)


def test_a_kernel_that_cannot_compile_falls_back_to_numpy_with_a_warning(monkeypatch):
    def broken(*args):
        raise RuntimeError("no LLVM target here")

    def wrong(poses, pose_of, angle_of, mount, theta, segments, idx, *outs):
        for out in outs:
            if isinstance(out, np.ndarray):
                out[:] = 7  # a kernel that runs but answers nonsense

    for kernels, match in (((broken, broken), "RuntimeError: no LLVM target here"),
                           ((wrong, wrong), "wrong answer")):
        monkeypatch.setattr(cone_jit, "_build", lambda k=kernels: k)
        monkeypatch.delitem(cone_jit._STATE, "kernels", raising=False)
        with pytest.warns(RuntimeWarning, match=match):
            assert cone_jit.compiled() is None
        assert cone_jit.backend() == "numpy"
        world = load_world("lab", WORLDS)
        assert RING.ranges(world, Pose(2.0, 2.0)).shape == (24,)  # the numpy kernel reads
    monkeypatch.delitem(cone_jit._STATE, "kernels")
    monkeypatch.undo()
    assert cone_jit.backend() == "numba"


@pytest.mark.parametrize("name", ["lab", "hallway"])
def test_read_into_writes_each_firing_at_its_transducers_later_ones_last(name):
    world = load_world(name, WORLDS)
    poses = random_free_poses(world, 6, np.random.default_rng(12))
    # a full cycle, then group 0 fired again from another pose: its second readings win
    firings = [*zip(poses[:4], GROUPS, strict=True), (poses[4], GROUPS[0]), (poses[5], (3, 17))]
    expected = np.full(24, -1.0)
    for (_, group), values in zip(firings, _numpy(RING.ranges_batch, world, firings),
                                  strict=True):
        expected[list(group)] = values
    for compute in (lambda f, out: RING.read_into(world, f, out),
                    lambda f, out: _numpy(RING.read_into, world, f, out)):
        out = np.full(24, -1.0)
        compute(firings, out)
        np.testing.assert_allclose(out, expected, atol=1e-12)
    np.testing.assert_allclose(expected[list(GROUPS[0])],
                               RING.ranges(world, poses[4])[list(GROUPS[0])], atol=1e-12)
    assert expected.min() >= RING.y_min  # every slot was written


def _numpy_sweep(fn, *args, **kw):
    """``fn(*args, **kw)`` computed with the numpy contact code."""
    saved = cone_jit._STATE.get("sweep")
    cone_jit._STATE["sweep"] = None
    try:
        return fn(*args, **kw)
    finally:
        cone_jit._STATE["sweep"] = saved


@pytest.mark.parametrize("name", ["lab", "hallway"])
def test_compiled_contact_kernels_give_the_numpy_answers_exactly(name):
    from des_robot.geometry import Motion, first_contact
    from des_robot.geometry.sweep import point_clearance, translation_contact

    assert cone_jit.sweep_kernels() is not None
    world = load_world(name, WORLDS)
    rng = np.random.default_rng(44)
    hits = 0
    for pose in random_free_poses(world, 80, rng):
        v = float(rng.choice([-0.3, 0.3, 1.0]))
        fast = translation_contact(world, pose, v, 30.0)
        assert fast == _numpy_sweep(translation_contact, world, pose, v, 30.0)
        hits += fast is not None
        c = point_clearance(world, pose.x, pose.y)
        assert c == _numpy_sweep(point_clearance, world, pose.x, pose.y)
        for motion in (Motion.translate(v), Motion.rotate(float(rng.choice([-0.8, 0.8])))):
            assert first_contact(world, pose, motion, 4.0) == \
                _numpy_sweep(first_contact, world, pose, motion, 4.0)
    assert hits > 40  # most 30 s drives meet something


def test_a_pose_in_contact_still_reports_contact_at_once():
    from des_robot.geometry import Motion, first_contact

    box = Obstacle("box", shapely.box(1.0, -1.0, 2.0, 1.0))
    world = World("room", shapely.box(-5, -5, 5, 5), [box])
    touching = Pose(1.0 - 0.38, 0.0)  # the front face on the box's face
    overlapping = Pose(1.2, 0.0)
    for pose in (touching, overlapping):
        for motion in (Motion.translate(-0.3), Motion.rotate(0.5)):
            assert first_contact(world, pose, motion, 2.0) == 0.0
    assert first_contact(world, Pose(-3.0, 0.0), Motion.rotate(0.5), 2.0) is None


@pytest.mark.parametrize(("value", "loaded"), [("1", "True True"), ("0", "False False")])
def test_the_sweeps_preload_module_leaves_the_kernels_loaded(value, loaded):
    # the sweep's fork server imports it, so that workers fork with the kernels in memory
    code = ("import sys, des_robot.geometry._preload; "
            "from des_robot.geometry.sonar import cone_jit; "
            "print(cone_jit._STATE['kernels'] is not None, cone_jit._STATE['sweep'] is not None)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**os.environ, "DES_ROBOT_JIT": value})
    assert out.stdout.strip() == loaded


def test_contact_kernels_that_fail_their_check_leave_the_numpy_code_with_a_warning():
    def broken(*args):
        raise RuntimeError("no LLVM target here")

    def wrong(*args):
        return 7.0

    with pytest.warns(RuntimeWarning, match="RuntimeError: no LLVM target here"):
        assert cone_jit._checked_sweep((broken, broken)) is None
    with pytest.warns(RuntimeWarning, match="wrong answer"):
        assert cone_jit._checked_sweep((wrong, wrong)) is None
    real = cone_jit.sweep_kernels()
    assert cone_jit._checked_sweep(real) is real
