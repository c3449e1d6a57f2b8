// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_HPP
#define OPENCV_CACTI_HPP

#include <opencv2/cacti/calibration_file.hpp>
#include <opencv2/cacti/capture_log.hpp>
#include <opencv2/cacti/cls.hpp>
#include <opencv2/cacti/desci.hpp>
#include <opencv2/cacti/dictionary.hpp>
#include <opencv2/cacti/dnn_denoiser.hpp>
#include <opencv2/cacti/gaptv.hpp>
#include <opencv2/cacti/admmtv.hpp>
#include <opencv2/cacti/pnp.hpp>
#include <opencv2/cacti/denoiser.hpp>
#include <opencv2/cacti/fiducial_fit.hpp>
#include <opencv2/cacti/fista.hpp>
#include <opencv2/cacti/l1ls.hpp>
#include <opencv2/cacti/mask.hpp>
#include <opencv2/cacti/mask_design.hpp>
#include <opencv2/cacti/mask_projection.hpp>
#include <opencv2/cacti/measured_masks.hpp>
#include <opencv2/cacti/omp.hpp>
#include <opencv2/cacti/quality.hpp>
#include <opencv2/cacti/scene.hpp>
#include <opencv2/cacti/sensing.hpp>
#include <opencv2/cacti/simulation.hpp>
#include <opencv2/cacti/solver.hpp>
#include <opencv2/cacti/synthetic.hpp>

/** @defgroup cacti Coded aperture compressive temporal imaging

A camera exposes once while a binary mask translates in front of the sensor, so each pixel
integrates T sub-frames weighted by the mask: \f$y = \sum_t M_t \odot x_t\f$. This module designs
the masks, applies the sensing operator Φ and its adjoint, and reconstructs the T frames from one
coded image @cite Koller2015 @cite Llull2013.

Library design, which every algorithm obeys:
- Frames are single-channel CV_32F; CV_64F runs the same code in float64 as a reference.
- Inputs are validated with CV_Check*: a bad argument throws cv::Exception that names it.
- No solver returns NaN or Inf for finite input; pixels that are never open are filled by the prior.
- Work is split over rows with cv::parallel_for_, and reductions are summed in a fixed order, so
  results do not depend on the thread count's scheduling.
- Solvers share one interface (cv::cacti::Solver): stop criteria, a per-iteration callback and a
  time budget that keeps the current estimate.
*/

#endif
