// placeholder, being written
#include "gstcactiv4l2.h"
#include "gstcactitrigger.h"
