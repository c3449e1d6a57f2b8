// This file is part of the cacti project.
// It is subject to the license terms in the LICENSE file found in the top-level directory
// of this distribution.

#include <fstream>

#include "test_precomp.hpp"

namespace opencv_test {
namespace {

//! A fresh, existing scratch folder for one test.
std::string logDir()
{
    const std::string dir = scratchDir("cacti_test_capture_log");
    utils::fs::createDirectories(dir);
    return dir;
}

std::string writeText(const std::string& dir, const std::string& name, const std::string& text)
{
    const std::string path = dir + "/" + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

const char* const kHeader = "index,frame_id,trigger_time_ns,exposure_ns,bit_depth,frames,sweep\n";

TEST(CactiCaptureLog, readsBackWhatWasWritten)
{
    const std::string path = logDir() + "/round_trip.csv";
    std::vector<CaptureRecord> written(3);
    written[0].frameId = 18446744073709551615ull;  // a 64-bit camera counter near its end
    written[0].triggerTimeNs = 0;
    written[0].exposureNs = 13456000;
    written[0].bitDepth = 12;
    written[0].frames = 10;
    written[1].index = 1;
    written[1].frameId = 7;
    written[1].triggerTimeNs = -1;  // unknown
    written[1].exposureNs = 13456000;
    written[1].bitDepth = 12;
    written[1].frames = 10;
    written[1].reverse = true;
    written[2].index = 2;
    written[2].frameId = 8;
    written[2].triggerTimeNs = 9223372036854775807ll;
    written[2].exposureNs = -1;
    written[2].bitDepth = 16;
    written[2].frames = 10;
    {
        CaptureLogWriter log;
        log.open(path);
        for (const CaptureRecord& r : written)
            log.write(r);
    }
    std::ifstream in(path);
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first + "\n", kHeader);
    const std::vector<CaptureRecord> read = readCaptureLog(path);
    ASSERT_EQ(read.size(), written.size());
    for (size_t i = 0; i < read.size(); i++) {
        EXPECT_EQ(read[i].index, written[i].index);
        EXPECT_EQ(read[i].frameId, written[i].frameId);
        EXPECT_EQ(read[i].triggerTimeNs, written[i].triggerTimeNs);
        EXPECT_EQ(read[i].exposureNs, written[i].exposureNs);
        EXPECT_EQ(read[i].bitDepth, written[i].bitDepth);
        EXPECT_EQ(read[i].frames, written[i].frames);
        EXPECT_EQ(read[i].reverse, written[i].reverse);
    }
}

TEST(CactiCaptureLog, aLastLineCutShortIsDropped)
{
    const std::string path = writeText(logDir(), "cut.csv", std::string(kHeader) + "0,5,100,200,16,8,forward\n1,6,3");
    const std::vector<CaptureRecord> read = readCaptureLog(path);
    ASSERT_EQ(read.size(), 1u);
    EXPECT_EQ(read[0].frameId, 5u);
    EXPECT_EQ(read[0].triggerTimeNs, 100);
    EXPECT_EQ(read[0].exposureNs, 200);
    EXPECT_EQ(read[0].frames, 8);
}

TEST(CactiCaptureLog, badLogsAreRefusedWithTheLineAndTheReason)
{
    const std::string h = kHeader, d = logDir();
    EXPECT_TRUE(throwsWith([&] { readCaptureLog(writeText(d, "none.csv", "")); }, "is not a capture log"));
    EXPECT_TRUE(throwsWith([&] { readCaptureLog(d + "/missing.csv"); },
                           "cannot open the capture log"));
    EXPECT_TRUE(throwsWith([&] { readCaptureLog(writeText(d, "header.csv", "index,frame\n0,1\n")); },
                           "is not a capture log"));
    EXPECT_TRUE(throwsWith([&] { readCaptureLog(writeText(d, "fields.csv", h + "0,1,2,3,16,8\n")); },
                           "line 2 has 6 fields, not 7"));
    EXPECT_TRUE(throwsWith([&] { readCaptureLog(writeText(d, "empty_field.csv", h + "0,1,2,3,16,8,\n")); },
                           "line 2: sweep '' is neither forward nor reverse"));
    EXPECT_TRUE(throwsWith([&] { readCaptureLog(writeText(d, "order.csv", h + "0,1,2,3,16,8,forward\n2,1,2,3,16,8,forward\n")); },
                           "line 3: index 2 where 1 was due"));
    EXPECT_TRUE(throwsWith([&] { readCaptureLog(writeText(d, "depth.csv", h + "0,1,2,3,17,8,forward\n")); },
                           "bit_depth '17' is not a whole number in [1, 16]"));
    EXPECT_TRUE(throwsWith([&] { readCaptureLog(writeText(d, "partial.csv", h + "0,1x,2,3,16,8,forward\n")); },
                           "frame_id '1x'"));
    EXPECT_TRUE(throwsWith([&] { readCaptureLog(writeText(d, "negative_id.csv", h + "0,-1,2,3,16,8,forward\n")); },
                           "frame_id '-1'"));
    EXPECT_TRUE(throwsWith([&] { readCaptureLog(writeText(d, "overflow.csv", h + "0,1,99999999999999999999,3,16,8,forward\n")); },
                           "trigger_time_ns"));
    EXPECT_TRUE(throwsWith([&] { readCaptureLog(writeText(d, "sweep.csv", h + "0,1,2,3,16,8,back\n")); },
                           "sweep 'back'"));
}

TEST(CactiCaptureLog, theWriterRefusesWhatTheReaderWould)
{
    const std::string d = logDir();
    CaptureLogWriter log;
    EXPECT_TRUE(throwsWith([&] { log.write(CaptureRecord()); }, "not open"));
    EXPECT_TRUE(throwsWith([&] { log.open(d + "/no/such/folder/log.csv"); }, "cannot create the capture log"));
    log.open(d + "/refused.csv");
    CaptureRecord r;
    r.frames = 0;
    EXPECT_TRUE(throwsWith([&] { log.write(r); }, "T >= 1"));
    r.frames = 4;
    r.bitDepth = 0;
    EXPECT_TRUE(throwsWith([&] { log.write(r); }, "1 to 16 significant bits"));
}

TEST(CactiMask, maxOpenFramesIsTheMostOpenPixelsCount)
{
    // Pixel (1, 0) is open in sub-frames 0, 1 and 3, and half open in 2: 3.5; no other pixel is more.
    std::vector<Mat> patterns;
    for (int t = 0; t < 4; t++)
        patterns.push_back(Mat(2, 3, CV_32F, Scalar(0)));  // each its own buffer
    patterns[0].at<float>(0, 1) = 1;
    patterns[1].at<float>(0, 1) = 1;
    patterns[2].at<float>(0, 1) = 0.5f;
    patterns[3].at<float>(0, 1) = 1;
    patterns[0].at<float>(1, 2) = 1;
    patterns[3].at<float>(1, 2) = 1;
    EXPECT_DOUBLE_EQ(Mask::fromPatterns(patterns).maxOpenFrames(), 3.5);
    EXPECT_DOUBLE_EQ(Mask::fromPatterns(patterns).codedFullScale(), 3.5);
    for (Mat& p : patterns)
        p.setTo(0);
    EXPECT_EQ(Mask::fromPatterns(patterns).maxOpenFrames(), 0.0);
    EXPECT_EQ(Mask::fromPatterns(patterns).codedFullScale(), 1.0);  // codes nothing, and stays finite
    // A normalized design opens every pixel for exactly P of the T sub-frames.
    EXPECT_DOUBLE_EQ(Mask::shiftedNormalized(Size(40, 30), 10, 4, 3).maxOpenFrames(), 4.0);
}

TEST(CactiMaskDesign, theBuiltInDesignForTFramesOpensDefaultOpenOfThem)
{
    const MaskDesign design(Size(64, 48), 8);
    EXPECT_EQ(design.frames, 8);
    EXPECT_EQ(design.open, 3);  // round(0.4 · 8)
    const Mask m = design.sensorMask();
    EXPECT_EQ(m.frames(), 8);
    EXPECT_EQ(m.size(), Size(64, 48));
    EXPECT_DOUBLE_EQ(m.maxOpenFrames(), 3.0);
}

}  // namespace
}  // namespace opencv_test
