// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// The Aravis (GenICam: GigE Vision, USB3 Vision) capture backend of cactisrc. Internal to the plugin.

#ifndef GST_CACTI_ARAVIS_H
#define GST_CACTI_ARAVIS_H

#include <memory>

#include "gstcacticapture.h"

/* Opens settings.camera (an Aravis id such as Aravis-Fake-BAR01; empty: the first camera found),
   and sets TriggerMode, TriggerSource, ExposureTime(Abs), Gain, PixelFormat and the region as
   GenICam features. Returns NULL with @p error set on failure: GST_RESOURCE_ERROR_NOT_FOUND for a
   camera that does not exist, GST_RESOURCE_ERROR_SETTINGS naming a feature the camera lacks or a
   value it refuses. */
std::unique_ptr<CactiCapture> cacti_capture_new_aravis(const CactiCaptureSettings& settings, GError** error);

#endif
