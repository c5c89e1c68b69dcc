"""The compiled noise path (FusedNoise) against the noise models' own numpy ``apply``.

The run's hot path applies the Gaussian and dropout models inside the compiled sonar kernel;
these tests hold its readings (and the generator's state afterwards) equal to the bit to the
reference: each firing's ideal readings, each model's ``apply`` in order, then the clip.
"""

from pathlib import Path

import numpy as np
import pytest

from des_robot.experiments.fleet import LAB_DOORS
from des_robot.geometry import Pose, SonarRing, load_world, random_free_poses
from des_robot.geometry.sonar import cone_jit
from des_robot.geometry.sonar.noise import (
    Dropout,
    FusedNoise,
    ProportionalGaussian,
    SpecularMiss,
)
from des_robot.geometry.sonar.ring import Scan
from des_robot.geometry.tiling import tiled

pytest.importorskip("numba")
pytestmark = pytest.mark.skipif(cone_jit.switched_off(),
                                reason="DES_ROBOT_JIT switches the compiled kernels off")

LAB = load_world(Path(__file__).resolve().parent.parent / "sim" / "worlds" / "lab.json")
RING = SonarRing()
GROUPS = [tuple(range(k, 24, 4)) for k in range(4)]  # the LABMATE's four firing groups

SETTINGS = [
    [ProportionalGaussian(0.01), Dropout(0.01)],  # experiments 1-2
    [Dropout(0.3), ProportionalGaussian(0.05)],  # the other order: the draws swap too
    [ProportionalGaussian(0.4)],  # large errors: many readings clipped at both ends
    [Dropout(0.5)],
    [ProportionalGaussian(0.01), ProportionalGaussian(0.03), Dropout(0.1), Dropout(0.0)],
    [Dropout(1.0), ProportionalGaussian(0.0)],
]


def _reference(ring, world, firings, models, rng, out):
    """The readings as the models' ``apply`` give them (the plant's reference path)."""
    blank = np.full(ring.n, np.nan)
    light = Scan(blank, blank, np.full(ring.n, -1), np.full((ring.n, 2), np.nan), blank)
    for (_, group), ideal in zip(firings, ring.ranges_batch(world, firings), strict=True):
        idx = list(group)
        readings = blank.copy()
        readings[idx] = ideal
        for model in models:
            readings = model.apply(readings, light, ring, rng)
        out[idx] = np.clip(readings[idx], ring.y_min, ring.y_max)


def _batches(world, seed, count):
    """Batches of 1-5 firings at free poses (some batches fire a group twice)."""
    rng = np.random.default_rng(1000 + seed)
    poses = random_free_poses(world, count, rng)
    out, at = [], 0
    while at < count:
        k = int(rng.integers(1, 6))
        out.append([(poses[j], GROUPS[int(rng.integers(0, 4))])
                    for j in range(at, min(count, at + k))])
        at += k
    return out


def _compare(world, models, seed, count=60):
    fast_rng, ref_rng = np.random.default_rng(seed), np.random.default_rng(seed)
    fast = FusedNoise.of(models, RING.n, fast_rng)
    if cone_jit.noise_kernel() is None:
        pytest.skip("the compiled noise kernel is unavailable")
    assert fast is not None
    fast_out, ref_out = np.full(RING.n, RING.y_max), np.full(RING.n, RING.y_max)
    for batch in _batches(world, seed, count):
        fast.read_into(RING, world, batch, fast_out)
        _reference(RING, world, batch, models, ref_rng, ref_out)
        assert fast_out.tobytes() == ref_out.tobytes(), (models, seed)
    # the same numbers drawn: both generators are at the same point of their stream
    assert fast_rng.bit_generator.state == ref_rng.bit_generator.state


@pytest.mark.parametrize("seed", [0, 3, 7, 11])
@pytest.mark.parametrize("models", SETTINGS, ids=lambda ms: "+".join(
    f"{type(m).__name__}" for m in ms))
def test_fused_noise_reads_what_the_models_apply_gives_in_the_lab(models, seed):
    _compare(LAB, models, seed)


def test_fused_noise_reads_the_same_in_a_large_world():
    """A tiled world takes the near-segments-first path of the kernel (``_near_first``)."""
    world, _ = tiled(LAB, 9, **LAB_DOORS)
    assert len(world.segments) > 256
    for seed in (0, 5):
        _compare(world, SETTINGS[0], seed, count=40)


def test_the_noise_really_changes_the_readings():
    """The comparison is not vacuous: the noisy readings differ from the ideal ones."""
    rng = np.random.default_rng(0)
    fast = FusedNoise.of([ProportionalGaussian(0.05)], RING.n, rng)
    if fast is None:
        pytest.skip("the compiled noise kernel is unavailable")
    firing = [(Pose(2.0, 3.0, 0.3), tuple(range(RING.n)))]
    ideal = RING.ranges_batch(LAB, firing)[0]
    out = np.empty(RING.n)
    fast.read_into(RING, LAB, firing, out)
    assert np.count_nonzero(out != ideal) > RING.n // 2


def test_only_the_models_it_applies_to_the_bit_are_fused():
    rng = np.random.default_rng(0)

    class Louder(ProportionalGaussian):
        def apply(self, readings, scan, ring, rng):  # a subclass may change what it does
            return 2.0 * super().apply(readings, scan, ring, rng)

    assert FusedNoise.of([], RING.n, rng) is None
    assert FusedNoise.of([Dropout(0.1), SpecularMiss()], RING.n, rng) is None
    assert FusedNoise.of([Louder(0.01)], RING.n, rng) is None


def test_a_noise_kernel_that_answers_wrong_falls_back_with_a_warning(monkeypatch):
    def wrong(ideal, pose_of, transducer, draws, codes, params, y_min, y_max, out):
        out[:] = 7.0  # runs, but answers nonsense

    if cone_jit.compiled() is None:
        pytest.skip("the compiled kernels are unavailable")
    monkeypatch.delitem(cone_jit._STATE, "noise", raising=False)
    with pytest.warns(RuntimeWarning, match="noise kernel gave a wrong answer"):
        assert cone_jit._checked_noise(wrong, (cone_jit.NOISE_GAUSSIAN,
                                               cone_jit.NOISE_DROPOUT)) is None


def test_a_run_with_experiment_1s_noise_takes_the_compiled_path():
    from des_robot.experiments.build import prepare
    from des_robot.experiments.scenario import load_scenario

    sc = load_scenario(Path(__file__).resolve().parent.parent / "sim" / "experiment1.py")
    prep = prepare(sc, world="lab", seed=0)
    if cone_jit.noise_kernel() is None:
        pytest.skip("the compiled noise kernel is unavailable")
    assert isinstance(prep.sim.plant._fused, FusedNoise)
