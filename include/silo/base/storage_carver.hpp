// silo/base/storage_carver.hpp - hand out aligned pieces of one caller-owned buffer, in order.
//
// What: every object that works in caller storage (tracker, frame_tracker, the body pass, the
//   segmenter, the restricted search) lays its arrays out the same way: each piece aligned (64
//   bytes: a cache line, and enough for any Eigen type), one after the other.  Their
//   storage_bytes() add the same padding, so take() never runs past a buffer that size() checked.
// Memory: none of its own; a pointer into the caller's buffer.
// Errors: overflowed() after the last take() says whether the pieces ran past the buffer's end.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace silo {

class storage_carver {
public:
    explicit storage_carver(std::span<std::byte> storage) noexcept
        : p_(storage.data()), end_(storage.data() + storage.size()) {}

    /// The next `bytes`, aligned to `align` (a power of two).
    std::byte* take(std::size_t bytes, std::size_t align = 64) noexcept {
        const auto v = reinterpret_cast<std::uintptr_t>(p_);
        p_ += (align - v % align) % align;
        std::byte* r = p_;
        p_ += bytes;
        return r;
    }
    /// The same as a span.
    std::span<std::byte> take_span(std::size_t bytes, std::size_t align = 64) noexcept { return {take(bytes, align), bytes}; }
    /// `count` objects of T (uninitialised storage for them).
    template <class T> T* take_array(std::size_t count, std::size_t align = 64) noexcept {
        return reinterpret_cast<T*>(take(count * sizeof(T), align));
    }
    /// Did the pieces run past the buffer's end?
    bool overflowed() const noexcept { return p_ > end_; }
    /// The next free byte (unaligned).
    std::byte* position() const noexcept { return p_; }

private:
    std::byte* p_;
    std::byte* end_;
};

} // namespace silo
