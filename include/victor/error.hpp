// victor's one exception hierarchy: every message names the input, the field and what was expected.
#pragma once

#include <stdexcept>
#include <string>

namespace victor {

// Base of everything victor throws on bad input or misuse.
class error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Text that cannot be parsed: JSON, instructions, command lines, vocabularies.
class parse_error : public error {
 public:
  using error::error;
};

// Well-formed input that breaks a rule of the schema (unknown object, state or motion, ...).
class schema_error : public error {
 public:
  using error::error;
};

// A binary file that breaks its format: safetensors, datasets, checkpoints, images.
class format_error : public error {
 public:
  using error::error;
};

// Numbers that do not fit: mismatched dimensions, NaN or infinite values.
class shape_error : public error {
 public:
  using error::error;
};

// A file that cannot be opened, read or written.
class io_error : public error {
 public:
  using error::error;
};

}  // namespace victor
