// A fixed-capacity window of the most recent samples: storage is sized once at
// construction, so pushing never allocates (fusion does no allocation per sample).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <stdexcept>
#include <vector>

namespace fastrack::fusion {

template <typename T>
class SampleWindow {
public:
  explicit SampleWindow(std::size_t capacity)
      : data_(capacity) {
    if (capacity == 0) {
      throw std::invalid_argument("SampleWindow: capacity must be at least 1");
    }
  }

  void push(const T& value) {
    data_[head_] = value;
    head_ = (head_ + 1) % data_.size();
    if (size_ < data_.size()) {
      ++size_;
    }
  }
  void clear() {
    head_ = 0;
    size_ = 0;
  }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return data_.size(); }
  bool full() const { return size_ == data_.size(); }
  /// i = 0 is the oldest sample held, size() − 1 the newest.
  const T& operator[](std::size_t i) const {
    return data_[(head_ + data_.size() - size_ + i) % data_.size()];
  }
  const T& newest() const { return (*this)[size_ - 1]; }

private:
  std::vector<T> data_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

/// True when every sample of `w` is within `limit` (per axis) of the window's mean;
/// the mean goes to `mean` when given.
inline bool window_within(const SampleWindow<Eigen::Vector3d>& w, double limit,
                          Eigen::Vector3d* mean) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < w.size(); ++i) {
    m += w[i];
  }
  if (w.size() > 0) {
    m /= static_cast<double>(w.size());
  }
  if (mean != nullptr) {
    *mean = m;
  }
  for (std::size_t i = 0; i < w.size(); ++i) {
    if ((w[i] - m).cwiseAbs().maxCoeff() >= limit) {
      return false;
    }
  }
  return true;
}

} // namespace fastrack::fusion
