// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef GST_CACTI_ENC_H
#define GST_CACTI_ENC_H

#include <gst/base/gstbasetransform.h>
#include <gst/gst.h>
#include <gst/video/video.h>

G_BEGIN_DECLS

#define GST_TYPE_CACTI_ENC (gst_cacti_enc_get_type())
G_DECLARE_FINAL_TYPE(GstCactiEnc, gst_cacti_enc, GST, CACTI_ENC, GstBaseTransform)

G_END_DECLS

#endif
