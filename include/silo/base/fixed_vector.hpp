// silo/base/fixed_vector.hpp - fixed-capacity vectors that never allocate.
//
// What: two levels, after ETL's ivector / vector<T, N> / vector_ext:
//   * `vector_ref<T>`: pointer + size + capacity over storage it does not own,
//     with the capacity erased from the type.  Algorithms take a
//     `vector_ref<T>&`, so they are not templated on a capacity.  It can also
//     wrap a caller buffer directly (the vector_ext case).
//   * `fixed_vector<T, N>`: a vector_ref<T> whose storage is an inline T[N].
// Input -> output: push_back / resize return false, and change nothing, when
//   the capacity would be exceeded; the caller decides what "full" means.
// Complexity: push_back, pop_back, operator[] O(1); resize/copy O(n).
// Memory: no heap, ever.  fixed_vector<T, N> holds N default-constructed T
//   (so T must be default-constructible; the silo element types are plain
//   aggregates).  N == 0 is rejected at compile time.
// Errors: operator[], front(), back(), pop_back() have the precondition that
//   the index/element exists (unchecked, like std::vector).
// Copying: a vector_ref cannot be copied (two refs with separate sizes over
//   one buffer would disagree); fixed_vector copies its elements.
#ifndef SILO_BASE_FIXED_VECTOR_HPP_INCLUDED
#define SILO_BASE_FIXED_VECTOR_HPP_INCLUDED

#include <cstddef>
#include <span>

namespace silo {

template <class T>
class vector_ref {
public:
    using value_type = T;
    using size_type = std::size_t;
    using iterator = T*;
    using const_iterator = const T*;

    /// Wrap caller storage of `capacity` elements; starts empty.
    /// @param[in] buffer    storage for `capacity` elements (may be null only when capacity == 0)
    /// @param[in] capacity  number of elements `buffer` holds
    constexpr vector_ref(T* buffer, size_type capacity) noexcept : data_(buffer), size_(0), capacity_(capacity) {}
    /// Wrap a caller span; starts empty.
    constexpr explicit vector_ref(std::span<T> buffer) noexcept : vector_ref(buffer.data(), buffer.size()) {}

    vector_ref(const vector_ref&) = delete;
    vector_ref& operator=(const vector_ref&) = delete;

    constexpr size_type size() const noexcept { return size_; }
    constexpr size_type capacity() const noexcept { return capacity_; }
    constexpr size_type available() const noexcept { return capacity_ - size_; }
    constexpr bool empty() const noexcept { return size_ == 0; }
    constexpr bool full() const noexcept { return size_ == capacity_; }

    constexpr T* data() noexcept { return data_; }
    constexpr const T* data() const noexcept { return data_; }
    constexpr iterator begin() noexcept { return data_; }
    constexpr iterator end() noexcept { return data_ + size_; }
    constexpr const_iterator begin() const noexcept { return data_; }
    constexpr const_iterator end() const noexcept { return data_ + size_; }

    constexpr T& operator[](size_type i) noexcept { return data_[i]; }
    constexpr const T& operator[](size_type i) const noexcept { return data_[i]; }
    constexpr T& front() noexcept { return data_[0]; }
    constexpr const T& front() const noexcept { return data_[0]; }
    constexpr T& back() noexcept { return data_[size_ - 1]; }
    constexpr const T& back() const noexcept { return data_[size_ - 1]; }

    /// The elements [0, size()).  (A vector_ref is also a contiguous range, so it converts to std::span directly.)
    constexpr std::span<T> as_span() noexcept { return {data_, size_}; }
    constexpr std::span<const T> as_span() const noexcept { return {data_, size_}; }
    /// The whole storage [0, capacity()), for algorithms that fill a span and then set_size().
    constexpr std::span<T> storage() noexcept { return {data_, capacity_}; }

    /// @return false (and no change) when full.
    constexpr bool push_back(const T& v) noexcept {
        if (size_ == capacity_) return false;
        data_[size_++] = v;
        return true;
    }
    constexpr void pop_back() noexcept { --size_; }
    constexpr void clear() noexcept { size_ = 0; }

    /// Grow with copies of `fill` or shrink; @return false (and no change) when n > capacity().
    constexpr bool resize(size_type n, const T& fill = T{}) noexcept {
        if (n > capacity_) return false;
        for (size_type i = size_; i < n; ++i) data_[i] = fill;
        size_ = n;
        return true;
    }
    /// Declare the first n stored elements valid without touching them (after filling storage()).
    /// @return false (and no change) when n > capacity().
    constexpr bool set_size(size_type n) noexcept {
        if (n > capacity_) return false;
        size_ = n;
        return true;
    }

    /// Replace the contents with `src`; @return false (and no change) when it does not fit.
    constexpr bool assign(std::span<const T> src) noexcept {
        if (src.size() > capacity_) return false;
        for (size_type i = 0; i < src.size(); ++i) data_[i] = src[i];
        size_ = src.size();
        return true;
    }

private:
    T* data_;
    size_type size_;
    size_type capacity_;
};

template <class T, std::size_t Capacity>
class fixed_vector : public vector_ref<T> {
    static_assert(Capacity > 0, "fixed_vector: a zero capacity is a mistake");

public:
    static constexpr std::size_t static_capacity = Capacity;

    constexpr fixed_vector() noexcept : vector_ref<T>(storage_, Capacity) {}

    constexpr fixed_vector(const fixed_vector& o) noexcept : vector_ref<T>(storage_, Capacity) { this->assign(o.as_span()); }

    constexpr fixed_vector& operator=(const fixed_vector& o) noexcept {
        if (this != &o) this->assign(o.as_span());
        return *this;
    }

    ~fixed_vector() = default;

private:
    T storage_[Capacity]{};
};

} // namespace silo

#endif // SILO_BASE_FIXED_VECTOR_HPP_INCLUDED
