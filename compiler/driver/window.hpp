// The preview window: one SDL2 window that shows an RGB image exactly (8 bits per channel, one screen
// pixel per image pixel: SDL's software renderer, no filtering, no scaling) and collects the viewer's
// input (a left-button drag orbits, the wheel zooms, keys pick the AOV or quit).
//
// Every SDL call is made on the window's own thread, which waits for SDL events (10 ms at a time),
// presents the newest pending image and accumulates the input; the methods below only exchange data
// with it under a lock, so the renderer can call them from any thread without blocking on the window.
// One window at a time per process (SDL's event queue is global).  Without SDL2 at build time
// (ISF_HAVE_SDL2 undefined) this compiles to stubs: open() fails with "isfc was built without SDL2".
#pragma once
#include <cstdint>
#include <memory>
#include <string>

namespace isf::cli {

struct WindowEvents {                  // accumulated since the last take()
    double orbit_dx = 0, orbit_dy = 0; // left-button mouse drag, in window pixels (x right, y down)
    int zoom = 0;                      // wheel steps since the last take: > 0 towards (closer), < 0 away
    int aov = -1;                      // the last AOV key pressed: 0 shade (key 1 or s), 1 depth (2 or d), 2 normal (3 or n), 3 variance (4 or v); -1 none
    bool quit = false;                 // the window was closed, or q / Escape pressed
    bool any() const;                  // anything at all
};

class Window {
  public:
    // Opens a w x h window titled `title`, at the top-left corner of the screen (x = y = 0), on a thread of its
    // own that makes every SDL call.  Returns null with `why` filled ("isfc was built without SDL2",
    // "no display (DISPLAY is not set)", or SDL's error) when it cannot.
    static std::unique_ptr<Window> open(int w, int h, const std::string& title, std::string& why);
    ~Window(); // closes the window, joins the thread, SDL_Quit
    // Shows an image: rgb floats (3 per pixel, linear 0..1, row 0 at the top), converted to 8 bits exactly as
    // v <= 0 (or NaN) -> 0, v >= 1 -> 255, else lround(255 * v).  The window is resized to w x h when the size
    // differs.  Thread-safe, never blocks on the window thread (copies into a pending buffer).
    void show(const float* rgb, int w, int h);
    void set_title(const std::string& title); // thread-safe
    WindowEvents take();                      // thread-safe
    // Blocks until an event arrives or `ms` milliseconds pass; true when events are pending.
    bool wait(int ms);
    // Frames the window thread has presented so far (for tests: a screenshot after frames() >= n shows frame n).
    // Precisely: the number of the last show() presented (calls counted from 1), so an image replaced by a
    // newer one before the window thread got to it is skipped, and then frames() >= n shows frame n or later.
    uint64_t frames() const;

    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    struct State; // shared with the window thread (window.cpp)

  private:
    explicit Window(std::unique_ptr<State> s);
    std::unique_ptr<State> s_;
};

bool window_supported(); // built with SDL2

} // namespace isf::cli
