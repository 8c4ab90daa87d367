// A live view (isfc preview and isfc repl): the progressive render of a compiled surface, refined by
// one thread while a display thread shows the current estimate at a fixed rate (paper section 2.5) in
// a window, in the terminal (24-bit colour half blocks) and/or in an image file rewritten every frame.
// start() shows the first, coarse frame before it returns (64 iterations); every later change of the
// surface, camera, params or image size is a new start() that restarts refinement from the coarse
// estimate.
#pragma once
#include "frontend.hpp"
#include "jit.hpp"

#include "isf/render.h"

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace isf::cli {

class Window;

// A compiled surface: what the frontend made of it and its two kernels (released with it).
struct Compiled {
    std::unique_ptr<FrontendResult> fr;
    Jit* jit = nullptr;
    Kernels k;
    double compile_ms = 0; // frontend and JIT together
    Compiled() = default;
    Compiled(const Compiled&) = delete;
    Compiled& operator=(const Compiled&) = delete;
    ~Compiled() {
        if (jit && k.handle) jit->release(k.handle);
    }
};

// Compiles fr's graph with jit; null with err.
std::shared_ptr<Compiled> compile_kernels(std::unique_ptr<FrontendResult> fr, Jit& jit, std::string& err);

// Camera moves (the window's drag and wheel, the REPL's :camera orbit and zoom).  orbit turns the eye
// around the target: az degrees about the up direction, then el degrees towards up (the angle
// between the view and up kept within 1..179 degrees).  zoom divides the eye's distance by factor.
void orbit(Scene& sc, double az_deg, double el_deg);
void zoom(Scene& sc, double factor);

// The buffer a preview shows (REFERENCE: isfc repl, :show).
enum class Aov { Shade, Depth, Normal, Variance };
bool parse_aov(const std::string& s, Aov& out);
const char* aov_name(Aov a);

// The image as 24-bit colour half blocks ("▀": the upper pixel the foreground, the lower one the
// background), scaled to fit cols columns and rows lines (0: any number), then a status line; drawn
// from the top left of the terminal.
std::string terminal_frame(const std::vector<float>& rgb, int w, int h, int cols, int rows, const std::string& status);

// Every line the REPL and the previews print goes through this lock, so that a terminal frame drawn
// by the display thread never lands inside one.
std::mutex& output_mutex();

struct LiveOutputs {
    std::string file;          // rewritten every frame ("" none)
    bool terminal = false;     // half blocks at the top of the terminal
    int cols = 80, rows = 0;   // the terminal area the image may fill (rows 0: as the width gives)
    bool keep_cursor = false;  // save and restore the cursor around a terminal frame (a prompt is below it)
    Window* window = nullptr;  // shown there (and the title set to the status line)
    std::string label;         // the status line's first words (the file's name)
    // Called on the display thread once when a render is complete (after its last frame).
    std::function<void(const isf_stats&)> on_done;
};

class LiveView {
  public:
    LiveView(LiveOutputs out, double refresh_ms);
    ~LiveView();
    LiveView(const LiveView&) = delete;
    LiveView& operator=(const LiveView&) = delete;

    // Stops the render in progress and starts one of c with scene (its camera, light, image size and
    // bounds; params: the values of c's params, in order).  Shows the first frame before it returns.  False with err when the
    // renderer cannot be made: the previous render (stopped) and its image stay.
    bool start(std::shared_ptr<Compiled> c, const Scene& scene, const std::vector<double>& params, std::string& err);
    // Stops the threads; the last frame stays shown.
    void stop();
    // Which buffer is shown; redraws the last frame.
    void set_aov(Aov a);
    Aov aov() const;
    // Shows the frames in this window from now on (null: in none).
    void set_window(Window* w);
    bool running() const { return r_ != nullptr; }
    // The level of detail of the renders started from now on (isf_render_options.lod; 0: none).
    void set_lod(double lod) { lod_ = lod; }
    double lod() const { return lod_; }
    // The statistics of the current render (zeros before the first start).
    isf_stats stats();
    // Milliseconds from the start() call to its first frame.
    double first_frame_ms() const { return first_frame_ms_; }
    // Why a frame could not be shown (the preview file could not be written), or "".
    std::string failure();
    // The compiled surface being rendered (null before the first start).
    std::shared_ptr<Compiled> compiled() const { return c_; }

  private:
    static void frame_cb(void* user, const isf_image* img, const isf_stats* st);
    void present(const isf_stats& st); // converts shown_ and shows it (mu_ held)

    LiveOutputs out_;
    double refresh_ms_;
    double lod_ = 0;
    std::shared_ptr<Compiled> c_;
    isf_renderer* r_ = nullptr;
    isf_refiner* refiner_ = nullptr;
    isf_display* display_ = nullptr;
    int w_ = 0, h_ = 0;
    // the display thread's snapshot, and the frame shown (copied from it under mu_)
    struct Buffers {
        std::vector<float> rgb, depth, normal, variance, coverage;
        void alloc(int w, int h);
        isf_image image();
    } snap_, shown_;
    mutable std::mutex mu_; // the buffers, the outputs, aov_
    Aov aov_ = Aov::Shade;
    isf_stats last_{};
    bool done_reported_ = false;
    std::string failure_;
    double first_frame_ms_ = 0;
};

} // namespace isf::cli
