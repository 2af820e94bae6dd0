// The CLIP forward pass allocates nothing in steady state: a counting global operator new (this TU
// replaces it for the whole test binary, counting only while a test asks) sees no allocation on the second
// call with the same batch size, with both threads engaged. Eigen allocates with malloc, not operator new,
// so malloc, calloc and realloc are counted too. Under AddressSanitizer, which owns both, nothing is
// replaced and the test only runs the passes (for memory errors).
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "victor/encoders/clip/model.hpp"
#include "victor/encoders/clip/synthetic.hpp"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void count() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}

void* counted(std::size_t n, std::size_t align) {
  count();
  void* p = align > alignof(std::max_align_t) ? std::aligned_alloc(align, (n + align - 1) / align * align)
                                              : std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}


// Allocations made by `f`, on any thread.
template <class F>
long allocations_during(const F& f) {
  allocations = 0;
  counting = true;
  f();
  counting = false;
  return allocations.load();
}
}  // namespace

#if !defined(__SANITIZE_ADDRESS__)
#define VICTOR_COUNTING_ALLOCATIONS 1
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
}

void* operator new(std::size_t n) { return counted(n, 0); }
void* operator new[](std::size_t n) { return counted(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) { return counted(n, std::size_t(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted(n, std::size_t(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#else
#define VICTOR_COUNTING_ALLOCATIONS 0
#endif

using namespace victor;
using namespace victor::clip;

TEST_CASE("a second forward pass with the same batch size allocates nothing", "[clip][allocation]") {
  // Big enough that every linear layer splits across threads (> 1 M multiply-adds).
  Config c;
  c.vision = {256, 2, 4, 16, 64, 128};
  c.text = {256, 2, 4, 77, 1000, 128};
  const Model<> model(synthetic_weights(c));
  const Eigen::Index batch = 3;
  std::vector<float> pixels(std::size_t(batch) * model.vision.pixels_per_image(), 0.25f);
  std::vector<std::int32_t> ids(std::size_t(batch) * 77, 0);
  for (Eigen::Index b = 0; b < batch; ++b) {
    ids[std::size_t(b * 77)] = 998;
    ids[std::size_t(b * 77 + 5 + b)] = 999;  // end tokens at different positions
  }
  Workspace ws;
  Matrix image, text;
  if (!VICTOR_COUNTING_ALLOCATIONS) WARN("AddressSanitizer owns the allocator: allocations are not counted");
  const bool counted = VICTOR_COUNTING_ALLOCATIONS;
  CHECK((allocations_during([&] { model.vision.encode(pixels, batch, image, ws); }) > 0) == counted);  // the counter works
  CHECK(allocations_during([&] { model.vision.encode(pixels, batch, image, ws); }) == 0);
  model.text.encode(ids, batch, text, ws);
  CHECK(allocations_during([&] { model.text.encode(ids, batch, text, ws); }) == 0);
  CHECK(allocations_during([&] { model.vision.encode(pixels, batch, image, ws); }) == 0);
}
