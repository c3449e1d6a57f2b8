// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#ifndef OPENCV_CACTI_DICTIONARY_HPP
#define OPENCV_CACTI_DICTIONARY_HPP

#include <functional>
#include <vector>

#include <opencv2/core.hpp>

namespace cv {
namespace cacti {

//! @addtogroup cacti
//! @{

/** @brief An overcomplete dictionary of spatio-temporal patches: K atoms of w×h pixels over T
frames, for sparse coding (OMPSolver).

The atoms are the columns of a (w·h·T)×K CV_32F matrix, each of unit Euclidean norm. Element
(t·h + r)·w + c of a column is pixel (row r, column c) of frame t, so frame t of an atom is a
contiguous block of w·h values.

Dictionaries are plain values: copies share the atom matrix, like cv::Mat. They persist in OpenCV
FileStorage files (YAML, XML or JSON, optionally .gz) under the key `cacti_patch_dictionary`.
The project ships dictionaries of 7×7 patches for T = 8 and T = 10 (see shipped()).
*/
class CV_EXPORTS_W PatchDictionary
{
public:
    //! Reported after each K-SVD iteration: iteration 0 is the initial dictionary.
    typedef std::function<void(int iteration, double error)> TrainingCallback;

    //! An empty dictionary.
    CV_WRAP PatchDictionary();

    /** @brief A dictionary from its atoms, which are copied and scaled to unit norm.
    @param patchSize w×h, at least 1×1.
    @param frames T, at least 1.
    @param atoms (w·h·T)×K, K ≥ 1, single-channel float or integer; no column may be zero.
    Throws cv::Exception when the atoms' length does not match patchSize and frames, or a column
    is zero or not finite. */
    CV_WRAP PatchDictionary(Size patchSize, int frames, InputArray atoms);

    CV_WRAP bool empty() const;
    //! w×h, the spatial size of a patch.
    CV_WRAP Size patchSize() const;
    //! T, the number of frames an atom spans.
    CV_WRAP int frames() const;
    //! K, the number of atoms.
    CV_WRAP int atomCount() const;
    //! w·h·T, the length of one atom.
    CV_WRAP int atomLength() const;
    //! The (w·h·T)×K CV_32F matrix of unit-norm atoms (shared, do not modify).
    CV_WRAP Mat atoms() const;
    //! "7x7x8, 512 atoms": the shape that error messages and tools print.
    CV_WRAP String describe() const;

    /** @brief Free text stored with the dictionary, e.g. how it was trained. It is written and
    read back by save() and load(), and never interpreted. */
    CV_PROP_RW String note;

    /** @brief Reads a dictionary written by save(). Throws cv::Exception naming the file and what is
    missing or inconsistent (a key, the atoms' shape, a zero or non-finite atom). */
    CV_WRAP static PatchDictionary load(const String& filename);
    /** @brief Writes the dictionary. The atoms are stored as text; append "?base64" to the name
    (e.g. "dict.yml?base64") to store them exactly in a third of the space. */
    CV_WRAP void save(const String& filename) const;

    void write(FileStorage& fs) const;
    void read(const FileNode& node);

    /** @brief The dictionary shipped with the library for @p frames sub-frames: 7×7 patches,
    trained by K-SVD on the built-in card scenes (doc/solver_omp.md gives the command). It is
    compiled into the library, so no data files need to be found at run time. Throws
    cv::Exception listing the shipped T values when there is none for @p frames. */
    CV_WRAP static PatchDictionary shipped(int frames);
    //! The T values for which shipped() has a dictionary, ascending.
    CV_WRAP static std::vector<int> shippedFrames();

    /** @brief Learns a dictionary by K-SVD (Aharon, Elad and Bruckstein 2006) from patches of
    video frames.

    @p samples patches of @p patchSize × @p frames are drawn at random positions from @p video
    (seeded by @p seed), where consecutive frames in time order form clips of @p clipLength frames
    (0: all frames are one clip), and no patch spans two clips. Atom 0 is the constant patch and is
    kept fixed, so every patch's brightness costs one atom; the others start as distinct random
    training patches with their mean removed. Each iteration codes every patch with at most
    @p sparsity atoms by orthogonal matching pursuit, then replaces every other atom in turn by the
    leading left singular vector (cv::SVD) of the error of the patches that use it, updating their
    coefficients with it. Atoms that no patch uses are replaced by the worst-represented patch.

    @param video frames, single-channel, any depth, at least @p patchSize; the frames of one clip
    share a size, different clips may differ.
    @param patchSize w×h of a patch.
    @param frames T, the frames an atom spans.
    @param atoms K ≥ 2.
    @param sparsity atoms per training patch, 1..K.
    @param iterations K-SVD iterations (0 returns the initial dictionary).
    @param seed of the patch positions and of the initial atoms.
    @param samples training patches, at least K.
    @param clipLength frames per clip, at least T, or 0.
    @param callback receives (iteration, relative error ||X − DZ||_F / ||X||_F over the training
    patches X) for the initial dictionary and after each iteration's atom updates.
    */
    static PatchDictionary train(InputArrayOfArrays video, Size patchSize, int frames, int atoms,
                                 int sparsity, int iterations, uint64 seed = 0, int samples = 10000,
                                 int clipLength = 0, const TrainingCallback& callback = TrainingCallback());

private:
    Mat atoms_;
    Size patchSize_;
    int frames_;
};

CV_EXPORTS void write(FileStorage& fs, const String& name, const PatchDictionary& dictionary);
CV_EXPORTS void read(const FileNode& node, PatchDictionary& dictionary,
                     const PatchDictionary& defaultValue = PatchDictionary());

//! @}

}  // namespace cacti
}  // namespace cv

#endif
