// silo-synth-y4m: a synthetic y4m stream of any length, generated on the fly, for soak tests of
// silo-stream and silo::frame_tracker (issue 21: hours of stream; bench/stream_soak.py).
//
//   silo-synth-y4m --minutes 60 [--seed N] | silo-stream -l LIB.silo
//
// The scene: a static textured room (wall, door, window, tiled floor; value-noise texture from
// the seed) under a slow illumination drift, fresh sensor noise every frame, and a person-like
// figure drawn from capsules (head, torso, two arms and two legs with knees, elbows and feet,
// the limbs swinging with the gait phase; skin, shirt, trousers and shoes of their own colours)
// who walks across the view and back.  One cycle of 30 s (750 frames at 25 frames/s) repeats:
//   0-4 s nobody; 4-12 s left to right; 12-15 s nobody; 15-20 s right to left to the middle;
//   20-22 s standing there; 22-27 s on to the left edge and out; 27-30 s nobody.
// Every cycle holds the same motion (only the noise differs), so equal stretches of whole
// cycles cost a tracker the same: bench/stream_soak.py compares them.  --describe prints the
// schedule as JSON.  Output: C420jpeg (limited range, as ffmpeg writes), F25:1 unless --fps.
// The bytes depend only on the options (the seed included), never on the machine.
#include "common/cli.hpp"
#include "common/cli_options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

constexpr const char* tool = "silo-synth-y4m";
constexpr double pi = 3.14159265358979323846;

void print_help() {
    std::printf(
        "silo-synth-y4m - a synthetic y4m stream of a person walking across a room and back, on stdout\n\n"
        "Usage:\n  silo-synth-y4m (--frames N | --seconds S | --minutes M) [options] > clip.y4m\n\n"
        "Options:\n"
        "  --frames N       frames to write (default: 60 seconds' worth)\n"
        "  --seconds S      the same in seconds of stream (S x fps frames)\n"
        "  --minutes M      the same in minutes\n"
        "  --seed N         background texture and noise (default 1); the motion is the same for every seed\n"
        "  --size WxH       frame size (default 320x240; the figure scales with H)\n"
        "  --fps N          frames per second, integer (default 25); the schedule is in seconds\n"
        "  --noise SIGMA    sensor noise, grey levels (default 2.5)\n"
        "  --describe       print the schedule (JSON) and exit\n\n"
        "The schedule repeats every 30 s: nobody 0-4 s, walk left to right 4-12 s, nobody 12-15 s,\n"
        "right to left 15-20 s, stand 20-22 s, walk out left 22-27 s, nobody 27-30 s.\n\n"
        "Examples:\n"
        "  silo-synth-y4m --minutes 60 | silo-stream -l default.silo > poses.txt\n"
        "  silo-synth-y4m --seconds 30 --seed 7 > walk.y4m\n");
}

// --- deterministic randomness (splitmix64) ------------------------------------------------------
struct rng {
    std::uint64_t s;
    std::uint64_t next() {
        std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
};

std::uint8_t clamp8(double v) { return static_cast<std::uint8_t>(v <= 0 ? 0 : (v >= 255 ? 255 : v + 0.5)); }

// BT.601 limited range, the converse of silo::io::y4m_to_rgb.
struct yuv {
    double y, u, v;
};
yuv to_yuv(double r, double g, double b) {
    const double Y = 0.299 * r + 0.587 * g + 0.114 * b;
    return {16.0 + Y * 219.0 / 255.0, 128.0 + (b - Y) / 1.772 * 224.0 / 255.0, 128.0 + (r - Y) / 1.402 * 224.0 / 255.0};
}

// --- the schedule -------------------------------------------------------------------------------
constexpr double cycle_seconds = 30.0;
enum class phase_kind { nobody, walk, stand };
struct segment {
    double t0, t1;  ///< seconds within the cycle
    phase_kind kind;
    double x0, x1;  ///< figure centre, fraction of the width (may be outside 0..1: off screen)
};
// Off-screen margins: the figure is about 0.2 H wide with its limbs out, so -0.2 / 1.2 of a
// 4:3 frame is fully out of view.
constexpr segment schedule[] = {
    {0.0, 4.0, phase_kind::nobody, -0.25, -0.25},
    {4.0, 12.0, phase_kind::walk, -0.15, 1.15},
    {12.0, 15.0, phase_kind::nobody, 1.25, 1.25},
    {15.0, 20.0, phase_kind::walk, 1.15, 0.5},
    {20.0, 22.0, phase_kind::stand, 0.5, 0.5},
    {22.0, 27.0, phase_kind::walk, 0.5, -0.15},
    {27.0, 30.0, phase_kind::nobody, -0.25, -0.25},
};

struct figure_state {
    bool present = false;
    double cx = 0;       ///< centre x, pixels
    int facing = 1;      ///< +1 walking right, -1 left
    double gait = 0;     ///< gait phase, radians
    double amplitude = 0; ///< 1 walking, easing to 0 standing
};

// Gait cycle 1.1 s while walking; the phase advances with distance covered, so the feet do not
// slide much whatever the speed.
figure_state state_at(double t, int width) {
    const double tc = std::fmod(t, cycle_seconds);
    figure_state s;
    for (const segment& g : schedule) {
        if (tc < g.t0 || tc >= g.t1) continue;
        const double a = (tc - g.t0) / (g.t1 - g.t0);
        s.cx = (g.x0 + (g.x1 - g.x0) * a) * width;
        s.present = g.kind != phase_kind::nobody && s.cx > -0.2 * width && s.cx < 1.2 * width;
        if (g.kind == phase_kind::walk) {
            s.facing = g.x1 > g.x0 ? 1 : -1;
            s.gait = 2 * pi * (tc - g.t0) / 1.1;
            // Ease into a stand at the end of the walk that precedes one and out of it after.
            s.amplitude = 1.0;
            if (g.x1 == 0.5) s.amplitude = std::min(1.0, (g.t1 - tc) / 0.6);
            if (g.x0 == 0.5) s.amplitude = std::min(1.0, (tc - g.t0) / 0.6);
        } else if (g.kind == phase_kind::stand) {
            s.facing = -1;
            s.amplitude = 0;
        }
        break;
    }
    return s;
}

// --- drawing ------------------------------------------------------------------------------------
enum part : std::uint8_t { none = 0, skin, shirt, trousers, shoes, far_shirt, far_trousers };

struct canvas {
    int w, h;
    std::vector<std::uint8_t> part_of; // w*h, 0 = background
    int bx0 = 0, by0 = 0, bx1 = -1, by1 = -1; // dirty box (inclusive)

    void clear() {
        for (int y = std::max(0, by0); y <= std::min(h - 1, by1); ++y)
            std::memset(part_of.data() + std::size_t(y) * std::size_t(w) + std::size_t(std::max(0, bx0)), 0,
                        std::size_t(std::min(w - 1, bx1) - std::max(0, bx0) + 1));
        bx0 = w, by0 = h, bx1 = -1, by1 = -1;
    }
    // A capsule: every pixel within r of the segment (x0,y0)-(x1,y1).  Later parts paint over.
    void capsule(double x0, double y0, double x1, double y1, double r, part p) {
        const int ix0 = std::max(0, int(std::floor(std::min(x0, x1) - r))), ix1 = std::min(w - 1, int(std::ceil(std::max(x0, x1) + r)));
        const int iy0 = std::max(0, int(std::floor(std::min(y0, y1) - r))), iy1 = std::min(h - 1, int(std::ceil(std::max(y0, y1) + r)));
        if (ix0 > ix1 || iy0 > iy1) return;
        bx0 = std::min(bx0, ix0), by0 = std::min(by0, iy0), bx1 = std::max(bx1, ix1), by1 = std::max(by1, iy1);
        const double dx = x1 - x0, dy = y1 - y0, len2 = std::max(1e-9, dx * dx + dy * dy), r2 = r * r;
        for (int y = iy0; y <= iy1; ++y)
            for (int x = ix0; x <= ix1; ++x) {
                const double px = x + 0.5 - x0, py = y + 0.5 - y0;
                const double u = std::clamp((px * dx + py * dy) / len2, 0.0, 1.0);
                const double ex = px - u * dx, ey = py - u * dy;
                if (ex * ex + ey * ey <= r2) part_of[std::size_t(y) * std::size_t(w) + std::size_t(x)] = p;
            }
    }
};

// A limb from (x,y) at angle `a` (radians from straight down, positive towards `facing`).
void limb(canvas& c, double x, double y, double a, double len, double r, int facing, part p, double& ex, double& ey) {
    ex = x + facing * std::sin(a) * len;
    ey = y + std::cos(a) * len;
    c.capsule(x, y, ex, ey, r, p);
}

void draw_figure(canvas& c, const figure_state& s) {
    const double H = 0.63 * c.h;                   // stature in pixels (151 px at 240)
    const double ground = 0.9 * c.h;
    const double amp = s.amplitude, ph = s.gait;
    const int f = s.facing;
    const double bob = amp * 0.012 * H * std::cos(2 * ph);
    const double hip_y = ground - 0.53 * H + bob, shoulder_y = ground - 0.81 * H + bob;
    const double cx = s.cx;
    const double lean = amp * 0.03; // forward lean while walking
    // Legs: the far leg first (painted over by the torso and near leg), phase opposite.
    auto leg = [&](double phase, part pt) {
        const double hip = amp * 0.42 * std::sin(phase);                         // swing, radians
        const double knee = amp * (0.15 + 0.55 * std::max(0.0, std::sin(phase + 1.2))); // flexion during swing
        double kx, ky, ax, ay, tx, ty;
        limb(c, cx, hip_y, hip, 0.245 * H, 0.052 * H, f, pt, kx, ky);
        limb(c, kx, ky, hip - knee, 0.245 * H, 0.040 * H, f, pt, ax, ay);
        // Foot: forward from the ankle, shoes' colour.
        limb(c, ax, ay, hip - knee + 1.45, 0.08 * H, 0.022 * H, f, shoes, tx, ty);
    };
    auto arm = [&](double phase, part pt) {
        const double sh = -amp * 0.38 * std::sin(phase);
        const double el = 0.15 + amp * 0.25 * std::max(0.0, -std::sin(phase));
        double ex, ey, hx, hy;
        limb(c, cx + f * 0.01 * H, shoulder_y + 0.02 * H, sh, 0.17 * H, 0.032 * H, f, pt, ex, ey);
        limb(c, ex, ey, sh + el, 0.15 * H, 0.027 * H, f, pt, hx, hy);
        c.capsule(hx, hy, hx, hy, 0.03 * H, skin);
    };
    arm(ph + pi, far_shirt);
    leg(ph + pi, far_trousers);
    // Torso (hips to shoulders), neck, head.
    const double tx = cx + f * lean * H;
    c.capsule(cx, hip_y - 0.02 * H, tx, shoulder_y + 0.04 * H, 0.085 * H, shirt);
    c.capsule(cx, hip_y, cx, hip_y - 0.06 * H, 0.08 * H, trousers);
    c.capsule(tx, shoulder_y, tx + f * 0.01 * H, shoulder_y - 0.06 * H, 0.03 * H, skin);
    c.capsule(tx + f * 0.015 * H, shoulder_y - 0.11 * H, tx + f * 0.015 * H, shoulder_y - 0.12 * H, 0.062 * H, skin);
    leg(ph, trousers);
    arm(ph, shirt);
}

// --- the scene ------------------------------------------------------------------------------------
struct scene {
    int w, h;
    std::vector<float> y, u, v; // background, full resolution
    std::vector<std::int8_t> noise;  // a table of Gaussian-ish noise, read at a random offset each frame
    yuv colour[7];

    scene(int width, int height, std::uint64_t seed, double sigma) : w(width), h(height) {
        rng r{seed * 0x2545f4914f6cdd1dull + 12345};
        const std::size_t n = std::size_t(w) * std::size_t(h);
        y.resize(n), u.resize(n), v.resize(n);
        // Value noise: a coarse lattice of random values, bilinear, at two scales.
        auto lattice = [&](int cell) {
            const int gw = w / cell + 2, gh = h / cell + 2;
            std::vector<double> g(std::size_t(gw) * std::size_t(gh));
            for (double& x : g) x = r.uniform() * 2 - 1;
            std::vector<double> out(n);
            for (int j = 0; j < h; ++j)
                for (int i = 0; i < w; ++i) {
                    const double fx = double(i) / cell, fy = double(j) / cell;
                    const int x0 = int(fx), y0 = int(fy);
                    const double ax = fx - x0, ay = fy - y0;
                    auto at = [&](int a, int b) { return g[std::size_t(b) * std::size_t(gw) + std::size_t(a)]; };
                    out[std::size_t(j) * std::size_t(w) + std::size_t(i)] =
                        (at(x0, y0) * (1 - ax) + at(x0 + 1, y0) * ax) * (1 - ay) + (at(x0, y0 + 1) * (1 - ax) + at(x0 + 1, y0 + 1) * ax) * ay;
                }
            return out;
        };
        const std::vector<double> coarse = lattice(std::max(4, h / 6)), fine = lattice(std::max(2, h / 60));
        const double floor_y = 0.78 * h;
        // Room features placed from the seed (within bounds that leave them all in view).
        const double door_x = (0.55 + 0.25 * r.uniform()) * w, door_w = 0.14 * w;
        const double win_x = (0.08 + 0.25 * r.uniform()) * w, win_w = 0.22 * w;
        const double wall_tint = r.uniform();
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i) {
                const std::size_t k = std::size_t(j) * std::size_t(w) + std::size_t(i);
                double R, G, B;
                if (j >= floor_y) { // tiled floor, darker away from the camera
                    const double d = (j - floor_y) / (h - floor_y);
                    const bool tile = ((i / std::max(1, w / 12)) + (j / std::max(1, h / 20))) % 2 == 0;
                    R = 95 + 40 * d + (tile ? 12 : -8), G = 85 + 35 * d + (tile ? 12 : -8), B = 70 + 25 * d + (tile ? 10 : -6);
                } else {            // wall: a gradient, skirting board, door, window
                    R = 150 + 30 * wall_tint + 20.0 * i / w, G = 145 + 10.0 * j / h, B = 120 + 40 * (1 - wall_tint);
                    if (j > floor_y - 0.03 * h) R -= 50, G -= 50, B -= 45;
                    if (i >= door_x && i < door_x + door_w && j > 0.22 * h) R = 110, G = 75, B = 50;
                    if (i >= win_x && i < win_x + win_w && j > 0.15 * h && j < 0.45 * h) {
                        R = 170, G = 195, B = 225;
                        if (std::abs(i - (win_x + win_w / 2)) < 1.5 || std::abs(j - 0.30 * h) < 1.5) R = G = B = 235;
                    }
                }
                const double t = 14 * coarse[k] + 7 * fine[k];
                const yuv c = to_yuv(std::clamp(R + t, 0.0, 255.0), std::clamp(G + t, 0.0, 255.0), std::clamp(B + t * 0.8, 0.0, 255.0));
                y[k] = float(c.y), u[k] = float(c.u), v[k] = float(c.v);
            }
        noise.resize(std::size_t{1} << 20);
        for (std::int8_t& e : noise) { // sum of 4 uniforms: near Gaussian, sigma as asked
            const double s4 = (r.uniform() + r.uniform() + r.uniform() + r.uniform() - 2.0) * std::sqrt(3.0);
            e = static_cast<std::int8_t>(std::clamp(std::lround(s4 * sigma), -127l, 127l));
        }
        colour[none] = {0, 0, 0};
        colour[skin] = to_yuv(205, 150, 120);
        colour[shirt] = to_yuv(40, 90, 185);
        colour[far_shirt] = to_yuv(30, 70, 150);
        colour[trousers] = to_yuv(45, 45, 55);
        colour[far_trousers] = to_yuv(35, 35, 42);
        colour[shoes] = to_yuv(20, 18, 18);
    }
};

} // namespace

int main(int argc, char** argv) {
    long long frames = -1;
    double seconds = -1;
    std::uint64_t seed = 1;
    int w = 320, h = 240, fps = 25;
    double sigma = 2.5;
    bool describe = false;
    namespace cl = silo::cli;
    cl::tool_app app;
    cl::add_number(app, "--frames", frames, 1, 1e10, "--frames needs a whole number >= 1");
    cl::add_number(app, "--seconds", seconds, 1e-3, 1e9, "--seconds needs a positive number");
    cl::add_number(app, "--minutes", 1e-5, 1e7, "--minutes needs a positive number", [&](double x) { seconds = 60 * x; });
    cl::add_number(app, "--seed", seed, 0, 4e9, "--seed needs a whole number 0..4e9");
    cl::add_number(app, "--fps", fps, 1, 240, "--fps needs a whole number 1..240");
    cl::add_number(app, "--noise", sigma, 0, 40, "--noise needs 0..40");
    const std::string size_needs = "--size needs WxH, even, 32..4096";
    cl::add_value(
        app, "--size",
        [&](const std::string& v) {
            if (std::sscanf(v.c_str(), "%dx%d", &w, &h) != 2 || w < 32 || h < 32 || w > 4096 || h > 4096 || w % 2 || h % 2)
                throw cl::usage_failure(size_needs);
        },
        size_needs);
    cl::add_flag(app, "--describe", describe);
    if (auto rc = cl::parse(app, tool, argc, argv, print_help, nullptr, "unknown argument")) return *rc;
    if (frames < 0) frames = static_cast<long long>(std::llround((seconds > 0 ? seconds : 60.0) * fps));

    if (describe) {
        std::printf("{\"width\": %d, \"height\": %d, \"fps\": %d, \"frames\": %lld, \"seed\": %llu, \"cycle_seconds\": %g, "
                    "\"cycle_frames\": %g, \"segments\": [",
                    w, h, fps, frames, static_cast<unsigned long long>(seed), cycle_seconds, cycle_seconds * fps);
        bool first = true;
        for (const segment& g : schedule) {
            const char* k = g.kind == phase_kind::nobody ? "nobody" : (g.kind == phase_kind::walk ? "walk" : "stand");
            std::printf("%s{\"from\": %g, \"to\": %g, \"kind\": \"%s\", \"x_from\": %g, \"x_to\": %g}", first ? "" : ", ", g.t0, g.t1, k,
                        g.x0, g.x1);
            first = false;
        }
        std::printf("], \"figure_height_px\": %.1f}\n", 0.63 * h);
        return 0;
    }

    scene sc(w, h, seed, sigma);
    canvas cv{w, h, std::vector<std::uint8_t>(std::size_t(w) * std::size_t(h), 0)};
    cv.bx0 = 0, cv.by0 = 0, cv.bx1 = w - 1, cv.by1 = h - 1;
    const std::size_t n = std::size_t(w) * std::size_t(h), cw = std::size_t(w / 2), ch = std::size_t(h / 2);
    std::vector<std::uint8_t> out(6 + n + 2 * cw * ch);
    std::memcpy(out.data(), "FRAME\n", 6);
    std::uint8_t* Y = out.data() + 6;
    std::uint8_t* U = Y + n;
    std::uint8_t* V = U + cw * ch;
    rng r{seed ^ 0x6a09e667f3bcc909ull};

    std::string header = "YUV4MPEG2 W" + std::to_string(w) + " H" + std::to_string(h) + " F" + std::to_string(fps) +
                         ":1 Ip A1:1 C420jpeg XYSCSS=420JPEG\n";
    if (std::fwrite(header.data(), 1, header.size(), stdout) != header.size()) return silo::cli::fail(tool, "cannot write stdout");
    std::vector<float> cu(n), cv_(n);
    for (long long fi = 0; fi < frames; ++fi) {
        const double t = double(fi) / fps;
        cv.clear();
        const figure_state s = state_at(t, w);
        if (s.present) draw_figure(cv, s);
        // Illumination drift: +-3 grey levels over 10 minutes.
        const float drift = float(3.0 * std::sin(2 * pi * t / 600.0));
        const std::size_t off = std::size_t(r.next() % (sc.noise.size() - n - 1));
        const std::int8_t* nz = sc.noise.data() + off;
        for (std::size_t k = 0; k < n; ++k) {
            const std::uint8_t p = cv.part_of[k];
            float yy, uu, vv;
            if (p) {
                // Cloth texture: faint vertical stripes on the shirt, grain elsewhere.
                const float tex = p == shirt || p == far_shirt ? float(((k % std::size_t(w)) / 3) % 2) * 6.0f - 3.0f : 0.0f;
                yy = float(sc.colour[p].y) + tex, uu = float(sc.colour[p].u), vv = float(sc.colour[p].v);
            } else {
                yy = sc.y[k], uu = sc.u[k], vv = sc.v[k];
            }
            Y[k] = clamp8(double(yy + drift + float(nz[k])));
            cu[k] = uu, cv_[k] = vv;
        }
        const std::int8_t* nc = sc.noise.data() + (off + 7919) % (sc.noise.size() - 2 * cw * ch - 1);
        for (std::size_t j = 0; j < ch; ++j)
            for (std::size_t i = 0; i < cw; ++i) {
                const std::size_t k = 2 * j * std::size_t(w) + 2 * i, c = j * cw + i;
                const float su = cu[k] + cu[k + 1] + cu[k + std::size_t(w)] + cu[k + std::size_t(w) + 1];
                const float sv = cv_[k] + cv_[k + 1] + cv_[k + std::size_t(w)] + cv_[k + std::size_t(w) + 1];
                U[c] = clamp8(double(su * 0.25f + 0.5f * float(nc[c])));
                V[c] = clamp8(double(sv * 0.25f + 0.5f * float(nc[c + cw * ch])));
            }
        if (std::fwrite(out.data(), 1, out.size(), stdout) != out.size()) {
            // The reader went away (EPIPE) or the disk is full: say which frame, exit 1.
            return silo::cli::fail(tool, "cannot write frame " + std::to_string(fi + 1) + " to stdout: " + std::strerror(errno));
        }
    }
    if (std::fflush(stdout) != 0) return silo::cli::fail(tool, std::string("cannot write stdout: ") + std::strerror(errno));
    return 0;
}
