// `graspforge report OUT`: a look at an exported dataset without a display. Writes
// OUT/report.html and its pictures under OUT/report/: the selection funnel per object and in
// total, a histogram of every metric, per object a contact sheet of its depth views with the
// visible grasps drawn, the objects left with zero candidates and why, and the failures. The
// pictures are drawn with QPainter on QImage under Qt's offscreen platform; nothing else in the
// dataset is touched.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace gf::cli {

struct ReportStats {
    int objects = 0, zeroCandidates = 0, failures = 0;
    std::vector<std::filesystem::path> files; ///< report.html first, then every picture
};

/// Throws gf::IoError (unreadable dataset, unwritable report) naming the file.
ReportStats writeReport(const std::filesystem::path& dataset);

/// Why each object of the dataset without a candidate has none, one line per object:
/// "<name>: <filter> removed the last <n> (<why>)", e.g. "... smallest bounding-box extent
/// 0.2 m > max_width 0.07 m". Reads only the label files of those objects.
std::vector<std::string> zeroCandidateReasons(const std::filesystem::path& dataset);

} // namespace gf::cli
