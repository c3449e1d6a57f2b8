// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include <opencv2/core/utils/filesystem.hpp>

#include <map>
#include <mutex>

#include "embedded_dictionaries.hpp"
#include "sparse_coding.hpp"

namespace cv {
namespace cacti {

namespace {

const char* const kNodeName = "cacti_patch_dictionary";

String shapeOf(Size patch, int frames)
{
    return format("%dx%dx%d", patch.width, patch.height, frames);
}

// The atoms as a CV_32F copy with unit-norm columns; throws naming the first bad column.
Mat unitAtoms(const Mat& atoms, Size patch, int frames)
{
    CV_CheckEQ(atoms.channels(), 1, "dictionary atoms must be a single-channel matrix");
    CV_Check(atoms.cols, !atoms.empty() && atoms.cols >= 1, "a dictionary needs at least one atom");
    const int length = patch.area() * frames;
    if (atoms.rows != length)
        CV_Error_(Error::StsBadSize, ("the dictionary's atoms have %d values, but %s patches need %d (w*h*T)",
                                      atoms.rows, shapeOf(patch, frames).c_str(), length));
    Mat f;
    atoms.convertTo(f, CV_32F);
    if (!checkRange(f, true))
        CV_Error(Error::StsBadArg, "the dictionary's atoms contain NaN or Inf");
    for (int k = 0; k < f.cols; k++) {
        const double n = norm(f.col(k));
        if (!(n > 0))
            CV_Error_(Error::StsBadArg, ("dictionary atom %d is zero", k));
        f.col(k).convertTo(f.col(k), CV_32F, 1.0 / n);
    }
    return f;
}

}  // namespace

PatchDictionary::PatchDictionary() : frames_(0) {}

PatchDictionary::PatchDictionary(Size patchSize, int frames, InputArray atoms) : frames_(0)
{
    CV_CheckGE(patchSize.width, 1, "the dictionary's patch width must be at least 1");
    CV_CheckGE(patchSize.height, 1, "the dictionary's patch height must be at least 1");
    CV_CheckGE(frames, 1, "the dictionary's T (frames per atom) must be at least 1");
    atoms_ = unitAtoms(atoms.getMat(), patchSize, frames);
    patchSize_ = patchSize;
    frames_ = frames;
}

bool PatchDictionary::empty() const
{
    return atoms_.empty();
}
Size PatchDictionary::patchSize() const
{
    return patchSize_;
}
int PatchDictionary::frames() const
{
    return frames_;
}
int PatchDictionary::atomCount() const
{
    return atoms_.cols;
}
int PatchDictionary::atomLength() const
{
    return atoms_.rows;
}
Mat PatchDictionary::atoms() const
{
    return atoms_;
}

String PatchDictionary::describe() const
{
    if (empty())
        return "empty";
    return format("%s, %d atoms", shapeOf(patchSize_, frames_).c_str(), atomCount());
}

void PatchDictionary::write(FileStorage& fs) const
{
    CV_Check(frames_, !empty(), "cannot write an empty dictionary");
    fs << "patch_width" << patchSize_.width;
    fs << "patch_height" << patchSize_.height;
    fs << "frames" << frames_;
    fs << "atom_count" << atomCount();
    if (!note.empty())
        fs << "note" << note;
    fs << "atoms" << atoms_;
}

void PatchDictionary::read(const FileNode& node)
{
    if (node.empty() || !node.isMap())
        CV_Error(Error::StsParseError,
                 "a dictionary node must be a map with keys patch_width, patch_height, frames, atoms");
    for (const char* key : {"patch_width", "patch_height", "frames", "atoms"})
        if (node[key].empty())
            CV_Error_(Error::StsParseError, ("the dictionary is missing the key '%s'", key));
    for (const char* key : {"patch_width", "patch_height", "frames"})
        if (!node[key].isInt())
            CV_Error_(Error::StsParseError, ("the dictionary's '%s' is not an integer", key));
    int w = 0, h = 0, T = 0;
    node["patch_width"] >> w;
    node["patch_height"] >> h;
    node["frames"] >> T;
    Mat atoms;
    try {
        node["atoms"] >> atoms;
    } catch (const cv::Exception& e) {
        CV_Error_(Error::StsParseError,
                  ("the dictionary's 'atoms' is not a readable matrix: %s", e.err.c_str()));
    }
    if (atoms.empty())
        CV_Error(Error::StsParseError, "the dictionary's 'atoms' is not a matrix, or empty");
    if (!node["atom_count"].empty()) {
        const int count = (int)node["atom_count"];
        if (count != atoms.cols)
            CV_Error_(Error::StsParseError,
                      ("the dictionary's atom_count is %d, but 'atoms' has %d columns", count, atoms.cols));
    }
    PatchDictionary d(Size(w, h), T, atoms);
    if (!node["note"].empty())
        node["note"] >> d.note;
    *this = d;
}

PatchDictionary PatchDictionary::load(const String& filename)
{
    // Checked first: FileStorage logs its own complaint about a missing file, beside this exception.
    if (!utils::fs::exists(filename) || utils::fs::isDirectory(filename))
        CV_Error_(Error::StsObjectNotFound, ("cannot load a dictionary from '%s': cannot open dictionary file '%s'",
                                             filename.c_str(), filename.c_str()));
    PatchDictionary d;
    try {
        FileStorage fs(filename, FileStorage::READ);
        if (!fs.isOpened())
            CV_Error_(Error::StsObjectNotFound, ("cannot open dictionary file '%s'", filename.c_str()));
        d.read(fs[kNodeName]);
    } catch (const cv::Exception& e) {
        CV_Error_(e.code == Error::StsObjectNotFound ? e.code : Error::StsParseError,
                  ("cannot load a dictionary from '%s': %s", filename.c_str(), e.err.c_str()));
    }
    return d;
}

void PatchDictionary::save(const String& filename) const
{
    CV_Check(frames_, !empty(), "cannot save an empty dictionary");
    FileStorage fs(filename, FileStorage::WRITE);
    if (!fs.isOpened())
        CV_Error_(Error::StsError, ("cannot write dictionary file '%s'", filename.c_str()));
    fs << kNodeName << "{";
    write(fs);
    fs << "}";
}

std::vector<int> PatchDictionary::shippedFrames()
{
    std::vector<int> out;
    for (int i = 0; i < detail::kEmbeddedDictionaryCount; i++)
        out.push_back(detail::kEmbeddedDictionaries[i].frames);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

PatchDictionary PatchDictionary::shipped(int frames)
{
    // Parsed once per T: a shipped dictionary is about a megabyte of YAML.
    static std::mutex lock;
    static std::map<int, PatchDictionary> parsed;
    std::lock_guard<std::mutex> guard(lock);
    auto found = parsed.find(frames);
    if (found != parsed.end())
        return found->second;
    for (int i = 0; i < detail::kEmbeddedDictionaryCount; i++) {
        const detail::EmbeddedDictionary& e = detail::kEmbeddedDictionaries[i];
        if (e.frames != frames)
            continue;
        PatchDictionary d;
        try {
            FileStorage fs(String((const char*)e.data, e.size), FileStorage::READ | FileStorage::MEMORY);
            d.read(fs[kNodeName]);
        } catch (const cv::Exception& ex) {
            CV_Error_(Error::StsInternal,
                      ("the shipped dictionary %s is corrupt: %s", e.name, ex.err.c_str()));
        }
        CV_CheckEQ(d.frames(), frames, "a shipped dictionary's T must match its file name");
        parsed[frames] = d;
        return d;
    }
    String known;
    for (int t : shippedFrames())
        known += (known.empty() ? "" : ", ") + std::to_string(t);
    CV_Error_(Error::StsObjectNotFound,
              ("no shipped dictionary for T=%d (shipped: T=%s); train one with cacti_train_dictionary and "
               "set OMPSolver::Params::dictionary",
               frames, known.empty() ? "none" : known.c_str()));
}

namespace {

/* K-SVD on N training patches (rows of X, n values each) with K atoms, kept as the rows of Dt so
   that an atom is contiguous. Sparse codes are kept as at most s (atom, coefficient) pairs per
   patch, and the residual R = X − Z·Dt explicitly: an atom update then reads and writes only the
   rows of the patches that use the atom. */
class KSVD
{
public:
    static const int kKrylov = 3;

    KSVD(const Mat& X, int K, int sparsity, RNG& rng)
        : X_(X), N_(X.rows), n_(X.cols), K_(K), s_(sparsity), Dt_(K, X.cols, CV_32F),
          index_((size_t)N_ * sparsity), coef_((size_t)N_ * sparsity), used_(N_)
    {
        initialise(rng);
        double xx = 0;
        for (int i = 0; i < N_; i++)
            xx += X_.row(i).dot(X_.row(i));
        xNorm_ = std::sqrt(xx);
    }

    //! Codes every patch, returns the relative error.
    double sparseCode()
    {
        Mat G, alpha;
        gemm(Dt_, Dt_, 1.0, noArray(), 0.0, G, GEMM_2_T);
        gemm(X_, Dt_, 1.0, noArray(), 0.0, alpha, GEMM_2_T);
        R_.create(N_, n_, CV_32F);
        parallel_for_(Range(0, N_), [&](const Range& range) {
            detail::GramCholesky chol(s_);
            std::vector<float> c(K_);
            std::vector<uchar> chosen(K_);
            std::vector<double> g(s_), b(s_), z(s_);
            std::vector<int> S(s_);
            for (int i = range.start; i < range.end; i++)
                codeOne(i, G, alpha.ptr<float>(i), chol, c, chosen, g, b, z, S);
        });
        return error();
    }

    //! Replaces every atom but the constant one in turn; returns the relative error.
    double updateAtoms()
    {
        // Which (patch, slot) pairs use each atom, in patch order.
        std::vector<std::vector<int>> users(K_);
        for (int i = 0; i < N_; i++)
            for (int j = 0; j < used_[i]; j++)
                users[index_[(size_t)i * s_ + j]].push_back(i * s_ + j);
        // Donors for unused atoms, by their error before this pass; each patch donates once.
        std::vector<double> rowError(N_);
        for (int i = 0; i < N_; i++)
            rowError[i] = R_.row(i).dot(R_.row(i));
        Mat E;
        for (int k = 1; k < K_; k++) {
            const std::vector<int>& who = users[k];
            float* d = Dt_.ptr<float>(k);
            if (who.empty()) {
                replaceUnused(k, rowError);
                continue;
            }
            const int m = (int)who.size();
            E.create(m, n_, CV_32F);
            for (int q = 0; q < m; q++) {
                const int i = who[q] / s_;
                const float z = coef_[who[q]];
                const float* r = R_.ptr<float>(i);
                float* e = E.ptr<float>(q);
                for (int p = 0; p < n_; p++)
                    e[p] = r[p] + z * d[p];
            }
            Mat atom(1, n_, CV_32F);
            std::vector<float> z(m);
            if (!leadingPair(E, d, atom, z))
                continue;
            if (!(norm(atom) > 0) || !checkRange(atom))
                continue;
            // Keep the atom's orientation, so that coefficients do not flip sign between iterations.
            const float* a = atom.ptr<float>();
            double dot = 0;
            for (int p = 0; p < n_; p++)
                dot += (double)a[p] * d[p];
            const float sign = dot < 0 ? -1.f : 1.f;
            for (int p = 0; p < n_; p++)
                d[p] = sign * a[p];
            for (int q = 0; q < m; q++) {
                const float zq = sign * z[q];
                coef_[who[q]] = zq;
                const float* e = E.ptr<float>(q);
                float* r = R_.ptr<float>(who[q] / s_);
                for (int p = 0; p < n_; p++)
                    r[p] = e[p] - zq * d[p];
            }
        }
        return error();
    }

    /* The best rank-1 fit σ·u·vᵀ of the patches' error E (m×n, a row per patch): vᵀ is the new atom
       and σ·u its coefficients. An exact SVD of E costs O(m·n·min(m, n)), milliseconds to a tenth
       of a second per atom with LAPACK, which over hundreds of atoms makes an iteration minutes long.
       The leading pair is instead taken from cv::SVD of E restricted to the Krylov space
       {d, EᵀE d, (EᵀE)² d} of the current atom d (Rayleigh-Ritz): it costs a few passes over E, and
       since d is in that space the fit is never worse than the current one: an update cannot raise
       the training error. The current atom is already close to the leading vector after the first
       iteration, and three dimensions then match the exact vector closely (doc/solver_omp.md). */
    bool leadingPair(const Mat& E, const float* d, Mat& atom, std::vector<float>& z) const
    {
        const int m = E.rows;
        Mat basis(kKrylov, n_, CV_64F);
        Mat current(1, n_, CV_64F);
        for (int p = 0; p < n_; p++)
            current.at<double>(p) = d[p];
        Mat E64;
        E.convertTo(E64, CV_64F);
        for (int j = 0; j < kKrylov; j++) {
            // Gram-Schmidt against the earlier directions, twice for stability.
            for (int pass = 0; pass < 2; pass++)
                for (int i = 0; i < j; i++)
                    current -= basis.row(i).dot(current) * basis.row(i);
            const double len = norm(current);
            if (!(len > 1e-12)) {
                if (j == 0)
                    return false;
                basis = basis.rowRange(0, j).clone();
                break;
            }
            current *= 1.0 / len;
            current.copyTo(basis.row(j));
            if (j + 1 < kKrylov)
                current = (E64 * current.t()).t() * E64;  // EᵀE applied, as a row
        }
        Mat B = E64 * basis.t();  // m×k: E in the Krylov basis
        Mat w, u, vt;
        SVD::compute(B, w, u, vt);
        const double sigma = w.at<double>(0);
        if (!(sigma > 0))
            return false;
        Mat lead = vt.row(0) * basis;  // back to n values
        lead.convertTo(atom, CV_32F, 1.0 / norm(lead));
        for (int q = 0; q < m; q++)
            z[q] = (float)(sigma * u.at<double>(q, 0));
        return true;
    }

    Mat atoms() const { return Dt_.t(); }

private:
    /* Atom 0 is the constant patch. The others are distinct random patches with their mean removed:
       raw patches would all lean towards the constant one, and start out nearly parallel. */
    void initialise(RNG& rng)
    {
        Dt_.row(0).setTo(Scalar::all(1.0 / std::sqrt((double)n_)));
        std::vector<int> order(N_);
        for (int i = 0; i < N_; i++)
            order[i] = i;
        for (int i = N_ - 1; i > 0; i--)
            std::swap(order[i], order[rng.uniform(0, i + 1)]);
        const double peak = norm(X_, NORM_INF);
        int k = 1;
        for (int i = 0; i < N_ && k < K_; i++) {
            Mat d = Dt_.row(k);
            X_.row(order[i]).copyTo(d);
            d -= mean(d)[0];
            const double len = norm(d);
            if (len > 1e-3 * peak) {  // not a flat patch
                d *= 1.0 / len;
                k++;
            }
        }
        for (; k < K_; k++) {  // too few textured patches: random directions, mean removed
            Mat d = Dt_.row(k);
            rng.fill(d, RNG::NORMAL, 0, 1);
            d -= mean(d)[0];
            d *= 1.0 / norm(d);
        }
    }

    // Batch OMP (Rubinstein et al. 2008): the correlations follow from the Gram matrix G = DᵀD.
    void codeOne(int i, const Mat& G, const float* alpha, detail::GramCholesky& chol, std::vector<float>& c,
                 std::vector<uchar>& chosen, std::vector<double>& g, std::vector<double>& b,
                 std::vector<double>& z, std::vector<int>& S)
    {
        std::copy(alpha, alpha + K_, c.begin());
        std::fill(chosen.begin(), chosen.end(), 0);
        chol.reset();
        int count = 0;
        while (count < s_) {
            int best = -1;
            float bestValue = 0;
            for (int k = 0; k < K_; k++)
                if (!chosen[k] && std::abs(c[k]) > bestValue) {
                    bestValue = std::abs(c[k]);
                    best = k;
                }
            if (best < 0)
                break;
            for (int j = 0; j < count; j++)
                g[j] = G.at<float>(S[j], best);
            if (!chol.append(g.data(), G.at<float>(best, best)))
                break;
            chosen[best] = 1;
            S[count] = best;
            b[count] = alpha[best];
            count++;
            chol.solve(b.data(), z.data());
            std::copy(alpha, alpha + K_, c.begin());
            for (int j = 0; j < count; j++) {
                const float* Gj = G.ptr<float>(S[j]);
                const float zj = (float)z[j];
                for (int k = 0; k < K_; k++)
                    c[k] -= zj * Gj[k];
            }
        }
        used_[i] = count;
        float* r = R_.ptr<float>(i);
        X_.row(i).copyTo(R_.row(i));
        for (int j = 0; j < count; j++) {
            index_[(size_t)i * s_ + j] = S[j];
            coef_[(size_t)i * s_ + j] = (float)z[j];
            const float* d = Dt_.ptr<float>(S[j]);
            const float zj = (float)z[j];
            for (int p = 0; p < n_; p++)
                r[p] -= zj * d[p];
        }
    }

    // An atom no patch uses takes the direction of the patch represented worst.
    void replaceUnused(int k, std::vector<double>& rowError)
    {
        int worst = -1;
        double worstError = 0;
        for (int i = 0; i < N_; i++)
            if (rowError[i] > worstError) {
                worstError = rowError[i];
                worst = i;
            }
        if (worst < 0)
            return;
        rowError[worst] = -1;
        Mat d = Dt_.row(k);
        R_.row(worst).copyTo(d);
        d -= mean(d)[0];
        const double len = norm(d);
        if (len > 0)
            d *= 1.0 / len;
        else
            Dt_.row(0).copyTo(d);  // never chosen again: a copy of the constant atom adds nothing
    }

    // ||R||_F / ||X||_F, summed in patch order so that it does not depend on the thread count.
    double error() const
    {
        double rr = 0;
        for (int i = 0; i < N_; i++)
            rr += R_.row(i).dot(R_.row(i));
        return xNorm_ > 0 ? std::sqrt(rr) / xNorm_ : 0.0;
    }

    const Mat X_;
    const int N_, n_, K_, s_;
    Mat Dt_, R_;
    std::vector<int> index_;
    std::vector<float> coef_;
    std::vector<int> used_;
    double xNorm_;
};

}  // namespace

PatchDictionary PatchDictionary::train(InputArrayOfArrays video, Size patchSize, int frames, int atoms,
                                       int sparsity, int iterations, uint64 seed, int samples, int clipLength,
                                       const TrainingCallback& callback)
{
    CV_Check(video.kind(), video.isMatVector() || video.isUMatVector() || video.isVector(),
             "training video must be given as an array of frames (std::vector<cv::Mat>)");
    CV_CheckGE(patchSize.width, 1, "the patch width must be at least 1");
    CV_CheckGE(patchSize.height, 1, "the patch height must be at least 1");
    CV_CheckGE(frames, 1, "T (frames per atom) must be at least 1");
    CV_CheckGE(atoms, 2, "a trained dictionary needs at least 2 atoms (the constant one and another)");
    CV_CheckGE(sparsity, 1, "the training sparsity must be at least 1");
    CV_CheckLE(sparsity, atoms, "the training sparsity must not exceed the number of atoms");
    CV_CheckGE(iterations, 0, "the number of K-SVD iterations must be >= 0");
    CV_CheckGE(samples, atoms, "K-SVD needs at least as many training patches as atoms");
    CV_CheckGE(clipLength, 0, "clipLength must be >= 0 (0: all frames are one clip)");
    const int count = (int)video.total();
    CV_CheckGE(count, frames, "the training video must have at least T frames");
    const int clip = clipLength > 0 ? clipLength : count;
    CV_CheckGE(clip, frames, "clipLength must be at least T, or a patch would span two clips");
    std::vector<Mat> v(count);
    for (int f = 0; f < count; f++) {
        const Mat m = video.getMat(f);
        CV_CheckEQ(m.channels(), 1, "training frames must be single-channel");
        if (f % clip > 0 && m.size() != v[f - 1].size())
            CV_Error_(Error::StsBadSize,
                      ("training frame %d is %dx%d, but the frame before it in its clip is %dx%d", f, m.cols,
                       m.rows, v[f - 1].cols, v[f - 1].rows));
        if (m.cols < patchSize.width || m.rows < patchSize.height)
            CV_Error_(Error::StsBadSize, ("training frame %d (%dx%d) is smaller than the %dx%d patches", f,
                                          m.cols, m.rows, patchSize.width, patchSize.height));
        m.convertTo(v[f], CV_32F);
        if (!checkRange(v[f], true))
            CV_Error_(Error::StsBadArg, ("training frame %d contains NaN or Inf", f));
    }

    std::vector<int> starts;  // first frames of the T-frame windows inside one clip
    for (int t0 = 0; t0 + frames <= count; t0++)
        if (t0 / clip == (t0 + frames - 1) / clip)
            starts.push_back(t0);
    RNG rng(seed);
    const int w = patchSize.width, h = patchSize.height, n = w * h * frames;
    Mat X(samples, n, CV_32F);
    for (int i = 0; i < samples; i++) {
        const int t0 = starts[rng.uniform(0, (int)starts.size())];
        const Size size = v[t0].size();
        const int r0 = rng.uniform(0, size.height - h + 1), c0 = rng.uniform(0, size.width - w + 1);
        float* x = X.ptr<float>(i);
        for (int t = 0; t < frames; t++)
            for (int r = 0; r < h; r++) {
                const float* src = v[t0 + t].ptr<float>(r0 + r) + c0;
                std::copy(src, src + w, x + (size_t)(t * h + r) * w);
            }
    }

    KSVD ksvd(X, atoms, sparsity, rng);
    double e = ksvd.sparseCode();
    if (callback)
        callback(0, e);
    for (int it = 1; it <= iterations; it++) {
        if (it > 1)
            ksvd.sparseCode();
        e = ksvd.updateAtoms();
        if (callback)
            callback(it, e);
    }
    return PatchDictionary(patchSize, frames, ksvd.atoms());
}

void write(FileStorage& fs, const String& name, const PatchDictionary& dictionary)
{
    fs.startWriteStruct(name, FileNode::MAP);
    dictionary.write(fs);
    fs.endWriteStruct();
}

void read(const FileNode& node, PatchDictionary& dictionary, const PatchDictionary& defaultValue)
{
    if (node.empty())
        dictionary = defaultValue;
    else
        dictionary.read(node);
}

}  // namespace cacti
}  // namespace cv
