// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef GST_CACTI_SRC_H
#define GST_CACTI_SRC_H

#include <gst/base/gstpushsrc.h>
#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_CACTI_SRC (gst_cacti_src_get_type())
G_DECLARE_FINAL_TYPE(GstCactiSrc, gst_cacti_src, GST, CACTI_SRC, GstPushSrc)

G_END_DECLS

#endif
