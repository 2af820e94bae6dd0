// Frozen<E>: any image encoder with its training interface hidden, so trainers fit only the heads
// (what users with CLIP weights do: the paper keeps the language tower frozen, §4.3).
#pragma once

#include <span>
#include <utility>

#include "victor/encoders/traits.hpp"
#include "victor/tensor.hpp"

namespace victor {

template <class E>
class Frozen {
 public:
  Frozen() = default;
  explicit Frozen(E encoder) : encoder_(std::move(encoder)) {}
  std::size_t dim() const { return encoder_.dim(); }
  void encode(std::span<const ImageView> batch, Matrix& out) const { encoder_.encode(batch, out); }
  const E& base() const { return encoder_; }
  E& base() { return encoder_; }

 private:
  E encoder_;
};

template <class E>
Frozen<E> freeze(E encoder) {
  return Frozen<E>(std::move(encoder));
}

}  // namespace victor
