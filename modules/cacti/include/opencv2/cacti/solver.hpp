// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_SOLVER_HPP
#define OPENCV_CACTI_SOLVER_HPP

#include <functional>
#include <vector>

#include <opencv2/cacti/mask.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief When an iterative solver stops. Whichever limit is reached first ends the solve, and the
current estimate is returned. An iteration limit or a time budget must be set: a tolerance alone
might never be met. */
struct CV_EXPORTS_W_SIMPLE StopCriteria
{
    CV_WRAP StopCriteria(int maxIterations = 0, double tolerance = 0.0, double timeBudget = 0.0);

    //! Iteration limit; 0 means none.
    CV_PROP_RW int maxIterations;
    //! Stop once the relative change of the estimate, ||x_k - x_{k-1}|| / ||x_k||, is below this; 0 means
    //! never.
    CV_PROP_RW double tolerance;
    //! Wall-clock budget in seconds, checked after every iteration; 0 means none.
    CV_PROP_RW double timeBudget;

    void read(const FileNode& node);
    void write(FileStorage& fs) const;
};

//! `fs << "stop" << stop`, as a map of the three limits.
CV_EXPORTS void write(FileStorage& fs, const String& name, const StopCriteria& stop);
//! Reads a map written by write(); keys it lacks keep @p defaultValue's limits.
CV_EXPORTS void read(const FileNode& node, StopCriteria& stop,
                     const StopCriteria& defaultValue = StopCriteria());

//! Why a solve ended.
enum StopReason {
    STOP_MAX_ITERATIONS = 0,  //!< StopCriteria::maxIterations reached
    STOP_TOLERANCE = 1,       //!< the estimate changed less than StopCriteria::tolerance
    STOP_TIME_BUDGET = 2,     //!< StopCriteria::timeBudget spent
    STOP_CALLBACK = 3,        //!< the iteration callback asked to stop
    STOP_CONVERGED = 4        //!< the solver reached an exact solution (e.g. a zero residual)
};

//! What a solver reports after each iteration.
struct CV_EXPORTS_W_SIMPLE IterationInfo
{
    CV_PROP_RW int iteration;          //!< 1 for the first iteration
    CV_PROP_RW double elapsedSeconds;  //!< since reconstruct() was called, including set-up
    CV_PROP_RW double residual;        //!< data misfit ||y - Φx|| / ||y|| (0 when y = 0)
    CV_PROP_RW double change;          //!< ||x_k - x_{k-1}|| / ||x_k||
    CV_PROP_RW double psnr;            //!< mean PSNR against the ground truth, or NaN when none was given
};

//! Called after each iteration; return false to stop the solve (the estimate so far is kept).
typedef std::function<bool(const IterationInfo&)> IterationCallback;

//! How the last reconstruct() ended.
struct CV_EXPORTS_W_SIMPLE SolveReport
{
    CV_PROP_RW int iterations;
    CV_PROP_RW double seconds;
    CV_PROP_RW double residual;
    CV_PROP_RW int stopReason;  //!< a StopReason
    /** Coded pixels left out of the data as hot: far brighter than every neighbour and than the
    frame's bright end, which no scene seen through a lens gives (doc/stability.md). */
    CV_PROP_RW int hotPixels;
};

/** @brief The interface every reconstruction algorithm implements: T frames from one coded image.

Solvers are created by name (Solver::create) or through their own class's create(Params). The
estimate is returned unclipped in the units of the coded image's frames.
*/
class CV_EXPORTS_W Solver : public Algorithm
{
public:
    /** @brief Recovers the T sub-frames of @p coded.
    @param coded the coded image, CV_32FC1 (CV_64FC1 computes everything in float64), of the mask's
    size, finite.
    @param mask the patterns that coded it.
    @param frames T frames of the coded image's depth.
    */
    CV_WRAP virtual void reconstruct(InputArray coded, const Mask& mask, OutputArrayOfArrays frames) = 0;

    //! Receives progress after every iteration. An empty function removes it.
    virtual void setIterationCallback(const IterationCallback& callback) = 0;

    /** @brief Ground truth for the PSNR in IterationInfo, for studies of accuracy against time.
    Pass an empty array to remove it. It is used only when it matches the solve's T and size. */
    CV_WRAP virtual void setGroundTruth(InputArrayOfArrays frames, double peak = 255.0) = 0;

    CV_WRAP virtual StopCriteria getStopCriteria() const = 0;
    CV_WRAP virtual void setStopCriteria(const StopCriteria& criteria) = 0;

    CV_WRAP virtual SolveReport getLastReport() const = 0;

    //! The short lower-case name Solver::create knows it by ("cls", ...).
    CV_WRAP virtual String getName() const = 0;

    /** @brief The setSolverParameters() key of the solver's regulariser weight ("lambda" for cls,
    "tv_weight" for gaptv), for front ends that offer one weight for every solver; an empty string
    when the solver has no single weight that text can set (omp counts atoms; a plug-and-play
    solver's prior strength lives in its Denoiser). */
    CV_WRAP virtual String getWeightKey() const = 0;

    /** @brief The setSolverParameters() key that must be set before reconstruct() can run, or an
    empty string when the solver runs as it is. `pnp-dnn` gives "denoiser.model" until it is given a
    network; every other solver Solver::create makes runs at its defaults. Front ends that run
    every solver skip, or ask for, the ones that give a key. */
    CV_WRAP virtual String getMissingKey() const { return String(); }

    //! A solver with default parameters by short name; throws cv::Exception listing the known names.
    CV_WRAP static Ptr<Solver> create(const String& name);

    //! The names Solver::create accepts.
    CV_WRAP static std::vector<String> names();
};

/** @brief Sets some of a solver's parameters from text: "key=value" pairs separated by commas, with
the keys its write() produces, e.g. "lambda=0.03,temporal_dct=0" for FISTA; a member of a group is
set as "group.member", e.g. "stop.max_iterations=50". Command lines and GStreamer properties pass
parameters this way.

Spaces around keys, values, '=' and ',' are ignored; an empty (or all-space) string sets nothing.
A value must be of the key's type, whole: a finite decimal number for a real (no NaN or Inf), a
decimal integer for an integer, 0, 1, false or true for a switch. Throws cv::Exception naming the
key and the value for a value that does not parse, a missing '=' or value, an empty entry, a key
given twice, a key the solver does not have (with the keys it has), or a value its parameters
reject. The whole string is checked before anything is set, so on an exception the solver's
parameters are as they were.
*/
CV_EXPORTS_W void setSolverParameters(Solver& solver, const String& keyValues);

//! @}

}  // namespace cacti
}  // namespace cv

#endif
