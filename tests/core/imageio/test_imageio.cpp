// Depth image files (docs/DESIGN.md 3.6): 16-bit PNG, float32 EXR and .npy round trips, determinism
// of the bytes, and error paths.
#include "core/common/Error.h"
#include "core/common/FileUtil.h"
#include "core/common/Rng.h"
#include "core/dataset/ImageIO.h"

#include <QTemporaryDir>
#include <QtTest/QtTest>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

using namespace gf;
namespace fs = std::filesystem;

namespace {

std::uint32_t be32(const std::string& s, std::size_t at) {
    return (std::uint32_t(std::uint8_t(s[at])) << 24) |
           (std::uint32_t(std::uint8_t(s[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(s[at + 2])) << 8) | std::uint32_t(std::uint8_t(s[at + 3]));
}

// CRC-32 of PNG chunks (ISO 3309 / PNG spec annex D), bitwise.
std::uint32_t crc32(const char* data, std::size_t n) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < n; ++i) {
        c ^= std::uint8_t(data[i]);
        for (int k = 0; k < 8; ++k)
            c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xFFFFFFFFu;
}

std::vector<std::string> chunkTypes(const std::string& png) {
    std::vector<std::string> types;
    std::size_t at = 8;
    while (at + 12 <= png.size()) {
        const std::uint32_t len = be32(png, at);
        types.push_back(png.substr(at + 4, 4));
        at += 12 + len;
    }
    return types;
}

std::vector<float> randomDepth(int w, int h, std::uint64_t seed) {
    Rng rng(seed);
    std::vector<float> d(std::size_t(w) * std::size_t(h));
    for (auto& z : d)
        z = rng.uniform() < 0.2 ? 0.f : float(rng.uniform(0.05, 6.0));
    return d;
}

} // namespace

class TestImageIO : public QObject {
    Q_OBJECT

private slots:
    void png16RoundTrip();
    void png16Deterministic();
    void png16Errors();
    void exrRoundTrip();
    void exrErrors();
    void npyFormat();
};

void TestImageIO::png16RoundTrip() {
    const int w = 37, h = 23;
    const double scale = 1e-4;
    std::vector<float> d = randomDepth(w, h, 1);
    d[0] = 0.f;
    d[1] = 7.0f;  // beyond 65535 x 1e-4 = 6.5535 m: clamps
    d[2] = -1.0f; // invalid: no return
    d[3] = std::numeric_limits<float>::quiet_NaN();
    d[4] = 6.5535f;
    d[5] = 0.00004f; // rounds to 0
    d[6] = 0.00006f; // rounds to 1
    const std::string bytes = encodePng16(d, w, h, scale);
    QVERIFY(bytes.size() > 8);
    QVERIFY(std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0);
    QCOMPARE(bytes.substr(12, 4), std::string("IHDR"));
    QCOMPARE(be32(bytes, 16), std::uint32_t(w));
    QCOMPARE(be32(bytes, 20), std::uint32_t(h));
    QCOMPARE(int(std::uint8_t(bytes[24])), 16); // bit depth
    QCOMPARE(int(std::uint8_t(bytes[25])), 0);  // colour type: greyscale
    int W = 0, H = 0;
    const std::vector<std::uint16_t> v = decodePng16(bytes, W, H);
    QCOMPARE(W, w);
    QCOMPARE(H, h);
    QCOMPARE(v.size(), d.size());
    QCOMPARE(int(v[0]), 0);
    QCOMPARE(int(v[1]), 65535);
    QCOMPARE(int(v[2]), 0);
    QCOMPARE(int(v[3]), 0);
    QCOMPARE(int(v[4]), 65535);
    QCOMPARE(int(v[5]), 0);
    QCOMPARE(int(v[6]), 1);
    for (std::size_t k = 7; k < d.size(); ++k) {
        if (d[k] == 0) {
            QCOMPARE(int(v[k]), 0);
            continue;
        }
        const double back = v[k] * scale;
        if (d[k] >= 65535 * scale) {
            QCOMPARE(int(v[k]), 65535);
        } else {
            QVERIFY2(std::abs(back - d[k]) <= scale / 2 + 1e-7,
                     qPrintable(QString("%1 vs %2").arg(back).arg(d[k])));
        }
    }
    // A value exactly on the grid survives exactly; a 1x1 image works.
    const std::string one = encodePng16(std::vector<float>{0.1234f}, 1, 1, scale);
    QCOMPARE(int(decodePng16(one, W, H)[0]), 1234);
    QCOMPARE(W, 1);
    QCOMPARE(H, 1);
    // A different scale (1 mm).
    const std::string mm = encodePng16(std::vector<float>{1.0f, 2.5f}, 2, 1, 0.001);
    const auto vm = decodePng16(mm, W, H);
    QCOMPARE(int(vm[0]), 1000);
    QCOMPARE(int(vm[1]), 2500);
}

void TestImageIO::png16Deterministic() {
    const std::vector<float> d = randomDepth(640, 480, 2);
    const std::string a = encodePng16(d, 640, 480, 1e-4);
    const std::string b = encodePng16(d, 640, 480, 1e-4);
    QVERIFY(a == b);
    // No time stamps or text: only IHDR, IDAT..., IEND.
    for (const std::string& t : chunkTypes(a))
        QVERIFY2(t == "IHDR" || t == "IDAT" || t == "IEND", qPrintable(QString::fromStdString(t)));
    QCOMPARE(chunkTypes(a).back(), std::string("IEND"));
    // Compressed: far below the raw 614 kB for smooth data.
    std::vector<float> smooth(640 * 480, 0.5f);
    QVERIFY(encodePng16(smooth, 640, 480, 1e-4).size() < 10000);
}

void TestImageIO::png16Errors() {
    int W = 0, H = 0;
    QVERIFY_THROWS_EXCEPTION(IoError, decodePng16("", W, H));
    QVERIFY_THROWS_EXCEPTION(IoError, decodePng16("not a png at all", W, H));
    const std::string good = encodePng16(randomDepth(50, 40, 3), 50, 40, 1e-4);
    // Truncated stream.
    QVERIFY_THROWS_EXCEPTION(IoError, decodePng16(good.substr(0, good.size() / 2), W, H));
    // Corrupt compressed data (IHDR intact).
    std::string corrupt = good;
    for (std::size_t k = 45; k < 90 && k < corrupt.size(); ++k)
        corrupt[k] = char(corrupt[k] ^ 0x5A);
    QVERIFY_THROWS_EXCEPTION(IoError, decodePng16(corrupt, W, H));
    // An 8-bit grey image (IHDR bit depth patched, CRC recomputed) is rejected by name.
    std::string eight = good;
    eight[24] = 8;
    const std::uint32_t crc = crc32(eight.data() + 12, 17);
    for (int b = 0; b < 4; ++b)
        eight[std::size_t(29 + b)] = char((crc >> (24 - 8 * b)) & 0xFF);
    try {
        decodePng16(eight, W, H);
        QFAIL("8-bit PNG accepted");
    } catch (const IoError& e) {
        QVERIFY2(std::string(e.what()).find("16-bit") != std::string::npos, e.what());
        QVERIFY2(std::string(e.what()).find("bit depth 8") != std::string::npos, e.what());
    }
    // RGB colour type likewise.
    std::string rgb = good;
    rgb[25] = 2;
    const std::uint32_t crc2 = crc32(rgb.data() + 12, 17);
    for (int b = 0; b < 4; ++b)
        rgb[std::size_t(29 + b)] = char((crc2 >> (24 - 8 * b)) & 0xFF);
    QVERIFY_THROWS_EXCEPTION(IoError, decodePng16(rgb, W, H));
    // Encoding with a size that does not match the data, or a bad scale.
    QVERIFY_THROWS_EXCEPTION(IoError, encodePng16(std::vector<float>{1.f, 2.f, 3.f}, 2, 2, 1e-4));
    QVERIFY_THROWS_EXCEPTION(IoError, encodePng16({}, 0, 0, 1e-4));
    QVERIFY_THROWS_EXCEPTION(IoError, encodePng16(std::vector<float>{1.f}, 1, 1, 0.0));
}

void TestImageIO::exrRoundTrip() {
    QTemporaryDir tmp;
    QVERIFY(tmp.isValid());
    const fs::path dir = tmp.path().toStdString();
    const int w = 64, h = 48;
    std::vector<float> d = randomDepth(w, h, 4);
    d[0] = 0.f;
    d[1] = 1e-30f;
    d[2] = 123456.789f;
    d[3] = 0.333333343f;
    const fs::path file = dir / "view.exr";
    writeExr(file, d, w, h);
    QVERIFY(fs::exists(file));
    int W = 0, H = 0;
    const std::vector<float> back = readExr(file, W, H);
    QCOMPARE(W, w);
    QCOMPARE(H, h);
    QVERIFY(back == d); // float32 stored losslessly (ZIP)
    // Atomic write: no temporary file left beside it; overwriting works.
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        (void)e;
        ++files;
    }
    QCOMPARE(files, 1);
    std::vector<float> d2(std::size_t(w) * std::size_t(h), 0.75f);
    writeExr(file, d2, w, h);
    QVERIFY(readExr(file, W, H) == d2);
    // Identical input gives identical bytes.
    writeExr(dir / "a.exr", d, w, h);
    writeExr(dir / "b.exr", d, w, h);
    QVERIFY(readFile(dir / "a.exr") == readFile(dir / "b.exr"));
}

void TestImageIO::exrErrors() {
    QTemporaryDir tmp;
    const fs::path dir = tmp.path().toStdString();
    const std::vector<float> d(12, 1.f);
    // Unwritable target: the folder does not exist (we may run as root, so permissions would
    // not stop us); the message names the file.
    const fs::path bad = dir / "missing" / "sub" / "x.exr";
    try {
        writeExr(bad, d, 4, 3);
        QFAIL("writeExr into a missing folder did not throw");
    } catch (const IoError& e) {
        QVERIFY2(std::string(e.what()).find(bad.string()) != std::string::npos, e.what());
    }
    // A regular file used as a folder.
    writeFileAtomic(dir / "plain", "x");
    QVERIFY_THROWS_EXCEPTION(IoError, writeExr(dir / "plain" / "x.exr", d, 4, 3));
    QVERIFY_THROWS_EXCEPTION(IoError, writeExr(dir / "y.exr", d, 5, 3)); // size mismatch
    QVERIFY(!fs::exists(dir / "y.exr"));
    int W = 0, H = 0;
    try {
        readExr(dir / "nope.exr", W, H);
        QFAIL("readExr of a missing file did not throw");
    } catch (const IoError& e) {
        QVERIFY2(std::string(e.what()).find("nope.exr") != std::string::npos, e.what());
    }
    writeFileAtomic(dir / "garbage.exr", "this is not an OpenEXR file at all");
    QVERIFY_THROWS_EXCEPTION(IoError, readExr(dir / "garbage.exr", W, H));
}

void TestImageIO::npyFormat() {
    const int H = 5, W = 7;
    std::vector<float> pts(std::size_t(H * W * 3));
    for (std::size_t k = 0; k < pts.size(); ++k)
        pts[k] = float(k) * 0.25f - 3.0f;
    const std::string npy = encodeNpyFloat32(pts, {H, W, 3});
    QVERIFY(npy.size() > 10);
    QVERIFY(std::memcmp(npy.data(), "\x93NUMPY", 6) == 0);
    QCOMPARE(int(std::uint8_t(npy[6])), 1); // format 1.0
    QCOMPARE(int(std::uint8_t(npy[7])), 0);
    const std::size_t hlen =
        std::size_t(std::uint8_t(npy[8])) | (std::size_t(std::uint8_t(npy[9])) << 8);
    QCOMPARE((10 + hlen) % 64, std::size_t(0));
    const std::string header = npy.substr(10, hlen);
    QCOMPARE(header.back(), '\n');
    QVERIFY(header.find("'descr': '<f4'") != std::string::npos);
    QVERIFY(header.find("'fortran_order': False") != std::string::npos);
    QVERIFY(header.find("'shape': (5, 7, 3)") != std::string::npos);
    QVERIFY(header.rfind("{", 0) == 0);
    // Only spaces between the closing brace and the newline.
    const std::size_t brace = header.find('}');
    QVERIFY(brace != std::string::npos);
    for (std::size_t k = brace + 1; k + 1 < header.size(); ++k)
        QCOMPARE(header[k], ' ');
    QCOMPARE(npy.size(), 10 + hlen + pts.size() * 4);
    QVERIFY(std::memcmp(npy.data() + 10 + hlen, pts.data(), pts.size() * 4) == 0);
    // Little-endian float32: 1.0f is 00 00 80 3F.
    const std::string single = encodeNpyFloat32(std::vector<float>{1.0f}, {1});
    const std::size_t h1 =
        std::size_t(std::uint8_t(single[8])) | (std::size_t(std::uint8_t(single[9])) << 8);
    QVERIFY(single.substr(10, h1).find("'shape': (1,)") != std::string::npos);
    QCOMPARE(single.substr(10 + h1), std::string("\x00\x00\x80\x3F", 4));
    // A shape that does not match the data.
    QVERIFY_THROWS_EXCEPTION(IoError, encodeNpyFloat32(pts, {H, W, 2}));
}

QTEST_APPLESS_MAIN(TestImageIO)
#include "test_imageio.moc"
