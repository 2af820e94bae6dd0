// File formats: safetensors (read and write) and images (PNG, JPEG, BMP in; PNG out).
#pragma once

#include "victor/io/image_io.hpp"
#include "victor/io/safetensors.hpp"
