// Image files for isfc, through OpenImageIO: any format it writes, chosen by the extension (PFM, which
// OpenImageIO 2.4 cannot write, is written here).  OpenImageIO lives in a module, libisf_oiio.so,
// loaded on first use (it costs a third of a second to load).  Written atomically: to a temporary file
// in the same directory, then renamed over the target, so that a failed or interrupted write never
// leaves a half-written file.
#pragma once
#include <string>
#include <vector>

namespace isf {

// Starts loading the OpenImageIO module in the background (a render does, while it renders).
void preload_image_module();

// Whether the format of path (by its extension) stores floats (EXR, PFM, TIFF, HDR).
bool image_format_is_float(const std::string& path);

// Checks, before any work, that a file can be written at path: an existing writable directory, not a
// directory itself, not the same file as `input`.  Returns "" or the reason.
std::string check_output_file(const std::string& path, const std::string& input);
// The same, and a known image format.
std::string check_output_path(const std::string& path, const std::string& input);

// Writes channels (1 or 3) floats per pixel, row 0 at the top.  Returns "" or an error message.
std::string write_image(const std::string& path, int width, int height, int channels, const float* data);

// Writes text (a JSON file, ...) atomically.  Returns "" or an error message.
std::string write_text_file(const std::string& path, const std::string& text);

// Reads an image as floats (channels as stored); returns "" or an error message.
std::string read_image(const std::string& path, int& width, int& height, int& channels, std::vector<float>& data);

} // namespace isf
