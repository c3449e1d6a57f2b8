// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

/**
 * SECTION:element-cactienc
 * @title: cactienc
 * @see_also: cactidec
 *
 * The optics of a coded-aperture compressive temporal imaging camera, in software: every T frames
 * of a high-frame-rate stream are integrated through the mask into one coded frame, y = sum_t
 * M_t .* x_t, at 1/T of the rate. `videotestsrc ! cactienc ! cactidec` is then a whole camera and
 * its reconstruction with no hardware.
 *
 * The mask is the built-in design that #cactidec also uses without a file (cv::cacti::MaskDesign's
 * default design on the sensor: Shifted-Normalized, T = #GstCactiEnc:frames-per-exposure, P =
 * MaskDesign::defaultOpen(T), seed MaskDesign::DEFAULT_SEED), or #GstCactiEnc:location (a mask
 * file or a mask calibration), or the mask of a cv::cacti::Simulation description
 * (#GstCactiEnc:description), whose frame size must then be the caps'.
 *
 * Physical effects are off unless asked for, and cost nothing when off: #GstCactiEnc:effects lists
 * the simulator's effects by name with their default parameters (shot_noise, read_noise,
 * saturation, quantization, and, with the built-in design, the mask effects fiducials,
 * mask_misregistration, mask_fabrication_blur, mask_motion_blur and stage_jitter); a description
 * sets every parameter (doc/simulation.md). Exposure k draws its noise from its own stream of
 * #GstCactiEnc:seed, so a run is reproducible.
 *
 * The coded frame's full scale stands for the most open pixel's mask sum, max over pixels of
 * sum_t M_t, at the input's full scale, as #cactidec expects. Its timestamp is the first
 * sub-frame's, its duration runs to the end of the last one, and its offset is the first
 * sub-frame's offset over T. A stream that ends, flushes or jumps (DISCONT) in the middle of an
 * exposure drops the incomplete exposure; at EOS that is an element warning that gives the count.
 * The coded frame after a start, a flush or a jump is DISCONT, and no other.
 *
 * The element holds T - 1 frames before it can code one, so it adds T - 1 input frame durations to
 * the latency (nothing when the input's framerate is 0/1).
 *
 * Coded frames go into buffers from the pool downstream proposes, or else from a video buffer pool
 * of the element's own.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc pattern=ball num-buffers=300 ! video/x-raw,format=GRAY8,width=320,height=240,framerate=300/1 !
 *     cactienc frames-per-exposure=10 effects=shot_noise,read_noise ! video/x-raw,format=GRAY16_LE !
 *     videoconvert ! video/x-raw,format=GRAY16_BE ! pngenc ! multifilesink location=coded_%03d.png
 * ]| Thirty coded 16-bit PNGs, each 10 frames of a bouncing ball seen through the built-in mask
 * (pngenc takes big-endian 16-bit pixels). Put cacticapturelog before videoconvert to record the
 * capture meta with them.
 */

#include "gstcactienc.h"

#include <sstream>
#include <string>
#include <vector>

#include <opencv2/cacti.hpp>
#include <opencv2/cacti/simulation.hpp>

#include "gstcacticapturemeta.h"
#include "gstcacticaps.h"
#include "gstcactimask.h"
#include "gstcactipool.h"

GST_DEBUG_CATEGORY_STATIC(gst_cacti_enc_debug);
#define GST_CAT_DEFAULT gst_cacti_enc_debug

#define DEFAULT_FRAMES 10
#define DEFAULT_SEED 1

enum { PROP_0, PROP_LOCATION, PROP_DESCRIPTION, PROP_FRAMES_PER_EXPOSURE, PROP_EFFECTS, PROP_SEED };


struct _GstCactiEnc
{
    GstBaseTransform parent;

    // properties, under the object lock
    gchar* location;
    gchar* description;
    gint frames;
    gchar* effects;
    guint seed;

    // streaming state, under the stream lock
    cv::cacti::Mask* file_mask;               // the mask of location; NULL without one
    cv::cacti::Simulation* described;         // the simulation of description; NULL without one
    cv::cacti::Simulation* simulation;        // the one in use, for the negotiated size; NULL: no effects
    cv::cacti::Mask* mask;                    // the designed mask, for the negotiated size
    double coded_scale;                       // mask->codedFullScale()
    GstVideoInfo in_info;
    GstVideoInfo out_info;
    /* The first group_frames are the sub-frames of the exposure so far, CV_32F in 0..frame_peak().
       The images stay between exposures, so that each sub-frame is converted into memory already
       paged in rather than into a fresh image. */
    std::vector<cv::Mat>* group;
    int group_frames;
    cv::Mat* exposure;                        // the coded image before its conversion, kept likewise
    cv::Mat* noiseless;                       // with location and effects: the image before the read-out, kept likewise
    GstClockTime group_pts;
    GstClockTime group_end;
    guint64 group_offset;
    gboolean group_discont;                   // the next coded frame follows a gap or a start: DISCONT
    guint64 exposures;                        // coded frames made since start: the noise stream index
    GstBuffer* coded;                         // made by submit_input_buffer, handed out by generate_output
    GstClockTime held_latency;                // (T - 1) input frames, under the object lock: queries come
                                              // from any thread
    gboolean mask_error_posted;               // the mask-size error of this negotiation is on the bus
};

#define gst_cacti_enc_parent_class parent_class
G_DEFINE_TYPE(GstCactiEnc, gst_cacti_enc, GST_TYPE_BASE_TRANSFORM);

static GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_CACTI_CAPS));
static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_CACTI_CAPS));

/* Frames are coded in the units of the simulation's peak (255 by default) whatever the input format,
   so that a description's photometry (sensor.signal_e at peak) means the same for 8- and 16-bit input. */
static double frame_peak(GstCactiEnc* self)
{
    return self->simulation ? self->simulation->peak() : 255.0;
}

static gint enc_frames(GstCactiEnc* self)
{
    if (self->file_mask)
        return self->file_mask->frames();
    if (self->described)
        return self->described->framesPerExposure();
    GST_OBJECT_LOCK(self);
    const gint t = self->frames;
    GST_OBJECT_UNLOCK(self);
    return t;
}

static void reset_group(GstCactiEnc* self)
{
    if (self->group_frames > 0) {
        GST_INFO_OBJECT(self, "dropping the %d frames of an incomplete exposure", self->group_frames);
        // The coded stream now has a hole where this exposure would have been.
        self->group_discont = TRUE;
    }
    self->group_frames = 0;
    self->group_pts = self->group_end = GST_CLOCK_TIME_NONE;
    self->group_offset = GST_BUFFER_OFFSET_NONE;
}

static GstCaps* gst_cacti_enc_transform_caps(GstBaseTransform* trans, GstPadDirection direction, GstCaps* caps,
                                             GstCaps* filter)
{
    // Sink caps give src caps at 1/T of the rate; src caps give sink caps at T times it.
    return gst_cacti_scale_caps(caps, filter, enc_frames(GST_CACTI_ENC(trans)), direction == GST_PAD_SRC);
}

/* The simulation of the built-in design (or of a file's mask: then its mask part is unused) with the
   comma-separated @p effects at their defaults. */
static cv::cacti::Simulation built_in_simulation(cv::Size size, int frames, const std::string& effects, guint seed)
{
    cv::cacti::Simulation::Params p;
    p.source = "static";
    p.size = size;
    p.measurements = 1;
    p.framesPerExposure = frames;
    p.seed = seed;
    std::stringstream list(effects);
    std::string item;
    while (std::getline(list, item, ',')) {
        const size_t a = item.find_first_not_of(" \t"), b = item.find_last_not_of(" \t");
        p.effects.push_back(a == std::string::npos ? std::string() : item.substr(a, b - a + 1));
    }
    return cv::cacti::Simulation(p);
}

/* The simulation for frames of @p size, from the properties, in @p sim; NULL when there is nothing to
   simulate but the mask (no description, no effects), which then codes by cv::cacti::sense alone.
   Posts an error and returns FALSE when the properties are wrong. start() calls it with a stand-in
   size, so that a wrong effect fails the state change instead of the first caps. */
static gboolean make_simulation(GstCactiEnc* self, cv::Size size, cv::cacti::Simulation*& sim)
{
    sim = NULL;
    GST_OBJECT_LOCK(self);
    const std::string effects = self->effects ? self->effects : "";
    const guint seed = self->seed;
    GST_OBJECT_UNLOCK(self);
    if (self->described) {
        if (!effects.empty()) {
            GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("Give effects in the description or the property, not both."),
                              ("effects=%s", effects.c_str()));
            return FALSE;
        }
        if (self->described->size() != size) {
            GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("The description does not fit the video."),
                              ("the description's frames are %dx%d, the caps are %dx%d",
                               self->described->size().width, self->described->size().height, size.width,
                               size.height));
            return FALSE;
        }
        sim = new cv::cacti::Simulation(*self->described);
        return TRUE;
    }
    if (effects.empty())
        return TRUE;
    cv::cacti::Simulation parsed;
    try {
        parsed = built_in_simulation(size, enc_frames(self), effects, seed);
    } catch (const cv::Exception& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("Cannot simulate the effects \"%s\".", effects.c_str()),
                          ("%s", e.err.c_str()));
        return FALSE;
    }
    if (self->file_mask)
        for (const cv::String& listed : parsed.effects())
            for (const cv::String& m : cv::cacti::Simulation::maskEffectNames())
                if (listed == m) {
                    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS,
                                      ("The effect %s needs the built-in design.", m.c_str()),
                                      ("a mask file is coded as it is; only sensor effects apply to it"));
                    return FALSE;
                }
    sim = new cv::cacti::Simulation(parsed);
    return TRUE;
}

static gboolean gst_cacti_enc_start(GstBaseTransform* trans)
{
    GstCactiEnc* self = GST_CACTI_ENC(trans);
    GST_OBJECT_LOCK(self);
    gchar* location = g_strdup(self->location);
    gchar* description = g_strdup(self->description);
    GST_OBJECT_UNLOCK(self);
    delete self->file_mask;
    self->file_mask = NULL;
    delete self->described;
    self->described = NULL;
    self->mask_error_posted = FALSE;
    gboolean ok = TRUE;
    if (location && *location && description && *description) {
        GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("Give location or description, not both."),
                          ("location=%s description=%s", location, description));
        ok = FALSE;
    } else if (location && *location) {
        cv::cacti::Mask m;
        ok = gst_cacti_read_mask_file(GST_ELEMENT(self), location, m);
        if (ok)
            self->file_mask = new cv::cacti::Mask(m);
    } else if (description && *description) {
        if (!g_file_test(description, G_FILE_TEST_EXISTS)) {
            GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("Description \"%s\" does not exist.", description),
                              ("description=%s", description));
            ok = FALSE;
        } else {
            try {
                self->described = new cv::cacti::Simulation(cv::cacti::Simulation::load(description));
            } catch (const cv::Exception& e) {
                GST_ELEMENT_ERROR(self, RESOURCE, READ, ("Cannot read the description \"%s\".", description),
                                  ("%s", e.err.c_str()));
                ok = FALSE;
            }
        }
    }
    g_free(location);
    g_free(description);
    cv::cacti::Simulation* check = NULL;
    if (ok && !self->described)
        ok = make_simulation(self, cv::Size(64, 64), check);
    delete check;
    self->exposures = 0;
    reset_group(self);
    self->group_discont = TRUE;
    GST_OBJECT_LOCK(self);
    self->held_latency = 0;
    GST_OBJECT_UNLOCK(self);
    return ok;
}

static gboolean gst_cacti_enc_stop(GstBaseTransform* trans)
{
    GstCactiEnc* self = GST_CACTI_ENC(trans);
    self->group->clear();
    self->group_frames = 0;
    self->exposure->release();
    self->noiseless->release();
    gst_clear_buffer(&self->coded);
    delete self->file_mask;
    self->file_mask = NULL;
    delete self->described;
    self->described = NULL;
    delete self->simulation;
    self->simulation = NULL;
    delete self->mask;
    self->mask = NULL;
    return TRUE;
}

static gboolean gst_cacti_enc_set_caps(GstBaseTransform* trans, GstCaps* incaps, GstCaps* outcaps)
{
    GstCactiEnc* self = GST_CACTI_ENC(trans);
    if (!gst_video_info_from_caps(&self->in_info, incaps) || !gst_video_info_from_caps(&self->out_info, outcaps))
        return FALSE;
    const cv::Size size(GST_VIDEO_INFO_WIDTH(&self->in_info), GST_VIDEO_INFO_HEIGHT(&self->in_info));
    if (GST_VIDEO_INFO_WIDTH(&self->out_info) != size.width || GST_VIDEO_INFO_HEIGHT(&self->out_info) != size.height)
        return FALSE;
    // The mask: the file's, else the simulation's design, else the built-in one.
    cv::cacti::Mask mask;
    if (self->file_mask && !gst_cacti_mask_for_size(GST_ELEMENT(self), self->file_mask, size, enc_frames(self), mask,
                                                    &self->mask_error_posted))
        return FALSE;
    cv::cacti::Simulation* sim = NULL;
    if (!make_simulation(self, size, sim))
        return FALSE;
    if (!self->file_mask)
        mask = sim ? sim->idealMask() : gst_cacti_default_mask(size, enc_frames(self));
    delete self->simulation;
    self->simulation = sim;
    delete self->mask;
    self->mask = new cv::cacti::Mask(mask);
    self->coded_scale = mask.codedFullScale();
    reset_group(self);
    // Without a framerate there is no duration to hold: the latency is then upstream's alone.
    const gint fps_n = GST_VIDEO_INFO_FPS_N(&self->in_info), fps_d = GST_VIDEO_INFO_FPS_D(&self->in_info);
    const GstClockTime held = fps_n > 0 && fps_d > 0
                                  ? gst_util_uint64_scale_int(GST_SECOND, (mask.frames() - 1) * fps_d, fps_n)
                                  : 0;
    GST_OBJECT_LOCK(self);
    const gboolean changed = held != self->held_latency;
    self->held_latency = held;
    GST_OBJECT_UNLOCK(self);
    if (changed) {
        GST_INFO_OBJECT(self, "holding %d frames: %" GST_TIME_FORMAT " of latency", mask.frames() - 1,
                        GST_TIME_ARGS(held));
        gst_element_post_message(GST_ELEMENT(self), gst_message_new_latency(GST_OBJECT(self)));
    }
    return TRUE;
}

// Codes the complete group into self->coded, a buffer from the output pool.
static GstFlowReturn code_group(GstCactiEnc* self)
{
    cv::Mat& coded = *self->exposure;
    // The images kept for a larger T before a renegotiation are not part of this exposure.
    self->group->resize(self->group_frames);
    try {
        const int k = (int)(self->exposures % G_MAXINT);
        if (!self->simulation) {
            cv::cacti::sense(*self->group, *self->mask, coded);
        } else if (self->file_mask) {
            cv::cacti::sense(*self->group, *self->mask, *self->noiseless);
            self->simulation->readOut(*self->noiseless, k, coded);
        } else {
            self->simulation->capture(*self->group, k, coded);
        }
    } catch (const cv::Exception& e) {
        GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("Coding the exposure failed."), ("%s", e.err.c_str()));
        return GST_FLOW_ERROR;
    }
    GstBuffer* out = NULL;
    GstVideoFrame of;
    const GstFlowReturn ret =
        gst_cacti_acquire_output(GST_BASE_TRANSFORM(self), &self->out_info, "coded", &out, &of);
    if (ret != GST_FLOW_OK)
        return ret;
    cv::Mat dst = gst_cacti_frame_mat(&of);
    // convertTo rounds and saturates.
    coded.convertTo(dst, dst.type(),
                    gst_cacti_format_full_scale(&self->out_info) / (self->coded_scale * frame_peak(self)));
    gst_video_frame_unmap(&of);
    GST_BUFFER_PTS(out) = self->group_pts;
    GST_BUFFER_DTS(out) = GST_CLOCK_TIME_NONE;
    GST_BUFFER_DURATION(out) = GST_CLOCK_TIME_IS_VALID(self->group_pts) && GST_CLOCK_TIME_IS_VALID(self->group_end)
                                   ? self->group_end - self->group_pts
                                   : GST_CLOCK_TIME_NONE;
    const guint64 offset = self->group_offset != GST_BUFFER_OFFSET_NONE ? self->group_offset / self->mask->frames() : self->exposures;
    GST_BUFFER_OFFSET(out) = offset;
    GST_BUFFER_OFFSET_END(out) = offset + 1;
    if (self->group_discont)
        GST_BUFFER_FLAG_SET(out, GST_BUFFER_FLAG_DISCONT);
    self->group_discont = FALSE;
    /* What cactisrc says of a real exposure, so that a recording of the encoder carries the same
       sidecar: the exposure's count as its frame id, its start in running time as its trigger, the
       format's bits, and a forward sweep (the encoder's stage never sweeps back). */
    const GstSegment* segment = &GST_BASE_TRANSFORM(self)->segment;
    const GstClockTime started = GST_CLOCK_TIME_IS_VALID(self->group_pts)
                                     ? gst_segment_to_running_time(segment, GST_FORMAT_TIME, self->group_pts)
                                     : GST_CLOCK_TIME_NONE;
    gst_buffer_add_cacti_capture_meta(out, self->exposures, started, GST_BUFFER_DURATION(out),
                                      gst_cacti_format_full_scale(&self->out_info) > 255 ? 16 : 8,
                                      (guint)self->mask->frames(), GST_CACTI_SWEEP_FORWARD);
    self->exposures++;
    gst_clear_buffer(&self->coded);
    self->coded = out;
    self->group_frames = 0;
    return GST_FLOW_OK;
}

static GstFlowReturn gst_cacti_enc_submit_input_buffer(GstBaseTransform* trans, gboolean is_discont, GstBuffer* in)
{
    GstCactiEnc* self = GST_CACTI_ENC(trans);
    // What BaseTransform's own submit_input_buffer does first: downstream may have asked for new caps
    // or offered another buffer pool.
    if (!gst_base_transform_reconfigure(trans) || !self->mask) {
        gst_buffer_unref(in);
        const gboolean flushing = GST_PAD_IS_FLUSHING(GST_BASE_TRANSFORM_SRC_PAD(trans));
        return flushing ? GST_FLOW_FLUSHING : GST_FLOW_NOT_NEGOTIATED;
    }
    /* A jump in the high-speed stream starts a new exposure: the frames before it are not one. Only
       the buffer's flag counts: is_discont stays set once BaseTransform's own generate_output,
       which clears it, is replaced. */
    (void)is_discont;
    if (GST_BUFFER_FLAG_IS_SET(in, GST_BUFFER_FLAG_DISCONT)) {
        reset_group(self);
        self->group_discont = TRUE;
    }
    /* Exposures start on frames whose offset is a multiple of T, so that coded frame o holds frames
       o·T .. o·T + T - 1 and a decoder gives its sub-frames their own offsets back. After a seek to
       another frame, the frames before the next multiple of T are dropped. */
    const guint64 frames = (guint64)self->mask->frames();
    if (self->group_frames == 0 && GST_BUFFER_OFFSET_IS_VALID(in) && GST_BUFFER_OFFSET(in) % frames != 0) {
        GST_DEBUG_OBJECT(self, "frame %" G_GUINT64_FORMAT " does not start an exposure of %" G_GUINT64_FORMAT
                               ": dropped", GST_BUFFER_OFFSET(in), frames);
        gst_buffer_unref(in);
        return GST_FLOW_OK;
    }
    GstVideoFrame frame;
    if (!gst_cacti_map_gray_frame(GST_ELEMENT(self), &self->in_info, in, "input", &frame)) {
        gst_buffer_unref(in);
        return GST_FLOW_ERROR;
    }
    if ((int)self->group->size() <= self->group_frames)
        self->group->emplace_back();
    // Into the image this slot held in the last exposure, where it has this size and type.
    gst_cacti_frame_mat(&frame).convertTo((*self->group)[self->group_frames], CV_32F,
                                          frame_peak(self) / gst_cacti_format_full_scale(&self->in_info));
    gst_video_frame_unmap(&frame);
    if (self->group_frames == 0) {
        self->group_pts = GST_BUFFER_PTS(in);
        self->group_offset = GST_BUFFER_OFFSET(in);
    }
    self->group_end = GST_BUFFER_PTS_IS_VALID(in) && GST_BUFFER_DURATION_IS_VALID(in)
                          ? GST_BUFFER_PTS(in) + GST_BUFFER_DURATION(in)
                          : GST_CLOCK_TIME_NONE;
    self->group_frames++;
    gst_buffer_unref(in);
    if (self->group_frames == self->mask->frames())
        return code_group(self);
    return GST_FLOW_OK;
}

static GstFlowReturn gst_cacti_enc_generate_output(GstBaseTransform* trans, GstBuffer** outbuf)
{
    GstCactiEnc* self = GST_CACTI_ENC(trans);
    *outbuf = self->coded;
    self->coded = NULL;
    return GST_FLOW_OK;
}

static gboolean gst_cacti_enc_sink_event(GstBaseTransform* trans, GstEvent* event)
{
    GstCactiEnc* self = GST_CACTI_ENC(trans);
    if (GST_EVENT_TYPE(event) == GST_EVENT_EOS && self->group_frames > 0 && self->mask) {
        // Frames lost silently look like a bug in the pipeline; say how many and why.
        const int n = self->group_frames, t = self->mask->frames();
        const bool one = n == 1;
        GST_ELEMENT_WARNING(self, STREAM, ENCODE,
                            ("%d %s at the end of the stream %s not fill an exposure of %d and %s dropped.", n,
                             one ? "frame" : "frames", one ? "does" : "do", t, one ? "was" : "were"),
                            ("the stream's frame count is not a multiple of T"));
    }
    if (GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_STOP || GST_EVENT_TYPE(event) == GST_EVENT_EOS)
        reset_group(self);
    if (GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_STOP)
        self->group_discont = TRUE;
    return GST_BASE_TRANSFORM_CLASS(parent_class)->sink_event(trans, event);
}

static gboolean gst_cacti_enc_query(GstBaseTransform* trans, GstPadDirection direction, GstQuery* query)
{
    GstCactiEnc* self = GST_CACTI_ENC(trans);
    if (!GST_BASE_TRANSFORM_CLASS(parent_class)->query(trans, direction, query))
        return FALSE;
    if (direction == GST_PAD_SRC && GST_QUERY_TYPE(query) == GST_QUERY_LATENCY) {
        gboolean live;
        GstClockTime min, max;
        gst_query_parse_latency(query, &live, &min, &max);
        GST_OBJECT_LOCK(self);
        const GstClockTime held = self->held_latency;
        GST_OBJECT_UNLOCK(self);
        min += held;
        if (GST_CLOCK_TIME_IS_VALID(max))
            max += held;
        gst_query_set_latency(query, live, min, max);
    }
    return TRUE;
}

static void gst_cacti_enc_set_property(GObject* object, guint prop_id, const GValue* value, GParamSpec* pspec)
{
    GstCactiEnc* self = GST_CACTI_ENC(object);
    GST_OBJECT_LOCK(self);
    switch (prop_id) {
    case PROP_LOCATION:
        g_free(self->location);
        self->location = g_value_dup_string(value);
        break;
    case PROP_DESCRIPTION:
        g_free(self->description);
        self->description = g_value_dup_string(value);
        break;
    case PROP_FRAMES_PER_EXPOSURE:
        self->frames = g_value_get_int(value);
        break;
    case PROP_EFFECTS:
        g_free(self->effects);
        self->effects = g_value_dup_string(value);
        break;
    case PROP_SEED:
        self->seed = g_value_get_uint(value);
        break;
    default:
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
        break;
    }
    GST_OBJECT_UNLOCK(self);
}

static void gst_cacti_enc_get_property(GObject* object, guint prop_id, GValue* value, GParamSpec* pspec)
{
    GstCactiEnc* self = GST_CACTI_ENC(object);
    GST_OBJECT_LOCK(self);
    switch (prop_id) {
    case PROP_LOCATION:
        g_value_set_string(value, self->location);
        break;
    case PROP_DESCRIPTION:
        g_value_set_string(value, self->description);
        break;
    case PROP_FRAMES_PER_EXPOSURE:
        g_value_set_int(value, self->frames);
        break;
    case PROP_EFFECTS:
        g_value_set_string(value, self->effects);
        break;
    case PROP_SEED:
        g_value_set_uint(value, self->seed);
        break;
    default:
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
        break;
    }
    GST_OBJECT_UNLOCK(self);
}

static void gst_cacti_enc_finalize(GObject* object)
{
    GstCactiEnc* self = GST_CACTI_ENC(object);
    gst_clear_buffer(&self->coded);
    delete self->group;
    delete self->exposure;
    delete self->noiseless;
    delete self->file_mask;
    delete self->described;
    delete self->simulation;
    delete self->mask;
    g_free(self->location);
    g_free(self->description);
    g_free(self->effects);
    G_OBJECT_CLASS(parent_class)->finalize(object);
}

static void gst_cacti_enc_class_init(GstCactiEncClass* klass)
{
    GObjectClass* gobject_class = G_OBJECT_CLASS(klass);
    GstElementClass* element_class = GST_ELEMENT_CLASS(klass);
    GstBaseTransformClass* trans_class = GST_BASE_TRANSFORM_CLASS(klass);

    GST_DEBUG_CATEGORY_INIT(gst_cacti_enc_debug, "cactienc", 0, "cacti encoder (simulated optics)");

    gobject_class->set_property = gst_cacti_enc_set_property;
    gobject_class->get_property = gst_cacti_enc_get_property;
    gobject_class->finalize = gst_cacti_enc_finalize;

    const GParamFlags ready = (GParamFlags)(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);
    g_object_class_install_property(
        gobject_class, PROP_LOCATION,
        g_param_spec_string("location", "Location",
                            "Mask file (cv::cacti::Mask) or mask calibration (cv::cacti::MaskCalibration); "
                            "empty: the built-in Shifted-Normalized design",
                            NULL, ready));
    g_object_class_install_property(
        gobject_class, PROP_DESCRIPTION,
        g_param_spec_string("description", "Description",
                            "A cv::cacti::Simulation description (doc/simulation.md): its mask, T, sensor and "
                            "effects are used, its frame size must be the caps', its source is ignored",
                            NULL, ready));
    g_object_class_install_property(
        gobject_class, PROP_FRAMES_PER_EXPOSURE,
        g_param_spec_int("frames-per-exposure", "Frames per exposure",
                         "T, frames integrated into one coded frame, when no file gives it", 2, 1024,
                         DEFAULT_FRAMES, ready));
    g_object_class_install_property(
        gobject_class, PROP_EFFECTS,
        g_param_spec_string("effects", "Effects",
                            "Simulator effects with their default parameters, separated by commas, e.g. "
                            "\"shot_noise,read_noise,quantization\"; empty: none (an ideal camera)",
                            NULL, ready));
    g_object_class_install_property(
        gobject_class, PROP_SEED,
        g_param_spec_uint("seed", "Seed", "Seed of the noise and the stage jitter", 0, G_MAXUINT, DEFAULT_SEED,
                          ready));

    gst_element_class_set_static_metadata(element_class, "Cacti encoder", "Filter/Effect/Video",
                                          "Integrates every T frames through a coded-aperture mask into one coded "
                                          "frame, as a compressive temporal imaging camera does",
                                          "the cacti authors");
    gst_element_class_add_static_pad_template(element_class, &sink_template);
    gst_element_class_add_static_pad_template(element_class, &src_template);

    trans_class->passthrough_on_same_caps = FALSE;
    trans_class->transform_caps = GST_DEBUG_FUNCPTR(gst_cacti_enc_transform_caps);
    trans_class->set_caps = GST_DEBUG_FUNCPTR(gst_cacti_enc_set_caps);
    trans_class->start = GST_DEBUG_FUNCPTR(gst_cacti_enc_start);
    trans_class->stop = GST_DEBUG_FUNCPTR(gst_cacti_enc_stop);
    trans_class->submit_input_buffer = GST_DEBUG_FUNCPTR(gst_cacti_enc_submit_input_buffer);
    trans_class->generate_output = GST_DEBUG_FUNCPTR(gst_cacti_enc_generate_output);
    trans_class->sink_event = GST_DEBUG_FUNCPTR(gst_cacti_enc_sink_event);
    trans_class->query = GST_DEBUG_FUNCPTR(gst_cacti_enc_query);
    gst_cacti_pool_class_init(trans_class);
}

static void gst_cacti_enc_init(GstCactiEnc* self)
{
    self->location = NULL;
    self->description = NULL;
    self->frames = DEFAULT_FRAMES;
    self->effects = NULL;
    self->seed = DEFAULT_SEED;
    self->file_mask = NULL;
    self->described = NULL;
    self->simulation = NULL;
    self->mask = NULL;
    self->coded_scale = 1.0;
    self->group = new std::vector<cv::Mat>();
    self->group_frames = 0;
    self->exposure = new cv::Mat();
    self->noiseless = new cv::Mat();
    self->group_pts = self->group_end = GST_CLOCK_TIME_NONE;
    self->group_offset = GST_BUFFER_OFFSET_NONE;
    self->group_discont = TRUE;
    self->exposures = 0;
    self->coded = NULL;
    self->held_latency = 0;
    self->mask_error_posted = FALSE;
    gst_video_info_init(&self->in_info);
    gst_video_info_init(&self->out_info);
}
