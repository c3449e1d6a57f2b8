// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_CAPTURE_LOG_HPP
#define OPENCV_CACTI_CAPTURE_LOG_HPP

#include <opencv2/core.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief What the camera knew about one exposure of a recording: the sidecar line of one coded image.

A recording is a numbered sequence of coded images and a capture log, one record per image in the
same order. Together with the mask (or the calibration) it is all that a later reconstruction
needs: the bit depth gives the coded image's full scale, T the number of frames to recover, and the
sweep direction the order in which the sub-frames saw the masks.
*/
struct CV_EXPORTS_W_SIMPLE CaptureRecord
{
    CV_WRAP CaptureRecord() : index(0), frameId(0), triggerTimeNs(-1), exposureNs(-1), bitDepth(16), frames(0),
                              reverse(false) {}

    //! The coded image's position in the recording, from 0.
    CV_PROP_RW int64 index;
    //! The camera's frame id (GigE Vision block id, V4L2 sequence, or the exposure's count).
    CV_PROP_RW uint64 frameId;
    //! When the exposure was triggered, in nanoseconds of the pipeline's running time; -1: unknown.
    CV_PROP_RW int64 triggerTimeNs;
    //! The exposure time in nanoseconds; -1: unknown.
    CV_PROP_RW int64 exposureNs;
    //! Significant bits of a coded pixel (8 to 16): the coded image's full scale is 2^bitDepth - 1.
    CV_PROP_RW int bitDepth;
    //! T, the sub-frames the exposure spans.
    CV_PROP_RW int frames;
    //! The stage swept back: sub-frame t saw mask T-1-t (Mask::reversed()).
    CV_PROP_RW bool reverse;
};

/** @brief Appends capture records to a sidecar file, one line each, flushed as it is written, so
that a recording stopped at any point keeps a log of every image it kept.

The file is CSV with the header `index,frame_id,trigger_time_ns,exposure_ns,bit_depth,frames,sweep`
and `forward` or `reverse` in the last column (doc/batch.md). readCaptureLog() reads it back.
*/
class CV_EXPORTS CaptureLogWriter
{
public:
    CaptureLogWriter();
    ~CaptureLogWriter();
    CaptureLogWriter(const CaptureLogWriter&) = delete;
    CaptureLogWriter& operator=(const CaptureLogWriter&) = delete;

    //! Creates (or truncates) @p filename and writes the header; throws cv::Exception naming it.
    void open(const String& filename);
    bool isOpened() const;
    //! Writes one record and flushes it; throws cv::Exception when the file cannot take it.
    void write(const CaptureRecord& record);
    void close();

private:
    struct Impl;
    Ptr<Impl> impl_;
};

/** @brief The records of a capture log that CaptureLogWriter wrote, in file order.

Strict: the header must be the one above, every field whole and in range, the indices 0, 1, 2, ...
in order; otherwise throws cv::Exception naming the file, the line and what is wrong. A last line
without its newline (a recording killed while it wrote) is dropped.
*/
CV_EXPORTS_W std::vector<CaptureRecord> readCaptureLog(const String& filename);

//! @}

}  // namespace cacti
}  // namespace cv

#endif
