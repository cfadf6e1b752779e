// Overlays, contact sheets and SVG plots: exact pixel properties against an
// independently set-up render (ortho_camera + body_part_shapes + render_silhouette),
// the image-side convention (the performer's left hand appears on image right in
// the front view), PNG round trip, grid geometry and area averaging, and the SVG's
// polyline coordinates against its own tick labels.
#include "support.hpp"

#include "silo/io/image_io.hpp"
#include "silo/io/overlay.hpp"
#include "silo/io/svg_plot.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/render_silhouette.hpp"

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using silo::io::image8;
using pp = silo::pose_parameter;

namespace {

image8 grey_frame(int w, int h) {
    image8 im;
    im.width = w;
    im.height = h;
    im.channels = 1;
    im.pixels.resize(std::size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) im.pixels[std::size_t(y) * w + x] = static_cast<std::uint8_t>((x * 7 + y * 3) % 251);
    return im;
}

silo::pose_vector posed(double tx, double ty, double s) {
    silo::pose_vector q = silo::rest_pose();
    q[silo::index(pp::l_elbow_flexion)] = 0.6;
    q[silo::index(pp::r_hip_flexion)] = 0.4;
    q[silo::index(pp::torso_yaw)] = 0.3;
    q[silo::index(pp::image_tx)] = tx;
    q[silo::index(pp::image_ty)] = ty;
    q[silo::index(pp::image_scale)] = s;
    return q;
}

const std::uint8_t* px(const image8& im, int x, int y) {
    return &im.pixels[(std::size_t(y) * std::size_t(im.width) + std::size_t(x)) * std::size_t(im.channels)];
}

} // namespace

TEST_CASE("overlay: silhouette tint and outline exactly where the front-view render puts the figure") {
    const int W = 320, H = 400;
    const image8 frame = grey_frame(W, H);
    const silo::body_dimensions d = silo::standard_body_dimensions();
    const silo::pose_vector q = posed(150.5, 190.25, 170);
    // Independent reference: the camera set up from the documented mapping.
    silo::body_pose_frames fk;
    silo::forward_kinematics(d, q, fk);
    std::array<silo::part_shape, silo::body_part_count> shapes;
    silo::body_part_shapes(d, fk, shapes);
    silo::ortho_camera cam;
    cam.scale = 170;
    cam.cx = 150.5;
    cam.cy = 190.25;
    std::vector<std::uint8_t> mask(std::size_t(W) * H, 0);
    silo::render_silhouette(shapes, cam, silo::mutable_mask_view(mask.data(), W, H));
    std::vector<std::uint8_t> lib_mask;
    silo::io::pose_silhouette_mask(d, q, W, H, lib_mask);
    CHECK(lib_mask == mask);

    silo::io::overlay_style st;
    st.skeleton = false;
    image8 out;
    std::string error;
    REQUIRE_MESSAGE(silo::io::render_pose_overlay(frame, d, q, out, error, st), error);
    REQUIRE(out.channels == 3);
    REQUIRE(out.width == W);
    auto in = [&](int x, int y) { return x >= 0 && y >= 0 && x < W && y < H && mask[std::size_t(y) * W + x] != 0; };
    std::size_t inside = 0, edges = 0, bad = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const std::uint8_t g = frame.pixels[std::size_t(y) * W + x];
            const std::uint8_t* o = px(out, x, y);
            std::uint8_t want[3] = {g, g, g};
            if (in(x, y)) {
                ++inside;
                const bool edge = !in(x - 1, y - 1) || !in(x, y - 1) || !in(x + 1, y - 1) || !in(x - 1, y) ||
                                  !in(x + 1, y) || !in(x - 1, y + 1) || !in(x, y + 1) || !in(x + 1, y + 1);
                const silo::rgb8 c = edge ? st.outline : silo::rgb8{};
                for (int k = 0; k < 3; ++k) {
                    const double tint = k == 0 ? st.fill.r : k == 1 ? st.fill.g : st.fill.b;
                    want[k] = edge ? (k == 0 ? c.r : k == 1 ? c.g : c.b)
                                   : static_cast<std::uint8_t>(std::lround(0.6 * g + 0.4 * tint));
                }
                edges += edge;
            }
            bad += o[0] != want[0] || o[1] != want[1] || o[2] != want[2];
        }
    MESSAGE("silhouette: " << inside << " pixels, " << edges << " outline pixels");
    CHECK(inside > 5000);
    CHECK(edges > 300);
    CHECK(bad == 0);
}

TEST_CASE("overlay: skeleton colours by side; the left hand is on image right in the front view") {
    const int W = 400, H = 400;
    const silo::body_dimensions d = silo::standard_body_dimensions();
    silo::pose_vector q = silo::rest_pose(); // T-pose facing the camera
    q[silo::index(pp::image_tx)] = 200;
    q[silo::index(pp::image_ty)] = 180;
    q[silo::index(pp::image_scale)] = 150;
    image8 rgb;
    std::string error;
    REQUIRE(silo::io::to_rgb(grey_frame(W, H), rgb, error));
    silo::io::overlay_style st;
    st.silhouette = false;
    REQUIRE_MESSAGE(silo::io::draw_pose_overlay(rgb, d, q, error, st), error);
    std::array<Eigen::Vector3d, silo::point_count> pts;
    silo::io::pose_image_points(d, q, pts);
    const Eigen::Vector3d lh = pts[silo::index(silo::point_of_interest::l_hand)];
    const Eigen::Vector3d rh = pts[silo::index(silo::point_of_interest::r_hand)];
    CHECK(lh.x() > 300); // performer's left = model +X = image right
    CHECK(rh.x() < 100);
    auto colour_at = [&](const Eigen::Vector3d& p) {
        const std::uint8_t* c = px(rgb, int(std::floor(p.x())), int(std::floor(p.y())));
        return silo::rgb8{c[0], c[1], c[2]};
    };
    CHECK(colour_at(lh) == st.left);
    CHECK(colour_at(rh) == st.right);
    CHECK(colour_at(pts[silo::index(silo::point_of_interest::l_knee)]) == st.left);
    CHECK(colour_at(pts[silo::index(silo::point_of_interest::r_ankle)]) == st.right);
    CHECK(colour_at(pts[silo::index(silo::point_of_interest::chest)]) == st.midline);
    // Middle of the left forearm: a line pixel.
    CHECK(colour_at(0.5 * (pts[silo::index(silo::point_of_interest::l_elbow)] +
                           pts[silo::index(silo::point_of_interest::l_wrist)])) == st.left);
    // A pixel far from the figure is the grey frame.
    const std::uint8_t g = grey_frame(W, H).pixels[std::size_t(390) * W + 5];
    CHECK(colour_at({5.5, 390.5, 0}) == silo::rgb8{g, g, g});
    // Pelvis image point = (tx, ty).
    CHECK((pts[silo::index(silo::point_of_interest::pelvis)].head<2>() - Eigen::Vector2d(200, 180)).norm() < 1e-12);
}

TEST_CASE("overlay: bad input is refused; RGBA drops alpha; PNG round trip") {
    std::string error;
    image8 bad;
    bad.width = 4;
    bad.height = 4;
    bad.channels = 3;
    bad.pixels.resize(10);
    image8 out;
    CHECK_FALSE(silo::io::render_pose_overlay(bad, silo::standard_body_dimensions(), posed(2, 2, 1), out, error));
    CHECK(error.find("4 x 4 x 3 with 10 bytes") != std::string::npos);
    silo::pose_vector q = posed(2, 2, 0);
    image8 rgb;
    REQUIRE(silo::io::to_rgb(grey_frame(8, 8), rgb, error));
    CHECK_FALSE(silo::io::draw_pose_overlay(rgb, silo::standard_body_dimensions(), q, error));
    CHECK(error.find("image_scale") != std::string::npos);

    image8 rgba;
    rgba.width = 2;
    rgba.height = 1;
    rgba.channels = 4;
    rgba.pixels = {1, 2, 3, 4, 5, 6, 7, 8};
    REQUIRE(silo::io::to_rgb(rgba, rgb, error));
    CHECK(rgb.pixels == std::vector<std::uint8_t>{1, 2, 3, 5, 6, 7});

    const fs::path dir = silo::test::fresh_temp_dir("overlay-png");
    REQUIRE(silo::io::render_pose_overlay(grey_frame(64, 80), silo::standard_body_dimensions(), posed(32, 30, 30), out,
                                          error));
    REQUIRE_MESSAGE(silo::io::write_png_file((dir / "o.png").string(), out, error), error);
    image8 back;
    REQUIRE(silo::io::read_image((dir / "o.png").string(), back).ok());
    CHECK(back.pixels == out.pixels);
    CHECK_FALSE(silo::io::write_png_file((dir / "no" / "o.png").string(), out, error));
    CHECK(error.find("does not exist") != std::string::npos);
    CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
    fs::remove_all(dir);
}

TEST_CASE("overlay: contact sheet grid, area-averaged cells, labels") {
    std::vector<image8> frames;
    for (int k = 0; k < 5; ++k) {
        image8 im;
        im.width = 40;
        im.height = 20;
        im.channels = 3;
        im.pixels.resize(40 * 20 * 3);
        for (int y = 0; y < 20; ++y)
            for (int x = 0; x < 40; ++x) {
                std::uint8_t* p = &im.pixels[(std::size_t(y) * 40 + x) * 3];
                // frame k: a fine checkerboard of 0 and 200 in red, a constant 10 k in green
                p[0] = (x + y) % 2 ? 200 : 0;
                p[1] = static_cast<std::uint8_t>(10 * k);
                p[2] = 50;
            }
        frames.push_back(im);
    }
    silo::io::contact_sheet_options o;
    o.columns = 3;
    o.cell_width = 20; // halves each frame: every cell pixel averages 2 x 2 checker pixels
    o.gutter = 2;
    image8 sheet;
    std::string error;
    REQUIRE_MESSAGE(silo::io::make_contact_sheet(frames, sheet, error, o), error);
    CHECK(sheet.width == 3 * (20 + 2) + 2);
    CHECK(sheet.height == 2 * (10 + 2) + 2);
    for (int k = 0; k < 5; ++k) {
        const int ox = 2 + (k % 3) * 22, oy = 2 + (k / 3) * 12;
        for (int y = 0; y < 10; ++y)
            for (int x = 0; x < 20; ++x) {
                const std::uint8_t* p = px(sheet, ox + x, oy + y);
                CHECK(int(p[0]) == 100);
                CHECK(int(p[1]) == 10 * k);
            }
    }
    // Gutters and the empty sixth cell are the background.
    CHECK(silo::rgb8{px(sheet, 0, 0)[0], px(sheet, 0, 0)[1], px(sheet, 0, 0)[2]} == o.background);
    CHECK(silo::rgb8{px(sheet, 60, 20)[0], px(sheet, 60, 20)[1], px(sheet, 60, 20)[2]} == o.background);

    o.labels = {"0", "1", "2", "3", "12"};
    o.label_scale = 1;
    REQUIRE(silo::io::make_contact_sheet(frames, sheet, error, o));
    // "1" of the second cell: glyph rows {2, 6, 2, 2, 7}: the middle column is lit on row 0.
    const int lx = 2 + 22 + 1, ly = 2 + 1;
    CHECK(px(sheet, lx + 1, ly)[0] == 255);
    CHECK(px(sheet, lx, ly)[0] == 0);
    o.labels = {"a", "1", "2", "3", "4"};
    CHECK_FALSE(silo::io::make_contact_sheet(frames, sheet, error, o));
    CHECK(error.find("label 'a'") != std::string::npos);
    CHECK_FALSE(silo::io::make_contact_sheet({}, sheet, error));
}

TEST_CASE("plot: SVG polylines sit where the tick labels say; gaps break the line; text is escaped") {
    CHECK(silo::io::nice_ticks(0, 99, 8) == std::vector<double>{0, 20, 40, 60, 80, 100});
    CHECK(silo::io::nice_ticks(0.013, 0.91, 5) == std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1});
    std::vector<silo::io::plot_series> series(2);
    series[0].name = "chamfer <energy>";
    series[1].name = "IoU & more";
    for (int k = 0; k <= 100; ++k) {
        series[0].values.push_back(0.5 + 0.4 * std::sin(0.1 * k));
        series[1].values.push_back(k >= 40 && k < 45 ? std::numeric_limits<double>::quiet_NaN() : 0.01 * k);
    }
    silo::io::plot_options o;
    o.title = "walk 001";
    o.y_label = "energy / IoU";
    std::string svg, error;
    REQUIRE_MESSAGE(silo::io::plot_svg(series, svg, error, o), error);
    CHECK(svg.rfind("<?xml", 0) == 0);
    CHECK(svg.find("chamfer &lt;energy&gt;") != std::string::npos);
    CHECK(svg.find("IoU &amp; more") != std::string::npos);
    CHECK(svg.find("walk 001") != std::string::npos);
    CHECK(svg.find("</svg>") != std::string::npos);

    // Tick label text -> its x (x-ticks) or y (y-ticks) coordinate.
    auto ticks = [&](const std::string& cls) {
        std::map<std::string, double> out;
        const std::size_t a = svg.find("<g class=\"" + cls + "\"");
        const std::size_t b = svg.find("</g>", a);
        for (std::size_t p = svg.find("<text x=\"", a); p < b; p = svg.find("<text x=\"", p + 1)) {
            const double x = std::stod(svg.substr(p + 9));
            const std::size_t yq = svg.find("y=\"", p) + 3;
            const double y = std::stod(svg.substr(yq));
            const std::size_t t0 = svg.find('>', p) + 1;
            out[svg.substr(t0, svg.find('<', t0) - t0)] = cls == "x-ticks" ? x : y - 4; // labels sit 4 px below
        }
        return out;
    };
    const auto xt = ticks("x-ticks"), yt = ticks("y-ticks");
    REQUIRE(xt.count("0"));
    REQUIRE(xt.count("100"));
    REQUIRE(yt.count("0.0"));
    REQUIRE(yt.count("1.0"));
    // Polylines: series 0 is one run of 101 points, series 1 two runs (0..39, 45..100).
    std::vector<std::vector<std::pair<double, double>>> lines;
    for (std::size_t p = svg.find("<polyline points=\""); p != std::string::npos; p = svg.find("<polyline points=\"", p + 1)) {
        const std::size_t a = p + 18, b = svg.find('"', a);
        std::vector<std::pair<double, double>> pts;
        std::size_t i = a;
        while (i < b) {
            const std::size_t comma = svg.find(',', i), sp = std::min(svg.find(' ', i), b);
            pts.emplace_back(std::stod(svg.substr(i, comma - i)), std::stod(svg.substr(comma + 1, sp - comma - 1)));
            i = sp + 1;
        }
        lines.push_back(pts);
    }
    REQUIRE(lines.size() == 3);
    CHECK(lines[0].size() == 101);
    CHECK(lines[1].size() == 40);
    CHECK(lines[2].size() == 56);
    const double x0 = xt.at("0"), x100 = xt.at("100"), y0 = yt.at("0.0"), y1 = yt.at("1.0");
    double worst = 0;
    for (int k = 0; k <= 100; ++k) {
        const double ex = x0 + (x100 - x0) * k / 100.0;
        const double ey = y0 + (y1 - y0) * series[0].values[std::size_t(k)];
        worst = std::max({worst, std::abs(lines[0][std::size_t(k)].first - ex), std::abs(lines[0][std::size_t(k)].second - ey)});
    }
    CHECK(worst < 0.01);
    CHECK(std::abs(lines[2][0].first - (x0 + (x100 - x0) * 0.45)) < 0.01);
    CHECK(std::abs(lines[2][0].second - (y0 + (y1 - y0) * 0.45)) < 0.01);

    CHECK_FALSE(silo::io::plot_svg({}, svg, error));
    const fs::path dir = silo::test::fresh_temp_dir("plot");
    REQUIRE_MESSAGE(silo::io::write_plot_svg((dir / "energy.svg").string(), series, error, o), error);
    CHECK(silo::test::read_text(dir / "energy.svg").find("<polyline") != std::string::npos);
    fs::remove_all(dir);
}
