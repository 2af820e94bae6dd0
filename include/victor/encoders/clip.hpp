// The CLIP area: safetensors and image I/O, OpenAI's BPE tokenizer, Pillow-exact preprocessing, and the
// reference ViT forward pass with its loader and encoder adapters (issue 6; the MPE backbone, paper Tables 9, 11).
#pragma once

#include "victor/io/image_io.hpp"
#include "victor/io/safetensors.hpp"
#include "victor/encoders/clip/bpe_vocabulary.hpp"
#include "victor/encoders/clip/config.hpp"
#include "victor/encoders/clip/gemm.hpp"
#include "victor/encoders/clip/html_unescape.hpp"
#include "victor/encoders/clip/loader.hpp"
#include "victor/encoders/clip/model.hpp"
#include "victor/encoders/clip/preprocess.hpp"
#include "victor/encoders/clip/resample_bicubic.hpp"
#include "victor/encoders/clip/synthetic.hpp"
#include "victor/encoders/clip/text.hpp"
#include "victor/encoders/clip/tokenizer.hpp"
#include "victor/encoders/clip/transformer.hpp"
#include "victor/encoders/clip/unicode_text.hpp"
#include "victor/encoders/clip/vision.hpp"
#include "victor/encoders/clip/weights.hpp"
