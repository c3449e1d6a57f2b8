// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// What the sample programs share: a strict command line, one-line errors, quiet reading of input
// files, writing frames, a comparison strip, medians, the summary lines.

#ifndef CACTI_SAMPLE_UTILS_HPP
#define CACTI_SAMPLE_UTILS_HPP

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#if defined(_WIN32)
#include <io.h>
#else
#include <unistd.h>
#endif

#include <opencv2/cacti.hpp>
#include <opencv2/core/utils/filesystem.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace cacti_samples {

/* cv::CommandLineParser reads only "--key=value"; this also accepts the usual "--key value" by joining
   the two, for every key but the flags listed (and anything after a value that starts with '-'
   and is not a number). */
inline std::vector<std::string> joinOptionValues(int argc, char** argv, const std::vector<std::string>& flags)
{
    std::vector<std::string> out;
    for (int i = 0; i < argc; i++) {
        std::string a = argv[i];
        const bool option = i > 0 && a.size() > 1 && a[0] == '-' && a.find('=') == std::string::npos;
        if (option && i + 1 < argc) {
            const std::string name = a.substr(a.find_first_not_of('-'));
            const std::string next = argv[i + 1];
            const bool nextIsValue =
                !next.empty() &&
                (next[0] != '-' ||
                 (next.size() > 1 && (std::isdigit((unsigned char)next[1]) || next[1] == '.')));
            if (std::find(flags.begin(), flags.end(), name) == flags.end() && nextIsValue) {
                out.push_back(a + "=" + next);
                i++;
                continue;
            }
        }
        out.push_back(a);
    }
    return out;
}

/* The edit distance of @p a and @p b, ignoring case, where swapping two neighbouring letters counts
   as one edit (the optimal string alignment distance): the measure for "did you mean". */
inline int editDistance(const std::string& a, const std::string& b)
{
    const size_t n = a.size(), m = b.size();
    std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
    for (size_t i = 0; i <= n; i++)
        d[i][0] = (int)i;
    for (size_t j = 0; j <= m; j++)
        d[0][j] = (int)j;
    auto lower = [](char c) { return (char)std::tolower((unsigned char)c); };
    for (size_t i = 1; i <= n; i++)
        for (size_t j = 1; j <= m; j++) {
            const int cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1]))
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    return d[n][m];
}

//! How a key is typed: "-T" for a one-letter name, "--iterations" for a longer one.
inline std::string optionSpelling(const std::string& name)
{
    return (name.size() == 1 ? "-" : "--") + name;
}

/* A CommandLineParser over joinOptionValues' arguments (which it keeps alive) that is strict about
   what it was given. CommandLineParser itself ignores an option that is not one of its keys and
   reads a value option typed without a value as "true", so "--itertions 5" would run with the
   default and "--scene" alone would look for a folder named "true". This checks every argument
   against the keys string first, and error() says what is wrong (runSample prints it):
   - an option that is none of the keys (with the nearest key when one is close: a typo);
   - an argument that is not an option, beyond the keys' positional (@) ones;
   - a value option without its value, and a flag with one (a key whose default is true or false
     may go without a value: it then means true);
   - an option given twice, under the same or another of its names (-T and --frames).
   It also remembers what was typed, so that a program can refuse an option that would not apply
   (forbid, allowOnly): CommandLineParser::has() is true for every key with a default, so it cannot
   tell an option the user typed from its default. */
class ArgumentParser
{
public:
    ArgumentParser(int argc, char** argv, const char* keys,
                   const std::vector<std::string>& flags = {"help", "h", "usage", "?"})
        : args_(joinOptionValues(argc, argv, flags))
    {
        for (std::string& a : args_)
            pointers_.push_back(&a[0]);
        parser_.reset(new cv::CommandLineParser((int)pointers_.size(), pointers_.data(), keys));
        readKeys(keys);
        checkArguments(flags);
    }
    cv::CommandLineParser& operator*() { return *parser_; }
    cv::CommandLineParser* operator->() { return parser_.get(); }

    //! The first thing wrong with the command line itself, or an empty string.
    const std::string& error() const { return error_; }

    //! Whether the user typed @p key under any of its names (-T or --frames for "{T frames | ...}").
    bool typed(const std::string& key) const { return !spelling(key).empty(); }

    //! The option as the user typed it ("-T", "--frames"), for messages; empty when not typed.
    std::string spelling(const std::string& key) const
    {
        const int k = keyIndex(key);
        CV_Assert(k >= 0 && "the name of one of the program's keys");
        for (const Typed& t : typed_)
            if (t.key == k)
                return t.spelling;
        return std::string();
    }

    //! If @p key was typed: the error "SPELLING WHY", e.g. "-T does not apply with --scene: ...".
    void forbid(const std::string& key, const std::string& why) const
    {
        if (typed(key))
            CV_Error_(cv::Error::StsBadArg, ("%s %s", spelling(key).c_str(), why.c_str()));
    }

    //! forbid() for every typed option but help and @p allowed.
    void allowOnly(const std::vector<std::string>& allowed, const std::string& why) const
    {
        for (const Typed& t : typed_) {
            const std::vector<std::string>& names = keys_[t.key].names;
            const bool ok = std::find(names.begin(), names.end(), "help") != names.end() ||
                            std::any_of(allowed.begin(), allowed.end(), [&](const std::string& a) {
                                CV_Assert(keyIndex(a) >= 0 && "the name of one of the program's keys");
                                return keyIndex(a) == t.key;
                            });
            if (!ok)
                CV_Error_(cv::Error::StsBadArg, ("%s %s", t.spelling.c_str(), why.c_str()));
        }
    }

private:
    struct Key
    {
        std::vector<std::string> names;  // without the '@' of a positional key
        std::string defaultValue;
        bool positional;
    };
    struct Typed
    {
        int key;
        std::string spelling;
    };

    static std::string trim(const std::string& s)
    {
        const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
        return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
    }

    // "{name alias | default | help}..." as CommandLineParser reads it.
    void readKeys(const std::string& keys)
    {
        for (size_t open = keys.find('{'); open != std::string::npos; open = keys.find('{', open + 1)) {
            const size_t close = keys.find('}', open);
            const std::string entry = keys.substr(open + 1, close - open - 1);
            const size_t bar = entry.find('|'), bar2 = entry.find('|', bar + 1);
            Key k;
            k.positional = false;
            std::istringstream names(entry.substr(0, bar));
            for (std::string n; names >> n;) {
                if (n[0] == '@') {
                    k.positional = true;
                    n = n.substr(1);
                }
                k.names.push_back(n);
            }
            k.defaultValue = bar == std::string::npos ? "" : trim(entry.substr(bar + 1, bar2 - bar - 1));
            keys_.push_back(k);
            if (close == std::string::npos)
                break;
            open = close;
        }
    }

    int keyIndex(const std::string& name) const
    {
        for (size_t k = 0; k < keys_.size(); k++)
            if (std::find(keys_[k].names.begin(), keys_[k].names.end(), name) != keys_[k].names.end())
                return (int)k;
        return -1;
    }

    // The typo " (did you mean --iterations?)" of @p name, or nothing when no key is close.
    std::string suggestion(const std::string& name) const
    {
        /* Up to a quarter of the letters may differ (at least one, at most three), so "itertions" and
           "sise" find their keys; a name of one or two letters only matches one that differs in case. */
        const int limit = name.size() <= 2 ? 0 : std::max(1, std::min(3, (int)name.size() / 4));
        std::string best;
        int bestDistance = limit + 1;
        for (const Key& k : keys_)
            for (const std::string& n : k.names) {
                const int d = editDistance(name, n);
                if (!k.positional && d < bestDistance)
                    best = n, bestDistance = d;
            }
        return best.empty() ? std::string(" (see --help)") : "; did you mean " + optionSpelling(best) + "?";
    }

    void fail(const std::string& message)
    {
        if (error_.empty())
            error_ = message;
    }

    void checkArguments(const std::vector<std::string>& flags)
    {
        int positionals = 0, positionalKeys = 0;
        for (const Key& k : keys_)
            positionalKeys += k.positional ? 1 : 0;
        for (size_t i = 1; i < args_.size(); i++) {
            const std::string& a = args_[i];
            // "-5" or "-.5" where no option took it is a value, not an option.
            const bool option =
                a.size() > 1 && a[0] == '-' && !std::isdigit((unsigned char)a[1]) && a[1] != '.';
            if (!option) {
                if (++positionals > positionalKeys)
                    fail("unexpected argument '" + a + "'" +
                         (positionalKeys == 0 ? std::string(" (this program takes options only; see --help)")
                                              : std::string(" (see --help)")));
                continue;
            }
            const size_t eq = a.find('=');
            const std::string spelling = a.substr(0, eq);
            // CommandLineParser takes one or two dashes.
            const std::string name = spelling.substr(spelling.size() > 2 && spelling[1] == '-' ? 2 : 1);
            const int k = keyIndex(name);
            if (k < 0 || keys_[k].positional) {
                fail("unknown option '" + spelling + "'" + suggestion(name));
                continue;
            }
            const std::vector<std::string>& names = keys_[k].names;
            const bool flag = std::any_of(names.begin(), names.end(), [&](const std::string& n) {
                return std::find(flags.begin(), flags.end(), n) != flags.end();
            });
            const std::string& d = keys_[k].defaultValue;
            if (flag && eq != std::string::npos)
                fail(spelling + " takes no value");
            else if (!flag && (eq == std::string::npos || eq + 1 == a.size()) && d != "true" && d != "false")
                fail(spelling + " needs a value");
            for (const Typed& t : typed_)
                if (t.key == k)
                    fail(t.spelling == spelling
                             ? spelling + " is given twice"
                             : t.spelling + " and " + spelling + " are the same option, given twice");
            typed_.push_back({k, spelling});
        }
    }

    std::vector<std::string> args_;
    std::vector<char*> pointers_;
    std::unique_ptr<cv::CommandLineParser> parser_;
    std::vector<Key> keys_;
    std::vector<Typed> typed_;
    std::string error_;
};

/* parser.get<T>(name), but a value that does not parse (--iterations abc) is an error, not a silent
   0 that would be reported as some other problem later. */
template <typename T> T option(const cv::CommandLineParser& parser, const std::string& name)
{
    const T value = parser.get<T>(name);
    if (!parser.check())
        CV_Error_(cv::Error::StsBadArg, ("%s: '%s' is not a valid value", optionSpelling(name).c_str(),
                                         parser.get<std::string>(name).c_str()));
    return value;
}

//! An integer option of at least @p least, or an error that names it.
inline int integerOption(const cv::CommandLineParser& parser, const std::string& name, int least)
{
    const int v = option<int>(parser, name);
    if (v < least)
        CV_Error_(cv::Error::StsBadArg,
                  ("%s must be at least %d, not %d", optionSpelling(name).c_str(), least, v));
    return v;
}

/* A message on one line, for "NAME: error: MESSAGE". OpenCV's CV_Check messages span lines, each
   marked '>' ("MSG (expected: 'a <= b'), where", "'a' is 12", "must be less than or equal to",
   "'b' is 10"): they become "MSG ('a' is 12, 'b' is 10)", without the values of literals ("'1' is
   1"), also where a caller put its context before them ("cannot load X: > MSG ..."). Other text has
   its lines joined. */
inline std::string oneLine(const std::string& text)
{
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        for (size_t at = line.find(": > "); at != std::string::npos; at = line.find(": > ", at))
            line.erase(at + 2, 2);
        const size_t start = line.find_first_not_of("> \t\r");
        const size_t end = line.find_last_not_of(" \t\r");
        if (start != std::string::npos)
            lines.push_back(line.substr(start, end - start + 1));
    }
    if (lines.empty())
        return text;
    const std::string where = "), where";
    const size_t expected = lines[0].find(" (expected: ");
    std::string out;
    if (expected != std::string::npos && lines[0].size() > where.size() &&
        lines[0].compare(lines[0].size() - where.size(), where.size(), where) == 0) {
        std::string values;
        for (size_t i = 1; i < lines.size(); i++) {
            const size_t is = lines[i].find("' is ");
            const bool literal =
                is != std::string::npos && lines[i].substr(1, is - 1) == lines[i].substr(is + 5);
            if (lines[i][0] == '\'' && !literal)
                values += (values.empty() ? "" : ", ") + lines[i];
        }
        out = lines[0].substr(0, expected) + (values.empty() ? "" : " (" + values + ")");
    } else {
        for (const std::string& l : lines)
            out += (out.empty() ? "" : " ") + l;
    }
    return out;
}

/* What went wrong, on one line. OpenCV 4.6's FileStorage reports a parse error with its text where
   the function's name belongs and the function's name as the message ("processSpecialDouble"): the
   text ("FILE(LINE): Bad format of floating-point constant") is taken from where it is. */
inline std::string errorText(const cv::Exception& e)
{
    const size_t colon = e.func.find("): ");
    if (e.code == cv::Error::StsParseError && colon != std::string::npos && e.func.find('(') < colon)
        return oneLine(e.func);
    return oneLine(e.err);
}

/* Runs @p read with OpenCV's log and the process's stderr silenced, and restores both, also when it
   throws. Reading a missing or corrupt file makes OpenCV log "Can't open file" and libpng print
   "libpng error: ..." on stderr ahead of the exception that says the same, which the program reports
   on its one line. Only for reading input: nothing the program itself prints goes through here. */
template <typename F> auto quietly(F read) -> decltype(read())
{
    struct Silence
    {
#if defined(_WIN32)
        static int duplicate(int fd) { return _dup(fd); }
        static void redirect(int from, int to) { _dup2(from, to); }
        static int openNull() { return _open("NUL", _O_WRONLY); }
        static void closeFd(int fd) { _close(fd); }
#else
        static int duplicate(int fd) { return ::dup(fd); }
        static void redirect(int from, int to) { ::dup2(from, to); }
        static int openNull() { return ::open("/dev/null", O_WRONLY); }
        static void closeFd(int fd) { ::close(fd); }
#endif
        int saved;
        cv::utils::logging::LogLevel level;
        Silence() : level(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT))
        {
            std::fflush(stderr);
            saved = duplicate(2);
            const int null = openNull();
            if (saved >= 0 && null >= 0)
                redirect(null, 2);
            if (null >= 0)
                closeFd(null);
        }
        ~Silence()
        {
            std::fflush(stderr);
            if (saved >= 0) {
                redirect(saved, 2);
                closeFd(saved);
            }
            cv::utils::logging::setLogLevel(level);
        }
    } silence;
    return read();
}

//! cv::imread, quietly: an empty Mat for a file that is missing or cannot be decoded.
inline cv::Mat readImage(const std::string& path, int flags)
{
    return quietly([&] { return cv::imread(path, flags); });
}

//! The library's check of a normalized design's open count, 1 <= P <= T (P = T is the open aperture),
//! made on a 1x1 design so that a program can refuse a bad P before it renders or writes anything.
inline void checkOpenCount(int T, int P)
{
    cv::cacti::Mask::shiftedNormalized(cv::Size(1, 1), T, P);
}

/* Whether a --params value names a FileStorage file (.yml, .yaml, .xml, .json, .gz), not key=value
   text: text has an '=', even when its value is a file (dictionary=my.yml). */
inline bool isParameterFile(const std::string& spec)
{
    if (spec.find('=') != std::string::npos)
        return false;
    const size_t dot = spec.rfind('.');
    const std::string ext = dot == std::string::npos ? "" : spec.substr(dot);
    return ext == ".yml" || ext == ".yaml" || ext == ".xml" || ext == ".json" || ext == ".gz";
}

inline cv::FileStorage openParameterFile(const std::string& path)
{
    cv::FileStorage fs;
    try {
        quietly([&] { fs.open(path, cv::FileStorage::READ); });
    } catch (const cv::Exception& e) {
        // OpenCV 4.6 reads YAML only after the "%YAML:1.0" line that FileStorage writes first, and
        // says "Input file is invalid" of a file without it.
        std::ifstream in(path);
        std::string first;
        std::getline(in, first);
        const bool yaml = path.size() > 4 && (path.compare(path.size() - 4, 4, ".yml") == 0 ||
                                              path.compare(path.size() - 5, 5, ".yaml") == 0);
        if (yaml && first.compare(0, 5, "%YAML") != 0)
            CV_Error_(cv::Error::StsParseError,
                      ("cannot read the parameter file '%s': it does not begin with %%YAML:1.0, which "
                       "OpenCV's YAML reader needs",
                       path.c_str()));
        CV_Error_(cv::Error::StsParseError,
                  ("cannot read the parameter file '%s': %s", path.c_str(), errorText(e).c_str()));
    }
    if (!fs.isOpened())
        CV_Error_(cv::Error::StsObjectNotFound, ("cannot open the parameter file '%s'", path.c_str()));
    return fs;
}

// The items of a comma-separated list, trimmed; an empty item is an error.
inline std::vector<std::string> splitList(const std::string& text)
{
    std::vector<std::string> items;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        const size_t a = item.find_first_not_of(" \t"), b = item.find_last_not_of(" \t");
        if (a == std::string::npos)
            CV_Error_(cv::Error::StsBadArg, ("empty item in the list '%s'", text.c_str()));
        items.push_back(item.substr(a, b - a + 1));
    }
    return items;
}

/* The parameter keys a --params value sets ("lambda", "stop.max_iterations"), so that a program can
   refuse an option of its own that sets the same parameter: one of the two would be ignored. */
inline std::vector<std::string> solverParameterKeys(const std::string& spec)
{
    std::vector<std::string> keys;
    if (isParameterFile(spec)) {
        const cv::FileStorage fs = openParameterFile(spec);
        const cv::FileNode root = fs.root();
        if (!root.isMap())
            return keys;
        for (const cv::String& k : root.keys()) {
            if (root[k].isMap())
                for (const cv::String& m : root[k].keys())
                    keys.push_back(k + "." + m);
            else
                keys.push_back(k);
        }
        return keys;
    }
    std::istringstream in(spec);
    for (std::string pair; std::getline(in, pair, ',');) {
        std::string key = pair.substr(0, pair.find('='));
        const size_t a = key.find_first_not_of(" \t"), b = key.find_last_not_of(" \t");
        if (a != std::string::npos)
            keys.push_back(key.substr(a, b - a + 1));
    }
    return keys;
}

/* --params takes a FileStorage file (.yml, .yaml, .xml, .json) of the solver's parameters, as its
   write() produces, or inline "key=value,key=value" pairs with the same keys. */
inline void applySolverParams(cv::cacti::Solver& solver, const std::string& spec)
{
    if (!isParameterFile(spec)) {
        cv::cacti::setSolverParameters(solver, spec);
        return;
    }
    const cv::FileStorage fs = openParameterFile(spec);
    try {
        solver.read(fs.root());
    } catch (const cv::Exception& e) {
        CV_Error_(e.code, ("the parameter file '%s': %s", spec.c_str(), errorText(e).c_str()));
    }
}

/* What every sample's main() does around its own work: --help prints the usage and returns 0; a
   command line that ArgumentParser refused is printed as "NAME: error: MESSAGE" on stderr and
   returns 2; a cv::Exception or another std::exception from @p body is printed the same way, on
   one line, after what was already printed, and returns 1. Otherwise it returns what @p body
   returns. */
template <typename Body> int runSample(const char* name, ArgumentParser& arguments, Body body)
{
    cv::CommandLineParser& parser = *arguments;
    if (parser.has("help")) {
        parser.printMessage();
        return 0;
    }
    if (!arguments.error().empty()) {
        std::fprintf(stderr, "%s: error: %s\n", name, arguments.error().c_str());
        return 2;
    }
    try {
        return body();
    } catch (const cv::Exception& e) {
        std::fflush(stdout);
        std::fprintf(stderr, "%s: error: %s\n", name, errorText(e).c_str());
    } catch (const std::exception& e) {
        std::fflush(stdout);
        std::fprintf(stderr, "%s: error: %s\n", name, oneLine(e.what()).c_str());
    }
    return 1;
}

//! --threads N: cv::setNumThreads(N), unless N is -1 (OpenCV's default).
inline void applyThreadsOption(const cv::CommandLineParser& parser)
{
    const int threads = option<int>(parser, "threads");
    if (threads >= 0)
        cv::setNumThreads(threads);
}

//! The names Solver::create knows, separated by spaces, for --help.
inline std::string solverList()
{
    std::string s;
    for (const cv::String& n : cv::cacti::Solver::names())
        s += n + " ";
    return s;
}

inline double median(std::vector<double> v)
{
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

//! An 8-bit view of a frame in 0..peak (clipped).
inline cv::Mat toDisplay(const cv::Mat& frame, double peak)
{
    cv::Mat out;
    cv::cacti::frameToImage(frame, out, peak, CV_8U);
    return out;
}

inline void writeImage(const std::string& path, const cv::Mat& image)
{
    // An encoder that cannot write logs why before it returns false; the error below says it once.
    if (!quietly([&] { return cv::imwrite(path, image); }))
        CV_Error_(cv::Error::StsError, ("cannot write '%s'", path.c_str()));
}

//! Writes frames as <dir>/<prefix>NNN.png, numbered from @p first, at @p depth (cacti::frameToImage).
inline void writeFrames(const std::string& dir, const std::string& prefix, const std::vector<cv::Mat>& frames,
                        int first, double peak, int depth = CV_8U)
{
    for (size_t i = 0; i < frames.size(); i++) {
        cv::Mat image;
        cv::cacti::frameToImage(frames[i], image, peak, depth);
        writeImage(cv::format("%s/%s%03d.png", dir.c_str(), prefix.c_str(), first + (int)i), image);
    }
}

/* One measurement side by side: the coded image (scaled to its own maximum), then a row of ground
   truth frames (when given) above a row of reconstructed ones. */
inline cv::Mat comparisonStrip(const cv::Mat& coded, const std::vector<cv::Mat>& truth,
                               const std::vector<cv::Mat>& estimate, double peak)
{
    double maxCoded = 0;
    cv::minMaxLoc(coded, nullptr, &maxCoded);
    const cv::Mat codedView = toDisplay(coded, std::max(maxCoded, 1e-9));
    std::vector<cv::Mat> rows;
    for (const std::vector<cv::Mat>* set : {&truth, &estimate}) {
        if (set->empty())
            continue;
        std::vector<cv::Mat> tiles;
        for (const cv::Mat& f : *set)
            tiles.push_back(toDisplay(f, peak));
        cv::Mat row;
        cv::hconcat(tiles, row);
        rows.push_back(row);
    }
    cv::Mat frames;
    cv::vconcat(rows, frames);
    cv::Mat left(frames.rows, codedView.cols, CV_8U, cv::Scalar(0));
    codedView.copyTo(left.rowRange(0, std::min(codedView.rows, frames.rows)));
    cv::Mat strip;
    cv::hconcat(left, frames, strip);
    return strip;
}

/* The fixed summary that scripts parse: PSNR and SSIM lines only with ground truth. */
inline void printSummary(bool haveTruth, double psnr, double ssim, double msPerMeasurement)
{
    if (haveTruth) {
        std::printf("mean PSNR: %.2f dB\n", psnr);
        std::printf("mean SSIM: %.4f\n", ssim);
    }
    std::printf("time per measurement: %.1f ms (median)\n", msPerMeasurement);
}

inline void makeDirectory(const std::string& dir)
{
    if (!cv::utils::fs::createDirectories(dir))
        CV_Error_(cv::Error::StsError, ("cannot create the output folder '%s'", dir.c_str()));
}

}  // namespace cacti_samples

#endif
