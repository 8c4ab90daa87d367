#include "image_io.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace isf {

std::string write_text_file(const std::string& path, const std::string& text);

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
    std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
    std::string ext = extension(path);
    static unsigned counter = 0;
    return dir + "/." + base + ".tmp" + std::to_string(getpid()) + "_" + std::to_string(counter++) + (ext.empty() ? "" : "." + ext);
}

} // namespace

bool image_format_is_float(const std::string& path) {
    std::string e = extension(path);
    return e == "exr" || e == "pfm" || e == "tif" || e == "tiff" || e == "hdr";
}

// PFM (the portable float map): OpenImageIO 2.4 reads it but cannot write it, so isfc writes it.
// "PF" (3 channels) or "Pf" (1), width and height, -1 (little-endian), rows from the bottom up.
static std::string write_pfm(const std::string& path, int width, int height, int channels, const float* data) {
    std::string head = std::string(channels == 3 ? "PF" : "Pf") + "\n" + std::to_string(width) + " " +
                       std::to_string(height) + "\n-1.0\n";
    std::string body;
    body.reserve(head.size() + size_t(width) * height * channels * 4);
    body += head;
    for (int j = height - 1; j >= 0; j--)
        body.append(reinterpret_cast<const char*>(data + size_t(j) * width * channels), size_t(width) * channels * 4);
    return write_text_file(path, body);
}

std::string check_output_path(const std::string& path, const std::string& input) {
    if (path.empty()) return "an empty output path";
    std::string ext = extension(path);
    if (ext.empty()) return "'" + path + "' has no extension, so no image format (use .png, .exr, .tif, .pfm, ...)";
    if (ext != "pfm" && !OIIO::ImageOutput::create(path)) return "'" + path + "': unknown image format '." + ext + "'";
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
    if (extension(path) == "pfm") return write_pfm(path, width, height, channels, data);
    std::string tmp = temp_name(path);
    auto out = OIIO::ImageOutput::create(tmp);
    if (!out) return "'" + path + "': unknown image format";
    OIIO::TypeDesc type = image_format_is_float(path) ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
    OIIO::ImageSpec spec(width, height, channels, type);
    if (!out->open(tmp, spec)) {
        std::string e = out->geterror();
        ::unlink(tmp.c_str());
        return "cannot write '" + path + "': " + e;
    }
    bool ok = out->write_image(OIIO::TypeDesc::FLOAT, data);
    std::string e = ok ? "" : out->geterror();
    ok = out->close() && ok;
    if (!ok) {
        ::unlink(tmp.c_str());
        return "cannot write '" + path + "': " + (e.empty() ? std::string("write failed") : e);
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        std::string why = std::strerror(errno);
        ::unlink(tmp.c_str());
        return "cannot write '" + path + "': " + why;
    }
    return "";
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
    auto in = OIIO::ImageInput::open(path);
    if (!in) return "cannot read the image '" + path + "': " + OIIO::geterror();
    const OIIO::ImageSpec& spec = in->spec();
    width = spec.width;
    height = spec.height;
    channels = spec.nchannels;
    data.resize(size_t(width) * height * channels);
    bool ok = in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, data.data());
    std::string e = ok ? "" : in->geterror();
    in->close();
    return ok ? "" : "cannot read the image '" + path + "': " + e;
}

} // namespace isf
