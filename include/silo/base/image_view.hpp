// silo/base/image_view.hpp - a non-owning 2-D view of caller pixels.
//
// What: `image_view<T>` is {data, width, height, stride}: row y starts at
//   data + y * stride, pixel (x, y) is data[y * stride + x], x to the right,
//   y down (image coordinates).  Stride is in ELEMENTS, not bytes (for the
//   8-bit masks the two agree).  T may be const: `mask_view` is the read-only
//   binary mask (nonzero = foreground), `mutable_mask_view` the writable one,
//   and float / int32 views carry distance maps and label maps.
// Input -> output: none; a view only names memory the caller owns and keeps
//   alive.  A mutable view converts implicitly to the const view of the same
//   element type.
// Complexity: every member is O(1).  Memory: 24 bytes, no allocation.
// Errors: `at()` is unchecked (the precondition is contains(x, y)); use
//   `value_or()` for a clamped/guarded read and `is_valid()` to vet a view
//   built from untrusted sizes.  Functions taking views report an invalid
//   view through their own status enum.
#ifndef SILO_BASE_IMAGE_VIEW_HPP_INCLUDED
#define SILO_BASE_IMAGE_VIEW_HPP_INCLUDED

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace silo {

template <class T>
struct image_view {
    using element_type = T;

    T* data = nullptr;
    int width = 0;
    int height = 0;
    std::ptrdiff_t stride = 0; ///< elements between the starts of two rows, >= width

    constexpr image_view() noexcept = default;

    /// @param[in] d       first pixel of row 0 (may be null only when width * height == 0)
    /// @param[in] w, h    size in pixels
    /// @param[in] s       row stride in elements (>= w)
    constexpr image_view(T* d, int w, int h, std::ptrdiff_t s) noexcept : data(d), width(w), height(h), stride(s) {}

    /// Tightly packed rows (stride == width).
    constexpr image_view(T* d, int w, int h) noexcept : data(d), width(w), height(h), stride(w) {}

    /// mutable -> const view of the same element type.
    template <class U>
        requires(std::is_same_v<const U, T> && !std::is_same_v<U, T>)
    constexpr image_view(image_view<U> o) noexcept : data(o.data), width(o.width), height(o.height), stride(o.stride) {}

    /// Sizes are non-negative, stride covers a row, and there is memory when there are pixels.
    constexpr bool is_valid() const noexcept {
        if (width < 0 || height < 0 || stride < width) return false;
        return data != nullptr || width == 0 || height == 0;
    }
    constexpr bool empty() const noexcept { return width <= 0 || height <= 0; }
    constexpr std::size_t pixel_count() const noexcept {
        return empty() ? 0u : static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    }
    constexpr bool contains(int x, int y) const noexcept { return x >= 0 && y >= 0 && x < width && y < height; }

    /// Row y (0 <= y < height).
    constexpr T* row(int y) const noexcept { return data + static_cast<std::ptrdiff_t>(y) * stride; }

    /// Pixel (x, y); precondition contains(x, y).
    constexpr T& at(int x, int y) const noexcept { return data[static_cast<std::ptrdiff_t>(y) * stride + x]; }

    /// Pixel (x, y), or `fallback` outside the image (a guarded read for neighbourhood scans).
    constexpr std::remove_const_t<T> value_or(int x, int y, std::remove_const_t<T> fallback) const noexcept {
        return contains(x, y) ? at(x, y) : fallback;
    }
};

using mask_view = image_view<const std::uint8_t>;      ///< binary mask, nonzero = foreground
using mutable_mask_view = image_view<std::uint8_t>;
using float_view = image_view<const float>;            ///< e.g. a distance map
using mutable_float_view = image_view<float>;
using index_view = image_view<const std::int32_t>;     ///< e.g. nearest-seed labels
using mutable_index_view = image_view<std::int32_t>;

} // namespace silo

#endif // SILO_BASE_IMAGE_VIEW_HPP_INCLUDED
