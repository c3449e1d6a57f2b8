#!/usr/bin/env bash
# Installs, by Debian package name and only when missing, everything that
# cacti's build and tests need (Debian bookworm). Safe to run repeatedly:
# when nothing is missing it does not touch apt at all.
set -euo pipefail

packages=(
    # toolchain
    build-essential cmake ninja-build pkg-config
    # OpenCV with the contrib modules (quality, plot, ...)
    libopencv-dev libopencv-contrib-dev
    # GStreamer: core, base, good, tools and the check library (in libgstreamer1.0-dev)
    libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev
    gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-tools
    # the camera source cactisrc: Aravis (libusb is in aravis-0.8.pc's Requires.private), libgpiod 1.x
    # and the V4L2 kernel header (plain ioctl, no libv4l); the fake GigE Vision camera the tests
    # use (arv-fake-gv-camera-0.8, in aravis-tools) and arv-tool-0.8 (aravis-tools-cli)
    libaravis-dev libusb-1.0-0-dev libgpiod-dev linux-libc-dev
    aravis-tools aravis-tools-cli
    # calibration
    libceres-dev libeigen3-dev
    # MATLAB files of the video-SCI benchmark (Scene::loadMat)
    libmatio-dev
    # tests
    libgtest-dev
    # the performance harness (perf/): Google Benchmark
    libbenchmark-dev
    # the fuzz targets (fuzz/): clang with libFuzzer and the sanitizer runtimes
    clang libclang-rt-14-dev
    # the Python module (python/): pybind11, and numpy, pytest and cv2 for Debian's python3;
    # onnx writes the small networks DnnDenoiser's tests load (modules/cacti/test/models)
    pybind11-dev python3-dev python3-numpy python3-pytest python3-opencv python3-onnx
    # cacti-batch (python3 -m cacti.batch): dask.distributed
    python3-dask python3-distributed
)

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done

# The Python module is built for the python3 on PATH. When that is not Debian's (a virtual
# environment, pyenv), the modules its tests and cacti-batch import come from pip, into that
# interpreter.
python_modules() {
    command -v python3 >/dev/null || return 0
    [ "$(command -v python3)" = /usr/bin/python3 ] && return 0
    local wanted=() module
    for module in numpy:numpy pytest:pytest cv2:opencv-python-headless onnx:onnx distributed:distributed bokeh:bokeh; do
        python3 -c "import ${module%%:*}" 2>/dev/null || wanted+=("${module#*:}")
    done
    if [ ${#wanted[@]} -gt 0 ]; then
        echo "install-deps: pip installing into $(command -v python3): ${wanted[*]}"
        python3 -m pip install -q "${wanted[@]}"
    fi
}

if [ ${#missing[@]} -eq 0 ]; then
    echo "install-deps: all ${#packages[@]} packages present"
    python_modules
    exit 0
fi

echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
python_modules
