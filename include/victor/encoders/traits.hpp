// What the trainers need beyond the ImageEncoder concept: an encoder is trainable when it can record a
// forward pass and push gradients back into its parameters; anything else (CLIP, Frozen<E>) is frozen.
#pragma once

#include <span>
#include <string>

#include "victor/image.hpp"
#include "victor/nn/parameter.hpp"

namespace victor {

template <class E>
concept TrainableImageEncoder = requires(const E& ce, E& e, std::span<const ImageView> batch,
                                         nn::Mat<typename E::scalar_type>& f, typename E::tape_type& tape,
                                         nn::Parameters<typename E::scalar_type>& params) {
  ce.forward(batch, f, tape);  // f = encoder(batch), recording the tape
  e.backward(tape, f);         // accumulates parameter gradients from dL/df
  e.collect(params, std::string());
};

template <class E>
struct encoder_traits {
  static constexpr bool trainable = TrainableImageEncoder<E>;
};

}  // namespace victor
