// libisf_oiio.so: image files through OpenImageIO, as a module that isfc loads (dlopen) only when it
// writes or reads an image: OpenImageIO brings some 260 shared libraries whose loading costs about a
// third of a second, which every other command (check, eval, the REPL) should not pay.
// A plain C interface: the module and its users need not share a C++ ABI.
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <cstring>
#include <string>

extern "C" {

// Writes channels floats a pixel (row 0 at the top) to path, as floats when as_float, else 8 bits.
// Returns 0, or -1 with a message in err.
__attribute__((visibility("default"))) int isf_oiio_write(const char* path, int width, int height, int channels,
                                                          const float* data, int as_float, char* err, size_t errlen) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        std::snprintf(err, errlen, "unknown image format");
        return -1;
    }
    OIIO::ImageSpec spec(width, height, channels, as_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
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

// Reads an image as floats.  *data is malloc'ed (the caller frees it).  Returns 0 or -1 with err.
__attribute__((visibility("default"))) int isf_oiio_read(const char* path, int* width, int* height, int* channels,
                                                         float** data, char* err, size_t errlen) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        std::snprintf(err, errlen, "%s", OIIO::geterror().c_str());
        return -1;
    }
    const OIIO::ImageSpec& spec = in->spec();
    *width = spec.width;
    *height = spec.height;
    *channels = spec.nchannels;
    size_t n = size_t(spec.width) * spec.height * spec.nchannels;
    *data = static_cast<float*>(std::malloc(n * sizeof(float) + 1));
    if (!*data) {
        std::snprintf(err, errlen, "out of memory");
        return -1;
    }
    bool ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, *data);
    if (!ok) {
        std::snprintf(err, errlen, "%s", in->geterror().c_str());
        std::free(*data);
        *data = nullptr;
    }
    in->close();
    return ok ? 0 : -1;
}

} // extern "C"
