"""cacti-batch: reconstructs recorded coded video on a Dask cluster, one task per coded image.

    python3 -m cacti.batch --scene ../shared/data/drop40 --solver gaptv \
        --scheduler local --workers 2 --out OUT
    python3 -m cacti.batch --coded 'rec/coded_%05d.png' --capture rec/capture.csv \
        --solver desci --scheduler tcp://HOST:8786 --out OUT

The input is a scene folder, a benchmark .mat file, or a recording: the coded images that a
GStreamer pipeline wrote, the capture log cacticapturelog wrote beside them, and the mask.
Each coded image is independent of the others given its masks, so each one is a task. The masks
are scattered to the workers once; a task carries its coded image (and, for a scene with ground
truth, its true frames, which the worker scores against). The client alone writes the output:
OUT/frame_NNNNNN.png, 16-bit (cacti.frameToImage), numbered in time order, and a journal,
OUT/cacti-batch.jsonl, with one line per finished coded image. A rerun with the same job skips the
coded images whose frames the journal vouches for (their SHA-256 still matches) and solves the
rest. doc/batch.md has the whole story.

The run is deterministic: every solve uses --threads OpenCV threads (1 by default), whatever the
number of workers, so the frames do not depend on how the work was spread.
"""

import argparse
import hashlib
import json
import os
import re
import statistics
import sys
import threading
import time
from concurrent.futures import CancelledError

import numpy as np

from . import _cacti as cacti

PROGRAM = "cacti-batch"
JOURNAL = "cacti-batch.jsonl"
JOURNAL_VERSION = 1
FRAME_NAME = "frame_{:06d}.png"


class BatchError(Exception):
    """A problem with the input or the options, reported as one line before any work starts."""


# ---- input -------------------------------------------------------------------------------------

class _Quietly:
    """Silences OpenCV's log and this process's stderr while input is read: a missing or corrupt
    file makes OpenCV log "Can't open file" and libpng print its own line ahead of the exception
    that says the same, which is reported on one line."""

    def __enter__(self):
        sys.stderr.flush()
        self.level = cacti.setLogLevel(0)
        self.saved = os.dup(2)
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 2)
        os.close(null)

    def __exit__(self, *exc):
        sys.stderr.flush()
        os.dup2(self.saved, 2)
        os.close(self.saved)
        cacti.setLogLevel(self.level)


class SceneInput:
    """A scene folder or a benchmark .mat file: coded images, their masks, maybe ground truth."""

    def __init__(self, path):
        try:
            with _Quietly():
                self.scene = cacti.Scene.load(path)
        except cacti.error as e:
            raise BatchError(_library_message(e)) from None
        self.path = os.path.abspath(path)
        self.name = self.scene.name or os.path.basename(path.rstrip("/"))
        self.measurements = self.scene.measurements()
        self.frames = self.scene.framesPerMeasurement()
        self.size = self.scene.size()
        self.peak = self.scene.peak
        self.has_truth = self.scene.hasGroundTruth()
        # Distinct masks, each sent to the workers once: a scene whose masks change with every
        # exposure has K of them, most have one.
        self.masks, self.mask_of, seen = [], [], {}
        for k in range(self.measurements):
            mask = self.scene.maskOf(k)
            key = (mask.isShifted(), mask.frames(), hashlib.sha256(mask.data().tobytes()).hexdigest())
            if key not in seen:
                seen[key] = len(self.masks)
                self.masks.append(mask)
            self.mask_of.append(seen[key])

    def coded(self, k):
        return self.scene.measurement(k)

    def truth(self, k):
        return np.stack(self.scene.groundTruth(k)) if self.has_truth else None

    def describe(self):
        return {"kind": "scene", "path": self.path, "measurements": self.measurements,
                "frames": self.frames, "size": list(self.size), "peak": self.peak}


# A printf pattern with one integer conversion, as the library's file patterns (doc/scene_format.md).
_PATTERN = re.compile(r"%[-+ #0]*\d*[diu]")


class RecordingInput:
    """A recording: numbered coded images, the capture log that cacticapturelog wrote beside them,
    and the masks (a mask file, a calibration file, or the built-in design the GStreamer elements
    use without one).

    Coded values are read as cactidec reads them: the full scale of the log's bit depth stands for
    the most open pixel's number of open sub-frames (Mask.codedFullScale), so the frames come out in
    units of a sub-frame's full scale, peak 1, and are written with 65535 standing for it.
    """

    def __init__(self, coded_pattern, capture_log, mask_file=None, calibration_file=None):
        if len(_PATTERN.findall(coded_pattern.replace("%%", ""))) != 1 or \
                "%" in _PATTERN.sub("", coded_pattern.replace("%%", "")):
            raise BatchError(f"--coded '{coded_pattern}' must hold exactly one integer conversion such as %05d")
        try:
            with _Quietly():
                self.records = cacti.readCaptureLog(capture_log)
        except cacti.error as e:
            raise BatchError(_library_message(e)) from None
        if not self.records:
            raise BatchError(f"the capture log '{capture_log}' lists no coded image")
        self.pattern = os.path.abspath(coded_pattern)
        self.capture_log = os.path.abspath(capture_log)
        self.name = os.path.basename(os.path.dirname(self.pattern)) or "recording"
        self.measurements = len(self.records)
        self.frames = self.records[0].frames
        for r in self.records:
            if r.frames != self.frames:
                raise BatchError(f"the capture log '{capture_log}' gives T = {r.frames} for coded image {r.index}, "
                                 f"but {self.frames} for the first; a recording has one T")
        for k in range(self.measurements):
            if not os.path.isfile(self._file(k)):
                raise BatchError(f"the capture log lists {self.measurements} coded images, but '{self._file(k)}' "
                                 "does not exist")
        first = self._read(0)
        self.size = (first.shape[1], first.shape[0])
        try:
            with _Quietly():
                if mask_file:
                    mask = cacti.Mask.load(mask_file)
                elif calibration_file:
                    mask = cacti.MaskCalibration.load(calibration_file).sensingMasks()
                else:
                    mask = cacti.MaskDesign(self.size, self.frames).sensorMask()
        except cacti.error as e:
            raise BatchError(_library_message(e)) from None
        self.mask_source = os.path.abspath(mask_file or calibration_file) if (mask_file or calibration_file) \
            else "built-in"
        what = f"--mask '{mask_file}'" if mask_file else (f"--calibration '{calibration_file}'" if calibration_file
                                                           else "the built-in mask")
        if mask.size() != self.size or mask.frames() != self.frames:
            raise BatchError(f"{what} is {mask.size()[0]}x{mask.size()[1]} with T = {mask.frames()}, but the "
                             f"recording is {self.size[0]}x{self.size[1]} with T = {self.frames}")
        self.coded_scale = mask.codedFullScale()
        self.peak = 1.0
        self.has_truth = False
        # A sweep back sees the masks in the other order.
        self.masks = [mask, mask.reversed()]
        self.mask_of = [1 if r.reverse else 0 for r in self.records]

    def _file(self, k):
        return self.pattern % k

    def _read(self, k):
        import cv2

        image = cv2.imread(self._file(k), cv2.IMREAD_UNCHANGED)
        if image is None:
            raise BatchError(f"cannot read the coded image '{self._file(k)}'")
        if image.ndim != 2:
            raise BatchError(f"the coded image '{self._file(k)}' is not single-channel")
        return image

    def coded(self, k):
        image = self._read(k)
        if (image.shape[1], image.shape[0]) != self.size:
            raise BatchError(f"the coded image '{self._file(k)}' is {image.shape[1]}x{image.shape[0]}, "
                             f"the first one {self.size[0]}x{self.size[1]}")
        full = float((1 << self.records[k].bitDepth) - 1)
        return (image.astype(np.float32) * np.float32(self.coded_scale / full)).astype(np.float32)

    def truth(self, k):
        return None

    def describe(self):
        return {"kind": "recording", "coded": self.pattern, "capture_log": self.capture_log,
                "masks": self.mask_source, "measurements": self.measurements, "frames": self.frames,
                "size": list(self.size)}


def _library_message(error):
    """The library's own sentence from a cacti.error, without OpenCV's version, file and line."""
    return (getattr(error, "err", "") or str(error)).strip()


# ---- the task ----------------------------------------------------------------------------------

_solvers = threading.local()


def _solver_for(spec):
    """One solver per worker thread and setting: a network or dictionary is loaded once, not per task."""
    cache = getattr(_solvers, "cache", None)
    if cache is None:
        cache = _solvers.cache = {}
    key = (spec["solver"], spec["params"])
    if key not in cache:
        solver = cacti.Solver.create(spec["solver"])
        if spec["params"]:
            solver.setParameters(spec["params"])
        cache[key] = solver
    return cache[key]


def solve_measurement(k, coded, truth, mask, spec):
    """Runs on a worker: the T frames of coded image k as 16-bit images, and their scores."""
    cacti.setNumThreads(spec["threads"])
    solver = _solver_for(spec)
    start = time.perf_counter()
    frames = solver.reconstruct(coded, mask)
    seconds = time.perf_counter() - start
    result = {
        "k": k,
        "images": np.stack([cacti.frameToImage(f, spec["peak"]) for f in frames]),
        "seconds": seconds,
        "iterations": solver.getLastReport().iterations,
    }
    if truth is not None:
        # Per frame, so that the means over all frames of all coded images are those of
        # cacti_reconstruct, whichever coded images this run solved and which an earlier one did.
        result["psnr"] = [cacti.videoPSNR([truth[t]], [frames[t]], spec["peak"]) for t in range(len(frames))]
        result["ssim"] = [cacti.videoSSIM([truth[t]], [frames[t]], spec["peak"]) for t in range(len(frames))]
    return result


# ---- the output folder and its journal ---------------------------------------------------------

def _sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


class Output:
    """OUT/frame_NNNNNN.png and the journal that says which of them are finished."""

    def __init__(self, directory, job):
        self.directory = directory
        self.job = job
        self.journal_path = os.path.join(directory, JOURNAL)
        self.done = {}  # k -> its journal record

    def frame_path(self, index):
        return os.path.join(self.directory, FRAME_NAME.format(index))

    def open(self):
        """Reads an existing journal (refusing one of another job), then verifies what it lists."""
        if os.path.exists(self.directory) and not os.path.isdir(self.directory):
            raise BatchError(f"--out '{self.directory}' exists and is not a folder")
        if not os.path.exists(self.journal_path):
            if os.path.isdir(self.directory) and any(n.startswith("frame_") for n in os.listdir(self.directory)):
                raise BatchError(f"--out '{self.directory}' holds frames but no {JOURNAL}; give an empty "
                                 "or new folder, or the folder of an earlier cacti-batch run to resume it")
            return 0
        records = []
        with open(self.journal_path, encoding="utf-8") as f:
            lines = f.read().split("\n")
        # A run killed while it wrote its last line leaves that line incomplete: it is dropped,
        # and that coded image is solved again.
        for number, line in enumerate(lines):
            if not line.strip():
                continue
            try:
                records.append(json.loads(line))
            except json.JSONDecodeError:
                if number == len(lines) - 1:
                    break
                raise BatchError(f"'{self.journal_path}' line {number + 1} is not JSON; "
                                 "the folder is not a cacti-batch output") from None
        if not records or records[0].get("version") != JOURNAL_VERSION or "job" not in records[0]:
            raise BatchError(f"'{self.journal_path}' does not start with a cacti-batch job record")
        if records[0]["job"] != self.job:
            earlier = records[0]["job"]
            differing = sorted(k for k in set(earlier) | set(self.job) if earlier.get(k) != self.job.get(k))
            raise BatchError(f"--out '{self.directory}' holds a run with other settings (its "
                             f"{', '.join(differing)} {'is' if len(differing) == 1 else 'are'} not this run's); "
                             "give another --out, or remove that folder")
        for record in records[1:]:
            self.done[record["k"]] = record
        # Trust only frames whose bytes are what was written.
        for k in list(self.done):
            record = self.done[k]
            for name, digest in zip(record["files"], record["sha256"]):
                path = os.path.join(self.directory, name)
                if not os.path.isfile(path) or _sha256(path) != digest:
                    del self.done[k]
                    break
        return len(self.done)

    def start(self):
        os.makedirs(self.directory, exist_ok=True)
        if not os.path.exists(self.journal_path):
            self._append({"version": JOURNAL_VERSION, "job": self.job})

    def write(self, result, frames):
        """Writes the frames of one coded image, then its journal line: a frame is listed only
        once it is wholly on disk."""
        import cv2

        k = result["k"]
        names, digests = [], []
        for t, image in enumerate(result["images"]):
            name = FRAME_NAME.format(k * frames + t)
            path = os.path.join(self.directory, name)
            temporary = os.path.join(self.directory, f".{name}.partial.png")
            # Encoded in memory, so that the digest is of the bytes written, without reading them back.
            ok, encoded = cv2.imencode(".png", image)
            if not ok:
                raise BatchError(f"cannot encode frame '{name}'")
            data = encoded.tobytes()
            with open(temporary, "wb") as f:
                f.write(data)
            os.replace(temporary, path)
            names.append(name)
            digests.append(hashlib.sha256(data).hexdigest())
        record = {"k": k, "files": names, "sha256": digests, "seconds": result["seconds"],
                  "iterations": result["iterations"]}
        if "psnr" in result:
            record["psnr"], record["ssim"] = result["psnr"], result["ssim"]
        self._append(record)
        self.done[k] = record

    def _append(self, record):
        with open(self.journal_path, "a", encoding="utf-8") as f:
            f.write(json.dumps(record, sort_keys=True) + "\n")
            f.flush()
            os.fsync(f.fileno())


# ---- the run -----------------------------------------------------------------------------------

def make_job(source, solver, params, threads):
    """What the frames depend on; a resumed run must match it exactly."""
    return {"input": source.describe(), "solver": solver, "params": params, "threads": threads}


def check_solver(name, params):
    """Creates the solver as the workers will, so that a wrong name or key fails here, at once."""
    try:
        solver = cacti.Solver.create(name)
        if params:
            solver.setParameters(params)
    except cacti.error as e:
        raise BatchError(_library_message(e)) from None
    missing = solver.getMissingKey()
    if missing:
        raise BatchError(f"{name} needs {missing}; give it with --params {missing}=...")


def run(source, output, client, spec, log=print, on_result=None, in_flight=None):
    """Solves every coded image of @p source that @p output lacks, on @p client's workers.

    Returns the journal records of all coded images, in time order. @p on_result(record) is called
    after each coded image is written (the tests use it to kill a worker mid-run).
    """
    from distributed import as_completed

    todo = [k for k in range(source.measurements) if k not in output.done]
    output.start()
    if not todo:
        return [output.done[k] for k in range(source.measurements)]
    masks = client.scatter(source.masks, broadcast=True, hash=False)
    workers = max(1, sum(client.nthreads().values()))
    window = in_flight or 2 * workers
    coded_of = {}  # a solve's key -> its coded image

    def submit(k):
        # pure=False: a task is a solve to run, not a value Dask may take from a cache.
        future = client.submit(solve_measurement, k, source.coded(k), source.truth(k),
                               masks[source.mask_of[k]], spec, pure=False)
        coded_of[future.key] = k
        return future

    pending = iter(todo)
    futures = as_completed([submit(k) for _, k in zip(range(window), pending)])
    finished = len(output.done)
    resubmitted = 0
    for future in futures:
        k = coded_of.pop(future.key)
        try:
            result = future.result()
        except CancelledError:
            # The scheduler gave the solve up because data it needed was lost: scattered masks cannot
            # be recomputed, and workers that held every copy died. They are sent again, and the
            # coded image is solved again; a solve that dies with its workers is Dask's to retry.
            resubmitted += 1
            if resubmitted > 2 * source.measurements + 10:
                raise BatchError(f"coded image {k} was lost with its workers {resubmitted} times; "
                                 "the cluster is losing workers faster than it solves")
            for i, mask in enumerate(masks):
                if mask.status != "finished":
                    masks[i] = client.scatter(source.masks[i], broadcast=True, hash=False)
            log(f"measurement {k + 1}/{source.measurements}: lost with a worker's data; sent again")
            futures.add(submit(k))
            continue
        future.release()
        output.write(result, source.frames)
        finished += 1
        record = output.done[k]
        line = f"measurement {k + 1}/{source.measurements}: {1e3 * result['seconds']:.1f} ms, " \
               f"{result['iterations']} iterations"
        if "psnr" in record:
            line += f", PSNR {np.mean(record['psnr']):.2f} dB, SSIM {np.mean(record['ssim']):.4f}"
        log(f"{line} ({finished}/{source.measurements} done)")
        if on_result is not None:
            on_result(record)
        nxt = next(pending, None)
        if nxt is not None:
            futures.add(submit(nxt))
    return [output.done[k] for k in range(source.measurements)]


def summary(records, has_truth):
    """The lines cacti_reconstruct ends with, over all frames of all coded images."""
    lines = []
    if has_truth:
        lines.append(f"mean PSNR: {np.mean([p for r in records for p in r['psnr']]):.2f} dB")
        lines.append(f"mean SSIM: {np.mean([s for r in records for s in r['ssim']]):.4f}")
    lines.append(f"time per measurement: {1e3 * statistics.median(r['seconds'] for r in records):.1f} ms (median)")
    return lines


def write_video(output, source, path, fps, fourcc):
    """The frames, in time order, as 8-bit video through cv2.VideoWriter."""
    import cv2

    width, height = source.size
    writer = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*fourcc), fps, (width, height), False)
    if not writer.isOpened():
        raise BatchError(f"cv2.VideoWriter cannot write '{path}' with fourcc {fourcc}")
    for index in range(source.measurements * source.frames):
        image = cv2.imread(output.frame_path(index), cv2.IMREAD_UNCHANGED)
        writer.write((image // 257).astype(np.uint8))
    writer.release()


# ---- the command line --------------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad command line as one line, as the cacti samples do."""

    def error(self, message):
        sys.stderr.write(f"{PROGRAM}: error: {message}\n")
        sys.exit(2)


def _parser():
    p = _Parser(prog=PROGRAM, allow_abbrev=False,
                description="Reconstructs recorded coded video on a Dask cluster: one task per coded image, "
                            "16-bit frames in time order, resumable.")
    p.add_argument("--scene", help="scene folder or benchmark .mat file (doc/scene_format.md)")
    p.add_argument("--coded", help="instead of --scene, a recording: printf pattern of its coded images, "
                                   "e.g. rec/coded_%%05d.png")
    p.add_argument("--capture", help="with --coded: the capture log cacticapturelog wrote")
    p.add_argument("--mask", help="with --coded: the mask file (default: the built-in design)")
    p.add_argument("--calibration", help="with --coded: a calibration file (cacti_calibrate) instead of --mask")
    p.add_argument("--solver", default="cls", help="one of cacti.Solver.names() (default cls)")
    p.add_argument("--params", default="", help="solver parameters as key=value pairs, e.g. tv_weight=0.2")
    p.add_argument("--scheduler", default="local",
                   help="'local' for a LocalCluster on this machine, or a scheduler address, "
                        "e.g. tcp://10.0.0.5:8786 (default local)")
    p.add_argument("--workers", type=int, help="with --scheduler local: worker processes (default: the CPU count)")
    p.add_argument("--threads", type=int, default=1,
                   help="OpenCV threads per solve (default 1); the frames do not depend on the workers, "
                        "but may on this")
    p.add_argument("--out", required=True, help="output folder: frame_NNNNNN.png and cacti-batch.jsonl")
    p.add_argument("--video", help="also write the frames as 8-bit video here (cv2.VideoWriter)")
    p.add_argument("--fps", type=float, default=30.0, help="with --video: frames per second (default 30)")
    p.add_argument("--fourcc", default="MJPG", help="with --video: the codec's four characters (default MJPG)")
    return p


def _start_client(args):
    from distributed import Client, LocalCluster

    if args.scheduler == "local":
        workers = args.workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=":0")
        return Client(cluster), cluster
    return Client(args.scheduler), None


def main(argv=None):
    args = _parser().parse_args(argv)
    try:
        if args.workers is not None:
            if args.scheduler != "local":
                raise BatchError("--workers goes with --scheduler local; a cluster's workers are its own")
            if args.workers < 1:
                raise BatchError(f"--workers must be at least 1, not {args.workers}")
        if args.threads < 1:
            raise BatchError(f"--threads must be at least 1, not {args.threads}")
        if args.video is None and (args.fps != 30.0 or args.fourcc != "MJPG"):
            raise BatchError("--fps and --fourcc go with --video")
        if args.fps <= 0:
            raise BatchError(f"--fps must be > 0, not {args.fps:g}")
        if len(args.fourcc) != 4:
            raise BatchError(f"--fourcc must be four characters, not '{args.fourcc}'")
        # Everything is checked before a cluster starts or a task is sent.
        if (args.scene is None) == (args.coded is None):
            raise BatchError("give --scene PATH, or --coded PATTERN --capture FILE (a recording)")
        if args.scene is not None:
            for option in ("capture", "mask", "calibration"):
                if getattr(args, option) is not None:
                    raise BatchError(f"--{option} goes with --coded; a scene holds its own masks")
            source = SceneInput(args.scene)
        else:
            if args.capture is None:
                raise BatchError("--coded needs --capture FILE, the capture log recorded beside it")
            if args.mask is not None and args.calibration is not None:
                raise BatchError("give --mask or --calibration, not both")
            source = RecordingInput(args.coded, args.capture, args.mask, args.calibration)
        check_solver(args.solver, args.params)
        job = make_job(source, args.solver, args.params, args.threads)
        output = Output(args.out, job)
        already = output.open()
        spec = {"solver": args.solver, "params": args.params, "threads": args.threads, "peak": source.peak}

        width, height = source.size
        print(f"{source.name}: {source.measurements} measurement(s) of {width}x{height}, T = {source.frames}, "
              f"solver {args.solver}", flush=True)
        if already:
            print(f"resuming: {already} of {source.measurements} measurement(s) already written and verified",
                  flush=True)
        if already == source.measurements:
            records = [output.done[k] for k in range(source.measurements)]
        else:
            client, cluster = _start_client(args)
            try:
                workers = client.nthreads()
                print(f"scheduler: {client.scheduler.address}, {len(workers)} worker(s)", flush=True)
                dashboard = client.dashboard_link if _has_dashboard(client) else None
                print(f"dashboard: {dashboard}" if dashboard else "dashboard: none (it needs the bokeh package)",
                      flush=True)
                started = time.perf_counter()
                records = run(source, output, client, spec, log=lambda line: print(line, flush=True))
                seconds = time.perf_counter() - started
                solved = source.measurements - already
                print(f"solved {solved} measurement(s) in {seconds:.2f} s on {len(workers)} worker(s): "
                      f"{solved * source.frames / seconds:.1f} frames/s", flush=True)
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
        for line in summary(records, source.has_truth):
            print(line)
        if args.video:
            write_video(output, source, args.video, args.fps, args.fourcc)
            print(f"wrote {args.video}")
        print(f"wrote {source.measurements * source.frames} frames to {args.out}")
        return 0
    except BatchError as e:
        sys.stderr.write(f"{PROGRAM}: error: {e}\n")
        return 1
    except cacti.error as e:
        sys.stderr.write(f"{PROGRAM}: error: {_library_message(e)}\n")
        return 1
    except KeyboardInterrupt:
        sys.stderr.write(f"{PROGRAM}: error: interrupted; rerun the same command to resume\n")
        return 130
    except Exception as e:  # the cluster's own failures: an unreachable scheduler, a task that killed its workers
        message = " ".join(str(e).split())
        sys.stderr.write(f"{PROGRAM}: error: {type(e).__name__}: {message}; rerun the same command to resume\n")
        return 1


def _has_dashboard(client):
    try:
        import bokeh  # noqa: F401
    except ImportError:
        return False
    return bool(client.dashboard_link)


if __name__ == "__main__":
    # Through the importable module, not this __main__ copy of it: Dask sends the task function by
    # reference, and workers import cacti.batch to run it.
    from cacti import batch

    sys.exit(batch.main())
