// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

/**
 * SECTION:element-cactidec
 * @title: cactidec
 * @see_also: cactienc
 *
 * Reconstructs T high-speed frames from each coded frame of a coded-aperture compressive
 * temporal imaging camera: one coded buffer in, T buffers out, at T times the frame rate.
 *
 * The mask is read from #GstCactiDec:location, a mask file (cv::cacti::Mask::save) or a mask
 * calibration (cv::cacti::MaskCalibration::save); T then comes from the file. Without a file the
 * built-in design is used: cv::cacti::MaskDesign's default design on a sensor of the caps' size,
 * Shifted-Normalized with T = #GstCactiDec:frames-per-exposure, P = MaskDesign::defaultOpen(T) open
 * sub-frames per pixel and seed MaskDesign::DEFAULT_SEED, the same design #cactienc uses without a
 * file.
 *
 * The full scale of a coded frame (255, 65535, or 2^#GstCactiDec:input-bit-depth - 1) stands for
 * the most open pixel's mask sum, max over pixels of sum_t M_t, times the full scale of a
 * sub-frame: a scene at its peak seen through that pixel just reaches it.
 *
 * Sub-frame k of a coded buffer with timestamp p, duration D and offset o gets offset o·T + k.
 * Where the output rate n/d is known, o is set, and D is unset or that of T frames at the rate, it
 * gets the timestamp of frame o·T + k at that rate counted from p,
 * p + t(o·T + k) - t(o·T) with t(m) = gst_util_uint64_scale(m, d·GST_SECOND, n): the original
 * timestamps of a fixed-rate source coded by #cactienc. Otherwise, with D set, p + D·k/T. Either
 * way the durations make the output contiguous. With neither, only sub-frame 0 has a timestamp
 * (p). Metadata without tags is copied to every sub-frame, as GstBaseTransform does.
 *
 * The sub-frames go into buffers from the pool downstream proposes, or else from a video buffer
 * pool of the element's own, one at a time as they are pushed.
 *
 * #GstCactiDec:lambda sets the solver parameter that cv::cacti::Solver::getWeightKey() names; for
 * a solver without a single weight any value but -1 fails with a LIBRARY SETTINGS error.
 *
 * The READY properties (#GstCactiDec:location, #GstCactiDec:frames-per-exposure,
 * #GstCactiDec:input-bit-depth, #GstCactiDec:n-threads) are read at start and hold until the next
 * READY, also through a renegotiation.
 *
 * A state change to READY and a FLUSH_START stop the solve in flight at its next iteration; the
 * cut-short coded frame gives no sub-frames.
 *
 * With QoS (on by default) a coded frame that is already late is dropped whole, all T sub-frames;
 * a GAP event covers its interval and the next sub-frame is marked DISCONT. The element reports
 * its slowest reconstruction so far (or #GstCactiDec:time-budget before the first) in the latency
 * query, and posts a LATENCY message when that grows. Before a synchronised sink, put a `queue`
 * after the element: the sink holds each sub-frame until its time, and without a thread between
 * them the next solve would start only when the last sub-frame is shown. With #GstCactiDec:post-messages it posts a
 * "cactidec-stats" element message every #GstCactiDec:stats-interval coded frames and on every
 * drop, with the fields processed, dropped (guint64), processing-time, mean-processing-time,
 * latency (GstClockTime), iterations (gint) and residual (gdouble, ||y - Φx|| / ||y||, or -1
 * when no iteration has run).
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball num-buffers=300 ! video/x-raw,format=GRAY8,width=320,height=240,framerate=300/1 !
 *     cactienc frames-per-exposure=10 ! cactidec frames-per-exposure=10 solver=gaptv ! queue ! videoconvert ! autovideosink
 * ]| A round trip: the optics in software, then the reconstruction, 30 coded frames/s into 300 frames/s.
 * |[
 * gst-launch-1.0 filesrc location=coded.raw ! rawvideoparse format=gray16-le width=640 height=480 framerate=74/1 !
 *     cactidec location=calibration.yml input-bit-depth=12 solver=cls time-budget=0.01 ! queue ! videoconvert ! autovideosink
 * ]| Coded 12-bit frames decoded with a calibrated mask, each within 10 ms.
 */

#include "gstcactidec.h"

#include <algorithm>
#include <deque>
#include <string>
#include <vector>

#include <opencv2/cacti.hpp>
#include <opencv2/core/utility.hpp>

#include "gstcacticapturemeta.h"
#include "gstcacticaps.h"
#include "gstcactimask.h"
#include "gstcactipool.h"

GST_DEBUG_CATEGORY_STATIC(gst_cacti_dec_debug);
#define GST_CAT_DEFAULT gst_cacti_dec_debug

#define DEFAULT_FRAMES 10
// The solver property's default, by the name cv::cacti::Solver::create knows it.
#define DEFAULT_SOLVER_NAME "gaptv"
#define DEFAULT_ITERATIONS 0
#define DEFAULT_LAMBDA -1.0
#define DEFAULT_TIME_BUDGET 0.0
#define DEFAULT_N_THREADS -1
#define DEFAULT_INPUT_BIT_DEPTH 0
#define DEFAULT_POST_MESSAGES FALSE
#define DEFAULT_STATS_INTERVAL 1
// The stats' residual when no iteration has run: a residual is never negative.
#define NO_RESIDUAL -1.0

enum {
    PROP_0,
    PROP_LOCATION,
    PROP_FRAMES_PER_EXPOSURE,
    PROP_SOLVER,
    PROP_ITERATIONS,
    PROP_LAMBDA,
    PROP_PARAMETERS,
    PROP_TIME_BUDGET,
    PROP_N_THREADS,
    PROP_INPUT_BIT_DEPTH,
    PROP_POST_MESSAGES,
    PROP_STATS_INTERVAL
};

// The setSolverParameters() key of @p solver's regulariser weight; empty where it has none.
static std::string weight_key(const std::string& solver)
{
    return cv::cacti::Solver::create(solver)->getWeightKey();
}

/* The solvers cv::cacti::Solver::create knows, in the order of Solver::names(): value i is the i-th
   name, which is also its nick; the value's name gives the key that lambda sets. Made once, when
   the type is registered: GLib keeps the values for the life of the process. */
static GType gst_cacti_solver_get_type(void)
{
    static gsize type = 0;
    if (g_once_init_enter(&type)) {
        const std::vector<cv::String> names = cv::cacti::Solver::names();
        GEnumValue* values = g_new0(GEnumValue, names.size() + 1);
        for (size_t i = 0; i < names.size(); ++i) {
            const std::string key = weight_key(names[i]);
            values[i].value = (gint)i;
            values[i].value_nick = g_strdup(names[i].c_str());
            const char* name = names[i].c_str();
            values[i].value_name = key.empty() ? g_strdup_printf("%s: no single regulariser weight", name)
                                               : g_strdup_printf("%s: regulariser weight %s", name, key.c_str());
        }
        g_once_init_leave(&type, g_enum_register_static("GstCactiSolver", values));
    }
    return (GType)type;
}
#define GST_TYPE_CACTI_SOLVER (gst_cacti_solver_get_type())

// The enum value of DEFAULT_SOLVER_NAME, or the first solver where the library has no such one.
static gint default_solver;

// When a sub-frame of the last solve is due and where it is in the stream.
struct SubFrame
{
    int index;  // in the solve's frames
    GstClockTime pts;
    GstClockTime duration;
    guint64 offset;  // GST_BUFFER_OFFSET_NONE where the coded buffer had none
    gboolean discont;
};

struct _GstCactiDec
{
    GstBaseTransform parent;

    // properties, under the object lock
    gchar* location;
    gint frames;
    gint solver;
    gint iterations;
    gdouble lambda;
    gchar* parameters;
    gdouble time_budget;
    gint n_threads;
    gint input_bit_depth;
    gboolean post_messages;
    guint stats_interval;
    gboolean solver_changed;  // a solver property changed: rebuild before the next coded frame
    gboolean started;         // between start() and stop(): the READY properties as of start() hold
    gint started_frames;      // frames-per-exposure as of start()
    gint started_bit_depth;   // input-bit-depth as of start()

    // streaming state, under the stream lock
    gboolean mask_error_posted;  // the mask-size error of this negotiation is on the bus already
    cv::cacti::Mask* file_mask;  // the mask of location, loaded in start(); NULL without a file
    cv::cacti::Mask* mask;       // the mask in use, of the negotiated size
    cv::cacti::Mask* reversed;   // mask->reversed(), made on the first back sweep; NULL until then
    gint explicit_bit_depth;     // input-bit-depth as of the caps; 0: the capture meta's, or the format's
    double coded_scale;          // mask->codedFullScale()
    double input_full_scale;     // the coded value that stands for coded_scale: 2^input-bit-depth - 1
    cv::Ptr<cv::cacti::Solver>* solver_impl;
    GstVideoInfo in_info;
    GstVideoInfo out_info;
    /* The coded frame in sub-frame units and the last solve's frames, kept from one coded frame to
       the next so that their memory is reused: at 1080p a fresh set of frames is 83 MB. */
    cv::Mat* coded;
    std::vector<cv::Mat>* solved;
    /* The sub-frames of the last solve still to hand out, each converted into a buffer from the
       pool when it is its turn, so that the element holds one output buffer at a time whatever T
       and however few buffers downstream's pool has. */
    std::deque<SubFrame>* pending;
    GstBuffer* pending_in;      // the coded buffer they come from: its metadata goes onto each
    gint64 solve_began;         // g_get_monotonic_time() when the solve of pending_in began
    gint solve_iterations;      // its report, accounted for when its first sub-frame is out
    gdouble solve_residual;
    gboolean discont;  // the next sub-frame follows a dropped coded frame
    /* Set (atomically) by a state change to READY and by FLUSH_START, from another thread than the
       streaming one: the solver's iteration callback reads it, so that these do not wait for a
       whole solve. */
    gint cancel;

    // statistics, under the object lock (the latency query reads them from another thread)
    guint64 processed;
    guint64 dropped;
    GstClockTime last_time;
    GstClockTime total_time;
    GstClockTime latency;  // what the latency query adds: the slowest reconstruction so far
    gint last_iterations;
    gdouble last_residual;
};

#define gst_cacti_dec_parent_class parent_class
G_DEFINE_TYPE(GstCactiDec, gst_cacti_dec, GST_TYPE_BASE_TRANSFORM);

static GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_CACTI_CAPS));
static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_CACTI_CAPS));

// READY-only properties count as of start(), so that a change while PLAYING waits for the next READY
// even when the stream renegotiates; before start() a caps query sees the property as it is.
static gint dec_frames(GstCactiDec* self)
{
    if (self->file_mask)
        return self->file_mask->frames();
    GST_OBJECT_LOCK(self);
    const gint t = self->started ? self->started_frames : self->frames;
    GST_OBJECT_UNLOCK(self);
    return t;
}

static gint dec_bit_depth(GstCactiDec* self)
{
    GST_OBJECT_LOCK(self);
    const gint depth = self->started ? self->started_bit_depth : self->input_bit_depth;
    GST_OBJECT_UNLOCK(self);
    return depth;
}

static void clear_pending(GstCactiDec* self)
{
    self->pending->clear();
    gst_clear_buffer(&self->pending_in);
}

static GstCaps* gst_cacti_dec_transform_caps(GstBaseTransform* trans, GstPadDirection direction,
                                             GstCaps* caps, GstCaps* filter)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    // Sink caps give src caps at T times the rate; src caps give sink caps at 1/T.
    GstCaps* result = gst_cacti_scale_caps(caps, filter, dec_frames(self), direction == GST_PAD_SINK);
    GST_DEBUG_OBJECT(self, "%s %" GST_PTR_FORMAT " -> %" GST_PTR_FORMAT,
                     direction == GST_PAD_SINK ? "sink" : "src", caps, result);
    return result;
}

// The solver the properties describe; posts a LIBRARY SETTINGS error and returns FALSE if they are wrong.
static gboolean build_solver(GstCactiDec* self)
{
    GST_OBJECT_LOCK(self);
    const gint id = self->solver, iterations = self->iterations;
    const double lambda = self->lambda, budget = self->time_budget;
    const std::string parameters = self->parameters ? self->parameters : "";
    self->solver_changed = FALSE;
    GST_OBJECT_UNLOCK(self);

    GEnumClass* klass = G_ENUM_CLASS(g_type_class_ref(GST_TYPE_CACTI_SOLVER));
    GEnumValue* value = g_enum_get_value(klass, id);
    const std::string name = value ? value->value_nick : DEFAULT_SOLVER_NAME;
    g_type_class_unref(klass);
    try {
        // -1 is the property's "keep the default"; any other negative weight is a mistake, not that.
        if (lambda < 0 && lambda != -1.0)
            CV_Error_(cv::Error::StsOutOfRange,
                      ("lambda=%g is negative; use -1 for the solver's default or a weight >= 0", lambda));
        cv::Ptr<cv::cacti::Solver> solver = cv::cacti::Solver::create(name);
        if (lambda >= 0) {
            const cv::String key = solver->getWeightKey();
            if (key.empty())
                CV_Error_(cv::Error::StsBadArg, ("lambda does not apply to %s, which has no single regulariser "
                                                 "weight; leave lambda at -1",
                                                 name.c_str()));
            cv::cacti::setSolverParameters(*solver, cv::format("%s=%.17g", key.c_str(), lambda));
        }
        if (!parameters.empty())
            cv::cacti::setSolverParameters(*solver, parameters);
        // Refused here, before any buffer, rather than on the first coded frame.
        const cv::String missing = solver->getMissingKey();
        if (!missing.empty())
            CV_Error_(cv::Error::StsBadArg, ("%s needs %s: give it in parameters, e.g. parameters=%s=FILE",
                                             name.c_str(), missing.c_str(), missing.c_str()));
        cv::cacti::StopCriteria stop = solver->getStopCriteria();
        if (iterations > 0)
            stop.maxIterations = iterations;
        if (budget > 0)
            stop.timeBudget = budget;
        solver->setStopCriteria(stop);
        solver->setIterationCallback(
            [self](const cv::cacti::IterationInfo&) { return !g_atomic_int_get(&self->cancel); });
        delete self->solver_impl;
        self->solver_impl = new cv::Ptr<cv::cacti::Solver>(solver);
        GST_INFO_OBJECT(self, "solver %s, %d iterations at most, time budget %g s", name.c_str(),
                        stop.maxIterations, stop.timeBudget);
    } catch (const cv::Exception& e) {
        GST_ELEMENT_ERROR(self, LIBRARY, SETTINGS, ("Cannot set up the %s solver.", name.c_str()),
                          ("%s", e.err.c_str()));
        return FALSE;
    }
    return TRUE;
}

static gboolean gst_cacti_dec_start(GstBaseTransform* trans)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    GST_OBJECT_LOCK(self);
    gchar* location = g_strdup(self->location);
    const gint threads = self->n_threads;
    self->started_frames = self->frames;
    self->started_bit_depth = self->input_bit_depth;
    self->processed = self->dropped = 0;
    self->last_time = self->total_time = self->latency = 0;
    self->last_iterations = 0;
    self->last_residual = NO_RESIDUAL;
    GST_OBJECT_UNLOCK(self);
    self->discont = FALSE;
    self->mask_error_posted = FALSE;
    g_atomic_int_set(&self->cancel, 0);
    // OpenCV has one thread pool per process: this sets it for every user of OpenCV in the process.
    if (threads >= 0)
        cv::setNumThreads(threads);
    delete self->file_mask;
    self->file_mask = NULL;
    if (location && *location) {
        cv::cacti::Mask m;
        const gboolean ok = gst_cacti_read_mask_file(GST_ELEMENT(self), location, m);
        g_free(location);
        if (!ok)
            return FALSE;
        self->file_mask = new cv::cacti::Mask(m);
    } else {
        g_free(location);
    }
    if (!build_solver(self))
        return FALSE;
    GST_OBJECT_LOCK(self);
    self->started = TRUE;
    GST_OBJECT_UNLOCK(self);
    return TRUE;
}

static gboolean gst_cacti_dec_stop(GstBaseTransform* trans)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    GST_OBJECT_LOCK(self);
    self->started = FALSE;
    GST_OBJECT_UNLOCK(self);
    clear_pending(self);
    delete self->file_mask;
    self->file_mask = NULL;
    delete self->mask;
    self->mask = NULL;
    delete self->reversed;
    self->reversed = NULL;
    delete self->solver_impl;
    self->solver_impl = NULL;
    self->solved->clear();
    self->coded->release();
    return TRUE;
}

static gboolean gst_cacti_dec_set_caps(GstBaseTransform* trans, GstCaps* incaps, GstCaps* outcaps)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    if (!gst_video_info_from_caps(&self->in_info, incaps) || !gst_video_info_from_caps(&self->out_info, outcaps))
        return FALSE;
    const cv::Size size(GST_VIDEO_INFO_WIDTH(&self->in_info), GST_VIDEO_INFO_HEIGHT(&self->in_info));
    if (GST_VIDEO_INFO_WIDTH(&self->out_info) != size.width || GST_VIDEO_INFO_HEIGHT(&self->out_info) != size.height)
        return FALSE;
    const gint depth = dec_bit_depth(self);
    if (depth > 8 && GST_VIDEO_INFO_FORMAT(&self->in_info) == GST_VIDEO_FORMAT_GRAY8) {
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("input-bit-depth=%d does not fit GRAY8 input.", depth),
                          ("GRAY8 holds at most 8 bits; use GRAY16_LE or input-bit-depth 0..8"));
        return FALSE;
    }
    cv::cacti::Mask m;
    if (!gst_cacti_mask_for_size(GST_ELEMENT(self), self->file_mask, size, dec_frames(self), m,
                                 &self->mask_error_posted))
        return FALSE;
    delete self->mask;
    self->mask = new cv::cacti::Mask(m);
    delete self->reversed;
    self->reversed = NULL;
    self->explicit_bit_depth = depth;
    self->coded_scale = m.codedFullScale();
    self->input_full_scale = depth > 0 ? (double)((1u << depth) - 1) : gst_cacti_format_full_scale(&self->in_info);
    clear_pending(self);
    return TRUE;
}

// Copies the metadata that GstBaseTransform copies by default: that without tags.
static gboolean copy_untagged_meta(GstBuffer* in, GstMeta** meta, gpointer user_data)
{
    GstBuffer* out = GST_BUFFER(user_data);
    const GstMetaInfo* info = (*meta)->info;
    const gchar* const* tags = gst_meta_api_type_get_tags(info->api);
    if ((!tags || !tags[0]) && info->transform_func) {
        GstMetaTransformCopy copy = {FALSE, 0, (gsize)-1};
        info->transform_func(out, *meta, in, _gst_meta_transform_copy, &copy);
    }
    return TRUE;
}

static void post_stats(GstCactiDec* self)
{
    GST_OBJECT_LOCK(self);
    const gboolean post = self->post_messages;
    GstStructure* s = gst_structure_new(
        "cactidec-stats", "processed", G_TYPE_UINT64, self->processed, "dropped", G_TYPE_UINT64, self->dropped,
        "processing-time", G_TYPE_UINT64, (guint64)self->last_time, "mean-processing-time", G_TYPE_UINT64,
        (guint64)(self->processed ? self->total_time / self->processed : 0), "latency", G_TYPE_UINT64,
        (guint64)self->latency, "iterations", G_TYPE_INT, self->last_iterations, "residual", G_TYPE_DOUBLE,
        self->last_residual, NULL);
    GST_OBJECT_UNLOCK(self);
    if (post)
        gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), s));
    else
        gst_structure_free(s);
}

// When frame @p n of a stream at @p rate_n / @p rate_d starts, as videotestsrc and the like stamp it.
static GstClockTime frame_time(guint64 n, gint rate_n, gint rate_d)
{
    return gst_util_uint64_scale(n, GST_SECOND * (guint64)rate_d, (guint64)rate_n);
}

/* Solves @p in into self->solved and queues its sub-frames with their timestamps; keeps @p in (a
   reference) for its metadata. */
static gboolean reconstruct(GstCactiDec* self, GstBuffer* in)
{
    // The latency covers all the element adds between a coded frame in and its first sub-frame out:
    // the conversions and copies around the solve too.
    const gint64 began = g_get_monotonic_time();
    const int t = self->mask->frames();
    const cv::cacti::Mask* mask = self->mask;
    double input_full_scale = self->input_full_scale;
    // What the camera knows about this exposure: how the stage swept, and the sensor's bit depth.
    if (const GstCactiCaptureMeta* capture = gst_buffer_get_cacti_capture_meta(in)) {
        if (capture->frames != 0 && (int)capture->frames != t) {
            GST_ELEMENT_ERROR(self, STREAM, FORMAT, ("The camera's stage sweeps %u positions, the mask has %d.",
                                                     capture->frames, t),
                              ("set frames-per-exposure on the source to the mask's T (%d)", t));
            return FALSE;
        }
        if (capture->direction == GST_CACTI_SWEEP_REVERSE) {
            if (!self->reversed)
                self->reversed = new cv::cacti::Mask(self->mask->reversed());
            mask = self->reversed;
        }
        if (self->explicit_bit_depth == 0 && capture->bit_depth > 0 &&
            capture->bit_depth < (GST_VIDEO_INFO_FORMAT(&self->in_info) == GST_VIDEO_FORMAT_GRAY8 ? 8u : 16u))
            input_full_scale = (double)((1u << capture->bit_depth) - 1);
    }
    GstVideoFrame frame;
    if (!gst_cacti_map_gray_frame(GST_ELEMENT(self), &self->in_info, in, "coded", &frame))
        return FALSE;
    // In units of a sub-frame's full scale, so the frames come out in 0..1.
    gst_cacti_frame_mat(&frame).convertTo(*self->coded, CV_32F, self->coded_scale / input_full_scale);
    gst_video_frame_unmap(&frame);

    cv::cacti::SolveReport report;
    try {
        // A back sweep's masks reversed give its frames in time order.
        (*self->solver_impl)->reconstruct(*self->coded, *mask, *self->solved);
        report = (*self->solver_impl)->getLastReport();
    } catch (const cv::Exception& e) {
        GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("Reconstruction failed."), ("%s", e.err.c_str()));
        return FALSE;
    }
    // Cut short for a flush or a stop: the estimate so far is nobody's to see.
    if (g_atomic_int_get(&self->cancel)) {
        GST_DEBUG_OBJECT(self, "solve interrupted after %d iterations", report.iterations);
        return FALSE;
    }
    const GstClockTime pts = GST_BUFFER_PTS(in), duration = GST_BUFFER_DURATION(in);
    const guint64 offset = GST_BUFFER_OFFSET(in);
    const gboolean discont = self->discont || GST_BUFFER_FLAG_IS_SET(in, GST_BUFFER_FLAG_DISCONT);
    self->discont = FALSE;
    /* A source at a fixed rate stamps frame n at base + n·d/n_rate, truncated, and cactienc gives the
       coded frame the PTS of its first frame, offset n/T and the duration to its last frame's end.
       p + D·k/T truncates a second time and lands up to 1 ns early, so where the rate and offset
       are known, and the duration (if any) is that of T frames at the rate, sub-frame k is frame
       o·T + k at the rate, counted from p: exactly the original. */
    const gint rate_n = GST_VIDEO_INFO_FPS_N(&self->out_info), rate_d = GST_VIDEO_INFO_FPS_D(&self->out_info);
    gboolean by_rate = FALSE;
    guint64 first = 0;
    if (GST_CLOCK_TIME_IS_VALID(pts) && offset != GST_BUFFER_OFFSET_NONE && rate_n > 0 && rate_d > 0 &&
        offset <= G_MAXUINT64 / (guint64)t - 1) {
        first = offset * (guint64)t;
        const GstClockTime span = frame_time(first + t, rate_n, rate_d) - frame_time(first, rate_n, rate_d);
        by_rate = !GST_CLOCK_TIME_IS_VALID(duration) || duration == span;
    }
    for (int k = 0; k < t; ++k) {
        SubFrame s = {k, GST_CLOCK_TIME_NONE, GST_CLOCK_TIME_NONE, GST_BUFFER_OFFSET_NONE, k == 0 && discont};
        if (by_rate) {
            const GstClockTime base = frame_time(first, rate_n, rate_d);
            const GstClockTime start = frame_time(first + k, rate_n, rate_d);
            s.pts = pts + (start - base);
            s.duration = frame_time(first + k + 1, rate_n, rate_d) - start;
        } else if (GST_CLOCK_TIME_IS_VALID(pts) && GST_CLOCK_TIME_IS_VALID(duration)) {
            const GstClockTime start = pts + gst_util_uint64_scale_int(duration, k, t);
            const GstClockTime end = pts + gst_util_uint64_scale_int(duration, k + 1, t);
            s.pts = start;
            s.duration = end - start;
        } else if (k == 0) {
            s.pts = pts;
        }
        if (offset != GST_BUFFER_OFFSET_NONE)
            s.offset = offset * t + k;
        self->pending->push_back(s);
    }
    gst_buffer_replace(&self->pending_in, in);
    self->solve_began = began;
    self->solve_iterations = report.iterations;
    self->solve_residual = report.iterations > 0 ? report.residual : NO_RESIDUAL;
    return TRUE;
}

// The statistics of the coded frame whose first sub-frame just went into its buffer.
static void account_solve(GstCactiDec* self)
{
    const GstClockTime took = (GstClockTime)(g_get_monotonic_time() - self->solve_began) * GST_USECOND;
    GST_OBJECT_LOCK(self);
    self->processed++;
    self->last_time = took;
    self->total_time += took;
    self->last_iterations = self->solve_iterations;
    self->last_residual = self->solve_residual;
    const GstClockTime budget = self->time_budget > 0 ? (GstClockTime)(self->time_budget * GST_SECOND) : 0;
    const GstClockTime old_latency = self->latency;
    // The budget bounds the solve, not the set-up and the copies around it: the slowest so far counts.
    self->latency = std::max(self->latency, std::max(took, budget));
    const gboolean due = self->stats_interval > 0 && self->processed % self->stats_interval == 0;
    // Ask the pipeline to query the latency again when it grew by more than a tenth.
    const gboolean grew = self->latency > old_latency + old_latency / 10;
    GST_OBJECT_UNLOCK(self);
    if (grew)
        gst_element_post_message(GST_ELEMENT(self), gst_message_new_latency(GST_OBJECT(self)));
    if (due)
        post_stats(self);
}

// Sub-frame @p s of the last solve, in a buffer from the output pool.
static GstFlowReturn hand_out(GstCactiDec* self, const SubFrame& s, GstBuffer** outbuf)
{
    GstBuffer* out = NULL;
    GstVideoFrame of;
    const GstFlowReturn ret =
        gst_cacti_acquire_output(GST_BASE_TRANSFORM(self), &self->out_info, "sub-frame", &out, &of);
    if (ret != GST_FLOW_OK)
        return ret;
    cv::Mat dst = gst_cacti_frame_mat(&of);
    // convertTo rounds and saturates, into the buffer's memory: dst has the size and type it asks for.
    (*self->solved)[s.index].convertTo(dst, dst.type(), gst_cacti_format_full_scale(&self->out_info));
    gst_video_frame_unmap(&of);
    GST_BUFFER_PTS(out) = s.pts;
    GST_BUFFER_DTS(out) = GST_CLOCK_TIME_NONE;
    GST_BUFFER_DURATION(out) = s.duration;
    GST_BUFFER_OFFSET(out) = s.offset;
    GST_BUFFER_OFFSET_END(out) = s.offset != GST_BUFFER_OFFSET_NONE ? s.offset + 1 : GST_BUFFER_OFFSET_NONE;
    if (s.discont)
        GST_BUFFER_FLAG_SET(out, GST_BUFFER_FLAG_DISCONT);
    gst_buffer_foreach_meta(self->pending_in, copy_untagged_meta, out);
    *outbuf = out;
    return GST_FLOW_OK;
}

/* GstBaseTransform's own submit_input_buffer does the QoS: a coded frame whose running time is
   already past the earliest time downstream wants is dropped before anything is computed. */
static GstFlowReturn gst_cacti_dec_submit_input_buffer(GstBaseTransform* trans, gboolean is_discont, GstBuffer* in)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    const GstClockTime pts = GST_BUFFER_PTS(in), duration = GST_BUFFER_DURATION(in);
    const GstFlowReturn ret = GST_BASE_TRANSFORM_CLASS(parent_class)->submit_input_buffer(trans, is_discont, in);
    if (ret != GST_BASE_TRANSFORM_FLOW_DROPPED)
        return ret;
    GST_OBJECT_LOCK(self);
    self->dropped++;
    GST_OBJECT_UNLOCK(self);
    GST_DEBUG_OBJECT(self, "dropped the late coded frame at %" GST_TIME_FORMAT, GST_TIME_ARGS(pts));
    // Downstream learns that nothing comes for the T sub-frames of this exposure.
    if (GST_CLOCK_TIME_IS_VALID(pts))
        gst_pad_push_event(GST_BASE_TRANSFORM_SRC_PAD(trans), gst_event_new_gap(pts, duration));
    self->discont = TRUE;
    post_stats(self);
    return ret;
}

// The default submit_input_buffer queues the coded buffer; this reconstructs it on the first call
// and then hands out its T frames one per call.
static GstFlowReturn gst_cacti_dec_generate_output(GstBaseTransform* trans, GstBuffer** outbuf)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    *outbuf = NULL;
    if (self->pending->empty() && trans->queued_buf) {
        GstBuffer* in = trans->queued_buf;
        trans->queued_buf = NULL;
        if (!self->mask) {
            gst_buffer_unref(in);
            return GST_FLOW_NOT_NEGOTIATED;
        }
        GST_OBJECT_LOCK(self);
        const gboolean changed = self->solver_changed;
        GST_OBJECT_UNLOCK(self);
        if ((changed || !self->solver_impl) && !build_solver(self)) {
            gst_buffer_unref(in);
            return GST_FLOW_ERROR;
        }
        const gboolean ok = reconstruct(self, in);
        gst_buffer_unref(in);
        if (!ok)
            return g_atomic_int_get(&self->cancel) ? GST_FLOW_FLUSHING : GST_FLOW_ERROR;
    }
    if (self->pending->empty())
        return GST_FLOW_OK;
    const SubFrame s = self->pending->front();
    const GstFlowReturn ret = hand_out(self, s, outbuf);
    if (ret != GST_FLOW_OK)
        return ret;
    self->pending->pop_front();
    if (s.index == 0)
        account_solve(self);
    if (self->pending->empty())
        gst_clear_buffer(&self->pending_in);
    return GST_FLOW_OK;
}

static gboolean gst_cacti_dec_sink_event(GstBaseTransform* trans, GstEvent* event)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    if (GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_START)
        g_atomic_int_set(&self->cancel, 1);
    if (GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_STOP) {
        clear_pending(self);
        self->discont = FALSE;
        g_atomic_int_set(&self->cancel, 0);
    }
    return GST_BASE_TRANSFORM_CLASS(parent_class)->sink_event(trans, event);
}

/* Going to READY deactivates the pads, which waits for the streaming thread: the solve in flight
   stops at its next iteration instead of running to its end. */
static GstStateChangeReturn gst_cacti_dec_change_state(GstElement* element, GstStateChange transition)
{
    GstCactiDec* self = GST_CACTI_DEC(element);
    if (transition == GST_STATE_CHANGE_PAUSED_TO_READY)
        g_atomic_int_set(&self->cancel, 1);
    return GST_ELEMENT_CLASS(parent_class)->change_state(element, transition);
}

// The latency query: upstream's, plus the slowest reconstruction so far (or the time budget).
static gboolean gst_cacti_dec_query(GstBaseTransform* trans, GstPadDirection direction, GstQuery* query)
{
    GstCactiDec* self = GST_CACTI_DEC(trans);
    if (direction != GST_PAD_SRC || GST_QUERY_TYPE(query) != GST_QUERY_LATENCY)
        return GST_BASE_TRANSFORM_CLASS(parent_class)->query(trans, direction, query);
    if (!gst_pad_peer_query(GST_BASE_TRANSFORM_SINK_PAD(trans), query))
        return FALSE;
    gboolean live;
    GstClockTime min, max;
    gst_query_parse_latency(query, &live, &min, &max);
    GST_OBJECT_LOCK(self);
    GstClockTime own = self->latency;
    if (own == 0 && self->time_budget > 0)
        own = (GstClockTime)(self->time_budget * GST_SECOND);
    GST_OBJECT_UNLOCK(self);
    min += own;
    if (GST_CLOCK_TIME_IS_VALID(max))
        max += own;
    GST_DEBUG_OBJECT(self, "latency: live %d, min %" GST_TIME_FORMAT " (own %" GST_TIME_FORMAT ")", live,
                     GST_TIME_ARGS(min), GST_TIME_ARGS(own));
    gst_query_set_latency(query, live, min, max);
    return TRUE;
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
        self->solver_changed = TRUE;
        break;
    case PROP_ITERATIONS:
        self->iterations = g_value_get_int(value);
        self->solver_changed = TRUE;
        break;
    case PROP_LAMBDA:
        self->lambda = g_value_get_double(value);
        self->solver_changed = TRUE;
        break;
    case PROP_PARAMETERS:
        g_free(self->parameters);
        self->parameters = g_value_dup_string(value);
        self->solver_changed = TRUE;
        break;
    case PROP_TIME_BUDGET:
        self->time_budget = g_value_get_double(value);
        self->solver_changed = TRUE;
        break;
    case PROP_N_THREADS:
        self->n_threads = g_value_get_int(value);
        break;
    case PROP_INPUT_BIT_DEPTH:
        self->input_bit_depth = g_value_get_int(value);
        break;
    case PROP_POST_MESSAGES:
        self->post_messages = g_value_get_boolean(value);
        break;
    case PROP_STATS_INTERVAL:
        self->stats_interval = g_value_get_uint(value);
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
    case PROP_LAMBDA:
        g_value_set_double(value, self->lambda);
        break;
    case PROP_PARAMETERS:
        g_value_set_string(value, self->parameters);
        break;
    case PROP_TIME_BUDGET:
        g_value_set_double(value, self->time_budget);
        break;
    case PROP_N_THREADS:
        g_value_set_int(value, self->n_threads);
        break;
    case PROP_INPUT_BIT_DEPTH:
        g_value_set_int(value, self->input_bit_depth);
        break;
    case PROP_POST_MESSAGES:
        g_value_set_boolean(value, self->post_messages);
        break;
    case PROP_STATS_INTERVAL:
        g_value_set_uint(value, self->stats_interval);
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
    delete self->solved;
    delete self->coded;
    delete self->file_mask;
    delete self->mask;
    delete self->reversed;
    delete self->solver_impl;
    g_free(self->location);
    g_free(self->parameters);
    G_OBJECT_CLASS(parent_class)->finalize(object);
}

// "a", "a and b", "a, b and c".
static std::string spoken_list(const std::vector<std::string>& items)
{
    std::string text;
    for (size_t i = 0; i < items.size(); ++i)
        text += (i == 0 ? "" : i + 1 == items.size() ? " and " : ", ") + items[i];
    return text;
}

/* The lambda property's blurb, with what the library says each solver's weight is. Made once, for a
   param spec of static strings: it lives as long as the class. */
static const gchar* lambda_blurb(void)
{
    std::vector<std::pair<std::string, std::vector<std::string>>> by_key;  // in the order of names()
    std::vector<std::string> without;
    for (const cv::String& name : cv::cacti::Solver::names()) {
        const std::string key = weight_key(name);
        if (key.empty()) {
            without.push_back(name);
            continue;
        }
        auto group =
            std::find_if(by_key.begin(), by_key.end(), [&](const auto& g) { return g.first == key; });
        if (group == by_key.end())
            by_key.push_back({key, {name}});
        else
            group->second.push_back(name);
    }
    std::string keys;
    for (const auto& g : by_key)
        keys += (keys.empty() ? "" : ", ") + g.first + " of " + spoken_list(g.second);
    std::string text = "Regulariser weight, set as the solver parameter the library names for it (" + keys +
                       "); -1 keeps the solver's default; an error for any other negative value";
    if (!without.empty())
        text += ", and for any value but -1 with " + spoken_list(without) + ", which have no single weight";
    return g_intern_string(text.c_str());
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

    // What shapes the stream can change only in READY; how it is solved can change while PLAYING.
    const GParamFlags ready = (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);
    const GParamFlags playing =
        (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING);
    g_object_class_install_property(
        gobject_class, PROP_LOCATION,
        g_param_spec_string("location", "Location",
                            "Mask file (cv::cacti::Mask) or mask calibration (cv::cacti::MaskCalibration); "
                            "empty: the built-in Shifted-Normalized design",
                            NULL, ready));
    g_object_class_install_property(
        gobject_class, PROP_FRAMES_PER_EXPOSURE,
        g_param_spec_int("frames-per-exposure", "Frames per exposure",
                         "T, sub-frames per coded frame, when no mask file gives it", 2, 1024, DEFAULT_FRAMES, ready));
    GEnumClass* solvers = G_ENUM_CLASS(g_type_class_ref(GST_TYPE_CACTI_SOLVER));
    const GEnumValue* preferred = g_enum_get_value_by_nick(solvers, DEFAULT_SOLVER_NAME);
    default_solver = preferred ? preferred->value : solvers->minimum;
    g_type_class_unref(solvers);
    g_object_class_install_property(gobject_class, PROP_SOLVER,
                                    g_param_spec_enum("solver", "Solver", "Reconstruction algorithm",
                                                      GST_TYPE_CACTI_SOLVER, default_solver, playing));
    g_object_class_install_property(
        gobject_class, PROP_ITERATIONS,
        g_param_spec_int("iterations", "Iterations",
                         "Iteration limit of the solver; 0 keeps the solver's default", 0, G_MAXINT,
                         DEFAULT_ITERATIONS, playing));
    g_object_class_install_property(
        gobject_class, PROP_LAMBDA,
        g_param_spec_double("lambda", "Lambda", lambda_blurb(), -1.0, G_MAXDOUBLE, DEFAULT_LAMBDA, playing));
    g_object_class_install_property(
        gobject_class, PROP_PARAMETERS,
        g_param_spec_string("parameters", "Solver parameters",
                            "More solver parameters as key=value pairs separated by commas, with the keys of "
                            "the solver's write(), e.g. \"tv_iterations=3,temporal_weight=0.5\"",
                            NULL, playing));
    g_object_class_install_property(
        gobject_class, PROP_TIME_BUDGET,
        g_param_spec_double("time-budget", "Time budget",
                            "Seconds of solving per coded frame (anytime reconstruction: the estimate when the "
                            "budget runs out); 0: no budget",
                            0.0, 3600.0, DEFAULT_TIME_BUDGET, playing));
    g_object_class_install_property(
        gobject_class, PROP_N_THREADS,
        g_param_spec_int("n-threads", "Threads",
                         "Worker threads of OpenCV's pool (cv::setNumThreads, process-wide), set on start; "
                         "-1 keeps OpenCV's default, 0 runs in the streaming thread",
                         -1, 1024, DEFAULT_N_THREADS, ready));
    g_object_class_install_property(
        gobject_class, PROP_INPUT_BIT_DEPTH,
        g_param_spec_int("input-bit-depth", "Input bit depth",
                         "Significant bits of the coded frames, e.g. 12 for a Mono12 camera that Aravis "
                         "delivers as GRAY16_LE; 0: the format's (8 or 16)",
                         0, 16, DEFAULT_INPUT_BIT_DEPTH, ready));
    g_object_class_install_property(
        gobject_class, PROP_POST_MESSAGES,
        g_param_spec_boolean("post-messages", "Post messages",
                             "Post cactidec-stats element messages on the bus", DEFAULT_POST_MESSAGES, playing));
    g_object_class_install_property(
        gobject_class, PROP_STATS_INTERVAL,
        g_param_spec_uint("stats-interval", "Statistics interval",
                          "Coded frames between two cactidec-stats messages (drops are always posted); 0: "
                          "only on drops",
                          0, G_MAXUINT, DEFAULT_STATS_INTERVAL, playing));

    gst_element_class_set_static_metadata(element_class, "Cacti decoder", "Filter/Video",
                                          "Reconstructs T high-speed frames from each coded frame of a "
                                          "coded-aperture compressive temporal imaging camera",
                                          "the cacti authors");
    gst_element_class_add_static_pad_template(element_class, &sink_template);
    gst_element_class_add_static_pad_template(element_class, &src_template);
    element_class->change_state = GST_DEBUG_FUNCPTR(gst_cacti_dec_change_state);

    trans_class->passthrough_on_same_caps = FALSE;
    trans_class->transform_caps = GST_DEBUG_FUNCPTR(gst_cacti_dec_transform_caps);
    trans_class->set_caps = GST_DEBUG_FUNCPTR(gst_cacti_dec_set_caps);
    trans_class->start = GST_DEBUG_FUNCPTR(gst_cacti_dec_start);
    trans_class->stop = GST_DEBUG_FUNCPTR(gst_cacti_dec_stop);
    trans_class->submit_input_buffer = GST_DEBUG_FUNCPTR(gst_cacti_dec_submit_input_buffer);
    trans_class->generate_output = GST_DEBUG_FUNCPTR(gst_cacti_dec_generate_output);
    trans_class->sink_event = GST_DEBUG_FUNCPTR(gst_cacti_dec_sink_event);
    trans_class->query = GST_DEBUG_FUNCPTR(gst_cacti_dec_query);
    gst_cacti_pool_class_init(trans_class);

    gst_type_mark_as_plugin_api(GST_TYPE_CACTI_SOLVER, (GstPluginAPIFlags)0);
}

static void gst_cacti_dec_init(GstCactiDec* self)
{
    self->location = NULL;
    self->frames = DEFAULT_FRAMES;
    self->solver = default_solver;
    self->iterations = DEFAULT_ITERATIONS;
    self->lambda = DEFAULT_LAMBDA;
    self->parameters = NULL;
    self->time_budget = DEFAULT_TIME_BUDGET;
    self->n_threads = DEFAULT_N_THREADS;
    self->input_bit_depth = DEFAULT_INPUT_BIT_DEPTH;
    self->post_messages = DEFAULT_POST_MESSAGES;
    self->stats_interval = DEFAULT_STATS_INTERVAL;
    self->solver_changed = FALSE;
    self->file_mask = NULL;
    self->mask = NULL;
    self->reversed = NULL;
    self->explicit_bit_depth = 0;
    self->coded_scale = 1.0;
    self->input_full_scale = 255.0;
    self->solver_impl = NULL;
    self->coded = new cv::Mat();
    self->solved = new std::vector<cv::Mat>();
    self->pending = new std::deque<SubFrame>();
    self->pending_in = NULL;
    self->solve_began = 0;
    self->solve_iterations = 0;
    self->solve_residual = NO_RESIDUAL;
    self->discont = FALSE;
    self->cancel = 0;
    self->processed = self->dropped = 0;
    self->last_time = self->total_time = self->latency = 0;
    self->last_iterations = 0;
    self->last_residual = NO_RESIDUAL;
    self->started = FALSE;
    self->started_frames = DEFAULT_FRAMES;
    self->started_bit_depth = DEFAULT_INPUT_BIT_DEPTH;
    self->mask_error_posted = FALSE;
    gst_video_info_init(&self->in_info);
    gst_video_info_init(&self->out_info);
    gst_base_transform_set_qos_enabled(GST_BASE_TRANSFORM(self), TRUE);
}
