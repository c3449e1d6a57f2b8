// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include "precomp.hpp"

#include <opencv2/cacti/dnn_denoiser.hpp>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <locale>
#include <sstream>

#include "io.hpp"
#include "iteration_monitor.hpp"
#include "parameters.hpp"

namespace cv {
namespace cacti {

StopCriteria::StopCriteria(int maxIterations_, double tolerance_, double timeBudget_)
    : maxIterations(maxIterations_), tolerance(tolerance_), timeBudget(timeBudget_)
{
}

void StopCriteria::read(const FileNode& node)
{
    if (!node["max_iterations"].empty())
        node["max_iterations"] >> maxIterations;
    if (!node["tolerance"].empty())
        node["tolerance"] >> tolerance;
    if (!node["time_budget"].empty())
        node["time_budget"] >> timeBudget;
}

void StopCriteria::write(FileStorage& fs) const
{
    fs << "max_iterations" << maxIterations;
    fs << "tolerance" << tolerance;
    fs << "time_budget" << timeBudget;
}

void write(FileStorage& fs, const String& name, const StopCriteria& stop)
{
    fs.startWriteStruct(name, FileNode::MAP);
    stop.write(fs);
    fs.endWriteStruct();
}

void read(const FileNode& node, StopCriteria& stop, const StopCriteria& defaultValue)
{
    stop = defaultValue;
    if (!node.empty())
        stop.read(node);
}

namespace detail {

void checkStopCriteria(const StopCriteria& stop)
{
    CV_CheckGE(stop.maxIterations, 0, "StopCriteria::maxIterations must be >= 0 (0 = no limit; key stop.max_iterations)");
    CV_Check(stop.tolerance, stop.tolerance >= 0 && std::isfinite(stop.tolerance),
             "StopCriteria::tolerance must be finite and >= 0 (0 = off; key stop.tolerance)");
    CV_Check(stop.timeBudget, stop.timeBudget >= 0 && std::isfinite(stop.timeBudget),
             "StopCriteria::timeBudget must be finite and >= 0 seconds (0 = none; key stop.time_budget)");
    if (stop.maxIterations == 0 && stop.timeBudget == 0)
        CV_Error(Error::StsBadArg,
                 "StopCriteria: zero iterations with no time budget would never stop; set maxIterations "
                 "or timeBudget");
}

IterationMonitor::IterationMonitor(const StopCriteria& stop, const IterationCallback& callback,
                                   const std::vector<Mat>& groundTruth, double peak)
    : stop_(stop), callback_(callback), groundTruth_(groundTruth), peak_(peak), outputScale_(1.0),
      start_(getTickCount()), excluded_(0), iteration_(0), residual_(0.0), reason_(STOP_MAX_ITERATIONS)
{
}

double IterationMonitor::elapsed() const
{
    return (double)(getTickCount() - start_ - excluded_) / getTickFrequency();
}

bool IterationMonitor::wantsProgressOfNext() const
{
    return callback_ || stop_.tolerance > 0 || nextIsLikelyLast();
}

bool IterationMonitor::wantsResidualOfNext() const
{
    return callback_ || nextIsLikelyLast();
}

bool IterationMonitor::nextIsLikelyLast() const
{
    return nextIsLastByLimit() || (stop_.timeBudget > 0 && elapsed() + lastDuration_ >= stop_.timeBudget);
}

bool IterationMonitor::nextIsLastByLimit() const
{
    return stop_.maxIterations > 0 && iteration_ + 1 >= stop_.maxIterations;
}

bool IterationMonitor::next(double residual, double change, const Volume& estimate)
{
    iteration_++;
    residual_ = residual;
    const double seconds = elapsed();
    lastDuration_ = seconds - lastEnd_;
    lastEnd_ = seconds;
    if (callback_) {
        const int64 pause = getTickCount();
        IterationInfo info;
        info.iteration = iteration_;
        info.elapsedSeconds = seconds;
        info.residual = residual;
        info.change = change;
        info.psnr = std::numeric_limits<double>::quiet_NaN();
        if (!groundTruth_.empty()) {
            std::vector<Mat> frames(estimate.frames);
            for (int t = 0; t < estimate.frames; t++)
                frames[t] = outputScale_ == 1.0 ? estimate.frame(t) : Mat(estimate.frame(t) * outputScale_);
            info.psnr = videoPSNR(groundTruth_, frames, peak_);
        }
        const bool goOn = callback_(info);
        excluded_ += getTickCount() - pause;
        if (!goOn) {
            reason_ = STOP_CALLBACK;
            return false;
        }
    }
    if (stop_.maxIterations > 0 && iteration_ >= stop_.maxIterations) {
        reason_ = STOP_MAX_ITERATIONS;
        return false;
    }
    if (stop_.tolerance > 0 && change < stop_.tolerance) {
        reason_ = STOP_TOLERANCE;
        return false;
    }
    if (stop_.timeBudget > 0 && seconds >= stop_.timeBudget) {
        reason_ = STOP_TIME_BUDGET;
        return false;
    }
    return true;
}

SolveReport IterationMonitor::report() const
{
    SolveReport r;
    r.iterations = iteration_;
    r.seconds = elapsed();
    r.residual = residual_;
    r.stopReason = reason_;
    r.hotPixels = hotPixels_;
    return r;
}

}  // namespace detail

namespace {

// Every solver Solver::create knows, by its short lower-case name, in the order names() lists them.
struct RegisteredSolver
{
    const char* name;
    Ptr<Solver> (*create)();
};

const RegisteredSolver kSolvers[] = {
    {"cls", [] { return Ptr<Solver>(CLSSolver::create()); }},
    {"gaptv", [] { return Ptr<Solver>(GAPTVSolver::create()); }},
    {"admmtv", [] { return Ptr<Solver>(ADMMTVSolver::create()); }},
    {"fista", [] { return Ptr<Solver>(FISTASolver::create()); }},
    {"omp", [] { return Ptr<Solver>(OMPSolver::create()); }},
    {"pnp-nlm", [] { return detail::createPnPSolver(NLMDenoiser::create(), "pnp-nlm"); }},
    {"pnp-tv", [] { return detail::createPnPSolver(TVDenoiser::create(), "pnp-tv"); }},
    // New solvers go last: cactidec's solver enum takes its values from these positions.
    {"l1ls", [] { return Ptr<Solver>(L1LSSolver::create()); }},
    // Needs its network first (getMissingKey() is "denoiser.model").
    {"pnp-dnn", [] { return detail::createPnPSolver(DnnDenoiser::create(), "pnp-dnn"); }},
    {"desci", [] { return Ptr<Solver>(DeSCISolver::create()); }},
};

}  // namespace

Ptr<Solver> Solver::create(const String& name)
{
    for (const RegisteredSolver& s : kSolvers)
        if (name == s.name)
            return s.create();
    String known;
    for (const String& n : names())
        known += (known.empty() ? "" : ", ") + n;
    CV_Error_(Error::StsBadArg, ("unknown solver '%s'; known solvers: %s", name.c_str(), known.c_str()));
}

namespace {

/* Keys that write() stores as 0/1 but that mean yes/no: FileStorage has no boolean type, so the
   text alone cannot tell them from counts, and a count of 2 must not pass for "on". */
const char* const kBooleanKeys[] = {"accelerated", "temporal_dct"};

bool isBooleanKey(const std::string& key)
{
    for (const char* k : kBooleanKeys)
        if (key == k)
            return true;
    return false;
}

std::string trimmed(const std::string& s)
{
    const char* space = " \t\r\n";
    const size_t first = s.find_first_not_of(space);
    if (first == std::string::npos)
        return std::string();
    return s.substr(first, s.find_last_not_of(space) - first + 1);
}

size_t skipDigits(const std::string& s, size_t i)
{
    while (i < s.size() && s[i] >= '0' && s[i] <= '9')
        i++;
    return i;
}

bool isIntegerText(const std::string& s)
{
    const size_t begin = !s.empty() && (s[0] == '+' || s[0] == '-') ? 1 : 0;
    const size_t end = skipDigits(s, begin);
    return end > begin && end == s.size();
}

/* Plain decimal notation only: strtod would also take hexadecimal and words, and it follows the
   locale, which in a GStreamer application may well use ',' for the decimal point. */
bool isDecimalText(const std::string& s)
{
    size_t i = !s.empty() && (s[0] == '+' || s[0] == '-') ? 1 : 0;
    const size_t intEnd = skipDigits(s, i);
    size_t digits = intEnd - i;
    i = intEnd;
    if (i < s.size() && s[i] == '.') {
        const size_t fracEnd = skipDigits(s, i + 1);
        digits += fracEnd - (i + 1);
        i = fracEnd;
    }
    if (digits == 0)
        return false;
    if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        size_t j = i + 1;
        if (j < s.size() && (s[j] == '+' || s[j] == '-'))
            j++;
        const size_t expEnd = skipDigits(s, j);
        if (expEnd == j)
            return false;
        i = expEnd;
    }
    return i == s.size();
}

bool isNonFiniteWord(std::string s)
{
    if (!s.empty() && (s[0] == '+' || s[0] == '-'))
        s = s.substr(1);
    if (!s.empty() && s[0] == '.')  // YAML spells them .nan and .inf
        s = s.substr(1);
    for (char& c : s)
        c = (char)std::tolower((unsigned char)c);
    return s == "nan" || s == "inf" || s == "infinity";
}

[[noreturn]] void badValue(const std::string& key, const std::string& value, const char* expected)
{
    CV_Error_(Error::StsBadArg, ("solver parameters: %s=%s: %s", key.c_str(), value.c_str(), expected));
}

// One parsed "key=value", of the type the solver's own write() gave the key.
struct Setting
{
    std::string key;  //!< "lambda", or "stop.max_iterations" for a member of a group
    std::string value;  //!< as given, for messages
    int type;  //!< FileNode::INT, REAL or STRING
    int integer;
    double real;
};

Setting parseSetting(const std::string& key, const std::string& value, const FileNode& current)
{
    Setting s;
    s.key = key;
    s.value = value;
    s.type = current.type();
    s.integer = 0;
    s.real = 0;
    if (value.empty())
        badValue(key, value, "no value");
    const std::string member = key.substr(key.rfind('.') + 1);
    if (s.type == FileNode::INT && isBooleanKey(member)) {
        if (value == "1" || value == "true")
            s.integer = 1;
        else if (value != "0" && value != "false")
            badValue(key, value, "expected 0 or 1 (or false or true)");
    } else if (s.type == FileNode::INT) {
        if (!isIntegerText(value))
            badValue(key, value, isDecimalText(value) ? "must be an integer" : "not an integer");
        errno = 0;
        const long long v = std::strtoll(value.c_str(), nullptr, 10);
        if (errno == ERANGE || v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
            badValue(key, value, "out of the range of an int");
        s.integer = (int)v;
    } else if (s.type == FileNode::REAL) {
        if (isNonFiniteWord(value))
            badValue(key, value, "must be finite");
        if (!isDecimalText(value))
            badValue(key, value, "not a number");
        std::istringstream in(value);
        in.imbue(std::locale::classic());
        in >> s.real;
        if (in.fail())  // too large or too small for a double; which, the stream does not say
            badValue(key, value, "out of the range of a double");
        if (!std::isfinite(s.real))
            badValue(key, value, "must be finite");
    }
    // A string passes as given: the solver's read() knows which words it takes and names a wrong one.
    return s;
}

/* The keys text can set, each with the node write() gave it: top-level scalars, and the members of
   maps of scalars (the stop criteria) as "group.member". Anything else (a dictionary) is only read
   from files. */
void settableKeys(const FileNode& root, std::vector<std::pair<std::string, FileNode>>& out)
{
    for (const String& k : root.keys()) {
        if (k == "format" || k == "name")  // what Algorithm::write adds about the file, not parameters
            continue;
        const FileNode node = root[k];
        if (node.isInt() || node.isReal() || node.isString()) {
            out.emplace_back(k, node);
        } else if (node.isMap()) {
            bool scalars = true;
            for (const String& m : node.keys())
                scalars = scalars && (node[m].isInt() || node[m].isReal() || node[m].isString());
            if (scalars)
                for (const String& m : node.keys())
                    out.emplace_back(k + "." + m, node[m]);
        }
    }
}

// How a value in a file reads for messages: as written where it is text, else as a number.
std::string nodeText(const FileNode& node)
{
    if (node.isString())
        return node.string();
    if (node.isInt())
        return std::to_string((int)node);
    if (node.isReal()) {
        // YAML's spelling for the non-finite, and the shortest digits that read back the same.
        const double v = (double)node;
        if (std::isnan(v))
            return ".nan";
        if (std::isinf(v))
            return v > 0 ? ".inf" : "-.inf";
        for (int digits = 1;; digits++) {
            const std::string text = cv::format("%.*g", digits, v);
            if (digits >= 17 || std::strtod(text.c_str(), nullptr) == v)
                return text;
        }
    }
    return node.isMap() ? "(a map)" : node.isSeq() ? "(a list)" : "(empty)";
}

String keyList(const FileNode& known, const std::string& prefix)
{
    String list;
    for (const String& k : known.keys())
        if (k != "format" && k != "name")
            list += (list.empty() ? "" : ", ") + prefix + k;
    return list;
}

void checkScalar(const std::string& key, const FileNode& value, const FileNode& current)
{
    const std::string member = key.substr(key.rfind('.') + 1);
    const std::string text = nodeText(value);
    if (current.isInt() && isBooleanKey(member)) {
        if (!value.isInt() || ((int)value != 0 && (int)value != 1))
            badValue(key, text, "expected 0 or 1");
    } else if (current.isInt()) {
        if (value.isReal())
            badValue(key, text, "must be an integer");
        if (!value.isInt())
            badValue(key, text, "not an integer");
    } else if (current.isReal()) {
        if (value.isString() && isNonFiniteWord(value.string()))
            badValue(key, text, "must be finite");
        if (!value.isInt() && !value.isReal())
            badValue(key, text, "not a number");
        if (!std::isfinite((double)value))
            badValue(key, text, "must be finite");
    } else if (current.isString()) {
        if (!value.isString())
            badValue(key, text, "expected a word");
        detail::checkStorableString(value.string(), "solver parameters: '" + key + "'");
    }
}

}  // namespace

namespace detail {

void checkParameterNode(const FileNode& node, const FileNode& known, const String& owner,
                        const std::vector<String>& nested)
{
    if (!node.isMap())
        CV_Error_(Error::StsParseError, ("the parameters of %s must be a map of key: value, not %s", owner.c_str(),
                                         nodeText(node).c_str()));
    for (const String& key : node.keys()) {
        if (key == "format" || key == "name")  // what Algorithm::write adds about the file
            continue;
        if (std::find(nested.begin(), nested.end(), key) != nested.end())
            continue;
        const FileNode current = known[key];
        const FileNode value = node[key];
        if (current.empty())
            CV_Error_(Error::StsBadArg, ("%s has no parameter '%s'; it has %s", owner.c_str(), key.c_str(),
                                         keyList(known, "").c_str()));
        if (current.isMap()) {
            bool scalars = true;
            for (const String& m : current.keys())
                scalars = scalars && (current[m].isInt() || current[m].isReal() || current[m].isString());
            if (!scalars)  // a dictionary: its own reader knows its layout
                continue;
            if (!value.isMap())
                badValue(key, nodeText(value), "expected a map");
            for (const String& m : value.keys()) {
                if (current[m].empty())
                    CV_Error_(Error::StsBadArg,
                              ("%s has no parameter '%s.%s'; %s has %s", owner.c_str(), key.c_str(), m.c_str(),
                               key.c_str(), keyList(current, key + ".").c_str()));
                checkScalar(key + "." + m, value[m], current[m]);
            }
        } else if (current.isSeq()) {
            continue;
        } else {
            if (value.isMap() || value.isSeq())
                badValue(key, nodeText(value), "expected a single value");
            checkScalar(key, value, current);
        }
    }
}

}  // namespace detail

void setSolverParameters(Solver& solver, const String& keyValues)
{
    // The solver's own write() is the list of keys it reads, so a typo is caught instead of ignored.
    FileStorage current(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    solver.write(current);
    FileStorage known(current.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    std::vector<std::pair<std::string, FileNode>> keys;
    settableKeys(known.root(), keys);

    // Everything is parsed before anything is applied, so that a bad entry leaves the solver as it was.
    std::vector<Setting> settings;
    if (!trimmed(keyValues).empty()) {
        size_t start = 0;
        for (;;) {
            const size_t comma = keyValues.find(',', start);
            const size_t end = comma == std::string::npos ? keyValues.size() : comma;
            const std::string pair = trimmed(keyValues.substr(start, end - start));
            if (pair.empty())
                CV_Error_(Error::StsBadArg,
                          ("solver parameters '%s': an empty entry (two commas, or one at an end)",
                           keyValues.c_str()));
            const size_t eq = pair.find('=');
            const std::string key = eq == std::string::npos ? pair : trimmed(pair.substr(0, eq));
            if (eq == std::string::npos || key.empty())
                CV_Error_(Error::StsBadArg, ("solver parameters: '%s' is not key=value", pair.c_str()));
            const std::string value = trimmed(pair.substr(eq + 1));
            auto found = keys.begin();
            while (found != keys.end() && found->first != key)
                ++found;
            if (found == keys.end()) {
                String list;
                for (const auto& k : keys)
                    list += (list.empty() ? "" : ", ") + k.first;
                const FileNode whole = known.root()[key];
                if (whole.isMap() || whole.isSeq())
                    CV_Error_(Error::StsBadArg,
                              ("solver parameters: %s=%s: %s cannot be set as text; it has %s", key.c_str(),
                               value.c_str(), key.c_str(), list.c_str()));
                CV_Error_(Error::StsBadArg, ("solver %s has no parameter '%s'; it has %s",
                                             solver.getName().c_str(), key.c_str(), list.c_str()));
            }
            for (const Setting& s : settings)
                if (s.key == key)
                    CV_Error_(Error::StsBadArg, ("solver parameters: %s is given twice (%s=%s, %s=%s)",
                                                 key.c_str(), key.c_str(), s.value.c_str(), key.c_str(),
                                                 value.c_str()));
            settings.push_back(parseSetting(key, value, found->second));
            if (comma == std::string::npos)
                break;
            start = comma + 1;
        }
    }
    if (settings.empty())
        return;

    // Written through FileStorage rather than pasted into YAML text, so no value can inject other keys.
    FileStorage out(".yml", FileStorage::WRITE | FileStorage::MEMORY);
    std::vector<std::string> groups;
    for (const Setting& s : settings) {
        const size_t dot = s.key.find('.');
        const std::string group = dot == std::string::npos ? std::string() : s.key.substr(0, dot);
        if (!group.empty() && std::find(groups.begin(), groups.end(), group) == groups.end())
            groups.push_back(group);
    }
    auto writeValue = [&](const std::string& name, const Setting& s) {
        if (s.type == FileNode::INT)
            out << name << s.integer;
        else if (s.type == FileNode::REAL)
            out << name << s.real;
        else
            cv::write(out, name, s.value);  // a string through operator<< may open a structure: "}x"
    };
    for (const Setting& s : settings)
        if (s.key.find('.') == std::string::npos)
            writeValue(s.key, s);
    for (const std::string& g : groups) {
        out.startWriteStruct(g, FileNode::MAP);
        for (const Setting& s : settings)
            if (s.key.compare(0, g.size() + 1, g + ".") == 0)
                writeValue(s.key.substr(g.size() + 1), s);
        out.endWriteStruct();
    }
    FileStorage in(out.releaseAndGetString(), FileStorage::READ | FileStorage::MEMORY);
    // read() validates a whole copy of the parameters before it keeps any, so a rejection changes nothing.
    try {
        solver.read(in.root());
    } catch (const cv::Exception& e) {
        // CV_Check's message spans lines marked with '>'; one line reads better in a GStreamer error.
        std::string why;
        std::istringstream lines(e.err);
        for (std::string line; std::getline(lines, line);) {
            line = trimmed(line.substr(std::min(line.find_first_not_of("> "), line.size())));
            if (!line.empty())
                why += (why.empty() ? "" : " ") + line;
        }
        CV_Error_(e.code, ("solver parameters '%s': %s", keyValues.c_str(), why.c_str()));
    }
}

std::vector<String> Solver::names()
{
    std::vector<String> out;
    for (const RegisteredSolver& s : kSolvers)
        out.push_back(s.name);
    return out;
}

}  // namespace cacti
}  // namespace cv
