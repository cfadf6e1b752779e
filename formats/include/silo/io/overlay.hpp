// silo/io/overlay.hpp - a fitted pose drawn over its video frame, and contact sheets.
//
// What: frame (grey, RGB or RGBA image8) + body dimensions + pose -> an RGB image
//   with (1) the pose's silhouette, rendered with render_silhouette at the pose's
//   image mapping seen from the front (ortho_camera azimuth 0, centre (tx, ty),
//   scale image_scale), blended over the frame with a tint, plus its outline (the
//   silhouette pixels that touch a non-silhouette pixel), and (2) the skeleton:
//   19 lines between the 20 points of interest (skeleton_segments) and a dot on
//   every point; the performer's left side, right side and midline in three
//   colours, drawn far to near (the pose's depth) so the nearer limb is on top.
//   A contact sheet puts N images in a grid (scaled to one cell size by area
//   averaging), optionally with a label of digits (e.g. the frame number) per cell.
// Coordinates: image x right, y down, pixel (i, j) covers [i, i+1) x [j, j+1)
//   (ortho_camera.hpp), so a point at (x, y) lands in pixel (floor x, floor y).
// Errors: false with `error` set (bad image sizes, a non-positive scale, a file
//   that cannot be written); PNG files are written atomically.
// Memory: allocates (the output image, one mask of the frame size).
#pragma once

#include "silo/io/image_io.hpp"

#include "silo/base/rgb8.hpp"
#include "silo/body/body_dimensions.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace silo::io {

using point_pair = std::pair<silo::point_of_interest, silo::point_of_interest>;

/// The skeleton's lines: spine and head, then the left and right limbs.
inline constexpr std::array<point_pair, 19> skeleton_segments = {{
    {silo::point_of_interest::head, silo::point_of_interest::neck},
    {silo::point_of_interest::neck, silo::point_of_interest::chest},
    {silo::point_of_interest::chest, silo::point_of_interest::pelvis},
    {silo::point_of_interest::neck, silo::point_of_interest::l_shoulder},
    {silo::point_of_interest::l_shoulder, silo::point_of_interest::l_elbow},
    {silo::point_of_interest::l_elbow, silo::point_of_interest::l_wrist},
    {silo::point_of_interest::l_wrist, silo::point_of_interest::l_hand},
    {silo::point_of_interest::neck, silo::point_of_interest::r_shoulder},
    {silo::point_of_interest::r_shoulder, silo::point_of_interest::r_elbow},
    {silo::point_of_interest::r_elbow, silo::point_of_interest::r_wrist},
    {silo::point_of_interest::r_wrist, silo::point_of_interest::r_hand},
    {silo::point_of_interest::pelvis, silo::point_of_interest::l_hip},
    {silo::point_of_interest::l_hip, silo::point_of_interest::l_knee},
    {silo::point_of_interest::l_knee, silo::point_of_interest::l_ankle},
    {silo::point_of_interest::l_ankle, silo::point_of_interest::l_toe},
    {silo::point_of_interest::pelvis, silo::point_of_interest::r_hip},
    {silo::point_of_interest::r_hip, silo::point_of_interest::r_knee},
    {silo::point_of_interest::r_knee, silo::point_of_interest::r_ankle},
    {silo::point_of_interest::r_ankle, silo::point_of_interest::r_toe},
}};

/// 0 = left, 1 = right, 2 = midline (a segment's side is that of its second point;
/// neck -> shoulder and pelvis -> hip belong to the limb).
constexpr int point_side(silo::point_of_interest p) noexcept {
    const std::size_t i = silo::index(p);
    if (i < silo::index(silo::point_of_interest::l_shoulder)) return 2;
    return (i - silo::index(silo::point_of_interest::l_shoulder)) % 2 == 0 ? 0 : 1;
}

struct overlay_style {
    bool silhouette = true;
    bool skeleton = true;
    silo::rgb8 fill{255, 196, 0};       ///< silhouette tint
    double fill_alpha = 0.4;           ///< out = (1 - alpha) frame + alpha fill, inside the silhouette
    silo::rgb8 outline{255, 236, 120};
    int outline_width = 1;             ///< pixels (0: none)
    silo::rgb8 left{40, 110, 255};     ///< the performer's left
    silo::rgb8 right{255, 60, 40};
    silo::rgb8 midline{245, 245, 245};
    double line_width = 3;             ///< pixels
    double point_radius = 3.5;         ///< pixels (0: no dots)
    silo::body_shape shape = silo::body_shape::normal;
};

/// An RGB copy of `frame` (grey is promoted, RGBA drops alpha).
bool to_rgb(const image8& frame, image8& out, std::string& error);

/// The pose's silhouette at its image mapping: 255 inside, 0 outside, width x height.
void pose_silhouette_mask(const silo::body_dimensions& d, const silo::pose_vector& q, int width, int height,
                          std::vector<std::uint8_t>& mask, silo::body_shape shape = silo::body_shape::normal);

/// Image positions (x, y) and depth (pixels, positive away from the camera) of the 20 points.
void pose_image_points(const silo::body_dimensions& d, const silo::pose_vector& q,
                       std::array<Eigen::Vector3d, silo::point_count>& out);

/// Draw the overlay into an RGB image in place.
bool draw_pose_overlay(image8& rgb, const silo::body_dimensions& d, const silo::pose_vector& q, std::string& error,
                       const overlay_style& style = {});

/// to_rgb(frame) then draw_pose_overlay.
bool render_pose_overlay(const image8& frame, const silo::body_dimensions& d, const silo::pose_vector& q,
                         image8& out, std::string& error, const overlay_style& style = {});

struct contact_sheet_options {
    int columns = 0;                    ///< 0: ceil(sqrt(N))
    int cell_width = 0;                 ///< 0: the widest image; images are scaled to fit the cell
    int cell_height = 0;                ///< 0: from cell_width and the tallest image's aspect
    int gutter = 4;                     ///< pixels between and around cells
    silo::rgb8 background{40, 40, 40};
    std::vector<std::string> labels;    ///< empty or one per image: digits, '-', '.', ':', '/' and spaces
    int label_scale = 2;                ///< pixel size of the 3x5 label font
};

/// The images (any channel count) in a grid, row by row; RGB out.
bool make_contact_sheet(std::span<const image8> images, image8& out, std::string& error,
                        const contact_sheet_options& options = {});

/// Encode `image` as PNG and write it atomically.
bool write_png_file(const std::string& path, const image8& image, std::string& error);

} // namespace silo::io
