#include "core/dataset/ImageIO.h"
#include "core/common/Error.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <png.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <system_error>

namespace gf {
namespace {

void checkSize(const char* what, std::size_t n, int width, int height) {
    if (width <= 0 || height <= 0 || std::size_t(width) * std::size_t(height) != n)
        throw IoError(std::string(what) + ": image of " + std::to_string(width) + "x" +
                      std::to_string(height) + " pixels does not match " + std::to_string(n) +
                      " values");
}

// ---- libpng --------------------------------------------------------------------------------
// libpng reports errors by longjmp. The functions that call setjmp hold no C++ objects with
// destructors (all state lives in the PngState struct owned by the caller), so the jump never
// skips a destructor.

struct PngState {
    char message[256] = {0};
    // write
    std::string* out = nullptr;
    // read
    const unsigned char* data = nullptr;
    std::size_t size = 0, pos = 0;
    png_structp png = nullptr;
    png_infop info = nullptr;
    unsigned char* pixels = nullptr;
    png_bytep* rows = nullptr;
    png_uint_32 width = 0, height = 0;
    int bitDepth = 0, colorType = 0;
    bool wrongFormat = false;
};

void pngError(png_structp png, png_const_charp msg) {
    auto* s = static_cast<PngState*>(png_get_error_ptr(png));
    std::snprintf(s->message, sizeof(s->message), "%s", msg ? msg : "unknown error");
    png_longjmp(png, 1);
}
void pngWarning(png_structp, png_const_charp) {} // warnings are not errors; stay quiet

void pngWriteData(png_structp png, png_bytep data, png_size_t len) {
    auto* s = static_cast<PngState*>(png_get_io_ptr(png));
    s->out->append(reinterpret_cast<const char*>(data), len);
}
void pngFlush(png_structp) {}

void pngReadData(png_structp png, png_bytep data, png_size_t len) {
    auto* s = static_cast<PngState*>(png_get_io_ptr(png));
    if (len > s->size - s->pos)
        png_error(png, "truncated data");
    std::memcpy(data, s->data + s->pos, len);
    s->pos += len;
}

// Returns true on success; rows are big-endian 16-bit grey samples.
bool pngWriteCore(PngState* s, png_bytep* rows, int width, int height) {
    s->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, s, pngError, pngWarning);
    if (!s->png) {
        std::snprintf(s->message, sizeof(s->message), "cannot create the libpng writer");
        return false;
    }
    s->info = png_create_info_struct(s->png);
    if (!s->info) {
        png_destroy_write_struct(&s->png, nullptr);
        std::snprintf(s->message, sizeof(s->message), "cannot create the libpng info");
        return false;
    }
    if (setjmp(png_jmpbuf(s->png))) {
        png_destroy_write_struct(&s->png, &s->info);
        return false;
    }
    png_set_write_fn(s->png, s, pngWriteData, pngFlush);
    // 16-bit grey, no interlace, no tIME/tEXt chunks: identical bytes for identical input.
    png_set_IHDR(s->png, s->info, png_uint_32(width), png_uint_32(height), 16, PNG_COLOR_TYPE_GRAY,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    // Depth images are mostly background zeros and smooth surfaces: the Up filter with fast
    // deflate encodes a 640x480 image in 1.6 ms instead of 12.8 ms (default
    // settings) for files of ~13 KB instead of ~9 KB.
    png_set_filter(s->png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
    png_set_compression_level(s->png, 1);
    png_write_info(s->png, s->info);
    png_write_image(s->png, rows);
    png_write_end(s->png, nullptr);
    png_destroy_write_struct(&s->png, &s->info);
    return true;
}

bool pngReadCore(PngState* s) {
    s->png = png_create_read_struct(PNG_LIBPNG_VER_STRING, s, pngError, pngWarning);
    if (!s->png) {
        std::snprintf(s->message, sizeof(s->message), "cannot create the libpng reader");
        return false;
    }
    s->info = png_create_info_struct(s->png);
    if (!s->info) {
        png_destroy_read_struct(&s->png, nullptr, nullptr);
        std::snprintf(s->message, sizeof(s->message), "cannot create the libpng info");
        return false;
    }
    if (setjmp(png_jmpbuf(s->png))) {
        png_destroy_read_struct(&s->png, &s->info, nullptr);
        std::free(s->pixels);
        std::free(s->rows);
        s->pixels = nullptr;
        s->rows = nullptr;
        return false;
    }
    png_set_read_fn(s->png, s, pngReadData);
    png_set_user_limits(s->png, 1u << 16, 1u << 16);
    png_read_info(s->png, s->info);
    int interlace = 0;
    png_get_IHDR(s->png, s->info, &s->width, &s->height, &s->bitDepth, &s->colorType, &interlace,
                 nullptr, nullptr);
    if (s->bitDepth != 16 || s->colorType != PNG_COLOR_TYPE_GRAY) {
        s->wrongFormat = true;
        png_destroy_read_struct(&s->png, &s->info, nullptr);
        return false;
    }
    png_set_interlace_handling(s->png);
    png_read_update_info(s->png, s->info);
    const std::size_t rowBytes = std::size_t(s->width) * 2;
    s->pixels = static_cast<unsigned char*>(std::malloc(rowBytes * s->height));
    s->rows = static_cast<png_bytep*>(std::malloc(sizeof(png_bytep) * s->height));
    if (!s->pixels || !s->rows)
        png_error(s->png, "out of memory");
    for (png_uint_32 y = 0; y < s->height; ++y)
        s->rows[y] = s->pixels + rowBytes * y;
    png_read_image(s->png, s->rows);
    png_read_end(s->png, nullptr);
    png_destroy_read_struct(&s->png, &s->info, nullptr);
    return true;
}

} // namespace

std::string encodePng16(std::span<const float> depth, int width, int height, double scale) {
    checkSize("encodePng16", depth.size(), width, height);
    if (!(scale > 0))
        throw IoError("encodePng16: depth scale must be positive, got " + std::to_string(scale));
    // PNG stores 16-bit samples big-endian (PNG spec, 7.1).
    std::vector<unsigned char> buf(depth.size() * 2);
    for (std::size_t k = 0; k < depth.size(); ++k) {
        const double v = double(depth[k]) / scale;
        unsigned q = 0;
        if (v > 0) // also rejects NaN: no return
            q = v >= 65535.0 ? 65535u : unsigned(std::lround(v));
        buf[2 * k] = static_cast<unsigned char>(q >> 8);
        buf[2 * k + 1] = static_cast<unsigned char>(q & 0xFF);
    }
    std::vector<png_bytep> rows(static_cast<std::size_t>(height));
    for (int y = 0; y < height; ++y)
        rows[std::size_t(y)] = buf.data() + std::size_t(y) * std::size_t(width) * 2;
    std::string out;
    PngState s;
    s.out = &out;
    if (!pngWriteCore(&s, rows.data(), width, height))
        throw IoError(std::string("encodePng16: ") + s.message);
    return out;
}

std::vector<std::uint16_t> decodePng16(const std::string& bytes, int& width, int& height) {
    if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
        throw IoError("decodePng16: not a PNG (bad signature)");
    PngState s;
    s.data = reinterpret_cast<const unsigned char*>(bytes.data());
    s.size = bytes.size();
    if (!pngReadCore(&s)) {
        if (s.wrongFormat)
            throw IoError("decodePng16: expected a 16-bit grayscale PNG, got bit depth " +
                          std::to_string(s.bitDepth) + ", colour type " +
                          std::to_string(s.colorType));
        throw IoError(std::string("decodePng16: corrupt PNG: ") + s.message);
    }
    width = int(s.width);
    height = int(s.height);
    std::vector<std::uint16_t> out(std::size_t(s.width) * s.height);
    for (std::size_t k = 0; k < out.size(); ++k)
        out[k] = std::uint16_t((unsigned(s.pixels[2 * k]) << 8) | s.pixels[2 * k + 1]);
    std::free(s.pixels);
    std::free(s.rows);
    return out;
}

void writeExr(const std::filesystem::path& file, std::span<const float> depth, int width,
              int height) {
    checkSize(("writeExr " + file.string()).c_str(), depth.size(), width, height);
    // Write beside the target, then rename: readers never see a half-written file.
    std::filesystem::path tmp = file;
    tmp += ".tmp." + std::to_string(::getpid());
    try {
        Imf::Header header(width, height);
        header.compression() = Imf::ZIP_COMPRESSION;
        header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
        Imf::FrameBuffer fb;
        fb.insert("Z", Imf::Slice(Imf::FLOAT,
                                  const_cast<char*>(reinterpret_cast<const char*>(depth.data())),
                                  sizeof(float), sizeof(float) * std::size_t(width)));
        Imf::OutputFile out(tmp.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(height);
    } catch (const std::exception& e) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw IoError(file.string() + ": cannot write EXR: " + e.what());
    }
    std::error_code ec;
    std::filesystem::rename(tmp, file, ec);
    if (ec) {
        std::error_code ec2;
        std::filesystem::remove(tmp, ec2);
        throw IoError(file.string() + ": cannot write EXR: rename failed: " + ec.message());
    }
}

std::vector<float> readExr(const std::filesystem::path& file, int& width, int& height) {
    try {
        Imf::InputFile in(file.c_str());
        const Imath::Box2i dw = in.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        if (w <= 0 || h <= 0)
            throw IoError(file.string() + ": EXR has an empty data window");
        if (!in.header().channels().findChannel("Z"))
            throw IoError(file.string() + ": EXR has no \"Z\" channel");
        std::vector<float> data(std::size_t(w) * std::size_t(h), 0.f);
        Imf::FrameBuffer fb;
        fb.insert("Z", Imf::Slice::Make(Imf::FLOAT, data.data(), dw, sizeof(float),
                                        sizeof(float) * std::size_t(w)));
        in.setFrameBuffer(fb);
        in.readPixels(dw.min.y, dw.max.y);
        width = w;
        height = h;
        return data;
    } catch (const IoError&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(file.string() + ": cannot read EXR: " + e.what());
    }
}

std::string encodeNpyFloat32(std::span<const float> data, const std::vector<int>& shape) {
    static_assert(std::endian::native == std::endian::little,
                  "encodeNpyFloat32 writes the native float layout as '<f4'");
    std::size_t count = 1;
    std::string shapeStr = "(";
    for (std::size_t i = 0; i < shape.size(); ++i) {
        if (shape[i] < 0)
            throw IoError("encodeNpyFloat32: negative dimension in shape");
        count *= std::size_t(shape[i]);
        shapeStr += std::to_string(shape[i]);
        if (shape.size() == 1 || i + 1 < shape.size())
            shapeStr += shape.size() == 1 ? "," : ", ";
    }
    shapeStr += ")";
    if (count != data.size())
        throw IoError("encodeNpyFloat32: shape " + shapeStr + " holds " + std::to_string(count) +
                      " values, got " + std::to_string(data.size()));
    // NPY format 1.0: magic, version, uint16 LE header length, then the dict padded with spaces
    // and ended by '\n' so that the payload starts at a multiple of 64 bytes.
    std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shapeStr + ", }";
    const std::size_t prefix = 10; // magic (6) + version (2) + length (2)
    std::size_t total = prefix + header.size() + 1;
    const std::size_t padded = (total + 63) / 64 * 64;
    header.append(padded - total, ' ');
    header.push_back('\n');
    if (header.size() > 65535)
        throw IoError("encodeNpyFloat32: header too long for NPY 1.0");
    std::string out;
    out.reserve(padded + data.size() * sizeof(float));
    out.append("\x93NUMPY", 6);
    out.push_back('\x01');
    out.push_back('\x00');
    out.push_back(char(header.size() & 0xFF));
    out.push_back(char((header.size() >> 8) & 0xFF));
    out += header;
    out.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(float));
    return out;
}

} // namespace gf
