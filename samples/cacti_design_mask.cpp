// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

// Designs a coded-aperture mask and writes what a print shop and the later tools need: the pattern
// as a PNG (one pixel per cell), as an SVG in micrometres, and design.yml, which holds the mask
// (Mask::load reads it) and the parameters that reproduce it and place it on the sensor
// (doc/printing_a_mask.md).

#include <cmath>
#include <fstream>
#include <sstream>

#include "mask_design_file.hpp"

using namespace cv;
using namespace cacti_samples;

static const char* const keys =
    "{help h usage ?  |          | print this help}"
    "{design          | shifted_normalized | mask design (slm_random slm_normalized shifted_random "
    "shifted_normalized)}"
    "{size            | 256x256  | sensor area in cells (= sensor pixels), WxH or one number for a square}"
    "{width           |          | sensor width in cells (overrides --size)}"
    "{height          |          | sensor height in cells (overrides --size)}"
    "{T frames        | 10       | sub-frames per exposure}"
    "{P open          |          | normalized designs: sub-frames each pixel is open (default MaskDesign::defaultOpen(T), round(0.4 T))}"
    "{threshold       |          | random designs: a cell is open where an N(0,1) draw exceeds it (default "
    "0, "
    "half open)}"
    "{seed            |          | the design's seed (default MaskDesign::DEFAULT_SEED, the simulator's mask.seed)}"
    "{margin          |          | cells printed around the sensor area on each side (default "
    "MaskDesign::defaultMargin(), the simulator's margin)}"
    "{fiducials       | 32       | a fiducial mark every N rows and columns; 0 = none (32, the simulator's "
    "fiducials effect; the paper used 100)}"
    "{fiducial-arm    | 2        | half the size of a fiducial cross, in cells (see Mask::withFiducials)}"
    "{pitch-um        | 4.5      | cell pitch in micrometres (4.5, the reference sensor's pixel pitch)}"
    "{out             | cacti_mask | output folder}"
    "{verify          |          | check a folder this program wrote instead of designing a mask}"
    "{ideal           |          | with --verify: the sensor area must equal this mask (e.g. "
    "cacti_simulate's "
    "ideal_mask.yml)}";

namespace {


std::string um(double v)
{
    return format("%.10g", v);
}

// The largest 1, 2 or 5 times a power of ten that is at most @p limit.
double roundLength(double limit)
{
    const double decade = std::pow(10.0, std::floor(std::log10(limit)));
    for (double f : {5.0, 2.0, 1.0})
        if (f * decade <= limit)
            return f * decade;
    return decade;
}

bool isRandom(int kind)
{
    return kind == cacti::Mask::SLM_RANDOM || kind == cacti::Mask::SHIFTED_RANDOM;
}

std::string describe(const cacti::MaskDesign& d)
{
    std::string s = format("%s, sensor area %dx%d cells, T = %d, ", cacti::MaskDesign::designName(d.kind).c_str(),
                           d.sensor.width, d.sensor.height, d.frames);
    s += isRandom(d.kind) ? format("threshold %g", d.threshold) : format("P = %d", d.open);
    s += format(", seed %llu, margin %d cells, ", (unsigned long long)d.seed, d.margin);
    s += d.fiducialSpacing > 0 ? format("fiducials every %d cells (arm %d)", d.fiducialSpacing, d.fiducialArm)
                               : std::string("no fiducials");
    return s;
}

/* Open cells are the filled rectangles, so the drawing is the mask's clear area; the annotation (a
   scale bar and the dimensions) lies below the pattern, in its own group, outside the printed cells. */
void writeSvg(const std::string& path, const cacti::MaskDesign& d, const Mat& layer, const std::vector<Run>& runs)
{
    const double p = d.pitchUm;
    const double w = layer.cols * p, h = layer.rows * p;
    // Small enough that the longest annotation line fits the pattern's width.
    const double text = w / 90.0;
    const double strip = 7 * text;
    const double bar = roundLength(w / 4);
    std::ofstream out(path);
    if (!out)
        CV_Error_(Error::StsError, ("cannot write '%s'", path.c_str()));
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << um(w / 1000) << "mm\" height=\""
        << um((h + strip) / 1000) << "mm\" viewBox=\"0 0 " << um(w) << " " << um(h + strip) << "\">\n"
        << "<title>cacti mask: " << cacti::MaskDesign::designName(d.kind) << "</title>\n"
        << "<desc>" << describe(d) << ". " << layer.cols << "x" << layer.rows << " cells at " << um(p)
        << " um = " << um(w / 1000) << " x " << um(h / 1000)
        << " mm. Units: micrometres. Filled rectangles are "
        << "the open (clear) cells; everything else is opaque. The sensor area starts at cell ("
        << d.origin().x << ", " << d.origin().y
        << "). The group 'annotation' below the pattern is not part of the mask.</desc>\n"
        << "<g id=\"cells\" fill=\"#000\" shape-rendering=\"crispEdges\">\n";
    for (const Run& r : runs)
        out << "<rect x=\"" << um(r.col * p) << "\" y=\"" << um(r.row * p) << "\" width=\""
            << um(r.length * p) << "\" height=\"" << um(p) << "\"/>\n";
    out << "</g>\n";
    const double y = h + 1.5 * text;
    out << "<g id=\"annotation\" fill=\"#000\" font-family=\"sans-serif\" font-size=\"" << um(text) << "\">\n"
        << "<path d=\"M0 " << um(y) << "h" << um(bar) << "v" << um(text / 2) << "h" << um(-bar) << "z\"/>\n"
        << "<text x=\"" << um(bar + text / 2) << "\" y=\"" << um(y + text / 2) << "\">" << um(bar)
        << " \xc2\xb5m</text>\n"
        << "<text x=\"0\" y=\"" << um(y + 2.5 * text) << "\">" << layer.cols << " \xc3\x97 " << layer.rows
        << " cells at " << um(p) << " \xc2\xb5m = " << format("%.3f \xc3\x97 %.3f", w / 1000, h / 1000)
        << " mm; filled = open; sensor area from cell (" << d.origin().x << ", " << d.origin().y
        << ")</text>\n"
        << "<text x=\"0\" y=\"" << um(y + 4 * text) << "\">" << describe(d) << "</text>\n"
        << "</g>\n</svg>\n";
    if (!out.flush())
        CV_Error_(Error::StsError, ("cannot write '%s'", path.c_str()));
}


std::string layerFile(const std::string& dir, bool shifted, int t)
{
    return shifted ? dir + "/mask.png" : format("%s/mask_%02d.png", dir.c_str(), t);
}

int countOccurrences(const std::string& text, const std::string& what)
{
    int n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size()))
        n++;
    return n;
}

double attribute(const std::string& element, const std::string& name)
{
    const std::string key = " " + name + "=\"";
    const size_t at = element.find(key);
    if (at == std::string::npos)
        CV_Error_(Error::StsParseError,
                  ("mask.svg: an element lacks '%s': %s", name.c_str(), element.c_str()));
    return std::atof(element.c_str() + at + key.size());
}

// Reads a folder back through the same readers the other tools use, and checks that its files agree.
int verify(const std::string& dir, const std::string& idealPath)
{
    const std::string yml = dir + "/design.yml";
    // MaskDesign::load checks that the stored mask is the one the parameters design.
    const cacti::MaskDesign d = quietly([&] { return cacti::MaskDesign::load(yml); });
    const cacti::Mask stored = quietly([&] { return cacti::Mask::load(yml); });
    const bool shifted = stored.isShifted();
    std::printf("design.yml: %s; the mask is reproduced by its parameters\n", describe(d).c_str());
    const std::vector<Mat> expected = layers(stored);
    size_t openCells = 0, cells = 0;
    std::vector<Run> runs;
    for (int t = 0; t < (int)expected.size(); t++) {
        const std::string file = layerFile(dir, shifted, t);
        const Mat png = readImage(file, IMREAD_UNCHANGED);
        if (png.empty() || png.type() != CV_8UC1)
            CV_Error_(Error::StsError, ("'%s' is missing or not an 8-bit grey PNG", file.c_str()));
        if (png.size() != expected[t].size())
            CV_Error_(Error::StsError, ("'%s' is %dx%d; the design is %dx%d", file.c_str(), png.cols,
                                        png.rows, expected[t].cols, expected[t].rows));
        Mat back;
        png.convertTo(back, CV_32F, 1.0 / 255);
        if (norm(back, expected[t], NORM_INF) > 1e-6)
            CV_Error_(Error::StsError, ("'%s' differs from the mask in design.yml", file.c_str()));
        openCells += (size_t)countNonZero(png >= 128);
        cells += png.total();
        if (t == 0)
            runs = openRuns(back);
        std::printf("%s: %dx%d cells, matches design.yml\n", file.c_str(), png.cols, png.rows);
    }
    std::printf("png open cells: %zu of %zu (density %.4f)\n", openCells, cells, (double)openCells / cells);
    if (shifted) {
        std::ifstream in(dir + "/mask.svg");
        std::stringstream all;
        all << in.rdbuf();
        const std::string svg = all.str();
        const size_t root = svg.find("<svg ");
        if (!in || root == std::string::npos || svg.find("</svg>") == std::string::npos)
            CV_Error(Error::StsError, "mask.svg is missing or has no <svg> root");
        const std::string rootTag = svg.substr(root, svg.find('>', root) - root);
        const double p = d.pitchUm;
        if (rootTag.find("mm\"") == std::string::npos ||
            std::fabs(attribute(rootTag, "width") * 1000 - expected[0].cols * p) >
                1e-6 * expected[0].cols * p)
            CV_Error(Error::StsError, "mask.svg: the width is not the pattern's width in mm");
        // One rectangle per run, in order; positions in micrometres.
        size_t i = 0;
        for (size_t at = svg.find("<rect "); at != std::string::npos; at = svg.find("<rect ", at + 1), i++) {
            const std::string e = svg.substr(at, svg.find("/>", at) - at);
            if (i >= runs.size() || std::lround(attribute(e, "x") / p) != runs[i].col ||
                std::lround(attribute(e, "y") / p) != runs[i].row ||
                std::lround(attribute(e, "width") / p) != runs[i].length ||
                std::fabs(attribute(e, "height") - p) > 1e-6 * p)
                CV_Error_(Error::StsError, ("mask.svg: rectangle %zu is not the PNG's open run %zu", i, i));
        }
        if (i != runs.size())
            CV_Error_(Error::StsError,
                      ("mask.svg has %zu rectangles; the PNG has %zu open runs", i, runs.size()));
        std::printf("mask.svg: %d rects, one per open run of the PNG\n", countOccurrences(svg, "<rect "));
    }
    if (!idealPath.empty()) {
        const cacti::Mask ideal = quietly([&] { return cacti::Mask::load(idealPath); });
        const Point o = d.origin();
        if (ideal.frames() != d.frames || ideal.size() != d.sensor)
            CV_Error_(Error::StsError,
                      ("'%s' is %dx%d with T = %d; the design's sensor area is %dx%d with T = %d",
                       idealPath.c_str(), ideal.size().width, ideal.size().height, ideal.frames(),
                       d.sensor.width, d.sensor.height, d.frames));
        for (int t = 0; t < d.frames; t++)
            if (norm(ideal.pattern(t), stored.pattern(t)(Rect(Point(d.margin, d.margin), d.sensor)),
                     NORM_INF) != 0)
                CV_Error_(Error::StsError,
                          ("sub-frame %d of '%s' is not the design's sensor area at origin (%d, %d)", t,
                           idealPath.c_str(), o.x, o.y));
        std::printf("%s: equals the sensor area (origin %d, %d)\n", idealPath.c_str(), o.x, o.y);
    }
    std::printf("verified: %s\n", dir.c_str());
    return 0;
}

Size parseSize(const std::string& text)
{
    int w = 0, h = 0;
    char x = 0, extra = 0;
    const int n = std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra);
    if (n == 1)
        h = w;
    else if (n != 3 || (x != 'x' && x != 'X'))
        CV_Error_(Error::StsBadArg, ("--size: '%s' is not WxH or one number", text.c_str()));
    return Size(w, h);
}

}  // namespace

int main(int argc, char** argv)
{
    ArgumentParser arguments(argc, argv, keys);
    CommandLineParser& parser = *arguments;
    parser.about("cacti_design_mask: designs a coded-aperture mask and writes it for printing.\n"
                 "  cacti_design_mask --size 1920x1080 -T 10 -P 4 --out DIR\n"
                 "  cacti_design_mask --verify DIR [--ideal ideal_mask.yml]\n"
                 "Writes DIR/design.yml (the mask, which Mask::load reads, and its design parameters), "
                 "DIR/mask.png (one pixel per printed cell, 255 = open) and DIR/mask.svg (micrometres; the "
                 "filled rectangles are the open cells). An SLM design is displayed, not printed: it gets "
                 "one DIR/mask_NN.png per sub-frame and no SVG. The printed area is the sensor area plus "
                 "--margin cells on each side (plus T-1 columns for a shifted mask's travel), as "
                 "cacti_simulate prints it. See doc/printing_a_mask.md.");
    return runSample("cacti_design_mask", arguments, [&]() -> int {
        if (parser.has("verify")) {
            arguments.allowOnly({"verify", "ideal"},
                                "does not apply with --verify: the folder's design.yml gives the design");
            return verify(parser.get<String>("verify"),
                          parser.has("ideal") ? parser.get<String>("ideal") : "");
        }
        if (parser.has("ideal"))
            CV_Error(Error::StsBadArg, "--ideal goes with --verify");

        const std::string name = parser.get<String>("design");
        cacti::MaskDesign d;
        try {
            d.kind = cacti::MaskDesign::designKind(name);
        } catch (const cv::Exception& e) {
            CV_Error_(Error::StsBadArg, ("--design: %s", e.err.c_str()));
        }
        if (arguments.typed("width") && arguments.typed("height"))
            arguments.forbid("size", "does not apply with both --width and --height");
        d.sensor = parseSize(parser.get<String>("size"));
        if (parser.has("width"))
            d.sensor.width = option<int>(parser, "width");
        if (parser.has("height"))
            d.sensor.height = option<int>(parser, "height");
        if (d.sensor.width < 1 || d.sensor.height < 1)
            CV_Error_(Error::StsBadArg,
                      ("--size/--width/--height: the sensor area %dx%d must be at least 1x1 cells",
                       d.sensor.width, d.sensor.height));
        d.frames = option<int>(parser, "T");
        if (d.frames < 1)
            CV_Error_(Error::StsBadArg, ("-T: %d sub-frames; at least 1 is needed", d.frames));
        const bool random = isRandom(d.kind);
        if (random)
            arguments.forbid("P", format("applies to the normalized designs, not %s (use --threshold)",
                                         name.c_str()));
        else
            arguments.forbid("threshold",
                             format("applies to the random designs, not %s (use -P)", name.c_str()));
        // The library's Mask::design checks P (1 <= P <= T) when the mask is designed below.
        d.open = parser.has("P") ? option<int>(parser, "P") : cacti::MaskDesign::defaultOpen(d.frames);
        d.threshold = parser.has("threshold") ? option<double>(parser, "threshold") : 0.0;
        if (!std::isfinite(d.threshold))
            CV_Error(Error::StsBadArg, "--threshold must be finite");
        const double seed =
            parser.has("seed") ? option<double>(parser, "seed") : (double)cacti::MaskDesign::DEFAULT_SEED;
        if (!(seed >= 0 && seed <= 9007199254740992.0 && seed == std::floor(seed)))
            CV_Error_(Error::StsBadArg,
                      ("--seed: '%s' is not an integer in 0..2^53", parser.get<String>("seed").c_str()));
        d.seed = (uint64)seed;
        d.margin = parser.has("margin") ? option<int>(parser, "margin") : cacti::MaskDesign::defaultMargin(d.sensor);
        if (d.margin < 0)
            CV_Error_(Error::StsBadArg, ("--margin: %d cells; it must be >= 0", d.margin));
        d.fiducialSpacing = option<int>(parser, "fiducials");
        if (d.fiducialSpacing == 0)
            arguments.forbid("fiducial-arm", "does not apply with --fiducials 0: there are no fiducials");
        d.fiducialArm = d.fiducialSpacing > 0 ? option<int>(parser, "fiducial-arm") : 0;
        if (d.fiducialSpacing != 0 && d.fiducialSpacing < 4)
            CV_Error_(Error::StsBadArg,
                      ("--fiducials: %d rows; the spacing must be 0 (none) or at least 4", d.fiducialSpacing));
        if (d.fiducialSpacing > 0 && (d.fiducialArm < 0 || 2 * d.fiducialArm + 1 >= d.fiducialSpacing))
            CV_Error_(Error::StsBadArg,
                      ("--fiducial-arm: %d; it must be >= 0 with 2 arm + 1 below the spacing %d", d.fiducialArm,
                       d.fiducialSpacing));
        d.pitchUm = option<double>(parser, "pitch-um");
        if (!(d.pitchUm > 0 && std::isfinite(d.pitchUm)))
            CV_Error_(Error::StsBadArg,
                      ("--pitch-um: %s; the cell pitch must be a positive number of micrometres",
                       parser.get<String>("pitch-um").c_str()));
        const std::string outDir = parser.get<String>("out");

        // Everything is designed and checked before the folder is made, so an error writes nothing.
        const cacti::Mask mask = d.printedMask();
        const bool shifted = mask.isShifted();
        const PrintedLayout layout = printedLayout(mask);
        const std::vector<Mat>& planes = layout.planes;
        const size_t openCells = layout.openCells, cells = layout.cells;
        const std::vector<Run>& runs = layout.runs;
        const Size printed = planes[0].size();
        const int markRows = (int)d.fiducialRows().size();
        const int markCols = (int)d.fiducialColumns().size();

        makeDirectory(outDir);
        std::vector<std::string> written = {outDir + "/design.yml"};
        d.save(written[0]);
        for (int t = 0; t < (int)planes.size(); t++) {
            Mat png;
            planes[t].convertTo(png, CV_8U, 255.0);
            written.push_back(layerFile(outDir, shifted, t));
            writeImage(written.back(), png);
        }
        if (shifted) {
            written.push_back(outDir + "/mask.svg");
            writeSvg(written.back(), d, planes[0], runs);
        }

        std::printf("design: %s\n", describe(d).c_str());
        std::printf(
            "printed: %dx%d cells%s (origin %d, %d: the cell under sensor pixel 0,0 at sub-frame 0)\n",
            printed.width, printed.height, shifted ? "" : " per sub-frame", d.origin().x, d.origin().y);
        std::printf("density: %.4f (%zu of %zu printed cells open); sub-frame density %.4f\n",
                    (double)openCells / cells, openCells, cells, mask.density());
        if (d.fiducialSpacing > 0)
            std::printf("fiducials: %d marks (%d rows x %d columns of them)%s\n", markRows * markCols,
                        markRows, markCols, shifted ? "" : " on every pattern");
        else
            std::printf("fiducials: none\n");
        std::printf("physical size: %.3f x %.3f mm at %g um per cell\n", printed.width * d.pitchUm / 1000,
                    printed.height * d.pitchUm / 1000, d.pitchUm);
        if (shifted)
            std::printf("open runs: %zu (one SVG rect each)\n", runs.size());
        else
            std::printf("no SVG: an SLM design is displayed, not printed\n");
        std::string files;
        for (const std::string& f : written)
            files += " " + f;
        std::printf("wrote:%s\n", files.c_str());
        return 0;
    });
}
