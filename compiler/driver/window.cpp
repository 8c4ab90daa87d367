// The preview window (window.hpp): an SDL2 window driven by a thread of its own, or stubs without SDL2.
//
// The window thread owns every SDL object.  It loops: wait for an SDL event (at most 10 ms), handle all
// that are queued (input is accumulated, an expose marks the window for a redraw), then take what the
// other threads left under the lock (a new title, the newest pending image) and present.  An image is
// drawn 1:1 at the top left of the window through a streaming RGB24 texture and SDL's software renderer
// into the X11 framebuffer (SDL_HINT_FRAMEBUFFER_ACCELERATION=0: no OpenGL behind the window surface), so
// the screen holds exactly the converted bytes.  When an image changes the window's size, it is presented
// once the renderer sees the new size (or after half a second, should a window manager refuse it).
#include "window.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

#if defined(ISF_HAVE_SDL2) && ISF_HAVE_SDL2
#include <SDL.h>
#include <X11/Xlib.h> // (the header only: for the error handler below; libX11 is SDL's, loaded by SDL)
#include <cstdio>
#include <dlfcn.h>
#define ISF_WINDOW_SDL 1
#else
#define ISF_WINDOW_SDL 0
#endif

namespace isf::cli {

bool WindowEvents::any() const { return orbit_dx != 0 || orbit_dy != 0 || zoom != 0 || aov >= 0 || quit; }

bool window_supported() { return ISF_WINDOW_SDL; }

// What the window thread and the other threads share: everything under m.
struct Window::State {
    std::mutex m;
    std::condition_variable cv; // input arrived; the window opened (or failed to)
    // to the window thread
    std::vector<uint8_t> pending; // the newest image not yet taken by the window thread (RGB24)
    int pending_w = 0, pending_h = 0;
    uint64_t shown = 0;           // show() calls so far; pending is number `shown`
    bool has_pending = false;
    std::string title;
    bool title_changed = false;
    bool stop = false;
    // from the window thread
    WindowEvents events;
    std::atomic<uint64_t> frames{0};
    bool open_done = false, opened = false;
    std::string why;
    std::thread thread;
};

Window::Window(std::unique_ptr<State> s) : s_(std::move(s)) {}

#if ISF_WINDOW_SDL

namespace {

// The one window of the process (SDL's event queue and video subsystem are global).
std::atomic<bool> g_window_open{false};

uint8_t to8(float v) {
    if (!(v > 0)) return 0;
    if (v >= 1) return 255;
    return uint8_t(std::lround(255 * v));
}

// Adds one SDL event to the input gathered in ev; sets redraw when the window must be drawn again.
void handle(const SDL_Event& e, WindowEvents& ev, bool& redraw) {
    switch (e.type) {
    case SDL_MOUSEMOTION:
        if (e.motion.state & SDL_BUTTON_LMASK) ev.orbit_dx += e.motion.xrel, ev.orbit_dy += e.motion.yrel;
        break;
    case SDL_MOUSEWHEEL:
        ev.zoom += e.wheel.direction == SDL_MOUSEWHEEL_FLIPPED ? -e.wheel.y : e.wheel.y;
        break;
    case SDL_KEYDOWN:
        switch (e.key.keysym.sym) {
        case SDLK_1: case SDLK_s: ev.aov = 0; break;
        case SDLK_2: case SDLK_d: ev.aov = 1; break;
        case SDLK_3: case SDLK_n: ev.aov = 2; break;
        case SDLK_4: case SDLK_v: ev.aov = 3; break;
        case SDLK_q: case SDLK_ESCAPE: ev.quit = true; break;
        default: break;
        }
        break;
    case SDL_QUIT: ev.quit = true; break;
    case SDL_WINDOWEVENT:
        switch (e.window.event) {
        case SDL_WINDOWEVENT_CLOSE: ev.quit = true; break;
        case SDL_WINDOWEVENT_SHOWN:
        case SDL_WINDOWEVENT_EXPOSED:
        case SDL_WINDOWEVENT_RESIZED:
        case SDL_WINDOWEVENT_SIZE_CHANGED:
        case SDL_WINDOWEVENT_RESTORED: redraw = true; break;
        default: break;
        }
        break;
    default: break;
    }
}

// Xlib's default error handler prints the error and exits the process with status 1.  SDL 2.26 can
// race into one as the window closes: a wake-up event (XSendEvent on its second connection) queued for
// the window it then destroys fails as a BadWindow when SDL_Quit closes that connection (seen under
// load in the window tests, about 1 run in 10).  So errors are not fatal: a BadWindow is ignored, any
// other printed.  The handler is installed before SDL_Init, because SDL puts its own in front of the
// one it finds and puts that one back when it quits, which is when this error comes.
int x_error(Display*, XErrorEvent* e) {
    if (e->error_code != BadWindow)
        std::fprintf(stderr, "isfc: warning: X error %d (request %d.%d) in the preview window\n", int(e->error_code),
                     int(e->request_code), int(e->minor_code));
    return 0;
}

// Loads libX11 (SDL's X11 backend loads the same library) and installs x_error; returns the handle
// to dlclose after SDL_Quit, or null when there is no libX11 (a Wayland-only system: nothing to guard).
void* install_x_error_handler() {
    void* x11 = dlopen("libX11.so.6", RTLD_LAZY | RTLD_LOCAL);
    if (!x11) return nullptr;
    using Handler = int (*)(Display*, XErrorEvent*);
    if (auto set = reinterpret_cast<Handler (*)(Handler)>(dlsym(x11, "XSetErrorHandler"))) set(&x_error);
    return x11;
}

// The window thread: opens the window, reports through s.open_done, runs until s.stop, closes it all.
void run(Window::State& s, int w, int h, std::string title) {
    // The program handles SIGINT itself; a preview is no game (keep the compositor, allow the screen saver);
    // no OpenGL texture behind the window surface and no filtering: the pixels go to the screen as they are.
    SDL_SetHintWithPriority(SDL_HINT_NO_SIGNAL_HANDLERS, "1", SDL_HINT_OVERRIDE);
    SDL_SetHintWithPriority(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0", SDL_HINT_OVERRIDE);
    SDL_SetHintWithPriority(SDL_HINT_RENDER_SCALE_QUALITY, "0", SDL_HINT_OVERRIDE);
    SDL_SetHint(SDL_HINT_VIDEO_X11_NET_WM_BYPASS_COMPOSITOR, "0");
    SDL_SetHint(SDL_HINT_VIDEO_ALLOW_SCREENSAVER, "1");

    SDL_Window* win = nullptr;
    SDL_Renderer* ren = nullptr;
    std::string why;
    void* x11 = install_x_error_handler();
    if (SDL_Init(SDL_INIT_VIDEO) != 0) {
        why = std::string("cannot initialise SDL video: ") + SDL_GetError();
    } else {
        if (!(win = SDL_CreateWindow(title.c_str(), 0, 0, w, h, SDL_WINDOW_SHOWN)))
            why = std::string("cannot create the window: ") + SDL_GetError();
        else if (!(ren = SDL_CreateRenderer(win, -1, SDL_RENDERER_SOFTWARE)))
            why = std::string("cannot create SDL's software renderer: ") + SDL_GetError();
    }
    {
        std::lock_guard lk(s.m);
        s.open_done = true;
        s.opened = why.empty();
        s.why = why;
    }
    s.cv.notify_all();

    SDL_Texture* tex = nullptr;
    int tw = 0, th = 0;           // the texture's size (the image's)
    std::vector<uint8_t> image;   // the image being shown
    uint64_t serial = 0;          // its number (show() calls counted from 1)
    bool unpresented = false;     // image has not been presented yet
    auto resized_at = std::chrono::steady_clock::now();
    bool redraw = false;
    while (s.opened) {
        WindowEvents ev;
        SDL_Event e;
        if (SDL_WaitEventTimeout(&e, 10)) {
            handle(e, ev, redraw);
            while (SDL_PollEvent(&e)) handle(e, ev, redraw);
        }
        std::string new_title;
        bool retitle = false, fresh = false;
        int iw = 0, ih = 0;
        {
            std::lock_guard lk(s.m);
            if (ev.any()) {
                s.events.orbit_dx += ev.orbit_dx, s.events.orbit_dy += ev.orbit_dy;
                s.events.zoom += ev.zoom;
                if (ev.aov >= 0) s.events.aov = ev.aov;
                s.events.quit = s.events.quit || ev.quit;
                s.cv.notify_all();
            }
            if (s.stop) break;
            if (s.title_changed) new_title.swap(s.title), retitle = true, s.title_changed = false;
            if (s.has_pending) {
                image.swap(s.pending);
                iw = s.pending_w, ih = s.pending_h, serial = s.shown;
                s.has_pending = false, fresh = true;
            }
        }
        if (retitle) SDL_SetWindowTitle(win, new_title.c_str());
        if (fresh) {
            int ww = 0, wh = 0;
            SDL_GetWindowSize(win, &ww, &wh);
            if (ww != iw || wh != ih) {
                SDL_SetWindowSize(win, iw, ih);
                resized_at = std::chrono::steady_clock::now();
            }
            if (!tex || tw != iw || th != ih) {
                if (tex) SDL_DestroyTexture(tex);
                tex = SDL_CreateTexture(ren, SDL_PIXELFORMAT_RGB24, SDL_TEXTUREACCESS_STREAMING, iw, ih);
                tw = iw, th = ih;
                if (tex) SDL_SetTextureBlendMode(tex, SDL_BLENDMODE_NONE);
                if (tex) SDL_SetTextureScaleMode(tex, SDL_ScaleModeNearest);
            }
            unpresented = tex && SDL_UpdateTexture(tex, nullptr, image.data(), iw * 3) == 0;
        }
        if (!tex || !(unpresented || redraw)) continue;
        if (unpresented) {
            // a new size: wait (a little) until the renderer draws into a surface of that size
            int ow = 0, oh = 0;
            SDL_GetRendererOutputSize(ren, &ow, &oh);
            bool settled = ow == tw && oh == th;
            if (!settled && std::chrono::steady_clock::now() - resized_at < std::chrono::milliseconds(500)) continue;
        }
        SDL_Rect dst{0, 0, tw, th}; // 1:1, never scaled
        SDL_SetRenderDrawColor(ren, 0, 0, 0, 255);
        SDL_RenderClear(ren);
        SDL_RenderCopy(ren, tex, nullptr, &dst);
        SDL_RenderPresent(ren);
        redraw = false;
        if (unpresented) s.frames.store(serial), unpresented = false;
    }

    if (tex) SDL_DestroyTexture(tex);
    if (ren) SDL_DestroyRenderer(ren);
    if (win) SDL_DestroyWindow(win);
    SDL_Quit();
    if (x11) dlclose(x11);
}

bool has_env(const char* name) {
    const char* v = std::getenv(name);
    return v && *v;
}

} // namespace

std::unique_ptr<Window> Window::open(int w, int h, const std::string& title, std::string& why) {
    if (w <= 0 || h <= 0 || w > 16384 || h > 16384) {
        why = "bad window size " + std::to_string(w) + " x " + std::to_string(h);
        return nullptr;
    }
    // SDL would only say "No available video device"; SDL_VIDEODRIVER names another way (offscreen, kmsdrm).
    if (!has_env("DISPLAY") && !has_env("WAYLAND_DISPLAY") && !has_env("SDL_VIDEODRIVER")) {
        why = "no display (DISPLAY is not set)";
        return nullptr;
    }
    bool expected = false;
    if (!g_window_open.compare_exchange_strong(expected, true)) {
        why = "a preview window is already open in this process";
        return nullptr;
    }
    auto s = std::make_unique<State>();
    State& st = *s;
    st.thread = std::thread(run, std::ref(st), w, h, title);
    {
        std::unique_lock lk(st.m);
        st.cv.wait(lk, [&] { return st.open_done; });
    }
    if (!st.opened) {
        st.thread.join();
        g_window_open = false;
        why = st.why;
        return nullptr;
    }
    return std::unique_ptr<Window>(new Window(std::move(s)));
}

Window::~Window() {
    {
        std::lock_guard lk(s_->m);
        s_->stop = true;
    }
    s_->thread.join();
    g_window_open = false;
}

void Window::show(const float* rgb, int w, int h) {
    if (!rgb || w <= 0 || h <= 0) return;
    std::vector<uint8_t> px(size_t(w) * h * 3);
    for (size_t i = 0; i < px.size(); i++) px[i] = to8(rgb[i]);
    {
        std::lock_guard lk(s_->m);
        s_->pending.swap(px);
        s_->pending_w = w, s_->pending_h = h;
        s_->shown++;
        s_->has_pending = true;
    }
    // px (the image replaced, if any) is freed here, outside the lock
}

void Window::set_title(const std::string& title) {
    std::lock_guard lk(s_->m);
    s_->title = title;
    s_->title_changed = true;
}

WindowEvents Window::take() {
    std::lock_guard lk(s_->m);
    WindowEvents r = s_->events;
    s_->events = WindowEvents();
    return r;
}

bool Window::wait(int ms) {
    std::unique_lock lk(s_->m);
    return s_->cv.wait_for(lk, std::chrono::milliseconds(ms > 0 ? ms : 0), [&] { return s_->events.any(); });
}

uint64_t Window::frames() const { return s_->frames.load(); }

#else // without SDL2: stubs

std::unique_ptr<Window> Window::open(int, int, const std::string&, std::string& why) {
    why = "isfc was built without SDL2";
    return nullptr;
}
Window::~Window() = default;
void Window::show(const float*, int, int) {}
void Window::set_title(const std::string&) {}
WindowEvents Window::take() { return WindowEvents(); }
bool Window::wait(int ms) {
    std::this_thread::sleep_for(std::chrono::milliseconds(ms > 0 ? ms : 0));
    return false;
}
uint64_t Window::frames() const { return 0; }

#endif

} // namespace isf::cli
