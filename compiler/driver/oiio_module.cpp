// libisf_oiio.so: image files through OpenImageIO, as a module that isfc loads (dlopen) only when it
// writes or reads an image: OpenImageIO brings some 260 shared libraries whose loading costs about a
// third of a second, which every other command (check, eval, the REPL) should not pay.
// A plain C interface: the module and its users need not share a C++ ABI.
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

// Opens path for writing with spec, writes data (floats) and closes it.  Returns 0, or -1 with err.
int write_spec(const char* path, const OIIO::ImageSpec& spec, const float* data, char* err, size_t errlen) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        std::snprintf(err, errlen, "unknown image format");
        return -1;
    }
    if (!out->open(path, spec)) {
        std::snprintf(err, errlen, "%s", out->geterror().c_str());
        return -1;
    }
    bool ok = out->write_image(OIIO::TypeDesc::FLOAT, data);
    std::string e = ok ? "" : out->geterror();
    ok = out->close() && ok;
    if (!ok) {
        std::snprintf(err, errlen, "%s", e.empty() ? "write failed" : e.c_str());
        return -1;
    }
    return 0;
}

// Reads the pixels of an open image as floats into *data (malloc'ed).  Returns 0 or -1 with err.
int read_pixels(OIIO::ImageInput& in, int* width, int* height, int* channels, float** data, char* err, size_t errlen) {
    const OIIO::ImageSpec& spec = in.spec();
    *width = spec.width;
    *height = spec.height;
    *channels = spec.nchannels;
    size_t n = size_t(spec.width) * spec.height * spec.nchannels;
    *data = static_cast<float*>(std::malloc(n * sizeof(float) + 1));
    if (!*data) {
        std::snprintf(err, errlen, "out of memory");
        return -1;
    }
    if (!in.read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, *data)) {
        std::snprintf(err, errlen, "%s", in.geterror().c_str());
        std::free(*data);
        *data = nullptr;
        return -1;
    }
    return 0;
}

} // namespace

extern "C" {

// Writes channels floats a pixel (row 0 at the top) to path, as floats when as_float, else 8 bits.
// Returns 0, or -1 with a message in err.
__attribute__((visibility("default"))) int isf_oiio_write(const char* path, int width, int height, int channels,
                                                          const float* data, int as_float, char* err, size_t errlen) {
    OIIO::ImageSpec spec(width, height, channels, as_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
    return write_spec(path, spec, data, err, errlen);
}

// Reads an image as floats.  *data is malloc'ed (the caller frees it).  Returns 0 or -1 with err.
__attribute__((visibility("default"))) int isf_oiio_read(const char* path, int* width, int* height, int* channels,
                                                         float** data, char* err, size_t errlen) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        std::snprintf(err, errlen, "%s", OIIO::geterror().c_str());
        return -1;
    }
    int rc = read_pixels(*in, width, height, channels, data, err, errlen);
    in->close();
    return rc;
}

// Writes an image with named channels (names: one per line) and string attributes ("key=value" lines,
// stored as "isf:key"), as floats.  Returns 0, or -1 with a message in err.
__attribute__((visibility("default"))) int isf_oiio_write_named(const char* path, int width, int height, int channels,
                                                                const float* data, const char* names, const char* attrs,
                                                                char* err, size_t errlen) {
    OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::FLOAT);
    spec.channelnames.clear();
    std::string line;
    for (const char* c = names;; c++) {
        if (*c == '\n' || *c == 0) {
            spec.channelnames.push_back(line);
            line.clear();
            if (*c == 0) break;
        } else {
            line += *c;
        }
    }
    if (int(spec.channelnames.size()) != channels) {
        std::snprintf(err, errlen, "%d channel names for %d channels", int(spec.channelnames.size()), channels);
        return -1;
    }
    for (const char* c = attrs; c && *c;) {
        const char* e = std::strchr(c, '\n');
        std::string kv = e ? std::string(c, e) : std::string(c);
        size_t eq = kv.find('=');
        if (eq != std::string::npos) spec.attribute("isf:" + kv.substr(0, eq), kv.substr(eq + 1));
        c = e ? e + 1 : c + kv.size();
    }
    return write_spec(path, spec, data, err, errlen);
}

// Reads an image as floats with its channel names (one per line) and its "isf:" string attributes
// ("key=value" lines), truncated to the buffers given.  *data is malloc'ed.  Returns 0 or -1 with err.
__attribute__((visibility("default"))) int isf_oiio_read_named(const char* path, int* width, int* height, int* channels,
                                                               float** data, char* names, size_t nameslen, char* attrs,
                                                               size_t attrslen, char* err, size_t errlen) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        std::snprintf(err, errlen, "%s", OIIO::geterror().c_str());
        return -1;
    }
    if (read_pixels(*in, width, height, channels, data, err, errlen) != 0) {
        in->close();
        return -1;
    }
    const OIIO::ImageSpec& spec = in->spec();
    std::string n, a;
    for (size_t i = 0; i < spec.channelnames.size(); i++) n += (i ? "\n" : "") + spec.channelnames[i];
    for (const auto& p : spec.extra_attribs) {
        std::string key = p.name().string();
        if (key.rfind("isf:", 0) == 0 && p.type() == OIIO::TypeDesc::STRING)
            a += key.substr(4) + "=" + std::string(p.get_string()) + "\n";
    }
    in->close();
    std::snprintf(names, nameslen, "%s", n.c_str());
    std::snprintf(attrs, attrslen, "%s", a.c_str());
    return 0;
}

} // extern "C"
