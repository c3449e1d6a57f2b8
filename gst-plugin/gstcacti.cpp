// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include <gst/gst.h>

#include "gstcacticamera.h"
#include "gstcacticapturelog.h"
#include "gstcactidec.h"
#include "gstcactienc.h"
#include "gstcactisrc.h"

static gboolean plugin_init(GstPlugin* plugin)
{
    return gst_element_register(plugin, "cactidec", GST_RANK_NONE, GST_TYPE_CACTI_DEC) &&
           gst_element_register(plugin, "cactienc", GST_RANK_NONE, GST_TYPE_CACTI_ENC) &&
           gst_element_register(plugin, "cactisrc", GST_RANK_NONE, GST_TYPE_CACTI_SRC) &&
           gst_element_register(plugin, "cacticamera", GST_RANK_NONE, GST_TYPE_CACTI_CAMERA) &&
           gst_element_register(plugin, "cacticapturelog", GST_RANK_NONE, GST_TYPE_CACTI_CAPTURE_LOG);
}

GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, cacti,
                  "Coded aperture compressive temporal imaging (compressive high-speed video)", plugin_init,
                  VERSION, "BSD", GST_PACKAGE_NAME, GST_PACKAGE_ORIGIN)
