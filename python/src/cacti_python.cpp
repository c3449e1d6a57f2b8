// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// The Python module cacti (its compiled part, cacti._cacti): cv::cacti with numpy arrays in and
// out, in cv2's conventions. Images travel through the buffer protocol, so any numpy (1.x or 2.x)
// and anything cv2 accepts as an image will do; arrays come back as new numpy arrays.

#include <opencv2/cacti.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>

namespace py = pybind11;
using namespace cv;
using namespace cv::cacti;

namespace {

// ---- Images ------------------------------------------------------------------------------------

int depthOf(const py::buffer_info& info)
{
    const std::string& f = info.format;
    const char kind = f.empty() ? '?' : f.back();  // "<f", "=f" and "f" alike
    switch (kind) {
    case 'B': return CV_8U;
    case 'b': return CV_8S;
    case 'H': return CV_16U;
    case 'h': return CV_16S;
    case 'i': return info.itemsize == 4 ? CV_32S : -1;
    case 'l': return info.itemsize == 4 ? CV_32S : -1;
    case 'f': return info.itemsize == 4 ? CV_32F : -1;
    case 'd': return CV_64F;
    default: return -1;
    }
}

//! A single-channel image from a 2-D array (a copy: the library may keep it).
Mat toMat(py::handle object, const char* what)
{
    if (!PyObject_CheckBuffer(object.ptr()))
        throw py::type_error(std::string(what) + " must be a 2-D numpy array, not " +
                             std::string(py::str(py::type::handle_of(object).attr("__name__"))));
    py::buffer_info info = py::reinterpret_borrow<py::buffer>(object).request();
    const int depth = depthOf(info);
    if (depth < 0)
        throw py::type_error(std::string(what) + ": unsupported element type '" + info.format +
                             "' (uint8, int8, uint16, int16, int32, float32 or float64)");
    if (info.ndim == 3 && info.shape[2] == 1)
        info.ndim = 2;  // an H×W×1 image, as cv2 sometimes returns
    if (info.ndim != 2)
        throw py::value_error(std::string(what) + " must be a 2-D array (one channel), got " +
                              std::to_string(info.ndim) + " dimensions");
    const int rows = (int)info.shape[0], cols = (int)info.shape[1];
    Mat out(rows, cols, CV_MAKETYPE(depth, 1));
    const char* base = static_cast<const char*>(info.ptr);
    for (int r = 0; r < rows; r++) {
        const char* row = base + r * info.strides[0];
        uchar* dst = out.ptr(r);
        if (info.strides[1] == info.itemsize)
            std::memcpy(dst, row, (size_t)cols * info.itemsize);
        else
            for (int c = 0; c < cols; c++)
                std::memcpy(dst + (size_t)c * info.itemsize, row + c * info.strides[1], info.itemsize);
    }
    return out;
}

//! T images from a sequence of 2-D arrays or one T×H×W array.
std::vector<Mat> toMats(py::handle object, const char* what)
{
    std::vector<Mat> frames;
    if (PyObject_CheckBuffer(object.ptr())) {
        py::buffer_info info = py::reinterpret_borrow<py::buffer>(object).request();
        if (info.ndim == 3) {
            py::object numpy = py::module_::import("numpy");
            py::object array = numpy.attr("asarray")(object);
            for (py::ssize_t t = 0; t < info.shape[0]; t++)
                frames.push_back(toMat(array[py::int_(t)], what));
            return frames;
        }
        throw py::value_error(std::string(what) + " must be a list of 2-D arrays or one T×H×W array");
    }
    if (!py::isinstance<py::sequence>(object) || py::isinstance<py::str>(object))
        throw py::type_error(std::string(what) + " must be a list of 2-D numpy arrays");
    for (py::handle item : py::reinterpret_borrow<py::sequence>(object))
        frames.push_back(toMat(item, what));
    return frames;
}

const char* dtypeOf(int depth)
{
    switch (depth) {
    case CV_8U: return "uint8";
    case CV_8S: return "int8";
    case CV_16U: return "uint16";
    case CV_16S: return "int16";
    case CV_32S: return "int32";
    case CV_32F: return "float32";
    case CV_64F: return "float64";
    default: throw std::runtime_error("cacti: an image of an unsupported depth");
    }
}

//! A new numpy array with a copy of @p m (rows×cols, or rows×cols×channels).
py::object fromMat(const Mat& m)
{
    py::object numpy = py::module_::import("numpy");
    py::tuple shape = m.channels() == 1 ? py::tuple(py::make_tuple(m.rows, m.cols))
                                        : py::tuple(py::make_tuple(m.rows, m.cols, m.channels()));
    py::object array = numpy.attr("empty")(shape, py::arg("dtype") = dtypeOf(m.depth()));
    py::buffer_info info = py::reinterpret_borrow<py::buffer>(array).request(true);
    const size_t rowBytes = (size_t)m.cols * m.elemSize();
    for (int r = 0; r < m.rows; r++)
        std::memcpy(static_cast<char*>(info.ptr) + r * info.strides[0], m.ptr(r), rowBytes);
    return array;
}

py::list fromMats(const std::vector<Mat>& frames)
{
    py::list out;
    for (const Mat& f : frames)
        out.append(fromMat(f));
    return out;
}

Size toSize(const py::tuple& t)
{
    if (t.size() != 2)
        throw py::value_error("a size is a (width, height) tuple");
    return Size(t[0].cast<int>(), t[1].cast<int>());
}

py::tuple fromSize(const Size& s) { return py::make_tuple(s.width, s.height); }
py::tuple fromPoint(const Point2d& p) { return py::make_tuple(p.x, p.y); }
Point2d toPoint2d(const py::tuple& t)
{
    if (t.size() != 2)
        throw py::value_error("a point is an (x, y) tuple");
    return Point2d(t[0].cast<double>(), t[1].cast<double>());
}

std::vector<py::tuple> fromPoints(const std::vector<Point2d>& points)
{
    std::vector<py::tuple> out;
    for (const Point2d& p : points)
        out.push_back(fromPoint(p));
    return out;
}

/* A Python callable as the solver's iteration callback. The solve runs without the GIL; the
   callback takes it. The callable is released under the GIL too, whichever thread drops the
   solver. */
IterationCallback wrapCallback(py::function f)
{
    std::shared_ptr<py::function> held(new py::function(std::move(f)), [](py::function* p) {
        py::gil_scoped_acquire gil;
        delete p;
    });
    return [held](const IterationInfo& info) {
        py::gil_scoped_acquire gil;
        py::object result = (*held)(info);
        // None goes on, as a callback that returns nothing would expect.
        return result.is_none() ? true : result.cast<bool>();
    };
}

}  // namespace

PYBIND11_MODULE(_cacti, m)
{
    m.doc() = "cv::cacti: coded-aperture compressive temporal imaging (compressive high-speed video)";

    /* cacti.error, like cv2.error: str() is OpenCV's whole message, and the instance carries its
       parts as cv2.error's do (err: the library's own sentence; code, func, file, line), so that a
       caller need not parse the message. The handle lives as long as the module. */
    static PyObject* error = PyErr_NewException("cacti.error", PyExc_RuntimeError, nullptr);
    m.add_object("error", py::handle(error));
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p)
                std::rethrow_exception(p);
        } catch (const cv::Exception& e) {
            py::object instance = py::reinterpret_borrow<py::object>(error)(e.what());
            instance.attr("err") = e.err;
            instance.attr("code") = e.code;
            instance.attr("func") = e.func;
            instance.attr("file") = e.file;
            instance.attr("line") = e.line;
            PyErr_SetObject(error, instance.ptr());
        }
    });

    // ---- Masks ---------------------------------------------------------------------------------
    py::class_<Mask> mask(m, "Mask", "The T transmission patterns that code one exposure.");
    py::enum_<Mask::Design>(mask, "Design")
        .value("SLM_RANDOM", Mask::SLM_RANDOM)
        .value("SLM_NORMALIZED", Mask::SLM_NORMALIZED)
        .value("SHIFTED_RANDOM", Mask::SHIFTED_RANDOM)
        .value("SHIFTED_NORMALIZED", Mask::SHIFTED_NORMALIZED)
        .export_values();
    mask.def(py::init<>())
        .def_static(
            "slmRandom", [](const py::tuple& size, int frames, double threshold, uint64 seed) {
                return Mask::slmRandom(toSize(size), frames, threshold, seed);
            },
            py::arg("size"), py::arg("frames"), py::arg("threshold") = 0.0, py::arg("seed") = 0)
        .def_static(
            "slmNormalized", [](const py::tuple& size, int frames, int open, uint64 seed) {
                return Mask::slmNormalized(toSize(size), frames, open, seed);
            },
            py::arg("size"), py::arg("frames"), py::arg("open"), py::arg("seed") = 0)
        .def_static(
            "shiftedRandom", [](const py::tuple& size, int frames, double threshold, uint64 seed) {
                return Mask::shiftedRandom(toSize(size), frames, threshold, seed);
            },
            py::arg("size"), py::arg("frames"), py::arg("threshold") = 0.0, py::arg("seed") = 0)
        .def_static(
            "shiftedNormalized", [](const py::tuple& size, int frames, int open, uint64 seed) {
                return Mask::shiftedNormalized(toSize(size), frames, open, seed);
            },
            py::arg("size"), py::arg("frames"), py::arg("open"), py::arg("seed") = 0)
        .def_static(
            "design", [](int design, const py::tuple& size, int frames, double parameter, uint64 seed) {
                return Mask::design(design, toSize(size), frames, parameter, seed);
            },
            py::arg("design"), py::arg("size"), py::arg("frames"), py::arg("parameter"), py::arg("seed") = 0)
        .def_static(
            "fromPatterns", [](py::handle patterns, double scale) { return Mask::fromPatterns(toMats(patterns, "patterns"), scale); },
            py::arg("patterns"), py::arg("scale") = 1.0)
        .def_static(
            "fromNativePattern",
            [](py::handle native, int frames, double scale) {
                return Mask::fromNativePattern(toMat(native, "native"), frames, scale);
            },
            py::arg("native"), py::arg("frames"), py::arg("scale") = 1.0)
        .def_static("load", &Mask::load, py::arg("filename"))
        .def_static("loadImages", &Mask::loadImages, py::arg("filePattern"), py::arg("frames"), py::arg("scale") = 255.0)
        .def("save", &Mask::save, py::arg("filename"))
        .def("saveImages", &Mask::saveImages, py::arg("filePattern"), py::arg("scale") = 255.0)
        .def("withFiducials", &Mask::withFiducials, py::arg("spacing"), py::arg("arm") = 2)
        .def("reversed", &Mask::reversed)
        .def("empty", &Mask::empty)
        .def("frames", &Mask::frames)
        .def("size", [](const Mask& self) { return fromSize(self.size()); })
        .def("isShifted", &Mask::isShifted)
        .def("pattern", [](const Mask& self, int t) { return fromMat(self.pattern(t)); }, py::arg("t"))
        .def("patterns", [](const Mask& self) {
            std::vector<Mat> p;
            self.patterns(p);
            return fromMats(p);
        })
        .def("data", [](const Mask& self) { return fromMat(self.data()); })
        .def("density", &Mask::density)
        .def("maxOpenFrames", &Mask::maxOpenFrames)
        .def("codedFullScale", &Mask::codedFullScale)
        /* Pickled as the library's own mask record, in binary (base64) so that every transmission
           comes back bit for bit: dask and multiprocessing send masks to worker processes so. */
        .def(py::pickle(
            [](const Mask& self) {
                FileStorage fs(".yml", FileStorage::WRITE | FileStorage::MEMORY | FileStorage::BASE64);
                cv::cacti::write(fs, "cacti_mask", self);
                return py::bytes(fs.releaseAndGetString());
            },
            [](const py::bytes& state) {
                FileStorage fs(std::string(state), FileStorage::READ | FileStorage::MEMORY);
                Mask mask;
                cv::cacti::read(fs["cacti_mask"], mask);
                return mask;
            }))
        .def("__repr__", [](const Mask& self) {
            if (self.empty())
                return std::string("<cacti.Mask empty>");
            return "<cacti.Mask " + std::to_string(self.size().width) + "x" + std::to_string(self.size().height) +
                   ", T = " + std::to_string(self.frames()) + (self.isShifted() ? ", shifted>" : ", stack>");
        });

    py::class_<MaskDesign>(m, "MaskDesign", "A printable mask design: the defaults and the print.")
        .def(py::init([](const py::tuple& sensor, int frames) { return MaskDesign(toSize(sensor), frames); }),
             py::arg("sensor"), py::arg("frames") = 10)
        .def_static("defaultOpen", &MaskDesign::defaultOpen, py::arg("frames"))
        .def_static("defaultMargin", [](const py::tuple& s) { return MaskDesign::defaultMargin(toSize(s)); }, py::arg("sensor"))
        .def_static("designNames", &MaskDesign::designNames)
        .def_static("load", &MaskDesign::load, py::arg("filename"))
        .def("save", &MaskDesign::save, py::arg("filename"))
        .def("check", &MaskDesign::check)
        .def("printedMask", &MaskDesign::printedMask)
        .def("sensorMask", py::overload_cast<>(&MaskDesign::sensorMask, py::const_));

    // ---- The sensing operator --------------------------------------------------------------------
    m.def(
        "sense",
        [](py::handle frames, const Mask& mask) {
            std::vector<Mat> x = toMats(frames, "frames");
            Mat y;
            {
                py::gil_scoped_release nogil;
                sense(x, mask, y);
            }
            return fromMat(y);
        },
        py::arg("frames"), py::arg("mask"), "y = Σ_t M_t ⊙ x_t: the coded image of T frames.");
    // The operators from one coded image to T frames.
    typedef void (*CodedToFrames)(InputArray, const Mask&, OutputArrayOfArrays);
    auto framesOf = [](CodedToFrames op) {
        return [op](py::handle coded, const Mask& mask) {
            Mat y = toMat(coded, "coded");
            std::vector<Mat> x;
            {
                py::gil_scoped_release nogil;
                op(y, mask, x);
            }
            return fromMats(x);
        };
    };
    m.def("senseAdjoint", framesOf(&senseAdjoint), py::arg("coded"), py::arg("mask"), "Φᵀy: x_t = M_t ⊙ y.");
    m.def("normalizedAdjoint", framesOf(&normalizedAdjoint), py::arg("coded"), py::arg("mask"),
          "The baseline estimate x_t = M_t ⊙ y / Σ_s M_s².");

    // ---- Solvers ---------------------------------------------------------------------------------
    py::enum_<StopReason>(m, "StopReason")
        .value("STOP_MAX_ITERATIONS", STOP_MAX_ITERATIONS)
        .value("STOP_TOLERANCE", STOP_TOLERANCE)
        .value("STOP_TIME_BUDGET", STOP_TIME_BUDGET)
        .value("STOP_CALLBACK", STOP_CALLBACK)
        .value("STOP_CONVERGED", STOP_CONVERGED)
        .export_values();

    py::class_<StopCriteria>(m, "StopCriteria")
        .def(py::init<int, double, double>(), py::arg("maxIterations") = 0, py::arg("tolerance") = 0.0,
             py::arg("timeBudget") = 0.0)
        .def_readwrite("maxIterations", &StopCriteria::maxIterations)
        .def_readwrite("tolerance", &StopCriteria::tolerance)
        .def_readwrite("timeBudget", &StopCriteria::timeBudget);

    py::class_<IterationInfo>(m, "IterationInfo")
        .def_readonly("iteration", &IterationInfo::iteration)
        .def_readonly("elapsedSeconds", &IterationInfo::elapsedSeconds)
        .def_readonly("residual", &IterationInfo::residual)
        .def_readonly("change", &IterationInfo::change)
        .def_readonly("psnr", &IterationInfo::psnr);

    py::class_<SolveReport>(m, "SolveReport")
        .def_readonly("iterations", &SolveReport::iterations)
        .def_readonly("seconds", &SolveReport::seconds)
        .def_readonly("residual", &SolveReport::residual)
        .def_readonly("stopReason", &SolveReport::stopReason)
        .def_readonly("hotPixels", &SolveReport::hotPixels);

    py::class_<Solver, std::shared_ptr<Solver>>(m, "Solver",
                                                "A reconstruction method; Solver.create(name) for any of Solver.names().")
        .def_static(
            "create", [](const std::string& name) { return std::shared_ptr<Solver>(Solver::create(name)); },
            py::arg("name"))
        .def_static("names", &Solver::names)
        .def(
            "reconstruct",
            [](Solver& self, py::handle coded, const Mask& mask) {
                Mat y = toMat(coded, "coded");
                std::vector<Mat> x;
                {
                    py::gil_scoped_release nogil;
                    self.reconstruct(y, mask, x);
                }
                return fromMats(x);
            },
            py::arg("coded"), py::arg("mask"), "The T frames of one coded image, as a list of arrays.")
        .def(
            "setParameters", [](Solver& self, const std::string& text) { setSolverParameters(self, text); },
            py::arg("keyValues"), "Sets parameters from 'key=value,...' text, as --params and cactidec's parameters do.")
        .def(
            "setIterationCallback",
            [](Solver& self, py::object callback) {
                if (callback.is_none())
                    self.setIterationCallback(IterationCallback());
                else
                    self.setIterationCallback(wrapCallback(callback.cast<py::function>()));
            },
            py::arg("callback"), "callback(info) after each iteration; a false return stops the solve. None removes it.")
        .def(
            "setGroundTruth",
            [](Solver& self, py::handle frames, double peak) {
                if (frames.is_none())
                    self.setGroundTruth(std::vector<Mat>(), peak);
                else
                    self.setGroundTruth(toMats(frames, "frames"), peak);
            },
            py::arg("frames"), py::arg("peak") = 255.0)
        .def("getStopCriteria", &Solver::getStopCriteria)
        .def("setStopCriteria", &Solver::setStopCriteria, py::arg("criteria"))
        .def("getLastReport", &Solver::getLastReport)
        .def("getName", &Solver::getName)
        .def("getWeightKey", &Solver::getWeightKey)
        .def("getMissingKey", &Solver::getMissingKey)
        .def("__repr__", [](const Solver& self) { return "<cacti.Solver " + self.getName() + ">"; });

    // ---- Quality -------------------------------------------------------------------------------
    m.def(
        "videoPSNR",
        [](py::handle reference, py::handle reconstruction, double peak) {
            return videoPSNR(toMats(reference, "reference"), toMats(reconstruction, "reconstruction"), peak);
        },
        py::arg("reference"), py::arg("reconstruction"), py::arg("peak") = 255.0);
    m.def(
        "videoSSIM",
        [](py::handle reference, py::handle reconstruction, double peak) {
            return videoSSIM(toMats(reference, "reference"), toMats(reconstruction, "reconstruction"), peak);
        },
        py::arg("reference"), py::arg("reconstruction"), py::arg("peak") = 255.0);

    m.def(
        "frameToImage",
        [](py::handle frame, double peak, int depth) {
            Mat image;
            frameToImage(toMat(frame, "frame"), image, peak, depth);
            return fromMat(image);
        },
        py::arg("frame"), py::arg("peak"), py::arg("depth") = CV_16U,
        "A frame as a uint8 (depth cv2.CV_8U) or uint16 (cv2.CV_16U, the default) image: 0..peak onto "
        "the depth's whole range, rounded, clipped.");
    m.def("setNumThreads", &cv::setNumThreads, py::arg("threads"),
          "cv::setNumThreads of the OpenCV cacti runs on (which need not be cv2's): the threads of a solve.");
    m.def("getNumThreads", &cv::getNumThreads);
    m.def(
        "setLogLevel",
        [](int level) {
            if (level < cv::utils::logging::LOG_LEVEL_SILENT || level > cv::utils::logging::LOG_LEVEL_VERBOSE)
                throw py::value_error("the log level must be 0 (silent) .. 6 (verbose), as cv2.utils.logging's");
            return (int)cv::utils::logging::setLogLevel((cv::utils::logging::LogLevel)level);
        },
        py::arg("level"),
        "OpenCV's log level (0 silent .. 6 verbose) for the OpenCV cacti runs on; returns the previous one.");

    // ---- Scenes --------------------------------------------------------------------------------
    py::class_<Scene>(m, "Scene", "Coded images, their masks and, optionally, the true frames.")
        .def(py::init<>())
        .def_static(
            "fromFrames",
            [](py::handle frames, const Mask& mask, const std::string& name, double peak) {
                return Scene::fromFrames(toMats(frames, "frames"), mask, name, peak);
            },
            py::arg("frames"), py::arg("mask"), py::arg("name"), py::arg("peak") = 255.0)
        .def_static("load", &Scene::load, py::arg("path"), "A scene folder, or a benchmark .mat file.")
        .def_static("loadMat", &Scene::loadMat, py::arg("filename"), py::arg("peak") = 255.0)
        .def("save", &Scene::save, py::arg("directory"))
        .def("empty", &Scene::empty)
        .def("hasGroundTruth", &Scene::hasGroundTruth)
        .def("measurements", &Scene::measurements)
        .def("framesPerMeasurement", &Scene::framesPerMeasurement)
        .def("size", [](const Scene& self) { return fromSize(self.size()); })
        .def("measurement", [](const Scene& self, int k) { return fromMat(self.measurement(k)); }, py::arg("k"))
        .def("maskOf", &Scene::maskOf, py::arg("k"))
        .def("groundTruth", [](const Scene& self, int k) { return fromMats(self.groundTruth(k)); }, py::arg("k"))
        .def_property_readonly("coded", [](const Scene& self) { return fromMats(self.coded); })
        .def_property_readonly("frames", [](const Scene& self) { return fromMats(self.frames); })
        .def_readwrite("name", &Scene::name)
        .def_readwrite("peak", &Scene::peak)
        .def_readwrite("mask", &Scene::mask);

    py::class_<CaptureRecord>(m, "CaptureRecord", "One line of a capture log: what the camera knew of one exposure.")
        .def(py::init<>())
        .def_readwrite("index", &CaptureRecord::index)
        .def_readwrite("frameId", &CaptureRecord::frameId)
        .def_readwrite("triggerTimeNs", &CaptureRecord::triggerTimeNs)
        .def_readwrite("exposureNs", &CaptureRecord::exposureNs)
        .def_readwrite("bitDepth", &CaptureRecord::bitDepth)
        .def_readwrite("frames", &CaptureRecord::frames)
        .def_readwrite("reverse", &CaptureRecord::reverse);
    m.def("readCaptureLog", &readCaptureLog, py::arg("filename"),
          "The records of a capture log (cacticapturelog's sidecar), in order; strict.");

    py::class_<MaskCalibration>(m, "MaskCalibration", "A calibration file: the mask geometry cacti_calibrate fitted.")
        .def_static("load", &MaskCalibration::load, py::arg("filename"))
        .def("sensingMasks", &MaskCalibration::sensingMasks,
             "The masks to reconstruct with: the measured ones when the file holds them, else the fitted ones.")
        .def_readonly("frames", &MaskCalibration::frames)
        .def_property_readonly("sensorSize", [](const MaskCalibration& self) { return fromSize(self.sensorSize); });

    // ---- The simulator -------------------------------------------------------------------------
    py::class_<Simulation>(m, "Simulation", "The camera simulator: a scene description, its effects opt-in.")
        .def_static("load", &Simulation::load, py::arg("filename"))
        .def_static("parse", &Simulation::parse, py::arg("description"), "A description given as YAML text.")
        .def_static("effectNames", &Simulation::effectNames)
        .def("effects", &Simulation::effects)
        .def("name", &Simulation::name)
        .def("size", [](const Simulation& self) { return fromSize(self.size()); })
        .def("framesPerExposure", &Simulation::framesPerExposure)
        .def("exposures", &Simulation::exposures)
        .def("peak", &Simulation::peak)
        .def("idealMask", &Simulation::idealMask)
        .def("seenMask", &Simulation::seenMask, py::arg("exposure"))
        .def("renderFrames", [](const Simulation& self) {
            std::vector<Mat> frames;
            {
                py::gil_scoped_release nogil;
                self.renderFrames(frames);
            }
            return fromMats(frames);
        })
        .def(
            "capture",
            [](const Simulation& self, py::handle frames, int exposure) {
                std::vector<Mat> x = toMats(frames, "frames");
                Mat y;
                {
                    py::gil_scoped_release nogil;
                    self.capture(x, exposure, y);
                }
                return fromMat(y);
            },
            py::arg("frames"), py::arg("exposure"))
        .def("run", [](const Simulation& self) {
            py::gil_scoped_release nogil;
            return self.run();
        });

    // ---- Calibration -----------------------------------------------------------------------------
    py::class_<MaskGeometry>(m, "MaskGeometry")
        .def(py::init<>())
        .def_readwrite("rotation", &MaskGeometry::rotation)
        .def_property(
            "shift", [](const MaskGeometry& g) { return fromPoint(g.shift); },
            [](MaskGeometry& g, const py::tuple& p) { g.shift = toPoint2d(p); })
        .def_property(
            "magnification", [](const MaskGeometry& g) { return fromPoint(g.magnification); },
            [](MaskGeometry& g, const py::tuple& p) { g.magnification = toPoint2d(p); })
        .def("isIdentity", &MaskGeometry::isIdentity);

    py::class_<FiducialDetections>(m, "FiducialDetections")
        .def_property_readonly("positions", [](const FiducialDetections& d) { return fromPoints(d.positions); })
        .def_property_readonly("design", [](const FiducialDetections& d) { return fromPoints(d.design); })
        .def_readonly("expected", &FiducialDetections::expected)
        .def_property_readonly("partial", [](const FiducialDetections& d) { return fromPoints(d.partial); })
        .def_property_readonly("lowContrast", [](const FiducialDetections& d) { return fromPoints(d.lowContrast); })
        .def_readonly("report", &FiducialDetections::report);

    py::class_<GeometryFitOptions>(m, "GeometryFitOptions")
        .def(py::init<>())
        .def_readwrite("radialDistortion", &GeometryFitOptions::radialDistortion)
        .def_readwrite("lossScale", &GeometryFitOptions::lossScale)
        .def_readwrite("outlierThreshold", &GeometryFitOptions::outlierThreshold)
        .def_readwrite("maxRmsResidual", &GeometryFitOptions::maxRmsResidual)
        .def_readwrite("maxIterations", &GeometryFitOptions::maxIterations);

    py::class_<GeometryFit>(m, "GeometryFit")
        .def_readonly("geometry", &GeometryFit::geometry)
        .def_readonly("k1", &GeometryFit::k1)
        .def_readonly("rmsResidual", &GeometryFit::rmsResidual)
        .def_readonly("inliers", &GeometryFit::inliers)
        .def_readonly("outliers", &GeometryFit::outliers)
        .def_readonly("usable", &GeometryFit::usable)
        .def_readonly("residuals", &GeometryFit::residuals);

    m.def(
        "projectMask",
        [](const Mask& design, const py::tuple& sensorSize, const py::tuple& origin, const MaskGeometry& geometry,
           double edgeBlurSigma, int areaSamples) {
            const Point2d o = toPoint2d(origin);
            py::gil_scoped_release nogil;
            return projectMask(design, toSize(sensorSize), Point((int)o.x, (int)o.y), geometry, StageMotion(),
                               edgeBlurSigma, areaSamples);
        },
        py::arg("design"), py::arg("sensorSize"), py::arg("origin"), py::arg("geometry") = MaskGeometry(),
        py::arg("edgeBlurSigma") = 0.0, py::arg("areaSamples") = 4,
        "The design as the sensor sees it through a mask placed with this geometry.");
    m.def(
        "detectFiducials",
        [](py::handle capture, const Mask& design, const py::tuple& origin, int spacing, int arm,
           const MaskGeometry& initialGuess) {
            Mat image = toMat(capture, "capture");
            const Point2d o = toPoint2d(origin);
            py::gil_scoped_release nogil;
            return detectFiducials(image, design, Point((int)o.x, (int)o.y), spacing, arm, initialGuess);
        },
        py::arg("capture"), py::arg("design"), py::arg("origin"), py::arg("spacing"), py::arg("arm") = 2,
        py::arg("initialGuess") = MaskGeometry());
    m.def(
        "fitMaskGeometry",
        [](const FiducialDetections& detections, const py::tuple& sensorSize, const GeometryFitOptions& options) {
            py::gil_scoped_release nogil;
            return fitMaskGeometry(detections, toSize(sensorSize), options);
        },
        py::arg("detections"), py::arg("sensorSize"), py::arg("options") = GeometryFitOptions(),
        "Fits the mask's rotation, shift and magnification to detected fiducials (Ceres).");
}
