// Encoders: the reference CLIP towers, a small trainable pixel encoder, a cheap frozen text encoder,
// and the Frozen wrapper for heads-only training.
#pragma once

#include "victor/encoders/clip.hpp"
#include "victor/encoders/conv_encoder.hpp"
#include "victor/encoders/frozen.hpp"
#include "victor/encoders/hash_text_encoder.hpp"
#include "victor/encoders/pixel_encoder.hpp"
#include "victor/encoders/traits.hpp"
