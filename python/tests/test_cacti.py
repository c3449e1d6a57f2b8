"""The Python module against the C++ library: the same results, numpy in and out, errors raised."""

import os
import subprocess

import numpy as np
import pytest

import cacti

SIZE = (48, 32)  # (width, height), as cv2 gives sizes
T = 8


def moving_bar():
    """The scene of tests/reference.cpp: a bright bar moving 4 pixels a sub-frame."""
    frames = []
    for t in range(T):
        f = np.full((SIZE[1], SIZE[0]), 40, np.float32)
        f[8:22, 8 + 4 * t:18 + 4 * t] = 220
        frames.append(f)
    return frames, cacti.Mask.shiftedNormalized(SIZE, T, 2, 7)


def cpp_reference(names):
    """name -> (PSNR, iterations) from the same solves in C++."""
    out = subprocess.run([os.environ["CACTI_PYTHON_REFERENCE"], *names], check=True, capture_output=True,
                         text=True).stdout
    rows = [line.split() for line in out.splitlines()]
    return {name: (float(psnr), int(iterations)) for name, psnr, iterations in rows}


def ready_names():
    """The solvers that run as Solver.create makes them (pnp-dnn needs a network first)."""
    return [n for n in cacti.Solver.names() if not cacti.Solver.create(n).getMissingKey()]


def test_every_solver_gives_the_cpp_result():
    frames, mask = moving_bar()
    y = cacti.sense(frames, mask)
    reference = cpp_reference(ready_names())
    assert set(reference) == set(ready_names())
    for name in ready_names():
        solver = cacti.Solver.create(name)
        x = solver.reconstruct(y, mask)
        assert len(x) == T and all(f.shape == (SIZE[1], SIZE[0]) and f.dtype == np.float32 for f in x)
        psnr = cacti.videoPSNR(frames, x)
        assert abs(psnr - reference[name][0]) <= 1e-6, name
        assert solver.getLastReport().iterations == reference[name][1], name
        # Better than the baseline, as the C++ tests ask of every solver.
        assert psnr > cacti.videoPSNR(frames, cacti.normalizedAdjoint(y, mask)), name


def test_a_network_solver_names_what_it_needs_and_runs_once_given_it():
    frames, mask = moving_bar()
    y = cacti.sense(frames, mask)
    solver = cacti.Solver.create("pnp-dnn")
    assert solver.getMissingKey() == "denoiser.model"
    with pytest.raises(cacti.error, match="needs denoiser.model"):
        solver.reconstruct(y, mask)
    solver.setParameters("denoiser.model=" + os.path.join(os.environ["CACTI_TEST_MODELS"], "box_mean.onnx"))
    assert solver.getMissingKey() == ""
    x = solver.reconstruct(y, mask)
    assert cacti.videoPSNR(frames, x) > cacti.videoPSNR(frames, cacti.normalizedAdjoint(y, mask)) + 5


def test_psnr_against_its_definition():
    """The benchmark convention: each frame's PSNR with peak 255, averaged over the frames."""
    frames, mask = moving_bar()
    x = cacti.Solver.create("gaptv").reconstruct(cacti.sense(frames, mask), mask)
    per_frame = [10 * np.log10(255.0 ** 2 / np.mean((a.astype(np.float64) - b) ** 2)) for a, b in zip(frames, x)]
    assert cacti.videoPSNR(frames, x) == pytest.approx(np.mean(per_frame), abs=1e-6)


def test_sense_and_adjoint_are_the_operator_and_its_transpose():
    _, mask = moving_bar()
    rng = np.random.default_rng(3)
    x = [rng.uniform(-1, 1, (SIZE[1], SIZE[0])).astype(np.float32) for _ in range(T)]
    y = rng.uniform(-1, 1, (SIZE[1], SIZE[0])).astype(np.float32)
    patterns = mask.patterns()
    expected = sum(p.astype(np.float64) * f for p, f in zip(patterns, x))
    np.testing.assert_allclose(cacti.sense(x, mask), expected, rtol=1e-5, atol=1e-5)
    left = float(np.sum(cacti.sense(x, mask).astype(np.float64) * y))
    right = sum(float(np.sum(a.astype(np.float64) * b)) for a, b in zip(x, cacti.senseAdjoint(y, mask)))
    assert left == pytest.approx(right, rel=1e-5)


def test_images_in_any_layout_numpy_and_cv2_use():
    frames, mask = moving_bar()
    y = cacti.sense(frames, mask)
    as_stack = cacti.sense(np.stack(frames), mask)  # one T×H×W array
    np.testing.assert_array_equal(as_stack, y)
    as_float64 = cacti.sense([f.astype(np.float64) for f in frames], mask)  # the float64 reference
    assert as_float64.dtype == np.float64
    np.testing.assert_allclose(as_float64, y, rtol=1e-6)
    with pytest.raises(cacti.error, match="CV_32FC1"):
        cacti.sense([f.astype(np.uint8) for f in frames], mask)  # frames are float, as in C++
    fortran = np.asfortranarray(y)  # not C-contiguous
    np.testing.assert_array_equal(cacti.Solver.create("cls").reconstruct(fortran, mask)[0],
                                  cacti.Solver.create("cls").reconstruct(y, mask)[0])
    cv2 = pytest.importorskip("cv2")
    np.testing.assert_array_equal(cacti.sense([cv2.UMat(f).get() for f in frames], mask), y)


def test_masks_of_every_design_and_their_files(tmp_path):
    for design in (cacti.Mask.SLM_RANDOM, cacti.Mask.SLM_NORMALIZED, cacti.Mask.SHIFTED_RANDOM,
                   cacti.Mask.SHIFTED_NORMALIZED):
        parameter = 0.0 if design in (cacti.Mask.SLM_RANDOM, cacti.Mask.SHIFTED_RANDOM) else 2
        mask = cacti.Mask.design(design, SIZE, T, parameter, 5)
        assert mask.frames() == T and mask.size() == SIZE
        path = str(tmp_path / f"mask{int(design)}.yml")
        mask.save(path)
        again = cacti.Mask.load(path)
        for a, b in zip(mask.patterns(), again.patterns()):
            np.testing.assert_array_equal(a, b)
    normalized = cacti.Mask.shiftedNormalized(SIZE, T, 2, 7)
    # Each pixel open in exactly P = 2 of the T sub-frames.
    np.testing.assert_array_equal(sum(normalized.patterns()), np.full((SIZE[1], SIZE[0]), 2, np.float32))
    assert normalized.maxOpenFrames() == 2 and normalized.codedFullScale() == 2
    shut = cacti.Mask.fromPatterns([np.zeros((SIZE[1], SIZE[0]), np.float32)] * T)
    assert shut.maxOpenFrames() == 0 and shut.codedFullScale() == 1  # codes nothing, a finite scale
    stack = cacti.Mask.fromPatterns(normalized.patterns())
    assert stack.isShifted()  # a translated stack is stored as its one native pattern
    np.testing.assert_array_equal(stack.pattern(3), normalized.pattern(3))


def test_the_callback_sees_each_iteration_and_can_stop_the_solve():
    frames, mask = moving_bar()
    y = cacti.sense(frames, mask)
    solver = cacti.Solver.create("gaptv")
    solver.setGroundTruth(frames)
    seen = []

    def stop_after_three(info):
        seen.append((info.iteration, info.psnr))
        return info.iteration < 3

    solver.setIterationCallback(stop_after_three)
    solver.reconstruct(y, mask)
    report = solver.getLastReport()
    assert [i for i, _ in seen] == [1, 2, 3]
    assert report.iterations == 3 and report.stopReason == cacti.STOP_CALLBACK
    assert all(np.isfinite(p) for _, p in seen)
    solver.setIterationCallback(None)
    solver.reconstruct(y, mask)
    assert solver.getLastReport().iterations > 3


def test_an_exception_in_the_callback_reaches_the_caller():
    frames, mask = moving_bar()
    solver = cacti.Solver.create("cls")

    def fail(info):
        raise KeyError("from the callback")

    solver.setIterationCallback(fail)
    with pytest.raises(KeyError, match="from the callback"):
        solver.reconstruct(cacti.sense(frames, mask), mask)


def test_parameters_and_stop_criteria():
    frames, mask = moving_bar()
    y = cacti.sense(frames, mask)
    solver = cacti.Solver.create("cls")
    solver.setParameters("lambda=0.02,stop.max_iterations=7")
    solver.reconstruct(y, mask)
    assert solver.getLastReport().iterations == 7
    solver.setStopCriteria(cacti.StopCriteria(4))
    assert solver.getStopCriteria().maxIterations == 4
    solver.reconstruct(y, mask)
    assert solver.getLastReport().iterations == 4
    assert cacti.Solver.create("gaptv").getWeightKey() == "tv_weight"


def test_bad_arguments_raise_with_the_library_message():
    frames, mask = moving_bar()
    y = cacti.sense(frames, mask)
    with pytest.raises(cacti.error, match="nope"):
        cacti.Solver.create("nope")
    with pytest.raises(cacti.error, match="tv_weight=abc: not a number"):
        cacti.Solver.create("gaptv").setParameters("tv_weight=abc")
    with pytest.raises(cacti.error):
        cacti.sense(frames[:3], mask)  # 3 frames for a T = 8 mask
    with pytest.raises(cacti.error):
        cacti.Solver.create("gaptv").reconstruct(y[:10], mask)  # the wrong size
    with pytest.raises(TypeError, match="coded must be a 2-D numpy array"):
        cacti.Solver.create("gaptv").reconstruct("y.png", mask)
    with pytest.raises(ValueError, match="2-D"):
        cacti.Solver.create("gaptv").reconstruct(np.zeros((2, 3, 4), np.float32), mask)
    assert issubclass(cacti.error, RuntimeError)


def test_an_error_carries_the_parts_of_the_library_exception():
    # As cv2.error does: the bare sentence, and where it was raised, besides the whole message.
    with pytest.raises(cacti.error) as raised:
        cacti.Solver.create("gaptv").setParameters("tv_weight=abc")
    e = raised.value
    assert "tv_weight=abc: not a number" in e.err
    assert "OpenCV" not in e.err and "error:" not in e.err
    assert e.err in str(e) and str(e) != e.err
    assert isinstance(e.code, int) and e.code != 0
    assert e.file.endswith(".cpp") and e.line > 0 and e.func


def test_scene_folders_and_mat_scenes(tmp_path):
    frames, mask = moving_bar()
    scene = cacti.Scene.fromFrames(frames, mask, "bar")
    assert scene.measurements() == 1 and scene.framesPerMeasurement() == T
    scene.save(str(tmp_path / "bar"))
    loaded = cacti.Scene.load(str(tmp_path / "bar"))
    assert loaded.hasGroundTruth() and loaded.size() == SIZE
    np.testing.assert_allclose(loaded.measurement(0), cacti.sense(frames, mask), rtol=0, atol=0.5)
    with pytest.raises(cacti.error, match="scene"):
        cacti.Scene.load(str(tmp_path / "missing"))
    with pytest.raises(cacti.error):
        cacti.Scene.load(str(tmp_path / "missing.mat"))


def test_the_simulator_runs_only_the_effects_asked_for():
    description = """%YAML:1.0
---
name: bar
source: { type: playing_card, width: 64, height: 48 }
measurements: 2
frames_per_exposure: 8
effects:
   - { type: read_noise, sigma_e: 4 }
"""
    simulation = cacti.Simulation.parse(description)
    assert simulation.effects() == ["read_noise"] and simulation.size() == (64, 48)
    scene = simulation.run()
    assert scene.measurements() == 2 and scene.hasGroundTruth()
    x = cacti.Solver.create("gaptv").reconstruct(scene.measurement(0), scene.maskOf(0))
    assert cacti.videoPSNR(scene.groundTruth(0), x) > cacti.videoPSNR(
        scene.groundTruth(0), cacti.normalizedAdjoint(scene.measurement(0), scene.maskOf(0)))
    with pytest.raises(cacti.error, match="no_such_effect"):
        cacti.Simulation.parse(description.replace("read_noise", "no_such_effect"))


def test_the_calibration_fit_recovers_a_known_misregistration():
    """A printed design with fiducials, seen through a rotated, shifted and magnified mask."""
    sensor, margin, spacing = (256, 256), 16, 64
    design = cacti.Mask.shiftedNormalized((sensor[0] + 2 * margin, sensor[1] + 2 * margin), 8, 3, 11)
    design = design.withFiducials(spacing, 2)
    origin = (margin + 8 - 1, margin)
    truth = cacti.MaskGeometry()
    truth.rotation, truth.shift, truth.magnification = 0.41, (-2.6, 1.9), (1.017, 0.984)
    seen = cacti.projectMask(design, sensor, origin, truth, areaSamples=8).pattern(0)
    noise = np.random.default_rng(5).normal(0, 0.01, seen.shape)
    capture = np.clip((seen + noise) * 4000 + 64, 0, 65535).astype(np.uint16)  # a 12-bit-like capture
    detections = cacti.detectFiducials(capture, design, origin, spacing)
    assert len(detections.positions) >= 9 and len(detections.positions) == len(detections.design)
    fit = cacti.fitMaskGeometry(detections, sensor)
    assert fit.usable and fit.rmsResidual < 0.1
    assert fit.geometry.rotation == pytest.approx(truth.rotation, abs=0.02)
    assert fit.geometry.shift == pytest.approx(truth.shift, abs=0.05)
    assert fit.geometry.magnification == pytest.approx(truth.magnification, abs=5e-4)
    with pytest.raises(cacti.error, match="no contrast"):
        cacti.detectFiducials(np.zeros((256, 256), np.uint16), design, origin, spacing)


SHARED = os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "data")


@pytest.mark.skipif(not os.path.exists(os.path.join(SHARED, "drop40_cacti.mat")),
                    reason="the drop40 benchmark files sit beside the checkout only on the project's machines")
def test_the_benchmark_mat_file_reads_as_its_folder():
    folder = cacti.Scene.load(os.path.join(SHARED, "drop40"))
    mat = cacti.Scene.load(os.path.join(SHARED, "drop40_cacti.mat"))
    assert mat.measurements() == folder.measurements() and mat.size() == folder.size()
    np.testing.assert_array_equal(mat.measurement(0), folder.measurement(0))
    solver = cacti.Solver.create("gaptv")
    x_mat = solver.reconstruct(mat.measurement(0), mat.maskOf(0))
    x_folder = solver.reconstruct(folder.measurement(0), folder.maskOf(0))
    assert cacti.videoPSNR(mat.groundTruth(0), x_mat) == pytest.approx(
        cacti.videoPSNR(folder.groundTruth(0), x_folder), abs=1e-6)
