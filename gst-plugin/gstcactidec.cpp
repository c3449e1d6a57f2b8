// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

/**
 * SECTION:element-cactidec
 * @title: cactidec
 *
 * Reconstructs T high-speed frames from each coded frame of a coded-aperture compressive
 * temporal imaging camera: one coded buffer in, T buffers out, at T times the frame rate.
 *
 * The mask is read from #GstCactiDec:location, a mask file (cv::cacti::Mask::save) or a mask
 * calibration (cv::cacti::MaskCalibration::save); T then comes from the file. Without a file the
 * built-in design is used: Shifted-Normalized of the caps' size with T =
 * #GstCactiDec:frames-per-exposure, P = round(0.4 T) open sub-frames per pixel and seed 7.
 *
 * Sub-frame k of a coded buffer with timestamp p, duration D and offset o gets timestamp
 * p + D·k/T, a duration that makes the output contiguous, and offset o·T + k.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc num-buffers=30 ! video/x-raw,format=GRAY8,width=320,height=240,framerate=30/1 !
 * cactidec frames-per-exposure=10 solver=cls ! video/x-raw,framerate=300/1 ! fakesink
 * ]|
 */

#include "gstcactidec.h"

#include <cmath>
#include <deque>
#include <string>
#include <vector>

#include <opencv2/cacti.hpp>
#include <opencv2/cacti/calibration.hpp>

GST_DEBUG_CATEGORY_STATIC(gst_cacti_dec_debug);
#define GST_CAT_DEFAULT gst_cacti_dec_debug

enum CactiSolverId {
    CACTI_SOLVER_CLS,
    CACTI_SOLVER_GAPTV,
    CACTI_SOLVER_ADMMTV,
    CACTI_SOLVER_FISTA,
    CACTI_SOLVER_OMP,
    CACTI_SOLVER_PNP_NLM,
    CACTI_SOLVER_PNP_TV
};

#define DEFAULT_FRAMES 10
#define DEFAULT_SOLVER CACTI_SOLVER_GAPTV
#define DEFAULT_ITERATIONS 0
#define DEFAULT_SEED 7

enum { PROP_0, PROP_LOCATION, PROP_FRAMES_PER_EXPOSURE, PROP_SOLVER, PROP_ITERATIONS };

// The nicks are the names cv::cacti::Solver::create knows.
static GType gst_cacti_solver_get_type(void)
{
    static GType type = 0;
    static const GEnumValue values[] = {
        {CACTI_SOLVER_CLS, "Closed-form least squares with a temporal prior", "cls"},
        {CACTI_SOLVER_GAPTV, "GAP with total variation", "gaptv"},
        {CACTI_SOLVER_ADMMTV, "ADMM with total variation", "admmtv"},
        {CACTI_SOLVER_FISTA, "FISTA, sparse in a transform", "fista"},
        {CACTI_SOLVER_OMP, "Orthogonal matching pursuit on a patch dictionary", "omp"},
        {CACTI_SOLVER_PNP_NLM, "Plug-and-play GAP with a non-local means denoiser", "pnp-nlm"},
        {CACTI_SOLVER_PNP_TV, "Plug-and-play GAP with a TV denoiser", "pnp-tv"},
        {0, NULL, NULL}};
    if (g_once_init_enter(&type)) {
        GType t = g_enum_register_static("GstCactiSolver", values);
        g_once_init_leave(&type, t);
    }
    return type;
}
#define GST_TYPE_CACTI_SOLVER (gst_cacti_solver_get_type())

struct _GstCactiDec
{
    GstBaseTransform parent;

    // properties, under the object lock
    gchar* location;
    gint frames;
    gint solver;
    gint iterations;

    // streaming state, under the stream lock
    cv::cacti::Mask* fileMask;  // the mask of location, loaded in start(); NULL without a file
    cv::cacti::Mask* mask;      // the mask in use, of the negotiated size
    cv::Ptr<cv::cacti::Solver>* solverImpl;
    GstVideoInfo inInfo;
    GstVideoInfo outInfo;
    std::deque<GstBuffer*>* pending;
};

#define gst_cacti_dec_parent_class parent_class
G_DEFINE_TYPE(GstCactiDec, gst_cacti_dec, GST_TYPE_BASE_TRANSFORM);

#define CACTI_CAPS GST_VIDEO_CAPS_MAKE("{ GRAY8, GRAY16_LE }")

static GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(CACTI_CAPS));
static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(CACTI_CAPS));

static gint dec_frames(GstCactiDec* self)
{
    if (self->fileMask)
        return self->fileMask->frames();
    GST_OBJECT_LOCK(self);
    gint t = self->frames;
    GST_OBJECT_UNLOCK(self);
    return t;
}

static void clear_pending(GstCactiDec* self)
{
    if (!self->pending)
        return;
    for (GstBuffer* b : *self->pending)
        gst_buffer_unref(b);
    self->pending->clear();
}

// n/d scaled by T (multiply) or 1/T; 0/1 stays 0/1, overflow saturates at G_MAXINT/1.
static void scale_fraction(gint n, gint d, gint t, gboolean multiply, gint* rn, gint* rd)
{
    if (n == 0) {
        *rn = 0;
        *rd = 1;
        return;
    }
    gboolean ok = multiply ? gst_util_fraction_multiply(n, d, t, 1, rn, rd)
                           : gst_util_fraction_multiply(n, d, 1, t, rn, rd);
    if (!ok) {
        *rn = G_MAXINT;
        *rd = 1;
    }
}

static gboolean scale_framerate_value(const GValue* in, GValue* out, gint t, gboolean multiply)
{
    if (GST_VALUE_HOLDS_FRACTION(in)) {
        gint n, d;
        scale_fraction(gst_value_get_fraction_numerator(in), gst_value_get_fraction_denominator(in), t,
                       multiply, &n, &d);
        g_value_init(out, GST_TYPE_FRACTION);
        gst_value_set_fraction(out, n, d);
        return TRUE;
    }
    if (GST_VALUE_HOLDS_FRACTION_RANGE(in)) {
        GValue lo = G_VALUE_INIT, hi = G_VALUE_INIT;
        scale_framerate_value(gst_value_get_fraction_range_min(in), &lo, t, multiply);
        scale_framerate_value(gst_value_get_fraction_range_max(in), &hi, t, multiply);
        g_value_init(out, GST_TYPE_FRACTION_RANGE);
        gst_value_set_fraction_range(out, &lo, &hi);
        g_value_unset(&lo);
        g_value_unset(&hi);
        return TRUE;
    }
    if (GST_VALUE_HOLDS_LIST(in)) {
        g_value_init(out, GST_TYPE_LIST);
        for (guint i = 0; i < gst_value_list_get_size(in); ++i) {
            GValue v = G_VALUE_INIT;
            if (scale_framerate_value(gst_value_list_get_value(in, i), &v, t, multiply))
                gst_value_list_append_and_take_value(out, &v);
        }
        return TRUE;
    }
    return FALSE;
}

static GstCaps* gst_cacti_dec_transform_caps(GstBaseTransform* trans, GstPadDirection direction,
                                             GstCaps* caps, GstCaps* filter)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    const gint t = dec_frames(self);
    // Sink caps give src caps at T times the rate; src caps give sink caps at 1/T.
    const gboolean multiply = direction == GST_PAD_SINK;
    GstCaps* result = gst_caps_new_empty();
    for (guint i = 0; i < gst_caps_get_size(caps); ++i) {
        GstStructure* s = gst_structure_copy(gst_caps_get_structure(caps, i));
        const GValue* rate = gst_structure_get_value(s, "framerate");
        if (rate) {
            GValue scaled = G_VALUE_INIT;
            if (scale_framerate_value(rate, &scaled, t, multiply))
                gst_structure_take_value(s, "framerate", &scaled);
        }
        // Either gray format on the other side, the same one first.
        const gchar* format = gst_structure_get_string(s, "format");
        GValue formats = G_VALUE_INIT, v = G_VALUE_INIT;
        g_value_init(&formats, GST_TYPE_LIST);
        const gchar* first = (format && g_str_equal(format, "GRAY16_LE")) ? "GRAY16_LE" : "GRAY8";
        const gchar* second = g_str_equal(first, "GRAY8") ? "GRAY16_LE" : "GRAY8";
        g_value_init(&v, G_TYPE_STRING);
        g_value_set_string(&v, first);
        gst_value_list_append_value(&formats, &v);
        g_value_set_string(&v, second);
        gst_value_list_append_value(&formats, &v);
        g_value_unset(&v);
        gst_structure_take_value(s, "format", &formats);
        gst_caps_append_structure_full(result, s, gst_caps_features_copy(gst_caps_get_features(caps, i)));
    }
    if (filter) {
        GstCaps* tmp = gst_caps_intersect_full(filter, result, GST_CAPS_INTERSECT_FIRST);
        gst_caps_unref(result);
        result = tmp;
    }
    GST_DEBUG_OBJECT(self, "%s %" GST_PTR_FORMAT " -> %" GST_PTR_FORMAT,
                     direction == GST_PAD_SINK ? "sink" : "src", caps, result);
    return result;
}

static cv::Ptr<cv::cacti::Solver> make_solver(gint id, gint iterations)
{
    GEnumClass* klass = G_ENUM_CLASS(g_type_class_ref(GST_TYPE_CACTI_SOLVER));
    GEnumValue* value = g_enum_get_value(klass, id);
    std::string name = value ? value->value_nick : "gaptv";
    g_type_class_unref(klass);
    cv::Ptr<cv::cacti::Solver> solver = cv::cacti::Solver::create(name);
    if (iterations > 0) {
        cv::cacti::StopCriteria stop = solver->getStopCriteria();
        stop.maxIterations = iterations;
        solver->setStopCriteria(stop);
    }
    return solver;
}

static gboolean gst_cacti_dec_start(GstBaseTransform* trans)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    GST_OBJECT_LOCK(self);
    gchar* location = g_strdup(self->location);
    GST_OBJECT_UNLOCK(self);
    delete self->fileMask;
    self->fileMask = NULL;
    if (location && *location) {
        if (!g_file_test(location, G_FILE_TEST_EXISTS)) {
            GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("Mask file \"%s\" does not exist.", location),
                              ("location=%s", location));
            g_free(location);
            return FALSE;
        }
        try {
            cv::FileStorage fs(location, cv::FileStorage::READ);
            const bool isCalibration = fs.isOpened() && !fs["cacti_calibration"].empty();
            fs.release();
            cv::cacti::Mask m = isCalibration ? cv::cacti::MaskCalibration::load(location).masks()
                                              : cv::cacti::Mask::load(location);
            if (m.empty())
                CV_Error(cv::Error::StsParseError, "the file holds no mask");
            self->fileMask = new cv::cacti::Mask(m);
            GST_INFO_OBJECT(self, "%s %s: %dx%d, T=%d", isCalibration ? "calibration" : "mask", location,
                            m.size().width, m.size().height, m.frames());
        } catch (const cv::Exception& e) {
            GST_ELEMENT_ERROR(self, RESOURCE, READ, ("Cannot read the mask file \"%s\".", location),
                              ("%s", e.what()));
            g_free(location);
            return FALSE;
        }
    }
    g_free(location);
    return TRUE;
}

static gboolean gst_cacti_dec_stop(GstBaseTransform* trans)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    clear_pending(self);
    delete self->fileMask;
    self->fileMask = NULL;
    delete self->mask;
    self->mask = NULL;
    delete self->solverImpl;
    self->solverImpl = NULL;
    return TRUE;
}

static gboolean gst_cacti_dec_set_caps(GstBaseTransform* trans, GstCaps* incaps, GstCaps* outcaps)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    if (!gst_video_info_from_caps(&self->inInfo, incaps) ||
        !gst_video_info_from_caps(&self->outInfo, outcaps))
        return FALSE;
    const cv::Size size(GST_VIDEO_INFO_WIDTH(&self->inInfo), GST_VIDEO_INFO_HEIGHT(&self->inInfo));
    if (GST_VIDEO_INFO_WIDTH(&self->outInfo) != size.width ||
        GST_VIDEO_INFO_HEIGHT(&self->outInfo) != size.height)
        return FALSE;
    cv::cacti::Mask m;
    if (self->fileMask) {
        if (self->fileMask->size() != size) {
            GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("The mask does not fit the video."),
                              ("the mask is %dx%d, the caps are %dx%d", self->fileMask->size().width,
                               self->fileMask->size().height, size.width, size.height));
            return FALSE;
        }
        m = *self->fileMask;
    } else {
        const int t = dec_frames(self);
        m = cv::cacti::Mask::shiftedNormalized(size, t, std::max(1, (int)std::lround(0.4 * t)), DEFAULT_SEED);
    }
    delete self->mask;
    self->mask = new cv::cacti::Mask(m);
    GST_OBJECT_LOCK(self);
    const gint solver = self->solver, iterations = self->iterations;
    GST_OBJECT_UNLOCK(self);
    try {
        delete self->solverImpl;
        self->solverImpl = new cv::Ptr<cv::cacti::Solver>(make_solver(solver, iterations));
    } catch (const cv::Exception& e) {
        GST_ELEMENT_ERROR(self, LIBRARY, SETTINGS, ("Cannot create the solver."), ("%s", e.what()));
        return FALSE;
    }
    return TRUE;
}

static gboolean reconstruct(GstCactiDec* self, GstBuffer* in)
{
    const int t = self->mask->frames();
    GstVideoFrame frame;
    if (!gst_video_frame_map(&frame, &self->inInfo, in, GST_MAP_READ)) {
        GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Cannot map the coded buffer."), (NULL));
        return FALSE;
    }
    const bool in16 = GST_VIDEO_INFO_FORMAT(&self->inInfo) == GST_VIDEO_FORMAT_GRAY16_LE;
    const cv::Mat raw(GST_VIDEO_FRAME_HEIGHT(&frame), GST_VIDEO_FRAME_WIDTH(&frame),
                      in16 ? CV_16UC1 : CV_8UC1, GST_VIDEO_FRAME_PLANE_DATA(&frame, 0),
                      GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0));
    // Work in 0..1 of the input's peak; the output is scaled to its own peak.
    cv::Mat coded;
    raw.convertTo(coded, CV_32F, 1.0 / (in16 ? 65535.0 : 255.0));
    gst_video_frame_unmap(&frame);

    std::vector<cv::Mat> frames;
    try {
        (*self->solverImpl)->reconstruct(coded, *self->mask, frames);
    } catch (const cv::Exception& e) {
        GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("Reconstruction failed."), ("%s", e.what()));
        return FALSE;
    }
    const bool out16 = GST_VIDEO_INFO_FORMAT(&self->outInfo) == GST_VIDEO_FORMAT_GRAY16_LE;
    const double outPeak = out16 ? 65535.0 : 255.0;

    const GstClockTime pts = GST_BUFFER_PTS(in), duration = GST_BUFFER_DURATION(in);
    const guint64 offset = GST_BUFFER_OFFSET(in);
    for (int k = 0; k < t; ++k) {
        GstBuffer* out = gst_buffer_new_allocate(NULL, GST_VIDEO_INFO_SIZE(&self->outInfo), NULL);
        GstVideoFrame of;
        if (!gst_video_frame_map(&of, &self->outInfo, out, GST_MAP_WRITE)) {
            gst_buffer_unref(out);
            GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Cannot map an output buffer."), (NULL));
            return FALSE;
        }
        cv::Mat dst(GST_VIDEO_FRAME_HEIGHT(&of), GST_VIDEO_FRAME_WIDTH(&of), out16 ? CV_16UC1 : CV_8UC1,
                    GST_VIDEO_FRAME_PLANE_DATA(&of, 0), GST_VIDEO_FRAME_PLANE_STRIDE(&of, 0));
        // convertTo rounds and saturates.
        frames[k].convertTo(dst, dst.type(), outPeak);
        gst_video_frame_unmap(&of);

        if (GST_CLOCK_TIME_IS_VALID(pts) && GST_CLOCK_TIME_IS_VALID(duration)) {
            const GstClockTime start = pts + gst_util_uint64_scale_int(duration, k, t);
            const GstClockTime end = pts + gst_util_uint64_scale_int(duration, k + 1, t);
            GST_BUFFER_PTS(out) = start;
            GST_BUFFER_DURATION(out) = end - start;
        } else {
            GST_BUFFER_PTS(out) = pts;
            GST_BUFFER_DURATION(out) = GST_CLOCK_TIME_NONE;
        }
        GST_BUFFER_DTS(out) = GST_CLOCK_TIME_NONE;
        if (offset != GST_BUFFER_OFFSET_NONE) {
            GST_BUFFER_OFFSET(out) = offset * t + k;
            GST_BUFFER_OFFSET_END(out) = offset * t + k + 1;
        }
        if (k == 0 && GST_BUFFER_FLAG_IS_SET(in, GST_BUFFER_FLAG_DISCONT))
            GST_BUFFER_FLAG_SET(out, GST_BUFFER_FLAG_DISCONT);
        self->pending->push_back(out);
    }
    return TRUE;
}

// The default submit_input_buffer keeps BaseTransform's QoS and queues the coded buffer; this
// reconstructs it on the first call and then hands out its T frames one per call.
static GstFlowReturn gst_cacti_dec_generate_output(GstBaseTransform* trans, GstBuffer** outbuf)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    *outbuf = NULL;
    if (self->pending->empty() && trans->queued_buf) {
        GstBuffer* in = trans->queued_buf;
        trans->queued_buf = NULL;
        if (!self->mask || !self->solverImpl) {
            gst_buffer_unref(in);
            return GST_FLOW_NOT_NEGOTIATED;
        }
        const gboolean ok = reconstruct(self, in);
        gst_buffer_unref(in);
        if (!ok)
            return GST_FLOW_ERROR;
    }
    if (!self->pending->empty()) {
        *outbuf = self->pending->front();
        self->pending->pop_front();
    }
    return GST_FLOW_OK;
}

static gboolean gst_cacti_dec_sink_event(GstBaseTransform* trans, GstEvent* event)
{
    if (GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_STOP)
        clear_pending(GST_CACTI_DEC(trans));
    return GST_BASE_TRANSFORM_CLASS(parent_class)->sink_event(trans, event);
}

static void gst_cacti_dec_set_property(GObject* object, guint prop_id, const GValue* value, GParamSpec* pspec)
{
    GstCactiDec* self = GST_CACTI_DEC(object);
    GST_OBJECT_LOCK(self);
    switch (prop_id) {
    case PROP_LOCATION:
        g_free(self->location);
        self->location = g_value_dup_string(value);
        break;
    case PROP_FRAMES_PER_EXPOSURE:
        self->frames = g_value_get_int(value);
        break;
    case PROP_SOLVER:
        self->solver = g_value_get_enum(value);
        break;
    case PROP_ITERATIONS:
        self->iterations = g_value_get_int(value);
        break;
    default:
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
        break;
    }
    GST_OBJECT_UNLOCK(self);
}

static void gst_cacti_dec_get_property(GObject* object, guint prop_id, GValue* value, GParamSpec* pspec)
{
    GstCactiDec* self = GST_CACTI_DEC(object);
    GST_OBJECT_LOCK(self);
    switch (prop_id) {
    case PROP_LOCATION:
        g_value_set_string(value, self->location);
        break;
    case PROP_FRAMES_PER_EXPOSURE:
        g_value_set_int(value, self->frames);
        break;
    case PROP_SOLVER:
        g_value_set_enum(value, self->solver);
        break;
    case PROP_ITERATIONS:
        g_value_set_int(value, self->iterations);
        break;
    default:
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
        break;
    }
    GST_OBJECT_UNLOCK(self);
}

static void gst_cacti_dec_finalize(GObject* object)
{
    GstCactiDec* self = GST_CACTI_DEC(object);
    clear_pending(self);
    delete self->pending;
    delete self->fileMask;
    delete self->mask;
    delete self->solverImpl;
    g_free(self->location);
    G_OBJECT_CLASS(parent_class)->finalize(object);
}

static void gst_cacti_dec_class_init(GstCactiDecClass* klass)
{
    GObjectClass* gobject_class = G_OBJECT_CLASS(klass);
    GstElementClass* element_class = GST_ELEMENT_CLASS(klass);
    GstBaseTransformClass* trans_class = GST_BASE_TRANSFORM_CLASS(klass);

    GST_DEBUG_CATEGORY_INIT(gst_cacti_dec_debug, "cactidec", 0, "cacti decoder");

    gobject_class->set_property = gst_cacti_dec_set_property;
    gobject_class->get_property = gst_cacti_dec_get_property;
    gobject_class->finalize = gst_cacti_dec_finalize;

    const GParamFlags flags =
        (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);
    g_object_class_install_property(
        gobject_class, PROP_LOCATION,
        g_param_spec_string("location", "Location",
                            "Mask file (cv::cacti::Mask) or mask calibration (cv::cacti::MaskCalibration); "
                            "empty: the built-in Shifted-Normalized design",
                            NULL, flags));
    g_object_class_install_property(
        gobject_class, PROP_FRAMES_PER_EXPOSURE,
        g_param_spec_int("frames-per-exposure", "Frames per exposure",
                         "T, sub-frames per coded frame, when no mask file gives it", 1, 1024, DEFAULT_FRAMES,
                         flags));
    g_object_class_install_property(gobject_class, PROP_SOLVER,
                                    g_param_spec_enum("solver", "Solver", "Reconstruction algorithm",
                                                      GST_TYPE_CACTI_SOLVER, DEFAULT_SOLVER, flags));
    g_object_class_install_property(
        gobject_class, PROP_ITERATIONS,
        g_param_spec_int("iterations", "Iterations",
                         "Iteration limit of an iterative solver; 0 keeps the solver's default", 0, G_MAXINT,
                         DEFAULT_ITERATIONS, flags));

    gst_element_class_set_static_metadata(element_class, "Cacti decoder", "Filter/Video",
                                          "Reconstructs T high-speed frames from each coded frame of a "
                                          "coded-aperture compressive temporal imaging camera",
                                          "the cacti authors");
    gst_element_class_add_static_pad_template(element_class, &sink_template);
    gst_element_class_add_static_pad_template(element_class, &src_template);

    trans_class->passthrough_on_same_caps = FALSE;
    trans_class->transform_caps = GST_DEBUG_FUNCPTR(gst_cacti_dec_transform_caps);
    trans_class->set_caps = GST_DEBUG_FUNCPTR(gst_cacti_dec_set_caps);
    trans_class->start = GST_DEBUG_FUNCPTR(gst_cacti_dec_start);
    trans_class->stop = GST_DEBUG_FUNCPTR(gst_cacti_dec_stop);
    trans_class->generate_output = GST_DEBUG_FUNCPTR(gst_cacti_dec_generate_output);
    trans_class->sink_event = GST_DEBUG_FUNCPTR(gst_cacti_dec_sink_event);

    gst_type_mark_as_plugin_api(GST_TYPE_CACTI_SOLVER, (GstPluginAPIFlags)0);
}

static void gst_cacti_dec_init(GstCactiDec* self)
{
    self->location = NULL;
    self->frames = DEFAULT_FRAMES;
    self->solver = DEFAULT_SOLVER;
    self->iterations = DEFAULT_ITERATIONS;
    self->fileMask = NULL;
    self->mask = NULL;
    self->solverImpl = NULL;
    self->pending = new std::deque<GstBuffer*>();
    gst_video_info_init(&self->inInfo);
    gst_video_info_init(&self->outInfo);
}
