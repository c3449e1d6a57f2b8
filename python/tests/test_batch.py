"""cacti-batch on a real dask.distributed LocalCluster: the same frames as cacti_reconstruct, whatever
the number of workers; a worker killed mid-run; an interrupted run resumed; bad input refused."""

import json
import os
import signal
import subprocess
import sys
import threading
import time

import cv2
import numpy as np
import pytest
from distributed import Client, LocalCluster

import cacti
from cacti import batch

W, H, T, K = 64, 48, 8, 8
# A solve slow enough that a worker can be caught in the middle of one, on any machine: GAP-TV with
# its tolerance off runs every one of these iterations.
SLOW = "stop.max_iterations=20000,stop.tolerance=0"


def run_cli(*args, **kwargs):
    """python3 -m cacti.batch ARGS, as a user runs it."""
    return subprocess.run([sys.executable, "-m", "cacti.batch", *args], capture_output=True, text=True,
                          **kwargs)


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    """K coded images of two bars moving in opposite directions, with their ground truth."""
    frames = []
    for i in range(K * T):
        f = np.full((H, W), 40, np.float32)
        x = (3 * i) % (W - 12)
        f[10:30, x:x + 12] = 220
        x = (W - 9 - 2 * i) % (W - 8)
        f[32:42, x:x + 8] = 120
        frames.append(f)
    mask = cacti.Mask.shiftedNormalized((W, H), T, 3, 11)
    directory = str(tmp_path_factory.mktemp("scene") / "bars")
    cacti.Scene.fromFrames(frames, mask, "moving-bars").save(directory)
    return directory


def frames_of(directory, name="frame_{:06d}.png"):
    return [cv2.imread(os.path.join(directory, name.format(i)), cv2.IMREAD_UNCHANGED) for i in range(K * T)]


def journal_records(directory):
    with open(os.path.join(directory, batch.JOURNAL), encoding="utf-8") as f:
        lines = [line for line in f.read().split("\n") if line.strip()]
    records = []
    for line in lines[1:]:
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:  # a last line cut off by a kill
            pass
    return records


def summary_lines(text):
    return [line for line in text.splitlines()
            if line.startswith(("mean PSNR:", "mean SSIM:"))]


@pytest.fixture(scope="module")
def reference(scene, tmp_path_factory):
    """cacti_reconstruct's 16-bit frames and summary for the same scene, one thread, serially."""
    out = str(tmp_path_factory.mktemp("reference"))
    done = subprocess.run([os.environ["CACTI_RECONSTRUCT"], "--scene", scene, "--solver", "gaptv", "--threads", "1",
                           "--bit-depth", "16", "--out", out], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return frames_of(out, "frame_{:03d}.png"), summary_lines(done.stdout)


def test_two_workers_give_cacti_reconstructs_frames_and_scores(scene, reference, tmp_path):
    frames, lines = reference
    out = str(tmp_path / "two")
    done = run_cli("--scene", scene, "--solver", "gaptv", "--scheduler", "local", "--workers", "2", "--out", out)
    assert done.returncode == 0, done.stderr
    assert "2 worker(s)" in done.stdout
    assert [line for line in done.stdout.splitlines() if line.startswith("dashboard: ")]
    got = frames_of(out)
    assert all(g is not None and g.dtype == np.uint16 for g in got)
    for i, (a, b) in enumerate(zip(frames, got)):
        assert np.array_equal(a, b), f"frame {i} differs from cacti_reconstruct's"
    assert summary_lines(done.stdout) == lines
    assert len(lines) == 2  # the scene has ground truth: PSNR and SSIM are both printed


def test_one_worker_writes_the_same_files_as_two(scene, tmp_path):
    outs = {}
    for workers in ("1", "2"):
        outs[workers] = str(tmp_path / workers)
        done = run_cli("--scene", scene, "--solver", "pnp-tv", "--workers", workers, "--out", outs[workers])
        assert done.returncode == 0, done.stderr
    for i, (a, b) in enumerate(zip(frames_of(outs["1"]), frames_of(outs["2"]))):
        assert np.array_equal(a, b), f"frame {i}: 1 and 2 workers differ"


def reference_run(scene, directory, params):
    """The frames of an undisturbed one-worker run with @p params."""
    done = run_cli("--scene", scene, "--solver", "gaptv", "--params", params, "--workers", "1", "--out", directory)
    assert done.returncode == 0, done.stderr
    return frames_of(directory)


def slow_run_setup(scene, directory):
    """A scene input, the SLOW solve's spec and a fresh output folder, for run() on a cluster of the test's own."""
    source = batch.SceneInput(scene)
    spec = {"solver": "gaptv", "params": SLOW, "threads": 1, "peak": source.peak}
    output = batch.Output(directory, batch.make_job(source, "gaptv", SLOW, 1))
    assert output.open() == 0
    return source, spec, output


def assert_delivered_once(expected, written, records, output):
    """Every coded image was delivered exactly once, and its frames are those of the undisturbed run."""
    assert sorted(written) == list(range(K))
    assert [r["k"] for r in records] == list(range(K))
    assert sorted(r["k"] for r in journal_records(output.directory)) == list(range(K))
    for i, (a, b) in enumerate(zip(expected, frames_of(output.directory))):
        assert np.array_equal(a, b), f"frame {i} differs from the undisturbed run"


def run_beside(kill, source, output, client, spec, written, log=lambda line: None):
    """batch.run() with kill(finished) in a thread beside it, recording each result's k in @p written.
    finished is set when the run ends, so that a killer that never struck stops too."""
    finished = threading.Event()
    killer = threading.Thread(target=kill, args=(finished,))
    killer.start()
    try:
        return batch.run(source, output, client, spec, log=log,
                         on_result=lambda record: written.append(record["k"]), in_flight=K)
    finally:
        finished.set()
        killer.join()


def test_a_worker_killed_mid_run_loses_and_duplicates_nothing(scene, tmp_path):
    expected = reference_run(scene, str(tmp_path / "undisturbed"), SLOW)
    source, spec, output = slow_run_setup(scene, str(tmp_path / "killed"))
    written = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        pids = client.run(os.getpid)
        killed = {}

        def kill_a_busy_worker(finished):
            # As soon as a worker is in the middle of a solve, it dies without a word.
            while not finished.is_set():
                for address, keys in client.processing().items():
                    if keys:
                        killed["address"], killed["keys"] = address, list(keys)
                        os.kill(pids[address], signal.SIGKILL)
                        return
                time.sleep(0.001)

        records = run_beside(kill_a_busy_worker, source, output, client, spec, written)
        assert killed, "no worker was ever seen solving"
        # The scheduler forgets the dead worker once it notices the lost connection; the run may
        # have finished first, when the worker died just after its last result.
        deadline = time.monotonic() + 60
        while killed["address"] in client.nthreads() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert killed["address"] not in client.nthreads(), "the killed worker is still in the cluster"
    assert_delivered_once(expected, written, records, output)


def test_every_worker_killed_at_once_loses_nothing(scene, tmp_path):
    """Both workers die together: the scattered masks die with them, and must be sent again."""
    expected = reference_run(scene, str(tmp_path / "undisturbed"), SLOW)
    source, spec, output = slow_run_setup(scene, str(tmp_path / "all-killed"))
    written, lines = [], []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        pids = client.run(os.getpid)
        killed = []

        def kill_every_worker_mid_solve(finished):
            # Once a result is in and a solve is still running. Not from on_result: a client slowed
            # by a loaded machine may see the first result only after the workers have finished
            # every solve, and killing them then loses nothing.
            while not finished.is_set():
                if written and any(client.processing().values()):
                    for pid in pids.values():
                        os.kill(pid, signal.SIGKILL)
                    killed.append(True)
                    return
                time.sleep(0.001)

        records = run_beside(kill_every_worker_mid_solve, source, output, client, spec, written, log=lines.append)
    assert killed, "no solve was running after the first result"
    assert [line for line in lines if line.endswith("sent again")], "no solve was lost with the masks"
    assert_delivered_once(expected, written, records, output)


def test_an_interrupted_run_resumes_where_it_stopped(scene, tmp_path):
    expected = reference_run(scene, str(tmp_path / "undisturbed"), SLOW)
    out = str(tmp_path / "interrupted")
    args = ["--scene", scene, "--solver", "gaptv", "--params", SLOW, "--workers", "2", "--out", out]
    # The whole run, client and cluster, killed at once once two coded images are on disk.
    run = subprocess.Popen([sys.executable, "-m", "cacti.batch", *args], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, start_new_session=True)
    journal = os.path.join(out, batch.JOURNAL)
    try:
        while run.poll() is None and not (os.path.exists(journal) and len(journal_records(out)) >= 2):
            time.sleep(0.001)
    finally:
        if run.poll() is None:
            os.killpg(run.pid, signal.SIGKILL)
        run.wait()
    done_before = journal_records(out)
    assert 2 <= len(done_before) < K, "the run was not stopped part-way"
    # One of the finished coded images loses a frame's bytes: it must be solved again, not trusted.
    damaged = done_before[0]
    with open(os.path.join(out, damaged["files"][3]), "r+b") as f:
        f.seek(100)
        f.write(b"\xff\x00\xff\x00")
    resumed = run_cli(*args)
    assert resumed.returncode == 0, resumed.stderr
    trusted = len(done_before) - 1
    assert f"resuming: {trusted} of {K} measurement(s) already written and verified" in resumed.stdout
    solved = [line for line in resumed.stdout.splitlines() if line.startswith("measurement ")]
    assert len(solved) == K - trusted
    assert f"measurement {damaged['k'] + 1}/{K}:" in resumed.stdout
    for i, (a, b) in enumerate(zip(expected, frames_of(out))):
        assert np.array_equal(a, b), f"frame {i} differs from the undisturbed run"
    # A third run finds everything done and solves nothing.
    again = run_cli(*args)
    assert again.returncode == 0, again.stderr
    assert f"resuming: {K} of {K}" in again.stdout
    assert not [line for line in again.stdout.splitlines() if line.startswith("measurement ")]


@pytest.mark.parametrize("make_args, needle", [
    (lambda s, d: ["--scene", os.path.join(d, "nowhere"), "--solver", "gaptv"], "nowhere"),
    (lambda s, d: ["--scene", broken_scene(s, d), "--solver", "gaptv"], "mask_03.png"),
    (lambda s, d: ["--scene", s, "--solver", "magic"], "magic"),
    (lambda s, d: ["--scene", s, "--solver", "gaptv", "--params", "tv_wieght=0.1"], "tv_wieght"),
    (lambda s, d: ["--scene", s, "--solver", "pnp-dnn"], "needs denoiser.model"),
    (lambda s, d: ["--scene", s, "--workers", "0"], "--workers must be at least 1"),
    (lambda s, d: ["--scene", s, "--scheduler", "tcp://127.0.0.1:1", "--workers", "2"], "--workers goes with"),
    (lambda s, d: ["--scene", s, "--fps", "10"], "--fps and --fourcc go with --video"),
    (lambda s, d: ["--scene", s, "--frobnicate", "1"], "unrecognized arguments: --frobnicate"),
])
def test_bad_input_is_refused_in_one_line_before_any_task(scene, tmp_path, make_args, needle):
    out = str(tmp_path / "out")
    done = run_cli(*make_args(scene, str(tmp_path)), "--out", out)
    assert done.returncode != 0
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("cacti-batch: error: "), done.stderr
    assert needle in lines[0]
    assert "scheduler:" not in done.stdout, "a cluster was started for input that was refused"
    assert not os.path.exists(out)


def broken_scene(scene, directory):
    """A copy of the scene with one mask file that is not an image."""
    import shutil

    copy = os.path.join(directory, "broken")
    shutil.copytree(scene, copy)
    with open(os.path.join(copy, "mask_03.png"), "wb") as f:
        f.write(b"not a png")
    return copy


def test_a_folder_of_another_run_is_not_mixed_with_this_one(scene, tmp_path):
    out = str(tmp_path / "out")
    assert run_cli("--scene", scene, "--solver", "cls", "--workers", "1", "--out", out).returncode == 0
    other = run_cli("--scene", scene, "--solver", "gaptv", "--workers", "1", "--out", out)
    assert other.returncode == 1
    assert "holds a run with other settings (its solver is not this run's)" in other.stderr


# ---- a recording made with GStreamer --------------------------------------------------------------

RATE, REC_T, REC_FRAMES = 300, 10, 300


def gst_launch(*pipeline, **kwargs):
    return subprocess.run(["gst-launch-1.0", "-q", *pipeline], capture_output=True, text=True, **kwargs)


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """300 frames at 300 frames/s of two bars, coded by cactienc at T = 10 and recorded as 16-bit PNGs
    with cacticapturelog's sidecar, as doc/batch.md records a camera."""
    root = tmp_path_factory.mktemp("recording")
    originals = []
    for i in range(REC_FRAMES):
        f = np.full((H, W), 30, np.uint8)
        x = (2 * i) % (W - 12)
        f[8:28, x:x + 12] = 230
        x = (W - 9 - 3 * i) % (W - 8)
        f[30:44, x:x + 8] = 140
        cv2.imwrite(str(root / f"in_{i:05d}.png"), f)
        originals.append(f)
    rec = root / "rec"
    rec.mkdir()
    done = gst_launch(
        "multifilesrc", f"location={root}/in_%05d.png", "index=0", f"stop-index={REC_FRAMES - 1}",
        f"caps=image/png,framerate={RATE}/1", "!", "pngdec", "!", "videoconvert", "!",
        "video/x-raw,format=GRAY8", "!", "cactienc", f"frames-per-exposure={REC_T}", "!",
        "video/x-raw,format=GRAY16_LE", "!", "cacticapturelog", f"location={rec}/capture.csv", "!",
        "videoconvert", "!", "video/x-raw,format=GRAY16_BE", "!", "pngenc", "!",
        "multifilesink", f"location={rec}/coded_%05d.png")
    assert done.returncode == 0, done.stderr
    return rec, originals


def test_the_capture_log_has_one_line_per_recorded_frame(recording):
    import csv

    rec, _ = recording
    coded = sorted(n for n in os.listdir(rec) if n.startswith("coded_"))
    assert coded == [f"coded_{k:05d}.png" for k in range(REC_FRAMES // REC_T)]
    with open(rec / "capture.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(coded)

    # Exposure k spans input frames 10k .. 10k + 9: it starts at 10k / RATE s and lasts 10 / RATE s, to
    # the source's rounding of a frame's duration to whole nanoseconds (a few ns over 300 frames), and
    # each one ends where the next begins.
    for k, row in enumerate(rows):
        assert int(row["index"]) == k and int(row["frame_id"]) == k
        trigger, exposure = int(row["trigger_time_ns"]), int(row["exposure_ns"])
        assert abs(trigger - k * REC_T * 10**9 / RATE) < 1000
        assert abs(exposure - REC_T * 10**9 / RATE) < 1000
        if k + 1 < len(rows):
            assert trigger + exposure == int(rows[k + 1]["trigger_time_ns"])
        assert (int(row["bit_depth"]), int(row["frames"]), row["sweep"]) == (16, REC_T, "forward")


def test_a_recording_reconstructs_into_its_frames_in_order(recording, tmp_path):
    rec, originals = recording
    out = str(tmp_path / "out")
    done = run_cli("--coded", f"{rec}/coded_%05d.png", "--capture", f"{rec}/capture.csv", "--solver", "gaptv",
                   "--workers", "2", "--out", out, "--video", str(tmp_path / "out.avi"))
    assert done.returncode == 0, done.stderr
    assert f"wrote {REC_FRAMES} frames to {out}" in done.stdout
    names = sorted(n for n in os.listdir(out) if n.startswith("frame_"))
    assert names == [f"frame_{i:06d}.png" for i in range(REC_FRAMES)]
    frames = [cv2.imread(os.path.join(out, n), cv2.IMREAD_UNCHANGED).astype(np.float64) * (255 / 65535)
              for n in names]
    # The frames are the scene's, in the scene's units (65535 is the input's full scale) ...
    psnr = np.mean([cv2.PSNR(o.astype(np.float64), f, 255) for o, f in zip(originals, frames)])
    assert psnr > 20, f"mean PSNR {psnr:.2f} dB against the frames that went in"

    # ... and in their order: each is nearer its own original than the originals 2 frames away.
    def error(a, b):
        return float(np.mean((a.astype(np.float64) - b) ** 2))

    for i, f in enumerate(frames):
        for j in (i - 2, i + 2):
            if 0 <= j < REC_FRAMES:
                assert error(originals[i], f) < error(originals[j], f), f"frame {i} looks like frame {j}"
    video = cv2.VideoCapture(str(tmp_path / "out.avi"))
    assert int(video.get(cv2.CAP_PROP_FRAME_COUNT)) == REC_FRAMES


def test_frames_without_capture_meta_stop_the_log(tmp_path):
    done = gst_launch("videotestsrc", "num-buffers=3", "!", "video/x-raw,format=GRAY8,width=32,height=24", "!",
                      "cacticapturelog", f"location={tmp_path}/log.csv", "!", "fakesink")
    assert done.returncode != 0
    assert "Frame 0 carries no capture meta." in done.stderr


def test_a_recording_whose_log_lists_a_missing_image_is_refused(recording, tmp_path):
    rec, _ = recording
    log = tmp_path / "longer.csv"
    with open(rec / "capture.csv") as f:
        text = f.read()
    last = text.strip().split("\n")[-1].split(",")
    last[0] = last[1] = str(REC_FRAMES // REC_T)
    log.write_text(text + ",".join(last) + "\n")
    out = str(tmp_path / "out")
    done = run_cli("--coded", f"{rec}/coded_%05d.png", "--capture", str(log), "--out", out)
    assert done.returncode == 1
    assert f"coded_{REC_FRAMES // REC_T:05d}.png' does not exist" in done.stderr
    assert not os.path.exists(out)


def test_a_sweep_back_is_decoded_with_the_masks_reversed(tmp_path):
    """A bidirectional stage: exposure k sweeps back when k is odd. Coded images made so, at a
    camera's 12 bits, decode well only when the log's sweep column is followed."""
    mask = cacti.MaskDesign((W, H), T).sensorMask()
    full = (1 << 12) - 1
    scale = full / mask.maxOpenFrames()  # the coded full scale stands for the most open pixel's sum
    truth, direct = [], []
    lines = ["index,frame_id,trigger_time_ns,exposure_ns,bit_depth,frames,sweep"]
    for k in range(4):
        frames = []
        for t in range(T):
            f = np.full((H, W), 0.1, np.float32)
            x = 4 + 2 * t + 3 * k
            f[6:30, x:x + 10] = 0.9
            frames.append(f)
        truth += frames
        seen = mask.reversed() if k % 2 else mask
        coded = np.clip(np.rint(cacti.sense(frames, seen) * scale), 0, full).astype(np.uint16)
        cv2.imwrite(str(tmp_path / f"c_{k:03d}.png"), coded)
        # What the library gives for this coded image and the masks the exposure really saw.
        direct += cacti.Solver.create("gaptv").reconstruct((coded / scale).astype(np.float32), seen)
        lines.append(f"{k},{100 + k},{k * 1000},900,12,{T},{'reverse' if k % 2 else 'forward'}")
    (tmp_path / "log.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "flipped.csv").write_text("\n".join(
        line.replace("reverse", "X").replace("forward", "reverse").replace("X", "forward") if i else line
        for i, line in enumerate(lines)) + "\n")

    def psnr(log):
        out = str(tmp_path / f"out-{log}")
        done = run_cli("--coded", str(tmp_path / "c_%03d.png"), "--capture", str(tmp_path / log), "--solver", "gaptv",
                       "--workers", "1", "--out", out)
        assert done.returncode == 0, done.stderr
        got = [cv2.imread(os.path.join(out, f"frame_{i:06d}.png"), cv2.IMREAD_UNCHANGED) / 65535.0
               for i in range(len(truth))]
        return np.mean([cv2.PSNR(a.astype(np.float64), b, 1.0) for a, b in zip(truth, got)])

    right, wrong = psnr("log.csv"), psnr("flipped.csv")
    expected = np.mean([cv2.PSNR(a.astype(np.float64), np.clip(b, 0, 1).astype(np.float64), 1.0)
                        for a, b in zip(truth, direct)])
    assert abs(right - expected) < 0.05, f"{right:.2f} dB through the recording, {expected:.2f} dB solved directly"
    assert right > wrong + 3, f"{right:.2f} dB as recorded, {wrong:.2f} dB with every sweep flipped"


def test_an_unreachable_scheduler_is_one_line(scene, tmp_path):
    env = dict(os.environ, DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="2s")
    done = run_cli("--scene", scene, "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path / "out"), env=env)
    assert done.returncode == 1
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("cacti-batch: error: "), done.stderr
    assert "127.0.0.1:1" in lines[0]
