// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef GST_CACTI_DEC_H
#define GST_CACTI_DEC_H

#include <gst/base/gstbasetransform.h>
#include <gst/gst.h>
#include <gst/video/video.h>

G_BEGIN_DECLS

#define GST_TYPE_CACTI_DEC (gst_cacti_dec_get_type())
G_DECLARE_FINAL_TYPE(GstCactiDec, gst_cacti_dec, GST, CACTI_DEC, GstBaseTransform)

G_END_DECLS

#endif
