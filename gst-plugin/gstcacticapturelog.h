// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef GST_CACTI_CAPTURE_LOG_H
#define GST_CACTI_CAPTURE_LOG_H

#include <gst/base/gstbasetransform.h>
#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_CACTI_CAPTURE_LOG (gst_cacti_capture_log_get_type())
G_DECLARE_FINAL_TYPE(GstCactiCaptureLog, gst_cacti_capture_log, GST, CACTI_CAPTURE_LOG, GstBaseTransform)

G_END_DECLS

#endif
