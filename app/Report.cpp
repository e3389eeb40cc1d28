#include "app/Report.h"

#include "core/common/Error.h"
#include "core/common/FileUtil.h"
#include "core/dataset/ImageIO.h"
#include "core/dataset/LabelFile.h"

#include <QBuffer>
#include <QByteArray>
#include <QColor>
#include <QFont>
#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QPen>
#include <QPointF>
#include <QRectF>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

namespace gf::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

/// Contact sheets are drawn for this many objects at most (the first by id), so the report of a
/// large dataset stays a few hundred files; the tables and histograms cover every object.
constexpr int kMaxSheets = 200;
/// Views per contact sheet and grasps drawn per view.
constexpr int kMaxSheetViews = 16;
constexpr int kMaxDrawnGrasps = 150;

json loadManifest(const fs::path& root) {
    const fs::path file = root / "dataset.json";
    std::string text;
    try {
        text = readFile(file);
    } catch (const Error& e) {
        throw IoError(file.string() + ": cannot read the dataset's manifest (" + e.what() + ")");
    }
    json m = json::parse(text, nullptr, false);
    if (m.is_discarded() || !m.is_object() || m.value("format", "") != "graspforge-dataset")
        throw IoError(file.string() + ": not a GraspForge dataset manifest");
    if (m.value("layout", "") != "manifest")
        throw IoError(file.string() + ": layout \"" + m.value("layout", "") +
                      "\"; the report reads an export folder (layout \"manifest\")");
    return m;
}

std::string num(double v, int digits = 3) {
    std::ostringstream s;
    s << std::setprecision(digits) << v;
    return s.str();
}

std::string html(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

/// A path relative to the report as a URL: object ids hold %XX escapes, which must stay literal.
std::string url(const std::string& rel) {
    std::string out;
    for (char c : rel)
        out += c == '%' ? std::string("%25") : std::string(1, c);
    return html(out);
}

QString qs(const std::string& s) {
    return QString::fromStdString(s);
}

void savePng(const QImage& img, const fs::path& file, std::vector<fs::path>& written) {
    QByteArray bytes;
    QBuffer buf(&bytes);
    buf.open(QIODevice::WriteOnly);
    if (!img.save(&buf, "PNG"))
        throw IoError(file.string() + ": cannot encode the PNG");
    fs::create_directories(file.parent_path());
    writeFileAtomic(file, std::string_view(bytes.constData(), std::size_t(bytes.size())));
    written.push_back(file);
}

// ---- why an object has no candidate ------------------------------------------------------------

std::string zeroReason(const json& object, const json& config) {
    const std::string gripper = object.value("gripper", "");
    std::string why;
    long long removed = 0;
    std::string filter;
    for (const auto& f : object.value("funnel", json::array())) {
        if (f.value("in", 0LL) > 0 && f.value("out", 0LL) == 0) {
            filter = f.value("filter", "");
            removed = f.value("in", 0LL);
            break;
        }
    }
    if (object.value("sample_count", 0) == 0)
        why = "no surface samples";
    else if (!filter.empty())
        why = filter + " removed the last " + std::to_string(removed);
    else
        why = "no filter passed any candidate";
    // Compare the object's size with the gripper's: the usual cause is a scale mistake.
    std::vector<double> ext;
    const json& mesh = object.value("mesh", json::object());
    if (mesh.contains("bbox_min") && mesh.contains("bbox_max"))
        for (int k = 0; k < 3; ++k)
            ext.push_back(mesh["bbox_max"][k].get<double>() - mesh["bbox_min"][k].get<double>());
    if (ext.size() == 3) {
        std::sort(ext.begin(), ext.end());
        const json& g = config.value("gripper", json::object()).value(gripper, json::object());
        if (gripper == "parallel_jaw" && g.contains("max_width") &&
            ext[0] > g["max_width"].get<double>())
            why += "; smallest bounding-box extent " + num(ext[0]) + " m > max_width " +
                   num(g["max_width"].get<double>()) + " m";
        else if (gripper == "three_finger" && g.contains("max_aperture") &&
                 ext[0] > 2 * g["max_aperture"].get<double>())
            why += "; smallest bounding-box extent " + num(ext[0]) + " m > 2 x max_aperture " +
                   num(2 * g["max_aperture"].get<double>()) + " m";
        else if (gripper == "vacuum" && g.contains("cup_radius") &&
                 ext[1] < 2 * g["cup_radius"].get<double>())
            why += "; the object (" + num(ext[1]) + " m across) is narrower than the cup (" +
                   num(2 * g["cup_radius"].get<double>()) + " m)";
    }
    return why;
}

// ---- pictures ----------------------------------------------------------------------------------

QFont font(int px, bool bold = false) {
    QFont f("DejaVu Sans");
    f.setPixelSize(px);
    f.setBold(bold);
    return f;
}

/// The total selection funnel: one bar per filter, its survivors (log scale: counts span
/// several orders of magnitude).
QImage funnelChart(const std::vector<std::pair<std::string, std::pair<long long, long long>>>& f,
                   long long candidates) {
    const int rowH = 34, left = 200, right = 150, width = 900;
    const int height = 60 + rowH * int(f.size() + 1);
    QImage img(width, height, QImage::Format_RGB32);
    img.fill(Qt::white);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    p.setFont(font(16, true));
    p.setPen(Qt::black);
    p.drawText(QRectF(10, 8, width - 20, 24), Qt::AlignLeft,
               "Selection funnel (all objects; log scale)");
    long long top = 1;
    for (const auto& [name, io] : f)
        top = std::max({top, io.first, io.second});
    const double lmax = std::log10(double(top) + 1);
    auto barLen = [&](long long v) {
        return lmax > 0 ? (width - left - right) * std::log10(double(v) + 1) / lmax : 0.0;
    };
    p.setFont(font(13));
    int y = 44;
    auto row = [&](const std::string& label, long long in, long long out, QColor c) {
        p.setPen(Qt::black);
        p.drawText(QRectF(10, y, left - 20, rowH - 6), Qt::AlignRight | Qt::AlignVCenter,
                   qs(label));
        p.fillRect(QRectF(left, y + 4, barLen(in), rowH - 14), QColor(225, 225, 225));
        p.fillRect(QRectF(left, y + 4, barLen(out), rowH - 14), c);
        p.drawText(QRectF(left + barLen(std::max(in, out)) + 8, y, right + 200, rowH - 6),
                   Qt::AlignLeft | Qt::AlignVCenter,
                   qs(std::to_string(in) + " -> " + std::to_string(out)));
        y += rowH;
    };
    for (const auto& [name, io] : f)
        row(name, io.first, io.second, QColor(70, 130, 180));
    row("kept (after cap)", candidates, candidates, QColor(60, 160, 80));
    return img;
}

QImage histogram(const std::string& name, const std::string& unit, const std::vector<double>& v,
                 double lo, double hi, long long undefined) {
    const int W = 640, H = 360, L = 60, R = 20, T = 40, B = 50, bins = 30;
    QImage img(W, H, QImage::Format_RGB32);
    img.fill(Qt::white);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    if (!(hi > lo)) {
        lo -= 0.5;
        hi += 0.5;
    }
    std::vector<long long> count(bins, 0);
    for (double x : v) {
        int b = int((x - lo) / (hi - lo) * bins);
        count[std::size_t(std::clamp(b, 0, bins - 1))]++;
    }
    const long long top = std::max<long long>(1, *std::max_element(count.begin(), count.end()));
    p.setFont(font(15, true));
    p.setPen(Qt::black);
    p.drawText(QRectF(10, 8, W - 20, 24), Qt::AlignLeft,
               qs(name + (unit.empty() ? "" : " (" + unit + ")") + ": " + std::to_string(v.size()) +
                  " values" + (undefined ? ", " + std::to_string(undefined) + " undefined" : "")));
    const double bw = double(W - L - R) / bins;
    for (int b = 0; b < bins; ++b) {
        const double h = double(H - T - B) * double(count[std::size_t(b)]) / double(top);
        p.fillRect(QRectF(L + b * bw + 1, H - B - h, bw - 2, h), QColor(70, 130, 180));
    }
    p.setPen(QPen(Qt::black, 1));
    p.drawLine(QPointF(L, H - B), QPointF(W - R, H - B));
    p.drawLine(QPointF(L, T), QPointF(L, H - B));
    p.setFont(font(12));
    p.drawText(QRectF(L - 40, H - B + 6, 80, 18), Qt::AlignCenter, qs(num(lo, 4)));
    p.drawText(QRectF(W - R - 40, H - B + 6, 80, 18), Qt::AlignCenter, qs(num(hi, 4)));
    p.drawText(QRectF(2, T - 8, L - 6, 18), Qt::AlignRight, qs(std::to_string(top)));
    p.drawText(QRectF(2, H - B - 10, L - 6, 18), Qt::AlignRight, "0");
    p.drawText(QRectF(L, H - 22, W - L - R, 18), Qt::AlignCenter, "candidates per bin");
    return img;
}

/// The part of a depth image a tile shows: the returns' bounding box with a margin, widened to
/// the tile's 4:3 shape (the object fills the tile; a demo shape covers a few % of the image).
struct Crop {
    double x0 = 0, y0 = 0, scale = 1; ///< source pixel = (x0, y0) + tile pixel / scale
};

Crop cropOf(const std::vector<float>& d, int w, int h, int tileW) {
    int xmin = w, xmax = -1, ymin = h, ymax = -1;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (d[std::size_t(y) * std::size_t(w) + std::size_t(x)] > 0) {
                xmin = std::min(xmin, x);
                xmax = std::max(xmax, x);
                ymin = std::min(ymin, y);
                ymax = std::max(ymax, y);
            }
    Crop c;
    if (xmax < 0) {
        c.scale = double(tileW) / w;
        return c;
    }
    const double cw = std::min(
        double(w), std::max({1.3 * (xmax - xmin + 1), 1.3 * (ymax - ymin + 1) * 4.0 / 3.0, 64.0}));
    c.x0 = 0.5 * (xmin + xmax + 1) - 0.5 * cw;
    c.y0 = 0.5 * (ymin + ymax + 1) - 0.5 * cw * 0.75;
    c.scale = tileW / cw;
    return c;
}

/// The depth image as grey (near = bright) on a dark background where there is no return.
QImage depthTile(const std::vector<float>& d, int w, int h, int tileW, const Crop& c) {
    const int tileH = tileW * 3 / 4;
    float lo = std::numeric_limits<float>::max(), hi = 0;
    for (float x : d)
        if (x > 0) {
            lo = std::min(lo, x);
            hi = std::max(hi, x);
        }
    QImage img(tileW, tileH, QImage::Format_RGB32);
    for (int y = 0; y < tileH; ++y) {
        auto* row = reinterpret_cast<QRgb*>(img.scanLine(y));
        const int sy = int(std::floor(c.y0 + (y + 0.5) / c.scale));
        for (int x = 0; x < tileW; ++x) {
            const int sx = int(std::floor(c.x0 + (x + 0.5) / c.scale));
            const float z = (sx >= 0 && sy >= 0 && sx < w && sy < h)
                                ? d[std::size_t(sy) * std::size_t(w) + std::size_t(sx)]
                                : 0.f;
            if (z <= 0) {
                row[x] = qRgb(28, 30, 44);
                continue;
            }
            const double t = hi > lo ? (z - lo) / (hi - lo) : 0.0;
            const int g = int(235 - 165 * t);
            row[x] = qRgb(g, g, g);
        }
    }
    return img;
}

struct SheetInput {
    const json* manifestObject = nullptr;
    const LabelData* labels = nullptr;
    std::string quality; ///< metric that colours the grasps ("" = none)
};

QImage contactSheet(const fs::path& root, const SheetInput& in, double depthScale) {
    const LabelData& L = *in.labels;
    const int n = std::min<int>(kMaxSheetViews, int(L.views.size()));
    const int cols = std::max(1, std::min(4, n)), rows = std::max(1, (n + cols - 1) / cols);
    const int tileW = 320, header = 34, footer = 26, gap = 4;
    // The quality range over the object's candidates, for the colour scale.
    double qlo = std::numeric_limits<double>::max(), qhi = -qlo;
    for (const auto& c : L.candidates) {
        auto it = c.metrics.find(in.quality);
        if (it != c.metrics.end() && std::isfinite(it->second)) {
            qlo = std::min(qlo, it->second);
            qhi = std::max(qhi, it->second);
        }
    }
    std::vector<QImage> tiles;
    const int tileH = tileW * 3 / 4;
    for (int v = 0; v < n; ++v) {
        const LabelView& view = L.views[std::size_t(v)];
        int w = 0, h = 0;
        std::vector<float> depth;
        if (!view.files.png.empty()) {
            const auto raw = decodePng16(readFile(root / view.files.png), w, h);
            depth.resize(raw.size());
            for (std::size_t i = 0; i < raw.size(); ++i)
                depth[i] = float(raw[i] * depthScale);
        } else if (!view.files.exr.empty()) {
            depth = readExr(root / view.files.exr, w, h);
        }
        if (depth.empty()) {
            tiles.emplace_back(tileW, tileH, QImage::Format_RGB32);
            tiles.back().fill(QColor(90, 90, 90));
            continue;
        }
        const Crop crop = cropOf(depth, w, h, tileW);
        QImage tile = depthTile(depth, w, h, tileW, crop);
        const double s = crop.scale;
        QPainter p(&tile);
        p.setRenderHint(QPainter::Antialiasing);
        const std::size_t shown = std::min<std::size_t>(view.candidates.size(), kMaxDrawnGrasps);
        for (std::size_t g = 0; g < shown; ++g) {
            const auto& cand = L.candidates[std::size_t(view.candidates[g])];
            QColor c(160, 160, 160);
            auto it = cand.metrics.find(in.quality);
            if (it != cand.metrics.end() && std::isfinite(it->second)) {
                const double q = qhi > qlo ? (it->second - qlo) / (qhi - qlo) : 1.0;
                c = QColor::fromHsvF(float(0.33 * q), 0.9f, 0.95f);
            }
            if (cand.status == "pruned")
                c = QColor(120, 120, 120);
            std::vector<QPointF> pts;
            for (std::size_t k = 0; k < view.pixels[g].size(); ++k)
                if (view.visible[g][k])
                    pts.emplace_back((view.pixels[g][k].x() - crop.x0) * s,
                                     (view.pixels[g][k].y() - crop.y0) * s);
            p.setPen(QPen(c, 1.2));
            for (std::size_t k = 1; k < pts.size(); ++k)
                p.drawLine(pts[k - 1], pts[k]);
            if (pts.size() == 3)
                p.drawLine(pts[2], pts[0]);
            p.setBrush(c);
            p.setPen(Qt::NoPen);
            for (const auto& q : pts)
                p.drawEllipse(q, 2.2, 2.2);
        }
        p.setPen(Qt::white);
        p.setFont(font(12));
        p.drawText(
            QRectF(6, 4, tileW - 12, 18), Qt::AlignLeft,
            qs("view " + std::to_string(view.index) + ": " +
               std::to_string(view.candidates.size()) + " grasps" +
               (shown < view.candidates.size() ? " (" + std::to_string(shown) + " drawn)" : "")));
        tiles.push_back(tile);
    }
    const int W = cols * tileW + (cols + 1) * gap;
    const int H = header + rows * tileH + (rows + 1) * gap + footer;
    QImage img(W, H, QImage::Format_RGB32);
    img.fill(Qt::white);
    QPainter p(&img);
    p.setRenderHint(QPainter::Antialiasing);
    const json& e = *in.manifestObject;
    p.setFont(font(15, true));
    p.setPen(Qt::black);
    p.drawText(QRectF(8, 6, W - 16, 24), Qt::AlignLeft,
               qs(e.value("id", "") + ": " + std::to_string(e.value("candidates", 0)) +
                  " candidates, " + std::to_string(e.value("views", 0)) + " views, " +
                  std::to_string(e.value("view_grasps", 0)) + " view grasps" +
                  (int(L.views.size()) > n ? " (first " + std::to_string(n) + " views)" : "")));
    for (int i = 0; i < int(tiles.size()); ++i)
        p.drawImage(gap + (i % cols) * (tileW + gap), header + gap + (i / cols) * (tileH + gap),
                    tiles[std::size_t(i)]);
    p.setFont(font(12));
    const std::string legend =
        in.quality.empty() || qlo > qhi
            ? "dots: visible contacts; lines join the visible contacts of one grasp"
            : "dots: visible contacts, lines join those of one grasp; colour: " + in.quality +
                  " from red (" + num(qlo, 3) + ") to green (" + num(qhi, 3) +
                  "), grey = undefined or pruned";
    p.drawText(QRectF(8, H - footer + 4, W - 16, 18), Qt::AlignLeft,
               qs(legend + "; each view cropped to the object"));
    return img;
}

/// The Qt GUI application the drawing needs (fonts), on the offscreen platform: the report runs
/// headless. Reuses the running one (the inspector's).
void quietQtMessages(QtMsgType type, const QMessageLogContext&, const QString& msg) {
    // Qt's notes about the environment (no XDG_RUNTIME_DIR on a server) are noise here.
    if (type == QtDebugMsg || type == QtInfoMsg || msg.startsWith("QStandardPaths:"))
        return;
    std::fprintf(stderr, "graspforge: report: Qt: %s\n", msg.toLocal8Bit().constData());
}

std::unique_ptr<QGuiApplication> ensureGuiApp() {
    if (QGuiApplication::instance())
        return nullptr;
    qInstallMessageHandler(quietQtMessages);
    static int argc = 3;
    static char arg0[] = "graspforge", arg1[] = "-platform", arg2[] = "offscreen";
    static char* argv[] = {arg0, arg1, arg2, nullptr};
    return std::make_unique<QGuiApplication>(argc, argv);
}

std::string qualityMetric(const json& catalogue) {
    std::string first;
    for (const auto& m : catalogue) {
        const std::string name = m.value("name", "");
        if (name == "epsilon")
            return name;
        if (first.empty() && m.value("higher_is_better", false))
            first = name;
    }
    return first;
}

} // namespace

std::vector<std::string> zeroCandidateReasons(const fs::path& root) {
    const json m = loadManifest(root);
    std::vector<std::string> out;
    for (const auto& e : m.value("objects", json::array())) {
        if (e.value("candidates", 0) != 0)
            continue;
        const LabelData L = readLabels(root / e["labels"]["path"].get<std::string>());
        out.push_back(e.value("name", e.value("id", "")) + ": " +
                      zeroReason(L.object, m.value("config", json::object())));
    }
    return out;
}

ReportStats writeReport(const fs::path& root) {
    const json m = loadManifest(root);
    const auto app = ensureGuiApp();
    ReportStats st;
    const fs::path dir = root / "report";
    // The pictures of an earlier report (objects since removed) go; report/ is the report's own.
    std::error_code ec;
    fs::remove_all(dir, ec);
    if (ec)
        throw IoError(dir.string() + ": cannot remove the earlier report: " + ec.message());
    std::vector<fs::path> pictures;
    const json config = m.value("config", json::object());
    const json catalogue = m.value("metrics", json::array());
    const double depthScale = m.at("camera").value("depth_scale", 0.0001);
    const std::string quality = qualityMetric(catalogue);

    std::vector<std::string> filterOrder;
    std::map<std::string, std::pair<long long, long long>> funnelTotal;
    std::map<std::string, std::vector<double>> metricValues;
    std::map<std::string, long long> metricUndefined;
    std::ostringstream perObject, sheets, zero;
    long long candidates = 0;
    int sheetCount = 0;
    const json& objects = m.value("objects", json::array());
    for (const auto& e : objects) {
        const std::string id = e.value("id", "");
        const LabelData L = readLabels(root / e.at("labels").at("path").get<std::string>());
        ++st.objects;
        candidates += e.value("candidates", 0LL);
        perObject << "<tr><td>" << html(id) << "</td>";
        const json funnel = L.object.value("funnel", json::array());
        if (!funnel.empty())
            perObject << "<td>" << funnel[0].value("in", 0LL) << "</td>";
        for (const auto& f : funnel) {
            const std::string name = f.value("filter", "");
            if (!funnelTotal.count(name))
                filterOrder.push_back(name);
            funnelTotal[name].first += f.value("in", 0LL);
            funnelTotal[name].second += f.value("out", 0LL);
            perObject << "<td>" << f.value("out", 0LL) << "</td>";
        }
        perObject << "<td><b>" << e.value("candidates", 0) << "</b></td></tr>\n";
        for (const auto& c : L.candidates)
            for (const auto& [name, v] : c.metrics) {
                if (std::isfinite(v))
                    metricValues[name].push_back(v);
                else
                    ++metricUndefined[name];
            }
        if (e.value("candidates", 0) == 0) {
            ++st.zeroCandidates;
            zero << "<li><b>" << html(e.value("name", id)) << "</b> (" << html(id)
                 << "): " << html(zeroReason(L.object, config)) << "</li>\n";
        }
        if (sheetCount < kMaxSheets && !L.views.empty()) {
            const std::string rel = "report/sheets/" + id + ".png";
            savePng(contactSheet(root, {&e, &L, quality}, depthScale), root / rel, pictures);
            sheets << "<h3 id=\"sheet-" << html(id) << "\">" << html(id) << "</h3>\n<img src=\""
                   << url(rel) << "\" alt=\"contact sheet of " << html(id) << "\">\n";
            ++sheetCount;
        }
    }
    std::vector<std::pair<std::string, std::pair<long long, long long>>> total;
    for (const auto& name : filterOrder)
        total.emplace_back(name, funnelTotal[name]);
    savePng(funnelChart(total, candidates), dir / "funnel.png", pictures);

    std::ostringstream hist;
    for (const auto& mc : catalogue) {
        const std::string name = mc.value("name", "");
        const auto& v = metricValues[name];
        // The bins span the values (a metric's nominal range can dwarf them); its range is
        // in the caption.
        double lo = 0, hi = 1;
        if (!v.empty()) {
            lo = *std::min_element(v.begin(), v.end());
            hi = *std::max_element(v.begin(), v.end());
        }
        const std::string rel = "report/metric_" + name + ".png";
        savePng(histogram(name, mc.value("unit", ""), v, lo, hi, metricUndefined[name]), root / rel,
                pictures);
        const json range = mc.value("range", json::array());
        const auto bound = [](const json& b) {
            return b.is_number() ? num(b.get<double>()) : "inf";
        };
        hist << "<figure><img src=\"" << url(rel) << "\" alt=\"histogram of " << html(name)
             << "\"><figcaption>" << html(mc.value("definition", ""))
             << (range.size() == 2
                     ? " (range " + bound(range[0]) + " .. " + bound(range[1]) +
                           (mc.value("higher_is_better", false) ? ", higher is better)"
                                                                : ", lower is better)")
                     : std::string())
             << "</figcaption></figure>\n";
    }

    std::ostringstream failures;
    for (const auto& f : m.value("failures", json::array())) {
        ++st.failures;
        failures << "<tr><td>" << html(f.value("id", "")) << "</td><td>"
                 << html(f.value("source", "")) << "</td><td>" << html(f.value("error", ""))
                 << "</td></tr>\n";
    }

    const json totals = m.value("totals", json::object());
    std::ostringstream doc;
    doc << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>GraspForge "
           "report: "
        << html(root.filename().string())
        << "</title>\n<style>body{font-family:sans-serif;margin:1.5em;max-width:1400px}"
           "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 8px;"
           "text-align:right}td:first-child{text-align:left}figure{display:inline-block;"
           "margin:4px;width:640px;vertical-align:top}figcaption{font-size:small}"
           "</style></head><body>\n";
    doc << "<h1>GraspForge dataset report</h1>\n<p>" << html(fs::absolute(root).string())
        << (m.value("complete", false) ? "" : " <b>(incomplete: complete is false)</b>")
        << "<br>gripper <b>" << html(config.value("gripper", json::object()).value("type", ""))
        << "</b>; " << totals.value("objects", 0) << " objects, " << totals.value("failed", 0)
        << " failed, " << totals.value("candidates", 0) << " candidates, "
        << totals.value("images", 0) << " images, " << totals.value("view_grasps", 0)
        << " view grasps.</p>\n";
    doc << "<h2>Selection funnel</h2>\n<img src=\"report/funnel.png\" alt=\"selection funnel\">\n"
        << "<h3>Per object</h3>\n<p>The first column is the first filter's input; then each "
           "filter's survivors; last the candidates kept after the cap "
           "(selection.max_candidates).</p>\n<table><tr><th>object</th><th>in</th>";
    for (const auto& name : filterOrder)
        doc << "<th>" << html(name) << "</th>";
    doc << "<th>kept</th></tr>\n" << perObject.str() << "</table>\n";
    doc << "<h2>Objects with zero candidates</h2>\n";
    if (st.zeroCandidates)
        doc << "<ul>\n" << zero.str() << "</ul>\n";
    else
        doc << "<p>None.</p>\n";
    doc << "<h2>Failures</h2>\n";
    if (st.failures)
        doc << "<table><tr><th>object</th><th>source</th><th>error</th></tr>\n"
            << failures.str() << "</table>\n";
    else
        doc << "<p>None.</p>\n";
    doc << "<h2>Metrics</h2>\n" << hist.str();
    doc << "<h2>Contact sheets</h2>\n";
    if (sheetCount < st.objects)
        doc << "<p>The first " << sheetCount << " of " << st.objects
            << " objects (objects without views have none).</p>\n";
    doc << sheets.str() << "</body></html>\n";
    writeFileAtomic(root / "report.html", doc.str());
    st.files.push_back(root / "report.html");
    st.files.insert(st.files.end(), pictures.begin(), pictures.end());
    return st;
}

} // namespace gf::cli
