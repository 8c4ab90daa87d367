#include "image_io.hpp"

#include "isf_api_internal.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <fcntl.h>
#include <mutex>
#include <png.h>
#include <sys/stat.h>
#include <thread>
#include <unistd.h>
#include <vector>

#ifndef ISF_OIIO_MODULE_BUILD
#define ISF_OIIO_MODULE_BUILD ""
#endif
#ifndef ISF_OIIO_MODULE_INSTALL
#define ISF_OIIO_MODULE_INSTALL ""
#endif

namespace isf {

namespace {

std::string extension(const std::string& path) {
    size_t slash = path.find_last_of('/');
    size_t dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string e = path.substr(dot + 1);
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

std::string dir_of(const std::string& path) {
    size_t slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    if (slash == 0) return "/";
    return path.substr(0, slash);
}

// A fresh temporary name next to path, keeping its extension (OpenImageIO picks the format by it).
std::string temp_name(const std::string& path) {
    std::string dir = dir_of(path);
    size_t slash = path.find_last_of('/');
    std::string base = path.substr(slash == std::string::npos ? 0 : slash + 1);
    std::string ext = extension(path);
    static std::atomic<unsigned> counter{0};
    return dir + "/." + base + ".tmp" + std::to_string(getpid()) + "_" + std::to_string(counter++) +
           (ext.empty() ? "" : "." + ext);
}

// The formats this build of OpenImageIO writes (oiiotool --list-formats), by extension; PFM isfc
// writes itself (OpenImageIO 2.4 only reads it).
const char* const kWritable[] = {"png", "exr", "sxr", "mxr", "tif", "tiff", "tx", "jpg", "jpeg", "jpe", "jfif", "bmp",
                                 "dib", "tga", "tpic", "hdr", "rgbe", "ppm", "pgm", "pbm", "pnm", "webp", "gif", "dpx",
                                 "fits", "sgi", "rgb", "rgba", "bw", "iff", "rla", "jp2", "j2k", "heif", "heic", "avif",
                                 "ico", "zfile", "pfm"};

// ---- the OpenImageIO module ----

using write_fn = int (*)(const char*, int, int, int, const float*, int, char*, size_t);
using read_fn = int (*)(const char*, int*, int*, int*, float**, char*, size_t);
using write_named_fn = int (*)(const char*, int, int, int, const float*, const char*, const char*, char*, size_t);
using read_named_fn = int (*)(const char*, int*, int*, int*, float**, char*, size_t, char*, size_t, char*, size_t);

struct Module {
    std::once_flag once;
    write_fn write = nullptr;
    read_fn read = nullptr;
    write_named_fn write_named = nullptr;
    read_named_fn read_named = nullptr;
    std::string error;
};
Module& module() {
    static Module m;
    return m;
}

std::string self_dir() {
    char buf[PATH_MAX];
    ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return "";
    buf[n] = 0;
    return dir_of(buf);
}

void load_module() {
    Module& m = module();
    std::call_once(m.once, [&m] {
        // ISF_OIIO_MODULE, then next to the executable, then the install and build locations
        std::vector<std::string> tries;
        if (const char* env = std::getenv("ISF_OIIO_MODULE")) tries.push_back(env);
        std::string here = self_dir();
        if (!here.empty()) {
            tries.push_back(here + "/libisf_oiio.so");
            tries.push_back(here + "/../lib/isf/libisf_oiio.so");
        }
        if (*ISF_OIIO_MODULE_INSTALL) tries.push_back(ISF_OIIO_MODULE_INSTALL);
        if (*ISF_OIIO_MODULE_BUILD) tries.push_back(ISF_OIIO_MODULE_BUILD);
        for (const std::string& path : tries) {
            void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
            if (!h) continue;
            m.write = reinterpret_cast<write_fn>(::dlsym(h, "isf_oiio_write"));
            m.read = reinterpret_cast<read_fn>(::dlsym(h, "isf_oiio_read"));
            m.write_named = reinterpret_cast<write_named_fn>(::dlsym(h, "isf_oiio_write_named"));
            m.read_named = reinterpret_cast<read_named_fn>(::dlsym(h, "isf_oiio_read_named"));
            if (m.write && m.read && m.write_named && m.read_named) return;
        }
        m.error = "cannot load libisf_oiio.so (the OpenImageIO module) from";
        for (const std::string& path : tries) m.error += " " + path;
    });
}

// Writes an image atomically: write(tmp, err, errlen) writes it to a temporary file next to path
// (returning 0, or -1 with a message), which is then renamed over path.  Returns "" or the error.
template <class Write>
std::string write_via_temp(const std::string& path, Write write) {
    std::string tmp = temp_name(path);
    char err[512] = "";
    if (write(tmp.c_str(), err, sizeof err) != 0) {
        ::unlink(tmp.c_str());
        return "cannot write '" + path + "': " + err;
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        std::string why = std::strerror(errno);
        ::unlink(tmp.c_str());
        return "cannot write '" + path + "': " + why;
    }
    return "";
}

// PNG, 8 bits a channel, through libpng (its simplified API) rather than OpenImageIO: the common output
// then needs no module, whose 261 libraries take 0.3 s to load, as long as the render of a small scene.
// Each value as OpenImageIO quantises a float to 8 bits: 255 x + 1/2, truncated, clamped to [0, 255]
// (NaN: 0), so that the bytes are the same whichever writes them.
std::string write_png(const std::string& path, int width, int height, int channels, const float* data) {
    if (width <= 0 || height <= 0 || (channels != 1 && channels != 3))
        return "cannot write '" + path + "': not an image of 1 or 3 channels";
    size_t n = size_t(width) * size_t(height) * size_t(channels);
    std::vector<png_byte> bytes(n);
    for (size_t i = 0; i < n; i++) {
        float s = data[i] * 255.0f + 0.5f;
        bytes[i] = s >= 255.0f ? png_byte(255) : s > 0.0f ? png_byte(s) : png_byte(0);
    }
    return write_via_temp(path, [&](const char* tmp, char* err, size_t errlen) {
        png_image img;
        std::memset(&img, 0, sizeof img);
        img.version = PNG_IMAGE_VERSION;
        img.width = png_uint_32(width);
        img.height = png_uint_32(height);
        img.format = channels == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
        if (png_image_write_to_file(&img, tmp, 0, bytes.data(), png_int_32(width) * channels, nullptr)) return 0;
        std::snprintf(err, errlen, "%s", img.message[0] ? img.message : "libpng failed");
        png_image_free(&img);
        return -1;
    });
}

// PFM (the portable float map): "PF" (3 channels) or "Pf" (1), width and height, -1 (little-endian),
// rows from the bottom up.
std::string write_pfm(const std::string& path, int width, int height, int channels, const float* data) {
    std::string body = std::string(channels == 3 ? "PF" : "Pf") + "\n" + std::to_string(width) + " " +
                       std::to_string(height) + "\n-1.0\n";
    body.reserve(body.size() + size_t(width) * height * channels * 4);
    for (int j = height - 1; j >= 0; j--)
        body.append(reinterpret_cast<const char*>(data + size_t(j) * width * channels), size_t(width) * channels * 4);
    return write_text_file(path, body);
}

} // namespace

// The loading thread is joined at exit: a process that ends while it is still in dlopen (an early
// error after the preload began) would otherwise leave the libraries' static initialisation half
// done (LeakSanitizer reported their allocations as leaks).  The module's state is made first, so
// that it is destroyed after the join.
void preload_image_module() {
    module();
    static struct Loader {
        std::thread thread;
        ~Loader() {
            if (thread.joinable()) thread.join();
        }
    } loader;
    static std::once_flag once;
    std::call_once(once, [] { loader.thread = std::thread([] { load_module(); }); });
}

bool image_written_without_module(const std::string& path) {
    std::string e = extension(path);
    return e == "pfm" || e == "png";
}

bool image_format_is_float(const std::string& path) {
    std::string e = extension(path);
    return e == "exr" || e == "sxr" || e == "mxr" || e == "pfm" || e == "tif" || e == "tiff" || e == "hdr" || e == "rgbe";
}

std::string check_output_path(const std::string& path, const std::string& input) {
    if (path.empty()) return "an empty output path";
    std::string ext = extension(path);
    if (ext.empty()) return "'" + path + "' has no extension, so no image format (use .png, .exr, .tif, .pfm, ...)";
    bool known = false;
    for (const char* w : kWritable) known |= ext == w;
    if (!known) return "'" + path + "': unknown image format '." + ext + "' (use .png, .exr, .tif, .pfm, .jpg, ...)";
    return check_output_file(path, input);
}

std::string check_output_file(const std::string& path, const std::string& input) {
    if (path.empty()) return "an empty output path";
    std::string dir = dir_of(path);
    struct stat st;
    if (::stat(dir.c_str(), &st) != 0) return "cannot write '" + path + "': the directory '" + dir + "' does not exist";
    if (!S_ISDIR(st.st_mode)) return "cannot write '" + path + "': '" + dir + "' is not a directory";
    if (::access(dir.c_str(), W_OK) != 0) return "cannot write '" + path + "': the directory '" + dir + "' is not writable";
    struct stat pst;
    if (::stat(path.c_str(), &pst) == 0) {
        if (S_ISDIR(pst.st_mode)) return "cannot write '" + path + "': it is a directory";
        struct stat ist;
        if (!input.empty() && ::stat(input.c_str(), &ist) == 0 && ist.st_dev == pst.st_dev && ist.st_ino == pst.st_ino)
            return "the output '" + path + "' is the input file; refusing to overwrite it";
    }
    return "";
}

std::string write_image(const std::string& path, int width, int height, int channels, const float* data) {
    const std::string ext = extension(path);
    if (ext == "pfm") return write_pfm(path, width, height, channels, data);
    if (ext == "png") return write_png(path, width, height, channels, data);
    load_module();
    Module& m = module();
    if (!m.write) return "cannot write '" + path + "': " + m.error;
    return write_via_temp(path, [&](const char* tmp, char* err, size_t errlen) {
        return m.write(tmp, width, height, channels, data, image_format_is_float(path), err, errlen);
    });
}

std::string write_text_file(const std::string& path, const std::string& text) {
    std::string tmp = temp_name(path);
    int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0) return "cannot write '" + path + "': " + std::strerror(errno);
    size_t done = 0;
    while (done < text.size()) {
        ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        if (n <= 0) {
            std::string why = std::strerror(errno);
            ::close(fd);
            ::unlink(tmp.c_str());
            return "cannot write '" + path + "': " + why;
        }
        done += size_t(n);
    }
    if (::close(fd) != 0 || ::rename(tmp.c_str(), path.c_str()) != 0) {
        std::string why = std::strerror(errno);
        ::unlink(tmp.c_str());
        return "cannot write '" + path + "': " + why;
    }
    return "";
}

std::string read_image(const std::string& path, int& width, int& height, int& channels, std::vector<float>& data) {
    load_module();
    Module& m = module();
    if (!m.read) return "cannot read the image '" + path + "': " + m.error;
    float* px = nullptr;
    char err[512] = "";
    if (m.read(path.c_str(), &width, &height, &channels, &px, err, sizeof err) != 0)
        return "cannot read the image '" + path + "': " + err;
    data.assign(px, px + size_t(width) * height * channels);
    std::free(px);
    return "";
}

// ---- image sets ----

namespace {
const char* const kSetChannels[] = {"R", "G", "B", "Z", "N.X", "N.Y", "N.Z", "variance", "coverage"};
constexpr int kSetN = 9;

// The lines of a text (the module passes channel names and attributes one a line).
std::vector<std::string> lines_of(const char* text) {
    std::vector<std::string> out;
    std::string line;
    for (const char* c = text;; c++) {
        if (*c == '\n' || *c == 0) {
            if (*c == '\n' || !line.empty()) out.push_back(line);
            line.clear();
            if (*c == 0) break;
        } else {
            line += *c;
        }
    }
    return out;
}
} // namespace

std::string write_image_set(const std::string& path, const ImageSet& s) {
    if (extension(path) != "exr") return "cannot write '" + path + "': an image set is an OpenEXR file (.exr)";
    size_t n = size_t(s.width) * s.height;
    if (s.width <= 0 || s.height <= 0 || s.rgb.size() != 3 * n || s.depth.size() != n || s.normal.size() != 3 * n ||
        s.variance.size() != n || s.coverage.size() != n)
        return "cannot write '" + path + "': incomplete image set";
    std::vector<float> data(n * kSetN);
    for (size_t p = 0; p < n; p++) {
        float* d = &data[p * kSetN];
        for (int c = 0; c < 3; c++) d[c] = s.rgb[3 * p + c], d[4 + c] = s.normal[3 * p + c];
        d[3] = s.depth[p];
        d[7] = s.variance[p];
        d[8] = s.coverage[p];
    }
    std::string names;
    for (int c = 0; c < kSetN; c++) names += std::string(c ? "\n" : "") + kSetChannels[c];
    char angle[64];
    std::snprintf(angle, sizeof angle, "%.17g", s.pixel_angle);
    std::string attrs = "pixel_angle=" + std::string(angle) + "\nmethod=" + s.method + "\nscene=" + s.scene + "\n";
    load_module();
    Module& m = module();
    if (!m.write_named) return "cannot write '" + path + "': " + m.error;
    return write_via_temp(path, [&](const char* tmp, char* err, size_t errlen) {
        return m.write_named(tmp, s.width, s.height, kSetN, data.data(), names.c_str(), attrs.c_str(), err, errlen);
    });
}

std::string read_image_set(const std::string& path, ImageSet& s) {
    load_module();
    Module& m = module();
    if (!m.read_named) return "cannot read '" + path + "': " + m.error;
    int w = 0, h = 0, ch = 0;
    float* px = nullptr;
    std::vector<char> names(4096), attrs(8192);
    char err[512] = "";
    if (m.read_named(path.c_str(), &w, &h, &ch, &px, names.data(), names.size(), attrs.data(), attrs.size(), err, sizeof err) != 0)
        return "cannot read '" + path + "': " + err;
    std::vector<std::string> chans = lines_of(names.data());
    int idx[kSetN];
    std::string missing;
    for (int c = 0; c < kSetN; c++) {
        idx[c] = -1;
        for (int k = 0; k < int(chans.size()) && k < ch; k++)
            if (chans[size_t(k)] == kSetChannels[c]) idx[c] = k;
        if (idx[c] < 0) missing += std::string(missing.empty() ? "" : ", ") + kSetChannels[c];
    }
    s = ImageSet{};
    s.pixel_angle = 0;
    for (const std::string& kv : lines_of(attrs.data())) {
        size_t eq = kv.find('=');
        std::string key = kv.substr(0, eq), val = eq == std::string::npos ? "" : kv.substr(eq + 1);
        if (key == "pixel_angle") s.pixel_angle = std::strtod(val.c_str(), nullptr);
        if (key == "method") s.method = val;
        if (key == "scene") s.scene = val;
    }
    if (!missing.empty() || !(s.pixel_angle > 0)) {
        std::free(px);
        return "'" + path + "' is not an image set of isfc render --aov all=FILE.exr (" +
               (missing.empty() ? std::string("no isf:pixel_angle attribute") : "no channel " + missing) + ")";
    }
    s.width = w, s.height = h;
    size_t n = size_t(w) * h;
    s.rgb.resize(3 * n), s.normal.resize(3 * n), s.depth.resize(n), s.variance.resize(n), s.coverage.resize(n);
    for (size_t p = 0; p < n; p++) {
        const float* d = px + p * size_t(ch);
        for (int c = 0; c < 3; c++) s.rgb[3 * p + c] = d[idx[c]], s.normal[3 * p + c] = d[idx[4 + c]];
        s.depth[p] = d[idx[3]];
        s.variance[p] = d[idx[7]];
        s.coverage[p] = d[idx[8]];
    }
    std::free(px);
    return "";
}

std::vector<float> aov_for_display(const std::string& name, size_t n, const float* src, const float* coverage, int& channels) {
    // the runtime's scaling (isf_renderer_write_image's), so that isfc and an embedding program agree
    int buffer = name == "normal" ? ISF_BUFFER_NORMAL : name == "depth" ? ISF_BUFFER_DEPTH : ISF_BUFFER_VARIANCE;
    std::vector<float> v(3 * n);
    isf_buffer_display(buffer, n, src, coverage, v.data(), &channels);
    v.resize(size_t(channels) * n);
    return v;
}

} // namespace isf
