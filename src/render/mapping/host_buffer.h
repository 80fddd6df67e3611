// HostBuffer<T>: the CPU back end's array, with DeviceBuffer's interface
// (gpu/device_buffer.h), so a runner written against a back end's Buffer<T>
// compiles for both. Host memory is the device memory here, so the back end
// reads and writes it in place and never copies.
#pragma once

#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace rl {

template <class T>
class HostBuffer {
 public:
    HostBuffer() = default;
    explicit HostBuffer(size_t count) { allocate(count); }
    // Storage for `count` elements, zeroed (DeviceBuffer leaves it undefined; no runner relies on either).
    void allocate(size_t count) { data_.assign(count, T{}); }
    void release() { data_ = std::vector<T>(); }
    void upload(const T* host, size_t count) { data_.assign(host, host + count); }
    void upload(const std::vector<T>& host) { data_ = host; }
    void download(T* host, size_t count) const {
        if (count > data_.size()) throw std::out_of_range("HostBuffer::download: more elements than the buffer holds");
        std::copy(data_.begin(), data_.begin() + count, host);
    }
    std::vector<T> download() const { return data_; }
    void zero() { std::memset(static_cast<void*>(data_.data()), 0, data_.size() * sizeof(T)); }
    T* data() { return data_.data(); }
    const T* data() const { return data_.data(); }
    size_t size() const { return data_.size(); }
    size_t bytes() const { return data_.size() * sizeof(T); }
    bool empty() const { return data_.empty(); }

 private:
    std::vector<T> data_;
};

}  // namespace rl
