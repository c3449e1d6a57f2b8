"""cacti: coded-aperture compressive temporal imaging (compressive high-speed video).

The cv::cacti library from Python, in cv2's conventions: C++ names, numpy arrays in and out
(interchangeable with cv2 images), outputs returned rather than passed in, and cacti.error (a
RuntimeError) carrying the library's message.

    mask = cacti.Mask.shiftedNormalized((w, h), T, P, seed)
    y = cacti.sense(frames, mask)
    x = cacti.Solver.create("gaptv").reconstruct(y, mask)   # a list of T arrays
    cacti.videoPSNR(frames, x)
"""

from ._cacti import *  # noqa: F401,F403
from ._cacti import __doc__ as _library_doc  # noqa: F401
