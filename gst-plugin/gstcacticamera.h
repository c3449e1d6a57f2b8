// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef GST_CACTI_CAMERA_H
#define GST_CACTI_CAMERA_H

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_CACTI_CAMERA (gst_cacti_camera_get_type())
G_DECLARE_FINAL_TYPE(GstCactiCamera, gst_cacti_camera, GST, CACTI_CAMERA, GstBin)

G_END_DECLS

#endif
