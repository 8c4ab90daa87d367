// Image files for isfc, through OpenImageIO: any format it writes, chosen by the extension (PFM, which
// OpenImageIO 2.4 cannot write, is written here, and PNG through libpng).  OpenImageIO lives in a module, libisf_oiio.so,
// loaded on first use (it costs a third of a second to load).  Written atomically: to a temporary file
// in the same directory, then renamed over the target, so that a failed or interrupted write never
// leaves a half-written file.
#pragma once
#include <string>
#include <vector>

namespace isf {

// Starts loading the OpenImageIO module in the background (a render does, while it renders).
void preload_image_module();

// Whether an image at path (by its extension) is written without the module: PFM and PNG.
bool image_written_without_module(const std::string& path);

// Whether the format of path (by its extension) stores floats (EXR, PFM, TIFF, HDR).
bool image_format_is_float(const std::string& path);

// Checks, before any work, that a file can be written at path: an existing writable directory, not a
// directory itself, not the same file as `input`.  Returns "" or the reason.
std::string check_output_file(const std::string& path, const std::string& input);
// The same, and a known image format.
std::string check_output_path(const std::string& path, const std::string& input);

// Writes channels (1 or 3) floats per pixel, row 0 at the top.  Returns "" or an error message.
std::string write_image(const std::string& path, int width, int height, int channels, const float* data);

// An AOV scaled to 0..1 for display and for 8-bit formats: depth (1 float a pixel) near bright, far
// dark, background 0; normal (3 floats) 0.5 + n/2, background 0; variance (1 float) divided by its
// largest finite value.  n pixels; coverage (1 float a pixel) tells the background (0).  channels: 1 or 3.
std::vector<float> aov_for_display(const std::string& name, size_t n, const float* src, const float* coverage, int& channels);

// Writes text (a JSON file, ...) atomically.  Returns "" or an error message.
std::string write_text_file(const std::string& path, const std::string& text);

// Reads an image as floats (channels as stored); returns "" or an error message.
std::string read_image(const std::string& path, int& width, int& height, int& channels, std::vector<float>& data);

// An image set: every buffer of one render (the shaded image, depth, normal, variance, coverage; row 0
// at the top) and what isfc compare needs to measure it: its camera's pixel angle (a pixel's size at
// distance 1, 2 tan(fov / 2) / height).  Stored as one OpenEXR file with the channels R G B Z N.X N.Y
// N.Z variance coverage and the string attributes isf:pixel_angle, isf:method and isf:scene.
struct ImageSet {
    int width = 0, height = 0;
    std::vector<float> rgb, depth, normal, variance, coverage;
    double pixel_angle = 0;
    std::string method, scene;
};
std::string write_image_set(const std::string& path, const ImageSet& set); // "" or an error message
std::string read_image_set(const std::string& path, ImageSet& set);        // "" or an error message

} // namespace isf
