// Pose overlays and contact sheets (see overlay.hpp).
#include "silo/io/overlay.hpp"

#include "atomic_file.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/ortho_camera.hpp"
#include "silo/body/render_silhouette.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace silo::io {

namespace {

bool valid_image(const image8& im) {
    return im.width > 0 && im.height > 0 && (im.channels == 1 || im.channels == 3 || im.channels == 4) &&
           im.pixels.size() == std::size_t(im.width) * std::size_t(im.height) * std::size_t(im.channels);
}

std::string describe(const image8& im) {
    return std::to_string(im.width) + " x " + std::to_string(im.height) + " x " + std::to_string(im.channels) +
           " with " + std::to_string(im.pixels.size()) + " bytes";
}

void put(image8& rgb, int x, int y, silo::rgb8 c) {
    if (x < 0 || y < 0 || x >= rgb.width || y >= rgb.height) return;
    std::uint8_t* p = &rgb.pixels[(std::size_t(y) * std::size_t(rgb.width) + std::size_t(x)) * 3];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
}

std::uint8_t blend(std::uint8_t a, std::uint8_t b, double alpha) {
    return static_cast<std::uint8_t>(std::lround((1 - alpha) * a + alpha * b));
}

// Every pixel whose centre is within w/2 of segment p0-p1 (a capsule of diameter w).
void draw_segment(image8& rgb, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, double w, silo::rgb8 c) {
    const double r = 0.5 * w;
    const int x0 = static_cast<int>(std::floor(std::min(p0.x(), p1.x()) - r));
    const int x1 = static_cast<int>(std::ceil(std::max(p0.x(), p1.x()) + r));
    const int y0 = static_cast<int>(std::floor(std::min(p0.y(), p1.y()) - r));
    const int y1 = static_cast<int>(std::ceil(std::max(p0.y(), p1.y()) + r));
    const Eigen::Vector2d d = p1 - p0;
    const double dd = d.squaredNorm();
    for (int y = std::max(0, y0); y <= std::min(rgb.height - 1, y1); ++y)
        for (int x = std::max(0, x0); x <= std::min(rgb.width - 1, x1); ++x) {
            const Eigen::Vector2d p(x + 0.5, y + 0.5);
            const double t = dd > 0 ? std::clamp((p - p0).dot(d) / dd, 0.0, 1.0) : 0.0;
            if ((p - (p0 + t * d)).squaredNorm() <= r * r) put(rgb, x, y, c);
        }
}

// 3x5 glyphs for labels: rows top to bottom, 3 bits each (4 = left column).
struct glyph {
    char c;
    std::uint8_t rows[5];
};
constexpr glyph font[] = {
    {'0', {7, 5, 5, 5, 7}}, {'1', {2, 6, 2, 2, 7}}, {'2', {7, 1, 7, 4, 7}}, {'3', {7, 1, 7, 1, 7}},
    {'4', {5, 5, 7, 1, 1}}, {'5', {7, 4, 7, 1, 7}}, {'6', {7, 4, 7, 5, 7}}, {'7', {7, 1, 1, 1, 1}},
    {'8', {7, 5, 7, 5, 7}}, {'9', {7, 5, 7, 1, 7}}, {'-', {0, 0, 7, 0, 0}}, {'.', {0, 0, 0, 0, 2}},
    {':', {0, 2, 0, 2, 0}}, {'/', {1, 1, 2, 4, 4}}, {' ', {0, 0, 0, 0, 0}},
};

const glyph* find_glyph(char c) {
    for (const glyph& g : font)
        if (g.c == c) return &g;
    return nullptr;
}

} // namespace

bool to_rgb(const image8& frame, image8& out, std::string& error) {
    if (!valid_image(frame)) {
        error = "not an 8-bit grey, RGB or RGBA image: " + describe(frame);
        return false;
    }
    image8 o;
    o.width = frame.width;
    o.height = frame.height;
    o.channels = 3;
    const std::size_t n = std::size_t(frame.width) * std::size_t(frame.height);
    o.pixels.resize(3 * n);
    const std::size_t c = std::size_t(frame.channels);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < 3; ++k) o.pixels[3 * i + k] = frame.pixels[c * i + (c == 1 ? 0 : k)];
    out = std::move(o);
    return true;
}

void pose_silhouette_mask(const silo::body_dimensions& d, const silo::pose_vector& q, int width, int height,
                          std::vector<std::uint8_t>& mask, silo::body_shape shape) {
    mask.assign(std::size_t(std::max(width, 0)) * std::size_t(std::max(height, 0)), 0);
    if (width <= 0 || height <= 0) return;
    silo::body_pose_frames f;
    silo::forward_kinematics(d, q, f);
    std::array<silo::part_shape, silo::body_part_count> shapes;
    silo::body_part_shapes(d, f, shapes, shape);
    silo::ortho_camera cam;
    cam.scale = q[silo::index(silo::pose_parameter::image_scale)];
    cam.cx = q[silo::index(silo::pose_parameter::image_tx)];
    cam.cy = q[silo::index(silo::pose_parameter::image_ty)];
    silo::render_silhouette(shapes, cam, silo::mutable_mask_view(mask.data(), width, height));
}

void pose_image_points(const silo::body_dimensions& d, const silo::pose_vector& q,
                       std::array<Eigen::Vector3d, silo::point_count>& out) {
    silo::body_pose_frames f;
    silo::forward_kinematics(d, q, f);
    const double s = q[silo::index(silo::pose_parameter::image_scale)];
    for (std::size_t i = 0; i < silo::point_count; ++i) {
        const Eigen::Vector2d xy = silo::to_image(f.points[i], q);
        out[i] = {xy.x(), xy.y(), -s * f.points[i].z()};
    }
}

bool draw_pose_overlay(image8& rgb, const silo::body_dimensions& d, const silo::pose_vector& q, std::string& error,
                       const overlay_style& style) {
    if (!valid_image(rgb) || rgb.channels != 3) {
        error = "the overlay needs an RGB image, not " + describe(rgb);
        return false;
    }
    if (!q.allFinite() || !(q[silo::index(silo::pose_parameter::image_scale)] > 0)) {
        error = "the pose has non-finite values or a non-positive image_scale";
        return false;
    }
    const int w = rgb.width, h = rgb.height;
    if (style.silhouette) {
        std::vector<std::uint8_t> mask;
        pose_silhouette_mask(d, q, w, h, mask, style.shape);
        const double a = std::clamp(style.fill_alpha, 0.0, 1.0);
        const int ow = std::max(0, style.outline_width);
        auto inside = [&](int x, int y) {
            return x >= 0 && y >= 0 && x < w && y < h && mask[std::size_t(y) * std::size_t(w) + std::size_t(x)] != 0;
        };
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                if (!inside(x, y)) continue;
                bool edge = false; // a non-silhouette pixel (or the image border) within ow (Chebyshev)
                for (int dy = -ow; dy <= ow && !edge && ow > 0; ++dy)
                    for (int dx = -ow; dx <= ow && !edge; ++dx) edge = !inside(x + dx, y + dy);
                std::uint8_t* p = &rgb.pixels[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3];
                if (edge) {
                    p[0] = style.outline.r;
                    p[1] = style.outline.g;
                    p[2] = style.outline.b;
                } else {
                    p[0] = blend(p[0], style.fill.r, a);
                    p[1] = blend(p[1], style.fill.g, a);
                    p[2] = blend(p[2], style.fill.b, a);
                }
            }
    }
    if (style.skeleton) {
        std::array<Eigen::Vector3d, silo::point_count> pts;
        pose_image_points(d, q, pts);
        auto colour = [&](int side) { return side == 0 ? style.left : side == 1 ? style.right : style.midline; };
        // Far to near: larger depth (further from the camera) first.
        std::array<std::size_t, skeleton_segments.size()> order;
        std::iota(order.begin(), order.end(), std::size_t{0});
        auto depth = [&](std::size_t i) {
            return pts[silo::index(skeleton_segments[i].first)].z() + pts[silo::index(skeleton_segments[i].second)].z();
        };
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return depth(a) > depth(b); });
        for (std::size_t i : order) {
            const auto [p0, p1] = skeleton_segments[i];
            const Eigen::Vector3d& a3 = pts[silo::index(p0)];
            const Eigen::Vector3d& b3 = pts[silo::index(p1)];
            draw_segment(rgb, a3.head<2>(), b3.head<2>(), style.line_width, colour(point_side(p1)));
        }
        if (style.point_radius > 0) {
            std::array<std::size_t, silo::point_count> po;
            std::iota(po.begin(), po.end(), std::size_t{0});
            std::stable_sort(po.begin(), po.end(), [&](std::size_t a, std::size_t b) { return pts[a].z() > pts[b].z(); });
            for (std::size_t i : po)
                draw_segment(rgb, pts[i].head<2>(), pts[i].head<2>(), 2 * style.point_radius,
                             colour(point_side(static_cast<silo::point_of_interest>(i))));
        }
    }
    return true;
}

bool render_pose_overlay(const image8& frame, const silo::body_dimensions& d, const silo::pose_vector& q,
                         image8& out, std::string& error, const overlay_style& style) {
    image8 rgb;
    if (!to_rgb(frame, rgb, error)) return false;
    if (!draw_pose_overlay(rgb, d, q, error, style)) return false;
    out = std::move(rgb);
    return true;
}

bool make_contact_sheet(std::span<const image8> images, image8& out, std::string& error,
                        const contact_sheet_options& o) {
    if (images.empty()) {
        error = "a contact sheet needs at least one image";
        return false;
    }
    if (!o.labels.empty() && o.labels.size() != images.size()) {
        error = std::to_string(o.labels.size()) + " labels for " + std::to_string(images.size()) + " images";
        return false;
    }
    if (o.columns < 0 || o.cell_width < 0 || o.cell_height < 0 || o.gutter < 0 || o.label_scale < 1) {
        error = "contact sheet: columns, cell sizes and gutter must not be negative, label_scale >= 1";
        return false;
    }
    int max_w = 0, max_h = 0;
    for (std::size_t i = 0; i < images.size(); ++i) {
        if (!valid_image(images[i])) {
            error = "image " + std::to_string(i) + " is not a valid 8-bit image: " + describe(images[i]);
            return false;
        }
        max_w = std::max(max_w, images[i].width);
        max_h = std::max(max_h, images[i].height);
    }
    for (const std::string& l : o.labels)
        for (char c : l)
            if (!find_glyph(c)) {
                error = "label '" + l + "': the label font has digits, '-', '.', ':', '/' and spaces only";
                return false;
            }
    const int n = static_cast<int>(images.size());
    const int cols = o.columns > 0 ? std::min(o.columns, n) : static_cast<int>(std::ceil(std::sqrt(double(n))));
    const int rows = (n + cols - 1) / cols;
    const int cw = o.cell_width > 0 ? o.cell_width : max_w;
    const int ch = o.cell_height > 0 ? o.cell_height
                 : o.cell_width > 0 ? std::max(1, static_cast<int>(std::lround(double(cw) * max_h / max_w)))
                                    : max_h;
    const long long total_w = (long long)cols * (cw + o.gutter) + o.gutter;
    const long long total_h = (long long)rows * (ch + o.gutter) + o.gutter;
    if (total_w > 32768 || total_h > 32768) {
        error = "contact sheet of " + std::to_string(total_w) + " x " + std::to_string(total_h) +
                " pixels is too large (at most 32768 a side): set cell_width";
        return false;
    }
    image8 sheet;
    sheet.width = static_cast<int>(total_w);
    sheet.height = static_cast<int>(total_h);
    sheet.channels = 3;
    sheet.pixels.resize(std::size_t(sheet.width) * std::size_t(sheet.height) * 3);
    for (std::size_t i = 0; i < sheet.pixels.size(); i += 3) {
        sheet.pixels[i] = o.background.r;
        sheet.pixels[i + 1] = o.background.g;
        sheet.pixels[i + 2] = o.background.b;
    }
    for (int k = 0; k < n; ++k) {
        image8 rgb;
        if (!to_rgb(images[std::size_t(k)], rgb, error)) return false;
        // Fit into the cell, keeping the aspect ratio; centred.
        const double f = std::min(double(cw) / rgb.width, double(ch) / rgb.height);
        const int tw = std::max(1, static_cast<int>(std::lround(rgb.width * f)));
        const int th = std::max(1, static_cast<int>(std::lround(rgb.height * f)));
        const int ox = o.gutter + (k % cols) * (cw + o.gutter) + (cw - tw) / 2;
        const int oy = o.gutter + (k / cols) * (ch + o.gutter) + (ch - th) / 2;
        // Area average: target pixel (x, y) covers source [x, x+1) * w / tw (box filter;
        // for enlargement it degenerates to nearest neighbour).
        for (int y = 0; y < th; ++y) {
            const double sy0 = double(y) * rgb.height / th, sy1 = double(y + 1) * rgb.height / th;
            for (int x = 0; x < tw; ++x) {
                const double sx0 = double(x) * rgb.width / tw, sx1 = double(x + 1) * rgb.width / tw;
                double acc[3] = {0, 0, 0}, wsum = 0;
                for (int sy = static_cast<int>(sy0); sy < std::min(rgb.height, static_cast<int>(std::ceil(sy1))); ++sy) {
                    const double wy = std::min(sy1, sy + 1.0) - std::max(sy0, double(sy));
                    if (wy <= 0) continue;
                    for (int sx = static_cast<int>(sx0); sx < std::min(rgb.width, static_cast<int>(std::ceil(sx1))); ++sx) {
                        const double wx = std::min(sx1, sx + 1.0) - std::max(sx0, double(sx));
                        if (wx <= 0) continue;
                        const std::uint8_t* p = &rgb.pixels[(std::size_t(sy) * std::size_t(rgb.width) + std::size_t(sx)) * 3];
                        for (int c = 0; c < 3; ++c) acc[c] += wx * wy * p[c];
                        wsum += wx * wy;
                    }
                }
                std::uint8_t* q = &sheet.pixels[(std::size_t(oy + y) * std::size_t(sheet.width) + std::size_t(ox + x)) * 3];
                for (int c = 0; c < 3; ++c) q[c] = static_cast<std::uint8_t>(std::lround(acc[c] / wsum));
            }
        }
        if (!o.labels.empty() && !o.labels[std::size_t(k)].empty()) {
            const std::string& label = o.labels[std::size_t(k)];
            const int s = o.label_scale, lx = ox + s, ly = oy + s;
            const int box_w = int(label.size()) * 4 * s + s, box_h = 7 * s;
            for (int y = ly - s; y < ly - s + box_h; ++y)
                for (int x = lx - s; x < lx - s + box_w; ++x) put(sheet, x, y, silo::rgb8{0, 0, 0});
            for (std::size_t c = 0; c < label.size(); ++c) {
                const glyph* g = find_glyph(label[c]);
                for (int r = 0; r < 5; ++r)
                    for (int b = 0; b < 3; ++b)
                        if (g->rows[r] & (4 >> b))
                            for (int yy = 0; yy < s; ++yy)
                                for (int xx = 0; xx < s; ++xx)
                                    put(sheet, lx + (int(c) * 4 + b) * s + xx, ly + r * s + yy, silo::rgb8{255, 255, 255});
            }
        }
    }
    out = std::move(sheet);
    return true;
}

bool write_png_file(const std::string& path, const image8& image, std::string& error) {
    if (!valid_image(image)) {
        error = "cannot write " + path + ": not a valid 8-bit image (" + describe(image) + ")";
        return false;
    }
    std::string png;
    if (!encode_png(image.pixels.data(), image.width, image.height, image.channels,
                    std::ptrdiff_t(image.width) * image.channels, png)) {
        error = "cannot write " + path + ": PNG encoding failed";
        return false;
    }
    return detail::write_file_atomic(path, png, error);
}

} // namespace silo::io
